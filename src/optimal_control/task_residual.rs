//! Residuals of the task space: tip position and velocity, vehicle position and the tip's
//! normal contact force, over any dynamics that reports its [`TaskPoint`] (the plant does).
//! Each evaluates the task point at the knot's state, so their Jacobians come exactly from the
//! same dual-number pass as the dynamics'.

use super::residual::{Point, Residual, check_len};
use crate::dynamics::{TaskPoint, TaskSpace};
use crate::error::Result;
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use std::sync::Arc;

/// A target that moves with time: writes the target at the knot's time `t` (s) into its
/// second argument (3 values, or 1 for the contact force).
pub type TargetFn = Arc<dyn Fn(f64, &mut [f64]) + Send + Sync>;

/// The target of a [`TaskResidual`]: fixed, or a function of the knot's time (a reference
/// signal evaluated along a receding horizon).
#[derive(Clone)]
pub enum Target {
    /// The same values at every knot.
    Fixed(Vec<f64>),
    /// The values at the knot's time.
    Moving(TargetFn),
}

impl std::fmt::Debug for Target {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Target::Fixed(v) => f.debug_tuple("Fixed").field(v).finish(),
            Target::Moving(_) => f.write_str("Moving"),
        }
    }
}

/// Which task-space quantity a [`TaskResidual`] compares with its target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TaskQuantity {
    /// Tip position (world, m): `tip − target`.
    TipPosition,
    /// Tip velocity (world, m/s): `ṗ_tip − target`.
    TipVelocity,
    /// Vehicle position (world, m): `p − p_ref`.
    VehiclePosition,
    /// Normal contact force at the tip (N): `f − F_d`.
    ContactForce,
}

impl TaskQuantity {
    /// The name of the cost term (`"tip_position"`, `"tip_velocity"`, `"vehicle_position"`,
    /// `"contact_force"`).
    pub fn name(&self) -> &'static str {
        match self {
            TaskQuantity::TipPosition => "tip_position",
            TaskQuantity::TipVelocity => "tip_velocity",
            TaskQuantity::VehiclePosition => "vehicle_position",
            TaskQuantity::ContactForce => "contact_force",
        }
    }
    /// Number of components (3, or 1 for the normal force).
    pub fn dim(&self) -> usize {
        match self {
            TaskQuantity::ContactForce => 1,
            _ => 3,
        }
    }
    fn of<T: Scalar>(&self, p: &TaskPoint<T>) -> Vec3<T> {
        match self {
            TaskQuantity::TipPosition => p.tip,
            TaskQuantity::TipVelocity => p.tip_velocity,
            TaskQuantity::VehiclePosition => p.vehicle_position,
            TaskQuantity::ContactForce => Vec3::new(p.normal_force, T::zero(), T::zero()),
        }
    }
}

/// A task-space quantity minus its target.
#[derive(Debug, Clone)]
pub struct TaskResidual {
    quantity: TaskQuantity,
    target: Target,
}

impl TaskResidual {
    /// The residual of `quantity` against `target` (3 values, or 1 for the contact force);
    /// errors name `<kind>.target`.
    pub fn new(quantity: TaskQuantity, target: Vec<f64>) -> Result<Self> {
        check_len(
            &format!("{}.target", quantity.name()),
            &target,
            quantity.dim(),
        )?;
        Ok(TaskResidual {
            quantity,
            target: Target::Fixed(target),
        })
    }
    /// The residual of `quantity` against a target that moves with the knot's time.
    pub fn moving(quantity: TaskQuantity, target: TargetFn) -> Self {
        TaskResidual {
            quantity,
            target: Target::Moving(target),
        }
    }
    /// The quantity.
    pub fn quantity(&self) -> TaskQuantity {
        self.quantity
    }
}

impl<D: TaskSpace> Residual<D> for TaskResidual {
    fn dim(&self) -> usize {
        self.quantity.dim()
    }
    fn name(&self) -> &str {
        self.quantity.name()
    }
    fn uses_control(&self) -> bool {
        false
    }
    fn eval<T: Scalar>(
        &self,
        dynamics: &D,
        p: &Point<'_, T>,
        r: &mut [T],
        ws: &mut D::Workspace<T>,
    ) -> Result<()> {
        let value = self.quantity.of(&p.task_point(dynamics, ws)?);
        let mut moving = [0.0; 3];
        let target = match &self.target {
            Target::Fixed(v) => &v[..],
            Target::Moving(f) => {
                let m = &mut moving[..self.quantity.dim()];
                f(p.t, m);
                &m[..]
            }
        };
        for (k, (ri, &target)) in r.iter_mut().zip(target).enumerate() {
            *ri = value[k] - T::c(target);
        }
        Ok(())
    }
}
