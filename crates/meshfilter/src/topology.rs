//! Mesh topology, computed once: edges, edge classes, stars, dual graph,
//! boundary loops, components and manifoldness reports (DESIGN.md §1).
//!
//! An edge is an unordered vertex pair consecutive in some face; it is
//! *boundary* (1 incident face), *regular* (2) or *singular* (≥ 3). The
//! vertex graph's star `i*` lists the vertices joined to `i` by an edge, in
//! increasing order; the dual graph joins two faces across each regular edge
//! (paper §2, §8). Everything is stored in CSR form with per-entry edge ids so
//! that weights and constraints can be attached to edges.
//!
//! Edges are found by sorting the face corners' vertex-pair keys in parallel;
//! the rest is linear passes. Non-manifold vertices and inconsistently
//! oriented edges are reported, never a reason to panic.

use crate::graph::Csr;
use crate::mesh::Mesh;
use rayon::prelude::*;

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
    edges: Vec<[u32; 2]>,
    edge_faces: Csr,
    corner_edges: Vec<u32>,
    corner_faces: Vec<u32>,
    stars: Csr,
    star_edges: Vec<u32>,
    vertex_faces: Csr,
    dual: Csr,
    dual_edges: Vec<u32>,
    boundary_vertices: Vec<bool>,
    boundary_faces: Vec<bool>,
    boundary_loops: Csr,
    closed_loops: Vec<bool>,
    vertex_component: Vec<u32>,
    component_count: usize,
    referenced_vertices: usize,
    non_manifold_vertices: Vec<u32>,
    inconsistent_edges: Vec<u32>,
}

/// Marks an unreferenced vertex in [`Topology::vertex_component`].
pub const NO_COMPONENT: u32 = u32::MAX;

impl Topology {
    /// Computes the topology of `mesh`. Never fails: a mesh is valid by
    /// construction, and non-manifold configurations are recorded.
    pub fn new(mesh: &Mesh) -> Self {
        let vertex_count = mesh.vertex_count();
        let face_count = mesh.face_count();
        let offsets = mesh.face_offsets();
        let indices = mesh.face_indices();
        let corners = indices.len();

        // Face of every corner.
        let mut corner_faces = vec![0u32; corners];
        corner_faces
            .par_chunks_mut(4096)
            .enumerate()
            .for_each(|(chunk, out)| {
                let start = chunk * 4096;
                // Binary search the face of the chunk's first corner, then walk.
                let mut f = offsets.partition_point(|&o| o as usize <= start) - 1;
                for (k, slot) in out.iter_mut().enumerate() {
                    let c = start + k;
                    while offsets[f + 1] as usize <= c {
                        f += 1;
                    }
                    *slot = f as u32;
                }
            });

        // Key of the edge leaving each corner: (min << 32) | max, sorted with
        // the corner index so that ties keep face order.
        let next_corner = |c: usize| -> usize {
            let f = corner_faces[c] as usize;
            if c + 1 == offsets[f + 1] as usize {
                offsets[f] as usize
            } else {
                c + 1
            }
        };
        let mut keys: Vec<(u64, u32)> = (0..corners)
            .into_par_iter()
            .map(|c| {
                let a = indices[c];
                let b = indices[next_corner(c)];
                let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                (((lo as u64) << 32) | hi as u64, c as u32)
            })
            .collect();
        keys.par_sort_unstable();

        let mut edges: Vec<[u32; 2]> = Vec::with_capacity(corners / 2 + 1);
        let mut edge_face_offsets: Vec<usize> = Vec::with_capacity(corners / 2 + 2);
        let mut edge_face_list: Vec<u32> = Vec::with_capacity(corners);
        let mut corner_edges = vec![0u32; corners];
        let mut inconsistent_edges = Vec::new();
        let mut k = 0;
        while k < keys.len() {
            let key = keys[k].0;
            let mut end = k + 1;
            while end < keys.len() && keys[end].0 == key {
                end += 1;
            }
            let e = edges.len() as u32;
            edges.push([(key >> 32) as u32, key as u32]);
            edge_face_offsets.push(edge_face_list.len());
            for &(_, c) in &keys[k..end] {
                corner_edges[c as usize] = e;
                edge_face_list.push(corner_faces[c as usize]);
            }
            if end - k == 2 {
                // A consistently oriented pair of faces traverses the edge in
                // opposite directions.
                let forward = |c: u32| indices[c as usize] < indices[next_corner(c as usize)];
                if forward(keys[k].1) == forward(keys[k + 1].1) {
                    inconsistent_edges.push(e);
                }
            }
            k = end;
        }
        edge_face_offsets.push(edge_face_list.len());
        drop(keys);
        let edge_faces = Csr::from_parts(edge_face_offsets, edge_face_list);

        // Stars: filling in edge order yields sorted neighbour lists.
        let stars_pairs = || {
            edges
                .iter()
                .enumerate()
                .flat_map(|(e, &[a, b])| [(a, b, e as u32), (b, a, e as u32)])
        };
        let stars = Csr::from_pairs(vertex_count, || stars_pairs().map(|(a, b, _)| (a, b)));
        let star_edges = {
            let edge_csr = Csr::from_pairs(vertex_count, || stars_pairs().map(|(a, _, e)| (a, e)));
            edge_csr.targets().to_vec()
        };

        let vertex_faces = Csr::from_pairs(vertex_count, || {
            indices.iter().zip(&corner_faces).map(|(&v, &f)| (v, f))
        });

        let regular = |e: usize| edge_faces.degree(e) == 2;
        let (dual, dual_edges) = dual_graph_over(&edge_faces, face_count, regular);

        let mut boundary_vertices = vec![false; vertex_count];
        let mut boundary_faces = vec![false; face_count];
        for (e, &[a, b]) in edges.iter().enumerate() {
            if edge_faces.degree(e) == 1 {
                boundary_vertices[a as usize] = true;
                boundary_vertices[b as usize] = true;
                boundary_faces[edge_faces.row(e)[0] as usize] = true;
            }
        }

        let (boundary_loops, closed_loops) = trace_boundary_loops(
            vertex_count,
            &edges,
            &edge_faces,
            &stars,
            &star_edges,
            |e| {
                // Orientation of a boundary edge as its only face runs it.
                let f = edge_faces.row(e)[0] as usize;
                let face = mesh.face(f);
                let [a, b] = edges[e];
                let pos = face.iter().position(|&v| v == a).unwrap_or(0);
                face[(pos + 1) % face.len()] == b
            },
        );

        let (vertex_component, component_count) = components(vertex_count, &edges, &vertex_faces);
        let referenced_vertices = (0..vertex_count)
            .filter(|&v| vertex_faces.degree(v) > 0)
            .count();

        let non_manifold_vertices =
            find_non_manifold_vertices(&stars, &star_edges, &edge_faces, &vertex_faces);

        Self {
            vertex_count,
            face_count,
            edges,
            edge_faces,
            corner_edges,
            corner_faces,
            stars,
            star_edges,
            vertex_faces,
            dual,
            dual_edges,
            boundary_vertices,
            boundary_faces,
            boundary_loops,
            closed_loops,
            vertex_component,
            component_count,
            referenced_vertices,
            non_manifold_vertices,
            inconsistent_edges,
        }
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
        &self.edges
    }

    /// Faces incident to each edge.
    pub fn edge_faces(&self) -> &Csr {
        &self.edge_faces
    }

    /// Class of edge `e`.
    pub fn edge_kind(&self, e: usize) -> EdgeKind {
        match self.edge_faces.degree(e) {
            1 => EdgeKind::Boundary,
            2 => EdgeKind::Regular,
            _ => EdgeKind::Singular,
        }
    }

    /// Counts of (boundary, regular, singular) edges.
    pub fn edge_kind_counts(&self) -> (usize, usize, usize) {
        let mut c = (0, 0, 0);
        for e in 0..self.edges.len() {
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
        &self.corner_edges
    }

    /// Face of each corner (aligned with [`Mesh::face_indices`]).
    pub fn corner_faces(&self) -> &[u32] {
        &self.corner_faces
    }

    /// The vertex graph: star `i*` of every vertex, sorted.
    pub fn stars(&self) -> &Csr {
        &self.stars
    }

    /// Edge id of every star entry (aligned with `stars().targets()`).
    pub fn star_edges(&self) -> &[u32] {
        &self.star_edges
    }

    /// Faces incident to each vertex.
    pub fn vertex_faces(&self) -> &Csr {
        &self.vertex_faces
    }

    /// The dual graph: faces joined across regular edges (paper §8).
    pub fn dual_graph(&self) -> &Csr {
        &self.dual
    }

    /// Edge id of every dual-graph entry (aligned with `dual_graph().targets()`).
    pub fn dual_edges(&self) -> &[u32] {
        &self.dual_edges
    }

    /// The dual graph without the edges for which `cut(e)` is true (creases).
    pub fn dual_graph_without(&self, cut: impl Fn(usize) -> bool) -> (Csr, Vec<u32>) {
        dual_graph_over(&self.edge_faces, self.face_count, |e| {
            self.edge_faces.degree(e) == 2 && !cut(e)
        })
    }

    /// Whether each vertex touches a boundary edge.
    pub fn boundary_vertices(&self) -> &[bool] {
        &self.boundary_vertices
    }

    /// Whether each face touches a boundary edge.
    pub fn boundary_faces(&self) -> &[bool] {
        &self.boundary_faces
    }

    /// True when the mesh has no boundary edge.
    pub fn is_closed(&self) -> bool {
        !self.boundary_vertices.iter().any(|&b| b)
    }

    /// Boundary loops as vertex cycles (one CSR row per loop), oriented as
    /// the faces run them.
    pub fn boundary_loops(&self) -> &Csr {
        &self.boundary_loops
    }

    /// Whether each boundary loop closes on itself (false only around
    /// non-manifold boundary vertices).
    pub fn closed_loops(&self) -> &[bool] {
        &self.closed_loops
    }

    /// Connected component of each vertex in the vertex graph, or
    /// [`NO_COMPONENT`] for a vertex no face uses.
    pub fn vertex_component(&self) -> &[u32] {
        &self.vertex_component
    }

    /// Number of connected components (of vertices used by faces).
    pub fn component_count(&self) -> usize {
        self.component_count
    }

    /// Vertices used by at least one face.
    pub fn referenced_vertex_count(&self) -> usize {
        self.referenced_vertices
    }

    /// Euler characteristic V − E + F, counting only referenced vertices.
    pub fn euler_characteristic(&self) -> i64 {
        self.referenced_vertices as i64 - self.edges.len() as i64 + self.face_count as i64
    }

    /// Vertices whose faces do not form one fan (bow-ties, singular edges).
    pub fn non_manifold_vertices(&self) -> &[u32] {
        &self.non_manifold_vertices
    }

    /// Regular edges whose two faces run them in the same direction.
    pub fn inconsistently_oriented_edges(&self) -> &[u32] {
        &self.inconsistent_edges
    }

    /// Edge id joining `a` and `b`, if any (binary search in the sorted star).
    pub fn find_edge(&self, a: u32, b: u32) -> Option<u32> {
        let row = self.stars.row(a as usize);
        let pos = row.binary_search(&b).ok()?;
        Some(self.star_edges[self.stars.row_range(a as usize).start + pos])
    }
}

fn dual_graph_over(
    edge_faces: &Csr,
    face_count: usize,
    keep: impl Fn(usize) -> bool,
) -> (Csr, Vec<u32>) {
    let pairs = || {
        (0..edge_faces.node_count())
            .filter(|&e| keep(e))
            .flat_map(|e| {
                let fs = edge_faces.row(e);
                [(fs[0], fs[1], e as u32), (fs[1], fs[0], e as u32)]
            })
    };
    let dual = Csr::from_pairs(face_count, || pairs().map(|(f, g, _)| (f, g)));
    let edges = Csr::from_pairs(face_count, || pairs().map(|(f, _, e)| (f, e)));
    (dual, edges.targets().to_vec())
}

/// Walks boundary edges into loops. At each vertex the walk prefers the
/// boundary edge that leaves it in face orientation, then any unused one, so
/// it terminates on any input.
fn trace_boundary_loops(
    vertex_count: usize,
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
    let _ = vertex_count;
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
}
