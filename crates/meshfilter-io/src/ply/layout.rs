//! A PLY file's own bytes kept for writing back: only the x, y, z of each
//! vertex are replaced, so colours, normals and other elements survive. A
//! binary file's coordinates are overwritten in place, in their own type;
//! an ascii file's vertex lines are rewritten with the new x, y, z (in
//! shortest round-trip form) and every other token as it was.

use super::*;

/// Where a binary PLY's fixed-size vertex records and their x, y, z are.
#[derive(Debug, Clone, Copy)]
pub(super) struct VertexBlock {
    pub(super) start: usize,
    pub(super) stride: usize,
    pub(super) offsets: [usize; 3],
    pub(super) types: [Scalar; 3],
    pub(super) big: bool,
}

/// Where an ascii PLY's vertex records are: the lines `[start, end)`, each
/// record `tokens_per_record` scalars with x, y, z at `coords`.
#[derive(Debug, Clone, Copy)]
pub(super) struct AsciiVertices {
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) tokens_per_record: usize,
    pub(super) coords: [usize; 3],
    pub(super) types: [Scalar; 3],
}

/// The vertex records of a [`PlyLayout`], binary or ascii.
#[derive(Debug, Clone, Copy)]
pub(super) enum Records {
    Binary(VertexBlock),
    Ascii(AsciiVertices),
}

/// A PLY file's own bytes, kept so that a filtered mesh can be
/// written back with every other property and element of the file
/// (colours, quality, texture coordinates, edges): only the x, y, z of
/// each vertex are replaced, in the file's own type and encoding (a
/// `float` file stays `float`, an ascii file ascii).
#[derive(Debug, Clone)]
pub struct PlyLayout {
    pub(super) source: Vec<u8>,
    pub(super) records: Records,
    pub(super) vertices: usize,
    pub(super) faces: usize,
    pub(super) has_vertex_normals: bool,
}

impl PlyLayout {
    /// True when `mesh` has the layout's vertex and face counts.
    pub fn fits(&self, mesh: &Mesh) -> bool {
        mesh.vertex_count() == self.vertices && mesh.face_count() == self.faces
    }

    /// The layout with the bytes it was read from.
    pub(crate) fn with_source(self, source: Vec<u8>) -> Self {
        Self { source, ..self }
    }

    /// True when any of x, y, z is stored as a 32-bit `float`.
    pub(crate) fn stores_f32(&self) -> bool {
        match self.records {
            Records::Binary(b) => b.types.contains(&Scalar::F32),
            Records::Ascii(a) => a.types.contains(&Scalar::F32),
        }
    }

    /// True for an ascii file (written back as ascii).
    pub fn is_ascii(&self) -> bool {
        matches!(self.records, Records::Ascii(_))
    }

    /// True when the vertices carry normals (`nx ny nz`): written back as
    /// they are, they no longer match moved vertices.
    pub fn has_vertex_normals(&self) -> bool {
        self.has_vertex_normals
    }
}

/// The file's bytes with each vertex's x, y, z replaced by `mesh`'s
/// positions, in the file's types and byte order.
///
/// # Panics
/// When the layout does not fit the mesh ([`PlyLayout::fits`]).
pub fn write_in_layout(mesh: &Mesh, layout: &PlyLayout) -> Vec<u8> {
    assert!(layout.fits(mesh), "the mesh does not fit the PLY layout");
    match layout.records {
        Records::Binary(b) => write_binary_records(mesh, layout, b),
        Records::Ascii(a) => write_ascii_records(mesh, layout, a),
    }
}

fn write_binary_records(mesh: &Mesh, layout: &PlyLayout, b: VertexBlock) -> Vec<u8> {
    let mut out = layout.source.clone();
    let records = &mut out[b.start..b.start + b.stride * layout.vertices];
    records
        .par_chunks_exact_mut(b.stride.max(1))
        .zip(mesh.positions().par_iter())
        .with_min_len(4096)
        .for_each(|(rec, p)| {
            for (a, v) in p.to_array().into_iter().enumerate() {
                let at = &mut rec[b.offsets[a]..];
                match (b.types[a], b.big) {
                    (Scalar::F32, false) => at[..4].copy_from_slice(&(v as f32).to_le_bytes()),
                    (Scalar::F32, true) => at[..4].copy_from_slice(&(v as f32).to_be_bytes()),
                    (_, false) => at[..8].copy_from_slice(&v.to_le_bytes()),
                    (_, true) => at[..8].copy_from_slice(&v.to_be_bytes()),
                }
            }
        });
    out
}

/// The bytes before and after the vertex lines as they were; each vertex
/// on one line, its tokens separated by one space, x, y, z replaced.
fn write_ascii_records(mesh: &Mesh, layout: &PlyLayout, a: AsciiVertices) -> Vec<u8> {
    let src = &layout.source;
    let old = &src[a.start..a.end];
    let mut out = Vec::with_capacity(src.len() + mesh.vertex_count() * 24);
    out.extend_from_slice(&src[..a.start]);
    let mut tokens = old
        .split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty());
    for p in mesh.positions() {
        let p = p.to_array();
        for k in 0..a.tokens_per_record {
            // The reader checked the count, so every token is there.
            let tok = tokens.next().unwrap_or(b"0");
            if k > 0 {
                out.push(b' ');
            }
            match a.coords.iter().position(|&c| c == k) {
                Some(axis) => write_f64(&mut out, p[axis]),
                None => out.extend_from_slice(tok),
            }
        }
        out.push(b'\n');
    }
    out.extend_from_slice(&src[a.end..]);
    out
}
