//! Exact Jacobians of the state derivative by forward-mode automatic differentiation.

use super::{Workspace, state_derivative};
use crate::error::Result;
use crate::model::Model;
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

/// Computes `∂f/∂X` of the state derivative `f(X, τ)` (paper eq. 9) exactly, by running the
/// generic dynamics on vector dual numbers `DualSVec64<W>`, `W` state directions per pass
/// (`⌈n/W⌉` passes; `W = n` is one pass). Holds its dual-number workspace.
pub struct StateJacobian<const W: usize> {
    ws: Workspace<DualSVec64<W>>,
    x: Vec<DualSVec64<W>>,
    tau: Vec<DualSVec64<W>>,
    dx: Vec<DualSVec64<W>>,
}

impl<const W: usize> StateJacobian<W> {
    /// Allocates the dual-number buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let n = model.n_state();
        let z = DualSVec64::from_re(0.0);
        Self {
            ws: Workspace::new(model),
            x: vec![z; n],
            tau: vec![z; model.nv()],
            dx: vec![z; n],
        }
    }

    /// Writes the n × n Jacobian (row-major, `jac[i*n + j] = ∂f_i/∂X_j`) at state `x` and
    /// generalized force `tau`, and returns `f(x)` in `f` as a by-product.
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
            for (j, (d, &v)) in self.x.iter_mut().zip(x).enumerate() {
                *d = DualSVec64::from_re(v);
                if j >= start && j < start + W {
                    *d = d.derivative(j - start);
                }
            }
            state_derivative(model, &mut self.ws, &self.x, &self.tau, &mut self.dx)?;
            for i in 0..n {
                f[i] = self.dx[i].re;
                let eps = self.dx[i].eps.unwrap_generic(Const::<W>, U1);
                for k in 0..W.min(n - start) {
                    jac[i * n + start + k] = eps[k];
                }
            }
            start += W;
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
