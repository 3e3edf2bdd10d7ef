//! The kinematic matrix V(q) of paper eq. (5) for ZYX Euler angles.

use crate::error::{Error, Result};
use crate::scalar::Scalar;
use crate::spatial::{Mat3, euler_zyx};

/// Smallest |cos θ| accepted before the Euler rates are declared singular.
pub const GIMBAL_LOCK_COS: f64 = 1e-6;

/// The matrix `W(φ, θ)` with `[φ̇, θ̇, ψ̇] = W [p, q, r]` for ZYX Euler angles. Singular at
/// |θ| = 90°: returns an error there instead of infinite rates.
#[inline(always)]
pub fn euler_rate_matrix<T: Scalar>(phi: T, theta: T) -> Result<Mat3<T>> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    rate_matrix_from_sin_cos([sf, cf], [st, ct], theta.val())
}

/// [`euler_rate_matrix`] from `[sin, cos]` of φ and θ already at hand (`theta` only names the
/// pitch in the error).
#[inline(always)]
pub(crate) fn rate_matrix_from_sin_cos<T: Scalar>(
    phi: [T; 2],
    pitch: [T; 2],
    theta: f64,
) -> Result<Mat3<T>> {
    check_gimbal_lock(pitch[1].val(), theta)?;
    Ok(rate_matrix_of_sin_cos(phi, pitch))
}

/// The gimbal-lock error where |cos θ| is below [`GIMBAL_LOCK_COS`].
#[inline(always)]
pub(crate) fn check_gimbal_lock(cos_theta: f64, theta: f64) -> Result<()> {
    if cos_theta.abs() < GIMBAL_LOCK_COS {
        return Err(gimbal_lock(theta));
    }
    Ok(())
}

#[cold]
fn gimbal_lock(theta: f64) -> Error {
    Error::diverged(format!(
        "Euler angles singular: pitch theta = {} rad is at ±90°",
        theta
    ))
}

/// `W(φ, θ)` from `[sin, cos]` of φ and θ, for a pitch away from gimbal lock
/// ([`check_gimbal_lock`]).
#[inline(always)]
pub(crate) fn rate_matrix_of_sin_cos<T: Scalar>(phi: [T; 2], pitch: [T; 2]) -> Mat3<T> {
    let [sf, cf] = phi;
    let [st, ct] = pitch;
    let sec = ct.recip();
    let tt = st * sec;
    let z = T::zero();
    Mat3::new(
        T::one(),
        sf * tt,
        cf * tt,
        z,
        cf,
        -sf,
        z,
        sf * sec,
        cf * sec,
    )
}

/// The kinematic matrix `V(q)` with `q̇ = V(q) ν` (paper eq. 5), block-diagonal
/// `diag(W(φ, θ), R(φ, θ, ψ), 1)`, written row-major into `out` (nv × nv, nv = q.len()).
pub fn kinematic_matrix<T: Scalar>(q: &[T], out: &mut [T]) -> Result<()> {
    let nv = q.len();
    out.iter_mut().for_each(|x| *x = T::zero());
    let w = euler_rate_matrix(q[0], q[1])?;
    let r = euler_zyx(q[0], q[1], q[2]);
    for i in 0..3 {
        for j in 0..3 {
            out[i * nv + j] = w[(i, j)];
            out[(i + 3) * nv + j + 3] = r[(i, j)];
        }
    }
    for k in 6..nv {
        out[k * nv + k] = T::one();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::Vec3;

    #[test]
    fn euler_rates_reproduce_body_rates() {
        // finite-difference the rotation along the Euler-rate direction: R^T Ṙ = [ω]×
        let (phi, theta, psi): (f64, f64, f64) = (0.3, -0.4, 0.9);
        let om = Vec3::new(0.2, -0.5, 0.7);
        let w = euler_rate_matrix(phi, theta).unwrap();
        let rate = w * om;
        let h = 1e-6;
        let r1 = euler_zyx(phi + h * rate[0], theta + h * rate[1], psi + h * rate[2]);
        let r0 = euler_zyx(phi - h * rate[0], theta - h * rate[1], psi - h * rate[2]);
        let r = euler_zyx(phi, theta, psi);
        let wx = r.transpose() * (r1 - r0) / (2.0 * h);
        assert!((wx[(2, 1)] - om[0]).abs() < 1e-8);
        assert!((wx[(0, 2)] - om[1]).abs() < 1e-8);
        assert!((wx[(1, 0)] - om[2]).abs() < 1e-8);
    }

    #[test]
    fn singular_pitch_is_an_error() {
        assert!(euler_rate_matrix(0.0, std::f64::consts::FRAC_PI_2).is_err());
    }
}
