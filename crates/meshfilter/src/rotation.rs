//! Rodrigues' rotation formula in the paper's parametrisation (§9, eq. 17–18).
//!
//! A rotation by angle α ∈ [0, π/2] about the unit axis u is given by the
//! vector ω = sin α · u, so ‖ω‖ = sin α and
//!
//! ```text
//! R(ω) = I + [ω]× + (1 − cos α)/sin²α · [ω]×²  =  I + [ω]× + [ω]×² / (1 + cos α)
//! ```
//!
//! with cos α = √(1 − ‖ω‖²) (eq. 17). The second form has no 0/0 at ω = 0.
//! The inverse (eq. 18) reads ω off the skew-symmetric part: R − Rᵀ = 2\[ω\]×.
//! The sphere Laplacian step `n ← R(λ n × m) n` (§9) rotates n by exactly
//! this kind of rotation; its closed form lives in
//! [`crate::laplacian::sphere`].

use glam::{DMat3, DVec3};

/// `[ω]×`, the matrix with `[ω]× v = ω × v`.
pub fn cross_matrix(w: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, w.z, -w.y),
        DVec3::new(-w.z, 0.0, w.x),
        DVec3::new(w.y, -w.x, 0.0),
    )
}

/// Rodrigues' rotation `R(ω)` with `‖ω‖ = sin α` (paper eq. 17): the
/// rotation by α ∈ [0°, 90°] about `ω / ‖ω‖`. A vector longer than 1 is
/// treated as unit length (a 90° rotation), so the result is always a
/// rotation.
///
/// # Examples
/// ```
/// use meshfilter::rotation::rodrigues;
/// use meshfilter::glam::DVec3;
/// let (a, b) = (DVec3::X, DVec3::new(1.0, 1.0, 0.0).normalize());
/// // R(a × b) turns a into b (for unit vectors less than 90° apart).
/// assert!((rodrigues(a.cross(b)) * a - b).length() < 1e-15);
/// ```
pub fn rodrigues(omega: DVec3) -> DMat3 {
    let s2 = omega.length_squared();
    let (omega, s2) = if s2 > 1.0 {
        (omega / s2.sqrt(), 1.0)
    } else {
        (omega, s2)
    };
    let cos = (1.0 - s2).sqrt();
    let w = cross_matrix(omega);
    DMat3::IDENTITY + w + (w * w) * (1.0 / (1.0 + cos))
}

/// The inverse of [`rodrigues`] (paper eq. 18): the vector ω with
/// `R = R(ω)`, read from the skew-symmetric part of `r`. Exact for
/// rotations by at most 90°.
pub fn rotation_vector(r: DMat3) -> DVec3 {
    let (c0, c1, c2) = (r.x_axis, r.y_axis, r.z_axis);
    // R − Rᵀ = 2 [ω]×: ω_x = (R32 − R23)/2, ω_y = (R13 − R31)/2, ω_z = (R21 − R12)/2.
    DVec3::new(c1.z - c2.y, c2.x - c0.z, c0.y - c1.x) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vectors() -> Vec<DVec3> {
        let mut v = vec![DVec3::ZERO, DVec3::X * 1e-9, DVec3::new(0.3, -0.2, 0.5)];
        for k in 0..20 {
            let t = k as f64 * 0.37;
            let s = (k as f64 / 20.0).min(0.999);
            v.push(DVec3::new(t.cos(), t.sin(), (2.0 * t).cos()).normalize() * s);
        }
        v
    }

    #[test]
    fn rotation_is_orthogonal_with_unit_determinant() {
        for w in vectors() {
            let r = rodrigues(w);
            let e = r.transpose() * r - DMat3::IDENTITY;
            let err = e.x_axis.length() + e.y_axis.length() + e.z_axis.length();
            assert!(err < 1e-14, "{w:?}: RᵀR − I = {err:e}");
            assert!((r.determinant() - 1.0).abs() < 1e-14, "{w:?}");
        }
    }

    #[test]
    fn zero_gives_identity_and_inverse_round_trips() {
        assert_eq!(rodrigues(DVec3::ZERO), DMat3::IDENTITY);
        for w in vectors() {
            let back = rotation_vector(rodrigues(w));
            assert!((back - w).length() < 1e-14, "{w:?} -> {back:?}");
        }
    }

    #[test]
    fn cross_product_rotation_takes_a_to_b() {
        let a = DVec3::new(0.2, -0.4, 0.9).normalize();
        for k in 0..40 {
            let t = k as f64 * 0.21;
            // b less than 90° from a.
            let b = (a + 0.95 * DVec3::new(t.cos(), t.sin(), 0.3 * t.sin()).cross(a)).normalize();
            assert!(a.dot(b) > 0.0);
            let r = rodrigues(a.cross(b));
            assert!((r * a - b).length() < 1e-14, "k = {k}");
            // The axis is fixed.
            let axis = a.cross(b);
            assert!((r * axis - axis).length() < 1e-15);
        }
    }

    #[test]
    fn longer_than_unit_is_a_quarter_turn() {
        let r = rodrigues(DVec3::Z * 3.0);
        assert!((r * DVec3::X - DVec3::Y).length() < 1e-15);
    }
}
