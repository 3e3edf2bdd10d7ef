//! Instruction-count driver for the dynamics hot paths (use with `perf stat -e instructions:u`):
//! `dyn_count <figure> <calls>` runs one figure `calls` times.
use muav::dynamics::*;
use muav::model::Model;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args[1].as_str();
    let n: usize = args[2].parse().unwrap();
    let m = Model::paper();
    let nv = m.nv();
    let ns = m.n_state();
    let x: Vec<f64> = (0..2 * nv).map(|k| 0.1 + 0.05 * k as f64).collect();
    let tau: Vec<f64> = (0..nv).map(|k| 0.2 - 0.03 * k as f64).collect();
    let (q, nu) = x.split_at(nv);
    let mut ws = Workspace::<f64>::new(&m);
    let mut out = vec![0.0; nv];
    let mut jac = StateJacobian::<14>::new(&m);
    let mut f = vec![0.0; ns];
    let mut j = vec![0.0; ns * ns];
    let mut dx = vec![0.0; ns];
    for _ in 0..n {
        match which {
            "fd" => {
                forward_dynamics(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau)).unwrap()
            }
            "aba" => aba(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau)).unwrap(),
            "crba" => crba(&m, &mut ws, black_box(q)),
            "rnea" => rnea(
                &m,
                &mut ws,
                black_box(q),
                black_box(nu),
                black_box(&tau),
                &mut out,
            ),
            "coupling" => {
                black_box(coupling_wrench(
                    &m,
                    &mut ws,
                    black_box(q),
                    black_box(nu),
                    black_box(&tau),
                ));
            }
            "sd" => state_derivative(&m, &mut ws, black_box(&x), black_box(&tau), &mut dx).unwrap(),
            "jac" => jac
                .compute(&m, black_box(&x), black_box(&tau), &mut f, &mut j)
                .unwrap(),
            _ => panic!("unknown"),
        }
        black_box(&ws.nudot);
        black_box(&out);
        black_box(&j);
    }
}
