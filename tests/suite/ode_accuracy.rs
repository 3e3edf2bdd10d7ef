//! Accuracy against exact solutions: global error proportional to the tolerance, small
//! error at every step point, dense output as accurate between steps as at them, exact
//! end point, step-size limits, backward integration and integration in segments.

use muav::ode::{Control, Dopri5, Options, StepView, Tolerance};

type Exact = fn(f64) -> Vec<f64>;
type RhsFn = fn(f64, &[f64], &mut [f64]) -> Result<(), String>;

/// A test problem: right-hand side, exact solution, interval.
struct Problem {
    name: &'static str,
    f: RhsFn,
    exact: Exact,
    t0: f64,
    t_end: f64,
}

fn decay(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    dy[0] = -y[0];
    Ok(())
}

fn oscillator(_t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    dy[0] = y[1];
    dy[1] = -y[0];
    Ok(())
}

fn gaussian(t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), String> {
    dy[0] = -2.0 * t * y[0];
    Ok(())
}

fn problems() -> [Problem; 3] {
    [
        Problem {
            name: "exponential decay y' = -y",
            f: decay,
            exact: |t| vec![(-t).exp()],
            t0: 0.0,
            t_end: 10.0,
        },
        Problem {
            name: "harmonic oscillator",
            f: oscillator,
            exact: |t| vec![t.cos(), -t.sin()],
            t0: 0.0,
            t_end: 20.0,
        },
        Problem {
            name: "y' = -2ty",
            f: gaussian,
            exact: |t| vec![(-t * t).exp()],
            t0: 0.0,
            t_end: 3.0,
        },
    ]
}

/// Max-norm error of `y` against the exact solution at `t`.
fn error(exact: Exact, t: f64, y: &[f64]) -> f64 {
    exact(t)
        .iter()
        .zip(y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// Errors of one run: (at t_end, max at step points, max at 9 interior points per step,
/// accepted steps).
fn run(p: &Problem, tol: f64) -> (f64, f64, f64, usize) {
    let mut solver = Dopri5::new((p.exact)(p.t0).len(), Options::with_tolerance(tol));
    let mut y = (p.exact)(p.t0);
    let (mut at_steps, mut between) = (0.0f64, 0.0f64);
    let mut buf = vec![0.0; y.len()];
    let mut observer = |s: &StepView| {
        at_steps = at_steps.max(error(p.exact, s.t_new, s.y_new));
        for j in 1..10 {
            let t = s.t_old + (s.t_new - s.t_old) * j as f64 / 10.0;
            s.eval(t, &mut buf);
            between = between.max(error(p.exact, t, &buf));
            // Single-component evaluation agrees with the vector one.
            for (i, b) in buf.iter().enumerate() {
                assert_eq!(s.eval_component(i, t), *b);
            }
        }
        Control::Continue
    };
    let mut rhs = p.f;
    let out = solver
        .integrate(&mut rhs, p.t0, &mut y, p.t_end, &mut [], &mut observer)
        .unwrap();
    assert_eq!(out.t, p.t_end);
    (
        error(p.exact, p.t_end, &y),
        at_steps,
        between,
        out.stats.accepted,
    )
}

#[test]
fn global_error_is_proportional_to_tolerance() {
    for p in problems() {
        let tols = [1e-4, 1e-6, 1e-8, 1e-10, 1e-12];
        let runs: Vec<_> = tols.iter().map(|&tol| run(&p, tol)).collect();
        eprintln!("{}:", p.name);
        for (tol, r) in tols.iter().zip(&runs) {
            eprintln!(
                "  tol {tol:e}: end {:.2e}, steps {:.2e}, between {:.2e}, accepted {}",
                r.0, r.1, r.2, r.3
            );
        }
        for (tol, r) in tols.iter().zip(&runs) {
            // Error at every step point within a modest multiple of the tolerance.
            assert!(r.1 < 20.0 * tol, "{}: tol {tol:e}: {:e}", p.name, r.1);
        }
        for w in runs.windows(2) {
            // Tolerance / 100 => error / (10 .. 1000), and more steps.
            let ratio = w[0].1 / w[1].1;
            assert!((10.0..1000.0).contains(&ratio), "{}: ratio {ratio}", p.name);
            assert!(w[1].3 > w[0].3);
        }
    }
}

/// The 4th-order interpolant between steps is about as accurate as the 5th-order solution
/// at the steps. For y' = -2ty the error at the steps is well below the tolerance (the
/// embedded 4th-order estimate is dominated by the odd derivatives of exp(-t^2), which
/// vanish at t = 0, so the first steps are long), while the interpolant's error follows
/// the tolerance (a few times tol); hence the comparison with max(step error, tol).
#[test]
fn dense_output_is_as_accurate_as_the_steps() {
    for p in problems() {
        for tol in [1e-5, 1e-7, 1e-9] {
            let (_, at_steps, between, _) = run(&p, tol);
            eprintln!(
                "{} tol {tol:e}: at steps {at_steps:.2e}, between {between:.2e}",
                p.name
            );
            assert!(
                between < 5.0 * at_steps.max(tol),
                "{}: tol {tol:e}: between {between:e}, at steps {at_steps:e}",
                p.name
            );
        }
    }
}

#[test]
fn end_point_is_hit_exactly_and_steps_tile_the_interval() {
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-8));
    let mut y = [0.1f64.cos(), -0.1f64.sin()];
    let mut t_prev = 0.1;
    let mut observer = |s: &StepView| {
        assert_eq!(s.t_old, t_prev);
        t_prev = s.t_new;
        Control::Continue
    };
    let out = solver
        .integrate(&mut oscillator, 0.1, &mut y, 0.3, &mut [], &mut observer)
        .unwrap();
    assert_eq!(out.t, 0.3);
    assert_eq!(t_prev, 0.3);
    assert!((y[0] - 0.3f64.cos()).abs() < 1e-9);
}

#[test]
fn h0_and_h_max_are_respected() {
    let options = Options {
        h0: Some(1e-3),
        h_max: Some(0.05),
        ..Options::with_tolerance(1e-6)
    };
    let mut solver = Dopri5::new(1, options);
    let mut y = [1.0];
    let mut sizes = Vec::new();
    let mut observer = |s: &StepView| {
        sizes.push(s.t_new - s.t_old);
        Control::Continue
    };
    solver
        .integrate(&mut decay, 0.0, &mut y, 2.0, &mut [], &mut observer)
        .unwrap();
    assert_eq!(sizes[0], 1e-3);
    assert!(sizes.iter().all(|&h| h <= 0.05 + 1e-15), "{sizes:?}");
    // The controller would take far fewer, longer steps on [0, 2]; h_max caps them.
    assert!(sizes.len() >= 40);
}

#[test]
fn per_component_tolerances_control_each_component() {
    // Two decoupled decays, the first with a loose and the second with a tight tolerance.
    let mut f = |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        dy[0] = -y[0];
        dy[1] = -y[1];
        Ok(())
    };
    let options = Options {
        rtol: Tolerance::PerComponent(vec![1e-3, 1e-11]),
        atol: Tolerance::PerComponent(vec![1e-3, 1e-11]),
        ..Options::default()
    };
    let mut solver = Dopri5::new(2, options);
    let mut y = [1.0, 1.0];
    solver
        .integrate(&mut f, 0.0, &mut y, 5.0, &mut [], &mut ())
        .unwrap();
    let exact = (-5.0f64).exp();
    // Both components follow the same steps, chosen by the tight one.
    assert!((y[1] - exact).abs() < 1e-10, "{:e}", (y[1] - exact).abs());
    assert!((y[0] - exact).abs() < 1e-10);
    // With only the loose tolerance the step sequence is far coarser.
    let mut loose = Dopri5::new(2, Options::with_tolerance(1e-3));
    let mut y = [1.0, 1.0];
    let out = loose
        .integrate(&mut f, 0.0, &mut y, 5.0, &mut [], &mut ())
        .unwrap();
    assert!(out.stats.accepted < solver.stats().accepted / 5);
}

#[test]
fn integrates_backwards() {
    let mut solver = Dopri5::new(1, Options::with_tolerance(1e-10));
    let mut y = [(-2.0f64).exp()];
    let mut observer = |s: &StepView| {
        assert!(s.t_new < s.t_old);
        Control::Continue
    };
    let out = solver
        .integrate(&mut decay, 2.0, &mut y, 0.0, &mut [], &mut observer)
        .unwrap();
    assert_eq!(out.t, 0.0);
    assert!((y[0] - 1.0).abs() < 1e-9, "{}", y[0]);
    assert!(solver.last_step_size() < 0.0);
}

#[test]
fn integrating_in_segments_with_last_step_size_matches_one_shot() {
    let tol = 1e-9;
    let mut one = Dopri5::new(2, Options::with_tolerance(tol));
    let mut y_one = [1.0, 0.0];
    one.integrate(&mut oscillator, 0.0, &mut y_one, 20.0, &mut [], &mut ())
        .unwrap();

    let mut seg = Dopri5::new(2, Options::with_tolerance(tol));
    let mut y = [1.0, 0.0];
    for k in 0..20 {
        let t0 = k as f64;
        seg.integrate(&mut oscillator, t0, &mut y, t0 + 1.0, &mut [], &mut ())
            .unwrap();
        let h = seg.last_step_size();
        assert!(h > 0.0 && h <= 1.0);
        seg.set_initial_step(Some(h));
    }
    assert!((y[0] - 20f64.cos()).abs() < 1e-7 && (y[1] + 20f64.sin()).abs() < 1e-7);
    // Carrying the step size over avoids 19 fresh starts: at most a few more steps than one
    // run (each segment end adds a partial step), and one evaluation per segment for hinit
    // only in the first.
    let (s1, s2) = (one.stats(), seg.stats());
    eprintln!("one shot {s1:?}, segments {s2:?}");
    assert!(s2.accepted <= s1.accepted + 25, "{s1:?} {s2:?}");
    assert!(s2.rejected <= s1.rejected + 5, "{s1:?} {s2:?}");
}

/// The dense-output error at the midpoint of every step, and the interpolant's degree.
struct Midpoints {
    want_dense: bool,
    errors: Vec<f64>,
    degrees: Vec<usize>,
}

impl muav::ode::Observer for Midpoints {
    fn step(&mut self, s: &StepView) -> Control {
        let t = 0.5 * (s.t_old + s.t_new);
        let mut u = [0.0; 2];
        s.eval(t, &mut u);
        self.errors.push(error(|t| vec![t.cos(), -t.sin()], t, &u));
        self.degrees.push(s.interpolant_degree());
        Control::Continue
    }
    fn dense_needed(&mut self, _t_old: f64, _t_new: f64) -> bool {
        self.want_dense
    }
}

#[test]
fn declined_dense_output_falls_back_to_cubic_hermite_with_the_same_steps() {
    let run = |want_dense| {
        let mut solver = Dopri5::new(2, Options::with_tolerance(1e-8));
        let mut obs = Midpoints {
            want_dense,
            errors: Vec::new(),
            degrees: Vec::new(),
        };
        let mut y = [1.0, 0.0];
        let out = solver
            .integrate(&mut oscillator, 0.0, &mut y, 3.0, &mut [], &mut obs)
            .unwrap();
        (y, out.stats, obs)
    };
    let (y_contd5, stats_contd5, contd5) = run(true);
    let (y_hermite, stats_hermite, hermite) = run(false);
    // The same steps, bit for bit: only the interpolant differs.
    assert_eq!(y_contd5, y_hermite);
    assert_eq!(stats_contd5, stats_hermite);
    assert!(contd5.degrees.iter().all(|&d| d == 4));
    assert!(hermite.degrees.iter().all(|&d| d == 3));
    let worst = |o: &Midpoints| o.errors.iter().fold(0.0f64, |a, &e| a.max(e));
    eprintln!(
        "midpoint errors: contd5 {:e}, Hermite {:e}",
        worst(&contd5),
        worst(&hermite)
    );
    assert!(worst(&contd5) < 1e-7 && worst(&hermite) < 1e-5);
}
