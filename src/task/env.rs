//! The task's template and one environment: a stepped system, a task judging it, and the
//! episode's parameters drawn from a seeded stream.

use super::config::{ActionMode, EpisodeParameters, Overrides, Range, TaskConfig};
use super::random::Uniform;
use super::realism::{ActionQueue, Sensor};
use super::reward::{Task, Transition, WallContactReward};
use super::system::{SteppedSystem, station_at};
use crate::closed_loop::{ClosedLoop, EnvelopeLimits, ImpedanceMode, JointReferenceMode};
use crate::control::Signal;
use crate::environment::Wall;
use crate::error::{Error, Result};
use crate::ode::Stats;
use crate::output::SideView;
use crate::scenario::Scenario;
use std::sync::Arc;

/// The task's template: the scenario's closed loop (model, rotors, gains, wall), its
/// station and wall geometry, and the settings. Shared by every [`TaskEnv`] made from it.
#[derive(Clone, Debug)]
pub struct WallContactTask {
    config: TaskConfig,
    sys: ClosedLoop,
    initial: Vec<f64>,
    wall: Wall,
    bounds: (Vec<f64>, Vec<f64>),
}

impl WallContactTask {
    /// The default settings for `sc` in `mode` (ranges around the scenario's wall).
    pub fn default_config(sc: &Scenario, mode: ActionMode) -> Result<TaskConfig> {
        let wall = scenario_wall(sc)?;
        let station = station_at(&sc.system.references.position, 0.0);
        let distance = wall_distance(&wall, &station);
        if distance.is_nan() || distance <= 0.0 {
            return Err(Error::input(
                "wall.point",
                format!(
                    "the station (the position reference at t = 0) must lie in front of the wall (distance {distance:.4} m along the normal)"
                ),
            ));
        }
        Ok(TaskConfig::for_wall(
            mode,
            distance,
            wall.stiffness().max(1.0),
        ))
    }

    /// The task of scenario `sc` (which needs a wall) with settings `config`. Setpoint mode
    /// commands the tip, so the scenario's joint reference must be inverse kinematics
    /// (analytic or CLIK), not direct joint signals.
    pub fn new(sc: &Scenario, config: TaskConfig) -> Result<Self> {
        config.validate()?;
        let wall = scenario_wall(sc)?;
        let mut sc = sc.clone();
        sc.system.envelope = EnvelopeLimits {
            max_tilt: sc.system.envelope.max_tilt,
            max_position_error: config.max_position_error,
        };
        if config.action_mode == ActionMode::Setpoint {
            if let JointReferenceMode::Direct(_) = sc.system.options.joint_reference {
                return Err(Error::input(
                    "controller.joint_reference",
                    "setpoint mode commands the tip: it needs \"inverse-kinematics\" (or use action_mode = \"actuators\")",
                ));
            }
            if config.realism.randomize.motor_time_constant != Range::ONE
                && sc.system.rotors.motor_time_constant().is_none()
            {
                return Err(Error::input(
                    "randomize.motor_time_constant",
                    "needs the scenario's rotors.motor_time_constant in setpoint mode",
                ));
            }
            sc.system.options.impedance = ImpedanceMode::Force { f_d: 0.0 };
            sc.system.references.tip = std::array::from_fn(|_| Signal::constant(0.0));
        }
        if config.action_mode == ActionMode::Actuators {
            // the agent commands the thrusts themselves
            sc.system.rotors = sc.system.rotors.with_motor_lag(None)?;
        }
        sc.validate()?;
        // the environment holds the agent's action over its own control period
        let sys = sc.continuous_closed_loop("an environment")?;
        let plant = sc.initial_plant_state();
        let initial = match config.action_mode {
            ActionMode::Setpoint => sys.initial_state(&plant),
            ActionMode::Actuators => plant,
        };
        let mut t = Self {
            config,
            sys,
            initial,
            wall,
            bounds: (Vec::new(), Vec::new()),
        };
        t.bounds = t.observation_bounds();
        Ok(t)
    }

    /// The settings.
    pub fn config(&self) -> &TaskConfig {
        &self.config
    }

    /// Number of action entries: 2 in setpoint mode, rotors + joints in actuator mode.
    pub fn action_dim(&self) -> usize {
        match self.config.action_mode {
            ActionMode::Setpoint => 2,
            ActionMode::Actuators => self.sys.plant().rotors().len() + self.sys.model().n_joints(),
        }
    }

    /// The neutral action: the hover thrusts of the nominal model with zero joint torques in
    /// actuator mode, zeros in setpoint mode.
    pub fn neutral_action(&self) -> Vec<f64> {
        match self.config.action_mode {
            ActionMode::Setpoint => vec![0.0; 2],
            ActionMode::Actuators => {
                let m = &self.sys.model();
                let nr = self.sys.plant().rotors().len();
                let hover = m.total_mass() * m.gravity / nr as f64;
                let a = (2.0 * hover / self.sys.plant().rotors().f_max() - 1.0).clamp(-1.0, 1.0);
                (0..nr)
                    .map(|_| a)
                    .chain((0..m.n_joints()).map(|_| 0.0))
                    .collect()
            }
        }
    }

    /// Number of observation entries: the plant state, the contact force and F_d.
    pub fn observation_dim(&self) -> usize {
        self.sys.model().n_state() + 2
    }

    /// Names of the observation entries: `x_err` for `x − x_s` and so on, `q_<joint>` and
    /// `qdot_<joint>` for the joints (no name is also an action's or a reward symbol's).
    pub fn observation_names(&self) -> Vec<String> {
        let joints = || self.sys.model().links.iter().map(|l| l.joint.name.clone());
        let mut v: Vec<String> = ["phi", "theta", "psi", "x_err", "y_err", "z_err"]
            .map(String::from)
            .into();
        v.extend(joints().map(|j| format!("q_{j}")));
        v.extend(["p", "q", "r", "u", "v", "w"].map(String::from));
        v.extend(joints().map(|j| format!("qdot_{j}")));
        v.push("contact_force".into());
        v.push("force_desired".into());
        v
    }

    /// Finite bounds of the observation entries, which the observation is clipped to:
    /// ±π for roll and pitch (the envelope's tilt limit is at most 1.5 rad), ±2π for yaw and
    /// the joints, twice the envelope's `max_position_error` for the position, 50 rad/s and
    /// 20 m/s for the body rates and velocities, 100 for the joint rates, ten times the
    /// largest F_d for the force and F_d.
    pub fn observation_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        use std::f64::consts::PI;
        let n = self.sys.model().n_joints();
        let c = &self.config;
        let f = 10.0 * c.force.hi;
        let mut hi = vec![PI, PI, 2.0 * PI];
        hi.extend([2.0 * c.max_position_error; 3]);
        hi.extend(std::iter::repeat_n(2.0 * PI, n));
        hi.extend([50.0, 50.0, 50.0, 20.0, 20.0, 20.0]);
        hi.extend(std::iter::repeat_n(100.0, n));
        hi.extend([f, f]);
        let mut lo: Vec<f64> = hi.iter().map(|h| -h).collect();
        let nf = lo.len() - 1;
        lo[nf] = 0.0;
        (lo, hi)
    }

    /// Names of the action entries.
    pub fn action_names(&self) -> Vec<String> {
        match self.config.action_mode {
            ActionMode::Setpoint => vec!["tip_reference".into(), "force_reference".into()],
            ActionMode::Actuators => (1..=self.sys.plant().rotors().len())
                .map(|k| format!("thrust{k}"))
                .chain(
                    self.sys
                        .model()
                        .links
                        .iter()
                        .map(|l| format!("torque_{}", l.joint.name)),
                )
                .collect(),
        }
    }

    /// The closed loop (setpoint mode) or plant (actuator mode) of the task.
    pub fn closed_loop(&self) -> &ClosedLoop {
        &self.sys
    }

    /// Parameters at fractions `u` of the ranges, with overrides applied.
    fn parameters(&self, u: [f64; 3], overrides: &Overrides) -> Result<EpisodeParameters> {
        let c = &self.config;
        overrides.apply(EpisodeParameters {
            wall_distance: c.wall_distance.at(u[0]),
            stiffness: c.stiffness.at(u[1]),
            force_desired: c.force.at(u[2]),
        })
    }

    /// The wall of an episode: the scenario's, moved along its normal to `distance` from the
    /// station, with stiffness `k` (damping and friction kept).
    fn episode_wall(&self, distance: f64, k: f64) -> Result<Wall> {
        let n = self.wall.normal();
        let s = station_at(&self.sys.controller().references().position, 0.0);
        let point = [0, 1, 2].map(|i| s[i] - distance * n[i]);
        self.wall.with_point(point)?.with_stiffness(k)
    }
}

fn scenario_wall(sc: &Scenario) -> Result<Wall> {
    sc.system.wall.ok_or_else(|| {
        Error::input(
            "wall",
            "the wall-contact task needs a scenario with a [wall] (e.g. force-tracking)",
        )
    })
}

/// Distance of `p` in front of the wall, along its outward normal.
fn wall_distance(w: &Wall, p: &[f64; 3]) -> f64 {
    -w.depth(p)
}

/// What one step produced.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutcome {
    /// The reward of the step.
    pub reward: f64,
    /// The task ended the episode (by default: the vehicle left the flight envelope, or the
    /// integration failed).
    pub terminated: bool,
    /// The time limit was reached.
    pub truncated: bool,
    /// Why the integration failed, if it did (the state is the last good one).
    pub failure: Option<String>,
    /// The vehicle part that touched a surface ("rotor 2", "base"), if one did: the default
    /// task terminates the episode then.
    pub collision: Option<String>,
}

/// One environment: a [`SteppedSystem`] judged by a [`Task`], with the episode's parameters
/// drawn from its own random stream, and the realism options' sensor and action delay line
/// between the system and the agent.
#[derive(Clone, Debug)]
pub struct TaskEnv {
    template: Arc<WallContactTask>,
    task: Arc<dyn Task>,
    system: SteppedSystem,
    params: EpisodeParameters,
    rng: Uniform,
    realism_rng: Uniform,
    sensor: Option<Sensor>,
    queue: ActionQueue,
    acting: Vec<f64>,
    /// What the action delay line holds at a reset: the commands of the reset state in
    /// setpoint mode (tip and force references zero), the hover thrusts in actuator mode.
    neutral: Vec<f64>,
    obs: Vec<f64>,
}

/// The realism stream of seed `seed`: apart from the parameters' stream, so that switching
/// an option on leaves the episodes' draws as they were.
fn realism_stream(seed: u64) -> Uniform {
    Uniform::new(seed ^ 0x9E37_79B9_7F4A_7C15)
}

impl TaskEnv {
    /// An environment of `template` judged by its built-in reward, with random stream
    /// `seed`, reset to its first episode.
    pub fn new(template: Arc<WallContactTask>, seed: u64) -> Result<Self> {
        let task = Arc::new(WallContactReward {
            weights: template.config.reward,
            neutral_action: template.neutral_action(),
            termination_penalty: template.config.termination_penalty(),
        });
        Self::with_task(template, task, seed)
    }

    /// An environment of `template` judged by `task` (reward and termination) instead of the
    /// built-in reward.
    pub fn with_task(
        template: Arc<WallContactTask>,
        task: Arc<dyn Task>,
        seed: u64,
    ) -> Result<Self> {
        let system = SteppedSystem::new(template.sys.clone(), &template.config, &template.initial)?;
        let r = &template.config.realism;
        let n = template.sys.model().n_joints();
        let mut env = Self {
            params: template.parameters([0.5; 3], &Overrides::default())?,
            rng: Uniform::new(seed),
            realism_rng: realism_stream(seed),
            sensor: r.sensor_on().then(|| Sensor::new(r, n)),
            queue: ActionQueue::new(r.action_delay),
            acting: Vec::with_capacity(template.action_dim()),
            neutral: match template.config.action_mode {
                ActionMode::Setpoint => vec![-1.0; 2],
                ActionMode::Actuators => template.neutral_action(),
            },
            obs: vec![0.0; template.observation_dim()],
            system,
            task,
            template,
        };
        env.reset(None, &Overrides::default())?;
        Ok(env)
    }

    /// The task's template (scenario, settings, dimensions).
    pub fn task(&self) -> &Arc<WallContactTask> {
        &self.template
    }

    /// The stepped system.
    pub fn system(&self) -> &SteppedSystem {
        &self.system
    }

    /// Starts an episode: with `seed`, the random streams restart from it; the wall distance,
    /// stiffness and F_d are drawn (in this order, always all three) and then overridden;
    /// the plant's randomisation, if on, is drawn from the realism stream.
    pub fn reset(&mut self, seed: Option<u64>, overrides: &Overrides) -> Result<()> {
        if let Some(s) = seed {
            self.rng = Uniform::new(s);
            self.realism_rng = realism_stream(s);
        }
        let u = [self.rng.next(), self.rng.next(), self.rng.next()];
        let p = self.template.parameters(u, overrides)?;
        let wall = self.template.episode_wall(p.wall_distance, p.stiffness)?;
        self.params = p;
        let randomize = &self.template.config.realism.randomize;
        if !randomize.is_off() {
            let f = randomize.draw(&mut self.realism_rng);
            self.system.randomize(f)?;
        }
        self.system.restart(&self.template.initial, wall)?;
        self.queue.restart(&self.neutral);
        self.true_observation();
        if let Some(s) = &mut self.sensor {
            s.restart(&mut self.realism_rng, &mut self.obs);
        }
        self.clip_observation();
        Ok(())
    }

    /// The parameters of the current episode.
    pub fn parameters(&self) -> EpisodeParameters {
        self.params
    }

    /// Time since the episode started (s).
    pub fn time(&self) -> f64 {
        self.system.time()
    }

    /// The vehicle part inside a surface checked against the vehicle at the current state
    /// ("rotor 2", "base"), if any.
    pub fn collision(&self) -> Option<String> {
        self.system.collision().map(|p| p.to_string())
    }

    /// The measured contact force at the current state (N), without sensor noise.
    pub fn contact_force(&self) -> f64 {
        self.system.contact_force()
    }

    /// The current state: closed loop (setpoint mode) or plant (actuator mode).
    pub fn state(&self) -> &[f64] {
        self.system.state()
    }

    /// Writes the observation (see the module documentation) into `out`.
    pub fn observe(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.obs);
    }

    /// The true observation of the current state into `self.obs`.
    fn true_observation(&mut self) {
        let out = &mut self.obs;
        let np = self.system.closed_loop().model().n_state();
        let x = self.system.state();
        out[..np].copy_from_slice(&x[..np]);
        let s = self.system.station(self.system.time());
        for k in 0..3 {
            out[3 + k] -= s[k];
        }
        out[np] = self.system.contact_force();
        out[np + 1] = self.params.force_desired;
    }

    /// Clips the observation to the template's bounds.
    fn clip_observation(&mut self) {
        let (lo, hi) = &self.template.bounds;
        for ((o, l), h) in self.obs.iter_mut().zip(lo).zip(hi) {
            *o = o.clamp(*l, *h);
        }
    }

    /// The integrator's work since the environment was made (steps, evaluations).
    pub fn stats(&self) -> Stats {
        self.system.stats()
    }

    /// Holds `action` (entries in [−1, 1], clipped) for one control period (with an action
    /// delay, the action of that many periods ago acts). Errors only for an action of the
    /// wrong length or with a value that is not finite; a failing integration terminates the
    /// episode instead (see [`StepOutcome::failure`]).
    pub fn step(&mut self, action: &[f64]) -> Result<StepOutcome> {
        check_action(action, self.template.action_dim())?;
        self.queue.pass(action, &mut self.acting);
        self.system.command(&self.acting)?;
        let failure = self.system.advance();
        let sys = &self.system;
        let t = sys.time();
        let s = sys.station(t);
        let x = sys.state();
        let step = Transition {
            mode: self.template.config.action_mode,
            time: t,
            control_period: sys.control_period(),
            state: x,
            station_error: [0, 1, 2].map(|k| x[3 + k] - s[k]),
            contact_force: sys.contact_force(),
            parameters: &self.params,
            action: sys.action(),
            out_of_envelope: sys.out_of_envelope(),
            failed: failure.is_some(),
            collision: sys.collision(),
        };
        let terminated = self.task.terminated(&step);
        let outcome = StepOutcome {
            reward: self.task.reward(&step, terminated),
            terminated,
            truncated: sys.steps() >= self.template.config.max_steps(),
            failure,
            collision: step.collision.map(|p| p.to_string()),
        };
        let dt = sys.control_period();
        self.true_observation();
        if let Some(s) = &mut self.sensor {
            s.read(&mut self.realism_rng, dt, &mut self.obs);
        }
        self.clip_observation();
        Ok(outcome)
    }

    /// The side view (x–z plane) of the vehicle, arm, wall and contact force.
    pub fn side_view(&self) -> SideView {
        self.system.side_view(self.params.force_desired)
    }
}

/// Checks an action's length and values.
pub(crate) fn check_action(action: &[f64], dim: usize) -> Result<()> {
    if action.len() != dim {
        return Err(Error::input(
            "action",
            format!("needs {dim} entries (got {})", action.len()),
        ));
    }
    if let Some(k) = action.iter().position(|v| !v.is_finite()) {
        return Err(Error::input(
            "action",
            format!("entry {k} must be finite (got {})", action[k]),
        ));
    }
    Ok(())
}
