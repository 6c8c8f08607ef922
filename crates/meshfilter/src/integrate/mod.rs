//! Integration of a face-normal field into vertex positions (paper §10,
//! eq. 22): moving the vertices so that every edge is orthogonal to its
//! faces' normals, i.e. reducing
//!
//! ```text
//! ψ(X) = Σ_f Σ_{(i,j) ∈ ∂f} (n_fᵀ (x_i − x_j))²
//! ```
//!
//! This is the one meaning of "integrate" in meshfilter: phase 2 of the
//! paper's algorithm ([`crate::denoise`]) and shape design by editing
//! normals both call [`integrate_normals`], in one of two ways
//! ([`Integration`]):
//!
//! * **Steps** (the paper): a vertex filter run with the linear
//!   anisotropic Laplacian built once from the normals
//!   ([`AnisotropicLaplacian`]), a few steps of preconditioned descent on ψ.
//! * **Solve** (beyond the paper): [`minimise_psi`] minimises
//!
//! ```text
//! ψ(X) + ε Σ_i ‖x_i − x_i⁰‖²
//! ```
//!
//! over the free vertices (fixed vertices keep x⁰). With `u = X − X⁰` the
//! normal equations are `(L_C + εI) u = −L_C X⁰` on the free vertices, where
//! `(L_C x)_i = Σ_j C_ij (x_i − x_j)` is the unnormalised anisotropic
//! Laplacian. They are solved by preconditioned conjugate gradients, the
//! preconditioner being either Jacobi `1 / (c_i + ε)` (c_i bounds the
//! eigenvalues of Σ_j C_ij; matrix-free) or a sparse Cholesky factor of the
//! system ([`PsiSolver`]; a few iterations however small ε is), chosen by
//! [`SolveMethod`] (see `solve.rs`). Starting from u = 0, CG never adds a
//! component in the null space of L_C (translations, sliding within flat
//! regions), so even with ε = 0 the solution moves vertices only as much as
//! the normals require — no tangential drift. ε > 0 (a dimensionless fidelity, C_ij being
//! dimensionless) makes the system definite, and it matters beyond that:
//! filtered normals are never exactly integrable, and the exact minimiser
//! of ψ alone may lie far from the input, with folded faces. The default ε = 0.3 — a vertex's C has trace ≈ 2 per
//! edge, so this is a few percent of its stiffness — keeps the solution as
//! close to the input as the paper's few steps (within 3 % of their error on
//! the four benchmark pairs) and the Jacobi iteration converges in about
//! 100 iterations.
//!
//! Holds `solve` (one PCG loop), `cholesky` (the factor as its
//! preconditioner), `sparse` and `vector_solve` (the sequential sparse
//! Cholesky and its one-vector solve). Uses [`crate::mesh`],
//! [`crate::laplacian`], [`crate::filter`] and [`crate::cancel`].

mod cholesky;
mod solve;
pub mod sparse;
mod vector_solve;

pub use cholesky::{PsiSolver, REUSE_ITERATIONS};
pub use solve::{
    Convergence, SolveMethod, SolveOptions, SolveReport, AUTO_CG_FIDELITY, DESIGN_RIGIDITY,
};

use crate::error::{Error, Result};
use crate::filter::smooth::{apply_filter_in, LoopOptions};
use crate::filter::Filter;
use crate::laplacian::{AnisotropicLaplacian, Smoother, SunBuffers, SunUpdate};
use crate::mesh::reduce::sum_by;
use crate::mesh::topology::Topology;
use crate::mesh::Mesh;
use glam::DVec3;

/// Moves `x` (starting at X⁰) to the minimiser of ψ(X) + ε Σ‖x_i − x_i⁰‖²
/// with `op`'s fixed vertices held, by `options.method` (for repeated
/// solves on one connectivity, keep a [`PsiSolver`] instead).
///
/// Shapes: `face_normals` has one entry per face, `x` one per vertex (`op`'s node count).
///
/// # Errors
/// [`Error::SizeMismatch`] when `x` does not match; [`Error::InvalidParameter`]
/// for a negative or non-finite ε or tolerance; [`Error::Numerical`] if the
/// iteration produced a non-finite value.
pub fn minimise_psi(
    topology: &Topology,
    face_normals: &[DVec3],
    op: &AnisotropicLaplacian,
    x: &mut [DVec3],
    options: SolveOptions,
) -> Result<SolveReport> {
    solve::check_shapes(op, x)?;
    options.validate()?;
    let solver = match options.method {
        SolveMethod::ConjugateGradient => None,
        SolveMethod::Cholesky => Some(PsiSolver::new(op)?),
        SolveMethod::Auto if options.fidelity >= AUTO_CG_FIDELITY => None,
        SolveMethod::Auto => {
            let solver = PsiSolver::new(op)?;
            (solver.factor_bytes() <= options.max_factor_bytes).then_some(solver)
        }
    };
    match solver {
        Some(mut solver) => solver.solve(topology, face_normals, op, x, options),
        None => solve::minimise_with(topology, face_normals, op, x, options, None),
    }
}

/// `ψ(X) = Σ_f Σ_{(i,j) ∈ ∂f} (n_fᵀ (x_i − x_j))²` (eq. 22): zero exactly
/// when every edge is orthogonal to its faces' normals.
///
/// Shapes: `face_normals` has one entry per face, `x` one per vertex.
pub fn psi(topology: &Topology, face_normals: &[DVec3], x: &[DVec3]) -> f64 {
    let edges = topology.edges();
    let edge_faces = topology.edge_faces();
    sum_by(edges.len(), |e| {
        let [a, b] = edges[e];
        let d = x[a as usize] - x[b as usize];
        edge_faces
            .row(e)
            .iter()
            .map(|&f| face_normals[f as usize].dot(d).powi(2))
            .sum::<f64>()
    })
}

/// How phase 2 turns normals into positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Integration {
    /// Run the vertex filter with the anisotropic operator (the paper).
    Steps,
    /// Run the vertex filter with Sun et al.'s vertex update
    /// ([`SunUpdate`]; λ = 1 is theirs), the
    /// one guided normal filtering uses.
    SunSteps,
    /// Minimise ψ exactly ([`minimise_psi`]).
    Solve(SolveOptions),
}

/// What [`integrate_normals`] produced.
#[derive(Debug, Clone)]
pub struct Integrated {
    /// New vertex positions (same order).
    pub positions: Vec<DVec3>,
    /// ψ of the starting positions against the normals.
    pub psi_before: f64,
    /// ψ of the result against the normals.
    pub psi_after: f64,
    /// The solver's report for [`Integration::Solve`].
    pub solve: Option<SolveReport>,
}

/// Phase 2 alone (§10): moves the vertices of `mesh` so that its faces
/// follow the face normals `normals` — the linear anisotropic operator is
/// built from them once, then `vertex_filter` runs with it, or ψ is
/// minimised exactly. This is shape design by editing normals: change some
/// faces' normals (e.g. in the PLY written by `meshfilter normals`) and
/// integrate. Non-unit normals are normalised; zero normals (degenerate
/// faces) constrain nothing. `progress` is called after each step.
///
/// Shapes: `normals` has one entry per face; `fixed` is empty or has one flag per vertex.
///
/// # Errors
/// A normal count that is not the face count, a non-finite normal (naming
/// the face), a fixed mask of the wrong length, non-finite results.
///
/// # Examples
/// ```
/// use meshfilter::{shapes, Topology};
/// use meshfilter::integrate::{integrate_normals, Integration};
/// use meshfilter::filter::Filter;
/// use meshfilter::mesh::geometry::face_normals;
/// use meshfilter::integrate::SolveOptions;
/// // The normals of a sphere, integrated from a noisy start.
/// let sphere = shapes::icosphere(2);
/// let topology = Topology::new(&sphere);
/// let target = face_normals(&sphere);
/// let start: Vec<_> = sphere.positions().iter().enumerate()
///     .map(|(i, p)| *p * (1.0 + 0.05 * ((i % 7) as f64 - 3.0) / 3.0)).collect();
/// let noisy = sphere.with_positions(start)?;
/// let out = integrate_normals(&noisy, &topology, &target, &[], &Filter::laplacian(0.5, 10)?,
///     Integration::Solve(SolveOptions::default()), &mut |_| {})?;
/// assert!(out.psi_after < 0.01 * out.psi_before);
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn integrate_normals(
    mesh: &Mesh,
    topology: &Topology,
    normals: &[DVec3],
    fixed: &[bool],
    vertex_filter: &Filter,
    integration: Integration,
    progress: &mut dyn FnMut(usize),
) -> Result<Integrated> {
    let phase2 = Phase2 {
        fixed,
        vertex_filter,
        integration,
    };
    integrate_normals_with(
        mesh,
        topology,
        normals,
        &phase2,
        true,
        progress,
        &mut Phase2Buffers::default(),
    )
}

/// The allocations of phase 2 that [`crate::denoise`] keeps from one
/// round to the next (contents rewritten every round): on a large mesh a
/// fresh buffer costs a page fault per 4 KiB, which was a sixth of a
/// 20-round guided denoise.
#[derive(Debug, Default)]
pub(crate) struct Phase2Buffers {
    unit: Vec<DVec3>,
    next: Vec<DVec3>,
    sun: SunBuffers,
}

/// What phase 2 does: the vertices it holds, its schedule (for the steps)
/// and how it integrates.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Phase2<'a> {
    /// Vertices that do not move (empty, or one flag per vertex).
    pub fixed: &'a [bool],
    /// The vertex filter of the steps.
    pub vertex_filter: &'a Filter,
    /// Steps or the exact solve.
    pub integration: Integration,
}

/// [`integrate_normals`], with ψ before and after computed only when
/// `with_psi` (NaN otherwise): the rounds of [`crate::denoise`] report the
/// last round's alone.
pub(crate) fn integrate_normals_with(
    mesh: &Mesh,
    topology: &Topology,
    normals: &[DVec3],
    phase2: &Phase2,
    with_psi: bool,
    progress: &mut dyn FnMut(usize),
    buffers: &mut Phase2Buffers,
) -> Result<Integrated> {
    let Phase2 {
        fixed,
        vertex_filter,
        integration,
    } = *phase2;
    let energy = |unit: &[DVec3], x: &[DVec3]| {
        if with_psi {
            psi(topology, unit, x)
        } else {
            f64::NAN
        }
    };
    check_normal_field(normals, mesh.face_count(), "face")?;
    // Unit normals (phase 1's) are used as they are, others normalised.
    let mut unit = std::mem::take(&mut buffers.unit);
    unit.clear();
    unit.extend(normals.iter().map(|&n| {
        if (n.length_squared() - 1.0).abs() <= 1e-12 {
            n
        } else {
            n.normalize_or_zero()
        }
    }));
    let mut x = mesh.positions().to_vec();
    let psi_before = energy(&unit, &x);
    let next = &mut buffers.next;
    let mut steps = |op: &mut dyn Smoother, x: &mut Vec<DVec3>| {
        apply_filter_in(op, x, vertex_filter, LoopOptions::default(), progress, next)
    };
    let solve = match integration {
        Integration::Steps => {
            steps(
                &mut AnisotropicLaplacian::new(topology, &unit, fixed)?,
                &mut x,
            )?;
            None
        }
        Integration::SunSteps => {
            let sun = std::mem::take(&mut buffers.sun);
            let mut sun = SunUpdate::with_buffers(topology, &unit, fixed, sun)?;
            let done = steps(&mut sun, &mut x);
            buffers.sun = sun.into_buffers();
            done?;
            None
        }
        Integration::Solve(s) => {
            let op = AnisotropicLaplacian::new(topology, &unit, fixed)?;
            Some(minimise_psi(topology, &unit, &op, &mut x, s)?)
        }
    };
    let psi_after = energy(&unit, &x);
    buffers.unit = unit;
    Ok(Integrated {
        positions: x,
        psi_before,
        psi_after,
        solve,
    })
}

/// Refuses a normal field of the wrong length (`count` per `element`,
/// "face" or "vertex") or with a non-finite normal, naming the element.
pub(crate) fn check_normal_field(normals: &[DVec3], count: usize, element: &str) -> Result<()> {
    if normals.len() != count {
        return Err(Error::SizeMismatch {
            what: if element == "face" {
                "face normals"
            } else {
                "vertex normals"
            },
            found: normals.len(),
            expected: count,
        });
    }
    if let Some(k) = normals.iter().position(|n| !n.is_finite()) {
        return Err(Error::Numerical(format!(
            "{element} {k} has a non-finite normal {}",
            normals[k]
        )));
    }
    Ok(())
}

/// `ψ / Σ‖x_i − x̄‖²`, 0 for a mesh of one point.
///
/// Shapes: `x` has one entry per vertex.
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
