//! The one home of faer's sparse Cholesky in meshfilter: the supernodal
//! `L Lᵀ` of a symmetric positive definite matrix, run sequentially —
//! faer's parallel factorisation was no faster on 2 cores (1.05 s against
//! 0.98 s on a 45k-vertex torus) and its result depends on the thread
//! count, which meshfilter's never does (faer's default is parallel, so its
//! high-level `sp_cholesky` is not used).
//!
//! [`analyse`], [`factorise`] and [`solve_in_place`] are the three steps,
//! for a caller that keeps the analysis across factorisations (the
//! integration's [`crate::integrate::PsiSolver`]); [`SparseLlt`] does all
//! of them at once, with AMD ordering, for dual mesh resampling
//! ([`crate::design::dual`]) and the shift-invert Lanczos of [`crate::spectral`].

use crate::error::{Error, Result};
use crate::integrate::vector_solve::Plan;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, SparseColMatRef, SymbolicSparseColMatRef, Triplet};
use faer::{Conj, MatMut, Par, Side};

const PAR: Par = Par::Seq;

fn fail(what: &str, e: impl std::fmt::Debug) -> Error {
    Error::Numerical(format!("sparse Cholesky {what}: {e:?}"))
}

/// The symbolic analysis (ordering, elimination tree, supernodes) of the
/// lower triangle `pattern`.
///
/// # Errors
/// [`Error::Numerical`] when the analysis fails (index overflow, memory).
pub fn analyse(
    pattern: SymbolicSparseColMatRef<'_, u32>,
    ordering: SymmetricOrdering<'_, u32>,
) -> Result<SymbolicCholesky<u32>> {
    factorize_symbolic_cholesky(pattern, Side::Lower, ordering, Default::default())
        .map_err(|e| fail("analysis", e))
}

/// The numeric factor of `matrix` (lower triangle, the analysed pattern).
///
/// # Errors
/// [`Error::Numerical`] when the matrix is not positive definite or the
/// factor does not fit in memory.
pub fn factorise(
    symbolic: &SymbolicCholesky<u32>,
    matrix: SparseColMatRef<'_, u32, f64>,
) -> Result<Vec<f64>> {
    let out_of_memory = || {
        fail(
            "factor",
            format!("{} MB do not fit in memory", (symbolic.len_val() * 8) >> 20),
        )
    };
    let mut values = Vec::new();
    values
        .try_reserve_exact(symbolic.len_val())
        .map_err(|_| out_of_memory())?;
    values.resize(symbolic.len_val(), 0.0);
    let mut buffer =
        MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()))
            .map_err(|_| out_of_memory())?;
    symbolic
        .factorize_numeric_llt::<f64>(
            &mut values,
            matrix,
            Side::Lower,
            LltRegularization::default(),
            PAR,
            MemStack::new(&mut buffer),
            Default::default(),
        )
        .map_err(|e| fail("factorisation", e))?;
    Ok(values)
}

/// Overwrites each column of `rhs` with the solution of `A x = rhs`, `A`
/// factorised as `values` on `symbolic`.
pub fn solve_in_place(symbolic: &SymbolicCholesky<u32>, values: &[f64], mut rhs: MatMut<'_, f64>) {
    let mut buffer = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), PAR));
    LltRef::new(symbolic, values).solve_in_place_with_conj(
        Conj::No,
        rhs.as_mut(),
        PAR,
        MemStack::new(&mut buffer),
    );
}

/// `L Lᵀ` of a sparse symmetric positive definite matrix (AMD ordering).
#[derive(Debug)]
pub struct SparseLlt {
    symbolic: SymbolicCholesky<u32>,
    values: Vec<f64>,
    /// How [`Self::solve_vector`] runs on a supernodal factor.
    plan: Option<Plan>,
}

impl SparseLlt {
    /// Factorises the `n × n` matrix whose lower triangle is `lower`
    /// (entries with `row ≥ col`; duplicates are summed).
    ///
    /// # Errors
    /// [`Error::Numerical`] when the matrix is not positive definite, an
    /// entry is out of range, or the factor does not fit in memory.
    pub fn new(n: usize, lower: &[Triplet<u32, u32, f64>]) -> Result<Self> {
        let matrix = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, lower)
            .map_err(|e| fail("assembly", e))?;
        let symbolic = analyse(matrix.symbolic(), SymmetricOrdering::Amd)?;
        let values = factorise(&symbolic, matrix.as_ref())?;
        let plan = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => Some(Plan::new(s)),
            SymbolicCholeskyRaw::Simplicial(_) => None,
        };
        Ok(Self {
            symbolic,
            values,
            plan,
        })
    }

    /// Overwrites each column of `rhs` with the solution of `A x = rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        solve_in_place(&self.symbolic, &self.values, rhs);
    }

    /// Overwrites `x` with the solution of `A x = x`: one right-hand side,
    /// by the crate's own loops (`vector_solve.rs`) on a supernodal factor (parallel over
    /// independent subtrees, the same bits on any number of threads).
    /// `scratch` is reused across calls.
    ///
    /// # Panics
    /// If `x.len()` is not the matrix's size.
    pub fn solve_vector(&self, x: &mut [f64], scratch: &mut Vec<f64>) {
        let n = self.symbolic.nrows();
        assert_eq!(x.len(), n, "right-hand side of the wrong length");
        let (SymbolicCholeskyRaw::Supernodal(supernodal), Some(plan)) =
            (self.symbolic.raw(), &self.plan)
        else {
            // Small or very sparse matrices: faer's simplicial solve.
            self.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
            return;
        };
        scratch.resize(n + plan.scratch_len(), 0.0);
        let (y, work) = scratch.split_at_mut(n);
        let perm = self.symbolic.perm();
        match perm {
            Some(p) => {
                for (yi, &from) in y.iter_mut().zip(p.arrays().0) {
                    *yi = x[from as usize];
                }
            }
            None => y.copy_from_slice(x),
        }
        plan.solve(supernodal, &self.values, y, work);
        match perm {
            Some(p) => {
                for (xi, &from) in x.iter_mut().zip(p.arrays().1) {
                    *xi = y[from as usize];
                }
            }
            None => x.copy_from_slice(y),
        }
    }

    /// Bytes of the factor.
    pub fn factor_bytes(&self) -> u64 {
        self.values.len() as u64 * 8
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::Mat;

    /// The 5-point Laplacian of a `side × side` grid plus `shift·I`,
    /// lower triangle: sparse, positive definite, and with enough fill for
    /// faer to choose the supernodal factor at `side` = 150 (60 is still
    /// simplicial).
    fn grid(side: usize, shift: f64) -> Vec<Triplet<u32, u32, f64>> {
        let id = |r: usize, c: usize| (r * side + c) as u32;
        let mut t = Vec::new();
        for r in 0..side {
            for c in 0..side {
                t.push(Triplet::new(id(r, c), id(r, c), 4.0 + shift));
                if r > 0 {
                    t.push(Triplet::new(id(r, c), id(r - 1, c), -1.0));
                }
                if c > 0 {
                    t.push(Triplet::new(id(r, c), id(r, c - 1), -1.0));
                }
            }
        }
        t
    }

    fn agrees_with_the_general_solve(side: usize, supernodal: bool) {
        let n = side * side;
        let llt = SparseLlt::new(n, &grid(side, 0.01)).unwrap();
        match (llt.symbolic.raw(), &llt.plan) {
            (SymbolicCholeskyRaw::Supernodal(s), Some(plan)) => {
                assert!(supernodal);
                // Cut into parallel tasks, the top a small part.
                let (tasks, top) = plan.shape(s);
                eprintln!("{tasks} tasks, top {:.1} % of the factor", 100.0 * top);
                assert!(tasks >= 8 && top < 0.25, "{tasks} tasks, top {top}");
            }
            _ => assert!(!supernodal),
        }
        let b: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let mut general = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
        llt.solve_in_place(general.as_mut());
        let mut x = b.clone();
        let mut scratch = Vec::new();
        llt.solve_vector(&mut x, &mut scratch);
        let scale = (0..n).map(|i| general[(i, 0)].abs()).fold(0.0, f64::max);
        for (i, xi) in x.iter().enumerate() {
            assert!((xi - general[(i, 0)]).abs() <= 1e-12 * scale, "row {i}");
        }
        // And it solves the system: A x = b, A applied from the grid.
        let at = |r: usize, c: usize| x[r * side + c];
        for r in 0..side {
            for c in 0..side {
                let mut ax = (4.01) * at(r, c);
                if r > 0 {
                    ax -= at(r - 1, c);
                }
                if r + 1 < side {
                    ax -= at(r + 1, c);
                }
                if c > 0 {
                    ax -= at(r, c - 1);
                }
                if c + 1 < side {
                    ax -= at(r, c + 1);
                }
                assert!(
                    (ax - b[r * side + c]).abs() < 1e-9,
                    "residual at ({r}, {c})"
                );
            }
        }
        // The scratch is reused: a second solve gives the same bits, and so
        // does one on a single thread.
        let mut again = b.clone();
        llt.solve_vector(&mut again, &mut scratch);
        assert_eq!(again, x);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let mut alone = b;
        one.install(|| llt.solve_vector(&mut alone, &mut Vec::new()));
        assert_eq!(alone, x);
    }

    #[test]
    fn the_parallel_supernodal_solve_agrees_with_faer_solves_the_system_on_any_thread_count() {
        agrees_with_the_general_solve(150, true);
    }

    #[test]
    fn a_simplicial_factor_takes_faer_s_solve() {
        agrees_with_the_general_solve(3, false);
    }
}
