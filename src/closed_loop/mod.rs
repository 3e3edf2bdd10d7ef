//! The closed loop: a [`Plant`](crate::plant::Plant) and one [`Controller`] as ONE
//! right-hand side, generic over the scalar, shared by simulation, linearization and the
//! Lyapunov analysis.
//!
//! [`ClosedLoop::rhs`] lets the plant observe the state (kinematics and contact, computed
//! once), the controller compute its command and its own states' rates, and the plant's
//! right-hand side apply the command. With sampled-data control ([`ClosedLoop::control_rate`])
//! the command is computed at the sample instants ([`ClosedLoop::sample_command`]) and held
//! in between ([`ClosedLoop::rhs_held`]). The paper's controller is the [`Cascade`] (its stages in
//! `cascade/`). [`StateLayout`] gives the state's offsets and names (23 states for the
//! paper's model); the time-series columns are defined, name and value together, in
//! `columns.rs`.

pub mod cascade;
pub(crate) mod columns;
mod config;
mod controller;
mod envelope;
mod layout;
mod mpc;
mod rhs;
mod signals;
mod wrench;

pub use cascade::{
    Cascade, ClikSettings, ControllerOptions, DEFAULT_FORCE_INTEGRAL, FORCE_INTEGRAL_BLEED_TIME,
    ForceLawPrediction, FrictionFeedforward, ImpedanceMode, JointReferenceMode, REACH_TOLERANCE,
    References, SLIDING_FADE_SPEED, VehicleControl, tip_rule_gains,
};
pub use config::{ClosedLoop, ClosedLoopBuilder};
pub use controller::{Controller, RotorCommand};
pub use envelope::{
    DEFAULT_MAX_POSITION_ERROR, DEFAULT_MAX_TILT, Envelope, EnvelopeLimits, TILT_LIMIT,
};
pub use layout::{OptionalStates, StateLayout};
pub use mpc::{ControllerMemory, Feedback, Mpc, MpcConfig, MpcMemory, MpcStats};
pub use rhs::{ClosedLoopWorkspace, HeldCommand, SampleStep};
pub use signals::Signals;
pub use wrench::Wrench;
