//! # DOP853: Dormand–Prince 8(5,3) with 7th-order dense output
//!
//! Hairer's `dop853` (Hairer I, Sec. II.10): the explicit Runge–Kutta method of order 8
//! of Prince & Dormand (1981) with twelve stages, run on the same step loop as
//! [`Dopri5`](super::Dopri5) ([`Integrator`]: step-size control, events, observer,
//! statistics). Coefficients in [`tableau`].
//!
//! * **Step.** Stages `k1..k12` give the 8th-order solution `y1 = y + h Σ b_i k_i`;
//!   `k13 = f(t + h, y1)` is evaluated after acceptance and is the next step's `k1`
//!   (FSAL): 12 evaluations per accepted step, 11 per rejected one.
//! * **Error estimate** (Hairer I, eq. (10.17)). With `err5_i = h Σ e_i k_i` (the 5th-order
//!   embedded difference) and `err3_i = h (Σ b_i k_i − bhh1 k1 − bhh2 k9 − bhh3 k12)`
//!   (a 3rd-order one), scaled by `sk_i = atol_i + rtol_i max(|y0_i|, |y1_i|)`,
//!   `err = ||err5||² / sqrt(||err5||² + 0.01 ||err3||²) / sqrt(n)` (sums of squares):
//!   an estimate that behaves like `h^8` for small `h` while staying robust when the
//!   5th-order difference is accidentally small.
//! * **Step-size control** as in `dopri5` with `fac = err^(1/8 − 0.2 β) / err_old^β / safety`;
//!   `dop853`'s own defaults are `safety = 0.9`, `fac_min = 0.333`, `fac_max = 6`, `β = 0`
//!   ([`Options::with_dop853_control`](super::Options::with_dop853_control)), the initial
//!   step guess uses `h^8` (`hinit` with `IORD = 8`).
//! * **Dense output** (`contd8`). Three further stages `k14..k16` (at `c = 0.1, 0.2, 7/9`)
//!   give a continuous extension of order 7, `u(θ) = r1 + θ (r2 + θ1 (r3 + θ (r4 + θ1 (r5
//!   + θ (r6 + θ1 (r7 + θ r8))))))`. They cost three evaluations per step, so they are made
//!   only when needed: always while events are located, otherwise when the observer's
//!   [`Observer::dense_needed`](super::Observer::dense_needed) says so (default yes). For
//!   a step whose dense output was declined the [`StepView`](super::StepView) interpolates
//!   with the free cubic Hermite polynomial `r1..r4`.
//! * Stiffness detection of `dop853` is not implemented (as for DOPRI5).
//!
//! ```
//! use muav::ode::{Dop853, Options};
//! let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
//!     dy[0] = y[1];
//!     dy[1] = -y[0];
//!     Ok(())
//! };
//! let mut solver = Dop853::new(2, Options::with_tolerance(1e-12).with_dop853_control());
//! let mut y = [0.0, 1.0];
//! solver.integrate(&mut rhs, 0.0, &mut y, 10.0, &mut [], &mut ()).unwrap();
//! assert!((y[0] - 10f64.sin()).abs() < 1e-10);
//! ```

mod stages;
pub mod tableau;

use super::integrator::Integrator;
use stages::Dop853Stages;

/// Hairer's DOP853: the Dormand–Prince 8(5,3) integrator with 7th-order dense output and
/// event location, for systems of a fixed dimension.
pub type Dop853 = Integrator<Dop853Stages>;
