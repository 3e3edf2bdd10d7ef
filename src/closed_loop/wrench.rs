//! The wrench controller of fully actuated vehicles (tilted rotors): the cascade's references,
//! impedance filter, joint references and joint loops, with a vehicle law that commands a
//! body force in three axes and a body torque instead of a thrust and a tilt.
//!
//! Position loop (the cascade's PID form, gains `position_xy`, `position_z`): the world
//! acceleration `a`; the body force `F_b = Rᵀ m (a + g e_z)`. Attitude loop (gains `attitude`)
//! toward the level attitude `(0, 0, ψ_r)`. The contact feed-forward cancels the measured
//! contact force and its moment directly, `F_b −= F_c`, `τ_b −= r_tip × F_c`, so the vehicle
//! pushes without tilting. The wrench is allocated by [`RotorSet::allocate_wrench`]
//! (exact while within the thrust bounds, bounded weighted least squares otherwise).

use super::cascade::{Cascade, Evaluation, minus_offset};
use super::controller::{Controller, RotorCommand};
use super::{ClosedLoopWorkspace, Signals};
use crate::control::position::{PositionCommand, commanded_acceleration};
use crate::dynamics::coupling_wrench_after_kinematics;
use crate::error::{Error, Result};
use crate::plant::{ContactState, Kinematics, Observation, Plant, v3};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
#[cfg(doc)]
use crate::vehicle::RotorSet;

/// The wrench controller: a [`Cascade`] for everything but the vehicle, whose position and
/// attitude loops command a body wrench. Build with [`Wrench::new`], which checks that the
/// rotors are fully actuated.
#[derive(Clone, Debug)]
pub struct Wrench {
    cascade: Cascade,
}

impl Wrench {
    /// The wrench controller of `plant` with the settings of `cascade`; fails, naming
    /// `controller.vehicle`, when the rotors' 6-row allocation has rank below 6.
    pub fn new(plant: &Plant, cascade: Cascade) -> Result<Self> {
        let rotors = plant.rotors();
        if !rotors.fully_actuated() {
            return Err(Error::input(
                "controller.vehicle",
                format!(
                    "\"wrench\" needs fully actuated rotors (force and torque allocation of rank 6), but these {} rotors give rank {}; use rotors.layout = \"hexa-tilted\" or the \"cascade\"",
                    rotors.len(),
                    rotors.full_allocation_rank()
                ),
            ));
        }
        Ok(Self { cascade })
    }

    /// The cascade whose references, gains and arm stages this controller uses.
    pub fn cascade(&self) -> &Cascade {
        &self.cascade
    }

    /// The cascade, to change its references while the layout stays.
    pub fn cascade_mut(&mut self) -> &mut Cascade {
        &mut self.cascade
    }
}

impl Controller for Wrench {
    /// The cascade's arm stages (references, impedance filter, joint references and loops,
    /// force integral), then the position loop, the level attitude loop, the feed-forwards
    /// and the wrench allocation.
    fn command<T: Scalar>(
        &self,
        plant: &Plant,
        t: f64,
        x: &[T],
        obs: &Observation<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<()> {
        let c = &self.cascade;
        let Observation { kin, contact } = obs;
        let refs = c.references_stage(t);
        let corr = c.impedance_stage(x, contact, dx);
        let arm = c.joint_reference_stage(plant, x, kin, &refs, &corr, ws, dx)?;
        let rot = &ws.plant.dynamics.rot;
        let ff = c.friction_feedforward_stage(kin, rot, contact, &refs, &corr);
        c.joint_loop_stage(plant, x, kin, contact, &ff.friction, ws, dx);
        c.force_integral_stage(x, contact, arm.reachable, dx);
        c.approach_stage(contact, arm.reachable, dx);
        let accel = self.position_stage(x, kin, &refs, dx);
        let level = PositionCommand {
            accel,
            thrust: T::zero(),
            phi_r: T::zero(),
            theta_r: T::zero(),
        };
        let tau_b = c.attitude_stage(plant, x, kin, &level, refs.yaw, dx);
        let (force_b, tau_b) = self.feedforward_stage(plant, x, ws, &accel, contact, tau_b);
        ws.command = self.allocation_stage(plant, &force_b, &tau_b, &mut ws.signals);
        let ev = Evaluation {
            refs: &refs,
            corr: &corr,
            arm: &arm,
            cmd: &level,
        };
        if ws.output_signals {
            c.record_signals(x, obs, &ev, ws);
        }
        Ok(())
    }
}

impl Wrench {
    /// Position loop: the commanded world acceleration (no contact term: the contact
    /// feed-forward acts on the force directly); writes the position-error integrals' rates.
    fn position_stage<T: Scalar>(
        &self,
        x: &[T],
        kin: &Kinematics<T>,
        refs: &super::cascade::ReferencePoint,
        dx: &mut [T],
    ) -> Vec3<T> {
        let c = &self.cascade;
        let o = c.layout().int_position;
        let e_pos = minus_offset(&kin.pos, &refs.p_ref);
        let ie_pos = v3(&x[o..]);
        let ve = minus_offset(&kin.v_world, &refs.v_ref);
        let gains = [0, 1, 2].map(|j| c.gains().position(j));
        let accel = commanded_acceleration(gains, &e_pos, &ie_pos, &ve, &Vec3::zeros());
        dx[o..o + 3].copy_from_slice(e_pos.as_slice());
        accel
    }

    /// Feed-forward stage: the body force `F_b = Rᵀ m (a + g e_z)`, with the coupling
    /// compensation (the base mass, minus the arm's coupling force and torque) where on, and
    /// the contact feed-forward `F_b −= F_c`, `τ_b −= r_tip × F_c` in contact.
    fn feedforward_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        ws: &mut ClosedLoopWorkspace<T>,
        accel: &Vec3<T>,
        contact: &ContactState<T>,
        mut tau_b: Vec3<T>,
    ) -> (Vec3<T>, Vec3<T>) {
        let (m, opts) = (plant.model(), self.cascade.options());
        let rot = ws.plant.dynamics.rotation();
        let mass = if opts.coupling_compensation {
            m.base.mass
        } else {
            m.total_mass()
        };
        let need = Vec3::new(
            accel[0] * mass,
            accel[1] * mass,
            (accel[2] + m.gravity) * mass,
        );
        // Rᵀ: world to body axes
        let mut force_b = Vec3::from_fn(|k, _| {
            rot[(0, k)] * need[0] + rot[(1, k)] * need[1] + rot[(2, k)] * need[2]
        });
        let s = &mut ws.signals;
        if opts.coupling_compensation {
            let nu = &x[m.nv()..2 * m.nv()];
            let cw = coupling_wrench_after_kinematics(m, &mut ws.plant.dynamics, nu, &ws.nudot_ref);
            tau_b -= cw.ang;
            force_b -= cw.lin;
            for k in 0..3 {
                s.coupling[k] = cw.ang[k].val();
                s.coupling[3 + k] = cw.lin[k].val();
            }
        } else {
            s.coupling = [0.0; 6];
        }
        if opts.contact_feedforward && contact.in_contact {
            force_b -= contact.force_body;
            tau_b -= contact.moment;
        }
        (force_b, tau_b)
    }

    /// Allocation stage: rotor forces of the body wrench within their bounds. Without motor
    /// lag, the wrench they produce; with it, the thrusts that the rotor speeds follow.
    fn allocation_stage<T: Scalar>(
        &self,
        plant: &Plant,
        force_b: &Vec3<T>,
        tau_b: &Vec3<T>,
        s: &mut Signals,
    ) -> RotorCommand<T> {
        let a = plant.rotors().allocate_wrench(force_b, tau_b);
        s.saturated = a.any_saturated();
        if self.cascade.layout().n_rotor_states > 0 {
            RotorCommand::Thrusts(a.force)
        } else {
            s.rotor_forces = a.force.map(|f| f.val());
            RotorCommand::Wrench(a.body_force, a.body_torque)
        }
    }
}
