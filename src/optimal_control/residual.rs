//! Residuals `r(t, x, u, ẋ)` of the cost terms, generic over the scalar so that their
//! Jacobians (and so the Gauss–Newton cost derivatives) come exactly from dual numbers.
//!
//! A cost term is `½ Σᵢ wᵢ rᵢ²` of one residual; [`super::cost`] weights and sums them. The
//! built-in residuals are [`StateResidual`], [`ControlResidual`] and
//! [`AccelerationResidual`]; any other (tip position, contact force, …) implements
//! [`Residual`] for its dynamics type.

use super::{Dual, ResidualWorkspace, TargetFn};
use crate::dynamics::{ControlledDynamics, TaskPoint, TaskSpace};
use crate::error::{Error, Result};
use crate::scalar::Scalar;
use std::cell::OnceCell;

/// The point at which a residual is evaluated.
pub struct Point<'a, T: Scalar> {
    /// Time of the knot.
    pub t: f64,
    /// The state.
    pub x: &'a [T],
    /// The control, `None` at the terminal knot.
    pub u: Option<&'a [T]>,
    /// `ẋ = f(t, x, u)`, `None` at the terminal knot.
    pub xdot: Option<&'a [T]>,
    /// The task-space quantities at `x`, computed by the first residual that reads them
    /// ([`Self::task_point`]) and shared by the others, so that the kinematics run once.
    pub task: &'a OnceCell<TaskPoint<T>>,
}

impl<T: Scalar> Point<'_, T> {
    /// The task-space quantities at `x`: those of an earlier residual at this point, or
    /// `dynamics.task_point(x)` kept for the later ones.
    pub fn task_point<D: TaskSpace>(
        &self,
        dynamics: &D,
        ws: &mut D::Workspace<T>,
    ) -> Result<TaskPoint<T>> {
        if let Some(tp) = self.task.get() {
            return Ok(*tp);
        }
        let tp = dynamics.task_point(self.x, ws)?;
        Ok(*self.task.get_or_init(|| tp))
    }
}

/// A residual vector of fixed length over a dynamics type `D`.
pub trait Residual<D: ControlledDynamics>: Send + Sync {
    /// Length of the residual.
    fn dim(&self) -> usize;
    /// Name of the term in reports (`"state"`, `"tip_position"`, …).
    fn name(&self) -> &str;
    /// Whether the residual reads `u` or `ẋ`; such a residual has no terminal weight.
    fn uses_control(&self) -> bool;
    /// Writes the residual at `p` into `r` (length [`Self::dim`]). `ws` is scratch of the
    /// dynamics' type whose content on entry is unspecified.
    fn eval<T: Scalar>(
        &self,
        dynamics: &D,
        p: &Point<'_, T>,
        r: &mut [T],
        ws: &mut D::Workspace<T>,
    ) -> Result<()>;
}

/// The residual behind a trait object: [`Residual::eval`] monomorphised for the two scalars
/// the action models use.
pub(crate) trait ErasedResidual<D: ControlledDynamics>: Send + Sync {
    fn dim(&self) -> usize;
    fn name(&self) -> &str;
    fn uses_control(&self) -> bool;
    fn eval_f64(
        &self,
        d: &D,
        p: &Point<'_, f64>,
        r: &mut [f64],
        ws: &mut ResidualWorkspace<D, f64>,
    ) -> Result<()>;
    fn eval_dual(
        &self,
        d: &D,
        p: &Point<'_, Dual>,
        r: &mut [Dual],
        ws: &mut ResidualWorkspace<D, Dual>,
    ) -> Result<()>;
}

impl<D: ControlledDynamics, R: Residual<D>> ErasedResidual<D> for R {
    fn dim(&self) -> usize {
        Residual::dim(self)
    }
    fn name(&self) -> &str {
        Residual::name(self)
    }
    fn uses_control(&self) -> bool {
        Residual::uses_control(self)
    }
    fn eval_f64(
        &self,
        d: &D,
        p: &Point<'_, f64>,
        r: &mut [f64],
        ws: &mut ResidualWorkspace<D, f64>,
    ) -> Result<()> {
        self.eval(d, p, r, ws)
    }
    fn eval_dual(
        &self,
        d: &D,
        p: &Point<'_, Dual>,
        r: &mut [Dual],
        ws: &mut ResidualWorkspace<D, Dual>,
    ) -> Result<()> {
        self.eval(d, p, r, ws)
    }
}

pub(crate) fn check_len(field: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::input(
            field,
            format!("expected {n} values, got {}", v.len()),
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(Error::input(field, format!("must be finite, got {x}")));
    }
    Ok(())
}

/// `x − x_ref`: all state components, the reference fixed or moving with the knot's time.
#[derive(Clone)]
pub struct StateResidual {
    reference: Vec<f64>,
    /// Writes the reference at the knot's time over `reference` (a joint reference followed
    /// along a receding horizon); `None`: `reference` at every knot.
    moving: Option<TargetFn>,
}

impl std::fmt::Debug for StateResidual {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StateResidual")
            .field("reference", &self.reference)
            .field("moving", &self.moving.is_some())
            .finish()
    }
}

/// Most states whose moving reference is written on the stack.
const STACK_STATES: usize = 64;

impl StateResidual {
    /// The residual against `reference` (length `nx`).
    pub fn new<D: ControlledDynamics>(dynamics: &D, reference: Vec<f64>) -> Result<Self> {
        check_len("state.reference", &reference, dynamics.nx())?;
        Ok(StateResidual {
            reference,
            moving: None,
        })
    }

    /// The residual against the reference that `moving(t, r)` writes at the knot's time `t`
    /// into `r`, which holds `base` (length `nx`) on entry.
    pub fn moving<D: ControlledDynamics>(
        dynamics: &D,
        base: Vec<f64>,
        moving: TargetFn,
    ) -> Result<Self> {
        let mut r = Self::new(dynamics, base)?;
        r.moving = Some(moving);
        Ok(r)
    }
}

impl<D: ControlledDynamics> Residual<D> for StateResidual {
    fn dim(&self) -> usize {
        self.reference.len()
    }
    fn name(&self) -> &str {
        "state"
    }
    fn uses_control(&self) -> bool {
        false
    }
    fn eval<T: Scalar>(
        &self,
        _: &D,
        p: &Point<'_, T>,
        r: &mut [T],
        _: &mut D::Workspace<T>,
    ) -> Result<()> {
        let Some(moving) = &self.moving else {
            for ((ri, &xi), &x_ref) in r.iter_mut().zip(p.x).zip(&self.reference) {
                *ri = xi - T::c(x_ref);
            }
            return Ok(());
        };
        let n = self.reference.len();
        let (mut stack, mut heap) = ([0.0; STACK_STATES], Vec::new());
        let at: &mut [f64] = if n <= STACK_STATES {
            &mut stack[..n]
        } else {
            heap.resize(n, 0.0);
            &mut heap
        };
        at.copy_from_slice(&self.reference);
        moving(p.t, at);
        for ((ri, &xi), &x_ref) in r.iter_mut().zip(p.x).zip(at.iter()) {
            *ri = xi - T::c(x_ref);
        }
        Ok(())
    }
}

/// `u − u_ref`: all control components.
#[derive(Debug, Clone)]
pub struct ControlResidual {
    reference: Vec<f64>,
}

impl ControlResidual {
    /// The residual against `reference` (length `nu`).
    pub fn new<D: ControlledDynamics>(dynamics: &D, reference: Vec<f64>) -> Result<Self> {
        check_len("control.reference", &reference, dynamics.nu())?;
        Ok(ControlResidual { reference })
    }
}

impl<D: ControlledDynamics> Residual<D> for ControlResidual {
    fn dim(&self) -> usize {
        self.reference.len()
    }
    fn name(&self) -> &str {
        "control"
    }
    fn uses_control(&self) -> bool {
        true
    }
    fn eval<T: Scalar>(
        &self,
        _: &D,
        p: &Point<'_, T>,
        r: &mut [T],
        _: &mut D::Workspace<T>,
    ) -> Result<()> {
        let u =
            p.u.ok_or_else(|| Error::input("control", "no control at this knot"))?;
        for ((ri, &ui), &u_ref) in r.iter_mut().zip(u).zip(&self.reference) {
            *ri = ui - T::c(u_ref);
        }
        Ok(())
    }
}

/// `ν̇`: the generalized acceleration, all `nv` components of `ẋ[nq..nq + nv]`.
#[derive(Debug, Clone)]
pub struct AccelerationResidual {
    nq: usize,
    nv: usize,
}

impl AccelerationResidual {
    /// The acceleration residual of `dynamics`.
    pub fn new<D: ControlledDynamics>(dynamics: &D) -> Self {
        AccelerationResidual {
            nq: dynamics.nq(),
            nv: dynamics.nv(),
        }
    }
}

impl<D: ControlledDynamics> Residual<D> for AccelerationResidual {
    fn dim(&self) -> usize {
        self.nv
    }
    fn name(&self) -> &str {
        "acceleration"
    }
    fn uses_control(&self) -> bool {
        true
    }
    fn eval<T: Scalar>(
        &self,
        _: &D,
        p: &Point<'_, T>,
        r: &mut [T],
        _: &mut D::Workspace<T>,
    ) -> Result<()> {
        let xdot = p
            .xdot
            .ok_or_else(|| Error::input("acceleration", "no dynamics at this knot"))?;
        r.copy_from_slice(&xdot[self.nq..self.nq + self.nv]);
        Ok(())
    }
}
