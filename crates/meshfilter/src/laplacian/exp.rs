//! The exponential of the Gaussian weight kernels (bilateral and guided
//! normal filtering), written so that the compiler can vectorise it.
//!
//! Every bilateral or guided step evaluates `exp(−‖a − b‖²/2σ²)` once per
//! neighbour pair, and libm's `exp` (a table lookup with branches) is
//! scalar: it was a third of a bilateral denoise. [`exp`] is branch-free
//! arithmetic on one `f64`, so a loop over a slice ([`exp_in_place`])
//! becomes vector code, compiled three times (AVX-512 and AVX2 for the
//! CPUs that have them, the baseline otherwise) and chosen at run time.
//! The polynomial is evaluated by Estrin's scheme, whose dependency
//! chains are short enough for the vector units to stay busy: 160k
//! exponentials took 4.1–4.7 ns each with Horner's rule in AVX2, 2.9–3.2
//! ns with Estrin's, 1.4 ns with Estrin's in AVX-512 (one thread).
//!
//! Method (Cody and Waite's reduction): `x = n ln 2 + r` with n the nearest
//! integer to `x / ln 2` and `|r| ≤ ln 2 / 2`; `exp(x) = 2ⁿ · p(r)`, p the
//! Taylor polynomial of degree 13 (remainder below 5·10⁻¹⁸ on that
//! interval), 2ⁿ assembled in the exponent bits. `ln 2` is split in a high
//! part with 21 trailing zero bits (so `n · ln2_hi` is exact) and a low
//! part. Accurate to a few units in the last place (a test checks 4·10⁻¹⁶
//! relative against `f64::exp`). No multiply-add is fused (Rust does not
//! contract `a * b + c`), so all three compiled versions give the same bits.
//!
//! Below −708.39 the result is 0 (where `f64::exp` is subnormal or 0),
//! above 709.78 it is +∞, and NaN stays NaN.

/// `1.5 · 2⁵²`: adding it rounds a number of magnitude below 2⁵¹ to the
/// nearest integer (ties to even), which then sits in the low bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// ln 2 = LN2_HI + LN2_LO (fdlibm's split), LN2_HI with its low 21
/// mantissa bits zero.
const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// Below this exp(x) is less than the smallest normal number.
const LOWEST: f64 = -708.39;
/// Above this exp(x) overflows.
const HIGHEST: f64 = 709.78;

/// Taylor coefficients 1/k!, k = 2 to 13.
const TAYLOR: [f64; 12] = [
    0.5,
    1.0 / 6.0,
    1.0 / 24.0,
    1.0 / 120.0,
    1.0 / 720.0,
    1.0 / 5_040.0,
    1.0 / 40_320.0,
    1.0 / 362_880.0,
    1.0 / 3_628_800.0,
    1.0 / 39_916_800.0,
    1.0 / 479_001_600.0,
    1.0 / 6_227_020_800.0,
];

/// `e^x`, branch-free (see the module header for accuracy and range).
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let clamped = x.clamp(LOWEST, HIGHEST);
    let shifted = clamped * LOG2_E + ROUND;
    let n = shifted - ROUND;
    let r = (clamped - n * LN2_HI) - n * LN2_LO;
    // p(r) = 1 + r + r² P(r), P(r) = Σ_{k=2..13} r^(k−2)/k! by Estrin's
    // scheme: its terms paired, the pairs combined with r², r⁴ and r⁸, so
    // that the longest chain of dependent operations is 11 long instead
    // of Horner's 26 (the loop was bound by that latency, not by the
    // arithmetic). The 1 and r go in last, where rounding costs least.
    let c = &TAYLOR;
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q0 = c[0] + c[1] * r;
    let q1 = c[2] + c[3] * r;
    let q2 = c[4] + c[5] * r;
    let q3 = c[6] + c[7] * r;
    let q4 = c[8] + c[9] * r;
    let q5 = c[10] + c[11] * r;
    let s0 = q0 + q1 * r2;
    let s1 = q2 + q3 * r2;
    let s2 = q4 + q5 * r2;
    let big_p = (s0 + s1 * r4) + s2 * r8;
    let p = 1.0 + (r + r2 * big_p);
    // 2ⁿ = 2^a · 2^b with a + b = n, both halves normal numbers (n
    // reaches 1024 near the top of the range). Both are whole numbers in
    // f64; adding `1023 + ROUND` puts a's biased exponent a + 1023 in the
    // low bits, and shifting those into the exponent field gives 2^a. Only
    // f64 adds and a 64-bit left shift, which vector units have (a 64-bit
    // arithmetic right shift, which AVX2 lacks, made this loop scalar).
    let a = (n * 0.5 + ROUND) - ROUND;
    let b = n - a;
    let power = |e: f64| f64::from_bits((e + (1023.0 + ROUND)).to_bits() << 52);
    let y = p * power(a) * power(b);
    let y = if x < LOWEST { 0.0 } else { y };
    let y = if x > HIGHEST { f64::INFINITY } else { y };
    if x.is_nan() {
        x
    } else {
        y
    }
}

/// Replaces every value of `xs` by its exponential ([`exp`]), with vector
/// instructions where the CPU has them. Same bits on every CPU.
pub fn exp_in_place(xs: &mut [f64]) {
    with_vector_units(
        #[inline(always)]
        || {
            for x in xs {
                *x = exp(*x);
            }
        },
    );
}

/// Runs `work` compiled for AVX-512 or AVX2 when the CPU has it, for the
/// baseline x86-64 otherwise: `work` is inlined into a function with that
/// target feature, so its loops get 512- or 256-bit vector instructions. Mark the
/// closure `#[inline(always)]` (and what it calls in its loops):
/// otherwise it may stay a function of its own, compiled for the baseline. Rust never
/// fuses a multiply and an add on its own, so both versions compute the
/// same bits.
#[inline(always)]
pub fn with_vector_units<R>(work: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU supports AVX-512F (checked just above).
            return unsafe { run_with_avx512(work) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above).
            return unsafe { run_with_vector_units(work) };
        }
    }
    work()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn run_with_avx512<R>(work: impl FnOnce() -> R) -> R {
    work()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn run_with_vector_units<R>(work: impl FnOnce() -> R) -> R {
    work()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agrees_with_libm_to_a_few_ulp() {
        let mut worst = 0.0f64;
        let mut x = -708.0;
        while x < 709.0 {
            for dx in [0.0, 1e-9, 0.3466, 0.5, std::f64::consts::LN_2] {
                let t = x + dx;
                let (got, want) = (exp(t), t.exp());
                worst = worst.max(((got - want) / want).abs());
            }
            x += 0.0137;
        }
        assert!(worst < 4e-16, "{worst:e}");
        // Small arguments, where the kernels spend their time.
        for k in 0..100_000 {
            let t = -(k as f64) * 1e-4;
            assert!(((exp(t) - t.exp()) / t.exp()).abs() < 4e-16, "{t}");
        }
        assert_eq!(exp(0.0), 1.0);
    }

    #[test]
    fn ends_of_the_range_and_nan() {
        assert_eq!(exp(-709.0), 0.0);
        assert_eq!(exp(-1e300), 0.0);
        assert_eq!(exp(f64::NEG_INFINITY), 0.0);
        assert_eq!(exp(710.0), f64::INFINITY);
        assert_eq!(exp(f64::INFINITY), f64::INFINITY);
        assert!(exp(f64::NAN).is_nan());
        assert!(exp(-708.3) > 0.0 && exp(709.7).is_finite());
    }

    #[test]
    fn the_slice_version_gives_the_scalar_bits() {
        let mut xs: Vec<f64> = (0..1003).map(|k| -0.37 * k as f64 + 3.0).collect();
        let want: Vec<u64> = xs.iter().map(|&x| exp(x).to_bits()).collect();
        exp_in_place(&mut xs);
        let got: Vec<u64> = xs.iter().map(|x| x.to_bits()).collect();
        assert_eq!(got, want);
    }
}
