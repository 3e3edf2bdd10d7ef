//! Friction contact of n-joint arms: the settled contact equilibrium is stable (every
//! eigenvalue of the exact closed-loop Jacobian in the left half-plane) on vertical walls,
//! ceilings and slopes with μ up to 0.5, from a start with a small yaw offset so that the
//! out-of-plane states are not exactly zero.

use crate::arm_robust::{Seg, chain_urdf, model_of, run};
use muav::analysis::linearize;
use muav::closed_loop::{
    ControllerOptions, FrictionFeedforward, ImpedanceMode, JointReferenceMode,
};
use muav::control::{Gains, Signal};
use muav::dynamics::{Workspace, frame_position, joint_transforms};
use muav::environment::{DEFAULT_FRICTION_VELOCITY, PAPER_WALL_STIFFNESS, Wall};
use muav::lyapunov::AdSystem;
use muav::model::Model;
use muav::scenario::{Scenario, builtin};
use muav::spatial::Vec3;

/// A chain of `n` joints (2: shoulder and elbow pitch; 3: a yaw turret above them; 5: the
/// yaw, pitch, pitch, roll, pitch arm of `examples/models/arm5.urdf`), with its starting
/// posture.
pub fn arm(n: usize) -> (Model, Vec<f64>) {
    let seg = |kind, axis, length| Seg {
        kind,
        axis,
        length,
        limit: "",
    };
    let (segs, q0) = match n {
        2 => (
            vec![
                seg("revolute", "0 -1 0", 0.14),
                seg("revolute", "0 -1 0", 0.12),
            ],
            vec![0.2, 0.4],
        ),
        3 => (
            vec![
                seg("revolute", "0 0 1", 0.03),
                seg("revolute", "0 -1 0", 0.12),
                seg("revolute", "0 -1 0", 0.12),
            ],
            vec![0.0, 0.2, 0.4],
        ),
        _ => {
            let urdf = include_str!("../../examples/models/arm5.urdf");
            return (model_of(urdf), vec![0.0, 0.2, 0.3, 0.0, 0.3]);
        }
    };
    (model_of(&chain_urdf(&segs)), q0)
}

/// The surfaces of the checks: the outward normal (into free space) and the tip target
/// (offset from the position reference) 1 cm inside it.
pub fn surface(kind: &str) -> ([f64; 3], [f64; 3]) {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    match kind {
        "wall" => ([-1.0, 0.0, 0.0], [0.15, 0.0, -0.15]),
        "ceiling" => ([0.0, 0.0, -1.0], [0.15, 0.0, -0.12]),
        _ => ([-s, 0.0, -s], [0.15, 0.0, -0.15]),
    }
}

/// The tip's offset from the vehicle (level, at rest) at the joint angles `q`.
pub fn tip_offset(model: &Model, q: &[f64]) -> [f64; 3] {
    let mut ws = Workspace::<f64>::new(model);
    let mut full = vec![0.0; model.nv()];
    full[6..].copy_from_slice(q);
    joint_transforms(model, &mut ws, &full);
    let p = frame_position(
        model,
        &ws,
        &Vec3::zeros(),
        model.frame_index("tip").unwrap(),
    );
    [p[0], p[1], p[2]]
}

/// Force tracking with CLIK and the defaults for `n` joints, hovering at (1, 1, 1), the tip
/// reference ramping (1 s) to the target of `kind` 1 cm inside a plane with friction `mu`,
/// F_d = `f_d`, the vehicle starting with the yaw `yaw0`.
pub fn friction_case(n: usize, kind: &str, mu: f64, f_d: f64, yaw0: f64, t_end: f64) -> Scenario {
    let (model, q0) = arm(n);
    let (normal, tip) = surface(kind);
    let mut sc = contact_case(model, q0, normal, tip, mu, f_d, t_end);
    sc.name = format!("{n}-joint {kind}");
    sc.initial.attitude[2] = yaw0;
    sc
}

/// Force tracking with CLIK and the defaults for the arm `model` started at the joint angles
/// `q0`, hovering at (1, 1, 1), the tip reference ramping (1 s) to `tip` (offset from the
/// position reference), 1 cm inside the plane of outward normal `normal` with friction `mu`,
/// F_d = `f_d`.
pub fn contact_case(
    model: Model,
    q0: Vec<f64>,
    normal: [f64; 3],
    tip: [f64; 3],
    mu: f64,
    f_d: f64,
    t_end: f64,
) -> Scenario {
    let n = model.n_joints();
    let mut sc = builtin("arm3-slide").unwrap();
    let start = tip_offset(&model, &q0);
    sc.system.model = model;
    sc.initial.joints = q0;
    sc.system.options =
        ControllerOptions::defaults_for(JointReferenceMode::Clik, ImpedanceMode::Force { f_d }, n);
    sc.system.gains = Gains::defaults_for(true);
    sc.system.references.tip = std::array::from_fn(|k| Signal::QuinticRamp {
        from: start[k],
        to: tip[k],
        start: 0.0,
        duration: 1.0,
    });
    let point = std::array::from_fn(|i| 1.0 + tip[i] + 0.01 * normal[i]);
    sc.system.wall = Some(
        Wall::new(point, normal, PAPER_WALL_STIFFNESS)
            .unwrap()
            .with_friction(mu, DEFAULT_FRICTION_VELOCITY)
            .unwrap(),
    );
    sc.t_end = t_end;
    sc.output_rate = 50.0;
    sc
}

/// The settled contact force, max Re λ at the end and the eigenvalue pair with it, and the
/// states the unstable eigenvector lies in (largest first, by modulus share).
pub fn settled(sc: &Scenario) -> (f64, [f64; 2], Vec<(String, f64)>) {
    let (r, _) = run(sc);
    let sys = sc.closed_loop(None).unwrap();
    let lin = linearize(&mut AdSystem::new(sys), r.summary.t_end, &r.final_state).unwrap();
    let lambda = lin.eigenvalues[0];
    let v = eigenvector(&lin.jacobian, lambda);
    let total: f64 = v.iter().map(|c| c.norm_sqr()).sum();
    let mut w: Vec<(String, f64)> = lin
        .state_names
        .iter()
        .cloned()
        .zip(v.iter().map(|c| c.norm_sqr() / total))
        .collect();
    w.sort_by(|a, b| b.1.total_cmp(&a.1));
    w.truncate(8);
    (r.summary.contact_force_final, lambda, w)
}

/// The eigenvector of `j` for the eigenvalue `lambda` by inverse iteration.
fn eigenvector(j: &[Vec<f64>], lambda: [f64; 2]) -> Vec<nalgebra::Complex<f64>> {
    use nalgebra::{Complex, DMatrix, DVector};
    let n = j.len();
    let shift = Complex::new(lambda[0] + 1e-9, lambda[1] + 1e-9);
    let a = DMatrix::from_fn(n, n, |r, c| {
        Complex::new(j[r][c], 0.0)
            - if r == c {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = a.lu();
    let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
    for _ in 0..4 {
        v = lu.solve(&v).unwrap();
        let s = v.norm();
        v /= Complex::new(s, 0.0);
    }
    v.iter().copied().collect()
}

/// Arms of 2, 3 and 5 joints on a vertical wall, a ceiling and a 45° slope with μ = 0.5,
/// started with a 0.01 rad yaw offset: with the default friction feed-forward each settles
/// at F_d with every eigenvalue at the contact in the left half-plane. The five-joint arm is
/// redundant (five joints, three task axes), so it cancels friction only along a commanded
/// slide; at its settled state the measured friction fed forward instead (the earlier
/// default) has an eigenvalue pair in the right half-plane.
#[test]
fn friction_contact_equilibria_are_stable() {
    for n in [2, 3, 5] {
        for kind in ["wall", "ceiling", "slope"] {
            let sc = friction_case(n, kind, 0.5, 1.0, 0.01, 10.0);
            let sys = sc.closed_loop(None).unwrap();
            let law = sys.controller().friction_feedforward();
            let want = if n > 3 {
                FrictionFeedforward::Sliding
            } else {
                FrictionFeedforward::Measured
            };
            assert_eq!(law, want, "{n} {kind}");
            let (r, _) = run(&sc);
            let f = r.summary.contact_force_final;
            assert!((f - 1.0).abs() < 0.01, "{n} {kind}: f = {f}");
            let t = r.summary.t_end;
            let re = |sc: &Scenario| {
                let sys = sc.closed_loop(None).unwrap();
                linearize(&mut AdSystem::new(sys), t, &r.final_state)
                    .unwrap()
                    .eigenvalues[0]
            };
            let l = re(&sc);
            assert!(l[0] < 0.0, "{n} {kind}: max Re λ = {l:?}");
            if n == 5 && kind == "wall" {
                let mut measured = sc.clone();
                measured.system.options.friction_feedforward = FrictionFeedforward::Measured;
                let l = re(&measured);
                assert!(l[0] > 0.1 && l[1].abs() > 10.0, "measured: {l:?}");
            }
        }
    }
}

/// The sweep of the reproduction: 2, 3 and 5 joints on a wall, a ceiling and a 45° slope
/// with μ = 0.5, started with a 0.01 rad yaw offset, for each friction feed-forward
/// (`cargo test --profile python-ci --test suite friction_sweep -- --ignored --nocapture`
/// prints the table).
#[test]
#[ignore]
fn friction_sweep() {
    for law in [
        FrictionFeedforward::Auto,
        FrictionFeedforward::Measured,
        FrictionFeedforward::Off,
        FrictionFeedforward::Sliding,
    ] {
        for n in [2, 3, 5] {
            for kind in ["wall", "ceiling", "slope"] {
                let mut sc = friction_case(n, kind, 0.5, 1.0, 0.01, 12.0);
                sc.system.options.friction_feedforward = law;
                if let Ok(dir) = std::env::var("FRICTION_CONFIGS") {
                    let file = format!("{dir}/{}-{n}-{kind}.toml", law.name());
                    std::fs::write(file, muav::scenario::scenario_file(&sc)).unwrap();
                }
                let (f, l, w) = settled(&sc);
                println!(
                    "{:8} {n} {kind:8} f = {f:.4}  λ = {:+.4} ± {:.3}i  {:?}",
                    law.name(),
                    l[0],
                    l[1].abs(),
                    w.iter()
                        .map(|(s, x)| format!("{s}:{x:.2}"))
                        .collect::<Vec<_>>()
                );
            }
        }
    }
}

/// `controller.friction_feedforward` in a scenario file: the example `arm5-wall.toml` leaves
/// it at `auto` (sliding for its redundant arm), a name sets it, an unknown name is an error
/// naming the key.
#[test]
fn friction_feedforward_key() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios/arm5-wall.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let (sc, _) = muav::scenario::load_scenario(&text, &path).unwrap();
    assert_eq!(
        sc.system.options.friction_feedforward,
        FrictionFeedforward::Auto
    );
    let sys = sc.closed_loop(None).unwrap();
    assert_eq!(
        sys.controller().friction_feedforward(),
        FrictionFeedforward::Sliding
    );
    let set = |name: &str| {
        let t = text.replace(
            "# friction_feedforward = \"auto\"",
            &format!("friction_feedforward = \"{name}\""),
        );
        muav::scenario::load_scenario(&t, &path)
            .map(|(sc, _)| sc.system.options.friction_feedforward)
    };
    assert_eq!(set("off").unwrap(), FrictionFeedforward::Off);
    let e = set("viscous").unwrap_err().to_string();
    assert!(e.contains("controller.friction_feedforward"), "{e}");
}
