//! Exact Jacobians of the state derivative by forward-mode automatic differentiation.
//!
//! The joint-space part uses the derivative of forward dynamics through inverse dynamics
//! (Carpentier & Mansard, RSS 2018): with `ν̇* = M(q)⁻¹ (τ − h(q, ν))` and the inverse
//! dynamics `ID(q, ν, ν̇) = M(q) ν̇ + h(q, ν)`, differentiating `ID(q, ν, ν̇*(q, ν)) = τ` gives
//! `∂ν̇*/∂X = −M⁻¹ ∂ID/∂X` at fixed `ν̇ = ν̇*`. So one pass of RNEA on dual numbers (ν̇ a
//! constant) replaces CRBA, RNEA and a factorisation on duals, and the `f64` factor of M
//! from the value pass solves for all directions. [`super::forward_dynamics`] does exactly
//! this for every first-order dual type, so [`StateJacobian`] is plain forward-mode AD of
//! [`state_derivative`].

use super::{Workspace, state_derivative};
use crate::error::Result;
use crate::model::Model;
use num_dual::DualSVec64;

/// The `k`-th derivative component of a dual number (zero for a constant).
#[inline(always)]
fn eps<const W: usize>(d: &DualSVec64<W>, k: usize) -> f64 {
    d.eps.0.as_ref().map_or(0.0, |e| e[k])
}

/// Computes `∂f/∂X` of the state derivative `f(X, τ)` (paper eq. 9) exactly, by forward-mode
/// automatic differentiation of [`state_derivative`] on vector dual numbers `DualSVec64<W>`,
/// `W` state directions per pass (`⌈n/W⌉` passes; `W = n` is one pass). The dynamic rows come
/// out as `−M⁻¹ ∂ID/∂X` (see the module docs): that is [`forward_dynamics`]' path for
/// first-order duals, which also reuses the `f64` value and factor of M across the passes.
/// Holds its buffers.
///
/// [`forward_dynamics`]: super::forward_dynamics
pub struct StateJacobian<const W: usize> {
    ws: Workspace<DualSVec64<W>>,
    x: Vec<DualSVec64<W>>,
    tau: Vec<DualSVec64<W>>,
    f: Vec<DualSVec64<W>>,
}

impl<const W: usize> StateJacobian<W> {
    /// Allocates the dual-number buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, nv) = (model.n_state(), model.nv());
        let z = DualSVec64::from_re(0.0);
        Self {
            ws: Workspace::new(model),
            x: vec![z; n],
            tau: vec![z; nv],
            f: vec![z; n],
        }
    }

    /// Writes the n × n Jacobian (row-major, `jac[i*n + j] = ∂f_i/∂X_j`) at state `x` and
    /// generalized force `tau`, and returns `f(x)` in `f` as a by-product. Errors like
    /// [`state_derivative`].
    pub fn compute(
        &mut self,
        model: &Model,
        x: &[f64],
        tau: &[f64],
        f: &mut [f64],
        jac: &mut [f64],
    ) -> Result<()> {
        let n = x.len();
        for (d, &t) in self.tau.iter_mut().zip(tau) {
            *d = DualSVec64::from_re(t);
        }
        let mut start = 0;
        while start < n {
            let width = W.min(n - start);
            for (j, (d, &v)) in self.x.iter_mut().zip(x).enumerate() {
                *d = DualSVec64::from_re(v);
                if j >= start && j < start + W {
                    *d = d.derivative(j - start);
                }
            }
            state_derivative(model, &mut self.ws, &self.x, &self.tau, &mut self.f)?;
            for (r, d) in self.f.iter().enumerate() {
                for k in 0..width {
                    jac[r * n + start + k] = eps(d, k);
                }
            }
            start += W;
        }
        for (v, d) in f.iter_mut().zip(&self.f) {
            *v = d.re;
        }
        Ok(())
    }
}

/// Central finite-difference Jacobian of the state derivative (a cross-check and fallback):
/// step `h_j = ε^(1/3) max(1, |x_j|)`.
pub fn state_jacobian_fd(
    model: &Model,
    ws: &mut Workspace<f64>,
    x: &[f64],
    tau: &[f64],
    jac: &mut [f64],
) -> Result<()> {
    let n = x.len();
    let mut xp = x.to_vec();
    let mut fp = vec![0.0; n];
    let mut fm = vec![0.0; n];
    for j in 0..n {
        let h = f64::EPSILON.cbrt() * x[j].abs().max(1.0);
        xp[j] = x[j] + h;
        state_derivative(model, ws, &xp, tau, &mut fp)?;
        xp[j] = x[j] - h;
        state_derivative(model, ws, &xp, tau, &mut fm)?;
        xp[j] = x[j];
        for i in 0..n {
            jac[i * n + j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Ok(())
}
