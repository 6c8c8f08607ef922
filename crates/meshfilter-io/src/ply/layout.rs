//! A binary PLY's own bytes kept for writing back: only the x, y, z of each
//! vertex are replaced, so colours, normals and other elements survive.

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

/// A binary PLY file's own bytes, kept so that a filtered mesh can be
/// written back with every other property and element of the file
/// (colours, quality, texture coordinates, edges): only the x, y, z of
/// each vertex are replaced, in the file's own type (a `float` file stays
/// `float`).
#[derive(Debug, Clone)]
pub struct PlyLayout {
    pub(super) source: Vec<u8>,
    pub(super) block: VertexBlock,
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
        self.block.types.contains(&Scalar::F32)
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
    let b = layout.block;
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
