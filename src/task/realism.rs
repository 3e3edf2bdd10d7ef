//! Realism options between the stepped system and the agent: sensor noise and a bias that
//! walks, observation and action delays in control periods, and the per-episode ranges of the
//! plant's randomisation. All off by default; every random number comes from the
//! environment's own seeded stream of realism draws.

use super::config::Range;
use super::random::Uniform;
use crate::error::{Result, check_non_negative};
use std::collections::VecDeque;

/// One number per group of observation entries (standard deviations of the noise, or of the
/// bias's random walk per √s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SensorLevels {
    /// Roll, pitch, yaw (rad).
    pub attitude: f64,
    /// Position relative to the station (m).
    pub position: f64,
    /// Joint positions (rad or m).
    pub joint: f64,
    /// Body rates p, q, r: the gyroscope (rad/s).
    pub gyro: f64,
    /// Body velocities u, v, w (m/s).
    pub velocity: f64,
    /// Joint rates (rad/s or m/s).
    pub joint_rate: f64,
    /// The force sensor (N).
    pub force: f64,
}

impl SensorLevels {
    /// Checks every level (finite, ≥ 0), naming `field.group`.
    pub fn validate(&self, field: &str) -> Result<()> {
        for (name, v) in self.named() {
            check_non_negative(&format!("{field}.{name}"), v)?;
        }
        Ok(())
    }

    /// The groups by name.
    pub fn named(&self) -> [(&'static str, f64); 7] {
        [
            ("attitude", self.attitude),
            ("position", self.position),
            ("joint", self.joint),
            ("gyro", self.gyro),
            ("velocity", self.velocity),
            ("joint_rate", self.joint_rate),
            ("force", self.force),
        ]
    }

    /// Whether every level is zero.
    pub fn is_zero(&self) -> bool {
        self.named().iter().all(|(_, v)| *v == 0.0)
    }

    /// The level of each observation entry of an arm with `n` joints (F_d, last, has none).
    pub fn per_entry(&self, n: usize) -> Vec<f64> {
        let mut v = vec![self.attitude; 3];
        v.extend([self.position; 3]);
        v.extend(std::iter::repeat_n(self.joint, n));
        v.extend([self.gyro; 3]);
        v.extend([self.velocity; 3]);
        v.extend(std::iter::repeat_n(self.joint_rate, n));
        v.push(self.force);
        v.push(0.0);
        v
    }
}

/// Factor ranges of the per-episode randomisation of the plant; a factor is drawn uniformly
/// from each range at every reset. `[1, 1]`: not randomised. In setpoint mode the built-in
/// controllers keep the nominal model, as a real controller meets a vehicle that differs
/// from its model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Randomization {
    /// Factor on the vehicle's mass.
    pub vehicle_mass: Range,
    /// Factor on the vehicle's inertia.
    pub vehicle_inertia: Range,
    /// Factor on every arm link's mass (and inertia, so its radii of gyration stay).
    pub arm_mass: Range,
    /// Factor on the thrust coefficient k_T.
    pub k_t: Range,
    /// Factor on the drag-torque coefficient k_Q.
    pub k_q: Range,
    /// Factor on the motor time constant (actuator mode: with `motor_time_constant` set;
    /// setpoint mode: the scenario's `rotors.motor_time_constant`, which it needs).
    pub motor_time_constant: Range,
}

const ONE: Range = Range::ONE;

impl Default for Randomization {
    fn default() -> Self {
        Self {
            vehicle_mass: ONE,
            vehicle_inertia: ONE,
            arm_mass: ONE,
            k_t: ONE,
            k_q: ONE,
            motor_time_constant: ONE,
        }
    }
}

impl Randomization {
    /// The ranges by name.
    pub fn named(&self) -> [(&'static str, Range); 6] {
        [
            ("vehicle_mass", self.vehicle_mass),
            ("vehicle_inertia", self.vehicle_inertia),
            ("arm_mass", self.arm_mass),
            ("k_t", self.k_t),
            ("k_q", self.k_q),
            ("motor_time_constant", self.motor_time_constant),
        ]
    }

    /// Whether nothing is randomised.
    pub fn is_off(&self) -> bool {
        self.named().iter().all(|(_, r)| *r == ONE)
    }

    /// Checks every range (`0 < low ≤ high`), naming `randomize.key`.
    pub fn validate(&self) -> Result<()> {
        for (name, r) in self.named() {
            r.validate(&format!("randomize.{name}"))?;
        }
        Ok(())
    }

    /// Draws the six factors, in the order of [`Randomization::named`].
    pub fn draw(&self, rng: &mut Uniform) -> [f64; 6] {
        self.named().map(|(_, r)| r.at(rng.next()))
    }
}

/// The realism options of a task (all off by default).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Realism {
    /// Standard deviation of the white noise on each observation group.
    pub observation_noise: SensorLevels,
    /// Standard deviation per √s of the random walk of each group's bias (zero at reset).
    pub observation_bias_walk: SensorLevels,
    /// The agent sees the observation of this many control periods ago.
    pub observation_delay: usize,
    /// An action takes effect this many control periods after it is given (the neutral
    /// action acts before).
    pub action_delay: usize,
    /// Actuator mode: first-order lag of the rotor speeds (s), the scenario's motor-lag
    /// model, solved exactly over each control period; None: thrusts follow the action at
    /// once.
    pub motor_time_constant: Option<f64>,
    /// Per-episode randomisation of the plant (both modes).
    pub randomize: Randomization,
}

impl Realism {
    /// Checks every option; errors name it.
    pub fn validate(&self) -> Result<()> {
        self.observation_noise.validate("observation_noise")?;
        self.observation_bias_walk
            .validate("observation_bias_walk")?;
        if let Some(t) = self.motor_time_constant {
            crate::error::check_positive("motor_time_constant", t)?;
        }
        self.randomize.validate()
    }

    /// Whether the observation passes through the sensor model at all.
    pub fn sensor_on(&self) -> bool {
        !self.observation_noise.is_zero()
            || !self.observation_bias_walk.is_zero()
            || self.observation_delay > 0
    }
}

/// The sensor model of one environment: bias, noise and delay of the observation.
#[derive(Clone, Debug)]
pub(crate) struct Sensor {
    noise: Vec<f64>,
    walk: Vec<f64>,
    bias: Vec<f64>,
    delay: usize,
    history: VecDeque<Vec<f64>>,
}

impl Sensor {
    /// The sensor of `realism` for an observation of an arm with `n` joints.
    pub(crate) fn new(realism: &Realism, n: usize) -> Self {
        let noise = realism.observation_noise.per_entry(n);
        Self {
            bias: vec![0.0; noise.len()],
            walk: realism.observation_bias_walk.per_entry(n),
            noise,
            delay: realism.observation_delay,
            history: VecDeque::with_capacity(realism.observation_delay + 1),
        }
    }

    /// Restarts with a zero bias; the first reading `obs` fills the delay line.
    pub(crate) fn restart(&mut self, rng: &mut Uniform, obs: &mut [f64]) {
        self.bias.fill(0.0);
        self.measure(rng, 0.0, obs);
        self.history.clear();
        for _ in 0..=self.delay {
            self.history.push_back(obs.to_vec());
        }
    }

    /// Turns the true observation `obs` into what the agent sees after `dt` more seconds.
    pub(crate) fn read(&mut self, rng: &mut Uniform, dt: f64, obs: &mut [f64]) {
        self.measure(rng, dt, obs);
        let mut oldest = self.history.pop_front().unwrap_or_default();
        oldest.clear();
        oldest.extend_from_slice(obs);
        self.history.push_back(oldest);
        obs.copy_from_slice(&self.history[0]);
    }

    /// Walks the bias by `dt` and adds bias and noise to `obs`.
    fn measure(&mut self, rng: &mut Uniform, dt: f64, obs: &mut [f64]) {
        let sq = dt.sqrt();
        for (k, o) in obs.iter_mut().enumerate() {
            if self.walk[k] > 0.0 && dt > 0.0 {
                self.bias[k] += self.walk[k] * sq * rng.normal();
            }
            let noise = if self.noise[k] > 0.0 {
                self.noise[k] * rng.normal()
            } else {
                0.0
            };
            *o += self.bias[k] + noise;
        }
    }
}

/// The action delay line of one environment.
#[derive(Clone, Debug)]
pub(crate) struct ActionQueue {
    delay: usize,
    queue: VecDeque<Vec<f64>>,
}

impl ActionQueue {
    /// A delay of `delay` control periods.
    pub(crate) fn new(delay: usize) -> Self {
        Self {
            delay,
            queue: VecDeque::with_capacity(delay + 1),
        }
    }

    /// Restarts with the neutral action `neutral` in the line.
    pub(crate) fn restart(&mut self, neutral: &[f64]) {
        self.queue.clear();
        for _ in 0..self.delay {
            self.queue.push_back(neutral.to_vec());
        }
    }

    /// Queues `action` and returns the one that acts now (into `out`).
    pub(crate) fn pass(&mut self, action: &[f64], out: &mut Vec<f64>) {
        if self.delay == 0 {
            out.clear();
            out.extend_from_slice(action);
            return;
        }
        let mut slot = self.queue.pop_front().unwrap_or_default();
        std::mem::swap(&mut slot, out);
        slot.clear();
        slot.extend_from_slice(action);
        self.queue.push_back(slot);
    }
}
