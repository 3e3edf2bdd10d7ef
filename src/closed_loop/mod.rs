//! The closed loop: plant (multibody dynamics, rotors, wall) + controllers as ONE right-hand
//! side, generic over the scalar, shared by simulation, linearization and the Lyapunov
//! analysis.
//!
//! [`ClosedLoop::rhs`] is a pipeline of stages, each a short function testable alone:
//! kinematics, contact, references, impedance filter (`stages.rs`), joint references by
//! analytic inverse kinematics, closed-loop inverse kinematics or direct signals, joint loops
//! with their feed-forwards (`arm.rs`, `clik.rs`), force integral, position and attitude loops,
//! vehicle feed-forwards, allocation, plant and signals. [`StateLayout`] gives the state's
//! offsets and names (23 states for the paper's model); the time-series columns are defined,
//! name and value together, in `columns.rs`.

pub(crate) mod arm;
pub(crate) mod clik;
pub(crate) mod columns;
mod config;
mod envelope;
mod layout;
mod rhs;
mod signals;
pub(crate) mod stages;

pub use clik::{REACH_TOLERANCE, tip_rule_gains};
pub use config::{
    ClikSettings, ClosedLoop, ControllerOptions, DEFAULT_FORCE_INTEGRAL, ForceLawPrediction,
    ImpedanceMode, JointReferenceMode, References,
};
pub use envelope::{
    DEFAULT_MAX_POSITION_ERROR, DEFAULT_MAX_TILT, Envelope, EnvelopeLimits, TILT_LIMIT,
};
pub use layout::{OptionalStates, StateLayout};
pub use rhs::ClosedLoopWorkspace;
pub use signals::Signals;
