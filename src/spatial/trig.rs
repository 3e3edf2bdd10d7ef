//! A fast `sin`/`cos` pair for the kinematics' angles.
//!
//! Every dynamics evaluation takes the sine and cosine of the three Euler angles and of each
//! revolute joint angle; the C library's `sincos` spends about twice the instructions of this
//! straight-line version. Method: Cody–Waite reduction `x = n π/2 + r`, `|r| ≤ π/4`, with π/2
//! split in three parts (exact products for `|n| < 2^20`), then the Taylor series of sin and
//! cos on r to the 17th and 16th degree (truncation below 10⁻¹⁸), and the quadrant `n mod 4`.
//! Accurate to about one unit in the last place; arguments beyond `|x| < 10⁵` (and NaN, ±∞)
//! go to the standard library.

use crate::scalar::Scalar;

/// π/2 in three parts: the first two have 33 significant bits, so `n · part` is exact.
const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_MID: f64 = 6.077_100_506_303_966e-11;
const PIO2_LO: f64 = 2.022_266_248_711_166_5e-21;
/// 1.5 · 2⁵²: adding and subtracting it rounds a double of magnitude below 2⁵¹ to an integer.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// `(sin x, cos x)` for `f64`.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    let ax = x.abs();
    if ax < NO_REDUCTION {
        return sin_cos_reduced(x);
    }
    if x.is_nan() || ax >= 1.0e5 {
        return x.sin_cos();
    }
    let n = (x * std::f64::consts::FRAC_2_PI + ROUNDER) - ROUNDER;
    let r = ((x - n * PIO2_HI) - n * PIO2_MID) - n * PIO2_LO;
    let (s, c) = sin_cos_reduced(r);
    match (n as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Below this magnitude the reduction's quotient `n` is 0 and `r = x` exactly (the usual
/// case of attitude and joint angles), so the reduction and the quadrant are skipped with
/// the same result; kept under π/4 so that `x · 2/π` rounds to 0 with margin.
const NO_REDUCTION: f64 = 0.785;

/// The series of `(sin r, cos r)` for `|r| ≤ π/4`.
#[inline(always)]
fn sin_cos_reduced(r: f64) -> (f64, f64) {
    let z = r * r;
    // sin r = r + r³ (−1/3! + z (1/5! − …)), cos r = 1 − z/2 + z² (1/4! − z (1/6! − …))
    let ps = -1.0 / 6.0
        + z * (1.0 / 120.0
            + z * (-1.0 / 5040.0
                + z * (1.0 / 362_880.0
                    + z * (-1.0 / 39_916_800.0
                        + z * (1.0 / 6_227_020_800.0
                            + z * (-1.0 / 1_307_674_368_000.0
                                + z * (1.0 / 355_687_428_096_000.0)))))));
    let pc = 1.0 / 24.0
        + z * (-1.0 / 720.0
            + z * (1.0 / 40_320.0
                + z * (-1.0 / 3_628_800.0
                    + z * (1.0 / 479_001_600.0
                        + z * (-1.0 / 87_178_291_200.0 + z * (1.0 / 20_922_789_888_000.0))))));
    let s = r + r * z * ps;
    let c = (1.0 - 0.5 * z) + z * z * pc;
    (s, c)
}

/// `(sin x, cos x)` for any scalar: [`sin_cos_f64`] on the value, and for first-order dual
/// numbers the derivative by the chain rule, `sin x = s + c (x − x₀)`, `cos x = c − s (x − x₀)`
/// (exact to first order, which is all such a number carries). Higher-order duals use their
/// own `sin_cos`.
#[inline(always)]
pub fn sin_cos<T: Scalar>(x: T) -> (T, T) {
    if T::NDERIV > 1 {
        return x.sin_cos();
    }
    let x0 = x.re();
    let (s, c) = sin_cos_f64(x0);
    if T::NDERIV == 0 {
        return (T::from(s), T::from(c));
    }
    let dx = x - x0;
    (dx * c + s, dx * (-s) + c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual2_64, DualNum, DualSVec64};

    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    #[test]
    fn matches_the_standard_library_to_an_ulp_or_two() {
        let mut worst = 0.0f64;
        let mut x = -60.0;
        while x < 60.0 {
            for y in [x, x * 1e-7, x * 1e3] {
                let (s, c) = sin_cos_f64(y);
                let (s0, c0) = y.sin_cos();
                // absolute near the zeros, relative elsewhere
                let es = ulps(s, s0).min((s - s0).abs() / f64::EPSILON);
                let ec = ulps(c, c0).min((c - c0).abs() / f64::EPSILON);
                worst = worst.max(es).max(ec);
            }
            x += 0.000_731;
        }
        println!("worst error {worst} ulp");
        assert!(worst <= 2.0, "worst error {worst} ulp");
        for y in [0.0, -0.0, 1e-300, std::f64::consts::FRAC_PI_2, 1e6, -3e7] {
            let (s, c) = sin_cos_f64(y);
            let (s0, c0) = y.sin_cos();
            assert!((s - s0).abs() <= 2.0 * f64::EPSILON && (c - c0).abs() <= 2.0 * f64::EPSILON);
        }
        let (s, c) = sin_cos_f64(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }

    #[test]
    fn duals_carry_the_derivatives() {
        let x = DualSVec64::<2>::from_re(0.7).derivative(0) * 3.0;
        let (s, c) = sin_cos(x);
        let (s0, c0) = x.sin_cos();
        assert!((s.re - s0.re).abs() < 1e-16 && (c.re - c0.re).abs() < 1e-16);
        let (ds, ds0) = (
            s.eps.unwrap_generic(nalgebra::U2, nalgebra::U1),
            s0.eps.unwrap_generic(nalgebra::U2, nalgebra::U1),
        );
        let (dc, dc0) = (
            c.eps.unwrap_generic(nalgebra::U2, nalgebra::U1),
            c0.eps.unwrap_generic(nalgebra::U2, nalgebra::U1),
        );
        assert!((ds - ds0).norm() < 1e-15 && (dc - dc0).norm() < 1e-15);
        let y = Dual2_64::from_re(0.4).derivative();
        let (s2, _) = sin_cos(y);
        assert!((s2.v2 + 0.4f64.sin()).abs() < 1e-15);
    }
}
