//! The joint loop, paper eq. (22), and the inverse kinematics of the default arm (SPEC §4.4).

use super::{Pid, clamp};
use crate::scalar::Scalar;

/// Largest |sin| argument the inverse kinematics uses (SPEC §4.4).
pub const IK_CLAMP: f64 = 0.99;

/// Paper eq. (22): `T_a = Kp (a_d − a) + Ki ∫(a_d − a) + Kd (ȧ_d − ȧ)`.
#[inline]
pub fn joint_torque<T: Scalar>(g: &Pid, e: T, ie: T, e_dot: T) -> T {
    e * g.kp + ie * g.ki + e_dot * g.kd
}

/// The joint reference from the inverse kinematics of a one-joint arm of length S turning
/// about body −y (SPEC §4.4).
#[derive(Clone, Copy, Debug)]
pub struct JointReference<T: Scalar> {
    /// a_d.
    pub angle: T,
    /// ȧ_d, the exact time derivative of `angle`.
    pub rate: T,
    /// The reference joint acceleration for the coupling feed-forward: the second
    /// derivative of a_d along the tip reference alone (x_d''), ignoring θ'' and x''.
    pub accel_ref: T,
}

/// `a_d = θ + asin(clamp((X_T − x)/S, ±0.99))`, with `X_T` the desired tip's world x and `x`
/// the vehicle's; `rate` follows through θ̇, ẋ and Ẋ_T (zero through the clamped part while
/// clamped); `accel_ref` is `d²/dt² asin(s)` along `X_T` alone.
pub fn inverse_kinematics<T: Scalar>(
    s_len: f64,
    theta: T,
    theta_dot: T,
    x_t: T,
    x_t_dot: T,
    x_t_ddot: T,
    x: T,
    x_dot: T,
) -> JointReference<T> {
    let s = (x_t - x) / s_len;
    let sc = clamp(s, -IK_CLAMP, IK_CLAMP);
    let angle = theta + sc.asin();
    if s.val().abs() > IK_CLAMP {
        return JointReference {
            angle,
            rate: theta_dot,
            accel_ref: T::zero(),
        };
    }
    let root = (T::one() - s * s).sqrt();
    let rate = theta_dot + (x_t_dot - x_dot) / (root * s_len);
    let sd = x_t_dot / s_len;
    let sdd = x_t_ddot / s_len;
    let one_minus = T::one() - s * s;
    let accel_ref = sdd / root + sd * sd * s / (one_minus * root);
    JointReference {
        angle,
        rate,
        accel_ref,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_reference_tip_gives_thirty_degrees() {
        let r = inverse_kinematics(0.2, 0.0, 0.0, 1.1, 0.0, 0.0, 1.0, 0.0);
        assert!((r.angle - std::f64::consts::FRAC_PI_6).abs() < 1e-15);
    }

    #[test]
    fn rate_is_the_time_derivative() {
        // along a path theta(t), x(t), X_T(t)
        let path = |t: f64| {
            (
                0.1 * t.sin(),
                0.1 * t.cos(),
                1.0 + 0.05 * t,
                1.05 + 0.1 * (2.0 * t).sin(),
            )
        };
        let d = |t: f64| (0.1 * t.cos(), -0.1 * t.sin(), 0.05, 0.2 * (2.0 * t).cos());
        let t = 0.4;
        let (th, x, _, xt) = path(t);
        let (thd, xd, _, xtd) = d(t);
        let _ = path(t).2;
        let r = inverse_kinematics(0.2, th, thd, xt, xtd, 0.0, x, xd);
        let h = 1e-6;
        let ang = |t: f64| {
            let (th, x, _, xt) = path(t);
            inverse_kinematics(0.2, th, 0.0, xt, 0.0, 0.0, x, 0.0).angle
        };
        assert!((r.rate - (ang(t + h) - ang(t - h)) / (2.0 * h)).abs() < 1e-7);
    }
}
