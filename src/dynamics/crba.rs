//! Composite rigid body algorithm (mass matrix) on the floating base.

use super::{Workspace, joint_transforms};
use crate::model::Model;
use crate::scalar::Scalar;

/// The joint-space mass matrix M(q) of paper eq. (5) into [`Workspace::mass`] (row-major,
/// symmetric, both triangles filled), by Featherstone's composite rigid body algorithm
/// (Table 6.2) with the floating base's 6×6 block equal to the composite inertia of the whole
/// system. Computes the joint transforms first.
pub fn crba<T: Scalar>(model: &Model, ws: &mut Workspace<T>, q: &[T]) {
    joint_transforms(model, ws, q);
    crba_passes(ws);
}

/// [`crba`] for joint transforms already computed.
pub(crate) fn crba_passes<T: Scalar>(ws: &mut Workspace<T>) {
    let nv = ws.nv;
    ws.ic.copy_from_slice(&ws.inertia);
    for i in (1..ws.nb).rev() {
        let up = ws.ic[i].to_parent(&ws.xup[i]);
        let p = ws.parent[i];
        ws.ic[p] += up;
    }
    let m0 = ws.ic[0].matrix();
    for r in 0..6 {
        for c in 0..6 {
            ws.mass[r * nv + c] = m0[(r, c)];
        }
    }
    for i in 1..ws.nb {
        let di = 5 + i;
        let mut f = ws.ic[i].mul_motion(&ws.s[i]);
        ws.mass[di * nv + di] = ws.s[i].dot(&f);
        let mut j = i;
        while j != 0 {
            f = ws.xup[j].inv_apply_force(&f);
            j = ws.parent[j];
            if j == 0 {
                for k in 0..6 {
                    let fk = f.get(k);
                    ws.mass[k * nv + di] = fk;
                    ws.mass[di * nv + k] = fk;
                }
            } else {
                let dj = 5 + j;
                let m = ws.s[j].dot(&f);
                ws.mass[dj * nv + di] = m;
                ws.mass[di * nv + dj] = m;
            }
        }
    }
}
