//! How noisy is a mesh? A robust estimate of the noise from the mesh alone,
//! without a ground truth: the spread of the vertices about local quadric
//! fits, in mean edge lengths along the normal, and the spread of the face
//! normals about the fitted surfaces' normals, in degrees.
//!
//! For each sampled vertex `i` (the first [`FIRST_SAMPLES`] of up to
//! [`SAMPLES`] picked by a hash of their positions, all of them when the
//! noise looks impulsive; every sum runs in an order fixed by positions, or in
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

/// Vertices sampled at most (picked by a hash of their positions).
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
    let around = |vertices: &[usize], normal_rings: usize| -> Vec<Neighbourhood> {
        vertices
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
    // are gathered once for both. The first FIRST_SAMPLES samples measure
    // noise on every vertex well; all of them are used when the noise
    // looks impulsive, where the mixture needs the thrown-off fraction
    // sampled more densely. (The samples come in hash order, so the first
    // ones are themselves a sample spread over the mesh.)
    let first = picked.len().min(FIRST_SAMPLES);
    let mut rings = NORMAL_RINGS;
    let mut hoods = around(&picked[..first], rings);
    let mut pass = fits(&hoods, None)?;
    if pass.level.sigma >= STRONG_NOISE {
        rings = STRONG_NOISE_NORMAL_RINGS;
        hoods = around(&picked[..first], rings);
        pass = fits(&hoods, None)?;
    }
    let (mut pass, maybe_impulsive) = robust_level(&hoods, pass);
    if maybe_impulsive && first < picked.len() {
        hoods.extend(around(&picked[first..], rings));
        if let Some(all) = fits(&hoods, None) {
            pass = robust_level(&hoods, all).0;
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
    let mut cosines: Vec<f64> = samples
        .par_iter()
        .flat_map_iter(|s| {
            vertex_faces.row(s.vertex).iter().filter_map(move |&f| {
                let face_normal = areas.of(f).try_normalize()?;
                Some(face_normal.dot(s.fitted_normal).clamp(-1.0, 1.0))
            })
        })
        .collect();
    if cosines.is_empty() {
        return 0.0;
    }
    // acos decreases: the median angle is the acos of the cosine at the
    // mirrored rank (one acos instead of one per face).
    let mirrored = cosines.len() - 1 - cosines.len() / 2;
    let (_, c, _) = cosines.select_nth_unstable_by(mirrored, f64::total_cmp);
    c.acos()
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

/// The robust pass at the scale of the least-squares pass `ls`, and
/// impulsive noise found in it: the pass kept, and whether the noise may
/// be impulsive (the mixture's scales at least [`SUGGESTED_SEPARATION`]
/// apart), which asks for more samples.
fn robust_level(hoods: &[Neighbourhood], ls: Pass) -> (Pass, bool) {
    if ls.level.sigma.is_nan() || ls.level.sigma <= 0.0 {
        return (ls, false);
    }
    let Some(mut pass) = estimate_with(hoods, Some(ls.level.sigma)) else {
        return (ls, false);
    };
    let Some(mixture) = Mixture::fit(&pass.relative, pass.level.sigma) else {
        return (pass, false);
    };
    if let Some((sigma, fraction)) = mixture.thrown_off(&pass.relative) {
        pass.level.sigma = sigma;
        pass.level.impulsive_fraction = Some(fraction);
    }
    (pass, mixture.separated(SUGGESTED_SEPARATION))
}

/// Samples the estimate is made on first; all [`SAMPLES`] when the noise
/// may be impulsive. On the repository's meshes (the real-mesh tests) the
/// noise on every vertex reads as well from 2048 samples as from 4096,
/// while the fraction of thrown-off vertices and their deviation need
/// 4096 to stay within a fifth of the truth.
pub const FIRST_SAMPLES: usize = 2048;

/// The mixture's scales at least this far apart on the first samples ask
/// for all of them: impulsive noise reads 5.2–30 there, noise on every
/// vertex 1.3–4.7 (the clean cow's roughness at 0.05 mean edges), on the
/// repository's meshes.
const SUGGESTED_SEPARATION: f64 = 3.0;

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
mod mixture;
mod order_free;
use fit::Frame;
use mixture::Mixture;
use order_free::order_free_sum;
