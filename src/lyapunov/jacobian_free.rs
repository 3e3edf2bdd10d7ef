//! The Jacobian-free tangent scheme
//! ([`TangentScheme::JacobianFree`](super::TangentScheme::JacobianFree)): the state by the
//! Runge–Kutta integrator alone, the `k` tangent vectors by an explicit Runge–Kutta method
//! of their own whose stages need only the directional derivatives `J(x(t))·y`, with the
//! state read from the integrator's dense output.
//!
//! **Why.** In the augmented scheme every stage of the state's Dormand–Prince step carries
//! the tangent vectors along, so each of the six evaluations per step is a dual-number
//! pass. Where a stiff or fast-moving state needs much shorter steps than the tangent
//! vectors (needed to about 1e-3) do, the state here costs six `f64` evaluations per step
//! and the tangent vectors three directional derivatives per (longer) step of their own,
//! up to the stability limit of the fast directions. On the vehicle's stability map that is
//! about a fifth less work at the same accuracy (`docs/performance.md`).
//!
//! **Step.** Bogacki & Shampine's 3(2) pair (Appl. Math. Lett. 2, 1989; the method of
//! MATLAB's `ode23`) on `y' = J(x(t)) y`:
//!
//! ```text
//! k₁ = J(t) y,  k₂ = J(t + h/2) (y + h/2 k₁),  k₃ = J(t + 3h/4) (y + 3h/4 k₂),
//! y₊ = y + h (2/9 k₁ + 1/3 k₂ + 4/9 k₃),      k₄ = J(t + h) y₊,
//! err = h (−5/72 k₁ + 1/12 k₂ + 1/9 k₃ − 1/8 k₄)
//! ```
//!
//! third order, the error estimate from the embedded second-order solution, and first
//! same as last (`k₄` is the next step's `k₁`), so three directional derivatives per step.
//! Each `J·y` is one dual-number pass of the system's right-hand side
//! ([`DynamicalSystem::rhs_and_tangent`], up to [`CHUNK`](super::CHUNK) vectors per pass),
//! or, for [`JacobianMethod::FiniteDifference`](super::JacobianMethod::FiniteDifference)
//! or a system without directional derivatives, a central difference of two evaluations
//! per vector. Of the third-order methods with three evaluations per step this one has
//! the common stability interval `[−2.51, 0]` on the real axis (an eigenvalue of −50 caps
//! the step at 50 ms).
//!
//! **Step-size control.** The error is measured in the root-mean-square norm of Hairer's
//! codes with the tangent tolerances (`tangent_rtol`, `tangent_atol`, else the state's) and
//! controlled by `dopri5`'s PI controller with the third-order exponent (no growth right
//! after a rejection), which rejects fewer steps than a plain controller where `J` jumps
//! (a rotor saturating switches its force's derivative off) and at the stability limit.
//! The estimate sees a jump of `J` directly, so no coupling to the state's steps is needed.
//! A step ten times shorter than the shortest state step it spans is taken whatever its
//! error: where a tumbling vehicle grazes the Euler angles' singularity (pitch ±90°), `J`
//! grows without bound and the controller would otherwise shrink the step until a stage
//! lands on the singularity itself (the exponents there are artefacts of the singular
//! coordinates anyway; by default such runs end earlier, where the state leaves the
//! system's envelope,
//! [`LyapunovOptions::stop_at_envelope`](super::LyapunovOptions::stop_at_envelope)).
//! A stage whose interpolated state fails to evaluate is retried with a shorter step.
//!
//! **QR points.** Tangent steps end where the controller puts them, except that none passes
//! the next QR point whose factors are used ([`Tracker::needed`]: history points, the end
//! of the transient and of the run, the covariant-vector window), where the vectors are
//! factored; the QR points passed are only counted (the lazy QR points of the
//! [`tracker`](super::tracker)). When the vectors have grown or shrunk by more than
//! `e^RENORMALISE_SPREAD` since the last factorisation, the next QR point is factored too.
//! The trace of `J` is not available (no Jacobian is formed), so the spectrum has no
//! `trace_average`.

use super::state_window::{StateWindow, TangentObserver, integrate_state};
use super::system::DynamicalSystem;
use super::tracker::{RENORMALISE_SPREAD, Tracker};
use crate::error::{Error, Result};
use crate::ode::{Control, Controller, Integrator as Solver, Method, Observer, Options, StepView};
use std::cell::RefCell;

/// Bogacki–Shampine 3(2): nodes and coupling of stages 2 and 3.
const C2: f64 = 0.5;
const C3: f64 = 0.75;
/// Weights of the third-order solution.
const B1: f64 = 2.0 / 9.0;
const B2: f64 = 1.0 / 3.0;
const B3: f64 = 4.0 / 9.0;
/// Third-order minus second-order weights (the error estimate).
const E1: f64 = -5.0 / 72.0;
const E2: f64 = 1.0 / 12.0;
const E3: f64 = 1.0 / 9.0;
const E4: f64 = -1.0 / 8.0;
/// A tangent step this much shorter than the shortest state step it spans is taken even if
/// its error estimate exceeds the tolerance: the tangent vectors cannot be resolved more
/// finely than the trajectory they ride on (a tumbling vehicle grazing the Euler angles'
/// singularity, where `J` grows without bound).
const FINEST: f64 = 0.1;
/// Step ratio of a retry after a stage failed to evaluate.
const SHRINK_MIN: f64 = 0.2;

/// Tolerances of the tangent vectors.
#[derive(Debug, Clone, Copy)]
pub(super) struct TangentTolerance {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

/// Integrates the state `x` (in place, from `x0` at the tracker's `t0` to its `t_end`) with
/// `solver`, and the tangent vectors `y` (`n × k`, orthonormal on entry) by the
/// Jacobian-free scheme, feeding the QR points to `tracker`. `finite_difference` takes the
/// directional derivatives by central differences instead of the system's own. Returns the
/// number of directional-derivative evaluations (passes).
pub(super) fn run_jacobian_free<M: Method, S: DynamicalSystem + ?Sized>(
    solver: &mut Solver<M>,
    system: &mut S,
    x: &mut [f64],
    y: &[f64],
    tracker: &mut Tracker,
    tolerance: TangentTolerance,
    finite_difference: bool,
) -> Result<usize> {
    let n = system.dim();
    let nk = y.len();
    let schedule = tracker.schedule;
    let directions = if finite_difference {
        0
    } else {
        system.tangent_directions()
    };
    let cell = RefCell::new(system);
    let mut rhs = |t: f64, x: &[f64], dx: &mut [f64]| cell.borrow_mut().rhs(t, x, dx);
    let mut tangent = Stepper {
        system: &cell,
        tracker,
        n,
        directions,
        window: StateWindow::new(schedule.t0),
        y: y.to_vec(),
        stage: vec![0.0; nk],
        k1: vec![0.0; nk],
        k2: vec![0.0; nk],
        k3: vec![0.0; nk],
        k4: vec![0.0; nk],
        x_at: vec![0.0; n],
        f: vec![0.0; n],
        x_fd: vec![0.0; n],
        f_fd: vec![0.0; n],
        fsal: false,
        t: schedule.t0,
        at: 0,
        stop: 0,
        h_target: schedule.dt,
        tolerance,
        control: controller(),
        evals: 0,
        error: None,
    };
    tangent.stop = tangent.next_needed(0);
    integrate_state(solver, &mut rhs, x, schedule, &mut tangent, "Jacobian-free")?;
    Ok(tangent.evals)
}

/// The tangent half of the scheme, run as the state integrator's observer.
struct Stepper<'c, 't, 'p, S: DynamicalSystem + ?Sized> {
    system: &'c RefCell<&'c mut S>,
    tracker: &'t mut Tracker<'p>,
    n: usize,
    /// Vectors per directional-derivative pass of the system (0: central differences).
    directions: usize,
    /// Dense output of the state steps from the one containing `t` on.
    window: StateWindow,
    /// Tangent vectors at time `t` (column-major `n × k`).
    y: Vec<f64>,
    stage: Vec<f64>,
    /// Stage derivatives; `k1` holds `J(t)·y` when `fsal` is set.
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    x_at: Vec<f64>,
    f: Vec<f64>,
    x_fd: Vec<f64>,
    f_fd: Vec<f64>,
    fsal: bool,
    /// Time the tangent vectors are at.
    t: f64,
    /// Last QR point at or before `t`.
    at: usize,
    /// The next QR point where the vectors are factored (needed by the tracker, or due for
    /// renormalisation): no step passes it.
    stop: usize,
    /// Proposed tangent step length.
    h_target: f64,
    tolerance: TangentTolerance,
    /// Step-size control.
    control: Controller,
    evals: usize,
    error: Option<Error>,
}

impl<S: DynamicalSystem + ?Sized> TangentObserver for Stepper<'_, '_, '_, S> {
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

impl<S: DynamicalSystem + ?Sized> Observer for Stepper<'_, '_, '_, S> {
    fn step(&mut self, view: &StepView) -> Control {
        self.window.push(view);
        let ends = self.tracker.check_envelope(view.t_new, view.y_new);
        if ends {
            // The run now ends at this step's end: the last stop is there.
            self.stop = self.stop.min(self.tracker.schedule.total);
        }
        if let Err(e) = self.advance() {
            self.error = Some(e);
            return Control::Stop;
        }
        self.window.drop_before(self.t);
        if ends {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

impl<S: DynamicalSystem + ?Sized> Stepper<'_, '_, '_, S> {
    /// Takes every tangent step whose end the state integrator has passed.
    fn advance(&mut self) -> Result<()> {
        let schedule = self.tracker.schedule;
        while self.at < schedule.total {
            let t = self.t;
            let remaining = schedule.time(self.stop) - t;
            let (t_end, at_stop) = if self.h_target >= remaining * (1.0 - 1e-9) {
                (schedule.time(self.stop), true)
            } else if 2.0 * self.h_target >= remaining {
                // Two equal steps to the stop rather than a sliver before it.
                (t + 0.5 * remaining, false)
            } else {
                (t + self.h_target, false)
            };
            if t_end > self.window.latest() {
                return Ok(());
            }
            if !self.try_step(t, t_end - t)? {
                continue;
            }
            self.t = t_end;
            // Count the QR points passed; factor the stop if the step ended there.
            let last = if at_stop { self.stop - 1 } else { self.stop };
            while self.at < last && schedule.time(self.at + 1) <= t_end {
                self.at += 1;
                self.tracker.report_point(self.at)?;
            }
            if at_stop {
                self.factor(self.stop)?;
            } else if self.stop > self.at + 1
                && self.tracker.spread_of(&self.y) > RENORMALISE_SPREAD
            {
                // Spread too far: factor at the next QR point.
                self.stop = self.at + 1;
            }
        }
        Ok(())
    }

    /// The first QR point after `i` that has to be factored.
    fn next_needed(&self, i: usize) -> usize {
        let total = self.tracker.schedule.total;
        (i + 1..total)
            .find(|&j| self.tracker.needed(j))
            .unwrap_or(total)
    }

    /// One Bogacki–Shampine step from `t` over `h`: `true` and `y` advanced if accepted,
    /// `false` (and `h_target` reduced) if rejected.
    fn try_step(&mut self, t: f64, h: f64) -> Result<bool> {
        if h <= 1e-14 * t.abs().max(1.0) {
            return Err(Error::diverged(format!(
                "Lyapunov (Jacobian-free): tangent step size underflow at t = {t}; state {:?}",
                self.x_at
            )));
        }
        if !self.fsal {
            self.stage.copy_from_slice(&self.y);
            self.directional(t, Slot::K1)?;
            self.fsal = true;
        }
        match self.later_stages(t, h) {
            Ok(()) => {}
            // The interpolated state at a stage may fail where the integrator's own stages
            // did not (a singular attitude passed closely): shorter steps move the stages.
            Err(_) if h > 1e-6 * self.tracker.schedule.dt => {
                self.h_target = SHRINK_MIN * h;
                return Ok(false);
            }
            Err(e) => return Err(e),
        }
        let TangentTolerance { rtol, atol } = self.tolerance;
        let mut sum = 0.0;
        for i in 0..self.y.len() {
            let e = h * (E1 * self.k1[i] + E2 * self.k2[i] + E3 * self.k3[i] + E4 * self.k4[i]);
            // (never 0, as in the integrator's norm: both tolerances may be 0 at a zero entry)
            let scale =
                (atol + rtol * self.y[i].abs().max(self.stage[i].abs())).max(f64::MIN_POSITIVE);
            sum += (e / scale) * (e / scale);
        }
        let err = (sum / self.y.len() as f64).sqrt();
        if !err.is_finite() {
            return Err(Error::diverged(format!(
                "Lyapunov (Jacobian-free): non-finite tangent vectors at t = {t}; state {:?}",
                self.x_at
            )));
        }
        if err > 1.0 && h > FINEST * self.window.shortest_step(t, t + h) {
            self.h_target = self.control.reject(err, h);
            return Ok(false);
        }
        let proposed = self.control.accept(err.min(1.0), h);
        self.h_target = self.control.limit(proposed, h, f64::INFINITY);
        std::mem::swap(&mut self.y, &mut self.stage);
        std::mem::swap(&mut self.k1, &mut self.k4);
        Ok(true)
    }

    /// Stages 2 to 4 of the step from `t` over `h` (`k1` at hand); the new vectors in
    /// `stage`.
    fn later_stages(&mut self, t: f64, h: f64) -> Result<()> {
        for ((s, &y), &a) in self.stage.iter_mut().zip(&self.y).zip(&self.k1) {
            *s = y + C2 * h * a;
        }
        self.directional(t + C2 * h, Slot::K2)?;
        for ((s, &y), &b) in self.stage.iter_mut().zip(&self.y).zip(&self.k2) {
            *s = y + C3 * h * b;
        }
        self.directional(t + C3 * h, Slot::K3)?;
        for (i, s) in self.stage.iter_mut().enumerate() {
            *s = self.y[i] + h * (B1 * self.k1[i] + B2 * self.k2[i] + B3 * self.k3[i]);
        }
        self.directional(t + h, Slot::K4)
    }

    /// `J(x(t))·stage` into the stage derivative `slot`, the state from the dense output.
    fn directional(&mut self, t: f64, slot: Slot) -> Result<()> {
        self.window.state_at(t, &mut self.x_at);
        let out = match slot {
            Slot::K1 => &mut self.k1,
            Slot::K2 => &mut self.k2,
            Slot::K3 => &mut self.k3,
            Slot::K4 => &mut self.k4,
        };
        let n = self.n;
        let mut system = self.system.borrow_mut();
        let failed = |m: String| {
            Error::diverged_at(
                format!("Lyapunov: tangent product failed at t = {t}: {m}"),
                t,
                Vec::new(),
            )
        };
        if self.directions > 0 {
            let width = self.directions * n;
            for (y, dy) in self.stage.chunks(width).zip(out.chunks_mut(width)) {
                self.evals += 1;
                system
                    .rhs_and_tangent(t, &self.x_at, y, y.len() / n, &mut self.f, dy)
                    .map_err(failed)?;
            }
        } else {
            // Central differences, one pair of evaluations per vector.
            let scale = self.x_at.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (y, dy) in self.stage.chunks(n).zip(out.chunks_mut(n)) {
                let size = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                if size == 0.0 {
                    dy.fill(0.0);
                    continue;
                }
                let eps = f64::EPSILON.cbrt() * scale / size;
                self.evals += 2;
                for ((p, &x), &d) in self.x_fd.iter_mut().zip(&self.x_at).zip(y) {
                    *p = x + eps * d;
                }
                system.rhs(t, &self.x_fd, &mut self.f_fd).map_err(failed)?;
                for ((p, &x), &d) in self.x_fd.iter_mut().zip(&self.x_at).zip(y) {
                    *p = x - eps * d;
                }
                system.rhs(t, &self.x_fd, dy).map_err(failed)?;
                let inv = 0.5 / eps;
                for (d, &fp) in dy.iter_mut().zip(&self.f_fd) {
                    *d = (fp - *d) * inv;
                }
            }
        }
        Ok(())
    }

    /// Factors the tangent vectors at QR point `i` (the step's end), replacing `y` by its
    /// orthonormal factor, and sets the next stop.
    fn factor(&mut self, i: usize) -> Result<()> {
        // `k1 = J·y` no longer matches the replaced vectors.
        self.fsal = false;
        self.at = i;
        self.stop = self.next_needed(i);
        match self.tracker.process_renormalised(i, &[], &mut self.y, 0.0) {
            Err(e @ Error::Diverged { .. }) => {
                self.window
                    .state_at(self.tracker.schedule.time(i), &mut self.x_at);
                Err(Error::diverged(format!("{e}; state {:?}", self.x_at)))
            }
            other => other,
        }
    }
}

/// Which stage derivative a directional derivative goes to.
#[derive(Clone, Copy)]
enum Slot {
    K1,
    K2,
    K3,
    K4,
}

/// `dopri5`'s PI step-size controller (β = 0.04, step ratio in [0.2, 10], no growth right
/// after a rejection) with the exponent of a third-order method, `1/3 − 0.75 β`.
fn controller() -> Controller {
    let o = Options::default();
    Controller::new(&o, 1.0 / 3.0 - 0.75 * o.beta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pair's order conditions: third order for the propagated solution (the four
    /// conditions of the trees up to order three; stage 3 couples only to stage 2), and
    /// an error estimate that is the difference from a second-order solution.
    #[test]
    fn bogacki_shampine_order_conditions() {
        let c = [0.0, C2, C3, 1.0];
        let b = [B1, B2, B3, 0.0];
        let close = |a: f64, b: f64| (a - b).abs() < 1e-15;
        assert!(close(b.iter().sum(), 1.0));
        assert!(close(b.iter().zip(&c).map(|(b, c)| b * c).sum(), 0.5));
        assert!(close(
            b.iter().zip(&c).map(|(b, c)| b * c * c).sum(),
            1.0 / 3.0
        ));
        // Σ b_i a_ij c_j: only a_32 = c_3 couples to a stage with c > 0.
        assert!(close(B3 * C3 * C2, 1.0 / 6.0));
        // The embedded solution b − e: consistent and second order, not third.
        let e = [E1, E2, E3, E4];
        let embedded: Vec<f64> = b.iter().zip(&e).map(|(b, e)| b - e).collect();
        assert!(close(embedded.iter().sum(), 1.0));
        assert!(close(
            embedded.iter().zip(&c).map(|(b, c)| b * c).sum(),
            0.5
        ));
        let third: f64 = embedded.iter().zip(&c).map(|(b, c)| b * c * c).sum();
        assert!((third - 1.0 / 3.0).abs() > 1e-3);
        // The fourth stage is the step's end (first same as last).
        assert!(close(B1 + B2 + B3, 1.0));
    }
}
