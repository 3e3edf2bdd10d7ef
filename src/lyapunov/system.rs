//! The dynamical-system interface the Lyapunov engine works on (SPEC §7).
//!
//! An engine needs two things from a system `x' = f(t, x)`: the right-hand side `f` and its
//! Jacobian `J = ∂f/∂x`. [`DynamicalSystem`] asks for exactly that. Most implementors do not
//! write the Jacobian by hand: they implement [`GenericRhs`] once, generic over
//! [`Scalar`], and wrap it in [`AdSystem`](super::AdSystem), which gets the Jacobian exactly by
//! forward-mode automatic differentiation of the same code.

use crate::scalar::Scalar;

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
}

/// A right-hand side written once, generic over the scalar type, so that the same code gives
/// values (`T = f64`) and exact derivatives (`T` = a dual number).
///
/// Time `t` is a plain `f64`: the Jacobian is taken with respect to the state only.
pub trait GenericRhs {
    /// Number of state variables `n`.
    fn dim(&self) -> usize;
    /// Names of the state variables (default `x0, x1, …`).
    fn state_names(&self) -> Vec<String> {
        (0..self.dim()).map(|i| format!("x{i}")).collect()
    }
    /// Evaluates `dx = f(t, x)` for any scalar type.
    fn eval<T: Scalar>(&self, t: f64, x: &[T], dx: &mut [T]) -> Result<(), String>;
}
