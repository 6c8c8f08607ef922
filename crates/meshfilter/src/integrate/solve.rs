//! The exact minimisation of ψ(X) + ε Σ‖x_i − x_i⁰‖² (see the module
//! [`crate::integrate`]): its options, its report, and the one
//! preconditioned conjugate-gradient loop that both methods run.
//!
//! The system is `A u = b` with `A = P (L_C + εI) P` and
//! `b = −P L_C X⁰` on the free vertices (P zeroes the fixed ones). The two
//! methods differ only in the preconditioner:
//!
//! * [`SolveMethod::ConjugateGradient`]: Jacobi, `1 / (c_i + ε)` — no extra
//!   memory, but the iteration count grows with the mesh (3,471 on
//!   Fandisk0.3 with ε = 10⁻⁴, tens of thousands on 10⁶ vertices).
//! * [`SolveMethod::Cholesky`]: a sparse Cholesky factor of
//!   `A + δ·diag(c_i)` ([`PsiSolver`](super::PsiSolver)). With ε > 0 it is `A` itself up to
//!   δ = 10⁻¹⁰ and CG stops after one or two iterations; with ε = 0 the
//!   system is singular (translations and sliding within flat regions cost
//!   nothing), and δ makes the factor exist. PCG started from u = 0 then
//!   stays in `diag(c)⁻¹ range(A)`, so it converges to the same
//!   minimum-norm solution as the Jacobi iteration — the one that moves
//!   vertices only as much as the normals require — in a few iterations
//!   instead of thousands.

use super::{integrability, psi};
use crate::error::{invalid, Error, Num, Result};
use crate::laplacian::AnisotropicLaplacian;
use crate::mesh::reduce::sum_by;
use crate::mesh::topology::Topology;
use glam::DVec3;
use rayon::prelude::*;

/// From this fidelity up, [`SolveMethod::Auto`] runs CG: the Jacobi
/// iteration's condition number is about 2/ε whatever the mesh size, so it
/// converges in a bounded number of iterations (75 at ε = 0.3, 349 at
/// ε = 0.01 on a 45k-vertex torus), and at ε = 0.01 it takes about as long
/// as the factorisation (0.91 s against 1.07 s). Below it, the iteration
/// count grows with the mesh (38,389 at ε = 0 on the same torus: 47.6 s
/// against the direct solver's 1.08 s).
pub const AUTO_CG_FIDELITY: f64 = 0.01;

/// The rigidity η of [`SolveOptions::with_default_rigidity`] at ε = 0: the
/// Gaussian-bump design example lands within 0.54 % of the diagonal of the
/// analytic surface with it (0.63 % at 0.1, 0.92 % at 0.001), a half
/// cylinder within 0.013 %.
pub const DESIGN_RIGIDITY: f64 = 0.01;

/// Iterations after which [`SolveOptions::give_up_beyond`] judges the rate.
const PROBE_ITERATIONS: usize = 3;

/// How [`minimise_psi`](super::minimise_psi) solves its linear system.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SolveMethod {
    /// Cholesky when ε < [`AUTO_CG_FIDELITY`] and the factor fits in
    /// [`SolveOptions::max_factor_bytes`] (measured exactly by the symbolic
    /// analysis, before any numeric work), conjugate gradients otherwise.
    Auto,
    /// A sparse Cholesky factorisation (faer, AMD ordering) as the
    /// preconditioner of CG: converges in a few iterations.
    Cholesky,
    /// Jacobi-preconditioned CG, matrix-free: no memory beyond a few
    /// vectors, many iterations on large meshes.
    ConjugateGradient,
}

impl SolveMethod {
    /// The name used by the CLI and the reports.
    pub fn name(self) -> &'static str {
        match self {
            SolveMethod::Auto => "auto",
            SolveMethod::Cholesky => "cholesky",
            SolveMethod::ConjugateGradient => "cg",
        }
    }
}

/// Options of [`minimise_psi`](super::minimise_psi) (defaults: ε = 0.3, tolerance 10⁻¹⁰, 5000
/// iterations, method [`SolveMethod::Auto`] with a 4 GiB factor limit).
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SolveOptions {
    /// ε, the weight of Σ‖x_i − x_i⁰‖² (dimensionless, ≥ 0).
    pub fidelity: f64,
    /// Stop when ‖r‖ ≤ tolerance · ‖b‖.
    pub tolerance: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// How the system is solved.
    pub method: SolveMethod,
    /// [`SolveMethod::Auto`] uses Cholesky only when its factor takes at
    /// most this many bytes.
    pub max_factor_bytes: u64,
    /// η, the weight of the rotated-edge term `Σ_f Σ_{(i,j)∈∂f} ‖(x_i −
    /// x_j) − R_f (x⁰_i − x⁰_j)‖²` (dimensionless, ≥ 0), R_f the smallest
    /// rotation taking face f's normal at the start to its target: faces
    /// keep their own size and shape, turned to follow their new normals.
    /// ψ alone leaves the sizes free (a strip of faces with one normal can
    /// be any width), so shape design from a distant start with ε = 0
    /// needs η > 0 (e.g. 0.01) to be well posed.
    pub rigidity: f64,
    /// Give up (as [`Convergence::IterationLimit`]) once the convergence
    /// rate of the first iterations predicts more than this many in all:
    /// [`PsiSolver`](super::PsiSolver)'s trial of a kept factor.
    pub(super) give_up_beyond: Option<usize>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            fidelity: 0.3,
            tolerance: 1e-10,
            max_iterations: 5000,
            method: SolveMethod::Auto,
            max_factor_bytes: 4 << 30,
            rigidity: 0.0,
            give_up_beyond: None,
        }
    }
}

impl SolveOptions {
    /// Sets ε, the weight of Σ‖x_i − x_i⁰‖² (dimensionless, ≥ 0).
    pub fn with_fidelity(mut self, fidelity: f64) -> Self {
        self.fidelity = fidelity;
        self
    }

    /// Sets the relative residual at which the iteration stops.
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// Sets the iteration limit.
    pub fn with_max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }

    /// The rigidity used when the caller gives none: [`DESIGN_RIGIDITY`]
    /// when ε = 0 (ψ alone leaves face sizes free), else 0.
    pub fn with_default_rigidity(self) -> Self {
        let eta = if self.fidelity == 0.0 {
            DESIGN_RIGIDITY
        } else {
            0.0
        };
        self.with_rigidity(eta)
    }

    /// The options a user's choices give, the defaults filling what is
    /// not chosen (the rigidity as [`SolveOptions::with_default_rigidity`]):
    /// what the CLI and the Python package both build.
    pub fn with_choices(fidelity: Option<f64>, rigidity: Option<f64>, method: SolveMethod) -> Self {
        let options = Self::default()
            .with_fidelity(fidelity.unwrap_or(Self::default().fidelity))
            .with_default_rigidity()
            .with_method(method);
        match rigidity {
            Some(eta) => options.with_rigidity(eta),
            None => options,
        }
    }

    /// Sets η, the weight of the rotated-edge term ([`SolveOptions::rigidity`]).
    pub fn with_rigidity(mut self, rigidity: f64) -> Self {
        self.rigidity = rigidity;
        self
    }

    /// Sets the method.
    pub fn with_method(mut self, method: SolveMethod) -> Self {
        self.method = method;
        self
    }

    /// Sets the factor size up to which [`SolveMethod::Auto`] factorises.
    pub fn with_max_factor_bytes(mut self, bytes: u64) -> Self {
        self.max_factor_bytes = bytes;
        self
    }

    pub(super) fn validate(&self) -> Result<()> {
        if !(self.fidelity >= 0.0 && self.fidelity.is_finite()) {
            return Err(invalid(
                "fidelity",
                format!("must be ≥ 0 and finite, got {}", Num(self.fidelity)),
            ));
        }
        if !(self.rigidity >= 0.0 && self.rigidity.is_finite()) {
            return Err(invalid(
                "rigidity",
                format!("must be ≥ 0 and finite, got {}", Num(self.rigidity)),
            ));
        }
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(invalid("tolerance", "must be positive and finite"));
        }
        Ok(())
    }
}

/// How [`minimise_psi`](super::minimise_psi)'s iteration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convergence {
    /// The relative residual reached the tolerance.
    Converged,
    /// The iteration limit came first: the result is the last iterate.
    IterationLimit,
    /// The search direction fell into the null space of the system (only
    /// with ε = 0): what is left of the residual cannot be reduced.
    Stalled,
}

/// What [`minimise_psi`](super::minimise_psi) did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// CG iterations.
    pub iterations: usize,
    /// ‖r‖ / ‖b‖ at the end (0 when b = 0).
    pub relative_residual: f64,
    /// How the iteration ended.
    pub outcome: Convergence,
    /// ψ(X) at the solution.
    pub psi: f64,
    /// The integrability residual ψ(X) / Σ‖x_i − x̄‖² (§10), scale-free.
    pub integrability: f64,
    /// The method that ran ([`SolveMethod::Cholesky`] or
    /// [`SolveMethod::ConjugateGradient`], never `Auto`).
    pub method: SolveMethod,
    /// Bytes of the Cholesky factor (0 for CG).
    pub factor_bytes: u64,
    /// True when a [`PsiSolver`](super::PsiSolver) solved with the factor kept from its
    /// previous solve, without factorising again.
    pub factor_reused: bool,
}

impl SolveReport {
    /// True when the tolerance was reached ([`Convergence::Converged`]).
    pub fn converged(&self) -> bool {
        self.outcome == Convergence::Converged
    }
}

/// Σ aᵢ·bᵢ, in a fixed order (the same bits on any number of threads).
fn dot(a: &[DVec3], b: &[DVec3]) -> f64 {
    sum_by(a.len().min(b.len()), |i| a[i].dot(b[i]))
}

pub(super) fn check_shapes(op: &AnisotropicLaplacian, x: &[DVec3]) -> Result<()> {
    if x.len() != op.fixed().len() {
        return Err(Error::SizeMismatch {
            what: "positions",
            found: x.len(),
            expected: op.fixed().len(),
        });
    }
    Ok(())
}

/// A preconditioner `z = M⁻¹ r` of the free vertices' system.
pub(super) type Preconditioner<'a> = dyn FnMut(&[DVec3], &mut [DVec3]) -> Result<()> + 'a;

/// The PCG loop, with the Jacobi preconditioner when `factor` is `None`.
/// `x` and the options are checked by the callers.
pub(super) fn minimise_with(
    topology: &Topology,
    face_normals: &[DVec3],
    op: &AnisotropicLaplacian,
    x: &mut [DVec3],
    options: SolveOptions,
    factor: Option<(&mut Preconditioner, u64)>,
) -> Result<SolveReport> {
    let n = x.len();
    let eps = options.fidelity;
    let fixed = op.fixed();
    let inv_c = op.inverse_valence();
    let rigidity = Rigidity::new(topology, face_normals, x, options.rigidity);
    // A u = P (L_C + εI + η L_w) P u; L_C u = −cost_laplacian(u).
    let apply = |u: &[DVec3], out: &mut [DVec3]| {
        out.par_iter_mut()
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, o)| {
                *o = if fixed[i] {
                    DVec3::ZERO
                } else {
                    eps * u[i] - op.cost_laplacian_at(u, i) + rigidity.apply_at(topology, u, i)
                }
            });
    };
    let mut jacobi = |r: &[DVec3], out: &mut [DVec3]| -> Result<()> {
        out.par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(i, o)| {
                // 1/(c_i + ε + η w_i) with c_i = 1/inv_c.
                *o = if fixed[i] || inv_c[i] == 0.0 {
                    DVec3::ZERO
                } else {
                    r[i] / (1.0 / inv_c[i] + eps + rigidity.diagonal_at(topology, i))
                }
            });
        Ok(())
    };
    let (method, factor_bytes) = match &factor {
        Some((_, bytes)) => (SolveMethod::Cholesky, *bytes),
        None => (SolveMethod::ConjugateGradient, 0),
    };
    let precondition: &mut Preconditioner = match factor {
        Some((p, _)) => p,
        None => &mut jacobi,
    };
    // b = P (cost_laplacian(X⁰) + η Σ g).
    let mut r: Vec<DVec3> = (0..n)
        .into_par_iter()
        .with_min_len(2048)
        .map(|i| {
            if fixed[i] {
                DVec3::ZERO
            } else {
                op.cost_laplacian_at(x, i) + rigidity.rhs_at(topology, x, i)
            }
        })
        .collect();
    let b_norm = dot(&r, &r).sqrt();
    // A right-hand side at rounding level (the normals are already
    // integrable) needs no iterations.
    let scale: f64 = dot(x, x).sqrt();
    let mut u = vec![DVec3::ZERO; n];
    let mut iterations = 0;
    let mut rel = 0.0;
    let mut gave_up = false;
    if b_norm > 1e-14 * scale {
        let mut z = vec![DVec3::ZERO; n];
        precondition(&r, &mut z)?;
        let mut p = z.clone();
        let mut ap = vec![DVec3::ZERO; n];
        let mut rz = dot(&r, &z);
        rel = dot(&r, &r).sqrt() / b_norm;
        while iterations < options.max_iterations && rel > options.tolerance {
            crate::cancel::check()?;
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
            if let Some(limit) = options.give_up_beyond {
                // rel ≈ ρ^k after k iterations: ln(tol)/ln(ρ) in all.
                if iterations >= PROBE_ITERATIONS
                    && rel > options.tolerance
                    && (rel >= 1.0
                        || iterations as f64 * options.tolerance.ln() / rel.ln() > limit as f64)
                {
                    gave_up = true;
                    break;
                }
            }
            precondition(&r, &mut z)?;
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
        outcome: if rel <= options.tolerance {
            Convergence::Converged
        } else if gave_up || iterations >= options.max_iterations {
            Convergence::IterationLimit
        } else {
            Convergence::Stalled
        },
        psi: psi_value,
        integrability: integrability(psi_value, x),
        method,
        factor_bytes,
        factor_reused: false,
    })
}

/// `w_ij` of star entry `k`: the number of faces on its edge (the weight of
/// the edge in the rotated-edge term's Laplacian `L_w`).
#[inline]
pub(super) fn edge_weight(topology: &Topology, k: usize) -> f64 {
    topology
        .edge_faces()
        .degree(topology.star_edges()[k] as usize) as f64
}

/// The rotated-edge term `η Σ_f Σ_{(i,j)∈∂f} ‖(x_i − x_j) − R_f (x⁰_i −
/// x⁰_j)‖²`, R_f the smallest rotation taking face f's normal at the start
/// X⁰ to its target normal.
///
/// ψ only sees the components of the edges along the normals, so the
/// normals alone leave the sizes of the faces free: a strip of faces with
/// one normal (a cylinder's) can be any width, and normals that are not
/// exactly integrable pull the exact minimiser of ψ far from any useful
/// shape (a bump's normals on a flat grid with its boundary fixed: 37
/// units of tangential motion on a unit grid). With η > 0 every face
/// keeps its own edges, turned to follow its new normal: the design case
/// of §12 where the start is far from the result (a flat grid bent into a
/// half cylinder lands on the cylinder) is well posed with ε = 0.
/// Its normal-equation part is `η L_w u = η Σ g`, with `L_w` the graph
/// Laplacian weighted by the number of faces on each edge and
/// `g = (R_f − I)(x⁰_i − x⁰_j)`.
pub(super) struct Rigidity {
    eta: f64,
    /// R_f per face (empty when η = 0).
    rotations: Vec<glam::DMat3>,
}

impl Rigidity {
    pub(super) fn new(topology: &Topology, target: &[DVec3], x0: &[DVec3], eta: f64) -> Self {
        if eta == 0.0 {
            return Self {
                eta,
                rotations: Vec::new(),
            };
        }
        let rotations = (0..topology.face_count())
            .into_par_iter()
            .with_min_len(1024)
            .map(|f| {
                let corners = topology.face_vertices(f);
                // Newell's normal of the start.
                let mut n = DVec3::ZERO;
                for (k, &a) in corners.iter().enumerate() {
                    let b = corners[(k + 1) % corners.len()];
                    n += x0[a as usize].cross(x0[b as usize]);
                }
                let (from, to) = (n.normalize_or_zero(), target[f].normalize_or_zero());
                if from == DVec3::ZERO || to == DVec3::ZERO {
                    glam::DMat3::IDENTITY
                } else {
                    glam::DMat3::from_quat(glam::DQuat::from_rotation_arc(from, to))
                }
            })
            .collect();
        Self { eta, rotations }
    }

    /// `η Σ_j w_ij (u_i − u_j)` at vertex `i`.
    #[inline]
    pub(super) fn apply_at(&self, topology: &Topology, u: &[DVec3], i: usize) -> DVec3 {
        if self.eta == 0.0 {
            return DVec3::ZERO;
        }
        let stars = topology.stars();
        let d: DVec3 = stars
            .row_range(i)
            .map(|k| edge_weight(topology, k) * (u[i] - u[stars.targets()[k] as usize]))
            .sum();
        self.eta * d
    }

    /// `η Σ_j w_ij`, the diagonal of `η L_w` at vertex `i`.
    #[inline]
    pub(super) fn diagonal_at(&self, topology: &Topology, i: usize) -> f64 {
        if self.eta == 0.0 {
            return 0.0;
        }
        let w: f64 = topology
            .stars()
            .row_range(i)
            .map(|k| edge_weight(topology, k))
            .sum();
        self.eta * w
    }

    /// `η Σ_j Σ_{f ∈ F_ij} (R_f − I)(x⁰_i − x⁰_j)` at vertex `i`.
    fn rhs_at(&self, topology: &Topology, x0: &[DVec3], i: usize) -> DVec3 {
        if self.eta == 0.0 {
            return DVec3::ZERO;
        }
        let (stars, star_edges, edge_faces) = (
            topology.stars(),
            topology.star_edges(),
            topology.edge_faces(),
        );
        let mut g = DVec3::ZERO;
        for k in stars.row_range(i) {
            let e = x0[i] - x0[stars.targets()[k] as usize];
            for &f in edge_faces.row(star_edges[k] as usize) {
                g += self.rotations[f as usize] * e - e;
            }
        }
        self.eta * g
    }
}
