//! The isotropic Laplacian `Δx_i = Σ_{j∈i*} w_ij (x_j − x_i)`,
//! `w_ij = c_ij / Σ_j c_ij` (paper §3), with uniform, Fujiwara and Desbrun
//! (cotangent) edge costs, linear (weights frozen from the input) or
//! non-linear (recomputed from the current positions).
//!
//! Degenerate cases, all documented and tested, never NaN:
//! * **negative cotangents** (obtuse triangles) are clamped to 0, so every
//!   row of W is a convex combination and steps with 0 < λ ≤ 1 are stable;
//! * **zero-length edges** get Fujiwara cost `1 / max(ℓ, 10⁻¹⁵ d)` (d the
//!   input's bounding-box diagonal), a huge but finite weight;
//! * a vertex whose costs sum to 0 (all cotangents clamped, degenerate
//!   faces) falls back to **uniform** weights;
//! * **isolated** vertices (no neighbour) do not move.
//!
//! Feature vertices smoothed as curves (see [`crate::laplacian::constraints`]) use
//! uniform weights for cotangent costs (cotangents are a surface notion) and
//! 1/length for Fujiwara costs.
//!
//! Speed: a step is one parallel pass over the CSR adjacency. Uniform weights
//! are never stored (`w_ij = 1/|i*|`); non-linear Fujiwara weights are
//! computed inside the step from the current positions whenever the loop
//! refreshes every step (the paper's and Open3D's scheme), so that no weight
//! array is written or read.

use super::pipeline::{self, RowStep, Signal};
use super::{par_fill, par_rows, Smoother};
use crate::error::Result;
use crate::laplacian::constraints::{neighbourhoods, Constraints, Neighbourhoods};
use crate::mesh::geometry::cotangent_weights;
use crate::mesh::graph::Csr;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;
use std::sync::OnceLock;

/// Edge cost `c_ij` of the isotropic Laplacian.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EdgeCost {
    /// `c_ij = 1`: `w_ij = 1 / |i*|` (Taubin's default).
    #[default]
    Uniform,
    /// `c_ij = 1 / ‖x_j − x_i‖` (Fujiwara).
    Fujiwara,
    /// `c_ij = cot α_ij + cot β_ij`, clamped at 0 (Desbrun et al.).
    Cotangent,
}

/// The shortest edge length Fujiwara costs see, `10⁻¹⁵ ×` the bounding-box
/// diagonal (at least the smallest normal f64): coincident vertices get a
/// large finite cost instead of 1/0. The one definition, for the smoother
/// and the spectral matrix alike.
pub fn fujiwara_length_floor(mesh: &Mesh) -> f64 {
    (1e-15 * mesh.bounding_box_diagonal()).max(f64::MIN_POSITIVE)
}

/// Fujiwara's cost `c_ij = 1 / max(‖e‖, floor)` of the edge vector `e`.
#[inline]
pub fn fujiwara_cost(e: DVec3, floor: f64) -> f64 {
    1.0 / e.length().max(floor)
}

/// Cotangent costs `cot α_ij + cot β_ij` per edge of `topology` at
/// `positions`, clamped at 0 (negative ones, across obtuse angles, would
/// make the operator indefinite).
///
/// Shapes: `positions` has one entry per vertex; the result one per edge.
pub fn clamped_cotangent_costs(mesh: &Mesh, topology: &Topology, positions: &[DVec3]) -> Vec<f64> {
    cotangent_weights(mesh, topology, positions)
        .into_iter()
        .map(|c| c.max(0.0))
        .collect()
}

/// The isotropic Laplacian of a mesh's vertex graph under constraints.
#[derive(Debug, Clone)]
pub struct IsotropicLaplacian<'a> {
    mesh: &'a Mesh,
    topology: &'a Topology,
    neighbourhoods: Neighbourhoods<'a>,
    cost: EdgeCost,
    nonlinear: bool,
    /// Normalised weights aligned with the graph, computed on first use
    /// (from the input positions) or by `refresh`; never for uniform costs.
    weights: OnceLock<Vec<f64>>,
    /// Floor of Fujiwara edge lengths: 10⁻¹⁵ × the input's bounding-box
    /// diagonal.
    length_floor: f64,
    /// The rows cut into parts with their rings, for several steps in one
    /// pass ([`blocked`]); built on first use, `None` when they do not pay.
    blocks: OnceLock<Option<blocked::Blocks>>,
}

impl<'a> IsotropicLaplacian<'a> {
    /// Builds the operator with weights computed from the mesh's positions.
    ///
    /// # Errors
    /// When the constraints do not match the mesh.
    ///
    /// # Examples
    /// ```
    /// use meshfilter::{shapes, Topology};
    /// use meshfilter::laplacian::constraints::Constraints;
    /// use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
    /// let mesh = shapes::icosphere(2);
    /// let topology = Topology::new(&mesh);
    /// let op = IsotropicLaplacian::new(&mesh, &topology, EdgeCost::Cotangent, &Constraints::none())?;
    /// // Each row of W sums to 1.
    /// let w = op.weights();
    /// let row: f64 = op.graph().row_range(0).map(|k| w[k]).sum();
    /// assert!((row - 1.0).abs() < 1e-12);
    /// # Ok::<(), meshfilter::Error>(())
    /// ```
    pub fn new(
        mesh: &'a Mesh,
        topology: &'a Topology,
        cost: EdgeCost,
        constraints: &Constraints,
    ) -> Result<Self> {
        let neighbourhoods = neighbourhoods(mesh, topology, constraints)?;
        Ok(Self {
            mesh,
            topology,
            neighbourhoods,
            cost,
            nonlinear: false,
            weights: OnceLock::new(),
            length_floor: fujiwara_length_floor(mesh),
            blocks: OnceLock::new(),
        })
    }

    /// Makes the operator non-linear: weights are recomputed from the current
    /// positions before every step, or every `refresh_every` steps, the
    /// first included (no effect for uniform costs).
    pub fn with_nonlinear(mut self, nonlinear: bool) -> Self {
        self.nonlinear = nonlinear && self.cost != EdgeCost::Uniform;
        self
    }

    /// Sets the shortest edge length Fujiwara costs see (default
    /// [`fujiwara_length_floor`] of the mesh): a tile of a larger mesh
    /// ([`crate::mesh::tiles`]) gives the whole mesh's, so that its weights
    /// are the whole mesh's bits.
    pub fn with_length_floor(mut self, floor: f64) -> Self {
        self.length_floor = floor;
        self
    }

    /// The (restricted) neighbourhoods the operator averages over.
    pub fn graph(&self) -> &Csr {
        &self.neighbourhoods.graph
    }

    /// Normalised weights `w_ij`, aligned with `graph().targets()` (uniform
    /// weights, never stored, are materialised here).
    pub fn weights(&self) -> std::borrow::Cow<'_, [f64]> {
        if self.cost != EdgeCost::Uniform {
            return std::borrow::Cow::Borrowed(self.stored_weights());
        }
        let g = self.graph();
        let mut w = vec![0.0; g.nnz()];
        for v in 0..g.node_count() {
            let d = g.degree(v) as f64;
            g.row_range(v).for_each(|k| w[k] = 1.0 / d);
        }
        std::borrow::Cow::Owned(w)
    }

    /// Vertices that do not move.
    pub fn fixed(&self) -> &[bool] {
        &self.neighbourhoods.fixed
    }

    /// The neighbourhoods after constraints.
    pub fn neighbourhoods(&self) -> &Neighbourhoods<'a> {
        &self.neighbourhoods
    }

    /// The stored weights, computed from the input positions if no refresh
    /// has set them.
    fn stored_weights(&self) -> &[f64] {
        self.weights
            .get_or_init(|| self.compute_weights(self.mesh.positions()))
    }

    fn compute_weights(&self, positions: &[DVec3]) -> Vec<f64> {
        let nb = &self.neighbourhoods;
        let graph = &nb.graph;
        let cotangents: Vec<f64> = match self.cost {
            EdgeCost::Uniform => return Vec::new(),
            EdgeCost::Fujiwara => Vec::new(),
            EdgeCost::Cotangent => clamped_cotangent_costs(self.mesh, self.topology, positions),
        };
        let floor = self.length_floor;
        let cost = self.cost;
        let entry_edges = match cost {
            EdgeCost::Cotangent => nb.entry_edges(),
            _ => &[],
        };
        let mut weights = vec![0.0; graph.nnz()];
        par_rows(graph, &mut weights, |v, row| {
            let range = graph.row_range(v);
            let cost_of = |k: usize| -> f64 {
                match cost {
                    EdgeCost::Cotangent if nb.curve[v] => 1.0,
                    EdgeCost::Cotangent => cotangents[entry_edges[k] as usize],
                    _ => {
                        let j = graph.targets()[k] as usize;
                        fujiwara_cost(positions[j] - positions[v], floor)
                    }
                }
            };
            let total: f64 = range.clone().map(cost_of).sum();
            if total > 0.0 && total.is_finite() {
                for (slot, k) in row.iter_mut().zip(range) {
                    *slot = cost_of(k) / total;
                }
            } else {
                row.fill(1.0 / range.len().max(1) as f64);
            }
        });
        weights
    }

    /// The arrays a step reads, borrowed once per step.
    fn kernel(&self) -> Kernel<'_> {
        let graph: &Csr = &self.neighbourhoods.graph;
        Kernel {
            offsets: graph.offsets(),
            targets: graph.targets(),
            fixed: &self.neighbourhoods.fixed,
            projection: &self.neighbourhoods.projection,
        }
    }

    fn step_with<R: RowStep>(&self, rows: R, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        par_fill(out, |i| rows.row(x, lambda, i));
    }

    /// Both steps of a fused pair with the same row kernel.
    fn pair_with<R: RowStep>(&self, rows: R, x: &[DVec3], l: [f64; 2], out: &mut [DVec3]) {
        pipeline::fused_pair(&rows, x, l[0], l[1], out);
    }
}

/// The arrays of one step: adjacency, fixed vertices, boundary projection.
#[derive(Clone, Copy)]
struct Kernel<'k> {
    offsets: &'k [usize],
    targets: &'k [u32],
    fixed: &'k [bool],
    projection: &'k [Option<DVec3>],
}

impl Kernel<'_> {
    /// Smallest and largest vertex row `i` reads.
    #[inline]
    fn span(&self, i: usize) -> (usize, usize) {
        let row = &self.targets[self.offsets[i]..self.offsets[i + 1]];
        row.iter().fold((i, i), |(lo, hi), &j| {
            (lo.min(j as usize), hi.max(j as usize))
        })
    }

    /// `x_i + λ Δx_i` from the Laplacian `d = Δx_i` computed by `laplacian`
    /// from the row's neighbours, with the boundary projection of paper §6
    /// (`W_ij = w_ij n_i n_iᵀ`) when requested; fixed vertices keep `x_i`.
    #[inline(always)]
    fn row<S: Signal + ?Sized>(
        &self,
        x: &S,
        lambda: f64,
        i: usize,
        laplacian: impl FnOnce(std::ops::Range<usize>, &[u32], DVec3) -> DVec3,
    ) -> DVec3 {
        let xi = x.at(i);
        if self.fixed[i] {
            return xi;
        }
        let range = self.offsets[i]..self.offsets[i + 1];
        let d = laplacian(range.clone(), &self.targets[range], xi);
        let d = match self.projection.get(i) {
            Some(Some(n)) => *n * n.dot(d),
            _ => d,
        };
        xi + lambda * d
    }
}

/// Uniform weights `w_ij = 1/|i*|`, never stored.
#[derive(Clone, Copy)]
struct UniformRows<'k>(Kernel<'k>);

impl RowStep for UniformRows<'_> {
    fn span(&self, i: usize) -> (usize, usize) {
        self.0.span(i)
    }

    #[inline(always)]
    fn row<S: Signal + ?Sized>(&self, x: &S, lambda: f64, i: usize) -> DVec3 {
        self.0.row(x, lambda, i, |_, targets, xi| {
            uniform_laplacian(x, targets, xi)
        })
    }
}

/// `Δx_i` with uniform weights: the mean of the neighbours minus `x_i`.
#[inline(always)]
fn uniform_laplacian<S: Signal + ?Sized>(x: &S, targets: &[u32], xi: DVec3) -> DVec3 {
    let mut sum = DVec3::ZERO;
    for &j in targets {
        sum += x.at(j as usize);
    }
    sum * (1.0 / targets.len().max(1) as f64) - xi
}

/// Weights from the stored array, aligned with the adjacency.
#[derive(Clone, Copy)]
struct StoredRows<'k> {
    kernel: Kernel<'k>,
    weights: &'k [f64],
}

impl RowStep for StoredRows<'_> {
    fn span(&self, i: usize) -> (usize, usize) {
        self.kernel.span(i)
    }

    #[inline(always)]
    fn row<S: Signal + ?Sized>(&self, x: &S, lambda: f64, i: usize) -> DVec3 {
        self.kernel.row(x, lambda, i, |range, targets, xi| {
            let mut d = DVec3::ZERO;
            for (&j, &w) in targets.iter().zip(&self.weights[range]) {
                d += w * (x.at(j as usize) - xi);
            }
            d
        })
    }
}

/// Rows with at most this many neighbours take the lane-wise path of
/// [`FujiwaraRows`]; rows of up to [`SHORT_LANES`] (most vertices of a
/// triangle mesh have 6 neighbours) use fewer lanes, so no square root or
/// division is spent on empty lanes.
const LANES: usize = 8;
/// Lanes of the short path.
const SHORT_LANES: usize = 6;

/// `Σ v_k` as a balanced tree over 6 or 8 lanes (a fixed order,
/// vectorisable).
#[inline(always)]
fn tree_sum<const N: usize>(v: [f64; N]) -> f64 {
    let head = (v[0] + v[1]) + (v[2] + v[3]);
    match N {
        6 => head + (v[4] + v[5]),
        _ => head + ((v[4] + v[5]) + (v[6] + v[7])),
    }
}

/// `[Σ c_k e_k.x, Σ c_k e_k.y, Σ c_k e_k.z, Σ c_k]` over a row of at most
/// `N` neighbours, `c_k = 1/sqrt(max(‖e_k‖², floor²))`, lane-wise over
/// arrays (structure of arrays), which the compiler turns into vector square
/// roots and divisions, the cost of this step; unused lanes carry weight 0.
#[inline(always)]
fn fujiwara_lanes<const N: usize, S: Signal + ?Sized>(
    x: &S,
    targets: &[u32],
    xi: DVec3,
    floor2: f64,
) -> [f64; 4] {
    let (mut ex, mut ey, mut ez) = ([0.0; N], [0.0; N], [0.0; N]);
    let mut live = [0.0; N];
    for (k, &j) in targets.iter().enumerate() {
        let e = x.at(j as usize) - xi;
        (ex[k], ey[k], ez[k], live[k]) = (e.x, e.y, e.z, 1.0);
    }
    let mut c = [0.0; N];
    for k in 0..N {
        let l2 = ex[k] * ex[k] + ey[k] * ey[k] + ez[k] * ez[k];
        let l2 = if l2 > floor2 { l2 } else { floor2 };
        c[k] = live[k] / l2.sqrt();
    }
    let dot = |a: &[f64; N]| {
        let mut p = [0.0; N];
        for k in 0..N {
            p[k] = c[k] * a[k];
        }
        tree_sum(p)
    };
    [dot(&ex), dot(&ey), dot(&ez), tree_sum(c)]
}

/// Fujiwara weights recomputed from the signal itself inside the step:
/// `Δx_i = Σ c_ij (x_j − x_i) / Σ c_ij` with `c_ij = 1/‖x_j − x_i‖` — the
/// refreshed non-linear operator, with no weight array written or read.
#[derive(Clone, Copy)]
struct FujiwaraRows<'k> {
    kernel: Kernel<'k>,
    length_floor: f64,
}

impl RowStep for FujiwaraRows<'_> {
    fn span(&self, i: usize) -> (usize, usize) {
        self.kernel.span(i)
    }

    #[inline(always)]
    fn row<S: Signal + ?Sized>(&self, x: &S, lambda: f64, i: usize) -> DVec3 {
        self.kernel.row(x, lambda, i, |_, targets, xi| {
            let floor = self.length_floor;
            // As in `compute_weights`: costs summing to 0 or overflowing
            // fall back to uniform weights.
            let normalised = |d: DVec3, total: f64| {
                if total > 0.0 && total.is_finite() {
                    d * (1.0 / total)
                } else {
                    uniform_laplacian(x, targets, xi)
                }
            };
            let floor2 = floor * floor;
            // floor² leaves the normal range only for meshes smaller than
            // 1e-139 or larger than 1e169; they take the per-edge path.
            if targets.len() <= LANES && floor2.is_normal() {
                let [dx, dy, dz, total] = if targets.len() <= SHORT_LANES {
                    fujiwara_lanes::<SHORT_LANES, S>(x, targets, xi, floor2)
                } else {
                    fujiwara_lanes::<LANES, S>(x, targets, xi, floor2)
                };
                return normalised(DVec3::new(dx, dy, dz), total);
            }
            let (mut d, mut total) = (DVec3::ZERO, 0.0);
            for &j in targets {
                let e = x.at(j as usize) - xi;
                let c = fujiwara_cost(e, floor);
                d += c * e;
                total += c;
            }
            normalised(d, total)
        })
    }
}

impl Smoother for IsotropicLaplacian<'_> {
    fn node_count(&self) -> usize {
        self.neighbourhoods.fixed.len()
    }

    fn step(&self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        let kernel = self.kernel();
        match self.cost {
            EdgeCost::Uniform => self.step_with(UniformRows(kernel), x, lambda, out),
            _ => {
                let weights = self.stored_weights();
                self.step_with(StoredRows { kernel, weights }, x, lambda, out);
            }
        }
    }

    fn refresh_and_step(&mut self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        match (self.nonlinear, self.cost) {
            // Fused: no weight array is written; a later plain step is never
            // taken without another refresh (refresh_every = 1).
            (true, EdgeCost::Fujiwara) => {
                let rows = FujiwaraRows {
                    kernel: self.kernel(),
                    length_floor: self.length_floor,
                };
                self.step_with(rows, x, lambda, out);
            }
            _ => {
                self.refresh(x);
                self.step(x, lambda, out);
            }
        }
    }

    fn fused_pair(&mut self, x: &[DVec3], l: [f64; 2], refresh: bool, out: &mut [DVec3]) -> bool {
        let stars = self.topology.stars();
        if !pipeline::worth_fusing(self.topology.far_star_entries(), stars.nnz()) {
            return false;
        }
        let kernel = self.kernel();
        match (refresh, self.cost) {
            (true, EdgeCost::Fujiwara) if self.nonlinear => {
                let length_floor = self.length_floor;
                self.pair_with(
                    FujiwaraRows {
                        kernel,
                        length_floor,
                    },
                    x,
                    l,
                    out,
                );
            }
            (true, _) => return false,
            (false, EdgeCost::Uniform) => self.pair_with(UniformRows(kernel), x, l, out),
            (false, _) => {
                let weights = self.stored_weights();
                self.pair_with(StoredRows { kernel, weights }, x, l, out);
            }
        }
        true
    }

    fn fused_steps(&mut self, x: &[DVec3], l: &[f64], refresh: bool, out: &mut [DVec3]) -> usize {
        // Building the parts costs a few steps: not for short schedules.
        if l.len() < 2 || (self.blocks.get().is_none() && l.len() < blocked::MIN_SCHEDULE) {
            return 0;
        }
        let kernel = self.kernel();
        if refresh && !(self.nonlinear && self.cost == EdgeCost::Fujiwara) {
            return 0;
        }
        // In an order with locality (at most 1 % of the entries far apart)
        // fused pairs are faster (docs/performance.md); in one with none
        // (a tenth far apart) the rings are too large to pay.
        let far = self.topology.far_star_entries();
        let nnz = self.topology.stars().nnz();
        let worth = !pipeline::worth_fusing(far, nnz) && far * 10 <= nnz;
        let blocks = self.blocks.get_or_init(|| match worth {
            true => blocked::Blocks::new(&kernel),
            false => None,
        });
        let Some(blocks) = blocks else {
            return 0;
        };
        let l = &l[..l.len().min(blocks.depth())];
        match (refresh, self.cost) {
            (true, _) => {
                let length_floor = self.length_floor;
                blocks.run(
                    &FujiwaraRows {
                        kernel,
                        length_floor,
                    },
                    x,
                    l,
                    out,
                );
            }
            (false, EdgeCost::Uniform) => blocks.run(&UniformRows(kernel), x, l, out),
            (false, _) => {
                let weights = self.stored_weights();
                blocks.run(&StoredRows { kernel, weights }, x, l, out);
            }
        }
        l.len()
    }

    fn is_nonlinear(&self) -> bool {
        self.nonlinear
    }

    fn refresh(&mut self, x: &[DVec3]) {
        if self.nonlinear {
            self.weights = OnceLock::from(self.compute_weights(x));
        }
    }
}

mod blocked;
#[cfg(test)]
mod tests;
