//! Analyses of a [`super::Topology`] that filters do not need, computed on
//! first use: boundary loops, connected components, non-manifold vertices.

use super::NO_COMPONENT;
use crate::mesh::graph::{Csr, UnionFind};
use rayon::prelude::*;

/// Walks boundary edges into loops. At each vertex the walk prefers the
/// boundary edge that leaves it in face orientation, then any unused one, so
/// it terminates on any input.
pub(super) fn trace_boundary_loops(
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
pub(super) fn components(
    vertex_count: usize,
    edges: &[[u32; 2]],
    vertex_faces: &Csr,
) -> (Vec<u32>, usize) {
    let mut sets = UnionFind::new(vertex_count);
    for &[a, b] in edges {
        sets.union(a, b);
    }
    let mut label = vec![NO_COMPONENT; vertex_count];
    let mut count = 0u32;
    for v in 0..vertex_count {
        if vertex_faces.degree(v) == 0 {
            continue;
        }
        let r = sets.find(v as u32) as usize;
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
pub(super) fn find_non_manifold_vertices(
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
            let mut sets = UnionFind::new(faces.len());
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
                    if sets.union(i as u32, j as u32) {
                        groups -= 1;
                    }
                }
            }
            groups > 1
        })
        .map(|v| v as u32)
        .collect()
}
