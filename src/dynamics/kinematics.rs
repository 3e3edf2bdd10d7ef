//! Forward kinematics passes: joint transforms and body twists.

use super::Workspace;
use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::{Motion, Transform, axis_angle, euler_zyx};

/// Position pass: the vehicle rotation R(φ, θ, ψ), every `i_X_parent` and `i_X_0` from the
/// configuration `q = [φ, θ, ψ, x, y, z, a…]`.
pub fn joint_transforms<T: Scalar>(_model: &Model, ws: &mut Workspace<T>, q: &[T]) {
    ws.rot = euler_zyx(q[0], q[1], q[2]);
    for i in 1..ws.nb {
        let qi = q[5 + i];
        let tree = ws.tree[i];
        let xj = match ws.kind[i] {
            // child frame turned by +q about the axis: E_J = R(k, q)ᵀ
            JointKind::Revolute => Transform::new(
                axis_angle(&ws.axis[i], qi).transpose() * tree.rot,
                tree.trans,
            ),
            JointKind::Prismatic => {
                let d = ws.axis[i].map(T::c) * qi;
                Transform::new(tree.rot, tree.trans + tree.rot.tr_mul(&d))
            }
        };
        ws.xup[i] = xj;
        let p = ws.parent[i];
        ws.x0[i] = if p == 0 { xj } else { xj.compose(&ws.x0[p]) };
    }
}

/// Velocity pass (after [`joint_transforms`]): body twists `v_i = X_i v_λ(i) + S_i q̇_i` from the
/// generalized velocity `ν`.
pub fn velocities<T: Scalar>(_model: &Model, ws: &mut Workspace<T>, nu: &[T]) {
    ws.v[0] = Motion::from_slice(&nu[..6]);
    for i in 1..ws.nb {
        let vp = ws.v[ws.parent[i]];
        ws.v[i] = ws.xup[i].apply_motion(&vp) + ws.s[i] * nu[5 + i];
    }
}
