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

use crate::graph::{atomic_view, counts_to_cursors, counts_to_cursors_with_spare, Csr};
use crate::mesh::Mesh;
use rayon::prelude::*;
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

/// Everything indexed by edge id, built together on first use.
#[derive(Debug, Clone)]
struct EdgeData {
    edges: Vec<[u32; 2]>,
    edge_faces: Csr,
    /// Per edge: bit 0 = its first face runs it from lower to higher vertex,
    /// bit 1 = a regular edge whose two faces run it the same way.
    edge_flags: Vec<u8>,
    /// First edge id of each vertex's upper neighbours (length V + 1).
    edge_start: Vec<usize>,
    boundary_faces: Vec<bool>,
    inconsistent_edges: Vec<u32>,
}

/// Marks an unreferenced vertex in [`Topology::vertex_component`].
pub const NO_COMPONENT: u32 = u32::MAX;

/// Star entries joining vertices at least this far apart in index are
/// counted by [`Topology::far_star_entries`]: a measure of how local the
/// vertex order is, which decides whether cache-blocked smoothing pays off.
pub const LOCALITY_SPAN: usize = 2048;

/// Vertices per parallel work block.
const BLOCK: usize = 2048;

const FORWARD: u8 = 1;
const INCONSISTENT: u8 = 2;

/// One (neighbour, face) incidence seen from a vertex, `forward` when the
/// face runs from the vertex to the neighbour.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Incidence {
    neighbour: u32,
    face: u32,
    forward: bool,
}

/// Runs of equal neighbour in a sorted incidence list: one run per edge at
/// the vertex, as long as the edge's face count.
fn runs(buf: &[Incidence]) -> impl Iterator<Item = &[Incidence]> {
    buf.chunk_by(|a, b| a.neighbour == b.neighbour)
}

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

    /// The incidences of vertex `v` — (neighbour, face, direction) for both
    /// face neighbours of each of its corners — sorted.
    fn gather(&self, v: usize, buf: &mut Vec<Incidence>) {
        let indices = &self.corner_vertices;
        buf.clear();
        for &c in self.vertex_corners().row(v) {
            let (f, prev, next) = self.corner_neighbours(c as usize);
            let face = f as u32;
            buf.push(Incidence {
                neighbour: indices[next],
                face,
                forward: true,
            });
            buf.push(Incidence {
                neighbour: indices[prev],
                face,
                forward: false,
            });
        }
        buf.sort_unstable();
    }

    /// Edge ids, edge faces and orientation flags. Edges are numbered by
    /// (lower vertex, higher vertex): vertex `v`'s upper neighbours own ids
    /// `edge_start[v]..edge_start[v + 1]`, so no global sort is needed.
    fn edge_data(&self) -> &EdgeData {
        self.edge_data.get_or_init(|| {
            let n = self.vertex_count;
            let stars = &self.stars;
            let upper = |v: usize| {
                let row = stars.row(v);
                row.len() - row.partition_point(|&j| (j as usize) < v)
            };
            let upper_incidences: Vec<usize> = (0..n)
                .into_par_iter()
                .with_min_len(BLOCK)
                .map_init(Vec::new, |buf, v| {
                    self.gather(v, buf);
                    buf.iter().filter(|i| i.neighbour as usize > v).count()
                })
                .collect();
            let edge_start = prefix_sum((0..n).map(upper));
            let incidence_start = prefix_sum(upper_incidences.into_iter());
            let edge_count = edge_start[n];
            let mut edges = vec![[0u32; 2]; edge_count];
            let mut edge_flags = vec![0u8; edge_count];
            let mut face_offsets = vec![0usize; edge_count + 1];
            let mut face_list = vec![0u32; incidence_start[n]];
            face_offsets[edge_count] = incidence_start[n];
            split_blocks(&mut edges, &edge_start)
                .into_par_iter()
                .zip(split_blocks(&mut edge_flags, &edge_start))
                .zip(split_blocks(&mut face_offsets[..edge_count], &edge_start))
                .zip(split_blocks(&mut face_list, &incidence_start))
                .enumerate()
                .for_each(|(b, (((edge, flag), efo), efl))| {
                    let mut buf = Vec::new();
                    let (mut ke, mut kf) = (0, 0);
                    for v in b * BLOCK..((b + 1) * BLOCK).min(n) {
                        self.gather(v, &mut buf);
                        for run in runs(&buf).filter(|r| r[0].neighbour as usize > v) {
                            edge[ke] = [v as u32, run[0].neighbour];
                            efo[ke] = incidence_start[b * BLOCK] + kf;
                            let mut fl = if run[0].forward { FORWARD } else { 0 };
                            if run.len() == 2 && run[0].forward == run[1].forward {
                                fl |= INCONSISTENT;
                            }
                            flag[ke] = fl;
                            for inc in run {
                                efl[kf] = inc.face;
                                kf += 1;
                            }
                            ke += 1;
                        }
                    }
                });
            let edge_faces = Csr::from_parts(face_offsets, face_list);
            let mut boundary_faces = vec![false; self.face_count];
            for e in 0..edge_count {
                if edge_faces.degree(e) == 1 {
                    boundary_faces[edge_faces.row(e)[0] as usize] = true;
                }
            }
            let inconsistent_edges = (0..edge_count as u32)
                .into_par_iter()
                .filter(|&e| edge_flags[e as usize] & INCONSISTENT != 0)
                .collect();
            EdgeData {
                edges,
                edge_faces,
                edge_flags,
                edge_start,
                boundary_faces,
                inconsistent_edges,
            }
        })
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

/// Stars (sorted, unique neighbours), boundary flags and the number of far
/// star entries of every vertex.
///
/// Meshes whose edges are manifold and consistently oriented (every
/// directed face edge unique; the usual case) take
/// [`stars_from_next_vertices`], which scatters one entry per corner;
/// [`stars_from_face_neighbours`] handles any mesh with two. Both give the
/// same result (tested), and the first gives up (`None`) as soon as it
/// meets a configuration it does not handle.
fn build_stars(n: usize, face_offsets: &[u32], corners: &[u32]) -> (Csr, Vec<bool>, usize) {
    // Guaranteed by `Mesh::new`: entry indices fit in u32.
    debug_assert!(corners.len() <= crate::mesh::MAX_CORNERS);
    let chunks = CornerChunks::new(n, face_offsets, corners);
    if scrambled(face_offsets, corners) {
        return stars_from_face_neighbours(&chunks);
    }
    stars_from_next_vertices(&chunks).unwrap_or_else(|| stars_from_face_neighbours(&chunks))
}

/// True when a sample of faces says the vertex order has no locality:
/// more than a quarter of 4096 faces spread over more than 2¹⁶ indices.
/// The reverse check of [`stars_from_next_vertices`] reads the row of
/// every neighbour; in such an order each read misses the cache and that
/// path is slower than the general one (1.6× on a shuffled 10⁶-vertex
/// torus), which reads rows only in order.
pub(crate) fn scrambled(face_offsets: &[u32], corners: &[u32]) -> bool {
    const SAMPLES: usize = 4096;
    const SPAN: u32 = 1 << 16;
    let faces = face_offsets.len() - 1;
    let step = faces.div_ceil(SAMPLES).max(1);
    let (mut sampled, mut far) = (0usize, 0usize);
    for f in (0..faces).step_by(step) {
        let face = &corners[face_offsets[f] as usize..face_offsets[f + 1] as usize];
        let (lo, hi) = face
            .iter()
            .fold((u32::MAX, 0), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        sampled += 1;
        far += usize::from(hi.saturating_sub(lo) > SPAN);
    }
    4 * far > sampled
}

/// The faces split into one chunk per thread with about equal corner
/// counts: the input of a parallel counting sort of the corners by vertex.
struct CornerChunks<'a> {
    n: usize,
    face_offsets: &'a [u32],
    corners: &'a [u32],
    bounds: Vec<usize>,
}

impl<'a> CornerChunks<'a> {
    fn new(n: usize, face_offsets: &'a [u32], corners: &'a [u32]) -> Self {
        let faces = face_offsets.len() - 1;
        let chunks = if corners.len() < 1 << 16 {
            1
        } else {
            rayon::current_num_threads().clamp(1, 16)
        };
        let bounds = (0..=chunks)
            .map(|c| {
                let target = corners.len() * c / chunks;
                face_offsets
                    .partition_point(|&o| (o as usize) < target)
                    .min(faces)
            })
            .collect();
        Self {
            n,
            face_offsets,
            corners,
            bounds,
        }
    }

    /// Corners per vertex in each chunk.
    fn counts(&self) -> Vec<Vec<u32>> {
        (0..self.bounds.len() - 1)
            .into_par_iter()
            .map(|c| {
                let mut count = vec![0u32; self.n];
                let lo = self.face_offsets[self.bounds[c]] as usize;
                let hi = self.face_offsets[self.bounds[c + 1]] as usize;
                for &v in &self.corners[lo..hi] {
                    count[v as usize] += 1;
                }
                count
            })
            .collect()
    }

    /// Calls `visit(v, next, prev)` for every corner of chunk `c` in face
    /// order: `v` the corner's vertex, `next` and `prev` its neighbours in
    /// the face.
    #[inline]
    fn for_each_corner(&self, c: usize, mut visit: impl FnMut(u32, u32, u32)) {
        for f in self.bounds[c]..self.bounds[c + 1] {
            let face =
                &self.corners[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize];
            let m = face.len();
            for (k, &v) in face.iter().enumerate() {
                let next = face[if k + 1 == m { 0 } else { k + 1 }];
                let prev = face[if k == 0 { m - 1 } else { k - 1 }];
                visit(v, next, prev);
            }
        }
    }

    /// Scatters `per_corner` values of every corner into its vertex's row
    /// of `entries` (rows laid out by `cursors`), in parallel by chunk.
    fn scatter<const K: usize>(
        &self,
        cursors: &mut [Vec<u32>],
        entries: &mut [u32],
        values: impl Fn(u32, u32) -> [u32; K] + Sync,
    ) {
        use std::sync::atomic::Ordering::Relaxed;
        let slots = atomic_view(entries);
        cursors.par_iter_mut().enumerate().for_each(|(c, cursor)| {
            self.for_each_corner(c, |v, next, prev| {
                let slot = &mut cursor[v as usize];
                for (k, value) in values(next, prev).into_iter().enumerate() {
                    slots[*slot as usize + k].store(value, Relaxed);
                }
                *slot += K as u32;
            });
        });
    }
}

/// Marks an unused spare slot of [`stars_from_next_vertices`].
const NO_VERTEX: u32 = u32::MAX;

/// Stars of a mesh whose every directed face edge `u → j` is unique:
/// `u`'s star is then its corners' next vertices, plus, across a boundary
/// edge `j → u` without a reverse, the vertex `j`. Rows get one entry per
/// corner and one spare slot (about 7 per vertex instead of 12): every
/// entry is checked for its reverse, and a missing one goes into the spare
/// slot of its end. `None` (the caller takes the general path) when a
/// vertex needs two spare slots (boundary loops touching at a vertex) or a
/// row has a repeated entry (a singular or inconsistently oriented edge).
fn stars_from_next_vertices(chunks: &CornerChunks) -> Option<(Csr, Vec<bool>, usize)> {
    use std::sync::atomic::Ordering::Relaxed;
    let n = chunks.n;
    let mut cursors = chunks.counts();
    let mut row_offsets = counts_to_cursors_with_spare(&mut cursors, n, 1, 1);
    let mut entries = vec![0u32; row_offsets[n]];
    split_blocks(&mut entries, &row_offsets)
        .into_par_iter()
        .enumerate()
        .for_each(|(b, rows)| {
            let base = row_offsets[b * BLOCK];
            for v in b * BLOCK..((b + 1) * BLOCK).min(n) {
                rows[row_offsets[v + 1] - base - 1] = NO_VERTEX;
            }
        });
    chunks.scatter(&mut cursors, &mut entries, |next, _| [next]);

    // Every edge u → j needs j → u; a missing one makes u a boundary
    // vertex and goes into j's spare slot. (Repeated edges are found when
    // the rows are sorted: checking here costs a fifth of the build.)
    let mut leaves_boundary = vec![false; n];
    let complete = {
        let slots = atomic_view(&mut entries);
        let own = |v: usize| row_offsets[v]..row_offsets[v + 1] - 1;
        leaves_boundary
            .par_chunks_mut(BLOCK)
            .enumerate()
            .all(|(b, flags)| {
                for (k, u) in (b * BLOCK..((b + 1) * BLOCK).min(n)).enumerate() {
                    for s in own(u) {
                        let j = slots[s].load(Relaxed) as usize;
                        // Branch-free: where u sits in j's row varies from
                        // row to row in real meshes.
                        let back = own(j).fold(false, |found, t| {
                            found | (slots[t].load(Relaxed) == u as u32)
                        });
                        if !back {
                            flags[k] = true;
                            let spare = &slots[row_offsets[j + 1] - 1];
                            if spare
                                .compare_exchange(NO_VERTEX, u as u32, Relaxed, Relaxed)
                                .is_err()
                            {
                                return false;
                            }
                        }
                    }
                }
                true
            })
    };
    if !complete {
        return None;
    }

    // Sort every row (its entries and a used spare), refuse repeats, and
    // compact each block's stars to the start of the block's slice.
    let blocks = n.div_ceil(BLOCK);
    let block_starts: Vec<usize> = (0..blocks).map(|b| row_offsets[b * BLOCK]).collect();
    // A vertex is on the boundary when an edge leaves it or enters it
    // without a reverse: `leaves_boundary` becomes the boundary flags.
    let mut boundary = leaves_boundary;
    let degree = &mut cursors[0];
    let block_len: Option<Vec<(usize, usize)>> = split_blocks(&mut entries, &row_offsets)
        .into_par_iter()
        .zip(degree.par_chunks_mut(BLOCK))
        .zip(boundary.par_chunks_mut(BLOCK))
        .enumerate()
        .map(|(b, ((rows, degree), boundary))| {
            let base = row_offsets[b * BLOCK];
            let (mut out, mut far) = (0, 0);
            for (k, v) in (b * BLOCK..((b + 1) * BLOCK).min(n)).enumerate() {
                let (lo, mut hi) = (row_offsets[v] - base, row_offsets[v + 1] - base);
                let entered = rows[hi - 1] != NO_VERTEX;
                if !entered {
                    hi -= 1;
                }
                boundary[k] |= entered;
                rows[lo..hi].sort_unstable();
                if rows[lo..hi].windows(2).any(|w| w[0] == w[1]) {
                    return None;
                }
                for i in lo..hi {
                    let value = rows[i];
                    far += usize::from((value as usize).abs_diff(v) >= LOCALITY_SPAN);
                    // out <= i: the write never overtakes the read.
                    rows[out] = value;
                    out += 1;
                }
                degree[k] = (hi - lo) as u32;
            }
            Some((out, far))
        })
        .collect();
    let block_len = block_len?;
    let far_entries = block_len.iter().map(|&(_, far)| far).sum();
    let block_len: Vec<usize> = block_len.into_iter().map(|(len, _)| len).collect();
    let stars = compacted(entries, &mut row_offsets, degree, &block_starts, &block_len);
    Some((stars, boundary, far_entries))
}

/// Stars of any mesh: one counting-sort scatter writes, for every corner,
/// the two face neighbours of its vertex (the next and the previous vertex
/// of the face) into that vertex's row; each row is then sorted and
/// deduplicated on its own. A neighbour seen once lies across a boundary
/// edge (one incident face), and the unique values form the star. Chunks
/// scatter in parallel into disjoint slots; rows are sorted afterwards, so
/// the result does not depend on the chunking.
///
/// Fresh memory is expensive (every new page is a kernel fault), so the
/// stars are compacted inside the scatter array and the scatter offsets
/// become the star offsets.
fn stars_from_face_neighbours(chunks: &CornerChunks) -> (Csr, Vec<bool>, usize) {
    let n = chunks.n;
    let mut cursors = chunks.counts();
    // Row v holds two entries per corner of v.
    let mut row_offsets = counts_to_cursors(&mut cursors, n, 2);
    let blocks = n.div_ceil(BLOCK);
    let block_starts: Vec<usize> = (0..blocks).map(|b| row_offsets[b * BLOCK]).collect();
    let mut entries = vec![0u32; row_offsets[n]];
    chunks.scatter(&mut cursors, &mut entries, |next, prev| [next, prev]);

    // Sort and deduplicate every row, compacting each block's stars to the
    // start of the block's slice; the first cursor array is reused for the
    // degrees.
    let mut boundary = vec![false; n];
    let degree = &mut cursors[0];
    let block_len: Vec<(usize, usize)> = split_blocks(&mut entries, &row_offsets)
        .into_par_iter()
        .zip(degree.par_chunks_mut(BLOCK))
        .zip(boundary.par_chunks_mut(BLOCK))
        .enumerate()
        .map(|(b, ((rows, degree), boundary))| {
            let base = row_offsets[b * BLOCK];
            let (mut out, mut far) = (0, 0);
            for (k, v) in (b * BLOCK..((b + 1) * BLOCK).min(n)).enumerate() {
                let (lo, hi) = (row_offsets[v] - base, row_offsets[v + 1] - base);
                rows[lo..hi].sort_unstable();
                let first = out;
                let mut i = lo;
                while i < hi {
                    let value = rows[i];
                    let mut j = i + 1;
                    while j < hi && rows[j] == value {
                        j += 1;
                    }
                    boundary[k] |= j - i == 1;
                    far += usize::from((value as usize).abs_diff(v) >= LOCALITY_SPAN);
                    // out <= i: the write never overtakes the read.
                    rows[out] = value;
                    out += 1;
                    i = j;
                }
                degree[k] = (out - first) as u32;
            }
            (out, far)
        })
        .collect();
    let far_entries = block_len.iter().map(|&(_, far)| far).sum();
    let block_len: Vec<usize> = block_len.into_iter().map(|(len, _)| len).collect();
    let stars = compacted(entries, &mut row_offsets, degree, &block_starts, &block_len);
    (stars, boundary, far_entries)
}

/// The stars from rows compacted block by block: block `b`'s
/// `block_len[b]` star entries start at `block_starts[b]`. Star offsets
/// overwrite the row offsets; blocks then move left into place, in order,
/// so a move never overwrites data still to be moved.
fn compacted(
    mut entries: Vec<u32>,
    row_offsets: &mut Vec<usize>,
    degree: &[u32],
    block_starts: &[usize],
    block_len: &[usize],
) -> Csr {
    let n = row_offsets.len() - 1;
    let blocks = block_starts.len();
    let dest_starts = prefix_sum(block_len.iter().copied());
    row_offsets[..n]
        .par_chunks_mut(BLOCK)
        .zip(degree.par_chunks(BLOCK))
        .enumerate()
        .for_each(|(b, (offsets, degree))| {
            let mut total = dest_starts[b];
            for (offset, &d) in offsets.iter_mut().zip(degree) {
                *offset = total;
                total += d as usize;
            }
        });
    row_offsets[n] = dest_starts[blocks];
    for b in 0..blocks {
        let src = block_starts[b];
        entries.copy_within(src..src + block_len[b], dest_starts[b]);
    }
    entries.truncate(dest_starts[blocks]);
    entries.shrink_to_fit();
    Csr::from_parts(std::mem::take(row_offsets), entries)
}

/// Face of every corner, in parallel: binary search the face of a chunk's
/// first corner, then walk.
fn corner_faces_of(offsets: &[u32], corners: usize) -> Vec<u32> {
    let mut corner_faces = vec![0u32; corners];
    corner_faces
        .par_chunks_mut(4096)
        .enumerate()
        .for_each(|(chunk, out)| {
            let start = chunk * 4096;
            let mut f = offsets.partition_point(|&o| o as usize <= start) - 1;
            for (k, slot) in out.iter_mut().enumerate() {
                while offsets[f + 1] as usize <= start + k {
                    f += 1;
                }
                *slot = f as u32;
            }
        });
    corner_faces
}

/// `[0, a0, a0 + a1, …]`.
fn prefix_sum(counts: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut out = Vec::with_capacity(counts.size_hint().0 + 1);
    out.push(0);
    let mut total = 0;
    for c in counts {
        total += c;
        out.push(total);
    }
    out
}

/// Splits `data` into the slices owned by consecutive blocks of [`BLOCK`]
/// nodes, where node `i` owns `data[offsets[i]..offsets[i + 1]]`.
fn split_blocks<'a, T>(mut data: &'a mut [T], offsets: &[usize]) -> Vec<&'a mut [T]> {
    let nodes = offsets.len() - 1;
    let mut out = Vec::with_capacity(nodes.div_ceil(BLOCK));
    for b in 0..nodes.div_ceil(BLOCK) {
        let len = offsets[((b + 1) * BLOCK).min(nodes)] - offsets[b * BLOCK];
        let (head, tail) = std::mem::take(&mut data).split_at_mut(len);
        out.push(head);
        data = tail;
    }
    out
}

/// Walks boundary edges into loops. At each vertex the walk prefers the
/// boundary edge that leaves it in face orientation, then any unused one, so
/// it terminates on any input.
fn trace_boundary_loops(
    edges: &[[u32; 2]],
    edge_faces: &Csr,
    stars: &Csr,
    star_edges: &[u32],
    runs_forward: impl Fn(usize) -> bool,
) -> (Csr, Vec<bool>) {
    let is_boundary = |e: usize| edge_faces.degree(e) == 1;
    let mut used = vec![false; edges.len()];
    let mut offsets = vec![0usize];
    let mut loop_vertices = Vec::new();
    let mut closed = Vec::new();
    for e0 in 0..edges.len() {
        if !is_boundary(e0) || used[e0] {
            continue;
        }
        let [a, b] = edges[e0];
        let (start, mut at) = if runs_forward(e0) { (a, b) } else { (b, a) };
        used[e0] = true;
        loop_vertices.push(start);
        let mut did_close = false;
        loop {
            if at == start {
                did_close = true;
                break;
            }
            loop_vertices.push(at);
            // Candidate boundary edges at `at`, unused.
            let range = stars.row_range(at as usize);
            let mut next: Option<(usize, u32)> = None;
            for k in range {
                let e = star_edges[k] as usize;
                if !is_boundary(e) || used[e] {
                    continue;
                }
                let other = stars.targets()[k];
                let leaves = runs_forward(e) == (edges[e][0] == at);
                if leaves {
                    next = Some((e, other));
                    break;
                }
                if next.is_none() {
                    next = Some((e, other));
                }
            }
            match next {
                Some((e, other)) => {
                    used[e] = true;
                    at = other;
                }
                None => break,
            }
        }
        offsets.push(loop_vertices.len());
        closed.push(did_close);
    }
    (Csr::from_parts(offsets, loop_vertices), closed)
}

/// Union-find over the edges; components numbered in order of first vertex.
fn components(vertex_count: usize, edges: &[[u32; 2]], vertex_faces: &Csr) -> (Vec<u32>, usize) {
    let mut parent: Vec<u32> = (0..vertex_count as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[x as usize];
            parent[x as usize] = parent[p as usize];
            x = p;
        }
        x
    }
    for &[a, b] in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            parent[hi as usize] = lo;
        }
    }
    let mut label = vec![NO_COMPONENT; vertex_count];
    let mut count = 0u32;
    for v in 0..vertex_count {
        if vertex_faces.degree(v) == 0 {
            continue;
        }
        let r = find(&mut parent, v as u32) as usize;
        if label[r] == NO_COMPONENT {
            label[r] = count;
            count += 1;
        }
        label[v] = label[r];
    }
    (label, count as usize)
}

/// A vertex is manifold when it lies on no singular edge and its faces form
/// a single fan, i.e. are connected through the regular edges at the vertex.
fn find_non_manifold_vertices(
    stars: &Csr,
    star_edges: &[u32],
    edge_faces: &Csr,
    vertex_faces: &Csr,
) -> Vec<u32> {
    (0..stars.node_count())
        .into_par_iter()
        .filter(|&v| {
            let faces = vertex_faces.row(v);
            if faces.len() <= 1 {
                return false;
            }
            let mut parent: Vec<u8> = Vec::new();
            let mut parent_big: Vec<usize> = Vec::new();
            let small = faces.len() < 256;
            if small {
                parent.extend(0..faces.len() as u8);
            } else {
                parent_big.extend(0..faces.len());
            }
            let mut groups = faces.len();
            for k in stars.row_range(v) {
                let e = star_edges[k] as usize;
                let fs = edge_faces.row(e);
                if fs.len() > 2 {
                    return true;
                }
                if fs.len() == 2 {
                    let i = faces.iter().position(|&f| f == fs[0]).unwrap_or(0);
                    let j = faces.iter().position(|&f| f == fs[1]).unwrap_or(0);
                    let joined = if small {
                        union(&mut parent, i as u8, j as u8)
                    } else {
                        union(&mut parent_big, i, j)
                    };
                    if joined {
                        groups -= 1;
                    }
                }
            }
            groups > 1
        })
        .map(|v| v as u32)
        .collect()
}

fn union<T: Copy + PartialEq + Into<usize>>(parent: &mut [T], a: T, b: T) -> bool {
    fn find<T: Copy + PartialEq + Into<usize>>(parent: &[T], mut x: T) -> T {
        while parent[x.into()] != x {
            x = parent[x.into()];
        }
        x
    }
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra == rb {
        return false;
    }
    parent[rb.into()] = ra;
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn grid_positions(n: usize) -> Vec<DVec3> {
        (0..n * n)
            .map(|i| DVec3::new((i % n) as f64, (i / n) as f64, 0.0))
            .collect()
    }

    #[test]
    fn two_triangles_square() {
        let m = Mesh::from_faces(grid_positions(2), &[[0u32, 1, 3], [0, 3, 2]]).unwrap();
        let t = Topology::new(&m);
        assert_eq!(t.edges().len(), 5);
        assert_eq!(t.edge_kind_counts(), (4, 1, 0));
        assert_eq!(t.stars().row(0), &[1, 2, 3]);
        assert_eq!(t.stars().row(1), &[0, 3]);
        assert_eq!(t.dual_graph().row(0), &[1]);
        assert_eq!(t.boundary_loops().node_count(), 1);
        assert_eq!(t.boundary_loops().row(0).len(), 4);
        assert_eq!(t.closed_loops(), &[true]);
        assert_eq!(t.component_count(), 1);
        assert_eq!(t.euler_characteristic(), 1);
        assert!(t.non_manifold_vertices().is_empty());
        assert!(t.inconsistently_oriented_edges().is_empty());
        assert_eq!(t.find_edge(3, 0), Some(t.find_edge(0, 3).unwrap()));
        assert_eq!(t.find_edge(1, 2), None);
    }

    #[test]
    fn tetrahedron_is_closed_sphere() {
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z];
        let m = Mesh::from_faces(p, &[[0u32, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]]).unwrap();
        let t = Topology::new(&m);
        assert!(t.is_closed());
        assert_eq!(t.euler_characteristic(), 2);
        assert_eq!(t.edge_kind_counts(), (0, 6, 0));
        assert!(t.inconsistently_oriented_edges().is_empty());
        assert_eq!(t.boundary_loops().node_count(), 0);
    }

    #[test]
    fn bowtie_and_singular_edge_are_reported() {
        // Two triangles sharing only vertex 0: a bow-tie.
        let p = vec![
            DVec3::ZERO,
            DVec3::X,
            DVec3::Y,
            -DVec3::X,
            -DVec3::Y,
            DVec3::Z,
        ];
        let m = Mesh::from_faces(p.clone(), &[[0u32, 1, 2], [0, 3, 4]]).unwrap();
        let t = Topology::new(&m);
        assert_eq!(t.non_manifold_vertices(), &[0]);
        assert_eq!(t.component_count(), 1);
        // Three triangles on edge (0,1).
        let m = Mesh::from_faces(p, &[[0u32, 1, 2], [1, 0, 4], [0, 1, 5]]).unwrap();
        let t = Topology::new(&m);
        assert_eq!(t.edge_kind_counts().2, 1);
        assert_eq!(t.non_manifold_vertices(), &[0, 1]);
        assert!(t.dual_graph().row(0).is_empty());
    }

    #[test]
    fn flipped_face_is_inconsistent() {
        let m = Mesh::from_faces(grid_positions(2), &[[0u32, 1, 3], [0, 2, 3]]).unwrap();
        let t = Topology::new(&m);
        assert_eq!(t.inconsistently_oriented_edges().len(), 1);
    }

    #[test]
    fn isolated_vertex_has_no_component() {
        let mut p = grid_positions(2);
        p.push(DVec3::splat(9.0));
        let m = Mesh::from_faces(p, &[[0u32, 1, 3]]).unwrap();
        let t = Topology::new(&m);
        assert_eq!(t.component_count(), 1);
        assert_eq!(t.vertex_component()[2], NO_COMPONENT);
        assert_eq!(t.referenced_vertex_count(), 3);
    }

    fn scrambled_mesh(mesh: &Mesh) -> bool {
        let (offsets, corners) = mesh.shared_faces();
        scrambled(&offsets, &corners)
    }

    /// The one-entry-per-corner stars equal the general ones wherever they
    /// apply (closed and open, triangles and polygons, in any order,
    /// several chunks), and give up on what they do not handle.
    #[test]
    fn next_vertex_stars_equal_face_neighbour_stars() {
        use crate::shapes;
        let p = grid_positions(3);
        let bowtie = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [4, 7, 8]]).unwrap();
        let singular = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [1, 0, 3], [0, 1, 5]]).unwrap();
        // Edge 4 → 0 in both faces.
        let flipped = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [0, 3, 4]]).unwrap();
        // Vertices 2, 5, 6, 7, 8 in no face.
        let isolated = Mesh::from_faces(p.clone(), &[[0u32, 1, 4], [0, 4, 3]]).unwrap();
        let polygons = Mesh::from_faces(p, &[vec![0u32, 1, 4, 3], vec![1, 2, 5, 8, 7, 4]]).unwrap();
        let cases: Vec<(&str, Mesh, bool)> = vec![
            ("torus", shapes::torus(300, 250), true),
            (
                "shuffled torus",
                shapes::shuffled(&shapes::torus(300, 250), 1),
                true,
            ),
            ("grid", shapes::grid(300, 250), true),
            (
                "shuffled grid",
                shapes::shuffled(&shapes::grid(300, 250), 2),
                true,
            ),
            ("icosphere", shapes::icosphere(3), true),
            ("cube", shapes::cube(), true),
            ("polygons", polygons, true),
            ("isolated vertices", isolated, true),
            ("bowtie", bowtie, false),
            ("singular edge", singular, false),
            ("flipped face", flipped, false),
        ];
        assert!(!scrambled_mesh(&shapes::torus(1000, 300)));
        assert!(scrambled_mesh(&shapes::shuffled(
            &shapes::torus(1000, 300),
            3
        )));
        for (name, mesh, fast) in cases {
            let (offsets, corners) = mesh.shared_faces();
            let chunks = CornerChunks::new(mesh.vertex_count(), &offsets, &corners);
            let general = stars_from_face_neighbours(&chunks);
            match stars_from_next_vertices(&chunks) {
                Some(got) => {
                    assert!(fast, "{name}: expected the general path");
                    assert_eq!(got.0, general.0, "{name}: stars");
                    assert_eq!(got.1, general.1, "{name}: boundary");
                    assert_eq!(got.2, general.2, "{name}: far entries");
                }
                None => assert!(!fast, "{name}: expected the fast path"),
            }
        }
    }
}
