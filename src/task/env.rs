//! The task's template and one environment: a stepped system, a task judging it, and the
//! episode's parameters drawn from a seeded stream.

use super::config::{ActionMode, EpisodeParameters, Overrides, TaskConfig};
use super::random::Uniform;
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
}

impl WallContactTask {
    /// The default settings for `sc` in `mode` (ranges around the scenario's wall).
    pub fn default_config(sc: &Scenario, mode: ActionMode) -> Result<TaskConfig> {
        let wall = scenario_wall(sc)?;
        let station = station_at(&sc.references.position, 0.0);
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
        sc.envelope = EnvelopeLimits {
            max_tilt: sc.envelope.max_tilt,
            max_position_error: config.max_position_error,
        };
        if config.action_mode == ActionMode::Setpoint {
            if let JointReferenceMode::Direct(_) = sc.options.joint_reference {
                return Err(Error::input(
                    "controller.joint_reference",
                    "setpoint mode commands the tip: it needs \"inverse-kinematics\" (or use action_mode = \"actuators\")",
                ));
            }
            sc.options.impedance = ImpedanceMode::Force { f_d: 0.0 };
            sc.references.tip = std::array::from_fn(|_| Signal::constant(0.0));
        }
        if config.action_mode == ActionMode::Actuators {
            // the agent commands the thrusts themselves
            sc.rotors = sc.rotors.with_motor_lag(None)?;
        }
        sc.validate()?;
        let sys = sc.closed_loop(None)?;
        let plant = sc.initial_plant_state();
        let initial = match config.action_mode {
            ActionMode::Setpoint => sys.initial_state(&plant),
            ActionMode::Actuators => plant,
        };
        Ok(Self {
            config,
            sys,
            initial,
            wall,
        })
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

    /// Number of observation entries: the plant state, the contact force and F_d.
    pub fn observation_dim(&self) -> usize {
        self.sys.model().n_state() + 2
    }

    /// Names of the observation entries (`x` stands for `x − x_s`, and so on).
    pub fn observation_names(&self) -> Vec<String> {
        let mut v = self.sys.model().state_names();
        v.push("contact_force".into());
        v.push("force_desired".into());
        v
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
    sc.wall.ok_or_else(|| {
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
}

/// One environment: a [`SteppedSystem`] judged by a [`Task`], with the episode's parameters
/// drawn from its own random stream.
#[derive(Clone, Debug)]
pub struct TaskEnv {
    template: Arc<WallContactTask>,
    task: Arc<dyn Task>,
    system: SteppedSystem,
    params: EpisodeParameters,
    rng: Uniform,
}

impl TaskEnv {
    /// An environment of `template` judged by its built-in reward, with random stream
    /// `seed`, reset to its first episode.
    pub fn new(template: Arc<WallContactTask>, seed: u64) -> Result<Self> {
        let task = Arc::new(WallContactReward {
            weights: template.config.reward,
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
        let system = SteppedSystem::new(template.sys.clone(), &template.config, &template.initial);
        let mut env = Self {
            params: template.parameters([0.5; 3], &Overrides::default())?,
            rng: Uniform::new(seed),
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

    /// Starts an episode: with `seed`, the random stream restarts from it; the wall distance,
    /// stiffness and F_d are drawn (in this order, always all three) and then overridden.
    pub fn reset(&mut self, seed: Option<u64>, overrides: &Overrides) -> Result<()> {
        if let Some(s) = seed {
            self.rng = Uniform::new(s);
        }
        let u = [self.rng.next(), self.rng.next(), self.rng.next()];
        let p = self.template.parameters(u, overrides)?;
        let wall = self.template.episode_wall(p.wall_distance, p.stiffness)?;
        self.params = p;
        self.system.restart(&self.template.initial, wall)?;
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

    /// The measured contact force at the current state (N).
    pub fn contact_force(&self) -> f64 {
        self.system.contact_force()
    }

    /// The current state: closed loop (setpoint mode) or plant (actuator mode).
    pub fn state(&self) -> &[f64] {
        self.system.state()
    }

    /// Writes the observation (see the module documentation) into `out`.
    pub fn observe(&self, out: &mut [f64]) {
        let np = self.system.closed_loop().model().n_state();
        let x = self.system.state();
        out[..np].copy_from_slice(&x[..np]);
        let s = self.system.station(self.time());
        for k in 0..3 {
            out[3 + k] -= s[k];
        }
        out[np] = self.system.contact_force();
        out[np + 1] = self.params.force_desired;
    }

    /// The integrator's work since the environment was made (steps, evaluations).
    pub fn stats(&self) -> Stats {
        self.system.stats()
    }

    /// Holds `action` (entries in [−1, 1], clipped) for one control period. Errors only for
    /// an action of the wrong length or with a value that is not finite; a failing
    /// integration terminates the episode instead (see [`StepOutcome::failure`]).
    pub fn step(&mut self, action: &[f64]) -> Result<StepOutcome> {
        check_action(action, self.template.action_dim())?;
        self.system.command(action)?;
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
        };
        Ok(StepOutcome {
            reward: self.task.reward(&step),
            terminated: self.task.terminated(&step),
            truncated: sys.steps() >= self.template.config.max_steps(),
            failure,
        })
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
