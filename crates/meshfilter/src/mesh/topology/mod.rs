//! Mesh topology, computed once: edges, edge classes, stars, dual graph,
//! boundary loops, components and manifoldness reports (docs/DESIGN.md §1).
//!
//! An edge is an unordered vertex pair consecutive in some face; it is
//! *boundary* (1 incident face), *regular* (2) or *singular* (≥ 3). The
//! vertex graph's star `i*` lists the vertices joined to `i` by an edge, in
//! increasing order; the dual graph joins two faces across each regular edge
//! (paper §2, §8). Everything is stored in CSR form with per-entry edge ids so
//! that weights and constraints can be attached to edges.
//!
//! Construction needs no global sort: one parallel scatter hands every
//! vertex the face neighbours of its corners, and each vertex sorts that
//! short list (the stars); edge data gathers (neighbour, face) pairs the
//! same way on first use. Edges
//! are numbered by (lower vertex, higher vertex), so edge `e` of vertex `v`'s
//! upper neighbours is `edge_start[v] + rank`. Boundary loops, components
//! and non-manifold vertices are analyses that filters do not need: they are
//! computed on first use. Non-manifold vertices and inconsistently oriented
//! edges are reported, never a reason to panic.
//!
//! Files: `stars.rs` builds the vertex graph, `edges.rs` the edge data,
//! `analysis.rs` the loops, components and manifoldness reports; this file
//! holds the type, its accessors and the dual graph.

mod analysis;
mod edges;
mod stars;
#[cfg(test)]
mod tests;

use crate::mesh::graph::Csr;
use crate::mesh::Mesh;
use analysis::{components, find_non_manifold_vertices, trace_boundary_loops};
use edges::{EdgeData, FORWARD};
use rayon::prelude::*;
pub(crate) use stars::scrambled;
use stars::{build_stars, corner_faces_of, prefix_sum, split_blocks};
use std::sync::{Arc, OnceLock};

/// Class of an edge by its number of incident faces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum EdgeKind {
    /// Exactly one incident face.
    Boundary,
    /// Exactly two incident faces.
    Regular,
    /// Three or more incident faces (non-manifold).
    Singular,
}

/// The combinatorial structure of a [`Mesh`].
#[derive(Debug, Clone)]
pub struct Topology {
    vertex_count: usize,
    face_count: usize,
    face_offsets: Arc<Vec<u32>>,
    corner_vertices: Arc<Vec<u32>>,
    /// All faces are triangles: the face of corner `c` is `c / 3`.
    triangles: bool,
    corner_faces: OnceLock<Vec<u32>>,
    vertex_corners: OnceLock<Csr>,
    stars: Csr,
    boundary_vertices: Vec<bool>,
    referenced_vertices: usize,
    far_star_entries: usize,
    edge_data: OnceLock<EdgeData>,
    star_edges: OnceLock<Vec<u32>>,
    corner_edges: OnceLock<Vec<u32>>,
    vertex_faces: OnceLock<Csr>,
    dual: OnceLock<(Csr, Vec<u32>)>,
    boundary_loops: OnceLock<(Csr, Vec<bool>)>,
    components: OnceLock<(Vec<u32>, usize)>,
    non_manifold_vertices: OnceLock<Vec<u32>>,
}
/// Marks an unreferenced vertex in [`Topology::vertex_component`].
pub const NO_COMPONENT: u32 = u32::MAX;

/// Star entries joining vertices at least this far apart in index are
/// counted by [`Topology::far_star_entries`]: a measure of how local the
/// vertex order is, which decides whether cache-blocked smoothing pays off.
pub const LOCALITY_SPAN: usize = 2048;

/// Vertices per parallel work block.
const BLOCK: usize = 2048;
impl Topology {
    /// Computes the topology of `mesh`. Never fails: a mesh is valid by
    /// construction, and non-manifold configurations are recorded.
    ///
    /// Only the vertex graph (stars) and boundary vertices are built here;
    /// edge ids, the dual graph and the analyses are built on first use.
    pub fn new(mesh: &Mesh) -> Self {
        let n = mesh.vertex_count();
        let (face_offsets, corner_vertices) = mesh.shared_faces();
        let triangles = face_offsets
            .par_iter()
            .enumerate()
            .all(|(f, &o)| o as usize == 3 * f);
        let (stars, boundary_vertices, far_star_entries) =
            build_stars(n, &face_offsets, &corner_vertices);
        let referenced_vertices = (0..n)
            .into_par_iter()
            .with_min_len(BLOCK)
            .filter(|&v| stars.degree(v) > 0)
            .count();
        Self {
            vertex_count: n,
            face_count: mesh.face_count(),
            face_offsets,
            corner_vertices,
            triangles,
            corner_faces: OnceLock::new(),
            vertex_corners: OnceLock::new(),
            stars,
            boundary_vertices,
            referenced_vertices,
            far_star_entries,
            edge_data: OnceLock::new(),
            star_edges: OnceLock::new(),
            corner_edges: OnceLock::new(),
            vertex_faces: OnceLock::new(),
            dual: OnceLock::new(),
            boundary_loops: OnceLock::new(),
            components: OnceLock::new(),
            non_manifold_vertices: OnceLock::new(),
        }
    }

    /// The corners of every vertex, in increasing order.
    fn vertex_corners(&self) -> &Csr {
        self.vertex_corners
            .get_or_init(|| Csr::group_indices(self.vertex_count, &self.corner_vertices))
    }

    /// Face of corner `c`.
    #[inline]
    fn face_of(&self, c: usize) -> usize {
        if self.triangles {
            c / 3
        } else {
            self.corner_faces()[c] as usize
        }
    }

    /// Face of corner `c` and the corners before and after it in that face.
    #[inline]
    fn corner_neighbours(&self, c: usize) -> (usize, usize, usize) {
        let f = self.face_of(c);
        let (lo, hi) = (
            self.face_offsets[f] as usize,
            self.face_offsets[f + 1] as usize,
        );
        let next = if c + 1 == hi { lo } else { c + 1 };
        let prev = if c == lo { hi - 1 } else { c - 1 };
        (f, prev, next)
    }

    /// Number of vertices of the mesh this topology was built from.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.face_count
    }

    /// Unique edges as `[a, b]` with `a < b`, sorted.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edge_data().edges
    }

    /// Faces incident to each edge.
    pub fn edge_faces(&self) -> &Csr {
        &self.edge_data().edge_faces
    }

    /// Class of edge `e`.
    pub fn edge_kind(&self, e: usize) -> EdgeKind {
        match self.edge_faces().degree(e) {
            1 => EdgeKind::Boundary,
            2 => EdgeKind::Regular,
            _ => EdgeKind::Singular,
        }
    }

    /// Counts of (boundary, regular, singular) edges.
    pub fn edge_kind_counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for e in 0..self.edges().len() {
            match self.edge_kind(e) {
                EdgeKind::Boundary => c.0 += 1,
                EdgeKind::Regular => c.1 += 1,
                EdgeKind::Singular => c.2 += 1,
            }
        }
        c
    }

    /// Edge id of the edge leaving each face corner (aligned with
    /// [`Mesh::face_indices`]): corner `k` of a face runs to corner `k + 1`.
    pub fn corner_edges(&self) -> &[u32] {
        self.corner_edges.get_or_init(|| {
            let indices = &self.corner_vertices;
            (0..indices.len())
                .into_par_iter()
                .with_min_len(8 * BLOCK)
                .map(|c| {
                    let (_, _, next) = self.corner_neighbours(c);
                    self.edge_id(indices[c], indices[next])
                })
                .collect()
        })
    }

    /// Id of the edge `{a, b}`, known to exist: `b`'s rank among `a`'s upper
    /// neighbours (for `a < b`) added to `a`'s first edge id.
    fn edge_id(&self, a: u32, b: u32) -> u32 {
        let (lo, hi) = if a < b {
            (a as usize, b)
        } else {
            (b as usize, a)
        };
        let start = &self.edge_data().edge_start;
        let ids = start[lo]..start[lo + 1];
        let upper = &self.stars.row(lo)[self.stars.degree(lo) - ids.len()..];
        (ids.start + upper.binary_search(&hi).unwrap_or(0)) as u32
    }

    /// The corner vertices of all faces, three per face (face `f` at
    /// `3f..3f + 3`), when all faces are triangles (`None` otherwise): the
    /// fast path of per-face loops.
    pub fn triangle_corners(&self) -> Option<&[u32]> {
        self.triangles.then_some(&self.corner_vertices[..])
    }

    /// The vertex cycle of face `f` (as in the mesh).
    pub fn face_vertices(&self, f: usize) -> &[u32] {
        &self.corner_vertices[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// Face of each corner (aligned with [`Mesh::face_indices`]).
    pub fn corner_faces(&self) -> &[u32] {
        self.corner_faces
            .get_or_init(|| corner_faces_of(&self.face_offsets, self.corner_vertices.len()))
    }

    /// Number of star entries `(i, j)` with `|i − j| ≥` [`LOCALITY_SPAN`]:
    /// near 0 for a mesh whose vertex order is spatially coherent (grids,
    /// most generated and scanned meshes), near `nnz` for a shuffled one.
    pub fn far_star_entries(&self) -> usize {
        self.far_star_entries
    }

    /// The vertex graph: star `i*` of every vertex, sorted.
    pub fn stars(&self) -> &Csr {
        &self.stars
    }

    /// Edge id of every star entry (aligned with `stars().targets()`).
    pub fn star_edges(&self) -> &[u32] {
        self.star_edges.get_or_init(|| {
            let stars = &self.stars;
            let mut out = vec![0u32; stars.nnz()];
            split_blocks(&mut out, stars.offsets())
                .into_par_iter()
                .enumerate()
                .for_each(|(b, slots)| {
                    let base = stars.offsets()[b * BLOCK];
                    for v in b * BLOCK..((b + 1) * BLOCK).min(self.vertex_count) {
                        for k in stars.row_range(v) {
                            slots[k - base] = self.edge_id(v as u32, stars.targets()[k]);
                        }
                    }
                });
            out
        })
    }

    /// Faces incident to each vertex.
    pub fn vertex_faces(&self) -> &Csr {
        self.vertex_faces.get_or_init(|| {
            let vc = self.vertex_corners();
            let faces = vc
                .targets()
                .par_iter()
                .map(|&c| self.face_of(c as usize) as u32)
                .collect();
            Csr::from_parts(vc.offsets().to_vec(), faces)
        })
    }

    /// The dual graph: faces joined across regular edges (paper §8).
    pub fn dual_graph(&self) -> &Csr {
        &self.dual().0
    }

    /// The dual graph when it was built already (nothing is built here).
    pub fn dual_graph_if_built(&self) -> Option<&Csr> {
        self.dual.get().map(|d| &d.0)
    }

    fn dual(&self) -> &(Csr, Vec<u32>) {
        self.dual.get_or_init(|| self.dual_graph_without(|_| false))
    }

    /// Edge id of every dual-graph entry (aligned with `dual_graph().targets()`).
    pub fn dual_edges(&self) -> &[u32] {
        &self.dual().1
    }

    /// The dual graph without the edges for which `cut(e)` is true (creases).
    pub fn dual_graph_without(&self, cut: impl Fn(usize) -> bool + Sync) -> (Csr, Vec<u32>) {
        dual_graph_over(
            &self.face_offsets,
            self.corner_edges(),
            self.corner_faces(),
            self.edge_faces(),
            |e| self.edge_faces().degree(e) == 2 && !cut(e),
        )
    }

    /// Whether each vertex touches a boundary edge.
    pub fn boundary_vertices(&self) -> &[bool] {
        &self.boundary_vertices
    }

    /// Whether each face touches a boundary edge.
    pub fn boundary_faces(&self) -> &[bool] {
        &self.edge_data().boundary_faces
    }

    /// True when the mesh has no boundary edge.
    pub fn is_closed(&self) -> bool {
        !self.boundary_vertices.iter().any(|&b| b)
    }

    /// Boundary loops as vertex cycles (one CSR row per loop), oriented as
    /// the faces run them.
    pub fn boundary_loops(&self) -> &Csr {
        &self.loops().0
    }

    /// Whether each boundary loop closes on itself (false only around
    /// non-manifold boundary vertices).
    pub fn closed_loops(&self) -> &[bool] {
        &self.loops().1
    }

    fn loops(&self) -> &(Csr, Vec<bool>) {
        self.boundary_loops.get_or_init(|| {
            trace_boundary_loops(
                self.edges(),
                self.edge_faces(),
                &self.stars,
                self.star_edges(),
                |e| self.edge_data().edge_flags[e] & FORWARD != 0,
            )
        })
    }

    fn component_labels(&self) -> &(Vec<u32>, usize) {
        self.components
            .get_or_init(|| components(self.vertex_count, self.edges(), self.vertex_faces()))
    }

    /// Connected component of each vertex in the vertex graph, or
    /// [`NO_COMPONENT`] for a vertex no face uses.
    pub fn vertex_component(&self) -> &[u32] {
        &self.component_labels().0
    }

    /// Number of connected components (of vertices used by faces).
    pub fn component_count(&self) -> usize {
        self.component_labels().1
    }

    /// Vertices used by at least one face.
    pub fn referenced_vertex_count(&self) -> usize {
        self.referenced_vertices
    }

    /// Euler characteristic V − E + F, counting only referenced vertices.
    pub fn euler_characteristic(&self) -> i64 {
        self.referenced_vertices as i64 - self.edges().len() as i64 + self.face_count as i64
    }

    /// Vertices whose faces do not form one fan (bow-ties, singular edges).
    pub fn non_manifold_vertices(&self) -> &[u32] {
        self.non_manifold_vertices.get_or_init(|| {
            find_non_manifold_vertices(
                &self.stars,
                self.star_edges(),
                self.edge_faces(),
                self.vertex_faces(),
            )
        })
    }

    /// Regular edges whose two faces run them in the same direction.
    pub fn inconsistently_oriented_edges(&self) -> &[u32] {
        &self.edge_data().inconsistent_edges
    }

    /// Edge id joining `a` and `b`, if any (binary search in the sorted star).
    pub fn find_edge(&self, a: u32, b: u32) -> Option<u32> {
        if a as usize >= self.vertex_count || b as usize >= self.vertex_count {
            return None;
        }
        self.stars.row(a as usize).binary_search(&b).ok()?;
        Some(self.edge_id(a, b))
    }
}

/// The dual graph over the edges `keep` accepts (each with exactly two
/// faces): face `f`'s neighbours in corner order, with the edge crossed.
fn dual_graph_over(
    face_offsets: &[u32],
    corner_edges: &[u32],
    corner_faces: &[u32],
    edge_faces: &Csr,
    keep: impl Fn(usize) -> bool + Sync,
) -> (Csr, Vec<u32>) {
    let face_count = face_offsets.len() - 1;
    let corners = |f: usize| face_offsets[f] as usize..face_offsets[f + 1] as usize;
    let offsets = prefix_sum(
        (0..face_count)
            .into_par_iter()
            .map(|f| {
                corners(f)
                    .filter(|&c| keep(corner_edges[c] as usize))
                    .count()
            })
            .collect::<Vec<_>>()
            .into_iter(),
    );
    let mut targets = vec![0u32; offsets[face_count]];
    let mut crossed = vec![0u32; offsets[face_count]];
    split_blocks(&mut targets, &offsets)
        .into_par_iter()
        .zip(split_blocks(&mut crossed, &offsets))
        .enumerate()
        .for_each(|(b, (t, x))| {
            let mut k = 0;
            for f in b * BLOCK..((b + 1) * BLOCK).min(face_count) {
                for c in corners(f) {
                    let e = corner_edges[c] as usize;
                    if keep(e) {
                        let fs = edge_faces.row(e);
                        t[k] = if fs[0] == corner_faces[c] {
                            fs[1]
                        } else {
                            fs[0]
                        };
                        x[k] = e as u32;
                        k += 1;
                    }
                }
            }
        });
    (Csr::from_parts(offsets, targets), crossed)
}
