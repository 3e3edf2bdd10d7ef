//! Forward dynamics on first-order dual numbers through inverse dynamics.
//!
//! With `ν̇₀ = M(q)⁻¹ (τ − h(q, ν))` and the inverse dynamics `ID(q, ν, ν̇) = M(q) ν̇ + h(q, ν)`,
//! differentiating `ID(q, ν, ν̇₀) = τ` gives `dν̇ = M⁻¹ (dτ − ∂ID/∂(q, ν) · d(q, ν))` at fixed
//! `ν̇ = ν̇₀` (Carpentier & Mansard, RSS 2018). So for a first-order dual number the value is
//! computed once in `f64` (CRBA, RNEA and the factor of M), the derivatives by ONE pass of
//! RNEA on the dual numbers with the acceleration held at the constant `ν̇₀`, and the `f64`
//! factor of M solves for every derivative component at once (`T × f64` products). This is
//! exact to first order: the value is `ν̇₀` and the derivative is `M⁻¹ (dτ − dID)`; it replaces
//! CRBA, RNEA, the factorisation and the solve on duals.

use super::Workspace;
use super::forward::crba_solve;
use super::rnea::rnea_passes;
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Scalar;

/// The `f64` buffers a first-order dual workspace computes the real parts in.
#[derive(Clone, Debug)]
pub(crate) struct RealParts {
    ws: Workspace<f64>,
    q: Vec<f64>,
    nu: Vec<f64>,
    tau: Vec<f64>,
    /// Whether `ws` holds the forward dynamics of `(q, nu, tau)`.
    valid: bool,
}

impl RealParts {
    /// Buffers for `model`.
    pub(crate) fn new(model: &Model) -> Self {
        let nv = model.nv();
        Self {
            ws: Workspace::new(model),
            q: vec![0.0; nv],
            nu: vec![0.0; nv],
            tau: vec![0.0; nv],
            valid: false,
        }
    }
}

/// Whether `T` is a first-order dual number (value and first derivatives only), for which
/// [`first_order_passes`] is exact.
#[inline(always)]
pub(crate) fn is_first_order<T: Scalar>() -> bool {
    T::NDERIV == 1
}

/// Forward dynamics into [`Workspace::nudot`] for a first-order dual `T` (see the module docs),
/// with the kinematics of `(q, ν)` already in `ws` (their values serve the `f64` pass too). Returns `None` if `ws` holds no
/// [`RealParts`] (a workspace not built for a first-order dual type).
pub(crate) fn first_order_passes<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    q: &[T],
    nu: &[T],
    tau: &[T],
) -> Option<Result<()>> {
    let mut real = ws.real.take()?;
    let re = &mut *real;
    // the same real parts as the last call (e.g. the chunks of one Jacobian): reuse ν̇₀ and
    // the factor of M
    let same =
        re.valid && same_values(&re.q, q) && same_values(&re.nu, nu) && same_values(&re.tau, tau);
    if !same {
        copy_values(&mut re.q, q);
        copy_values(&mut re.nu, nu);
        copy_values(&mut re.tau, tau);
        re.valid = false;
        // The kinematics of the values are the values of the kinematics at hand.
        ws.kinematics_values_into(&mut re.ws);
        if let Err(e) = crba_solve(model, &mut re.ws, &re.nu, &re.tau) {
            ws.real = Some(real);
            return Some(Err(e));
        }
        re.valid = true;
    }
    derivative_pass(model, ws, &re.ws, nu, tau);
    ws.real = Some(real);
    Some(Ok(()))
}

/// Whether the real parts of `x` are bitwise those in `re`.
#[inline(always)]
fn same_values<T: Scalar>(re: &[f64], x: &[T]) -> bool {
    re.iter()
        .zip(x)
        .all(|(r, x)| r.to_bits() == x.val().to_bits())
}

/// `re ← Re x`.
#[inline(always)]
fn copy_values<T: Scalar>(re: &mut [f64], x: &[T]) {
    for (r, x) in re.iter_mut().zip(x) {
        *r = x.val();
    }
}

/// `ν̇ = ν̇₀ + M⁻¹ (τ − ID(q, ν, ν̇₀))` with the value parts zeroed before the solve, so that
/// the value is exactly `ν̇₀` from `re` and the derivative parts are `M⁻¹ (dτ − dID)`.
fn derivative_pass<T: Scalar>(
    model: &Model,
    ws: &mut Workspace<T>,
    re: &Workspace<f64>,
    nu: &[T],
    tau: &[T],
) {
    let mut nudot = std::mem::take(&mut ws.nudot);
    let mut r = std::mem::take(&mut ws.scratch);
    for (a, &a0) in nudot.iter_mut().zip(&re.nudot) {
        *a = T::from(a0);
    }
    rnea_passes(model, ws, nu, Some(&nudot), &mut r);
    for (ri, &t) in r.iter_mut().zip(tau) {
        let d = t - *ri;
        *ri = d - d.val();
    }
    re.mass_factor.solve_by(&mut r, &mut ws.joint_rhs);
    for (a, &ri) in nudot.iter_mut().zip(&r) {
        *a += ri;
    }
    ws.nudot = nudot;
    ws.scratch = r;
}
