//! The whole-run workloads of `muav bench` (the Lorenz spectrum with the reference systems'
//! defaults over T = 1000 after 10, the `lyapunov-hold` spectrum with the vehicle defaults)
//! keep the accuracy of the engine's own checks.

use muav::analysis::default_vehicle_options;
use muav::lyapunov::*;

/// The settings of the Lorenz workload of `muav bench`.
fn lorenz_benchmark_options() -> LyapunovOptions {
    LyapunovOptions {
        t_end: 1010.0,
        transient: 10.0,
        ..default_reference_options()
    }
}

/// The Lorenz workload of `muav bench`.
fn lorenz_benchmark_run() -> muav::error::Result<Spectrum> {
    let lorenz = Lorenz::default();
    lyapunov_spectrum(
        &mut AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &lorenz_benchmark_options(),
    )
}

/// The `lyapunov-hold` workload of `muav bench`.
fn hold_benchmark_run() -> muav::error::Result<Spectrum> {
    let sc = muav::scenario::builtin("lyapunov-hold")?;
    let sys = sc.closed_loop(None)?;
    let x0 = sys.initial_state(&sc.initial_plant_state());
    lyapunov_spectrum(&mut AdSystem::new(sys), &x0, &default_vehicle_options())
}

#[test]
fn lorenz_benchmark_run_matches_the_literature_and_liouville() {
    let s = lorenz_benchmark_run().unwrap();
    let want = [0.9056, 0.0, -14.5723];
    let trace = Lorenz::default().trace();
    println!(
        "{:?}, |sum - trace| = {:.1e}, {} evaluations",
        s.exponents,
        (s.sum - trace).abs(),
        s.rhs_evals
    );
    assert!((s.exponents[0] - want[0]).abs() < 0.01 * want[0]);
    assert!(s.exponents[1].abs() < 0.01);
    assert!((s.exponents[2] - want[2]).abs() < 0.01 * want[2].abs());
    assert!((s.sum - trace).abs() < 1e-6);
    assert!((s.averaging_time - 1000.0).abs() < 1e-9);
}

#[test]
fn hold_benchmark_run_is_stable_and_complete() {
    let s = hold_benchmark_run().unwrap();
    assert_eq!(s.exponents.len(), 23);
    assert!(
        s.exponents[0] < 0.0,
        "the hover is stable: {:?}",
        s.exponents
    );
    assert!((s.sum - s.trace_average.unwrap()).abs() < 2e-3 * s.trace_average.unwrap().abs());
}

/// The benchmark's Magnus run agrees with the augmented scheme at a tight tolerance, where
/// both schemes integrate the same kind of trajectory: the exponents are T = 1000 averages
/// over different chaotic trajectories, so they agree to their statistical spread (about
/// 0.01 for λ1), and the Magnus run keeps Liouville's identity to round-off.
#[test]
fn magnus_benchmark_agrees_with_the_augmented_scheme() {
    let lorenz = Lorenz::default();
    let magnus = lorenz_benchmark_run().unwrap();
    let augmented = lyapunov_spectrum(
        &mut AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &LyapunovOptions {
            tangent_scheme: TangentScheme::Augmented,
            integrator: Integrator::Dop853,
            rtol: 1e-7,
            atol: 1e-7,
            tangent_rtol: None,
            tangent_atol: None,
            ..lorenz_benchmark_options()
        },
    )
    .unwrap();
    for (m, a) in magnus.exponents.iter().zip(&augmented.exponents) {
        assert!(
            (m - a).abs() < 0.015,
            "{:?} vs {:?}",
            magnus.exponents,
            augmented.exponents
        );
    }
    assert!((magnus.sum - lorenz.trace()).abs() < 1e-9);
    assert!(magnus.jacobian_evals > 0 && magnus.jacobian_evals < magnus.rhs_evals);
}

/// DOP853 meets the Liouville check at 1e-7 with about half the evaluations DOPRI5 needs
/// for it at 3e-8 (`docs/performance.md`: 338 000 against 690 000).
#[test]
fn dop853_halves_the_work_at_equal_liouville_accuracy() {
    let lorenz = Lorenz::default();
    let run = |integrator, tol| {
        let o = LyapunovOptions {
            integrator,
            rtol: tol,
            atol: tol,
            clv: false,
            tangent_scheme: TangentScheme::Augmented,
            tangent_rtol: None,
            tangent_atol: None,
            ..lorenz_benchmark_options()
        };
        lyapunov_spectrum(&mut AdSystem::new(lorenz), &lorenz.initial_state(), &o).unwrap()
    };
    let d5 = run(Integrator::Dopri5, 3e-8);
    let d8 = run(Integrator::Dop853, 1e-7);
    let trace = lorenz.trace();
    println!(
        "dopri5: {} evaluations, {:.1e}; dop853: {} evaluations, {:.1e}",
        d5.rhs_evals,
        (d5.sum - trace).abs(),
        d8.rhs_evals,
        (d8.sum - trace).abs()
    );
    assert!((d5.sum - trace).abs() < 1e-6 && (d8.sum - trace).abs() < 1e-6);
    assert!((d8.rhs_evals as f64) < 0.6 * d5.rhs_evals as f64);
    // At the same tolerance DOP853's Liouville error is smaller, not just its work.
    let d8_tight = run(Integrator::Dop853, 3e-8);
    assert!((d8_tight.sum - trace).abs() < 0.5 * (d5.sum - trace).abs());
}
