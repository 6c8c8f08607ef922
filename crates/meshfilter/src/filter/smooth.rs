//! The smoothing loop, written once for every operator (paper Fig. 4/5).
//!
//! [`run_schedule`] runs λ_0..λ_{N−1} over any [`Smoother`], refreshing a
//! non-linear operator's weights every `refresh_every` steps;
//! [`apply_filter`] also evaluates Chebyshev-form filters with the
//! three-term recurrence, which needs only "take one step of size 1":
//! `x̄ⁿ = 2x̄ⁿ⁻¹ − x̄ⁿ⁻² + Δx̄ⁿ⁻¹ = step(x̄ⁿ⁻¹, 1) + x̄ⁿ⁻¹ − x̄ⁿ⁻²`.

use crate::error::{invalid, Error, Result};
use crate::filter::Filter;
use crate::laplacian::Smoother;
use glam::DVec3;
use rayon::prelude::*;

/// Options of the smoothing loop (default: refresh every step).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct LoopOptions {
    /// A non-linear operator recomputes its weights before every
    /// `refresh_every`-th step (1 = every step, as in the paper).
    pub refresh_every: usize,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self { refresh_every: 1 }
    }
}

impl LoopOptions {
    /// Refreshes a non-linear operator before every `k`-th step.
    pub fn with_refresh_every(mut self, k: usize) -> Self {
        self.refresh_every = k;
        self
    }
}

/// Runs a product-form schedule: `x ← step(x, λ_h)` for each h in order. A
/// non-linear operator is refreshed from the current `x` before steps
/// 0, k, 2k, … (k = `refresh_every`). Consecutive steps are handed to the
/// operator several at a time ([`Smoother::fused_steps`]) or two at a time
/// ([`Smoother::fused_pair`]) when it can take them in one pass; the
/// result is the same.
/// `progress` is called with the number of steps done after each step or
/// fused pass.
///
/// Shapes: `x` has one entry per node of `op` (vertices, or faces for normals); `lambdas` are the steps in order.
///
/// # Errors
/// [`Error::SizeMismatch`] when `x` does not match the operator;
/// [`Error::NonFiniteNode`] if a step produced a non-finite value.
pub fn run_schedule<S: Smoother + ?Sized>(
    op: &mut S,
    x: &mut Vec<DVec3>,
    lambdas: &[f64],
    options: LoopOptions,
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    run_schedule_in(op, x, lambdas, options, progress, &mut Vec::new())
}

/// [`run_schedule`] with the second buffer of the steps given (`next`,
/// resized; what it holds afterwards is unspecified), so that a caller
/// looping over rounds allocates it once.
pub(crate) fn run_schedule_in<S: Smoother + ?Sized>(
    op: &mut S,
    x: &mut Vec<DVec3>,
    lambdas: &[f64],
    options: LoopOptions,
    progress: &mut dyn FnMut(usize),
    next: &mut Vec<DVec3>,
) -> Result<()> {
    check_len(op, x)?;
    next.resize(x.len(), DVec3::ZERO);
    let every = options.refresh_every.max(1);
    let nonlinear = op.is_nonlinear();
    // Refreshing before every step is left to the operator, which may fuse
    // it into the step; sparser refreshes are done here.
    let refresh_each = nonlinear && every == 1;
    let mut h = 0;
    while h < lambdas.len() {
        crate::cancel::check()?;
        if nonlinear && !refresh_each && h % every == 0 {
            op.refresh(x);
        }
        // The steps up to the next sparse refresh may run as one pass
        // (several steps, or a fused pair), with the same result.
        let end = match nonlinear && !refresh_each {
            true => lambdas.len().min((h / every + 1) * every),
            false => lambdas.len(),
        };
        let pair = h + 1 < end;
        let many = match pair {
            true => op.fused_steps(x, &lambdas[h..end], refresh_each, next),
            false => 0,
        };
        let taken = if many > 0 {
            many
        } else if pair && op.fused_pair(x, [lambdas[h], lambdas[h + 1]], refresh_each, next) {
            2
        } else {
            if refresh_each {
                op.refresh_and_step(x, lambdas[h], next);
            } else {
                op.step(x, lambdas[h], next);
            }
            1
        };
        std::mem::swap(x, next);
        h += taken;
        progress(h);
    }
    check_finite(x)
}

/// Applies a filter to a signal: product form through [`run_schedule`],
/// Chebyshev form through the three-term recurrence (linear operators only).
///
/// Shapes: `x` has one entry per node of `op` (vertices, or faces for normals).
///
/// # Errors
/// As [`run_schedule`]; [`Error::InvalidParameter`] for a Chebyshev filter
/// on a non-linear operator.
///
/// # Examples
/// ```
/// use meshfilter::{shapes, Topology};
/// use meshfilter::laplacian::constraints::Constraints;
/// use meshfilter::filter::Filter;
/// use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
/// use meshfilter::filter::smooth::{apply_filter, LoopOptions};
/// let mesh = shapes::icosphere(3);
/// let topology = Topology::new(&mesh);
/// let mut op = IsotropicLaplacian::new(&mesh, &topology, EdgeCost::Uniform, &Constraints::none())?;
/// let mut x = mesh.positions().to_vec();
/// apply_filter(&mut op, &mut x, &Filter::taubin(0.6307, -0.6732, 10)?, LoopOptions::default(), &mut |_| {})?;
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn apply_filter<S: Smoother + ?Sized>(
    op: &mut S,
    x: &mut Vec<DVec3>,
    filter: &Filter,
    options: LoopOptions,
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    apply_filter_in(op, x, filter, options, progress, &mut Vec::new())
}

/// [`apply_filter`] with the steps' second buffer given
/// ([`run_schedule_in`]).
pub(crate) fn apply_filter_in<S: Smoother + ?Sized>(
    op: &mut S,
    x: &mut Vec<DVec3>,
    filter: &Filter,
    options: LoopOptions,
    progress: &mut dyn FnMut(usize),
    next: &mut Vec<DVec3>,
) -> Result<()> {
    match filter {
        Filter::Schedule(lambdas) => run_schedule_in(op, x, lambdas, options, progress, next),
        Filter::Chebyshev(c) => {
            if !op.has_linear_polynomials() {
                return Err(invalid(
                    "filter",
                    "the windowed-sinc filter needs a linear operator on a linear signal \
                     (a non-linear operator, or normals on the sphere, have no Chebyshev form)",
                ));
            }
            check_len(op, x)?;
            chebyshev(op, x, c, progress)?;
            check_finite(x)
        }
    }
}

/// [`apply_filter`] on a copy of `signal`, returned: the usual way to smooth
/// a mesh's positions. The copy is made in parallel (on a large mesh,
/// touching fresh memory from one thread costs as much as a smoothing step).
///
/// Shapes: `signal` has one entry per node of `op`; so has the result.
///
/// # Errors
/// As [`apply_filter`].
///
/// # Examples
/// ```
/// use meshfilter::{shapes, Topology};
/// use meshfilter::laplacian::constraints::Constraints;
/// use meshfilter::filter::Filter;
/// use meshfilter::laplacian::{EdgeCost, IsotropicLaplacian};
/// use meshfilter::filter::smooth::{filtered, LoopOptions};
/// let mesh = shapes::icosphere(3);
/// let topology = Topology::new(&mesh);
/// let mut op = IsotropicLaplacian::new(&mesh, &topology, EdgeCost::Uniform, &Constraints::none())?;
/// let taubin = Filter::taubin(0.6307, -0.6732, 10)?;
/// let smoothed = filtered(&mut op, mesh.positions(), &taubin, LoopOptions::default(), &mut |_| {})?;
/// assert_eq!(smoothed.len(), mesh.vertex_count());
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn filtered<S: Smoother + ?Sized>(
    op: &mut S,
    signal: &[DVec3],
    filter: &Filter,
    options: LoopOptions,
    progress: &mut dyn FnMut(usize),
) -> Result<Vec<DVec3>> {
    const CHUNK: usize = 1 << 14;
    let mut x = vec![DVec3::ZERO; signal.len()];
    x.par_chunks_mut(CHUNK)
        .zip(signal.par_chunks(CHUNK))
        .for_each(|(to, from)| to.copy_from_slice(from));
    apply_filter(op, &mut x, filter, options, progress)?;
    Ok(x)
}

/// Taubin λ|μ smoothing of `mesh`'s positions in one call: `steps` single
/// steps (`steps / 2` λ|μ pairs) with the paper's λ = 0.6307, μ = −0.6732,
/// uniform weights and no constraints. Returns the new positions, in the
/// mesh's vertex order. For weights, constraints or other schedules, build
/// an [`IsotropicLaplacian`](crate::laplacian::IsotropicLaplacian) and call
/// [`filtered`].
///
/// # Errors
/// [`Error::InvalidParameter`] for more than [`crate::filter::MAX_STEPS`]
/// steps.
///
/// # Examples
/// ```
/// use meshfilter::{shapes, filter::smooth};
/// let mesh = shapes::icosphere(3);
/// let smoothed = smooth::taubin(&mesh, 10)?;
/// assert_eq!(smoothed.len(), mesh.vertex_count());
/// # Ok::<(), meshfilter::Error>(())
/// ```
pub fn taubin(mesh: &crate::Mesh, steps: usize) -> Result<Vec<DVec3>> {
    use crate::filter::{TAUBIN_LAMBDA, TAUBIN_MU};
    isotropic(mesh, &Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, steps)?)
}

/// Laplacian smoothing (`steps` steps of size `lambda`, which shrinks the
/// mesh: paper §4) of `mesh`'s positions in one call, uniform weights and
/// no constraints. Returns the new positions.
///
/// # Errors
/// [`Error::InvalidParameter`] for a λ outside (0, 1], or
/// too many steps.
pub fn laplacian(mesh: &crate::Mesh, lambda: f64, steps: usize) -> Result<Vec<DVec3>> {
    isotropic(mesh, &Filter::laplacian(lambda, steps)?)
}

/// `filter` with the uniform isotropic Laplacian of `mesh`, unconstrained.
fn isotropic(mesh: &crate::Mesh, filter: &Filter) -> Result<Vec<DVec3>> {
    use crate::laplacian::constraints::Constraints;
    use crate::laplacian::{EdgeCost, IsotropicLaplacian};
    let topology = crate::Topology::new(mesh);
    let mut op = IsotropicLaplacian::new(mesh, &topology, EdgeCost::Uniform, &Constraints::none())?;
    filtered(
        &mut op,
        mesh.positions(),
        filter,
        LoopOptions::default(),
        &mut |_| {},
    )
}

fn chebyshev<S: Smoother + ?Sized>(
    op: &S,
    x: &mut [DVec3],
    c: &[f64],
    progress: &mut dyn FnMut(usize),
) -> Result<()> {
    let n = x.len();
    if c.is_empty() {
        return Ok(());
    }
    // The output Σ c_n x̄ⁿ is accumulated as x + Σ c_n (x̄ⁿ − x), equal since
    // Σ c_n = f(0) = 1, so that fixed nodes (x̄ⁿ = x) stay bit-identical.
    // x̄⁰ = x, x̄¹ = x + ½Δx.
    let mut prev = x.to_vec();
    let mut cur = vec![DVec3::ZERO; n];
    let mut acc = vec![DVec3::ZERO; n];
    if c.len() > 1 {
        op.step(&prev, 0.5, &mut cur);
        acc.par_iter_mut()
            .zip(cur.par_iter().zip(x.par_iter()))
            .for_each(|(a, (&p, &x0))| *a += c[1] * (p - x0));
        progress(1);
    }
    let mut next = vec![DVec3::ZERO; n];
    for (m, &cm) in c.iter().enumerate().skip(2) {
        crate::cancel::check()?;
        op.step(&cur, 1.0, &mut next);
        next.par_iter_mut()
            .zip(acc.par_iter_mut().zip(x.par_iter()))
            .zip(cur.par_iter().zip(prev.par_iter()))
            .with_min_len(2048)
            .for_each(|((nx, (a, &x0)), (&cu, &pr))| {
                *nx += cu - pr;
                *a += cm * (*nx - x0);
            });
        std::mem::swap(&mut prev, &mut cur);
        std::mem::swap(&mut cur, &mut next);
        progress(m);
    }
    x.par_iter_mut().zip(&acc).for_each(|(p, &d)| *p += d);
    Ok(())
}

fn check_len<S: Smoother + ?Sized>(op: &S, x: &[DVec3]) -> Result<()> {
    if x.len() != op.node_count() {
        return Err(Error::SizeMismatch {
            what: "signal",
            found: x.len(),
            expected: op.node_count(),
        });
    }
    Ok(())
}

fn check_finite(x: &[DVec3]) -> Result<()> {
    // A parallel scan for any bad value (the common answer is "none"),
    // then the first one, sequentially, for the message.
    let bad = |p: &DVec3| !p.is_finite();
    let any_bad = x.par_chunks(1 << 14).any(|c| c.iter().any(bad));
    match any_bad.then(|| x.iter().position(bad)).flatten() {
        None => Ok(()),
        Some(node) => Err(Error::NonFiniteNode { node }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filter::{TAUBIN_LAMBDA, TAUBIN_MU};
    use crate::laplacian::constraints::Constraints;
    use crate::laplacian::{EdgeCost, IsotropicLaplacian};
    use crate::{shapes, Topology};

    #[test]
    fn one_call_taubin_is_the_explicit_filter_and_translation_equivariant() {
        let mesh = shapes::torus(24, 12);
        let topology = Topology::new(&mesh);
        let mut op =
            IsotropicLaplacian::new(&mesh, &topology, EdgeCost::Uniform, &Constraints::none())
                .unwrap();
        let f = Filter::taubin(TAUBIN_LAMBDA, TAUBIN_MU, 10).unwrap();
        let explicit = filtered(
            &mut op,
            mesh.positions(),
            &f,
            LoopOptions::default(),
            &mut |_| {},
        )
        .unwrap();
        assert_eq!(taubin(&mesh, 10).unwrap(), explicit);
        let t = DVec3::new(3.0, -2.0, 0.5);
        let moved = mesh
            .with_positions(mesh.positions().iter().map(|p| *p + t).collect())
            .unwrap();
        for (a, b) in taubin(&moved, 10).unwrap().iter().zip(&explicit) {
            assert!((*a - t - *b).length() < 1e-12);
        }
        // Laplacian steps shrink a torus; λ = 0 is refused.
        let shrunk = laplacian(&mesh, 0.5, 10).unwrap();
        let radius = |x: &[DVec3]| x.iter().map(|p| p.length()).sum::<f64>() / x.len() as f64;
        assert!(radius(&shrunk) < radius(mesh.positions()));
        assert!(laplacian(&mesh, 0.0, 10).is_err());
    }
}
