//! The plant right-hand side in two steps: [`Plant::observe`] (kinematics and the wall's
//! contact force at the state) and [`Plant::derivative`] (the generalized force of the
//! actuators and the contact, paper eq. 19, and the multibody state derivative, eq. 5);
//! [`Plant::rhs`] chains them for an actuator vector.

use super::Plant;
use crate::dynamics::{
    ControlledDynamics, TaskPoint, TaskSpace, Workspace, add_arm_point_force, euler_rate_matrix,
    frame_in_base, frame_position, frame_velocity, joint_transforms, state_derivative_with_rates,
    velocities,
};
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::products::{cross, mat_mul, mat_tr_vec, mat_vec, scale};
use crate::spatial::{Mat3, Vec3, euler_zyx, euler_zyx_angles, se3_exp_step, se3_log};
use crate::vehicle::MAX_ROTORS;

/// The vehicle's and the tip's motion at the evaluated state.
#[derive(Clone, Copy, Debug)]
pub struct Kinematics<T: Scalar> {
    /// Euler angles η = (φ, θ, ψ).
    pub eta: Vec3<T>,
    /// Euler rates η̇.
    pub eta_dot: Vec3<T>,
    /// Vehicle position (world).
    pub pos: Vec3<T>,
    /// Vehicle velocity (world), R v.
    pub v_world: Vec3<T>,
    /// Body angular rate ω = (p, q, r).
    pub omega: Vec3<T>,
    /// Tip position in vehicle axes from the body origin.
    pub r_tip: Vec3<T>,
    /// Tip position (world).
    pub tip: Vec3<T>,
}

/// The surfaces' action on the tip.
#[derive(Clone, Copy, Debug)]
pub struct ContactState<T: Scalar> {
    /// Contact force (world): normal push plus friction.
    pub force: Vec3<T>,
    /// Measured normal force f ≥ 0 (the force sensor's reading).
    pub f: T,
    /// The contact force in vehicle axes (zero out of contact).
    pub force_body: Vec3<T>,
    /// Its moment about the body origin, `r_tip × F` (vehicle axes; zero out of contact).
    pub moment: Vec3<T>,
    /// The outward normal n at the contact: of the surface nearest the tip (the deepest in
    /// contact), evaluated at the tip, so that on a curved surface it carries its derivative
    /// with the tip's motion; zero without a wall or surface.
    pub normal: Vec3<T>,
    /// Penetration depth into that surface (0 without a wall or surface).
    pub depth: f64,
    /// Whether any surface pushes the tip.
    pub in_contact: bool,
}

/// What the plant's sensors see at a state: its kinematics and the contact. Computed once per
/// evaluation; controllers read it and [`Plant::derivative`] applies its contact force.
#[derive(Clone, Copy, Debug)]
pub struct Observation<T: Scalar> {
    /// Vehicle and tip motion.
    pub kin: Kinematics<T>,
    /// The wall's force on the tip.
    pub contact: ContactState<T>,
}

/// How the rotors' effect reaches the plant.
#[derive(Clone, Copy, Debug)]
pub enum RotorInput<'a, T: Scalar> {
    /// Thrust commands F_i (N), one per rotor, held within `[0, k_T w_max²]`. With the motor
    /// lag on, the rotor speeds lag toward `sqrt(F_i / k_T)` and the thrusts follow the speeds.
    Thrusts(&'a [T]),
    /// The body wrench (force, torque about the centre of mass, vehicle axes) of thrusts
    /// within their bounds, for a caller whose allocation already has it (`B F` exactly as
    /// allocated); only without motor lag.
    Wrench {
        /// Body force (N).
        force: Vec3<T>,
        /// Body torque (N·m).
        torque: Vec3<T>,
    },
}

/// Per-evaluation buffers of the plant for one scalar type.
#[derive(Clone, Debug)]
pub struct PlantWorkspace<T: Scalar> {
    /// The multibody workspace (joint transforms, velocities, accelerations of the last
    /// evaluation; controllers read it between [`Plant::observe`] and [`Plant::derivative`]).
    pub dynamics: Workspace<T>,
    /// Generalized force τ (vehicle wrench, then joint torques).
    pub(super) tau: Vec<T>,
    /// The contact forces on the further contact frames at the last observation.
    pub(super) points: Vec<PointForce<T>>,
    /// The tip's 6 × nv frame Jacobian (the implicit contact step).
    pub(super) jac: Vec<T>,
    /// `M⁻¹ J_linᵀ`, its three columns one after another (the implicit contact step).
    pub(super) mass_inv_jt: Vec<T>,
    /// Buffers of the closed-form Jacobian (`jacobian.rs`), made on its first call.
    pub(super) jacobian: Option<Box<super::jacobian::JacobianScratch>>,
}

/// A contact force on a contact frame other than the tip.
#[derive(Clone, Copy, Debug)]
pub struct PointForce<T: Scalar> {
    /// The frame.
    pub frame: usize,
    /// Its position in vehicle axes from the body origin.
    pub r: Vec3<T>,
    /// The force in vehicle axes.
    pub force_body: Vec3<T>,
}

impl<T: Scalar> PlantWorkspace<T> {
    /// Buffers for `plant` (room for a force on every further contact frame, so that the
    /// right-hand side never allocates).
    pub fn new(plant: &Plant) -> Self {
        Self {
            dynamics: Workspace::new(&plant.model),
            tau: vec![T::zero(); plant.model.nv()],
            points: Vec::with_capacity(plant.contact_frames.len()),
            jac: vec![T::zero(); 6 * plant.model.nv()],
            mass_inv_jt: vec![T::zero(); 3 * plant.model.nv()],
            jacobian: None,
        }
    }
}

/// `[a, b, c]` of the first three entries of `s`.
pub(crate) fn v3<T: Scalar>(s: &[T]) -> Vec3<T> {
    let [a, b, c] = s[..3] else {
        unreachable!("a slice of length 3")
    };
    Vec3::new(a, b, c)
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

impl Plant {
    /// The kinematics of the model state `x = [q, ν]` (joint transforms and body velocities
    /// into `ws`, the vehicle's world velocity, Euler rates and the tip position) and the
    /// wall's contact force on the tip (paper eq. 18, with damping and friction when the wall
    /// has them; the tip velocity only if the force needs it).
    #[inline(always)]
    pub fn observe<T: Scalar>(
        &self,
        x: &[T],
        ws: &mut PlantWorkspace<T>,
    ) -> Result<Observation<T>> {
        self.prepare_observation(x, &mut ws.dynamics)?;
        Ok(self.observation(x, ws))
    }

    /// The kinematics passes of the model state `x` into `d` that [`Self::observation`]
    /// reads; errors at gimbal lock.
    #[inline(always)]
    pub(crate) fn prepare_observation<T: Scalar>(
        &self,
        x: &[T],
        d: &mut Workspace<T>,
    ) -> Result<()> {
        let (m, nv) = (&self.model, self.model.nv());
        joint_transforms(m, d, &x[..nv]);
        velocities(m, d, &x[nv..2 * nv]);
        d.check_attitude()
    }

    /// [`Self::observe`] at the state `x` whose kinematics `ws` holds
    /// ([`Self::prepare_observation`]): no error path, so that the observation is built
    /// where it is used.
    #[inline(always)]
    pub(crate) fn observation<T: Scalar>(
        &self,
        x: &[T],
        ws: &mut PlantWorkspace<T>,
    ) -> Observation<T> {
        let d = &ws.dynamics;
        // the contact first, from the tip alone, so that the observation is built in place
        let (r_tip, tip) = self.tip_after(x, d);
        let contact = self.contact(&tip, &r_tip, d);
        if !self.contact_frames.is_empty() {
            self.point_contacts(&v3(&x[3..6]), d, &mut ws.points);
        }
        Observation {
            kin: self.kinematics_with_tip(x, d, r_tip, tip),
            contact,
        }
    }

    /// The tip's penetration depth into the wall at the model state `x` (m; negative: free;
    /// −1 without a wall), from the joint transforms alone: the event function whose zero
    /// crossings are contact onset and exit.
    pub fn contact_depth(&self, x: &[f64], ws: &mut PlantWorkspace<f64>) -> f64 {
        let Some(w) = &self.wall else { return -1.0 };
        let m = &self.model;
        joint_transforms(m, &mut ws.dynamics, &x[..m.nv()]);
        let pos = Vec3::new(x[3], x[4], x[5]);
        let p = frame_position(m, &ws.dynamics, &pos, self.tip_frame);
        w.depth(&[p[0], p[1], p[2]])
    }

    /// The vehicle's and the tip's motion at the model state `x` (joint transforms and body
    /// velocities into `d`).
    pub(super) fn kinematics<T: Scalar>(
        &self,
        x: &[T],
        d: &mut Workspace<T>,
    ) -> Result<Kinematics<T>> {
        self.prepare_observation(x, d)?;
        Ok(self.kinematics_after(x, d))
    }

    /// [`Self::kinematics`] for the kinematics passes already in `d`.
    #[inline(always)]
    fn kinematics_after<T: Scalar>(&self, x: &[T], d: &Workspace<T>) -> Kinematics<T> {
        let (r_tip, tip) = self.tip_after(x, d);
        self.kinematics_with_tip(x, d, r_tip, tip)
    }

    /// The tip in vehicle axes and in the world, for the kinematics passes in `d`.
    #[inline(always)]
    fn tip_after<T: Scalar>(&self, x: &[T], d: &Workspace<T>) -> (Vec3<T>, Vec3<T>) {
        let r_tip = frame_in_base(&self.model, d, self.tip_frame);
        // by reference: a copy of a dual rotation is a large memcpy
        (r_tip, v3(&x[3..6]) + mat_vec(&d.rot, &r_tip))
    }

    /// [`Self::kinematics_after`] with the tip already at hand.
    #[inline(always)]
    fn kinematics_with_tip<T: Scalar>(
        &self,
        x: &[T],
        d: &Workspace<T>,
        r_tip: Vec3<T>,
        tip: Vec3<T>,
    ) -> Kinematics<T> {
        let nv = self.model.nv();
        let (q, nu) = (&x[..nv], &x[nv..2 * nv]);
        let omega = v3(&nu[..3]);
        Kinematics {
            eta: v3(&q[..3]),
            eta_dot: euler_rates_of(&d.euler_rates_checked(), &omega),
            pos: v3(&q[3..6]),
            v_world: mat_vec(&d.rot, &v3(&nu[3..6])),
            omega,
            r_tip,
            tip,
        }
    }

    /// The tip's contact: the wall's and every surface's force summed; the normal, normal
    /// force and depth those of the nearest surface (the deepest in contact, else the closest:
    /// the one the force controller acts on).
    #[inline(always)]
    fn contact<T: Scalar>(
        &self,
        tip: &Vec3<T>,
        r_tip: &Vec3<T>,
        d: &Workspace<T>,
    ) -> ContactState<T> {
        let tip_velocity = || frame_velocity(&self.model, d, self.tip_frame);
        let (mut force, mut f, mut normal, mut depth) = match &self.wall {
            Some(w) => {
                let c = w.contact_by(tip, tip_velocity);
                let n = w.normal();
                let normal = Vec3::new(T::c(n[0]), T::c(n[1]), T::c(n[2]));
                (c.force, c.normal_force, normal, c.depth.val())
            }
            None => (Vec3::zeros(), T::zero(), Vec3::zeros(), 0.0),
        };
        let mut pushing = f.val() > 0.0;
        if !self.environment.surfaces.is_empty() {
            let mut nearest = if self.wall.is_some() {
                -depth
            } else {
                f64::INFINITY
            };
            let mut velocity = None;
            for s in &self.environment.surfaces {
                let sc = s.contact_by(tip, || *velocity.get_or_insert_with(tip_velocity));
                force += sc.contact.force;
                pushing |= sc.contact.normal_force.val() > 0.0;
                let distance = -sc.contact.depth.val();
                if distance < nearest {
                    nearest = distance;
                    f = sc.contact.normal_force;
                    normal = sc.normal;
                    depth = -distance;
                }
            }
        }
        // out of contact the force is zero and every contact term downstream vanishes
        let in_contact = pushing;
        let (force_body, moment) = if in_contact {
            let f_body = mat_tr_vec(&d.rot, &force);
            (f_body, cross(r_tip, &f_body))
        } else {
            (Vec3::zeros(), Vec3::zeros())
        };
        ContactState {
            force,
            f,
            force_body,
            moment,
            normal,
            depth,
            in_contact,
        }
    }

    /// The contact forces on the further contact frames (`contact.points` besides the tip),
    /// each the sum over the wall and the surfaces, into `out` as (frame, position in vehicle
    /// axes, force in vehicle axes) for the frames that touch.
    fn point_contacts<T: Scalar>(
        &self,
        pos: &Vec3<T>,
        d: &Workspace<T>,
        out: &mut Vec<PointForce<T>>,
    ) {
        out.clear();
        for &frame in &self.contact_frames {
            let r = frame_in_base(&self.model, d, frame);
            let p = pos + mat_vec(&d.rot, &r);
            let mut velocity = None;
            let mut v = || *velocity.get_or_insert_with(|| frame_velocity(&self.model, d, frame));
            let mut force = Vec3::zeros();
            let mut pushing = false;
            if let Some(w) = &self.wall {
                let c = w.contact_by(&p, &mut v);
                force += c.force;
                pushing |= c.normal_force.val() > 0.0;
            }
            for s in &self.environment.surfaces {
                let c = s.contact_by(&p, &mut v).contact;
                force += c.force;
                pushing |= c.normal_force.val() > 0.0;
            }
            if pushing {
                out.push(PointForce {
                    frame,
                    r,
                    force_body: mat_tr_vec(&d.rot, &force),
                });
            }
        }
    }

    /// The penetration depth of contact frame `frame` into the wall (`surface = None`) or
    /// surface `surface` at the model state `x` (m; negative: free), from the joint
    /// transforms alone: an event function whose zero crossings are contact onset and exit.
    pub fn point_depth(
        &self,
        x: &[f64],
        ws: &mut PlantWorkspace<f64>,
        frame: usize,
        surface: Option<usize>,
    ) -> f64 {
        let m = &self.model;
        joint_transforms(m, &mut ws.dynamics, &x[..m.nv()]);
        let pos = Vec3::new(x[3], x[4], x[5]);
        let p = frame_position(m, &ws.dynamics, &pos, frame);
        match surface {
            None => self.wall.map_or(-1.0, |w| w.depth(&[p[0], p[1], p[2]])),
            Some(i) => -self.environment.surfaces[i].distance(&p),
        }
    }

    /// The model state derivative `dx` at the state `x` that `obs` observed (with `ws` still
    /// holding its kinematics), for the rotor input `rotors` and joint torques
    /// `joint_torques`: the generalized force (rotor wrench, joint torques, the contact force
    /// through the tip Jacobian, paper eq. 19) and the multibody dynamics (eq. 5). With the
    /// motor lag on, `w` are the rotor-speed states and `dw` receives their rates. Returns
    /// the body wrench (force, torque) the rotors produce.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub fn derivative<T: Scalar>(
        &self,
        x: &[T],
        w: &[T],
        obs: &Observation<T>,
        rotors: RotorInput<'_, T>,
        joint_torques: &[T],
        ws: &mut PlantWorkspace<T>,
        dx: &mut [T],
        dw: &mut [T],
    ) -> Result<(Vec3<T>, Vec3<T>)> {
        let (force, torque) = self.rotor_wrench(rotors, w, dw);
        let (m, tau) = (&self.model, &mut ws.tau);
        let dynamics = &ws.dynamics;
        for k in 0..3 {
            tau[k] = torque[k];
            tau[3 + k] = force[k];
        }
        saturated_joint_torques(m, joint_torques, &mut tau[6..]);
        let c = &obs.contact;
        if c.in_contact {
            for k in 0..3 {
                tau[k] += c.moment[k];
                tau[3 + k] += c.force_body[k];
            }
            add_arm_point_force(
                m,
                dynamics,
                self.tip_frame,
                &obs.kin.r_tip,
                &c.force_body,
                tau,
            );
        }
        for p in &ws.points {
            let moment = cross(&p.r, &p.force_body);
            for k in 0..3 {
                tau[k] += moment[k];
                tau[3 + k] += p.force_body[k];
            }
            add_arm_point_force(m, dynamics, p.frame, &p.r, &p.force_body, tau);
        }
        // the kinematics of (q, ν) and the rates η̇, R v from the observation are still at hand
        let n = m.n_state();
        state_derivative_with_rates(
            m,
            &mut ws.dynamics,
            &x[..n],
            tau,
            &obs.kin.eta_dot,
            &obs.kin.v_world,
            &mut dx[..n],
        )?;
        Ok((force, torque))
    }

    /// The rotors' body wrench; with the motor lag, the speed states' rates into `dw`.
    #[inline(always)]
    fn rotor_wrench<T: Scalar>(
        &self,
        input: RotorInput<'_, T>,
        w: &[T],
        dw: &mut [T],
    ) -> (Vec3<T>, Vec3<T>) {
        let r = &self.rotors;
        match input {
            RotorInput::Wrench { force, torque } => (force, torque),
            RotorInput::Thrusts(thrusts) => {
                let n = r.len();
                let f_max = r.f_max();
                let mut f = [T::zero(); MAX_ROTORS];
                for (fi, &ti) in f.iter_mut().zip(thrusts).take(n) {
                    // within the bounds (and on them, so that the derivative from inside the
                    // box survives at an active bound) the command passes unchanged; a thrust
                    // clamped from outside is constant
                    *fi = if ti.val() < 0.0 {
                        T::zero()
                    } else if ti.val() > f_max {
                        T::c(f_max)
                    } else {
                        ti
                    };
                }
                if r.n_states() == 0 {
                    return r.wrench_of_forces(&f[..n]);
                }
                let mut w_cmd = [T::zero(); MAX_ROTORS];
                for (wc, &fi) in w_cmd.iter_mut().zip(&f).take(n) {
                    if fi.val() > 0.0 {
                        *wc = (fi / r.k_t()).sqrt();
                    }
                }
                r.lag_derivative(w, &w_cmd[..n], dw);
                r.wrench_of_speeds(w)
            }
        }
    }

    /// The plant state derivative `ẋ = f(t, x, u)` for the plant state `x` (model state, then
    /// the rotor speeds with the motor lag on) and the actuator vector `u` (rotor thrusts, then
    /// joint torques). The plant is time-invariant; `t` is there for the callers' uniformity.
    /// Returns what the sensors saw at `x`.
    pub fn rhs<T: Scalar>(
        &self,
        _t: f64,
        x: &[T],
        u: &[T],
        dx: &mut [T],
        ws: &mut PlantWorkspace<T>,
    ) -> Result<Observation<T>> {
        let n = self.model.n_state();
        let m = self.rotors.len();
        let obs = self.observe(&x[..n], ws)?;
        let (x, w) = x.split_at(n);
        let (dx, dw) = dx.split_at_mut(n);
        let thrusts = RotorInput::Thrusts(&u[..m]);
        self.derivative(x, w, &obs, thrusts, &u[m..], ws, dx, dw)?;
        Ok(obs)
    }
}

/// The joint torques `commanded`, each held within `±effort` where the joint has an effort
/// limit (a held torque is constant), into `tau`; joints without one pass unchanged. One pass
/// instead of a copy and a clamp: a copy of a few entries is a library call.
#[inline(always)]
fn saturated_joint_torques<T: Scalar>(model: &Model, commanded: &[T], tau: &mut [T]) {
    for ((t, &c), link) in tau.iter_mut().zip(commanded).zip(&model.links) {
        *t = match link.joint.limits.effort {
            Some(e) if c.val() > e => T::c(e),
            Some(e) if c.val() < -e => T::c(-e),
            _ => c,
        };
    }
}

/// The plant as the dynamics of a shooting problem: state `x = (q, ν, w)` (configuration,
/// velocities, rotor speeds with the motor lag), control the actuator vector with its bounds.
impl ControlledDynamics for Plant {
    type Workspace<T: Scalar> = PlantWorkspace<T>;
    fn nx(&self) -> usize {
        self.n_state()
    }
    fn nu(&self) -> usize {
        self.n_controls()
    }
    fn nq(&self) -> usize {
        self.model.nv()
    }
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn workspace<T: Scalar>(&self) -> PlantWorkspace<T> {
        PlantWorkspace::new(self)
    }
    fn rhs<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        u: &[T],
        dx: &mut [T],
        ws: &mut PlantWorkspace<T>,
    ) -> Result<()> {
        Plant::rhs(self, t, x, u, dx, ws).map(|_| ())
    }
    /// `q̇ = V(q) ν` of paper eq. (5): Euler rates `W(φ, θ) ω`, world velocity `R v`, joint
    /// rates. At gimbal lock (where [`Plant::rhs`] has already failed) the rates are NaN.
    fn configuration_rate<T: Scalar>(
        &self,
        q: &[T],
        nu: &[T],
        qdot: &mut [T],
        _: &mut PlantWorkspace<T>,
    ) {
        let omega = v3(&nu[..3]);
        let eta_dot = match euler_rate_matrix(q[0], q[1]) {
            Ok(w) => euler_rates_of(&w, &omega),
            Err(_) => Vec3::repeat(T::c(f64::NAN)),
        };
        let v_world = mat_vec(&euler_zyx(q[0], q[1], q[2]), &v3(&nu[3..6]));
        for k in 0..3 {
            qdot[k] = eta_dot[k];
            qdot[3 + k] = v_world[k];
        }
        qdot[6..].copy_from_slice(&nu[6..]);
    }
    /// The base's pose moved by the exponential of its body twist, `(R, p) · Exp(h ω, h v)`
    /// (as Pinocchio integrates a free flyer), back in Euler angles on the branch of `q`'s;
    /// the joints `q_j + h q̇_j`.
    fn integrate_configuration<T: Scalar>(
        &self,
        q: &[T],
        nu: &[T],
        h: f64,
        qnext: &mut [T],
        _: &mut PlantWorkspace<T>,
    ) {
        let rot = euler_zyx(q[0], q[1], q[2]);
        let (omega, v) = (scale(&v3(&nu[..3]), h), scale(&v3(&nu[3..6]), h));
        let (rot_next, pos_next) = se3_exp_step(&rot, &v3(&q[3..6]), &omega, &v);
        let eta = euler_zyx_angles(&rot_next, [0, 1, 2].map(|k| q[k].val()));
        for k in 0..3 {
            qnext[k] = eta[k];
            qnext[3 + k] = pos_next[k];
        }
        for ((qn, &qi), &vi) in qnext[6..].iter_mut().zip(&q[6..]).zip(&nu[6..]) {
            *qn = qi + T::c(h) * vi;
        }
    }
    /// The base pose times the SE(3) exponential of the tangent's body twist
    /// `(δ[..3], δ[3..6])` (rotation, then translation, body axes), back in Euler angles on
    /// the branch of `x`'s; the other states plainly.
    fn integrate_state<T: Scalar>(&self, x: &[f64], dx: &[T], out: &mut [T]) {
        let rot = euler_zyx(x[0], x[1], x[2]).map(T::c);
        let pos = Vec3::new(x[3], x[4], x[5]).map(T::c);
        let (rot1, pos1) = se3_exp_step(&rot, &pos, &v3(&dx[..3]), &v3(&dx[3..6]));
        let eta = euler_zyx_angles(&rot1, [x[0], x[1], x[2]]);
        for k in 0..3 {
            out[k] = eta[k];
            out[3 + k] = pos1[k];
        }
        for ((o, &xi), &d) in out[6..].iter_mut().zip(&x[6..]).zip(&dx[6..]) {
            *o = d + xi;
        }
    }
    /// The base pose (Euler angles and position).
    fn manifold_dims(&self) -> usize {
        6
    }
    /// The body twist `log(M₀⁻¹ M₁)` between the base poses (as Pinocchio's `difference` of a
    /// free flyer), the other states plainly.
    fn state_difference<T: Scalar>(&self, x0: &[f64], x1: &[T], out: &mut [T]) {
        let rot0 = euler_zyx(x0[0], x0[1], x0[2]).map(T::c);
        let rot1 = euler_zyx(x1[0], x1[1], x1[2]);
        let dp = v3(&x1[3..6]) - Vec3::new(x0[3], x0[4], x0[5]).map(T::c);
        let rel = mat_mul(&rot0.transpose(), &rot1);
        let (omega, v) = se3_log(&rel, &mat_tr_vec(&rot0, &dp));
        for k in 0..3 {
            out[k] = omega[k];
            out[3 + k] = v[k];
        }
        for ((o, &a), &b) in out[6..].iter_mut().zip(&x0[6..]).zip(&x1[6..]) {
            *o = b - a;
        }
    }
    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        Plant::control_bounds(self)
    }
    /// In closed form out of contact and without motor lag (`src/plant/jacobian.rs`).
    fn rhs_jacobian(
        &self,
        _t: f64,
        x: &[f64],
        u: &[f64],
        xdot: &mut [f64],
        fx: &mut [f64],
        fu: &mut [f64],
        ws: &mut PlantWorkspace<f64>,
    ) -> Result<bool> {
        super::jacobian::rhs_jacobian(self, x, u, xdot, fx, fu, ws)
    }
    /// The wall's force on the tip taken implicit in the tip velocity
    /// (`src/plant/implicit.rs`).
    fn implicit_contact_increment<T: Scalar>(
        &self,
        x: &[T],
        dt: f64,
        dv: &mut [T],
        ws: &mut PlantWorkspace<T>,
    ) -> Result<()> {
        super::implicit::implicit_contact_increment(self, x, dt, dv, ws)
    }
}

/// The plant's vehicle position, tip position and velocity (world) and the tip's normal
/// contact force, from [`Plant::observe`] (paper eq. 18 for the force).
impl TaskSpace for Plant {
    fn task_point<T: Scalar>(&self, x: &[T], ws: &mut PlantWorkspace<T>) -> Result<TaskPoint<T>> {
        let obs = self.observe(&x[..self.model.n_state()], ws)?;
        Ok(TaskPoint {
            vehicle_position: obs.kin.pos,
            tip: obs.kin.tip,
            tip_velocity: frame_velocity(&self.model, &ws.dynamics, self.tip_frame),
            normal_force: obs.contact.f,
        })
    }
}
