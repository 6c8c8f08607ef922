//! Gzip-compressed mesh files (`.gz`, read and written through flate2),
//! and the limits of what one read may hold in memory ([`ReadLimits`]):
//! a decompression bomb is refused by the memory limit, not by guessing
//! from the compression ratio, so what the writer produces (a repetitive
//! mesh compresses several hundred times) always reads back when it fits.

use std::path::Path;

/// True when `path` names a gzip-compressed file (`.gz`, any case): read
/// and written through gzip by [`read_mesh`](crate::read_mesh) and [`write_mesh`](crate::write_mesh).
pub fn is_gzip(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gz"))
}

/// Largest ratio of decompressed to compressed size accepted when a read
/// has no memory limit ([`ReadLimits::max_bytes`] `None`): meshes compress
/// 2–10×, so a larger ratio from an unknown source is taken for a
/// decompression bomb. With a memory limit, the limit alone decides: what
/// [`gzip`] wrote (a mesh of repeated lines compresses several hundred
/// times) reads back whenever it fits.
pub const MAX_GZIP_RATIO: u64 = 100;

/// The decompressed size always accepted without a memory limit, whatever
/// the ratio.
const GZIP_FLOOR: u64 = 256 << 20;

/// What one read may hold in memory.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadLimits {
    /// The most bytes the file, its decompressed content and the files it
    /// refers to (glTF buffers) may take together; `None`: no limit but
    /// the gzip ratio rule of [`MAX_GZIP_RATIO`].
    pub max_bytes: Option<u64>,
}

impl ReadLimits {
    /// A read holding at most `max_bytes`.
    pub fn with_max_bytes(max_bytes: u64) -> Self {
        Self {
            max_bytes: Some(max_bytes),
        }
    }
}

/// Decompresses a whole gzip file (concatenated members included).
///
/// # Errors
/// A message for corrupt data or a ratio beyond [`MAX_GZIP_RATIO`].
pub fn gunzip(compressed: &[u8]) -> Result<Vec<u8>, String> {
    gunzip_within(compressed, &ReadLimits::default())
}

/// [`gunzip`] within `limits`: the decompressed size at most
/// [`ReadLimits::max_bytes`] when given, else at most [`MAX_GZIP_RATIO`]
/// times the compressed size (or 256 MiB).
///
/// # Errors
/// A message for corrupt data or a size beyond the limit.
pub fn gunzip_within(compressed: &[u8], limits: &ReadLimits) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let limit = match limits.max_bytes {
        Some(max) => max,
        None => (compressed.len() as u64)
            .saturating_mul(MAX_GZIP_RATIO)
            .max(GZIP_FLOOR),
    };
    let mut out = Vec::with_capacity(compressed.len().saturating_mul(4));
    let mut reader = flate2::read::MultiGzDecoder::new(compressed).take(limit.saturating_add(1));
    reader
        .read_to_end(&mut out)
        .map_err(|e| format!("not valid gzip data: {e}"))?;
    if out.len() as u64 > limit {
        return Err(match limits.max_bytes {
            Some(max) => format!(
                "decompresses to more than the memory limit of {max} bytes (--max-memory SIZE raises it)"
            ),
            None => format!(
                "decompresses to more than {MAX_GZIP_RATIO} times its size (a decompression bomb?)"
            ),
        });
    }
    Ok(out)
}

/// Compresses bytes as one gzip member (level 6, gzip's default).
pub fn gzip(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut enc = flate2::write::GzEncoder::new(
        Vec::with_capacity(bytes.len() / 3),
        flate2::Compression::new(6),
    );
    // Writing to a Vec cannot fail.
    enc.write_all(bytes).expect("gzip into memory");
    enc.finish().expect("gzip into memory")
}
