//! The scenario description.

use crate::closed_loop::{ClosedLoop, ClosedLoopBuilder, Envelope, TILT_LIMIT};
use crate::error::{Error, Result};
use crate::model::Model;

/// The initial plant state: at rest, attitude and joint angles given.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState {
    /// Vehicle position (world, m).
    pub position: [f64; 3],
    /// Euler angles (φ, θ, ψ) (rad).
    pub attitude: [f64; 3],
    /// Joint angles (one per joint).
    pub joints: Vec<f64>,
}

/// The default output sampling rate of a scenario (Hz).
pub const DEFAULT_OUTPUT_RATE: f64 = 1000.0;

/// Integrator settings.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverSettings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest number of steps.
    pub max_steps: usize,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-9,
            max_steps: 2_000_000,
        }
    }
}

/// A complete, runnable scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name (built-in name or the file's).
    pub name: String,
    /// One-line description.
    pub description: String,
    /// The closed loop's parts: model, rotors, wall, surfaces, gains, controller switches,
    /// references and flight envelope.
    pub system: ClosedLoopBuilder,
    /// Initial plant state.
    pub initial: InitialState,
    /// Duration (s).
    pub t_end: f64,
    /// Integrator settings.
    pub solver: SolverSettings,
    /// Output sampling rate (Hz).
    pub output_rate: f64,
    /// Run twice, without and with coupling compensation, and compare (paper Fig. 7).
    pub compare_compensation: bool,
    /// The optimal control problem that `muav optimize` solves (`[optimal_control]`).
    pub optimal_control: Option<crate::optimal_control::OptimalControlSpec>,
}

impl Scenario {
    /// Checks the run parameters (the closed loop checks the rest); errors name the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.t_end.is_finite() && self.t_end > 0.0) {
            return Err(Error::input(
                "t_end",
                format!("must be positive (got {})", self.t_end),
            ));
        }
        if !(self.solver.rtol.is_finite() && self.solver.rtol > 0.0 && self.solver.rtol < 1.0) {
            return Err(Error::input(
                "solver.rtol",
                format!("must be in (0, 1) (got {})", self.solver.rtol),
            ));
        }
        if let Some(problem) = crate::ode::rtol_problem(self.solver.rtol) {
            return Err(Error::input("solver.rtol", problem));
        }
        if !(self.solver.atol.is_finite() && self.solver.atol > 0.0) {
            return Err(Error::input(
                "solver.atol",
                format!("must be positive (got {})", self.solver.atol),
            ));
        }
        if !(self.output_rate.is_finite() && self.output_rate > 0.0) {
            return Err(Error::input(
                "output_rate",
                format!("must be positive (got {})", self.output_rate),
            ));
        }
        if self.initial.joints.len() != self.system.model.n_joints() {
            return Err(Error::input(
                "initial.joints",
                format!(
                    "needs {} entries, one per joint (got {})",
                    self.system.model.n_joints(),
                    self.initial.joints.len()
                ),
            ));
        }
        let all = self
            .initial
            .position
            .iter()
            .chain(&self.initial.attitude)
            .chain(&self.initial.joints);
        if !all.clone().all(|v| v.is_finite()) {
            return Err(Error::input("initial", "values must be finite"));
        }
        if self.initial.attitude[1].abs() >= TILT_LIMIT {
            return Err(Error::input(
                "initial.attitude",
                format!(
                    "pitch must be within ±{TILT_LIMIT} rad (Euler angles are singular at ±90°)"
                ),
            ));
        }
        self.system.model.validate()?;
        self.system.envelope.validate()?;
        Ok(())
    }

    /// Fails if the initial state lies outside the flight envelope (a run would end at its
    /// first step); `sys` is this scenario's closed loop.
    fn check_initial_in_envelope(&self, sys: &ClosedLoop) -> Result<()> {
        match Envelope::of(sys).violation(0.0, &self.initial_plant_state()) {
            None => Ok(()),
            Some(why) => Err(Error::input(
                "initial",
                format!(
                    "the initial state lies outside the flight envelope ({why}); see [envelope]"
                ),
            )),
        }
    }

    /// The closed-loop system of this scenario, with `compensation` overriding the option
    /// when given.
    pub fn closed_loop(&self, compensation: Option<bool>) -> Result<ClosedLoop> {
        let mut parts = self.system.clone();
        if let Some(c) = compensation {
            parts.options.coupling_compensation = c;
        }
        let sys = parts.build()?;
        self.check_initial_in_envelope(&sys)?;
        Ok(sys)
    }

    /// The closed loop for an analysis of the continuous loop (`what`, for the message): a
    /// sampled-data controller (`controller.rate` > 0) is refused with a line saying so.
    pub fn continuous_closed_loop(&self, what: &str) -> Result<ClosedLoop> {
        if self.system.options.rate > 0.0 {
            return Err(Error::input(
                "controller.rate",
                format!("{what} needs continuous control: set controller.rate = 0"),
            ));
        }
        self.closed_loop(None)
    }

    /// A one-line warning when the tip starts inside the wall (the contact force then acts
    /// at once, before any approach), naming the depth.
    pub fn initial_contact_warning(&self) -> Result<Option<String>> {
        let sys = self.closed_loop(None)?;
        let mut ws = crate::plant::PlantWorkspace::new(sys.plant());
        let depth = sys
            .plant()
            .contact_depth(&self.initial_plant_state(), &mut ws);
        Ok((depth > 0.0).then(|| {
            format!(
                "warning: the tip starts {:.1} mm inside the wall (initial); the wall pushes at once",
                1e3 * depth
            )
        }))
    }

    /// The initial plant state of paper eq. (8) (at rest).
    pub fn initial_plant_state(&self) -> Vec<f64> {
        let n = self.system.model.n_joints();
        let mut x = vec![0.0; self.system.model.n_state()];
        x[..3].copy_from_slice(&self.initial.attitude);
        x[3..6].copy_from_slice(&self.initial.position);
        x[Model::joint_index(0)..Model::joint_index(n)].copy_from_slice(&self.initial.joints);
        x
    }
}
