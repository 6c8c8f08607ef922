//! A mesh as given and the mesh the filters run on: the input itself, or,
//! when it is large and its vertex order has no locality (a scan's), the
//! input renumbered along a Morton curve ([`Reordering::for_locality`]).
//! Every front end (the CLI's jobs, the Python functions) holds one, so a
//! request resolves to the same plan and the same bits wherever it comes
//! from: indices and per-element values given in the input's numbering go
//! in through it, and results come back in the input's order.

use crate::mesh::reorder::Reordering;
use crate::mesh::Mesh;

/// The input mesh and, when it was renumbered, the mesh the work runs on.
#[derive(Debug, Clone)]
pub struct Renumbered {
    input: Mesh,
    renumbered: Option<(Mesh, Reordering)>,
}

impl Renumbered {
    /// `input`, renumbered when [`Reordering::for_locality`] says so.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{mesh::renumbered::Renumbered, shapes};
    /// let scan = shapes::shuffled(&shapes::torus(600, 300), 7);
    /// let r = Renumbered::for_locality(scan.clone());
    /// assert!(r.order().is_some());
    /// assert_eq!(r.vertices_out(r.mesh().positions().to_vec()), scan.positions());
    /// ```
    pub fn for_locality(input: Mesh) -> Self {
        let renumbered = Reordering::for_locality(&input);
        Self { input, renumbered }
    }

    /// `input` as it is, never renumbered.
    pub fn as_is(input: Mesh) -> Self {
        Self {
            input,
            renumbered: None,
        }
    }

    /// The input, in its own numbering.
    pub fn input(&self) -> &Mesh {
        &self.input
    }

    /// The mesh the work runs on.
    pub fn mesh(&self) -> &Mesh {
        self.renumbered.as_ref().map_or(&self.input, |(m, _)| m)
    }

    /// The renumbering, when there is one.
    pub fn order(&self) -> Option<&Reordering> {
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
    pub fn vertex_ids(&self, ids: Vec<usize>) -> Vec<usize> {
        ids.into_iter().map(|v| self.vertex(v)).collect()
    }

    /// Input face indices as indices of [`Renumbered::mesh`] (out of range
    /// ones unchanged).
    pub fn face_ids(&self, ids: Vec<usize>) -> Vec<usize> {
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
    pub fn vertex_pairs(&self, pairs: Vec<[usize; 2]>) -> Vec<[usize; 2]> {
        pairs
            .into_iter()
            .map(|p| p.map(|v| self.vertex(v)))
            .collect()
    }

    /// Per-vertex values in the input's order (or none: empty), in
    /// [`Renumbered::mesh`]'s.
    pub fn vertices_in<T: Copy + Send + Sync>(&self, values: Vec<T>) -> Vec<T> {
        match self.order() {
            Some(o) if !values.is_empty() => o.vertices_from_input(&values),
            _ => values,
        }
    }

    /// Per-vertex values of [`Renumbered::mesh`] in the input's order.
    pub fn vertices_out<T: Copy + Send + Sync>(&self, values: Vec<T>) -> Vec<T> {
        match self.order() {
            Some(o) => o.vertices_to_input(&values),
            None => values,
        }
    }

    /// Per-face values in the input's order, in [`Renumbered::mesh`]'s.
    pub fn faces_in<T: Copy + Send + Sync>(&self, values: Vec<T>) -> Vec<T> {
        match self.order() {
            Some(o) => o.faces_from_input(&values),
            None => values,
        }
    }

    /// Per-face values of [`Renumbered::mesh`] in the input's order.
    pub fn faces_out<T: Copy + Send + Sync>(&self, values: Vec<T>) -> Vec<T> {
        match self.order() {
            Some(o) => o.faces_to_input(&values),
            None => values,
        }
    }
}
