//! The spectrum engine against known answers.

use muav::lyapunov::*;

fn opts(t_end: f64, transient: f64, dt_qr: f64, tol: f64) -> LyapunovOptions {
    LyapunovOptions {
        t_end,
        transient,
        dt_qr,
        rtol: tol,
        atol: tol,
        ..LyapunovOptions::default()
    }
}

fn lorenz_spectrum(o: &LyapunovOptions) -> Spectrum {
    let lorenz = Lorenz::default();
    let x0 = lorenz.initial_state();
    lyapunov_spectrum(&mut AdSystem::new(lorenz), &x0, o).unwrap()
}

#[test]
fn lorenz_spectrum_matches_the_literature() {
    // T = 1000 averaged after a transient of 100, QR every 0.01.
    let s = lorenz_spectrum(&opts(1100.0, 100.0, 0.01, 1e-9));
    let want = [0.9056, 0.0, -14.5723];
    println!(
        "Lorenz: {:?}, D_KY = {}",
        s.exponents, s.kaplan_yorke_dimension
    );
    assert!(
        (s.exponents[0] - want[0]).abs() < 0.01 * want[0],
        "{:?}",
        s.exponents
    );
    assert!(s.exponents[1].abs() < 0.01, "{:?}", s.exponents);
    assert!(
        (s.exponents[2] - want[2]).abs() < 0.01 * want[2].abs(),
        "{:?}",
        s.exponents
    );
    assert!((s.averaging_time - 1000.0).abs() < 1e-9);
    assert_eq!(s.qr_steps, 100_000);
    // D_KY = 2 + λ1/|λ3| ≈ 2.062.
    assert!((s.kaplan_yorke_dimension - 2.062).abs() < 0.002);
    // The history ends on the final estimates (same descending order).
    assert_eq!(s.history.t.last().copied(), Some(1100.0));
    assert_eq!(s.history.exponents.last().unwrap(), &s.exponents);
    assert!(s.history.t.len() <= LyapunovOptions::default().history_max + 1);
}

#[test]
fn lorenz_sum_equals_the_constant_trace() {
    let lorenz = Lorenz::default();
    let s = lorenz_spectrum(&opts(1100.0, 100.0, 0.01, 1e-9));
    let trace = lorenz.trace();
    println!(
        "sum {:.10}, trace_average {:.10}, -(σ+1+β) {:.10}",
        s.sum,
        s.trace_average.unwrap(),
        trace
    );
    assert!((trace + 13.666_666_666_7).abs() < 1e-9);
    assert!((s.sum - trace).abs() < 1e-6, "sum {} vs {trace}", s.sum);
    assert!((s.trace_average.unwrap() - trace).abs() < 1e-9);
}

#[test]
fn tangent_error_control_pays_for_itself() {
    // Same run with the tangent part error-controlled (default) and not: the error in the
    // sum of exponents (the trace is constant, so the deviation is pure integration error).
    let base = opts(300.0, 0.0, 0.01, 1e-7);
    let controlled = lorenz_spectrum(&base);
    let state_only = lorenz_spectrum(&LyapunovOptions {
        control_tangent_error: false,
        ..base.clone()
    });
    let trace = Lorenz::default().trace();
    let (e_c, e_s) = (
        (controlled.sum - trace).abs(),
        (state_only.sum - trace).abs(),
    );
    println!(
        "|sum - trace|: tangent controlled {e_c:.2e} ({} evals), state only {e_s:.2e} ({} evals)",
        controlled.rhs_evals, state_only.rhs_evals
    );
    // The bounds docs/performance.md states ("Error control of the tangent vectors").
    assert!(e_c < 2e-6, "controlled: {e_c:.2e}");
    assert!(
        e_s > 10.0 * e_c,
        "controlling the tangent error should pay: {e_c:.2e} against {e_s:.2e}"
    );
    assert!(
        (controlled.rhs_evals as f64) < 1.5 * state_only.rhs_evals as f64,
        "for less than 50 % more work"
    );
}

fn linear(n: usize, a: Vec<f64>, k: Option<usize>, clv: bool) -> Spectrum {
    let sys = LinearSystem::new(n, a).unwrap();
    let o = LyapunovOptions {
        k,
        clv,
        ..opts(200.0, 20.0, 0.05, 1e-10)
    };
    // x0 = 0 is an equilibrium: only the tangent vectors evolve, Y' = A Y.
    lyapunov_spectrum(&mut AdSystem::new(sys), &vec![0.0; n], &o).unwrap()
}

#[test]
fn diagonal_system_gives_its_entries_and_axes() {
    let s = linear(
        3,
        vec![-1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, -3.0],
        None,
        true,
    );
    let want = [0.5, -1.0, -3.0];
    for (l, w) in s.exponents.iter().zip(want) {
        assert!((l - w).abs() < 1e-9, "{:?}", s.exponents);
    }
    assert!((s.sum - s.trace_average.unwrap()).abs() < 1e-9);
    // Covariant vectors are the eigenvectors: the coordinate axes.
    let dominant: Vec<&str> = s.attribution.iter().map(|a| a.dominant.as_str()).collect();
    assert_eq!(dominant, ["x1", "x0", "x2"]);
    for a in &s.attribution {
        assert!((a.weights[0].weight - 1.0).abs() < 1e-9);
        let total: f64 = a.weights.iter().map(|w| w.weight).sum();
        assert!((total - 1.0).abs() < 1e-12);
    }
}

#[test]
fn non_normal_system_gives_eigenvalues_and_covariant_vectors() {
    // A = [[-1, 5], [0, -2]]: eigenvalues -1 (vector e0) and -2 (vector (5, -1)/√26).
    let a = vec![-1.0, 5.0, 0.0, -2.0];
    let s = linear(2, a.clone(), None, true);
    assert!((s.exponents[0] + 1.0).abs() < 1e-3, "{:?}", s.exponents);
    assert!((s.exponents[1] + 2.0).abs() < 1e-3, "{:?}", s.exponents);
    assert_eq!(s.attribution_method, AttributionMethod::Covariant);
    let w = &s.attribution[1].weights;
    assert_eq!(w[0].state, "x0");
    assert!((w[0].weight - 25.0 / 26.0).abs() < 1e-6, "{w:?}");
    // The Gram–Schmidt vectors are orthogonal instead: the second one is e1.
    let g = linear(2, a, None, false);
    assert_eq!(g.attribution_method, AttributionMethod::GramSchmidt);
    assert_eq!(g.attribution[1].dominant, "x1");
    assert!((g.attribution[1].weights[0].weight - 1.0).abs() < 1e-6);
}

#[test]
fn rotation_block_gives_the_real_parts() {
    // Complex pair -0.5 ± 2i and a real eigenvalue -3 (in a non-diagonal basis).
    let a = vec![-0.5, 2.0, 1.0, -2.0, -0.5, 0.0, 0.0, 0.0, -3.0];
    let s = linear(3, a, None, true);
    println!("rotation block: {:?}", s.exponents);
    // The block -0.5 I + 2 (rotation generator) is normal: column norms decay exactly at 0.5.
    assert!((s.exponents[0] + 0.5).abs() < 1e-6, "{:?}", s.exponents);
    assert!((s.exponents[1] + 0.5).abs() < 1e-6, "{:?}", s.exponents);
    assert!((s.exponents[0] + s.exponents[1] + 1.0).abs() < 1e-8);
    assert!((s.exponents[2] + 3.0).abs() < 1e-3, "{:?}", s.exponents);
    assert!((s.sum + 4.0).abs() < 1e-8);
}

#[test]
fn fewer_exponents_than_states() {
    let s = linear(
        3,
        vec![-1.0, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, -3.0],
        Some(2),
        true,
    );
    assert_eq!(s.exponents.len(), 2);
    assert!((s.exponents[0] - 0.5).abs() < 1e-9 && (s.exponents[1] + 1.0).abs() < 1e-9);
    assert_eq!(s.attribution.len(), 2);
    assert_eq!(s.attribution[0].weights.len(), 3);
}

#[test]
fn rossler_largest_exponent() {
    let r = Rossler::default();
    let x0 = r.initial_state();
    let s = lyapunov_spectrum(&mut AdSystem::new(r), &x0, &opts(5200.0, 200.0, 0.1, 1e-9)).unwrap();
    println!("Rössler: {:?}", s.exponents);
    assert_rossler_spectrum(&s, 1e-6);
}

/// Rössler's (0.0714, 0, ·) within 5 % and 0.005, and the sum equal to the averaged trace
/// to `liouville`.
fn assert_rossler_spectrum(s: &Spectrum, liouville: f64) {
    assert!(
        (s.exponents[0] - 0.0714).abs() < 0.05 * 0.0714,
        "{:?}",
        s.exponents
    );
    assert!(s.exponents[1].abs() < 0.005, "{:?}", s.exponents);
    assert!((s.sum - s.trace_average.unwrap()).abs() < liouville);
}

/// The reference systems' default settings (the Magnus scheme at a tangent tolerance of
/// 5e-3 over the state by DOPRI5 at 1e-5, `default_reference_options`) on Rössler.
#[test]
fn rossler_by_the_magnus_scheme() {
    let r = Rossler::default();
    let o = LyapunovOptions {
        t_end: 5200.0,
        transient: 200.0,
        dt_qr: 0.1,
        ..default_reference_options()
    };
    assert_eq!(o.tangent_scheme, TangentScheme::Magnus);
    let s = lyapunov_spectrum(&mut AdSystem::new(r), &r.initial_state(), &o).unwrap();
    println!(
        "Rössler (Magnus): {:?}, {} Jacobians",
        s.exponents, s.jacobian_evals
    );
    // Liouville's identity holds to round-off in this scheme.
    assert_rossler_spectrum(&s, 1e-9);
}

#[test]
fn finite_difference_jacobian_gives_the_same_spectrum() {
    // Van der Pol (μ = 1), a limit cycle: (0, negative). Not chaotic, so the two runs'
    // slightly different step sequences do not drift apart.
    let text = "[parameters]\nmu = 1\n[variables]\nx = 2\ny = 0\n[equations]\nx' = y\ny' = mu*(1 - x^2)*y - x\n";
    let eqs = EquationSystem::parse(text).unwrap();
    let x0 = eqs.initial_state();
    let o = opts(220.0, 20.0, 0.01, 1e-10);
    let ad = lyapunov_spectrum(&mut AdSystem::new(eqs.clone()), &x0, &o).unwrap();
    let fd = lyapunov_spectrum(
        &mut AdSystem::new(eqs),
        &x0,
        &LyapunovOptions {
            jacobian: JacobianMethod::FiniteDifference,
            ..o
        },
    )
    .unwrap();
    println!("Van der Pol: AD {:?}, FD {:?}", ad.exponents, fd.exponents);
    assert!(ad.exponents[0].abs() < 5e-3, "{:?}", ad.exponents);
    for (a, f) in ad.exponents.iter().zip(&fd.exponents) {
        assert!((a - f).abs() < 1e-10, "{a} vs {f}");
    }
}

#[test]
fn progress_is_monotone_from_zero_to_one() {
    let lorenz = Lorenz::default();
    let mut seen = Vec::new();
    lyapunov_spectrum_with_progress(
        &mut AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &opts(20.0, 5.0, 0.01, 1e-8),
        &mut |f| {
            seen.push(f);
            Ok(())
        },
    )
    .unwrap();
    assert_eq!(seen.first(), Some(&0.0));
    assert_eq!(seen.last(), Some(&1.0));
    assert!(seen.windows(2).all(|w| w[0] <= w[1]));
    assert!(seen.len() <= 1003);
}

/// A progress callback that errs (as a cancelled run's does) stops every tangent scheme at
/// that report, with that error: no report comes after it.
#[test]
fn an_error_from_progress_stops_the_run() {
    use muav::error::Error;
    let lorenz = Lorenz::default();
    for scheme in [
        TangentScheme::Augmented,
        TangentScheme::Magnus,
        TangentScheme::JacobianFree,
    ] {
        let mut seen = Vec::new();
        let result = lyapunov_spectrum_with_progress(
            &mut AdSystem::new(lorenz),
            &lorenz.initial_state(),
            &LyapunovOptions {
                tangent_scheme: scheme,
                ..opts(200.0, 5.0, 0.01, 1e-8)
            },
            &mut |f| {
                seen.push(f);
                if f >= 0.25 {
                    Err(Error::Interrupted)
                } else {
                    Ok(())
                }
            },
        );
        assert!(
            matches!(result, Err(Error::Interrupted)),
            "{scheme:?}: {result:?}"
        );
        let last = *seen.last().unwrap();
        assert!((0.25..0.3).contains(&last), "{scheme:?}: stopped at {last}");
        assert_eq!(seen.iter().filter(|&&f| f >= 0.25).count(), 1, "{scheme:?}");
    }
}

#[test]
fn bad_options_are_input_errors() {
    let lorenz = Lorenz::default();
    let x0 = lorenz.initial_state();
    let mut sys = AdSystem::new(lorenz);
    let cases = [
        (
            LyapunovOptions {
                dt_qr: 0.0,
                ..Default::default()
            },
            "dt_qr",
        ),
        (
            LyapunovOptions {
                t_end: 50.0,
                ..Default::default()
            },
            "t_end",
        ),
        (
            LyapunovOptions {
                k: Some(4),
                ..Default::default()
            },
            "k",
        ),
        (
            LyapunovOptions {
                rtol: -1.0,
                ..Default::default()
            },
            "rtol",
        ),
        (
            LyapunovOptions {
                transient: f64::NAN,
                ..Default::default()
            },
            "transient",
        ),
        (
            LyapunovOptions {
                history_max: 0,
                ..Default::default()
            },
            "history_max",
        ),
    ];
    for (o, field) in cases {
        match lyapunov_spectrum(&mut sys, &x0, &o) {
            Err(e @ muav::error::Error::Input { .. }) => {
                let m = e.to_string();
                assert!(m.starts_with(field), "{m}")
            }
            other => panic!("{field}: expected an input error, got {other:?}"),
        }
    }
    let short = lyapunov_spectrum(&mut sys, &[1.0, 2.0], &LyapunovOptions::default());
    assert!(matches!(short, Err(muav::error::Error::Input { .. })));
}

#[test]
fn blow_up_is_reported_with_time_not_nan() {
    // x' = x² blows up at t = 1 from x0 = 1.
    let text = "[variables]\nx = 1\n[equations]\nx' = x^2\n";
    let eqs = EquationSystem::parse(text).unwrap();
    let r = lyapunov_spectrum(&mut AdSystem::new(eqs), &[1.0], &opts(3.0, 0.0, 0.01, 1e-8));
    match r {
        Err(e @ muav::error::Error::Diverged { .. }) => {
            let m = e.to_string();
            assert!(m.contains("t = "), "{m}")
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

#[test]
fn spectrum_serialises_to_json() {
    let s = lorenz_spectrum(&opts(2.0, 1.0, 0.1, 1e-6));
    let v: serde_json::Value = serde_json::to_value(&s).unwrap();
    for key in [
        "exponents",
        "sum",
        "trace_average",
        "kaplan_yorke_dimension",
        "history",
        "attribution",
    ] {
        assert!(v.get(key).is_some(), "{key}");
    }
    assert!(v["history"]["t"].is_array() && v["history"]["exponents"].is_array());
    assert!(v["attribution"][0]["weights"][0]["state"].is_string());
}

#[test]
fn covariant_vector_of_the_zero_exponent_is_the_flow_direction() {
    // Van der Pol (x, y) with an unstable linear mode z (z' = z/2, z = 0), written in the
    // skewed coordinates u = (x, y, z + x). Covariant vectors: (0, 0, 1) for λ = 1/2, the
    // flow direction f(u) for λ = 0 (not orthogonal to the first, so the Gram–Schmidt
    // vector differs), and the limit cycle's stable direction.
    let text = "[parameters]\nmu = 1\n[variables]\nu1 = 2\nu2 = 0\nu3 = 2\n[equations]\n\
                u1' = u2\nu2' = mu*(1 - u1^2)*u2 - u1\nu3' = 0.5*(u3 - u1) + u2\n";
    let eqs = EquationSystem::parse(text).unwrap();
    let x0 = eqs.initial_state();
    let o = LyapunovOptions {
        clv_steps: 2000,
        clv_convergence_steps: 4000,
        ..opts(250.0, 20.0, 0.01, 1e-10)
    };
    let s = lyapunov_spectrum(&mut AdSystem::new(eqs.clone()), &x0, &o).unwrap();
    println!("skewed Van der Pol: {:?}", s.exponents);
    assert!((s.exponents[0] - 0.5).abs() < 1e-6);
    assert!(s.exponents[1].abs() < 5e-3);

    // Reference: the time average of (f_c / |f|)² at the sampled QR points, QR indices
    // total − conv − samples + 1 ..= total − conv, i.e. t = 190.01 ..= 210.00.
    let mut f_rhs = {
        let eqs = eqs.clone();
        move |t: f64, u: &[f64], du: &mut [f64]| eqs.eval(t, u, du, &mut ())
    };
    let mut dopri = muav::ode::Dopri5::new(3, muav::ode::Options::with_tolerance(1e-12));
    let mut u = x0.clone();
    let (first, last) = (25_000 - 4000 - 2000 + 1, 25_000 - 4000);
    let mut t = 0.0;
    let mut want = [0.0; 3];
    let mut f = [0.0; 3];
    for j in first..=last {
        let tj = j as f64 * 0.01;
        dopri
            .integrate(&mut f_rhs, t, &mut u, tj, &mut [], &mut ())
            .unwrap();
        t = tj;
        eqs.eval(t, &u, &mut f, &mut ()).unwrap();
        let norm2: f64 = f.iter().map(|v| v * v).sum();
        for c in 0..3 {
            want[c] += f[c] * f[c] / norm2 / 2000.0;
        }
    }
    let got = &s.attribution[1].weights;
    println!("CLV weights {got:?}\nflow direction {want:?}");
    for w in got {
        let c = ["u1", "u2", "u3"]
            .iter()
            .position(|n| *n == w.state)
            .unwrap();
        assert!(
            (w.weight - want[c]).abs() < 1e-8,
            "{} {} vs {}",
            w.state,
            w.weight,
            want[c]
        );
    }
    // The first covariant vector is (0, 0, 1).
    assert_eq!(s.attribution[0].dominant, "u3");
    assert!((s.attribution[0].weights[0].weight - 1.0).abs() < 1e-6);
    // Gram–Schmidt vector 2 is orthogonal to (0, 0, 1): no u3 weight at all.
    let g = lyapunov_spectrum(
        &mut AdSystem::new(eqs),
        &x0,
        &LyapunovOptions { clv: false, ..o },
    )
    .unwrap();
    let u3 = g.attribution[1]
        .weights
        .iter()
        .find(|w| w.state == "u3")
        .unwrap();
    assert!(
        u3.weight < 1e-6 && want[2] > 0.1,
        "{} vs {}",
        u3.weight,
        want[2]
    );
}

#[test]
fn maximal_exponent_by_directional_derivatives_equals_the_full_jacobian_run() {
    // k < n: J·y straight from a dual pass seeded with y, against the same run through the
    // full Jacobian (finite differences would differ; the AD full Jacobian is the reference).
    use muav::lyapunov::{AdSystem, DynamicalSystem, LyapunovOptions, lyapunov_spectrum};
    let sc = muav::scenario::builtin("lyapunov-sine").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x0 = sys.initial_state(&sc.initial_plant_state());
    let mut ad = AdSystem::new(sys.clone());
    // the directional derivative equals the Jacobian times the direction
    let n = ad.dim();
    let y: Vec<f64> = (0..2 * n)
        .map(|i| ((i * 7919) % 13) as f64 / 13.0 - 0.5)
        .collect();
    let (mut dx, mut dy, mut jac) = (vec![0.0; n], vec![0.0; 2 * n], vec![0.0; n * n]);
    let mut x = x0.clone();
    x[6] = 0.4;
    x[13] = 0.7;
    ad.rhs_and_tangent(0.3, &x, &y, 2, &mut dx, &mut dy)
        .unwrap();
    let mut f = vec![0.0; n];
    ad.rhs_and_jacobian(0.3, &x, &mut f, &mut jac).unwrap();
    assert_eq!(dx, f);
    for c in 0..2 {
        for i in 0..n {
            let jy: f64 = (0..n).map(|j| jac[i * n + j] * y[c * n + j]).sum();
            assert!(
                (dy[c * n + i] - jy).abs() < 1e-10 * (1.0 + jy.abs()),
                "({i},{c})"
            );
        }
    }
    // and a maximal-exponent run agrees with one through the full Jacobian (k = 1 both)
    let o = LyapunovOptions {
        t_end: 5.0,
        transient: 0.0,
        k: Some(1),
        clv: false,
        tangent_scheme: TangentScheme::Augmented,
        ..muav::analysis::default_vehicle_options()
    };
    let direct = lyapunov_spectrum(&mut AdSystem::new(sys.clone()), &x0, &o).unwrap();
    assert!(direct.trace_average.is_none());
    struct Full(AdSystem<muav::closed_loop::ClosedLoop>);
    impl DynamicalSystem for Full {
        fn dim(&self) -> usize {
            self.0.dim()
        }
        fn state_names(&self) -> Vec<String> {
            self.0.state_names()
        }
        fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), String> {
            self.0.rhs(t, x, dx)
        }
        fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<(), String> {
            self.0.jacobian(t, x, jac)
        }
    }
    let full = lyapunov_spectrum(&mut Full(AdSystem::new(sys)), &x0, &o).unwrap();
    assert!(full.trace_average.is_some());
    assert!(
        (direct.exponents[0] - full.exponents[0]).abs() < 1e-6,
        "{} vs {}",
        direct.exponents[0],
        full.exponents[0]
    );
}

/// `x' = A(t) x` with `A(t) = R(ωt) diag(a, b) R(ωt)ᵀ`, `R` the plane rotation: in the
/// rotating frame `z = Rᵀ x` the system has the constant matrix `[[a, ω], [−ω, b]]`, so
/// the exponents are the real parts of its eigenvalues,
/// `(a + b)/2 ± √(((a − b)/2)² − ω²)` — a time-varying Jacobian with a known spectrum.
struct RotatingSaddle {
    a: f64,
    b: f64,
    omega: f64,
}

impl GenericRhs for RotatingSaddle {
    type Workspace<T: muav::scalar::Scalar> = ();
    fn workspace<T: muav::scalar::Scalar>(&self) {}
    fn dim(&self) -> usize {
        2
    }
    fn eval<T: muav::scalar::Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        _ws: &mut (),
    ) -> Result<(), String> {
        let (s, c) = (self.omega * t).sin_cos();
        let (a, b) = (self.a, self.b);
        let (a11, a12, a22) = (
            a * c * c + b * s * s,
            (a - b) * c * s,
            a * s * s + b * c * c,
        );
        dx[0] = x[0] * a11 + x[1] * a12;
        dx[1] = x[0] * a12 + x[1] * a22;
        Ok(())
    }
}

#[test]
fn time_varying_linear_system_has_the_rotating_frame_spectrum_in_every_scheme() {
    let sys = RotatingSaddle {
        a: 1.0,
        b: -1.0,
        omega: 0.5,
    };
    let expected = (1.0f64 - 0.25).sqrt();
    for scheme in [
        TangentScheme::Augmented,
        TangentScheme::Magnus,
        TangentScheme::JacobianFree,
    ] {
        let o = LyapunovOptions {
            t_end: 510.0,
            transient: 10.0,
            rtol: 1e-8,
            atol: 1e-8,
            tangent_rtol: Some(1e-4),
            tangent_atol: Some(1e-4),
            tangent_scheme: scheme,
            ..LyapunovOptions::default()
        };
        let mut ad = AdSystem::new(RotatingSaddle { ..sys });
        let s = lyapunov_spectrum(&mut ad, &[1.0, 0.5], &o).unwrap();
        println!(
            "{scheme:?}: {:?}, sum {:.2e}, {} f, {} J",
            s.exponents, s.sum, s.rhs_evals, s.jacobian_evals
        );
        assert!((s.exponents[0] - expected).abs() < 5e-3, "{scheme:?}");
        assert!((s.exponents[1] + expected).abs() < 5e-3, "{scheme:?}");
        // tr A = a + b = 0 at all times (the Jacobian-free scheme forms no J, so no trace).
        match s.trace_average {
            Some(trace) => assert!(trace.abs() < 1e-9, "{scheme:?}"),
            None => assert_eq!(scheme, TangentScheme::JacobianFree),
        }
        assert!(s.sum.abs() < 1e-4, "{scheme:?}");
    }
}
