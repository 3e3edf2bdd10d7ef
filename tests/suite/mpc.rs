//! MPC as a controller (`controller.kind = "mpc"`): the built-in `mpc-force` settles at F_d
//! where the paper's force law alone does not, its summary counts the control steps, the
//! receding horizon's targets follow the knots' times, and bad keys are named.

use muav::optimal_control::{
    CostModel, CostTerm, Integrator, ShootingProblem, TaskQuantity, TaskResidual,
};
use muav::scenario::{builtin, load_scenario, plant_of, scenario_file, simulate};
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
    cascade.options.mpc = None;
    cascade.options.rate = 0.0;
    let p = cascade
        .closed_loop(None)
        .unwrap()
        .force_law_prediction(sc.t_end)
        .unwrap();
    assert!((p.force - f_d).abs() > 0.1 * f_d, "{}", p.force);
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
