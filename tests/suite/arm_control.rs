//! Control of any arm: closed-loop inverse kinematics against the paper arm's analytic
//! inverse kinematics, force control with integral action for any F_d and wall stiffness,
//! the two- and three-joint arms pushing and sliding on walls, and the contact equilibria's
//! stability. Each check follows from the equations (the settled force, the vehicle's lean)
//! or compares two independent paths.

use muav::analysis::linearize;
use muav::closed_loop::{ClikSettings, ImpedanceMode, JointReferenceMode};
use muav::control::signal::Signal;
use muav::control::{GainRule, JointGains};
use muav::environment::{DEFAULT_FRICTION_VELOCITY, Wall};
use muav::lyapunov::AdSystem;
use muav::scenario::{RunResult, Scenario, TimeSeries, builtin, simulate, timeseries_columns};
use rayon::prelude::*;

fn run(sc: &Scenario) -> (RunResult, TimeSeries) {
    let mut ts = TimeSeries::new(timeseries_columns(&sc.closed_loop(None).unwrap()));
    let r = simulate(sc, None, Some(&mut ts)).unwrap();
    (r, ts)
}

/// The paper's scenario `name` with its joint reference from CLIK (no joint feed-forwards,
/// the paper's joint gains, no force integral): the same controller as analytic IK up to the
/// CLIK's first-order convergence (K_ik = 50 /s).
fn paper_with_clik(name: &str) -> Scenario {
    let mut sc = builtin(name).unwrap();
    sc.system.options.joint_reference = JointReferenceMode::Clik;
    sc.system.options.clik = ClikSettings::for_joints(1);
    sc
}

#[test]
fn clik_reproduces_the_analytic_inverse_kinematics_on_the_paper_arm() {
    for (name, f_end) in [
        ("trajectory-tracking", 0.86209),
        ("force-tracking", 0.99996),
    ] {
        let mut analytic = builtin(name).unwrap();
        analytic.output_rate = 200.0;
        let mut clik = paper_with_clik(name);
        clik.output_rate = 200.0;
        let (ra, ta) = run(&analytic);
        let (rc, tc) = run(&clik);
        let (fa, fc) = (
            ta.column("contact_force").unwrap(),
            tc.column("contact_force").unwrap(),
        );
        assert_eq!(fa.len(), fc.len());
        let worst = fa
            .iter()
            .zip(&fc)
            .map(|(a, c)| (a - c).abs())
            .fold(0.0, f64::max);
        assert!(worst < 5e-5, "{name}: force histories differ by {worst} N");
        let f = rc.summary.contact_force_final;
        assert!((f - f_end).abs() < 2e-5, "{name}: {f} vs {f_end}");
        assert!((ra.summary.contact_force_final - f_end).abs() < 2e-5);
        // the CLIK joint reference state is named after the paper's symbol
        assert!(rc.state_names.iter().any(|s| s == "a_d"));
    }
}

/// The paper's arm with CLIK, its joint feed-forwards and force control of `f_d` against a
/// wall of stiffness `k_e`, with force-integral gain `k_fi`.
fn paper_force_cell(f_d: f64, k_e: f64, k_fi: f64) -> Scenario {
    let mut sc = paper_with_clik("force-tracking");
    sc.system.options.impedance = ImpedanceMode::Force { f_d };
    sc.system.options.force_integral = k_fi;
    sc.system.options.joint_feedforward = true;
    let w = sc.system.wall.unwrap();
    sc.system.wall = Some(Wall::new(w.point(), w.normal(), k_e).unwrap());
    sc.output_rate = 10.0;
    sc
}

#[test]
fn integral_force_control_settles_at_any_desired_force() {
    let cells: Vec<(f64, f64)> = [0.25, 0.5, 2.0, 3.0]
        .iter()
        .flat_map(|&f| [50.0, 100.0, 500.0, 2000.0].map(|k| (f, k)))
        .collect();
    let bad: Vec<String> = cells
        .par_iter()
        .filter_map(|&(f_d, k_e)| {
            let mut msgs = Vec::new();
            let sc = paper_force_cell(f_d, k_e, 30.0);
            let r = simulate(&sc, None, None).unwrap().summary;
            if (r.contact_force_final - f_d).abs() > 5e-3 * f_d {
                msgs.push(format!(
                    "K_fi = 30, F_d = {f_d}, k_e = {k_e}: {}",
                    r.contact_force_final
                ));
            }
            // without integral action: the impedance law's force, k_e (K_d d + F_d)/(K_d + k_e),
            // where the vehicle can hold it: leaning at most 0.5 rad (the reference attitude's
            // clamp), it resists at most m g tan 0.5 = 5.25 N, less than the law asks on the
            // stiffest wall for F_d ≥ 2 N (6.3 N and 7.0 N)
            let sc = paper_force_cell(f_d, k_e, 0.0);
            let law = sc
                .closed_loop(None)
                .unwrap()
                .force_law_prediction(20.0)
                .unwrap();
            assert!(!law.integral);
            let authority = sc.system.model.total_mass() * 9.8 * 0.5f64.tan();
            if law.force > authority {
                return (!msgs.is_empty()).then(|| msgs.join("; "));
            }
            let r = simulate(&sc, None, None).unwrap().summary;
            if (r.contact_force_final - law.force).abs() > 5e-3 * law.force {
                msgs.push(format!(
                    "K_fi = 0, F_d = {f_d}, k_e = {k_e}: {} vs {}",
                    r.contact_force_final, law.force
                ));
            }
            (!msgs.is_empty()).then(|| msgs.join("; "))
        })
        .collect();
    assert!(bad.is_empty(), "{bad:#?}");
}

#[test]
fn the_paper_law_warns_that_it_misses_other_forces() {
    let sc = paper_force_cell(0.5, 100.0, 0.0);
    let sys = sc.closed_loop(None).unwrap();
    let p = sys.force_law_prediction(20.0).unwrap();
    assert!((p.force - 0.9310344827586207).abs() < 1e-12, "{}", p.force);
    let w = sys.force_law_warning(20.0).unwrap();
    assert!(w.contains("0.9310") && w.contains("force_integral"), "{w}");
    // the paper's own numbers satisfy x_r - x_wall = F_d / k_e: no warning
    let sys = builtin("force-tracking")
        .unwrap()
        .closed_loop(None)
        .unwrap();
    assert!(sys.force_law_warning(20.0).is_none());
    // integral action tracks F_d
    let sys = paper_force_cell(0.5, 100.0, 30.0)
        .closed_loop(None)
        .unwrap();
    assert_eq!(sys.force_law_prediction(20.0).unwrap().force, 0.5);
}

/// Largest real part of the closed-loop Jacobian's eigenvalues at the end of the run.
fn max_real_eigenvalue_at_end(sc: &Scenario, r: &RunResult) -> f64 {
    let sys = sc.closed_loop(None).unwrap();
    let lin = linearize(&mut AdSystem::new(sys), r.summary.t_end, &r.final_state).unwrap();
    lin.eigenvalues[0][0]
}

#[test]
fn two_joint_arm_from_a_singular_start_pushes_at_f_d_and_leans() {
    let sc = builtin("arm2-force").unwrap();
    let (r, ts) = run(&sc);
    let s = &r.summary;
    assert!(
        (s.contact_force_final - 2.0).abs() < 2e-4,
        "{}",
        s.contact_force_final
    );
    // the tip reference pushes along −x only: the vehicle leans with tan θ = f / (m g)
    let m = sc.system.model.total_mass();
    let lean = (s.contact_force_final / (m * 9.8)).atan();
    assert!(
        (s.pitch_final - lean).abs() < 1e-3 * lean,
        "{} vs {lean}",
        s.pitch_final
    );
    assert_eq!(s.tip_target_reachable, Some(true));
    // settled within 1 % of F_d by 3 s
    let t = ts.column("t").unwrap();
    let f = ts.column("contact_force").unwrap();
    let late = t.iter().zip(&f).filter(|(t, _)| **t >= 3.0);
    assert!(late.clone().all(|(_, f)| (f - 2.0).abs() < 0.02));
    // the columns carry the model's joint names
    for c in [
        "q_shoulder",
        "qdot_elbow",
        "q_ref_elbow",
        "tau_shoulder",
        "tip_z",
    ] {
        assert!(ts.columns.iter().any(|x| x == c), "{c}");
    }
    let re = max_real_eigenvalue_at_end(&sc, &r);
    assert!(re < -0.05, "max Re λ = {re}");
}

/// `sc` with a slide of 0.1 m along the wall direction `tangent` from t = 6 s (a quintic
/// ramp over 2 s, 0.05 m/s on average) added to its tip reference.
fn with_slide(mut sc: Scenario, tangent: [f64; 3]) -> Scenario {
    for (r, d) in sc.system.references.tip.iter_mut().zip(tangent) {
        let slide = Signal::QuinticRamp {
            from: 0.0,
            to: 0.1 * d,
            start: 6.0,
            duration: 2.0,
        };
        *r = Signal::Sum {
            terms: vec![r.clone(), slide],
        };
    }
    sc
}

/// RMS and largest contact-force error from `f_d` during the slide (6 s to 8 s).
fn slide_force_error(ts: &TimeSeries, f_d: f64) -> (f64, f64) {
    let (t, f) = (ts.column("t").unwrap(), ts.column("contact_force").unwrap());
    let e: Vec<f64> = t
        .iter()
        .zip(&f)
        .filter(|(t, _)| (6.0..=8.0).contains(*t))
        .map(|(_, f)| f - f_d)
        .collect();
    let rms = (e.iter().map(|e| e * e).sum::<f64>() / e.len() as f64).sqrt();
    (rms, e.iter().fold(0.0f64, |m, e| m.max(e.abs())))
}

/// The two-joint arm holds F_d = 1 N while its tip slides 0.1 m up the paper's wall, with and
/// without friction and on a stiff wall: the force error stays within twice the figures of
/// an independent implementation of the same laws (RMS / max 0.9 / 7 mN frictionless,
/// 1.0 / 5 mN at μ = 0.3, 4.7 / 51 mN at μ = 0.3 and k_e = 2000 N/m).
#[test]
fn two_joint_arm_slides_up_a_wall_holding_the_force() {
    let cases = [
        (0.0, 100.0, 0.9e-3, 7e-3),
        (0.3, 100.0, 1.0e-3, 5e-3),
        (0.3, 2000.0, 4.7e-3, 51e-3),
    ];
    cases.par_iter().for_each(|&(mu, k_e, rms_ref, max_ref)| {
        let mut sc = builtin("arm2-force").unwrap();
        sc.system.options.impedance = ImpedanceMode::Force { f_d: 1.0 };
        let wall = Wall::new([1.14, 0.0, 0.0], [-1.0, 0.0, 0.0], k_e).unwrap();
        sc.system.wall = Some(wall.with_friction(mu, DEFAULT_FRICTION_VELOCITY).unwrap());
        let (r, ts) = run(&with_slide(sc, [0.0, 0.0, 1.0]));
        let (rms, max) = slide_force_error(&ts, 1.0);
        assert!(
            rms < 2.0 * rms_ref && max < 2.0 * max_ref,
            "μ = {mu}, k_e = {k_e}: force error RMS {rms} N, max {max} N"
        );
        assert!((r.summary.contact_force_final - 1.0).abs() < 1e-3);
        // friction opposes the upward slide at μ f halfway through it
        let k7 = ts
            .column("t")
            .unwrap()
            .iter()
            .position(|&x| x >= 7.0)
            .unwrap();
        let fr = ts.column("friction_force").unwrap()[k7];
        let f7 = ts.column("contact_force").unwrap()[k7];
        assert!((fr - mu * f7).abs() < 0.01, "friction {fr} vs {}", mu * f7);
    });
}

#[test]
fn three_joint_arm_slides_along_a_tilted_wall_holding_the_force() {
    let sc = builtin("arm3-slide").unwrap();
    let (r, ts) = run(&sc);
    let t = ts.column("t").unwrap();
    let f = ts.column("contact_force").unwrap();
    let slide: Vec<f64> = t
        .iter()
        .zip(&f)
        .filter(|(t, _)| (6.0..=8.0).contains(*t))
        .map(|(_, f)| f - 1.0)
        .collect();
    let rms = (slide.iter().map(|e| e * e).sum::<f64>() / slide.len() as f64).sqrt();
    let max = slide.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    // the prototype's 0.4 mN / 2 mN, within a factor of two
    assert!(rms < 0.8e-3, "force error RMS {rms} N");
    assert!(max < 4e-3, "force error max {max} N");
    // the tip follows its reference along the wall; friction opposes the slide at μ f
    let mut tip_err = 0.0;
    for a in ["x", "y", "z"] {
        let des = ts.column(&format!("tip_{a}_des")).unwrap();
        let act = ts.column(&format!("tip_{a}")).unwrap();
        for (k, tk) in t.iter().enumerate() {
            if (6.0..=8.0).contains(tk) {
                tip_err += (des[k] - act[k]).powi(2);
            }
        }
    }
    let tip_rms = (tip_err / slide.len() as f64).sqrt();
    assert!(tip_rms < 0.2e-3, "tip tracking RMS {tip_rms} m");
    let k7 = t.iter().position(|&x| x >= 7.0).unwrap();
    let fr = ts.column("friction_force").unwrap()[k7];
    assert!(
        (fr - 0.3 * f[k7]).abs() < 0.01,
        "friction {fr} vs {}",
        0.3 * f[k7]
    );
    assert!((r.summary.contact_force_final - 1.0).abs() < 1e-3);
    let re = max_real_eigenvalue_at_end(&sc, &r);
    assert!(re < -0.05, "max Re λ = {re}");
}

#[test]
fn an_unreachable_target_saturates_and_says_so() {
    // a soft wall and a large F_d: the force integral moves the target beyond the stretched
    // arm's reach, and stops there instead of winding up
    let mut sc = builtin("arm2-force").unwrap();
    sc.system.wall = Some(Wall::new([1.14, 0.0, 0.0], [-1.0, 0.0, 0.0], 50.0).unwrap());
    sc.system.options.impedance = ImpedanceMode::Force { f_d: 3.0 };
    sc.t_end = 20.0;
    sc.output_rate = 10.0;
    let (r, _) = run(&sc);
    let s = &r.summary;
    assert_eq!(s.tip_target_reachable, Some(false));
    // the prototype's 2.62 N
    assert!(
        (2.4..2.8).contains(&s.contact_force_final),
        "{}",
        s.contact_force_final
    );
    assert!(s.position_error_final < 0.01, "{}", s.position_error_final);
    let sys = sc.closed_loop(None).unwrap();
    let z = sys.layout().force_integral.unwrap();
    let mut ws = muav::closed_loop::ClosedLoopWorkspace::<f64>::new(&sys);
    let mut dx = vec![0.0; sys.dim()];
    sys.rhs(s.t_end, &r.final_state, &mut dx, &mut ws).unwrap();
    assert_eq!(dx[z], 0.0, "the force integral is held");
    assert!(r.final_state[z] * 30.0 < 0.1 * 625.0);
}

#[test]
fn per_joint_gains_and_task_axes_are_checked() {
    let mut sc = builtin("arm2-force").unwrap();
    sc.system.gains.joint = JointGains::Each(vec![muav::control::Pid::new(1.0, 1.0, 0.1)]);
    let e = sc.closed_loop(None).unwrap_err().to_string();
    assert!(e.contains("gains.joint") && e.contains("2 joints"), "{e}");
    let mut sc = builtin("arm2-force").unwrap();
    sc.system.options.clik.task_axes = [true, true, true];
    let e = sc.closed_loop(None).unwrap_err().to_string();
    assert!(e.contains("controller.task_axes"), "{e}");
    // the tip rule's gains for the two-joint arm at its nominal posture
    let mut sc = builtin("arm2-force").unwrap();
    sc.system.gains.joint = JointGains::TipRule(GainRule::TipRule);
    let sys = sc.closed_loop(None).unwrap();
    let want = [(2.41, 5.62, 0.104), (0.770, 1.80, 0.0219)];
    for (k, (kp, ki, kd)) in want.into_iter().enumerate() {
        let g = sys.joint_gains().of(k);
        let close = |a: f64, b: f64| (a - b).abs() < 6e-3 * b;
        assert!(
            close(g.kp, kp) && close(g.ki, ki) && close(g.kd, kd),
            "{k}: {g:?}"
        );
    }
}

/// The CLIK error `e = X_T − tip(p, R, q_d)` on the task axes obeys `ė = −K_ik e` along the
/// closed-loop flow (the damping is off away from singularities and the arm has no spare
/// joints): checked by a central difference of `e` along `ẋ = F(t, x)`.
#[test]
fn clik_error_decays_at_its_gain_along_the_flow() {
    use muav::closed_loop::ClosedLoopWorkspace;
    use muav::dynamics::{Workspace, frame_position, joint_transforms};
    use muav::spatial::Vec3;
    let sc = builtin("arm2-force").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let names = sys.state_names();
    let at = |n: &str| names.iter().position(|s| s == n).unwrap();
    let (c, qd) = (at("c"), at("q_d_shoulder"));
    let mut x = sys.initial_state(&sc.initial_plant_state());
    // a bent arm, moving, in the middle of the tip ramp, references off the joints
    x[6] = 0.6;
    x[7] = 1.1;
    x[qd] = 0.55;
    x[qd + 1] = 1.2;
    x[1] = 0.03;
    x[15] = 0.02;
    x[c] = 1e-3;
    x[c + 1] = 0.01;
    let t = 0.4;
    let tip = sys.tip_frame();
    let m = sys.model();
    let mut kin = Workspace::<f64>::new(m);
    let mut error = |t: f64, y: &[f64]| -> [f64; 2] {
        let mut q = y[..m.nv()].to_vec();
        q[6..].copy_from_slice(&y[qd..qd + 2]);
        joint_transforms(m, &mut kin, &q);
        let p = frame_position(m, &kin, &Vec3::new(y[3], y[4], y[5]), tip);
        let n = sys.plant().wall().unwrap().normal();
        let target = |k: usize| {
            sys.controller().references().position[k].eval(t)[0]
                + sys.controller().references().tip[k].eval(t)[0]
                - y[c] * n[k]
        };
        [target(0) - p[0], target(2) - p[2]]
    };
    let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
    let mut dx = vec![0.0; x.len()];
    sys.rhs(t, &x, &mut dx, &mut ws).unwrap();
    let h = 1e-6;
    let shifted = |s: f64| -> Vec<f64> { x.iter().zip(&dx).map(|(a, d)| a + s * d).collect() };
    let (ep, em) = (error(t + h, &shifted(h)), error(t - h, &shifted(-h)));
    let e0 = error(t, &x);
    for k in 0..2 {
        let rate = (ep[k] - em[k]) / (2.0 * h);
        let want = -50.0 * e0[k];
        assert!(
            (rate - want).abs() < 1e-6 * (1.0 + want.abs()),
            "{k}: {rate} vs {want}"
        );
    }
}

/// The example scenario files load to the built-in scenarios.
#[test]
fn example_scenario_files_are_the_built_ins() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenarios");
    for name in ["arm2-force", "arm3-slide"] {
        let path = root.join(format!("{name}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        let (sc, _) = muav::scenario::load_scenario(&text, &path).unwrap();
        let b = builtin(name).unwrap();
        assert_eq!(sc.system.model, b.system.model, "{name}");
        assert_eq!(sc.system.options, b.system.options, "{name}");
        assert_eq!(sc.system.references, b.system.references, "{name}");
        assert_eq!(sc.system.wall, b.system.wall, "{name}");
        assert_eq!(sc.system.gains, b.system.gains, "{name}");
        assert_eq!(sc.initial, b.initial, "{name}");
    }
}

/// Sweeps vary one joint's gains or link mass by the joint's name.
#[test]
fn sweep_parameters_per_joint() {
    use muav::analysis::sweep::apply_parameter;
    let mut sc = builtin("arm2-force").unwrap();
    let before = sc.closed_loop(None).unwrap().joint_gains().clone();
    apply_parameter(&mut sc, "joint_kp.elbow", 3.0).unwrap();
    apply_parameter(&mut sc, "arm_mass.elbow", 0.05).unwrap();
    let after = sc.closed_loop(None).unwrap().joint_gains().clone();
    assert_eq!(after.of(0), before.of(0));
    assert_eq!(after.of(1).kp, 3.0);
    assert_eq!(after.of(1).kd, before.of(1).kd);
    assert_eq!(sc.system.model.links[1].body.mass, 0.05);
    let e = apply_parameter(&mut sc, "joint_kp.wrist", 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("shoulder, elbow"), "{e}");
}

/// On the three-joint arm sliding with friction, the closed loop's AD Jacobian (through CLIK,
/// the force integral and the joint feed-forwards) agrees with central differences; at the
/// two-joint arm's contact equilibrium the largest Lyapunov exponents approach the largest
/// real parts of the Jacobian's eigenvalues, and the report names the joints' exponents.
#[test]
fn lyapunov_and_jacobian_on_n_joint_loops() {
    use muav::lyapunov::{LyapunovOptions, TangentScheme, jacobian_discrepancy, lyapunov_spectrum};
    let mut sc = builtin("arm3-slide").unwrap();
    sc.t_end = 7.0;
    let r = simulate(&sc, None, None).unwrap();
    let mut ad = AdSystem::new(sc.closed_loop(None).unwrap());
    let d = jacobian_discrepancy(&mut ad, 7.0, &r.final_state).unwrap();
    assert!(d < 1e-6, "discrepancy {d}");

    let sc = builtin("arm2-force").unwrap();
    let r = simulate(&sc, None, None).unwrap();
    let mut ad = AdSystem::new(sc.closed_loop(None).unwrap());
    let lin = linearize(&mut ad, 10.0, &r.final_state).unwrap();
    let o = LyapunovOptions {
        t0: 10.0,
        t_end: 40.0,
        transient: 0.0,
        k: Some(2),
        dt_qr: 0.05,
        clv: false,
        tangent_scheme: TangentScheme::Magnus,
        ..LyapunovOptions::default()
    };
    let s = lyapunov_spectrum(&mut ad, &r.final_state, &o).unwrap();
    assert!(s.lost_control.is_none());
    let re = lin.eigenvalues[0][0];
    assert!(
        (s.exponents[0] - re).abs() < 0.05,
        "λ1 = {} vs Re μ1 = {re}",
        s.exponents[0]
    );
    assert!(s.exponents[0] < 0.0);
    let dir = std::env::temp_dir().join("muav-arm2-spectrum");
    std::fs::create_dir_all(&dir).unwrap();
    muav::analysis::write_spectrum(
        &dir,
        "arm2-force",
        &s,
        &o,
        &muav::output::Outputs {
            figures: None,
            report: false,
        },
    )
    .unwrap();
    let json = std::fs::read_to_string(dir.join("spectrum.json")).unwrap();
    assert!(json.contains("\"q_shoulder\"") && json.contains("\"q_elbow\""));
}
