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
    ws.debug_check(model, &[q.len(), nu.len(), nudot.len(), tau.len()]);
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    rnea_passes(model, ws, nu, Some(nudot), tau);
}

/// The forward and backward passes of [`rnea`], for kinematics already computed, into `tau`;
/// `nudot = None` is zero acceleration: the bias `h(q, ν)`, skipping the acceleration terms.
#[inline(always)]
pub(crate) fn rnea_passes<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    nu: &[T],
    nudot: Option<&[T]>,
    tau: &mut [T],
) {
    rnea_forward(model, ws, nu, nudot);
    for i in (1..ws.nb).rev() {
        tau[Model::body_joint_index(i)] = rnea_backward_step(ws, i);
    }
    ws.f[0].write_to(tau);
}

/// The forward pass of RNEA: body accelerations `a_i = X_i a_λ(i) + S_i ν̇_i + v_i × S_i ν_i`
/// and net body wrenches `f_i = I_i a_i + v_i ×* I_i v_i`, from the base acceleration
/// `ν̇[..6] − a_g`; `nudot = None` is zero acceleration (the bias terms only).
#[inline(always)]
pub(crate) fn rnea_forward<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    nu: &[T],
    nudot: Option<&[T]>,
) {
    let ag = gravity_in_base(model, ws);
    let v0 = ws.v[0];
    let i0 = &ws.inertia_re[0];
    let (a0, inertial) = match nudot {
        Some(nd) => {
            let a0 = Motion::from_slice(&nd[..6]) - ag;
            (a0, i0.mul_motion_of(&a0))
        }
        None => {
            let a0 = Motion::new(Vec3::zeros(), -ag.lin);
            (a0, i0.mul_linear_of(&a0.lin))
        }
    };
    ws.a[0] = a0;
    ws.f[0] = inertial + v0.cross_force(&i0.mul_motion_of(&v0));
    for i in 1..ws.nb {
        let vi = ws.v[i];
        let mut ai = ws.xup_motion(i, &ws.a[ws.parent[i]]);
        if let Some(nd) = nudot {
            ws.add_joint_motion(i, &mut ai, nd[Model::body_joint_index(i)]);
        }
        ai += ws.cross_joint_motion(i, &vi, nu[Model::body_joint_index(i)]);
        ws.a[i] = ai;
        let ii = &ws.inertia_re[i];
        ws.f[i] = ii.mul_motion_of(&ai) + vi.cross_force(&ii.mul_motion_of(&vi));
    }
}

/// One step of RNEA's backward pass: adds `f_i` to its parent's wrench and returns joint
/// `i`'s generalized force `S_iᵀ f_i` (the entry `Model::body_joint_index(i)` of τ).
#[inline(always)]
pub(crate) fn rnea_backward_step<T: Scalar>(ws: &mut Workspace<T>, i: usize) -> T {
    let tau_i = ws.joint_force(i, &ws.f[i]);
    let fp = ws.xup_tr_force(i, &ws.f[i]);
    let p = ws.parent[i];
    ws.f[p] += fp;
    tau_i
}
