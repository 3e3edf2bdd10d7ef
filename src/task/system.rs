//! The stepped system: the physics of one environment (closed loop in setpoint mode, plant in
//! actuator mode), the mapping of a normalised action to commands, and one integration per
//! control period. It knows nothing of rewards, termination rules or episodes' draws.

use super::config::{ActionMode, TaskConfig};
use crate::closed_loop::{ClosedLoop, ClosedLoopWorkspace, Envelope};
use crate::control::Signal;
use crate::environment::Wall;
use crate::error::Result;
use crate::model::Model;
use crate::ode::{Control, Dopri5, Observer, Options, Stats, StepView, Tolerance};
use crate::output::SideView;
use crate::plant::{Part, Plant, PlantWorkspace, RotorInput};
use crate::scenario::{SideViewExtras, side_view};
use crate::vehicle::RotorSet;

/// How a normalised action in [−1, 1] becomes commands (see the module documentation of
/// [`crate::task`]).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Actuation {
    mode: ActionMode,
    max_joint_torque: f64,
    tip_range: f64,
    force_range: f64,
}

/// One environment's physics: its own closed loop (with the episode's wall), integrator and
/// state, advanced one control period at a time under a held command.
#[derive(Clone, Debug)]
pub struct SteppedSystem {
    sys: ClosedLoop,
    envelope: Envelope,
    ws: ClosedLoopWorkspace<f64>,
    plant: PlantWorkspace<f64>,
    solver: Dopri5,
    actuation: Actuation,
    period: f64,
    x: Vec<f64>,
    steps: u64,
    h: Option<f64>,
    thrusts: Vec<f64>,
    torques: Vec<f64>,
    action: Vec<f64>,
    force: f64,
    /// Actuator mode with motor lag: the motor time constant (s) of the episode. The rotor
    /// speeds follow the commanded ones, `w' = (w_cmd − w)/τ`, solved exactly over each
    /// period (the command is held), so they need no integrator states.
    lag: Option<f64>,
    /// Rotor speeds at the start of the period (rad/s), with the lag.
    speeds: Vec<f64>,
    speed_commands: Vec<f64>,
    lagged_thrusts: Vec<f64>,
    nominal_lag: Option<f64>,
    nominal_model: Model,
    nominal_rotors: RotorSet,
}

impl SteppedSystem {
    /// The system of closed loop `sys` (setpoint mode: the closed loop, actuator mode: its
    /// plant) with the control period, actuation ranges, tolerances and motor lag of
    /// `config`, at state `initial` (the plant's or the closed loop's; the lag's rotor
    /// speeds start at hover).
    pub fn new(sys: ClosedLoop, config: &TaskConfig, initial: &[f64]) -> Result<Self> {
        let lag = match config.action_mode {
            ActionMode::Actuators => config.realism.motor_time_constant,
            ActionMode::Setpoint => None,
        };
        let nr = sys.plant().rotors().len();
        let n = initial.len();
        let solver = Dopri5::new(
            n,
            Options {
                rtol: Tolerance::Scalar(config.rtol),
                atol: Tolerance::Scalar(config.atol),
                max_steps: 100_000,
                ..Options::default()
            },
        );
        let mut s = Self {
            envelope: Envelope::of(&sys),
            ws: ClosedLoopWorkspace::new(&sys),
            plant: PlantWorkspace::new(sys.plant()),
            thrusts: vec![0.0; sys.plant().rotors().len()],
            torques: vec![0.0; sys.model().n_joints()],
            action: Vec::new(),
            lag,
            nominal_lag: lag,
            speeds: vec![0.0; nr],
            speed_commands: vec![0.0; nr],
            lagged_thrusts: vec![0.0; nr],
            nominal_model: sys.model().clone(),
            nominal_rotors: sys.plant().rotors().clone(),
            x: vec![0.0; n],
            steps: 0,
            h: None,
            force: 0.0,
            actuation: Actuation {
                mode: config.action_mode,
                max_joint_torque: config.max_joint_torque,
                tip_range: config.tip_range,
                force_range: config.force_range,
            },
            period: config.control_period,
            solver,
            sys,
        };
        s.set_state(initial);
        s.force = s.measure();
        Ok(s)
    }

    /// Sets the state to `initial`, the lag's rotor speeds (if any) to hover.
    fn set_state(&mut self, initial: &[f64]) {
        self.x.copy_from_slice(initial);
        if self.lag.is_some() {
            let m = &self.sys.model();
            let r = &self.sys.plant().rotors();
            let hover = (m.total_mass() * m.gravity / (r.len() as f64 * r.k_t())).sqrt();
            self.speeds.fill(hover.min(r.w_max()));
        }
    }

    /// The rotor speeds of the motor lag (rad/s; empty without it).
    pub fn rotor_speeds(&self) -> &[f64] {
        if self.lag.is_some() {
            &self.speeds
        } else {
            &[]
        }
    }

    /// Flies the nominal plant scaled by the factors `f` of [`super::Randomization::draw`]
    /// (vehicle mass and inertia, arm masses, k_T, k_Q, motor time constant: the task's lag in
    /// actuator mode, the scenario's in setpoint mode), until the next call. In setpoint
    /// mode the built-in controllers keep computing with the nominal plant.
    pub fn randomize(&mut self, f: [f64; 6]) -> Result<()> {
        let mut m = self.nominal_model.clone();
        m.base.mass *= f[0];
        m.base.inertia *= f[1];
        for l in &mut m.links {
            l.body.mass *= f[2];
            l.body.inertia *= f[2];
        }
        let r = &self.nominal_rotors;
        let rotors = RotorSet::new(
            r.rotors().to_vec(),
            r.k_t() * f[3],
            r.k_q() * f[4],
            r.w_max(),
            r.motor_time_constant().map(|t| t * f[5]),
        )?;
        self.lag = self.nominal_lag.map(|t| t * f[5]);
        let wall = self.sys.plant().wall().copied();
        let environment = self.sys.plant().environment().clone();
        self.sys
            .set_plant(Plant::new(m, rotors, wall)?.with_environment(environment)?)?;
        // the multibody buffers hold the inertias of the plant they were made for
        self.plant = PlantWorkspace::new(self.sys.plant());
        self.ws.plant = PlantWorkspace::new(self.sys.plant());
        Ok(())
    }

    /// Restarts at state `initial` with wall `wall`, the commands zeroed and the step-size
    /// history forgotten.
    pub fn restart(&mut self, initial: &[f64], wall: Wall) -> Result<()> {
        self.sys.set_wall(Some(wall));
        if self.actuation.mode == ActionMode::Setpoint {
            let c = self.sys.controller_mut();
            c.set_tip_reference(std::array::from_fn(|_| Signal::constant(0.0)))?;
            c.set_force_reference(0.0)?;
        }
        self.thrusts.fill(0.0);
        self.torques.fill(0.0);
        self.action.clear();
        self.set_state(initial);
        self.steps = 0;
        self.h = None;
        self.force = self.measure();
        Ok(())
    }

    /// The closed loop (its wall is the current episode's).
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.sys
    }

    /// The control period (s).
    pub fn control_period(&self) -> f64 {
        self.period
    }

    /// Control periods since the restart.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time since the restart (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.period
    }

    /// The measured contact force at the current state (N).
    pub fn contact_force(&self) -> f64 {
        self.force
    }

    /// The current state: closed loop (setpoint mode) or plant (actuator mode).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// The station (the position reference) at time `t`.
    pub fn station(&self, t: f64) -> [f64; 3] {
        station_at(&self.sys.controller().references().position, t)
    }

    /// The integrator's work since the system was made.
    pub fn stats(&self) -> Stats {
        self.solver.stats()
    }

    /// The first vehicle part (rotor disc, base) inside a surface checked against the
    /// vehicle at the current state, if any.
    pub fn collision(&self) -> Option<Part> {
        let plant = self.sys.plant();
        plant
            .collision_parts()
            .into_iter()
            .find(|&p| plant.clearance(&self.x, p) < 0.0)
    }

    /// Whether the state leaves the flight envelope (tilt or distance from the station).
    pub fn out_of_envelope(&self) -> bool {
        self.envelope.violation(self.time(), &self.x).is_some()
    }

    /// Sets the commands of `action` (clipped to [−1, 1]), held until the next command.
    pub fn command(&mut self, action: &[f64]) -> Result<()> {
        self.action.clear();
        self.action
            .extend(action.iter().map(|v| v.clamp(-1.0, 1.0)));
        let a = |k: usize| self.action[k];
        let c = self.actuation;
        match c.mode {
            ActionMode::Setpoint => {
                let tip = [c.tip_range * 0.5 * (a(0) + 1.0), 0.0, 0.0];
                let f_d = c.force_range * 0.5 * (a(1) + 1.0);
                let cascade = self.sys.controller_mut();
                cascade.set_tip_reference(tip.map(Signal::constant))?;
                cascade.set_force_reference(f_d)?;
            }
            ActionMode::Actuators => {
                let nr = self.thrusts.len();
                let f_max = self.sys.plant().rotors().f_max();
                for k in 0..nr {
                    self.thrusts[k] = f_max * 0.5 * (a(k) + 1.0);
                }
                if self.lag.is_some() {
                    let k_t = self.sys.plant().rotors().k_t();
                    for k in 0..nr {
                        self.speed_commands[k] = (self.thrusts[k] / k_t).sqrt();
                    }
                }
                for k in 0..self.torques.len() {
                    self.torques[k] = c.max_joint_torque * a(nr + k);
                }
            }
        }
        Ok(())
    }

    /// The action last commanded, as applied (clipped to [−1, 1]).
    pub fn action(&self) -> &[f64] {
        &self.action
    }

    /// Integrates one control period under the held commands and measures the contact force;
    /// on failure the state is the last good one and the reason is returned.
    pub fn advance(&mut self) -> Option<String> {
        let t0 = self.time();
        let t1 = (self.steps + 1) as f64 * self.period;
        self.solver.set_initial_step(self.h);
        let failure = self.integrate(t0, t1).err();
        self.h = Some(self.solver.last_step_size().abs()).filter(|h| *h > 0.0);
        self.steps += 1;
        self.force = self.measure();
        failure
    }

    /// The contact force at the current state, from the kinematics.
    fn measure(&mut self) -> f64 {
        let n = self.sys.model().n_state();
        self.sys
            .plant()
            .observe(&self.x[..n], &mut self.plant)
            .map_or(0.0, |o| o.contact.f)
    }

    /// Integrates the current mode's right-hand side from `t0` to `t1`.
    fn integrate(&mut self, t0: f64, t1: f64) -> std::result::Result<(), String> {
        let Self {
            sys,
            ws,
            plant,
            solver,
            x,
            thrusts,
            torques,
            speeds,
            speed_commands,
            lagged_thrusts,
            lag,
            ..
        } = self;
        let r = match self.actuation.mode {
            ActionMode::Setpoint => {
                let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
                    sys.rhs(t, y, dy, ws).map_err(|e| e.to_string())
                };
                solver.integrate(&mut rhs, t0, x, t1, &mut [], &mut NoDense)
            }
            ActionMode::Actuators if lag.is_some() => {
                let tau = lag.unwrap_or(1.0);
                let k_t = sys.plant().rotors().k_t();
                let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
                    let decay = (-(t - t0) / tau).exp();
                    for ((f, w0), c) in lagged_thrusts
                        .iter_mut()
                        .zip(&*speeds)
                        .zip(&*speed_commands)
                    {
                        let w = c + (w0 - c) * decay;
                        *f = k_t * w * w;
                    }
                    actuated(sys.plant(), plant, lagged_thrusts, torques, y, dy)
                };
                let r = solver.integrate(&mut rhs, t0, x, t1, &mut [], &mut NoDense);
                let decay = (-(t1 - t0) / tau).exp();
                for (w, c) in speeds.iter_mut().zip(&*speed_commands) {
                    *w = c + (*w - c) * decay;
                }
                r
            }
            ActionMode::Actuators => {
                let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| {
                    actuated(sys.plant(), plant, thrusts, torques, y, dy)
                };
                solver.integrate(&mut rhs, t0, x, t1, &mut [], &mut NoDense)
            }
        };
        r.map(|_| ()).map_err(|e| e.to_string())
    }

    /// The side view (x–z plane) of the vehicle, arm, wall and contact force, with the
    /// episode's `force_desired` written beside f.
    pub fn side_view(&self, force_desired: f64) -> SideView {
        let extras = SideViewExtras {
            time: self.time(),
            station: self.station(self.time()),
            contact_force: self.force,
            force_desired,
            ..SideViewExtras::default()
        };
        side_view(&self.sys, &self.x, extras)
    }
}

/// The station (the position reference) at time `t`.
pub(crate) fn station_at(position: &[Signal; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| position[k].eval(t)[0])
}

/// The plant's state derivative under thrusts `thrusts` (N, acting at once: the task's plant
/// has no motor lag of its own) and joint torques `torques`.
fn actuated(
    plant: &Plant,
    ws: &mut PlantWorkspace<f64>,
    thrusts: &[f64],
    torques: &[f64],
    x: &[f64],
    dx: &mut [f64],
) -> std::result::Result<(), String> {
    let mut eval = || -> Result<()> {
        let obs = plant.observe(x, ws)?;
        let rotors = RotorInput::Thrusts(thrusts);
        plant.derivative(x, &[], &obs, rotors, torques, ws, dx, &mut [])?;
        Ok(())
    };
    eval().map_err(|e| e.to_string())
}

/// The observer of a control period: nothing to see, and no dense output needed.
struct NoDense;

impl Observer for NoDense {
    fn step(&mut self, _: &StepView) -> Control {
        Control::Continue
    }

    fn dense_needed(&mut self, _: f64, _: f64) -> bool {
        false
    }
}
