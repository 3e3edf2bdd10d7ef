//! The run summary (`summary.json`).

pub use super::limits::LimitReached;
use serde::Serialize;

/// What a simulation run measured. Angles in rad, forces in N, lengths in m.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// Simulated duration (s).
    pub t_end: f64,
    /// Accepted integrator steps.
    pub steps_accepted: usize,
    /// Rejected integrator steps.
    pub steps_rejected: usize,
    /// Right-hand-side evaluations of the integrator.
    pub rhs_evals: usize,
    /// Wall-clock time of the run (s).
    pub wall_time_s: f64,
    /// First wall contact (s), located as an integrator event; null without contact.
    pub contact_onset_s: Option<f64>,
    /// Every contact onset and exit time (s), in order.
    pub contact_events_s: Vec<f64>,
    /// The first touch of each vehicle part (rotor disc, base) on a surface checked against
    /// the vehicle, in order; absent when none touched.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub collisions: Vec<Collision>,
    /// Contact force at t_end.
    pub contact_force_final: f64,
    /// Pitch θ at t_end.
    pub pitch_final: f64,
    /// Distance of the vehicle from its position reference at t_end.
    pub position_error_final: f64,
    /// Largest distance from the position reference over the run.
    pub max_position_error: f64,
    /// Largest |joint angle| (first joint).
    pub max_joint_angle: f64,
    /// Time-weighted RMS of the pitch over the whole run.
    pub pitch_rms: f64,
    /// Largest |pitch|.
    pub max_abs_pitch: f64,
    /// Whether any rotor hit its speed limits.
    pub saturated: bool,
    /// The contact force the impedance law predicts at steady state, if a wall.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub contact_force_expected: Option<f64>,
    /// Whether the tip target was within the arm's reach at t_end (closed-loop inverse kinematics only):
    /// `false` means the arm saturated short of its target and the force cannot reach F_d, or,
    /// behind a surface, that the force integral holds the desired tip drawn back beyond its bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_target_reachable: Option<bool>,
    /// The joint limits reached (joint, which limit, first time), in order; absent when none
    /// was.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub limits_reached: Vec<LimitReached>,
    /// The steady pitch `atan(f / (m g))` for the final contact force, if a wall (0 with the
    /// wrench controller, which stays level).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_expected: Option<f64>,
    /// `coupling` only: pitch RMS without compensation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_rms_uncompensated: Option<f64>,
    /// `coupling` only: pitch RMS with compensation.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch_rms_compensated: Option<f64>,
    /// MPC only (`controller.kind = "mpc"`): its control steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mpc: Option<MpcSummary>,
    /// The first time each rotor reached a thrust bound, in order; absent when none did.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub saturation_onsets: Vec<SaturationOnset>,
    /// Why a run that left its flight envelope stopped; absent for a run that finished.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged: Option<Divergence>,
    /// The run's warnings, one line each (as the command line prints them); absent when
    /// there are none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// A rotor's first touch of a thrust bound.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SaturationOnset {
    /// The rotor, 1-based.
    pub rotor: usize,
    /// Which bound: "zero" (no thrust) or "maximum".
    pub bound: String,
    /// The first time (s).
    pub t: f64,
}

/// Where and why a run left its flight envelope.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Divergence {
    /// The time (s).
    pub t: f64,
    /// What left the envelope (e.g. "tilt 1.46 rad beyond 1.45 rad").
    pub reason: String,
    /// The likely cause: the rotors saturated then (which, since when), a tip started
    /// inside the wall; absent when none is known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub likely_cause: Option<String>,
}

/// The MPC's control steps of a run: wall time and Box-FDDP iterations per step.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MpcSummary {
    /// Number of control steps (sample instants).
    pub steps: usize,
    /// Median wall time of a step (s).
    pub step_time_median_s: f64,
    /// Largest wall time of a step (s).
    pub step_time_max_s: f64,
    /// Mean iterations per step.
    pub iterations_mean: f64,
    /// Most iterations of a step.
    pub iterations_max: usize,
    /// Share of the steps that stopped at the iteration limit (in [0, 1]).
    pub hit_limit_fraction: f64,
}

impl MpcSummary {
    /// The summary of the steps `stats`.
    pub fn of(stats: &crate::closed_loop::MpcStats) -> Self {
        let n = stats.step_times.len();
        let mut times = stats.step_times.clone();
        times.sort_by(f64::total_cmp);
        let median = match n {
            0 => 0.0,
            n if n % 2 == 1 => times[n / 2],
            n => 0.5 * (times[n / 2 - 1] + times[n / 2]),
        };
        let per_step = |v: f64| if n == 0 { 0.0 } else { v / n as f64 };
        Self {
            steps: n,
            step_time_median_s: median,
            step_time_max_s: times.last().copied().unwrap_or(0.0),
            iterations_mean: per_step(stats.iterations.iter().sum::<usize>() as f64),
            iterations_max: stats.iterations.iter().copied().max().unwrap_or(0),
            hit_limit_fraction: per_step(stats.hit_limit as f64),
        }
    }
}

/// A vehicle part's first touch on a surface.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collision {
    /// Time (s).
    pub t: f64,
    /// The part: "rotor i" (1-based) or "base".
    pub part: String,
}

impl Summary {
    /// One warning line naming each joint limit reached and when, if any was.
    pub fn limits_warning(&self) -> Option<String> {
        let hits: Vec<String> = self
            .limits_reached
            .iter()
            .map(|r| format!("{} {} at t = {:.4} s", r.joint, r.limit, r.t))
            .collect();
        (!hits.is_empty()).then(|| {
            format!(
                "warning: joint limits reached: {} (the reference stops at a range's end, the speed is capped, the torque saturates)",
                hits.join(", ")
            )
        })
    }

    /// One warning line naming each part that touched a surface and when, if any did.
    pub fn collision_warning(&self) -> Option<String> {
        let hits: Vec<String> = self
            .collisions
            .iter()
            .map(|c| format!("{} at t = {:.4} s", c.part, c.t))
            .collect();
        (!hits.is_empty()).then(|| {
            format!(
                "warning: the vehicle touched a surface: {} (the run went on without a contact force on the vehicle)",
                hits.join(", ")
            )
        })
    }

    /// Completes the summary of a compensated run with the run `uncompensated` (the coupling
    /// comparison, paper Fig. 7): both pitch RMS values, the wall time of both.
    pub fn add_comparison(&mut self, uncompensated: &Summary) {
        self.pitch_rms_uncompensated = Some(uncompensated.pitch_rms);
        self.pitch_rms_compensated = Some(self.pitch_rms);
        self.wall_time_s += uncompensated.wall_time_s;
    }
}
