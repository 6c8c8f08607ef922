//! The mesh the filters run on: the input, or, when it is large and its
//! vertex order has no locality (a scan's), the input renumbered along a
//! Morton curve, exactly as the CLI does ([`Reordering::for_locality`]).
//! So a scan filters as fast from Python as from the command line, and a
//! request resolves to the same plan and the same bits: indices given in
//! the input's numbering go in through [`Renumbered`], and results come
//! back in the input's order.

use crate::InPool;
use meshfilter::glam::DVec3;
use meshfilter::mesh::reorder::Reordering;
use meshfilter::Mesh;
use pyo3::prelude::*;

/// The input mesh and, when it was renumbered, the mesh the work runs on.
pub(crate) struct Renumbered {
    input: Mesh,
    renumbered: Option<(Mesh, Reordering)>,
}

impl Renumbered {
    /// `input`, renumbered when [`Reordering::for_locality`] says so.
    pub(crate) fn new(py: Python<'_>, input: Mesh) -> Self {
        let renumbered = py.detach_in_pool(|| Reordering::for_locality(&input));
        Self { input, renumbered }
    }

    /// The input, in its own numbering.
    pub(crate) fn input(&self) -> &Mesh {
        &self.input
    }

    /// The mesh the work runs on.
    pub(crate) fn mesh(&self) -> &Mesh {
        self.renumbered.as_ref().map_or(&self.input, |(m, _)| m)
    }

    fn order(&self) -> Option<&Reordering> {
        self.renumbered.as_ref().map(|(_, o)| o)
    }

    /// Input vertex `v` as a vertex of [`Renumbered::mesh`]; an index out
    /// of range stays as it is, for the library to name in its error.
    fn vertex(&self, v: usize) -> usize {
        match self.order() {
            Some(o) if v < o.vertex_count() => o.vertex_from_input(v),
            _ => v,
        }
    }

    /// Input vertex indices as indices of [`Renumbered::mesh`] (out of
    /// range ones unchanged).
    pub(crate) fn vertices(&self, ids: Vec<usize>) -> Vec<usize> {
        ids.into_iter().map(|v| self.vertex(v)).collect()
    }

    /// Input face indices as indices of [`Renumbered::mesh`] (out of range
    /// ones unchanged).
    pub(crate) fn faces(&self, ids: Vec<usize>) -> Vec<usize> {
        match self.order() {
            Some(o) => ids
                .into_iter()
                .map(|f| match f < o.face_count() {
                    true => o.face_from_input(f),
                    false => f,
                })
                .collect(),
            None => ids,
        }
    }

    /// Pairs of input vertex indices (crease edges) as pairs of
    /// [`Renumbered::mesh`]'s (out of range ones unchanged).
    pub(crate) fn vertex_pairs(&self, pairs: Vec<[usize; 2]>) -> Vec<[usize; 2]> {
        pairs
            .into_iter()
            .map(|p| p.map(|v| self.vertex(v)))
            .collect()
    }

    /// A per-vertex mask in the input's order (or empty: none given), in
    /// [`Renumbered::mesh`]'s.
    pub(crate) fn vertex_mask(&self, mask: Vec<bool>) -> Vec<bool> {
        match self.order() {
            Some(o) if !mask.is_empty() => o.vertices_from_input(&mask),
            _ => mask,
        }
    }

    /// Per-face values in the input's order, in [`Renumbered::mesh`]'s.
    pub(crate) fn faces_in(&self, values: Vec<DVec3>) -> Vec<DVec3> {
        match self.order() {
            Some(o) => o.faces_from_input(&values),
            None => values,
        }
    }

    /// Per-face values of [`Renumbered::mesh`] in the input's order.
    pub(crate) fn faces_out(&self, values: Vec<DVec3>) -> Vec<DVec3> {
        match self.order() {
            Some(o) => o.faces_to_input(&values),
            None => values,
        }
    }

    /// Positions of [`Renumbered::mesh`] in the input's order.
    pub(crate) fn positions_out(&self, x: Vec<DVec3>) -> Vec<DVec3> {
        match self.order() {
            Some(o) => o.vertices_to_input(&x),
            None => x,
        }
    }
}
