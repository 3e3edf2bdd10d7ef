//! `muav optimize` as a user meets it: the built-in reach planned, its files written, the
//! plan flown in the continuous plant; bad `[optimal_control]` input is one line, exit 2.

use crate::cli::{assert_input_error, muav, tmp};

#[test]
fn optimize_reach_converges_to_its_tip_target_and_flies_close_to_the_plan() {
    let d = tmp("optimize");
    let o = muav(&[
        "optimize",
        "--scenario",
        "optimize-reach",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("solution.json")).unwrap()).unwrap();
    assert_eq!(s["stop_reason"], "converged", "{s}");
    let sc = muav::scenario::builtin("optimize-reach").unwrap();
    let oc = sc.optimal_control.unwrap();
    let target = match &oc.costs[3].target {
        Some(muav::optimal_control::ValuesSpec::List(v)) => v.clone(),
        t => panic!("{t:?}"),
    };
    let tip: Vec<f64> = (0..3)
        .map(|k| s["tip_final"][k].as_f64().unwrap())
        .collect();
    let err = (0..3)
        .map(|k| (tip[k] - target[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(err < 1e-3, "terminal tip error {err} m");
    // the cost terms add up to the cost; the history has one entry per iteration
    let terms: f64 = s["cost_terms"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_f64().unwrap())
        .sum();
    let cost = s["cost"].as_f64().unwrap();
    assert!((terms - cost).abs() < 1e-9 * cost, "{terms} vs {cost}");
    assert_eq!(
        s["history"].as_array().unwrap().len() as u64,
        s["iterations"].as_u64().unwrap()
    );
    // the feedback law keeps the continuous plant near the plan (what remains is the
    // discretisation error of the 30-ms Euler knots)
    let dev = s["resimulation"]["max_tip_deviation_m"].as_f64().unwrap();
    assert!(dev < 0.02, "flown tip deviates {dev} m");
    let csv = std::fs::read_to_string(d.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 34);
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .starts_with("t,phi,theta,psi,x,y,z,a,")
    );
    assert!(d.join("plan.png").exists());
    // warm-started from its own plan, the solver stops at once
    let warm = d.join("warm");
    let guess = d.join("trajectory.csv");
    let o = muav(&[
        "optimize",
        "--scenario",
        "optimize-reach",
        "--guess",
        guess.to_str().unwrap(),
        "--out",
        warm.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let w: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(warm.join("solution.json")).unwrap())
            .unwrap();
    assert_eq!(w["stop_reason"], "converged");
    assert!(
        w["iterations"].as_u64().unwrap() <= 2,
        "{}",
        w["iterations"]
    );
    assert!((w["cost"].as_f64().unwrap() - cost).abs() < 1e-9 * cost);
}

#[test]
fn bad_optimal_control_input_is_one_line_naming_the_field() {
    let d = tmp("optimize-bad");
    let base = "name = \"bad\"\nt_end = 1.0\n[initial]\nposition = [1.0, 1.0, 1.0]\n\
                [references]\nposition = [1.0, 1.0, 1.0]\n[controller]\n";
    let cases = [
        (
            "[optimal_control]\nknots = 3\ndt = 0.03\nknot = 3\ncosts = []\n",
            "knot",
        ),
        (
            "[optimal_control]\nknots = 3\ndt = 0.03\ncosts = [{ kind = \"tip_position\", terminal_weight = 1.0 }]\n",
            "optimal_control.costs.0.target",
        ),
        (
            "[optimal_control]\nknots = 3\ndt = 0.03\ncosts = [{ kind = \"tip\", weight = 1.0 }]\n",
            "optimal_control.costs.0.kind",
        ),
        (
            "[optimal_control]\nknots = 3\ndt = -0.03\ncosts = [{ kind = \"control\" }]\n",
            "optimal_control.dt",
        ),
        (
            "[optimal_control]\nknots = 3\ndt = 0.03\ncosts = [{ kind = \"control\", terminal_weight = 1.0 }]\n",
            "optimal_control.costs.0.terminal_weight",
        ),
        ("", "optimal_control"),
    ];
    for (i, (section, needle)) in cases.iter().enumerate() {
        let f = d.join(format!("bad{i}.toml"));
        std::fs::write(&f, format!("{base}{section}")).unwrap();
        let o = muav(&[
            "optimize",
            "--config",
            f.to_str().unwrap(),
            "--out",
            d.to_str().unwrap(),
        ]);
        assert_input_error(&o, needle);
    }
}
