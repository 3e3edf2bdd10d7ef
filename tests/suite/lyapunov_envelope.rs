//! Runs that leave the system's envelope (the vehicle loses control) end there, with
//! finite-time exponents up to that time, in every tangent scheme; the vehicle's envelope
//! is the simulator's divergence test.

use muav::analysis::sweep::{self, Axis, Sweep, cell_options};
use muav::error::Error;
use muav::lyapunov::*;
use muav::scalar::Scalar;

/// `x' = x, y' = −2 y`, out of its envelope once |x| > 10.
struct Saddle;

impl GenericRhs for Saddle {
    type Workspace<T: Scalar> = ();
    fn workspace<T: Scalar>(&self) {}
    fn dim(&self) -> usize {
        2
    }
    fn eval<T: Scalar>(&self, _t: f64, x: &[T], dx: &mut [T], _ws: &mut ()) -> Result<(), String> {
        dx[0] = x[0];
        dx[1] = x[1] * -2.0;
        Ok(())
    }
    fn envelope(&self) -> Option<EnvelopeTest> {
        Some(Box::new(|_t, x: &[f64]| {
            (x[0].abs() > 10.0).then(|| format!("|x| = {} > 10", x[0]))
        }))
    }
}

fn options(scheme: TangentScheme) -> LyapunovOptions {
    LyapunovOptions {
        t_end: 10.0,
        transient: 0.0,
        dt_qr: 0.01,
        rtol: 1e-9,
        atol: 1e-9,
        tangent_rtol: Some(1e-9),
        tangent_atol: Some(1e-9),
        tangent_scheme: scheme,
        clv: false,
        ..LyapunovOptions::default()
    }
}

#[test]
fn a_run_ends_at_the_first_step_outside_the_envelope_in_every_scheme() {
    let x0 = [1.0, 1.0];
    let leaves = 10f64.ln();
    for scheme in [
        TangentScheme::Augmented,
        TangentScheme::Magnus,
        TangentScheme::JacobianFree,
    ] {
        let o = options(scheme);
        let s = lyapunov_spectrum(&mut AdSystem::new(Saddle), &x0, &o).unwrap();
        let lost = s
            .lost_control
            .as_ref()
            .expect("the run leaves the envelope");
        println!(
            "{scheme:?}: left at {} ({}), {:?}",
            lost.t, lost.reason, s.exponents
        );
        // the first accepted step end past ln 10, within one (short) step of it
        assert!(lost.t > leaves && lost.t < leaves + 0.2, "{}", lost.t);
        assert!(lost.reason.contains("> 10"));
        // averaged up to there; the history ends there too
        assert_eq!(s.averaging_time, lost.t);
        assert_eq!(s.history.t.last().copied(), Some(lost.t));
        // Liouville: ln det Y / t = tr J = −1 over any window, however short
        assert!((s.sum + 1.0).abs() < 1e-6, "{scheme:?}: sum {}", s.sum);
        // the growing direction dominates from the start (up to the initial vector's
        // share in it, ln|y₀| / t)
        assert!(
            s.exponents[0] > 0.5 && s.exponents[1] < -1.5,
            "{:?}",
            s.exponents
        );
        // integrating on instead: to t_end, and the exact exponents
        let through = LyapunovOptions {
            stop_at_envelope: false,
            ..o
        };
        let s = lyapunov_spectrum(&mut AdSystem::new(Saddle), &x0, &through).unwrap();
        assert!(s.lost_control.is_none());
        assert_eq!(s.averaging_time, 10.0);
        assert!((s.exponents[0] - 1.0).abs() < 0.05 && (s.exponents[1] + 2.0).abs() < 0.05);
    }
}

#[test]
fn leaving_the_envelope_within_the_transient_leaves_no_exponents() {
    let o = LyapunovOptions {
        transient: 5.0,
        ..options(TangentScheme::JacobianFree)
    };
    match lyapunov_spectrum(&mut AdSystem::new(Saddle), &[1.0, 1.0], &o) {
        Err(e @ Error::Diverged { .. }) => {
            let m = e.to_string();
            assert!(m.contains("envelope") && m.contains("transient"), "{m}")
        }
        other => panic!("expected a diverged run, got {other:?}"),
    }
}

/// The time in a simulator divergence message "simulation diverged at t = … s".
fn diverged_at(e: &Error) -> f64 {
    let m = e.to_string();
    let rest = m.split("at t = ").nth(1).expect("a time");
    rest.split(' ').next().unwrap().parse().unwrap()
}

/// Ω of the default map's cell A = 3 rad, Ω = 13.36 rad/s, whose arm swing flips the
/// vehicle over at about 1.46 s.
const FLIP_OMEGA: f64 = 0.5 + 29.5 * 17.0 / 39.0;

/// That cell of a map over `base`, ending where the vehicle loses control if `stop`.
fn flipping_cell(base: &muav::scenario::Scenario, stop: bool) -> sweep::Cell {
    let sweep = Sweep {
        base: base.clone(),
        x: Axis::parse("amplitude:3:3:1", "x").unwrap(),
        y: Axis::parse(&format!("frequency:{FLIP_OMEGA}:{FLIP_OMEGA}:1"), "y").unwrap(),
        options: LyapunovOptions {
            stop_at_envelope: stop,
            ..cell_options(20.0, 0.0, 0.01, 1)
        },
    };
    sweep.cell(0, 0).unwrap()
}

/// The simulator's run of that cell at the sweep's state tolerance: its divergence.
fn flipping_simulation(mut base: muav::scenario::Scenario) -> Error {
    sweep::apply_parameter(&mut base, "amplitude", 3.0).unwrap();
    sweep::apply_parameter(&mut base, "frequency", FLIP_OMEGA).unwrap();
    base.solver.rtol = 2e-5;
    base.solver.atol = 2e-5;
    let e = muav::scenario::simulate(&base, None, None).unwrap_err();
    assert!(matches!(e, Error::Diverged { .. }), "{e}");
    e
}

#[test]
fn a_sweep_cell_loses_control_where_the_simulator_diverges() {
    // The sweep cell's state integration (DOPRI5 at 2e-5) is the simulator's at the same
    // tolerances, so both stop at the same step end.
    let base = muav::scenario::builtin("lyapunov-sine").unwrap();
    let cell = flipping_cell(&base, true);
    let lost = cell.lost_control.expect("this cell loses control");
    let e = flipping_simulation(base.clone());
    println!(
        "sweep cell lost control at {lost}, λ1 {:?}; simulator: {e}",
        cell.exponents
    );
    assert!((lost - diverged_at(&e)).abs() < 1e-6, "{lost} vs {e}");
    // the finite-time exponent of a vehicle flipping over is large and positive
    assert!(cell.exponents[0] > 0.3, "{:?}", cell.exponents);
    let row = cell.csv_row(1);
    assert_eq!(row.last().copied().flatten(), Some(lost));

    // integrating on: 20 s of tumbling, no loss reported
    let through = flipping_cell(&base, false);
    assert!(through.lost_control.is_none());
    assert_eq!(through.csv_row(1).last().copied(), Some(None));
}

#[test]
fn a_stable_cell_keeps_control() {
    let sweep = Sweep {
        base: muav::scenario::builtin("lyapunov-sine").unwrap(),
        x: Axis::parse("amplitude:0.5:0.5:1", "x").unwrap(),
        y: Axis::parse("frequency:5:5:1", "y").unwrap(),
        options: cell_options(20.0, 0.0, 0.01, 1),
    };
    let cell = sweep.cell(0, 0).unwrap();
    assert!(cell.lost_control.is_none());
    assert!(cell.exponents[0] < 0.0);
}

#[test]
fn a_tighter_envelope_moves_the_loss_of_control_earlier_in_both_tools() {
    // The flipping cell with max_tilt 0.6 rad instead of 1.45: the same trajectory, so it
    // leaves the smaller envelope first, and the simulator and the sweep cell still agree
    // on the step end where it does.
    let loss = |max_tilt: f64| {
        let mut base = muav::scenario::builtin("lyapunov-sine").unwrap();
        base.system.envelope.max_tilt = max_tilt;
        let lost = flipping_cell(&base, true)
            .lost_control
            .expect("loses control");
        let e = flipping_simulation(base);
        assert!(
            e.to_string()
                .contains(&format!("tilt beyond {max_tilt} rad")),
            "{e}"
        );
        assert!((lost - diverged_at(&e)).abs() < 1e-6, "{lost} vs {e}");
        lost
    };
    let (wide, tight) = (loss(1.45), loss(0.6));
    println!("lost control at {wide} s (1.45 rad), {tight} s (0.6 rad)");
    assert!(tight < wide, "{tight} vs {wide}");
}

#[test]
fn a_scenario_file_sets_the_envelope() {
    let sc = muav::scenario::builtin("lyapunov-sine").unwrap();
    let text = muav::scenario::scenario_file(&sc)
        .replace("max_tilt = 1.45", "max_tilt = 0.6")
        .replace("max_position_error = 100.0", "max_position_error = 5.0");
    let (loaded, _) =
        muav::scenario::load_scenario(&text, std::path::Path::new("sine.toml")).unwrap();
    assert_eq!(loaded.system.envelope.max_tilt, 0.6);
    assert_eq!(loaded.system.envelope.max_position_error, 5.0);
    assert_eq!(
        loaded.closed_loop(None).unwrap().envelope_limits,
        loaded.system.envelope
    );
    // without the table: the defaults
    let start = text.find("[envelope]").unwrap();
    let end = start + text[start..].find("\n\n").unwrap();
    let without = format!("{}{}", &text[..start], &text[end..]);
    let (loaded, _) =
        muav::scenario::load_scenario(&without, std::path::Path::new("sine.toml")).unwrap();
    assert_eq!(
        loaded.system.envelope,
        muav::closed_loop::EnvelopeLimits::default()
    );
}
