//! The interface between a controller and the plant in a closed loop.

use super::ClosedLoopWorkspace;
use crate::error::Result;
use crate::plant::{Observation, Plant};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::vehicle::MAX_ROTORS;

/// A controller of the plant: given the time, the closed-loop state (the plant's states and
/// the controller's own, at the offsets of the loop's layout) and what the plant's sensors
/// observe, it writes its own states' derivatives into `dx`, and leaves the joint torques it
/// commands in the joint entries of `ws.tau` and its rotor command in `ws.command` (written in
/// place: a command returned by value is copied at every evaluation).
pub trait Controller {
    /// The command `u = C(t, x_plant, x_ctrl, observation)` and the controller states' rates.
    fn command<T: Scalar>(
        &self,
        plant: &Plant,
        t: f64,
        x: &[T],
        obs: &Observation<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()>;
}

/// A controller's rotor command.
#[derive(Clone, Copy, Debug)]
pub enum RotorCommand<T: Scalar> {
    /// The body wrench (force, torque; vehicle axes) of thrusts the controller allocated
    /// within their bounds (no motor lag).
    Wrench(Vec3<T>, Vec3<T>),
    /// Thrusts within their bounds, one per rotor (N), which the motor lag follows.
    Thrusts([T; MAX_ROTORS]),
}
