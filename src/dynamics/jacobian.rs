//! Exact Jacobians of the state derivative by forward-mode automatic differentiation.
//!
//! The joint-space part uses the derivative of forward dynamics through inverse dynamics
//! (Carpentier & Mansard, RSS 2018): with `ν̇* = M(q)⁻¹ (τ − h(q, ν))` and the inverse
//! dynamics `ID(q, ν, ν̇) = M(q) ν̇ + h(q, ν)`, differentiating `ID(q, ν, ν̇*(q, ν)) = τ` gives
//! `∂ν̇*/∂X = −M⁻¹ ∂ID/∂X` at fixed `ν̇ = ν̇*`. So one pass of RNEA on dual numbers (ν̇ a
//! constant) replaces CRBA, RNEA and a factorisation on duals, and the `f64` factor of M
//! from the value pass solves for all directions.

use super::euler::rate_matrix_from_sin_cos;
use super::{Workspace, forward_dynamics_crba, rnea, state_derivative};
use crate::error::Result;
use crate::model::Model;
use crate::spatial::Vec3;
use crate::spatial::products::mat_vec;
use num_dual::DualSVec64;

/// The `k`-th derivative component of a dual number (zero for a constant).
#[inline(always)]
fn eps<const W: usize>(d: &DualSVec64<W>, k: usize) -> f64 {
    d.eps.0.as_ref().map_or(0.0, |e| e[k])
}

/// Computes `∂f/∂X` of the state derivative `f(X, τ)` (paper eq. 9) exactly, by forward-mode
/// automatic differentiation on vector dual numbers `DualSVec64<W>`, `W` state directions per
/// pass (`⌈n/W⌉` passes; `W = n` is one pass): the kinematic rows `q̇ = V(q) ν` directly, the
/// dynamic rows as `−M⁻¹ ∂ID/∂X` (see the module docs). Holds its buffers.
pub struct StateJacobian<const W: usize> {
    ws: Workspace<DualSVec64<W>>,
    re: Workspace<f64>,
    x: Vec<DualSVec64<W>>,
    nudot: Vec<DualSVec64<W>>,
    id: Vec<DualSVec64<W>>,
    col: Vec<f64>,
}

impl<const W: usize> StateJacobian<W> {
    /// Allocates the dual-number buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let (n, nv) = (model.n_state(), model.nv());
        let z = DualSVec64::from_re(0.0);
        Self {
            ws: Workspace::new(model),
            re: Workspace::new(model),
            x: vec![z; n],
            nudot: vec![z; nv],
            id: vec![z; nv],
            col: vec![0.0; nv],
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
        let nv = n / 2;
        // value pass: ν̇* and the factor of M
        forward_dynamics_crba(model, &mut self.re, &x[..nv], &x[nv..], tau)?;
        let [phi, pitch] = self.re.euler_sin_cos;
        rate_matrix_from_sin_cos(phi, pitch, x[1])?;
        for (d, &a) in self.nudot.iter_mut().zip(&self.re.nudot) {
            *d = DualSVec64::from_re(a);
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
            let (q, nu) = self.x.split_at(nv);
            rnea(model, &mut self.ws, q, nu, &self.nudot, &mut self.id);
            // kinematic rows: q̇ = V(q) ν
            let [phi, pitch] = self.ws.euler_sin_cos;
            let w = rate_matrix_from_sin_cos(phi, pitch, x[1])?;
            let eta_dot = mat_vec(&w, &Vec3::new(nu[0], nu[1], nu[2]));
            let p_dot = mat_vec(&self.ws.rot, &Vec3::new(nu[3], nu[4], nu[5]));
            for r in 0..nv {
                let qd = match r {
                    0..3 => &eta_dot[r],
                    3..6 => &p_dot[r - 3],
                    _ => &nu[r],
                };
                f[r] = qd.re;
                for k in 0..width {
                    jac[r * n + start + k] = eps(qd, k);
                }
            }
            // dynamic rows: −M⁻¹ ∂ID/∂X, one solve per direction
            for k in 0..width {
                let mut zero = true;
                for (c, d) in self.col.iter_mut().zip(&self.id) {
                    *c = -eps(d, k);
                    zero &= *c == 0.0;
                }
                // a direction inverse dynamics does not see (the vehicle's position, its yaw)
                if !zero {
                    self.re.mass_factor.solve(&mut self.col);
                }
                for (r, &c) in self.col.iter().enumerate() {
                    jac[(nv + r) * n + start + k] = c;
                }
            }
            start += W;
        }
        f[nv..].copy_from_slice(&self.re.nudot);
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
