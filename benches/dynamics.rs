//! Criterion benchmarks of the dynamics hot paths on the default model (`Model::paper()`):
//! the dynamics figures of `muav bench` (forward dynamics, mass matrix, inverse
//! dynamics, coupling wrench, AD state Jacobian) plus the articulated body algorithm.

use criterion::{Criterion, criterion_group, criterion_main};
use muav::dynamics::{
    StateJacobian, Workspace, aba, coupling_wrench, crba, forward_dynamics, rnea, state_derivative,
};
use muav::model::Model;
use std::hint::black_box;

#[path = "../src/cli/bench/sample.rs"]
mod sample;

fn dynamics(c: &mut Criterion) {
    let m = Model::paper();
    let nv = m.nv();
    let n = m.n_state();
    let (x, tau) = sample::sample(&m);
    let (q, nu) = x.split_at(nv);
    let mut ws = Workspace::<f64>::new(&m);
    let mut out = vec![0.0; nv];
    c.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            forward_dynamics(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau)).unwrap();
            black_box(ws.nudot[0])
        })
    });
    c.bench_function("forward_dynamics_aba", |b| {
        b.iter(|| {
            aba(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau)).unwrap();
            black_box(ws.nudot[0])
        })
    });
    c.bench_function("mass_matrix", |b| {
        b.iter(|| {
            crba(&m, &mut ws, black_box(q));
            black_box(ws.mass[0])
        })
    });
    c.bench_function("inverse_dynamics", |b| {
        b.iter(|| {
            rnea(
                &m,
                &mut ws,
                black_box(q),
                black_box(nu),
                black_box(&tau),
                &mut out,
            );
            black_box(out[0])
        })
    });
    c.bench_function("coupling", |b| {
        b.iter(|| {
            black_box(coupling_wrench(
                &m,
                &mut ws,
                black_box(q),
                black_box(nu),
                black_box(&tau),
            ))
        })
    });
    let mut dx = vec![0.0; n];
    c.bench_function("state_derivative", |b| {
        b.iter(|| {
            state_derivative(&m, &mut ws, black_box(&x), black_box(&tau), &mut dx).unwrap();
            black_box(dx[0])
        })
    });
    let mut jac = StateJacobian::<14>::new(&m);
    let mut f = vec![0.0; n];
    let mut j = vec![0.0; n * n];
    c.bench_function("jacobian_ad", |b| {
        b.iter(|| {
            jac.compute(&m, black_box(&x), black_box(&tau), &mut f, &mut j)
                .unwrap();
            black_box(j[0])
        })
    });
}

criterion_group!(benches, dynamics);
criterion_main!(benches);
