//! Event location on the dense output: accuracy of located times, direction filtering,
//! Stop versus Restart, no re-trigger at a root, and discontinuous right-hand sides
//! handled by Restart (bilinear spring) or by Stop + state reset (bouncing ball).

use muav::ode::{
    Control, Direction, Dopri5, Event, EventAction, OdeError, Options, StepView, StopReason,
};
use std::cell::Cell;
use std::f64::consts::PI;

fn oscillator(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    dy[0] = y[1];
    dy[1] = -y[0];
    Ok(())
}

const G: f64 = 9.81;

fn projectile(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    dy[0] = y[1];
    dy[1] = -G;
    Ok(())
}

/// Projectile launched upwards at 10 m/s: lands at t = 2 v0 / g. The solution is quadratic,
/// so the integrator is exact up to round-off and the located time tests the root finder.
#[test]
fn projectile_landing_time() {
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-6));
    let mut y = [0.0, 10.0];
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Falling,
        EventAction::Stop,
    )];
    let out = solver
        .integrate(&mut projectile, 0.0, &mut y, 10.0, &mut events, &mut ())
        .unwrap();
    let t_land = 2.0 * 10.0 / G;
    assert_eq!(out.reason, StopReason::Event { index: 0 });
    assert_eq!(out.fired, vec![(0, out.t)]);
    assert!((out.t - t_land).abs() < 1e-12, "{:e}", out.t - t_land);
    assert!(y[0].abs() < 1e-11 && (y[1] + 10.0).abs() < 1e-11, "{y:?}");
}

/// cos t crosses zero at pi/2 (falling) and 3 pi/2 (rising).
#[test]
fn zero_crossing_of_cosine_to_1e_10() {
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-12));
    let mut y = [1.0, 0.0];
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Either,
        EventAction::Stop,
    )];
    let out = solver
        .integrate(&mut oscillator, 0.0, &mut y, 10.0, &mut events, &mut ())
        .unwrap();
    assert!((out.t - PI / 2.0).abs() < 1e-10, "{:e}", out.t - PI / 2.0);
    assert!(y[0].abs() < 1e-10 && (y[1] + 1.0).abs() < 1e-10);
    // Continue from the event with the same event: no re-trigger at pi/2, next at 3 pi/2.
    let t = out.t;
    let out = solver
        .integrate(&mut oscillator, t, &mut y, 10.0, &mut events, &mut ())
        .unwrap();
    assert_eq!(out.reason, StopReason::Event { index: 0 });
    assert!((out.t - 1.5 * PI).abs() < 1e-10, "{}", out.t);
}

/// Restart events with direction filtering: over [0, 20], cos t has falling zeros at
/// pi/2 + 2k pi and rising zeros at 3pi/2 + 2k pi.
#[test]
fn direction_filtering_and_restart() {
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-11));
    let mut y = [1.0, 0.0];
    let mut events = [
        Event::new(|_t, y| y[0], Direction::Rising, EventAction::Restart),
        Event::new(|_t, y| y[0], Direction::Falling, EventAction::Restart),
        Event::new(|_t, y| y[0], Direction::Either, EventAction::Restart),
    ];
    let mut cut_steps = Vec::new();
    let mut observer = |s: &StepView| {
        if !s.fired_events().is_empty() {
            cut_steps.push((s.t_new, s.fired_events().to_vec()));
            assert!(s.y_new[0].abs() < 1e-9);
        }
        Control::Continue
    };
    let out = solver
        .integrate(
            &mut oscillator,
            0.0,
            &mut y,
            20.0,
            &mut events,
            &mut observer,
        )
        .unwrap();
    assert_eq!(out.reason, StopReason::Finished);
    assert_eq!(out.t, 20.0);
    let times = |index: usize| -> Vec<f64> {
        out.fired
            .iter()
            .filter(|f| f.0 == index)
            .map(|f| f.1)
            .collect()
    };
    let rising: Vec<f64> = (0..3).map(|k| 1.5 * PI + 2.0 * PI * k as f64).collect();
    let falling: Vec<f64> = (0..3).map(|k| 0.5 * PI + 2.0 * PI * k as f64).collect();
    let close = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9)
    };
    assert!(close(&times(0), &rising), "{:?}", times(0));
    assert!(close(&times(1), &falling), "{:?}", times(1));
    let mut either: Vec<f64> = (0..6).map(|k| 0.5 * PI + PI * k as f64).collect();
    either.sort_by(f64::total_cmp);
    assert!(close(&times(2), &either), "{:?}", times(2));
    // Each crossing fires its direction's event and the Either event together, once.
    assert_eq!(out.fired.len(), 12);
    assert_eq!(cut_steps.len(), 6);
    assert!(
        cut_steps
            .iter()
            .all(|(_, ev)| ev.len() == 2 && ev.contains(&2))
    );
    // Restarts do not spoil accuracy.
    assert!((y[0] - 20f64.cos()).abs() < 1e-9 && (y[1] + 20f64.sin()).abs() < 1e-9);
    // Each restart costs one extra evaluation beyond the 6 per step (+2 at the start).
    let st = out.stats;
    assert_eq!(st.rhs_evals, 2 + 6 * st.steps() + 6);
}

/// Two events in one (large) step fire in time order, each cutting the step.
#[test]
fn earliest_event_fires_first() {
    let options = Options {
        h0: Some(2.0),
        ..Options::with_tolerance(1e-3)
    };
    let mut solver = Dopri5::new(2, options);
    let mut y = [1.0, 0.0];
    let mut events = [
        Event::new(|_t, y| y[0], Direction::Falling, EventAction::Restart),
        Event::new(|_t, y| y[0] - 0.5, Direction::Falling, EventAction::Restart),
    ];
    let out = solver
        .integrate(&mut oscillator, 0.0, &mut y, 2.0, &mut events, &mut ())
        .unwrap();
    assert_eq!(out.fired.len(), 2);
    assert_eq!(out.fired[0].0, 1);
    assert_eq!(out.fired[1].0, 0);
    assert!((out.fired[0].1 - PI / 3.0).abs() < 1e-2);
    assert!((out.fired[1].1 - PI / 2.0).abs() < 1e-2);
}

/// Starting exactly on a root (g = 0) and numerically on it with the wrong sign: no event
/// at the start point; the next genuine crossing does fire.
#[test]
fn no_retrigger_when_starting_on_a_root() {
    // Exactly zero: x(t0) = 0 moving down (state of cos at pi/2); Either event.
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-12));
    let mut y = [0.0, -1.0];
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Either,
        EventAction::Stop,
    )];
    let out = solver
        .integrate(&mut oscillator, 0.0, &mut y, 10.0, &mut events, &mut ())
        .unwrap();
    assert!((out.t - PI).abs() < 1e-10, "{}", out.t);

    // Numerically zero on the wrong side: x = -1e-17 moving up, Rising event. The crossing
    // at t = 1e-17 is the start point itself and must not fire; the next rising zero is at
    // 2 pi.
    let mut y = [-1e-17, 1.0];
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Rising,
        EventAction::Stop,
    )];
    let out = solver
        .integrate(&mut oscillator, 0.0, &mut y, 10.0, &mut events, &mut ())
        .unwrap();
    assert!((out.t - 2.0 * PI).abs() < 1e-10, "{}", out.t);

    // Direction-aware: on the root moving *away* in the other direction, the event of that
    // other direction fires half a period later, not at the start.
    let mut y = [0.0, 1.0];
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Falling,
        EventAction::Restart,
    )];
    let out = solver
        .integrate(&mut oscillator, 0.0, &mut y, 4.0, &mut events, &mut ())
        .unwrap();
    assert_eq!(out.fired.len(), 1);
    assert!((out.fired[0].1 - PI).abs() < 1e-10);
}

/// Piecewise-linear (bilinear) spring x'' = -k(x) x with k = 1 for x > 0 and k = 4 for
/// x < 0: a discontinuous right-hand side. Starting at x = 0, v = 1, the exact solution
/// alternates half-sines: zeros at pi, pi + pi/2, 2 pi + pi/2, ... (period 3pi/2), and the
/// state returns to (0, 1) every period. The mode is switched by the observer when a
/// Restart event cuts a step, and the restart re-evaluates the right-hand side in the new
/// mode.
#[test]
fn bilinear_spring_with_restart_events() {
    let positive = Cell::new(true);
    let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        let k = if positive.get() { 1.0 } else { 4.0 };
        dy[0] = y[1];
        dy[1] = -k * y[0];
        Ok(())
    };
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Either,
        EventAction::Restart,
    )];
    let mut observer = |s: &StepView| {
        if !s.fired_events().is_empty() {
            positive.set(s.y_new[1] > 0.0);
        }
        Control::Continue
    };
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-11));
    let mut y = [0.0, 1.0];
    let periods = 4;
    let t_end = periods as f64 * 1.5 * PI;
    let out = solver
        .integrate(
            &mut rhs,
            0.0,
            &mut y,
            t_end - 0.1,
            &mut events,
            &mut observer,
        )
        .unwrap();
    let expected: Vec<f64> = (1..2 * periods)
        .map(|n| (n / 2) as f64 * 1.5 * PI + if n % 2 == 1 { PI } else { 0.0 })
        .collect();
    let got: Vec<f64> = out.fired.iter().map(|f| f.1).collect();
    assert_eq!(got.len(), expected.len(), "{got:?}");
    for (g, e) in got.iter().zip(&expected) {
        assert!((g - e).abs() < 1e-9, "{got:?} vs {expected:?}");
    }
    // 0.1 before the end of the 4th period: in the k = 4 half, x = -sin(2 * 0.1) / 2.
    assert!((y[0] + (0.2f64).sin() / 2.0).abs() < 1e-9, "{y:?}");
    assert!((y[1] - (0.2f64).cos()).abs() < 1e-9, "{y:?}");
}

/// Bouncing ball with restitution e: Stop at each impact, reverse and scale the velocity,
/// integrate on. Impact times from h0 = 1: t1 = sqrt(2 h0 / g), then intervals
/// 2 e^k v1 / g with v1 = sqrt(2 g h0).
#[test]
fn bouncing_ball_with_stop_and_reset() {
    let e = 0.8;
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-10));
    let mut y = [1.0, 0.0];
    let mut t = 0.0;
    let mut impacts = Vec::new();
    let mut events = [Event::new(
        |_t, y| y[0],
        Direction::Falling,
        EventAction::Stop,
    )];
    for _ in 0..6 {
        let out = solver
            .integrate(&mut projectile, t, &mut y, 10.0, &mut events, &mut ())
            .unwrap();
        assert_eq!(out.reason, StopReason::Event { index: 0 });
        t = out.t;
        impacts.push(t);
        y[1] *= -e;
    }
    let v1 = (2.0 * G).sqrt();
    let mut expected = vec![(2.0 / G).sqrt()];
    for k in 1..6 {
        let prev = expected[k - 1];
        expected.push(prev + 2.0 * e.powi(k as i32) * v1 / G);
    }
    for (a, b) in impacts.iter().zip(&expected) {
        assert!((a - b).abs() < 1e-11, "{impacts:?} vs {expected:?}");
    }
}

#[test]
fn non_finite_event_function_is_an_error() {
    let mut solver = Dopri5::new(2, Options::default());
    let mut y = [1.0, 0.0];
    let mut events = [Event::new(
        |t, _y| if t > 1.0 { f64::NAN } else { 1.0 },
        Direction::Either,
        EventAction::Stop,
    )];
    let err = solver
        .integrate(&mut oscillator, 0.0, &mut y, 5.0, &mut events, &mut ())
        .unwrap_err();
    match err {
        OdeError::EventNonFinite { index: 0, t, .. } => assert!(t > 1.0),
        e => panic!("unexpected {e}"),
    }
}

/// An event at (or within round-off of) t_end: the integration ends at t_end exactly, with
/// the event recorded, and no negligible last step (which would underflow) is attempted.
#[test]
fn restart_event_at_the_end_point() {
    let mut ramp = |_t: f64, _y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        dy[0] = 1.0;
        Ok(())
    };
    // (The computed y(1) is 1 - 2.2e-16, so y = 1 itself is never crossed; a time event
    // g = t - 1 has its root exactly at t_end.)
    for level in [1.0 - 1e-15, 1.0 - 1e-14, 1.0 - 1e-9, 1.0] {
        let mut solver = Dopri5::new(1, Options::default());
        let mut y = [0.0];
        let mut events = [Event::new(
            move |t, y| if level == 1.0 { t - 1.0 } else { y[0] - level },
            Direction::Rising,
            EventAction::Restart,
        )];
        let out = solver
            .integrate(&mut ramp, 0.0, &mut y, 1.0, &mut events, &mut ())
            .unwrap();
        assert_eq!(out.reason, StopReason::Finished);
        assert_eq!(out.t, 1.0);
        assert_eq!(out.fired.len(), 1, "level {level}: y = {:e}", y[0] - 1.0);
        assert!((out.fired[0].1 - level).abs() < 1e-12, "{:?}", out.fired);
        assert!((y[0] - 1.0).abs() < 1e-14);
    }
}

/// Bilinear spring with the stiffness chosen from the sign of x (no mode).
fn sign_switched_spring(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    let k = if y[0] >= 0.0 { 1.0 } else { 4.0 };
    dy[0] = y[1];
    dy[1] = -k * y[0];
    Ok(())
}

/// The same bilinear spring with the stiffness chosen from the sign of x inside the
/// right-hand side (no mode): steps straddling a switch are cut down by the error control
/// and the Restart events re-evaluate f at each switch. Accuracy is limited by the kink
/// inside the straddling steps, yet close to the tolerance. Whether events beat no events
/// at one tolerance depends on where the steps happen to straddle the kinks (at 1e-10 a
/// one-ulp change in the step-size factor swings the error with events tenfold), so the
/// comparison is over four tolerances: better on the whole (geometric mean of the ratios;
/// measured 3–10 times better from 1e-8 to 1e-11, e.g. 5.9e-9 against 4.1e-8 at 1e-10).
#[test]
fn bilinear_spring_switching_on_the_sign_of_x() {
    let periods = 4;
    let t_end = periods as f64 * 1.5 * PI - 0.1;
    let run = |tol: f64, events: &mut [Event]| {
        let mut solver = Dopri5::new(2, Options::with_tolerance(tol));
        let mut y = [0.0, 1.0];
        let out = solver
            .integrate(
                &mut sign_switched_spring,
                0.0,
                &mut y,
                t_end,
                events,
                &mut (),
            )
            .unwrap();
        let err = (y[0] + (0.2f64).sin() / 2.0)
            .abs()
            .max((y[1] - (0.2f64).cos()).abs());
        (err, out)
    };
    let mut log_ratio = 0.0;
    let tolerances = [1e-8, 1e-9, 1e-10, 1e-11];
    for tol in tolerances {
        let mut events = [Event::new(
            |_t, y| y[0],
            Direction::Either,
            EventAction::Restart,
        )];
        let (err, out) = run(tol, &mut events);
        let (err_plain, plain) = run(tol, &mut []);
        eprintln!(
            "tol {tol:e}: error {err:e} with events ({} steps), {err_plain:e} without ({} steps)",
            out.stats.accepted, plain.stats.accepted
        );
        assert_eq!(out.fired.len(), 2 * periods - 1);
        assert!(err < 1e3 * tol && err_plain < 1e4 * tol, "tol {tol:e}");
        log_ratio += (err / err_plain).ln();
    }
    assert!(
        log_ratio < 0.0,
        "events do not pay on the whole: {log_ratio}"
    );
}
