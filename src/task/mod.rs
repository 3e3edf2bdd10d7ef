//! # Contact tasks: the closed loop as a stepped environment
//!
//! The wall-contact task of the Python package's Gymnasium environments, in Rust so that any
//! front end (Python, a Rust learner, a benchmark) steps the same physics: a vehicle hovers
//! in front of a wall at its *station* (the scenario's position reference); each episode draws
//! the wall's distance, its stiffness and a desired normal force F_d; the agent must bring
//! the tip into contact and hold F_d while the vehicle stays near its station.
//!
//! The pieces are split as Brax splits its environments, so that each can be replaced alone:
//! * [`WallContactTask`]: the immutable template, built from any [`Scenario`](crate::scenario::Scenario)
//!   with a wall, so a user's vehicle, arm (URDF included) and gains work unchanged, plus a
//!   [`TaskConfig`] (action mode, control period, parameter ranges, reward weights, limits).
//! * [`SteppedSystem`]: the physics, the mapping of an action to commands, and one
//!   integration per control period; no rewards, no episodes.
//! * [`Task`]: reward and termination of a [`Transition`]; [`WallContactReward`] is the
//!   built-in one, and [`TaskEnv::with_task`] takes any other.
//! * [`TaskEnv`]: one episode at a time: [`TaskEnv::reset`] draws the parameters from its own
//!   seeded generator, [`TaskEnv::step`] applies an action for one control period and
//!   returns the reward and the termination flags, writing the observation into a slice.
//! * [`AutoReset`]: the wrapper that restarts ended episodes, in Gymnasium ≥ 1.0's
//!   "next step" or "same step" convention ([`AutoresetMode`]).
//! * [`TaskBatch`]: N autoreset environments stepped in parallel (rayon).
//!
//! ## Actions (each entry in [−1, 1]; values outside are clipped)
//! * [`ActionMode::Setpoint`] (2 entries): the built-in flight, joint and impedance
//!   controllers run; `a[0]` sets the tip reference x_r (world x from the station) to
//!   `tip_range · (a[0] + 1)/2`, `a[1]` the force reference of the impedance filter
//!   (paper eq. 25) to `force_range · (a[1] + 1)/2`. Both are held for the control period.
//! * [`ActionMode::Actuators`] (one entry per rotor, then per joint): the plant alone; rotor
//!   i produces the thrust `F_max (a_i + 1)/2` (`F_max = k_T w_max²`), joint j the torque
//!   `max_joint_torque · a_j`. With [`Realism::motor_time_constant`] the rotor speeds lag
//!   behind the commanded ones.
//!
//! ## Observation (`2 (6 + n) + 2` entries for n joints)
//! The plant state of paper eq. (8) with the position taken relative to the station,
//! `[φ, θ, ψ, x − x_s, y − y_s, z − z_s, q…, p, q, r, u, v, w, q̇…]`, then the measured contact
//! force f (N) and the episode's F_d (N), clipped to
//! [`WallContactTask::observation_bounds`]. The sensor options of [`Realism`] add noise, a
//! bias that walks, and a delay.
//!
//! ## Reward, termination, truncation
//! [`WallContactReward`]: per step of length dt,
//! `r = −scale · (dt · min(c, C) + [terminated] · P)` with a cost rate `c` (per second) of the
//! relative force error, a tolerance band around F_d, the station error, the tilt and the
//! effort ([`RewardWeights`]), clipped at `C` = 10 /s, and the termination penalty
//! `P = C × time_limit`: every step earns between `−C dt` and 0, and a terminated episode
//! returns less than any that reaches the time limit. An episode terminates when the vehicle
//! leaves the flight envelope (tilt beyond the scenario's `envelope.max_tilt`, or farther than
//! [`TaskConfig::max_position_error`] from its station) or the integration fails, and is
//! truncated at [`TaskConfig::time_limit`].
//!
//! ## Integration
//! One Dormand–Prince 5(4) integration per control period with the tolerances of
//! [`TaskConfig::rtol`] and [`TaskConfig::atol`] (defaults 1e-5 and 1e-7), the step size
//! carried over from period to period, and no contact-event location: the step-size control
//! handles the kink of the contact force. The action changes only at period boundaries,
//! where every integration starts afresh.

mod autoreset;
mod config;
mod env;
mod random;
mod realism;
mod reward;
mod system;

pub use autoreset::{AutoReset, AutoresetMode, AutoresetStep, BatchOutput, TaskBatch};
pub use config::{ActionMode, EpisodeParameters, Overrides, Range, RewardWeights, TaskConfig};
pub use env::{StepOutcome, TaskEnv, WallContactTask};
pub use realism::{Randomization, Realism, SensorLevels};
pub use reward::{Task, Transition, WallContactReward};
pub use system::SteppedSystem;
