//! The plant alone under commanded rotor thrusts and joint torques (actuator mode): the
//! multibody dynamics of paper eq. (5) with the rotors' body wrench, the joint torques and
//! the wall's force at the tip mapped through the tip Jacobian (paper eq. 19).

use crate::closed_loop::{ClosedLoop, add_tip_force};
use crate::dynamics::state_derivative_after_kinematics;
use crate::dynamics::{Workspace, frame_in_base, frame_velocity, joint_transforms, velocities};
use crate::error::Result;
use crate::spatial::Vec3;
use crate::spatial::products::{cross, mat_tr_vec, mat_vec};

/// Buffers of [`plant_rhs`].
#[derive(Clone, Debug)]
pub struct PlantBuffers {
    /// Multibody workspace.
    pub dynamics: Workspace<f64>,
    /// Generalized force.
    pub tau: Vec<f64>,
}

impl PlantBuffers {
    /// Buffers for the plant of `sys`.
    pub fn new(sys: &ClosedLoop) -> Self {
        Self {
            dynamics: Workspace::new(&sys.model),
            tau: vec![0.0; sys.model.nv()],
        }
    }
}

/// The force-sensor reading f (N) at plant state `x`: the wall's normal force on the tip, from
/// the kinematics alone (the tip velocity only when the wall has damping or friction).
pub fn contact_force(sys: &ClosedLoop, d: &mut Workspace<f64>, x: &[f64]) -> f64 {
    let Some(w) = &sys.wall else { return 0.0 };
    let m = &sys.model;
    let nv = m.nv();
    joint_transforms(m, d, &x[..nv]);
    let tf = sys.tip_frame();
    let r_tip = frame_in_base(m, d, tf);
    let tip = Vec3::new(x[3], x[4], x[5]) + mat_vec(&d.rot, &r_tip);
    w.contact_by(&tip, || {
        velocities(m, d, &x[nv..2 * nv]);
        frame_velocity(m, d, tf)
    })
    .normal_force
}

/// The plant state derivative with rotor thrusts `thrusts` (N, one per rotor) and joint
/// torques `torques`; returns the measured contact force f (N).
pub fn plant_rhs(
    sys: &ClosedLoop,
    b: &mut PlantBuffers,
    thrusts: &[f64],
    torques: &[f64],
    x: &[f64],
    dx: &mut [f64],
) -> Result<f64> {
    let m = &sys.model;
    let nv = m.nv();
    let d = &mut b.dynamics;
    joint_transforms(m, d, &x[..nv]);
    velocities(m, d, &x[nv..2 * nv]);
    let (force, torque) = sys.rotors.wrench_of_forces(thrusts);
    for k in 0..3 {
        b.tau[k] = torque[k];
        b.tau[3 + k] = force[k];
    }
    b.tau[6..].copy_from_slice(torques);
    let mut f_meas = 0.0;
    if let Some(w) = &sys.wall {
        let tf = sys.tip_frame();
        let r_tip = frame_in_base(m, d, tf);
        let pos = Vec3::new(x[3], x[4], x[5]);
        let tip = pos + mat_vec(&d.rot, &r_tip);
        let c = w.contact_by(&tip, || frame_velocity(m, d, tf));
        if c.normal_force > 0.0 {
            f_meas = c.normal_force;
            let f_body = mat_tr_vec(&d.rot, &c.force);
            add_tip_force(
                m,
                d,
                tf,
                &r_tip,
                &f_body,
                &cross(&r_tip, &f_body),
                &mut b.tau,
            );
        }
    }
    state_derivative_after_kinematics(m, d, x, &b.tau, dx)?;
    Ok(f_meas)
}
