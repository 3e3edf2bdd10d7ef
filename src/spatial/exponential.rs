//! The exponential map of SE(3) for a body twist, and ZYX Euler angles back from a rotation:
//! the base's step on its Lie group (as Pinocchio's `integrate` of a free flyer), generic over
//! the scalar so that its Jacobians come exactly from dual numbers.

use super::products::{cross, mat_mul, mat_vec};
use super::{Mat3, Vec3};
use crate::scalar::Scalar;
use std::f64::consts::TAU;

/// Below this θ² the coefficients of [`exp_coefficients`] come from their Taylor series (the
/// closed forms lose digits as θ → 0 and their dual parts are undefined at θ = 0).
const SERIES_BELOW: f64 = 1e-4;

/// `(sin θ / θ, (1 − cos θ) / θ², (θ − sin θ) / θ³)` at `θ² = t`, the coefficients of the
/// SO(3) exponential (Rodrigues) and of its left Jacobian.
#[inline(always)]
fn exp_coefficients<T: Scalar>(t: T) -> (T, T, T) {
    if t.val() < SERIES_BELOW {
        // three terms each: the first neglected one is below 1e-12 / 5040 · t⁰
        let a = T::one() - t * (T::c(1.0 / 6.0) - t * T::c(1.0 / 120.0));
        let b = T::c(0.5) - t * (T::c(1.0 / 24.0) - t * T::c(1.0 / 720.0));
        let c = T::c(1.0 / 6.0) - t * (T::c(1.0 / 120.0) - t * T::c(1.0 / 5040.0));
        return (a, b, c);
    }
    let theta = t.sqrt();
    let (s, co) = theta.sin_cos();
    (s / theta, (T::one() - co) / t, (theta - s) / (t * theta))
}

/// The pose `(R, p)` (body-to-world rotation, world position) moved by the body twist
/// `(ω, v)` (body axes) over unit time: `(R, p) · Exp(ω, v) = (R Exp(ω), p + R J(ω) v)`, with
/// `Exp(ω) = I + a [ω]× + b [ω]×²` and `J(ω) = I + b [ω]× + c [ω]×²` (Rodrigues' formula and
/// the left Jacobian of SO(3)).
pub fn se3_exp_step<T: Scalar>(
    rot: &Mat3<T>,
    pos: &Vec3<T>,
    omega: &Vec3<T>,
    v: &Vec3<T>,
) -> (Mat3<T>, Vec3<T>) {
    let (a, b, c) = exp_coefficients(omega.dot(omega));
    let w = super::skew(omega);
    let w2 = mat_mul(&w, &w);
    let exp = Mat3::identity() + w.map(|e| e * a) + w2.map(|e| e * b);
    let wv = cross(omega, v);
    let wwv = cross(omega, &wv);
    let jv = v + wv.map(|e| e * b) + wwv.map(|e| e * c);
    (mat_mul(rot, &exp), pos + mat_vec(rot, &jv))
}

/// The ZYX Euler angles `(φ, θ, ψ)` of `R = Rz(ψ) Ry(θ) Rx(φ)` ([`super::euler_zyx`]), with
/// `θ ∈ (−π/2, π/2)` and `φ`, `ψ` on the branch nearest `near` (so that a path of rotations
/// gives continuous angles).
pub fn euler_zyx_angles<T: Scalar>(r: &Mat3<T>, near: [f64; 3]) -> Vec3<T> {
    let nearest = |angle: T, to: f64| angle + T::c(TAU * ((to - angle.val()) / TAU).round());
    let phi = r[(2, 1)].atan2(r[(2, 2)]);
    let cos_theta = (r[(2, 1)] * r[(2, 1)] + r[(2, 2)] * r[(2, 2)]).sqrt();
    let theta = (-r[(2, 0)]).atan2(cos_theta);
    let psi = r[(1, 0)].atan2(r[(0, 0)]);
    Vec3::new(nearest(phi, near[0]), theta, nearest(psi, near[2]))
}

/// The logarithm of SE(3): the body twist `(ω, v)` with `Exp(ω, v) = (R, p)`
/// ([`se3_exp_step`] from the identity), `ω = θ a` for the rotation by `θ ∈ [0, π)` about
/// `a`, `v = J(ω)⁻¹ p` with `J⁻¹ = I − ½ [ω]× + d [ω]×²`, `d = (1 − a / 2b) / θ²`. Near the
/// identity by series, so that the dual parts at `R = I` are exact.
pub fn se3_log<T: Scalar>(rot: &Mat3<T>, pos: &Vec3<T>) -> (Vec3<T>, Vec3<T>) {
    let half = T::c(0.5);
    // sin θ · a and cos θ
    let s = Vec3::new(
        (rot[(2, 1)] - rot[(1, 2)]) * half,
        (rot[(0, 2)] - rot[(2, 0)]) * half,
        (rot[(1, 0)] - rot[(0, 1)]) * half,
    );
    let cos = (rot[(0, 0)] + rot[(1, 1)] + rot[(2, 2)] - T::one()) * half;
    let s2 = s.dot(&s);
    let omega = if s2.val() < SERIES_BELOW * SERIES_BELOW && cos.val() > 0.0 {
        // θ / sin θ = asin(σ) / σ at σ² = sin²θ
        let f = T::one() + s2 * (T::c(1.0 / 6.0) + s2 * T::c(3.0 / 40.0));
        s.map(|e| e * f)
    } else {
        let sin = s2.sqrt();
        let f = sin.atan2(cos) / sin;
        s.map(|e| e * f)
    };
    let t = omega.dot(&omega);
    let d = if t.val() < SERIES_BELOW {
        T::c(1.0 / 12.0) + t * (T::c(1.0 / 720.0) + t * T::c(1.0 / 30240.0))
    } else {
        let (a, b, _) = exp_coefficients(t);
        (T::one() - a / (b + b)) / t
    };
    let wp = cross(&omega, pos);
    let wwp = cross(&omega, &wp);
    (omega, pos - wp.map(|e| e * half) + wwp.map(|e| e * d))
}
