//! The workloads `muav bench` times: each figure is the median, over many batches, of the mean
//! time per call within a batch (see `docs/performance.md` for what each one measures).

use super::sample::sample;
use muav::analysis::default_vehicle_options;
use muav::closed_loop::{ClosedLoop, ClosedLoopWorkspace};
use muav::dynamics::{
    StateJacobian, Workspace, aba, coupling_wrench, crba, forward_dynamics, rnea,
};
use muav::error::Result;
use muav::lyapunov::{
    AdSystem, Lorenz, LyapunovOptions, Spectrum, default_reference_options, lyapunov_spectrum,
};
use muav::model::Model;
use muav::plant::PlantWorkspace;
use muav::scenario::{builtin, simulate};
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
            aba(&m, &mut ws, black_box(q), black_box(nu), black_box(&tau)).unwrap();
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

/// The closed-loop figures: `closed_loop_rhs_ns` (one evaluation of the 23-state right-hand
/// side of `trajectory-tracking` in contact), `plant_rhs_ns` (the plant's right-hand side at
/// the same state under hover thrusts), `closed_loop_rhs_arm2_ns` and
/// `closed_loop_rhs_arm3_ns` (the same for `arm2-force` and `arm3-slide`: CLIK, force
/// integral and joint feed-forwards, in contact at the nominal posture), and
/// `scenario_trajectory_tracking_ms` (the whole 20-s run at rtol 1e-6, no file output).
pub fn closed_loop_figures() -> Result<Vec<(String, f64)>> {
    let sc = builtin("trajectory-tracking")?;
    let sys = sc.closed_loop(None)?;
    // a state in contact with the wall, arm swung forward
    let mut x = sys.initial_state(&sc.initial_plant_state());
    x[6] = 0.55;
    x[1] = 0.05;
    x[7] = 0.01;
    x[13] = 0.02;
    let rhs = rhs_ns(&sys, &x);
    let mut out = vec![
        ("closed_loop_rhs_ns".to_string(), rhs),
        ("plant_rhs_ns".to_string(), time_plant_rhs(&sys, &x)?),
    ];
    for (name, key) in [
        ("arm2-force", "closed_loop_rhs_arm2_ns"),
        ("arm3-slide", "closed_loop_rhs_arm3_ns"),
    ] {
        let sc = builtin(name)?;
        let sys = sc.closed_loop(None)?;
        let mut plant = sc.initial_plant_state();
        let n = sys.model().n_joints();
        plant[6..6 + n].copy_from_slice(sys.posture());
        plant[1] = 0.05;
        plant[6 + n + 7] = 0.01;
        let mut x = sys.initial_state(&plant);
        x[sys.layout().impedance] = 0.002;
        out.push((key.to_string(), rhs_ns(&sys, &x)));
    }
    let run = median_ms(15, || simulate(&sc, None, None))?;
    out.push(("scenario_trajectory_tracking_ms".into(), run));
    Ok(out)
}

/// Median time of one closed-loop right-hand side at `x` (ns), as a run's integrator
/// evaluates it (the output signals are recorded at output samples only).
fn rhs_ns(sys: &ClosedLoop, x: &[f64]) -> f64 {
    let mut ws = ClosedLoopWorkspace::<f64>::new(sys);
    ws.output_signals = false;
    let mut dx = vec![0.0; x.len()];
    median_ns(51, 20_000, || {
        sys.rhs(black_box(1.0), black_box(x), &mut dx, &mut ws)
            .unwrap();
        black_box(&dx);
    })
}

/// Median time of one plant right-hand side (ns) at the plant part of `x`, under the
/// hover thrusts and zero joint torques.
fn time_plant_rhs(sys: &ClosedLoop, x: &[f64]) -> Result<f64> {
    let plant = sys.plant();
    let u = plant.hover_controls()?;
    let x = &x[..plant.n_state()];
    let mut ws = PlantWorkspace::<f64>::new(plant);
    let mut dx = vec![0.0; x.len()];
    Ok(median_ns(51, 20_000, || {
        plant
            .rhs(
                black_box(1.0),
                black_box(x),
                black_box(&u),
                &mut dx,
                &mut ws,
            )
            .unwrap();
        black_box(&dx);
    }))
}

/// Median wall time in milliseconds of `runs` calls of `f`.
fn median_ms<R>(runs: usize, mut f: impl FnMut() -> Result<R>) -> Result<f64> {
    let mut t = Vec::with_capacity(runs);
    for _ in 0..runs {
        let s = Instant::now();
        black_box(f()?);
        t.push(s.elapsed().as_secs_f64() * 1e3);
    }
    t.sort_by(f64::total_cmp);
    Ok(t[t.len() / 2])
}

/// `lyapunov_lorenz_ms`: the Lorenz spectrum from `(1, 1, 1)` with the reference systems'
/// defaults ([`default_reference_options`]) over T = 1000 after a transient of 10 (the start
/// reaches the attractor within a few time units).
pub fn lorenz_run() -> Result<Spectrum> {
    let lorenz = Lorenz::default();
    let options = LyapunovOptions {
        t_end: 1010.0,
        transient: 10.0,
        ..default_reference_options()
    };
    lyapunov_spectrum(
        &mut AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &options,
    )
}

/// `lyapunov_hold_ms`: the 23 exponents of the `lyapunov-hold` closed loop with the vehicle
/// defaults ([`default_vehicle_options`]), as `muav lyapunov` computes them.
pub fn hold_run() -> Result<Spectrum> {
    let sc = builtin("lyapunov-hold")?;
    let sys = sc.closed_loop(None)?;
    let x0 = sys.initial_state(&sc.initial_plant_state());
    lyapunov_spectrum(&mut AdSystem::new(sys), &x0, &default_vehicle_options())
}

/// The Lyapunov figures: `lyapunov_lorenz_ms` ([`lorenz_run`]) and `lyapunov_hold_ms`
/// ([`hold_run`]).
pub fn lyapunov_figures() -> Result<Vec<(String, f64)>> {
    Ok(vec![
        ("lyapunov_lorenz_ms".into(), median_ms(5, lorenz_run)?),
        ("lyapunov_hold_ms".into(), median_ms(5, hold_run)?),
    ])
}

/// The optimal-control figures: `fddp_iteration_us`, the median time of one Box-FDDP
/// iteration (derivatives, backward pass, line search) over the solves of `optimize-reach`
/// shortened to 30 knots (the paper's vehicle, semi-implicit Euler), and `optimize_reach_ms`,
/// one such solve from the hover guess.
pub fn optimal_control_figures() -> Result<Vec<(String, f64)>> {
    let mut sc = builtin("optimize-reach")?;
    if let Some(oc) = sc.optimal_control.as_mut() {
        oc.knots = 30;
    }
    let spec = sc
        .optimal_control
        .clone()
        .unwrap_or_else(|| unreachable!("a built-in problem"));
    let plant = muav::scenario::plant_of(&sc)?;
    let x0 = muav::scenario::initial_plant_state(&sc, &plant)?;
    let mut per_iteration = Vec::new();
    let total = median_ms(7, || {
        let mut solver = spec.solver(&plant, &x0)?;
        let r = solver.solve()?;
        per_iteration.extend(solver.history().iter().map(|h| h.time_s * 1e6));
        Ok(r)
    })?;
    per_iteration.sort_by(f64::total_cmp);
    let median = per_iteration
        .get(per_iteration.len() / 2)
        .copied()
        .unwrap_or(f64::NAN);
    Ok(vec![
        ("fddp_iteration_us".into(), median),
        ("optimize_reach_ms".into(), total),
    ])
}

/// The MPC figures of `mpc-force` (the paper's vehicle and arm, 30 knots of 10 ms, one
/// Box-FDDP iteration per control step at 100 Hz): `mpc_step_us`, the median wall time of a
/// control step over the 2001 steps of the 20-s run, and `mpc_force_run_s`, the run's wall
/// time (integration, output sampling and every control step).
pub fn mpc_figures() -> Result<Vec<(String, f64)>> {
    let sc = builtin("mpc-force")?;
    let started = Instant::now();
    let run = simulate(&sc, None, None)?;
    let wall = started.elapsed().as_secs_f64();
    let step = run.summary.mpc.map_or(f64::NAN, |m| m.step_time_median_s);
    Ok(vec![
        ("mpc_step_us".into(), step * 1e6),
        ("mpc_force_run_s".into(), wall),
    ])
}

/// The groups of figures of `muav bench`, by name, in a fixed order.
pub const GROUPS: [&str; 5] = [
    "dynamics",
    "closed-loop",
    "lyapunov",
    "optimal-control",
    "mpc",
];

/// The figures of the group `name` (one of [`GROUPS`]).
pub fn group_figures(name: &str) -> Result<Vec<(String, f64)>> {
    match name {
        "dynamics" => Ok(dynamics_figures()),
        "closed-loop" => closed_loop_figures(),
        "lyapunov" => lyapunov_figures(),
        "optimal-control" => optimal_control_figures(),
        "mpc" => mpc_figures(),
        other => Err(muav::error::Error::input(
            "--only",
            format!("\"{other}\" is not one of {}", GROUPS.join(", ")),
        )),
    }
}

/// Every figure of `muav bench`, in a fixed order.
pub fn all_figures() -> Result<Vec<(String, f64)>> {
    let mut v = Vec::new();
    for g in GROUPS {
        v.extend(group_figures(g)?);
    }
    Ok(v)
}
