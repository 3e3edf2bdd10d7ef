//! Linear systems `x' = A x`: their Lyapunov exponents are the real parts of the eigenvalues
//! of `A` (with multiplicity), the engine's exact test case.

use crate::error::{Error, Result};
use crate::lyapunov::system::GenericRhs;
use crate::scalar::Scalar;

/// The linear system `x' = A x` with a constant `n × n` matrix (row-major).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearSystem {
    n: usize,
    a: Vec<f64>,
}

impl LinearSystem {
    /// `x' = A x` with `a` row-major of length `n²`; an error if the length is wrong or an
    /// entry is not finite.
    pub fn new(n: usize, a: Vec<f64>) -> Result<Self> {
        if n == 0 || a.len() != n * n {
            return Err(Error::input(
                "linear system matrix",
                format!("expected {} entries for n = {n}, got {}", n * n, a.len()),
            ));
        }
        if let Some(i) = a.iter().position(|v| !v.is_finite()) {
            return Err(Error::input(
                "linear system matrix",
                format!("entry ({}, {}) is not finite", i / n, i % n),
            ));
        }
        Ok(LinearSystem { n, a })
    }
    /// The matrix `A`, row-major.
    pub fn matrix(&self) -> &[f64] {
        &self.a
    }
}

impl GenericRhs for LinearSystem {
    type Workspace<T: Scalar> = ();
    fn workspace<T: Scalar>(&self) {}
    fn dim(&self) -> usize {
        self.n
    }
    fn eval<T: Scalar>(
        &self,
        _t: f64,
        x: &[T],
        dx: &mut [T],
        _ws: &mut (),
    ) -> std::result::Result<(), String> {
        for (row, d) in self.a.chunks_exact(self.n).zip(dx.iter_mut()) {
            let mut acc = T::c(0.0);
            for (&aij, &xj) in row.iter().zip(x) {
                acc += xj * aij;
            }
            *d = acc;
        }
        Ok(())
    }
}
