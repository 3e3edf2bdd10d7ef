//! The Magnus tangent scheme ([`TangentScheme::Magnus`](super::TangentScheme::Magnus)):
//! the state by the Runge–Kutta integrator alone, the tangent vectors by the fourth-order
//! Magnus method on steps of their own.
//!
//! **Why.** In the augmented scheme every Runge–Kutta stage needs `J` (for the 23-state
//! closed loop, three 8-wide dual-number passes through the multibody dynamics) and a
//! `23 × 23 × 23` product, and the stiff, fast-decaying directions of the closed loop
//! (eigenvalues down to −50 s⁻¹) keep the steps short. But `Y' = J(t) Y` is *linear*, and
//! along a smooth trajectory `J` changes on the time scale of the state, not of the
//! tangent directions. The Magnus method exploits both.
//!
//! **Step.** Over `[t, t + H]`, with `J₁, J₂` at the Gauss points `t + (1/2 ∓ √3/6) H`
//! (state from the integrator's dense output),
//!
//! ```text
//! Ω = H/2 (J₁ + J₂) + (√3/12) H² [J₂, J₁],     Y(t + H) = exp(Ω) Y(t)
//! ```
//!
//! (Iserles & Nørsett 1999; Blanes, Casas & Ros 2009, eq. (4.17)): fourth order, exact for
//! constant `J`, and unconditionally stable — `exp` handles any stiffness. Because the
//! commutator is traceless, `det exp(Ω) = exp(H/2 (tr J₁ + tr J₂))`: the sum of the
//! exponents equals the Gauss quadrature of `tr J` up to round-off (the quadrature is
//! accumulated as `trace_average`), whatever the step size.
//!
//! **Steps and QR points.** A tangent step covers `m ≥ 1` whole QR intervals
//! `[t_i, t_{i+m}]`; the tangent vectors at the QR points inside are
//! `Y(t_{i+j}) = exp(Ω/m)^j Y(t_i)` — exact at the step end, and at the inner points the
//! exponential interpolant with the step's mean generator (exact for constant `J`). So one
//! matrix exponential serves the whole step, and each QR point costs one `n × n × k`
//! product. When even one QR interval is too long, it is split into `p` Magnus sub-steps
//! whose exponentials are applied in turn.
//!
//! **Lazy QR points** (as in the augmented scheme, see [`tracker`](super::tracker)): the
//! `ln R_jj` telescope, so a QR point whose factors are not used (not a history point, not
//! in the covariant-vector window, not the end of the transient or of the run) need not be
//! factored. A step with no such point inside applies `exp(Ω)` once instead of `exp(Ω/m)`
//! `m` times. The tangent vectors are factored, and replaced by their `Q`, at the points
//! the tracker needs, after sub-stepped intervals, and before the generators' 1-norms
//! summed since the last factorisation could pass [`MAX_STRETCH`]: `‖exp(±Ω)‖₁ ≤ e^‖Ω‖₁`,
//! so no vector can then have grown or shrunk by more than `e^MAX_STRETCH`, and the
//! factorisation stays well conditioned.
//!
//! **Step-size control.** The commutator term `(√3/12) H² [J₂, J₁]` is the leading
//! difference between this method and the second-order one (`Ω = H/2 (J₁ + J₂)`), so its
//! Frobenius norm, divided by the tangent tolerance (`tangent_rtol`, else `rtol`), is a
//! conservative error ratio `err` (it scales as `H³`). A step with `err > 1` is retried
//! shorter; after a step `H ← H · clamp(0.9 err^(-1/3), 0.2, 4)`. A jump of `J` (a contact
//! switching) need not show in the commutator, so a tangent step is also kept within
//! [`STATE_STEP_FACTOR`] times the shortest state step it spans: where the state integrator
//! had to slow down, so does the tangent.
//!
//! The state integrator runs in one go from `t0` to `t_end`; the observer keeps the dense
//! output of the steps that the pending tangent step still needs (a pool of reused
//! buffers, so the run allocates only while that window first grows).

use super::expm::{MatrixExponential, col_major_times_columns, mat_mul};
use super::state_window::{StateWindow, TangentObserver, integrate_state};
use super::system::DynamicalSystem;
use super::tracker::Tracker;
use crate::error::{Error, Result};
use crate::ode::{Control, Integrator as Solver, Method, Observer, StepView, all_finite};
use std::cell::RefCell;

/// `√3 / 6`: the Gauss points are at `1/2 ∓ √3/6` of the step.
const GAUSS_OFFSET: f64 = 0.288_675_134_594_812_9;
/// `√3 / 12`: the weight of the commutator in the fourth-order Magnus generator.
const COMMUTATOR_WEIGHT: f64 = 0.144_337_567_297_406_4;
/// Step growth and shrink bounds and the safety factor of the controller.
const GROW_MAX: f64 = 4.0;
const SHRINK_MIN: f64 = 0.2;
const SAFETY: f64 = 0.9;
/// A tangent step spans at most this many times the shortest state step under it.
pub(super) const STATE_STEP_FACTOR: f64 = 4.0;
/// Largest sum of generator 1-norms between two factorisations of the tangent vectors
/// (lazy QR points): no vector can then have been stretched or shrunk by more than `e^8`,
/// so the vectors' condition number stays below `e^16 ≈ 1e7`, which Gram–Schmidt with
/// re-orthogonalisation factors to about 1e-9 relative. (The augmented scheme renormalises
/// at a measured spread of `e^2` instead: there the tangent vectors' entries must stay
/// O(1) for the integrator's error control; here nothing controls them.)
const MAX_STRETCH: f64 = 8.0;
/// Most QR intervals in one tangent step.
const MAX_INTERVALS: usize = 10_000;
/// Most sub-steps of one QR interval. Where `J` has a kink (rotor saturation, a contact
/// switching) the commutator estimate falls only like `H²`, and splitting further buys
/// little: the sub-steps stop here and the step is taken (its error then exceeds the
/// tolerance; the augmented scheme's state-and-tangent error control is the tool for
/// such runs).
const MAX_SUBSTEPS: usize = 16;

/// Integrates the state `x` (in place, from `x0` at the tracker's `t0` to its `t_end`) with
/// `solver`, and the tangent vectors `y` (`n × k`, orthonormal on entry) by the Magnus
/// scheme, feeding every QR point to `tracker`. Returns the number of Jacobian evaluations.
pub(super) fn run_magnus<M: Method, S: DynamicalSystem + ?Sized>(
    solver: &mut Solver<M>,
    system: &mut S,
    x: &mut [f64],
    y: &[f64],
    tracker: &mut Tracker,
    tolerance: f64,
) -> Result<usize> {
    let n = system.dim();
    let k = y.len() / n;
    let schedule = tracker.schedule;
    let cell = RefCell::new(system);
    let mut rhs = |t: f64, x: &[f64], dx: &mut [f64]| cell.borrow_mut().rhs(t, x, dx);
    let mut tangent = TangentStepper {
        system: &cell,
        tracker,
        n,
        k,
        window: StateWindow::new(schedule.t0),
        y: y.to_vec(),
        y_save: vec![0.0; n * k],
        y_tmp: vec![0.0; n * k],
        j1: vec![0.0; n * n],
        j2: vec![0.0; n * n],
        prod_a: vec![0.0; n * n],
        prod_b: vec![0.0; n * n],
        omega: vec![0.0; n * n],
        e: vec![0.0; n * n],
        x_at: vec![0.0; n],
        expm: MatrixExponential::new(n),
        at: 0,
        h_target: schedule.dt,
        tolerance,
        trace_since: 0.0,
        stretch: 0.0,
        jacobian_evals: 0,
        error: None,
    };
    integrate_state(solver, &mut rhs, x, schedule, &mut tangent, "Magnus")?;
    Ok(tangent.jacobian_evals)
}

/// The tangent half of the scheme, run as the state integrator's observer.
struct TangentStepper<'c, 't, 'p, S: DynamicalSystem + ?Sized> {
    system: &'c RefCell<&'c mut S>,
    tracker: &'t mut Tracker<'p>,
    n: usize,
    k: usize,
    /// Dense output of the state steps from the one containing QR point `at` on.
    window: StateWindow,
    /// Tangent vectors at QR point `at` (column-major `n × k`, orthonormal).
    y: Vec<f64>,
    y_save: Vec<f64>,
    y_tmp: Vec<f64>,
    j1: Vec<f64>,
    j2: Vec<f64>,
    prod_a: Vec<f64>,
    prod_b: Vec<f64>,
    /// The Magnus generator `Ω` of the current (sub-)step, transposed (row-major `Ωᵀ`).
    omega: Vec<f64>,
    /// Its exponential (of `Ω / m` for a step of `m` intervals), column-major.
    e: Vec<f64>,
    x_at: Vec<f64>,
    expm: MatrixExponential,
    /// QR point the tangent vectors are at.
    at: usize,
    /// Proposed tangent step length.
    h_target: f64,
    tolerance: f64,
    /// Integral of `tr J` since the last QR point handed to the tracker.
    trace_since: f64,
    /// Sum of the generators' 1-norms since then: the tangent vectors can have been
    /// stretched or shrunk by at most `e^stretch` each way.
    stretch: f64,
    jacobian_evals: usize,
    error: Option<Error>,
}

impl<S: DynamicalSystem + ?Sized> TangentObserver for TangentStepper<'_, '_, '_, S> {
    fn take_error(&mut self) -> Option<Error> {
        self.error.take()
    }
    fn reached(&self) -> usize {
        self.at
    }
    fn last(&self) -> usize {
        self.tracker.schedule.total
    }
}

impl<S: DynamicalSystem + ?Sized> Observer for TangentStepper<'_, '_, '_, S> {
    fn step(&mut self, view: &StepView) -> Control {
        self.window.push(view);
        let ends = self.tracker.check_envelope(view.t_new, view.y_new);
        if let Err(e) = self.advance() {
            self.error = Some(e);
            return Control::Stop;
        }
        // Drop the state steps that end before the current tangent point.
        self.window.drop_before(self.tracker.schedule.time(self.at));
        if ends {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

impl<S: DynamicalSystem + ?Sized> TangentStepper<'_, '_, '_, S> {
    /// Takes every tangent step whose end the state integrator has passed.
    fn advance(&mut self) -> Result<()> {
        let schedule = self.tracker.schedule;
        let total = schedule.total;
        // The last QR interval is shorter when the span is not a whole number of Δt; it is
        // then a tangent step of its own (the others share one exponential).
        let last_clipped = total >= 1
            && ((schedule.time(total) - schedule.time(total - 1)) - schedule.dt).abs()
                > 1e-9 * schedule.dt;
        while self.at < total {
            let dt = schedule.dt;
            let (m, p) = if self.h_target >= dt * (1.0 - 1e-9) {
                (((self.h_target / dt) * (1.0 + 1e-9)).floor() as usize, 1)
            } else {
                (
                    1,
                    ((dt / self.h_target).ceil() as usize).clamp(1, MAX_SUBSTEPS),
                )
            };
            let mut end = (self.at + m.clamp(1, MAX_INTERVALS)).min(total);
            if end == total && last_clipped && end - self.at > 1 {
                end = total - 1;
            }
            if schedule.time(end) > self.window.latest() {
                return Ok(());
            }
            let done = if p == 1 {
                self.whole_intervals(end)?
            } else {
                self.sub_steps(p)?
            };
            if done {
                self.at = if p == 1 { end } else { self.at + 1 };
            }
        }
        Ok(())
    }

    /// One Magnus step over the QR intervals `at..end`; `false` if it was rejected (with
    /// `h_target` reduced).
    fn whole_intervals(&mut self, end: usize) -> Result<bool> {
        let schedule = self.tracker.schedule;
        let (a, b) = (schedule.time(self.at), schedule.time(end));
        let h = b - a;
        let m = end - self.at;
        let cap = STATE_STEP_FACTOR * self.window.shortest_step(a, b);
        // (The margin keeps a cap equal to `h` up to rounding from rejecting forever.)
        if m > 1 && h > cap * (1.0 + 1e-9) {
            self.h_target = cap.max(schedule.dt);
            return Ok(false);
        }
        let (err, trace) = self.generator(a, h)?;
        if err > 1.0 {
            // Shorter: fewer intervals, or sub-steps of this one.
            self.h_target = h * shrink(err);
            return Ok(false);
        }
        self.h_target = h * grow(err);
        // No QR point inside the step is needed (lazy QR points): one exponential applied
        // once, if the vectors may be stretched that far without a factorisation.
        if m > 1 && (self.at + 1..end).all(|i| !self.tracker.needed(i)) {
            let norm = self.expm.compute(&self.omega, &mut self.e);
            if self.stretch + norm <= MAX_STRETCH {
                self.check_finite(a)?;
                col_major_times_columns(self.n, self.k, &self.e, &self.y, &mut self.y_tmp);
                std::mem::swap(&mut self.y, &mut self.y_tmp);
                for i in self.at + 1..end {
                    self.tracker.report_point(i)?;
                }
                self.end_interval(end, trace, norm, false)?;
                return Ok(true);
            }
        }
        let inv_m = 1.0 / m as f64;
        self.omega.iter_mut().for_each(|v| *v *= inv_m);
        let norm = self.expm.compute(&self.omega, &mut self.e);
        self.check_finite(a)?;
        for i in self.at + 1..=end {
            col_major_times_columns(self.n, self.k, &self.e, &self.y, &mut self.y_tmp);
            std::mem::swap(&mut self.y, &mut self.y_tmp);
            self.end_interval(i, trace * inv_m, norm, false)?;
        }
        Ok(true)
    }

    /// The QR interval `at..at + 1` in `p` Magnus sub-steps; `false` if a sub-step was
    /// rejected (the tangent vectors restored, `h_target` reduced).
    fn sub_steps(&mut self, p: usize) -> Result<bool> {
        let schedule = self.tracker.schedule;
        let a = schedule.time(self.at);
        let h = (schedule.time(self.at + 1) - a) / p as f64;
        self.y_save.copy_from_slice(&self.y);
        let (mut trace, mut worst) = (0.0, 0.0f64);
        for j in 0..p {
            let t = a + j as f64 * h;
            let (err, tr) = self.generator(t, h)?;
            if err > 1.0 && p < MAX_SUBSTEPS {
                self.y.copy_from_slice(&self.y_save);
                self.h_target = h * shrink(err);
                return Ok(false);
            }
            worst = worst.max(err);
            trace += tr;
            self.expm.compute(&self.omega, &mut self.e);
            self.check_finite(t)?;
            col_major_times_columns(self.n, self.k, &self.e, &self.y, &mut self.y_tmp);
            std::mem::swap(&mut self.y, &mut self.y_tmp);
        }
        self.h_target = h * grow(worst);
        self.end_interval(self.at + 1, trace, 0.0, true)
            .map(|()| true)
    }

    /// The fourth-order Magnus generator of `[t, t + h]` into `omega` (transposed); returns the error
    /// ratio (norm of the commutator term over the tolerance) and the Gauss quadrature of
    /// `∫ tr J`.
    fn generator(&mut self, t: f64, h: f64) -> Result<(f64, f64)> {
        self.jacobian_at(t + h * (0.5 - GAUSS_OFFSET), true)?;
        self.jacobian_at(t + h * (0.5 + GAUSS_OFFSET), false)?;
        let (norm_sq, trace) = match (
            self.n,
            self.j1.first_chunk::<9>(),
            self.j2.first_chunk::<9>(),
            self.omega.first_chunk_mut::<9>(),
        ) {
            // Three-dimensional flows (Lorenz, Rössler): constant sizes, stack scratch.
            (3, Some(j1), Some(j2), Some(omega)) => {
                fourth_order_generator(3, h, j1, j2, &mut [0.0; 9], &mut [0.0; 9], omega)
            }
            (n, ..) => fourth_order_generator(
                n,
                h,
                &self.j1,
                &self.j2,
                &mut self.prod_a,
                &mut self.prod_b,
                &mut self.omega,
            ),
        };
        Ok((norm_sq.sqrt() / self.tolerance, trace))
    }

    /// `J` at time `t` (state from the dense output) into `j1` (`first`) or `j2`.
    fn jacobian_at(&mut self, t: f64, first: bool) -> Result<()> {
        self.window.state_at(t, &mut self.x_at);
        let out = if first { &mut self.j1 } else { &mut self.j2 };
        self.jacobian_evals += 1;
        self.system
            .borrow_mut()
            .jacobian(t, &self.x_at, out)
            .map_err(|m| {
                Error::diverged_at(
                    format!("Lyapunov: Jacobian failed at t = {t}: {m}"),
                    t,
                    Vec::new(),
                )
            })?;
        if all_finite(out) {
            Ok(())
        } else {
            Err(Error::diverged(format!(
                "Lyapunov: non-finite Jacobian at t = {t}; state {:?}",
                self.x_at
            )))
        }
    }

    /// Fails if the exponential of the step from `t` is not finite.
    fn check_finite(&self, t: f64) -> Result<()> {
        if all_finite(&self.e) {
            Ok(())
        } else {
            Err(Error::diverged(format!(
                "Lyapunov: the tangent propagator from t = {t} is not finite; state {:?}",
                self.x_at
            )))
        }
    }

    /// Ends QR interval `i − 1 .. i`, whose `tr J` integral is `trace` and whose propagator
    /// has a generator of 1-norm `norm`: QR point `i` is handed to the tracker (which
    /// leaves `y` orthonormal) if `force`, if the tracker needs it, or if the vectors may
    /// have been stretched apart too far since the last factorisation; otherwise it is
    /// skipped (lazy QR points, see the module docs).
    fn end_interval(&mut self, i: usize, trace: f64, norm: f64, force: bool) -> Result<()> {
        self.trace_since += trace;
        self.stretch += norm;
        // The next interval's stretch is about `norm` again: factor before it could pass
        // the bound.
        if force || self.stretch + norm > MAX_STRETCH || self.tracker.needed(i) {
            let trace = std::mem::take(&mut self.trace_since);
            self.stretch = 0.0;
            self.record(i, trace)
        } else {
            self.tracker.report_point(i)
        }
    }

    /// Hands QR point `i` (tangent vectors in `y`, trace integral since the last point
    /// handed over) to the tracker, which leaves `y` orthonormal. The state is interpolated
    /// only for an error message.
    fn record(&mut self, i: usize, trace: f64) -> Result<()> {
        match self
            .tracker
            .process_renormalised(i, &[], &mut self.y, trace)
        {
            Err(e @ Error::Diverged { .. }) => {
                self.window
                    .state_at(self.tracker.schedule.time(i), &mut self.x_at);
                Err(Error::diverged(format!("{e}; state {:?}", self.x_at)))
            }
            other => other,
        }
    }
}

/// The fourth-order Magnus generator `Ω = h/2 (J₁ + J₂) + (√3/12) h² [J₂, J₁]` of a step of
/// length `h` from the row-major Jacobians at its Gauss points, written **transposed** into
/// `omega` (`exp(Ωᵀ) = exp(Ω)ᵀ` is then `exp(Ω)` column-major, the layout of the axpy-form
/// product with the tangent vectors); `prod_a`, `prod_b` are scratch. Returns the squared
/// Frobenius norm of the commutator term and the Gauss quadrature `h/2 (tr J₁ + tr J₂)`.
#[inline(always)]
fn fourth_order_generator(
    n: usize,
    h: f64,
    j1: &[f64],
    j2: &[f64],
    prod_a: &mut [f64],
    prod_b: &mut [f64],
    omega: &mut [f64],
) -> (f64, f64) {
    mat_mul(n, j2, j1, prod_a);
    mat_mul(n, j1, j2, prod_b);
    let (half, c) = (0.5 * h, COMMUTATOR_WEIGHT * h * h);
    let mut norm_sq = 0.0;
    for r in 0..n {
        for col in 0..n {
            let i = r * n + col;
            let correction = c * (prod_a[i] - prod_b[i]);
            norm_sq += correction * correction;
            omega[col * n + r] = half * (j1[i] + j2[i]) + correction;
        }
    }
    let trace = half * (0..n).map(|i| j1[i * n + i] + j2[i * n + i]).sum::<f64>();
    (norm_sq, trace)
}

/// Step-size factor after an accepted step with error ratio `err` (`err^(-1/3)`: the
/// commutator term scales as `H³`).
fn grow(err: f64) -> f64 {
    if err <= 0.0 {
        GROW_MAX
    } else {
        (SAFETY * inverse_cbrt(err)).clamp(SHRINK_MIN, GROW_MAX)
    }
}

/// `err^(-1/3)` for `err > 0`, as `exp(−ln(err) / 3)`: a step-size factor needs no more
/// than a few digits, and a logarithm and an exponential cost half of `cbrt`.
#[inline]
fn inverse_cbrt(err: f64) -> f64 {
    (err.ln() * (-1.0 / 3.0)).exp()
}

/// Step-size factor after a rejected step with error ratio `err > 1`.
fn shrink(err: f64) -> f64 {
    (SAFETY * inverse_cbrt(err)).clamp(SHRINK_MIN, SAFETY)
}
