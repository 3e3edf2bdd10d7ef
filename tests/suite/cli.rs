//! The command line as a user meets it: outputs written, bad input is one line with exit
//! code 2, divergence exit code 1 with the partial CSV kept.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the program with `args` (as in CI: no progress bars).
pub fn muav(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_muav"))
        .args(args)
        .env("CI", "true")
        .output()
        .unwrap()
}

/// A fresh temporary directory for test `name`.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("muav-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

pub fn assert_input_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
    let e = stderr(o);
    let lines: Vec<&str> = e.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "one line: {e}");
    assert!(lines[0].contains(needle), "'{needle}' in {e}");
    assert!(!e.contains("panicked") && !e.contains("NaN"));
}

#[test]
fn simulate_writes_csv_summary_and_figures() {
    let d = tmp("sim");
    let o = muav(&["simulate", "--out", d.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "timeseries.csv",
        "summary.json",
        "position.png",
        "attitude.png",
        "thrust.png",
        "tip.png",
        "joint.png",
        "contact_force.png",
        "joint_torque.png",
    ] {
        let p = d.join(f);
        assert!(
            p.exists() && std::fs::metadata(&p).unwrap().len() > 100,
            "{f}"
        );
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    for k in [
        "scenario",
        "t_end",
        "steps_accepted",
        "steps_rejected",
        "rhs_evals",
        "wall_time_s",
        "contact_onset_s",
        "contact_force_final",
        "pitch_final",
        "position_error_final",
        "max_position_error",
        "max_joint_angle",
        "pitch_rms",
        "max_abs_pitch",
    ] {
        assert!(s.get(k).is_some(), "summary has {k}");
    }
    let csv = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
    assert_eq!(
        csv.lines().count(),
        20_002,
        "header + 20001 samples at 1 kHz"
    );
}

#[test]
fn coupling_writes_both_runs_and_the_comparison() {
    let d = tmp("coupling");
    let o = muav(&[
        "simulate",
        "--scenario",
        "coupling",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        d.join("timeseries_uncompensated.csv").exists()
            && d.join("pitch_compensation.png").exists()
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    let (u, c) = (
        s["pitch_rms_uncompensated"].as_f64().unwrap(),
        s["pitch_rms_compensated"].as_f64().unwrap(),
    );
    assert!(c < 0.5 * u, "{c} vs {u}");
}

/// `muav config default --scenario NAME` prints a file that loads back to exactly the built-in,
/// for every built-in, and `muav config default` to the paper's model and rotors.
#[test]
fn scenario_file_round_trips_through_config_default() {
    let d = tmp("cfg");
    for name in muav::scenario::builtin_names() {
        let o = muav(&["config", "default", "--scenario", name]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let f = d.join(format!("{name}.toml"));
        std::fs::write(&f, &o.stdout).unwrap();
        let text = String::from_utf8(o.stdout).unwrap();
        let (sc, _) = muav::scenario::load_scenario(&text, &f).unwrap();
        assert_eq!(sc, muav::scenario::builtin(name).unwrap(), "{name}");
        let values = text
            .lines()
            .filter(|l| l.contains(" = ") && !l.starts_with('#'));
        let commented = values.clone().filter(|l| l.contains(" # ")).count();
        assert!(
            commented * 4 >= values.count() * 3,
            "{name}: most keys carry a comment"
        );
    }
    let m = muav(&["config", "default"]);
    let f = d.join("model.toml");
    std::fs::write(&f, &m.stdout).unwrap();
    let (model, rotors, _) =
        muav::scenario::load_model_file(&String::from_utf8(m.stdout).unwrap(), &f).unwrap();
    assert_eq!(model, muav::model::Model::paper());
    assert_eq!(rotors, muav::vehicle::RotorSet::paper_default());
}

#[test]
fn dynamics_prints_the_spec_fields_and_rejects_bad_json() {
    let d = tmp("dyn");
    let f = d.join("in.json");
    std::fs::write(
        &f,
        r#"{"state": [0,0.1,0,1,1,1,0.3,0,0,0,0,0,0,0], "tau": [0,0,0,0,0,9.6138,0]}"#,
    )
    .unwrap();
    let o = muav(&["dynamics", "--input", f.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["mass_matrix"].as_array().unwrap().len(), 7);
    for k in [
        "bias",
        "nudot",
        "state_derivative",
        "coupling_force",
        "coupling_torque",
    ] {
        assert!(v.get(k).is_some(), "{k}");
    }
    for (text, needle) in [
        (
            r#"{"state": [0,0,0], "tau": [0,0,0,0,0,0,0]}"#,
            "state: expected 14 numbers, got 3",
        ),
        (
            r#"{"state": [0,0,0,0,0,0,0,0,0,0,0,0,0,0], "tau": [1]}"#,
            "tau: expected 7 numbers, got 1",
        ),
        (
            r#"{"state": [0,0,0,0,0,0,0,0,0,0,0,0,0,0], "tau": [0,0,0,0,0,0,"x"]}"#,
            "line 1",
        ),
        (
            r#"{"state": [0,1.5707963267948966,0,0,0,0,0,0,0,0,0,0,0,0], "tau": [0,0,0,0,0,0,0]}"#,
            "state[1]",
        ),
        (r#"{"stat": []}"#, "unknown field"),
        ("not json", "line 1, column"),
    ] {
        std::fs::write(&f, text).unwrap();
        assert_input_error(&muav(&["dynamics", "--input", f.to_str().unwrap()]), needle);
    }
    assert_input_error(
        &muav(&["dynamics", "--input", "/nonexistent/x.json"]),
        "/nonexistent/x.json",
    );
}

#[test]
fn bad_flags_values_and_files_are_one_line_with_exit_code_2() {
    assert_input_error(
        &muav(&["simulate", "--scenario", "nope"]),
        "unknown scenario 'nope'",
    );
    assert_input_error(&muav(&["simulate", "--rtol", "-1"]), "--rtol");
    assert_input_error(&muav(&["simulate", "--t-end", "abc"]), "--t-end");
    assert_input_error(&muav(&["simulate", "--bogus"]), "--bogus");
    assert_input_error(&muav(&["lyapunov", "--system", "henon"]), "unknown system");
    assert_input_error(
        &muav(&["lyapunov", "--system", "lorenz", "--history", "0"]),
        "--history",
    );
    assert_input_error(&muav(&["sweep", "--x", "mass:0:1"]), "--x");
    assert_input_error(&muav(&["sweep", "--shard", "3/2"]), "--shard");
    let d = tmp("bad");
    let good =
        String::from_utf8(muav(&["config", "default", "--scenario", "trajectory-tracking"]).stdout)
            .unwrap();
    for (edit, needle) in [
        (good.replace("t_end = 20.0", "t_end = -1.0"), "t_end"),
        (
            good.replace("stiffness = 100.0", "stiffness = -5.0"),
            "stiffness",
        ),
        (good.replace("mass = 0.106", "mass = -0.1"), "mass"),
        (
            good.replace("rtol = 1e-6", "rtol = \"tight\""),
            "solver.rtol",
        ),
        (good.replace("[solver]", "[solver]\nfoo = 1"), "foo"),
        (good.replace("kp = 6.25", "kp = nan"), "position_xy.kp"),
        (
            good.replace(
                "joint_reference = \"inverse-kinematics\"",
                "joint_reference = \"magic\"",
            ),
            "joint_reference",
        ),
        (good.replace("w_max = 1000.0", "w_max = 0.0"), "w_max"),
        (
            good.replace("max_tilt = 1.45", "max_tilt = 2.0"),
            "envelope.max_tilt",
        ),
        (
            good.replace("max_position_error = 100.0", "max_position_error = 0.0"),
            "envelope.max_position_error",
        ),
        (
            good.replace("max_tilt = 1.45", "max_tilt = 0.2")
                .replace("attitude = [0.0, 0.0, 0.0]", "attitude = [0.3, 0.0, 0.0]"),
            "outside the flight envelope",
        ),
        (
            good.replace("[envelope]", "[envelope]\nmax_roll = 1.0"),
            "max_roll",
        ),
        ("t_end = [".to_string(), "1:"),
    ] {
        let f = d.join("bad.toml");
        std::fs::write(&f, edit).unwrap();
        assert_input_error(
            &muav(&[
                "simulate",
                "--config",
                f.to_str().unwrap(),
                "--out",
                d.to_str().unwrap(),
            ]),
            needle,
        );
    }
}

#[test]
fn diverging_run_exits_1_with_time_and_state_and_keeps_the_csv() {
    let d = tmp("div");
    let good =
        String::from_utf8(muav(&["config", "default", "--scenario", "trajectory-tracking"]).stdout)
            .unwrap();
    let bad = good
        .replace(
            "attitude = [{ kp = 200.0, ki = 100.0, kd = 21.6 }, { kp = 200.0, ki = 100.0, kd = 21.6 }, { kp = 200.0, ki = 100.0, kd = 21.6 }]",
            "attitude = [{ kp = 5.0, ki = 0.0, kd = 0.0 }, { kp = 5.0, ki = 0.0, kd = 0.0 }, { kp = 5.0, ki = 0.0, kd = 0.0 }]",
        )
        .replace("position_xy = { kp = 6.25, ki = 1.5, kd = 4.5 }", "position_xy = { kp = 100.0, ki = 10.0, kd = 1.0 }");
    assert_ne!(bad, good);
    let f = d.join("absurd.toml");
    std::fs::write(&f, bad).unwrap();
    let o = muav(&[
        "simulate",
        "--config",
        f.to_str().unwrap(),
        "--out",
        d.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("diverged at t = ") && e.contains("theta="),
        "{e}"
    );
    let csv = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
    assert!(
        csv.lines().count() > 100,
        "the samples up to the failure stay written"
    );
    assert!(!csv.contains("NaN"));
}

#[test]
fn lyapunov_run_that_loses_control_exits_1_and_keeps_its_spectrum() {
    let d = tmp("lost");
    let f = d.join("tumble.toml");
    // the arm swinging ±3 rad at 2.13 Hz flips the vehicle over at about 1.46 s
    std::fs::write(
        &f,
        r#"name = "tumbling-arm"
t_end = 3.0
[initial]
position = [1.0, 1.0, 1.0]
[references]
position = [1.0, 1.0, 1.0]
[controller]
coupling_compensation = false
joint_reference = [{ kind = "sine", amplitude = 3.0, frequency = 2.126155 }]
"#,
    )
    .unwrap();
    let out = d.join("out");
    let args = [
        "lyapunov",
        "--config",
        f.to_str().unwrap(),
        "--transient",
        "0",
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = muav(&args);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("lost control at t = 1.4") && e.contains("tilt"),
        "{e}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("spectrum.json")).unwrap()).unwrap();
    let t = s["lost_control"]["t"].as_f64().unwrap();
    assert_eq!(s["averaging_time"].as_f64(), Some(t));
    assert!(s["exponents"][0].as_f64().unwrap() > 0.0);
    // integrating on through the tumbling: no loss, the whole 3 s
    let mut through = args.to_vec();
    through.push("--through-lost-control");
    let o = muav(&through);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("spectrum.json")).unwrap()).unwrap();
    assert!(s["lost_control"].is_null());
    assert_eq!(s["averaging_time"].as_f64(), Some(3.0));
}

#[test]
fn lyapunov_linearize_and_sweep_write_their_outputs() {
    let d = tmp("ly");
    let o = muav(&[
        "lyapunov",
        "--system",
        "lorenz",
        "--t-end",
        "60",
        "--transient",
        "10",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("spectrum.json")).unwrap()).unwrap();
    for k in [
        "exponents",
        "sum",
        "kaplan_yorke_dimension",
        "history",
        "attribution",
    ] {
        assert!(s.get(k).is_some(), "{k}");
    }
    assert!(d.join("convergence.png").exists() && d.join("attribution.png").exists());
    // Lorenz's history is capped at 2000 points; `--history` sets the cap
    assert!(s["history"]["t"].as_array().unwrap().len() <= 2001);
    let h = d.join("history");
    let o = muav(&[
        "lyapunov",
        "--system",
        "lorenz",
        "--t-end",
        "40",
        "--transient",
        "10",
        "--history",
        "50",
        "--no-plots",
        "--out",
        h.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sh: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(h.join("spectrum.json")).unwrap()).unwrap();
    let n = sh["history"]["t"].as_array().unwrap().len();
    assert!((40..=51).contains(&n), "{n} history points");
    // every scheme is reachable from the command line; the Jacobian-free one has no trace
    let jf = d.join("jacobian-free");
    let o = muav(&[
        "lyapunov",
        "--system",
        "lorenz",
        "--scheme",
        "jacobian-free",
        "--t-end",
        "60",
        "--transient",
        "10",
        "--out",
        jf.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(jf.join("spectrum.json")).unwrap()).unwrap();
    assert!(s["trace_average"].is_null());
    assert!((s["sum"].as_f64().unwrap() + 13.6667).abs() < 1e-2);
    let o = muav(&["linearize", "--scenario", "lyapunov-hold"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["state_names"].as_array().unwrap().len(), 23);
    assert_eq!(v["eigenvalues"].as_array().unwrap().len(), 23);
    // a sharded sweep merges to the same grid as the whole
    let whole = d.join("whole");
    // (A = 3 rad at Ω = 13.36 rad/s flips the vehicle over at about 1.46 s)
    let args = [
        "--x",
        "amplitude:0:3:2",
        "--y",
        "frequency:0.5:13.358974358974359:2",
        "--t-end",
        "2",
    ];
    let mut a = vec!["sweep", "--out", whole.to_str().unwrap()];
    a.extend(args);
    assert!(muav(&a).status.success());
    let parts = d.join("parts");
    for s in ["0/2", "1/2"] {
        let mut a = vec!["sweep", "--shard", s, "--out", parts.to_str().unwrap()];
        a.extend(args);
        assert!(muav(&a).status.success());
    }
    let merged = d.join("merged");
    let o = muav(&[
        "sweep",
        "merge",
        parts.join("sweep_shard_0_of_2.csv").to_str().unwrap(),
        parts.join("sweep_shard_1_of_2.csv").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(whole.join("sweep.csv")).unwrap(),
        std::fs::read_to_string(merged.join("sweep.csv")).unwrap()
    );
    assert!(merged.join("heatmap.png").exists());
    // the cell that lost control says when; the others have no time
    let table = std::fs::read_to_string(merged.join("sweep.csv")).unwrap();
    let mut lines = table.lines();
    assert!(lines.next().unwrap().ends_with(",lambda1,lost_control_s"));
    let lost: Vec<&str> = lines.map(|l| l.rsplit(',').next().unwrap()).collect();
    assert_eq!(lost.len(), 4);
    assert!(lost[..3].iter().all(|t| t.is_empty()), "{lost:?}");
    let t: f64 = lost[3].parse().unwrap();
    assert!((1.4..1.5).contains(&t), "{t}");
    // a missing shard is an error naming the missing cell
    let o = muav(&[
        "sweep",
        "merge",
        parts.join("sweep_shard_0_of_2.csv").to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_input_error(&o, "missing");
    // a shard cut off mid-row (a killed job) is named, not merged
    let shard = parts.join("sweep_shard_1_of_2.csv");
    let text = std::fs::read_to_string(&shard).unwrap();
    std::fs::write(&shard, &text[..text.len() - 3]).unwrap();
    let o = muav(&[
        "sweep",
        "merge",
        parts.join("sweep_shard_0_of_2.csv").to_str().unwrap(),
        shard.to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_input_error(&o, "line 3 is incomplete");
}

#[test]
fn linearize_at_the_contact_equilibrium_and_at_a_given_state() {
    let o = muav(&["linearize", "--scenario", "force-tracking", "--at-end"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["t"].as_f64(), Some(20.0));
    let eig = v["eigenvalues"].as_array().unwrap();
    assert!(eig.iter().all(|e| e[0].as_f64().unwrap() < 0.0), "{eig:?}");
    // the same state from a file gives the same Jacobian
    let d = tmp("linearize");
    let state = d.join("state.json");
    let doc = serde_json::json!({"t": 20.0, "state": v["state"]});
    std::fs::write(&state, doc.to_string()).unwrap();
    let s = state.to_str().unwrap();
    let o = muav(&["linearize", "--scenario", "force-tracking", "--state", s]);
    let w: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // (JSON numbers read back to within an ulp)
    let flat = |v: &serde_json::Value| -> Vec<f64> {
        v["jacobian"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
            .collect()
    };
    for (a, b) in flat(&w).iter().zip(flat(&v)) {
        assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
    }
    // a state of the wrong length, or not JSON, is an input error
    std::fs::write(&state, "[1.0, 2.0]").unwrap();
    let o = muav(&["linearize", "--scenario", "force-tracking", "--state", s]);
    assert_input_error(&o, "--state");
    std::fs::write(&state, "{").unwrap();
    let o = muav(&["linearize", "--scenario", "force-tracking", "--state", s]);
    assert_input_error(&o, "--state");
    let o = muav(&["linearize", "--system", "lorenz", "--at-end"]);
    assert_input_error(&o, "--at-end");
}

#[test]
fn force_tracking_off_the_paper_numbers_warns_once() {
    let d = tmp("warn");
    let cfg = d.join("f.toml");
    let o = muav(&["config", "default", "--scenario", "force-tracking"]);
    let text = String::from_utf8_lossy(&o.stdout)
        .replace("force_reference = 1.0", "force_reference = 0.5");
    std::fs::write(&cfg, text).unwrap();
    let out = d.join("out");
    let o = muav(&[
        "simulate",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
        "--t-end",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    let w: Vec<&str> = e.lines().filter(|l| l.contains("force_integral")).collect();
    assert_eq!(w.len(), 1, "{e}");
    assert!(w[0].contains("0.9310"), "{e}");
}
