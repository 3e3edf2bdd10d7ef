//! The Lyapunov engine (paper Sec. 3): spectra of any system of ordinary differential
//! equations.
//!
//! The paper judges the stability of the manipulating UAV by its Lyapunov exponents, eq. (6):
//! the average exponential rates at which nearby trajectories separate. This module computes
//! the full spectrum (or the `k` largest exponents) of any system `x' = f(t, x)` by the
//! Benettin/QR method on the variational equation `Y' = J(t, x) Y`:
//!
//! * [`DynamicalSystem`] — what the engine needs: `f` and its Jacobian `J`.
//!   [`GenericRhs`] + [`AdSystem`] give `J` exactly by forward-mode automatic
//!   differentiation of the same code that computes `f`; [`FiniteDifference`] is the
//!   checked fallback ([`jacobian_discrepancy`] compares the two).
//! * [`reference`](mod@reference) — Lorenz, Rössler and linear systems with known spectra.
//! * [`equations`] — systems written in a small text format (`x' = sigma*(y - x)`).
//! * [`lyapunov_spectrum`] with [`LyapunovOptions`] — the engine (see its module docs
//!   for the integration, error control and QR scheme), returning a [`Spectrum`]: the
//!   exponents, their sum and the time-averaged trace of `J` (which must agree), the
//!   Kaplan–Yorke dimension, the convergence history and, for each exponent, the state
//!   coordinates that dominate its (covariant) Lyapunov vector.
//!
//!
//! The engine knows nothing of vehicles: its code uses only [`ode`](crate::ode) (the
//! integrators), [`error`](crate::error) and [`scalar`](crate::scalar) (the dual numbers), and
//! `tests/suite/lyapunov_engine_alone.rs` compiles it with only those modules beside it. The
//! manipulating UAV as a system for it, and the studies of the vehicle (closed-loop and
//! plant spectra, stability maps, linearization, their reports), are in
//! [`analysis`](crate::analysis).
//!
//! ```
//! use muav::lyapunov::{AdSystem, Lorenz, LyapunovOptions, lyapunov_spectrum};
//! let lorenz = Lorenz::default();
//! let options = LyapunovOptions { t_end: 60.0, transient: 10.0, ..Default::default() };
//! let s = lyapunov_spectrum(&mut AdSystem::new(lorenz), &lorenz.initial_state(), &options)
//!     .unwrap();
//! assert!(s.exponents[0] > 0.5); // chaos
//! assert!((s.sum - lorenz.trace()).abs() < 1e-6); // Liouville: sum = tr J = -(σ + 1 + β)
//! ```
mod ad;
mod clv;
mod engine;
pub mod equations;
mod expm;
mod finite_difference;
mod jacobian_free;
mod magnus;
mod options;
mod qr;
pub mod reference;
mod spectrum;
mod state_window;
mod system;
mod tracker;
mod variational;

pub use ad::{AdStrategy, AdSystem, CHUNK, COLUMNS_UP_TO};
pub use engine::{lyapunov_spectrum, lyapunov_spectrum_with_progress, random_orthonormal};
pub use equations::{EquationSystem, SyntaxError};
pub use finite_difference::{FiniteDifference, jacobian_discrepancy};
pub use options::{Integrator, JacobianMethod, LyapunovOptions, TangentScheme};
pub use reference::{LinearSystem, Lorenz, Rossler, default_reference_options};
pub use spectrum::{
    Attribution, AttributionMethod, History, LostControl, Spectrum, StateWeight,
    kaplan_yorke_dimension,
};
pub use system::{DynamicalSystem, EnvelopeTest, GenericRhs};
