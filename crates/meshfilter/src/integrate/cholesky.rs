//! The exact integration by a sparse Cholesky factorisation (faer): the
//! 3V×3V system of [`super::minimise_psi`], assembled from the anisotropic
//! Laplacian's 3×3 edge weights `C_ij`, factorised, and used as the
//! preconditioner of the CG loop (see [`super::solve`] for why that gives
//! the same solution as the matrix-free iteration).
//!
//! The analysis (pattern, fill-reducing ordering, symbolic factor) depends
//! only on the connectivity and on which vertices are fixed, so a
//! [`PsiSolver`] is built once and reused for every new normal field on
//! the same mesh (shape design: edit normals, re-solve). The numeric
//! factor depends on the normals, but it is kept too: a new field first
//! runs PCG with the previous field's factor as preconditioner. After an
//! edit of some of the normals, `K_old⁻¹ K_new` differs from the identity
//! only on the edited faces' rows, with eigenvalues near 1 when the turn
//! is small, so PCG needs a few iterations, each two triangular solves,
//! instead of a new factorisation (which costs tens to hundreds of
//! solves). When the first iterations' rate predicts more than
//! [`REUSE_ITERATIONS`], the solver factorises the new system and solves
//! again from the same start: the result is the exact minimiser either way.
//! The ordering is AMD on the vertex graph, expanded to the three
//! coordinates of each vertex: nine times fewer
//! entries to order than the scalar matrix, and each vertex's 3×3 block
//! stays together in the supernodes.
//!
//! The symbolic analysis knows the factor's exact size before any numeric
//! work ([`PsiSolver::factor_bytes`]); [`super::SolveMethod::Auto`] falls
//! back to CG when it is over the limit. On a triangle mesh the factor is
//! about 260 B per vertex at 10⁴ vertices and grows like log V (nested
//! dissection of a planar graph).

use super::solve::{check_shapes, edge_weight, minimise_with, SolveOptions, SolveReport};
use crate::error::{Error, Result};
use crate::integrate::sparse;
use crate::laplacian::anisotropic::Sym3;
use crate::laplacian::AnisotropicLaplacian;
use crate::mesh::topology::Topology;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::amd;
use faer::sparse::linalg::cholesky::{SymbolicCholesky, SymmetricOrdering};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::Mat;
use glam::DVec3;
use rayon::prelude::*;

/// Marks a fixed vertex in the vertex → block map.
const FIXED: u32 = u32::MAX;

/// δ, the regularisation `δ·c_i` added to the diagonal of the factorised
/// matrix so that it is definite when ε = 0 (relative to the stiffness
/// `c_i`, so scale-free). The PCG iteration on top removes its effect.
const DELTA: f64 = 1e-10;

/// The most PCG iterations a new normal field may take with the previous
/// field's factor as preconditioner; when the first three predict more
/// (from their convergence rate), the solver factorises afresh. An
/// iteration costs two triangular solves, bound by memory bandwidth; a
/// factorisation of a 10⁵-vertex torus's system costs about 27 of them
/// (and more the larger the mesh). Turning 2 % of the faces by 2° needs
/// 12 iterations, by 10° 49.
pub const REUSE_ITERATIONS: usize = 16;

/// The symbolic analysis of ψ's system on one connectivity and fixed set,
/// reused by every [`PsiSolver::solve`], and the last numeric factor.
#[derive(Debug)]
pub struct PsiSolver {
    fixed: Vec<bool>,
    /// Vertex → its block (free vertex index), or [`FIXED`].
    block_of: Vec<u32>,
    /// Block → vertex.
    vertex_of: Vec<u32>,
    /// Per block: the star entries `k` of its free neighbours with a larger
    /// block index, sorted by that index (the blocks below the diagonal).
    lower_ptr: Vec<usize>,
    lower: Vec<u32>,
    /// The lower triangle's pattern, column by column (three columns per
    /// block: the block's own lower 3×3 part, then three rows per
    /// neighbour).
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
    symbolic: SymbolicCholesky<u32>,
    /// The numeric factor of the last solve's system (empty before it).
    factor: Vec<f64>,
}

impl PsiSolver {
    /// Analyses the system of `op`'s connectivity and fixed vertices.
    ///
    /// # Errors
    /// [`Error::Numerical`] when the system is too large for 32-bit indices
    /// or the analysis fails.
    pub fn new(op: &AnisotropicLaplacian) -> Result<Self> {
        let fixed = op.fixed().to_vec();
        let graph = op.graph();
        let mut block_of = vec![FIXED; fixed.len()];
        let mut vertex_of = Vec::new();
        for (v, &f) in fixed.iter().enumerate() {
            if !f {
                block_of[v] = vertex_of.len() as u32;
                vertex_of.push(v as u32);
            }
        }
        let m = vertex_of.len();
        if 3 * m as u64 >= u32::MAX as u64 {
            return Err(Error::Numerical(format!(
                "{m} free vertices are too many for the direct solver"
            )));
        }
        // The block of star entry k's other end (FIXED for a fixed vertex).
        let neighbour = |k: u32| block_of[graph.targets()[k as usize] as usize];
        let mut lower_ptr = Vec::with_capacity(m + 1);
        lower_ptr.push(0);
        let mut lower = Vec::new();
        for (b, &v) in vertex_of.iter().enumerate() {
            let start = lower.len();
            lower.extend(
                graph
                    .row_range(v as usize)
                    .map(|k| k as u32)
                    .filter(|&k| neighbour(k) != FIXED && neighbour(k) > b as u32),
            );
            lower[start..].sort_unstable_by_key(|&k| neighbour(k));
            lower_ptr.push(lower.len());
        }
        let too_large = || Error::Numerical("the system is too large for the direct solver".into());
        let nnz = 6 * m + 9 * lower.len();
        if nnz as u64 >= u32::MAX as u64 {
            return Err(too_large());
        }
        let mut col_ptr = Vec::with_capacity(3 * m + 1);
        let mut row_idx = Vec::with_capacity(nnz);
        col_ptr.push(0u32);
        for b in 0..m {
            let row = &lower[lower_ptr[b]..lower_ptr[b + 1]];
            for a in 0..3 {
                row_idx.extend((a..3).map(|r| (3 * b + r) as u32));
                for &k in row {
                    let c = 3 * neighbour(k);
                    row_idx.extend([c, c + 1, c + 2]);
                }
                col_ptr.push(row_idx.len() as u32);
            }
        }
        // AMD on the block graph, expanded to coordinates.
        let mut block_ptr = Vec::with_capacity(m + 1);
        let mut block_idx = Vec::with_capacity(m + lower.len());
        block_ptr.push(0u32);
        for b in 0..m {
            block_idx.push(b as u32);
            block_idx.extend(
                lower[lower_ptr[b]..lower_ptr[b + 1]]
                    .iter()
                    .map(|&k| neighbour(k)),
            );
            block_ptr.push(block_idx.len() as u32);
        }
        let analysis =
            |e: faer::sparse::FaerError| Error::Numerical(format!("direct solver analysis: {e:?}"));
        let mut perm = vec![0u32; m];
        let mut perm_inv = vec![0u32; m];
        if m > 0 {
            let pattern = SymbolicSparseColMatRef::new_checked(m, m, &block_ptr, None, &block_idx);
            let mut buffer = MemBuffer::try_new(amd::order_scratch::<u32>(m, block_idx.len()))
                .map_err(|_| too_large())?;
            amd::order(
                &mut perm,
                &mut perm_inv,
                pattern,
                amd::Control::default(),
                MemStack::new(&mut buffer),
            )
            .map_err(analysis)?;
        }
        drop((block_ptr, block_idx));
        let forward: Vec<u32> = perm
            .iter()
            .flat_map(|&p| [3 * p, 3 * p + 1, 3 * p + 2])
            .collect();
        let mut inverse = vec![0u32; 3 * m];
        for (i, &f) in forward.iter().enumerate() {
            inverse[f as usize] = i as u32;
        }
        let pattern = SymbolicSparseColMatRef::new_checked(3 * m, 3 * m, &col_ptr, None, &row_idx);
        let symbolic = sparse::analyse(
            pattern,
            SymmetricOrdering::Custom(PermRef::new_checked(&forward, &inverse, 3 * m)),
        )?;
        Ok(Self {
            fixed,
            block_of,
            vertex_of,
            lower_ptr,
            lower,
            col_ptr,
            row_idx,
            symbolic,
            factor: Vec::new(),
        })
    }

    /// Bytes of the numeric factor (known exactly from the analysis).
    pub fn factor_bytes(&self) -> u64 {
        self.symbolic.len_val() as u64 * std::mem::size_of::<f64>() as u64
    }

    /// Free vertices (the system has three unknowns per free vertex).
    pub fn free_vertex_count(&self) -> usize {
        self.vertex_of.len()
    }

    /// Moves `x` (starting at X⁰) to the minimiser of ψ(X) + ε Σ‖x_i − x_i⁰‖²
    /// for `op`'s normals (see [`super::minimise_psi`]): PCG with the last
    /// solve's factor for at most [`REUSE_ITERATIONS`] iterations when
    /// there is one; else (or when that did not converge) a numeric
    /// factorisation on the kept analysis, then PCG with it (one or two
    /// iterations when the factor is of the system itself). `op` must have
    /// the connectivity and fixed vertices this solver was built with; its
    /// normals may differ from call to call. The report says whether the
    /// kept factor sufficed ([`SolveReport::factor_reused`]).
    ///
    /// Shapes: `face_normals` has one entry per face, `x` one per vertex.
    ///
    /// # Errors
    /// As [`super::minimise_psi`]; [`Error::InvalidParameter`] when `op`
    /// does not match the analysis; [`Error::Numerical`] when the factor
    /// does not fit in memory.
    pub fn solve(
        &mut self,
        topology: &Topology,
        face_normals: &[DVec3],
        op: &AnisotropicLaplacian,
        x: &mut [DVec3],
        options: SolveOptions,
    ) -> Result<SolveReport> {
        check_shapes(op, x)?;
        options.validate()?;
        if op.fixed() != self.fixed.as_slice() {
            return Err(crate::error::invalid(
                "operator",
                "its fixed vertices differ from the ones the solver was built for",
            ));
        }
        let bytes = self.factor_bytes();
        if !self.factor.is_empty() {
            let start = x.to_vec();
            let mut precondition = self.preconditioner(&self.factor);
            let limit = options.max_iterations.min(REUSE_ITERATIONS);
            let trial = SolveOptions {
                give_up_beyond: Some(limit),
                ..options.with_max_iterations(limit)
            };
            let mut report = minimise_with(
                topology,
                face_normals,
                op,
                x,
                trial,
                Some((&mut precondition, bytes)),
            )?;
            if report.converged() {
                report.factor_reused = true;
                return Ok(report);
            }
            // The iterate is not kept: ε and η measure from the start.
            x.copy_from_slice(&start);
        }
        self.factor = Vec::new(); // freed before the new one is made
        self.factor = self.factorise(topology, op, options)?;
        let mut precondition = self.preconditioner(&self.factor);
        minimise_with(
            topology,
            face_normals,
            op,
            x,
            options,
            Some((&mut precondition, bytes)),
        )
    }

    /// The numeric factor of `L_C + εI + η L_w + δ·diag(c)` for `op`'s normals.
    fn factorise(
        &self,
        topology: &Topology,
        op: &AnisotropicLaplacian,
        options: SolveOptions,
    ) -> Result<Vec<f64>> {
        let values = self.assemble(topology, op, options);
        let m3 = 3 * self.vertex_of.len();
        let matrix = SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(m3, m3, &self.col_ptr, None, &self.row_idx),
            &values,
        );
        sparse::factorise(&self.symbolic, matrix)
    }

    /// `z = P⁻¹ r` on the free vertices by two triangular solves with
    /// `factor` (zero on the fixed ones).
    fn preconditioner<'s>(
        &'s self,
        factor: &'s [f64],
    ) -> impl FnMut(&[DVec3], &mut [DVec3]) -> Result<()> + 's {
        let m3 = 3 * self.vertex_of.len();
        let mut rhs = Mat::<f64>::zeros(m3, 1);
        move |r: &[DVec3], z: &mut [DVec3]| -> Result<()> {
            for (b, &v) in self.vertex_of.iter().enumerate() {
                let p = r[v as usize];
                rhs[(3 * b, 0)] = p.x;
                rhs[(3 * b + 1, 0)] = p.y;
                rhs[(3 * b + 2, 0)] = p.z;
            }
            sparse::solve_in_place(&self.symbolic, factor, rhs.as_mut());
            z.par_iter_mut()
                .zip(&self.block_of)
                .with_min_len(4096)
                .for_each(|(zi, &b)| {
                    *zi = if b == FIXED {
                        DVec3::ZERO
                    } else {
                        let b = b as usize;
                        DVec3::new(rhs[(3 * b, 0)], rhs[(3 * b + 1, 0)], rhs[(3 * b + 2, 0)])
                    }
                });
            Ok(())
        }
    }

    /// The lower triangle's values of `L_C + εI + η L_w + δ·diag(c)` on the
    /// free vertices, in the analysed pattern (block b's three columns are
    /// one contiguous run, filled in parallel).
    fn assemble(
        &self,
        topology: &Topology,
        op: &AnisotropicLaplacian,
        options: SolveOptions,
    ) -> Vec<f64> {
        let (eps, eta) = (options.fidelity, options.rigidity);
        let w = |k: usize| eta * edge_weight(topology, k);
        let mut values = vec![0.0; self.row_idx.len()];
        let mut runs: Vec<&mut [f64]> = Vec::with_capacity(self.vertex_of.len());
        let mut rest = values.as_mut_slice();
        for b in 0..self.vertex_of.len() {
            let len = (self.col_ptr[3 * b + 3] - self.col_ptr[3 * b]) as usize;
            let (run, tail) = rest.split_at_mut(len);
            runs.push(run);
            rest = tail;
        }
        let graph = op.graph();
        let inv_c = op.inverse_valence();
        runs.into_par_iter()
            .with_min_len(1024)
            .enumerate()
            .for_each(|(b, run)| {
                let v = self.vertex_of[b] as usize;
                // Diagonal block: Σ_j C_ij (fixed neighbours included: their
                // u_j = 0) + (ε + δ c_i) I.
                let mut d: Sym3 = [0.0; 6];
                let mut rigid = 0.0;
                for k in graph.row_range(v) {
                    for (s, c) in d.iter_mut().zip(op.cost(k)) {
                        *s += c;
                    }
                    rigid += w(k);
                }
                let shift = eps + rigid + DELTA / inv_c[v];
                let [xx, yy, zz, xy, xz, yz] = d;
                let below = &self.lower[self.lower_ptr[b]..self.lower_ptr[b + 1]];
                // −C_ij − η w_ij I below the diagonal.
                let costs = || {
                    below.iter().map(|&k| {
                        let mut c = op.cost(k as usize);
                        let r = w(k as usize);
                        c[0] += r;
                        c[1] += r;
                        c[2] += r;
                        c
                    })
                };
                let mut out = run.iter_mut();
                let mut put = |value: f64| *out.next().expect("pattern length") = value;
                // Column 3b: rows 3b..3b+2, then each neighbour's x, y, z rows.
                put(xx + shift);
                put(xy);
                put(xz);
                for c in costs() {
                    put(-c[0]);
                    put(-c[3]);
                    put(-c[4]);
                }
                put(yy + shift);
                put(yz);
                for c in costs() {
                    put(-c[3]);
                    put(-c[1]);
                    put(-c[5]);
                }
                put(zz + shift);
                for c in costs() {
                    put(-c[4]);
                    put(-c[5]);
                    put(-c[2]);
                }
            });
        values
    }
}
