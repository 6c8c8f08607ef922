//! Exact integration of a face-normal field (beyond the paper; §10, eq. 22).
//!
//! Instead of a few anisotropic steps, minimise
//!
//! ```text
//! ψ(X) + ε Σ_i ‖x_i − x_i⁰‖²
//! ```
//!
//! over the free vertices (fixed vertices keep x⁰). With `u = X − X⁰` the
//! normal equations are `(L_C + εI) u = −L_C X⁰` on the free vertices, where
//! `(L_C x)_i = Σ_j C_ij (x_i − x_j)` is the unnormalised anisotropic
//! Laplacian. They are solved matrix-free by conjugate gradients with the
//! Jacobi-type preconditioner `1 / (c_i + ε)` (c_i bounds the eigenvalues of
//! Σ_j C_ij). Starting from u = 0, CG never adds a component in the null
//! space of L_C (translations, sliding within flat regions), so even with
//! ε = 0 the solution moves vertices only as much as the normals require —
//! no tangential drift. ε > 0 (a dimensionless fidelity, C_ij being
//! dimensionless) makes the system definite, and it matters beyond that:
//! filtered normals are never exactly integrable, and the exact minimiser
//! of ψ alone may lie far from the input, with folded faces (Fandisk0.3 and
//! ε = 10⁻⁴: volume +29 %, mean normal error 44° against 9.6° for the
//! paper's 10 steps). The default ε = 0.3 — a vertex's C has trace ≈ 2 per
//! edge, so this is a few percent of its stiffness — keeps the solution as
//! close to the input as the paper's few steps (within 3 % of their error on
//! the four benchmark pairs) and converges in about 100 iterations.

use crate::error::{invalid, Error, Num, Result};
use crate::laplacian::anisotropic::{psi, AnisotropicLaplacian};
use crate::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// Options of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveOptions {
    /// ε, the weight of Σ‖x_i − x_i⁰‖² (dimensionless, ≥ 0).
    pub fidelity: f64,
    /// Stop when ‖r‖ ≤ tolerance · ‖b‖.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            fidelity: 0.3,
            tolerance: 1e-10,
            max_iterations: 5000,
        }
    }
}

/// What [`integrate`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// CG iterations.
    pub iterations: usize,
    /// ‖r‖ / ‖b‖ at the end (0 when b = 0).
    pub relative_residual: f64,
    /// Whether the tolerance was reached.
    pub converged: bool,
    /// ψ(X) at the solution.
    pub psi: f64,
    /// The integrability residual ψ(X) / Σ‖x_i − x̄‖² (§10), scale-free.
    pub integrability: f64,
}

fn dot(a: &[DVec3], b: &[DVec3]) -> f64 {
    a.par_iter()
        .zip(b)
        .with_min_len(4096)
        .map(|(p, q)| p.dot(*q))
        .sum()
}

/// Moves `x` (starting at X⁰) to the minimiser of ψ(X) + ε Σ‖x_i − x_i⁰‖²
/// with `op`'s fixed vertices held.
///
/// # Errors
/// [`Error::SizeMismatch`] when `x` does not match; [`Error::InvalidParameter`]
/// for a negative or non-finite ε or tolerance; [`Error::Numerical`] if the
/// iteration produced a non-finite value.
pub fn integrate(
    topology: &Topology,
    face_normals: &[DVec3],
    op: &AnisotropicLaplacian,
    x: &mut [DVec3],
    options: SolveOptions,
) -> Result<SolveReport> {
    let n = x.len();
    if n != op.fixed().len() {
        return Err(Error::SizeMismatch {
            what: "positions",
            found: n,
            expected: op.fixed().len(),
        });
    }
    let eps = options.fidelity;
    if !(eps >= 0.0 && eps.is_finite()) {
        return Err(invalid(
            "fidelity",
            format!("must be ≥ 0 and finite, got {}", Num(eps)),
        ));
    }
    if !(options.tolerance > 0.0 && options.tolerance.is_finite()) {
        return Err(invalid("tolerance", "must be positive and finite"));
    }
    let fixed = op.fixed();
    let inv_c = op.inverse_valence();
    // A u = P (L_C + εI) P u; L_C u = −cost_laplacian(u).
    let apply = |u: &[DVec3], out: &mut [DVec3]| {
        out.par_iter_mut()
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, o)| {
                *o = if fixed[i] {
                    DVec3::ZERO
                } else {
                    eps * u[i] - op.cost_laplacian_at(u, i)
                }
            });
    };
    let precondition = |r: &[DVec3], out: &mut [DVec3]| {
        out.par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(i, o)| {
                // 1/(c_i + ε) with c_i = 1/inv_c.
                *o = if fixed[i] || inv_c[i] == 0.0 {
                    DVec3::ZERO
                } else {
                    r[i] / (1.0 / inv_c[i] + eps)
                }
            });
    };
    // b = P cost_laplacian(X⁰).
    let mut r: Vec<DVec3> = (0..n)
        .into_par_iter()
        .with_min_len(2048)
        .map(|i| {
            if fixed[i] {
                DVec3::ZERO
            } else {
                op.cost_laplacian_at(x, i)
            }
        })
        .collect();
    let b_norm = dot(&r, &r).sqrt();
    // A right-hand side at rounding level (the normals are already
    // integrable) needs no iterations.
    let scale: f64 = x.par_iter().map(|p| p.length_squared()).sum::<f64>().sqrt();
    let mut u = vec![DVec3::ZERO; n];
    let mut iterations = 0;
    let mut rel = 0.0;
    if b_norm > 1e-14 * scale {
        let mut z = vec![DVec3::ZERO; n];
        precondition(&r, &mut z);
        let mut p = z.clone();
        let mut ap = vec![DVec3::ZERO; n];
        let mut rz = dot(&r, &z);
        rel = 1.0;
        while iterations < options.max_iterations && rel > options.tolerance {
            apply(&p, &mut ap);
            let pap = dot(&p, &ap);
            if pap.is_nan() || pap <= 0.0 {
                break; // p in the null space: nothing left to reduce
            }
            let alpha = rz / pap;
            u.par_iter_mut()
                .zip(&p)
                .for_each(|(ui, pi)| *ui += alpha * *pi);
            r.par_iter_mut()
                .zip(&ap)
                .for_each(|(ri, api)| *ri -= alpha * *api);
            iterations += 1;
            rel = dot(&r, &r).sqrt() / b_norm;
            precondition(&r, &mut z);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            p.par_iter_mut()
                .zip(&z)
                .for_each(|(pi, zi)| *pi = *zi + beta * *pi);
        }
    }
    x.par_iter_mut().zip(&u).for_each(|(xi, ui)| *xi += *ui);
    if x.iter().any(|p| !p.is_finite()) {
        return Err(Error::Numerical(
            "integration produced a non-finite position".into(),
        ));
    }
    let psi_value = psi(topology, face_normals, x);
    Ok(SolveReport {
        iterations,
        relative_residual: rel,
        converged: rel <= options.tolerance,
        psi: psi_value,
        integrability: integrability(psi_value, x),
    })
}

/// `ψ / Σ‖x_i − x̄‖²`, 0 for a mesh of one point.
pub fn integrability(psi_value: f64, x: &[DVec3]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let mean = x.iter().sum::<DVec3>() / x.len() as f64;
    let spread: f64 = x.iter().map(|p| (*p - mean).length_squared()).sum();
    if spread > 0.0 {
        psi_value / spread
    } else {
        0.0
    }
}
