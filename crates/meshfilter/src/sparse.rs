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
    factorize_symbolic_cholesky, supernodal::SymbolicSupernodalCholesky, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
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
    /// The most rows below any supernode's diagonal block (0 for a
    /// simplicial factor): the scratch of [`Self::solve_vector`].
    widest: usize,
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
        let widest = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(s) => (0..s.n_supernodes())
                .map(|k| s.supernode(k).pattern().len())
                .max()
                .unwrap_or(0),
            SymbolicCholeskyRaw::Simplicial(_) => 0,
        };
        Ok(Self {
            symbolic,
            values,
            widest,
        })
    }

    /// Overwrites each column of `rhs` with the solution of `A x = rhs`.
    pub fn solve_in_place(&self, rhs: MatMut<'_, f64>) {
        solve_in_place(&self.symbolic, &self.values, rhs);
    }

    /// Overwrites `x` with the solution of `A x = x`: one right-hand side,
    /// the loops written out over the supernodes (faer's general solve
    /// dispatches a dense triangular solve and a matrix product per
    /// supernode, and most supernodes of a mesh's factor have a few
    /// columns: that overhead was three quarters of a shift-invert Lanczos
    /// iteration). `scratch` is reused across calls.
    ///
    /// # Panics
    /// If `x.len()` is not the matrix's size.
    pub fn solve_vector(&self, x: &mut [f64], scratch: &mut Vec<f64>) {
        let n = self.symbolic.nrows();
        assert_eq!(x.len(), n, "right-hand side of the wrong length");
        let SymbolicCholeskyRaw::Supernodal(supernodal) = self.symbolic.raw() else {
            // Small or very sparse matrices: faer's simplicial solve.
            self.solve_in_place(MatMut::from_column_major_slice_mut(x, n, 1));
            return;
        };
        scratch.clear();
        scratch.resize(n + self.widest, 0.0);
        let (y, below) = scratch.split_at_mut(n);
        let perm = self.symbolic.perm();
        match perm {
            Some(p) => {
                for (yi, &from) in y.iter_mut().zip(p.arrays().0) {
                    *yi = x[from as usize];
                }
            }
            None => y.copy_from_slice(x),
        }
        // 256-bit vectors where the CPU has them (the same bits: no FMA).
        crate::exp::with_avx2(
            #[inline(always)]
            || {
                forward(supernodal, &self.values, y, below);
                backward(supernodal, &self.values, y, below);
            },
        );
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

/// Supernode `k` of a factor: its first column, its column count, the
/// rows below its diagonal block, and its values (column-major, one
/// column of `size + rows.len()` entries per column of the supernode).
fn supernode<'a>(
    symbolic: &'a SymbolicSupernodalCholesky<u32>,
    values: &'a [f64],
    k: usize,
) -> (usize, usize, &'a [u32], &'a [f64]) {
    let begin = symbolic.supernode_begin()[k] as usize;
    let size = symbolic.supernode_end()[k] as usize - begin;
    let vals = symbolic.col_ptr_for_val();
    (
        begin,
        size,
        symbolic.supernode(k).pattern(),
        &values[vals[k] as usize..vals[k + 1] as usize],
    )
}

/// `y ← L⁻¹ y`, supernode by supernode: the diagonal block's columns in
/// turn, and the block below accumulated in `below` and subtracted from
/// its rows once.
#[inline(always)]
fn forward(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    y: &mut [f64],
    below: &mut [f64],
) {
    for k in 0..symbolic.n_supernodes() {
        let (begin, size, rows, l) = supernode(symbolic, values, k);
        let height = size + rows.len();
        let below = &mut below[..rows.len()];
        below.fill(0.0);
        for j in 0..size {
            let column = &l[j * height..(j + 1) * height];
            let xj = y[begin + j] / column[j];
            y[begin + j] = xj;
            for (yi, &lij) in y[begin + j + 1..begin + size]
                .iter_mut()
                .zip(&column[j + 1..size])
            {
                *yi -= lij * xj;
            }
            for (b, &lij) in below.iter_mut().zip(&column[size..]) {
                *b += lij * xj;
            }
        }
        for (&r, &b) in rows.iter().zip(below.iter()) {
            y[r as usize] -= b;
        }
    }
}

/// `y ← L⁻ᵀ y`, supernodes in reverse: the rows below a supernode are
/// gathered into `below` once, then each column is one dot product with
/// them and one with the diagonal block's later entries.
#[inline(always)]
fn backward(
    symbolic: &SymbolicSupernodalCholesky<u32>,
    values: &[f64],
    y: &mut [f64],
    below: &mut [f64],
) {
    use crate::reduce::lane_dot;
    for k in (0..symbolic.n_supernodes()).rev() {
        let (begin, size, rows, l) = supernode(symbolic, values, k);
        let height = size + rows.len();
        let below = &mut below[..rows.len()];
        for (b, &r) in below.iter_mut().zip(rows) {
            *b = y[r as usize];
        }
        for j in (0..size).rev() {
            let column = &l[j * height..(j + 1) * height];
            let inner = lane_dot(&column[j + 1..size], &y[begin + j + 1..begin + size]);
            y[begin + j] = (y[begin + j] - lane_dot(&column[size..], below) - inner) / column[j];
        }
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
        assert_eq!(
            matches!(llt.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_)),
            supernodal
        );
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
        // The scratch is reused: a second solve gives the same bits.
        let mut again = b;
        llt.solve_vector(&mut again, &mut scratch);
        assert_eq!(again, x);
    }

    #[test]
    fn the_supernodal_vector_solve_agrees_with_faer_and_solves_the_system() {
        agrees_with_the_general_solve(150, true);
    }

    #[test]
    fn a_simplicial_factor_takes_faer_s_solve() {
        agrees_with_the_general_solve(3, false);
    }
}
