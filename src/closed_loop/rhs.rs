//! The one closed-loop right-hand side, generic over the scalar: a pipeline of stages
//! ([`super::stages`], [`super::arm`]) over one evaluation.

use super::arm::ArmReference;
use super::stages::{Correction, ReferencePoint};
use super::{ClosedLoop, Signals};
use crate::control::position::PositionCommand;
use crate::error::Result;
use crate::model::Model;
use crate::plant::{ContactState, Kinematics, Observation, PlantWorkspace, RotorInput};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::vehicle::MAX_ROTORS;

/// Per-evaluation buffers of [`ClosedLoop::rhs`] for one scalar type.
#[derive(Clone, Debug)]
pub struct ClosedLoopWorkspace<T: Scalar> {
    /// The plant's buffers (its multibody workspace holds the kinematics of the state).
    pub plant: PlantWorkspace<T>,
    /// The controller's generalized force τ: its joint entries are the joint torques it
    /// commands (the vehicle entries are unused).
    pub(crate) tau: Vec<T>,
    /// Reference generalized acceleration for the coupling compensation (vehicle part zero).
    pub(crate) nudot_ref: Vec<T>,
    /// Joint references q_d and their rates q̇_d.
    pub(crate) q_d: Vec<T>,
    pub(crate) q_d_dot: Vec<T>,
    /// Scratch of the closed-loop inverse kinematics.
    pub(crate) clik: super::clik::ClikWorkspace<T>,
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
            tau: vec![T::zero(); nv],
            nudot_ref: vec![T::zero(); nv],
            q_d: vec![T::zero(); n],
            q_d_dot: vec![T::zero(); n],
            clik: super::clik::ClikWorkspace::new(sys.model()),
            signals: Signals::new(n),
        }
    }
}

/// What the stages of one evaluation hand to the signals stage (borrowed: the stages'
/// results stay where they were computed).
pub(crate) struct Evaluation<'a, T: Scalar> {
    pub kin: &'a Kinematics<T>,
    pub contact: &'a ContactState<T>,
    pub refs: &'a ReferencePoint,
    pub corr: &'a Correction<T>,
    pub arm: &'a ArmReference,
    pub cmd: &'a PositionCommand<T>,
    /// The body wrench the rotors produce: force, torque (vehicle axes).
    pub wrench: &'a (Vec3<T>, Vec3<T>),
}

/// The rotor command of the allocation stage.
pub(crate) enum RotorCommand<T: Scalar> {
    /// The produced body wrench of the allocated, clamped thrusts (no motor lag).
    Wrench(Vec3<T>, Vec3<T>),
    /// The allocated, clamped thrusts, which the motor lag follows.
    Thrusts([T; MAX_ROTORS]),
}

impl ClosedLoop {
    /// The closed-loop state derivative `ẋ = F(t, x)`: the plant observes the state
    /// (kinematics and contact), the controller's stages compute its command (references,
    /// impedance filter, joint references by analytic IK, CLIK or direct signals, joint loops
    /// (eq. 22) with the joint feed-forwards, force integral, position loop with eq. (24),
    /// attitude loop, coupling and contact feed-forwards, rotor allocation with saturation),
    /// and the plant's right-hand side applies it. Fills `ws.signals`. Allocation-free.
    pub fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> Result<()> {
        let n_model = self.layout.n_plant;
        let Observation { kin, contact } = self.plant.observe(&x[..n_model], &mut ws.plant)?;
        let refs = self.references_stage(t);
        let corr = self.impedance_stage(x, &contact, dx);
        let arm = self.joint_reference_stage(x, &kin, &refs, &corr, ws, dx)?;
        self.joint_loop_stage(x, &kin, &contact, ws, dx);
        self.force_integral_stage(x, &contact, arm.reachable, dx);
        let tilt = ws.plant.dynamics.tilt();
        let cmd = self.position_stage(x, &kin, &contact, &refs, tilt, dx);
        let tau_b = self.attitude_stage(x, &kin, &cmd, refs.yaw, dx);
        let s = &mut ws.signals;
        let (u1, tau_b) = self.vehicle_feedforward_stage(
            x,
            &mut ws.plant.dynamics,
            &ws.nudot_ref,
            &cmd,
            &contact,
            tau_b,
            s,
        );
        let command = self.allocation_stage(x, u1, &tau_b, s);
        let input = match &command {
            RotorCommand::Wrench(force, torque) => RotorInput::Wrench {
                force: *force,
                torque: *torque,
            },
            RotorCommand::Thrusts(f) => RotorInput::Thrusts(&f[..self.plant.rotors().len()]),
        };
        let obs = Observation { kin, contact };
        let lay = &self.layout;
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
        let ev = Evaluation {
            kin: &kin,
            contact: &contact,
            refs: &refs,
            corr: &corr,
            arm: &arm,
            cmd: &cmd,
            wrench: &wrench,
        };
        self.record_signals(x, &ev, ws);
        Ok(())
    }
    /// Signals stage: the values at hand for output (see [`Signals::u`],
    /// [`Signals::rotor_speeds`]); joint torques are the controller's, before the contact.
    fn record_signals<T: Scalar>(
        &self,
        x: &[T],
        ev: &Evaluation<'_, T>,
        ws: &mut ClosedLoopWorkspace<T>,
    ) {
        let s = &mut ws.signals;
        let (refs, kin, c) = (&ev.refs, &ev.kin, &ev.contact);
        let p_ref = refs.p_ref;
        s.position_ref = [p_ref[0], p_ref[1], p_ref[2]];
        s.attitude_ref = [ev.cmd.phi_r.val(), ev.cmd.theta_r.val(), refs.yaw];
        s.wrench = [
            ev.wrench.0[2].val(),
            ev.wrench.1[0].val(),
            ev.wrench.1[1].val(),
            ev.wrench.1[2].val(),
        ];
        s.thrust_constant = self.plant.rotors().k_t();
        s.n_rotors = self.plant.rotors().len();
        for (r, q_d) in s.joint_ref.iter_mut().zip(&ws.q_d) {
            *r = q_d.val();
        }
        for (t, tau) in s
            .joint_torque
            .iter_mut()
            .zip(&ws.tau[Model::joint_index(0)..])
        {
            *t = tau.val();
        }
        let corr = ev.corr.c.val();
        for k in 0..3 {
            s.tip_ref[k] = refs.tip[k][0];
            // the correction acts along the inward normal −n (along +x for the paper's wall)
            s.tip_desired[k] = refs.tip[k][0] - corr * c.normal[k];
            s.tip[k] = kin.tip[k].val() - p_ref[k];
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
        s.force_integral = self.layout.force_integral.map_or(0.0, |i| x[i].val());
        s.depth = c.depth;
        s.reachable = ev.arm.reachable;
    }
}
