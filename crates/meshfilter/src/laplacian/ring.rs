//! The graph of faces sharing a vertex (each face's fans around its
//! vertices), which guided weights (their patches) and the vertex and
//! radius neighbourhoods of the sphere filter are built on, and a bound of
//! its size checked before it is built: it grows with the square of the
//! valence, so a fan-triangulated disk of 10⁴ faces or a face repeated
//! thousands of times would take minutes and gigabytes.

use crate::error::{invalid, Result};
use crate::mesh::graph::{sort_dedup_tail, Csr, UnionFind};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;

/// How much the graph of faces sharing a vertex holds on `mesh`, bounded
/// above: Σ_v c(v)² over the vertices, c(v) the face corners at v (a face
/// shares a vertex with at most c(v) faces there). About 36 per vertex on
/// a regular triangle mesh; the square of the valence at a vertex of high
/// valence (the hub of a fan-triangulated disk, a face repeated thousands
/// of times), where the graph and the work on it grow quadratically.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VertexRingWork {
    /// Σ_v c(v)².
    pub entries: u64,
    /// The vertex with the most corners, and their number.
    pub busiest_vertex: (usize, usize),
}

impl VertexRingWork {
    /// The bound for `mesh` (one pass over its corners).
    pub fn of(mesh: &Mesh) -> Self {
        let mut corners = vec![0u32; mesh.vertex_count()];
        for &v in mesh.face_indices() {
            corners[v as usize] += 1;
        }
        let entries = corners.iter().map(|&c| u64::from(c) * u64::from(c)).sum();
        let busiest_vertex = corners
            .iter()
            .enumerate()
            .max_by_key(|&(v, &c)| (c, std::cmp::Reverse(v)))
            .map_or((0, 0), |(v, &c)| (v, c as usize));
        Self {
            entries,
            busiest_vertex,
        }
    }

    /// The most [`entries`](Self::entries) accepted on a mesh of `faces`
    /// faces: 64 per face (a regular mesh needs about 18) plus 2²⁴, so a
    /// fan of a few thousand faces still runs (seconds) and one of 10⁴ or
    /// more (minutes and gigabytes) is refused.
    pub fn budget(faces: usize) -> u64 {
        64 * faces as u64 + (1 << 24)
    }

    /// True when the bound is within [`budget`](Self::budget).
    pub fn fits(&self, faces: usize) -> bool {
        self.entries <= Self::budget(faces)
    }

    /// Why a mesh of `faces` faces with this work is refused, in a
    /// sentence naming the busiest vertex.
    pub fn explain(&self, faces: usize) -> String {
        let (v, c) = self.busiest_vertex;
        format!(
            "vertex {v} has {c} face corners (a fan around one vertex, or faces repeated): \
             guided weights and vertex or radius neighbourhoods would compare about {} face \
             pairs, more than the {} this mesh's size allows; use edge neighbourhoods (the \
             organic preset) or remesh the fan",
            self.entries,
            Self::budget(faces)
        )
    }
}

/// `Err` naming the busiest vertex when the graph of faces sharing a
/// vertex would exceed [`VertexRingWork::budget`] on `mesh`: guided
/// weights and vertex or radius neighbourhoods are then refused before
/// any work (their time and memory are quadratic in the valence), and
/// edge neighbourhoods (the paper's dual graph, linear in any case) are
/// what remains.
///
/// # Errors
/// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for `neighbours`.
pub fn check_vertex_ring_work(mesh: &Mesh) -> Result<()> {
    let work = VertexRingWork::of(mesh);
    if work.fits(mesh.face_count()) {
        return Ok(());
    }
    Err(invalid("neighbours", work.explain(mesh.face_count())))
}

/// Faces sharing a vertex with face i, where at each vertex only the faces
/// of i's fan count: the faces reached around the vertex through regular,
/// uncut edges (a crease, a boundary or a non-manifold junction separates
/// fans).
pub(crate) fn vertex_ring_graph(topology: &Topology, cut: &(dyn Fn(usize) -> bool + Sync)) -> Csr {
    let vf = topology.vertex_faces();
    let stars = topology.stars();
    let star_edges = topology.star_edges();
    let edge_faces = topology.edge_faces();
    // Fan label of every (vertex, face) entry, aligned with vf's targets.
    let offsets = vf.offsets();
    let fan = Csr::from_rows_par(
        vf.node_count(),
        || UnionFind::new(0),
        |sets, v, out| {
            let faces = vf.row(v);
            sets.reset(faces.len());
            for k in stars.row_range(v) {
                let e = star_edges[k] as usize;
                let fs = edge_faces.row(e);
                if fs.len() != 2 || cut(e) {
                    continue;
                }
                let a = faces.binary_search(&fs[0]).ok();
                let b = faces.binary_search(&fs[1]).ok();
                if let (Some(a), Some(b)) = (a, b) {
                    sets.union(a as u32, b as u32);
                }
            }
            out.extend((0..faces.len() as u32).map(|k| sets.find(k)));
        },
    );
    let fan = fan.targets();
    Csr::from_rows_par(
        topology.face_count(),
        || (),
        |_, i, out| {
            let start = out.len();
            for &v in topology.face_vertices(i) {
                let v = v as usize;
                let faces = vf.row(v);
                let Ok(pos) = faces.binary_search(&(i as u32)) else {
                    continue;
                };
                let label = fan[offsets[v] + pos];
                for (k, &g) in faces.iter().enumerate() {
                    if g as usize != i && fan[offsets[v] + k] == label {
                        out.push(g);
                    }
                }
            }
            sort_dedup_tail(out, start);
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ring_bound_counts_squared_corners_and_refuses_a_big_fan() {
        use crate::shapes::fan;
        // Hub n², every rim vertex 2² (two fan triangles).
        let w = VertexRingWork::of(&fan(100));
        assert_eq!(w.entries, 100 * 100 + 100 * 4);
        assert_eq!(w.busiest_vertex, (0, 100));
        assert!(check_vertex_ring_work(&fan(2000)).is_ok());
        let big = fan(10_000);
        let e = check_vertex_ring_work(&big).unwrap_err().to_string();
        assert!(e.contains("vertex 0 has 10000 face corners"), "{e}");
    }
}
