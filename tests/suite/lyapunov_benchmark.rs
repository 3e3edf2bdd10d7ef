//! The benchmark runs of issue 4 keep the accuracy of the engine's own checks.

use muav::lyapunov::*;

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
    assert!((s.sum - s.trace_average).abs() < 2e-3 * s.trace_average.abs());
}
