//! Auxiliary signals of one right-hand-side evaluation (for output and checks).

use crate::vehicle::MAX_ROTORS;

/// The controller's and plant's internal signals at the last evaluated state, in f64
/// (the real parts when the right-hand side runs on dual numbers).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Signals {
    /// Position reference (world).
    pub position_ref: [f64; 3],
    /// Attitude reference (φ_r, θ_r, ψ_r).
    pub attitude_ref: [f64; 3],
    /// Produced U1 … U4 of paper eq. (4) (saturated): total thrust and the mixer differences
    /// (for layouts other than the paper's quad: thrust and the body torques).
    pub u: [f64; 4],
    /// Rotor speeds (rad/s).
    pub rotor_speeds: [f64; MAX_ROTORS],
    /// Number of rotors.
    pub n_rotors: usize,
    /// Joint reference a_d (first joint).
    pub joint_ref: f64,
    /// Tip reference x_r (world x from the position reference).
    pub tip_ref: f64,
    /// Desired tip x_d = x_r + c.
    pub tip_desired: f64,
    /// Actual tip (world x from the position reference).
    pub tip: f64,
    /// Actual tip world position.
    pub tip_world: [f64; 3],
    /// Measured contact force f ≥ 0.
    pub contact_force: f64,
    /// Wall penetration depth (negative: distance to the wall); NaN-free: −∞ never, 0 without wall.
    pub depth: f64,
    /// Controller joint torque T_a (first joint).
    pub joint_torque: f64,
    /// Coupling wrench (torque, force) the arm exerts on the vehicle as used by the
    /// compensation (zero when compensation is off).
    pub coupling: [f64; 6],
    /// Whether any rotor saturated.
    pub saturated: bool,
}
