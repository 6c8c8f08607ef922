//! Two smoothing steps in one pass over memory (cache-blocked pipeline).
//!
//! A step `y_i = x_i + λ Δx_i` needs only the star of `i`, so
//! `z = step(step(x, λ₁), λ₂)` can be computed block by block: the
//! intermediate `y` lives in a small ring buffer covering the rows near the
//! current block and never goes to main memory, and the adjacency of a row
//! is still in cache when its second step reads it. On a 10⁶-vertex mesh
//! this saves about a fifth of a uniform λ|μ pair (10.4 ms against 13 ms for
//! two separate steps on the 2-core reference machine): the rest of a step
//! is arithmetic, not memory traffic.
//!
//! Correctness never depends on the vertex order: a neighbour outside the
//! ring's window (a "far" edge) has its `y` recomputed on the fly from `x`.
//! Only speed does, which is why the fused path is taken when few edges are
//! far ([`worth_fusing`]).

use glam::DVec3;
use rayon::prelude::*;

/// Rows of `z` computed per block.
const BLOCK: usize = 2048;
/// Rows of `y` kept on each side of the current block: edges spanning
/// fewer indices than this are served from the ring.
const HALO: usize = crate::mesh::topology::LOCALITY_SPAN;
/// Ring capacity: a power of two ≥ `BLOCK + 2·HALO`.
const RING: usize = 8192;
const MASK: usize = RING - 1;

/// Read access to a signal of 3-vectors by node index.
pub(crate) trait Signal {
    /// The value at node `j`.
    fn at(&self, j: usize) -> DVec3;
}

impl Signal for [DVec3] {
    #[inline]
    fn at(&self, j: usize) -> DVec3 {
        self[j]
    }
}

/// One row of one step: `step(x, λ)_i`, reading `x` only at `i` and at the
/// neighbours of `i`.
pub(crate) trait RowStep: Sync {
    /// Row `i` of a step of size `lambda` applied to `x`.
    fn row<S: Signal + ?Sized>(&self, x: &S, lambda: f64, i: usize) -> DVec3;

    /// The smallest and largest node row `i` reads (`i` included).
    fn span(&self, i: usize) -> (usize, usize);
}

/// The ring alone, for rows whose every neighbour is stored in it.
struct Ring<'a>(&'a [DVec3; RING]);

impl Signal for Ring<'_> {
    #[inline(always)]
    fn at(&self, j: usize) -> DVec3 {
        self.0[j & MASK]
    }
}

/// `y = step(x, λ₁)` seen through the ring: rows `lo..hi` are stored, any
/// other row is recomputed from `x`.
struct Window<'a, R> {
    ring: &'a [DVec3; RING],
    lo: usize,
    hi: usize,
    x: &'a [DVec3],
    op: &'a R,
    lambda: f64,
}

impl<R: RowStep> Signal for Window<'_, R> {
    #[inline]
    fn at(&self, j: usize) -> DVec3 {
        if j >= self.lo && j < self.hi {
            self.ring[j & MASK]
        } else {
            self.recompute(j)
        }
    }
}

impl<R: RowStep> Window<'_, R> {
    /// `y_j` of a far neighbour, recomputed from `x` (rare; kept out of
    /// line so the common path stays small).
    #[cold]
    #[inline(never)]
    fn recompute(&self, j: usize) -> DVec3 {
        self.op.row(self.x, self.lambda, j)
    }
}

/// True when the fused pair pays off: at most 1 % of the `nnz` adjacency
/// entries join vertices at least `HALO` apart in index (see
/// [`crate::mesh::topology::Topology::far_star_entries`]).
pub(crate) fn worth_fusing(far_entries: usize, nnz: usize) -> bool {
    far_entries * 100 <= nnz
}

/// `out = step(step(x, λ₁), λ₂)` in one pass, in parallel over contiguous
/// parts of the rows (each part recomputes the `HALO` rows of `y` it shares
/// with its neighbours).
pub(crate) fn fused_pair<R: RowStep>(op: &R, x: &[DVec3], l1: f64, l2: f64, out: &mut [DVec3]) {
    let n = x.len();
    let parts = 4 * rayon::current_num_threads().max(1);
    let part_len = n.div_ceil(parts).max(4 * BLOCK);
    out.par_chunks_mut(part_len).enumerate().for_each_init(
        || Box::new([DVec3::ZERO; RING]),
        |ring, (p, out)| {
            let part = Part {
                op,
                x,
                lambdas: [l1, l2],
                start: p * part_len,
            };
            part.run(ring, out);
        },
    );
}

/// One contiguous part of the rows of a fused pair.
struct Part<'a, R> {
    op: &'a R,
    x: &'a [DVec3],
    lambdas: [f64; 2],
    start: usize,
}

impl<R: RowStep> Part<'_, R> {
    /// Rows `start..start + out.len()` of `z`, block by block, with `y`
    /// in `ring`.
    #[inline]
    fn run(&self, ring: &mut [DVec3; RING], out: &mut [DVec3]) {
        let (op, x, [l1, l2], start) = (self.op, self.x, self.lambdas, self.start);
        let n = x.len();
        let end = start + out.len();
        let first = start.saturating_sub(HALO);
        let mut hi = first;
        for a in (start..end).step_by(BLOCK) {
            let b = (a + BLOCK).min(end);
            let want = (b + HALO).min(n);
            while hi < want {
                ring[hi & MASK] = op.row(x, l1, hi);
                hi += 1;
            }
            let window = Window {
                ring,
                lo: first.max(hi.saturating_sub(RING)),
                hi,
                x,
                op,
                lambda: l1,
            };
            // Rows inside the ring read it directly: the fallback's call,
            // even never taken, would slow the common path.
            let ring = Ring(window.ring);
            for (i, slot) in (a..b).zip(&mut out[a - start..b - start]) {
                let (first, last) = op.span(i);
                *slot = if first >= window.lo && last < window.hi {
                    op.row(&ring, l2, i)
                } else {
                    op.row(&window, l2, i)
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path graph 0–1–…–(n−1) plus a few far edges, uniform weights.
    struct Path {
        n: usize,
        far: Vec<(usize, usize)>,
    }

    impl Path {
        fn neighbours(&self, i: usize) -> Vec<usize> {
            let mut v = Vec::new();
            if i > 0 {
                v.push(i - 1);
            }
            if i + 1 < self.n {
                v.push(i + 1);
            }
            for &(a, b) in &self.far {
                if a == i {
                    v.push(b);
                }
                if b == i {
                    v.push(a);
                }
            }
            v
        }
    }

    impl RowStep for Path {
        fn row<S: Signal + ?Sized>(&self, x: &S, lambda: f64, i: usize) -> DVec3 {
            let nb = self.neighbours(i);
            let mean = nb.iter().map(|&j| x.at(j)).sum::<DVec3>() / nb.len() as f64;
            x.at(i) + lambda * (mean - x.at(i))
        }

        fn span(&self, i: usize) -> (usize, usize) {
            let nb = self.neighbours(i);
            let lo = nb.iter().copied().fold(i, usize::min);
            (lo, nb.iter().copied().fold(i, usize::max))
        }
    }

    #[test]
    fn fused_pair_equals_two_steps_with_near_and_far_edges() {
        let n = 50_000;
        let op = Path {
            n,
            far: vec![(3, 49_000), (20_000, 100), (7, 8 + 3 * HALO)],
        };
        let x: Vec<DVec3> = (0..n)
            .map(|i| DVec3::new((i as f64 * 0.37).sin(), (i * i % 97) as f64, i as f64))
            .collect();
        let y: Vec<DVec3> = (0..n).map(|i| op.row(x.as_slice(), 0.6307, i)).collect();
        let z: Vec<DVec3> = (0..n).map(|i| op.row(y.as_slice(), -0.6732, i)).collect();
        let mut fused = vec![DVec3::ZERO; n];
        fused_pair(&op, &x, 0.6307, -0.6732, &mut fused);
        // The same arithmetic in the same order: bit-identical.
        assert_eq!(fused, z);
    }
}
