//! Face-normal filtering on the unit sphere (paper §8–§9, Fig. 7).
//!
//! Face normals are a signal on the dual graph. The sphere Laplacian step
//! rotates each normal towards the weighted mean of its neighbours:
//!
//! ```text
//! m_i = Σ_j w_ij n_j,   n_i ← R(λ n_i × m_i) n_i        (eq. 17, §9)
//! ```
//!
//! Because ω = λ n_i × m_i is orthogonal to n_i, the rotation has the closed
//! form `n_i ← c n_i + λ t_i` with `t_i = m_i − (m_i·n_i) n_i` (the tangent
//! part of the mean) and `c = √(1 − λ²‖t_i‖²)`: unit length by construction,
//! no matrix needed. It needs `|λ|·‖t_i‖ ≤ 1`, always true for |λ| ≤ 1
//! because `‖m_i‖ ≤ 1`; for larger |λ| the rotation is **clamped to 90°**
//! (`n_i ← sign(λ) t_i/‖t_i‖`), so every step is a rotation and never NaN.
//! The result is renormalised (one Newton step) to remove rounding drift.
//!
//! * **Degenerate faces** have normal exactly 0 (eq. 21). They take no part
//!   in their neighbours' means (the weights are renormalised over non-zero
//!   neighbours), and a zero normal is filled with its neighbours' mean
//!   direction when that mean is non-zero.
//! * **Fixed faces** keep their normals bit-for-bit.
//! * **Creases** are cut out of the neighbourhoods, so normals do not diffuse
//!   across them.
//!
//! Weights (dual-graph edge costs, normalised per face): uniform (the
//! paper's), face area `A_j`, or bilateral (Zheng et al. 2011)
//! `A_j · exp(−‖c_i − c_j‖²/2σ_c²) · exp(−‖n_i − n_j‖²/2σ_s²)`, non-linear:
//! recomputed from the current normals. Neighbourhoods: faces sharing an
//! edge (the dual graph) or faces sharing a vertex (a ring), in both cases
//! without crossing a crease.

use super::guidance::{self, Guidance, GuidanceScratch};
use super::ring::vertex_ring_graph;
pub use super::ring::{check_vertex_ring_work, VertexRingWork, FAN_REACH, FAN_WINDOW_ABOVE};
use super::Smoother;
use crate::error::{invalid, Error, Num, Result};
use crate::laplacian::constraints::FaceConstraints;
use crate::mesh::geometry::{
    face_areas_into, face_centroids, face_centroids_into, face_normals, normalize_or_zero,
};
use crate::mesh::graph::Csr;
use crate::mesh::reduce::sum_by;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Default σ_s of the bilateral weights (Zheng et al. 2011).
pub const DEFAULT_SIGMA_S: f64 = 0.35;

/// Dual-graph edge costs of the sphere Laplacian.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum NormalWeights {
    /// `w_ij = 1/|i*|` (the paper's).
    #[default]
    Uniform,
    /// `w_ij ∝ A_j`, the neighbour's area.
    Area,
    /// `w_ij ∝ A_j exp(−‖c_i − c_j‖²/2σ_c²) exp(−‖n_i − n_j‖²/2σ_s²)`,
    /// recomputed from the current normals (non-linear). `sigma_c: None`
    /// means the mean distance between centroids of edge-adjacent faces.
    Bilateral {
        /// Spatial scale (in mesh units), or `None` for the default.
        sigma_c: Option<f64>,
        /// Range scale (on normal differences).
        sigma_s: f64,
    },
    /// Guided normal filtering (Zhang et al. 2015): `w_ij ∝ A_j
    /// exp(−‖c_i − c_j‖²/2σ_s²) exp(−‖g_i − g_j‖²/2σ_r²)` with the face
    /// itself in the mean (weight A_i), g the guidance normals of the
    /// most consistent patches, recomputed from the current normals before
    /// every step (Zhang et al.'s §4: the mean normal of the patch with the
    /// smallest max-normal-difference × relative edge saliency).
    ///
    /// The reference code replaces each normal by the normalised weighted
    /// mean; here the mean drives the sphere step (λ = 1 rotates n_i by
    /// asin‖t_i‖ towards it, eq. 17). The sphere step is the
    /// better of the two (docs/quality.md).
    Guided {
        /// Spatial σ_s, in mean distances between the centroids of
        /// edge-adjacent faces ([`DEFAULT_GUIDED_SIGMA_S`]).
        sigma_s: f64,
        /// Range σ_r, on guidance-normal differences ([`DEFAULT_SIGMA_R`]).
        sigma_r: f64,
    },
}

/// Default σ_s of [`NormalWeights::Guided`] (the reference code's: one
/// mean distance between adjacent face centroids).
pub const DEFAULT_GUIDED_SIGMA_S: f64 = 1.0;

/// Default σ_r of [`NormalWeights::Guided`] (Zhang et al. 2015).
pub const DEFAULT_SIGMA_R: f64 = 0.35;

/// Default radius of [`FaceNeighbours::Radius`] for the guided weights
/// (the reference code's: two mean distances between adjacent centroids).
pub const DEFAULT_GUIDED_RADIUS: f64 = 2.0;

/// Which faces are neighbours.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum FaceNeighbours {
    /// Faces sharing an edge: the paper's dual graph.
    #[default]
    Edge,
    /// Faces sharing a vertex, reached around it without crossing a crease.
    Vertex,
    /// Faces whose centroids lie within this many mean distances between
    /// adjacent centroids, reached through faces sharing a vertex (and
    /// within the radius themselves) without crossing a crease: the
    /// geometric neighbourhood of guided normal filtering.
    Radius(f64),
}

/// The Laplacian of face normals on the unit sphere.
#[derive(Debug, Clone)]
pub struct SphereLaplacian {
    graph: Csr,
    fixed: Vec<bool>,
    weights: NormalWeights,
    /// Bilateral: the spatial kernel's exponent `−‖c_i − c_j‖²/2σ_c²` per
    /// entry (guided: computed in each refresh). Bilateral and guided: the
    /// face areas A_j.
    spatial: Vec<f64>,
    areas: Vec<f64>,
    /// Bilateral and guided: the face centroids the spatial term was
    /// computed from (kept as a buffer for the next update).
    centroids: Vec<DVec3>,
    /// `−1/2σ_c²` (0 when σ_c = 0).
    spatial_scale: f64,
    /// Current per-entry costs (area or bilateral); empty for uniform.
    costs: Vec<f64>,
    sigma_c: f64,
    /// Guided only: the patches and the guidance normals with their
    /// scratch space (each face's own weight in its mean is `areas[i]`).
    guidance: Option<Guidance>,
    guides: Vec<DVec3>,
    patch_scratch: GuidanceScratch,
    /// Bilateral only: the normals its range term was last taken from,
    /// when the weights are computed inside the step (below).
    range: Vec<DVec3>,
    /// True after [`Smoother::refresh_and_step`]: the weights of a
    /// non-linear mode are then computed inside each step from the stored
    /// range signal (`guides` or `range`) and `costs` is stale.
    inline_weights: bool,
    /// Means over a whole mesh given to the operator of one of its tiles.
    units: WholeMeshUnits,
}

/// The mean distances between adjacent face centroids that the weights
/// take as their unit, when they are given rather than measured on the
/// operator's own mesh: a tile of a mesh ([`crate::denoise::tiled`]) must
/// use the whole mesh's, or its weights differ from the whole mesh's.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct WholeMeshUnits {
    /// The unit of a [`FaceNeighbours::Radius`], measured on the mesh the
    /// neighbourhoods are found on.
    pub radius: Option<f64>,
    /// The unit of the spatial kernel (σ_c of the default bilateral scale,
    /// σ_s times it for guided weights), measured on the mesh of
    /// [`SphereLaplacian::update_geometry`].
    pub spatial: Option<f64>,
}

impl SphereLaplacian {
    /// Builds the operator for `mesh`'s faces. Bilateral weights start from
    /// the mesh's own face normals (the loop refreshes them from the current
    /// normals before every step).
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] when a mask does not match the mesh;
    /// [`Error::InvalidParameter`] for a σ that is not positive and finite.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{shapes, Topology, mesh::geometry};
    /// use meshfilter::filter::Filter;
    /// use meshfilter::laplacian::constraints::FaceConstraints;
    /// use meshfilter::laplacian::sphere::{SphereLaplacian, NormalWeights, FaceNeighbours};
    /// use meshfilter::filter::smooth::{apply_filter, LoopOptions};
    /// let mesh = shapes::icosphere(2);
    /// let topology = Topology::new(&mesh);
    /// let mut op = SphereLaplacian::new(&mesh, &topology, NormalWeights::Uniform,
    ///     FaceNeighbours::Edge, &FaceConstraints::none())?;
    /// let mut n = geometry::face_normals(&mesh);
    /// apply_filter(&mut op, &mut n, &Filter::laplacian(0.5, 4)?, LoopOptions::default(), &mut |_| {})?;
    /// assert!(n.iter().all(|v| (v.length() - 1.0).abs() < 1e-12));
    /// # Ok::<(), meshfilter::Error>(())
    /// ```
    pub fn new(
        mesh: &Mesh,
        topology: &Topology,
        weights: NormalWeights,
        neighbours: FaceNeighbours,
        constraints: &FaceConstraints,
    ) -> Result<Self> {
        let units = WholeMeshUnits::default();
        Self::build(
            mesh,
            topology,
            weights,
            neighbours,
            constraints,
            true,
            units,
        )
    }

    /// [`SphereLaplacian::new`], the weights of a non-linear mode computed
    /// only when `refresh`: the smoothing loop with its default options
    /// refreshes them before every step, so [`crate::denoise`] leaves them
    /// to that first refresh instead of computing them twice (guided
    /// weights cost a guidance pass).
    pub(crate) fn build(
        mesh: &Mesh,
        topology: &Topology,
        weights: NormalWeights,
        neighbours: FaceNeighbours,
        constraints: &FaceConstraints,
        refresh: bool,
        units: WholeMeshUnits,
    ) -> Result<Self> {
        let nf = mesh.face_count();
        check_mask("fixed-face mask", &constraints.fixed, nf)?;
        check_mask(
            "crease-edge mask",
            &constraints.creases,
            topology.edges().len(),
        )?;
        let cut = |e: usize| constraints.creases.get(e).copied().unwrap_or(false);
        let guided = matches!(weights, NormalWeights::Guided { .. });
        if needs_vertex_ring(weights, neighbours) {
            check_vertex_ring_work(mesh)?;
        }
        let mut ring = (guided || neighbours != FaceNeighbours::Edge)
            .then(|| vertex_ring_graph(topology, &cut));
        let graph = match neighbours {
            FaceNeighbours::Edge => topology.dual_graph_without(cut).0,
            FaceNeighbours::Vertex if guided => ring.clone().expect("built"),
            FaceNeighbours::Vertex => ring.take().expect("built"),
            FaceNeighbours::Radius(r) => {
                if !(r > 0.0 && r.is_finite()) {
                    return Err(invalid(
                        "radius",
                        format!("must be positive and finite, got {}", Num(r)),
                    ));
                }
                let c = face_centroids(mesh);
                let unit = units
                    .radius
                    .unwrap_or_else(|| mean_adjacent_centroid_distance(topology, &c));
                let around = ring.as_ref().expect("built");
                guidance::radius_neighbourhoods(around, &c, r * unit, guidance::radius_cap(r))
            }
        };
        let fixed = if constraints.fixed.is_empty() {
            vec![false; nf]
        } else {
            constraints.fixed.clone()
        };
        let mut op = Self {
            graph,
            fixed,
            weights,
            spatial: Vec::new(),
            areas: Vec::new(),
            centroids: Vec::new(),
            spatial_scale: 0.0,
            costs: Vec::new(),
            sigma_c: 0.0,
            guidance: None,
            guides: Vec::new(),
            patch_scratch: GuidanceScratch::default(),
            range: Vec::new(),
            inline_weights: false,
            units,
        };
        let positive = |name: &'static str, value: f64| {
            if value > 0.0 && value.is_finite() {
                Ok(())
            } else {
                Err(invalid(
                    name,
                    format!("must be positive and finite, got {}", Num(value)),
                ))
            }
        };
        match weights {
            NormalWeights::Uniform | NormalWeights::Area => {}
            NormalWeights::Bilateral { sigma_c, sigma_s } => {
                positive("sigma_s", sigma_s)?;
                if let Some(s) = sigma_c {
                    positive("sigma_c", s)?;
                }
            }
            NormalWeights::Guided { sigma_s, sigma_r } => {
                positive("sigma_s", sigma_s)?;
                positive("sigma_r", sigma_r)?;
                let ring = ring.unwrap_or_else(|| vertex_ring_graph(topology, &cut));
                let dual = topology.dual_graph_without(cut).0;
                op.guidance = Some(Guidance::new(ring, dual));
            }
        }
        op.update_geometry(mesh, topology);
        if refresh && op.is_nonlinear() {
            op.refresh(&face_normals(mesh));
        }
        Ok(op)
    }

    /// Re-derives the geometric part of the weights (face areas, centroid
    /// distances, the default spatial σ) from `mesh`'s positions, keeping
    /// the neighbourhoods: for rounds of filtering and integration
    /// ([`crate::denoise::DenoiseOptions::rounds`]) on a mesh whose
    /// vertices moved. `mesh` must have the connectivity the operator was
    /// built for. The range terms follow at the next refresh.
    pub fn update_geometry(&mut self, mesh: &Mesh, topology: &Topology) {
        // Every buffer is refilled in place: in the rounds of a denoise
        // the geometry changes every round, and fresh allocations of this
        // size cost a page fault per 4 KiB.
        match self.weights {
            NormalWeights::Uniform => return,
            NormalWeights::Area => {
                face_areas_into(mesh, &mut self.areas);
                let (g, areas) = (&self.graph, &self.areas);
                fill_entries(g, &mut self.costs, |_, j| areas[j]);
                return;
            }
            NormalWeights::Bilateral { .. } | NormalWeights::Guided { .. } => {}
        }
        face_centroids_into(mesh, &mut self.centroids);
        let unit = || {
            self.units
                .spatial
                .unwrap_or_else(|| mean_adjacent_centroid_distance(topology, &self.centroids))
        };
        self.sigma_c = match self.weights {
            NormalWeights::Bilateral {
                sigma_c: Some(s), ..
            } => s,
            NormalWeights::Guided { sigma_s, .. } => sigma_s * unit(),
            _ => unit(),
        };
        // −‖c_i − c_j‖²/2σ² per entry (0 when σ = 0: all centroids
        // coincide, and the spatial term is 1). The kernel's exponential
        // is taken with the range term's, in one [`exp_in_place`] per
        // refresh.
        let two_s2 = 2.0 * self.sigma_c * self.sigma_c;
        self.spatial_scale = if two_s2 > 0.0 { -1.0 / two_s2 } else { 0.0 };
        // Stored for bilateral weights, whose many steps share one
        // geometry; guided filtering takes one step per round by default,
        // and computes the exponents in its refresh instead (1M faces: 84
        // MB less, the same bits).
        if !matches!(self.weights, NormalWeights::Guided { .. }) {
            let (g, c, scale) = (&self.graph, &self.centroids, self.spatial_scale);
            fill_entries(g, &mut self.spatial, |i, j| {
                (c[i] - c[j]).length_squared() * scale
            });
        }
        face_areas_into(mesh, &mut self.areas);
    }

    /// The face neighbourhoods (after cutting creases).
    pub fn graph(&self) -> &Csr {
        &self.graph
    }

    /// Faces whose normals do not change.
    pub fn fixed(&self) -> &[bool] {
        &self.fixed
    }

    /// The spatial σ in use, in mesh units (bilateral and guided weights;
    /// 0 otherwise).
    pub fn sigma_c(&self) -> f64 {
        self.sigma_c
    }
}

/// `out[e] = f(i, j)` for every entry e = (i, j) of `graph`, in parallel,
/// `out` resized to the entry count first (its allocation reused).
fn fill_entries(graph: &Csr, out: &mut Vec<f64>, f: impl Fn(usize, usize) -> f64 + Sync) {
    out.resize(graph.nnz(), 0.0);
    super::par_rows(graph, out, |i, row| {
        for (o, &j) in row.iter_mut().zip(graph.row(i)) {
            *o = f(i, j as usize);
        }
    });
}

impl SphereLaplacian {
    /// The rotated normal of face `i` for one step of size `lambda`.
    #[inline]
    fn step_at(&self, n: &[DVec3], i: usize, lambda: f64) -> DVec3 {
        let ni = n[i];
        if self.fixed[i] {
            return ni;
        }
        let range = self.graph.row_range(i);
        let targets = &self.graph.targets()[range.clone()];
        // Guided: the face itself is in the mean, with weight A_i.
        let (mut m, mut total) = self.own_term(i, ni);
        if self.costs.is_empty() {
            // Uniform: a zero normal adds nothing to the sum, only the count
            // must skip it.
            for &j in targets {
                let nj = n[j as usize];
                m += nj;
                total += f64::from(u8::from(nj != DVec3::ZERO));
            }
        } else {
            for (&j, &w) in targets.iter().zip(&self.costs[range]) {
                let nj = n[j as usize];
                if nj != DVec3::ZERO {
                    m += w * nj;
                    total += w;
                }
            }
        }
        finish_step(ni, m, total, lambda)
    }

    /// The weight of face `i` itself in its own mean (guided weights:
    /// A_i, unless its normal `ni` is zero), as the running sum and total
    /// a step starts from.
    #[inline(always)]
    fn own_term(&self, i: usize, ni: DVec3) -> (DVec3, f64) {
        let guided = matches!(self.weights, NormalWeights::Guided { .. });
        if guided && ni != DVec3::ZERO {
            let a = self.areas[i];
            (a * ni, a)
        } else {
            (DVec3::ZERO, 0.0)
        }
    }
}

/// The end of a sphere step for a face of normal `ni`: the mean `m /
/// total` of its neighbours (0 without weight), the rotation towards it
/// ([`rotate_towards`]), or, for a degenerate face, its direction.
#[inline(always)]
fn finish_step(ni: DVec3, m: DVec3, total: f64, lambda: f64) -> DVec3 {
    let m = if total > 0.0 && total.is_finite() {
        m * (1.0 / total)
    } else {
        DVec3::ZERO
    };
    if ni == DVec3::ZERO {
        // A degenerate face takes its neighbours' mean direction.
        return normalize_or_zero(m);
    }
    rotate_towards(ni, m, lambda)
}

/// One sphere step for a unit normal `n` towards the mean `m`: the closed
/// form of `R(λ n × m) n`, clamped to a quarter turn when `|λ|‖t‖ > 1`.
#[inline]
pub fn rotate_towards(n: DVec3, m: DVec3, lambda: f64) -> DVec3 {
    let t = m - m.dot(n) * n;
    let s2 = lambda * lambda * t.length_squared();
    let out = if s2 < 1.0 {
        (1.0 - s2).sqrt() * n + lambda * t
    } else {
        lambda.signum() * t
    };
    // |out| = 1 up to rounding: one Newton step of 1/√(|out|²) removes the
    // rounding drift without a square root or a division.
    let len2 = out.length_squared();
    if (len2 - 1.0).abs() < 1e-6 {
        out * (1.5 - 0.5 * len2)
    } else if len2 > 0.0 && len2.is_finite() {
        out / len2.sqrt()
    } else {
        n
    }
}

impl Smoother for SphereLaplacian {
    fn node_count(&self) -> usize {
        self.fixed.len()
    }

    fn step(&self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        if self.inline_weights {
            // The weights of the last refresh, from its range signal.
            let range = match self.weights {
                NormalWeights::Guided { .. } => &self.guides,
                _ => &self.range,
            };
            self.step_weighing(x, range, lambda, out);
        } else {
            super::par_fill(out, |i| self.step_at(x, i, lambda));
        }
    }

    /// Bilateral and guided weights: the refresh keeps only the range
    /// signal (guided: computes the guidance normals), and the step
    /// computes each weight where it uses it (`weights.rs`).
    fn refresh_and_step(&mut self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        match (self.weights, &self.guidance) {
            (NormalWeights::Bilateral { .. }, _) => {
                // The range signal is the normals themselves: read from one
                // array (half the cache a second copy would take), kept for
                // a later step without a refresh.
                self.step_weighing(x, x, lambda, out);
                let mut range = std::mem::take(&mut self.range);
                super::copy_into(x, &mut range);
                self.range = range;
            }
            (NormalWeights::Guided { .. }, Some(guidance)) => {
                let mut guides = std::mem::take(&mut self.guides);
                guides.resize(x.len(), DVec3::ZERO);
                guidance.compute(x, &self.areas, &mut self.patch_scratch, &mut guides);
                self.step_weighing(x, &guides, lambda, out);
                self.guides = guides;
            }
            _ => {
                self.refresh(x);
                self.step(x, lambda, out);
                return;
            }
        }
        self.inline_weights = true;
    }

    fn is_nonlinear(&self) -> bool {
        matches!(
            self.weights,
            NormalWeights::Bilateral { .. } | NormalWeights::Guided { .. }
        )
    }

    fn has_linear_polynomials(&self) -> bool {
        false
    }

    fn refresh(&mut self, x: &[DVec3]) {
        self.inline_weights = false;
        match (self.weights, &self.guidance) {
            // Range term from the current normals.
            (NormalWeights::Bilateral { .. }, _) => self.set_range_costs(x),
            // Range term on the guidance normals of the current normals.
            (NormalWeights::Guided { .. }, Some(guidance)) => {
                let mut guides = std::mem::take(&mut self.guides);
                guides.resize(x.len(), DVec3::ZERO);
                guidance.compute(x, &self.areas, &mut self.patch_scratch, &mut guides);
                self.set_range_costs(&guides);
                self.guides = guides;
            }
            _ => {}
        }
    }
}

fn check_mask(what: &'static str, mask: &[bool], expected: usize) -> Result<()> {
    if !mask.is_empty() && mask.len() != expected {
        return Err(Error::SizeMismatch {
            what,
            found: mask.len(),
            expected,
        });
    }
    Ok(())
}

/// Mean distance between the centroids of faces that share a regular edge
/// (0 when there is no such pair): the default σ_c of the bilateral weights.
///
/// Shapes: `centroids` has one entry per face.
pub fn mean_adjacent_centroid_distance(topology: &Topology, centroids: &[DVec3]) -> f64 {
    let dual = topology.dual_graph();
    let count = dual.nnz();
    let sum: f64 = sum_by(dual.node_count(), |i| {
        dual.row(i)
            .iter()
            .map(|&j| (centroids[i] - centroids[j as usize]).length())
            .fold(0.0, |s, d| s + d)
    });
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}

/// True when the filter builds the graph of faces sharing a vertex (each
/// face's fans around its vertices): guided weights (their patches) and
/// the vertex and radius neighbourhoods.
pub fn needs_vertex_ring(weights: NormalWeights, neighbours: FaceNeighbours) -> bool {
    matches!(weights, NormalWeights::Guided { .. }) || neighbours != FaceNeighbours::Edge
}

#[cfg(test)]
mod tests;
mod tiles;
mod weights;

pub use tiles::{filter_normals_tiled, SphereSetup, TiledNormals};
