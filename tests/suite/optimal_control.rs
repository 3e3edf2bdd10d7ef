//! Optimal control: the discretised dynamics' and every cost term's exact derivatives
//! against central differences, on a nonlinear planar quadrotor (with and without motor
//! lag) and on a linear system whose discrete map is known in closed form.

use crate::common::Rng;
use crate::ocp_systems::{LinearSystem, PlanarQuadrotor, TipPosition};
use muav::optimal_control::*;
use nalgebra::DMatrix;
use std::sync::Arc;

/// `max |a − b| / max(1, max |b|)` over all entries.
pub(crate) fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    assert_eq!(a.shape(), b.shape());
    let scale = b.amax().max(1.0);
    (a - b).amax() / scale
}

fn quad_costs(sys: &PlanarQuadrotor, rng: &mut Rng) -> CostModel<PlanarQuadrotor> {
    let nx = sys.nx();
    let x_ref: Vec<f64> = (0..nx).map(|_| rng.range(-0.5, 0.5)).collect();
    let wx: Vec<f64> = (0..nx).map(|_| rng.range(0.1, 2.0)).collect();
    CostModel::new(vec![
        CostTerm::new(StateResidual::new(sys, x_ref).unwrap(), 0.7)
            .weights(wx)
            .terminal(3.0),
        CostTerm::new(
            ControlResidual::new(sys, vec![sys.hover_thrust(); 2]).unwrap(),
            0.2,
        )
        .weights(vec![1.0, 0.5]),
        CostTerm::new(AccelerationResidual::new(sys), 0.05),
        CostTerm::new(
            TipPosition {
                length: 0.3,
                target: [0.4, 1.1],
            },
            1.5,
        )
        .terminal(40.0),
    ])
    .unwrap()
}

/// Central differences of `z ↦ (x⁺, √W r)` at `z = (x, u)`, step `1e-6 · max(1, |z_j|)`; for
/// a model in the tangent space, of `δ ↦ (F(x ⊕ δ, u) ⊖ F(x, u), √W r)` at `δ = 0`.
fn central_differences<D: ControlledDynamics>(
    model: &ActionModel<D>,
    x: &[f64],
    u: &[f64],
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (nx, nu) = (x.len(), u.len());
    let mut data = model.create_data();
    model.calc(&mut data, x, u).unwrap();
    let m = data.weighted_residual().len();
    let mut jf = DMatrix::zeros(nx, nx + nu);
    let mut jr = DMatrix::zeros(m, nx + nu);
    let z: Vec<f64> = x.iter().chain(u).copied().collect();
    let tangent = model.in_tangent_space();
    let xnext0 = data.xnext().as_slice().to_vec();
    for j in 0..nx + nu {
        let h = 1e-6
            * if tangent && j < nx {
                1.0
            } else {
                z[j].abs().max(1.0)
            };
        let mut eval = |delta: f64| {
            let mut zp = z.clone();
            zp[j] += delta;
            if tangent && j < nx {
                let mut d = vec![0.0; nx];
                d[j] = delta;
                model.dynamics().integrate_state(x, &d, &mut zp[..nx]);
            }
            model.calc(&mut data, &zp[..nx], &zp[nx..]).unwrap();
            let mut xn = data.xnext().clone();
            if tangent {
                let at = xn.as_slice().to_vec();
                model
                    .dynamics()
                    .state_difference(&xnext0, &at, xn.as_mut_slice());
            }
            (xn, data.weighted_residual().to_vec())
        };
        let (fp, rp) = eval(h);
        let (fm, rm) = eval(-h);
        for i in 0..nx {
            jf[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
        for i in 0..m {
            jr[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
        }
    }
    (jf, jr)
}

/// Checks `calc_diff` against `calc` and central differences at `(x, u)`; returns the
/// largest relative error of `F`, `ℓ_z` and `ℓ_zz`.
pub(crate) fn check_model<D: ControlledDynamics>(
    model: &ActionModel<D>,
    x: &[f64],
    u: &[f64],
) -> f64 {
    let (nx, nu) = (x.len(), u.len());
    let mut data = model.create_data();
    model.calc_diff(&mut data, x, u).unwrap();
    let mut plain = model.create_data();
    model.calc(&mut plain, x, u).unwrap();
    // the value parts of the dual passes are the plain values
    assert!((data.xnext() - plain.xnext()).amax() <= 1e-14 * (1.0 + plain.xnext().amax()));
    assert!((data.cost() - plain.cost()).abs() <= 1e-13 * (1.0 + plain.cost()));
    let swr = nalgebra::DVector::from_column_slice(data.weighted_residual());
    assert!((data.cost() - 0.5 * swr.norm_squared()).abs() <= 1e-13 * (1.0 + data.cost()));

    let (jf, jr) = central_differences(model, x, u);
    let mut f = DMatrix::zeros(nx, nx + nu);
    f.columns_mut(0, nx).copy_from(&data.fx());
    f.columns_mut(nx, nu).copy_from(&data.fu());
    let mut lz = DMatrix::zeros(nx + nu, 1);
    lz.rows_mut(0, nx).copy_from(&data.lx());
    lz.rows_mut(nx, nu).copy_from(&data.lu());
    let mut lzz = DMatrix::zeros(nx + nu, nx + nu);
    lzz.view_mut((0, 0), (nx, nx)).copy_from(&data.lxx());
    lzz.view_mut((0, nx), (nx, nu)).copy_from(&data.lxu());
    lzz.view_mut((nx, 0), (nu, nx))
        .copy_from(&data.lxu().transpose());
    lzz.view_mut((nx, nx), (nu, nu)).copy_from(&data.luu());
    // Gauss–Newton: ℓ_z = Jᵀ √W r (the exact gradient), ℓ_zz = Jᵀ J with J = ∂(√W r)/∂z
    let lz_fd = jr.transpose() * &swr;
    let lzz_fd = jr.transpose() * &jr;
    let e = [
        rel_err(&f, &jf),
        rel_err(
            &lz,
            &DMatrix::from_column_slice(nx + nu, 1, lz_fd.as_slice()),
        ),
        rel_err(&lzz, &lzz_fd),
    ];
    e.into_iter().fold(0.0, f64::max)
}

#[test]
fn discrete_step_and_cost_derivatives_equal_central_differences() {
    let mut rng = Rng(0x05ee_d0c9);
    let mut worst: f64 = 0.0;
    for lag in [None, Some(0.05)] {
        let sys = PlanarQuadrotor::new(lag);
        let costs = Arc::new(quad_costs(&sys, &mut rng));
        let sys = Arc::new(sys);
        for integrator in [Integrator::Euler, Integrator::Rk4] {
            let model =
                ActionModel::running(sys.clone(), costs.clone(), integrator, 0.3, 0.05).unwrap();
            let terminal = ActionModel::terminal(sys.clone(), costs.clone(), 1.5);
            for _ in 0..8 {
                let x: Vec<f64> = (0..sys.nx())
                    .map(|i| {
                        if i >= 6 {
                            rng.range(1.0, 8.0)
                        } else {
                            rng.range(-1.0, 1.0)
                        }
                    })
                    .collect();
                let u = [rng.range(0.0, 10.0), rng.range(0.0, 10.0)];
                worst = worst.max(check_model(&model, &x, &u));
                worst = worst.max(check_model(&terminal, &x, &[]));
            }
        }
    }
    println!("largest relative error of F, ℓ_z, ℓ_zz against central differences: {worst:.1e}");
    assert!(worst < 1e-6, "{worst:e}");
}

#[test]
fn linear_system_step_jacobians_are_the_closed_form_map() {
    let sys = LinearSystem::oscillator();
    let dt = 0.1;
    let (a, b, d) = sys.discrete(dt);
    let costs = Arc::new(CostModel::new(vec![]).unwrap());
    let nx = sys.nx();
    let nu = sys.nu();
    let model = ActionModel::running(Arc::new(sys), costs, Integrator::Euler, 0.0, dt).unwrap();
    let mut data = model.create_data();
    let x = [0.3, -0.2, 0.5, 0.1];
    let u = [0.7, -0.4];
    model.calc_diff(&mut data, &x, &u).unwrap();
    let a = DMatrix::from_row_slice(nx, nx, &a);
    let b = DMatrix::from_row_slice(nx, nu, &b);
    assert!((data.fx() - &a).amax() < 1e-14);
    assert!((data.fu() - &b).amax() < 1e-14);
    let xn = &a * nalgebra::DVector::from_column_slice(&x)
        + &b * nalgebra::DVector::from_column_slice(&u)
        + nalgebra::DVector::from_vec(d);
    assert!((data.xnext() - xn).amax() < 1e-14);
    assert_eq!(data.cost(), 0.0);
}

#[test]
fn terminal_weight_on_a_control_residual_is_an_input_error() {
    let sys = PlanarQuadrotor::new(None);
    let err = CostModel::<PlanarQuadrotor>::new(vec![
        CostTerm::new(AccelerationResidual::new(&sys), 1.0).terminal(1.0),
    ])
    .unwrap_err();
    assert!(
        err.to_string().contains("acceleration.terminal_weight"),
        "{err}"
    );
    let err = CostModel::<PlanarQuadrotor>::new(vec![
        CostTerm::new(ControlResidual::new(&sys, vec![0.0; 2]).unwrap(), 1.0).weights(vec![1.0]),
    ])
    .unwrap_err();
    assert!(err.to_string().contains("control.weights"), "{err}");
}

// ---------------------------------------------------------------------------------------
// The solver

use nalgebra::DVector;

fn dv(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

/// An LQ problem on the linear oscillator: state and control tracking with a terminal
/// weight. Returns the problem and its cost matrices `(Q, R, Q_N)` and references.
struct Lq {
    dt: f64,
    knots: usize,
    x0: Vec<f64>,
    x_ref: Vec<f64>,
    u_ref: Vec<f64>,
    wx: Vec<f64>,
    wu: Vec<f64>,
    state_weight: f64,
    control_weight: f64,
    terminal_weight: f64,
}

impl Lq {
    fn new() -> Self {
        Lq {
            dt: 0.1,
            knots: 20,
            x0: vec![0.8, -0.4, 0.3, 0.2],
            x_ref: vec![-0.2, 0.5, 0.0, 0.1],
            u_ref: vec![0.3, -0.1],
            wx: vec![1.0, 2.0, 0.5, 0.3],
            wu: vec![0.4, 0.7],
            state_weight: 1.0,
            control_weight: 0.5,
            terminal_weight: 10.0,
        }
    }
    fn problem(&self, sys: &LinearSystem) -> ShootingProblem<LinearSystem> {
        let costs = CostModel::new(vec![
            CostTerm::new(
                StateResidual::new(sys, self.x_ref.clone()).unwrap(),
                self.state_weight,
            )
            .weights(self.wx.clone())
            .terminal(self.terminal_weight),
            CostTerm::new(
                ControlResidual::new(sys, self.u_ref.clone()).unwrap(),
                self.control_weight,
            )
            .weights(self.wu.clone()),
        ])
        .unwrap();
        ShootingProblem::new(
            sys.clone(),
            self.x0.clone(),
            self.knots,
            self.dt,
            Integrator::Euler,
            costs,
        )
        .unwrap()
    }

    /// The dense KKT solve of the tail problem from knot `k` with initial state `s`:
    /// returns the controls `u_k … u_{N−1}` and `∂u_k/∂s` (nu × nx).
    fn kkt(&self, sys: &LinearSystem, k: usize, s: &[f64]) -> (Vec<DVector<f64>>, DMatrix<f64>) {
        let (nx, nu) = (sys.nx(), sys.nu());
        let (a, b, d) = sys.discrete(self.dt);
        let a = DMatrix::from_row_slice(nx, nx, &a);
        let b = DMatrix::from_row_slice(nx, nu, &b);
        let n = self.knots - k;
        let nz = (n + 1) * nx + n * nu;
        let nc = (n + 1) * nx;
        let xi = |j: usize| j * nx;
        let ui = |j: usize| (n + 1) * nx + j * nu;
        let mut kkt = DMatrix::zeros(nz + nc, nz + nc);
        let mut rhs = DMatrix::zeros(nz + nc, 1 + nx);
        for j in 0..=n {
            let w = if j == n {
                self.terminal_weight
            } else {
                self.dt * self.state_weight
            };
            for i in 0..nx {
                kkt[(xi(j) + i, xi(j) + i)] = w * self.wx[i];
                rhs[(xi(j) + i, 0)] = w * self.wx[i] * self.x_ref[i];
            }
        }
        for j in 0..n {
            for i in 0..nu {
                let w = self.dt * self.control_weight * self.wu[i];
                kkt[(ui(j) + i, ui(j) + i)] = w;
                rhs[(ui(j) + i, 0)] = w * self.u_ref[i];
            }
        }
        // constraints: x_0 = s; x_{j+1} − A x_j − B u_j = d
        for i in 0..nx {
            kkt[(nz + i, xi(0) + i)] = 1.0;
            rhs[(nz + i, 0)] = s[i];
            rhs[(nz + i, 1 + i)] = 1.0;
        }
        for j in 0..n {
            let row = nz + (j + 1) * nx;
            for r in 0..nx {
                kkt[(row + r, xi(j + 1) + r)] = 1.0;
                for c in 0..nx {
                    kkt[(row + r, xi(j) + c)] = -a[(r, c)];
                }
                for c in 0..nu {
                    kkt[(row + r, ui(j) + c)] = -b[(r, c)];
                }
                rhs[(row + r, 0)] = d[r];
            }
        }
        for r in nz..nz + nc {
            for c in 0..nz {
                kkt[(c, r)] = kkt[(r, c)];
            }
        }
        let sol = kkt.lu().solve(&rhs).expect("KKT matrix is regular");
        let us = (0..n)
            .map(|j| dv(&sol.column(0).as_slice()[ui(j)..ui(j) + nu]))
            .collect();
        let gain = sol.view((ui(0), 1), (nu, nx)).into_owned();
        (us, gain)
    }
}

#[test]
fn lq_problem_converges_in_one_iteration_to_the_dense_kkt_solution() {
    let sys = LinearSystem::oscillator();
    let lq = Lq::new();
    let options = FddpOptions {
        regularization_init: 0.0,
        regularization_min: 0.0,
        ..FddpOptions::default()
    };
    // from the infeasible guess x_k = x0, u_k = 0
    let mut solver = BoxFddp::new(lq.problem(&sys), options);
    let report = solver.solve().unwrap();
    assert_eq!(report.stop_reason, StopReason::Converged);
    assert_eq!(report.iterations, 1, "{:?}", solver.history());
    let (us_kkt, _) = lq.kkt(&sys, 0, &lq.x0);
    let mut du: f64 = 0.0;
    let mut dk: f64 = 0.0;
    for (u, u_kkt) in solver.us().iter().zip(&us_kkt) {
        du = du.max((u - u_kkt).amax());
    }
    // the gains: ∂u_k/∂x_k of the tail problem from knot k, at the planned state
    for k in 0..lq.knots {
        let (_, gain) = lq.kkt(&sys, k, solver.xs()[k].as_slice());
        dk = dk.max((&solver.gains()[k] - gain).amax());
    }
    let scale = us_kkt.iter().map(|u| u.amax()).fold(1.0, f64::max);
    println!(
        "LQ: {} iteration, controls within {du:.1e}, gains within {dk:.1e} of the dense KKT solve",
        report.iterations
    );
    assert!(du < 1e-9 * scale && dk < 1e-9, "{du:e} {dk:e}");
    // the trajectory is a rollout of the controls
    let xs = solver.problem().rollout(solver.us()).unwrap();
    for (x, y) in xs.iter().zip(solver.xs()) {
        assert!((x - y).amax() < 1e-12);
    }
}

/// The planar quadrotor climbing and sliding sideways with thrusts bounded to [0, 6] N
/// (hover 4.905 N each), so the upper bound is active over part of the plan.
fn bounded_climb() -> ShootingProblem<PlanarQuadrotor> {
    let mut sys = PlanarQuadrotor::new(None);
    sys.max_thrust = 6.0;
    let target = sys.hover(1.0, 1.0);
    let costs = CostModel::new(vec![
        CostTerm::new(StateResidual::new(&sys, target).unwrap(), 1e-2)
            .weights(vec![1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
            .terminal(100.0),
        CostTerm::new(
            ControlResidual::new(&sys, vec![sys.hover_thrust(); 2]).unwrap(),
            1e-2,
        ),
    ])
    .unwrap();
    let x0 = sys.hover(0.0, 0.0);
    ShootingProblem::new(sys, x0, 30, 0.05, Integrator::Euler, costs).unwrap()
}

fn hover_guess(solver: &mut BoxFddp<PlanarQuadrotor>) {
    let p = solver.problem();
    let hover = dv(&[p.running()[0].dynamics().hover_thrust(); 2]);
    let xs = vec![p.x0().clone(); p.knots() + 1];
    let us = vec![hover; p.knots()];
    solver.set_initial_guess(&xs, &us).unwrap();
}

#[test]
fn active_thrust_bounds_hold_exactly_and_the_kkt_conditions_hold() {
    let options = FddpOptions {
        tolerance: 1e-14,
        ..FddpOptions::default()
    };
    let mut solver = BoxFddp::new(bounded_climb(), options);
    hover_guess(&mut solver);
    let report = solver.solve().unwrap();
    assert_eq!(report.stop_reason, StopReason::Converged, "{report:?}");
    let (lb, ub) = {
        let (l, u) = solver.problem().control_bounds();
        (l.clone(), u.clone())
    };
    let nu = 2;
    let mut at_bound = 0;
    for u in solver.us() {
        for i in 0..nu {
            assert!(u[i] >= lb[i] && u[i] <= ub[i], "{u}");
            at_bound += usize::from(u[i] == lb[i] || u[i] == ub[i]);
        }
    }
    assert!(at_bound >= 4, "only {at_bound} controls at a bound");
    // the box-QP's KKT conditions at every knot of the last backward pass
    let nx = solver.problem().nx();
    let mut worst_free: f64 = 0.0;
    for t in 0..solver.problem().knots() {
        let quu = solver.q_hessian()[t].view((nx, nx), (nu, nu)).into_owned();
        let qu = solver.q_gradient()[t].rows(nx, nu).into_owned();
        let k = &solver.feedforward()[t];
        let g = &quu * k + &qu;
        let u = &solver.us()[t];
        for i in 0..nu {
            let unew = u[i] + k[i];
            if unew <= lb[i] + 1e-12 {
                assert!(
                    g[i] >= -1e-9,
                    "knot {t}: lower bound with gradient {}",
                    g[i]
                );
            } else if unew >= ub[i] - 1e-12 {
                assert!(g[i] <= 1e-9, "knot {t}: upper bound with gradient {}", g[i]);
            } else {
                worst_free = worst_free.max(g[i].abs());
            }
        }
    }
    assert!(worst_free < 1e-9, "{worst_free:e}");
    // and those of the bounded problem itself: the gradient of the cost of the rollout,
    // by central differences, vanishes on free controls and points out at the bounds
    let p = solver.problem();
    let mut data = p.create_data();
    let mut cost = |us: &[DVector<f64>]| {
        let xs = p.rollout(us).unwrap();
        p.calc(&mut data, &xs, us).unwrap()
    };
    let mut us = solver.us().to_vec();
    let mut g_free: f64 = 0.0;
    let mut g_bound: f64 = 0.0;
    for t in 0..p.knots() {
        for i in 0..nu {
            let u = us[t][i];
            let h = 1e-6;
            us[t][i] = u + h;
            let cp = cost(&us);
            us[t][i] = u - h;
            let cm = cost(&us);
            us[t][i] = u;
            let g = (cp - cm) / (2.0 * h);
            if u == ub[i] {
                assert!(g < 1e-7, "knot {t}: upper bound with gradient {g}");
                g_bound = g_bound.max(-g);
            } else if u == lb[i] {
                assert!(g > -1e-7, "knot {t}: lower bound with gradient {g}");
                g_bound = g_bound.max(g);
            } else {
                g_free = g_free.max(g.abs());
            }
        }
    }
    println!(
        "bounds: {} iterations, {at_bound} controls at a bound, free gradient {g_free:.1e} \
         (box-QP {worst_free:.1e}), largest gradient at a bound {g_bound:.1e}",
        report.iterations
    );
    // stationarity is limited by the stopping test: |g| ≲ √(2 · tolerance · λ_max(Q_uu))
    assert!(g_free < 1e-7 && g_bound > 1e-4, "{g_free:e} vs {g_bound:e}");
}

#[test]
fn nonlinear_tip_reaching_converges_with_both_integrators_and_warm_starts() {
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        let sys = PlanarQuadrotor::new(Some(0.05));
        let tip = TipPosition {
            length: 0.3,
            target: [0.6, 0.8],
        };
        let x0 = sys.hover(0.0, 0.0);
        let costs = CostModel::new(vec![
            CostTerm::new(StateResidual::new(&sys, x0.clone()).unwrap(), 1e-3)
                .weights(vec![0.1, 0.1, 10.0, 1.0, 1.0, 1.0, 0.0, 0.0]),
            CostTerm::new(
                ControlResidual::new(&sys, vec![sys.hover_thrust(); 2]).unwrap(),
                1e-3,
            ),
            CostTerm::new(AccelerationResidual::new(&sys), 0.05),
            CostTerm::new(tip.clone(), 0.0).terminal(1e4),
        ])
        .unwrap();
        let problem = ShootingProblem::new(sys, x0, 30, 0.03, integrator, costs).unwrap();
        let mut solver = BoxFddp::new(problem, FddpOptions::default());
        hover_guess(&mut solver);
        let report = solver.solve().unwrap();
        assert_eq!(
            report.stop_reason,
            StopReason::Converged,
            "{integrator:?}: {report:?}"
        );
        assert!(report.iterations < 60, "{report:?}");
        let h = solver.history();
        assert_eq!(h.len(), report.iterations);
        assert!(h.iter().all(|i| i.time_s >= 0.0 && i.regularization > 0.0));
        assert!(h.last().unwrap().cost <= h[0].cost);
        let xn = solver.xs().last().unwrap();
        let err = ((xn[0] + 0.3 * xn[2].sin() - 0.6).powi(2)
            + (xn[1] - 0.3 * xn[2].cos() - 0.8).powi(2))
        .sqrt();
        println!(
            "{integrator:?}: {} iterations, cost {:.6}, terminal tip error {:.2} mm",
            report.iterations,
            report.cost,
            err * 1e3
        );
        assert!(err < 5e-3, "{err}");
        for u in solver.us() {
            assert!(u.iter().all(|&f| (0.0..=10.0).contains(&f)));
        }
        // warm start from the solution: converged at once
        let cost = report.cost;
        let again = solver.solve().unwrap();
        assert_eq!(again.stop_reason, StopReason::Converged);
        assert!(again.iterations <= 1, "{again:?}");
        assert!((again.cost - cost).abs() <= 1e-9 * cost);
    }
}
