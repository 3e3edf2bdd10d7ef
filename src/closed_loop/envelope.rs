//! The flight envelope of the closed loop: the region of states in which the vehicle counts
//! as under control. One definition serves the simulator (a run that leaves the envelope
//! has diverged, SPEC §8) and the Lyapunov analysis (a run that leaves it has lost control,
//! and its exponents are averaged up to that time).
//!
//! The vehicle is out of the envelope when its roll |φ| or pitch |θ| exceeds
//! [`MAX_TILT`] (the thrust axis within 7° of horizontal, and the ZYX Euler rates, SPEC §1,
//! close to their singularity at |θ| = 90°), or when it is more than
//! [`MAX_POSITION_ERROR`] from its position reference.

use super::ClosedLoop;
use crate::control::Signal;

/// Largest roll or pitch angle (rad) inside the envelope.
pub const MAX_TILT: f64 = 1.45;
/// Largest distance (m) from the position reference inside the envelope.
pub const MAX_POSITION_ERROR: f64 = 100.0;

/// The envelope test of one closed loop (a copy of its position reference, so it can be
/// used while the closed loop itself is borrowed by an integrator).
#[derive(Clone, Copy, Debug)]
pub struct Envelope {
    position: [Signal; 3],
}

impl Envelope {
    /// The envelope of `sys`.
    pub fn of(sys: &ClosedLoop) -> Self {
        Envelope {
            position: sys.references.position,
        }
    }

    /// Why the closed-loop (or plant) state `y` at time `t` lies outside the envelope, or
    /// `None` if it lies inside.
    pub fn violation(&self, t: f64, y: &[f64]) -> Option<String> {
        let e = (0..3)
            .map(|k| (self.position[k].eval(t)[0] - y[3 + k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if e > MAX_POSITION_ERROR {
            Some(format!(
                "position error {e:.3e} m exceeds {MAX_POSITION_ERROR} m"
            ))
        } else if y[0].abs() > MAX_TILT || y[1].abs() > MAX_TILT {
            Some(format!("tilt beyond {MAX_TILT} rad"))
        } else {
            None
        }
    }
}
