//! The task's settings: action mode, control period, parameter ranges, reward weights.

use super::realism::Realism;
use crate::error::{Error, Result, check_positive};

/// What the agent commands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActionMode {
    /// Tip reference and force reference; the built-in controllers fly the vehicle.
    Setpoint,
    /// Rotor thrusts and joint torques; the plant alone.
    Actuators,
}

impl ActionMode {
    /// Parses `"setpoint"` or `"actuators"`.
    pub fn parse(s: &str) -> Result<Self> {
        match s {
            "setpoint" => Ok(ActionMode::Setpoint),
            "actuators" => Ok(ActionMode::Actuators),
            _ => Err(Error::input(
                "action_mode",
                format!("must be \"setpoint\" or \"actuators\" (got \"{s}\")"),
            )),
        }
    }

    /// The mode's name.
    pub fn name(self) -> &'static str {
        match self {
            ActionMode::Setpoint => "setpoint",
            ActionMode::Actuators => "actuators",
        }
    }
}

/// A closed interval `[lo, hi]` a parameter is drawn from, uniformly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// Lower end.
    pub lo: f64,
    /// Upper end (≥ `lo`).
    pub hi: f64,
}

impl Range {
    /// The range `[1, 1]`: a factor that does not vary.
    pub const ONE: Range = Range { lo: 1.0, hi: 1.0 };

    /// Checks `0 < lo ≤ hi` (finite), naming `field`.
    pub fn validate(&self, field: &str) -> Result<()> {
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo > 0.0 && self.lo <= self.hi) {
            return Err(Error::input(
                field,
                format!(
                    "needs 0 < low <= high, finite (got [{}, {}])",
                    self.lo, self.hi
                ),
            ));
        }
        Ok(())
    }

    /// The point at fraction `u ∈ [0, 1)` of the interval.
    pub fn at(&self, u: f64) -> f64 {
        self.lo + (self.hi - self.lo) * u
    }
}

/// Weights of the built-in reward. Every term is a cost rate (per second), so that returns
/// do not depend on the control period: a step of length `dt` earns
/// `r = −scale · (dt · min(c, max_cost_rate) + [terminated] · termination_penalty)` with
/// `c = w_f |ε| + w_b (1 − exp(−(ε/β)²)) + w_s |p − p_s|² + w_θ (φ² + θ²) + w_a |a − a₀|²/n`,
/// `ε = (f − F_d)/F_d` the relative force error and `a₀` the neutral action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardWeights {
    /// w_f (1/s): on the relative force error |ε| (default 1).
    pub force: f64,
    /// w_b (1/s): paid in full outside the tolerance band |ε| ≲ β, smoothly (default 2).
    pub band: f64,
    /// β: the tolerance band's relative width (default 0.02).
    pub band_width: f64,
    /// w_s (1/(m² s)): on the station error (default 100).
    pub station: f64,
    /// w_θ (1/(rad² s)): on roll² + pitch² (default 1).
    pub attitude: f64,
    /// w_a (1/s): on the mean square of the action's distance from the neutral action
    /// (hover thrusts in actuator mode, zeros in setpoint mode; default 0.1).
    pub action: f64,
    /// C (1/s): the cost rate is clipped here, so every step's reward lies in
    /// `[−scale · C · dt, 0]` (default 10).
    pub max_cost_rate: f64,
    /// Paid once when the task terminates an episode; None: `C × time_limit`, the most a
    /// whole surviving episode can cost, so ending early never pays.
    pub termination_penalty: Option<f64>,
    /// Multiplies every reward (default 1).
    pub scale: f64,
}

impl Default for RewardWeights {
    fn default() -> Self {
        Self {
            force: 1.0,
            band: 2.0,
            band_width: 0.02,
            station: 100.0,
            attitude: 1.0,
            action: 0.1,
            max_cost_rate: 10.0,
            termination_penalty: None,
            scale: 1.0,
        }
    }
}

/// Settings of the wall-contact task ([`TaskConfig::for_wall`] gives the defaults for a wall
/// at a given distance and stiffness).
#[derive(Clone, Debug, PartialEq)]
pub struct TaskConfig {
    /// Action mode.
    pub action_mode: ActionMode,
    /// Control period (s): the action is held this long per step (default 0.01).
    pub control_period: f64,
    /// Episode length (s) at which an episode is truncated (default 10).
    pub time_limit: f64,
    /// Distance from the station to the wall along its normal (m); default 0.7–1.3 × the
    /// scenario's.
    pub wall_distance: Range,
    /// Wall stiffness k_e (N/m); default 0.5–5 × the scenario's.
    pub stiffness: Range,
    /// Desired normal force F_d (N); default 0.5–2 N.
    pub force: Range,
    /// Reward weights.
    pub reward: RewardWeights,
    /// Largest distance from the station before the episode terminates (m; default 0.5).
    pub max_position_error: f64,
    /// Largest joint torque in actuator mode (N·m; default 0.5).
    pub max_joint_torque: f64,
    /// Setpoint mode: the tip reference spans `[0, tip_range]` (m; default 2 × the largest
    /// wall distance).
    pub tip_range: f64,
    /// Setpoint mode: the force reference spans `[0, force_range]` (N; default 2 × the
    /// largest F_d).
    pub force_range: f64,
    /// Relative tolerance of the integrator (default 1e-5).
    pub rtol: f64,
    /// Absolute tolerance of the integrator (default 1e-7).
    pub atol: f64,
    /// Sensor noise and bias, delays, motor lag and randomisation (all off by default).
    pub realism: Realism,
}

impl TaskConfig {
    /// The defaults for a scenario whose wall lies `distance` from the station with
    /// stiffness `stiffness`.
    pub fn for_wall(action_mode: ActionMode, distance: f64, stiffness: f64) -> Self {
        let wall_distance = Range {
            lo: 0.7 * distance,
            hi: 1.3 * distance,
        };
        let force = Range { lo: 0.5, hi: 2.0 };
        Self {
            action_mode,
            control_period: 0.01,
            time_limit: 10.0,
            wall_distance,
            stiffness: Range {
                lo: 0.5 * stiffness,
                hi: 5.0 * stiffness,
            },
            force,
            reward: RewardWeights::default(),
            max_position_error: 0.5,
            max_joint_torque: 0.5,
            tip_range: 2.0 * wall_distance.hi,
            force_range: 2.0 * force.hi,
            rtol: 1e-5,
            atol: 1e-7,
            realism: Realism::default(),
        }
    }

    /// Checks every field; errors name it.
    pub fn validate(&self) -> Result<()> {
        check_positive("control_period", self.control_period)?;
        check_positive("time_limit", self.time_limit)?;
        if self.time_limit < self.control_period {
            return Err(Error::input(
                "time_limit",
                format!(
                    "must be at least one control period ({} s; got {})",
                    self.control_period, self.time_limit
                ),
            ));
        }
        self.wall_distance.validate("wall_distance")?;
        self.stiffness.validate("stiffness")?;
        self.force.validate("force")?;
        let r = &self.reward;
        for (name, w) in [
            ("reward_weights.force", r.force),
            ("reward_weights.band", r.band),
            ("reward_weights.station", r.station),
            ("reward_weights.attitude", r.attitude),
            ("reward_weights.action", r.action),
            (
                "reward_weights.termination_penalty",
                r.termination_penalty.unwrap_or(0.0),
            ),
            ("reward_scale", r.scale),
        ] {
            crate::error::check_non_negative(name, w)?;
        }
        check_positive("reward_weights.band_width", r.band_width)?;
        check_positive("reward_weights.max_cost_rate", r.max_cost_rate)?;
        check_positive("max_position_error", self.max_position_error)?;
        check_positive("max_joint_torque", self.max_joint_torque)?;
        check_positive("tip_range", self.tip_range)?;
        check_positive("force_range", self.force_range)?;
        if !(self.rtol.is_finite() && self.rtol > 0.0 && self.rtol < 1.0) {
            return Err(Error::input(
                "rtol",
                format!("must be in (0, 1) (got {})", self.rtol),
            ));
        }
        check_positive("atol", self.atol)?;
        self.realism.validate()?;
        if self.action_mode == ActionMode::Setpoint && self.realism.motor_time_constant.is_some() {
            return Err(Error::input(
                "motor_time_constant",
                "actuator mode only (in setpoint mode the scenario's rotors.motor_time_constant applies)",
            ));
        }
        if self.action_mode == ActionMode::Actuators
            && self.realism.motor_time_constant.is_none()
            && self.realism.randomize.motor_time_constant != Range::ONE
        {
            return Err(Error::input(
                "randomize.motor_time_constant",
                "needs motor_time_constant",
            ));
        }
        Ok(())
    }

    /// The penalty of a terminated episode (see [`RewardWeights::termination_penalty`]).
    pub fn termination_penalty(&self) -> f64 {
        self.reward
            .termination_penalty
            .unwrap_or(self.reward.max_cost_rate * self.time_limit)
    }

    /// Number of control periods in an episode.
    pub fn max_steps(&self) -> u64 {
        (self.time_limit / self.control_period - 1e-9).ceil() as u64
    }
}

/// The parameters of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeParameters {
    /// Station-to-wall distance along the wall normal (m).
    pub wall_distance: f64,
    /// Wall stiffness k_e (N/m).
    pub stiffness: f64,
    /// Desired normal force F_d (N).
    pub force_desired: f64,
}

/// Values that replace the drawn parameters of an episode (`reset(options=…)` in Python).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Station-to-wall distance (m).
    pub wall_distance: Option<f64>,
    /// Wall stiffness (N/m).
    pub stiffness: Option<f64>,
    /// Desired force (N).
    pub force_desired: Option<f64>,
}

impl Overrides {
    /// Applies the overrides to drawn parameters, checking them (errors name the field).
    pub fn apply(&self, drawn: EpisodeParameters) -> Result<EpisodeParameters> {
        let pick = |field: &str, v: Option<f64>, d: f64| match v {
            Some(v) => check_positive(field, v).map(|_| v),
            None => Ok(d),
        };
        Ok(EpisodeParameters {
            wall_distance: pick("wall_distance", self.wall_distance, drawn.wall_distance)?,
            stiffness: pick("stiffness", self.stiffness, drawn.stiffness)?,
            force_desired: pick("force_desired", self.force_desired, drawn.force_desired)?,
        })
    }
}
