//! STL, ascii and binary. Triangles only, as the format is.
//!
//! STL stores every triangle with its own three corners, so the reader merges
//! corners with exactly the same coordinates (bit pattern, with −0 = +0) into
//! one vertex, in order of first appearance. A triangle that collapses after
//! merging (two identical corners) cannot be a face and is dropped, with a
//! warning. Binary STL stores `f32`: coordinates written to binary STL are
//! rounded to `f32` (ascii STL keeps full `f64` precision). Polygons are
//! written as triangle fans.

use crate::error::{show, At, FormatError};
use crate::text::{lines, parse_coordinate, tokens, write_f64};
use meshfilter::glam::DVec3;
use meshfilter::mesh::geometry::face_normal;
use meshfilter::Mesh;
use std::collections::HashMap;

/// Parsed STL: the merged mesh and how many collapsed triangles were dropped.
pub struct StlContent {
    /// The mesh.
    pub mesh: Mesh,
    /// Number of triangles dropped because two of their corners coincide.
    pub dropped_triangles: usize,
}

struct Merger {
    map: HashMap<[u64; 3], u32>,
    positions: Vec<DVec3>,
    offsets: Vec<u32>,
    indices: Vec<u32>,
    dropped: usize,
}

impl Merger {
    fn new(capacity: usize) -> Self {
        Self {
            map: HashMap::with_capacity(capacity / 2),
            positions: Vec::with_capacity(capacity / 2),
            offsets: vec![0],
            indices: Vec::with_capacity(capacity * 3),
            dropped: 0,
        }
    }

    fn vertex(&mut self, p: DVec3) -> u32 {
        let p = p + DVec3::ZERO; // −0 → +0
        let key = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let next = self.positions.len() as u32;
        *self.map.entry(key).or_insert_with(|| {
            self.positions.push(p);
            next
        })
    }

    fn triangle(&mut self, c: [DVec3; 3]) {
        let t = c.map(|p| self.vertex(p));
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            self.dropped += 1;
            return;
        }
        self.indices.extend_from_slice(&t);
        self.offsets.push(self.indices.len() as u32);
    }

    fn finish(self) -> Result<StlContent, FormatError> {
        let dropped = self.dropped;
        let mesh = Mesh::new(self.positions, self.offsets, self.indices)
            .map_err(|source| FormatError::Mesh { at: None, source })?;
        Ok(StlContent {
            mesh,
            dropped_triangles: dropped,
        })
    }
}

/// An ascii STL keyword, matched without regard to case (some exporters
/// write `FACET NORMAL`, `SOLID`).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Keyword {
    Solid,
    Facet,
    Outer,
    Vertex,
    EndLoop,
    EndFacet,
    EndSolid,
}

impl Keyword {
    fn of(token: &[u8]) -> Option<Self> {
        const ALL: [(&[u8], Keyword); 7] = [
            (b"vertex", Keyword::Vertex),
            (b"facet", Keyword::Facet),
            (b"outer", Keyword::Outer),
            (b"endloop", Keyword::EndLoop),
            (b"endfacet", Keyword::EndFacet),
            (b"solid", Keyword::Solid),
            (b"endsolid", Keyword::EndSolid),
        ];
        ALL.iter()
            .find(|(name, _)| token.eq_ignore_ascii_case(name))
            .map(|&(_, k)| k)
    }
}

fn looks_ascii(bytes: &[u8]) -> bool {
    // Leading blank lines or indentation are allowed before `solid`.
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let body = &bytes[start..];
    if tokens(&body[..body.len().min(256)])
        .next()
        .and_then(Keyword::of)
        != Some(Keyword::Solid)
    {
        return false;
    }
    // Some binary files start their 80-byte header with "solid" too: an
    // ascii file has "facet" or "endsolid" as its next keyword.
    let after_first_line = body
        .iter()
        .position(|&b| b == b'\n')
        .map_or(&[][..], |p| &body[p + 1..]);
    let next = tokens(&after_first_line[..after_first_line.len().min(200)])
        .next()
        .and_then(Keyword::of);
    matches!(next, Some(Keyword::Facet) | Some(Keyword::EndSolid))
        || (bytes.len() < 84
            || 84 + 50 * u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as u64
                != bytes.len() as u64)
}

/// Parses an STL file's bytes (ascii or binary, detected).
///
/// Shapes: `bytes` is a whole file.
pub fn read(bytes: &[u8]) -> Result<StlContent, FormatError> {
    if bytes.is_empty() {
        return Err(FormatError::syntax(
            At::Byte(0),
            "an STL header",
            "an empty file",
        ));
    }
    if looks_ascii(bytes) {
        read_ascii(bytes)
    } else {
        read_binary(bytes)
    }
}

fn read_binary(bytes: &[u8]) -> Result<StlContent, FormatError> {
    if bytes.len() < 84 {
        return Err(FormatError::syntax(
            At::Byte(bytes.len() as u64),
            "an 84-byte binary STL header",
            format!("end of file after {} bytes", bytes.len()),
        ));
    }
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    let need = 84 + 50 * n as u64;
    if (bytes.len() as u64) < need {
        let complete = (bytes.len() - 84) / 50;
        return Err(FormatError::syntax(
            At::Byte((84 + 50 * complete) as u64),
            format!("50 bytes of triangle {complete} (of {n})"),
            "end of file",
        ));
    }
    let mut m = Merger::new(n);
    for t in 0..n {
        let rec = &bytes[84 + 50 * t..84 + 50 * (t + 1)];
        let mut c = [DVec3::ZERO; 3];
        for (k, corner) in c.iter_mut().enumerate() {
            let mut v = [0.0; 3];
            for (a, slot) in v.iter_mut().enumerate() {
                let off = 12 + 12 * k + 4 * a;
                let x = f32::from_le_bytes(rec[off..off + 4].try_into().unwrap()) as f64;
                if !x.is_finite() {
                    return Err(FormatError::syntax(
                        At::Byte((84 + 50 * t + off) as u64),
                        format!("a finite coordinate of triangle {t}"),
                        format!("{x}"),
                    ));
                }
                *slot = x;
            }
            *corner = DVec3::from_array(v);
        }
        m.triangle(c);
    }
    m.finish()
}

fn read_ascii(bytes: &[u8]) -> Result<StlContent, FormatError> {
    let mut m = Merger::new(bytes.len() / 200);
    let mut corners: Vec<DVec3> = Vec::with_capacity(3);
    let mut in_facet = None;
    let mut last = 1;
    for (n, l) in lines(bytes) {
        last = n;
        let mut t = tokens(l);
        let Some(first) = t.next() else { continue };
        match Keyword::of(first) {
            Some(Keyword::Vertex) => {
                if in_facet.is_none() {
                    return Err(FormatError::syntax(At::Line(n), "\"facet\"", "\"vertex\""));
                }
                let x = parse_coordinate(t.next(), n, "an x coordinate")?;
                let y = parse_coordinate(t.next(), n, "a y coordinate")?;
                let z = parse_coordinate(t.next(), n, "a z coordinate")?;
                corners.push(DVec3::new(x, y, z));
            }
            Some(Keyword::Facet) => in_facet = Some(n),
            Some(Keyword::EndFacet) => {
                if corners.len() != 3 {
                    return Err(FormatError::syntax(
                        At::Line(n),
                        "3 vertices in the facet",
                        format!("{}", corners.len()),
                    ));
                }
                m.triangle([corners[0], corners[1], corners[2]]);
                corners.clear();
                in_facet = None;
            }
            Some(Keyword::Solid | Keyword::Outer | Keyword::EndLoop | Keyword::EndSolid) => {}
            None => {
                return Err(FormatError::syntax(
                    At::Line(n),
                    "an STL keyword",
                    show(first),
                ))
            }
        }
    }
    if let Some(n) = in_facet {
        return Err(FormatError::syntax(
            At::Line(last),
            format!("endfacet for the facet of line {n}"),
            "end of file",
        ));
    }
    m.finish()
}

fn triangles(mesh: &Mesh) -> impl Iterator<Item = [u32; 3]> + '_ {
    mesh.faces()
        .flat_map(|f| (1..f.len() - 1).map(move |k| [f[0], f[k], f[k + 1]]))
}

/// Serialises a mesh as STL (binary with `f32` coordinates, or ascii with
/// full precision); polygons become triangle fans.
pub fn write(mesh: &Mesh, binary: bool) -> Vec<u8> {
    let p = mesh.positions();
    let count = triangles(mesh).count();
    if binary {
        let mut out = Vec::with_capacity(84 + 50 * count);
        let mut header = [b' '; 80];
        header[..22].copy_from_slice(b"binary STL, meshfilter");
        out.extend_from_slice(&header);
        out.extend_from_slice(&(count as u32).to_le_bytes());
        for t in triangles(mesh) {
            let n = face_normal(p, &t);
            for v in std::iter::once(n).chain(t.iter().map(|&i| p[i as usize])) {
                for c in v.to_array() {
                    out.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            out.extend_from_slice(&[0, 0]);
        }
        out
    } else {
        let mut out = Vec::with_capacity(count * 200);
        out.extend_from_slice(b"solid meshfilter\n");
        for t in triangles(mesh) {
            let n = face_normal(p, &t);
            let vec3 = |out: &mut Vec<u8>, prefix: &[u8], v: DVec3| {
                out.extend_from_slice(prefix);
                for c in v.to_array() {
                    out.push(b' ');
                    write_f64(out, c);
                }
                out.push(b'\n');
            };
            vec3(&mut out, b"facet normal", n);
            out.extend_from_slice(b"outer loop\n");
            for &i in &t {
                vec3(&mut out, b"vertex", p[i as usize]);
            }
            out.extend_from_slice(b"endloop\nendfacet\n");
        }
        out.extend_from_slice(b"endsolid meshfilter\n");
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh::from_faces(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(0.0, 0.0, 0.5)],
            &[[0u32, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn round_trip_merges_vertices() {
        for binary in [true, false] {
            let back = read(&write(&tetra(), binary)).unwrap();
            assert_eq!(back.mesh, tetra());
            assert_eq!(back.dropped_triangles, 0);
        }
    }

    /// Indentation before `solid` and upper-case keywords (old exporters)
    /// still read as ascii.
    #[test]
    fn indented_upper_case_ascii() {
        let text = "\n  SOLID part\n FACET NORMAL 0 0 1\n OUTER LOOP\n VERTEX 0 0 0\n VERTEX 1 0 0\n VERTEX 0 1 0\n ENDLOOP\n ENDFACET\nENDSOLID part\n";
        let back = read(text.as_bytes()).unwrap();
        assert_eq!(back.mesh.vertex_count(), 3);
        assert_eq!(back.mesh.face_count(), 1);
    }

    #[test]
    fn truncated_binary() {
        let mut b = write(&tetra(), true);
        b.truncate(b.len() - 10);
        let e = read(&b).err().unwrap().to_string();
        assert_eq!(
            e,
            "byte 234: expected 50 bytes of triangle 3 (of 4), found end of file"
        );
    }
}
