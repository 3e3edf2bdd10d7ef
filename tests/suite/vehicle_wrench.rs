//! Fully actuated vehicles: the 6-row allocation against the rotor geometry and the plant's
//! rotor wrench, the wrench allocation within the thrust bounds, the wrench controller pushing
//! a wall level (`hexa-push`), and its refusal of an underactuated layout.

use crate::cli::{muav, tmp};
use muav::closed_loop::VehicleControl;
use muav::plant::{PlantWorkspace, RotorInput};
use muav::scenario::{TimeSeries, builtin, simulate};
use muav::vehicle::{DEFAULT_W_MAX, PAPER_ARM_LENGTH, PAPER_K_Q, PAPER_K_T, RotorSet};
use nalgebra::{DVector, Vector3};

fn tilted() -> RotorSet {
    RotorSet::hexa_tilted(
        PAPER_ARM_LENGTH,
        30f64.to_radians(),
        PAPER_K_T,
        PAPER_K_Q,
        DEFAULT_W_MAX,
    )
    .unwrap()
}

/// Column i of the 6-row allocation is the wrench of a unit thrust of rotor i from its
/// geometry, `[a_i; r_i × a_i + s_i (k_Q/k_T) a_i]`; the plant's right-hand side applies
/// exactly `A F` for thrusts F; the tilted hexarotor has rank 6, upright layouts rank 4.
#[test]
fn full_allocation_is_the_rotor_geometry_and_the_plants_rotor_wrench() {
    let r = tilted();
    let a = r.full_allocation_matrix();
    let kappa = PAPER_K_Q / PAPER_K_T;
    let (st, ct) = 30f64.to_radians().sin_cos();
    for (i, rotor) in r.rotors().iter().enumerate() {
        let p = Vector3::from(rotor.position);
        let ax = Vector3::from(rotor.axis);
        let tau = p.cross(&ax) + ax * (rotor.spin.reaction_sign() * kappa);
        for k in 0..3 {
            assert!((a[(k, i)] - ax[k]).abs() < 1e-15, "rotor {i}");
            assert!((a[(3 + k, i)] - tau[k]).abs() < 1e-15, "rotor {i}");
        }
        // tilted by 30° about its own arm: perpendicular to the arm, 30° from body z
        assert!((ax.z - ct).abs() < 1e-15 && p.dot(&ax).abs() < 1e-15);
        // alternating: the tangential component changes sign from rotor to rotor
        let tangential = Vector3::new(-p.y, p.x, 0.0).normalize().dot(&ax);
        let sign = if i % 2 == 0 { -1.0 } else { 1.0 };
        assert!(
            (tangential - sign * st).abs() < 1e-15,
            "rotor {i}: {tangential}"
        );
    }
    assert!(r.fully_actuated());
    assert_eq!(r.full_allocation_rank(), 6);
    let hexa = RotorSet::hexa(PAPER_ARM_LENGTH, PAPER_K_T, PAPER_K_Q, DEFAULT_W_MAX).unwrap();
    for upright in [RotorSet::paper_default(), hexa] {
        assert!(!upright.fully_actuated());
        assert_eq!(upright.full_allocation_rank(), 4);
    }

    let sc = builtin("hexa-push").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let plant = sys.plant();
    let x = sc.initial_plant_state();
    let mut ws = PlantWorkspace::new(plant);
    let obs = plant.observe(&x, &mut ws).unwrap();
    let f = [1.0, 2.5, 0.3, 4.0, 0.0, 7.5];
    let mut dx = vec![0.0; x.len()];
    let (force, torque) = plant
        .derivative(
            &x,
            &[],
            &obs,
            RotorInput::Thrusts(&f),
            &[0.0],
            &mut ws,
            &mut dx,
            &mut [],
        )
        .unwrap();
    let want = &a * DVector::from_row_slice(&f);
    for k in 0..3 {
        assert!((force[k] - want[k]).abs() < 1e-14, "{force} {want}");
        assert!((torque[k] - want[3 + k]).abs() < 1e-14, "{torque} {want}");
    }
}

/// A feasible commanded wrench is produced exactly, with the least-norm thrusts `A⁺ w`; one
/// beyond the bounds gets thrusts within them and a smaller weighted error than clamping
/// `A⁺ w` would leave.
#[test]
fn wrench_allocation_reproduces_a_feasible_wrench_and_bounds_an_infeasible_one() {
    let r = tilted();
    let (force, torque): (Vector3<f64>, Vector3<f64>) =
        (Vector3::new(3.0, -1.0, 25.0), Vector3::new(0.1, -0.5, 0.05));
    let al = r.allocate_wrench(&force, &torque);
    assert!(!al.any_saturated());
    for k in 0..3 {
        assert!(
            (al.body_force[k] - force[k]).abs() < 1e-13,
            "{}",
            al.body_force
        );
        assert!(
            (al.body_torque[k] - torque[k]).abs() < 1e-14,
            "{}",
            al.body_torque
        );
    }
    assert!(al.forces().iter().all(|&f| f > 0.0 && f < r.f_max()));

    let (force, torque) = (Vector3::new(12.0, 0.0, 20.0), Vector3::new(0.0, 0.3, 0.0));
    let al = r.allocate_wrench(&force, &torque);
    assert!(al.any_saturated());
    let f_max = r.f_max();
    assert!(al.forces().iter().all(|&f| (0.0..=f_max).contains(&f)));
    let a = r.full_allocation_matrix();
    let w = DVector::from_row_slice(&[force.x, force.y, force.z, torque.x, torque.y, torque.z]);
    let l2 = PAPER_ARM_LENGTH * PAPER_ARM_LENGTH;
    let error = |f: &DVector<f64>| {
        let e = &a * f - &w;
        (0..6)
            .map(|k| e[k] * e[k] * if k < 3 { 1.0 } else { 1.0 / l2 })
            .sum::<f64>()
    };
    let clamped = (a.clone().pseudo_inverse(1e-12).unwrap() * &w).map(|f| f.clamp(0.0, f_max));
    let bounded = DVector::from_row_slice(al.forces());
    assert!(
        error(&bounded) < error(&clamped),
        "{} vs {}",
        error(&bounded),
        error(&clamped)
    );
}

/// `hexa-push`: the wrench controller pushes the wall with F_d = 5 N and stays level (roll
/// and pitch within 0.01 rad over the last 5 s) without saturating a rotor.
#[test]
fn hexa_push_reaches_five_newtons_level() {
    let sc = builtin("hexa-push").unwrap();
    assert_eq!(sc.system.options.vehicle, VehicleControl::Wrench);
    let mut ts = TimeSeries::new(muav::scenario::timeseries_columns(
        &sc.closed_loop(None).unwrap(),
    ));
    let s = simulate(&sc, None, Some(&mut ts)).unwrap().summary;
    assert!(
        (s.contact_force_final - 5.0).abs() < 0.01 * 5.0,
        "{}",
        s.contact_force_final
    );
    assert!(!s.saturated);
    let t = ts.column("t").unwrap();
    for angle in ["phi", "theta"] {
        let v = ts.column(angle).unwrap();
        let worst = (t.iter().zip(&v))
            .filter(|(t, _)| **t >= 15.0)
            .fold(0.0f64, |m, (_, a)| m.max(a.abs()));
        assert!(worst <= 0.01, "{angle}: {worst}");
    }
    // one thrust column per rotor, six of them
    assert!(ts.column("thrust_6").is_ok() && ts.column("w_6").is_ok());
    assert!(ts.column("thrust_7").is_err());
}

/// `controller.vehicle = "wrench"` on the paper's quadrotor is one input line naming the key,
/// from the library and from the command line (exit code 2).
#[test]
fn wrench_controller_on_a_quadrotor_is_one_line_naming_the_field() {
    let mut sc = builtin("force-tracking").unwrap();
    sc.system.options.vehicle = VehicleControl::Wrench;
    let e = sc.closed_loop(None).unwrap_err().to_string();
    assert!(e.starts_with("controller.vehicle"), "{e}");
    assert!(e.contains("rank 4") && !e.contains('\n'), "{e}");

    let d = tmp("wrench-quad");
    let o = muav(&["config", "default", "--scenario", "force-tracking"]);
    let text = String::from_utf8(o.stdout).unwrap().replacen(
        "[controller]\n",
        "[controller]\nvehicle = \"wrench\"\n",
        1,
    );
    let f = d.join("quad.toml");
    std::fs::write(&f, text).unwrap();
    let out = d.join("out");
    let o = muav(&[
        "simulate",
        "--config",
        f.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("controller.vehicle"), "{err}");
}

/// The wrench controller's closed loop differentiates exactly: in wall contact at t = 1 s
/// (every thrust within its bounds) its dual-number Jacobian equals central differences.
#[test]
fn wrench_closed_loop_jacobian_in_contact_matches_finite_differences() {
    use muav::lyapunov::{AdSystem, jacobian_discrepancy};
    let mut sc = builtin("hexa-push").unwrap();
    sc.t_end = 1.0;
    let run = simulate(&sc, None, None).unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x = run.final_state;
    let mut ws = muav::closed_loop::ClosedLoopWorkspace::<f64>::new(&sys);
    let mut f = vec![0.0; x.len()];
    sys.rhs(1.0, &x, &mut f, &mut ws).unwrap();
    assert!(ws.signals.contact_force > 1.0 && !ws.signals.saturated);
    let mut ad = AdSystem::new(sys);
    let d = jacobian_discrepancy(&mut ad, 1.0, &x).unwrap();
    assert!(d < 1e-6, "discrepancy {d}");
}
