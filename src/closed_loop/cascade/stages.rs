//! The stages of the closed-loop right-hand side that do not concern the arm: plant
//! kinematics, wall contact, references, the impedance filter, the position and attitude
//! loops, the feed-forwards on the vehicle, rotor allocation, the plant and the signals.
//! Each stage reads what earlier stages produced and returns its own part of the evaluation
//! ([`super::rhs`] chains them).

use super::Cascade;
use super::ImpedanceMode;
use super::options::{FrictionFeedforward, SLIDING_FADE_SPEED};
use crate::closed_loop::Signals;
use crate::closed_loop::controller::RotorCommand;
use crate::control::attitude::attitude_torque;
use crate::control::impedance::correction_acceleration;
use crate::control::position::{PositionCommand, commanded_acceleration, thrust_and_attitude};
use crate::dynamics::{Workspace, coupling_wrench_after_kinematics};
use crate::plant::Plant;
pub(crate) use crate::plant::v3;
use crate::plant::{ContactState, Kinematics};
use crate::scalar::Scalar;
use crate::spatial::products::{cross, mat_tr_vec};
use crate::spatial::trig::sin_cos_f64;
use crate::spatial::{Mat3, Vec3};

/// The references at time t.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ReferencePoint {
    /// The time t.
    pub t: f64,
    /// Position reference (world).
    pub p_ref: Vec3<f64>,
    /// Its velocity.
    pub v_ref: Vec3<f64>,
    /// Yaw reference ψ_r.
    pub yaw: f64,
    /// Tip reference per world axis: `[x_r, x_r', x_r'']`.
    pub tip: [[f64; 3]; 3],
}

/// What the feed-forwards cancel of the contact (zero out of contact).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ContactFeedforward<T: Scalar> {
    /// The friction F̂_t (world) the joint feed-forward cancels.
    pub friction: Vec3<T>,
    /// The contact torque (vehicle axes) the vehicle's feed-forward cancels.
    pub moment: Vec3<T>,
}

/// The impedance filter's state and input.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Correction<T: Scalar> {
    /// Correction c along the inward normal −n at the contact.
    pub c: T,
    /// Its rate ċ.
    pub c_dot: T,
    /// The outward normal n at the contact (zero without a surface).
    pub normal: Vec3<T>,
}

/// Time constant (s) with which the force integral bleeds off out of contact.
pub const FORCE_INTEGRAL_BLEED_TIME: f64 = 0.5;

/// How far (m) the tip must be off the surface for the force integral to bleed off: a
/// contact that flickers at the surface (a step's stage evaluated just outside) keeps its
/// integral.
pub const BLEED_CLEARANCE: f64 = 1e-3;

/// The force integral's rate out of contact, `z_f' = −z_f / τ_b` ([`FORCE_INTEGRAL_BLEED_TIME`]):
/// a value wound up before the contact was lost decays instead of freezing, so it cannot hold
/// the tip off the surface for good (zero while the integral is zero, as before the first
/// contact).
#[inline(always)]
fn bleed_off<T: Scalar>(z: T) -> T {
    -(z * (1.0 / FORCE_INTEGRAL_BLEED_TIME))
}

/// `[sin ψ, cos ψ]`, exact and free for the usual ψ = 0.
#[inline(always)]
fn yaw_sin_cos(psi: f64) -> [f64; 2] {
    if psi == 0.0 {
        return [psi, 1.0];
    }
    let (s, c) = sin_cos_f64(psi);
    [s, c]
}

/// `c − v` for a constant `c`, without lifting `c` to `T` (`T − f64` touches only the real
/// part; negation is exact, so the value is the same as `T::c(c) − v`).
pub(crate) fn minus_offset<T: Scalar>(v: &Vec3<T>, c: &Vec3<f64>) -> Vec3<T> {
    Vec3::new(-(v[0] - c[0]), -(v[1] - c[1]), -(v[2] - c[2]))
}

impl Cascade {
    /// References stage: position, yaw and tip references at time `t`.
    #[inline(always)]
    pub(crate) fn references_stage(&self, t: f64) -> ReferencePoint {
        let r = &self.references;
        // element by element: an array `map` is not always inlined
        let (p, tip) = (&r.position, &r.tip);
        let pr = [p[0].eval(t), p[1].eval(t), p[2].eval(t)];
        ReferencePoint {
            t,
            p_ref: Vec3::new(pr[0][0], pr[1][0], pr[2][0]),
            v_ref: Vec3::new(pr[0][1], pr[1][1], pr[2][1]),
            yaw: r.yaw,
            tip: [tip[0].eval(t), tip[1].eval(t), tip[2].eval(t)],
        }
    }

    /// Impedance stage, paper eqs. (17)–(21) and (25): the filter
    /// `M_d c'' + B_d c' + K_d c = E` with `E = −f` (trajectory tracking), `F_d − f`
    /// (force tracking) or `F_d − f + K_fi z_f` (force tracking with integral action); writes
    /// `(ċ, c'')` into `dx`.
    #[inline(always)]
    pub(crate) fn impedance_stage<T: Scalar>(
        &self,
        x: &[T],
        contact: &ContactState<T>,
        dx: &mut [T],
    ) -> Correction<T> {
        let o = self.layout.impedance;
        let (c, c_dot) = (x[o], x[o + 1]);
        let f = contact.f;
        let e = match self.options.impedance {
            ImpedanceMode::Trajectory => -f,
            ImpedanceMode::Force { f_d } => match self.layout.force_integral {
                None => -(f - f_d),
                Some(i) => -(f - f_d) + x[i] * self.options.force_integral,
            },
        };
        dx[o] = c_dot;
        dx[o + 1] = correction_acceleration(&self.gains.impedance, c, c_dot, e);
        let (c, c_dot) = self.with_approach(x, contact, c, c_dot);
        Correction {
            c,
            c_dot,
            normal: contact.normal,
        }
    }

    /// The correction with the approach offset added, `c + s_a` and its rate (approach mode
    /// only; otherwise `c` and `ċ` unchanged).
    #[inline(always)]
    fn with_approach<T: Scalar>(
        &self,
        x: &[T],
        contact: &ContactState<T>,
        c: T,
        c_dot: T,
    ) -> (T, T) {
        let Some(a) = self.layout.approach else {
            return (c, c_dot);
        };
        let rate = if self.approaching(contact) {
            self.options.approach_speed
        } else {
            0.0
        };
        (c + x[a], c_dot + rate)
    }

    /// Whether the approach mode advances the desired tip: F_d > 0 and no contact.
    fn approaching<T: Scalar>(&self, contact: &ContactState<T>) -> bool {
        matches!(self.options.impedance, ImpedanceMode::Force { f_d } if f_d > 0.0)
            && !contact.in_contact
    }

    /// Approach stage (`controller.approach_speed`): while F_d > 0, the tip touches nothing
    /// and the target is `reachable`, the approach offset grows at the approach speed,
    /// `s_a' = v_a`, moving the desired tip along −n towards the nearest surface; in contact
    /// it holds and the force law takes over.
    #[inline(always)]
    pub(crate) fn approach_stage<T: Scalar>(
        &self,
        contact: &ContactState<T>,
        reachable: bool,
        dx: &mut [T],
    ) {
        if let Some(a) = self.layout.approach {
            let advancing = self.approaching(contact) && reachable;
            dx[a] = T::c(if advancing {
                self.options.approach_speed
            } else {
                0.0
            });
        }
    }

    /// Force-integral stage: `z_f' = F_d − f` while the tip pushes, the target is `reachable`
    /// and `|K_fi z_f|` stays below a tenth of K_d (anti-windup); while the target is out of
    /// reach it runs only to draw the desired tip back out of the surface (the push above
    /// F_d), without that bound, so an arm stretched toward a target behind the surface
    /// cannot push the vehicle away, and once drawn back beyond the bound it runs on until
    /// the force is F_d; with the tip off the surface by more than [`BLEED_CLEARANCE`] the
    /// integral bleeds off ([`bleed_off`]); zero otherwise.
    #[inline(always)]
    pub(crate) fn force_integral_stage<T: Scalar>(
        &self,
        x: &[T],
        contact: &ContactState<T>,
        reachable: bool,
        dx: &mut [T],
    ) {
        let (Some(i), ImpedanceMode::Force { f_d }) =
            (self.layout.force_integral, self.options.impedance)
        else {
            return;
        };
        let bounded =
            (x[i].val() * self.options.force_integral).abs() < 0.1 * self.gains.impedance.k_d;
        let unwinding = contact.f.val() > f_d;
        let runs = if reachable {
            bounded || self.drawn_back(x)
        } else {
            unwinding
        };
        dx[i] = if contact.in_contact && runs {
            -(contact.f - f_d)
        } else if !contact.in_contact && contact.depth < -BLEED_CLEARANCE {
            bleed_off(x[i])
        } else {
            T::zero()
        };
    }

    /// Whether the force integral holds the desired tip drawn back out of the surface by
    /// more than its anti-windup bound, `K_fi z_f ≤ −K_d / 10`: the tip reference lies out
    /// of the arm's reach behind the surface.
    pub(crate) fn drawn_back<T: Scalar>(&self, x: &[T]) -> bool {
        self.layout.force_integral.is_some_and(|i| {
            x[i].val() * self.options.force_integral <= -0.1 * self.gains.impedance.k_d
        })
    }

    /// Position-loop stage (outer loop with the reference attitude, paper eq. 24 mended),
    /// with the contact-wrench feed-forward `a += f (−n)/m`; writes the position-error
    /// integrals' derivatives.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn position_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        kin: &Kinematics<T>,
        contact: &ContactState<T>,
        refs: &ReferencePoint,
        tilt: T,
        dx: &mut [T],
    ) -> PositionCommand<T> {
        let lay = &self.layout;
        let mass = plant.model().total_mass();
        let e_pos = minus_offset(&kin.pos, &refs.p_ref);
        let ie_pos = v3(&x[lay.int_position..]);
        let accel_ff = if self.options.contact_feedforward && contact.in_contact {
            let k = contact.f / mass;
            let n = contact.normal;
            Vec3::new(-(k * n[0]), -(k * n[1]), -(k * n[2]))
        } else {
            Vec3::zeros()
        };
        let gains = [0, 1, 2].map(|j| self.gains.position(j));
        let ve = minus_offset(&kin.v_world, &refs.v_ref);
        let accel = commanded_acceleration(gains, &e_pos, &ie_pos, &ve, &accel_ff);
        dx[lay.int_position..lay.int_position + 3].copy_from_slice(e_pos.as_slice());
        let yaw = yaw_sin_cos(refs.yaw);
        thrust_and_attitude(accel, mass, plant.model().gravity, tilt, yaw)
    }

    /// Attitude-loop stage: the body torque toward the reference attitude; writes the
    /// attitude-error integrals' derivatives.
    #[inline(always)]
    pub(crate) fn attitude_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        kin: &Kinematics<T>,
        cmd: &PositionCommand<T>,
        yaw: f64,
        dx: &mut [T],
    ) -> Vec3<T> {
        let lay = &self.layout;
        let eta_r = Vec3::new(cmd.phi_r, cmd.theta_r, T::c(yaw));
        let e_att = eta_r - kin.eta;
        let ie_att = v3(&x[lay.int_attitude..]);
        dx[lay.int_attitude..lay.int_attitude + 3].copy_from_slice(e_att.as_slice());
        attitude_torque(
            &self.gains.attitude,
            &plant.model().base.inertia,
            &e_att,
            &ie_att,
            &kin.eta_dot,
            &kin.omega,
        )
    }

    /// Friction feed-forward stage: the friction F̂_t (world) that the joint feed-forward
    /// cancels and the contact torque the vehicle's feed-forward cancels. F̂_t is the measured
    /// friction `F_t = F − f n` ([`FrictionFeedforward::Measured`]), its part `(F_t·w) w`
    /// along the desired sliding direction with `w = v̂_t / sqrt(|v̂_t|² + ε_v²)`, v̂_t the
    /// tangential part of the desired tip rate ([`FrictionFeedforward::Sliding`]), or zero;
    /// the torque is the measured `r_tip × F` (`Measured`), else that of `f n + F̂_t`. Both
    /// zero out of contact.
    #[inline(always)]
    pub(crate) fn friction_feedforward_stage<T: Scalar>(
        &self,
        kin: &Kinematics<T>,
        rot: &Mat3<T>,
        contact: &ContactState<T>,
        refs: &ReferencePoint,
        corr: &Correction<T>,
    ) -> ContactFeedforward<T> {
        if !contact.in_contact {
            return ContactFeedforward {
                friction: Vec3::zeros(),
                moment: Vec3::zeros(),
            };
        }
        let n = contact.normal;
        let along = |s: T| Vec3::new(s * n[0], s * n[1], s * n[2]);
        let f_t = contact.force - along(contact.f);
        let friction = match self.friction {
            FrictionFeedforward::Measured | FrictionFeedforward::Auto => {
                return ContactFeedforward {
                    friction: f_t,
                    moment: contact.moment,
                };
            }
            FrictionFeedforward::Off => Vec3::zeros(),
            FrictionFeedforward::Sliding => {
                // the desired tip rate X_T' = ċ (−n) + v_ref + x_r', and its tangential part
                let rate =
                    Vec3::from_fn(|k, _| corr.c_dot * (-n[k]) + (refs.v_ref[k] + refs.tip[k][1]));
                let v_t = rate - along(rate[0] * n[0] + rate[1] * n[1] + rate[2] * n[2]);
                let eps2 = SLIDING_FADE_SPEED * SLIDING_FADE_SPEED;
                let w = v_t / (v_t.dot(&v_t) + eps2).sqrt();
                w * f_t.dot(&w)
            }
        };
        let push = along(contact.f) + friction;
        ContactFeedforward {
            friction,
            moment: cross(&kin.r_tip, &mat_tr_vec(rot, &push)),
        }
    }

    /// Vehicle feed-forward stage: the Newton–Euler coupling compensation (paper Fig. 7:
    /// subtract the coupling torque, carry the arm through the coupling force) and the
    /// contact torque from the friction feed-forward stage (`τ_b −= r_tip × F`). Returns the
    /// thrust U1 and the body torque.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn vehicle_feedforward_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        d: &mut Workspace<T>,
        nudot_ref: &[T],
        cmd: &PositionCommand<T>,
        contact: &ContactState<T>,
        ff: &ContactFeedforward<T>,
        mut tau_b: Vec3<T>,
        s: &mut Signals,
    ) -> (T, Vec3<T>) {
        let m = plant.model();
        let u1 = if self.options.coupling_compensation {
            let nu = &x[m.nv()..2 * m.nv()];
            let cw = coupling_wrench_after_kinematics(m, d, nu, nudot_ref);
            tau_b -= cw.ang;
            for k in 0..3 {
                s.coupling[k] = cw.ang[k].val();
                s.coupling[3 + k] = cw.lin[k].val();
            }
            (cmd.accel[2] + m.gravity) * m.base.mass / d.tilt() - cw.lin[2]
        } else {
            s.coupling = [0.0; 6];
            cmd.thrust
        };
        if self.options.contact_feedforward && contact.in_contact {
            tau_b -= ff.moment;
        }
        (u1, tau_b)
    }

    /// Allocation stage: rotor forces from (U1, τ_b) with saturation. Without motor lag, the
    /// body wrench they produce; with it, the clamped thrusts that the rotor speeds follow.
    #[inline(always)]
    pub(crate) fn allocation_stage<T: Scalar>(
        &self,
        plant: &Plant,
        u1: T,
        tau_b: &Vec3<T>,
        s: &mut Signals,
    ) -> RotorCommand<T> {
        let rotors = plant.rotors();
        if self.layout.n_rotor_states > 0 {
            // the produced forces follow the speed states: the plant records them
            let alloc = rotors.allocate(u1, tau_b);
            s.saturated = alloc.any_saturated();
            RotorCommand::Thrusts(alloc.force)
        } else {
            let p = rotors.produced_wrench(u1, tau_b);
            s.rotor_forces = p.force;
            s.saturated = p.saturated;
            RotorCommand::Wrench(p.body_force, p.body_torque)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::builtin;

    fn contact_with(f: f64) -> ContactState<f64> {
        ContactState {
            force: Vec3::new(-f, 0.0, 0.0),
            f,
            force_body: Vec3::zeros(),
            moment: Vec3::zeros(),
            normal: Vec3::new(-1.0, 0.0, 0.0),
            depth: f / 100.0,
            in_contact: f > 0.0,
        }
    }

    /// The filter's input with integral action, `E = F_d − f + K_fi z_f`, by hand.
    #[test]
    fn impedance_with_integral_action() {
        let sys = builtin("arm2-force").unwrap().closed_loop(None).unwrap();
        let lay = sys.layout();
        let (o, z) = (lay.impedance, lay.force_integral.unwrap());
        let mut x = vec![0.0; sys.dim()];
        x[o] = 0.003;
        x[o + 1] = -0.02;
        x[z] = 0.01;
        let mut dx = vec![0.0; sys.dim()];
        sys.controller
            .impedance_stage(&x, &contact_with(1.5), &mut dx);
        let e = 2.0 - 1.5 + 30.0 * 0.01;
        let want = e - 50.0 * -0.02 - 625.0 * 0.003;
        assert!((dx[o + 1] - want).abs() < 1e-14, "{} vs {want}", dx[o + 1]);
        assert_eq!(dx[o], -0.02);
    }

    /// The force integral runs only in contact, with the target in reach and below its bound,
    /// out of reach while the push exceeds F_d, and without the bound once drawn back beyond it.
    #[test]
    fn force_integral_anti_windup() {
        let sys = builtin("arm2-force").unwrap().closed_loop(None).unwrap();
        let z = sys.layout().force_integral.unwrap();
        let mut x = vec![0.0; sys.dim()];
        let mut dx = vec![0.0; sys.dim()];
        let mut rate = |x: &[f64], f: f64, reachable: bool| {
            dx[z] = f64::NAN;
            sys.controller
                .force_integral_stage(x, &contact_with(f), reachable, &mut dx);
            dx[z]
        };
        assert_eq!(rate(&x, 1.5, true), 0.5);
        assert_eq!(rate(&x, 0.0, true), 0.0);
        assert_eq!(rate(&x, 1.5, false), 0.0);
        // out of reach, a push above F_d unwinds it
        assert_eq!(rate(&x, 2.5, false), -0.5);
        // drawn back beyond the bound it runs on, either way
        x[z] = -0.2 * 625.0 / 30.0;
        assert_eq!(rate(&x, 2.5, false), -0.5);
        assert_eq!(rate(&x, 2.5, true), -0.5);
        assert_eq!(rate(&x, 1.5, true), 0.5);
        assert_eq!(rate(&x, 1.5, false), 0.0);
        // |K_fi z_f| at a tenth of K_d: held
        x[z] = 0.1 * 625.0 / 30.0;
        assert_eq!(rate(&x, 1.5, true), 0.0);
    }

    /// Off the surface by more than the clearance, a wound-up integral decays with
    /// `z_f' = −z_f / τ_b`; at the surface it holds.
    #[test]
    fn force_integral_bleeds_off_away_from_the_surface() {
        let sys = builtin("arm2-force").unwrap().closed_loop(None).unwrap();
        let z = sys.layout().force_integral.unwrap();
        let mut x = vec![0.0; sys.dim()];
        x[z] = -0.05;
        let mut dx = vec![0.0; sys.dim()];
        let mut away = contact_with(0.0);
        away.depth = -2.0 * BLEED_CLEARANCE;
        sys.controller
            .force_integral_stage(&x, &away, true, &mut dx);
        assert_eq!(dx[z], 0.05 / FORCE_INTEGRAL_BLEED_TIME);
        away.depth = -0.5 * BLEED_CLEARANCE;
        sys.controller
            .force_integral_stage(&x, &away, true, &mut dx);
        assert_eq!(dx[z], 0.0);
    }
}
