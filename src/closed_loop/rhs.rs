//! The one closed-loop right-hand side (SPEC §4), generic over the scalar.

use super::point_force::add_arm_point_force;
use super::{ClosedLoop, ImpedanceMode, JointReferenceMode, Signals};
use crate::control::attitude::attitude_torque;
use crate::control::impedance::correction_acceleration;
use crate::control::joint::{PlanarMotion, inverse_kinematics, joint_torque};
use crate::control::position::{commanded_acceleration, thrust_and_attitude};
use crate::dynamics::{
    Workspace, coupling_wrench_after_kinematics, frame_in_base, frame_velocity, joint_transforms,
    state_derivative_with_rates, velocities,
};
use crate::error::Result;
use crate::scalar::Scalar;
use crate::spatial::products::{cross, mat_tr_vec, mat_vec};
use crate::spatial::trig::sin_cos_f64;
use crate::spatial::{Mat3, Vec3};

/// Per-evaluation buffers of [`ClosedLoop::rhs`] for one scalar type.
#[derive(Clone, Debug)]
pub struct ClosedLoopWorkspace<T: Scalar> {
    /// The multibody workspace.
    pub dynamics: Workspace<T>,
    tau: Vec<T>,
    nudot_ref: Vec<T>,
    /// The signals of the last evaluation.
    pub signals: Signals,
}

impl<T: Scalar> ClosedLoopWorkspace<T> {
    /// Allocates the buffers for `sys`.
    pub fn new(sys: &ClosedLoop) -> Self {
        let nv = sys.model.nv();
        Self {
            dynamics: Workspace::new(&sys.model),
            tau: vec![T::zero(); nv],
            nudot_ref: vec![T::zero(); nv],
            signals: Signals::default(),
        }
    }
}

fn v3<T: Scalar>(s: &[T]) -> Vec3<T> {
    let [a, b, c] = s[..3] else {
        unreachable!("a slice of length 3")
    };
    Vec3::new(a, b, c)
}

/// `[sin ψ, cos ψ]`, exact and free for the usual ψ = 0.
fn yaw_sin_cos(psi: f64) -> [f64; 2] {
    if psi == 0.0 {
        return [psi, 1.0];
    }
    let (s, c) = sin_cos_f64(psi);
    [s, c]
}

/// `W ω` for the Euler-rate matrix `W(φ, θ)`, whose first column is `(1, 0, 0)`
/// ([`crate::dynamics::euler_rate_matrix`]): six products instead of nine.
fn euler_rates_of<T: Scalar>(w: &Mat3<T>, omega: &Vec3<T>) -> Vec3<T> {
    Vec3::new(
        omega[0] + w[(0, 1)] * omega[1] + w[(0, 2)] * omega[2],
        w[(1, 1)] * omega[1] + w[(1, 2)] * omega[2],
        w[(2, 1)] * omega[1] + w[(2, 2)] * omega[2],
    )
}

/// `c − v` for a constant `c`, without lifting `c` to `T` (`T − f64` touches only the real
/// part; negation is exact, so the value is the same as `T::c(c) − v`).
fn minus_offset<T: Scalar>(v: &Vec3<T>, c: &Vec3<f64>) -> Vec3<T> {
    Vec3::new(-(v[0] - c[0]), -(v[1] - c[1]), -(v[2] - c[2]))
}

impl ClosedLoop {
    /// The closed-loop state derivative `ẋ = F(t, x)`: references, wall contact, impedance
    /// filter, joint reference (IK or direct) and joint PID (eq. 22), position loop with
    /// eq. (24), attitude loop, optional coupling and contact feed-forward, rotor allocation
    /// with saturation, and the multibody dynamics with the contact force mapped through the
    /// tip Jacobian. Fills `ws.signals`. Allocation-free.
    pub fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut ClosedLoopWorkspace<T>,
    ) -> Result<()> {
        let m = &self.model;
        let lay = &self.layout;
        let n = m.n_joints();
        let nv = 6 + n;
        let (q, nu) = (&x[..nv], &x[nv..2 * nv]);
        let g = m.gravity;
        let mass = m.total_mass();
        let theta = q[1];
        let eta = v3(&q[..3]);
        let pos = v3(&q[3..6]);
        let omega = v3(&nu[..3]);
        let v_body = v3(&nu[3..6]);
        let ClosedLoopWorkspace {
            dynamics: d,
            tau,
            nudot_ref,
            signals: s,
        } = ws;

        // plant kinematics
        joint_transforms(m, d, q);
        velocities(m, d, nu);
        // by reference: a copy of a dual rotation is a large memcpy
        let rot = &d.rot;
        let v_world = mat_vec(rot, &v_body);
        let eta_dot = euler_rates_of(&d.euler_rates()?, &omega);
        let r_tip = frame_in_base(m, d, self.tip_frame);
        let tip = pos + mat_vec(rot, &r_tip);

        // wall contact (SPEC §5); the tip velocity only if the wall's force needs it
        let (f_world, f_meas, n_wall, depth) = match &self.wall {
            Some(w) => {
                let c = w.contact_by(&tip, || frame_velocity(m, d, self.tip_frame));
                (c.force, c.normal_force, w.normal(), c.depth.val())
            }
            None => (Vec3::zeros(), T::zero(), [0.0; 3], 0.0),
        };
        // out of contact the force is zero and every contact term below vanishes
        let in_contact = f_meas.val() > 0.0;
        let (f_body, moment) = if in_contact {
            let f_body = mat_tr_vec(rot, &f_world);
            (f_body, cross(&r_tip, &f_body))
        } else {
            (Vec3::zeros(), Vec3::zeros())
        };

        // references
        let pr = self.references.position.map(|s| s.eval(t));
        let p_ref = Vec3::new(pr[0][0], pr[1][0], pr[2][0]);
        let v_ref = Vec3::new(pr[0][1], pr[1][1], pr[2][1]);
        let psi_r = self.references.yaw;
        let [xr, xr_d, xr_dd] = self.references.tip_x.eval(t);

        // impedance filter (eqs. 17–21, 25)
        let (c, c_dot) = (x[lay.impedance], x[lay.impedance + 1]);
        let e_imp = match self.options.impedance {
            ImpedanceMode::Trajectory => -f_meas,
            ImpedanceMode::Force { f_d } => -(f_meas - f_d),
        };
        let c_ddot = correction_acceleration(&self.gains.impedance, c, c_dot, e_imp);
        let x_d = c + xr;
        let x_d_dot = c_dot + xr_d;

        // joint reference and joint loop (eq. 22)
        let compensation = self.options.coupling_compensation;
        if compensation {
            nudot_ref[..6].iter_mut().for_each(|v| *v = T::zero());
        }
        let mut joint_ref0 = 0.0;
        let mut joint_torque0 = 0.0;
        for k in 0..n {
            let (a_d, a_d_dot, a_dd) = match &self.options.joint_reference {
                JointReferenceMode::InverseKinematics => {
                    let x_t = x_d + p_ref[0];
                    let x_t_dot = x_d_dot + v_ref[0];
                    let vehicle = PlanarMotion {
                        theta,
                        theta_dot: eta_dot[1],
                        x: pos[0],
                        x_dot: v_world[0],
                    };
                    let r =
                        inverse_kinematics(self.arm_length, &vehicle, [x_t, x_t_dot, T::c(xr_dd)]);
                    (r.angle, r.rate, r.accel_ref)
                }
                JointReferenceMode::Direct(sig) => {
                    let [a, ad, add] = sig[k].eval(t);
                    (T::c(a), T::c(ad), T::c(add))
                }
            };
            let e = a_d - q[6 + k];
            dx[lay.int_joint + k] = e;
            let ta = joint_torque(
                &self.gains.joint,
                e,
                x[lay.int_joint + k],
                a_d_dot - nu[6 + k],
            );
            tau[6 + k] = ta;
            if compensation {
                nudot_ref[6 + k] = a_dd;
            }
            if k == 0 {
                joint_ref0 = a_d.val();
                joint_torque0 = ta.val();
            }
        }

        // position loop (SPEC §4.1) with contact-wrench feed-forward (§4.6)
        let e_pos = minus_offset(&pos, &p_ref);
        let ie_pos = v3(&x[lay.int_position..]);
        let accel_ff = if self.options.contact_feedforward && in_contact {
            let k = f_meas / mass;
            Vec3::new(-(k * n_wall[0]), -(k * n_wall[1]), -(k * n_wall[2]))
        } else {
            Vec3::zeros()
        };
        let gains_pos = [
            self.gains.position(0),
            self.gains.position(1),
            self.gains.position(2),
        ];
        let accel = commanded_acceleration(
            gains_pos,
            &e_pos,
            &ie_pos,
            &minus_offset(&v_world, &v_ref),
            &accel_ff,
        );
        let cmd = thrust_and_attitude(accel, mass, g, d.tilt(), yaw_sin_cos(psi_r));
        dx[lay.int_position..lay.int_position + 3].copy_from_slice(e_pos.as_slice());

        // attitude loop (SPEC §4.2)
        let eta_r = Vec3::new(cmd.phi_r, cmd.theta_r, T::c(psi_r));
        let e_att = eta_r - eta;
        let ie_att = v3(&x[lay.int_attitude..]);
        let mut tau_b = attitude_torque(
            &self.gains.attitude,
            &m.base.inertia,
            &e_att,
            &ie_att,
            &eta_dot,
            &omega,
        );
        dx[lay.int_attitude..lay.int_attitude + 3].copy_from_slice(e_att.as_slice());

        // coupling compensation (SPEC §4.3)
        let u1 = if compensation {
            let cw = coupling_wrench_after_kinematics(m, d, nu, nudot_ref);
            tau_b -= cw.ang;
            for k in 0..3 {
                s.coupling[k] = cw.ang[k].val();
                s.coupling[3 + k] = cw.lin[k].val();
            }
            (accel[2] + g) * m.base.mass / d.tilt() - cw.lin[2]
        } else {
            s.coupling = [0.0; 6];
            cmd.thrust
        };

        // contact-torque feed-forward (SPEC §4.6): τ_b −= r_tip × F (body axes)
        if self.options.contact_feedforward && in_contact {
            tau_b -= moment;
        }

        // rotor allocation with saturation (SPEC §4.7), optional motor lag
        let nr = self.rotors.len();
        let (body_force, body_torque) = if lay.n_rotor_states > 0 {
            let alloc = self.rotors.allocate(u1, &tau_b);
            let w = &x[lay.rotor_speeds..lay.rotor_speeds + nr];
            self.rotors.lag_derivative(
                w,
                alloc.speeds(),
                &mut dx[lay.rotor_speeds..lay.rotor_speeds + nr],
            );
            for (f, wi) in s.rotor_forces.iter_mut().zip(w) {
                *f = self.rotors.k_t() * wi.val() * wi.val();
            }
            s.saturated = alloc.any_saturated();
            self.rotors.wrench_of_speeds(w)
        } else {
            let p = self.rotors.produced_wrench(u1, &tau_b);
            s.rotor_forces = p.force;
            s.saturated = p.saturated;
            (p.body_force, p.body_torque)
        };

        // generalized force: rotors, joint torques, contact through the tip Jacobian (eq. 19)
        for k in 0..3 {
            tau[k] = body_torque[k];
            tau[3 + k] = body_force[k];
        }
        if in_contact {
            for k in 0..3 {
                tau[k] += moment[k];
                tau[3 + k] += f_body[k];
            }
            add_arm_point_force(m, d, self.tip_frame, &r_tip, &f_body, tau);
        }

        // impedance filter derivative, then the plant
        dx[lay.impedance] = c_dot;
        dx[lay.impedance + 1] = c_ddot;
        // the kinematics of (q, ν) and the rates η̇, R v from the top are still at hand
        state_derivative_with_rates(
            m,
            d,
            &x[..lay.n_plant],
            tau,
            &eta_dot,
            &v_world,
            &mut dx[..lay.n_plant],
        )?;

        // signals for output: values at hand only (see `Signals::u`, `Signals::rotor_speeds`)
        s.position_ref = [p_ref[0], p_ref[1], p_ref[2]];
        s.attitude_ref = [cmd.phi_r.val(), cmd.theta_r.val(), psi_r];
        s.wrench = [
            body_force[2].val(),
            body_torque[0].val(),
            body_torque[1].val(),
            body_torque[2].val(),
        ];
        s.thrust_constant = self.rotors.k_t();
        s.n_rotors = nr;
        s.joint_ref = joint_ref0;
        s.tip_ref = xr;
        s.tip_desired = x_d.val();
        s.tip = tip[0].val() - p_ref[0];
        s.tip_world = [tip[0].val(), tip[1].val(), tip[2].val()];
        s.contact_force = f_meas.val();
        s.depth = depth;
        s.joint_torque = joint_torque0;
        Ok(())
    }
}
