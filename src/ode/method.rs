//! What the shared step loop of [`Integrator`](super::Integrator) needs from a
//! Runge–Kutta pair: its stages, error estimate, controller exponent, step completion and
//! dense output. Implemented by DOPRI5's [`Stages`](super::stages::Stages) and DOP853's
//! stages. It is public so that code can be generic over [`Integrator<M>`](super::Integrator)
//! (`M: Method`), but sealed: its methods take crate-internal types, so it cannot be
//! implemented outside the crate.

use super::dense::Dense;
use super::error::OdeError;
use super::rhs::Rhs;
use super::stats::Stats;

/// A Dormand–Prince-type pair with FSAL: `k1 = f(t, y)` is in place at the start of each
/// step, and an accepted step ends with `f(t_new, y1)` evaluated, which becomes the next
/// `k1` in [`Method::advance`].
pub trait Method: Clone + std::fmt::Debug {
    /// Order `q` of the propagated solution as used by `hinit` (`h^q ||f''|| = 0.01`).
    const HINIT_ORDER: f64;
    /// Most dense-output coefficients the method produces (5: `contd5`, 8: `contd8`).
    const DENSE_TERMS: usize;

    /// Storage for dimension `dim`.
    fn new(dim: usize) -> Self;

    /// Exponent `expo1` of the step-size controller for the stabilisation exponent `beta`.
    fn controller_exponent(beta: f64) -> f64;

    /// `k1 = f(t, y)` at the current point (written by the driver at the start and after a
    /// restart) and a scratch derivative buffer (for `hinit`).
    fn first_and_scratch(&mut self) -> (&mut [f64], &mut [f64]);

    /// The stages of a step of size `h` from `(t, y)` and the new solution `y1` at `t_new`
    /// (`t + h`, or exactly `t_end` on the last step).
    fn attempt(
        &mut self,
        rhs: &mut impl Rhs,
        stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
    ) -> Result<(), OdeError>;

    /// Scaled error norm of the last attempt (a step is accepted iff `<= 1`).
    fn error_norm(&self, h: f64, y: &[f64], rtol: &[f64], atol: &[f64]) -> f64;

    /// The new solution of the last attempt.
    fn y1(&self) -> &[f64];

    /// Completes an accepted step: makes `f(t_new, y1)` available (DOPRI5 has it as its
    /// last stage; DOP853 evaluates it) and builds `dense` — the method's full interpolant
    /// if `full`, otherwise at least the cubic Hermite one.
    #[allow(clippy::too_many_arguments)]
    fn complete(
        &mut self,
        rhs: &mut impl Rhs,
        stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
        dense: &mut Dense,
        full: bool,
    ) -> Result<(), OdeError>;

    /// FSAL: `f(t_new, y1)` of the completed step becomes `k1` of the next.
    fn advance(&mut self);
}
