//! Edge data of a [`Topology`], built on first use: edges numbered by
//! (lower vertex, higher vertex), the faces of every edge, orientation
//! flags and boundary faces, from each vertex's sorted (neighbour, face)
//! incidences.

use super::stars::{prefix_sum, split_blocks};
use super::{Topology, BLOCK};
use crate::mesh::graph::Csr;
use rayon::prelude::*;

/// Everything indexed by edge id, built together on first use.
#[derive(Debug, Clone)]
pub(super) struct EdgeData {
    pub(super) edges: Vec<[u32; 2]>,
    pub(super) edge_faces: Csr,
    /// Per edge: bit 0 = its first face runs it from lower to higher vertex,
    /// bit 1 = a regular edge whose two faces run it the same way.
    pub(super) edge_flags: Vec<u8>,
    /// First edge id of each vertex's upper neighbours (length V + 1).
    pub(super) edge_start: Vec<usize>,
    pub(super) boundary_faces: Vec<bool>,
    pub(super) inconsistent_edges: Vec<u32>,
}

pub(super) const FORWARD: u8 = 1;
pub(super) const INCONSISTENT: u8 = 2;
/// One (neighbour, face) incidence seen from a vertex, `forward` when the
/// face runs from the vertex to the neighbour.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct Incidence {
    neighbour: u32,
    face: u32,
    forward: bool,
}

/// Runs of equal neighbour in a sorted incidence list: one run per edge at
/// the vertex, as long as the edge's face count.
pub(super) fn runs(buf: &[Incidence]) -> impl Iterator<Item = &[Incidence]> {
    buf.chunk_by(|a, b| a.neighbour == b.neighbour)
}
impl Topology {
    /// The incidences of vertex `v` — (neighbour, face, direction) for both
    /// face neighbours of each of its corners — sorted.
    pub(super) fn gather(&self, v: usize, buf: &mut Vec<Incidence>) {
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
    pub(super) fn edge_data(&self) -> &EdgeData {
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
}
