//! The closed loop: a plant and one controller, built by [`ClosedLoopBuilder`].

use super::cascade::{Cascade, ControllerOptions, ForceLawPrediction, References, VehicleControl};
use super::mpc::{ControllerMemory, Mpc};
use super::wrench::Wrench;
use super::{EnvelopeLimits, StateLayout};
use crate::control::{Gains, JointPids};
use crate::environment::Wall;
use crate::error::Result;
use crate::model::Model;
use crate::plant::{Environment, Plant};
use crate::vehicle::RotorSet;

/// A complete closed-loop system: the plant (multibody model, rotors, optional wall) and its
/// controller (the paper's cascade), with the flight envelope. Immutable during a run;
/// per-evaluation buffers live in [`super::ClosedLoopWorkspace`].
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    pub(crate) plant: Plant,
    /// The plant the controller was built for, once [`ClosedLoop::set_plant`] flies another:
    /// the controller's model-based terms (mass, inertia, gravity torques, allocation) stay
    /// those of this nominal plant. `None`: the flown plant is the nominal one.
    pub(crate) nominal: Option<Plant>,
    pub(crate) controller: LoopController,
    /// Where the flight envelope ends (default [`EnvelopeLimits::default`]): the simulator
    /// stops there, and a Lyapunov run counts the vehicle as having lost control.
    pub envelope_limits: EnvelopeLimits,
}

/// The controller of a closed loop: the paper's cascade or the wrench controller of fully
/// actuated vehicles (`controller.vehicle`). Both carry a [`Cascade`] (the wrench controller
/// for its references, gains and arm stages), which it dereferences to.
#[derive(Clone, Debug)]
pub(crate) enum LoopController {
    /// The paper's cascade.
    Cascade(Cascade),
    /// The wrench controller.
    Wrench(Wrench),
    /// Model predictive control (`controller.kind = "mpc"`).
    Mpc(Box<Mpc>),
}

impl std::ops::Deref for LoopController {
    type Target = Cascade;
    fn deref(&self) -> &Cascade {
        match self {
            Self::Cascade(c) => c,
            Self::Wrench(w) => w.cascade(),
            Self::Mpc(m) => m.cascade(),
        }
    }
}

impl std::ops::DerefMut for LoopController {
    fn deref_mut(&mut self) -> &mut Cascade {
        match self {
            Self::Cascade(c) => c,
            Self::Wrench(w) => w.cascade_mut(),
            Self::Mpc(m) => m.cascade_mut(),
        }
    }
}

impl super::Controller for LoopController {
    #[inline(always)]
    fn command<T: crate::scalar::Scalar>(
        &self,
        plant: &Plant,
        t: f64,
        x: &[T],
        obs: &crate::plant::Observation<T>,
        ws: &mut super::ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()> {
        match self {
            Self::Cascade(c) => c.command(plant, t, x, obs, ws, dx),
            Self::Wrench(w) => w.command(plant, t, x, obs, ws, dx),
            Self::Mpc(m) => m.command(plant, t, x, obs, ws, dx),
        }
    }
}

/// The parts of a [`ClosedLoop`], named: `ClosedLoop::builder(model, rotors)`, then the
/// optional wall, gains, options and references, then [`ClosedLoopBuilder::build`], which
/// checks them all. A scenario keeps its closed loop in this form, so sweeps and files set
/// the parts and every run builds (and checks) the loop from them.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopBuilder {
    /// The multibody model.
    pub model: Model,
    /// The rotors.
    pub rotors: RotorSet,
    /// The wall, if any (`[wall]`: a plane touched by the tip only).
    pub wall: Option<Wall>,
    /// Surfaces of any shape (`[[surfaces]]`), further contact points (`contact.points`) and
    /// the vehicle's collision geometry.
    pub environment: Environment,
    /// The controller's gains.
    pub gains: Gains,
    /// The controller's switches.
    pub options: ControllerOptions,
    /// The reference signals.
    pub references: References,
    /// Where the flight envelope ends: a run stops there (exit code 1), and a Lyapunov run
    /// counts the vehicle as having lost control.
    pub envelope: EnvelopeLimits,
}

impl ClosedLoopBuilder {
    /// The wall the tip touches (none by default).
    pub fn wall(mut self, wall: Option<Wall>) -> Self {
        self.wall = wall;
        self
    }
    /// The surfaces, further contact points and vehicle geometry (default: none, the tip
    /// only).
    pub fn environment(mut self, environment: Environment) -> Self {
        self.environment = environment;
        self
    }
    /// The controller's gains (default: the paper's).
    pub fn gains(mut self, gains: Gains) -> Self {
        self.gains = gains;
        self
    }
    /// The controller's switches (default: the paper's controller).
    pub fn options(mut self, options: ControllerOptions) -> Self {
        self.options = options;
        self
    }
    /// The reference signals (default: hover at the origin, tip reference zero).
    pub fn references(mut self, references: References) -> Self {
        self.references = references;
        self
    }
    /// The flight envelope (default [`EnvelopeLimits::default`]).
    pub fn envelope(mut self, envelope: EnvelopeLimits) -> Self {
        self.envelope = envelope;
        self
    }
    /// The plant of these parts: the model flown by the rotors in the wall's and the
    /// surfaces' environment, checked.
    pub fn plant(&self) -> Result<Plant> {
        Plant::new(self.model.clone(), self.rotors.clone(), self.wall)?
            .with_environment(self.environment.clone())
    }

    /// Assembles and checks the closed loop: the plant, then the cascade for it (analytic
    /// inverse kinematics requires the paper's arm shape; closed-loop inverse kinematics or
    /// direct joint references work for any arm), then the envelope. Errors name the field.
    pub fn build(self) -> Result<ClosedLoop> {
        self.envelope.validate()?;
        let plant = self.plant()?;
        let mut options = self.options;
        if let Some(m) = &options.mpc {
            options.rate = mpc_rate(m.spec.rate, options.rate)?;
        }
        let cascade = Cascade::new(&plant, self.gains, options, self.references)?;
        let controller = match (cascade.options().mpc.clone(), cascade.options().vehicle) {
            (Some(_), VehicleControl::Wrench) => {
                return Err(crate::error::Error::input(
                    "controller.vehicle",
                    "\"wrench\" is a law of the cascade; controller.kind = \"mpc\" commands the thrusts itself",
                ));
            }
            (Some(config), _) => LoopController::Mpc(Box::new(Mpc::new(&plant, cascade, config)?)),
            (None, VehicleControl::Cascade) => LoopController::Cascade(cascade),
            (None, VehicleControl::Wrench) => LoopController::Wrench(Wrench::new(&plant, cascade)?),
        };
        Ok(ClosedLoop {
            plant,
            nominal: None,
            controller,
            envelope_limits: self.envelope,
        })
    }
}

/// The MPC's sampled-data rate: `controller.mpc.rate`, else `controller.rate`; one of them
/// positive, and the two equal where both are given.
fn mpc_rate(mpc: Option<f64>, controller: f64) -> Result<f64> {
    match mpc {
        Some(r) if !(r.is_finite() && r > 0.0) => Err(crate::error::Error::input(
            "controller.mpc.rate",
            format!("must be positive (got {r})"),
        )),
        Some(r) if controller > 0.0 && controller != r => Err(crate::error::Error::input(
            "controller.mpc.rate",
            format!("{r} Hz differs from controller.rate = {controller} Hz; give one of them"),
        )),
        Some(r) => Ok(r),
        None if controller > 0.0 => Ok(controller),
        None => Err(crate::error::Error::input(
            "controller.mpc.rate",
            "missing: MPC is sampled-data control; give its rate (Hz) here or as controller.rate",
        )),
    }
}

impl ClosedLoop {
    /// A builder of the closed loop of `model` flown by `rotors`.
    pub fn builder(model: Model, rotors: RotorSet) -> ClosedLoopBuilder {
        ClosedLoopBuilder {
            model,
            rotors,
            wall: None,
            environment: Environment::default(),
            gains: Gains::default(),
            options: ControllerOptions::default(),
            references: References::hover_at([0.0; 3]),
            envelope: EnvelopeLimits::default(),
        }
    }

    /// The controller's sampled-data rate (Hz; 0: continuous control): a run computes the
    /// command at `t_k = k / rate` ([`ClosedLoop::sample_command`]) and holds it in between
    /// ([`ClosedLoop::rhs_held`]).
    pub fn control_rate(&self) -> f64 {
        self.controller.options().rate
    }

    /// Whether the controller is MPC (`controller.kind = "mpc"`).
    pub fn is_mpc(&self) -> bool {
        matches!(self.controller, LoopController::Mpc(_))
    }

    /// A run's memory of the controller from the closed-loop state `x` at its start: the
    /// MPC's solver (over its own model or the nominal plant); empty for other controllers.
    pub fn controller_memory(&self, x: &[f64]) -> Result<ControllerMemory> {
        let mpc = match &self.controller {
            LoopController::Mpc(m) => {
                let lay = self.layout();
                let mut xp = x[..lay.n_plant].to_vec();
                xp.extend_from_slice(&x[lay.rotor_speeds..lay.rotor_speeds + lay.n_rotor_states]);
                Some(m.memory(self.nominal_plant(), &xp)?)
            }
            _ => None,
        };
        Ok(ControllerMemory { mpc })
    }

    /// The state layout.
    pub fn layout(&self) -> &StateLayout {
        self.controller.layout()
    }

    /// The controller's cascade: the paper's controller, or the settings, references and arm
    /// stages of the wrench controller.
    pub fn controller(&self) -> &Cascade {
        &self.controller
    }

    /// The controller's cascade, to change its references while the layout stays.
    pub fn controller_mut(&mut self) -> &mut Cascade {
        &mut self.controller
    }

    /// The nominal joint posture (CLIK; empty otherwise).
    pub fn posture(&self) -> &[f64] {
        self.controller.posture()
    }

    /// Length of the closed-loop state.
    pub fn dim(&self) -> usize {
        self.layout().len
    }

    /// Names of the closed-loop state entries.
    pub fn state_names(&self) -> Vec<String> {
        self.layout().names(self.plant.model())
    }

    /// The joint gains resolved per joint, as the joint loops use them.
    pub fn joint_gains(&self) -> &JointPids {
        self.controller.joint_gains()
    }

    /// The plant: model, rotors, wall.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The same closed loop against another wall (or none): the wall enters no cached
    /// invariant of the loop.
    pub fn set_wall(&mut self, wall: Option<Wall>) {
        self.plant.set_wall(wall);
        if let Some(p) = &mut self.nominal {
            p.set_wall(wall);
        }
    }

    /// Flies another plant of the same structure (the same joints, rotors and rotor states)
    /// under the same controller, e.g. the nominal plant with perturbed masses: the controller
    /// keeps computing with the plant it was built for (model mismatch, as a real controller
    /// meets a vehicle that differs from its model). Fails, naming `plant`, when the
    /// structure differs.
    pub fn set_plant(&mut self, plant: Plant) -> Result<()> {
        let shape = |p: &Plant| {
            (
                p.model().n_joints(),
                p.rotors().len(),
                p.rotors().n_states(),
                p.tip_frame(),
            )
        };
        if shape(&plant) != shape(&self.plant) {
            return Err(crate::error::Error::input(
                "plant",
                "a plant replacing another needs the same joints, rotors, motor lag and tip frame",
            ));
        }
        let flown = std::mem::replace(&mut self.plant, plant);
        self.nominal.get_or_insert(flown);
        Ok(())
    }

    /// The plant the controller computes with: the nominal one (see [`ClosedLoop::set_plant`]).
    pub fn nominal_plant(&self) -> &Plant {
        self.nominal.as_ref().unwrap_or(&self.plant)
    }

    /// The multibody model.
    pub fn model(&self) -> &Model {
        self.plant.model()
    }

    /// Index of the tip frame.
    pub fn tip_frame(&self) -> usize {
        self.plant.tip_frame()
    }

    /// The initial closed-loop state for a plant state `plant` (controller states zero, CLIK
    /// joint references at the initial joints, rotor speeds at hover when motor lag is on).
    pub fn initial_state(&self, plant: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; self.dim()];
        x[..plant.len()].copy_from_slice(plant);
        if let Some(o) = self.layout().joint_references {
            let n = self.layout().n_joints;
            x[o..o + n].copy_from_slice(&plant[Model::joint_index(0)..Model::joint_index(n)]);
        }
        if self.layout().n_rotor_states > 0
            && let Ok(w) = self
                .plant
                .rotors()
                .hover_speeds(self.plant.model().total_mass(), self.plant.model().gravity)
        {
            let o = self.layout().rotor_speeds;
            x[o..o + self.layout().n_rotor_states]
                .copy_from_slice(&w[..self.layout().n_rotor_states]);
        }
        x
    }
}

impl ClosedLoop {
    /// What the controller's force law predicts at the contact equilibrium with the tip
    /// reference of time `t` ([`Cascade::force_law_prediction`]); `None` without a wall.
    pub fn force_law_prediction(&self, t: f64) -> Option<ForceLawPrediction> {
        if self.is_mpc() {
            return None;
        }
        self.controller
            .force_law_prediction(self.nominal_plant(), t)
    }

    /// A one-line warning when force tracking without integral action settles away from
    /// F_d (by more than 0.1 %), naming the force it settles at.
    pub fn force_law_warning(&self, t: f64) -> Option<String> {
        let p = self.force_law_prediction(t)?;
        let f_d = p.desired?;
        if p.integral || (p.force - f_d).abs() <= 1e-3 * f_d.abs().max(1e-9) {
            return None;
        }
        Some(format!(
            "warning: force tracking without integral action settles at f = k_e (K_d (x_r - x_wall) + F_d) / (K_d + k_e) = {:.4} N, not F_d = {} N; set controller.force_integral (e.g. 30) to track F_d",
            p.force, f_d
        ))
    }
}
