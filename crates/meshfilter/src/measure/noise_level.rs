//! How noisy is a mesh? A robust estimate of the noise from the mesh alone,
//! without a ground truth: the spread of the vertices about local quadric
//! fits, in mean edge lengths along the normal, and the spread of the face
//! normals about the fitted surfaces' normals, in degrees.
//!
//! For each sampled vertex `i` (up to [`SAMPLES`], picked by a hash of
//! their positions; every sum runs in an order fixed by positions, or in
//! fixed point where the order cannot matter, so the result is the same
//! bits on any thread count and any numbering of the mesh):
//!
//! 1. a frame: the normal `n` of the patch (the summed area vectors of the
//!    faces around `i` and its neighbours, which averages the noise out) and
//!    two tangent directions;
//! 2. the quadric `z = a x² + b xy + c y² + d x + e y + f` fitted by least
//!    squares to `i` and its two rings, in that frame with `i` at the
//!    origin;
//! 3. `i`'s residual `r = −f`, divided by `√(1 − h)` where `h` is `i`'s
//!    leverage in the fit (`(XᵀX)⁻¹` at the constant term), so that under
//!    independent noise of deviation σ along the normal the scaled residual
//!    has deviation σ whatever the number of neighbours.
//!
//! σ is `1.4826 × median |r / √(1 − h)|` (the median absolute deviation,
//! which a few outliers do not move), divided by the mean length of the
//! sampled vertices' edges projected on their tangent planes (the noise
//! along the normals barely lengthens those, so the unit is the clean
//! mesh's mean edge). Three passes:
//!
//! - least squares, which gives the scale of the noise;
//! - under strong noise (σ ≥ 0.6), the same with the patch normal from one
//!   ring further out, whose rim the noise tilts less;
//! - robust fits (Tukey's biweight at that scale), in which the points
//!   across a sharp crease or a vertex thrown off by impulsive noise do not
//!   bend the quadric.
//!
//! Impulsive noise (a fraction of the vertices thrown off, the others
//! untouched) leaves most residuals near zero, so the median misses it: a
//! two-scale Gaussian mixture fitted to the robust residuals finds the
//! thrown-off fraction and their deviation when the two scales are far
//! apart ([`NoiseLevel::impulsive_fraction`]).
//!
//! Limits, measured on the repository's meshes (crates/meshfilter-testkit/tests/real_meshes): the
//! estimate cannot go below the mesh's own roughness at the scale of two
//! rings, so on a coarse mesh (cow, beetle) with little noise it reads the
//! triangulation's own deviation from a smooth surface; on a CAD part with
//! very little noise (0.05 mean edges on Fandisk) the creases read as
//! impulsive noise, and so do the sharp parts of some clean, coarse meshes
//! (the clean cow reads 12 % of its vertices thrown off by 0.46 mean
//! edges). Telling those apart by whether the thrown-off vertices come in
//! patches was tried and did not separate them.

use crate::mesh::geometry::area_vector;
use crate::mesh::graph::Csr;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Vertices sampled at most (evenly spaced in index order).
pub const SAMPLES: usize = 4096;

/// Points of a fit at most: the two rings of a vertex of huge valence are
/// cut (in ring order), so the cost per sample stays bounded.
const MAX_POINTS: usize = 192;

/// Faces read for a patch normal at most.
const MAX_NORMAL_FACES: usize = 1024;

/// Normal-distribution consistency factor of the median absolute deviation.
const MAD_TO_SIGMA: f64 = 1.482_602_218_505_602;

/// The noise measured on a mesh ([`estimate_noise`]). Serialised (the
/// plan, `info --json`, Python's `info`) with each unit in its name.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NoiseLevel {
    /// Deviation of the vertices along the normal, in mean edge lengths.
    #[serde(rename = "sigma_mean_edges", serialize_with = "six_digits")]
    pub sigma: f64,
    /// The fraction of the vertices thrown off, when the noise is
    /// impulsive (`sigma` is then their deviation); `None` for noise on
    /// every vertex. Serialised in percent.
    #[serde(rename = "impulsive_percent", serialize_with = "percent")]
    pub impulsive_fraction: Option<f64>,
    /// Median angle between the faces' normals and the fitted surfaces'
    /// normals at the sampled vertices, in degrees.
    #[serde(serialize_with = "six_digits")]
    pub normal_spread_degrees: f64,
    /// The length unit of `sigma`: the mean length of the sampled
    /// vertices' edges projected on their tangent planes, in the mesh's
    /// units.
    #[serde(serialize_with = "six_digits")]
    pub edge_length: f64,
    /// Vertices whose fit entered the estimate.
    #[serde(rename = "sampled_vertices")]
    pub samples: usize,
}

fn percent<S: serde::Serializer>(fraction: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
    match fraction {
        Some(f) => s.serialize_some(&round6(100.0 * f)),
        None => s.serialize_none(),
    }
}

/// A statistic of a few thousand samples, to six significant digits: the
/// last bits of the sums differ between a mesh as read and the CLI's
/// working copy of it, and carry no information.
fn six_digits<S: serde::Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(round6(*value))
}

fn round6(value: f64) -> f64 {
    format!("{value:.5e}").parse().unwrap_or(value)
}

/// One sampled vertex's contribution.
struct Sample {
    /// The vertex.
    vertex: usize,
    /// Leverage-scaled residual along the normal (a length).
    residual: f64,
    /// Mean tangential length of its edges.
    edge: f64,
    /// The fitted surface's normal at the vertex.
    fitted_normal: DVec3,
}

/// One pass of fits: its level (the normal spread not yet measured), the
/// residuals in local edge lengths (sorted), and the samples.
struct Pass {
    level: NoiseLevel,
    relative: Vec<f64>,
    samples: Vec<Sample>,
}

/// Estimates the noise on `mesh` (see the module header). `None` when no
/// vertex has a neighbourhood that supports a fit (fewer than seven points
/// in two rings, or all of them on a line), as on a mesh of a few faces.
pub fn estimate_noise(mesh: &Mesh, topology: &Topology) -> Option<NoiseLevel> {
    let n = mesh.vertex_count();
    let stars = topology.stars();
    let candidates: Vec<usize> = (0..n).filter(|&v| stars.degree(v) >= 2).collect();
    if candidates.is_empty() {
        return None;
    }
    let picked = pick_samples(mesh.positions(), candidates);
    let vertex_faces = topology.vertex_faces();
    let areas = AreaVectors::new(mesh, topology, picked.len());
    let around = |normal_rings: usize| -> Vec<Neighbourhood> {
        picked
            .par_iter()
            .map_init(Scratch::default, |scratch, &v| {
                Neighbourhood::new(mesh, &areas, vertex_faces, v, normal_rings, scratch)
            })
            .flatten()
            .collect()
    };
    let fits = estimate_with;
    // A least-squares pass gives the scale of the noise; a robust pass at
    // that scale then measures it without the creases. The neighbourhoods
    // are gathered once for both.
    let mut hoods = around(NORMAL_RINGS);
    let mut pass = fits(&hoods, None)?;
    if pass.level.sigma >= STRONG_NOISE {
        hoods = around(STRONG_NOISE_NORMAL_RINGS);
        pass = fits(&hoods, None)?;
    }
    if pass.level.sigma > 0.0 {
        if let Some(robust) = fits(&hoods, Some(pass.level.sigma)) {
            pass = robust;
            if let Some((sigma, fraction)) = impulsive_mixture(&pass.relative, pass.level.sigma) {
                pass.level.sigma = sigma;
                pass.level.impulsive_fraction = Some(fraction);
            }
        }
    }
    // The normals' spread of the pass kept (the others' is never read).
    pass.level.normal_spread_degrees =
        normal_spread(&areas, vertex_faces, &pass.samples).to_degrees();
    Some(pass.level)
}

/// The median angle (radians) between the faces around the sampled
/// vertices and the fitted normals there (a median: the same whatever
/// order the samples come in).
fn normal_spread(areas: &AreaVectors, vertex_faces: &Csr, samples: &[Sample]) -> f64 {
    let mut angles: Vec<f64> = samples
        .par_iter()
        .flat_map_iter(|s| {
            vertex_faces.row(s.vertex).iter().filter_map(move |&f| {
                let face_normal = areas.of(f).try_normalize()?;
                Some(face_normal.dot(s.fitted_normal).clamp(-1.0, 1.0).acos())
            })
        })
        .collect();
    median(&mut angles)
}

/// A sample's patch normal sums the area vectors of the faces around the
/// vertices up to this many rings out.
const NORMAL_RINGS: usize = 2;

/// The most rings a neighbourhood reads.
const MAX_RINGS: usize = 3;

/// Above this σ (mean edge lengths) the estimate is made again with the
/// patch normal from [`STRONG_NOISE_NORMAL_RINGS`] rings: under strong
/// noise the rim of a two-ring patch tilts its normal (and the quadric's
/// frame) enough to hide a tenth of the noise, while on smooth, weakly
/// noisy meshes the wider patch would bend the frame away from the
/// vertex's own normal on curved, coarse meshes.
const STRONG_NOISE: f64 = 0.6;

/// The same under strong noise.
const STRONG_NOISE_NORMAL_RINGS: usize = 3;

/// The estimate from fits in the neighbourhoods, robust ones when the
/// noise expected is given (`robust_sigma`, mean edge lengths).
fn estimate_with(hoods: &[Neighbourhood], robust_sigma: Option<f64>) -> Option<Pass> {
    let samples: Vec<Sample> = hoods
        .par_iter()
        .filter_map(|hood| hood.sample(robust_sigma))
        .collect();
    if samples.is_empty() {
        return None;
    }
    // Sums over sorted values: the same bits whatever order the samples
    // come in (the CLI resolves on a renumbered copy of the mesh).
    let mut edges: Vec<f64> = samples.iter().map(|s| s.edge).collect();
    edges.sort_unstable_by(f64::total_cmp);
    let edge = edges.iter().sum::<f64>() / samples.len() as f64;
    if edge.is_nan() || edge <= 0.0 {
        return None;
    }
    let mut residuals: Vec<f64> = samples.iter().map(|s| s.residual.abs()).collect();
    let mut relative: Vec<f64> = samples.iter().map(|s| s.residual / s.edge).collect();
    relative.sort_unstable_by(f64::total_cmp);
    Some(Pass {
        level: NoiseLevel {
            sigma: MAD_TO_SIGMA * median(&mut residuals) / edge,
            impulsive_fraction: None,
            normal_spread_degrees: 0.0,
            edge_length: edge,
            samples: samples.len(),
        },
        relative,
        samples,
    })
}

/// Impulsive noise: a fraction `p` of the vertices thrown off with
/// deviation `s₁`, the others left at the mesh's own roughness `s₀`. The
/// two-scale Gaussian mixture `(1 − p) N(0, s₀²) + p N(0, s₁²)` is fitted
/// to the robust residuals (in local edge lengths) by expectation
/// maximisation; the noise is called impulsive when fewer than
/// [`IMPULSIVE_MAX_FRACTION`] of the vertices carry a deviation at least
/// [`IMPULSIVE_SEPARATION`] times the others'. Returns `(s₁, p)`.
fn impulsive_mixture(relative: &[f64], sigma: f64) -> Option<(f64, f64)> {
    if relative.len() < 64 || sigma.is_nan() || sigma <= 0.0 {
        return None;
    }
    let gauss = |r: f64, s: f64| (-0.5 * (r / s).powi(2)).exp() / s;
    let (mut p, mut s0, mut s1) = (0.3, 0.5 * sigma, 4.0 * sigma);
    // Each residual's share of the wide component: the exponentials on
    // every thread, the sums after them in the residuals' order (the same
    // bits on any thread count).
    let mut share = vec![0.0; relative.len()];
    for _ in 0..EM_ROUNDS {
        share
            .par_chunks_mut(EM_CHUNK)
            .zip(relative.par_chunks(EM_CHUNK))
            .for_each(|(shares, rs)| {
                for (g, &r) in shares.iter_mut().zip(rs) {
                    let a = p * gauss(r, s1);
                    let b = (1.0 - p) * gauss(r, s0);
                    *g = if a + b > 0.0 { a / (a + b) } else { 1.0 };
                }
            });
        let (mut sum_g, mut sum_g_r2, mut sum_h_r2) = (0.0, 0.0, 0.0);
        for (&g, &r) in share.iter().zip(relative) {
            sum_g += g;
            sum_g_r2 += g * r * r;
            sum_h_r2 += (1.0 - g) * r * r;
        }
        let n = relative.len() as f64;
        if !(sum_g > 0.0 && sum_g < n) {
            return None;
        }
        let before = (p, s0, s1);
        p = sum_g / n;
        s1 = (sum_g_r2 / sum_g).sqrt().max(1e-12);
        s0 = (sum_h_r2 / (n - sum_g)).sqrt().max(1e-12);
        if s0 > s1 {
            std::mem::swap(&mut s0, &mut s1);
            p = 1.0 - p;
        }
        // A fixed point to the last bit: every later round would repeat
        // this one.
        if (p, s0, s1) == before {
            break;
        }
    }
    if !(p < IMPULSIVE_MAX_FRACTION && s1 >= IMPULSIVE_SEPARATION * s0) {
        return None;
    }
    // The thrown-off vertices' deviation, from those the mixture gives to
    // them, by their median absolute deviation (the mesh's own outliers,
    // boundary or crease vertices, do not inflate it).
    let mut thrown: Vec<f64> = relative
        .iter()
        .filter(|&&r| p * gauss(r, s1) > (1.0 - p) * gauss(r, s0))
        .map(|r| r.abs())
        .collect();
    // Residuals of N(0, s₁²) beyond the crossing point: their median
    // absolute value overstates s₁; the factor is the median of |N(0, 1)|
    // given |z| > the crossing (in units of s₁), found numerically.
    let crossing = crossing_point(p, s0, s1) / s1;
    let m = median(&mut thrown);
    (m > 0.0).then(|| (m / truncated_median(crossing), p))
}

/// Where `p N(0, s₁²)` overtakes `(1 − p) N(0, s₀²)` (`s₀ < s₁`).
fn crossing_point(p: f64, s0: f64, s1: f64) -> f64 {
    // p/s₁ e^(−r²/2s₁²) = (1 − p)/s₀ e^(−r²/2s₀²)
    let k = 2.0 * (((1.0 - p) * s1) / (p * s0)).ln();
    let inv = 1.0 / (s0 * s0) - 1.0 / (s1 * s1);
    if k > 0.0 && inv > 0.0 {
        (k / inv).sqrt()
    } else {
        0.0
    }
}

/// The median of `|z|`, `z ~ N(0, 1)`, given `|z| > t`.
fn truncated_median(t: f64) -> f64 {
    // Tail probability Q(x) = P(|z| > x) = erfc(x/√2); the median m solves
    // Q(m) = Q(t)/2, found by bisection.
    let tail = |x: f64| erfc(x / std::f64::consts::SQRT_2);
    let target = 0.5 * tail(t);
    let (mut lo, mut hi) = (t, t + 10.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The complementary error function (Numerical Recipes' Chebyshev fit,
/// relative error below 1.2e-7: plenty for a noise level).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Expectation-maximisation rounds of [`impulsive_mixture`].
const EM_ROUNDS: usize = 60;

/// Residuals per task of an expectation step.
const EM_CHUNK: usize = 1024;

/// The largest fraction of thrown-off vertices called impulsive noise.
const IMPULSIVE_MAX_FRACTION: f64 = 0.45;

/// How many times the others' deviation the thrown-off vertices' must be.
const IMPULSIVE_SEPARATION: f64 = 5.0;

/// The median of `values` (reordered); 0 for none.
fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mid = values.len() / 2;
    let (_, m, _) = values.select_nth_unstable_by(mid, f64::total_cmp);
    *m
}

/// Up to [`SAMPLES`] of the `candidates`, chosen and ordered by a hash of
/// their positions: the same vertices, in the same order, however the mesh
/// is numbered (the CLI resolves a plan on a renumbered copy), spread over
/// the whole mesh.
fn pick_samples(positions: &[DVec3], candidates: Vec<usize>) -> Vec<usize> {
    // The key of each candidate computed once (a sort would recompute it
    // per comparison).
    let mut keyed: Vec<((u64, [u64; 3]), usize)> = candidates
        .into_par_iter()
        .map(|v| {
            let q = positions[v];
            let bits = [q.x.to_bits(), q.y.to_bits(), q.z.to_bits()];
            let mut h = 0x9E37_79B9_7F4A_7C15u64;
            for b in bits {
                h = (h ^ b).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                h ^= h >> 31;
            }
            ((h, bits), v)
        })
        .collect();
    if keyed.len() > SAMPLES {
        keyed.select_nth_unstable(SAMPLES);
        keyed.truncate(SAMPLES);
    }
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, v)| v).collect()
}

/// The key that orders points by their coordinates (x, then y, then z,
/// each by `f64::total_cmp`): sums over points in that order come out the
/// same bits whatever the mesh's numbering. Integers, so that a sort
/// compares three `i64` instead of transforming six floats per comparison;
/// the comparisons, hence the sorted order, are `total_cmp`'s.
fn position_key(q: DVec3) -> [i64; 3] {
    // total_cmp's own transform: flip the magnitude bits of negatives.
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        bits ^ ((((bits >> 63) as u64) >> 1) as i64)
    };
    [key(q.x), key(q.y), key(q.z)]
}

/// The faces' area vectors: a table of every face when the fits meet
/// more faces than the mesh has (a small mesh), else each computed when
/// met (a large one); the same values either way.
struct AreaVectors<'a> {
    positions: &'a [DVec3],
    topology: &'a Topology,
    table: Option<Vec<DVec3>>,
}

/// A sampled vertex's patch meets about this many faces (two rings out,
/// each face once per corner; three rings under strong noise, twice
/// that): the table pays off on meshes of fewer faces than the samples
/// meet.
const FACES_MET_PER_SAMPLE: usize = 100;

impl<'a> AreaVectors<'a> {
    fn new(mesh: &'a Mesh, topology: &'a Topology, samples: usize) -> Self {
        let positions = mesh.positions();
        let faces = topology.face_count();
        let table = (faces <= samples * FACES_MET_PER_SAMPLE).then(|| {
            (0..faces)
                .into_par_iter()
                .map(|f| area_vector(positions, topology.face_vertices(f)))
                .collect()
        });
        Self {
            positions,
            topology,
            table,
        }
    }

    fn of(&self, f: u32) -> DVec3 {
        match &self.table {
            Some(table) => table[f as usize],
            None => area_vector(self.positions, self.topology.face_vertices(f as usize)),
        }
    }
}

/// The buffers one thread reuses from one sampled vertex to the next.
#[derive(Default)]
struct Scratch {
    /// The vertex and its rings.
    ring: Vec<u32>,
    /// The area vectors of the faces around the patch, once per corner in
    /// it.
    areas: Vec<DVec3>,
    /// The two rings with their position keys, to sort.
    keyed: Vec<([i64; 3], u32)>,
    /// Tangential lengths of the vertex's edges.
    edges: Vec<f64>,
    /// The fit points relative to the vertex.
    offsets: Vec<DVec3>,
}

/// A sampled vertex's neighbourhood, the same for every pass.
struct Neighbourhood {
    /// The vertex.
    vertex: usize,
    /// The points of the fit (the vertex, then its two rings ordered by
    /// position) in the frame of the patch normal, with their
    /// least-squares quadric.
    frame: Frame,
    /// Mean tangential length of the vertex's edges.
    edge: f64,
}

impl Neighbourhood {
    /// `v`'s neighbourhood, its patch normal from `normal_rings` rings;
    /// `ring` is scratch space. `None` when too few points surround it for
    /// a quadric, or its patch has no area.
    fn new(
        mesh: &Mesh,
        face_areas: &AreaVectors,
        vertex_faces: &Csr,
        v: usize,
        normal_rings: usize,
        scratch: &mut Scratch,
    ) -> Option<Self> {
        let ring = &mut scratch.ring;
        let p = mesh.positions();
        let stars = face_areas.topology.stars();
        // v and its rings, in ring order without repeats: the fit reads two
        // rings, the patch normal `normal_rings`.
        let ends = gather_rings(stars, v, normal_rings.max(2), ring);
        if ends[2] < 7 {
            return None;
        }
        let keyed = &mut scratch.keyed;
        keyed.clear();
        keyed.extend(
            ring[1..ends[2]]
                .iter()
                .map(|&w| (position_key(p[w as usize]), w)),
        );
        keyed.sort_unstable_by_key(|a| a.0);
        for (slot, &(_, w)) in ring[1..ends[2]].iter_mut().zip(keyed.iter()) {
            *slot = w;
        }
        // The patch normal: summed area vectors of the faces around the
        // vertices up to `normal_rings` rings out, a sum that depends only
        // on the patch's rim, so the noise inside cancels.
        // A face counts once per corner in the patch. The sum is taken in
        // fixed point ([`order_free_sum`]): the same bits in any order, so
        // the faces need no sorting to make it independent of the mesh's
        // numbering.
        let areas = &mut scratch.areas;
        areas.clear();
        'faces: for &w in &ring[..ends[normal_rings]] {
            for &f in vertex_faces.row(w as usize) {
                if areas.len() == MAX_NORMAL_FACES {
                    break 'faces;
                }
                areas.push(face_areas.of(f));
            }
        }
        let sum = order_free_sum(areas);
        let normal = sum.try_normalize()?;
        let origin = p[v];
        // Tangential edge lengths of v's edges: the length unit.
        let one_ring = stars.row(v);
        let edges = &mut scratch.edges;
        edges.clear();
        edges.extend(one_ring.iter().map(|&w| {
            let d = p[w as usize] - origin;
            (d - d.dot(normal) * normal).length()
        }));
        edges.sort_unstable_by(f64::total_cmp);
        let edge = edges.iter().sum::<f64>() / one_ring.len() as f64;
        if edge.is_nan() || edge <= 0.0 {
            return None;
        }
        let offsets = &mut scratch.offsets;
        offsets.clear();
        offsets.extend(ring[..ends[2]].iter().map(|&w| p[w as usize] - origin));
        Some(Neighbourhood {
            vertex: v,
            frame: Frame::new(offsets, normal)?,
            edge,
        })
    }

    /// The fit here, robust when the noise expected is given.
    fn sample(&self, robust_sigma: Option<f64>) -> Option<Sample> {
        let fit = self.frame.fit(robust_sigma.map(|s| s * self.edge))?;
        Some(Sample {
            vertex: self.vertex,
            residual: fit.residual,
            edge: self.edge,
            fitted_normal: fit.fitted_normal,
        })
    }
}

/// Gathers `v` and its rings up to `rings` into `out` (ring order, no
/// repeats, at most [`MAX_POINTS`] vertices) and returns where each ring
/// ends: `out[..ends[k]]` is `v` and its rings up to `k`.
fn gather_rings(stars: &Csr, v: usize, rings: usize, out: &mut Vec<u32>) -> [usize; MAX_RINGS + 1] {
    debug_assert!(rings <= MAX_RINGS);
    out.clear();
    out.push(v as u32);
    let mut ends = [1; MAX_RINGS + 1];
    let mut start = 0;
    // The neighbours of ring k lie in rings k − 1 to k + 1: only those
    // are searched for repeats.
    let mut searched = 0;
    for ring in 0..rings {
        let end = out.len();
        for k in start..end {
            for &w in stars.row(out[k] as usize) {
                if out.len() < MAX_POINTS && !out[searched..].contains(&w) {
                    out.push(w);
                }
            }
        }
        searched = start;
        start = end;
        ends[ring + 1] = out.len();
    }
    ends
}

#[cfg(test)]
mod tests;

mod fit;
mod order_free;
use fit::Frame;
use order_free::order_free_sum;
