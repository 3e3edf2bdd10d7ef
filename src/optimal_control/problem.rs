//! The shooting problem: an initial state, `N` running knots and a terminal knot, with the
//! total cost `J = Σ_k ℓ_k(x_k, u_k) + ℓ_N(x_N)` (the running costs already carry `dt`).

use super::action::{ActionData, ActionModel};
use super::cost::CostModel;
use super::integrator::Integrator;
use crate::dynamics::ControlledDynamics;
use crate::error::{Error, Result};
use nalgebra::DVector;
use rayon::prelude::*;
use std::sync::Arc;

/// The knots of an optimal control problem from `x0`.
pub struct ShootingProblem<D: ControlledDynamics> {
    x0: DVector<f64>,
    running: Vec<ActionModel<D>>,
    terminal: ActionModel<D>,
    u_lb: DVector<f64>,
    u_ub: DVector<f64>,
}

impl<D: ControlledDynamics> std::fmt::Debug for ShootingProblem<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShootingProblem")
            .field("x0", &self.x0.as_slice())
            .field("knots", &self.running.len())
            .finish_non_exhaustive()
    }
}

/// The data of every knot of a [`ShootingProblem`].
pub struct ProblemData<D: ControlledDynamics> {
    /// The running knots' data.
    pub running: Vec<ActionData<D>>,
    /// The terminal knot's data.
    pub terminal: ActionData<D>,
}

impl<D: ControlledDynamics> ShootingProblem<D> {
    /// `knots` running knots of length `dt` from `x0` at `t = 0` with one integrator and one
    /// set of cost terms, and the terminal knot at `t = knots · dt`.
    pub fn new(
        dynamics: D,
        x0: Vec<f64>,
        knots: usize,
        dt: f64,
        integrator: Integrator,
        costs: CostModel<D>,
    ) -> Result<Self> {
        if knots == 0 {
            return Err(Error::input("knots", "must be at least 1"));
        }
        let dynamics = Arc::new(dynamics);
        let costs = Arc::new(costs);
        let running = (0..knots)
            .map(|k| {
                ActionModel::running(
                    dynamics.clone(),
                    costs.clone(),
                    integrator,
                    k as f64 * dt,
                    dt,
                )
            })
            .collect::<Result<Vec<_>>>()?;
        let terminal = ActionModel::terminal(dynamics, costs, knots as f64 * dt);
        Self::from_models(x0, running, terminal)
    }

    /// A problem of given knots (each may carry its own costs, times and lengths).
    pub fn from_models(
        x0: Vec<f64>,
        running: Vec<ActionModel<D>>,
        mut terminal: ActionModel<D>,
    ) -> Result<Self> {
        let nx = terminal.nx();
        if running.is_empty() {
            return Err(Error::input("knots", "must be at least 1"));
        }
        if x0.len() != nx || running.iter().any(|m| m.nx() != nx || m.is_terminal()) {
            return Err(Error::input(
                "x0",
                format!("expected {nx} states in x0 and in every running knot"),
            ));
        }
        if !terminal.is_terminal() {
            return Err(Error::input("terminal", "the last knot must be terminal"));
        }
        let tangent = running[0].in_tangent_space();
        if running.iter().any(|m| m.in_tangent_space() != tangent) {
            return Err(Error::input(
                "integrator",
                "the Lie-group step cannot be mixed with the others in one problem",
            ));
        }
        terminal.set_tangent_space(tangent);
        if let Some(v) = x0.iter().find(|v| !v.is_finite()) {
            return Err(Error::input("x0", format!("must be finite, got {v}")));
        }
        let (lb, ub) = terminal.dynamics().control_bounds();
        let nu = terminal.dynamics().nu();
        if lb.len() != nu
            || ub.len() != nu
            || lb
                .iter()
                .zip(&ub)
                .any(|(l, u)| l.is_nan() || u.is_nan() || l > u)
        {
            return Err(Error::input(
                "control_bounds",
                format!("expected {nu} lower bounds each ≤ its upper bound"),
            ));
        }
        Ok(ShootingProblem {
            x0: DVector::from_vec(x0),
            running,
            terminal,
            u_lb: DVector::from_vec(lb),
            u_ub: DVector::from_vec(ub),
        })
    }

    /// Number of running knots `N`.
    pub fn knots(&self) -> usize {
        self.running.len()
    }
    /// State length.
    pub fn nx(&self) -> usize {
        self.terminal.nx()
    }
    /// Control length.
    pub fn nu(&self) -> usize {
        self.running[0].nu()
    }
    /// The initial state.
    pub fn x0(&self) -> &DVector<f64> {
        &self.x0
    }
    /// Sets the initial state (for receding-horizon use).
    pub fn set_x0(&mut self, x0: &[f64]) -> Result<()> {
        if x0.len() != self.nx() {
            return Err(Error::input(
                "x0",
                format!("expected {} values, got {}", self.nx(), x0.len()),
            ));
        }
        self.x0.as_mut_slice().copy_from_slice(x0);
        Ok(())
    }
    /// Moves the knots to start at `t0`: knot k at `t0 + Σ_{j<k} dt_j`, the terminal knot at
    /// the end (for receding-horizon use: time-varying targets follow the sample time).
    pub fn set_start_time(&mut self, t0: f64) {
        let mut t = t0;
        for m in &mut self.running {
            m.set_time(t);
            t += m.dt();
        }
        self.terminal.set_time(t);
    }
    /// The running knots.
    pub fn running(&self) -> &[ActionModel<D>] {
        &self.running
    }
    /// The terminal knot.
    pub fn terminal(&self) -> &ActionModel<D> {
        &self.terminal
    }
    /// Control bounds `(lower, upper)`.
    pub fn control_bounds(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.u_lb, &self.u_ub)
    }
    /// Whether any control bound is finite.
    pub fn has_control_bounds(&self) -> bool {
        self.u_lb
            .iter()
            .chain(self.u_ub.iter())
            .any(|b| b.is_finite())
    }

    /// Whether the solver works in the state's tangent space (the Lie-group Euler step):
    /// gaps, steps and feedback `u = u_k + K_k (x ⊖ x_k)` then use [`Self::difference`].
    pub fn in_tangent_space(&self) -> bool {
        self.terminal.in_tangent_space()
    }
    /// `x₁ ⊖ x₀` into `out`: on the state's manifold in the tangent space, else `x₁ − x₀`.
    pub fn difference(&self, x0: &[f64], x1: &[f64], out: &mut [f64]) {
        if self.in_tangent_space() {
            self.terminal.dynamics().state_difference(x0, x1, out);
        } else {
            for ((o, &a), &b) in out.iter_mut().zip(x0).zip(x1) {
                *o = b - a;
            }
        }
    }
    /// `x ⊕ δ` into `out`: on the state's manifold in the tangent space, else `x + δ`.
    pub fn integrate(&self, x: &[f64], dx: &[f64], out: &mut [f64]) {
        if self.in_tangent_space() {
            self.terminal.dynamics().integrate_state(x, dx, out);
        } else {
            for ((o, &xi), &d) in out.iter_mut().zip(x).zip(dx) {
                *o = xi + d;
            }
        }
    }

    /// Fresh data for every knot.
    pub fn create_data(&self) -> ProblemData<D> {
        ProblemData {
            running: self.running.iter().map(|m| m.create_data()).collect(),
            terminal: self.terminal.create_data(),
        }
    }

    fn check_trajectory(&self, xs: &[DVector<f64>], us: &[DVector<f64>]) -> Result<()> {
        let n = self.knots();
        if xs.len() != n + 1 || us.len() != n {
            return Err(Error::input(
                "trajectory",
                format!(
                    "expected {} states and {n} controls, got {} and {}",
                    n + 1,
                    xs.len(),
                    us.len()
                ),
            ));
        }
        Ok(())
    }

    /// Values at every knot; returns the total cost.
    pub fn calc(
        &self,
        data: &mut ProblemData<D>,
        xs: &[DVector<f64>],
        us: &[DVector<f64>],
    ) -> Result<f64> {
        self.check_trajectory(xs, us)?;
        let mut cost = 0.0;
        for (k, (m, d)) in self.running.iter().zip(&mut data.running).enumerate() {
            m.calc(d, xs[k].as_slice(), us[k].as_slice())?;
            cost += d.cost();
        }
        self.terminal
            .calc(&mut data.terminal, xs[self.knots()].as_slice(), &[])?;
        Ok(cost + data.terminal.cost())
    }

    /// Values and derivatives at every knot; returns the total cost.
    pub fn calc_diff(
        &self,
        data: &mut ProblemData<D>,
        xs: &[DVector<f64>],
        us: &[DVector<f64>],
    ) -> Result<f64> {
        self.check_trajectory(xs, us)?;
        for (k, (m, d)) in self.running.iter().zip(&mut data.running).enumerate() {
            m.calc_diff(d, xs[k].as_slice(), us[k].as_slice())?;
        }
        self.terminal_diff(data, xs)
    }

    fn terminal_diff(&self, data: &mut ProblemData<D>, xs: &[DVector<f64>]) -> Result<f64> {
        self.terminal
            .calc_diff(&mut data.terminal, xs[self.knots()].as_slice(), &[])?;
        let running: f64 = data.running.iter().map(|d| d.cost()).sum();
        Ok(running + data.terminal.cost())
    }

    /// The states of the controls `us` applied from `x0` (a feasible trajectory).
    pub fn rollout(&self, us: &[DVector<f64>]) -> Result<Vec<DVector<f64>>> {
        if us.len() != self.knots() {
            return Err(Error::input(
                "controls",
                format!("expected {} controls, got {}", self.knots(), us.len()),
            ));
        }
        let mut xs = vec![self.x0.clone()];
        for (m, u) in self.running.iter().zip(us) {
            let mut d = m.create_data();
            m.calc(&mut d, xs.last().unwrap().as_slice(), u.as_slice())?;
            xs.push(d.xnext().clone());
        }
        Ok(xs)
    }
}

impl<D: ControlledDynamics> ShootingProblem<D>
where
    ActionData<D>: Send,
{
    /// [`Self::calc_diff`] over the running knots in parallel (rayon).
    pub fn calc_diff_parallel(
        &self,
        data: &mut ProblemData<D>,
        xs: &[DVector<f64>],
        us: &[DVector<f64>],
    ) -> Result<f64> {
        self.check_trajectory(xs, us)?;
        self.running
            .par_iter()
            .zip(data.running.par_iter_mut())
            .enumerate()
            .try_for_each(|(k, (m, d))| m.calc_diff(d, xs[k].as_slice(), us[k].as_slice()))?;
        self.terminal_diff(data, xs)
    }
}
