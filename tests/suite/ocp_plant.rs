//! The plant as the dynamics of a shooting problem: the discretised plant's and every cost
//! term's derivatives (tip, vehicle, contact force on a wall with friction) against central
//! differences, and a tip reach planned over the paper's vehicle converging to its target.

use crate::common::Rng;
use crate::optimal_control::check_model;
use muav::optimal_control::*;
use muav::plant::Plant;
use muav::scenario::builtin;

/// A `[optimal_control]` section of every cost kind, parsed as a scenario file's.
fn all_costs(integrator: &str, n_state: usize) -> OptimalControlSpec {
    let weights: Vec<String> = (0..n_state)
        .map(|i| format!("{}", 0.5 + 0.1 * i as f64))
        .collect();
    let text = format!(
        r#"
knots = 4
dt = 0.02
integrator = "{integrator}"
costs = [
  {{ kind = "state", weight = 0.3, weights = [{}], terminal_weight = 2.0 }},
  {{ kind = "control", weight = 0.01 }},
  {{ kind = "control", weight = 0.02, reference = "zero" }},
  {{ kind = "acceleration", weight = 0.05 }},
  {{ kind = "tip_position", target = [1.2, 1.1, 0.9], weight = 3.0, terminal_weight = 40.0 }},
  {{ kind = "tip_velocity", weight = 0.7, weights = [1.0, 2.0, 3.0] }},
  {{ kind = "vehicle_position", weight = 1.5 }},
  {{ kind = "contact_force", target = 1.0, weight = 4.0, terminal_weight = 9.0 }},
]
"#,
        weights.join(", ")
    );
    toml::from_str(&text).unwrap()
}

/// The arm3-slide plant (three joints, a tilted wall with friction) at a state sliding on the
/// wall, perturbed at random, with a control near hover.
fn sliding_point(plant: &Plant, x_touch: &[f64], rng: &mut Rng) -> (Vec<f64>, Vec<f64>) {
    let mut x = x_touch.to_vec();
    for v in x.iter_mut() {
        *v += rng.range(-1e-3, 1e-3);
    }
    let mut u = plant.hover_controls().unwrap();
    for v in u.iter_mut() {
        *v += rng.range(-0.3, 0.3);
    }
    (x, u)
}

#[test]
fn plant_step_and_task_cost_derivatives_equal_central_differences() {
    let sc = builtin("arm3-slide").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let plant = sys.plant().clone();
    // in contact and sliding (as the plant test's state): friction and damping both act
    let mut x_touch = sc.initial_plant_state();
    x_touch[6..9].copy_from_slice(sys.posture());
    x_touch[1] = 0.04;
    x_touch[9 + 3] = 0.02;
    x_touch[9 + 4] = -0.05;
    // 5 mm deeper (the vehicle closer to the wall along its normal, mostly +x)
    x_touch[3] += 0.005;
    let mut rng = Rng(0x0c9_11a7);
    for integrator in ["euler", "euler_se3", "euler_implicit_contact", "rk4"] {
        let spec = all_costs(integrator, plant.n_state());
        let problem = spec.problem(&plant, &x_touch).unwrap();
        for _ in 0..3 {
            let (x, u) = sliding_point(&plant, &x_touch, &mut rng);
            let mut ws = plant.workspace::<f64>();
            assert!(plant.task_point(&x, &mut ws).unwrap().normal_force > 0.1);
            let e = check_model(&problem.running()[0], &x, &u);
            assert!(e < 1e-6, "{integrator} running: {e:e}");
            let e = check_model(problem.terminal(), &x, &[]);
            assert!(e < 1e-6, "{integrator} terminal: {e:e}");
        }
    }
}

#[test]
fn a_tip_reach_over_the_paper_vehicle_converges_to_its_target() {
    let sc = builtin("lyapunov-hold").unwrap();
    let plant = sc.closed_loop(None).unwrap().plant().clone();
    let x0 = sc.initial_plant_state();
    let mut ws = plant.workspace::<f64>();
    let tip0 = plant.task_point(&x0, &mut ws).unwrap().tip;
    let target = [tip0[0] + 0.1, tip0[1], tip0[2] + 0.05];
    let spec: OptimalControlSpec = toml::from_str(&format!(
        r#"
knots = 20
dt = 0.05
costs = [
  {{ kind = "state", weight = 1e-2 }},
  {{ kind = "control", weight = 1e-3 }},
  {{ kind = "tip_position", target = [{}, {}, {}], terminal_weight = 1e4 }},
  {{ kind = "tip_velocity", terminal_weight = 10.0 }},
]
"#,
        target[0], target[1], target[2]
    ))
    .unwrap();
    let mut solver = spec.solver(&plant, &x0).unwrap();
    let report = solver.solve().unwrap();
    assert_eq!(report.stop_reason, StopReason::Converged, "{report:?}");
    let x_final = solver.xs().last().unwrap();
    let tip = plant.task_point(x_final.as_slice(), &mut ws).unwrap().tip;
    let err = (0..3)
        .map(|k| (tip[k] - target[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(err < 1e-3, "tip error {err} m");
    // the thrusts stay within their bounds at every knot
    let (lo, hi) = plant.control_bounds();
    for u in solver.us() {
        for i in 0..u.len() {
            assert!(u[i] >= lo[i] && u[i] <= hi[i]);
        }
    }
}

#[test]
fn lie_group_step_derivatives_at_large_rates_equal_central_differences() {
    // the closed forms of the SE(3) exponential and logarithm (not their series) at a tumbling
    // state: 2 rad/s body rates over 20 ms, tilted, out of contact
    let sc = builtin("arm3-slide").unwrap();
    let plant = sc.closed_loop(None).unwrap().plant().clone();
    let mut x = sc.initial_plant_state();
    x[3] -= 0.3;
    x[..3].copy_from_slice(&[0.3, -0.4, 2.9]);
    x[9..15].copy_from_slice(&[1.5, -2.0, 1.0, 0.8, -0.6, 0.4]);
    let spec = all_costs("euler_se3", plant.n_state());
    let problem = spec.problem(&plant, &x).unwrap();
    let mut rng = Rng(0x0005_e31e);
    for _ in 0..3 {
        let (x, u) = sliding_point(&plant, &x, &mut rng);
        let e = check_model(&problem.running()[0], &x, &u);
        assert!(e < 1e-6, "euler_se3 running: {e:e}");
        let e = check_model(problem.terminal(), &x, &[]);
        assert!(e < 1e-6, "euler_se3 terminal: {e:e}");
    }
}

#[test]
fn se3_step_of_a_constant_twist_is_the_circular_arc_and_the_log_inverts_it() {
    use muav::spatial::{Mat3, Vec3, euler_zyx, euler_zyx_angles, se3_exp_step, se3_log};
    // yaw rate Ω with forward speed V from the identity: a circle of radius V/Ω
    let (omega, speed, h): (f64, f64, f64) = (1.3, 0.7, 0.4);
    let (r, p) = se3_exp_step(
        &Mat3::identity(),
        &Vec3::zeros(),
        &Vec3::new(0.0, 0.0, omega * h),
        &Vec3::new(speed * h, 0.0, 0.0),
    );
    let a = omega * h;
    let arc = Vec3::new(a.sin(), 1.0 - a.cos(), 0.0) * (speed / omega);
    assert!((p - arc).amax() < 1e-15, "{p} vs {arc}");
    assert!((r - euler_zyx(0.0, 0.0, a)).amax() < 1e-15);
    // log ∘ exp = id on twists of every size (both branches of the series), Euler round trip
    let mut rng = Rng(0x0010_6e6e);
    for scale in [1e-9, 1e-3, 0.1, 1.0, 2.5] {
        let w = Vec3::from_fn(|_, _| rng.range(-1.0, 1.0)).normalize() * scale;
        let v = Vec3::from_fn(|_, _| rng.range(-1.0, 1.0));
        let (r, p) = se3_exp_step(&Mat3::identity(), &Vec3::zeros(), &w, &v);
        let (w2, v2) = se3_log(&r, &p);
        assert!(
            (w2 - w).amax() < 1e-14 && (v2 - v).amax() < 1e-13,
            "scale {scale}"
        );
        let eta = [0.4 * rng.range(-1.0, 1.0), 1.2 * rng.range(-1.0, 1.0), 3.0];
        let back = euler_zyx_angles(&euler_zyx(eta[0], eta[1], eta[2]), eta);
        assert!(
            (0..3).all(|k| (back[k] - eta[k]).abs() < 1e-14),
            "{back} vs {eta:?}"
        );
    }
}
