//! Timing of the hot paths for `muav bench`: each figure is the median, over many batches,
//! of the mean time per call within a batch.

use crate::dynamics::{StateJacobian, Workspace, coupling_wrench, crba, forward_dynamics, rnea};
use crate::model::Model;
use std::hint::black_box;
use std::time::Instant;

/// Median time per call in nanoseconds of `f`, over `batches` batches of `per_batch` calls.
pub fn median_ns(batches: usize, per_batch: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..per_batch {
        f();
    }
    let mut t: Vec<f64> = (0..batches)
        .map(|_| {
            let s = Instant::now();
            for _ in 0..per_batch {
                f();
            }
            s.elapsed().as_nanos() as f64 / per_batch as f64
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// A representative moving state of the default model and a generalized force.
fn sample(model: &Model) -> (Vec<f64>, Vec<f64>) {
    let nv = model.nv();
    let x: Vec<f64> = (0..2 * nv).map(|k| 0.1 + 0.05 * k as f64).collect();
    let tau: Vec<f64> = (0..nv).map(|k| 0.2 - 0.03 * k as f64).collect();
    (x, tau)
}

/// The dynamics figures of the default model: `forward_dynamics_ns`, `mass_matrix_ns`,
/// `inverse_dynamics_ns`, `coupling_ns`, `jacobian_ad_ns`.
pub fn dynamics_figures() -> Vec<(String, f64)> {
    let m = Model::paper();
    let nv = m.nv();
    let n = m.n_state();
    let (x, tau) = sample(&m);
    let (q, nu) = x.split_at(nv);
    let mut ws = Workspace::<f64>::new(&m);
    let mut out = vec![0.0; nv];
    let mut res = Vec::new();
    res.push((
        "forward_dynamics_ns".to_string(),
        median_ns(51, 20_000, || {
            forward_dynamics(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau)).unwrap();
            black_box(&ws.nudot);
        }),
    ));
    res.push((
        "forward_dynamics_aba_ns".to_string(),
        median_ns(51, 20_000, || {
            crate::dynamics::aba(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau))
                .unwrap();
            black_box(&ws.nudot);
        }),
    ));
    res.push((
        "mass_matrix_ns".to_string(),
        median_ns(51, 20_000, || {
            crba(&m, &mut ws, black_box(q));
            black_box(&ws.mass);
        }),
    ));
    res.push((
        "inverse_dynamics_ns".to_string(),
        median_ns(51, 20_000, || {
            rnea(
                &m,
                &mut ws,
                black_box(q),
                black_box(nu),
                black_box(&tau),
                &mut out,
            );
            black_box(&out);
        }),
    ));
    res.push((
        "coupling_ns".to_string(),
        median_ns(51, 20_000, || {
            black_box(coupling_wrench(
                &m,
                &mut ws,
                black_box(q),
                black_box(nu),
                black_box(&tau),
            ));
        }),
    ));
    let mut jac = StateJacobian::<14>::new(&m);
    let mut f = vec![0.0; n];
    let mut j = vec![0.0; n * n];
    res.push((
        "jacobian_ad_ns".to_string(),
        median_ns(31, 2_000, || {
            jac.compute(&m, black_box(&x), black_box(&tau), &mut f, &mut j)
                .unwrap();
            black_box(&j);
        }),
    ));
    res
}
