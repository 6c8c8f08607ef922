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
use glam::DVec3;
use rayon::prelude::*;

/// ε of R(P): keeps a patch without variation finite.
const EPSILON: f64 = 1e-9;

/// Patches up to this size (with their padding) gather their normals on
/// the stack.
const LOCAL: usize = 64;

/// Pairs of normals compared at a time in a patch's spread (vector lanes).
const LANES: usize = 4;

/// The patches of every face and what their consistency needs, both fixed
/// by the connectivity.
#[derive(Debug, Clone)]
pub(crate) struct Guidance {
    /// Per face: the faces sharing a vertex with it (sorted, not itself):
    /// its patch is that row with the face put in its place
    /// ([`Guidance::patch_faces`]), read so rather than stored (a second
    /// graph of 13 entries a face: 104 MB on 2·10⁶ faces).
    ring: Csr,
    /// Faces sharing an edge (uncut).
    dual: Csr,
    /// Per patch: its inner edges as entries (a, b), a < b, of the dual
    /// graph, whose jumps φ are computed once per refresh for all patches.
    inner: Csr,
}

/// What [`Guidance::compute`] keeps between calls: every patch's result
/// and every dual entry's jump φ.
#[derive(Debug, Clone, Default)]
pub(crate) struct GuidanceScratch {
    patches: Vec<(f64, DVec3)>,
    jumps: Vec<f64>,
}

impl Guidance {
    /// `ring`: the faces sharing a vertex with each face (not the face
    /// itself; windowed around vertices of many faces, so every patch is
    /// small); `dual`: the faces sharing an edge.
    pub(crate) fn new(ring: Csr, dual: Csr) -> Self {
        let n = ring.node_count();
        // Inner edges: a dual-graph pair (a, b), a < b, both in the patch.
        let dual_offsets = dual.offsets();
        let inner = Csr::from_rows_par(
            n,
            || (),
            |_, f, out| {
                let row = ring.row(f);
                let in_patch = |b: u32| b as usize == f || row.binary_search(&b).is_ok();
                for a in patch_faces(row, f) {
                    let a = a as usize;
                    for (k, &b) in dual.row(a).iter().enumerate() {
                        if b as usize > a && in_patch(b) {
                            out.push((dual_offsets[a] + k) as u32);
                        }
                    }
                }
            },
        );
        Self { ring, dual, inner }
    }

    /// Face f's patch in increasing order: its ring with f in its place.
    #[inline(always)]
    fn patch_faces(&self, f: usize) -> impl Iterator<Item = u32> + '_ {
        patch_faces(self.ring.row(f), f)
    }

    /// [`Guidance::patch`] of the faces `first..first + out.len()`.
    #[inline(always)]
    fn patches_into(
        &self,
        normals: &[DVec3],
        areas: &[f64],
        jumps: &[f64],
        first: usize,
        out: &mut [(f64, DVec3)],
    ) {
        // One stack buffer for the chunk's patches (zeroed once, not once
        // per patch).
        let mut local = [[0.0f64; LOCAL]; 3];
        for (k, s) in out.iter_mut().enumerate() {
            *s = self.patch(normals, areas, jumps, first + k, &mut local);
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
        let k = self.ring.row(f).len() + 1;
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
        for (l, a) in self.patch_faces(f).enumerate() {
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
        let n = self.ring.node_count();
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
        scratch.patches.resize(n, (0.0, DVec3::ZERO));
        scratch
            .patches
            .par_chunks_mut(512)
            .enumerate()
            .for_each(|(c, chunk)| {
                with_vector_units(
                    #[inline(always)]
                    || self.patches_into(normals, areas, jumps, c * 512, chunk),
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
                for j in self.patch_faces(i) {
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

/// The patch of face `f` whose ring (faces sharing a vertex, sorted, never
/// `f` itself) is `row`: the row with `f` in its place.
#[inline(always)]
fn patch_faces(row: &[u32], f: usize) -> impl Iterator<Item = u32> + '_ {
    let at = row.partition_point(|&g| (g as usize) < f);
    row[..at]
        .iter()
        .copied()
        .chain(std::iter::once(f as u32))
        .chain(row[at..].iter().copied())
}

/// The most faces a radius neighbourhood of `radius` mean adjacent
/// centroid distances keeps: eight times what a disk of that radius holds
/// on a regular triangle mesh (about πr² faces), and at least 256. On a
/// regular mesh it never binds (the wide scale's radius 3 reaches about
/// 30 faces). Where faces differ wildly in size (a fan-triangulated cap of
/// 10⁴ slivers beside long wall triangles, whose edges set the unit), a
/// disk of that radius held about 10³ faces for each face, and guided
/// filtering of a 40,000-face cylinder took 4.3 GB.
pub(crate) fn radius_cap(radius: f64) -> usize {
    let regular = std::f64::consts::PI * radius * radius;
    ((8.0 * regular).ceil() as usize).max(256)
}

/// Per face, the faces (not itself) whose centroids lie within `radius`
/// of its own, reached through `ring` (faces sharing a vertex) over faces
/// that are themselves within the radius: the reference code's
/// breadth-first search. Of more than `cap` such faces, the `cap` nearest
/// (ties by index). Sorted rows.
pub(crate) fn radius_neighbourhoods(
    ring: &Csr,
    centroids: &[DVec3],
    radius: f64,
    cap: usize,
) -> Csr {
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
            let row = &mut out[start..];
            if row.len() > cap {
                let key = |g: &u32| ((centroids[*g as usize] - centroids[i]).length_squared(), *g);
                row.select_nth_unstable_by(cap, |a, b| {
                    let (ka, kb) = (key(a), key(b));
                    ka.0.total_cmp(&kb.0).then(ka.1.cmp(&kb.1))
                });
                out.truncate(start + cap);
            }
            out[start..].sort_unstable();
        },
    )
}

/// The most steps through `ring` (faces sharing a vertex) that the
/// search of [`radius_neighbourhoods`] takes from any face to a face it
/// reaches (within the radius, over faces within it): how far a radius
/// neighbourhood reaches across the mesh, for the halos of tiles
/// ([`crate::denoise::tiled`]). 0 for a mesh whose faces reach no other.
pub(crate) fn radius_reach(ring: &Csr, centroids: &[DVec3], radius: f64) -> usize {
    let n = ring.node_count();
    let r2 = radius * radius;
    (0..n)
        .into_par_iter()
        .map_init(
            || (vec![u32::MAX; n], Vec::new()),
            |(seen, queue): &mut (Vec<u32>, Vec<(u32, u32)>), i| {
                let stamp = i as u32;
                seen[i] = stamp;
                queue.clear();
                queue.push((stamp, 0));
                let (mut head, mut deepest) = (0, 0);
                while head < queue.len() {
                    let (f, hops) = queue[head];
                    head += 1;
                    deepest = deepest.max(hops);
                    for &g in ring.row(f as usize) {
                        let g = g as usize;
                        if seen[g] != stamp {
                            seen[g] = stamp;
                            if (centroids[g] - centroids[i]).length_squared() <= r2 {
                                queue.push((g as u32, hops + 1));
                            }
                        }
                    }
                }
                deepest as usize
            },
        )
        .max()
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::laplacian::ring::{vertex_ring_graph, FAN_REACH};
    use crate::measure::noise::{add_noise, NoiseDirection};
    use crate::mesh::geometry::{face_areas, face_normals};
    use crate::mesh::topology::Topology;
    use crate::mesh::Mesh;

    /// A closed cylinder whose caps are fans of `n` triangles around one
    /// vertex each (valence n), with noise of `sigma` mean edge lengths.
    fn fan_capped_cylinder(n: usize, sigma: f64) -> Mesh {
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
        let x = add_noise(&mesh, &t, sigma, NoiseDirection::Normal, None, 7).unwrap();
        mesh.with_positions(x).unwrap()
    }

    #[test]
    fn patches_stay_small_around_big_fans_and_guidance_is_a_unit_normal() {
        // Noise of 10⁻⁴ mean edges (the edges are the spokes and the walls,
        // of length 1; the rim's are 1.3·10⁻³).
        let mesh = fan_capped_cylinder(5000, 1e-4);
        let topology = Topology::new(&mesh);
        let ring = vertex_ring_graph(&topology, &|_| false);
        let guidance = Guidance::new(ring, topology.dual_graph_without(|_| false).0);
        // A cap face: its hub window (2·FAN_REACH faces), itself, and the
        // wall faces at its two rim vertices (three each, one of them
        // shared with a neighbour's rim vertex).
        let largest = (0..mesh.face_count())
            .map(|f| guidance.patch_faces(f).count())
            .max()
            .unwrap();
        assert!(largest <= 2 * FAN_REACH + 1 + 6, "{largest}");
        let (normals, areas) = (face_normals(&mesh), face_areas(&mesh));
        let mut scratch = GuidanceScratch::default();
        let mut out = vec![DVec3::ZERO; mesh.face_count()];
        guidance.compute(&normals, &areas, &mut scratch, &mut out);
        for (f, g) in out.iter().enumerate() {
            assert!((g.length() - 1.0).abs() < 1e-12, "face {f}: {g}");
        }
        // The caps' guidance stays on the cap's side: the top cap's
        // normal is +z, up to the noise.
        let top = (0..mesh.face_count()).step_by(4);
        for f in top {
            assert!(out[f].z > 0.5, "face {f}: {}", out[f]);
        }
    }
}

#[cfg(test)]
mod radius_tests {
    use super::*;
    use crate::laplacian::ring::vertex_ring_graph;
    use crate::mesh::geometry::face_centroids;
    use crate::mesh::topology::Topology;
    use crate::shapes;

    #[test]
    fn the_cap_never_binds_at_usual_radii_and_keeps_the_nearest_faces() {
        assert_eq!(radius_cap(2.0), 256);
        assert_eq!(radius_cap(10.0), 2514);
        // A fan of 2,000 faces: every centroid is within 2 of every other,
        // and 256 are kept, those nearest around the hub.
        let mesh = shapes::fan(2000);
        let topology = Topology::new(&mesh);
        let ring = vertex_ring_graph(&topology, &|_| false);
        let c = face_centroids(&mesh);
        let all = radius_neighbourhoods(&ring, &c, 2.0, usize::MAX);
        assert_eq!(all.row(0).len(), 1999);
        let capped = radius_neighbourhoods(&ring, &c, 2.0, 256);
        for i in [0usize, 777] {
            let row = capped.row(i);
            assert_eq!(row.len(), 256);
            let far = row
                .iter()
                .map(|&g| (c[g as usize] - c[i]).length())
                .fold(0.0f64, f64::max);
            let near = all
                .row(i)
                .iter()
                .filter(|g| !row.contains(g))
                .map(|&g| (c[g as usize] - c[i]).length())
                .fold(f64::INFINITY, f64::min);
            assert!(
                far <= near,
                "face {i}: kept one at {far}, left one at {near}"
            );
        }
        // On a regular mesh at the wide scale's radius nothing is cut.
        let sphere = shapes::icosphere(4);
        let topology = Topology::new(&sphere);
        let ring = vertex_ring_graph(&topology, &|_| false);
        let c = face_centroids(&sphere);
        // The unit: the mean distance between edge-adjacent centroids.
        let pairs: Vec<f64> = (0..topology.edges().len())
            .map(|e| topology.edge_faces().row(e))
            .map(|fs| (c[fs[0] as usize] - c[fs[1] as usize]).length())
            .collect();
        let unit = pairs.iter().sum::<f64>() / pairs.len() as f64;
        let a = radius_neighbourhoods(&ring, &c, 3.0 * unit, usize::MAX);
        let b = radius_neighbourhoods(&ring, &c, 3.0 * unit, radius_cap(3.0));
        assert_eq!(a.targets(), b.targets());
        assert!(a.row(0).len() < 64, "{}", a.row(0).len());
    }
}
