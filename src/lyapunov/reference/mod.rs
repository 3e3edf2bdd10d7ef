//! Built-in reference systems that validate the engine, generic over
//! [`Scalar`](crate::scalar::Scalar) so that their Jacobians come from automatic
//! differentiation like the vehicle's.
mod linear;
mod lorenz;
mod rossler;
pub use linear::LinearSystem;
pub use lorenz::Lorenz;
pub use rossler::Rossler;

use super::{Integrator, LyapunovOptions, TangentScheme};

/// The default settings for the reference systems (Lorenz, Rössler): T = 1000 averaged after
/// a transient of 100, QR every 0.01, covariant vectors on, 2 000 points of convergence
/// history, and the Magnus tangent scheme ([`TangentScheme::Magnus`]) at a tangent
/// tolerance of 5e-3 over the state integrated by DOPRI5 at `rtol = atol = 1e-5`.
///
/// The Magnus step keeps Liouville's identity (`sum = trace`) to round-off at any tolerance,
/// so these loose tolerances give the exponents to well within their statistical spread at
/// T = 1000 for a fraction of the work the augmented scheme needs (method and figures:
/// `docs/performance.md`).
pub fn default_reference_options() -> LyapunovOptions {
    LyapunovOptions {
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
