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

/// A vertex's fit points in the frame of its patch normal, with their
/// least-squares quadric: what every pass of the estimate starts from,
/// computed once (a robust fit's first round is that same least-squares
/// fit).
pub(super) struct Frame {
    /// The patch normal and two tangents.
    normal: DVec3,
    t1: DVec3,
    t2: DVec3,
    /// The points' spread in the tangent plane, which scales `x` and `y`.
    spread: f64,
    /// Per point (the vertex first): its row of the design matrix,
    /// `(x², xy, y², x, y, 1)` in scaled coordinates, and its height `z`.
    rows: Vec<([f64; 6], f64)>,
    /// The least-squares fit: coefficients and the last diagonal entry of
    /// `(XᵀX)⁻¹`.
    least_squares: ([f64; 6], f64),
}

impl Frame {
    /// The points at `offsets` from the vertex (the vertex first) in the
    /// frame of `normal`, fitted by least squares; `None` when they do
    /// not determine a quadric.
    pub(super) fn new(offsets: &[DVec3], normal: DVec3) -> Option<Frame> {
        let (t1, t2) = normal.any_orthonormal_pair();
        let local = |d: &DVec3| DVec3::new(d.dot(t1), d.dot(t2), d.dot(normal));
        // Coordinates scaled by the points' spread (well conditioned at
        // any size of mesh).
        let spread = offsets
            .iter()
            .map(|d| {
                let q = local(d);
                q.x.abs() + q.y.abs()
            })
            .sum::<f64>()
            / offsets.len() as f64;
        if spread.is_nan() || spread <= 0.0 {
            return None;
        }
        let rows: Vec<([f64; 6], f64)> = offsets
            .iter()
            .map(|d| {
                let q = local(d);
                let (x, y) = (q.x / spread, q.y / spread);
                ([x * x, x * y, y * y, x, y, 1.0], q.z)
            })
            .collect();
        let least_squares = weighted_fit(&rows, &[1.0; MAX_POINTS][..rows.len()])?;
        Some(Frame {
            normal,
            t1,
            t2,
            spread,
            rows,
            least_squares,
        })
    }

    /// The quadric `z = a x² + b xy + c y² + d x + e y + f` at the vertex;
    /// `None` when it does not give a residual. With a `robust_scale` (a
    /// length: the noise expected along the normal), the least-squares fit
    /// is reweighted [`ROBUST_ROUNDS`] times with Tukey's biweight, so that
    /// points across a sharp crease, or a vertex thrown off by impulsive
    /// noise, do not bend the quadric: a crease vertex then lies on the
    /// surface of the side that holds most of its neighbours.
    pub(super) fn fit(&self, robust_scale: Option<f64>) -> Option<Fit> {
        // At most MAX_POINTS points: on the stack, no allocation per fit.
        let mut all_weights = [1.0; MAX_POINTS];
        let weights = &mut all_weights[..self.rows.len()];
        let mut solved = self.least_squares;
        if let Some(scale) = robust_scale.filter(|s| *s > 0.0) {
            let c = TUKEY_C * scale;
            for _ in 0..ROBUST_ROUNDS {
                for (w, (x, z)) in weights.iter_mut().zip(&self.rows) {
                    let r = z - dot(x, &solved.0);
                    let u = r / c;
                    *w = if u.abs() < 1.0 {
                        (1.0 - u * u).powi(2)
                    } else {
                        0.0
                    };
                }
                match weighted_fit(&self.rows, weights) {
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
            (self.normal - (beta[3] / self.spread) * self.t1 - (beta[4] / self.spread) * self.t2)
                .try_normalize()?;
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

/// Weighted least squares of `z` on the design rows over the points: the
/// coefficients and the last diagonal entry of `(XᵀWX)⁻¹`.
fn weighted_fit(rows: &[([f64; 6], f64)], weights: &[f64]) -> Option<([f64; 6], f64)> {
    let mut a = [[0.0f64; 6]; 6];
    let mut b = [0.0f64; 6];
    for ((x, z), &w) in rows.iter().zip(weights) {
        if w == 0.0 {
            continue;
        }
        for r in 0..6 {
            let wx = w * x[r];
            for c in 0..=r {
                a[r][c] += wx * x[c];
            }
            b[r] += wx * z;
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
