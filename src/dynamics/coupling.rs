//! The coupling wrench between arm and vehicle (paper eqs. 11–16).

use super::rnea::{gravity_in_base, rnea_backward_step, rnea_forward};
use super::{Workspace, joint_transforms, velocities};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};

/// The wrench the arm exerts on the vehicle, about the body origin in body axes, gravity
/// included, by the Newton–Euler recursion (paper eqs. 11–16): outward from the vehicle's twist
/// and acceleration (`nu[..6]`, `nudot[..6]`) through the joints' angles, rates and
/// accelerations, then inward summing each link's inertial and gravity forces. It is minus the
/// wrench the vehicle transmits through the arm's root joints.
///
/// Consistency (tested): with `nudot` from forward dynamics, the vehicle's own Newton–Euler
/// equation `I₀ a₀ + v₀ ×* I₀ v₀ = τ₀ + coupling` holds, where `a₀` includes gravity.
pub fn coupling_wrench<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    nudot: &[T],
) -> Force<T> {
    ws.debug_check(model, &[q.len(), nu.len(), nudot.len()]);
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    coupling_wrench_after_kinematics(model, ws, nu, nudot)
}

/// [`coupling_wrench`] for a workspace that already holds the kinematics
/// ([`joint_transforms`], [`velocities`]) of exactly this configuration and `nu`.
pub fn coupling_wrench_after_kinematics<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    nu: &[T],
    nudot: &[T],
) -> Force<T> {
    ws.debug_check(model, &[nu.len(), nudot.len()]);
    // the passes of RNEA up to the base's wrench f₀ (the joint forces are not needed)
    rnea_forward(model, ws, nu, Some(nudot));
    for i in (1..ws.nb).rev() {
        rnea_backward_step(ws, i);
    }
    let a0 = Motion::from_slice(&nudot[..6]) - gravity_in_base(model, ws);
    let v0 = ws.v[0];
    let i0 = &ws.inertia_re[0];
    let own = i0.mul_motion_of(&a0) + v0.cross_force(&i0.mul_motion_of(&v0));
    own - ws.f[0]
}
