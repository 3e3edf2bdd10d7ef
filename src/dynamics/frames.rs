//! Frame (tip) kinematics: world position, world velocity and the world-aligned Jacobian.
//!
//! These read the kinematics already in the workspace: call
//! [`joint_transforms`](super::joint_transforms) (position, Jacobian) and
//! [`velocities`](super::velocities) (velocity) first, or any algorithm that runs them.

use super::Workspace;
use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::spatial::products::mat_tr_vec_f64;

/// The origin of body `body`'s frame (its joint) in vehicle (body B) coordinates: the
/// translation of `i_X_0`, zero for the vehicle itself. Needs the joint transforms in `ws`.
pub fn body_origin_in_base<T: Scalar>(ws: &Workspace<T>, body: usize) -> Vec3<T> {
    if body == 0 {
        Vec3::zeros()
    } else {
        ws.x0[body].trans
    }
}

/// The rotation `E_iᵀ` from body `body`'s coordinates to the vehicle's (the identity for
/// the vehicle). Needs the joint transforms in `ws`.
pub fn body_rotation_to_base(ws: &Workspace<f64>, body: usize) -> crate::spatial::Mat3<f64> {
    if body == 0 {
        crate::spatial::Mat3::identity()
    } else {
        ws.x0[body].rot.transpose()
    }
}

/// The vehicle's body-to-world rotation R(φ, θ, ψ) of the last kinematics pass.
pub fn vehicle_rotation<T: Scalar>(ws: &Workspace<T>) -> crate::spatial::Mat3<T> {
    ws.rot
}

/// The frame's position in vehicle (body B) coordinates, `i_X_0⁻¹ p = r_i + E_iᵀ p` for a
/// frame at the constant `p` on body i (kept `f64` in the products). Needs the joint
/// transforms in `ws`.
pub fn frame_in_base<T: Scalar>(model: &Model, ws: &Workspace<T>, frame: usize) -> Vec3<T> {
    ws.debug_check(model, &[]);
    let fr = &model.frames[frame];
    if fr.body == 0 {
        fr.position.map(T::c)
    } else {
        let x = &ws.x0[fr.body];
        x.trans + mat_tr_vec_f64(&x.rot, &fr.position)
    }
}

/// The frame's world position `p + R · p_B` (paper eq. 3), with `pos` the vehicle position.
pub fn frame_position<T: Scalar>(
    model: &Model,
    ws: &Workspace<T>,
    pos: &Vec3<T>,
    frame: usize,
) -> Vec3<T> {
    ws.debug_check(model, &[]);
    pos + ws.rot * frame_in_base(model, ws, frame)
}

/// The frame point's world linear velocity.
pub fn frame_velocity<T: Scalar>(model: &Model, ws: &Workspace<T>, frame: usize) -> Vec3<T> {
    ws.debug_check(model, &[]);
    let fr = &model.frames[frame];
    let p = fr.position.map(T::c);
    let v = ws.v[fr.body];
    let lin = v.lin + v.ang.cross(&p);
    let in_base = if fr.body == 0 {
        lin
    } else {
        ws.x0[fr.body].rot.tr_mul(&lin)
    };
    ws.rot * in_base
}

/// The frame's 6 × nv Jacobian (row-major into `out`) in world-aligned axes at the frame
/// point: rows 0–2 angular velocity, rows 3–5 linear velocity of the point, both in world
/// coordinates, columns the generalized velocity ν. A world force F at the frame maps to the
/// generalized force `J_linᵀ F` (paper eq. 19 for the joint part).
pub fn frame_jacobian<T: Scalar>(model: &Model, ws: &Workspace<T>, frame: usize, out: &mut [T]) {
    ws.debug_check(model, &[out.len() / 6]);
    let nv = ws.nv;
    out.iter_mut().for_each(|x| *x = T::zero());
    let r_b = frame_in_base(model, ws, frame);
    let rot = ws.rot;
    let mut set = |col: usize, ang: Vec3<T>, lin: Vec3<T>| {
        for k in 0..3 {
            out[k * nv + col] = ang[k];
            out[(k + 3) * nv + col] = lin[k];
        }
    };
    for k in 0..3 {
        let e = Vec3::ith(k, T::one());
        set(k, rot * e, rot * e.cross(&r_b));
        set(k + 3, Vec3::zeros(), rot * e);
    }
    let mut j = model.frames[frame].body;
    while j != 0 {
        let x = ws.x0[j];
        let p_j = x.rot * (r_b - x.trans);
        let axis = ws.axis[j].map(T::c);
        let (ang, lin) = match ws.kind[j] {
            JointKind::Revolute => (axis, axis.cross(&p_j)),
            JointKind::Prismatic => (Vec3::zeros(), axis),
        };
        set(
            Model::body_joint_index(j),
            rot * x.rot.tr_mul(&ang),
            rot * x.rot.tr_mul(&lin),
        );
        j = ws.parent[j];
    }
}
