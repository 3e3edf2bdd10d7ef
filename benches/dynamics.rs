//! Criterion benchmarks of the dynamics hot paths on the default model (`Model::paper()`):
//! the dynamics figures of `muav bench` (forward dynamics, mass matrix, inverse
//! dynamics, coupling wrench, AD state Jacobian) plus the articulated body algorithm, and
//! the two ways of seeding a Jacobian by automatic differentiation (one dual pass per column
//! or per chunk of columns) on Lorenz and on a dense test system of growing dimension.

use criterion::{Criterion, criterion_group, criterion_main};
use muav::dynamics::{
    StateJacobian, Workspace, aba, coupling_wrench, crba, forward_dynamics, rnea, state_derivative,
};
use muav::lyapunov::{AdStrategy, AdSystem, DynamicalSystem, GenericRhs, Lorenz};
use muav::model::Model;
use muav::scalar::Scalar;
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

/// A dense nonlinear test system of any dimension: `f_i = sin(x_{i+1}) x_i + x_{i-1}²`.
#[derive(Clone)]
struct Ring(usize);

impl GenericRhs for Ring {
    type Workspace<T: Scalar> = ();
    fn workspace<T: Scalar>(&self) {}
    fn dim(&self) -> usize {
        self.0
    }
    fn eval<T: Scalar>(&self, _t: f64, x: &[T], dx: &mut [T], _ws: &mut ()) -> Result<(), String> {
        let n = self.0;
        for i in 0..n {
            let (next, prev) = (x[(i + 1) % n], x[(i + n - 1) % n]);
            dx[i] = next.sin() * x[i] + prev * prev;
        }
        Ok(())
    }
}

/// `f` and its Jacobian by both seeding strategies.
fn bench_strategies<S: GenericRhs + Clone>(c: &mut Criterion, name: &str, system: S) {
    let n = system.dim();
    let x: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
    let (mut f, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
    for (label, strategy) in [
        ("columns", AdStrategy::Columns),
        ("chunks", AdStrategy::Chunks),
    ] {
        let mut sys = AdSystem::with_strategy(system.clone(), strategy);
        c.bench_function(&format!("ad_strategy_{name}_{label}"), |b| {
            b.iter(|| {
                sys.rhs_and_jacobian(0.0, black_box(&x), &mut f, &mut jac)
                    .unwrap();
                black_box(jac[0])
            })
        });
    }
}

fn ad_strategies(c: &mut Criterion) {
    bench_strategies(c, "lorenz", Lorenz::default());
    for n in [6, 12, 23] {
        bench_strategies(c, &format!("ring{n}"), Ring(n));
    }
}

criterion_group!(benches, dynamics, ad_strategies);
criterion_main!(benches);
