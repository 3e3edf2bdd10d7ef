//! The plant: the multibody model on its floating base, its actuators (rotors with their
//! thrust bounds and optional motor lag, joint torques) and its environment (the wall), with
//! the one plant right-hand side `ẋ = f(t, x, u)`, generic over the scalar.
//!
//! Every consumer of the physics calls it: the closed loop (plant + one controller), the
//! Gymnasium actuator mode, the open-loop plant spectrum and optimal control. Contact is
//! computed here only, once per evaluation, by [`Plant::observe`]; a controller reads the
//! same [`Observation`] that [`Plant::derivative`] then applies.
//!
//! ## State and input
//! The plant state is the model state of paper eq. (8), `x = [q, ν]` (`2 (6 + n)` entries for
//! n joints), followed by the rotor speeds `w_1 … w_m` when the rotors have a motor lag. The
//! input is the actuator vector `u = (F_1 … F_m, τ_1 … τ_n)`: rotor thrusts (N, held within
//! `[0, k_T w_max²]`) and joint torques (N·m).

mod collision;
mod environment;
mod implicit;
mod jacobian;
mod rhs;

pub use collision::Part;
pub use environment::{DEFAULT_BASE_SIZE, DEFAULT_ROTOR_RADIUS, Environment, VehicleGeometry};
pub(crate) use rhs::v3;
pub use rhs::{ContactState, Kinematics, Observation, PlantWorkspace, RotorInput};

use crate::environment::{Surface, Wall};
use crate::error::Result;
use crate::model::Model;
use crate::vehicle::RotorSet;

/// Model, actuators and environment; immutable during a run. Fields are private so that the
/// cached end-effector frame always belongs to the model; build with [`Plant::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct Plant {
    model: Model,
    rotors: RotorSet,
    wall: Option<Wall>,
    tip_frame: usize,
    /// Surfaces, further contact frames and the vehicle's collision geometry.
    environment: Environment,
    /// The frames of `environment.contact_points` other than the tip.
    contact_frames: Vec<usize>,
}

impl Plant {
    /// A plant of `model` flown by `rotors`, touching `wall` (if any) with its end effector
    /// ([`Model::end_effector`]: the frame named `tip`, else the one frame ending the arm's
    /// chain of joints). Fails when the model has no frame or several candidate tips.
    pub fn new(model: Model, rotors: RotorSet, wall: Option<Wall>) -> Result<Self> {
        let tip_frame = model.end_effector()?;
        Ok(Self {
            model,
            rotors,
            wall,
            tip_frame,
            environment: Environment::default(),
            contact_frames: Vec::new(),
        })
    }

    /// The same plant touching the surfaces of `environment` too, with its further contact
    /// points (frame names; errors name `contact.points`) and vehicle geometry.
    pub fn with_environment(mut self, environment: Environment) -> Result<Self> {
        self.contact_frames = environment.contact_frames(&self.model, self.tip_frame)?;
        environment.vehicle.validate()?;
        self.environment = environment;
        Ok(self)
    }

    /// The multibody model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// The rotors.
    pub fn rotors(&self) -> &RotorSet {
        &self.rotors
    }
    /// The wall, if any.
    pub fn wall(&self) -> Option<&Wall> {
        self.wall.as_ref()
    }
    /// The surfaces besides the wall (`[[surfaces]]`).
    pub fn surfaces(&self) -> &[Surface] {
        &self.environment.surfaces
    }
    /// Surfaces, contact points and vehicle geometry.
    pub fn environment(&self) -> &Environment {
        &self.environment
    }
    /// The contact frames other than the tip.
    pub fn contact_frames(&self) -> &[usize] {
        &self.contact_frames
    }
    /// Index of the end-effector (tip) frame, the contact point.
    pub fn tip_frame(&self) -> usize {
        self.tip_frame
    }

    /// Length of the model state `[q, ν]`.
    pub fn n_model_state(&self) -> usize {
        self.model.n_state()
    }
    /// Length of the plant state: the model state, then one rotor speed per rotor with the
    /// motor lag on.
    pub fn n_state(&self) -> usize {
        self.model.n_state() + self.rotors.n_states()
    }
    /// Length of the actuator vector: one thrust per rotor, one torque per joint.
    pub fn n_controls(&self) -> usize {
        self.rotors.len() + self.model.n_joints()
    }

    /// Lower and upper bounds of the actuator vector: thrusts within `[0, k_T w_max²]`, joint
    /// torques within `±effort` where the joint has an effort limit, unbounded otherwise.
    pub fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let m = self.rotors.len();
        let mut lo = vec![0.0; m];
        let mut hi = vec![self.rotors.f_max(); m];
        for link in &self.model.links {
            let e = link.joint.limits.effort.unwrap_or(f64::INFINITY);
            lo.push(-e);
            hi.push(e);
        }
        (lo, hi)
    }

    /// The hover command: the rotor thrusts that carry the whole vehicle's weight (the
    /// allocation of `[m g, 0, 0, 0]`), zero joint torques. Fails, naming `total_mass`, when
    /// a rotor would need a thrust outside its bounds.
    pub fn hover_controls(&self) -> Result<Vec<f64>> {
        let w = self
            .rotors
            .hover_speeds(self.model.total_mass(), self.model.gravity)?;
        let k_t = self.rotors.k_t();
        let mut u: Vec<f64> = w[..self.rotors.len()].iter().map(|w| k_t * w * w).collect();
        u.extend(std::iter::repeat_n(0.0, self.model.n_joints()));
        Ok(u)
    }

    /// The vehicle parts checked for collisions ([`Environment::collision_parts`]).
    pub fn collision_parts(&self) -> Vec<Part> {
        self.environment.collision_parts(&self.rotors)
    }

    /// The clearance of `part` at the model state `x` (m), the event function of a
    /// collision ([`Environment::clearance`]).
    pub fn clearance(&self, x: &[f64], part: Part) -> f64 {
        self.environment.clearance(&self.rotors, x, part)
    }

    /// Puts another wall (or none) in front of the plant: the wall enters no cached value.
    pub fn set_wall(&mut self, wall: Option<Wall>) {
        self.wall = wall;
    }
}
