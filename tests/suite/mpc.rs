//! MPC as a controller (`controller.kind = "mpc"`): the built-in `mpc-force` settles at F_d
//! where the paper's force law alone does not, its summary counts the control steps,
//! `mpc-slide` holds the force during the slide on the friction wall more closely than the
//! cascade and settles after it, its implicit contact knot keeps the friction within its
//! Coulomb bound,
//! the receding horizon's targets follow the knots' times, and bad keys are named.

use muav::optimal_control::{
    CostModel, CostTerm, Integrator, ShootingProblem, TaskQuantity, TaskResidual,
};
use muav::scenario::{
    Scenario, TimeSeries, builtin, load_scenario, plant_of, scenario_file, simulate,
    timeseries_columns,
};
use nalgebra::DVector;
use std::path::Path;
use std::sync::Arc;

#[test]
fn mpc_force_holds_f_d_within_one_percent_where_the_force_law_alone_misses_it() {
    let mut sc = builtin("mpc-force").unwrap();
    sc.t_end = 8.0; // settled from about 5 s on
    let s = simulate(&sc, None, None).unwrap().summary;
    let f_d = 2.0;
    assert!(
        (s.contact_force_final - f_d).abs() < 0.01 * f_d,
        "{}",
        s.contact_force_final
    );
    assert_eq!(s.contact_force_expected, None);
    let m = s.mpc.expect("an MPC run reports its steps");
    assert_eq!(
        m.steps, 800,
        "one step per sample instant of 100 Hz in [0, 8) s"
    );
    assert_eq!((m.iterations_mean, m.iterations_max), (1.0, 1));
    assert!(m.hit_limit_fraction > 0.9 && m.hit_limit_fraction <= 1.0);
    assert!(0.0 < m.step_time_median_s && m.step_time_median_s <= m.step_time_max_s);
    // the cascade on the same wall, tip reference and F_d settles elsewhere
    let mut cascade = sc.clone();
    cascade.system.options.mpc = None;
    cascade.system.options.rate = 0.0;
    let p = cascade
        .closed_loop(None)
        .unwrap()
        .force_law_prediction(sc.t_end)
        .unwrap();
    assert!((p.force - f_d).abs() > 0.1 * f_d, "{}", p.force);
}

/// The contact force of a run of `sc` to `t_end`: times and forces.
fn contact_force_of(sc: &Scenario, t_end: f64) -> (Vec<f64>, Vec<f64>) {
    let mut sc = sc.clone();
    sc.t_end = t_end;
    let mut ts = TimeSeries::new(timeseries_columns(&sc.closed_loop(None).unwrap()));
    simulate(&sc, None, Some(&mut ts)).unwrap();
    (ts.column("t").unwrap(), ts.column("contact_force").unwrap())
}

/// RMS of the contact-force error from `f_d` over the slide, 6 s to 8 s.
fn slide_rms_force_error(t: &[f64], f: &[f64], f_d: f64) -> f64 {
    let e: Vec<f64> = t
        .iter()
        .zip(f)
        .filter(|(t, _)| (6.0..=8.0).contains(*t))
        .map(|(_, f)| (f - f_d).powi(2))
        .collect();
    (e.iter().sum::<f64>() / e.len() as f64).sqrt()
}

/// On `arm3-slide`'s friction wall the MPC, its knots stepping the contact force implicitly
/// in the tip velocity, its model's friction smoothed to a damper over the slide's tip speeds
/// and its force target carrying the integral of F_d − f, holds F_d through the slide more
/// closely than the cascade (RMS), and from the slide's end to the end of the run stays
/// within 0.1 % of F_d.
#[test]
fn mpc_slide_holds_the_force_through_the_slide_more_closely_than_the_cascade() {
    let f_d = 1.0;
    let (t, f) = contact_force_of(&builtin("arm3-slide").unwrap(), 8.0);
    let cascade = slide_rms_force_error(&t, &f, f_d);
    let (t, f) = contact_force_of(&builtin("mpc-slide").unwrap(), 10.0);
    let mpc = slide_rms_force_error(&t, &f, f_d);
    let after = t
        .iter()
        .zip(&f)
        .filter(|(t, _)| **t >= 8.0)
        .fold(0.0f64, |m, (_, f)| m.max((f - f_d).abs()));
    println!(
        "RMS force error over the slide: cascade {cascade:.4e} N, MPC {mpc:.4e} N; after it the MPC within {after:.3e} N"
    );
    assert!(mpc < 3e-4 * f_d, "MPC {mpc}");
    assert!(mpc < cascade, "MPC {mpc}, cascade {cascade}");
    assert!(after < 1e-3 * f_d, "{after}");
}

/// Below the friction's regularisation speed v_eps the sticking tip feels a damper of
/// μ f / v_eps, and the semi-implicit Euler knot step of the MPC's model multiplies that mode
/// by 1 − dt μ f / (m v_eps): at the contact that `arm3-slide`'s cascade holds, the 10-ms
/// step's most negative multiplier lies far beyond −1 with the wall's v_eps = 0.01 m/s, and
/// its distance from 1 falls as 1 / v_eps. The step with the contact force linearly implicit
/// in the tip velocity keeps that multiplier within (−1, 1] at the wall's own v_eps.
#[test]
fn the_sticking_arms_knot_step_multiplier_grows_as_one_over_the_friction_regularisation() {
    let mut sc = builtin("arm3-slide").unwrap();
    sc.t_end = 5.0; // holding F_d before the slide
    let run = simulate(&sc, None, None).unwrap();
    let most_negative_by = |v_eps: f64, integrator: Integrator| -> f64 {
        let mut s = sc.clone();
        let w = s.system.wall.unwrap();
        s.system.wall = Some(w.with_friction(w.friction(), v_eps).unwrap());
        let plant = plant_of(&s).unwrap();
        let x = run.final_state[..plant.n_state()].to_vec();
        let u = plant.hover_controls().unwrap();
        let costs = CostModel::new(vec![CostTerm::new(
            muav::optimal_control::StateResidual::new(&plant, x.clone()).unwrap(),
            1.0,
        )])
        .unwrap();
        let problem = ShootingProblem::new(plant, x.clone(), 1, 0.01, integrator, costs).unwrap();
        let model = &problem.running()[0];
        let mut data = model.create_data();
        model.calc_diff(&mut data, &x, &u).unwrap();
        let eig = data.fx().into_owned().complex_eigenvalues();
        let re = eig
            .iter()
            .filter(|e| e.im.abs() < 1e-9)
            .fold(f64::INFINITY, |m, e| m.min(e.re));
        let largest = eig.iter().fold(0.0f64, |m, e| m.max(e.norm()));
        println!(
            "{integrator:?}, v_eps = {v_eps} m/s: most negative real multiplier {re:.4}, largest |mu| {largest:.5}"
        );
        re
    };
    implicit_knot_matches_fine_steps_past_sticking(&sc, &run.final_state);
    let most_negative = |v_eps: f64| most_negative_by(v_eps, Integrator::Euler);
    let implicit = most_negative_by(
        muav::environment::DEFAULT_FRICTION_VELOCITY,
        Integrator::EulerImplicitContact,
    );
    assert!(implicit > -1.0 && implicit <= 1.0, "{implicit}");
    let wall = most_negative(muav::environment::DEFAULT_FRICTION_VELOCITY);
    assert!(wall < -20.0, "{wall}");
    let v_eps = muav::scenario::MPC_SLIDE_FRICTION_VELOCITY;
    let regularised = most_negative(v_eps);
    let ratio = (1.0 - wall) / (1.0 - regularised);
    let expected = v_eps / muav::environment::DEFAULT_FRICTION_VELOCITY;
    assert!((ratio / expected - 1.0).abs() < 0.035, "{ratio}");
}

/// A 10-ms implicit-contact knot from the sticking contact of `x`, its joint torques raised
/// until the tip slips, ends where a thousand 10-µs explicit steps do: the implicit friction
/// stays within its Coulomb bound μ f (linearised, as a damper μ f / v_eps, it would hold the
/// tip several times past it and the MPC predicting with it lost the loop soon after contact).
fn implicit_knot_matches_fine_steps_past_sticking(sc: &Scenario, x: &[f64]) {
    use muav::dynamics::{ControlledDynamics, TaskSpace};
    let plant = plant_of(sc).unwrap();
    let x = x[..plant.n_state()].to_vec();
    let mut u = plant.hover_controls().unwrap();
    let nu = u.len();
    u[nu - 2] += 0.3; // shoulder torque (N m), far past what friction holds
    let tip_velocity = |problem: &ShootingProblem<muav::plant::Plant>, knots: usize| {
        let us = vec![DVector::from_vec(u.clone()); knots];
        let xs = problem.rollout(&us).unwrap();
        let mut ws = plant.workspace::<f64>();
        plant
            .task_point(xs[knots].as_slice(), &mut ws)
            .unwrap()
            .tip_velocity
    };
    let costs = || {
        CostModel::new(vec![CostTerm::new(
            muav::optimal_control::StateResidual::new(&plant, x.clone()).unwrap(),
            1.0,
        )])
        .unwrap()
    };
    let knot = ShootingProblem::new(
        plant.clone(),
        x.clone(),
        1,
        0.01,
        Integrator::EulerImplicitContact,
        costs(),
    )
    .unwrap();
    let fine = ShootingProblem::new(
        plant.clone(),
        x.clone(),
        1000,
        1e-5,
        Integrator::Euler,
        costs(),
    )
    .unwrap();
    let (v_knot, v_fine) = (tip_velocity(&knot, 1), tip_velocity(&fine, 1000));
    println!("tip velocity after 10 ms: implicit knot {v_knot:?}, fine steps {v_fine:?}");
    assert!(v_fine.norm() > 0.05, "the tip slips: {}", v_fine.norm());
    assert!(
        (v_knot - v_fine).norm() < 0.1 * v_fine.norm(),
        "{v_knot:?} against {v_fine:?}"
    );
}

/// A tip target that moves with time is read at each knot's time, and moving the knots
/// (as the controller does at each sample instant) moves the targets with them.
#[test]
fn a_moving_target_is_read_at_each_knot_time() {
    let sc = builtin("mpc-force").unwrap();
    let plant = plant_of(&sc).unwrap();
    let x0 = sc.initial_plant_state();
    let target = Arc::new(|t: f64, out: &mut [f64]| {
        out.copy_from_slice(&[t, 2.0 * t, -t]);
    });
    let residual = TaskResidual::moving(TaskQuantity::TipPosition, target);
    let costs = CostModel::new(vec![CostTerm::new(residual, 1.0).terminal(1.0)]).unwrap();
    let (n, dt) = (4, 0.01);
    let mut problem =
        ShootingProblem::new(plant.clone(), x0.clone(), n, dt, Integrator::Euler, costs).unwrap();
    let xs = vec![DVector::from_vec(x0.clone()); n + 1];
    let us = vec![DVector::from_vec(plant.hover_controls().unwrap()); n];
    let mut data = problem.create_data();
    problem.calc(&mut data, &xs, &us).unwrap();
    let r0: Vec<f64> = data.running[2].residual().to_vec();
    problem.set_start_time(5.0);
    problem.calc(&mut data, &xs, &us).unwrap();
    let r5 = data.running[2].residual();
    // the same tip, the target read 5 s later
    for (k, moved) in [5.0, 10.0, -5.0].into_iter().enumerate() {
        assert!((r0[k] - r5[k] - moved).abs() < 1e-12, "{k}: {r0:?} {r5:?}");
    }
    let terminal = data.terminal.residual();
    assert!((r5[0] - terminal[0] - (n - 2) as f64 * dt).abs() < 1e-12);
}

#[test]
fn mpc_keys_are_checked_naming_the_key() {
    let text = scenario_file(&builtin("mpc-force").unwrap());
    let path = Path::new("mpc.toml");
    assert!(load_scenario(&text, path).is_ok());
    let cases = [
        ("knots = 30 ", "knots = 0 ", "controller.mpc.knots"),
        (
            "iterations = 1 ",
            "iterations = 0 ",
            "controller.mpc.iterations",
        ),
        ("kind = \"mpc\"", "kind = \"pid\"", "controller.kind"),
        ("kind = \"mpc\"", "kind = \"cascade\"", "controller.mpc"),
        (
            "integrator = \"euler\"",
            "integrator = \"rk2\"",
            "controller.mpc.integrator",
        ),
        ("rate = 100.0 ", "rate = 50.0 ", "controller.mpc.rate"),
        (
            "knots = 30 ",
            "force_integral = -1.0\nknots = 30 ",
            "controller.mpc.force_integral",
        ),
        (
            "{ kind = \"control\", weight = 0.01 }",
            "{ kind = \"control\", weight = 0.01, weights = [1.0] }",
            "controller.mpc.costs.1.weights",
        ),
    ];
    for (from, to, key) in cases {
        assert!(text.contains(from), "{from}");
        let bad = text.replacen(from, to, 1);
        let e = load_scenario(&bad, path).unwrap_err().to_string();
        assert!(e.contains(key), "{to}: {e}");
    }
}
