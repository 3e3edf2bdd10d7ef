//! Forward dynamics and the state derivative of paper eqs. (7)–(9).

use super::crba::crba_passes;
use super::euler::rate_matrix_from_sin_cos;
use super::rnea::rnea_passes;
use super::{Workspace, aba, joint_transforms, velocities};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::spatial::products::mat_vec;

/// The bias `h(q, ν)` (Coriolis, centrifugal and gravity terms, Pinocchio's "non-linear
/// effects") into [`Workspace::bias`]: inverse dynamics at zero acceleration.
pub fn nonlinear_effects<T: Scalar>(model: &Model, ws: &mut Workspace<T>, q: &[T], nu: &[T]) {
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    bias_pass(model, ws, nu);
}

fn bias_pass<T: Scalar>(model: &Model, ws: &mut Workspace<T>, nu: &[T]) {
    let zero = std::mem::take(&mut ws.zero);
    let mut bias = std::mem::take(&mut ws.bias);
    rnea_passes(model, ws, nu, &zero, &mut bias);
    ws.zero = zero;
    ws.bias = bias;
}

/// Forward dynamics by CRBA: `M ν̇ = τ − h`, with M from [`super::crba`] and h from RNEA,
/// solved by the floating-base block structure of M (the base block's explicit rigid-body
/// inverse and the Cholesky factor of the joints' Schur complement); results in [`Workspace::mass`], [`Workspace::bias`] and [`Workspace::nudot`].
pub fn forward_dynamics_crba<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    bias_pass(model, ws, nu);
    crba_passes(ws);
    if !ws.mass_factor.factor(&ws.ic[0], &ws.mass) {
        return Err(Error::Diverged(
            "mass matrix is not positive definite".into(),
        ));
    }
    for ((a, &t), &h) in ws.nudot.iter_mut().zip(tau).zip(&ws.bias) {
        *a = t - h;
    }
    ws.mass_factor.solve(&mut ws.nudot);
    Ok(())
}

/// Forward dynamics `ν̇ = M(q)⁻¹ (τ − h(q, ν))` into [`Workspace::nudot`], by the method that
/// measured faster for the model's size: CRBA + Cholesky for small arms (up to
/// [`ABA_THRESHOLD`] joints), the articulated body algorithm beyond.
pub fn forward_dynamics<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    if model.n_joints() <= ABA_THRESHOLD {
        forward_dynamics_crba(model, ws, q, nu, tau)
    } else {
        aba(model, ws, q, nu, tau)
    }
}

/// Joint count up to which [`forward_dynamics`] uses CRBA + Cholesky rather than ABA.
pub const ABA_THRESHOLD: usize = 4;

/// The state derivative `Ẋ = f(X, τ)` of paper eqs. (7)–(9): `q̇ = V(q) ν`,
/// `ν̇ = M⁻¹ (τ − h)`, with `X = [q, ν]` (SPEC §1 order). Errors at gimbal lock or a
/// non-positive-definite mass matrix.
pub fn state_derivative<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    x: &[T],
    tau: &[T],
    dx: &mut [T],
) -> Result<()> {
    let nv = ws.nv;
    let (q, nu) = x.split_at(nv);
    forward_dynamics(model, ws, q, nu, tau)?;
    let [phi, pitch] = ws.euler_sin_cos;
    let w = rate_matrix_from_sin_cos(phi, pitch, q[1].val())?;
    let om = Vec3::new(nu[0], nu[1], nu[2]);
    let v = Vec3::new(nu[3], nu[4], nu[5]);
    let eta_dot = mat_vec(&w, &om);
    let p_dot = mat_vec(&ws.rot, &v);
    dx[..3].copy_from_slice(eta_dot.as_slice());
    dx[3..6].copy_from_slice(p_dot.as_slice());
    dx[6..nv].copy_from_slice(&nu[6..]);
    dx[nv..2 * nv].copy_from_slice(&ws.nudot);
    Ok(())
}
