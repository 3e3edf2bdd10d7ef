//! The continuous-time controlled system a shooting problem discretises, and the task-space
//! quantities its cost terms read. The plant implements both; the optimal-control solver
//! works on any implementation (the tests' small systems too), so it needs no higher layer.

use crate::error::Result;
use crate::scalar::Scalar;
use crate::spatial::Vec3;

/// Continuous-time controlled dynamics `ẋ = f(t, x, u)`, generic over the scalar so that the
/// same code gives values (`f64`) and exact derivatives (dual numbers).
///
/// The state is laid out as `x = (q, ν, z)`: the configuration `q = x[..nq]`, the velocities
/// `ν = x[nq..nq + nv]` and any further states `z = x[nq + nv..]` (for example a motor lag).
/// [`Self::rhs`] returns all of `ẋ`; [`Self::configuration_rate`] gives `q̇ = V(q) ν` for any
/// `ν`, which the semi-implicit Euler step needs at the updated velocity.
pub trait ControlledDynamics: Send + Sync {
    /// Scratch space of one evaluation in scalar `T`, so that evaluations allocate nothing.
    /// (The knots are evaluated in parallel only where it is `Send` for `f64` and the dual
    /// type.)
    type Workspace<T: Scalar>;
    /// Length of the state `x`.
    fn nx(&self) -> usize;
    /// Length of the control `u`.
    fn nu(&self) -> usize;
    /// Length of the configuration part `x[..nq]`.
    fn nq(&self) -> usize;
    /// Length of the velocity part `x[nq..nq + nv]`.
    fn nv(&self) -> usize;
    /// A fresh workspace for scalar `T`.
    fn workspace<T: Scalar>(&self) -> Self::Workspace<T>;
    /// Writes `ẋ = f(t, x, u)` into `dx` (length [`Self::nx`]).
    fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        u: &[T],
        dx: &mut [T],
        ws: &mut Self::Workspace<T>,
    ) -> Result<()>;
    /// Writes `q̇ = V(q) ν` for the velocities `nu` at configuration `q` into `qdot` (linear in
    /// `nu`); used by the semi-implicit Euler step with the updated velocities.
    fn configuration_rate<T: Scalar>(
        &self,
        q: &[T],
        nu: &[T],
        qdot: &mut [T],
        ws: &mut Self::Workspace<T>,
    );
    /// Writes `q ⊕ h ν`, the configuration `q` moved along the velocities `nu` for a time `h`
    /// on the configuration's manifold, into `qnext`; used by the Lie-group Euler step. The
    /// default is the flat step `q + h V(q) ν`; a floating base overrides it with the
    /// exponential of its body twist.
    fn integrate_configuration<T: Scalar>(
        &self,
        q: &[T],
        nu: &[T],
        h: f64,
        qnext: &mut [T],
        ws: &mut Self::Workspace<T>,
    ) {
        self.configuration_rate(q, nu, qnext, ws);
        for (qn, &qi) in qnext.iter_mut().zip(q) {
            *qn = qi + T::c(h) * *qn;
        }
    }
    /// `x ⊕ δ`: the state `x` moved by the tangent vector `dx` (of length [`Self::nx`]), the
    /// configuration on its manifold and the other states plainly. A solver working in the
    /// tangent space seeds its dual numbers through it. The default is `x + δ`.
    fn integrate_state<T: Scalar>(&self, x: &[f64], dx: &[T], out: &mut [T]) {
        for ((o, &xi), &d) in out.iter_mut().zip(x).zip(dx) {
            *o = d + xi;
        }
    }
    /// How many leading components of the state [`Self::integrate_state`] moves on a manifold:
    /// beyond them `x ⊕ δ = x + δ`, so a seed there needs no exponential. The default, the
    /// whole state, is right for any `integrate_state`; a dynamics that overrides it with a
    /// manifold part gives that part's length to save the exponential elsewhere.
    fn manifold_dims(&self) -> usize {
        self.nx()
    }
    /// `x₁ ⊖ x₀`: the tangent vector at `x0` that [`Self::integrate_state`] takes to `x1`.
    /// The default is `x₁ − x₀`.
    fn state_difference<T: Scalar>(&self, x0: &[f64], x1: &[T], out: &mut [T]) {
        for ((o, &a), &b) in out.iter_mut().zip(x0).zip(x1) {
            *o = b - a;
        }
    }
    /// Makes the knot's velocity increment `dv` (on entry the explicit `dt ν̇` at `(x, u)`,
    /// with `ws` holding that evaluation) implicit in the velocity dependence of the contact
    /// forces: a stiff damping (sticking friction) then shrinks the step's mode instead of
    /// overshooting it. The default (no contact) leaves `dv` explicit.
    fn implicit_contact_increment<T: Scalar>(
        &self,
        _x: &[T],
        _dt: f64,
        _dv: &mut [T],
        _ws: &mut Self::Workspace<T>,
    ) -> Result<()> {
        Ok(())
    }
    /// Lower and upper control bounds (each of length [`Self::nu`]; infinite where unbounded).
    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>);
    /// Where the dynamics has them in closed form at this point: `ẋ = f(t, x, u)` into
    /// `xdot` and its Jacobians `∂f/∂x` into `fx` (`nx × nx`) and `∂f/∂u` into `fu`
    /// (`nx × nu`), column-major, in the state's coordinates; returns whether it did. Where it
    /// returns `false` the caller differentiates [`Self::rhs`] by dual numbers, as the default
    /// (no closed form) asks.
    #[allow(clippy::too_many_arguments)]
    fn rhs_jacobian(
        &self,
        _t: f64,
        _x: &[f64],
        _u: &[f64],
        _xdot: &mut [f64],
        _fx: &mut [f64],
        _fu: &mut [f64],
        _ws: &mut Self::Workspace<f64>,
    ) -> Result<bool> {
        Ok(false)
    }
}

/// The task-space quantities at one state: what the tip, vehicle and contact cost terms read.
#[derive(Clone, Copy, Debug)]
pub struct TaskPoint<T: Scalar> {
    /// Vehicle (body origin) position, world (m).
    pub vehicle_position: Vec3<T>,
    /// End-effector (tip) position, world (m).
    pub tip: Vec3<T>,
    /// Tip velocity, world (m/s).
    pub tip_velocity: Vec3<T>,
    /// Normal contact force at the tip (N; 0 out of contact).
    pub normal_force: T,
}

/// A controlled system with an end effector: its task-space quantities at a state, generic
/// over the scalar so that cost terms on them have exact derivatives.
pub trait TaskSpace: ControlledDynamics {
    /// The vehicle position, tip position and velocity and the tip's normal contact force at
    /// the state `x`.
    fn task_point<T: Scalar>(&self, x: &[T], ws: &mut Self::Workspace<T>) -> Result<TaskPoint<T>>;
}
