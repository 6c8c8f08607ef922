//! Wavefront OBJ: `v` and `f` statements; everything else is skipped.
//!
//! Face corners may be `v`, `v/vt`, `v//vn` or `v/vt/vn`; only the position
//! index is used (texture and normal indices do not change the topology).
//! Negative indices count back from the last vertex read so far. A line
//! ending in `\` continues on the next one (the format's line continuation,
//! written by some exporters for long faces). Faces keep
//! their degree (no triangulation). Written by a hand streaming parser rather
//! than `tobj` because errors must name the line and the reader must be fast.

use crate::error::{show, At, FormatError};
use crate::text::{lines, parse_coordinate, parse_int, tokens, write_point};
use meshfilter::glam::DVec3;
use meshfilter::{Mesh, MeshError};
use std::borrow::Cow;

/// The statements of an OBJ file with their first line's number: lines,
/// with a line that ends in `\` joined to the next (a comment never
/// continues). Only joined statements are copied.
fn statements(bytes: &[u8]) -> impl Iterator<Item = (usize, Cow<'_, [u8]>)> {
    let mut lines = lines(bytes);
    std::iter::from_fn(move || {
        let (n, first) = lines.next()?;
        let continued = |l: &[u8]| l.strip_suffix(b"\\").map(<[u8]>::to_vec);
        let comment = || tokens(first).next().is_some_and(|t| t.starts_with(b"#"));
        let Some(mut joined) = continued(first).filter(|_| !comment()) else {
            return Some((n, Cow::Borrowed(first)));
        };
        for (_, l) in lines.by_ref() {
            joined.push(b' ');
            match l.strip_suffix(b"\\") {
                Some(head) => joined.extend_from_slice(head),
                None => {
                    joined.extend_from_slice(l);
                    break;
                }
            }
        }
        Some((n, Cow::Owned(joined)))
    })
}

/// Parses an OBJ file's bytes into a mesh.
///
/// Shapes: `bytes` is a whole file.
pub fn read(bytes: &[u8]) -> Result<Mesh, FormatError> {
    read_with_layout(bytes).map(|(mesh, _)| mesh)
}

/// An OBJ file's own text, kept when it holds more than `v` and `f`
/// statements (texture coordinates, normals, groups, materials, vertex
/// colours, corner references like `v/vt`), so that a filtered mesh can be
/// written back in it: every `v` statement's coordinates are replaced and
/// every other byte is kept ([`write_in_layout`]).
#[derive(Debug, Clone)]
pub struct ObjLayout {
    source: Vec<u8>,
    /// Byte range of the x, y, z tokens of each `v` statement.
    coordinates: Vec<(usize, usize)>,
    faces: usize,
    has_normals: bool,
}

impl ObjLayout {
    /// The layout with the text it was read from.
    pub(crate) fn with_source(self, source: Vec<u8>) -> Self {
        Self { source, ..self }
    }

    /// True when `mesh` has the layout's vertex and face counts (a mesh
    /// filtered from the file it was read from).
    pub fn fits(&self, mesh: &Mesh) -> bool {
        mesh.vertex_count() == self.coordinates.len() && mesh.face_count() == self.faces
    }

    /// True when the file has vertex normals (`vn`): written back as they
    /// are, they no longer match moved vertices.
    pub fn has_normals(&self) -> bool {
        self.has_normals
    }
}

/// The file's text with every `v` statement's coordinates replaced by
/// `mesh`'s positions (shortest round-trip form), all else byte for byte.
///
/// # Panics
/// When the layout does not fit the mesh ([`ObjLayout::fits`]).
pub fn write_in_layout(mesh: &Mesh, layout: &ObjLayout) -> Vec<u8> {
    assert!(layout.fits(mesh), "the mesh does not fit the OBJ layout");
    let mut out = Vec::with_capacity(layout.source.len() + layout.source.len() / 4);
    let mut at = 0;
    for (p, &(start, end)) in mesh.positions().iter().zip(&layout.coordinates) {
        out.extend_from_slice(&layout.source[at..start]);
        write_point(&mut out, *p);
        out.pop(); // the newline: the rest of the line follows
        at = end;
    }
    out.extend_from_slice(&layout.source[at..]);
    out
}

/// [`read`], and the file's [`ObjLayout`] when it has statements beyond
/// plain `v` and `f` and no `v` statement continued across lines.
///
/// Shapes: `bytes` is a whole file.
pub fn read_with_layout(bytes: &[u8]) -> Result<(Mesh, Option<ObjLayout>), FormatError> {
    let (mesh, layout) = read_layout_without_source(bytes)?;
    Ok((mesh, layout.map(|l| l.with_source(bytes.to_vec()))))
}

/// [`read_with_layout`] with the layout's text left empty, for a caller
/// that owns the file's bytes and moves them in ([`ObjLayout::with_source`]).
pub(crate) fn read_layout_without_source(
    bytes: &[u8],
) -> Result<(Mesh, Option<ObjLayout>), FormatError> {
    let mut coordinates: Vec<(usize, usize)> = Vec::new();
    // Whether there is anything to keep, and whether the layout can keep it.
    let (mut extra, mut keepable, mut has_normals) = (false, true, false);
    let offset_of = |tok: &[u8]| tok.as_ptr() as usize - bytes.as_ptr() as usize;
    let mut positions: Vec<DVec3> = Vec::new();
    let mut offsets: Vec<u32> = vec![0];
    let mut indices: Vec<u32> = Vec::new();
    // Faces that refer to vertices not yet read: checked at the end, with
    // their line, since OBJ allows forward references.
    let mut forward: Vec<(usize, usize, u64)> = Vec::new();
    let mut saw_statement = false;
    for (line_no, line) in statements(bytes) {
        let mut toks = tokens(&line);
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"v" => {
                saw_statement = true;
                let (tx, ty, tz) = (toks.next(), toks.next(), toks.next());
                let x = parse_coordinate(tx, line_no, "an x coordinate")?;
                let y = parse_coordinate(ty, line_no, "a y coordinate")?;
                let z = parse_coordinate(tz, line_no, "a z coordinate")?;
                positions.push(DVec3::new(x, y, z));
                extra |= toks.next().is_some();
                match (&line, tx, tz) {
                    (Cow::Borrowed(_), Some(tx), Some(tz)) => {
                        coordinates.push((offset_of(tx), offset_of(tz) + tz.len()));
                    }
                    _ => keepable = false,
                }
            }
            b"f" => {
                saw_statement = true;
                let face = offsets.len() - 1;
                let start = indices.len();
                let n = positions.len() as i64;
                for tok in toks {
                    // v, v/vt, v//vn or v/vt/vn: only v is used, the
                    // texture and normal references must still be integers.
                    extra |= tok.contains(&b'/');
                    let mut parts = tok.split(|&b| b == b'/');
                    let vtok = parts.next().unwrap_or(tok);
                    let rest: Vec<&[u8]> = parts.collect();
                    let well_formed = rest.len() <= 2
                        && rest.iter().all(|p| p.is_empty() || parse_int(p).is_some())
                        && !(rest.len() == 1 && rest[0].is_empty());
                    let i = parse_int(vtok).filter(|_| well_formed).ok_or_else(|| {
                        FormatError::syntax(
                            At::Line(line_no),
                            "a vertex reference (v, v/vt, v//vn or v/vt/vn)",
                            show(tok),
                        )
                    })?;
                    let idx = if i > 0 {
                        i - 1
                    } else if i < 0 {
                        n + i
                    } else {
                        -1
                    };
                    if idx < 0 {
                        return Err(FormatError::syntax(
                            At::Line(line_no),
                            format!("a vertex index in 1..={n} or -{n}..=-1"),
                            show(tok),
                        ));
                    }
                    if idx >= u32::MAX as i64 {
                        return Err(FormatError::Mesh {
                            at: Some(At::Line(line_no)),
                            source: MeshError::IndexOutOfRange {
                                face,
                                index: i,
                                vertex_count: positions.len(),
                            },
                        });
                    }
                    if idx >= n {
                        forward.push((line_no, face, idx as u64 + 1));
                    }
                    indices.push(idx as u32);
                }
                let corners = &indices[start..];
                check_face(face, corners, At::Line(line_no))?;
                offsets.push(indices.len() as u32);
            }
            _ if kw.starts_with(b"#") => {}
            _ => {
                saw_statement = true;
                extra = true;
                has_normals |= kw == b"vn";
            }
        }
    }
    if !saw_statement || positions.is_empty() {
        return Err(FormatError::syntax(
            At::Line(1),
            "OBJ statements (v, f)",
            if bytes.is_empty() {
                "an empty file".to_string()
            } else if saw_statement {
                "no vertex (v) statement".to_string()
            } else {
                "no statements".to_string()
            },
        ));
    }
    if let Some(&(line, face, index)) = forward.iter().find(|f| f.2 as usize > positions.len()) {
        return Err(FormatError::Mesh {
            at: Some(At::Line(line)),
            source: MeshError::IndexOutOfRange {
                face,
                index: index as i64,
                vertex_count: positions.len(),
            },
        });
    }
    let faces = offsets.len() - 1;
    let mesh = Mesh::new(positions, offsets, indices)
        .map_err(|source| FormatError::Mesh { at: None, source })?;
    let layout = (extra && keepable).then(|| ObjLayout {
        source: Vec::new(),
        coordinates,
        faces,
        has_normals,
    });
    Ok((mesh, layout))
}

/// Checks degree and repeated vertices of a face as it is read (OBJ, OFF,
/// PLY), so the error can name the line or byte.
pub(crate) fn check_face(face: usize, corners: &[u32], at: At) -> Result<(), FormatError> {
    let err = |source| FormatError::Mesh {
        at: Some(at),
        source,
    };
    if corners.len() < 3 {
        return Err(err(MeshError::TooFewVertices {
            face,
            count: corners.len(),
        }));
    }
    for (k, &i) in corners.iter().enumerate() {
        if corners[k + 1..].contains(&i) {
            return Err(err(MeshError::RepeatedVertex { face, vertex: i }));
        }
    }
    Ok(())
}

/// Serialises a mesh as OBJ text, keeping vertex and face order.
pub fn write(mesh: &Mesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(mesh.vertex_count() * 40 + mesh.face_indices().len() * 8);
    out.extend_from_slice(b"# written by meshfilter\n");
    for p in mesh.positions() {
        out.extend_from_slice(b"v ");
        write_point(&mut out, *p);
    }
    let mut buf = itoa_buf();
    for face in mesh.faces() {
        out.push(b'f');
        for &v in face {
            out.push(b' ');
            out.extend_from_slice(fmt_u32(&mut buf, v + 1));
        }
        out.push(b'\n');
    }
    out
}

pub(crate) fn itoa_buf() -> [u8; 10] {
    [0; 10]
}

/// Formats an unsigned integer without allocation.
#[inline]
pub(crate) fn fmt_u32(buf: &mut [u8; 10], mut v: u32) -> &[u8] {
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    &buf[i..]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_forms_and_negative_indices() {
        let src = b"# c\nv 0 0 0\nv 1 0 0\nvt 0 0\nvn 0 0 1\nv 0 1 0\nv 1 1 0\nf 1 2/1 3//1\nf -3/1/1 -1 -2\ng x\nusemtl m\n";
        let m = read(src).unwrap();
        assert_eq!(m.face_count(), 2);
        assert_eq!(m.face(0), &[0, 1, 2]);
        assert_eq!(m.face(1), &[1, 3, 2]);
    }

    #[test]
    fn polygon_kept_and_round_trip() {
        let src = b"v 0.1 0 0\nv 1 0 0\nv 1 1 1e-300\nv 0 1 0\nf 1 2 3 4\n";
        let m = read(src).unwrap();
        assert_eq!(m.face(0).len(), 4);
        let back = read(&write(&m)).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn errors_name_the_line() {
        let e = read(b"v 0 0 0\nv 1 x 0\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 2: expected a y coordinate, found \"x\""
        );
        let e = read(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("line 4: face 0: vertex index 4 is out of range"),
            "{e}"
        );
        let e = read(b"v 0 0 0\nv 1 0 0\nf 1 2\n").unwrap_err();
        assert!(
            e.to_string().contains("line 3: face 0: has 2 vertices"),
            "{e}"
        );
        let e = read(b"v 0 nan 0\n").unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        assert!(read(b"").is_err());
        // Not an OBJ file: unknown statements only.
        assert_eq!(
            read(b"1\n2\nabc\n").unwrap_err().to_string(),
            "line 1: expected OBJ statements (v, f), found no vertex (v) statement"
        );
        for bad in ["1/2/3/4", "1/", "1/x", "1//y"] {
            let src = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nf {bad} 2 3\n");
            let e = read(src.as_bytes()).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("line 4: expected a vertex reference (v, v/vt, v//vn or v/vt/vn), found \"{bad}\"")
            );
        }
    }

    /// `\` at the end of a line continues the statement; errors name the
    /// statement's first line; a comment does not continue.
    #[test]
    fn line_continuation() {
        let text = b"# a comment \\\nv 0 0 \\\n 0\nv 1 0 0\nv 0 1 0\nf 1 \\\n2 \\\n3\nv 0 0\n";
        let e = read(text).err().unwrap().to_string();
        assert_eq!(e, "line 9: expected a z coordinate, found end of line");
        let m = read(&text[..text.len() - 6]).unwrap();
        assert_eq!(m.vertex_count(), 3);
        assert_eq!(m.face(0), &[0, 1, 2]);
    }

    /// A file with more than `v` and `f` keeps its layout: written back
    /// with new positions, every other byte is the input's (vertex colours
    /// after the coordinates included); plain files and files with a
    /// continued `v` statement have none.
    #[test]
    fn layout_keeps_everything_but_the_coordinates() {
        let text = "\u{feff}mtllib a.mtl\ng part\nv 0 0 0 1 0 0\nv 1 0 0\n  v\t0 1 0 # tip\nvt 0.5 0.5\nvn 0 0 1\nusemtl m\nf 1/1/1 2/1/1 3/1/1\n";
        let (mesh, layout) = read_with_layout(text.as_bytes()).unwrap();
        let layout = layout.unwrap();
        assert!(layout.has_normals());
        let moved = mesh
            .with_positions(vec![
                DVec3::new(0.5, -1.0, 2.0),
                DVec3::X,
                DVec3::new(1e-30, 0.25, 3.0),
            ])
            .unwrap();
        let out = String::from_utf8(write_in_layout(&moved, &layout)).unwrap();
        assert_eq!(
            out,
            "\u{feff}mtllib a.mtl\ng part\nv 0.5 -1.0 2.0 1 0 0\nv 1.0 0.0 0.0\n  v\t1e-30 0.25 3.0 # tip\nvt 0.5 0.5\nvn 0 0 1\nusemtl m\nf 1/1/1 2/1/1 3/1/1\n"
        );
        assert_eq!(read(out.as_bytes()).unwrap(), moved);
        let plain = b"v 0 0 0\nv 1 0 0\nv 0 1 0\n# c\nf 1 2 3\n";
        assert!(read_with_layout(plain).unwrap().1.is_none());
        let continued = b"g a\nv 0 0 \\\n0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        assert!(read_with_layout(continued).unwrap().1.is_none());
        assert!(
            read_with_layout(b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n")
                .unwrap()
                .1
                .is_some()
        );
        // A mesh of another size does not fit.
        let bigger = Mesh::from_faces(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            &[[0u32, 1, 2]],
        )
        .unwrap();
        assert!(layout.fits(&moved) && !layout.fits(&bigger));
    }

    /// A UTF-8 byte-order mark before the first statement is skipped.
    #[test]
    fn byte_order_mark_is_skipped() {
        let m = read(b"\xef\xbb\xbfv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        assert_eq!((m.vertex_count(), m.face_count()), (3, 1));
    }
}
