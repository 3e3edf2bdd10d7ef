//! The one closed-loop right-hand side, generic over the scalar: a pipeline of stages
//! ([`super::stages`], [`super::arm`]) over one evaluation.

use super::arm::ArmReference;
use super::point_force::add_arm_point_force;
use super::stages::{ContactState, Correction, Kinematics, ProducedWrench, ReferencePoint};
use super::{ClosedLoop, Signals};
use crate::control::position::PositionCommand;
use crate::dynamics::{Workspace, state_derivative_with_rates};
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Scalar;

/// Per-evaluation buffers of [`ClosedLoop::rhs`] for one scalar type.
#[derive(Clone, Debug)]
pub struct ClosedLoopWorkspace<T: Scalar> {
    /// The multibody workspace.
    pub dynamics: Workspace<T>,
    /// Generalized force τ (vehicle wrench, then joint torques).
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
        let nv = sys.model.nv();
        let n = sys.model.n_joints();
        Self {
            dynamics: Workspace::new(&sys.model),
            tau: vec![T::zero(); nv],
            nudot_ref: vec![T::zero(); nv],
            q_d: vec![T::zero(); n],
            q_d_dot: vec![T::zero(); n],
            clik: super::clik::ClikWorkspace::new(&sys.model),
            signals: Signals::new(n),
        }
    }
}

/// What the stages of one evaluation hand to the signals and plant stages (borrowed: the
/// stages' results stay where they were computed).
pub(crate) struct Evaluation<'a, T: Scalar> {
    pub kin: &'a Kinematics<T>,
    pub contact: &'a ContactState<T>,
    pub refs: &'a ReferencePoint,
    pub corr: &'a Correction<T>,
    pub arm: &'a ArmReference,
    pub cmd: &'a PositionCommand<T>,
    pub wrench: &'a ProducedWrench<T>,
}

impl ClosedLoop {
    /// The closed-loop state derivative `ẋ = F(t, x)`, stage by stage: kinematics, contact,
    /// references, impedance filter, joint references (analytic IK, CLIK or direct), joint
    /// loops (eq. 22) with the joint feed-forwards, force integral, position loop with
    /// eq. (24), attitude loop, coupling and contact feed-forwards, rotor allocation with
    /// saturation, and the multibody dynamics with the contact force mapped through the tip
    /// Jacobian. Fills `ws.signals`. Allocation-free.
    pub fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> Result<()> {
        let kin = self.kinematics_stage(x, &mut ws.dynamics)?;
        let contact = self.contact_stage(&kin, &ws.dynamics);
        let refs = self.references_stage(t);
        let corr = self.impedance_stage(x, &contact, dx);
        let arm = self.joint_reference_stage(x, &kin, &refs, &corr, ws, dx)?;
        self.joint_loop_stage(x, &kin, &contact, ws, dx);
        self.force_integral_stage(x, &contact, arm.reachable, dx);
        let tilt = ws.dynamics.tilt();
        let cmd = self.position_stage(x, &kin, &contact, &refs, tilt, dx);
        let tau_b = self.attitude_stage(x, &kin, &cmd, refs.yaw, dx);
        let s = &mut ws.signals;
        let (u1, tau_b) = self.vehicle_feedforward_stage(
            x,
            &mut ws.dynamics,
            &ws.nudot_ref,
            &cmd,
            &contact,
            tau_b,
            s,
        );
        let wrench = self.allocation_stage(x, u1, &tau_b, dx, s);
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
        self.plant_stage(x, &ev, ws, dx)
    }

    /// Plant stage: the generalized force (rotor wrench, joint torques, the contact force
    /// through the tip Jacobian, paper eq. 19) and the multibody state derivative.
    fn plant_stage<T: Scalar>(
        &self,
        x: &[T],
        ev: &Evaluation<'_, T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()> {
        let (m, tau) = (&self.model, &mut ws.tau);
        for k in 0..3 {
            tau[k] = ev.wrench.torque[k];
            tau[3 + k] = ev.wrench.force[k];
        }
        let c = &ev.contact;
        if c.in_contact {
            for k in 0..3 {
                tau[k] += c.moment[k];
                tau[3 + k] += c.force_body[k];
            }
            add_arm_point_force(
                m,
                &ws.dynamics,
                self.tip_frame,
                &ev.kin.r_tip,
                &c.force_body,
                tau,
            );
        }
        // the kinematics of (q, ν) and the rates η̇, R v from the first stage are still at hand
        let n_plant = self.layout.n_plant;
        state_derivative_with_rates(
            m,
            &mut ws.dynamics,
            &x[..n_plant],
            tau,
            &ev.kin.eta_dot,
            &ev.kin.v_world,
            &mut dx[..n_plant],
        )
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
            ev.wrench.force[2].val(),
            ev.wrench.torque[0].val(),
            ev.wrench.torque[1].val(),
            ev.wrench.torque[2].val(),
        ];
        s.thrust_constant = self.rotors.k_t();
        s.n_rotors = self.rotors.len();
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
