//! The arm's stages of the closed-loop right-hand side: the joint references (analytic
//! inverse kinematics of the paper's arm, closed-loop inverse kinematics of any arm, or direct
//! signals) and the joint loops (paper eq. 22 per joint, with the joint feed-forwards).

use super::stages::{Correction, ReferencePoint};
use super::{Cascade, ImpedanceMode, JointReferenceMode};
use crate::closed_loop::ClosedLoopWorkspace;
use crate::control::joint::{PlanarMotion, inverse_kinematics, joint_torque};
use crate::dynamics::{add_body_point_force, add_gravity_torque};
use crate::model::Model;
use crate::plant::Plant;
use crate::plant::{ContactState, Kinematics};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::spatial::products::mat_tr_vec;

/// What the joint-reference stage tells later stages.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ArmReference {
    /// Whether the tip target is within reach (not clamped by the inverse kinematics).
    pub reachable: bool,
}

impl Cascade {
    /// Joint-reference stage: fills `ws.q_d`, `ws.q_d_dot` and (for the coupling
    /// compensation) the reference joint accelerations `ws.nudot_ref[6..]`; CLIK also writes
    /// the derivatives of its joint-reference states.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn joint_reference_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        kin: &Kinematics<T>,
        refs: &ReferencePoint,
        corr: &Correction<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> crate::error::Result<ArmReference> {
        match &self.options.joint_reference {
            JointReferenceMode::InverseKinematics => Ok(self.analytic_ik(kin, refs, corr, ws)),
            JointReferenceMode::Clik => self.clik_stage(plant, x, refs, corr, ws, dx),
            JointReferenceMode::Direct(sig) => {
                for (k, s) in sig.iter().enumerate() {
                    let [a, ad, add] = s.eval(refs.t);
                    ws.q_d[k] = T::c(a);
                    ws.q_d_dot[k] = T::c(ad);
                    ws.nudot_ref[Model::joint_index(k)] = T::c(add);
                }
                Ok(ArmReference { reachable: true })
            }
        }
    }

    /// The paper arm's analytic inverse kinematics of the desired tip `X_T = p_ref,x + x_r + c`
    /// along world x, with the measured position and pitch.
    #[inline(always)]
    fn analytic_ik<T: Scalar>(
        &self,
        kin: &Kinematics<T>,
        refs: &ReferencePoint,
        corr: &Correction<T>,
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> ArmReference {
        let [xr, xr_d, xr_dd] = refs.tip[0];
        let x_t = corr.c + xr + refs.p_ref[0];
        let x_t_dot = corr.c_dot + xr_d + refs.v_ref[0];
        let vehicle = PlanarMotion {
            theta: kin.eta[1],
            theta_dot: kin.eta_dot[1],
            x: kin.pos[0],
            x_dot: kin.v_world[0],
        };
        let r = inverse_kinematics(self.arm_length, &vehicle, [x_t, x_t_dot, T::c(xr_dd)]);
        ws.q_d[0] = r.angle;
        ws.q_d_dot[0] = r.rate;
        ws.nudot_ref[6] = r.accel_ref;
        ArmReference {
            reachable: !r.clamped,
        }
    }

    /// Joint-loop stage, paper eq. (22) per joint with its own gains,
    /// `T = Kp (q_d − q) + Ki ∫(q_d − q) + Kd (q̇_d − q̇)`, plus the joint feed-forwards when
    /// on (`friction`: the friction force to cancel, from the friction feed-forward stage);
    /// writes the joint torques into `ws.tau[6..]` and the error integrals' derivatives.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn joint_loop_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        kin: &Kinematics<T>,
        contact: &ContactState<T>,
        friction: &Vec3<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) {
        let lay = &self.layout;
        let (n, nv) = (lay.n_joints, plant.model().nv());
        let joints = Model::joint_index(0)..Model::joint_index(n);
        let (q, q_dot) = (&x[joints.clone()], &x[nv + joints.start..nv + joints.end]);
        let integral = &x[lay.int_joint..lay.int_joint + n];
        let e_rate = &mut dx[lay.int_joint..lay.int_joint + n];
        let torques = &mut ws.tau[joints];
        for k in 0..n {
            let e = ws.q_d[k] - q[k];
            e_rate[k] = e;
            let e_dot = ws.q_d_dot[k] - q_dot[k];
            let g = self.joint_gains.of(k);
            torques[k] = joint_torque(&g, e, integral[k], e_dot);
        }
        if self.options.joint_feedforward {
            self.joint_feedforward(plant, x, kin, contact, friction, ws, dx);
        }
    }

    /// The joint feed-forwards: the arm's gravity torque at the measured configuration, the
    /// desired contact force `− w_c J_qᵀ (F_d n)` (force tracking) and the friction
    /// `− J_qᵀ F̂_t` (in contact; F̂_t from the friction feed-forward stage); writes the
    /// contact-presence filter's derivative `w_c' = ([f > 0] − w_c) / 0.1 s`.
    #[allow(clippy::too_many_arguments)]
    fn joint_feedforward<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        kin: &Kinematics<T>,
        contact: &ContactState<T>,
        friction: &Vec3<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) {
        let m = plant.model();
        add_gravity_torque(m, &ws.plant.dynamics, &mut ws.tau);
        let n_w = contact.normal;
        let along = |s: T| Vec3::new(s * n_w[0], s * n_w[1], s * n_w[2]);
        let mut f_joint = Vec3::<T>::zeros();
        if let (Some(i), ImpedanceMode::Force { f_d }) =
            (self.layout.contact_presence, self.options.impedance)
        {
            let target = if contact.in_contact { 1.0 } else { 0.0 };
            dx[i] = -(x[i] - target) * (1.0 / CONTACT_PRESENCE_TIME);
            f_joint += along(x[i] * f_d);
        }
        if contact.in_contact {
            f_joint += *friction;
        }
        // −J_qᵀ F: the point force −F at the tip, in vehicle axes
        let f_b = -mat_tr_vec(&ws.plant.dynamics.rot, &f_joint);
        let tip_body = m.frames[plant.tip_frame()].body;
        add_body_point_force(
            m,
            &ws.plant.dynamics,
            tip_body,
            &kin.r_tip,
            &f_b,
            &mut ws.tau,
        );
    }
}

/// Time constant of the contact-presence filter w_c (s).
pub const CONTACT_PRESENCE_TIME: f64 = 0.1;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::frame_jacobian;
    use crate::scenario::builtin;

    /// The joint feed-forwards equal the gravity torque minus `J_qᵀ (w_c F_d n + F_t)`,
    /// with `J_q` from [`frame_jacobian`].
    #[test]
    fn joint_feedforward_is_the_jacobian_transpose_of_the_forces() {
        let sc = builtin("arm3-slide").unwrap();
        let sys = sc.closed_loop(None).unwrap();
        let mut plant = sc.initial_plant_state();
        plant[6..9].copy_from_slice(sys.posture());
        plant[1] = 0.04;
        plant[9 + 3] = 0.02; // sliding: a tangential tip velocity
        plant[9 + 4] = -0.05;
        let mut x = sys.initial_state(&plant);
        let w_c = sys.layout().contact_presence.unwrap();
        x[w_c] = 0.7;
        let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
        let n_model = sys.layout().n_plant;
        let obs = sys.plant.observe(&x[..n_model], &mut ws.plant).unwrap();
        let (kin, c) = (obs.kin, obs.contact);
        assert!(c.in_contact);
        let mut dx = vec![0.0; sys.dim()];
        ws.tau.iter_mut().for_each(|t| *t = 0.0);
        let n = c.normal;
        let f_t = c.force - Vec3::new(c.f * n[0], c.f * n[1], c.f * n[2]);
        sys.controller
            .joint_feedforward(&sys.plant, &x, &kin, &c, &f_t, &mut ws, &mut dx);
        let nv = sys.model().nv();
        let mut g = vec![0.0; nv];
        add_gravity_torque(sys.model(), &ws.plant.dynamics, &mut g);
        let mut jac = vec![0.0; 6 * nv];
        frame_jacobian(sys.model(), &ws.plant.dynamics, sys.tip_frame(), &mut jac);
        assert!(f_t.norm() > 0.05, "friction {}", f_t.norm());
        let push = Vec3::new(n[0], n[1], n[2]) * (0.7 * 1.0) + f_t;
        for k in 0..3 {
            let col = Model::joint_index(k);
            let jt: f64 = (0..3).map(|i| jac[(3 + i) * nv + col] * push[i]).sum();
            let want = g[col] - jt;
            assert!(
                (ws.tau[col] - want).abs() < 1e-14,
                "{k}: {} vs {want}",
                ws.tau[col]
            );
        }
        assert!((dx[w_c] - (1.0 - 0.7) / CONTACT_PRESENCE_TIME).abs() < 1e-12);
    }
}
