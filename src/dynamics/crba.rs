//! Composite rigid body algorithm (mass matrix) on the floating base.

use super::rnea::{rnea_backward_step, rnea_forward};
use super::{Workspace, joint_transforms};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::SpatialInertia;

/// The joint-space mass matrix M(q) of paper eq. (5) into [`Workspace::mass`] (row-major,
/// symmetric, both triangles filled), by Featherstone's composite rigid body algorithm
/// (Table 6.2) with the floating base's 6×6 block equal to the composite inertia of the whole
/// system. Computes the joint transforms first.
pub fn crba<T: Scalar>(model: &Model, ws: &mut Workspace<T>, q: &[T]) {
    ws.debug_check(model, &[q.len()]);
    joint_transforms(model, ws, q);
    crba_passes(ws);
}

/// Writes the 6×6 matrix `[[Ī, [h]×], [[h]×ᵀ, m 1]]` of `i` into the top-left block of the
/// row-major `nv × nv` matrix `out`.
#[inline(always)]
fn write_base_block<T: Scalar>(i: &SpatialInertia<T>, nv: usize, out: &mut [T]) {
    let z = T::zero();
    let (h, r, m) = (&i.h, &i.rot, i.mass);
    let rows = [
        [r[(0, 0)], r[(0, 1)], r[(0, 2)], z, -h[2], h[1]],
        [r[(1, 0)], r[(1, 1)], r[(1, 2)], h[2], z, -h[0]],
        [r[(2, 0)], r[(2, 1)], r[(2, 2)], -h[1], h[0], z],
        [z, h[2], -h[1], m, z, z],
        [-h[2], z, h[0], z, m, z],
        [h[1], -h[0], z, z, z, m],
    ];
    for (k, row) in rows.iter().enumerate() {
        out[k * nv..k * nv + 6].copy_from_slice(row);
    }
}

/// [`crba`] for joint transforms already computed.
pub(crate) fn crba_passes<T: Scalar>(ws: &mut Workspace<T>) {
    for (c, i) in ws.ic.iter_mut().zip(&ws.inertia) {
        *c = *i;
    }
    for i in (1..ws.nb).rev() {
        composite_step(ws, i);
    }
    write_base_block(&ws.ic[0], ws.nv, &mut ws.mass);
}

/// M(q) into [`Workspace::mass`] and the bias `h(q, ν)` into [`Workspace::bias`] in one
/// backward sweep: [`crba_passes`] fused with RNEA at zero acceleration (the same products
/// in the same order as the two passes apart), for kinematics already computed.
pub(crate) fn crba_bias_passes<T: Scalar>(model: &Model, ws: &mut Workspace<T>, nu: &[T]) {
    rnea_forward(model, ws, nu, None);
    for (c, i) in ws.ic.iter_mut().zip(&ws.inertia) {
        *c = *i;
    }
    for i in (1..ws.nb).rev() {
        ws.bias[Model::body_joint_index(i)] = rnea_backward_step(ws, i);
        composite_step(ws, i);
    }
    let f0 = ws.f[0];
    f0.write_to(&mut ws.bias);
    write_base_block(&ws.ic[0], ws.nv, &mut ws.mass);
}

/// One step of CRBA's backward sweep, for body `i` whose composite inertia `I^c_i` is
/// complete (every descendant added): adds it to its parent's, and writes column and row
/// `Model::body_joint_index(i)` of M from `F = I^c_i S_i` carried to each ancestor (`S_jᵀ F`, or the base's
/// wrench `F` itself).
#[inline(always)]
fn composite_step<T: Scalar>(ws: &mut Workspace<T>, i: usize) {
    let nv = ws.nv;
    let up = ws.inertia_to_parent(i, &ws.ic[i]);
    let p = ws.parent[i];
    ws.ic[p] += up;
    let di = Model::body_joint_index(i);
    let mut f = ws.inertia_times_joint(i, &ws.ic[i]);
    ws.mass[di * nv + di] = ws.joint_force(i, &f);
    let mut j = i;
    loop {
        f = ws.xup_tr_force(j, &f);
        j = ws.parent[j];
        if j == 0 {
            break;
        }
        let dj = Model::body_joint_index(j);
        let m = ws.joint_force(j, &f);
        ws.mass[dj * nv + di] = m;
        ws.mass[di * nv + dj] = m;
    }
    f.write_to(&mut ws.mass[di * nv..di * nv + 6]);
    for k in 0..6 {
        ws.mass[k * nv + di] = f.get(k);
    }
}
