//! The dynamical-system interface the Lyapunov engine works on.
//!
//! An engine needs two things from a system `x' = f(t, x)`: the right-hand side `f` and its
//! Jacobian `J = ∂f/∂x`. [`DynamicalSystem`] asks for exactly that. Most implementors do not
//! write the Jacobian by hand: they implement [`GenericRhs`] once, generic over
//! [`Scalar`], and wrap it in [`AdSystem`](super::AdSystem), which gets the Jacobian exactly by
//! forward-mode automatic differentiation of the same code.

use crate::scalar::Scalar;

/// A test of whether the state at time `t` lies outside the region in which the system
/// counts as under control (for a vehicle, its flight envelope): `Some(reason)` outside,
/// `None` inside. It
/// holds its own copy of what it needs, so it can run while the system is being integrated.
pub type EnvelopeTest = Box<dyn Fn(f64, &[f64]) -> Option<String>>;

/// A system of ordinary differential equations `x' = f(t, x)` with its Jacobian.
pub trait DynamicalSystem {
    /// Number of state variables `n`.
    fn dim(&self) -> usize;
    /// Names of the state variables, in state order (length `n`).
    fn state_names(&self) -> Vec<String>;
    /// Evaluates `dx = f(t, x)`.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), String>;
    /// Evaluates the Jacobian `jac[i*n + j] = ∂f_i/∂x_j` (row-major `n × n`).
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<(), String>;
    /// Evaluates `f` and `J` together. The default calls [`rhs`](Self::rhs) then
    /// [`jacobian`](Self::jacobian); implementations that get `f` as a by-product of the
    /// Jacobian (automatic differentiation does) override it to save one evaluation.
    fn rhs_and_jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        dx: &mut [f64],
        jac: &mut [f64],
    ) -> Result<(), String> {
        self.rhs(t, x, dx)?;
        self.jacobian(t, x, jac)
    }
    /// Largest number `k` of tangent vectors for which [`rhs_and_tangent`](Self::rhs_and_tangent)
    /// computes `J·Y` directly, without forming `J` (default 0: never).
    fn tangent_directions(&self) -> usize {
        0
    }
    /// Evaluates `f` and the directional derivatives `dy = J·y` for the `k` column-major
    /// tangent vectors `y` (`n × k`), for `k ≤` [`tangent_directions`](Self::tangent_directions).
    /// The default reports that it is unsupported.
    fn rhs_and_tangent(
        &mut self,
        _t: f64,
        _x: &[f64],
        _y: &[f64],
        _k: usize,
        _dx: &mut [f64],
        _dy: &mut [f64],
    ) -> Result<(), String> {
        Err("this system has no direct tangent products".into())
    }
    /// The system's envelope test, if it has one (default: none, every state counts).
    /// The engine ends a run whose state leaves it ([`LyapunovOptions::stop_at_envelope`](super::LyapunovOptions::stop_at_envelope)).
    fn envelope(&self) -> Option<EnvelopeTest> {
        None
    }
}

/// A right-hand side written once, generic over the scalar type, so that the same code gives
/// values (`T = f64`) and exact derivatives (`T` = a dual number).
///
/// Time `t` is a plain `f64`: the Jacobian is taken with respect to the state only.
///
/// A system that needs scratch buffers per evaluation (the closed loop's dynamics workspace)
/// names them in [`Workspace`](Self::Workspace): [`AdSystem`](super::AdSystem) creates one
/// per scalar type it uses, once, and passes it to every [`eval`](Self::eval), so the
/// evaluations allocate nothing. Systems without scratch space use `()`:
///
/// ```
/// use muav::lyapunov::GenericRhs;
/// use muav::scalar::Scalar;
/// /// x' = -k x
/// struct Decay(f64);
/// impl GenericRhs for Decay {
///     type Workspace<T: Scalar> = ();
///     fn workspace<T: Scalar>(&self) {}
///     fn dim(&self) -> usize { 1 }
///     fn eval<T: Scalar>(&self, _t: f64, x: &[T], dx: &mut [T], _ws: &mut ()) -> Result<(), String> {
///         dx[0] = -x[0] * self.0;
///         Ok(())
///     }
/// }
/// let mut dx = [0.0];
/// Decay(2.0).eval(0.0, &[3.0], &mut dx, &mut ()).unwrap();
/// assert_eq!(dx, [-6.0]);
/// ```
pub trait GenericRhs {
    /// Scratch space of one evaluation with scalar type `T`.
    type Workspace<T: Scalar>;
    /// A fresh workspace for scalar type `T`.
    fn workspace<T: Scalar>(&self) -> Self::Workspace<T>;
    /// Number of state variables `n`.
    fn dim(&self) -> usize;
    /// Names of the state variables (default `x0, x1, …`).
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }
    /// Evaluates `dx = f(t, x)` for any scalar type, using the scratch space `ws`.
    fn eval<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut Self::Workspace<T>,
    ) -> Result<(), String>;
    /// The system's envelope test, if it has one (see [`DynamicalSystem::envelope`]).
    fn envelope(&self) -> Option<EnvelopeTest> {
        None
    }
}
