//! Impulsive noise in the noise estimate: a two-scale Gaussian mixture
//! fitted to the robust residuals tells a fraction of vertices thrown off
//! (impulsive noise) from noise on every vertex, and measures the
//! thrown-off vertices' deviation.

use super::median;
use rayon::prelude::*;

/// Impulsive noise: a fraction `p` of the vertices thrown off with
/// deviation `s₁`, the others left at the mesh's own roughness `s₀`. The
/// two-scale Gaussian mixture `(1 − p) N(0, s₀²) + p N(0, s₁²)` fitted to
/// the robust residuals (in local edge lengths) by expectation
/// maximisation.
pub(super) struct Mixture {
    p: f64,
    s0: f64,
    s1: f64,
}

impl Mixture {
    /// The mixture fitted to `relative` (robust pass at scale `sigma`);
    /// `None` when too few residuals or one component takes them all.
    pub(super) fn fit(relative: &[f64], sigma: f64) -> Option<Mixture> {
        if relative.len() < 64 || sigma.is_nan() || sigma <= 0.0 {
            return None;
        }
        let (mut p, mut s0, mut s1) = (0.3, 0.5 * sigma, 4.0 * sigma);
        // Each residual's share of the wide component: the exponentials on
        // every thread, the sums after them in the residuals' order (the same
        // bits on any thread count).
        let mut share = vec![0.0; relative.len()];
        for _ in 0..EM_ROUNDS {
            share
                .par_chunks_mut(EM_CHUNK)
                .zip(relative.par_chunks(EM_CHUNK))
                .for_each(|(shares, rs)| {
                    for (g, &r) in shares.iter_mut().zip(rs) {
                        let a = p * gauss(r, s1);
                        let b = (1.0 - p) * gauss(r, s0);
                        *g = if a + b > 0.0 { a / (a + b) } else { 1.0 };
                    }
                });
            let (mut sum_g, mut sum_g_r2, mut sum_h_r2) = (0.0, 0.0, 0.0);
            for (&g, &r) in share.iter().zip(relative) {
                sum_g += g;
                sum_g_r2 += g * r * r;
                sum_h_r2 += (1.0 - g) * r * r;
            }
            let n = relative.len() as f64;
            if !(sum_g > 0.0 && sum_g < n) {
                return None;
            }
            let before = (p, s0, s1);
            p = sum_g / n;
            s1 = (sum_g_r2 / sum_g).sqrt().max(1e-12);
            s0 = (sum_h_r2 / (n - sum_g)).sqrt().max(1e-12);
            if s0 > s1 {
                std::mem::swap(&mut s0, &mut s1);
                p = 1.0 - p;
            }
            // A fixed point to the last bit: every later round would repeat
            // this one.
            if (p, s0, s1) == before {
                break;
            }
        }
        Some(Mixture { p, s0, s1 })
    }

    /// Fewer than [`IMPULSIVE_MAX_FRACTION`] of the residuals in the wide
    /// component, whose deviation is at least `separation` times the
    /// other's.
    pub(super) fn separated(&self, separation: f64) -> bool {
        self.p < IMPULSIVE_MAX_FRACTION && self.s1 >= separation * self.s0
    }

    /// The noise called impulsive (separated by [`IMPULSIVE_SEPARATION`]):
    /// `(s₁, p)`, the thrown-off vertices' deviation by the median
    /// absolute deviation of those the mixture gives to them (the mesh's
    /// own outliers, boundary or crease vertices, do not inflate it).
    pub(super) fn thrown_off(&self, relative: &[f64]) -> Option<(f64, f64)> {
        let Mixture { p, s0, s1 } = *self;
        if !self.separated(IMPULSIVE_SEPARATION) {
            return None;
        }
        let mut thrown: Vec<f64> = relative
            .iter()
            .filter(|&&r| p * gauss(r, s1) > (1.0 - p) * gauss(r, s0))
            .map(|r| r.abs())
            .collect();
        // Residuals of N(0, s₁²) beyond the crossing point: their median
        // absolute value overstates s₁; the factor is the median of |N(0, 1)|
        // given |z| > the crossing (in units of s₁), found numerically.
        let crossing = crossing_point(p, s0, s1) / s1;
        let m = median(&mut thrown);
        (m > 0.0).then(|| (m / truncated_median(crossing), p))
    }
}

/// The normal density of deviation `s` at `r`, without its constant.
fn gauss(r: f64, s: f64) -> f64 {
    (-0.5 * (r / s).powi(2)).exp() / s
}

/// Where `p N(0, s₁²)` overtakes `(1 − p) N(0, s₀²)` (`s₀ < s₁`).
fn crossing_point(p: f64, s0: f64, s1: f64) -> f64 {
    // p/s₁ e^(−r²/2s₁²) = (1 − p)/s₀ e^(−r²/2s₀²)
    let k = 2.0 * (((1.0 - p) * s1) / (p * s0)).ln();
    let inv = 1.0 / (s0 * s0) - 1.0 / (s1 * s1);
    if k > 0.0 && inv > 0.0 {
        (k / inv).sqrt()
    } else {
        0.0
    }
}

/// The median of `|z|`, `z ~ N(0, 1)`, given `|z| > t`.
fn truncated_median(t: f64) -> f64 {
    // Tail probability Q(x) = P(|z| > x) = erfc(x/√2); the median m solves
    // Q(m) = Q(t)/2, found by bisection.
    let tail = |x: f64| erfc(x / std::f64::consts::SQRT_2);
    let target = 0.5 * tail(t);
    let (mut lo, mut hi) = (t, t + 10.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if tail(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The complementary error function (Numerical Recipes' Chebyshev fit,
/// relative error below 1.2e-7: plenty for a noise level).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

/// Expectation-maximisation rounds of [`Mixture::fit`].
const EM_ROUNDS: usize = 60;

/// Residuals per task of an expectation step.
const EM_CHUNK: usize = 1024;

/// The largest fraction of thrown-off vertices called impulsive noise.
pub(super) const IMPULSIVE_MAX_FRACTION: f64 = 0.45;

/// How many times the others' deviation the thrown-off vertices' must be.
pub(super) const IMPULSIVE_SEPARATION: f64 = 5.0;
