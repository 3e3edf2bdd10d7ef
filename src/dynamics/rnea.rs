//! Recursive Newton–Euler algorithm (inverse dynamics) on the floating base.

use super::{Workspace, joint_transforms, velocities};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Motion, Vec3};

/// Gravity as a spatial acceleration in vehicle coordinates: `(0, Rᵀ (0, 0, −g))`.
#[inline(always)]
pub(crate) fn gravity_in_base<T: Scalar>(model: &Model, ws: &Workspace<T>) -> Motion<T> {
    let g = -model.gravity;
    let r = &ws.rot;
    Motion::new(
        Vec3::zeros(),
        Vec3::new(r[(2, 0)] * g, r[(2, 1)] * g, r[(2, 2)] * g),
    )
}

/// Inverse dynamics: the generalized force `τ = M(q) ν̇ + h(q, ν)` that produces the
/// generalized acceleration `nudot` (Featherstone Table 5.1 with the floating base as body 0;
/// gravity enters as the fictitious base acceleration `−a_g`). Equivalent to the paper's
/// Newton–Euler recursion, eqs. (11)–(15), extended to the vehicle.
pub fn rnea<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    nudot: &[T],
    tau: &mut [T],
) {
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    rnea_passes(model, ws, nu, nudot, tau);
}

/// The forward and backward passes of [`rnea`], for kinematics already computed.
pub(crate) fn rnea_passes<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    nu: &[T],
    nudot: &[T],
    tau: &mut [T],
) {
    let ag = gravity_in_base(model, ws);
    ws.a[0] = Motion::from_slice(&nudot[..6]) - ag;
    let v0 = ws.v[0];
    let i0 = &ws.inertia_re[0];
    ws.f[0] = i0.mul_motion_of(&ws.a[0]) + v0.cross_force(&i0.mul_motion_of(&v0));
    for i in 1..ws.nb {
        let ap = ws.a[ws.parent[i]];
        let vi = ws.v[i];
        let sq = ws.joint_motion(i, nu[5 + i]);
        ws.a[i] = ws.xup_motion(i, &ap) + ws.joint_motion(i, nudot[5 + i]) + vi.cross_motion(&sq);
        let ii = &ws.inertia_re[i];
        ws.f[i] = ii.mul_motion_of(&ws.a[i]) + vi.cross_force(&ii.mul_motion_of(&vi));
    }
    for i in (1..ws.nb).rev() {
        tau[5 + i] = ws.joint_force(i, &ws.f[i]);
        let fp = ws.xup_tr_force(i, &ws.f[i]);
        let p = ws.parent[i];
        ws.f[p] += fp;
    }
    ws.f[0].write_to(tau);
}
