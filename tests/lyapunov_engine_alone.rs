//! The Lyapunov engine stands alone: this program compiles `src/lyapunov` with only the
//! modules it may use beside it (`ode`, `error`, `scalar`), so a `use` of a vehicle module
//! (model, dynamics, closed loop, scenario, output, analysis) in the engine fails to build
//! here. It then computes a spectrum with the engine so compiled: the Lorenz exponents.
//!
//! `harness = false` (Cargo.toml): the engine's unit tests are not compiled a second time.
#![allow(unused, missing_docs)]

#[path = "../src/error.rs"]
mod error;
#[path = "../src/lyapunov/mod.rs"]
mod lyapunov;
#[path = "../src/ode/mod.rs"]
mod ode;
#[path = "../src/scalar.rs"]
mod scalar;

use lyapunov::{AdSystem, Lorenz, LyapunovOptions, lyapunov_spectrum};

fn main() {
    let lorenz = Lorenz::default();
    let options = LyapunovOptions {
        t_end: 110.0,
        transient: 10.0,
        ..lyapunov::default_reference_options()
    };
    let s = lyapunov_spectrum(
        &mut AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &options,
    )
    .expect("the Lorenz spectrum");
    // Chaos, and Liouville's identity: the exponents sum to tr J = -(σ + 1 + β).
    assert!(s.exponents[0] > 0.5, "{:?}", s.exponents);
    assert!((s.sum - lorenz.trace()).abs() < 1e-6, "{:?}", s.exponents);
    println!("test lyapunov_engine_alone ... ok\n\ntest result: ok. 1 passed; 0 failed");
}
