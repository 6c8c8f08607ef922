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
//! Feature vertices smoothed as curves (see [`crate::constraints`]) use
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
use crate::constraints::{neighbourhoods, Constraints, Neighbourhoods};
use crate::error::Result;
use crate::geometry::cotangent_weights;
use crate::graph::Csr;
use crate::mesh::Mesh;
use crate::topology::Topology;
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
    /// use meshfilter::constraints::Constraints;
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
        })
    }

    /// Makes the operator non-linear: weights are recomputed from the current
    /// positions before every step, or every `refresh_every` steps, the
    /// first included (no effect for uniform costs).
    pub fn with_nonlinear(mut self, nonlinear: bool) -> Self {
        self.nonlinear = nonlinear && self.cost != EdgeCost::Uniform;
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
    #[inline]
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

    #[inline]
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

    #[inline]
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

    #[inline]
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

    fn is_nonlinear(&self) -> bool {
        self.nonlinear
    }

    fn refresh(&mut self, x: &[DVec3]) {
        if self.nonlinear {
            self.weights = OnceLock::from(self.compute_weights(x));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::BoundaryMode;
    use crate::filter::{Filter, Window};
    use crate::shapes;
    use crate::smooth::{apply_filter, LoopOptions};

    fn run(op: &mut IsotropicLaplacian, x: &[DVec3], f: &Filter) -> Vec<DVec3> {
        let mut y = x.to_vec();
        apply_filter(op, &mut y, f, LoopOptions::default(), &mut |_| {}).unwrap();
        y
    }

    fn max_diff(a: &[DVec3], b: &[DVec3]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| (*p - *q).length())
            .fold(0.0, f64::max)
    }

    fn filters() -> Vec<Filter> {
        vec![
            Filter::laplacian(0.5, 5).unwrap(),
            Filter::taubin(0.6307, -0.6732, 6).unwrap(),
            Filter::list(vec![0.2, -0.3, 0.9]).unwrap(),
            Filter::windowed_sinc(0.1, 10, Window::Nuttall).unwrap(),
        ]
    }

    fn noisy_sphere() -> Mesh {
        let m = shapes::icosphere(2);
        let p = m
            .positions()
            .iter()
            .enumerate()
            .map(|(i, p)| *p * (1.0 + 0.05 * ((i * 7919 % 13) as f64 / 13.0 - 0.5)))
            .collect();
        m.with_positions(p).unwrap()
    }

    /// The loop's fused λ|μ pairs give exactly the steps taken one by one,
    /// for every weight source and constraint kind, on a mesh large enough
    /// for several pipeline parts and with "far" edges (the torus wraps
    /// around, joining the first and last rings).
    #[test]
    fn fused_pairs_equal_single_steps() {
        let m = shapes::torus(120, 500);
        let t = Topology::new(&m);
        assert!(t.far_star_entries() > 0);
        assert!(pipeline::worth_fusing(
            t.far_star_entries(),
            t.stars().nnz()
        ));
        let mut fixed = vec![false; m.vertex_count()];
        fixed.iter_mut().step_by(97).for_each(|f| *f = true);
        let constrained = Constraints {
            fixed,
            ..Constraints::none()
        };
        let lambdas = [0.6307, -0.6732, 0.6307, -0.6732, 0.5];
        for c in [Constraints::none(), constrained] {
            for (cost, nonlinear) in [
                (EdgeCost::Uniform, false),
                (EdgeCost::Cotangent, false),
                (EdgeCost::Fujiwara, true),
            ] {
                let mut op = IsotropicLaplacian::new(&m, &t, cost, &c)
                    .unwrap()
                    .with_nonlinear(nonlinear);
                let mut fused = m.positions().to_vec();
                crate::smooth::run_schedule(
                    &mut op,
                    &mut fused,
                    &lambdas,
                    LoopOptions::default(),
                    &mut |_| {},
                )
                .unwrap();
                let mut single = m.positions().to_vec();
                let mut next = single.clone();
                for &l in &lambdas {
                    op.refresh_and_step(&single, l, &mut next);
                    std::mem::swap(&mut single, &mut next);
                }
                assert_eq!(fused, single, "{cost:?}");
            }
        }
    }

    /// A shuffled vertex order has mostly far edges: the operator declines
    /// to fuse (the loop then takes single steps), with the same result as
    /// the unshuffled mesh, permuted.
    #[test]
    fn shuffled_order_is_not_fused_and_gives_the_same_result() {
        let m = shapes::torus(60, 80);
        let n = m.vertex_count();
        // A fixed pseudo-random permutation: new index of old vertex v.
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&v| (v * 7919 + 13) % 104_729);
        let mut new_of = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            new_of[old] = new as u32;
        }
        let positions: Vec<DVec3> = order.iter().map(|&old| m.positions()[old]).collect();
        let faces: Vec<[u32; 3]> = m
            .face_indices()
            .chunks(3)
            .map(|f| {
                [
                    new_of[f[0] as usize],
                    new_of[f[1] as usize],
                    new_of[f[2] as usize],
                ]
            })
            .collect();
        let shuffled = Mesh::from_faces(positions, &faces).unwrap();
        let t = Topology::new(&shuffled);
        assert!(!pipeline::worth_fusing(
            t.far_star_entries(),
            t.stars().nnz()
        ));
        let mut op =
            IsotropicLaplacian::new(&shuffled, &t, EdgeCost::Uniform, &Constraints::none())
                .unwrap();
        let mut out = vec![DVec3::ZERO; n];
        assert!(!op.fused_pair(shuffled.positions(), [0.6, -0.6], false, &mut out));
        let f = Filter::taubin(0.6307, -0.6732, 4).unwrap();
        let a = run(&mut op, shuffled.positions(), &f);
        let t0 = Topology::new(&m);
        let mut op0 =
            IsotropicLaplacian::new(&m, &t0, EdgeCost::Uniform, &Constraints::none()).unwrap();
        let b = run(&mut op0, m.positions(), &f);
        for (old, p) in b.iter().enumerate() {
            // Same neighbours, summed in another order: equal to rounding.
            assert!(
                (a[new_of[old] as usize] - *p).length() < 1e-14,
                "vertex {old}"
            );
        }
    }

    #[test]
    fn hand_worked_square() {
        // Square split along 0–3; vertex 0 sees 1, 2, 3.
        let p = vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::new(1.0, 1.0, 0.0)];
        let m = Mesh::from_faces(p, &[[0u32, 1, 3], [0, 3, 2]]).unwrap();
        let t = Topology::new(&m);
        let op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &Constraints::none()).unwrap();
        let mut out = vec![DVec3::ZERO; 4];
        op.step(m.positions(), 0.5, &mut out);
        // Δx_0 = (x1 + x2 + x3)/3 − x0 = (2/3, 2/3, 0).
        assert!((out[0] - DVec3::new(1.0 / 3.0, 1.0 / 3.0, 0.0)).length() < 1e-15);
        // Vertex 1 sees 0 and 3: Δx_1 = ((0,0) + (1,1))/2 − (1,0) = (−0.5, 0.5).
        assert!((out[1] - DVec3::new(0.75, 0.25, 0.0)).length() < 1e-15);
        // Cotangent weights: edge 0–1 is opposite the 45° angle at 3 → cot 1;
        // edge 0–3 is opposite two right angles → 0. So vertex 1 sees 0 and 3
        // with costs cot(45°) (from face 013, angle at 3) and cot(45°) (angle at 0).
        let op =
            IsotropicLaplacian::new(&m, &t, EdgeCost::Cotangent, &Constraints::none()).unwrap();
        let w = op.weights();
        let r0 = op.graph().row_range(0);
        let to3 = r0.clone().find(|&k| op.graph().targets()[k] == 3).unwrap();
        assert_eq!(w[to3], 0.0);
        assert!((w[r0].iter().sum::<f64>() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn constant_signal_is_unchanged_and_translation_equivariant() {
        let m = noisy_sphere();
        let t = Topology::new(&m);
        let shift = DVec3::new(3.0, -2.0, 1e3);
        for cost in [EdgeCost::Uniform, EdgeCost::Fujiwara, EdgeCost::Cotangent] {
            let mut op = IsotropicLaplacian::new(&m, &t, cost, &Constraints::none()).unwrap();
            let constant = vec![DVec3::new(1.5, -2.0, 0.25); m.vertex_count()];
            let moved: Vec<DVec3> = m.positions().iter().map(|p| *p + shift).collect();
            for f in filters() {
                let y = run(&mut op, &constant, &f);
                assert!(max_diff(&y, &constant) < 1e-13, "{cost:?} {f:?}");
                let a = run(&mut op, m.positions(), &f);
                let b = run(&mut op, &moved, &f);
                let back: Vec<DVec3> = b.iter().map(|p| *p - shift).collect();
                assert!(max_diff(&a, &back) < 1e-10, "{cost:?} {f:?}");
            }
        }
    }

    #[test]
    fn linear_steps_commute() {
        let m = noisy_sphere();
        let t = Topology::new(&m);
        for cost in [EdgeCost::Uniform, EdgeCost::Cotangent] {
            let mut op = IsotropicLaplacian::new(&m, &t, cost, &Constraints::none()).unwrap();
            let a = run(
                &mut op,
                m.positions(),
                &Filter::list(vec![0.3, -0.5, 0.7, 0.2, -0.33]).unwrap(),
            );
            let b = run(
                &mut op,
                m.positions(),
                &Filter::list(vec![-0.33, 0.7, 0.2, 0.3, -0.5]).unwrap(),
            );
            assert!(max_diff(&a, &b) < 1e-12, "{cost:?}: {}", max_diff(&a, &b));
        }
    }

    #[test]
    fn negative_cotangents_zero_edges_and_isolated_vertices_stay_finite() {
        // A very obtuse triangle pair (negative cotangent), a zero-length edge
        // (vertices 4 and 5 coincide) and an isolated vertex 6.
        let p = vec![
            DVec3::new(-1.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.05, 0.0),
            DVec3::new(0.0, -0.05, 0.0),
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(2.0, 1.0, 0.0),
            DVec3::new(9.0, 9.0, 9.0),
        ];
        let m = Mesh::from_faces(p, &[[0u32, 3, 1], [0, 1, 2], [1, 4, 5], [1, 5, 2]]).unwrap();
        let t = Topology::new(&m);
        assert!(crate::geometry::cotangent_weights(&m, &t, m.positions())
            .iter()
            .any(|&c| c < 0.0));
        for cost in [EdgeCost::Uniform, EdgeCost::Fujiwara, EdgeCost::Cotangent] {
            for nonlinear in [false, true] {
                let mut op = IsotropicLaplacian::new(&m, &t, cost, &Constraints::none())
                    .unwrap()
                    .with_nonlinear(nonlinear);
                assert!(op.weights().iter().all(|w| w.is_finite() && *w >= 0.0));
                for v in 0..6 {
                    let s: f64 = op.graph().row_range(v).map(|k| op.weights()[k]).sum();
                    assert!((s - 1.0).abs() < 1e-12, "{cost:?} vertex {v}: {s}");
                }
                let f = Filter::taubin(0.6307, -0.6732, 20).unwrap();
                let y = run(&mut op, m.positions(), &f);
                assert!(y.iter().all(|p| p.is_finite()));
                assert_eq!(y[6], m.positions()[6], "isolated vertex moved");
            }
        }
    }

    #[test]
    fn fixed_and_boundary_modes() {
        let g = shapes::grid(6, 6);
        let bumped: Vec<DVec3> = g
            .positions()
            .iter()
            .enumerate()
            .map(|(i, p)| *p + DVec3::new(0.0, 0.0, 0.1 * ((i * 31 % 7) as f64 - 3.0)))
            .collect();
        let m = g.with_positions(bumped).unwrap();
        let t = Topology::new(&m);
        let boundary = t.boundary_vertices();
        let f = Filter::laplacian(0.5, 10).unwrap();
        for filter in [
            f.clone(),
            Filter::windowed_sinc(0.1, 10, Window::Hanning).unwrap(),
        ] {
            let c = Constraints::none().with_boundary(BoundaryMode::Fixed);
            let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &c).unwrap();
            let y = run(&mut op, m.positions(), &filter);
            for v in 0..m.vertex_count() {
                if boundary[v] {
                    assert_eq!(y[v], m.positions()[v]);
                }
            }
        }
        // Fixed vertices from a list.
        let c = Constraints::none()
            .with_fixed(m.vertex_count(), &[14, 15])
            .unwrap();
        let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Fujiwara, &c).unwrap();
        let y = run(&mut op, m.positions(), &f);
        assert_eq!(y[14], m.positions()[14]);
        assert_ne!(y[20], m.positions()[20]);
        assert!(Constraints::none().with_fixed(3, &[3]).is_err());
        // Curve: boundary vertices are smoothed along the boundary only, so
        // their result does not depend on the interior vertices at all.
        let c = Constraints::none().with_boundary(BoundaryMode::Curve);
        let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Cotangent, &c).unwrap();
        let y = run(&mut op, m.positions(), &f);
        let other: Vec<DVec3> = m
            .positions()
            .iter()
            .enumerate()
            .map(|(v, p)| {
                if boundary[v] {
                    *p
                } else {
                    *p + DVec3::splat(0.3)
                }
            })
            .collect();
        let z = run(&mut op, &other, &f);
        for v in 0..m.vertex_count() {
            if boundary[v] {
                assert_eq!(y[v], z[v], "boundary vertex {v} depends on the interior");
            }
        }
        // Topological corners (three crease edges, as on a cube) are fixed.
        let cube = shapes::cube();
        let ct = Topology::new(&cube);
        let creases = crate::creases::creases_by_angle(&cube, &ct, 30.0).unwrap();
        assert!(creases.iter().all(|&c| c));
        let c = Constraints::none().with_creases(creases);
        let mut op = IsotropicLaplacian::new(&cube, &ct, EdgeCost::Uniform, &c).unwrap();
        assert!(op.fixed().iter().all(|&f| f));
        assert_eq!(run(&mut op, cube.positions(), &f), cube.positions());
        // Project: boundary vertices move only along their vertex normal.
        let c = Constraints::none().with_boundary(BoundaryMode::Project);
        let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Uniform, &c).unwrap();
        let y = run(&mut op, m.positions(), &Filter::laplacian(0.5, 1).unwrap());
        let normals = crate::geometry::vertex_normals(&t, &crate::geometry::face_normals(&m));
        for v in 0..m.vertex_count() {
            if boundary[v] {
                let d = y[v] - m.positions()[v];
                assert!(d.cross(normals[v]).length() < 1e-12);
            }
        }
    }

    /// The fused non-linear Fujiwara step (6 and 8 lanes, or per edge for
    /// longer rows) equals a refresh of the stored weights followed by a
    /// step, on wheels whose centres have 3 to 12 neighbours.
    #[test]
    fn fused_fujiwara_rows_equal_stored_weights_for_every_row_length() {
        let (mut p, mut faces) = (Vec::new(), Vec::new());
        for (w, n) in [3u32, 4, 5, 6, 7, 8, 9, 12].into_iter().enumerate() {
            let centre = p.len() as u32;
            p.push(DVec3::new(10.0 * w as f64, 0.1 * n as f64, 0.0));
            for k in 0..n {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                let r = 1.0 + 0.3 * ((k * 7 + n) % 5) as f64;
                p.push(DVec3::new(
                    10.0 * w as f64 + r * a.cos(),
                    r * a.sin(),
                    0.2 * k as f64,
                ));
                faces.push([centre, centre + 1 + k, centre + 1 + (k + 1) % n]);
            }
        }
        let m = Mesh::from_faces(p, &faces).unwrap();
        let t = Topology::new(&m);
        let x = m.positions();
        let mut op = IsotropicLaplacian::new(&m, &t, EdgeCost::Fujiwara, &Constraints::none())
            .unwrap()
            .with_nonlinear(true);
        let mut fused = vec![DVec3::ZERO; x.len()];
        op.refresh_and_step(x, 0.6307, &mut fused);
        op.refresh(x);
        let mut stored = vec![DVec3::ZERO; x.len()];
        op.step(x, 0.6307, &mut stored);
        for v in 0..x.len() {
            assert!(
                (fused[v] - stored[v]).length() < 1e-13,
                "vertex {v} (degree {})",
                t.stars().degree(v)
            );
        }
        assert!(max_diff(&fused, x) > 0.1);
    }

    #[test]
    fn nonlinear_weights_follow_the_signal() {
        let m = noisy_sphere();
        let t = Topology::new(&m);
        let f = Filter::laplacian(0.5, 10).unwrap();
        let mut lin =
            IsotropicLaplacian::new(&m, &t, EdgeCost::Fujiwara, &Constraints::none()).unwrap();
        let mut non = lin.clone().with_nonlinear(true);
        assert!(non.is_nonlinear() && !lin.is_nonlinear());
        let a = run(&mut lin, m.positions(), &f);
        let b = run(&mut non, m.positions(), &f);
        assert!(max_diff(&a, &b) > 1e-6);
        // The windowed sinc refuses a non-linear operator.
        let mut y = m.positions().to_vec();
        let sinc = Filter::windowed_sinc(0.1, 10, Window::Nuttall).unwrap();
        assert!(
            apply_filter(&mut non, &mut y, &sinc, LoopOptions::default(), &mut |_| {}).is_err()
        );
    }
}
