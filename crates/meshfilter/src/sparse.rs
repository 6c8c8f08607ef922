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
//! ([`crate::dual`]) and the shift-invert Lanczos of [`crate::spectral`].

use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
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
        Ok(Self { symbolic, values })
    }

    /// Overwrites each column of `rhs` with the solution of `A x = rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        solve_in_place(&self.symbolic, &self.values, rhs);
    }

    /// Bytes of the factor.
    pub fn factor_bytes(&self) -> u64 {
        self.values.len() as u64 * 8
    }
}
