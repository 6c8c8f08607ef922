//! How far a point set is from lying in a plane (the collapse check's
//! "flattened" sign, [`super::Change::flattened`]): √(λ₃/λ₁) of the
//! covariance, from one parallel pass of moments.

use glam::DVec3;

/// How far `points` are from lying in a plane: the standard deviation
/// along their thinnest direction over that along their widest, √(λ₃/λ₁)
/// of their covariance (0 for points in a plane, 1 for a sphere's
/// vertices); 0 for fewer than two distinct points.
pub fn thickness(points: &[DVec3]) -> f64 {
    if points.len() < 2 {
        return 0.0;
    }
    let n = points.len() as f64;
    // One parallel pass of the first and second moments about the first
    // point (the shift keeps the terms at the scale of the points' spread,
    // not of their distance from the origin, so E[ddᵀ] − E[d]E[d]ᵀ does
    // not cancel away), in the fixed order of `fixed_order_sum`: the same
    // value on any number of threads.
    let origin = points[0];
    let m = crate::mesh::reduce::fixed_order_sum(points.len(), |range| {
        points[range]
            .iter()
            .fold(Moments::default(), |m, p| m.with(*p - origin))
    });
    let mean = m.sum / n;
    // The covariance E[ddᵀ] − E[d]E[d]ᵀ.
    let products = outer(mean);
    let c: [f64; 6] = std::array::from_fn(|k| m.second[k] / n - products[k]);
    let [l1, _, l3] = symmetric_eigenvalues(c);
    if l1 <= 0.0 {
        0.0
    } else {
        (l3.max(0.0) / l1).sqrt()
    }
}

/// The six entries of ddᵀ: xx, yy, zz, xy, xz, yz.
#[inline]
fn outer(d: DVec3) -> [f64; 6] {
    [
        d.x * d.x,
        d.y * d.y,
        d.z * d.z,
        d.x * d.y,
        d.x * d.z,
        d.y * d.z,
    ]
}

/// Partial sums of [`thickness`]: Σd and the six entries of Σddᵀ (xx, yy,
/// zz, xy, xz, yz).
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    sum: DVec3,
    second: [f64; 6],
}

impl Moments {
    #[inline]
    fn with(mut self, d: DVec3) -> Self {
        self.sum += d;
        for (s, t) in self.second.iter_mut().zip(outer(d)) {
            *s += t;
        }
        self
    }
}

impl std::ops::Add for Moments {
    type Output = Self;
    fn add(mut self, o: Self) -> Self {
        self.sum += o.sum;
        for (s, t) in self.second.iter_mut().zip(o.second) {
            *s += t;
        }
        self
    }
}

/// Eigenvalues, largest first, of the symmetric 3×3 matrix with entries
/// `[a11, a22, a33, a12, a13, a23]` (the trigonometric solution of the
/// characteristic cubic; Smith 1961).
fn symmetric_eigenvalues([a11, a22, a33, a12, a13, a23]: [f64; 6]) -> [f64; 3] {
    let off = a12 * a12 + a13 * a13 + a23 * a23;
    let q = (a11 + a22 + a33) / 3.0;
    let p2 = (a11 - q).powi(2) + (a22 - q).powi(2) + (a33 - q).powi(2) + 2.0 * off;
    if p2 <= f64::MIN_POSITIVE {
        return [q; 3];
    }
    let p = (p2 / 6.0).sqrt();
    // det((A − qI) / p) / 2, the cosine of three times the angle.
    let (b11, b22, b33, b12, b13, b23) = (
        (a11 - q) / p,
        (a22 - q) / p,
        (a33 - q) / p,
        a12 / p,
        a13 / p,
        a23 / p,
    );
    let det = b11 * (b22 * b33 - b23 * b23) - b12 * (b12 * b33 - b23 * b13)
        + b13 * (b12 * b23 - b22 * b13);
    let phi = (det / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
    let largest = q + 2.0 * p * phi.cos();
    let smallest = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    [largest, 3.0 * q - largest - smallest, smallest]
}
