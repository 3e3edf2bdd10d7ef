//! One wall-contact environment: reset with drawn parameters, step a control period.

use super::config::{ActionMode, EpisodeParameters, Overrides, TaskConfig};
use super::plant::{PlantBuffers, contact_force, plant_rhs};
use super::random::Uniform;
use crate::closed_loop::{
    ClosedLoop, ClosedLoopWorkspace, Envelope, EnvelopeLimits, ImpedanceMode, JointReferenceMode,
};
use crate::control::Signal;
use crate::dynamics::{frame_in_base, joint_transforms};
use crate::environment::Wall;
use crate::error::{Error, Result};
use crate::ode::{Control, Dopri5, Observer, Options, Stats, StepView, Tolerance};
use crate::output::SideView;
use crate::scenario::Scenario;
use crate::spatial::Vec3;
use crate::spatial::products::mat_vec;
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

fn station_at(position: &[Signal; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| position[k].eval(t)[0])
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
    /// The vehicle left the flight envelope, or the integration failed.
    pub terminated: bool,
    /// The time limit was reached.
    pub truncated: bool,
    /// Why the integration failed, if it did (the state is the last good one).
    pub failure: Option<String>,
}

/// One environment: its own copy of the closed loop (with the episode's wall), integrator,
/// state and random stream.
#[derive(Clone, Debug)]
pub struct TaskEnv {
    task: Arc<WallContactTask>,
    sys: ClosedLoop,
    ws: ClosedLoopWorkspace<f64>,
    plant: PlantBuffers,
    solver: Dopri5,
    x: Vec<f64>,
    steps: u64,
    h: Option<f64>,
    params: EpisodeParameters,
    rng: Uniform,
    thrusts: Vec<f64>,
    torques: Vec<f64>,
    force: f64,
}

impl TaskEnv {
    /// An environment of `task` with random stream `seed`, reset to its first episode.
    pub fn new(task: Arc<WallContactTask>, seed: u64) -> Result<Self> {
        let sys = task.sys.clone();
        let n = task.initial.len();
        let c = &task.config;
        let solver = Dopri5::new(
            n,
            Options {
                rtol: Tolerance::Scalar(c.rtol),
                atol: Tolerance::Scalar(c.atol),
                max_steps: 100_000,
                ..Options::default()
            },
        );
        let mut env = Self {
            ws: ClosedLoopWorkspace::new(&sys),
            plant: PlantBuffers::new(&sys),
            thrusts: vec![0.0; sys.plant().rotors().len()],
            torques: vec![0.0; sys.model().n_joints()],
            x: task.initial.clone(),
            steps: 0,
            h: None,
            params: task.parameters([0.5; 3], &Overrides::default())?,
            rng: Uniform::new(seed),
            force: 0.0,
            solver,
            sys,
            task,
        };
        env.reset(None, &Overrides::default())?;
        Ok(env)
    }

    /// The task.
    pub fn task(&self) -> &Arc<WallContactTask> {
        &self.task
    }

    /// Starts an episode: with `seed`, the random stream restarts from it; the wall distance,
    /// stiffness and F_d are drawn (in this order, always all three) and then overridden.
    pub fn reset(&mut self, seed: Option<u64>, overrides: &Overrides) -> Result<()> {
        if let Some(s) = seed {
            self.rng = Uniform::new(s);
        }
        let u = [self.rng.next(), self.rng.next(), self.rng.next()];
        let p = self.task.parameters(u, overrides)?;
        self.sys
            .set_wall(Some(self.task.episode_wall(p.wall_distance, p.stiffness)?));
        self.params = p;
        if self.task.config.action_mode == ActionMode::Setpoint {
            let c = self.sys.controller_mut();
            c.set_tip_reference(std::array::from_fn(|_| Signal::constant(0.0)))?;
            c.set_force_reference(0.0)?;
        }
        self.thrusts.fill(0.0);
        self.torques.fill(0.0);
        self.x.copy_from_slice(&self.task.initial);
        self.steps = 0;
        self.h = None;
        self.force = self.measure();
        Ok(())
    }

    /// The parameters of the current episode.
    pub fn parameters(&self) -> EpisodeParameters {
        self.params
    }

    /// Time since the episode started (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.task.config.control_period
    }

    /// The measured contact force at the current state (N).
    pub fn contact_force(&self) -> f64 {
        self.force
    }

    /// The current state: closed loop (setpoint mode) or plant (actuator mode).
    pub fn state(&self) -> &[f64] {
        &self.x
    }

    /// Writes the observation (see the module documentation) into `out`.
    pub fn observe(&self, out: &mut [f64]) {
        let np = self.sys.model().n_state();
        out[..np].copy_from_slice(&self.x[..np]);
        let s = station_at(&self.sys.controller().references().position, self.time());
        for k in 0..3 {
            out[3 + k] -= s[k];
        }
        out[np] = self.force;
        out[np + 1] = self.params.force_desired;
    }

    /// The contact force at the current state, from the kinematics.
    fn measure(&mut self) -> f64 {
        contact_force(&self.sys, &mut self.plant, &self.x)
    }

    /// The integrator's work since the environment was made (steps, evaluations).
    pub fn stats(&self) -> Stats {
        self.solver.stats()
    }

    /// Holds `action` (entries in [−1, 1], clipped) for one control period. Errors only for
    /// an action of the wrong length or with a value that is not finite; a failing
    /// integration terminates the episode instead (see [`StepOutcome::failure`]).
    pub fn step(&mut self, action: &[f64]) -> Result<StepOutcome> {
        check_action(action, self.task.action_dim())?;
        let cost = self.apply(action)?;
        let task = self.task.clone();
        let c = &task.config;
        let t0 = self.time();
        let t1 = (self.steps + 1) as f64 * c.control_period;
        self.solver.set_initial_step(self.h);
        let failure = self.integrate(t0, t1).err();
        self.h = Some(self.solver.last_step_size().abs()).filter(|h| *h > 0.0);
        self.steps += 1;
        let t = self.time();
        self.force = self.measure();
        let w = &c.reward;
        let s = station_at(&self.sys.controller().references().position, t);
        let station_error: f64 = (0..3).map(|k| (self.x[3 + k] - s[k]).powi(2)).sum();
        let reward = -(w.force * (self.force - self.params.force_desired).powi(2)
            + w.station * station_error
            + w.action * cost);
        let out = Envelope::of(&self.sys).violation(t, &self.x).is_some();
        Ok(StepOutcome {
            reward,
            terminated: out || failure.is_some(),
            truncated: self.steps >= c.max_steps(),
            failure,
        })
    }

    /// Sets the commands of `action` (clipped to [−1, 1]); returns `|a|²` of the clipped action.
    fn apply(&mut self, action: &[f64]) -> Result<f64> {
        let a = |k: usize| action[k].clamp(-1.0, 1.0);
        let c = &self.task.config;
        match c.action_mode {
            ActionMode::Setpoint => {
                let tip = [c.tip_range * 0.5 * (a(0) + 1.0), 0.0, 0.0];
                let cascade = self.sys.controller_mut();
                cascade.set_tip_reference(tip.map(Signal::constant))?;
                cascade.set_force_reference(c.force_range * 0.5 * (a(1) + 1.0))?;
            }
            ActionMode::Actuators => {
                let nr = self.thrusts.len();
                let f_max = self.sys.plant().rotors().f_max();
                for k in 0..nr {
                    self.thrusts[k] = f_max * 0.5 * (a(k) + 1.0);
                }
                for k in 0..self.torques.len() {
                    self.torques[k] = c.max_joint_torque * a(nr + k);
                }
            }
        }
        Ok((0..action.len()).map(|k| a(k) * a(k)).sum())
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
            ..
        } = self;
        let r = match self.task.config.action_mode {
            ActionMode::Setpoint => {
                let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
                    sys.rhs(t, y, dy, ws).map_err(|e| e.to_string())
                };
                solver.integrate(&mut rhs, t0, x, t1, &mut [], &mut NoDense)
            }
            ActionMode::Actuators => {
                let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| {
                    plant_rhs(sys, plant, thrusts, torques, y, dy)
                        .map(|_| ())
                        .map_err(|e| e.to_string())
                };
                solver.integrate(&mut rhs, t0, x, t1, &mut [], &mut NoDense)
            }
        };
        r.map(|_| ()).map_err(|e| e.to_string())
    }

    /// The side view (x–z plane) of the vehicle, arm, wall and contact force.
    pub fn side_view(&self) -> SideView {
        let m = &self.sys.model();
        let mut d = crate::dynamics::Workspace::<f64>::new(m);
        joint_transforms(m, &mut d, &self.x[..m.nv()]);
        let pos = Vec3::new(self.x[3], self.x[4], self.x[5]);
        let rot = d.rotation();
        let world = |r: &Vec3<f64>| {
            let p = pos + mat_vec(&rot, r);
            [p[0], p[2]]
        };
        let origin = |b: usize| -> Vec3<f64> {
            if b == 0 {
                Vec3::zeros()
            } else {
                let x = d.body_from_base(b);
                x.trans
            }
        };
        let mut links: Vec<[[f64; 2]; 2]> = (1..m.n_bodies())
            .map(|b| [world(&origin(m.parent(b))), world(&origin(b))])
            .collect();
        let tip_frame = self.sys.tip_frame();
        let tip = world(&frame_in_base(m, &d, tip_frame));
        links.push([world(&origin(m.frames[tip_frame].body)), tip]);
        let rotors = self
            .sys
            .plant()
            .rotors()
            .rotors()
            .iter()
            .map(|r| world(&Vec3::new(r.position[0], r.position[1], r.position[2])))
            .collect();
        let (wall_point, wall_normal) = self
            .sys
            .plant()
            .wall()
            .map(|w| {
                let (p, n) = (w.point(), w.normal());
                ([p[0], p[2]], [n[0], n[2]])
            })
            .unwrap_or(([f64::INFINITY, 0.0], [-1.0, 0.0]));
        let s = station_at(&self.sys.controller().references().position, self.time());
        SideView {
            centre: [s[0], s[2]],
            body: world(&Vec3::zeros()),
            rotors,
            links,
            tip,
            wall_point,
            wall_normal,
            contact_force: self.force,
            force_desired: self.params.force_desired,
            time: self.time(),
        }
    }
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
