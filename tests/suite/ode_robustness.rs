//! Failures are errors with time and state (never panics or silent NaN), invalid input is
//! rejected with a named cause, and the fixed-rate sampler emits exactly the expected times.

use muav::ode::{
    Control, Dopri5, Event, OdeError, Options, Sampler, StepView, StopReason, Tolerance,
};
use muav::ode::{Direction, EventAction};

fn decay(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    dy[0] = -y[0];
    Ok(())
}

#[test]
fn rhs_error_is_reported_with_time() {
    let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        if t > 0.5 {
            return Err("actuator model out of range".into());
        }
        dy[0] = -y[0];
        Ok(())
    };
    let mut solver = Dopri5::new(1, Options::default());
    let mut y = [1.0];
    let err = solver
        .integrate(&mut rhs, 0.0, &mut y, 1.0, &mut [], &mut ())
        .unwrap_err();
    let OdeError::Rhs { t, ref message } = err else {
        panic!("unexpected {err}");
    };
    assert!(t > 0.5 && t < 1.0);
    assert_eq!(message, "actuator model out of range");
    let text = err.to_string();
    assert!(
        text.contains(&format!("t = {t}")) && text.contains("actuator"),
        "{text}"
    );
    // y holds the last accepted state, which is accurate; stats are available.
    assert!((y[0] - (-0.5f64).exp()).abs() < 0.2 && y[0].is_finite());
    assert!(solver.stats().rhs_evals > 10 && solver.stats().accepted > 0);
    assert_eq!(err.time(), Some(t));
}

#[test]
fn nan_derivative_is_an_error_with_the_last_good_state() {
    let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        dy[0] = if t > 1.0 { f64::NAN } else { -y[0] };
        Ok(())
    };
    let mut solver = Dopri5::new(1, Options::with_tolerance(1e-10));
    let mut y = [1.0];
    let err = solver
        .integrate(&mut rhs, 0.0, &mut y, 2.0, &mut [], &mut ())
        .unwrap_err();
    let OdeError::NonFinite { t, y: ref ye } = err else {
        panic!("unexpected {err}");
    };
    assert!(t <= 1.0 && t > 0.5, "{t}");
    assert!((ye[0] - (-t).exp()).abs() < 1e-9, "{ye:?}");
    assert_eq!(y[0], ye[0]);
    assert!(err.to_string().contains("non-finite"));
}

/// y' = y^2, y(0) = 1 has y = 1/(1 - t), blowing up at t = 1.
#[test]
fn blow_up_gives_step_size_too_small_near_the_singularity() {
    let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        dy[0] = y[0] * y[0];
        Ok(())
    };
    let mut solver = Dopri5::new(1, Options::default());
    let mut y = [1.0];
    let err = solver
        .integrate(&mut rhs, 0.0, &mut y, 2.0, &mut [], &mut ())
        .unwrap_err();
    eprintln!("{err}");
    let OdeError::StepSizeTooSmall { t, h, y: ref ye } = err else {
        panic!("unexpected {err}");
    };
    // The numerical pole is shifted from t = 1 by the global error (rtol = 1e-6): it fails
    // at t = 1.00000024 with y = 6.5e13.
    assert!((t - 1.0).abs() < 1e-5, "{t}");
    assert!(h.abs() < 1e-12);
    assert!(ye[0].is_finite() && ye[0] > 1e10);
    assert!(err.to_string().contains("step size too small"));
}

#[test]
fn max_steps_overflow() {
    let options = Options {
        max_steps: 10,
        ..Options::with_tolerance(1e-10)
    };
    let mut solver = Dopri5::new(1, options);
    let mut y = [1.0];
    let err = solver
        .integrate(&mut decay, 0.0, &mut y, 100.0, &mut [], &mut ())
        .unwrap_err();
    let OdeError::TooManySteps { t, y: ref ye } = err else {
        panic!("unexpected {err}");
    };
    assert!(t > 0.0 && t < 100.0);
    assert!((ye[0] - (-t).exp()).abs() < 1e-9);
    assert_eq!(solver.stats().steps(), 10);
}

#[test]
fn invalid_input_is_rejected_with_the_cause_named() {
    let invalid = |solver: &mut Dopri5, y: &mut [f64], t_end: f64| -> String {
        match solver.integrate(&mut decay, 0.0, y, t_end, &mut [], &mut ()) {
            Err(OdeError::InvalidInput { message }) => message,
            other => panic!("expected invalid input, got {other:?}"),
        }
    };
    let mut s = Dopri5::new(1, Options::default());
    assert!(invalid(&mut s, &mut [1.0, 2.0], 1.0).contains("components"));
    assert!(invalid(&mut s, &mut [1.0], f64::NAN).contains("t_end"));
    let bad_rtol = Options {
        rtol: Tolerance::PerComponent(vec![1e-6, 1e-6]),
        ..Options::default()
    };
    assert!(invalid(&mut Dopri5::new(1, bad_rtol), &mut [1.0], 1.0).contains("rtol"));
    let negative = Options {
        atol: Tolerance::Scalar(-1.0),
        ..Options::default()
    };
    assert!(invalid(&mut Dopri5::new(1, negative), &mut [1.0], 1.0).contains("atol"));
    let zero = Options::with_tolerance(0.0);
    assert!(invalid(&mut Dopri5::new(1, zero), &mut [1.0], 1.0).contains("both zero"));
    assert!(invalid(&mut Dopri5::new(0, Options::default()), &mut [], 1.0).contains("dimension"));
    // A non-finite initial state is a NonFinite error at t0.
    let err = s
        .integrate(&mut decay, 0.0, &mut [f64::INFINITY], 1.0, &mut [], &mut ())
        .unwrap_err();
    assert!(matches!(err, OdeError::NonFinite { t: 0.0, .. }));
    assert_eq!(s.stats().rhs_evals, 0);
}

#[test]
fn empty_interval_and_observer_stop() {
    let mut s = Dopri5::new(1, Options::default());
    let mut y = [1.0];
    let out = s
        .integrate(&mut decay, 3.0, &mut y, 3.0, &mut [], &mut ())
        .unwrap();
    assert_eq!(
        (out.t, out.reason, y[0], out.stats.rhs_evals),
        (3.0, StopReason::Finished, 1.0, 0)
    );

    let mut n = 0;
    let mut last = 0.0;
    let mut observer = |st: &StepView| {
        n += 1;
        last = st.t_new;
        if n == 3 {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let out = s
        .integrate(&mut decay, 0.0, &mut y, 10.0, &mut [], &mut observer)
        .unwrap();
    assert_eq!(out.reason, StopReason::Stopped);
    assert_eq!(out.t, last);
    assert_eq!(out.stats.accepted, 3);
    assert!((y[0] - (-last).exp()).abs() < 1e-6);
}

/// Collects samples of a run into (t, y0) pairs.
fn sampled_run(
    sampler: &mut Sampler,
    samples: &mut Vec<(f64, f64)>,
    t0: f64,
    t_end: f64,
    y: &mut [f64],
    events: &mut [Event],
) -> StopReason {
    let mut solver = Dopri5::new(1, Options::with_tolerance(1e-10));
    let mut observer = |st: &StepView| {
        sampler.sample(st, |t, y| samples.push((t, y[0])));
        Control::Continue
    };
    solver
        .integrate(&mut decay, t0, y, t_end, events, &mut observer)
        .unwrap()
        .reason
}

#[test]
fn sampler_emits_exactly_the_1khz_grid() {
    let mut sampler = Sampler::new(0.0, 1e-3).unwrap();
    let mut samples = Vec::new();
    let mut y = [1.0];
    sampled_run(&mut sampler, &mut samples, 0.0, 1.0, &mut y, &mut []);
    assert_eq!(samples.len(), 1001);
    for (k, (t, v)) in samples.iter().enumerate() {
        assert_eq!(*t, k as f64 * 1e-3, "sample {k}");
        assert!((v - (-t).exp()).abs() < 1e-9, "sample {k}");
    }
    assert_eq!(samples[0].1, 1.0);
    assert_eq!(samples[1000], (1.0, y[0]));
    assert_eq!(sampler.next_index(), 1001);
}

#[test]
fn sampler_offset_grid_and_skipping() {
    // Grid offset from the integration start; times before the start are skipped.
    let mut sampler = Sampler::new(-0.0105, 1e-3).unwrap();
    let mut samples = Vec::new();
    let mut y = [1.0];
    sampled_run(&mut sampler, &mut samples, 0.0, 0.5, &mut y, &mut []);
    assert_eq!(samples.len(), 500);
    for (k, (t, _)) in samples.iter().enumerate() {
        assert_eq!(*t, -0.0105 + (k + 11) as f64 * 1e-3);
    }
}

#[test]
fn sampler_across_calls_and_events_has_no_gaps_or_duplicates() {
    let mut sampler = Sampler::new(0.0, 0.01).unwrap();
    let mut samples = Vec::new();
    let mut y = [1.0];
    // Stop when y falls below 0.5 (t = ln 2), then continue to 2 in a second call, with a
    // Restart event at y = 0.25 (t = ln 4) in between.
    let mut stop = [Event::new(
        |_t, y| y[0] - 0.5,
        Direction::Falling,
        EventAction::Stop,
    )];
    let reason = sampled_run(&mut sampler, &mut samples, 0.0, 2.0, &mut y, &mut stop);
    assert_eq!(reason, StopReason::Event { index: 0 });
    let t_stop = 2f64.ln();
    let mut restart = [Event::new(
        |_t, y| y[0] - 0.25,
        Direction::Falling,
        EventAction::Restart,
    )];
    sampled_run(
        &mut sampler,
        &mut samples,
        t_stop,
        2.0,
        &mut y,
        &mut restart,
    );
    assert_eq!(samples.len(), 201);
    for (k, (t, v)) in samples.iter().enumerate() {
        assert_eq!(*t, k as f64 * 0.01);
        assert!((v - (-t).exp()).abs() < 1e-9);
    }
}

#[test]
fn sampler_backwards() {
    let mut sampler = Sampler::new(1.0, -0.1).unwrap();
    let mut samples = Vec::new();
    let mut y = [(-1.0f64).exp()];
    sampled_run(&mut sampler, &mut samples, 1.0, 0.0, &mut y, &mut []);
    assert_eq!(samples.len(), 11);
    for (k, (t, v)) in samples.iter().enumerate() {
        assert_eq!(*t, 1.0 - k as f64 * 0.1);
        assert!((v - (-t).exp()).abs() < 1e-9);
    }
}
