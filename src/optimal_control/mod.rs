//! Optimal control over the exact dynamics: shooting problems and the Box-FDDP solver.
//!
//! The structure follows Crocoddyl (Mastalli et al., "Crocoddyl: An Efficient and Versatile
//! Framework for Multi-Contact Optimal Control", ICRA 2020):
//!
//! * [`ControlledDynamics`] — the continuous system `ẋ = f(t, x, u)`, generic over the
//!   scalar, with control bounds;
//! * [`Integrator`] — its discretisation over a knot (semi-implicit Euler or RK4);
//! * [`Residual`], [`CostTerm`], [`CostModel`] — costs as weighted sums of squared residuals;
//!   [`TaskResidual`] on the tip, the vehicle and the contact force of a [`TaskSpace`];
//! * [`ActionModel`] / [`ActionData`] — one knot, immutable, and what `calc` / `calc_diff`
//!   fill in (next state, cost and their exact derivatives from dual numbers);
//! * [`ShootingProblem`] — the initial state and the knots;
//! * [`BoxFddp`] — the solver: feasibility-driven DDP with control bounds through the
//!   box-QP [`BoxQp`], returning the trajectory, the feedback gains and the history.
//!
//! Every derivative is exact: the discrete step and the residuals are evaluated once on
//! vector dual numbers ([`DUAL_WIDTH`] directions per pass); there are no finite differences.

mod action;
mod box_qp;
mod cost;
mod dense;
mod fddp;
mod integrator;
mod problem;
mod residual;
mod spec;
mod task_residual;

pub use crate::dynamics::{ControlledDynamics, TaskPoint, TaskSpace};
pub use action::{ActionData, ActionModel};
pub use box_qp::{BoxQp, NotPositiveDefinite};
pub use cost::{CostModel, CostTerm};
pub use fddp::{BoxFddp, FddpOptions, Iteration, SolveReport, StopReason};
pub use integrator::Integrator;
pub use problem::{ProblemData, ShootingProblem};
pub use residual::{AccelerationResidual, ControlResidual, Point, Residual, StateResidual};
pub use spec::{CostSpec, MpcSpec, OptimalControlSpec, ReferenceSpec, TargetDefaults, ValuesSpec};
pub use task_residual::{Target, TargetFn, TaskQuantity, TaskResidual};

/// Directions per dual pass of [`ActionModel::calc_diff`].
pub const DUAL_WIDTH: usize = 8;

/// The vector dual number of the derivative passes.
pub(crate) type Dual = num_dual::DualSVec64<DUAL_WIDTH>;

/// The dynamics' workspace in scalar `T`.
pub(crate) type ResidualWorkspace<D, T> = <D as ControlledDynamics>::Workspace<T>;
