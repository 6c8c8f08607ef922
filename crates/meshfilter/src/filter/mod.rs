//! FIR filters: polynomials in K applied to a signal (paper §4–§5,
//! docs/DESIGN.md §3).
//!
//! A filter is either a **schedule** λ_0..λ_{N−1} evaluated in product form,
//! `f(k) = Π_h (1 − λ_h k)` — Laplacian smoothing, Taubin λ|μ, any explicit
//! list — or a **Chebyshev** expansion `f(k) = Σ_n c_n T_n(1 − k/2)`, the
//! windowed-sinc low-pass of Taubin, Zhang & Golub (1996), evaluated with the
//! three-term recurrence as VTK's vtkWindowedSincPolyDataFilter does. A step
//! count always counts single Laplacian steps (10 Taubin steps = 5 λ|μ pairs).
//!
//! Holds [`Filter`], `request` (a filter from the user's knobs) and
//! `smooth` (the one smoothing loop, paper Fig. 4/5). Uses the
//! [`crate::laplacian::Smoother`] trait and [`crate::cancel`].

pub mod request;
pub mod smooth;

use crate::error::{invalid, Num, Result};
use std::f64::consts::PI;

/// Window of the windowed-sinc filter, with `a = nπ/(N+1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Window {
    /// `0.54 + 0.46 cos a`.
    Hamming,
    /// `0.5 + 0.5 cos a`.
    Hanning,
    /// `0.42 + 0.5 cos a + 0.08 cos 2a`.
    Blackman,
    /// `0.355768 + 0.487396 cos a + 0.144232 cos 2a + 0.012604 cos 3a`
    /// (VTK's default).
    #[default]
    Nuttall,
}

impl Window {
    fn weight(self, n: usize, order: usize) -> f64 {
        let a = n as f64 * PI / (order + 1) as f64;
        match self {
            Window::Hamming => 0.54 + 0.46 * a.cos(),
            Window::Hanning => 0.5 + 0.5 * a.cos(),
            Window::Blackman => 0.42 + 0.5 * a.cos() + 0.08 * (2.0 * a).cos(),
            Window::Nuttall => {
                0.355768
                    + 0.487396 * a.cos()
                    + 0.144232 * (2.0 * a).cos()
                    + 0.012604 * (3.0 * a).cos()
            }
        }
    }
}

/// The paper's Taubin parameters: λ = 0.6307, μ = −0.6732 (k_PB ≈ 0.1).
pub const TAUBIN_LAMBDA: f64 = 0.6307;
/// The paper's μ.
pub const TAUBIN_MU: f64 = -0.6732;

/// A polynomial filter of the operator K = I − W.
#[derive(Debug, Clone, PartialEq)]
pub enum Filter {
    /// Product form: one Laplacian step `x ← x + λ_h Δx` per entry.
    Schedule(Vec<f64>),
    /// Chebyshev form: coefficients `c_0..c_N` of `Σ c_n T_n(1 − k/2)`.
    Chebyshev(Vec<f64>),
}

/// Largest step count of any filter: 10⁵ steps, about 15 minutes on a
/// 10⁶-vertex mesh and far past where any filter of the family has
/// converged (the paper's filters take 4–200). An absurd count is refused
/// before any work, not run for days.
pub const MAX_STEPS: usize = 100_000;

fn check_steps(steps: usize) -> Result<()> {
    if steps <= MAX_STEPS {
        Ok(())
    } else {
        Err(invalid(
            "steps",
            format!("at most {MAX_STEPS} steps are supported, got {steps}"),
        ))
    }
}

fn check_finite(name: &'static str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(name, format!("{v} is not a finite number")))
    }
}

/// Refuses a schedule whose gain overflows a double at some frequency of
/// (0, 1): `|f(k)| = Π |1 − λ_i k| > f64::MAX`. Every mesh has frequencies
/// there (the eigenvalues of the uniform `K = I − W` average 1), and
/// rounding errors are present at every frequency, so such a filter is
/// certain to turn the positions into infinities: an impossible parameter,
/// not a numerical accident. `Σ ln|1 − λ_i k|` is evaluated on 64
/// frequencies, once per distinct step size (so the check itself cannot
/// overflow and costs little for long schedules).
fn check_gain(name: &'static str, schedule: &[f64]) -> Result<()> {
    let mut distinct: std::collections::HashMap<u64, usize> = Default::default();
    for l in schedule {
        *distinct.entry(l.to_bits()).or_default() += 1;
    }
    let worst = (0..64)
        .map(|j| {
            let k = (j as f64 + 0.5) / 64.0;
            distinct
                .iter()
                .map(|(l, &n)| n as f64 * (1.0 - f64::from_bits(*l) * k).abs().ln())
                .sum::<f64>()
        })
        .fold(f64::NEG_INFINITY, f64::max);
    if worst > f64::MAX.ln() {
        return Err(invalid(
            name,
            format!(
                "the filter amplifies some frequencies by about 10^{:.0}, beyond any \
                 double: the positions would overflow",
                worst / std::f64::consts::LN_10
            ),
        ));
    }
    Ok(())
}

/// The product-form families of [`Filter::product`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProductKind {
    /// Repeated steps of one λ.
    Laplacian,
    /// Alternating λ and μ.
    Taubin,
    /// Given step sizes.
    List,
}

impl Filter {
    /// Laplacian smoothing: `steps` steps of size λ, `0 < λ ≤ 1`
    /// (transfer function `(1 − λk)^N`; it shrinks).
    ///
    /// # Errors
    /// When λ is not in (0, 1], or `steps` exceeds [`MAX_STEPS`].
    pub fn laplacian(lambda: f64, steps: usize) -> Result<Self> {
        check_steps(steps)?;
        check_finite("lambda", lambda)?;
        if !(lambda > 0.0 && lambda <= 1.0) {
            return Err(invalid(
                "lambda",
                format!(
                    "Laplacian smoothing needs 0 < lambda <= 1, got {}",
                    Num(lambda)
                ),
            ));
        }
        Ok(Filter::Schedule(vec![lambda; steps]))
    }

    /// Taubin λ|μ smoothing: `steps` single steps alternating λ and μ,
    /// starting with λ, with `λ > 0` and `μ < −λ`.
    ///
    /// # Errors
    /// When λ ≤ 0 or μ ≥ −λ, or `steps` exceeds [`MAX_STEPS`].
    ///
    /// # Examples
    /// ```
    /// use meshfilter::filter::Filter;
    /// let f = Filter::taubin(0.6307, -0.6732, 10)?;
    /// assert_eq!(f.step_count(), 10);
    /// assert!((f.transfer(0.0) - 1.0).abs() < 1e-15);
    /// // Pass band k_PB = 1/λ + 1/μ ≈ 0.1: f stays close to 1 there.
    /// assert!((f.transfer(0.1) - 1.0).abs() < 0.01);
    /// # Ok::<(), meshfilter::Error>(())
    /// ```
    pub fn taubin(lambda: f64, mu: f64, steps: usize) -> Result<Self> {
        check_steps(steps)?;
        check_finite("lambda", lambda)?;
        check_finite("mu", mu)?;
        if lambda <= 0.0 {
            return Err(invalid(
                "lambda",
                format!("Taubin smoothing needs lambda > 0, got {}", Num(lambda)),
            ));
        }
        if mu >= -lambda {
            return Err(invalid(
                "mu",
                format!(
                    "Taubin smoothing needs mu < -lambda = {}, got {}",
                    Num(-lambda),
                    Num(mu)
                ),
            ));
        }
        let schedule: Vec<f64> = (0..steps)
            .map(|h| if h % 2 == 0 { lambda } else { mu })
            .collect();
        check_gain("mu", &schedule)?;
        Ok(Filter::Schedule(schedule))
    }

    /// Taubin smoothing designed from λ and the pass-band frequency
    /// `k_PB = 1/λ + 1/μ`, i.e. `μ = 1 / (k_PB − 1/λ)`.
    ///
    /// # Errors
    /// When `k_PB ≤ 0`, λ ≤ 0, or the resulting μ is not below −λ.
    pub fn taubin_pass_band(lambda: f64, pass_band: f64, steps: usize) -> Result<Self> {
        check_finite("pass band", pass_band)?;
        if pass_band <= 0.0 {
            return Err(invalid(
                "pass band",
                format!("needs k_PB > 0, got {}", Num(pass_band)),
            ));
        }
        Self::taubin(lambda, taubin_mu(lambda, pass_band)?, steps)
    }

    /// An explicit schedule of step sizes, applied in order.
    ///
    /// # Errors
    /// When a value is not finite, or there are more than [`MAX_STEPS`].
    pub fn list(lambdas: Vec<f64>) -> Result<Self> {
        check_steps(lambdas.len())?;
        for &l in &lambdas {
            check_finite("lambdas", l)?;
        }
        check_gain("lambdas", &lambdas)?;
        Ok(Filter::Schedule(lambdas))
    }

    /// A product-form schedule of the normal and vertex filters of
    /// [`crate::denoise`]: `steps` of `lambda` ([`ProductKind::Laplacian`]),
    /// `steps` alternating `lambda` and `mu` ([`ProductKind::Taubin`]; `mu`
    /// defaults to the one of a pass band of 0.1, [`taubin_mu`]), or the
    /// given `lambdas` ([`ProductKind::List`], which ignores the others).
    /// The one place these defaults live, for the CLI and the bindings.
    ///
    /// # Errors
    /// As the constructor of the kind; [`crate::Error::InvalidParameter`]
    /// for a list without step sizes.
    pub fn product(
        kind: ProductKind,
        lambda: f64,
        mu: Option<f64>,
        steps: usize,
        lambdas: Option<Vec<f64>>,
    ) -> Result<Self> {
        match kind {
            ProductKind::Laplacian => Self::laplacian(lambda, steps),
            ProductKind::Taubin => {
                let mu = match mu {
                    Some(mu) => mu,
                    None => taubin_mu(lambda, 0.1)?,
                };
                Self::taubin(lambda, mu, steps)
            }
            ProductKind::List => Self::list(
                lambdas.ok_or_else(|| invalid("lambdas", "a list filter needs step sizes"))?,
            ),
        }
    }

    /// The windowed-sinc low-pass filter of degree `order` with pass band
    /// `k_PB` (Taubin, Zhang & Golub 1996; VTK's defaults are order 20,
    /// k_PB = 0.1, Nuttall). The shift σ is found by Newton's method so that
    /// `f(k_PB) = 1` within 10⁻¹²; the coefficients are then divided by
    /// `f(0) = Σ c_n` so that `f(0) = 1` exactly — constant signals and
    /// translations are preserved. (VTK omits this normalisation, which lets
    /// its filter scale a mesh slightly.)
    ///
    /// # Errors
    /// When `order < 2` or above [`MAX_STEPS`], or `k_PB` is not in (0, 2).
    pub fn windowed_sinc(pass_band: f64, order: usize, window: Window) -> Result<Self> {
        check_steps(order)?;
        check_finite("pass band", pass_band)?;
        if !(pass_band > 0.0 && pass_band < 2.0) {
            return Err(invalid(
                "pass band",
                format!("needs 0 < k_PB < 2, got {}", Num(pass_band)),
            ));
        }
        if order < 2 {
            return Err(invalid(
                "steps",
                format!("the windowed-sinc filter needs at least 2 steps, got {order}"),
            ));
        }
        let theta_pb = (1.0 - 0.5 * pass_band).acos();
        let w: Vec<f64> = (0..=order).map(|n| window.weight(n, order)).collect();
        let coefficients = |sigma: f64| -> Vec<f64> {
            let t = theta_pb + sigma;
            (0..=order)
                .map(|n| {
                    if n == 0 {
                        w[0] * t / PI
                    } else {
                        2.0 * w[n] * (n as f64 * t).sin() / (n as f64 * PI)
                    }
                })
                .collect()
        };
        // Newton on g(σ) = f(k_PB; σ) − 1 from σ = 0, as VTK does, with the
        // exact derivative ∂c_n/∂σ. (Solving for f(k_PB) = f(0) instead
        // would admit the all-pass solution θ_pb + σ = π.)
        let derivative = |sigma: f64| -> f64 {
            let t = theta_pb + sigma;
            let dc: Vec<f64> = (0..=order)
                .map(|n| {
                    if n == 0 {
                        w[0] / PI
                    } else {
                        2.0 * w[n] * (n as f64 * t).cos() / PI
                    }
                })
                .collect();
            chebyshev_eval(&dc, pass_band)
        };
        let mut sigma = 0.0;
        for _ in 0..100 {
            let v = chebyshev_eval(&coefficients(sigma), pass_band) - 1.0;
            if v.abs() < 1e-12 {
                break;
            }
            let d = derivative(sigma);
            if d == 0.0 || !d.is_finite() {
                break;
            }
            sigma -= v / d;
        }
        let c = coefficients(sigma);
        let f0: f64 = c.iter().sum();
        if !(f0.is_finite() && f0.abs() > 1e-12) {
            return Err(invalid(
                "pass band",
                "no windowed-sinc filter with f(0) != 0 exists for these parameters",
            ));
        }
        Ok(Filter::Chebyshev(c.into_iter().map(|x| x / f0).collect()))
    }

    /// Number of single Laplacian steps (operator applications).
    pub fn step_count(&self) -> usize {
        match self {
            Filter::Schedule(l) => l.len(),
            Filter::Chebyshev(c) => c.len().saturating_sub(1),
        }
    }

    /// The schedule, for product-form filters.
    pub fn lambdas(&self) -> Option<&[f64]> {
        match self {
            Filter::Schedule(l) => Some(l),
            Filter::Chebyshev(_) => None,
        }
    }

    /// The transfer function `f(k)` for `k ∈ [0, 2]`.
    pub fn transfer(&self, k: f64) -> f64 {
        match self {
            Filter::Schedule(l) => l.iter().map(|&lambda| 1.0 - lambda * k).product(),
            Filter::Chebyshev(c) => chebyshev_eval(c, k),
        }
    }

    /// The largest `|f(k)|` on [0, 2], sampled at 2001 points. Slightly above
    /// 1 is normal (Taubin λ|μ peaks near 1.005 inside its pass band); well
    /// above 1 (say 1.1) the filter amplifies some frequencies: an unstable
    /// or enhancing filter.
    pub fn max_gain(&self) -> f64 {
        (0..=2000)
            .map(|i| self.transfer(i as f64 * 1e-3).abs())
            .fold(0.0, f64::max)
    }
}

/// μ of a Taubin filter from λ and the pass band: `μ = 1 / (k_PB − 1/λ)`.
///
/// # Errors
/// When λ ≤ 0 or `k_PB ≥ 1/λ` (no negative μ exists).
pub fn taubin_mu(lambda: f64, pass_band: f64) -> Result<f64> {
    check_finite("lambda", lambda)?;
    if lambda <= 0.0 {
        return Err(invalid(
            "lambda",
            format!("needs lambda > 0, got {}", Num(lambda)),
        ));
    }
    if pass_band >= 1.0 / lambda {
        return Err(invalid(
            "pass band",
            format!(
                "needs k_PB < 1/lambda = {}, got {}",
                Num(1.0 / lambda),
                Num(pass_band)
            ),
        ));
    }
    Ok(1.0 / (pass_band - 1.0 / lambda))
}

/// `Σ c_n T_n(1 − k/2)` by the Chebyshev recurrence.
fn chebyshev_eval(c: &[f64], k: f64) -> f64 {
    let t = 1.0 - 0.5 * k;
    let (mut prev, mut cur) = (1.0, t);
    let mut sum = c.first().copied().unwrap_or(0.0);
    for (n, &cn) in c.iter().enumerate().skip(1) {
        if n > 1 {
            let next = 2.0 * t * cur - prev;
            prev = cur;
            cur = next;
        }
        sum += cn * cur;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absurd_step_counts_are_refused_not_allocated() {
        let too_many = MAX_STEPS + 1;
        assert!(Filter::laplacian(0.5, MAX_STEPS).is_ok());
        assert!(Filter::laplacian(0.5, usize::MAX).is_err());
        assert!(Filter::taubin(0.6307, -0.6732, too_many).is_err());
        assert!(Filter::taubin_pass_band(0.6307, 0.1, too_many).is_err());
        assert!(Filter::windowed_sinc(0.1, too_many, Window::Nuttall).is_err());
    }

    #[test]
    fn paper_taubin_pass_band() {
        let kpb = 1.0 / TAUBIN_LAMBDA + 1.0 / TAUBIN_MU;
        assert!((kpb - 0.1).abs() < 0.002, "{kpb}");
        let mu = taubin_mu(TAUBIN_LAMBDA, kpb).unwrap();
        assert!((mu - TAUBIN_MU).abs() < 1e-12);
    }

    #[test]
    fn f_of_zero_is_one() {
        for f in [
            Filter::laplacian(0.5, 7).unwrap(),
            Filter::taubin(0.6307, -0.6732, 10).unwrap(),
            Filter::list(vec![0.3, -0.2, 0.9]).unwrap(),
            Filter::windowed_sinc(0.1, 20, Window::Nuttall).unwrap(),
            Filter::windowed_sinc(0.05, 10, Window::Hamming).unwrap(),
        ] {
            assert!((f.transfer(0.0) - 1.0).abs() < 1e-14, "{f:?}");
        }
    }

    #[test]
    fn windowed_sinc_passes_pass_band_and_stops_high_frequencies() {
        for window in [
            Window::Hamming,
            Window::Hanning,
            Window::Blackman,
            Window::Nuttall,
        ] {
            let f = Filter::windowed_sinc(0.1, 20, window).unwrap();
            // f(k_PB) = 1 before normalising by f(0) ≈ 1.
            assert!(
                (f.transfer(0.1) - 1.0).abs() < 1e-2,
                "{window:?}: {}",
                f.transfer(0.1)
            );
            // VTK's design: the wider windows trade a wider transition band
            // (Nuttall: f(1) ≈ 0.19) for less ripple; all stop by k = 1.5.
            for k in [1.5, 2.0] {
                assert!(
                    f.transfer(k).abs() < 0.01,
                    "{window:?}: f({k}) = {}",
                    f.transfer(k)
                );
            }
            assert!(f.max_gain() < 1.1);
        }
    }

    #[test]
    fn chebyshev_matches_cosine_definition() {
        let c = [0.3, -0.2, 0.5, 0.1];
        for k in [0.0, 0.37, 1.0, 1.9, 2.0] {
            let theta = (1.0 - k / 2.0f64).acos();
            let direct: f64 = c
                .iter()
                .enumerate()
                .map(|(n, cn)| cn * (n as f64 * theta).cos())
                .sum();
            assert!((chebyshev_eval(&c, k) - direct).abs() < 1e-14);
        }
    }

    #[test]
    fn impossible_parameters_are_errors() {
        assert!(Filter::laplacian(0.0, 3).is_err());
        assert!(Filter::laplacian(-0.5, 3).is_err());
        assert!(Filter::laplacian(1.5, 3).is_err());
        assert!(Filter::laplacian(f64::NAN, 3).is_err());
        assert!(Filter::taubin(0.5, -0.4, 3).is_err());
        assert!(Filter::taubin(0.5, 0.6, 3).is_err());
        assert!(Filter::taubin_pass_band(0.5, 2.5, 3).is_err());
        assert!(Filter::windowed_sinc(0.1, 1, Window::Nuttall).is_err());
        assert!(Filter::windowed_sinc(2.0, 10, Window::Nuttall).is_err());
        assert!(Filter::list(vec![0.5, f64::INFINITY]).is_err());
        // An unstable schedule is representable, and reports its gain.
        assert!(Filter::list(vec![1.5; 4]).unwrap().max_gain() > 1.0);
        // Taubin amplifies slightly inside the pass band (f ≈ 1.005 at most).
        assert!(Filter::taubin(0.6307, -0.6732, 10).unwrap().max_gain() < 1.01);
    }
}
