//! # muav — manipulating unmanned aerial vehicles
//!
//! Modelling, control, simulation and Lyapunov stability analysis of a multirotor carrying a
//! robot arm that touches its environment, after *Dynamic Stability and Control of a
//! Manipulating Unmanned Aerial Vehicle* (Y. Liu, X. Huang, Y. Zhang, Y. Zhou, International
//! Journal of Aerospace Engineering, 2018, article 3481328, doi:10.1155/2018/3481328), with
//! the paper's slips mended as `docs/paper-notes.md` describes.
//!
//! The modules follow the paper's architecture, each depending only on those above it:
//!
//! | layer | module | holds |
//! |---|---|---|
//! | algebra | [`scalar`], [`spatial`] | the scalar trait (f64 or dual numbers), Featherstone spatial algebra |
//! | model | [`model`] | the immutable rigid-body tree on a floating base, rotors, model files |
//! | dynamics | [`dynamics`] | RNEA, CRBA, ABA, kinematic matrix V(q), frame kinematics, coupling wrench |
//! | plant parts | [`vehicle`], [`environment`] | rotors and mixer; wall contact |
//! | plant | [`plant`] | model + actuators + environment: the one plant right-hand side |
//! | control | [`control`] | position/attitude loops, joint loop with IK, impedance and force control |
//! | closed loop | [`closed_loop`] | the one right-hand side every analysis shares |
//! | integration | [`ode`] | Dormand–Prince 5(4) with dense output and events |
//! | Lyapunov engine | [`lyapunov`] | spectra, covariant vectors, reference systems, equation files of any ODE system |
//! | output | [`output`] | CSV, JSON, figures and HTML reports |
//! | scenarios | [`scenario`] | the paper's scenarios, scenario files, the simulation driver |
//! | vehicle analyses | [`analysis`] | closed-loop and plant spectra, stability maps and their shards, linearization |
//! | tasks | [`task`] | the wall-contact task stepped as an environment (the Gymnasium environments' physics) |
//! | tooling | [`error`], [`cancel`] | the error type (input vs. divergence); cancelling long runs |
#![warn(missing_docs)]

pub mod analysis;
pub mod cancel;
pub mod closed_loop;
pub mod control;
pub mod dynamics;
pub mod environment;
pub mod error;
pub mod lyapunov;
pub mod model;
pub mod ode;
pub mod optimal_control;
pub mod output;
pub mod plant;
pub mod scalar;
pub mod scenario;
pub mod spatial;
pub mod task;
#[cfg(test)]
mod test_rng;
pub mod vehicle;

/// The example of docs/library.md, run as a doc test so that the page keeps compiling.
#[cfg(doctest)]
#[doc = include_str!("../docs/library.md")]
pub struct LibraryPage;
