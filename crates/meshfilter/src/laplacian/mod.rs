//! Laplacian operators: `Δx_i = Σ_j W_ij (x_j − x_i)`, `K = I − W`
//! (paper §3, §6, §7; DESIGN.md §2).
//!
//! Every operator — isotropic on the vertex graph, anisotropic (3×3 weights),
//! or on the unit sphere for face normals — implements [`Smoother`]: it can
//! take one step of size λ, and, when non-linear, refresh its weights from the
//! current signal. The smoothing loop ([`crate::smooth`]) is written once over
//! that trait.

pub mod isotropic;

pub use isotropic::{EdgeCost, IsotropicLaplacian};

use glam::DVec3;
use rayon::prelude::*;

/// Something that can take one smoothing step on a signal of 3-vectors
/// (positions on the vertex graph, normals on the dual graph).
pub trait Smoother: Sync {
    /// Number of nodes of the signal.
    fn node_count(&self) -> usize;

    /// Writes one step of size `lambda` from `x` into `out`
    /// (for a Laplacian, `out = x + λ Δx`; fixed nodes copy `x`).
    fn step(&self, x: &[DVec3], lambda: f64, out: &mut [DVec3]);

    /// True when the weights depend on the signal and are recomputed
    /// between steps.
    fn is_nonlinear(&self) -> bool {
        false
    }

    /// Recomputes the weights from the current signal (non-linear operators;
    /// a no-op for linear ones).
    fn refresh(&mut self, _x: &[DVec3]) {}

    /// `refresh(x)` then `step(x, lambda, out)`, used by the loop when the
    /// weights are refreshed before every step. An operator may fuse the two
    /// (compute each weight inside the step) as long as the result is the
    /// same; its stored weights may then be stale until the next `refresh`.
    fn refresh_and_step(&mut self, x: &[DVec3], lambda: f64, out: &mut [DVec3]) {
        self.refresh(x);
        self.step(x, lambda, out);
    }
}

/// Fills `out[i] = f(i)` in parallel, in chunks large enough that the
/// scheduling cost stays below the memory traffic of a step.
pub(crate) fn par_fill(out: &mut [DVec3], f: impl Fn(usize) -> DVec3 + Sync) {
    out.par_iter_mut()
        .enumerate()
        .with_min_len(2048)
        .for_each(|(i, o)| *o = f(i));
}
