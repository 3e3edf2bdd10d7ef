//! Articulated body algorithm (forward dynamics) on the floating base.

use super::rnea::gravity_in_base;
use super::{Workspace, cholesky_factor, cholesky_solve, joint_transforms, velocities};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::{Force, Motion};
use nalgebra::{Matrix6, Vector6};

fn force6<T: Scalar>(m: &Matrix6<T>, s: &Motion<T>) -> Force<T> {
    let v = Vector6::new(s.ang[0], s.ang[1], s.ang[2], s.lin[0], s.lin[1], s.lin[2]);
    let r = m * v;
    Force::from_slice(r.as_slice())
}

/// Forward dynamics `ν̇ = M⁻¹ (τ − h)` by Featherstone's articulated body algorithm for a
/// floating base (Table 9.6); result in [`Workspace::nudot`]. Gravity enters as the fictitious
/// base acceleration. `O(n)` in the number of bodies.
pub fn aba<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    ws.debug_check(model, &[q.len(), nu.len(), tau.len()]);
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    for i in 0..ws.nb {
        let vi = ws.v[i];
        let ii = ws.inertia[i];
        ws.ia[i] = ii.matrix();
        ws.pa[i] = vi.cross_force(&ii.mul_motion(&vi));
        if i > 0 {
            ws.c[i] = vi.cross_motion(&(ws.s[i] * nu[Model::body_joint_index(i)]));
        }
    }
    for i in (1..ws.nb).rev() {
        let s = ws.s[i];
        let u_f = force6(&ws.ia[i], &s);
        let d = s.dot(&u_f);
        let u = tau[Model::body_joint_index(i)] - s.dot(&ws.pa[i]);
        let dinv = d.recip();
        ws.uf[i] = u_f;
        ws.d[i] = dinv;
        ws.u[i] = u;
        let uv = Vector6::new(
            u_f.ang[0], u_f.ang[1], u_f.ang[2], u_f.lin[0], u_f.lin[1], u_f.lin[2],
        );
        let ia = ws.ia[i] - uv * uv.transpose() * dinv;
        let pa = ws.pa[i] + force6(&ia, &ws.c[i]) + u_f * (u * dinv);
        let x = ws.xup[i].motion_matrix();
        let p = ws.parent[i];
        let up = x.transpose() * ia * x;
        ws.ia[p] += up;
        let fp = ws.xup_tr_force(i, &pa);
        ws.pa[p] += fp;
    }
    // base: I^A_0 a_0 = τ_0 − p^A_0
    let mut rhs = [T::zero(); 6];
    let mut l = [T::zero(); 36];
    for r in 0..6 {
        rhs[r] = tau[r] - ws.pa[0].get(r);
        for c in 0..6 {
            l[r * 6 + c] = ws.ia[0][(r, c)];
        }
    }
    if !cholesky_factor(&mut l, 6) {
        return Err(Error::diverged(
            "articulated inertia of the vehicle is not positive definite",
        ));
    }
    cholesky_solve(&l, 6, &mut rhs);
    ws.a[0] = Motion::from_slice(&rhs);
    let ag = gravity_in_base(model, ws);
    (ws.a[0] + ag).write_to(&mut ws.nudot);
    for i in 1..ws.nb {
        let ap = ws.a[ws.parent[i]];
        let ai = ws.xup_motion(i, &ap) + ws.c[i];
        let qdd = (ws.u[i] - ai.dot(&ws.uf[i])) * ws.d[i];
        ws.a[i] = ai + ws.s[i] * qdd;
        ws.nudot[Model::body_joint_index(i)] = qdd;
    }
    Ok(())
}
