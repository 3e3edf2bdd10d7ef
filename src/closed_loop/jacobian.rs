//! The exact closed-loop Jacobian by forward-mode automatic differentiation.

use super::{ClosedLoop, ClosedLoopWorkspace};
use crate::error::Result;
use nalgebra::{Const, U1};
use num_dual::DualSVec64;

/// Width of the dual-number chunks: ⌈n/8⌉ passes of 8 directions each (3 passes for the
/// default 23-state loop).
const W: usize = 8;

/// Computes `∂F/∂x` of [`ClosedLoop::rhs`] exactly by running the same generic right-hand
/// side on vector dual numbers.
pub struct ClosedLoopJacobian {
    ws: ClosedLoopWorkspace<DualSVec64<W>>,
    x: Vec<DualSVec64<W>>,
    dx: Vec<DualSVec64<W>>,
}

impl ClosedLoopJacobian {
    /// Allocates the dual-number buffers for `sys`.
    pub fn new(sys: &ClosedLoop) -> Self {
        let z = DualSVec64::from_re(0.0);
        Self {
            ws: ClosedLoopWorkspace::new(sys),
            x: vec![z; sys.dim()],
            dx: vec![z; sys.dim()],
        }
    }

    /// Writes the n × n Jacobian row-major into `jac` (`jac[i*n + j] = ∂F_i/∂x_j`) and `F(t, x)`
    /// into `f`.
    pub fn compute(
        &mut self,
        sys: &ClosedLoop,
        t: f64,
        x: &[f64],
        f: &mut [f64],
        jac: &mut [f64],
    ) -> Result<()> {
        let n = x.len();
        let mut start = 0;
        while start < n {
            for (j, (d, &v)) in self.x.iter_mut().zip(x).enumerate() {
                *d = DualSVec64::from_re(v);
                if j >= start && j < start + W {
                    *d = d.derivative(j - start);
                }
            }
            sys.rhs(t, &self.x, &mut self.dx, &mut self.ws)?;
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
