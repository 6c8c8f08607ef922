//! Parallel sums whose result does not depend on the number of threads.
//!
//! A rayon `sum()` adds partial sums in an order decided by work stealing,
//! so the last bits of a floating-point total change with the thread count
//! and from run to run. Every command must write the same bytes on any
//! number of threads, so every floating-point reduction in the library goes
//! through [`fixed_order_sum`]: the index range is cut into chunks of a
//! fixed length ([`CHUNK`]), each chunk is summed sequentially (in parallel
//! with the others), and the partial sums are added in chunk order. The
//! association tree is a function of the length alone.

use rayon::prelude::*;
use std::ops::{Add, Range};

/// Length of the chunks summed sequentially: long enough that the per-chunk
/// overhead is negligible, short enough to spread over the threads.
pub const CHUNK: usize = 4096;

/// Σ over `0..len` of the chunk sums `chunk_sum(range)`, associated in a
/// fixed order: ((c₀ + c₁) + c₂) + … with cₖ = `chunk_sum(k·CHUNK..)`.
///
/// `chunk_sum` must sum its range sequentially. The empty sum is
/// `T::default()` (+0.0 for `f64`).
pub fn fixed_order_sum<T, F>(len: usize, chunk_sum: F) -> T
where
    T: Send + Default + Add<Output = T>,
    F: Fn(Range<usize>) -> T + Sync,
{
    let chunks = len.div_ceil(CHUNK);
    if chunks <= 1 {
        return T::default() + chunk_sum(0..len);
    }
    let partials: Vec<T> = (0..chunks)
        .into_par_iter()
        .map(|c| chunk_sum(c * CHUNK..((c + 1) * CHUNK).min(len)))
        .collect();
    partials.into_iter().fold(T::default(), |a, b| a + b)
}

/// Σ over `0..len` of `term(i)`, in the fixed order of [`fixed_order_sum`].
pub fn sum_by<T, F>(len: usize, term: F) -> T
where
    T: Send + Default + Add<Output = T>,
    F: Fn(usize) -> T + Sync,
{
    fixed_order_sum(len, |range| range.fold(T::default(), |s, i| s + term(i)))
}

/// `Σ aᵢ bᵢ` over the common length, sequentially in 8 interleaved lanes
/// (lane l adds the terms i ≡ l mod 8; the lanes are then added pairwise):
/// a fixed order that the compiler can keep in vector registers, where a
/// single running sum waits for each addition in turn. Always inlined, so
/// that it is vectorised for the caller's target features
/// ([`crate::laplacian::exp::with_vector_units`]).
#[inline(always)]
pub fn lane_dot(a: &[f64], b: &[f64]) -> f64 {
    const LANES: usize = 8;
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut lanes = [0.0f64; LANES];
    let (ac, bc) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let (at, bt) = (ac.remainder(), bc.remainder());
    for (x, y) in ac.zip(bc) {
        for l in 0..LANES {
            lanes[l] += x[l] * y[l];
        }
    }
    for (l, (x, y)) in at.iter().zip(bt).enumerate() {
        lanes[l] += x * y;
    }
    ((lanes[0] + lanes[1]) + (lanes[2] + lanes[3]))
        + ((lanes[4] + lanes[5]) + (lanes[6] + lanes[7]))
}

/// `Σ aᵢ bᵢ` in parallel, in the fixed order of [`fixed_order_sum`] with
/// each chunk summed by [`lane_dot`]: the same bits on any number of
/// threads.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    fixed_order_sum(n, |r| lane_dot(&a[r.clone()], &b[r]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Terms whose floating-point sum depends strongly on the association.
    fn term(i: usize) -> f64 {
        let x = (i as f64 * 0.618_033_988_749_895).fract();
        if i % 3 == 0 {
            x * 1e16
        } else {
            -x * 1e-3
        }
    }

    #[test]
    fn dots_match_a_plain_sum_of_integers() {
        // Integer-valued terms: every order gives the exact sum.
        let a: Vec<f64> = (0..10_001).map(|i| (i % 17) as f64).collect();
        let b: Vec<f64> = (0..10_001).map(|i| (i % 5) as f64 - 2.0).collect();
        let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert_eq!(lane_dot(&a, &b), plain);
        assert_eq!(dot(&a, &b), plain);
        assert_eq!(lane_dot(&a[..3], &b[..3]), plain_prefix(&a, &b, 3));
        assert_eq!(dot(&[], &[]), 0.0);
    }

    fn plain_prefix(a: &[f64], b: &[f64], n: usize) -> f64 {
        a[..n].iter().zip(&b[..n]).map(|(x, y)| x * y).sum()
    }

    #[test]
    fn same_bits_on_any_number_of_threads() {
        let n = 1_000_003;
        let sums: Vec<u64> = [1, 2, 3, 7]
            .iter()
            .map(|&threads| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                pool.install(|| sum_by(n, term).to_bits())
            })
            .collect();
        assert!(sums.windows(2).all(|w| w[0] == w[1]), "{sums:?}");
    }

    #[test]
    fn equals_the_chunked_sequential_sum() {
        let n = 3 * CHUNK + 17;
        let mut expected = 0.0;
        for c in 0..n.div_ceil(CHUNK) {
            let mut s = 0.0;
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                s += term(i);
            }
            expected += s;
        }
        assert_eq!(sum_by(n, term).to_bits(), (expected + 0.0f64).to_bits());
    }

    #[test]
    fn empty_sum_is_positive_zero() {
        let s: f64 = sum_by(0, |_| -1.0);
        assert_eq!(s.to_bits(), 0.0f64.to_bits());
    }
}
