//! The linearization of a system at one state (`muav linearize`): the exact Jacobian and its
//! eigenvalues, which show whether an equilibrium (the hover, the settled contact) is stable;
//! for a sampled-data loop the period map's Jacobian and its Floquet multipliers.

use super::PeriodMap;
use crate::closed_loop::SampleStep;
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
    /// Eigenvalues `[re, im]`, sorted by descending real part (then imaginary part); for a
    /// sampled-data loop none (the multipliers of `floquet` take their place).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub eigenvalues: Vec<[f64; 2]>,
    /// For a sampled-data loop: `jacobian` is the period map's `∂Φ/∂x_k`, and these are its
    /// Floquet multipliers.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub floquet: Option<Floquet>,
}

/// The Floquet multipliers of a sampled-data loop: the eigenvalues μ of its period map's
/// Jacobian. The loop is stable at a fixed point when every |μ| < 1.
#[derive(Clone, Debug, Serialize)]
pub struct Floquet {
    /// The sample period T_s (s).
    pub period: f64,
    /// RK4 steps per period of the integration.
    pub substeps: usize,
    /// Time of the sample the map starts at (s).
    pub t: f64,
    /// The multipliers `[re, im]`, by descending modulus (then real, imaginary part).
    pub multipliers: Vec<[f64; 2]>,
    /// Their moduli |μ|, in the same order.
    pub moduli: Vec<f64>,
    /// The rates log|μ| / T_s (1/s): at a fixed point, the Lyapunov exponents of the loop.
    pub rates: Vec<f64>,
    /// Whether every |μ| < 1.
    pub stable: bool,
}

/// The Floquet linearization of the sampled-data loop of `map` at its closed-loop state `x`
/// at sample `k`, the MPC's step run to convergence: the period map's Jacobian and its
/// multipliers.
pub fn floquet(map: &mut PeriodMap, k: u64, x: &[f64]) -> Result<Linearization> {
    let n = map.dim();
    let mut j = vec![0.0; n * n];
    let mut x = x.to_vec();
    map.jacobian(k, &mut x, SampleStep::Converged, &mut j)?;
    let m = nalgebra::DMatrix::from_row_slice(n, n, &j);
    let mut mu: Vec<[f64; 2]> = m
        .complex_eigenvalues()
        .iter()
        .map(|c| [c.re, c.im])
        .collect();
    let modulus = |c: &[f64; 2]| c[0].hypot(c[1]);
    mu.sort_by(|a, b| {
        modulus(b)
            .total_cmp(&modulus(a))
            .then(b[0].total_cmp(&a[0]))
            .then(b[1].total_cmp(&a[1]))
    });
    let moduli: Vec<f64> = mu.iter().map(modulus).collect();
    let period = map.period();
    Ok(Linearization {
        state_names: map.state_names(),
        jacobian: (0..n).map(|r| j[r * n..(r + 1) * n].to_vec()).collect(),
        eigenvalues: Vec::new(),
        floquet: Some(Floquet {
            period,
            substeps: map.substeps(),
            t: k as f64 * period,
            stable: moduli.iter().all(|&r| r < 1.0),
            rates: moduli.iter().map(|r| r.ln() / period).collect(),
            multipliers: mu,
            moduli,
        }),
    })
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
        floquet: None,
    })
}
