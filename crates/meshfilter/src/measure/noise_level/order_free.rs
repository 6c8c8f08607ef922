//! A sum of vectors that comes out the same bits whatever the order of
//! its terms: the noise estimate's patch normals sum the faces around a
//! vertex in whatever order the mesh's numbering gives, and must not
//! depend on it (the CLI resolves on a renumbered copy; tiles see other
//! numberings). Summing in fixed point makes sorting the terms
//! unnecessary.

use glam::DVec3;

/// The sum of `vectors`, the same bits in any order: each component is
/// rounded to the grid of 2⁻⁵² times the largest magnitude among them (a
/// power of two), and the grid's integers are summed exactly. The error is
/// that of a floating-point sum (an ulp of the largest term per term), but
/// no order of the terms needs fixing; NaN when a component is not finite.
pub(super) fn order_free_sum(vectors: &[DVec3]) -> DVec3 {
    let largest = vectors
        .iter()
        .map(|v| v.abs().max_element())
        .fold(0.0, f64::max);
    if !largest.is_finite() || vectors.iter().any(|v| !v.is_finite()) {
        return DVec3::NAN;
    }
    if largest == 0.0 {
        return DVec3::ZERO;
    }
    // largest < 2^e: terms scaled by 2^(52 − e) are below 2^52 in
    // magnitude, and a sum of up to 2^75 of them fits an i128.
    // The two factors of 2^(52 − e), each a normal number for any e
    // (exact products while the result is normal).
    let shift = 52 - binary_exponent(largest);
    let (up_1, up_2) = (2f64.powi(shift / 2), 2f64.powi(shift - shift / 2));
    let mut sum = [0i128; 3];
    for v in vectors {
        for (total, x) in sum.iter_mut().zip(v.to_array()) {
            // Truncated to the grid: a function of the value alone.
            *total += (x * up_1 * up_2) as i64 as i128;
        }
    }
    let (down_1, down_2) = (2f64.powi(-(shift / 2)), 2f64.powi(shift / 2 - shift));
    DVec3::from_array(sum.map(|t| t as f64 * down_1 * down_2))
}

/// The `e` with `2^(e−1) ≤ x < 2^e`, for a finite `x > 0`.
fn binary_exponent(x: f64) -> i32 {
    let biased = ((x.to_bits() >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // Subnormal: scaled into the normal range first.
        binary_exponent(x * 2f64.powi(64)) - 64
    } else {
        biased - 1022
    }
}
