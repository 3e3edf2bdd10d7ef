//! Forward dynamics and the state derivative of paper eqs. (7)–(9).

use super::crba::crba_bias_passes;
use super::euler::rate_matrix_from_sin_cos;
use super::first_order::{first_order_passes, is_first_order};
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
    ws.debug_check(model, &[q.len(), nu.len()]);
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    bias_pass(model, ws, nu);
}

fn bias_pass<T: Scalar>(model: &Model, ws: &mut Workspace<T>, nu: &[T]) {
    let mut bias = std::mem::take(&mut ws.bias);
    rnea_passes(model, ws, nu, None, &mut bias);
    ws.bias = bias;
}

/// Forward dynamics by CRBA: `M ν̇ = τ − h`, with M from [`super::crba`] and h from RNEA,
/// solved by the floating-base block structure of M (the base block's explicit rigid-body
/// inverse and the Cholesky factor of the joints' Schur complement); results in
/// [`Workspace::mass`], [`Workspace::bias`] and [`Workspace::nudot`]. On dual numbers this
/// differentiates through every step (the reference for [`forward_dynamics`]'s cheaper
/// first-order path).
pub fn forward_dynamics_crba<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    ws.debug_check(model, &[q.len(), nu.len(), tau.len()]);
    joint_transforms(model, ws, q);
    velocities(model, ws, nu);
    crba_solve(model, ws, nu, tau)
}

/// [`forward_dynamics_crba`] for kinematics already computed.
pub(crate) fn crba_solve<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    crba_bias_passes(model, ws, nu);
    if !ws.mass_factor.factor(&ws.ic[0], &ws.mass) {
        return Err(Error::diverged("mass matrix is not positive definite"));
    }
    for ((a, &t), &h) in ws.nudot.iter_mut().zip(tau).zip(&ws.bias) {
        *a = t - h;
    }
    ws.mass_factor.solve_by(&mut ws.nudot, &mut ws.joint_rhs);
    Ok(())
}

/// Forward dynamics `ν̇ = M(q)⁻¹ (τ − h(q, ν))` into [`Workspace::nudot`], by the method that
/// measured faster:
///
/// * `f64` and higher-order duals: CRBA + Cholesky for small arms (up to `ABA_THRESHOLD`
///   joints), the articulated body algorithm beyond;
/// * first-order dual numbers (`Dual64`, `DualVec`, `DualSVec64<N>`): the value in `f64`,
///   the derivatives by one dual RNEA pass at the fixed acceleration and the `f64` factor of
///   M (Carpentier & Mansard; exact to first order, see `first_order.rs`). This path does not
///   fill [`Workspace::mass`] or [`Workspace::bias`] on `T`; [`forward_dynamics_crba`] does.
pub fn forward_dynamics<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    ws.debug_check(model, &[q.len(), nu.len(), tau.len()]);
    if is_first_order::<T>() || model.n_joints() <= ABA_THRESHOLD {
        joint_transforms(model, ws, q);
        velocities(model, ws, nu);
        forward_after_kinematics(model, ws, q, nu, tau)
    } else {
        aba(model, ws, q, nu, tau)
    }
}

/// [`forward_dynamics`] with the kinematics of `(q, ν)` already in `ws`.
fn forward_after_kinematics<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Result<()> {
    if is_first_order::<T>()
        && let Some(out) = first_order_passes(model, ws, q, nu, tau)
    {
        return out;
    }
    if model.n_joints() <= ABA_THRESHOLD {
        crba_solve(model, ws, nu, tau)
    } else {
        aba(model, ws, q, nu, tau)
    }
}

/// Joint count up to which [`forward_dynamics`] uses CRBA + Cholesky rather than ABA.
pub const ABA_THRESHOLD: usize = 4;

/// The state derivative `Ẋ = f(X, τ)` of paper eqs. (7)–(9): `q̇ = V(q) ν`,
/// `ν̇ = M⁻¹ (τ − h)` (by [`forward_dynamics`]), with `X = [q, ν]`. Errors at
/// gimbal lock or a non-positive-definite mass matrix.
pub fn state_derivative<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    x: &[T],
    tau: &[T],
    dx: &mut [T],
) -> Result<()> {
    ws.debug_check(model, &[x.len() / 2, tau.len(), dx.len() / 2]);
    let nv = ws.nv;
    joint_transforms(model, ws, &x[..nv]);
    velocities(model, ws, &x[nv..2 * nv]);
    state_derivative_after_kinematics(model, ws, x, tau, dx)
}

/// [`state_derivative`] for a workspace that already holds the kinematics
/// ([`joint_transforms`], [`velocities`]) of exactly this `x = [q, ν]`, e.g. from the caller's
/// own kinematics pass: skips recomputing them.
pub fn state_derivative_after_kinematics<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    x: &[T],
    tau: &[T],
    dx: &mut [T],
) -> Result<()> {
    ws.debug_check(model, &[x.len() / 2, tau.len(), dx.len() / 2]);
    let nv = ws.nv;
    let (q, nu) = x.split_at(nv);
    forward_after_kinematics(model, ws, q, nu, tau)?;
    let [phi, pitch] = ws.euler_sin_cos;
    let w = rate_matrix_from_sin_cos(phi, pitch, q[1].val())?;
    let om = Vec3::new(nu[0], nu[1], nu[2]);
    let v = Vec3::new(nu[3], nu[4], nu[5]);
    let eta_dot = mat_vec(&w, &om);
    let p_dot = mat_vec(&ws.rot, &v);
    write_state_derivative(ws, nu, &eta_dot, &p_dot, dx);
    Ok(())
}

/// [`state_derivative_after_kinematics`] with the vehicle's configuration rates already at
/// hand from the same kinematics: the Euler rates `η̇ = W(φ, θ) ω` and the world velocity
/// `ṗ = R v` (paper eq. 5), e.g. from a controller that needed them first. Skips recomputing
/// them; the caller vouches that they belong to this `x` (and that θ is off gimbal lock).
pub fn state_derivative_with_rates<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    x: &[T],
    tau: &[T],
    eta_dot: &Vec3<T>,
    p_dot: &Vec3<T>,
    dx: &mut [T],
) -> Result<()> {
    ws.debug_check(model, &[x.len() / 2, tau.len(), dx.len() / 2]);
    let (q, nu) = x.split_at(ws.nv);
    forward_after_kinematics(model, ws, q, nu, tau)?;
    write_state_derivative(ws, nu, eta_dot, p_dot, dx);
    Ok(())
}

/// `Ẋ = [η̇, ṗ, q̇_arm, ν̇]` into `dx` from the rates and [`Workspace::nudot`].
#[inline(always)]
fn write_state_derivative<T: Scalar>(
    ws: &Workspace<T>,
    nu: &[T],
    eta_dot: &Vec3<T>,
    p_dot: &Vec3<T>,
    dx: &mut [T],
) {
    let nv = ws.nv;
    dx[..3].copy_from_slice(eta_dot.as_slice());
    dx[3..6].copy_from_slice(p_dot.as_slice());
    dx[6..nv].copy_from_slice(&nu[6..nv]);
    dx[nv..2 * nv].copy_from_slice(&ws.nudot);
}
