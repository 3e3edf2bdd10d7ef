//! The physics checks of the scenarios: steady states that follow from the equations, not from
//! tuning, on the paper's scenarios.

use muav::closed_loop::ImpedanceMode;
use muav::control::impedance::steady_contact_force;
use muav::control::{Pid, Signal};
use muav::error::Error;
use muav::scenario::{Summary, TimeSeries, builtin, simulate};

fn run(name: &str, edit: impl FnOnce(&mut muav::scenario::Scenario)) -> (Summary, TimeSeries) {
    let mut sc = builtin(name).unwrap();
    edit(&mut sc);
    let mut ts = TimeSeries::new(muav::scenario::timeseries_columns(
        &sc.closed_loop(None).unwrap(),
    ));
    let r = simulate(&sc, None, Some(&mut ts)).unwrap();
    (r.summary, ts)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn steady_pitch(f: f64) -> f64 {
    (f / (0.981 * 9.8)).atan()
}

#[test]
fn trajectory_tracking_settles_at_the_impedance_law_force_and_leans_against_the_wall() {
    let (s, _) = run("trajectory-tracking", |_| {});
    let g = muav::control::Gains::default().impedance;
    let f = steady_contact_force(&g, 100.0, 0.1 - 0.09, 0.0);
    assert!((f - 0.862).abs() < 5e-4);
    assert!(
        rel(s.contact_force_final, f) < 0.01,
        "{} vs {f}",
        s.contact_force_final
    );
    assert!(rel(s.pitch_final.tan(), s.contact_force_final / (0.981 * 9.8)) < 0.02);
    let onset = s.contact_onset_s.unwrap();
    assert!((0.3..0.5).contains(&onset), "onset {onset}");
    assert!(s.position_error_final < 0.01);
    // contact-wrench feed-forward keeps the vehicle near its reference and the joint in reach
    assert!(s.max_position_error < 0.03, "{}", s.max_position_error);
    assert!(s.max_joint_angle < 0.7, "{}", s.max_joint_angle);
}

#[test]
fn force_tracking_reaches_the_desired_force_only_because_the_paper_numbers_match() {
    let (s, _) = run("force-tracking", |_| {});
    assert!(
        rel(s.contact_force_final, 1.0) < 0.01,
        "{}",
        s.contact_force_final
    );
    // the pitch cannot return to zero: the vehicle must lean to hold the wall's push
    assert!(rel(s.pitch_final, steady_pitch(s.contact_force_final)) < 0.02);
    assert!(s.pitch_final > 0.09);
    // another F_d is not tracked by the paper's law: 0.5 N gives 0.931 N
    let (s, _) = run("force-tracking", |sc| {
        sc.system.options.impedance = ImpedanceMode::Force { f_d: 0.5 }
    });
    assert!(
        rel(s.contact_force_final, 0.931_034_482_758_620_7) < 0.01,
        "{}",
        s.contact_force_final
    );
}

#[test]
fn plain_paper_controller_without_contact_feedforward_settles_to_the_same_force() {
    let (s, _) = run("trajectory-tracking", |sc| {
        sc.system.options.contact_feedforward = false
    });
    assert!(
        rel(s.contact_force_final, 0.862_068_965_517_241_3) < 0.01,
        "{}",
        s.contact_force_final
    );
    assert!(rel(s.pitch_final, steady_pitch(s.contact_force_final)) < 0.02);
    // without it the wall shoves the vehicle back and the joint swings far
    assert!(s.max_position_error > 0.05);
}

#[test]
fn coupling_compensation_halves_the_pitch_rms() {
    let (off, _) = run("coupling", |sc| {
        sc.system.options.coupling_compensation = false
    });
    let (on, _) = run("coupling", |sc| {
        sc.system.options.coupling_compensation = true
    });
    assert!(
        on.pitch_rms <= 0.5 * off.pitch_rms,
        "{} vs {}",
        on.pitch_rms,
        off.pitch_rms
    );
}

#[test]
fn hover_hold_is_an_equilibrium() {
    let (s, _) = run("lyapunov-hold", |_| {});
    assert!(s.max_position_error < 1e-8 && s.max_abs_pitch < 1e-12);
}

#[test]
fn saturating_climb_stays_bounded_and_settles() {
    let (s, ts) = run("trajectory-tracking", |sc| {
        sc.system.references.position[2] = Signal::constant(6.0)
    });
    assert!(s.saturated);
    assert!(s.position_error_final < 0.01);
    let w1 = ts.column("w_1").unwrap();
    assert!(w1.iter().all(|w| (0.0..=1000.0).contains(w)));
    assert!(w1.contains(&1000.0), "some rotor at its limit");
}

#[test]
fn absurd_gains_diverge_with_time_and_state_and_keep_the_samples() {
    let mut sc = builtin("trajectory-tracking").unwrap();
    sc.system.gains.attitude = [Pid::new(5.0, 0.0, 0.0); 3];
    sc.system.gains.position_xy = Pid::new(100.0, 10.0, 1.0);
    let mut ts = TimeSeries::new(vec![]);
    let e = simulate(&sc, None, Some(&mut ts)).unwrap_err();
    let msg = e.to_string();
    let Error::Diverged { t, state, .. } = e else {
        panic!("expected divergence")
    };
    assert!(msg.contains("at t = ") && msg.contains("theta="), "{msg}");
    // the time and state are typed fields too: the same values the message prints
    let t = t.expect("the time of the divergence");
    assert!(
        t > 0.0 && msg.contains(&format!("t = {t:.6} s")),
        "{t} {msg}"
    );
    let names: Vec<&str> = state.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names[..3], ["phi", "theta", "psi"]);
    let theta = state[1].1;
    assert!(msg.contains(&format!("theta={theta:.6e}")), "{theta} {msg}");
    assert!(!ts.data.is_empty());
    assert!(ts.data.iter().all(|v| v.is_finite()));
}

#[test]
fn samples_are_at_the_output_rate_with_the_spec_columns() {
    let sc = builtin("trajectory-tracking").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let cols = muav::scenario::timeseries_columns(&sys);
    for c in [
        "t",
        "phi",
        "theta",
        "psi",
        "x",
        "y",
        "z",
        "a",
        "p",
        "q",
        "r",
        "u",
        "v",
        "w",
        "b",
        "x_ref",
        "y_ref",
        "z_ref",
        "phi_ref",
        "theta_ref",
        "psi_ref",
        "U1",
        "U2",
        "U3",
        "U4",
        "thrust_1",
        "thrust_4",
        "w_1",
        "w_2",
        "w_3",
        "w_4",
        "a_ref",
        "tip_x_ref",
        "tip_x_des",
        "tip_x",
        "contact_force",
        "joint_torque",
    ] {
        assert!(cols.iter().any(|x| x == c), "missing column {c}");
    }
    let (_, ts) = run("trajectory-tracking", |sc| sc.t_end = 1.0);
    let t = ts.column("t").unwrap();
    assert_eq!(t.len(), 1001);
    for (k, tk) in t.iter().enumerate() {
        assert_eq!(*tk, k as f64 * 1e-3);
    }
    // the tip starts at the vehicle
    let tip = ts.column("tip_x").unwrap();
    assert!(tip[0].abs() < 1e-12);
    // U1 at the start is the hover thrust (m1 + m2) g, produced by the rotors
    assert!((ts.column("U1").unwrap()[0] - 0.981 * 9.8).abs() < 1e-9);
}

/// The desired tip is the reference moved along the wall's inward normal by the impedance
/// correction c: settled, `K_d c = −f` (trajectory tracking), so `x_d = x_r − f / K_d` along
/// x (the wall faces −x); on a tilted wall the correction moves it along the wall's normal.
#[test]
fn the_desired_tip_is_the_reference_moved_by_the_settled_correction() {
    let sc = builtin("trajectory-tracking").unwrap();
    let k_d = sc.system.gains.impedance.k_d;
    let (s, ts) = run("trajectory-tracking", |_| {});
    let col = |name: &str| ts.column(name).unwrap();
    let (x_r, x_d) = (col("tip_x_ref"), col("tip_x_des"));
    let f = s.contact_force_final;
    assert!(f > 0.5, "in contact: {f}");
    let end = x_d.len() - 1;
    let want = x_r[end] - f / k_d;
    assert!((x_d[end] - want).abs() < 1e-6, "{} vs {want}", x_d[end]);
    // on arm3-slide's tilted wall the correction moves the desired tip along −n: one c for
    // every axis, and none along z (n_z = 0)
    let sc = builtin("arm3-slide").unwrap();
    let n = sc.system.wall.as_ref().unwrap().normal();
    assert!(n[0] != 0.0 && n[1] != 0.0 && n[2] == 0.0);
    let (_, ts) = run("arm3-slide", |_| {});
    let col = |name: &str| ts.column(name).unwrap();
    let (x_r, x_d, y_r, y_d) = (
        col("tip_x_ref"),
        col("tip_x_des"),
        col("tip_y_ref"),
        col("tip_y_des"),
    );
    assert_eq!(col("tip_z_ref"), col("tip_z_des"));
    let mut largest: f64 = 0.0;
    for k in 0..x_r.len() {
        let (cx, cy) = ((x_r[k] - x_d[k]) / n[0], (y_r[k] - y_d[k]) / n[1]);
        assert!((cx - cy).abs() < 1e-12, "row {k}: {cx} vs {cy}");
        largest = largest.max(cx.abs());
    }
    assert!(largest > 1e-3, "the correction acts: {largest}");
}

/// A tip that starts in contact has its contact onset at the start, not `null`.
#[test]
fn a_tip_that_starts_in_contact_has_its_onset_at_zero() {
    let (s, _) = run("trajectory-tracking", |sc| {
        // the tip starts at the vehicle's x: the wall 1 mm behind it
        let x0 = sc.initial.position[0];
        sc.system.wall = Some(muav::environment::Wall::paper(x0 - 0.001).unwrap());
        sc.t_end = 0.2;
    });
    assert_eq!(s.contact_onset_s, Some(0.0));
    let (s, _) = run("trajectory-tracking", |sc| sc.t_end = 0.2);
    assert_eq!(s.contact_onset_s, None, "no contact within 0.2 s");
}

/// `pitch_expected` balances the weight against the whole contact force (friction and a
/// tilted normal included): on arm3-slide and the pipe it is the settled pitch, on the paper's wall it
/// is `atan(f / (m g))`.
#[test]
fn the_expected_pitch_is_the_static_balance_with_the_contact_force() {
    let (s, _) = run("arm3-slide", |_| {});
    let expected = s.pitch_expected.unwrap();
    assert!(
        (expected - s.pitch_final).abs() < 0.01 * s.pitch_final.abs(),
        "{expected} vs {}",
        s.pitch_final
    );
    // on the pipe, whose normal turned 60° during the slide
    let (s, _) = run("pipe-slide", |_| {});
    let expected = s.pitch_expected.unwrap();
    assert!(
        (expected - s.pitch_final).abs() < 0.01 * s.pitch_final.abs(),
        "pipe: {expected} vs {}",
        s.pitch_final
    );
    let (s, _) = run("trajectory-tracking", |_| {});
    assert_eq!(
        s.pitch_expected,
        Some(steady_pitch(s.contact_force_final)),
        "the paper's wall"
    );
}

/// `max_joint_angle` is the largest |q| of every revolute joint, not of the first only: on
/// arm3-slide it is the sampled columns' largest (to 0.1 %: it is taken at other instants).
#[test]
fn the_largest_joint_angle_covers_every_joint() {
    let (s, ts) = run("arm3-slide", |_| {});
    let largest = |name: &str| {
        ts.column(name)
            .unwrap()
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let per_joint = ["q_yaw", "q_shoulder", "q_elbow"].map(largest);
    let sampled = per_joint.iter().copied().fold(0.0, f64::max);
    assert!(
        per_joint[0] < sampled,
        "another joint swings further: {per_joint:?}"
    );
    assert!(
        (s.max_joint_angle - sampled).abs() < 1e-3 * sampled,
        "{} vs {sampled}",
        s.max_joint_angle
    );
}

#[test]
fn other_rotor_layouts_and_motor_lag_reach_the_same_steady_contact() {
    use muav::vehicle::{PAPER_K_Q, PAPER_K_T, RotorSet};
    let expected = 0.862_068_965_517_241_3;
    for rotors in [
        RotorSet::hexa(0.225, PAPER_K_T, PAPER_K_Q, 1000.0).unwrap(),
        RotorSet::quad_x(0.225, PAPER_K_T, PAPER_K_Q, 1000.0).unwrap(),
        RotorSet::paper_default()
            .with_motor_lag(Some(0.02))
            .unwrap(),
    ] {
        let lag = rotors.motor_time_constant().is_some();
        let (s, ts) = run("trajectory-tracking", |sc| {
            sc.system.rotors = rotors.clone()
        });
        assert!(
            rel(s.contact_force_final, expected) < 0.01,
            "{}",
            s.contact_force_final
        );
        assert!(rel(s.pitch_final, steady_pitch(s.contact_force_final)) < 0.02);
        if lag {
            // rotor speeds are states: they start at hover and stay continuous
            let w = ts.column("w_1").unwrap();
            assert!((w[0] - 471.918).abs() < 0.01, "{}", w[0]);
        }
    }
}

#[test]
fn a_tip_that_starts_inside_the_wall_is_warned_of_with_its_depth() {
    for name in muav::scenario::builtin_names() {
        let sc = builtin(name).unwrap();
        assert_eq!(sc.initial_contact_warning().unwrap(), None, "{name}");
    }
    let mut sc = builtin("trajectory-tracking").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let mut ws = muav::plant::PlantWorkspace::new(sys.plant());
    // the paper's wall faces −x: its depth is the tip's x beyond the wall's
    let depth = sys
        .plant()
        .contact_depth(&sc.initial_plant_state(), &mut ws);
    let tip_x = 1.09 + depth;
    sc.system.wall = Some(muav::environment::Wall::paper(tip_x - 0.003).unwrap());
    let w = sc.initial_contact_warning().unwrap().unwrap();
    assert!(w.contains("3.0 mm inside the wall"), "{w}");
}
