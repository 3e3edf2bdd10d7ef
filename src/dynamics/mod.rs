//! Rigid-body dynamics of the floating-base tree, each algorithm a plain function over the
//! immutable [`Model`](crate::model::Model) and a preallocated [`Workspace`].
//!
//! Conventions: configuration `q = [φ, θ, ψ, x, y, z, a…]`, generalized velocity
//! (quasi-velocity) `ν = [p, q, r, u, v, w, b…]` with body-frame angular and linear velocity of
//! the vehicle, generalized force `τ = [torque about body x, y, z; force along body x, y, z;
//! joint torques]`. The equations of motion are paper eq. (5) in robotics form:
//! `q̇ = V(q) ν`, `M(q) ν̇ + h(q, ν) = τ`.
//!
//! | function | computes |
//! |---|---|
//! | [`rnea`] | inverse dynamics τ(q, ν, ν̇) (recursive Newton–Euler) |
//! | [`rnea_derivatives`] | its first derivatives ∂τ/∂q, ∂τ/∂ν at fixed ν̇ |
//! | [`crba`] | mass matrix M(q) (composite rigid body) |
//! | [`aba`] | forward dynamics ν̇ (articulated body, floating base) |
//! | [`forward_dynamics`] | forward dynamics by the faster method for small trees |
//! | [`kinematic_matrix`], [`euler_rate_matrix`] | V(q) for ZYX Euler angles |
//! | [`state_derivative`] | Ẋ = f(X, τ) of paper eqs. (7)–(9) |
//! | [`frame_position`], [`frame_velocity`], [`frame_jacobian`] | tip kinematics |
//! | [`ControlledDynamics`], [`TaskSpace`] | the interface of a controlled system to optimal control |
//! | [`coupling_wrench`] | the arm's wrench on the vehicle (paper eqs. 11–16) |
//! | [`add_arm_point_force`], [`add_gravity_torque`] | a point force as a generalized force, `J_linᵀ F` (eq. 19); the arm's gravity torque |

mod aba;
mod cholesky;
mod controlled;
mod coupling;
mod crba;
mod euler;
mod first_order;
mod forward;
mod frames;
mod jacobian;
mod kinematics;
mod mass_factor;
mod point_force;
mod report;
mod rnea;
mod rnea_derivatives;
mod workspace;

pub use aba::aba;
pub use cholesky::{cholesky_factor, cholesky_solve, cholesky_solve_by};
pub use controlled::{ControlledDynamics, TaskPoint, TaskSpace};
pub use coupling::{coupling_wrench, coupling_wrench_after_kinematics};
pub use crba::crba;
pub use euler::{euler_rate_matrix, kinematic_matrix};
pub(crate) use forward::{ABA_THRESHOLD, crba_solve};
pub use forward::{
    forward_dynamics, forward_dynamics_crba, nonlinear_effects, state_derivative,
    state_derivative_after_kinematics, state_derivative_with_rates,
};
pub use frames::{
    body_origin_in_base, body_rotation_to_base, frame_in_base, frame_jacobian, frame_position,
    frame_velocity, vehicle_rotation,
};
pub use jacobian::{StateJacobian, state_jacobian_fd};
pub use kinematics::{joint_transforms, velocities};
pub use point_force::{
    add_arm_point_force, add_body_point_force, add_gravity_torque, add_tip_force,
};
pub use report::{DynamicsInput, DynamicsReport, dynamics_report};
pub use rnea::rnea;
pub use rnea_derivatives::{RneaTangents, rnea_at, rnea_derivatives};
pub use workspace::Workspace;
