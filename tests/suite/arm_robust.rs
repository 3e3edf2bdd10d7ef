//! Any arm, robustly: joint limits honoured (range, speed, effort), checked on arms written
//! here as URDF text. Each check is a physical bound or an equation, not a snapshot.

use muav::analysis::linearize;
use muav::lyapunov::AdSystem;
use muav::model::{Model, UrdfOptions, load_urdf_arm};
use muav::plant::Plant;
use muav::scenario::{RunResult, Scenario, TimeSeries, builtin, simulate, timeseries_columns};

/// One joint of a test chain: its URDF type, axis, the length of the rod it carries (along −z,
/// uniform, 0.05 kg per 0.1 m) and its `<limit>` attributes (empty: none).
pub struct Seg<'a> {
    pub kind: &'a str,
    pub axis: &'a str,
    pub length: f64,
    pub limit: &'a str,
}

/// A serial chain under the vehicle: each joint at the end of the previous rod, the tip at the
/// end of the last.
pub fn chain_urdf(segs: &[Seg]) -> String {
    let mut s = String::from("<robot name=\"chain\">\n  <link name=\"vehicle\"/>\n");
    let mut parent = "vehicle".to_string();
    let mut offset = 0.0;
    for (k, g) in segs.iter().enumerate() {
        let (m, l) = (0.5 * g.length, g.length);
        let i = m * l * l / 12.0;
        let limit = if g.limit.is_empty() {
            String::new()
        } else {
            format!("<limit {}/>", g.limit)
        };
        s += &format!(
            "  <joint name=\"j{k}\" type=\"{}\"><parent link=\"{parent}\"/><child link=\"l{k}\"/>\
             <origin xyz=\"0 0 {}\"/><axis xyz=\"{}\"/>{limit}</joint>\n\
             <link name=\"l{k}\"><inertial><origin xyz=\"0 0 {}\"/><mass value=\"{m}\"/>\
             <inertia ixx=\"{i}\" ixy=\"0\" ixz=\"0\" iyy=\"{i}\" iyz=\"0\" izz=\"{}\"/></inertial></link>\n",
            g.kind,
            -offset,
            g.axis,
            -l / 2.0,
            m * 1e-4 / 2.0,
        );
        parent = format!("l{k}");
        offset = l;
    }
    s += &format!(
        "  <joint name=\"tip_joint\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"tip\"/>\
         <origin xyz=\"0 0 {}\"/></joint>\n  <link name=\"tip\"/>\n</robot>\n",
        -offset
    );
    s
}

/// The paper's vehicle carrying the arm of `urdf`.
pub fn model_of(urdf: &str) -> Model {
    let arm = load_urdf_arm(urdf, "test.urdf", &UrdfOptions::default()).unwrap();
    let (model, _) = arm
        .attach(&Model::paper().base, Model::paper().gravity, "test.urdf")
        .unwrap();
    model
}

/// `arm2-force` (hover at (1, 1, 1), F_d = 2 N against the wall at x = 1.14 m, the tip
/// reference ramping to (0.15, 0, −0.15) m) flown with the arm `model` from `joints`, the tip
/// following x and z, sampled at 100 Hz.
pub fn pushing(model: Model, joints: Vec<f64>) -> Scenario {
    let mut sc = builtin("arm2-force").unwrap();
    let n = model.n_joints();
    sc.system.model = model;
    sc.initial.joints = joints;
    sc.system.options.clik = muav::closed_loop::ClikSettings::for_joints(2);
    sc.system.options.clik.task_axes = [true, false, true];
    assert_eq!(sc.system.model.n_joints(), n);
    sc.output_rate = 100.0;
    sc
}

pub fn run(sc: &Scenario) -> (RunResult, TimeSeries) {
    let mut ts = TimeSeries::new(timeseries_columns(&sc.closed_loop(None).unwrap()));
    let r = simulate(sc, None, Some(&mut ts)).unwrap();
    (r, ts)
}

/// A three-joint planar arm whose elbow may turn only ±0.4 rad (the unlimited arm folds it
/// to about 0.93 rad): the elbow reference stays within its range, the other joints take
/// over so the force still settles at F_d, and the summary names the limit reached.
#[test]
fn joint_ranges_hold_and_the_redundant_arm_still_pushes_at_f_d() {
    let free = chain_urdf(&[
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.1,
            limit: "",
        },
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.08,
            limit: "",
        },
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.06,
            limit: "",
        },
    ]);
    let limited = free.replacen(
        "<axis xyz=\"0 -1 0\"/></joint>\n<link name=\"l1\">",
        "<axis xyz=\"0 -1 0\"/><limit lower=\"-0.4\" upper=\"0.4\" effort=\"5\" velocity=\"4\"/></joint>\n<link name=\"l1\">",
        1,
    );
    assert_ne!(free, limited);
    let (rf, tf) = run(&pushing(model_of(&free), vec![0.0; 3]));
    let (rl, tl) = run(&pushing(model_of(&limited), vec![0.0; 3]));
    let worst = |ts: &TimeSeries, c: &str| {
        ts.column(c)
            .unwrap()
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    assert!(
        worst(&tf, "q_j1") > 0.5,
        "the unlimited elbow folds further"
    );
    // the reference never leaves the range; the joint follows it through its loop, passing
    // the end by no more than its tracking error
    assert!(worst(&tl, "q_ref_j1") <= 0.4);
    assert!(worst(&tl, "q_j1") < 0.41, "{}", worst(&tl, "q_j1"));
    assert!((rl.summary.contact_force_final - 2.0).abs() < 0.02);
    assert!(rf.summary.limits_reached.is_empty());
    assert!(
        rl.summary
            .limits_reached
            .iter()
            .any(|r| r.joint == "j1" && (r.limit == "upper" || r.limit == "lower")),
        "{:?}",
        rl.summary.limits_reached
    );
}

/// A two-joint arm whose elbow may turn only ±0.4 rad cannot reach the tip reference: the
/// summary says so as for a target out of reach, and names the limit.
#[test]
fn a_target_beyond_the_joint_ranges_is_reported_unreachable() {
    let urdf = chain_urdf(&[
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.12,
            limit: "",
        },
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.12,
            limit: "lower=\"-0.4\" upper=\"0.4\"",
        },
    ]);
    let (r, ts) = run(&pushing(model_of(&urdf), vec![0.0; 2]));
    let s = &r.summary;
    assert_eq!(s.tip_target_reachable, Some(false));
    assert!(
        s.limits_reached.iter().any(|l| l.joint == "j1"),
        "{:?}",
        s.limits_reached
    );
    let q = ts.column("q_ref_j1").unwrap();
    assert!(
        q.iter().all(|q| q.abs() <= 0.4),
        "the reference stays in range"
    );
}

/// Joint torques saturate at the effort limit in the plant: any torque beyond it moves the
/// arm as the limit itself does, and the actuator bounds say so.
#[test]
fn joint_torques_saturate_at_their_effort() {
    let urdf = chain_urdf(&[
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.12,
            limit: "effort=\"0.3\" velocity=\"2\"",
        },
        Seg {
            kind: "prismatic",
            axis: "0 0 -1",
            length: 0.1,
            limit: "lower=\"0\" upper=\"0.02\" effort=\"4\"",
        },
    ]);
    let model = model_of(&urdf);
    let l = model.links[1].joint.limits;
    assert_eq!(
        (l.lower, l.upper, l.effort, l.velocity),
        (Some(0.0), Some(0.02), Some(4.0), None)
    );
    let sc = builtin("arm2-force").unwrap();
    let plant = Plant::new(model, sc.system.rotors.clone(), None).unwrap();
    let (lo, hi) = plant.control_bounds();
    let m = sc.system.rotors.len();
    assert_eq!((&lo[m..], &hi[m..]), (&[-0.3, -4.0][..], &[0.3, 4.0][..]));
    let mut x = vec![0.0; plant.n_state()];
    x[5] = 1.0;
    let mut ws = muav::plant::PlantWorkspace::new(&plant);
    let accel = |u: &[f64], ws: &mut muav::plant::PlantWorkspace<f64>| {
        let mut dx = vec![0.0; x.len()];
        plant.rhs(0.0, &x, u, &mut dx, ws).unwrap();
        dx
    };
    let mut u = plant.hover_controls().unwrap();
    u[m] = 0.3;
    u[m + 1] = -4.0;
    let at_limit = accel(&u, &mut ws);
    u[m] = 7.0;
    u[m + 1] = -50.0;
    assert_eq!(accel(&u, &mut ws), at_limit);
    u[m] = 0.2;
    assert_ne!(
        accel(&u, &mut ws),
        at_limit,
        "within the limit the torque acts"
    );
}

/// A wrist roll with the tool on its axis does not move the tip: its tip-rule gains come from
/// its own inertia instead of zero, and the settled contact equilibrium is stable (every
/// eigenvalue of the closed-loop Jacobian in the left half-plane).
#[test]
fn a_wrist_roll_on_the_tool_axis_has_gains_and_a_stable_equilibrium() {
    let urdf = chain_urdf(&[
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.12,
            limit: "",
        },
        Seg {
            kind: "revolute",
            axis: "0 -1 0",
            length: 0.08,
            limit: "",
        },
        Seg {
            kind: "continuous",
            axis: "0 0 1",
            length: 0.04,
            limit: "",
        },
    ]);
    let sc = pushing(model_of(&urdf), vec![0.0; 3]);
    let sys = sc.closed_loop(None).unwrap();
    let g = sys.controller().joint_gains().of(2);
    assert!(g.kp > 0.0 && g.ki > 0.0 && g.kd > 0.0, "{g:?}");
    let (r, _) = run(&sc);
    assert!((r.summary.contact_force_final - 2.0).abs() < 0.02);
    let lin = linearize(&mut AdSystem::new(sys), r.summary.t_end, &r.final_state).unwrap();
    let re = lin.eigenvalues[0][0];
    assert!(re < 0.0, "max Re λ = {re}");
}
