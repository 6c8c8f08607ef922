//! The Fourier view of mesh smoothing (paper §4, §5, §10; docs/DESIGN.md §3).
//!
//! For symmetric edge costs `c_ij`, `K = I − W` with `W = D⁻¹C` is similar
//! to the symmetric `K̃ = D^{1/2} K D^{−1/2} = I − D^{−1/2} C D^{−1/2}`, whose
//! eigenvectors are orthogonal: the natural frequencies `k_i ∈ [0, 2]` of the
//! mesh and its Fourier basis. A filter `f(K)` scales each eigenvector by
//! `f(k_i)`. Fixed vertices are removed (Dirichlet conditions): the matrix is
//! the block over the free vertices. The anisotropic operator gives the
//! 3V × 3V analogue with 3×3 blocks `C_ij / √(c_i c_j)`.
//!
//! Eigenvalues: all of them by a dense solver (faer) for small meshes, or
//! the lowest / highest M by Lanczos with full reorthogonalisation (tested
//! against the dense solver). Integrability (§10): the singular values of
//! the system `n_fᵀ (x_i − x_j) = 0` over face edges.

use crate::error::{invalid, Error, Num, Result};
use crate::laplacian::AnisotropicLaplacian;
use crate::mesh::graph::Csr;
use crate::mesh::Mesh;
use faer::{Mat, Side};
use glam::DVec3;
use rayon::prelude::*;

/// A sparse symmetric matrix in CSR form (full pattern, both triangles).
#[derive(Debug, Clone)]
pub struct SymmetricMatrix {
    /// The sparsity pattern: row `r`'s columns are `pattern.row(r)`.
    pattern: Csr,
    /// The entries, aligned with `pattern`'s targets.
    vals: Vec<f64>,
    /// Original index (vertex, or 3·vertex + axis) of every row.
    pub rows: Vec<usize>,
    /// `√c_i` of every row: a signal x has Fourier coefficients
    /// `u_iᵀ (row_scale ∘ x)` in the eigenvectors `u_i` of `K̃`.
    pub row_scale: Vec<f64>,
    /// True when rows are (vertex, axis) pairs, `3·vertex + axis` (the
    /// anisotropic operator), false when they are vertices.
    per_axis: bool,
}

impl SymmetricMatrix {
    /// Size of the matrix.
    pub fn size(&self) -> usize {
        self.pattern.node_count()
    }

    /// `K̃ = I − D^{−1/2} C D^{−1/2}` of a graph with symmetric edge costs
    /// (`costs` aligned with `graph`'s targets, `c_ij = c_ji ≥ 0`), over the
    /// nodes that are not `fixed` and have a positive cost sum.
    ///
    /// Shapes: `costs` is aligned with `graph`'s targets; `fixed` is empty or has one flag per node.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite cost.
    pub fn from_graph(graph: &Csr, costs: &[f64], fixed: &[bool]) -> Result<Self> {
        if let Some(c) = costs.iter().find(|c| !(c.is_finite() && **c >= 0.0)) {
            return Err(invalid(
                "edge cost",
                format!("must be finite and ≥ 0, got {}", Num(*c)),
            ));
        }
        let n = graph.node_count();
        let degree: Vec<f64> = (0..n)
            .map(|v| graph.row_range(v).map(|k| costs[k]).sum())
            .collect();
        let keep: Vec<bool> = (0..n)
            .map(|v| degree[v] > 0.0 && !fixed.get(v).copied().unwrap_or(false))
            .collect();
        let mut index = vec![u32::MAX; n];
        let rows: Vec<usize> = (0..n).filter(|&v| keep[v]).collect();
        for (r, &v) in rows.iter().enumerate() {
            index[v] = r as u32;
        }
        let (mut offsets, mut cols, mut vals) = (vec![0], Vec::new(), Vec::new());
        for &v in &rows {
            let mut row: Vec<(u32, f64)> = vec![(index[v], 1.0)];
            for k in graph.row_range(v) {
                let j = graph.targets()[k] as usize;
                if keep[j] && costs[k] > 0.0 {
                    row.push((index[j], -costs[k] / (degree[v] * degree[j]).sqrt()));
                }
            }
            row.sort_by_key(|e| e.0);
            for (c, x) in row {
                cols.push(c);
                vals.push(x);
            }
            offsets.push(cols.len());
        }
        let row_scale = rows.iter().map(|&v| degree[v].sqrt()).collect();
        Ok(Self {
            pattern: Csr::from_parts(offsets, cols),
            vals,
            per_axis: false,
            rows,
            row_scale,
        })
    }

    /// `K̃` of the isotropic Laplacian with symmetric edge costs: uniform
    /// (1), Fujiwara (1/length, floored at 10⁻¹⁵ × the bounding-box
    /// diagonal) or cotangent (clamped at 0) — the operators of
    /// [`crate::laplacian::IsotropicLaplacian`] without creases or projected
    /// boundaries — over the vertices that are not `fixed`.
    ///
    /// Shapes: `fixed` is empty or has one flag per vertex.
    ///
    /// # Errors
    /// As [`SymmetricMatrix::from_graph`].
    pub fn isotropic(
        mesh: &Mesh,
        topology: &crate::Topology,
        cost: crate::laplacian::EdgeCost,
        fixed: &[bool],
    ) -> Result<Self> {
        use crate::laplacian::isotropic::{
            clamped_cotangent_costs, fujiwara_cost, fujiwara_length_floor,
        };
        use crate::laplacian::EdgeCost;
        let g = topology.stars();
        let p = mesh.positions();
        let costs: Vec<f64> = match cost {
            EdgeCost::Uniform => vec![1.0; g.nnz()],
            EdgeCost::Fujiwara => {
                let floor = fujiwara_length_floor(mesh);
                (0..g.node_count())
                    .flat_map(|v| g.row(v).iter().map(move |&j| (v, j as usize)))
                    .map(|(v, j)| fujiwara_cost(p[j] - p[v], floor))
                    .collect()
            }
            EdgeCost::Cotangent => {
                let cot = clamped_cotangent_costs(mesh, topology, p);
                topology
                    .star_edges()
                    .iter()
                    .map(|&e| cot[e as usize])
                    .collect()
            }
        };
        Self::from_graph(g, &costs, fixed)
    }

    /// The symmetrised 3V × 3V anisotropic `K̃` with blocks
    /// `K̃_ii = Σ_j C_ij / c_i`, `K̃_ij = −C_ij / √(c_i c_j)`, over free vertices.
    pub fn anisotropic(op: &AnisotropicLaplacian) -> Self {
        let graph = op.graph();
        let inv_c = op.inverse_valence();
        let fixed = op.fixed();
        let n = graph.node_count();
        let mut index = vec![u32::MAX; n];
        let free: Vec<usize> = (0..n).filter(|&v| !fixed[v]).collect();
        for (r, &v) in free.iter().enumerate() {
            index[v] = r as u32;
        }
        let (mut offsets, mut cols, mut vals, mut rows) =
            (vec![0], Vec::new(), Vec::new(), Vec::new());
        let mut row_scale = Vec::new();
        let sym = |c: &[f64; 6], a: usize, b: usize| -> f64 {
            // (xx, yy, zz, xy, xz, yz)
            match (a.min(b), a.max(b)) {
                (0, 0) => c[0],
                (1, 1) => c[1],
                (2, 2) => c[2],
                (0, 1) => c[3],
                (0, 2) => c[4],
                _ => c[5],
            }
        };
        for &v in &free {
            let mut sum = [0.0; 6];
            let mut blocks: Vec<(u32, [f64; 6])> = Vec::new();
            for k in graph.row_range(v) {
                let c = op.cost(k);
                for t in 0..6 {
                    sum[t] += c[t];
                }
                let j = graph.targets()[k] as usize;
                if !fixed[j] {
                    let s = -(inv_c[v] * inv_c[j]).sqrt();
                    blocks.push((index[j], c.map(|x| x * s)));
                }
            }
            blocks.push((index[v], sum.map(|x| x * inv_c[v])));
            blocks.sort_by_key(|b| b.0);
            for a in 0..3 {
                for (j, c) in &blocks {
                    for b in 0..3 {
                        cols.push(3 * j + b as u32);
                        vals.push(sym(c, a, b));
                    }
                }
                offsets.push(cols.len());
                rows.push(3 * v + a);
                row_scale.push((1.0 / inv_c[v]).sqrt());
            }
        }
        Self {
            pattern: Csr::from_parts(offsets, cols),
            vals,
            per_axis: true,
            rows,
            row_scale,
        }
    }

    /// `y = K̃ x`, in parallel over rows.
    ///
    /// Shapes: `x` and `y` have [`SymmetricMatrix::size`] entries.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(r, out)| {
                let range = self.pattern.row_range(r);
                *out = self
                    .pattern
                    .row(r)
                    .iter()
                    .zip(&self.vals[range])
                    .map(|(&c, &v)| v * x[c as usize])
                    .sum();
            });
    }

    /// The dense matrix (small sizes only).
    pub fn to_dense(&self) -> Mat<f64> {
        let n = self.size();
        let mut m = Mat::zeros(n, n);
        for r in 0..n {
            for k in self.pattern.row_range(r) {
                m[(r, self.pattern.targets()[k] as usize)] = self.vals[k];
            }
        }
        m
    }
}

/// Largest size [`dense_eigen`] accepts.
pub const DENSE_LIMIT: usize = 6000;

/// All eigenvalues (ascending) and, if asked, orthonormal eigenvectors (as
/// columns) of a matrix of size at most [`DENSE_LIMIT`].
///
/// # Errors
/// [`Error::InvalidParameter`] above the size limit; [`Error::Numerical`] if
/// the solver fails.
pub fn dense_eigen(k: &SymmetricMatrix, vectors: bool) -> Result<(Vec<f64>, Option<Mat<f64>>)> {
    if k.size() > DENSE_LIMIT {
        return Err(invalid(
            "matrix size",
            format!(
                "{} is above the dense limit {DENSE_LIMIT}: compute a few modes with Lanczos instead",
                k.size()
            ),
        ));
    }
    let m = k.to_dense();
    if vectors {
        let evd = m
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| Error::Numerical(format!("eigen-decomposition: {e:?}")))?;
        let s: Vec<f64> = evd.S().column_vector().iter().copied().collect();
        Ok((s, Some(evd.U().to_owned())))
    } else {
        let s = m
            .self_adjoint_eigenvalues(Side::Lower)
            .map_err(|e| Error::Numerical(format!("eigenvalues: {e:?}")))?;
        Ok((s, None))
    }
}

/// Which end of the spectrum [`lanczos`] computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The smallest eigenvalues (low frequencies).
    Lowest,
    /// The largest eigenvalues (high frequencies).
    Highest,
}

/// What [`lanczos`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct LanczosResult {
    /// The eigenvalues, ascending.
    pub values: Vec<f64>,
    /// Whether every residual bound met the tolerance.
    pub converged: bool,
    /// Krylov dimension used.
    pub iterations: usize,
}

/// The shift of the shift-invert iteration for the lowest eigenvalues:
/// `(K̃ + σI)⁻¹` is positive definite (K̃ ≥ 0) and its largest eigenvalues
/// `1/(λ + σ)` are the wanted ones, well separated (λ = 0 and λ = σ differ
/// by a factor 2 in the inverted spectrum).
pub const SHIFT: f64 = 1e-3;

/// The `m` lowest or highest eigenvalues of `k` (spectrum in [0, 2]) by
/// Lanczos with full reorthogonalisation. The lowest are computed by
/// shift-invert: Lanczos on `(K̃ + σI)⁻¹` ([`SHIFT`]), applied by two
/// triangular solves with a sparse Cholesky factor ([`crate::integrate::sparse`]):
/// the low modes of a large mesh are clustered near 0, where plain Lanczos
/// needs hundreds of iterations (and did not converge in 900 on a 50k-vertex
/// scan), and come out in a few dozen. If the factor cannot be built (out of
/// memory), plain Lanczos on `2I − K̃` is used. The highest are computed on
/// `K̃` itself. Single-vector Lanczos finds a multiple eigenvalue once
/// (symmetric meshes have many); the dense solver lists multiplicities.
/// Convergence is checked with the residual bound every few iterations,
/// converted to the eigenvalue's own units (tolerance `tol` on λ); the
/// Krylov dimension is capped by `max_dim` (memory: `max_dim × size`
/// numbers).
///
/// # Errors
/// [`Error::InvalidParameter`] for `m = 0`; [`Error::Numerical`] if the small
/// tridiagonal eigenproblem fails.
pub fn lanczos(
    k: &SymmetricMatrix,
    m: usize,
    end: End,
    tol: f64,
    max_dim: usize,
) -> Result<LanczosResult> {
    let n = k.size();
    if m == 0 {
        return Err(invalid("modes", "must be at least 1"));
    }
    if n == 0 {
        return Ok(LanczosResult {
            values: Vec::new(),
            converged: true,
            iterations: 0,
        });
    }
    match end {
        End::Highest => largest(n, |x, y| k.apply(x, y), m, |_| tol, max_dim, |t| t),
        End::Lowest => match k.shifted_factor(SHIFT) {
            Ok(factor) => {
                let scratch = std::cell::RefCell::new(Vec::new());
                let apply = |x: &[f64], y: &mut [f64]| {
                    y.copy_from_slice(x);
                    factor.solve_vector(y, &mut scratch.borrow_mut());
                };
                // θ = 1/(λ + σ): δλ ≈ δθ / θ².
                largest(
                    n,
                    apply,
                    m,
                    |theta| tol * theta * theta,
                    max_dim,
                    |theta| 1.0 / theta - SHIFT,
                )
            }
            Err(_) => {
                let apply = |x: &[f64], y: &mut [f64]| {
                    k.apply(x, y);
                    y.par_iter_mut().zip(x).for_each(|(a, b)| *a = 2.0 * b - *a);
                };
                largest(n, apply, m, |_| tol, max_dim, |t| 2.0 - t)
            }
        },
    }
}

impl SymmetricMatrix {
    /// The sparse Cholesky factor of `K̃ + σI`.
    fn shifted_factor(&self, shift: f64) -> Result<crate::integrate::sparse::SparseLlt> {
        let mut lower = Vec::with_capacity(self.vals.len() / 2 + self.size());
        for r in 0..self.size() {
            for k in self.pattern.row_range(r) {
                let c = self.pattern.targets()[k] as usize;
                if c <= r {
                    let v = self.vals[k] + if c == r { shift } else { 0.0 };
                    lower.push(faer::sparse::Triplet::new(r as u32, c as u32, v));
                }
            }
            // A row without its diagonal entry still gets the shift.
            if !self.pattern.row(r).contains(&(r as u32)) {
                lower.push(faer::sparse::Triplet::new(r as u32, r as u32, shift));
            }
        }
        crate::integrate::sparse::SparseLlt::new(self.size(), &lower)
    }
}

/// `Qᵀ w` for the basis `q`, by row blocks of [`crate::mesh::reduce::CHUNK`]
/// summed over the blocks in a fixed order.
fn coefficients(q: &[Vec<f64>], w: &[f64]) -> Vec<f64> {
    use crate::mesh::reduce::{lane_dot, CHUNK};
    let partial: Vec<Vec<f64>> = w
        .par_chunks(CHUNK)
        .enumerate()
        .map(|(b, block)| {
            let rows = b * CHUNK..b * CHUNK + block.len();
            q.iter()
                .map(|qi| lane_dot(&qi[rows.clone()], block))
                .collect()
        })
        .collect();
    sum_blocks(&partial, q.len())
}

/// Column sums of the per-block partial sums, added in block order.
fn sum_blocks(partial: &[Vec<f64>], len: usize) -> Vec<f64> {
    (0..len)
        .map(|k| partial.iter().fold(0.0, |s, p| s + p[k]))
        .collect()
}

/// `block ← block − Σₖ cₖ qₖ[rows]` for the rows `start..` of the basis.
fn subtract(q: &[Vec<f64>], c: &[f64], start: usize, block: &mut [f64]) {
    for (qi, &ck) in q.iter().zip(c) {
        for (x, y) in block.iter_mut().zip(&qi[start..]) {
            *x -= ck * y;
        }
    }
}

/// Full reorthogonalisation of `w` against the basis `q` by classical
/// Gram–Schmidt, repeated when the first pass removed most of `w` (the
/// criterion of Daniel, Gragg, Kaufman and Stewart: `‖w′‖ < ‖w‖/√2`,
/// `before` = ‖w‖; then rounding may have left a component). Returns
/// ‖w‖ at the end. The first pass's update and the second pass's
/// coefficients (and ‖w′‖) are computed in one sweep over the row blocks,
/// while a block of the basis is in cache: three sweeps over the basis
/// instead of four, with the same arithmetic as separate passes.
fn reorthogonalise(q: &[Vec<f64>], w: &mut [f64], before: f64) -> f64 {
    use crate::mesh::reduce::{dot, lane_dot, CHUNK};
    let c = coefficients(q, w);
    // Per block: the update, then the second coefficients and ‖block‖².
    let partial: Vec<Vec<f64>> = w
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(b, block)| {
            let start = b * CHUNK;
            subtract(q, &c, start, block);
            let rows = start..start + block.len();
            let mut p: Vec<f64> = q
                .iter()
                .map(|qi| lane_dot(&qi[rows.clone()], block))
                .collect();
            p.push(lane_dot(block, block));
            p
        })
        .collect();
    let sums = sum_blocks(&partial, q.len() + 1);
    let norm = sums[q.len()].sqrt();
    if norm >= std::f64::consts::FRAC_1_SQRT_2 * before {
        return norm;
    }
    let c2 = &sums[..q.len()];
    w.par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(b, block)| subtract(q, c2, b * CHUNK, block));
    dot(w, w).sqrt()
}

/// The `m` largest eigenvalues of the symmetric operator `apply` (size
/// `n`), mapped by `to_value`; a Ritz value `θ` has converged when its
/// residual bound is at most `tolerance(θ)`.
fn largest(
    n: usize,
    apply: impl Fn(&[f64], &mut [f64]),
    m: usize,
    tolerance: impl Fn(f64) -> f64,
    max_dim: usize,
    to_value: impl Fn(f64) -> f64,
) -> Result<LanczosResult> {
    let m = m.min(n);
    let max_dim = max_dim.clamp(m.min(n), n);
    // Fixed-order sums: the same Ritz values on any number of threads.
    let dot = crate::mesh::reduce::dot;
    let mut q: Vec<Vec<f64>> = Vec::new();
    let mut v: Vec<f64> = (0..n)
        .map(|i| 1.0 + 0.5 * ((i as f64 * 12.9898).sin() * 43758.5453).fract())
        .collect();
    let norm = dot(&v, &v).sqrt();
    v.iter_mut().for_each(|x| *x /= norm);
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut w = vec![0.0; n];
    let ritz = |alpha: &[f64], beta: &[f64]| -> Result<(Vec<f64>, Vec<f64>)> {
        let j = alpha.len();
        let t = Mat::from_fn(j, j, |r, c| {
            if r == c {
                alpha[r]
            } else if r + 1 == c || c + 1 == r {
                beta[r.min(c)]
            } else {
                0.0
            }
        });
        let evd = t
            .self_adjoint_eigen(Side::Lower)
            .map_err(|e| Error::Numerical(format!("Lanczos: {e:?}")))?;
        let s: Vec<f64> = evd.S().column_vector().iter().copied().collect();
        let last: Vec<f64> = (0..j).map(|i| evd.U()[(j - 1, i)]).collect();
        Ok((s, last))
    };
    loop {
        q.push(v.clone());
        apply(&v, &mut w);
        let a = dot(&w, &v);
        alpha.push(a);
        // The three-term recurrence first, w ← w − α v − β q_{j−1}: most of
        // w lies along those two, so measured against ‖w‖ before them the
        // reorthogonalisation's repeat test fired on every iteration (a
        // third sweep over the basis); measured after them it fires only
        // when rounding needs it.
        let local = q.len().checked_sub(2).zip(beta.last().copied());
        w.par_chunks_mut(crate::mesh::reduce::CHUNK)
            .enumerate()
            .for_each(|(blk, block)| {
                let start = blk * crate::mesh::reduce::CHUNK;
                for (k, x) in block.iter_mut().enumerate() {
                    *x -= a * v[start + k];
                    if let Some((p, bp)) = local {
                        *x -= bp * q[p][start + k];
                    }
                }
            });
        let before = dot(&w, &w).sqrt();
        let b = reorthogonalise(&q, &mut w, before);
        let j = alpha.len();
        let exhausted = b < 1e-14 || j >= max_dim;
        if exhausted || (j >= m && j % 5 == 0) {
            let (s, last) = ritz(&alpha, &beta)?;
            // Wanted: the m largest Ritz values.
            let wanted = j.saturating_sub(m)..j;
            let ok = wanted
                .clone()
                .all(|i| (b * last[i]).abs() <= tolerance(s[i]));
            if ok || exhausted {
                let mut values: Vec<f64> = s[wanted].iter().map(|&x| to_value(x)).collect();
                values.sort_by(f64::total_cmp);
                return Ok(LanczosResult {
                    values,
                    converged: ok || b < 1e-14,
                    iterations: j,
                });
            }
        }
        beta.push(b);
        v = w.iter().map(|x| x / b).collect();
    }
}

/// Singular values (descending) of the integrability system: one row
/// `n_fᵀ (x_a − x_b)` per face edge except the last of each face (the edges
/// of a face sum to zero), over all 3V coordinates. The three smallest are
/// translations; an integrable field has a fourth zero one (the mesh itself).
///
/// Shapes: `normals` has one entry per face.
///
/// # Errors
/// [`Error::InvalidParameter`] when the system is larger than
/// [`DENSE_LIMIT`] columns; [`Error::Numerical`] if the SVD fails.
pub fn integrability_singular_values(mesh: &Mesh, normals: &[DVec3]) -> Result<Vec<f64>> {
    let cols = 3 * mesh.vertex_count();
    if cols > DENSE_LIMIT {
        return Err(invalid(
            "mesh size",
            format!("3V = {cols} is above the dense limit {DENSE_LIMIT}"),
        ));
    }
    let rows: usize = mesh.faces().map(|f| f.len() - 1).sum();
    let mut u = Mat::<f64>::zeros(rows, cols);
    let mut r = 0;
    for (f, face) in mesh.faces().enumerate() {
        let nf = normals[f];
        for k in 0..face.len() - 1 {
            let (a, b) = (face[k] as usize, face[k + 1] as usize);
            for t in 0..3 {
                u[(r, 3 * a + t)] += nf[t];
                u[(r, 3 * b + t)] -= nf[t];
            }
            r += 1;
        }
    }
    u.singular_values()
        .map_err(|e| Error::Numerical(format!("SVD: {e:?}")))
}

/// Energy of a position signal per band of the spectrum's range [0, 2],
/// before and after `filter`: for each of `bands` equal bands, Σ over the
/// eigenvectors whose eigenvalue k lies in it of the squared Fourier
/// coefficients (paper §4: x = Σ ξ_i u_i), and the same weighted by
/// f(k)² (the filter's transfer function, §5). An isotropic `k` (one row
/// per vertex) takes the three coordinates as three signals; an
/// anisotropic one (a row per vertex and axis) the 3V signal.
///
/// Shapes: `u` has one column per entry of `eigenvalues` and `k.size()`
/// rows; `positions` has one entry per vertex of the mesh `k` came from.
pub fn band_energies(
    k: &SymmetricMatrix,
    u: &Mat<f64>,
    eigenvalues: &[f64],
    positions: &[DVec3],
    filter: &crate::filter::Filter,
    bands: usize,
) -> (Vec<f64>, Vec<f64>) {
    let p = positions;
    let per_axis = k.per_axis;
    // Signals: one per coordinate on vertex rows, or the 3V signal.
    let signals: Vec<Vec<f64>> = if !per_axis {
        (0..3)
            .map(|t| {
                k.rows
                    .iter()
                    .zip(&k.row_scale)
                    .map(|(&v, s)| s * p[v][t])
                    .collect()
            })
            .collect()
    } else {
        vec![k
            .rows
            .iter()
            .zip(&k.row_scale)
            .map(|(&r, s)| s * p[r / 3][r % 3])
            .collect()]
    };
    let bands = bands.max(1);
    let (mut before, mut after) = (vec![0.0; bands], vec![0.0; bands]);
    for (i, &lambda) in eigenvalues.iter().enumerate() {
        let band = ((lambda.clamp(0.0, 2.0) / 2.0 * bands as f64) as usize).min(bands - 1);
        let c2: f64 = signals
            .iter()
            .map(|y| (0..y.len()).map(|r| u[(r, i)] * y[r]).sum::<f64>().powi(2))
            .sum();
        before[band] += c2;
        after[band] += c2 * filter.transfer(lambda).powi(2);
    }
    (before, after)
}

/// How far a face-normal field is from integrable, from the singular
/// values of its integrability system ([`integrability_singular_values`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct IntegrabilitySpectrum {
    /// The singular values, ascending.
    pub ascending: Vec<f64>,
    /// The largest singular value.
    pub largest: f64,
    /// The fourth smallest over the largest: three singular values are
    /// always zero (translations), and an integrable field has a fourth
    /// (the mesh itself), so this is ≈ 0 exactly when the normals are
    /// integrable.
    pub ratio: f64,
}

/// [`integrability_singular_values`] and the ratio that says how far the
/// field is from integrable.
///
/// Shapes: `normals` has one entry per face.
///
/// # Errors
/// As [`integrability_singular_values`].
pub fn integrability_spectrum(mesh: &Mesh, normals: &[DVec3]) -> Result<IntegrabilitySpectrum> {
    let s = integrability_singular_values(mesh, normals)?;
    let largest = s.first().copied().unwrap_or(0.0);
    let mut ascending = s;
    ascending.reverse();
    let fourth = ascending.get(3).copied().unwrap_or(0.0);
    let ratio = if largest > 0.0 { fourth / largest } else { 0.0 };
    Ok(IntegrabilitySpectrum {
        ascending,
        largest,
        ratio,
    })
}

#[cfg(test)]
mod tests;
