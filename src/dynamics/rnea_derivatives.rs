//! First-order derivatives of inverse dynamics, `∂ID/∂q` and `∂ID/∂ν` at a fixed `ν̇`, by one
//! tangent pass of RNEA per direction in `f64`.
//!
//! Differentiating Featherstone's recursion (the one of [`super::rnea`]) along one direction:
//! a joint angle `q_j` turns body `j`'s frame, `δ(i_X_λ) = −δq_j [S_j×] i_X_λ`, so that
//!
//! * `δv_i = i_X_λ δv_λ + S_i δq̇_i + δq_i (v_i × S_i)`,
//! * `δa_i = i_X_λ δa_λ + δv_i × S_i q̇_i + v_i × S_i δq̇_i + δq_i ((i_X_λ a_λ) × S_i)`,
//! * `δf_i = I_i δa_i + δv_i ×* I_i v_i + v_i ×* I_i δv_i`,
//! * backward, `δF_λ += i_X_λᵀ (δF_i + δq_i (S_i ×* F_i))` and `δτ_i = S_iᵀ δF_i`,
//!
//! with `F_i` the composite wrenches of the RNEA at the point. The base's attitude enters
//! through gravity only (the fictitious base acceleration `−a_g(φ, θ)`; the yaw and the position
//! do not enter the body-frame equations). With `ν̇₀` the forward dynamics, the derivatives of
//! the forward dynamics follow as `∂ν̇/∂(q, ν) = −M⁻¹ ∂ID/∂(q, ν)` (Carpentier & Mansard, RSS
//! 2018), which the plant's closed-form Jacobian (`src/plant/jacobian.rs`) uses.

use super::Workspace;
use super::rnea::rnea_passes;
use crate::model::Model;
use crate::spatial::{Force, Motion, Vec3};

/// The per-body tangents of one direction.
#[derive(Clone, Debug)]
pub struct RneaTangents {
    dv: Vec<Motion<f64>>,
    da: Vec<Motion<f64>>,
    df: Vec<Force<f64>>,
    /// `i_X_λ a_λ` of each body at the point.
    xa: Vec<Motion<f64>>,
    tau: Vec<f64>,
}

impl RneaTangents {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.links.len() + 1;
        Self {
            dv: vec![Motion::zero(); nb],
            da: vec![Motion::zero(); nb],
            df: vec![Force::zero(); nb],
            xa: vec![Motion::zero(); nb],
            tau: vec![0.0; model.nv()],
        }
    }
}

/// One direction of the tangent pass.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Direction {
    /// A change of the base's acceleration (gravity's change with the attitude).
    BaseAcceleration(Motion<f64>),
    /// Along `ν_k`.
    Velocity(usize),
    /// Along joint `k`'s angle (`k` its index in `q`).
    JointAngle(usize),
}

/// `∂ID/∂q` and `∂ID/∂ν` of the inverse dynamics `ID(q, ν, ν̇)` at the point whose RNEA
/// passes `ws` holds ([`rnea_at`]), into `d_q` and `d_nu` (column-major `nv × nv`, column `j`
/// the derivative along `q_j`, resp. `ν_j`). The columns of the yaw and of the position are
/// zero.
pub fn rnea_derivatives(
    model: &Model,
    ws: &Workspace<f64>,
    nu: &[f64],
    t: &mut RneaTangents,
    d_q: &mut [f64],
    d_nu: &mut [f64],
) {
    let nv = ws.nv;
    for i in 1..ws.nb {
        t.xa[i] = ws.xup_motion(i, &ws.a[ws.parent[i]]);
    }
    d_q[..nv * nv].fill(0.0);
    // gravity a_g = (0, −g R(φ, θ)ᵀ e_z): the base acceleration a_0 = ν̇ − a_g moves by g ∂(Rᵀ e_z)
    let g = model.gravity;
    let [[sf, cf], [st, ct]] = ws.euler_sin_cos;
    let d_roll = Vec3::new(0.0, ct * cf, -ct * sf) * g;
    let d_pitch = Vec3::new(-ct, -st * sf, -st * cf) * g;
    for (col, lin) in [(0, d_roll), (1, d_pitch)] {
        let dir = Direction::BaseAcceleration(Motion::new(Vec3::zeros(), lin));
        tangent(ws, nu, dir, t);
        d_q[col * nv..(col + 1) * nv].copy_from_slice(&t.tau);
    }
    for j in 6..nv {
        tangent(ws, nu, Direction::JointAngle(j), t);
        d_q[j * nv..(j + 1) * nv].copy_from_slice(&t.tau);
    }
    for j in 0..nv {
        tangent(ws, nu, Direction::Velocity(j), t);
        d_nu[j * nv..(j + 1) * nv].copy_from_slice(&t.tau);
    }
}

/// RNEA's passes at `(q, ν, ν̇)` into `ws`, whose kinematics of `(q, ν)` are at hand: the body
/// accelerations and composite wrenches that [`rnea_derivatives`] differentiates. `tau`
/// receives `ID(q, ν, ν̇)`.
pub fn rnea_at(model: &Model, ws: &mut Workspace<f64>, nu: &[f64], nudot: &[f64], tau: &mut [f64]) {
    rnea_passes(model, ws, nu, Some(nudot), tau);
}

/// `δτ` along `dir` into `t.tau`.
fn tangent(ws: &Workspace<f64>, nu: &[f64], dir: Direction, t: &mut RneaTangents) {
    let (dv0, da0) = match dir {
        Direction::Velocity(k) if k < 6 => {
            let mut e = [0.0; 6];
            e[k] = 1.0;
            (Motion::from_slice(&e), Motion::zero())
        }
        Direction::BaseAcceleration(a) => (Motion::zero(), a),
        _ => (Motion::zero(), Motion::zero()),
    };
    // a joint's direction moves its subtree only, whose bodies follow it in the tree's order
    let first = match dir {
        Direction::Velocity(k) | Direction::JointAngle(k) if k >= Model::BASE_DOF => {
            k + 1 - Model::BASE_DOF
        }
        _ => 1,
    };
    let (v0, i0) = (ws.v[0], &ws.inertia_re[0]);
    t.dv[0] = dv0;
    t.da[0] = da0;
    t.df[0] = i0.mul_motion_of(&da0)
        + dv0.cross_force(&i0.mul_motion_of(&v0))
        + v0.cross_force(&i0.mul_motion_of(&dv0));
    for i in 1..first {
        t.dv[i] = Motion::zero();
        t.da[i] = Motion::zero();
        t.df[i] = Force::zero();
    }
    for i in first..ws.nb {
        let (p, k) = (ws.parent[i], Model::body_joint_index(i));
        let (s, vi) = (ws.s[i], ws.v[i]);
        let mut dv = ws.xup_motion(i, &t.dv[p]);
        let mut da = ws.xup_motion(i, &t.da[p]);
        match dir {
            Direction::Velocity(j) if j == k => {
                dv += s;
                da += vi.cross_motion(&s);
            }
            Direction::JointAngle(j) if j == k => {
                dv += vi.cross_motion(&s);
                da += t.xa[i].cross_motion(&s);
            }
            _ => {}
        }
        da += dv.cross_motion(&s) * nu[k];
        let ii = &ws.inertia_re[i];
        t.df[i] = ii.mul_motion_of(&da)
            + dv.cross_force(&ii.mul_motion_of(&vi))
            + vi.cross_force(&ii.mul_motion_of(&dv));
        t.dv[i] = dv;
        t.da[i] = da;
    }
    for i in (1..ws.nb).rev() {
        let k = Model::body_joint_index(i);
        let mut df = t.df[i];
        t.tau[k] = ws.joint_force(i, &df);
        if dir == Direction::JointAngle(k) {
            df += ws.s[i].cross_force(&ws.f[i]);
        }
        let fp = ws.xup_tr_force(i, &df);
        t.df[ws.parent[i]] += fp;
    }
    t.df[0].write_to(&mut t.tau[..6]);
}
