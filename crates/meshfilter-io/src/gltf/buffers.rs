//! The containers and buffers of a glTF document: the GLB chunks, base64
//! `data:` URIs, and buffer files beside a `.gltf` — external references
//! are data, not paths: only a regular file inside the document's own
//! folder is read, its size known before reading and counted against the
//! read's memory limit.

use super::{array, at, bad, CHUNK_BIN, CHUNK_JSON, DOCUMENT, GLB_MAGIC};
use crate::error::{At, FormatError};
use crate::ReadLimits;
use serde_json::Value;
use std::path::Path;

/// Splits a GLB container into its JSON and its binary chunk.
pub(super) fn split_glb(bytes: &[u8]) -> Result<(&[u8], Option<&[u8]>), FormatError> {
    let word = |o: usize| -> Option<u32> {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let truncated = |o: usize, what: &str| {
        FormatError::syntax(At::Byte(o as u64), what.to_string(), "end of file")
    };
    if word(4) != Some(2) {
        return Err(FormatError::syntax(
            At::Byte(4),
            "glTF container version 2",
            format!("{:?}", word(4)),
        ));
    }
    let total = (word(8).ok_or_else(|| truncated(8, "the file length"))? as usize).min(bytes.len());
    let mut pos = 12;
    let (mut json, mut bin) = (None, None);
    while pos + 8 <= total {
        let len = word(pos).unwrap_or(0) as usize;
        let kind = word(pos + 4).unwrap_or(0);
        let start = pos + 8;
        let end = start
            .checked_add(len)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| truncated(start, &format!("{len} bytes of a chunk")))?;
        match kind {
            CHUNK_JSON if json.is_none() => json = Some(&bytes[start..end]),
            CHUNK_BIN if bin.is_none() => bin = Some(&bytes[start..end]),
            _ => {}
        }
        pos = end;
    }
    let json = json.ok_or_else(|| FormatError::syntax(At::Byte(12), "a JSON chunk", "none"))?;
    Ok((json, bin))
}

/// Decodes standard base64 (padding optional, no whitespace).
pub(super) fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let value = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            _ => return None,
        } as u32)
    };
    let bytes = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= value(c)? << (18 - 6 * k);
        }
        let n = match chunk.len() {
            4 => 3,
            3 => 2,
            2 => 1,
            _ => return None,
        };
        out.extend_from_slice(&acc.to_be_bytes()[1..1 + n]);
    }
    Some(out)
}

/// Encodes standard base64 with padding.
pub(super) fn base64_encode(bytes: &[u8]) -> String {
    const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The document and its buffers. `base` is the folder of a `.gltf` file,
/// for buffers stored beside it (`None`: such a buffer is an error).
/// A document as read: the JSON value, its text, its buffers, and whether
/// it came in a GLB container.
pub(super) type Loaded = (Value, Vec<u8>, Vec<Vec<u8>>, bool);

pub(super) fn load(
    bytes: &[u8],
    base: Option<&Path>,
    limits: &ReadLimits,
) -> Result<Loaded, FormatError> {
    let glb = bytes.starts_with(GLB_MAGIC);
    let (json, bin) = if glb {
        split_glb(bytes)?
    } else {
        (bytes, None)
    };
    let doc: Value = serde_json::from_slice(json).map_err(|e| {
        FormatError::syntax(At::Line(e.line()), "a glTF JSON document", e.to_string())
    })?;
    if !doc.is_object() {
        return Err(bad(DOCUMENT, "a JSON object", "another value"));
    }
    let mut buffers = Vec::new();
    // What the buffers may still take (the file itself was counted).
    let mut remaining = limits.max_bytes.unwrap_or(u64::MAX);
    for (i, b) in array(&doc, "buffers").iter().enumerate() {
        let path = at("buffers", i);
        let length = b.get("byteLength").and_then(Value::as_u64).unwrap_or(0) as usize;
        let data = match b.get("uri").and_then(Value::as_str) {
            None => bin
                .filter(|_| i == 0)
                .map(<[u8]>::to_vec)
                .ok_or_else(|| bad(path, "a uri, or the GLB binary chunk", "neither"))?,
            Some(uri) if uri.starts_with("data:") => {
                let payload = uri.split_once(",").map_or("", |(_, p)| p);
                // Base64 holds 3 bytes in 4 characters.
                if (payload.len() as u64 / 4).saturating_mul(3) > remaining {
                    return Err(over_limit(path, limits));
                }
                base64_decode(payload)
                    .ok_or_else(|| bad(path, "base64 data in its data: uri", "invalid base64"))?
            }
            Some(uri) => {
                let Some(dir) = base else {
                    return Err(FormatError::Unsupported {
                        at: path,
                        what: format!("a buffer in another file ({uri}) without the file's folder"),
                    });
                };
                buffer_file(dir, uri, remaining).map_err(|e| match e {
                    BufferError::Refused(what) => {
                        bad(path, "a buffer file inside the glTF file's folder", what)
                    }
                    BufferError::OverLimit => over_limit(path, limits),
                })?
            }
        };
        remaining = remaining.saturating_sub(data.len() as u64);
        if data.len() < length {
            return Err(bad(
                path,
                format!("{length} bytes"),
                format!("{} bytes", data.len()),
            ));
        }
        buffers.push(data);
    }
    Ok((doc, json.to_vec(), buffers, glb))
}

/// Why a buffer file was not read.
enum BufferError {
    /// Not a plain file inside the folder (what it is instead).
    Refused(String),
    /// Larger than the read's memory limit.
    OverLimit,
}

fn over_limit(at: At, limits: &ReadLimits) -> FormatError {
    bad(
        at,
        "a buffer within the memory limit",
        format!(
            "more than the {} bytes left of it (--max-memory SIZE raises it)",
            limits.max_bytes.unwrap_or(u64::MAX)
        ),
    )
}

/// Decodes the `%XX` escapes of a URI reference (`None` when one is
/// invalid or the result is not UTF-8).
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The bytes of buffer file `uri` of a `.gltf` file in `dir`. External
/// references are data, not paths: only a relative reference to a regular
/// file inside `dir` is followed (no absolute path, no scheme, no `..`,
/// no symbolic link that leads out of it, no device or pipe), and its
/// size, known before reading, must fit in `remaining` bytes.
fn buffer_file(dir: &Path, uri: &str, remaining: u64) -> Result<Vec<u8>, BufferError> {
    use std::path::Component;
    let refused = |what: String| BufferError::Refused(what);
    let decoded =
        percent_decode(uri).ok_or_else(|| refused(format!("{uri:?}, not a valid URI")))?;
    let scheme = decoded
        .split_once(':')
        .is_some_and(|(s, _)| !s.is_empty() && !s.contains(['/', '\\']));
    let relative = Path::new(&decoded);
    let plain = !decoded.is_empty()
        && !scheme
        && !decoded.contains(['\\', '\0'])
        && relative
            .components()
            .all(|c| matches!(c, Component::Normal(_) | Component::CurDir));
    if !plain {
        return Err(refused(format!(
            "{uri:?} (absolute, with a scheme, or leading out of the folder)"
        )));
    }
    let file = dir.join(relative);
    let (Ok(real_dir), Ok(real_file)) = (dir.canonicalize(), file.canonicalize()) else {
        return Err(refused(format!("{uri:?}, which does not exist")));
    };
    if !real_file.starts_with(&real_dir) {
        return Err(refused(format!("{uri:?}, a link out of the folder")));
    }
    let meta = std::fs::metadata(&real_file).map_err(|e| refused(format!("{uri:?}: {e}")))?;
    if !meta.is_file() {
        return Err(refused(format!("{uri:?}, not a regular file")));
    }
    if meta.len() > remaining {
        return Err(BufferError::OverLimit);
    }
    use std::io::Read;
    let mut data = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(&real_file)
        .and_then(|f| f.take(meta.len()).read_to_end(&mut data))
        .map_err(|e| refused(format!("{uri:?}: {e}")))?;
    Ok(data)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips() {
        for n in 0..10 {
            let data: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            assert_eq!(base64_decode(&base64_encode(&data)).unwrap(), data);
        }
        assert_eq!(base64_encode(b"Man"), "TWFu");
        assert_eq!(base64_encode(b"Ma"), "TWE=");
        assert!(base64_decode("T$Fu").is_none());
    }
}
