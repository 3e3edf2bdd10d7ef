//! Any arm, robustly: the end effector chosen from the arm's structure, force tracking that
//! says when it fails (approach, lost contact, a tip started inside a surface), and runs
//! that diagnose their own failure. Arms written here as URDF text.

use super::arm_robust::{Seg, chain_urdf, model_of};
use muav::model::{Model, UrdfOptions, load_urdf_arm};
use muav::plant::Plant;
use muav::vehicle::RotorSet;

/// The two-joint test chain of [`chain_urdf`] with its tip link renamed `name`.
fn two_joint_chain(name: &str) -> String {
    let seg = |l| Seg {
        kind: "revolute",
        axis: "0 -1 0",
        length: l,
        limit: "",
    };
    chain_urdf(&[seg(0.1), seg(0.08)]).replace("\"tip\"", &format!("\"{name}\""))
}

/// The plant of the paper's vehicle and rotors carrying `urdf`.
fn plant_of(urdf: &str) -> muav::error::Result<Plant> {
    let model = model_of(urdf);
    Plant::new(model, RotorSet::paper_default(), None)
}

/// A massless camera link fixed to the vehicle, listed before the arm, is never the tip:
/// the leaf at the end of the movable chain is.
#[test]
fn a_camera_fixed_to_the_vehicle_is_not_the_end_effector() {
    let urdf = two_joint_chain("gripper").replacen(
        "  <joint name=\"j0\"",
        "  <joint name=\"cam_mount\" type=\"fixed\"><parent link=\"vehicle\"/><child link=\"camera\"/>\
         <origin xyz=\"0.05 0 0.02\"/></joint>\n  <link name=\"camera\"/>\n  <joint name=\"j0\"",
        1,
    );
    let model = model_of(&urdf);
    let names: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(names, ["camera", "gripper"], "the camera comes first");
    let plant = Plant::new(model, RotorSet::paper_default(), None).unwrap();
    assert_eq!(plant.model().frames[plant.tip_frame()].name, "gripper");
}

/// Two movable leaves: a one-line input error naming both and the `frames` key; naming one
/// of them "tip" or keeping only it as a frame resolves it.
#[test]
fn two_arm_leaves_are_an_error_naming_both() {
    let urdf = two_joint_chain("left").replacen(
        "</robot>",
        "  <joint name=\"j9\" type=\"revolute\"><parent link=\"l0\"/><child link=\"right\"/>\
         <origin xyz=\"0 0 -0.1\"/><axis xyz=\"1 0 0\"/></joint>\n  <link name=\"right\">\
         <inertial><mass value=\"0.02\"/><inertia ixx=\"1e-5\" ixy=\"0\" ixz=\"0\" iyy=\"1e-5\" iyz=\"0\" izz=\"1e-5\"/></inertial></link>\n</robot>",
        1,
    );
    let err = plant_of(&urdf).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, muav::error::Error::Input { .. }), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
    for word in ["left", "right", "frames", "tip"] {
        assert!(msg.contains(word), "{word}: {msg}");
    }
    let options = UrdfOptions {
        frames: Some(vec!["right".into()]),
        ..UrdfOptions::default()
    };
    let arm = load_urdf_arm(&urdf, "test.urdf", &options).unwrap();
    let (model, _) = arm
        .attach(&Model::paper().base, Model::paper().gravity, "test.urdf")
        .unwrap();
    let plant = Plant::new(model, RotorSet::paper_default(), None).unwrap();
    assert_eq!(plant.model().frames[plant.tip_frame()].name, "right");
    let plant = plant_of(&urdf.replace("\"right\"", "\"tip\"")).unwrap();
    assert_eq!(plant.model().frames[plant.tip_frame()].name, "tip");
}

use muav::closed_loop::{ClosedLoopWorkspace, FORCE_INTEGRAL_BLEED_TIME};
use muav::control::Signal;
use muav::error::Error;
use muav::ode::{Control, Dopri5, Options, StepView};
use muav::scenario::{Scenario, builtin, run_to_dir, simulate};

/// `arm2-force` (F_d = 2 N, force integral 30 /s, the wall at x = 1.14 m) with the tip
/// reference ramping to x_r = 0.09 m instead of 0.15 m: the wall lies 5 cm beyond it, within
/// the arm's reach.
fn wall_beyond_reference() -> Scenario {
    let mut sc = builtin("arm2-force").unwrap();
    if let Signal::QuinticRamp { to, .. } = &mut sc.system.references.tip[0] {
        *to = 0.09;
    } else {
        panic!("arm2-force ramps its tip reference");
    }
    sc.t_end = 8.0;
    sc
}

/// Without the approach mode the tip never touches and the summary says so; with it
/// (0.1 m/s) the desired tip advances until contact and the force settles at F_d (1 %).
#[test]
fn the_approach_mode_reaches_a_surface_beyond_the_reference() {
    let sc = wall_beyond_reference();
    let off = simulate(&sc, None, None).unwrap().summary;
    assert_eq!(off.contact_onset_s, None);
    assert_eq!(off.contact_force_final, 0.0);
    assert!(
        off.warnings
            .iter()
            .any(|w| w.contains("contact never established")),
        "{:?}",
        off.warnings
    );
    let mut sc = sc;
    sc.system.options.approach_speed = 0.1;
    let on = simulate(&sc, None, None).unwrap().summary;
    assert!(on.contact_onset_s.is_some());
    let f = on.contact_force_final;
    assert!((f - 2.0).abs() < 0.02, "settled at {f} N");
    assert!(on.warnings.is_empty(), "{:?}", on.warnings);
}

/// A force integral wound up to hold the desired tip 5 cm behind the wall, with the tip
/// pulled off it: the integral bleeds off (time constant τ_b), the tip returns to the wall
/// and the force to F_d. A frozen integral would hold it off for good.
#[test]
fn a_lost_contact_does_not_freeze_the_integral() {
    let mut sc = builtin("arm2-force").unwrap();
    sc.t_end = 4.0;
    let settled = simulate(&sc, None, None).unwrap();
    assert!((settled.summary.contact_force_final - 2.0).abs() < 0.05);
    let sys = sc.closed_loop(None).unwrap();
    let lay = sys.layout().clone();
    let z = lay.force_integral.unwrap();
    let mut x = settled.final_state.clone();
    // K_fi z_f = −K_d · 5 cm: the filter's rest point 5 cm behind; the tip 2 cm off the wall
    x[z] = -625.0 * 0.05 / 30.0;
    x[lay.impedance] = 2.0 / 625.0 - 0.05;
    let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
    let mut rhs =
        |t: f64, y: &[f64], dy: &mut [f64]| sys.rhs(t, y, dy, &mut ws).map_err(|e| e.to_string());
    let mut z_min = 0.0f64;
    let mut observer = |s: &StepView| {
        z_min = z_min.min(s.y_new[z]);
        Control::Continue
    };
    let mut solver = Dopri5::new(sys.dim(), Options::with_tolerance(1e-8));
    let t_back = 4.0 + 12.0 * FORCE_INTEGRAL_BLEED_TIME;
    solver
        .integrate(&mut rhs, 4.0, &mut x, t_back, &mut [], &mut observer)
        .unwrap();
    let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
    let mut dx = vec![0.0; sys.dim()];
    sys.rhs(t_back, &x, &mut dx, &mut ws).unwrap();
    let f = ws.signals.contact_force;
    assert!((f - 2.0).abs() < 0.02, "back at {f} N");
    assert!(z_min < -0.5, "the integral started wound up ({z_min})");
}

/// A tip that starts 1 cm inside the wall is refused before the run: an input error
/// naming the wall (the command line's exit code 2).
#[test]
fn a_tip_started_inside_the_wall_is_refused() {
    let mut sc = builtin("arm2-force").unwrap();
    // the tip hangs at x = 1.0 m: the wall 1 cm behind it
    let wall = sc
        .system
        .wall
        .unwrap()
        .with_point([0.99, 0.0, 0.0])
        .unwrap();
    sc.system.wall = Some(wall);
    let err = simulate(&sc, None, None).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(&err, Error::Input { field, .. } if field == "wall"),
        "{msg}"
    );
    assert!(msg.contains("10.0 mm inside"), "{msg}");
    // within the tolerance it runs (the wall pushes at once)
    let wall = sc
        .system
        .wall
        .unwrap()
        .with_point([0.9995, 0.0, 0.0])
        .unwrap();
    sc.system.wall = Some(wall);
    sc.t_end = 0.2;
    assert!(simulate(&sc, None, None).is_ok());
}

/// The two-joint arm mounted 8 cm off centre (along body y) pushing the wall with
/// F_d = 2 N: the push's yaw moment is more than the rotors' drag torque can hold. The
/// static balance names the rotor that would need a negative thrust before the run, and the
/// run either ends with a warning saying how force tracking failed or, diverged, still writes
/// a summary whose likely cause names the saturating rotor.
#[test]
fn an_off_centre_mount_is_named_infeasible() {
    let urdf = two_joint_chain("tip").replacen(
        "<origin xyz=\"0 0 -0\"/>",
        "<origin xyz=\"0 0.08 0\"/>",
        1,
    );
    let model = model_of(&urdf);
    let mut sc = super::arm_robust::pushing(model, vec![0.0; 2]);
    sc.t_end = 8.0;
    let dir = std::env::temp_dir().join(format!("muav-off-centre-{}", std::process::id()));
    let outputs = muav::output::Outputs {
        figures: None,
        report: false,
    };
    let result = run_to_dir(&sc, &dir, &outputs);
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let warnings = summary["warnings"].as_array().cloned().unwrap_or_default();
    let said = |word: &str| warnings.iter().any(|w| w.as_str().unwrap().contains(word));
    assert!(said("infeasible static balance"), "{warnings:?}");
    assert!(said("the rotors need rotor "), "{warnings:?}");
    match result {
        Ok(_) => assert!(
            said("rotor saturation") || said("contact lost") || said("contact never"),
            "{warnings:?}"
        ),
        Err(e) => {
            assert!(matches!(e, Error::Diverged { .. }), "{e}");
            let cause = summary["diverged"]["likely_cause"].as_str().unwrap();
            assert!(cause.contains("rotor "), "{cause}");
        }
    }
}

/// `arm2-force` with its tip reference at x_r = 0.30 m, beyond the arm's 0.24 m reach and
/// 16 cm behind the wall: the stretched arm would push ever harder and drag the vehicle
/// back; the force integral draws the desired tip back instead, so the force settles at F_d,
/// the vehicle holds its reference within 1 cm and the summary still reports the target out
/// of reach.
#[test]
fn a_target_beyond_reach_behind_the_wall_does_not_drag_the_vehicle() {
    let mut sc = builtin("arm2-force").unwrap();
    if let Signal::QuinticRamp { to, .. } = &mut sc.system.references.tip[0] {
        *to = 0.30;
    }
    sc.t_end = 12.0;
    let s = simulate(&sc, None, None).unwrap().summary;
    assert_eq!(s.tip_target_reachable, Some(false));
    assert!(s.position_error_final < 0.01, "{}", s.position_error_final);
    let f = s.contact_force_final;
    assert!((f - 2.0).abs() < 0.02, "settled at {f} N");
}
