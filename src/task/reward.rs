//! The task proper: what a step earns and when an episode terminates, behind the [`Task`]
//! trait so that a user can replace it without touching the physics or the batching.

use super::config::{ActionMode, EpisodeParameters, RewardWeights};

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
}

/// Reward and termination of an environment; the truncation at the time limit is the
/// episode's, not the task's.
pub trait Task: std::fmt::Debug + Send + Sync {
    /// The reward of a step.
    fn reward(&self, step: &Transition<'_>) -> f64;

    /// Whether the episode ends at this step (default: leaving the envelope, or a failed
    /// integration).
    fn terminated(&self, step: &Transition<'_>) -> bool {
        step.out_of_envelope || step.failed
    }
}

/// The built-in wall-contact reward `r = −(w_f (f − F_d)² + w_s |p − p_s|² + w_a |a|²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContactReward {
    /// The weights.
    pub weights: RewardWeights,
}

impl Task for WallContactReward {
    fn reward(&self, s: &Transition<'_>) -> f64 {
        let w = &self.weights;
        let station: f64 = s.station_error.iter().map(|e| e * e).sum();
        let effort: f64 = s.action.iter().map(|a| a * a).sum();
        -(w.force * (s.contact_force - s.parameters.force_desired).powi(2)
            + w.station * station
            + w.action * effort)
    }
}
