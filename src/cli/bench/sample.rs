//! The state at which `muav bench` and the criterion benchmarks (`benches/dynamics.rs`, which
//! includes this file) time the dynamics.

use muav::model::Model;

/// A representative moving state of `model` and a generalized force.
pub fn sample(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let nv = model.nv();
    let x: Vec<f64> = (0..2 * nv).map(|k| 0.1 + 0.05 * k as f64).collect();
    let tau: Vec<f64> = (0..nv).map(|k| 0.2 - 0.03 * k as f64).collect();
    (x, tau)
}
