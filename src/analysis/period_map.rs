//! The period map of a sampled-data closed loop, `x_{k+1} = Φ_k(x_k)`, and its exact Jacobian.
//!
//! At the sample instant `t_k = k T_s` the controller computes its command from `x_k`; the
//! plant then moves under the held command (the MPC: its held feedback law
//! `clamp(u_0 + K_0 (x − x_0))`) until `t_{k+1}`. One period is integrated by classical RK4 in
//! [`PeriodMap::substeps`] fixed steps ending exactly at `t_{k+1}`: a fixed step count makes
//! the map one smooth function of `x_k` (an adaptive step would change its step sequence with
//! the state), so its dual-number derivative is the exact Jacobian of the very map the
//! values come from.
//!
//! The command's derivative with respect to `x_k`: for the cascade, the sample evaluated in the
//! dual scalar; for the MPC, the gain of its step, `∂u_0/∂x_k = K_0` — with the solver's
//! initial state at the measured one, `u_0(x_k) + K_0 (x − x_k)` then has the state
//! derivative of the held law with `u_0`, `x_0` constant, which is what the dual pass
//! evaluates. The MPC's map acts on the plant states (model state, rotor speeds): the
//! cascade's controller states that the MPC carries stay zero and would only add
//! multipliers μ = 1.

use crate::closed_loop::{
    ClosedLoop, ClosedLoopWorkspace, ControllerMemory, HeldCommand, SampleStep,
};
use crate::error::{Error, Result};
use crate::lyapunov::CHUNK;
use crate::scalar::Scalar;
use num_dual::DualSVec64;

/// The dual scalar of the Jacobian passes: [`CHUNK`] directions per pass.
type D = DualSVec64<CHUNK>;

/// Longest RK4 step of a period (s): ten steps per period at 100 Hz.
pub const MAX_SUBSTEP: f64 = 1e-3;

/// The period map of a sampled-data closed loop with the run's controller memory (the MPC's
/// warm start), its buffers in `f64` and in the dual scalar.
pub struct PeriodMap {
    sys: ClosedLoop,
    memory: ControllerMemory,
    /// The closed-loop entries the map acts on, in order.
    states: Vec<usize>,
    period: f64,
    substeps: usize,
    value: Pass<f64>,
    dual: Pass<D>,
}

/// The buffers of one period's integration in scalar `T`.
struct Pass<T: Scalar> {
    ws: ClosedLoopWorkspace<T>,
    held: HeldCommand<T>,
    x: Vec<T>,
    y: Vec<T>,
    k: [Vec<T>; 4],
}

impl<T: Scalar> Pass<T> {
    fn new(sys: &ClosedLoop) -> Self {
        let n = sys.dim();
        Self {
            ws: ClosedLoopWorkspace::new(sys),
            held: HeldCommand::new(sys),
            x: vec![T::zero(); n],
            y: vec![T::zero(); n],
            k: std::array::from_fn(|_| vec![T::zero(); n]),
        }
    }

    /// The sample at `t` from `self.x` (the MPC's step chosen by `step`), then `substeps` RK4
    /// steps of length `h` under the held command; `self.x` ends at the next sample instant.
    fn period(
        &mut self,
        sys: &ClosedLoop,
        memory: &mut ControllerMemory,
        t: f64,
        step: SampleStep,
        (h, substeps): (f64, usize),
    ) -> Result<()> {
        let Pass { ws, held, x, y, k } = self;
        sys.sample_command_with(t, x, ws, held, memory, step)?;
        let (half, sixth) = (T::c(0.5 * h), T::c(h / 6.0));
        for _ in 0..substeps {
            sys.rhs_held(x, &mut k[0], ws, held)?;
            for i in 0..x.len() {
                y[i] = x[i] + k[0][i] * half;
            }
            sys.rhs_held(y, &mut k[1], ws, held)?;
            for i in 0..x.len() {
                y[i] = x[i] + k[1][i] * half;
            }
            sys.rhs_held(y, &mut k[2], ws, held)?;
            for i in 0..x.len() {
                y[i] = x[i] + k[2][i] * T::c(h);
            }
            sys.rhs_held(y, &mut k[3], ws, held)?;
            for i in 0..x.len() {
                let two = T::c(2.0);
                x[i] += (k[0][i] + (k[1][i] + k[2][i]) * two + k[3][i]) * sixth;
            }
        }
        Ok(())
    }
}

impl PeriodMap {
    /// The period map of `sys` (a sampled-data loop: `controller.rate` > 0), its controller
    /// memory started from the closed-loop state `x0`.
    pub fn new(sys: ClosedLoop, x0: &[f64]) -> Result<Self> {
        let rate = sys.control_rate();
        if rate <= 0.0 {
            return Err(Error::input(
                "controller.rate",
                "a period map needs sampled-data control (controller.rate > 0)",
            ));
        }
        let memory = sys.controller_memory(x0)?;
        let lay = sys.layout();
        let states: Vec<usize> = if sys.is_mpc() {
            (0..lay.n_plant)
                .chain(lay.rotor_speeds..lay.rotor_speeds + lay.n_rotor_states)
                .collect()
        } else {
            (0..sys.dim()).collect()
        };
        let period = 1.0 / rate;
        let substeps = ((period / MAX_SUBSTEP) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        Ok(Self {
            value: Pass::new(&sys),
            dual: Pass::new(&sys),
            sys,
            memory,
            states,
            period,
            substeps,
        })
    }

    /// The sample period T_s (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// RK4 steps per period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Number of states the map acts on.
    pub fn dim(&self) -> usize {
        self.states.len()
    }

    /// The closed-loop entries the map acts on.
    pub fn states(&self) -> &[usize] {
        &self.states
    }

    /// Names of the map's states.
    pub fn state_names(&self) -> Vec<String> {
        let all = self.sys.state_names();
        self.states.iter().map(|&i| all[i].clone()).collect()
    }

    /// The closed loop.
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.sys
    }

    /// The closed-loop state `x` (full length) advanced over the period from sample `k`
    /// (the MPC's step chosen by `step`).
    pub fn advance(&mut self, k: u64, x: &mut [f64], step: SampleStep) -> Result<()> {
        let (t, steps) = (k as f64 * self.period, self.steps());
        let v = &mut self.value;
        v.x.copy_from_slice(x);
        v.period(&self.sys, &mut self.memory, t, step, steps)?;
        x.copy_from_slice(&v.x);
        Ok(())
    }

    /// The Jacobian `∂Φ_k/∂x_k` over the map's states (row-major, `dim × dim`) at the
    /// closed-loop state `x`, which then advances over the period. The sample's control step
    /// (`step`) runs once, in `f64`; the dual passes replay its command.
    pub fn jacobian(
        &mut self,
        k: u64,
        x: &mut [f64],
        step: SampleStep,
        jac: &mut [f64],
    ) -> Result<()> {
        let t = k as f64 * self.period;
        let n = self.dim();
        let replay = if self.sys.is_mpc() {
            let mut held = HeldCommand::new(&self.sys);
            let ws = &mut self.value.ws;
            self.sys
                .sample_command_with(t, x, ws, &mut held, &mut self.memory, step)?;
            SampleStep::Replay
        } else {
            step
        };
        let steps = self.steps();
        for c0 in (0..n).step_by(CHUNK) {
            let d = &mut self.dual;
            for (xd, &xv) in d.x.iter_mut().zip(x.iter()) {
                *xd = D::from_re(xv);
            }
            for (i, &s) in self.states.iter().enumerate().skip(c0).take(CHUNK) {
                d.x[s] = d.x[s].derivative(i - c0);
            }
            d.period(&self.sys, &mut self.memory, t, replay, steps)?;
            for (r, &s) in self.states.iter().enumerate() {
                let eps = d.x[s].eps.0.as_ref();
                for i in c0..(c0 + CHUNK).min(n) {
                    jac[r * n + i] = eps.map_or(0.0, |e| e[i - c0]);
                }
            }
        }
        for (xv, xd) in x.iter_mut().zip(&self.dual.x) {
            *xv = xd.re;
        }
        Ok(())
    }

    /// The step length and count of one period.
    fn steps(&self) -> (f64, usize) {
        (self.period / self.substeps as f64, self.substeps)
    }
}
