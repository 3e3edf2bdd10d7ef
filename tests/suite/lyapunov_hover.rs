//! The closed loop at the hover equilibrium (`lyapunov-hold`): the Lyapunov
//! exponents of an equilibrium are the real parts of the eigenvalues of its Jacobian, so
//! the spectrum must approach them as the averaging time grows; the sum must equal the
//! time-averaged trace (Liouville); and the closed loop's AD Jacobian must agree with
//! central differences, also in wall contact.

use muav::analysis::{default_vehicle_options, linearize};
use muav::lyapunov::*;

fn hold() -> (AdSystem<muav::closed_loop::ClosedLoop>, Vec<f64>) {
    let sc = muav::scenario::builtin("lyapunov-hold").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x0 = sys.initial_state(&sc.initial_plant_state());
    (AdSystem::new(sys), x0)
}

/// Largest |λ_i − Re μ_i| over the sorted lists, and whether each is within 0.05 or 3 %.
fn compare(exponents: &[f64], real_parts: &[f64]) -> (f64, bool) {
    let mut worst = 0.0f64;
    let mut ok = true;
    for (l, m) in exponents.iter().zip(real_parts) {
        let d = (l - m).abs();
        worst = worst.max(d);
        ok &= d < 0.05 || d < 0.03 * m.abs();
    }
    (worst, ok)
}

#[test]
fn hover_spectrum_approaches_the_real_parts_of_the_eigenvalues() {
    let (mut ad, x0) = hold();
    // The hover state is an equilibrium of the closed loop.
    let mut f = vec![0.0; x0.len()];
    ad.rhs(0.0, &x0, &mut f).unwrap();
    assert!(f.iter().all(|v| v.abs() < 1e-9), "{f:?}");

    let lin = linearize(&mut ad, 0.0, &x0).unwrap();
    let real_parts: Vec<f64> = lin.eigenvalues.iter().map(|e| e[0]).collect();
    let n = x0.len();
    let trace: f64 = (0..n).map(|i| lin.jacobian[i][i]).sum();
    assert!(real_parts.iter().all(|&r| r < 0.0), "the hover is stable");

    let mut run = |t_end: f64| {
        let o = LyapunovOptions {
            t_end,
            ..default_vehicle_options()
        };
        lyapunov_spectrum(&mut ad, &x0, &o).unwrap()
    };
    let short = run(20.0);
    let long = run(60.0);
    let (gap_short, _) = compare(&short.exponents, &real_parts);
    let (gap_long, ok_long) = compare(&long.exponents, &real_parts);
    println!("eigenvalue real parts {real_parts:.3?}");
    println!("T = 60 exponents      {:.3?}", long.exponents);
    println!("largest gap: T = 20: {gap_short:.3}, T = 60: {gap_long:.3}");
    assert!(ok_long, "each exponent within 0.05 or 3 % at T = 60");
    assert!(gap_long < 0.6 * gap_short, "the gap shrinks with T");

    for s in [&short, &long] {
        // J is constant along the equilibrium, so its time average is tr J(x0) ...
        assert!((s.trace_average.unwrap() - trace).abs() < 1e-9 * trace.abs());
        // ... and Liouville: the sum of all exponents is that trace, to the tangent
        // tolerance (1e-3) times the column growth allowance.
        let rel = (s.sum - s.trace_average.unwrap()).abs() / trace.abs();
        println!(
            "T = {}: sum {:.4}, trace {:.4}, relative {rel:.1e}, {} evaluations",
            s.averaging_time,
            s.sum,
            s.trace_average.unwrap(),
            s.rhs_evals
        );
        assert!(rel < 2e-3);
    }
}

#[test]
fn tighter_tangent_tolerance_changes_the_hover_spectrum_little() {
    // The convergence study of the augmented scheme's tangent tolerance of 1e-3: against
    // the same 20 s run with the tangent vectors at 1e-6, every exponent moves by less
    // than 0.5 % of the fastest one.
    let (mut ad, x0) = hold();
    let augmented = LyapunovOptions {
        tangent_scheme: TangentScheme::Augmented,
        tangent_rtol: Some(1e-3),
        tangent_atol: Some(1e-3),
        ..default_vehicle_options()
    };
    let loose = lyapunov_spectrum(&mut ad, &x0, &augmented).unwrap();
    let tight = lyapunov_spectrum(
        &mut ad,
        &x0,
        &LyapunovOptions {
            tangent_rtol: None,
            tangent_atol: None,
            ..augmented
        },
    )
    .unwrap();
    let fastest = tight.exponents.last().unwrap().abs();
    let worst = loose
        .exponents
        .iter()
        .zip(&tight.exponents)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "largest change {worst:.2e} ({:.2} % of the fastest); evaluations {} vs {}",
        100.0 * worst / fastest,
        loose.rhs_evals,
        tight.rhs_evals
    );
    assert!(worst < 5e-3 * fastest);
    assert!(loose.rhs_evals < tight.rhs_evals);
}

#[test]
fn closed_loop_jacobian_in_wall_contact_matches_finite_differences() {
    // The trajectory-tracking scenario is in contact with the wall at t = 1 s.
    let mut sc = muav::scenario::builtin("trajectory-tracking").unwrap();
    sc.t_end = 1.0;
    let run = muav::scenario::simulate(&sc, None, None).unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x = run.final_state;
    let mut ws = muav::closed_loop::ClosedLoopWorkspace::<f64>::new(&sys);
    let mut f = vec![0.0; x.len()];
    sys.rhs(1.0, &x, &mut f, &mut ws).unwrap();
    assert!(
        ws.signals.contact_force > 0.1,
        "in contact: force {}",
        ws.signals.contact_force
    );
    let mut ad = AdSystem::new(sys);
    let d = jacobian_discrepancy(&mut ad, 1.0, &x).unwrap();
    println!("AD vs central differences in contact: {d:.2e}");
    assert!(d < 1e-6, "discrepancy {d}");
}

/// The augmented scheme at tight tolerances (state and tangent vectors at 1e-6, the
/// reference) against the Magnus scheme at its default tangent tolerance, on `scenario`.
fn magnus_against_tight_augmented(scenario: &str) -> (Spectrum, Spectrum) {
    let sc = muav::scenario::builtin(scenario).unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x0 = sys.initial_state(&sc.initial_plant_state());
    let mut ad = AdSystem::new(sys);
    let magnus = lyapunov_spectrum(&mut ad, &x0, &default_vehicle_options()).unwrap();
    let reference = lyapunov_spectrum(
        &mut ad,
        &x0,
        &LyapunovOptions {
            tangent_scheme: TangentScheme::Augmented,
            tangent_rtol: None,
            tangent_atol: None,
            ..default_vehicle_options()
        },
    )
    .unwrap();
    (magnus, reference)
}

#[test]
fn magnus_scheme_matches_the_tight_augmented_run() {
    // Hover (constant J: Magnus is exact) and the arm swinging as sin t (time-varying J):
    // every exponent within 1e-3 of the augmented scheme at 1e-6, for a small fraction of
    // its Jacobians; and Liouville holds to round-off, since the commutator is traceless.
    for scenario in ["lyapunov-hold", "lyapunov-sine"] {
        let (magnus, reference) = magnus_against_tight_augmented(scenario);
        let worst = magnus
            .exponents
            .iter()
            .zip(&reference.exponents)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let trace = magnus.trace_average.unwrap();
        println!(
            "{scenario}: largest difference {worst:.1e}; Magnus {} f + {} J, augmented {} (f, J); \
             |sum − trace| {:.1e} vs {:.1e}",
            magnus.rhs_evals,
            magnus.jacobian_evals,
            reference.rhs_evals,
            (magnus.sum - trace).abs(),
            (reference.sum - reference.trace_average.unwrap()).abs()
        );
        assert!(worst < 1e-3, "{scenario}");
        assert!(
            (magnus.sum - trace).abs() < 1e-9 * trace.abs(),
            "{scenario}"
        );
        assert!((trace - reference.trace_average.unwrap()).abs() < 1e-6 * trace.abs());
        assert!(
            magnus.jacobian_evals < reference.rhs_evals / 4,
            "{scenario}"
        );
    }
}
