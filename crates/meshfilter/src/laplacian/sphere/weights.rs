//! The range-dependent weights of the sphere Laplacian (bilateral and
//! guided): `A_j exp(−‖c_i − c_j‖²/2σ_c² − ‖r_i − r_j‖²/2σ²)` for a range
//! signal r (the normals for bilateral weights, the guidance normals for
//! guided), both Gaussian kernels in one exponential.
//!
//! Two ways to the same bits: a refresh stores one weight per neighbour
//! pair ([`SphereLaplacian::set_range_costs`]) for the steps that follow;
//! the smoothing loop's default, a refresh before every step, computes each
//! weight inside the step where it is used ([`SphereLaplacian::step_weighing`]),
//! without writing and reading back a weight per pair (on the wide guided
//! scale about 30 a face: 480 MB each way per step on 2·10⁶ faces). Both
//! take their exponents from [`SphereLaplacian::exponents`].

use super::{finish_step, NormalWeights, SphereLaplacian};
use crate::laplacian::exp::{exp, exp_in_place, with_vector_units};
use glam::DVec3;
use rayon::prelude::*;

/// Entries of a row whose weights [`SphereLaplacian::step_weighing`]
/// holds at once (a radius neighbourhood has at most 256; longer rows are
/// taken in pieces, in order).
pub(super) const PIECE: usize = 64;

/// Entries of consecutive short rows (at most [`PIECE`] each) whose
/// exponentials [`SphereLaplacian::step_weighing`] takes in one run.
const GROUP: usize = 256;

impl SphereLaplacian {
    /// σ of the range kernel (bilateral σ_s, guided σ_r; 1 for the linear
    /// modes, which have none).
    fn range_sigma(&self) -> f64 {
        match self.weights {
            NormalWeights::Bilateral { sigma_s, .. } => sigma_s,
            NormalWeights::Guided { sigma_r, .. } => sigma_r,
            NormalWeights::Uniform | NormalWeights::Area => 1.0,
        }
    }

    /// `−1/2σ²` of the range kernel.
    fn range_scale(&self) -> f64 {
        let sigma = self.range_sigma();
        -1.0 / (2.0 * sigma * sigma)
    }

    /// The exponents of face `i`'s entries `targets` (starting at entry
    /// `start` of the graph) into `out`: the spatial term (guided: from the
    /// centroids, bilateral: stored by `update_geometry`) plus the range
    /// term of `range` scaled by `scale`.
    #[inline(always)]
    fn exponents(
        &self,
        range: &[DVec3],
        scale: f64,
        i: usize,
        start: usize,
        targets: &[u32],
        out: &mut [f64],
    ) {
        let ri = range[i];
        if matches!(self.weights, NormalWeights::Guided { .. }) {
            let (c, ss) = (&self.centroids, self.spatial_scale);
            let ci = c[i];
            for (o, &j) in out.iter_mut().zip(targets) {
                let j = j as usize;
                let s = (ci - c[j]).length_squared() * ss;
                *o = s + (ri - range[j]).length_squared() * scale;
            }
        } else {
            for ((o, &j), &s) in out.iter_mut().zip(targets).zip(&self.spatial[start..]) {
                *o = s + (ri - range[j as usize]).length_squared() * scale;
            }
        }
    }

    /// Stores every entry's weight from the range signal `range`.
    pub(super) fn set_range_costs(&mut self, range: &[DVec3]) {
        let scale = self.range_scale();
        let g = &self.graph;
        let mut costs = std::mem::take(&mut self.costs);
        costs.resize(g.nnz(), 0.0);
        let (offsets, targets) = (g.offsets(), g.targets());
        crate::laplacian::par_row_blocks(g, &mut costs, |rows, block| {
            let base = offsets[rows.start];
            for i in rows {
                let (start, end) = (offsets[i], offsets[i + 1]);
                let out = &mut block[start - base..end - base];
                self.exponents(range, scale, i, start, g.row(i), out);
            }
            exp_in_place(block);
            for (o, &j) in block.iter_mut().zip(&targets[base..]) {
                *o *= self.areas[j as usize];
            }
        });
        self.costs = costs;
    }

    /// One step with its weights computed from `range` here, entry by
    /// entry with the arithmetic of [`SphereLaplacian::set_range_costs`]
    /// and then of the stored-weight step: the same bits.
    ///
    /// Consecutive short rows share one run of exponentials (up to
    /// [`GROUP`] entries): taken row by row, a row of 3 or 12 entries (edge
    /// or vertex neighbours) was shorter than one pass of the vector loop
    /// and left every exponential to its scalar remainder.
    pub(super) fn step_weighing(
        &self,
        n: &[DVec3],
        range: &[DVec3],
        lambda: f64,
        out: &mut [DVec3],
    ) {
        const CHUNK: usize = 2048;
        let scale = self.range_scale();
        out.par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, chunk)| {
                with_vector_units(
                    #[inline(always)]
                    || self.step_rows(n, range, scale, lambda, c * CHUNK, chunk),
                );
            });
    }

    /// [`SphereLaplacian::step_weighing`] on the faces `first..first +
    /// out.len()`: runs of short rows ([`SphereLaplacian::short_rows_end`])
    /// through one buffer of exponentials, a long row alone in pieces.
    #[inline(always)]
    fn step_rows(
        &self,
        n: &[DVec3],
        range: &[DVec3],
        scale: f64,
        lambda: f64,
        first: usize,
        out: &mut [DVec3],
    ) {
        let offsets = self.graph.offsets();
        let mut buf = [0.0f64; GROUP];
        let mut k = 0;
        while k < out.len() {
            let end = self.short_rows_end(first, k, out.len());
            if end == k {
                let piece: &mut [f64; PIECE] =
                    (&mut buf[..PIECE]).try_into().expect("GROUP holds a piece");
                out[k] = self.weighed_row(n, range, scale, lambda, first + k, piece);
                k += 1;
                continue;
            }
            let start = offsets[first + k];
            let entries = |i: usize| offsets[i] - start..offsets[i + 1] - start;
            for i in first + k..first + end {
                if !self.fixed[i] {
                    let row = self.graph.row(i);
                    self.exponents(range, scale, i, offsets[i], row, &mut buf[entries(i)]);
                }
            }
            for x in &mut buf[..offsets[first + end] - start] {
                *x = exp(*x);
            }
            for (o, i) in out[k..end].iter_mut().zip(first + k..) {
                *o = self.weighed_sum(n, lambda, i, &buf[entries(i)]);
            }
            k = end;
        }
    }

    /// Where the run of short rows (at most [`PIECE`] entries each) from
    /// row `first + k` ends: the rows `k..end` of the chunk (of `len`
    /// rows) whose entries fit in [`GROUP`] together; `k` itself when row
    /// `first + k` is long.
    #[inline(always)]
    fn short_rows_end(&self, first: usize, k: usize, len: usize) -> usize {
        let offsets = self.graph.offsets();
        let start = offsets[first + k];
        let mut end = k;
        while end < len {
            let i = first + end;
            if offsets[i + 1] - start > GROUP || offsets[i + 1] - offsets[i] > PIECE {
                break;
            }
            end += 1;
        }
        end
    }

    /// Face `i`'s new normal in [`SphereLaplacian::step_weighing`] from its
    /// row's kernel values `weights` (all of them): the weighted sum in row
    /// order.
    #[inline(always)]
    fn weighed_sum(&self, n: &[DVec3], lambda: f64, i: usize, weights: &[f64]) -> DVec3 {
        let ni = n[i];
        if self.fixed[i] {
            return ni;
        }
        let (m, total) = self.accumulate(n, self.own_term(i, ni), weights, self.graph.row(i));
        finish_step(ni, m, total, lambda)
    }

    /// `(m, total)` plus the weighted normals of `targets` and their
    /// weights (kernel value × area; zero normals skipped).
    #[inline(always)]
    fn accumulate(
        &self,
        n: &[DVec3],
        (mut m, mut total): (DVec3, f64),
        weights: &[f64],
        targets: &[u32],
    ) -> (DVec3, f64) {
        for (&w, &j) in weights.iter().zip(targets) {
            let j = j as usize;
            let w = w * self.areas[j];
            let nj = n[j];
            if nj != DVec3::ZERO {
                m += w * nj;
                total += w;
            }
        }
        (m, total)
    }

    /// Face `i`'s new normal in [`SphereLaplacian::step_weighing`] for a
    /// row longer than [`PIECE`]: in pieces of [`PIECE`] entries, each
    /// piece's exponents, their exponentials in one vector loop, then the
    /// weighted sum in row order.
    #[inline(always)]
    fn weighed_row(
        &self,
        n: &[DVec3],
        range: &[DVec3],
        scale: f64,
        lambda: f64,
        i: usize,
        buf: &mut [f64; PIECE],
    ) -> DVec3 {
        let ni = n[i];
        if self.fixed[i] {
            return ni;
        }
        let entries = self.graph.row_range(i);
        let targets = &self.graph.targets()[entries.clone()];
        let mut sums = self.own_term(i, ni);
        for (p, piece) in targets.chunks(PIECE).enumerate() {
            let e = &mut buf[..piece.len()];
            self.exponents(range, scale, i, entries.start + p * PIECE, piece, e);
            for x in e.iter_mut() {
                *x = exp(*x);
            }
            sums = self.accumulate(n, sums, e, piece);
        }
        finish_step(ni, sums.0, sums.1, lambda)
    }
}
