//! The local quadric fit of the noise estimate: `z = a x² + b xy + c y² +
//! d x + e y + f` by (optionally robust) weighted least squares in a
//! vertex's frame, solved through the 6×6 normal equations by Cholesky.

use super::MAX_POINTS;
use glam::DVec3;

/// A quadric fitted about a vertex in the frame of a normal.
pub(super) struct Fit {
    /// The fitted surface's normal at the vertex.
    pub(super) fitted_normal: DVec3,
    /// The vertex's leverage-scaled residual along `normal`.
    pub(super) residual: f64,
}

impl Fit {
    /// Fits `z = a x² + b xy + c y² + d x + e y + f` to the points at
    /// `offsets` from the vertex (the vertex first) in the frame of
    /// `normal`; `None`
    /// when they do not determine a quadric. With a `robust_scale` (a
    /// length: the noise expected along the normal), the fit is
    /// reweighted [`ROBUST_ROUNDS`] times with Tukey's biweight, so that
    /// points across a sharp crease, or a vertex thrown off by impulsive
    /// noise, do not bend the quadric: a crease vertex then lies on the
    /// surface of the side that holds most of its neighbours.
    pub(super) fn new(offsets: &[DVec3], normal: DVec3, robust_scale: Option<f64>) -> Option<Fit> {
        let (t1, t2) = normal.any_orthonormal_pair();
        // At most MAX_POINTS points: on the stack, no allocation per fit.
        let mut frame = [DVec3::ZERO; MAX_POINTS];
        let local = &mut frame[..offsets.len().min(MAX_POINTS)];
        for (q, d) in local.iter_mut().zip(offsets) {
            *q = DVec3::new(d.dot(t1), d.dot(t2), d.dot(normal));
        }
        let local = &*local;
        // Coordinates scaled by the points' spread (well conditioned at
        // any size of mesh).
        let spread = local.iter().map(|q| q.x.abs() + q.y.abs()).sum::<f64>() / local.len() as f64;
        if spread.is_nan() || spread <= 0.0 {
            return None;
        }
        let row = |q: DVec3| {
            let (x, y) = (q.x / spread, q.y / spread);
            [x * x, x * y, y * y, x, y, 1.0]
        };
        let mut all_weights = [1.0; MAX_POINTS];
        let weights = &mut all_weights[..local.len()];
        let mut solved = weighted_fit(local, weights, row)?;
        if let Some(scale) = robust_scale.filter(|s| *s > 0.0) {
            let c = TUKEY_C * scale;
            for _ in 0..ROBUST_ROUNDS {
                for (w, q) in weights.iter_mut().zip(local) {
                    let r = q.z - dot(&row(*q), &solved.0);
                    let u = r / c;
                    *w = if u.abs() < 1.0 {
                        (1.0 - u * u).powi(2)
                    } else {
                        0.0
                    };
                }
                match weighted_fit(local, weights, row) {
                    Some(next) => solved = next,
                    // Too few points kept to fix a quadric: the last fit.
                    None => break,
                }
            }
        }
        let (beta, inverse_corner) = solved;
        // The vertex sits at x = y = 0: its row of the design matrix is
        // (0, 0, 0, 0, 0, 1), its leverage its weight times the last entry
        // of (XᵀWX)⁻¹.
        let leverage = weights[0] * inverse_corner;
        if leverage.is_nan() || leverage >= 1.0 - 1e-9 {
            return None;
        }
        let residual = -beta[5] / (1.0 - leverage).sqrt();
        // (−d, −e, 1) in the frame, the slopes divided back by the scale.
        let fitted_normal =
            (normal - (beta[3] / spread) * t1 - (beta[4] / spread) * t2).try_normalize()?;
        residual.is_finite().then_some(Fit {
            fitted_normal,
            residual,
        })
    }
}

/// Tukey's biweight constant (95 % efficiency under Gaussian noise), in
/// units of the robust scale.
const TUKEY_C: f64 = 4.685;

/// Reweighting rounds of a robust fit.
const ROBUST_ROUNDS: usize = 3;

/// Weighted least squares of `z` on `row(q)` over the points: the
/// coefficients and the last diagonal entry of `(XᵀWX)⁻¹`.
fn weighted_fit(
    local: &[DVec3],
    weights: &[f64],
    row: impl Fn(DVec3) -> [f64; 6],
) -> Option<([f64; 6], f64)> {
    let mut a = [[0.0f64; 6]; 6];
    let mut b = [0.0f64; 6];
    for (q, &w) in local.iter().zip(weights) {
        if w == 0.0 {
            continue;
        }
        let x = row(*q);
        for r in 0..6 {
            for c in 0..=r {
                a[r][c] += w * x[r] * x[c];
            }
            b[r] += w * x[r] * q.z;
        }
    }
    let l = cholesky6(&a)?;
    let mut unit = [0.0; 6];
    unit[5] = 1.0;
    Some((solve6(&l, &b), solve6(&l, &unit)[5]))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Cholesky factor `L` (lower, `A = L Lᵀ`) of a 6×6 symmetric matrix given
/// by its lower triangle; `None` when it is not safely positive definite
/// (the points do not determine a quadric).
pub(super) fn cholesky6(a: &[[f64; 6]; 6]) -> Option<[[f64; 6]; 6]> {
    let scale = (0..6).map(|i| a[i][i]).fold(0.0, f64::max);
    let mut l = [[0.0f64; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let s = a[i][j] - dot(&l[i][..j], &l[j][..j]);
            if i == j {
                if s.is_nan() || s <= 1e-10 * scale {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

/// Solves `L Lᵀ x = b` with the factor of [`cholesky6`].
pub(super) fn solve6(l: &[[f64; 6]; 6], b: &[f64; 6]) -> [f64; 6] {
    let mut y = [0.0; 6];
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0.0; 6];
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in i + 1..6 {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x
}
