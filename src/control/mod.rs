//! The controllers, as in the paper's Simulink model: continuous-time control laws
//! written as plain functions generic over the scalar, so the closed loop that combines them
//! can be differentiated exactly.
//!
//! | file | law |
//! |---|---|
//! | [`gains`] | PID and impedance gains with the paper's defaults; per-joint gains |
//! | [`signal`] | reference signals (constant, quintic ramp, sine) with two derivatives |
//! | [`position`] | outer position loop and reference attitude, paper eq. (24) mended |
//! | [`attitude`] | inner attitude loop with gyroscopic feed-forward |
//! | [`joint`] | joint PID, paper eq. (22), and the analytic inverse kinematics of the paper's arm |
//! | [`impedance`] | position-based impedance filter, paper eqs. (17)–(21) and (25) |

pub mod attitude;
pub mod gains;
pub mod impedance;
pub mod joint;
pub mod position;
pub mod signal;

pub use gains::{GainRule, Gains, ImpedanceGains, JointGains, JointPids, Pid};
pub use signal::Signal;

use crate::scalar::Scalar;

/// Clamps `x` to `[lo, hi]` by its real part; a clamped value is a constant (zero derivative).
#[inline(always)]
pub fn clamp<T: Scalar>(x: T, lo: f64, hi: f64) -> T {
    if x.val() < lo {
        T::c(lo)
    } else if x.val() > hi {
        T::c(hi)
    } else {
        x
    }
}
