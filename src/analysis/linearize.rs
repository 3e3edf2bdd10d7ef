//! The linearization of a system at one state (`muav linearize`): the exact Jacobian and its
//! eigenvalues, which show whether an equilibrium (the hover, the settled contact) is stable.

use crate::error::{Error, Result};
use crate::lyapunov::DynamicalSystem;
use serde::Serialize;

/// The linearization of a system at one state (`muav linearize`).
#[derive(Clone, Debug, Serialize)]
pub struct Linearization {
    /// State names, in order.
    pub state_names: Vec<String>,
    /// The Jacobian `∂f/∂x`, row by row.
    pub jacobian: Vec<Vec<f64>>,
    /// Eigenvalues `[re, im]`, sorted by descending real part (then imaginary part).
    pub eigenvalues: Vec<[f64; 2]>,
}

/// The exact Jacobian of `sys` at `(t, x)` and its eigenvalues.
pub fn linearize<S: DynamicalSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    x: &[f64],
) -> Result<Linearization> {
    let n = sys.dim();
    let mut j = vec![0.0; n * n];
    sys.jacobian(t, x, &mut j).map_err(Error::diverged)?;
    let m = nalgebra::DMatrix::from_row_slice(n, n, &j);
    let mut eig: Vec<[f64; 2]> = m
        .complex_eigenvalues()
        .iter()
        .map(|c| [c.re, c.im])
        .collect();
    eig.sort_by(|a, b| b[0].total_cmp(&a[0]).then(b[1].total_cmp(&a[1])));
    Ok(Linearization {
        state_names: sys.state_names(),
        jacobian: (0..n).map(|r| j[r * n..(r + 1) * n].to_vec()).collect(),
        eigenvalues: eig,
    })
}
