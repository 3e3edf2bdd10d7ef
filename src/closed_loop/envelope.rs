//! The flight envelope of the closed loop: the region of states in which the vehicle counts
//! as under control. One definition serves the simulator (a run that leaves the envelope
//! has diverged) and the Lyapunov analysis (a run that leaves it has lost control,
//! and its exponents are averaged up to that time).
//!
//! The vehicle is out of the envelope when its roll |φ| or pitch |θ| exceeds
//! [`EnvelopeLimits::max_tilt`] (by default 1.45 rad: the thrust axis within 7° of
//! horizontal, and the ZYX Euler rates, close to their singularity at |θ| = 90°),
//! or when it is more than [`EnvelopeLimits::max_position_error`] (by default 100 m) from
//! its position reference. A scenario file sets both in its `[envelope]` table.

use super::ClosedLoop;
use crate::control::Signal;
use crate::error::{Error, Result};

/// Default largest roll or pitch angle (rad) inside the envelope.
pub const DEFAULT_MAX_TILT: f64 = 1.45;
/// Default largest distance (m) from the position reference inside the envelope.
pub const DEFAULT_MAX_POSITION_ERROR: f64 = 100.0;
/// Largest admissible [`EnvelopeLimits::max_tilt`] (rad): the bound the initial pitch obeys,
/// short of the Euler angles' singularity at π/2.
pub const TILT_LIMIT: f64 = 1.5;

/// Where the flight envelope ends (scenario file `[envelope]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnvelopeLimits {
    /// Largest roll or pitch angle |φ|, |θ| (rad), in (0, 1.5].
    pub max_tilt: f64,
    /// Largest distance from the position reference (m), positive.
    pub max_position_error: f64,
}

impl Default for EnvelopeLimits {
    fn default() -> Self {
        Self {
            max_tilt: DEFAULT_MAX_TILT,
            max_position_error: DEFAULT_MAX_POSITION_ERROR,
        }
    }
}

impl EnvelopeLimits {
    /// Checks the limits; errors name the field (`envelope.max_tilt`, …).
    pub fn validate(&self) -> Result<()> {
        if !(self.max_tilt > 0.0 && self.max_tilt <= TILT_LIMIT) {
            return Err(Error::input(
                "envelope.max_tilt",
                format!(
                    "must be in (0, {TILT_LIMIT}] rad (got {}); the Euler angles are singular at ±π/2",
                    self.max_tilt
                ),
            ));
        }
        if !(self.max_position_error.is_finite() && self.max_position_error > 0.0) {
            return Err(Error::input(
                "envelope.max_position_error",
                format!("must be positive (got {})", self.max_position_error),
            ));
        }
        Ok(())
    }
}

/// The envelope test of one closed loop (its limits and a copy of its position reference,
/// so it can be used while the closed loop itself is borrowed by an integrator).
#[derive(Clone, Debug)]
pub struct Envelope {
    limits: EnvelopeLimits,
    position: [Signal; 3],
}

impl Envelope {
    /// The envelope of `sys`, with its [`ClosedLoop::envelope_limits`].
    pub fn of(sys: &ClosedLoop) -> Self {
        Envelope {
            limits: sys.envelope_limits,
            position: sys.controller().references().position.clone(),
        }
    }

    /// Why the closed-loop (or plant) state `y` at time `t` lies outside the envelope, or
    /// `None` if it lies inside.
    pub fn violation(&self, t: f64, y: &[f64]) -> Option<String> {
        let EnvelopeLimits {
            max_tilt,
            max_position_error,
        } = self.limits;
        let e = (0..3)
            .map(|k| (self.position[k].eval(t)[0] - y[3 + k]).powi(2))
            .sum::<f64>()
            .sqrt();
        if e > max_position_error {
            Some(format!(
                "position error {e:.3e} m exceeds {max_position_error} m"
            ))
        } else if y[0].abs() > max_tilt || y[1].abs() > max_tilt {
            Some(format!("tilt beyond {max_tilt} rad"))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_checked_by_field() {
        assert!(EnvelopeLimits::default().validate().is_ok());
        for (limits, field) in [
            (
                EnvelopeLimits {
                    max_tilt: 1.6,
                    ..Default::default()
                },
                "envelope.max_tilt",
            ),
            (
                EnvelopeLimits {
                    max_tilt: f64::NAN,
                    ..Default::default()
                },
                "envelope.max_tilt",
            ),
            (
                EnvelopeLimits {
                    max_position_error: 0.0,
                    ..Default::default()
                },
                "envelope.max_position_error",
            ),
        ] {
            let msg = limits.validate().unwrap_err().to_string();
            assert!(msg.contains(field), "{msg}");
        }
    }
}
