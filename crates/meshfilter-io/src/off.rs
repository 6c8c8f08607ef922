//! Object File Format (OFF): header, counts, vertex lines, polygon face lines.
//!
//! Accepts `OFF` and its colour/normal variants (`COFF`, `NOFF`, `CNOFF`, ...),
//! counts on the header line or the next, `#` comments anywhere, and extra
//! values on vertex and face lines (colours), which are skipped. Binary OFF is
//! reported as unsupported. A ~100-line reader of our own: the format is
//! trivial and the errors must name the line.

use crate::error::{show, At, FormatError};
use crate::obj::{check_face, fmt_u32, itoa_buf};
use crate::text::{lines, parse_coordinate, parse_count, parse_int, tokens, write_point};
use meshfilter::glam::DVec3;
use meshfilter::{Mesh, MeshError};

/// Parses an OFF file's bytes.
///
/// Shapes: `bytes` is a whole file.
pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    // Content lines: comments stripped, blank lines dropped.
    let mut content = lines(bytes).filter_map(|(n, l)| {
        let l = l.split(|&b| b == b'#').next().unwrap_or(l);
        tokens(l).next().is_some().then_some((n, l))
    });
    let Some((hline, header)) = content.next() else {
        let found = if bytes.is_empty() {
            "an empty file"
        } else {
            "no content"
        };
        return Err(FormatError::syntax(At::Line(1), "\"OFF\"", found));
    };
    let mut htoks = tokens(header);
    let magic = htoks.next().unwrap_or(b"");
    if !magic.ends_with(b"OFF") || magic.len() > 8 {
        return Err(FormatError::syntax(At::Line(hline), "\"OFF\"", show(magic)));
    }
    let rest: Vec<&[u8]> = htoks.collect();
    if rest.first() == Some(&&b"BINARY"[..]) {
        return Err(FormatError::Unsupported {
            at: At::Line(hline),
            what: "binary OFF".into(),
        });
    }
    let (cline, counts): (usize, Vec<&[u8]>) = if rest.is_empty() {
        let Some((n, l)) = content.next() else {
            return Err(FormatError::syntax(
                At::Line(hline + 1),
                "vertex and face counts",
                "end of file",
            ));
        };
        (n, tokens(l).collect())
    } else {
        (hline, rest)
    };
    let nv = parse_count(counts.first().copied(), cline, "a vertex count")?;
    let nf = parse_count(counts.get(1).copied(), cline, "a face count")?;
    if nv >= u32::MAX as usize {
        return Err(FormatError::Mesh {
            at: Some(At::Line(cline)),
            source: MeshError::TooLarge {
                what: "vertices",
                count: nv,
                max: u32::MAX as usize - 1,
            },
        });
    }
    let mut positions = Vec::with_capacity(nv.min(1 << 26));
    let mut last_line = cline;
    for k in 0..nv {
        let Some((n, l)) = content.next() else {
            return Err(FormatError::syntax(
                At::Line(last_line + 1),
                format!("vertex {k} (of {nv})"),
                "end of file",
            ));
        };
        last_line = n;
        let mut t = tokens(l);
        let x = parse_coordinate(t.next(), n, "an x coordinate")?;
        let y = parse_coordinate(t.next(), n, "a y coordinate")?;
        let z = parse_coordinate(t.next(), n, "a z coordinate")?;
        positions.push(DVec3::new(x, y, z));
    }
    let mut offsets = Vec::with_capacity(nf.min(1 << 26) + 1);
    offsets.push(0u32);
    let mut indices = Vec::new();
    for f in 0..nf {
        let Some((n, l)) = content.next() else {
            return Err(FormatError::syntax(
                At::Line(last_line + 1),
                format!("face {f} (of {nf})"),
                "end of file",
            ));
        };
        last_line = n;
        let mut t = tokens(l);
        let deg = parse_count(t.next(), n, "a face's vertex count")?;
        let start = indices.len();
        for _ in 0..deg {
            let tok = t.next();
            let i = tok.and_then(parse_int).ok_or_else(|| {
                FormatError::syntax(
                    At::Line(n),
                    format!("{deg} vertex indices"),
                    tok.map_or("end of line".into(), show),
                )
            })?;
            if i < 0 || i as usize >= nv {
                return Err(FormatError::Mesh {
                    at: Some(At::Line(n)),
                    source: MeshError::IndexOutOfRange {
                        face: f,
                        index: i,
                        vertex_count: nv,
                    },
                });
            }
            indices.push(i as u32);
        }
        check_face(f, &indices[start..], At::Line(n))?;
        offsets.push(indices.len() as u32);
    }
    Mesh::new(positions, offsets, indices).map_err(|source| FormatError::Mesh { at: None, source })
}

/// Serialises a mesh as OFF, keeping vertex and face order.
pub fn write(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(mesh.vertex_count() * 40 + mesh.face_indices().len() * 8);
    out.extend_from_slice(
        format!("OFF\n{} {} 0\n", mesh.vertex_count(), mesh.face_count()).as_bytes(),
    );
    for p in mesh.positions() {
        write_point(&mut out, *p);
    }
    let mut buf = itoa_buf();
    for face in mesh.faces() {
        out.extend_from_slice(fmt_u32(&mut buf, face.len() as u32));
        for &v in face {
            out.push(b' ');
            out.extend_from_slice(fmt_u32(&mut buf, v));
        }
        out.push(b'\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_variants_and_round_trips() {
        let src = b"# comment\nCOFF 4 1 0\n0 0 0 255 0 0 255\n1 0 0 1 1 1 1\n1 1 0 1 1 1 1 # c\n\n0 1 0 1 1 1 1\n4 0 1 2 3 200 0 0\n";
        let m = read(src).unwrap();
        assert_eq!(m.face(0), &[0, 1, 2, 3]);
        assert_eq!(read(&write(&m)).unwrap(), m);
    }

    #[test]
    fn errors() {
        let e = |b: &[u8]| read(b).unwrap_err().to_string();
        assert_eq!(e(b""), "line 1: expected \"OFF\", found an empty file");
        assert_eq!(e(b"PLY\n"), "line 1: expected \"OFF\", found \"PLY\"");
        assert!(e(b"OFF\n3 1 0\n0 0 0\n1 0 0\n")
            .contains("line 5: expected vertex 2 (of 3), found end of file"));
        assert!(e(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")
            .contains("line 6: face 0: vertex index 3 is out of range"));
        assert!(e(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n")
            .contains("line 6: face 0: has 2 vertices"));
    }
}
