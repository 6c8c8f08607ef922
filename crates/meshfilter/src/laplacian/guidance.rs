//! Guidance normals and geometric neighbourhoods of guided mesh normal
//! filtering (Zhang, Deng, Zhang, Bouaziz, Liu, "Guided Mesh Normal
//! Filtering", Pacific Graphics 2015, §4), for the sphere filter's
//! [`NormalWeights::Guided`](super::sphere::NormalWeights::Guided) mode.
//!
//! Every face `f` has a *patch* `P_f`: the face and the faces sharing a
//! vertex with it. A patch's consistency (smaller is flatter) is
//!
//! ```text
//! H(P) = D(P) · R(P),   D(P) = max_{a,b ∈ P} ‖n_a − n_b‖,
//! R(P) = max_{e ∈ E_P} φ(e) / (ε + Σ_{e ∈ E_P} φ(e)),   φ(e) = ‖n_a − n_b‖
//! ```
//!
//! over the patch's inner edges `E_P` (edges between two of its faces),
//! ε = 10⁻⁹: D is large across a feature, R is small when the variation is
//! spread evenly (noise) and large when it sits on one sharp line. The
//! guidance normal `g_i` is the area-weighted mean normal of the most
//! consistent patch containing face i (the patches `P_j`, j ∈ P_i). It
//! comes from one side of a nearby edge only, so the range kernel
//! `exp(−‖g_i − g_j‖²/2σ_r²)` does not average across edges even where
//! noise makes the faces' own normals disagree.
//!
//! The filter's neighbourhood Ω_i (the reference code's "geometrical"
//! default) is every face whose centroid lies within a radius of c_i,
//! reached from i through faces sharing a vertex.

use crate::laplacian::exp::with_vector_units;
use crate::mesh::graph::Csr;
use crate::mesh::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// ε of R(P): keeps a patch without variation finite.
const EPSILON: f64 = 1e-9;

/// Patches up to this size (with their padding) gather their normals on
/// the stack.
const LOCAL: usize = 64;

/// Pairs of normals compared at a time in a patch's spread (vector lanes).
const LANES: usize = 4;

/// Vertices with more faces than this have their star's spread computed
/// once per refresh for the large patches that hold the whole star (see
/// [`LargePatch`]).
const BIG_STAR: usize = 48;

/// The patches of every face and what their consistency needs, both fixed
/// by the connectivity.
#[derive(Debug, Clone)]
pub(crate) struct Guidance {
    /// Per face: its patch, sorted (the face itself included).
    patches: Csr,
    /// Faces sharing an edge (uncut).
    dual: Csr,
    /// Per patch: its inner edges as entries (a, b), a < b, of the dual
    /// graph, whose jumps φ are computed once per refresh for all patches.
    inner: Csr,
    /// The patches that hold a whole big vertex star, by face
    /// (`large_of[f]`: an index into `large`, or `u32::MAX`).
    large_of: Vec<u32>,
    large: Vec<LargePatch>,
    /// The big vertices' stars (their faces, sorted), each star's
    /// spread computed once per refresh.
    big_stars: Vec<Vec<u32>>,
}

/// A patch holding whole stars of big vertices (a fan around a vertex of
/// high valence: a fan-triangulated cap or disk). Its spread
/// `D(P)² = max ‖n_a − n_b‖²` over the pairs of P is the same maximum
/// taken over a cover of P: within each star (computed once per refresh
/// for every patch that holds it), within the rest, and between every two
/// of those parts. The pairs compared fall from O(k²) per patch to the
/// cross terms, which on a fan of N faces is O(N) instead of O(N²) (O(N³)
/// for all its patches): the same maximum of the same values, bit for bit.
#[derive(Debug, Clone)]
struct LargePatch {
    /// Indices into [`Guidance::big_stars`] of the stars the patch holds.
    stars: Vec<u32>,
    /// The patch's faces in none of those stars.
    rest: Vec<u32>,
}

/// What [`Guidance::compute`] keeps between calls: every patch's result
/// and every dual entry's jump φ.
#[derive(Debug, Clone, Default)]
pub(crate) struct GuidanceScratch {
    patches: Vec<(f64, DVec3)>,
    jumps: Vec<f64>,
    star_spreads: Vec<f64>,
}

impl Guidance {
    /// `ring`: the faces sharing a vertex with each face (not the face
    /// itself); `dual`: the faces sharing an edge; `topology`: the mesh's
    /// (its vertex stars, for the large patches).
    pub(crate) fn new(ring: &Csr, dual: Csr, topology: &Topology) -> Self {
        let n = ring.node_count();
        let patches = Csr::from_rows_par(
            n,
            || (),
            |_, i, out| {
                // The ring is sorted and never holds the face itself.
                let row = ring.row(i);
                let at = row.partition_point(|&g| (g as usize) < i);
                out.extend_from_slice(&row[..at]);
                out.push(i as u32);
                out.extend_from_slice(&row[at..]);
            },
        );
        // Inner edges: a dual-graph pair (a, b), a < b, both in the patch.
        let dual_offsets = dual.offsets();
        let inner = Csr::from_rows_par(
            n,
            || (),
            |_, f, out| {
                let faces = patches.row(f);
                for &a in faces {
                    let a = a as usize;
                    for (k, &b) in dual.row(a).iter().enumerate() {
                        if b as usize > a && faces.binary_search(&b).is_ok() {
                            out.push((dual_offsets[a] + k) as u32);
                        }
                    }
                }
            },
        );
        let (large_of, large, big_stars) = large_patches(&patches, topology);
        Self {
            patches,
            dual,
            inner,
            large_of,
            large,
            big_stars,
        }
    }

    /// [`Guidance::patch`] of the faces `first..first + out.len()`.
    #[inline(always)]
    fn patches_into(
        &self,
        normals: &[DVec3],
        areas: &[f64],
        jumps: &[f64],
        star_spreads: &[f64],
        first: usize,
        out: &mut [(f64, DVec3)],
    ) {
        // One stack buffer for the chunk's patches (zeroed once, not once
        // per patch).
        let mut local = [[0.0f64; LOCAL]; 3];
        for (k, s) in out.iter_mut().enumerate() {
            let f = first + k;
            *s = match self.large_of.get(f) {
                Some(&l) if l != u32::MAX => {
                    let spread = self.large[l as usize].spread(self, normals, star_spreads);
                    self.finish(normals, areas, jumps, f, spread)
                }
                _ => self.patch(normals, areas, jumps, f, &mut local),
            };
        }
    }

    /// Area-weighted mean normal and consistency H of face f's patch.
    #[inline(always)]
    fn patch(
        &self,
        normals: &[DVec3],
        areas: &[f64],
        jumps: &[f64],
        f: usize,
        local: &mut [[f64; LOCAL]; 3],
    ) -> (f64, DVec3) {
        let faces = self.patches.row(f);
        let k = faces.len();
        // The patch's normals by coordinate, padded with copies of the
        // first one to a whole number of lanes past every start (a copy
        // adds only pairs already there); every entry used is written.
        let len = k + LANES - 1;
        let mut heap = Vec::new();
        let [xs, ys, zs]: [&mut [f64]; 3] = if len <= LOCAL {
            let [a, b, c] = local;
            [&mut a[..len], &mut b[..len], &mut c[..len]]
        } else {
            heap.resize(3 * len, 0.0);
            let (a, rest) = heap.split_at_mut(len);
            let (b, c) = rest.split_at_mut(len);
            [a, b, c]
        };
        let mut mean = DVec3::ZERO;
        for (l, &a) in faces.iter().enumerate() {
            let n = normals[a as usize];
            (xs[l], ys[l], zs[l]) = (n.x, n.y, n.z);
            mean += areas[a as usize] * n;
        }
        for l in k..len {
            (xs[l], ys[l], zs[l]) = (xs[0], ys[0], zs[0]);
        }
        // max ‖n_a − n_b‖² over the pairs a < b, LANES values of b at a
        // time (one running maximum per lane).
        let mut spread = [0.0f64; LANES];
        for a in 0..k {
            let (ax, ay, az) = (xs[a], ys[a], zs[a]);
            for b in (a + 1..k).step_by(LANES) {
                let bx: &[f64; LANES] = xs[b..b + LANES].try_into().expect("padded");
                let by: &[f64; LANES] = ys[b..b + LANES].try_into().expect("padded");
                let bz: &[f64; LANES] = zs[b..b + LANES].try_into().expect("padded");
                for l in 0..LANES {
                    let (dx, dy, dz) = (ax - bx[l], ay - by[l], az - bz[l]);
                    let d = dx * dx + dy * dy + dz * dz;
                    spread[l] = if d > spread[l] { d } else { spread[l] };
                }
            }
        }
        let spread = spread.iter().fold(0.0f64, |m, &d| m.max(d));
        self.consistency(jumps, f, spread, mean)
    }

    /// H and the mean normal of a large patch, its spread given.
    fn finish(
        &self,
        normals: &[DVec3],
        areas: &[f64],
        jumps: &[f64],
        f: usize,
        spread: f64,
    ) -> (f64, DVec3) {
        let mut mean = DVec3::ZERO;
        for &a in self.patches.row(f) {
            mean += areas[a as usize] * normals[a as usize];
        }
        self.consistency(jumps, f, spread, mean)
    }

    /// H = D · R of patch f from its squared spread, with its (not yet
    /// normalised) area-weighted mean normal.
    #[inline(always)]
    fn consistency(&self, jumps: &[f64], f: usize, spread: f64, mean: DVec3) -> (f64, DVec3) {
        let (mut largest, mut total) = (0.0f64, 0.0);
        for &e in self.inner.row(f) {
            let jump = jumps[e as usize];
            largest = largest.max(jump);
            total += jump;
        }
        let consistency = spread.sqrt() * largest / (total + EPSILON);
        (consistency, mean.normalize_or_zero())
    }

    /// The guidance normal of every face from the current `normals` and
    /// the face `areas` (written into `out`; `scratch` holds the patches'
    /// results and the jumps).
    pub(crate) fn compute(
        &self,
        normals: &[DVec3],
        areas: &[f64],
        scratch: &mut GuidanceScratch,
        out: &mut [DVec3],
    ) {
        let n = self.patches.node_count();
        // φ(e) = ‖n_a − n_b‖ of every edge, once for all the patches.
        let dual = &self.dual;
        scratch.jumps.resize(dual.nnz(), 0.0);
        super::par_rows(dual, &mut scratch.jumps, |a, row| {
            let na = normals[a];
            for (o, &b) in row.iter_mut().zip(dual.row(a)) {
                *o = (na - normals[b as usize]).length();
            }
        });
        let jumps = &scratch.jumps;
        // Each big star's spread, once for all the patches that hold it.
        scratch.star_spreads.resize(self.big_stars.len(), 0.0);
        scratch
            .star_spreads
            .par_iter_mut()
            .zip(&self.big_stars)
            .for_each(|(s, star)| *s = within(normals, star));
        let star_spreads = &scratch.star_spreads;
        scratch.patches.resize(n, (0.0, DVec3::ZERO));
        scratch
            .patches
            .par_chunks_mut(512)
            .enumerate()
            .for_each(|(c, chunk)| {
                with_vector_units(
                    #[inline(always)]
                    || self.patches_into(normals, areas, jumps, star_spreads, c * 512, chunk),
                )
            });
        let patches = &scratch.patches;
        out.par_iter_mut()
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, g)| {
                // The first most consistent candidate, in index order
                // (a select, not a branch: which one wins is data).
                let (mut best, mut at) = (f64::INFINITY, usize::MAX);
                for &j in self.patches.row(i) {
                    let j = j as usize;
                    let better = patches[j].0 < best;
                    best = if better { patches[j].0 } else { best };
                    at = if better { j } else { at };
                }
                *g = if at == usize::MAX {
                    normals[i]
                } else {
                    patches[at].1
                };
            });
    }
}

impl LargePatch {
    /// max ‖n_a − n_b‖² over the pairs of the patch, by its cover.
    fn spread(&self, g: &Guidance, normals: &[DVec3], star_spreads: &[f64]) -> f64 {
        let mut d = within(normals, &self.rest);
        for (k, &s) in self.stars.iter().enumerate() {
            let star = &g.big_stars[s as usize];
            d = d.max(star_spreads[s as usize]);
            d = d.max(between(normals, star, &self.rest));
            for &t in &self.stars[k + 1..] {
                d = d.max(between(normals, star, &g.big_stars[t as usize]));
            }
        }
        d
    }
}

/// ‖n_a − n_b‖², the one expression of every spread.
#[inline(always)]
fn squared_gap(a: DVec3, b: DVec3) -> f64 {
    let (dx, dy, dz) = (a.x - b.x, a.y - b.y, a.z - b.z);
    dx * dx + dy * dy + dz * dz
}

/// max ‖n_a − n_b‖² over the pairs of `faces` (0 for fewer than two).
fn within(normals: &[DVec3], faces: &[u32]) -> f64 {
    let mut d = 0.0f64;
    for (k, &a) in faces.iter().enumerate() {
        let na = normals[a as usize];
        for &b in &faces[k + 1..] {
            d = d.max(squared_gap(na, normals[b as usize]));
        }
    }
    d
}

/// max ‖n_a − n_b‖² over a ∈ `xs`, b ∈ `ys`.
fn between(normals: &[DVec3], xs: &[u32], ys: &[u32]) -> f64 {
    let mut d = 0.0f64;
    for &a in xs {
        let na = normals[a as usize];
        for &b in ys {
            d = d.max(squared_gap(na, normals[b as usize]));
        }
    }
    d
}

/// The large patches of [`Guidance`]: those holding the whole star of at
/// least one vertex with more than [`BIG_STAR`] faces, with their covers;
/// and those stars. Empty on a mesh without such a vertex.
fn large_patches(patches: &Csr, topology: &Topology) -> (Vec<u32>, Vec<LargePatch>, Vec<Vec<u32>>) {
    let vertex_faces = topology.vertex_faces();
    let big: Vec<usize> = (0..vertex_faces.node_count())
        .filter(|&v| vertex_faces.row(v).len() > BIG_STAR)
        .collect();
    if big.is_empty() {
        return (Vec::new(), Vec::new(), Vec::new());
    }
    let mut star_index = std::collections::HashMap::new();
    let big_stars: Vec<Vec<u32>> = big
        .iter()
        .enumerate()
        .map(|(k, &v)| {
            star_index.insert(v, k as u32);
            vertex_faces.row(v).to_vec()
        })
        .collect();
    let n = patches.node_count();
    let mut large_of = vec![u32::MAX; n];
    let mut large = Vec::new();
    for (f, slot) in large_of.iter_mut().enumerate() {
        let faces = patches.row(f);
        // The big stars wholly inside the patch (sorted merge test).
        let stars: Vec<u32> = topology
            .face_vertices(f)
            .iter()
            .filter_map(|&v| star_index.get(&(v as usize)).copied())
            .filter(|&s| {
                let star = &big_stars[s as usize];
                star.iter().all(|g| faces.binary_search(g).is_ok())
            })
            .collect();
        if stars.is_empty() {
            continue;
        }
        let rest = faces
            .iter()
            .copied()
            .filter(|g| {
                !stars
                    .iter()
                    .any(|&s| big_stars[s as usize].binary_search(g).is_ok())
            })
            .collect();
        *slot = large.len() as u32;
        large.push(LargePatch { stars, rest });
    }
    (large_of, large, big_stars)
}

/// Per face, the faces (not itself) whose centroids lie within `radius`
/// of its own, reached through `ring` (faces sharing a vertex) over faces
/// that are themselves within the radius: the reference code's
/// breadth-first search. Sorted rows.
pub(crate) fn radius_neighbourhoods(ring: &Csr, centroids: &[DVec3], radius: f64) -> Csr {
    let n = ring.node_count();
    let r2 = radius * radius;
    // A thread's rows share one visit-stamp array (stamp = the face).
    Csr::from_rows_par(
        n,
        || (vec![u32::MAX; n], Vec::new()),
        |(seen, queue), i, out| {
            let start = out.len();
            let stamp = i as u32;
            seen[i] = stamp;
            queue.clear();
            queue.push(stamp);
            let mut head = 0;
            while head < queue.len() {
                let f = queue[head] as usize;
                head += 1;
                for &g in ring.row(f) {
                    let g = g as usize;
                    if seen[g] != stamp {
                        seen[g] = stamp;
                        if (centroids[g] - centroids[i]).length_squared() <= r2 {
                            queue.push(g as u32);
                            out.push(g as u32);
                        }
                    }
                }
            }
            out[start..].sort_unstable();
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::mesh::geometry::{face_areas, face_normals};
    use crate::mesh::Mesh;

    /// A closed cylinder whose caps are fans of `n` triangles around one
    /// vertex each (valence n), with noise.
    fn fan_capped_cylinder(n: usize) -> Mesh {
        let ring = |z: f64| {
            (0..n).map(move |k| {
                let t = std::f64::consts::TAU * k as f64 / n as f64;
                DVec3::new(t.cos(), t.sin(), z)
            })
        };
        let mut p = vec![DVec3::ZERO];
        p.extend(ring(0.0));
        p.extend(ring(-1.0));
        p.push(DVec3::new(0.0, 0.0, -1.0));
        let (top, bottom, low) = (0u32, 2 * n as u32 + 1, |k: usize| (1 + n + k % n) as u32);
        let up = |k: usize| (1 + k % n) as u32;
        let mut faces = Vec::new();
        for k in 0..n {
            faces.push([top, up(k), up(k + 1)]);
            faces.push([up(k), low(k), low(k + 1)]);
            faces.push([up(k), low(k + 1), up(k + 1)]);
            faces.push([bottom, low(k + 1), low(k)]);
        }
        let mesh = Mesh::from_faces(p, &faces).unwrap();
        let t = Topology::new(&mesh);
        let x = add_noise(&mesh, &t, 0.2, NoiseDirection::Normal, None, 7).unwrap();
        mesh.with_positions(x).unwrap()
    }

    #[test]
    fn large_patches_give_the_guidance_of_all_pairs_compared_bit_for_bit() {
        let mesh = fan_capped_cylinder(150);
        let topology = Topology::new(&mesh);
        let ring = super::super::ring::vertex_ring_graph(&topology, &|_| false);
        let dual = topology.dual_graph_without(|_| false).0;
        let fast = Guidance::new(&ring, dual, &topology);
        // Both caps' fans: every cap face's patch holds a whole big star.
        assert_eq!(fast.big_stars.len(), 2);
        assert_eq!(fast.large.len(), 2 * 150);
        let plain = Guidance {
            large_of: Vec::new(),
            large: Vec::new(),
            big_stars: Vec::new(),
            ..fast.clone()
        };
        let (normals, areas) = (face_normals(&mesh), face_areas(&mesh));
        let run = |g: &Guidance| {
            let mut scratch = GuidanceScratch::default();
            let mut out = vec![DVec3::ZERO; mesh.face_count()];
            g.compute(&normals, &areas, &mut scratch, &mut out);
            (out, scratch.patches)
        };
        let ((fast_out, fast_patches), (plain_out, plain_patches)) = (run(&fast), run(&plain));
        assert_eq!(fast_out, plain_out);
        // The spreads themselves, patch by patch.
        assert_eq!(fast_patches, plain_patches);
    }
}
