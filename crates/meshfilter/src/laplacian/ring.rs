//! The graph of faces sharing a vertex (each face's fans around its
//! vertices), which guided weights (their patches) and the vertex and
//! radius neighbourhoods of the sphere filter are built on, and a bound of
//! its size checked before it is built. Taken whole, a fan would make it
//! grow with the square of the valence (10⁸ entries on a fan-triangulated
//! disk of 10⁴ faces), so fans of more than [`FAN_WINDOW_ABOVE`] faces are
//! windowed: each face sees the faces of its fan a bounded number of steps
//! around the vertex, and the graph stays linear in the number of faces.

use crate::error::{invalid, Result};
use crate::mesh::graph::{sort_dedup_tail, Csr, UnionFind};
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;

/// How much the graph of faces sharing a vertex holds on `mesh`, bounded
/// above: Σ_v c(v)·min(c(v), [`FAN_WINDOW_ABOVE`]) over the vertices, c(v)
/// the face corners at v (a face shares a vertex with fewer than c(v)
/// faces there, and with at most 2·[`FAN_REACH`] in a windowed fan).
/// About 36 per vertex on a regular triangle mesh, 48 per corner at the
/// hub of a fan-triangulated disk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VertexRingWork {
    /// Σ_v c(v)·min(c(v), [`FAN_WINDOW_ABOVE`]).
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
        let window = FAN_WINDOW_ABOVE as u64;
        let entries = corners
            .iter()
            .map(|&c| u64::from(c) * u64::from(c).min(window))
            .sum();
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
    /// faces: 64 per face (a regular mesh needs about 18) plus 2²⁴. Fans
    /// of any size fit (their windows hold 48 entries per corner at the
    /// hub); what exceeds it is a file whose corners mostly sit at a few
    /// vertices, such as a face repeated millions of times.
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
            "vertex {v} has {c} face corners (faces repeated many times): guided weights \
             and vertex or radius neighbourhoods would compare about {} face pairs, more \
             than the {} this mesh's size allows; use edge neighbourhoods (the organic \
             preset) or remove the repeated faces",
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

/// Fans of more faces than this around one vertex (a fan-triangulated cap
/// or disk) are windowed in the graph of faces sharing a vertex: each face there sees
/// only the faces of its fan within [`FAN_REACH`] steps around the vertex,
/// so the graph holds at most 2·`FAN_REACH` entries per face corner instead
/// of the fan's size, and its size (and the work of every filter on it)
/// stays linear in the number of faces. Fans up to this size (every vertex
/// of a regular mesh, the caps of CAD cylinders of up to 48 segments) are
/// taken whole, as in the reference code.
pub const FAN_WINDOW_ABOVE: usize = 48;

/// Steps around the vertex a windowed fan reaches on each side of a face.
pub const FAN_REACH: usize = FAN_WINDOW_ABOVE / 2;

/// Faces sharing a vertex with face i, where at each vertex only the faces
/// of i's fan count: the faces reached around the vertex through regular,
/// uncut edges (a crease, a boundary or a non-manifold junction separates
/// fans). In a fan of more than [`FAN_WINDOW_ABOVE`] faces, only those
/// within [`FAN_REACH`] steps around the vertex, on either side: the faces
/// across a big fan are as far from i as a whole disk's width, not
/// neighbours, and taking them all made the graph quadratic in the valence
/// (10⁸ entries on a 10⁴-face fan).
pub(crate) fn vertex_ring_graph(topology: &Topology, cut: &(dyn Fn(usize) -> bool + Sync)) -> Csr {
    let vf = topology.vertex_faces();
    let stars = topology.stars();
    let star_edges = topology.star_edges();
    let edge_faces = topology.edge_faces();
    // Per vertex, what its fans are. At a vertex of at most
    // FAN_WINDOW_ABOVE faces: each face's fan label (aligned with vf's row).
    // At a bigger one: per face, its (up to) two neighbours around the
    // vertex and its fan's size (three entries per face, NONE where a
    // neighbour is missing), which the windows walk.
    let fans = Csr::from_rows_par(
        vf.node_count(),
        || (UnionFind::new(0), Vec::new()),
        |(sets, sizes), v, out| {
            let faces = vf.row(v);
            let big = faces.len() > FAN_WINDOW_ABOVE;
            let start = out.len();
            if big {
                out.resize(start + 3 * faces.len(), NONE);
            }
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
                    if big {
                        link(&mut out[start..], a, b as u32);
                        link(&mut out[start..], b, a as u32);
                    }
                }
            }
            if !big {
                out.extend((0..faces.len() as u32).map(|k| sets.find(k)));
                return;
            }
            sizes.clear();
            sizes.resize(faces.len(), 0u32);
            for k in 0..faces.len() as u32 {
                sizes[sets.find(k) as usize] += 1;
            }
            for k in 0..faces.len() {
                out[start + 3 * k + 2] = sizes[sets.find(k as u32) as usize];
            }
        },
    );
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
                let row = fans.row(v);
                if faces.len() > FAN_WINDOW_ABOVE {
                    // A vertex of many faces: walk both ways around it,
                    // FAN_REACH steps each in a big fan, the whole fan in a
                    // small one (faces repeated at the vertex make many
                    // fans of one face: no scan of all its faces per face).
                    // A walk that comes round a cycle stops where it began;
                    // sort_dedup_tail removes what both walks found.
                    let size = row[3 * pos + 2] as usize;
                    let reach = if size > FAN_WINDOW_ABOVE {
                        FAN_REACH
                    } else {
                        size
                    };
                    for side in 0..2 {
                        let (mut previous, mut at) = (pos as u32, row[3 * pos + side]);
                        for _ in 0..reach {
                            if at == NONE || at as usize == pos {
                                break;
                            }
                            out.push(faces[at as usize]);
                            let here = at as usize;
                            let next = if row[3 * here] == previous {
                                row[3 * here + 1]
                            } else {
                                row[3 * here]
                            };
                            (previous, at) = (at, next);
                        }
                    }
                    continue;
                }
                let label = row[pos];
                for (&g, &l) in faces.iter().zip(row) {
                    if g as usize != i && l == label {
                        out.push(g);
                    }
                }
            }
            sort_dedup_tail(out, start);
        },
    )
}

/// No neighbour around the vertex (a fan's end).
const NONE: u32 = u32::MAX;

/// Records `other` as a neighbour of entry `k` around a vertex (in the
/// first free of its two slots; a third, possible only at a polygon that
/// visits the vertex twice, is left out).
fn link(links: &mut [u32], k: usize, other: u32) {
    if links[3 * k] == NONE {
        links[3 * k] = other;
    } else if links[3 * k + 1] == NONE && links[3 * k] != other {
        links[3 * k + 1] = other;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn the_ring_bound_counts_squared_corners_and_refuses_a_big_fan() {
        use crate::shapes::fan;
        // Hub n², every rim vertex 2² (two fan triangles).
        let w = VertexRingWork::of(&fan(100));
        assert_eq!(w.entries, 100 * 48 + 100 * 4);
        assert_eq!(w.busiest_vertex, (0, 100));
        assert!(check_vertex_ring_work(&fan(100_000)).is_ok());
        // A triangle repeated 10⁶ times: 3·10⁶ corners at three vertices.
        let repeated = Mesh::from_faces(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            &vec![[0u32, 1, 2]; 1_000_000],
        )
        .unwrap();
        let e = check_vertex_ring_work(&repeated).unwrap_err().to_string();
        assert!(e.contains("vertex 0 has 1000000 face corners"), "{e}");
    }

    /// The faces of `ring`'s row i, as a set.
    fn row(ring: &Csr, i: usize) -> Vec<u32> {
        ring.row(i).to_vec()
    }

    #[test]
    fn a_small_fan_is_taken_whole_and_a_big_one_is_windowed() {
        use crate::shapes::fan;
        // 48 faces: every face sees the other 47 (and, through its rim
        // vertices, nothing more: the rim edges are boundary).
        let small = Topology::new(&fan(48));
        let ring = vertex_ring_graph(&small, &|_| false);
        for i in 0..48 {
            assert_eq!(ring.row(i).len(), 47, "face {i}");
        }
        // 1000 faces, a closed cycle around the hub: face i sees the 24
        // faces on each side, i-24..=i+24 modulo 1000, and not itself.
        let n = 1000;
        let big = Topology::new(&fan(n));
        let ring = vertex_ring_graph(&big, &|_| false);
        for i in [0usize, 1, 500, 999] {
            let mut expected: Vec<u32> = (1..=FAN_REACH)
                .flat_map(|d| [(i + d) % n, (i + n - d) % n])
                .map(|f| f as u32)
                .collect();
            expected.sort_unstable();
            assert_eq!(row(&ring, i), expected, "face {i}");
        }
        // A crease cutting the big fan's cycle makes it a path: faces at
        // its ends see one side only.
        let cut_edge = (0..big.edges().len())
            .find(|&e| {
                let fs = big.edge_faces().row(e);
                fs.len() == 2 && fs.contains(&0) && fs.contains(&(n as u32 - 1))
            })
            .unwrap();
        let ring = vertex_ring_graph(&big, &|e| e == cut_edge);
        let expected: Vec<u32> = (1..=FAN_REACH as u32).collect();
        assert_eq!(row(&ring, 0), expected);
        // Repeated faces are fans of one face each: no pairs at all.
        let repeated = Mesh::from_faces(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            &vec![[0u32, 1, 2]; 100],
        )
        .unwrap();
        let ring = vertex_ring_graph(&Topology::new(&repeated), &|_| false);
        assert_eq!(ring.nnz(), 0);
    }
}
