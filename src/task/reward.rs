//! The task proper: what a step earns and when an episode terminates, behind the [`Task`]
//! trait so that a user can replace it without touching the physics or the batching.

use super::config::{ActionMode, EpisodeParameters, RewardWeights};
use crate::plant::Part;

/// What one control period did, as a task judges it.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// Action mode of the environment.
    pub mode: ActionMode,
    /// Time at the end of the step (s).
    pub time: f64,
    /// Control period (s).
    pub control_period: f64,
    /// State at the end of the step (plant state first, then any controller states).
    pub state: &'a [f64],
    /// Position minus the station, at the end of the step (m).
    pub station_error: [f64; 3],
    /// Measured contact force at the end of the step (N).
    pub contact_force: f64,
    /// The episode's parameters (F_d among them).
    pub parameters: &'a EpisodeParameters,
    /// The action as applied (clipped to [−1, 1]).
    pub action: &'a [f64],
    /// The vehicle left the flight envelope.
    pub out_of_envelope: bool,
    /// The integration failed (the state is the last good one).
    pub failed: bool,
    /// The vehicle part that touched a surface checked against the vehicle, if any.
    pub collision: Option<Part>,
}

/// Reward and termination of an environment; the truncation at the time limit is the
/// episode's, not the task's.
pub trait Task: std::fmt::Debug + Send + Sync {
    /// The reward of a step; `terminated` is this task's verdict on the same step.
    fn reward(&self, step: &Transition<'_>, terminated: bool) -> f64;

    /// Whether the episode ends at this step (default: leaving the envelope, a failed
    /// integration, or a rotor or the base touching a surface).
    fn terminated(&self, step: &Transition<'_>) -> bool {
        step.out_of_envelope || step.failed || step.collision.is_some()
    }
}

/// The built-in wall-contact reward: a cost rate (per second) of force error, attitude,
/// station error and effort, clipped at [`RewardWeights::max_cost_rate`], paid per control
/// period, plus a termination penalty that makes any ended episode worse than any episode
/// that reaches the time limit (see the module documentation of [`crate::task`]).
#[derive(Clone, Debug, PartialEq)]
pub struct WallContactReward {
    /// The weights.
    pub weights: RewardWeights,
    /// The neutral action effort is measured from (hover thrusts in actuator mode, zeros in
    /// setpoint mode).
    pub neutral_action: Vec<f64>,
    /// The termination penalty (the weights' own, or `max_cost_rate × time_limit`).
    pub termination_penalty: f64,
}

impl WallContactReward {
    /// The cost rate (1/s) of a step, before the clip.
    pub fn cost_rate(&self, s: &Transition<'_>) -> f64 {
        let w = &self.weights;
        let f_d = s.parameters.force_desired;
        let rel = (s.contact_force - f_d) / f_d;
        let band = 1.0 - (-(rel / w.band_width).powi(2)).exp();
        let station: f64 = s.station_error.iter().map(|e| e * e).sum();
        let tilt = s.state[0] * s.state[0] + s.state[1] * s.state[1];
        let n = s.action.len().max(1) as f64;
        let effort: f64 = s
            .action
            .iter()
            .zip(&self.neutral_action)
            .map(|(a, a0)| (a - a0) * (a - a0))
            .sum::<f64>()
            / n;
        w.force * rel.abs()
            + w.band * band
            + w.station * station
            + w.attitude * tilt
            + w.action * effort
    }
}

impl Task for WallContactReward {
    fn reward(&self, s: &Transition<'_>, terminated: bool) -> f64 {
        let w = &self.weights;
        let cost = s.control_period * self.cost_rate(s).min(w.max_cost_rate);
        let penalty = if terminated {
            self.termination_penalty
        } else {
            0.0
        };
        -w.scale * (cost + penalty)
    }
}
