//! Timings of the optimal-control core (no criterion: medians and ranges over repeats):
//! one derivative pass over 30 knots, serial and over the knots in parallel (rayon), and
//! one Box-FDDP iteration, on two systems: the planar quadrotor of the tests, and the paper's
//! vehicle and arm (`Model::paper()`) driven directly by generalized forces (`u = τ`, a
//! stand-in for the plant with the same rigid-body cost per evaluation).
//!
//! Run with `cargo bench --bench optimal_control`.

use muav::dynamics::{Workspace, kinematic_matrix, state_derivative};
use muav::error::Result;
use muav::model::Model;
use muav::optimal_control::*;
use muav::scalar::Scalar;
use nalgebra::DVector;
use std::hint::black_box;
use std::time::Instant;

#[path = "../tests/suite/ocp_systems.rs"]
mod ocp_systems;
use ocp_systems::{PlanarQuadrotor, TipPosition};

/// The paper's vehicle and arm with `u = τ` (bounded ±50), from rest with `u = 0` (falling:
/// the guess is infeasible).
struct Vehicle {
    model: Model,
}

struct VehicleWs<T: Scalar> {
    ws: Workspace<T>,
    v: Vec<T>,
}

impl ControlledDynamics for Vehicle {
    type Workspace<T: Scalar> = VehicleWs<T>;
    fn nx(&self) -> usize {
        2 * self.model.nv()
    }
    fn nu(&self) -> usize {
        self.model.nv()
    }
    fn nq(&self) -> usize {
        self.model.nv()
    }
    fn nv(&self) -> usize {
        self.model.nv()
    }
    fn workspace<T: Scalar>(&self) -> VehicleWs<T> {
        let nv = self.model.nv();
        VehicleWs {
            ws: Workspace::new(&self.model),
            v: vec![T::zero(); nv * nv],
        }
    }
    fn rhs<T: Scalar>(
        &self,
        _t: f64,
        x: &[T],
        u: &[T],
        dx: &mut [T],
        ws: &mut VehicleWs<T>,
    ) -> Result<()> {
        state_derivative(&self.model, &mut ws.ws, x, u, dx)
    }
    fn configuration_rate<T: Scalar>(
        &self,
        q: &[T],
        nu: &[T],
        qdot: &mut [T],
        ws: &mut VehicleWs<T>,
    ) {
        let n = q.len();
        kinematic_matrix(q, &mut ws.v).expect("off gimbal lock");
        for (i, qd) in qdot.iter_mut().enumerate() {
            *qd = (0..n).fold(T::zero(), |s, j| s + ws.v[i * n + j] * nu[j]);
        }
    }
    fn control_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        let nv = self.model.nv();
        (vec![-50.0; nv], vec![50.0; nv])
    }
}

fn median_and_range(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[v.len() / 10], v[v.len() * 9 / 10])
}

/// µs per derivative pass over all knots (median, 10th and 90th percentile of `reps`).
fn calc_diff_us<D: ControlledDynamics>(
    p: &ShootingProblem<D>,
    xs: &[DVector<f64>],
    us: &[DVector<f64>],
    parallel: bool,
) -> (f64, f64, f64)
where
    ActionData<D>: Send,
{
    let mut data = p.create_data();
    let pass: fn(&ShootingProblem<D>, &mut ProblemData<D>, &[_], &[_]) -> Result<f64> = if parallel
    {
        ShootingProblem::calc_diff_parallel
    } else {
        ShootingProblem::calc_diff
    };
    for _ in 0..20 {
        pass(p, &mut data, xs, us).unwrap();
    }
    let samples = (0..300)
        .map(|_| {
            let t = Instant::now();
            black_box(pass(p, &mut data, xs, us).unwrap());
            t.elapsed().as_secs_f64() * 1e6
        })
        .collect();
    median_and_range(samples)
}

/// µs per Box-FDDP iteration: the median over `runs` solves of each solve's iteration times.
fn iteration_us<D: ControlledDynamics>(
    make: impl Fn() -> BoxFddp<D>,
    runs: usize,
) -> ((f64, f64, f64), usize, f64) {
    let mut times = Vec::new();
    let mut iterations = 0;
    let mut total = Vec::new();
    for _ in 0..runs {
        let mut s = make();
        let r = s.solve().unwrap();
        iterations = r.iterations;
        total.push(r.solve_time_s * 1e3);
        times.extend(s.history().iter().map(|i| i.time_s * 1e6));
    }
    (
        median_and_range(times),
        iterations,
        median_and_range(total).0,
    )
}

fn report(name: &str, serial: (f64, f64, f64), parallel: (f64, f64, f64)) {
    println!(
        "{name}: calc_diff over 30 knots {:.1} µs ({:.1}–{:.1}) serial, {:.1} µs ({:.1}–{:.1}) rayon",
        serial.0, serial.1, serial.2, parallel.0, parallel.1, parallel.2
    );
}

fn quadrotor_solver(parallel: bool) -> BoxFddp<PlanarQuadrotor> {
    let sys = PlanarQuadrotor::new(Some(0.05));
    let x0 = sys.hover(0.0, 0.0);
    let hover = sys.hover_thrust();
    let costs = CostModel::new(vec![
        CostTerm::new(StateResidual::new(&sys, x0.clone()).unwrap(), 1e-3),
        CostTerm::new(ControlResidual::new(&sys, vec![hover; 2]).unwrap(), 1e-3),
        CostTerm::new(AccelerationResidual::new(&sys), 0.05),
        CostTerm::new(
            TipPosition {
                length: 0.3,
                target: [0.6, 0.8],
            },
            0.0,
        )
        .terminal(1e4),
    ])
    .unwrap();
    let p = ShootingProblem::new(sys, x0, 30, 0.03, Integrator::Euler, costs).unwrap();
    let mut s = BoxFddp::new(p, FddpOptions::default());
    s.set_parallel(parallel);
    let xs = vec![s.problem().x0().clone(); 31];
    s.set_initial_guess(&xs, &vec![DVector::from_element(2, hover); 30])
        .unwrap();
    s
}

fn vehicle_solver(parallel: bool) -> BoxFddp<Vehicle> {
    let sys = Vehicle {
        model: Model::paper(),
    };
    let nv = sys.model.nv();
    let nx = 2 * nv;
    let x0 = vec![0.0; nx];
    let tau = vec![0.0; nv];
    let mut target = x0.clone();
    target[3] = 0.3;
    target[5] = 0.2;
    let costs = CostModel::new(vec![
        CostTerm::new(StateResidual::new(&sys, target).unwrap(), 1e-2).terminal(1e3),
        CostTerm::new(ControlResidual::new(&sys, tau.clone()).unwrap(), 1e-3),
        CostTerm::new(AccelerationResidual::new(&sys), 1e-2),
    ])
    .unwrap();
    let p = ShootingProblem::new(sys, x0, 30, 0.03, Integrator::Euler, costs).unwrap();
    let mut s = BoxFddp::new(p, FddpOptions::default());
    s.set_parallel(parallel);
    s
}

fn main() {
    for parallel in [false, true] {
        let s = quadrotor_solver(parallel);
        let ((med, lo, hi), iters, total) = iteration_us(|| quadrotor_solver(parallel), 30);
        let serial = calc_diff_us(s.problem(), s.xs(), s.us(), false);
        let par = calc_diff_us(s.problem(), s.xs(), s.us(), true);
        if !parallel {
            report("planar quadrotor (nx 8, nu 2)", serial, par);
        }
        println!(
            "planar quadrotor, {} derivatives: {iters} iterations, {med:.1} µs per iteration \
             ({lo:.1}–{hi:.1}), {total:.2} ms per solve",
            if parallel { "parallel" } else { "serial" }
        );
    }
    for parallel in [false, true] {
        let s = vehicle_solver(parallel);
        let ((med, lo, hi), iters, total) = iteration_us(|| vehicle_solver(parallel), 10);
        if !parallel {
            let serial = calc_diff_us(s.problem(), s.xs(), s.us(), false);
            let par = calc_diff_us(s.problem(), s.xs(), s.us(), true);
            let nx = s.problem().nx();
            report(&format!("paper vehicle, u = τ (nx {nx})"), serial, par);
        }
        println!(
            "paper vehicle, {} derivatives: {iters} iterations, {med:.1} µs per iteration \
             ({lo:.1}–{hi:.1}), {total:.2} ms per solve",
            if parallel { "parallel" } else { "serial" }
        );
    }
}
