//! The state trajectory as the split tangent schemes see it ([`magnus`](super::magnus),
//! [`jacobian_free`](super::jacobian_free)): the dense output of the state integrator's
//! accepted steps from the one holding the tangent vectors' time on, so that a tangent
//! step can read the state at any time it spans.

use super::tracker::Schedule;
use crate::error::{Error, Result};
use crate::ode::{Dense, Integrator as Solver, Method, Observer, Rhs, StepView};
use std::collections::VecDeque;

/// The tangent half of a split scheme, run as the state integrator's observer.
pub(super) trait TangentObserver: Observer {
    /// The error that made the observer stop the integration, if any.
    fn take_error(&mut self) -> Option<Error>;
    /// The QR point the tangent vectors have reached.
    fn reached(&self) -> usize;
    /// The last QR point of the run (earlier than the schedule's if the state left the
    /// envelope, [`Tracker::check_envelope`](super::tracker::Tracker::check_envelope)).
    fn last(&self) -> usize;
}

/// Integrates the state `x` (in place) with `solver` over the whole `schedule` in one go
/// (or until the tangent observer stops it at the envelope), `tangent` observing every
/// accepted step; fails with the tangent's error, the integrator's, or if the tangent
/// vectors stopped short of the last QR point (`scheme` names the scheme in that message).
pub(super) fn integrate_state<M: Method>(
    solver: &mut Solver<M>,
    rhs: &mut impl Rhs,
    x: &mut [f64],
    schedule: Schedule,
    tangent: &mut impl TangentObserver,
    scheme: &str,
) -> Result<()> {
    let n = x.len();
    let outcome = solver.integrate(rhs, schedule.t0, x, schedule.t_end, &mut [], tangent);
    if let Some(e) = tangent.take_error() {
        return Err(e);
    }
    outcome.map_err(|e| super::engine::integration_error(e, n))?;
    if tangent.reached() < tangent.last() {
        return Err(Error::diverged(format!(
            "Lyapunov ({scheme}): the tangent vectors stopped at QR point {} of {}",
            tangent.reached(),
            tangent.last()
        )));
    }
    Ok(())
}

/// A sliding window of the state integrator's dense output (a pool of reused buffers, so a
/// run allocates only while the window first grows).
#[derive(Default)]
pub(super) struct StateWindow {
    /// Dense output of the kept state steps, oldest first.
    steps: VecDeque<Dense>,
    /// Buffers of dropped steps, for reuse.
    pool: Vec<Dense>,
    /// End of the last accepted state step.
    latest: f64,
}

impl StateWindow {
    /// A window whose state is known up to `t0` (none yet).
    pub fn new(t0: f64) -> Self {
        StateWindow {
            latest: t0,
            ..Default::default()
        }
    }

    /// Appends the accepted state step `view`.
    #[inline]
    pub fn push(&mut self, view: &StepView) {
        let mut d = match self.pool.pop() {
            Some(d) => d,
            None => view.dense.clone(),
        };
        d.copy_from(view.dense);
        self.steps.push_back(d);
        self.latest = view.t_new;
    }

    /// End of the last accepted state step: the state is known up to here.
    #[inline]
    pub fn latest(&self) -> f64 {
        self.latest
    }

    /// Drops the steps that end before `t` (keeping at least one).
    #[inline]
    pub fn drop_before(&mut self, t: f64) {
        while self.steps.len() > 1 && self.steps.front().is_some_and(|d| end_of(d) < t) {
            if let Some(d) = self.steps.pop_front() {
                self.pool.push(d);
            }
        }
    }

    /// The state at `t` into `x` (left as it is if no step is kept).
    #[inline]
    pub fn state_at(&self, t: f64, x: &mut [f64]) {
        // Mostly the newest step holds `t`; otherwise search back from it.
        let d = match self.steps.back() {
            Some(d) if d.span().0 <= t => Some(d),
            _ => self
                .steps
                .iter()
                .rev()
                .find(|d| d.span().0 <= t)
                .or(self.steps.front()),
        };
        let n = x.len();
        match (d, x.first_chunk_mut::<3>()) {
            // Three-dimensional flows (Lorenz, Rössler): the unrolled interpolant.
            (Some(d), Some(x3)) if n == 3 => d.eval_fixed(t, x3),
            (Some(d), _) => d.eval(t, x),
            (None, _) => {}
        }
    }

    /// The shortest state step overlapping `[a, b]`.
    #[inline]
    pub fn shortest_step(&self, a: f64, b: f64) -> f64 {
        self.steps
            .iter()
            .filter(|d| end_of(d) > a && d.span().0 < b)
            .map(|d| d.span().1.abs())
            .fold(f64::INFINITY, f64::min)
    }
}

/// End time of a state step's interpolant.
fn end_of(d: &Dense) -> f64 {
    let (t_old, h) = d.span();
    t_old + h
}
