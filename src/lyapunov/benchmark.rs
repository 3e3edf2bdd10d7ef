//! The two whole-run figures of issue 4, as functions a benchmark (`muav bench`) can time
//! with exactly the settings the engine's module docs report numbers for.
//!
//! * [`lorenz_benchmark_run`] — `lyapunov_lorenz_ms`: Lorenz, full spectrum.
//! * [`hold_benchmark_run`] — `lyapunov_hold_ms`: the `lyapunov-hold` closed loop, all 23
//!   exponents.

use super::{
    AdSystem, Integrator, Lorenz, LyapunovOptions, Spectrum, TangentScheme, lyapunov_spectrum,
};
use crate::error::Result;

/// Settings of [`lorenz_benchmark_run`], and the defaults of the built-in reference systems:
/// a transient of 10 (the start `(1, 1, 1)` reaches the attractor within a few time units),
/// then T = 1000 averaged, QR every 0.01, covariant vectors on, and the Magnus tangent
/// scheme ([`TangentScheme::Magnus`]) at a tangent tolerance of 5e-3 over the state
/// integrated by DOPRI5 at `rtol = atol = 1e-5`, with 2 000 points of convergence history
/// (every 50th QR point).
///
/// * **History.** Each history point is a QR factorisation that the Magnus scheme's lazy
///   QR points could otherwise skip, and it splits the tangent step that spans it. The
///   general default of 10 000 points (one every 0.1 time units) made 12 700
///   factorisations and split 8 300 of the 38 000 Magnus steps; 2 000 points (still more
///   than one per pixel column of the convergence figure) make the run 6.4 % cheaper, and
///   the exponents differ in the fourteenth digit (the `ln R_jj` telescope).
/// * **Tangent tolerance.** Along one state trajectory (the state integration does not see
///   the tangent tolerance), the exponents at 5e-3 are within 3.3e-4 of those at 1e-5
///   (3.2e-4, 3.3e-4, 1.4e-5 for λ1, λ2, λ3; 3e-3: 2.1e-4; 1e-3: 8e-6; 1e-2: 1.1e-3), a
///   tenth of the statistical spread below, for 76 000 Jacobians instead of 606 000.
/// * **State tolerance.** The flow is chaotic, so no tolerance reproduces one trajectory
///   over T = 1000; what matters is that the numerical trajectory stays on the attractor
///   and the tangent vectors follow its linearisation. λ1 from state tolerances 1e-4 to
///   1e-7 (both integrators) scatters over 0.904–0.911 without a trend: the statistical
///   spread of a T = 1000 average, which a tighter state tolerance does not reduce.
/// * **Liouville.** The Magnus step's generator has the trace of the Gauss quadrature of
///   `tr J`, so `|sum − trace|` is round-off (about 2e-12), whatever the tolerances.
///
/// The engine's module docs compare this with the augmented scheme, which needs DOP853 at
/// 1e-7 (338 000 evaluations of f and J) for `|sum − trace| < 1e-6`.
pub fn lorenz_benchmark_options() -> LyapunovOptions {
    LyapunovOptions {
        t_end: 1010.0,
        transient: 10.0,
        dt_qr: 0.01,
        rtol: 1e-5,
        atol: 1e-5,
        tangent_rtol: Some(5e-3),
        tangent_atol: Some(5e-3),
        tangent_scheme: TangentScheme::Magnus,
        integrator: Integrator::Dopri5,
        history_max: 2_000,
        ..LyapunovOptions::default()
    }
}

/// `lyapunov_lorenz_ms`: the Lorenz spectrum with [`lorenz_benchmark_options`] from
/// `(1, 1, 1)`, Jacobian by automatic differentiation. Gives about
/// (0.908, 0.001, −14.575) with `|sum − trace| ≈ 2e-12`. (The options are valid and the flow
/// is bounded, so the `Err` case does not occur; it is kept so that nothing can panic.)
pub fn lorenz_benchmark_run() -> Result<Spectrum> {
    let lorenz = Lorenz::default();
    lyapunov_spectrum(
        &mut AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &lorenz_benchmark_options(),
    )
}

/// Settings of [`hold_benchmark_run`], and the defaults of every vehicle spectrum: 20 s
/// from the hover equilibrium, no transient, QR every 0.02 s (1 000 points of history and
/// covariant vectors over 20 s), all 23 exponents, covariant vectors on, the state at
/// `rtol = atol = 1e-6`, and the tangent vectors by the Magnus scheme
/// ([`TangentScheme::Magnus`]) at a tangent tolerance of 1e-2. That tolerance bounds the
/// commutator term of each Magnus step, a conservative error measure (it is the error of
/// the second-order method, two orders below the one taken): on `lyapunov-sine` every
/// exponent at 1e-2 (1 608 Jacobians) is within 1.1e-6 of the run at 1e-3 (3 466) and
/// within 1.1e-4 of the augmented scheme at 1e-6 for state and tangent (22 700 evaluations
/// of f and J); the hover's constant Jacobian makes Magnus exact at any step
/// (`tests/lyapunov_hover.rs`). QR every 0.01 s gives the same exponents to 1e-9 and
/// attribution at twice the bookkeeping (the tangent step is independent of Δt).
pub fn hold_benchmark_options() -> LyapunovOptions {
    LyapunovOptions {
        t_end: 20.0,
        transient: 0.0,
        dt_qr: 0.02,
        rtol: 1e-6,
        atol: 1e-6,
        tangent_rtol: Some(1e-2),
        tangent_atol: Some(1e-2),
        tangent_scheme: TangentScheme::Magnus,
        ..LyapunovOptions::default()
    }
}

/// `lyapunov_hold_ms`: the spectrum of the `lyapunov-hold` scenario's closed loop
/// (`builtin("lyapunov-hold")`, `closed_loop(None)`, [`AdSystem::new`], from
/// `initial_state(initial_plant_state())`) with [`hold_benchmark_options`]. The hover is an
/// equilibrium, so the exponents approach the real parts of the Jacobian's eigenvalues
/// (`tests/lyapunov_hover.rs`).
pub fn hold_benchmark_run() -> Result<Spectrum> {
    let sc = crate::scenario::builtin("lyapunov-hold")?;
    let sys = sc.closed_loop(None)?;
    let x0 = sys.initial_state(&sc.initial_plant_state());
    lyapunov_spectrum(&mut AdSystem::new(sys), &x0, &hold_benchmark_options())
}
