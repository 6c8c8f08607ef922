//! Stanford PLY: ascii, binary little-endian and binary big-endian.
//!
//! Reads the `vertex` element's `x y z` (any numeric type; float and double
//! in practice) and the `face` element's `vertex_indices` (or
//! `vertex_index`) list with any integer count and index types, or the
//! triangle strips of a `tristrips` element (as several classic Stanford
//! scans are stored), read as triangles. Other
//! properties and elements are skipped; per-face `nx ny nz`, when present,
//! are returned as face normals (the form `meshfilter normals` writes).
//! Written by hand rather than with `ply-rs-bw` so that errors carry the
//! line or byte offset and element number, and the binary paths are a
//! straight pass over the buffer.
//!
//! Files: `header.rs` (the header), `ascii.rs` and `binary.rs` (the body),
//! `write.rs` (writing), `layout.rs` (a file's bytes kept for writing
//! back); this file reads a whole file through them.

mod ascii;
mod binary;
mod header;
mod layout;
#[cfg(test)]
mod tests;
mod write;

use crate::error::{show, At, FormatError};
use crate::text::{parse_int, write_f64, write_point};
use ascii::*;
use binary::*;
use header::*;
use layout::*;
pub use layout::{write_in_layout, PlyLayout};
use meshfilter::glam::DVec3;
use meshfilter::{Mesh, MeshError};
use rayon::prelude::*;
pub use write::write;

/// What the reader takes from each property of an element.
#[derive(Clone, Copy, PartialEq)]
enum Role {
    Skip,
    Coord(usize),
    Normal(usize),
    Indices,
    /// The index list of a `tristrips` element: triangle strips, -1
    /// restarting a strip.
    Strip,
}

/// Parsed content: mesh plus optional per-face normals.
pub struct PlyContent {
    /// The mesh.
    pub mesh: Mesh,
    /// Per-face `nx ny nz`, when the file has them.
    pub face_normals: Option<Vec<DVec3>>,
    /// What the file holds beyond positions, faces and face normals
    /// ("vertex red", "face flags", "element edge"), in header order
    /// (kept by `layout`, when there is one and it is used).
    pub skipped: Vec<String>,
    /// The file's own bytes, when it is binary and its vertices carry more
    /// than x, y, z (colours, quality, normals): see [`write_in_layout`].
    pub layout: Option<PlyLayout>,
}

/// Parses a PLY file's bytes.
///
/// Shapes: `bytes` is a whole file.
pub fn read(bytes: &[u8]) -> Result<PlyContent, FormatError> {
    let mut content = read_layout_without_source(bytes)?;
    content.layout = content.layout.map(|l| l.with_source(bytes.to_vec()));
    Ok(content)
}

/// [`read`] with the layout's bytes left empty, for a caller that owns the
/// file's bytes and moves them in ([`PlyLayout::with_source`]).
pub(crate) fn read_layout_without_source(bytes: &[u8]) -> Result<PlyContent, FormatError> {
    read_with_coordinates(bytes, [b"x".as_slice(), b"y", b"z"])
}

/// The vertex normals (`vertex` properties `nx ny nz`) of a PLY file, or
/// `None` when its vertices have none. The file is parsed as for the mesh
/// with `nx ny nz` read in place of `x y z`, so every check and error
/// message is the mesh reader's.
pub fn read_vertex_normals(bytes: &[u8]) -> Result<Option<Vec<DVec3>>, FormatError> {
    let header = parse_header(bytes)?;
    let has = header.elements.iter().any(|e| {
        e.name == b"vertex"
            && [b"nx", b"ny", b"nz"].iter().all(|n| {
                e.props
                    .iter()
                    .any(|p| matches!(p, Property::Scalar(_, name) if name == n))
            })
    });
    if !has {
        return Ok(None);
    }
    let content = read_with_coordinates(bytes, [b"nx".as_slice(), b"ny", b"nz"])?;
    Ok(Some(content.mesh.positions().to_vec()))
}

/// The reader, taking the vertex coordinates from the properties `names`.
fn read_with_coordinates(bytes: &[u8], names: [&[u8]; 3]) -> Result<PlyContent, FormatError> {
    let header = parse_header(bytes)?;
    let vertex_el = header
        .elements
        .iter()
        .position(|e| e.name == b"vertex")
        .ok_or_else(|| {
            FormatError::syntax(At::Line(2), "an element vertex", "none in the header")
        })?;
    // Roles of each element's properties.
    let roles: Vec<Vec<Role>> = header
        .elements
        .iter()
        .map(|e| {
            e.props
                .iter()
                .map(|p| match (e.name.as_slice(), p) {
                    (b"vertex", Property::Scalar(_, n)) => {
                        match names.iter().position(|c| n.as_slice() == *c) {
                            Some(axis) => Role::Coord(axis),
                            None => Role::Skip,
                        }
                    }
                    (b"face", Property::List(_, it, n))
                        if (n == b"vertex_indices" || n == b"vertex_index") && it.is_integer() =>
                    {
                        Role::Indices
                    }
                    (b"tristrips", Property::List(_, it, n))
                        if (n == b"vertex_indices" || n == b"vertex_index") && it.is_integer() =>
                    {
                        Role::Strip
                    }
                    (b"face", Property::Scalar(_, n)) => match n.as_slice() {
                        b"nx" => Role::Normal(0),
                        b"ny" => Role::Normal(1),
                        b"nz" => Role::Normal(2),
                        _ => Role::Skip,
                    },
                    _ => Role::Skip,
                })
                .collect()
        })
        .collect();
    for axis in 0..3 {
        if !roles[vertex_el].contains(&Role::Coord(axis)) {
            return Err(FormatError::syntax(
                At::Line(header.elements[vertex_el].line),
                format!("a vertex property {}", ["x", "y", "z"][axis]),
                "none in the header",
            ));
        }
    }
    let face_el = header.elements.iter().position(|e| e.name == b"face");
    if let Some(f) = face_el {
        if !roles[f].contains(&Role::Indices) {
            return Err(FormatError::syntax(
                At::Line(header.elements[f].line),
                "a face property list vertex_indices with an integer index type",
                "none in the header",
            ));
        }
    }
    let has_normals = face_el.is_some_and(|f| (0..3).all(|a| roles[f].contains(&Role::Normal(a))));

    let face_count = face_el.map_or(0, |f| header.elements[f].count);
    let mut sink = Sink {
        vertex_block: None,
        ascii_vertices: None,
        positions: Vec::with_capacity(header.elements[vertex_el].count.min(1 << 26)),
        offsets: Vec::with_capacity(face_count.min(1 << 26) + 1),
        indices: Vec::with_capacity(3 * face_count.min(1 << 26)),
        normals: Vec::new(),
        want_normals: has_normals,
    };
    sink.offsets.push(0);
    match header.encoding {
        Encoding::Binary { big } => read_binary(bytes, &header, &roles, big, &mut sink)?,
        Encoding::Ascii => read_ascii(bytes, &header, &roles, &mut sink)?,
    }
    let mesh = Mesh::new(sink.positions, sink.offsets, sink.indices)
        .map_err(|source| FormatError::Mesh { at: None, source })?;
    let mut skipped = Vec::new();
    for (e, roles) in header.elements.iter().zip(&roles) {
        let name = String::from_utf8_lossy(&e.name);
        if e.count == 0 {
            continue;
        }
        if e.name != b"vertex" && e.name != b"face" && e.name != b"tristrips" {
            skipped.push(format!("element {name}"));
            continue;
        }
        for (p, role) in e.props.iter().zip(roles) {
            if *role == Role::Skip || (matches!(role, Role::Normal(_)) && !has_normals) {
                skipped.push(format!("{name} {}", String::from_utf8_lossy(p.name())));
            }
        }
    }
    // A file that carries more than floating-point x, y, z and faces can
    // be written back in its own layout.
    let records = match (sink.vertex_block, sink.ascii_vertices) {
        (Some(b), _) if b.types.iter().all(|t| !t.is_integer()) => Some(Records::Binary(b)),
        (_, Some(a)) if a.types.iter().all(|t| !t.is_integer()) => Some(Records::Ascii(a)),
        _ => None,
    };
    let layout = records
        .filter(|_| !skipped.is_empty() && !has_normals)
        .map(|records| PlyLayout {
            source: Vec::new(),
            records,
            vertices: mesh.vertex_count(),
            faces: mesh.face_count(),
            has_vertex_normals: skipped.iter().any(|s| s == "vertex nx"),
        });
    Ok(PlyContent {
        mesh,
        face_normals: has_normals.then_some(sink.normals),
        skipped,
        layout,
    })
}

struct Sink {
    /// Where the vertex records are, when they have a fixed size (binary).
    vertex_block: Option<VertexBlock>,
    /// Where the vertex records are in an ascii file.
    ascii_vertices: Option<AsciiVertices>,
    positions: Vec<DVec3>,
    offsets: Vec<u32>,
    indices: Vec<u32>,
    normals: Vec<DVec3>,
    want_normals: bool,
}

fn element_label(e: &Element, k: usize) -> String {
    format!("{} {k} (of {})", String::from_utf8_lossy(&e.name), e.count)
}

fn finish_face(sink: &mut Sink, face: usize, start: usize, at: At) -> Result<(), FormatError> {
    crate::obj::check_face(face, &sink.indices[start..], at)?;
    if sink.indices.len() > meshfilter::mesh::MAX_CORNERS {
        return Err(FormatError::Mesh {
            at: Some(at),
            source: MeshError::TooLarge {
                what: "face corners",
                count: sink.indices.len(),
                max: meshfilter::mesh::MAX_CORNERS,
            },
        });
    }
    sink.offsets.push(sink.indices.len() as u32);
    Ok(())
}

/// Appends the triangles of a `tristrips` index list: each strip (the list
/// split at -1) `s0 s1 s2 s3 …` gives `(s0 s1 s2)`, `(s2 s1 s3)`,
/// `(s2 s3 s4)`, … — every other triangle reversed, so that all keep the
/// strip's orientation. Triangles with a repeated vertex (the degenerate
/// ones that join strips) are dropped. `at` locates the element's record.
fn push_strips(sink: &mut Sink, list: &[i64], limit: i64, at: At) -> Result<(), FormatError> {
    for strip in list.split(|&i| i == -1) {
        if let Some(&bad) = strip.iter().find(|&&i| i < 0 || i >= limit) {
            return Err(FormatError::Mesh {
                at: Some(at),
                source: MeshError::IndexOutOfRange {
                    face: sink.offsets.len() - 1,
                    index: bad,
                    vertex_count: sink.positions.len(),
                },
            });
        }
        for k in 2..strip.len() {
            let (a, b, c) = if k % 2 == 0 {
                (strip[k - 2], strip[k - 1], strip[k])
            } else {
                (strip[k - 1], strip[k - 2], strip[k])
            };
            if a == b || b == c || a == c {
                continue;
            }
            sink.indices.extend([a as u32, b as u32, c as u32]);
            let face = sink.offsets.len() - 1;
            finish_face(sink, face, sink.indices.len() - 3, at)?;
        }
    }
    Ok(())
}

/// The bound vertex indices of element `ei` must stay below, checked
/// where they are read so that the error names the line or byte: the
/// vertex count when the vertices came first (the usual order), otherwise
/// the 32-bit limit (the mesh validation checks the rest afterwards).
fn index_limit(header: &Header, ei: usize, sink: &Sink) -> i64 {
    if header.elements[..ei].iter().any(|e| e.name == b"vertex") {
        sink.positions.len() as i64
    } else {
        u32::MAX as i64
    }
}

fn check_coord(v: f64, at: At, what: impl Fn() -> String) -> Result<f64, FormatError> {
    if crate::text::in_coordinate_range(v) {
        Ok(v)
    } else if v.is_finite() {
        Err(FormatError::syntax(
            at,
            format!(
                "{} within the supported ±{:e}",
                what(),
                meshfilter::mesh::MAX_COORDINATE
            ),
            format!("{v:e}"),
        ))
    } else {
        Err(FormatError::syntax(
            at,
            format!("a finite {}", what()),
            format!("{v}"),
        ))
    }
}
