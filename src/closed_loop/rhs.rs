//! The one closed-loop right-hand side, generic over the scalar: the plant observes, the
//! controller commands, the plant's right-hand side applies.

use super::controller::{Controller, RotorCommand};
use super::{ClosedLoop, Signals};
use crate::error::Result;
use crate::model::Model;
use crate::plant::{Observation, Plant, PlantWorkspace, RotorInput};
use crate::scalar::Scalar;
use crate::spatial::Vec3;

/// Per-evaluation buffers of [`ClosedLoop::rhs`] for one scalar type.
#[derive(Clone, Debug)]
pub struct ClosedLoopWorkspace<T: Scalar> {
    /// The plant's buffers (its multibody workspace holds the kinematics of the state); made
    /// for the flown plant, so made again after [`ClosedLoop::set_plant`].
    pub plant: PlantWorkspace<T>,
    /// The nominal plant's buffers, for the controller, once the flown plant differs.
    nominal: Option<PlantWorkspace<T>>,
    /// The controller's generalized force τ: its joint entries are the joint torques it
    /// commands (the vehicle entries are unused).
    pub(crate) tau: Vec<T>,
    /// Reference generalized acceleration for the coupling compensation (vehicle part zero).
    pub(crate) nudot_ref: Vec<T>,
    /// Joint references q_d and their rates q̇_d.
    pub(crate) q_d: Vec<T>,
    pub(crate) q_d_dot: Vec<T>,
    /// Scratch of the closed-loop inverse kinematics.
    pub(crate) clik: super::cascade::ClikWorkspace<T>,
    /// The signals of the last evaluation.
    pub signals: Signals,
}

impl<T: Scalar> ClosedLoopWorkspace<T> {
    /// Allocates the buffers for `sys`.
    pub fn new(sys: &ClosedLoop) -> Self {
        let nv = sys.model().nv();
        let n = sys.model().n_joints();
        Self {
            plant: PlantWorkspace::new(&sys.plant),
            nominal: None,
            tau: vec![T::zero(); nv],
            nudot_ref: vec![T::zero(); nv],
            q_d: vec![T::zero(); n],
            q_d_dot: vec![T::zero(); n],
            clik: super::cascade::ClikWorkspace::new(sys.model()),
            signals: Signals::new(n),
        }
    }
}

impl ClosedLoop {
    /// The closed-loop state derivative `ẋ = F(t, x)`: the plant observes the state
    /// (kinematics and contact, once), the controller computes its command and its states'
    /// rates, and the plant's right-hand side applies the command. Fills `ws.signals`.
    /// Allocation-free.
    pub fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> Result<()> {
        let lay = self.controller.layout();
        let n_model = lay.n_plant;
        let obs = self.plant.observe(&x[..n_model], &mut ws.plant)?;
        let command = match &self.nominal {
            None => self.controller.command(&self.plant, t, x, &obs, ws, dx)?,
            Some(nominal) => self.nominal_command(nominal, t, x, ws, dx)?,
        };
        let input = match &command {
            RotorCommand::Wrench(force, torque) => RotorInput::Wrench {
                force: *force,
                torque: *torque,
            },
            RotorCommand::Thrusts(f) => RotorInput::Thrusts(&f[..self.plant.rotors().len()]),
        };
        let (x_model, rest) = x.split_at(n_model);
        let w = &rest[lay.rotor_speeds - n_model..];
        let (dx_model, dx_rest) = dx.split_at_mut(n_model);
        let dw = &mut dx_rest[lay.rotor_speeds - n_model..];
        let joint_torques = &ws.tau[Model::joint_index(0)..];
        let wrench = self.plant.derivative(
            x_model,
            w,
            &obs,
            input,
            joint_torques,
            &mut ws.plant,
            dx_model,
            dw,
        )?;
        self.record_plant_signals(&obs, &wrench, &mut ws.signals);
        Ok(())
    }

    /// The controller's command when the flown plant is not the nominal one
    /// ([`ClosedLoop::set_plant`]): computed in the nominal plant's own multibody buffers
    /// (made at the first call), so that its model-based terms use the nominal masses and
    /// inertias; the kinematics and the contact are the same in both (masses do not enter
    /// them).
    fn nominal_command<T: Scalar>(
        &self,
        nominal: &Plant,
        t: f64,
        x: &[T],
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<RotorCommand<T>> {
        let n_model = self.controller.layout().n_plant;
        let mut own = ws
            .nominal
            .take()
            .unwrap_or_else(|| PlantWorkspace::new(nominal));
        std::mem::swap(&mut ws.plant, &mut own);
        let command = nominal
            .observe(&x[..n_model], &mut ws.plant)
            .and_then(|obs| self.controller.command(nominal, t, x, &obs, ws, dx));
        std::mem::swap(&mut ws.plant, &mut own);
        ws.nominal = Some(own);
        command
    }

    /// The plant's signals of the evaluation: the produced wrench, the tip, the contact.
    fn record_plant_signals<T: Scalar>(
        &self,
        obs: &Observation<T>,
        wrench: &(Vec3<T>, Vec3<T>),
        s: &mut Signals,
    ) {
        let (force, torque) = wrench;
        s.wrench = [
            force[2].val(),
            torque[0].val(),
            torque[1].val(),
            torque[2].val(),
        ];
        s.thrust_constant = self.plant.rotors().k_t();
        s.n_rotors = self.plant.rotors().len();
        let (kin, c) = (&obs.kin, &obs.contact);
        for k in 0..3 {
            s.tip_world[k] = kin.tip[k].val();
        }
        s.contact_force = c.f.val();
        s.friction_force = if c.in_contact {
            let n = c.normal;
            let f = c.f.val();
            let t = [0, 1, 2].map(|k| c.force[k].val() - f * n[k]);
            (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt()
        } else {
            0.0
        };
        s.depth = c.depth;
    }
}
