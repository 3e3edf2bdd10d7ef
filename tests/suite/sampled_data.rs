//! Sampled-data control: the command computed at the sample instants and held in between
//! (zero-order hold) approaches the continuous loop as the rate grows, and is exactly constant
//! between samples.

use muav::analysis::Target;
use muav::error::Error;
use muav::scenario::{Scenario, Summary, TimeSeries, builtin, simulate};

fn run(sc: &Scenario) -> (Summary, TimeSeries) {
    let mut ts = TimeSeries::new(muav::scenario::timeseries_columns(
        &sc.closed_loop(None).unwrap(),
    ));
    let r = simulate(sc, None, Some(&mut ts)).unwrap();
    (r.summary, ts)
}

fn at_rate(name: &str, rate: f64) -> Scenario {
    let mut sc = builtin(name).unwrap();
    sc.system.options.rate = rate;
    sc
}

#[test]
fn at_one_kilohertz_the_paper_scenarios_stay_within_one_percent_of_the_continuous_loop() {
    for name in ["trajectory-tracking", "force-tracking"] {
        let (c, _) = run(&at_rate(name, 0.0));
        let (s, _) = run(&at_rate(name, 1000.0));
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        assert!(
            rel(s.contact_force_final, c.contact_force_final) < 0.01,
            "{name}: force {} vs {}",
            s.contact_force_final,
            c.contact_force_final
        );
        assert!(rel(s.pitch_final, c.pitch_final) < 0.01, "{name}: pitch");
        assert!(rel(s.pitch_rms, c.pitch_rms) < 0.01, "{name}: pitch rms");
        assert!(
            rel(s.max_position_error, c.max_position_error) < 0.01,
            "{name}: position error {} vs {}",
            s.max_position_error,
            c.max_position_error
        );
        let onset = (s.contact_onset_s.unwrap() - c.contact_onset_s.unwrap()).abs();
        assert!(onset < 1e-3, "{name}: onset moved by {onset} s");
    }
}

#[test]
fn the_held_command_is_constant_between_samples_and_changes_at_them() {
    let rate = 50.0;
    let mut sc = at_rate("trajectory-tracking", rate);
    sc.t_end = 1.0;
    // output times that fall between the sample instants
    sc.output_rate = 730.0;
    let (_, ts) = run(&sc);
    let (t, u1) = (ts.column("t").unwrap(), ts.column("U1").unwrap());
    assert_eq!(t.len(), u1.len());
    assert!(t.len() > 700);
    // rows strictly inside a sample period show that period's command exactly
    let period = |t: f64| (t * rate).floor() as i64;
    let inside = |t: f64| (t * rate - (t * rate).round()).abs() > 1e-9;
    let mut changes = 0;
    for k in 1..t.len() {
        if !(inside(t[k]) && inside(t[k - 1])) {
            continue;
        }
        if period(t[k]) == period(t[k - 1]) {
            assert_eq!(
                u1[k],
                u1[k - 1],
                "U1 changed within a period at t = {}",
                t[k]
            );
        } else if u1[k] != u1[k - 1] {
            changes += 1;
        }
    }
    assert!(
        changes > 30,
        "the command changed at {changes} of 49 samples"
    );
}

#[test]
fn a_negative_rate_is_refused_naming_it_and_a_sampled_loop_linearizes_over_its_period() {
    let sc = at_rate("trajectory-tracking", -1.0);
    match sc.closed_loop(None) {
        Err(Error::Input { field, .. }) => assert_eq!(field, "controller.rate"),
        other => panic!("expected an input error, got {other:?}"),
    }
    // a sampled loop is linearized over its period map: the Floquet multipliers
    let target = Target::ClosedLoop(Box::new(at_rate("lyapunov-hold", 100.0)));
    let lin = target.linearize().unwrap();
    let f = lin.floquet.expect("a sampled loop has Floquet multipliers");
    assert_eq!((f.period, lin.eigenvalues.len()), (0.01, 0));
    assert_eq!(f.moduli.len(), lin.jacobian.len());
}
