//! Laplacian operators: `Δx_i = Σ_j W_ij (x_j − x_i)`, `K = I − W`
//! (paper §3, §6, §7; docs/DESIGN.md §2).
//!
//! Every operator — isotropic on the vertex graph, anisotropic (3×3 weights),
//! or on the unit sphere for face normals — implements [`Smoother`]: it can
//! take one step of size λ, and, when non-linear, refresh its weights from the
//! current signal. The smoothing loop ([`crate::filter::smooth`]) is written once over
//! that trait.
//!
//! Holds the operators (`isotropic`, `anisotropic`, `sphere` with
//! `guidance`, `sun`), `constraints` (fixed vertices, boundary modes, §6)
//! and `creases` (§1.2). Uses [`crate::mesh`] and the schedules of
//! [`crate::filter`].

pub mod anisotropic;
pub mod constraints;
pub mod creases;
pub mod exp;
pub(crate) mod guidance;
pub mod isotropic;
pub(crate) mod pipeline;
pub(crate) mod ring;
pub mod sphere;
pub mod sun;

pub use anisotropic::AnisotropicLaplacian;
pub use isotropic::{EdgeCost, IsotropicLaplacian};
pub use sphere::SphereLaplacian;
pub(crate) use sun::SunBuffers;
pub use sun::SunUpdate;

use crate::mesh::graph::Csr;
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

    /// True when the step is affine in the signal, `step(x, λ) = x + λ L x`,
    /// so that polynomials in L (the Chebyshev form of the windowed-sinc
    /// filter) can be evaluated with it. False for non-linear operators and
    /// for the sphere, where a step is a rotation.
    fn has_linear_polynomials(&self) -> bool {
        !self.is_nonlinear()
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

    /// Two steps in one pass, `out = step(step(x, λ₁), λ₂)`, with the
    /// weights refreshed from the signal before each of them when `refresh`
    /// is true. Returns false, leaving `out` untouched, when the operator
    /// cannot fuse them; the loop then takes the steps one by one. An
    /// operator that fuses must give exactly the result of the two steps.
    fn fused_pair(
        &mut self,
        _x: &[DVec3],
        _lambdas: [f64; 2],
        _refresh: bool,
        _out: &mut [DVec3],
    ) -> bool {
        false
    }

    /// The first `d` steps of `lambdas` in one pass, `out = step(…step(x,
    /// λ₀)…, λ_{d−1})`, with the weights refreshed before each step when
    /// `refresh` is true; returns `d`, the number of steps taken (0, leaving
    /// `out` untouched, when the operator cannot; the loop then falls back
    /// to [`Smoother::fused_pair`] and single steps). An operator that takes
    /// them must give exactly the result of the steps one by one.
    fn fused_steps(
        &mut self,
        _x: &[DVec3],
        _lambdas: &[f64],
        _refresh: bool,
        _out: &mut [DVec3],
    ) -> usize {
        0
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

/// `to` = `from` (resized, its allocation reused), copied in parallel: on a
/// large mesh, touching memory from one thread costs as much as a step.
pub(crate) fn copy_into(from: &[DVec3], to: &mut Vec<DVec3>) {
    const CHUNK: usize = 1 << 14;
    to.resize(from.len(), DVec3::ZERO);
    to.par_chunks_mut(CHUNK)
        .zip(from.par_chunks(CHUNK))
        .for_each(|(to, from)| to.copy_from_slice(from));
}

/// Calls `f(v, row)` in parallel for every node of `graph`, with `row` the
/// node's slice of `data` (aligned with the graph's targets).
pub(crate) fn par_rows(graph: &Csr, data: &mut [f64], f: impl Fn(usize, &mut [f64]) + Sync) {
    let offsets = graph.offsets();
    par_row_blocks(graph, data, |rows, block| {
        let base = offsets[rows.start];
        for v in rows {
            f(v, &mut block[offsets[v] - base..offsets[v + 1] - base]);
        }
    });
}

/// Calls `f(rows, block)` in parallel over consecutive blocks of nodes of
/// `graph`, with `block` the rows' slice of `data` (aligned with the
/// graph's targets, starting at row `rows.start`): for work that is done
/// row by row and then over the whole block at once (a vector loop).
pub(crate) fn par_row_blocks(
    graph: &Csr,
    data: &mut [f64],
    f: impl Fn(std::ops::Range<usize>, &mut [f64]) + Sync,
) {
    const BLOCK: usize = 2048;
    let n = graph.node_count();
    let offsets = graph.offsets();
    let mut blocks = Vec::with_capacity(n.div_ceil(BLOCK));
    let mut rest = data;
    for b in 0..n.div_ceil(BLOCK) {
        let len = offsets[((b + 1) * BLOCK).min(n)] - offsets[b * BLOCK];
        let (head, tail) = std::mem::take(&mut rest).split_at_mut(len);
        blocks.push(head);
        rest = tail;
    }
    blocks
        .into_par_iter()
        .enumerate()
        .for_each(|(b, block)| f(b * BLOCK..((b + 1) * BLOCK).min(n), block));
}
