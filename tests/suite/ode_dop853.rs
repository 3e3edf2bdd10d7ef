//! DOP853 (`muav::ode::Dop853`): Hairer's Arenstorf orbit, 8th-order convergence on
//! problems with exact solutions, 7th-order dense output between steps (and the cubic
//! Hermite fallback when the observer declines it), and events on the 7th-order
//! interpolant.
//!
//! Published reference output: Hairer's driver `dr_dop853.f` runs van der Pol's equation,
//! not the Arenstorf orbit, and its printed output (counts included) could not be found
//! in the sources available here (the Fortran code itself was, see
//! `muav::ode::dop853::tableau`), so the Arenstorf checks use the orbit's exact
//! periodicity (y(X_END) = y0) instead of a published run, and the evaluation counts are
//! checked against `dop853`'s bookkeeping (2 to start, 11 per rejected and 12 per accepted
//! step, 3 more per accepted step with dense output).

use muav::ode::{
    Control, Direction, Dop853, Dopri5, Event, EventAction, Observer, Options, StepView,
};

const MU: f64 = 0.012277471;
#[allow(clippy::excessive_precision)]
const X_END: f64 = 17.0652165601579625588917206249;
#[allow(clippy::excessive_precision)]
const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];

/// The restricted three-body problem of Hairer I, eq. (II.0.1): a satellite in the rotating
/// frame of the earth (mass 1 − μ at −μ) and the moon (mass μ at 1 − μ).
fn arenstorf(_t: f64, y: &[f64], f: &mut [f64]) -> Result<(), String> {
    let d_earth = ((y[0] + MU).powi(2) + y[1].powi(2)).powf(1.5);
    let d_moon = ((y[0] - 1.0 + MU).powi(2) + y[1].powi(2)).powf(1.5);
    f[0] = y[2];
    f[1] = y[3];
    f[2] = y[0] + 2.0 * y[3] - (1.0 - MU) * (y[0] + MU) / d_earth - MU * (y[0] - 1.0 + MU) / d_moon;
    f[3] = y[1] - 2.0 * y[2] - (1.0 - MU) * y[1] / d_earth - MU * y[1] / d_moon;
    Ok(())
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn arenstorf_orbit_closes_and_counts_follow_dop853() {
    let mut rows = Vec::new();
    for tol in [1e-7, 1e-10, 1e-13] {
        let mut solver = Dop853::new(4, Options::with_tolerance(tol).with_dop853_control());
        let mut y = Y0;
        let out = solver
            .integrate(&mut arenstorf, 0.0, &mut y, X_END, &mut [], &mut ())
            .unwrap();
        assert_eq!(out.t, X_END);
        let st = out.stats;
        // The unit observer keeps the default `dense_needed = true`.
        assert_eq!(
            st.rhs_evals,
            2 + 11 * st.rejected + (12 + 3) * st.accepted,
            "{st:?}"
        );
        rows.push((tol, max_diff(&y, &Y0), st));
    }
    eprintln!("tol, closure error, stats: {rows:#?}");
    // An 8th-order method: the error falls by far more than 1000 per factor 1000 of
    // the tolerance ... (the closure error is amplified by the close approach to the moon)
    assert!(rows[0].1 < 1e-2, "{rows:?}");
    assert!(rows[1].1 < 2e-5, "{rows:?}");
    assert!(rows[2].1 < 2e-8, "{rows:?}");
    // ... and at 1e-10 it needs fewer evaluations than DOPRI5 for a smaller error.
    let mut dopri = Dopri5::new(4, Options::with_tolerance(1e-10));
    let mut y = Y0;
    let d5 = dopri
        .integrate(&mut arenstorf, 0.0, &mut y, X_END, &mut [], &mut ())
        .unwrap();
    eprintln!(
        "dopri5 at 1e-10: {:?}, error {:e}",
        d5.stats,
        max_diff(&y, &Y0)
    );
    assert!(rows[1].2.rhs_evals < d5.stats.rhs_evals);
    assert!(rows[1].1 < max_diff(&y, &Y0));
}

/// Fixed steps of size `h` (no rejection: the tolerance is huge and `h_max = h0 = h`).
fn fixed(h: f64) -> Options {
    Options {
        h0: Some(h),
        h_max: Some(h),
        ..Options::with_tolerance(1e3)
    }
}

/// y1' = y2, y2' = −y1 (sin, cos) and y3' = −2 t y3² (1 / (1 + t²)).
fn exact(t: f64) -> [f64; 3] {
    [t.sin(), t.cos(), 1.0 / (1.0 + t * t)]
}

fn problem(t: f64, y: &[f64], f: &mut [f64]) -> Result<(), String> {
    f[0] = y[1];
    f[1] = -y[0];
    f[2] = -2.0 * t * y[2] * y[2];
    Ok(())
}

/// Observed order `log2(e(h) / e(h/2))` of successive halvings.
fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn global_error_converges_with_order_8() {
    let t_end = 4.0;
    let mut errors = Vec::new();
    for steps in [8, 16, 32] {
        let h = t_end / steps as f64;
        let mut solver = Dop853::new(3, fixed(h));
        let mut y = exact(0.0);
        let out = solver
            .integrate(&mut problem, 0.0, &mut y, t_end, &mut [], &mut ())
            .unwrap();
        assert_eq!((out.stats.accepted, out.stats.rejected), (steps, 0));
        errors.push(max_diff(&y, &exact(t_end)));
    }
    let p = orders(&errors);
    eprintln!("errors {errors:?}, orders {p:?}");
    assert!(p.iter().all(|&p| (7.5..9.0).contains(&p)), "{p:?}");
}

/// Largest dense-output error at 7 points inside every step.
struct DenseError {
    max: f64,
    want_dense: bool,
    degrees: Vec<usize>,
}

impl Observer for DenseError {
    fn step(&mut self, s: &StepView) -> Control {
        let mut u = [0.0; 3];
        for j in 1..8 {
            let t = s.t_old + (s.t_new - s.t_old) * j as f64 / 8.0;
            s.eval(t, &mut u);
            self.max = self.max.max(max_diff(&u, &exact(t)));
        }
        self.degrees.push(s.interpolant_degree());
        Control::Continue
    }
    fn dense_needed(&mut self, _t_old: f64, _t_new: f64) -> bool {
        self.want_dense
    }
}

fn dense_errors(want_dense: bool) -> (Vec<f64>, Vec<usize>) {
    let t_end = 4.0;
    let mut errors = Vec::new();
    let mut evals = Vec::new();
    for steps in [8, 16, 32] {
        let mut solver = Dop853::new(3, fixed(t_end / steps as f64));
        let mut obs = DenseError {
            max: 0.0,
            want_dense,
            degrees: Vec::new(),
        };
        let mut y = exact(0.0);
        let out = solver
            .integrate(&mut problem, 0.0, &mut y, t_end, &mut [], &mut obs)
            .unwrap();
        let degree = if want_dense { 7 } else { 3 };
        assert!(obs.degrees.iter().all(|&d| d == degree));
        errors.push(obs.max);
        evals.push(out.stats.rhs_evals);
    }
    (errors, evals)
}

#[test]
fn dense_output_has_order_7_between_steps() {
    let (errors, evals) = dense_errors(true);
    let p = orders(&errors);
    eprintln!("contd8 errors {errors:?}, orders {p:?}, evaluations {evals:?}");
    // Local interpolation error O(h^8) on top of the global O(h^8) error.
    assert!(p.iter().all(|&p| (7.3..9.0).contains(&p)), "{p:?}");
    assert!(errors[2] < 1e-9, "{errors:?}");
    // A given h0: one evaluation to start (no `hinit`), then 15 per step.
    assert_eq!(evals, [1 + 15 * 8, 1 + 15 * 16, 1 + 15 * 32]);
}

#[test]
fn declined_dense_output_falls_back_to_cubic_hermite() {
    let (errors, evals) = dense_errors(false);
    let p = orders(&errors);
    eprintln!("Hermite errors {errors:?}, orders {p:?}, evaluations {evals:?}");
    // The cubic Hermite interpolant has a local error O(h^4) (reached at the finer steps).
    assert!((3.5..4.6).contains(&p[1]) && p[0] > 2.5, "{p:?}");
    assert_eq!(evals, [1 + 12 * 8, 1 + 12 * 16, 1 + 12 * 32]);
}

#[test]
fn events_are_located_on_the_7th_order_interpolant() {
    // The zeros of sin t at k π, in steps of about 1.3 (far larger than the event spacing
    // would need): each is found to near round-off, which a cubic could not do.
    let mut solver = Dop853::new(3, Options::with_tolerance(1e-11).with_dop853_control());
    let mut zeros = 0;
    let mut events = [Event::new(
        |_t, y: &[f64]| y[0],
        Direction::Either,
        EventAction::Restart,
    )];
    let mut degrees = Vec::new();
    let mut obs = |s: &StepView| {
        zeros += s.fired_events().len();
        degrees.push(s.interpolant_degree());
        Control::Continue
    };
    let mut y = exact(0.0);
    let out = solver
        .integrate(&mut problem, 0.0, &mut y, 20.0, &mut events, &mut obs)
        .unwrap();
    assert_eq!(zeros, 6);
    assert!(degrees.iter().all(|&d| d == 7));
    assert_eq!(out.fired.len(), 6);
    for (k, &(index, t)) in out.fired.iter().enumerate() {
        let want = (k + 1) as f64 * std::f64::consts::PI;
        assert_eq!(index, 0);
        assert!((t - want).abs() < 1e-10, "zero {k}: {t} vs {want}");
    }
    assert!(max_diff(&y, &exact(20.0)) < 1e-9, "{y:?}");

    // A stopping event at the first time y3 = 1/(1 + t^2) = 0.2, i.e. t = 2.
    let mut stop = [Event::new(
        |_t, y: &[f64]| y[2] - 0.2,
        Direction::Falling,
        EventAction::Stop,
    )];
    let mut y = exact(0.0);
    let out = solver
        .integrate(&mut problem, 0.0, &mut y, 20.0, &mut stop, &mut ())
        .unwrap();
    assert!((out.t - 2.0).abs() < 1e-10, "{}", out.t);
    assert!(max_diff(&y, &exact(2.0)) < 1e-10);
}

#[test]
fn bad_input_is_reported_not_panicked() {
    let mut solver = Dop853::new(3, Options::with_tolerance(1e-8));
    let mut y = [0.0; 2];
    assert!(
        solver
            .integrate(&mut problem, 0.0, &mut y, 1.0, &mut [], &mut ())
            .is_err()
    );
    let mut failing =
        |_t: f64, _y: &[f64], _f: &mut [f64]| -> Result<(), String> { Err("no".into()) };
    let mut y = [0.0; 3];
    assert!(
        solver
            .integrate(&mut failing, 0.0, &mut y, 1.0, &mut [], &mut ())
            .is_err()
    );
    // Segments: continuing with the last step size gives the same work as one call.
    let mut one = Dop853::new(3, Options::with_tolerance(1e-9));
    let mut y1 = exact(0.0);
    one.integrate(&mut problem, 0.0, &mut y1, 6.0, &mut [], &mut ())
        .unwrap();
    assert!(max_diff(&y1, &exact(6.0)) < 1e-8);
    one.set_initial_step(Some(one.last_step_size()));
    one.integrate(&mut problem, 6.0, &mut y1, 8.0, &mut [], &mut ())
        .unwrap();
    assert!(max_diff(&y1, &exact(8.0)) < 1e-8);
}
