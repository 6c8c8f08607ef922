//! A sparse symmetric positive definite factorisation (faer's supernodal
//! Cholesky with its AMD ordering), run sequentially: faer's parallel
//! factorisation was no faster on 2 cores and its result depends on the
//! thread count, which meshfilter's never does (faer's default is parallel,
//! so its high-level `sp_cholesky` is not used).
//!
//! Used by dual mesh resampling ([`crate::dual`]) and the shift-invert
//! Lanczos of [`crate::spectral`]; the integration's block-structured system
//! has its own ([`crate::integrate::PsiSolver`]).

use crate::error::{Error, Result};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};

const PAR: Par = Par::Seq;

/// `L Lᵀ` of a sparse symmetric positive definite matrix.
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
        let fail = |what: &str, e: String| Error::Numerical(format!("sparse Cholesky {what}: {e}"));
        let matrix = SparseColMat::<u32, f64>::try_new_from_triplets(n, n, lower)
            .map_err(|e| fail("assembly", format!("{e:?}")))?;
        let symbolic = factorize_symbolic_cholesky(
            matrix.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| fail("analysis", format!("{e:?}")))?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|_| fail("factor", "out of memory".into()))?;
        values.resize(symbolic.len_val(), 0.0);
        let mut buffer = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()),
        )
        .map_err(|_| fail("workspace", "out of memory".into()))?;
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                matrix.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                PAR,
                MemStack::new(&mut buffer),
                Default::default(),
            )
            .map_err(|e| fail("factorisation", format!("{e:?}")))?;
        Ok(Self { symbolic, values })
    }

    /// Overwrites each column of `rhs` with the solution of `A x = rhs`.
    pub fn solve_in_place(&self, mut rhs: MatMut<'_, f64>) {
        let mut buffer = MemBuffer::new(
            self.symbolic
                .solve_in_place_scratch::<f64>(rhs.ncols(), PAR),
        );
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            PAR,
            MemStack::new(&mut buffer),
        );
    }

    /// Bytes of the factor.
    pub fn factor_bytes(&self) -> u64 {
        self.values.len() as u64 * 8
    }
}
