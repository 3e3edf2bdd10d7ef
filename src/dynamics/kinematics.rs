//! Forward kinematics passes: joint transforms and body twists.

use super::Workspace;
use super::workspace::AxisKind;
use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::products::{mat_mul, mat_tr_vec, scale_f64};
use crate::spatial::trig::sin_cos;
use crate::spatial::{
    CoordinateRotation, Motion, Transform, Vec3, axis_angle, euler_zyx_from_sin_cos,
};

/// Position pass: the vehicle rotation R(φ, θ, ψ), every `i_X_parent` and `i_X_0` from the
/// configuration `q = [φ, θ, ψ, x, y, z, a…]`.
pub fn joint_transforms<T: Scalar>(model: &Model, ws: &mut Workspace<T>, q: &[T]) {
    ws.debug_check(model, &[q.len()]);
    let (sf, cf) = sin_cos(q[0]);
    let (st, ct) = sin_cos(q[1]);
    let (sp, cp) = sin_cos(q[2]);
    ws.euler_sin_cos = [[sf, cf], [st, ct]];
    ws.rot = euler_zyx_from_sin_cos([sf, cf], [st, ct], [sp, cp]);
    for i in 1..ws.nb {
        let qi = q[Model::body_joint_index(i)];
        if let Some((k, sign)) = ws.pure_axis[i] {
            let (s, c) = sin_cos(qi);
            let r = CoordinateRotation::new(k, sign, [s, c]);
            ws.coord_rot[i] = Some(r);
            let xj = Transform::new(r.matrix(), Vec3::zeros());
            ws.xup[i] = xj;
            let p = ws.parent[i];
            ws.x0[i] = if p == 0 { xj } else { xj.compose(&ws.x0[p]) };
            continue;
        }
        let tree = ws.tree[i];
        let xj = match ws.kind[i] {
            // child frame turned by +q about the axis: E_J = R(k, q)ᵀ
            JointKind::Revolute => {
                let ej = match ws.axis_kind[i] {
                    AxisKind::Coordinate(k, sign) => {
                        let (s, c) = sin_cos(qi);
                        CoordinateRotation::new(k, sign, [s, c]).matrix()
                    }
                    AxisKind::General => axis_angle(&ws.axis[i], qi).transpose(),
                };
                let rot = if ws.tree_rot_identity[i] {
                    ej
                } else {
                    mat_mul(&ej, &tree.rot)
                };
                Transform::new(rot, tree.trans)
            }
            JointKind::Prismatic => {
                let d = scale_f64(&ws.axis[i], qi);
                let shift = if ws.tree_rot_identity[i] {
                    d
                } else {
                    mat_tr_vec(&tree.rot, &d)
                };
                Transform::new(tree.rot, tree.trans + shift)
            }
        };
        ws.xup[i] = xj;
        let p = ws.parent[i];
        ws.x0[i] = if p == 0 { xj } else { xj.compose(&ws.x0[p]) };
    }
}

/// Velocity pass (after [`joint_transforms`]): body twists `v_i = X_i v_λ(i) + S_i q̇_i` from the
/// generalized velocity `ν`.
pub fn velocities<T: Scalar>(model: &Model, ws: &mut Workspace<T>, nu: &[T]) {
    ws.debug_check(model, &[nu.len()]);
    ws.v[0] = Motion::from_slice(&nu[..6]);
    for i in 1..ws.nb {
        let mut vi = ws.xup_motion(i, &ws.v[ws.parent[i]]);
        ws.add_joint_motion(i, &mut vi, nu[Model::body_joint_index(i)]);
        ws.v[i] = vi;
    }
}
