//! The step loop shared by DOPRI5 and DOP853: step-size control, dense output, events and
//! observer, generic over the Runge–Kutta [`Method`].

use super::controller::{Controller, HinitInput, UROUND, hinit_final, hinit_trial};
use super::dense::Dense;
use super::error::OdeError;
use super::events::{Event, EventAction, crosses, locate_root, time_tolerance};
use super::method::Method;
use super::observer::{Control, Observer, StepView};
use super::options::Options;
use super::rhs::Rhs;
use super::stages::eval_rhs;
use super::stats::Stats;

/// Why `integrate` returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// `t_end` was reached.
    Finished,
    /// The event with this index (in the slice given to `integrate`), whose action is
    /// [`EventAction::Stop`], fired; the state is the one at the event.
    Event {
        /// Index of the event.
        index: usize,
    },
    /// The observer returned [`Control::Stop`].
    Stopped,
}

/// Result of a successful `integrate` call.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Time reached: `t_end`, the event time, or the end of the step after which the
    /// observer stopped. The state at `t` is in the `y` passed to `integrate`.
    pub t: f64,
    /// Why integration ended.
    pub reason: StopReason,
    /// Every event that fired, in order, as `(event index, time)` (including a final `Stop`
    /// event; events located at the same time within the tolerance fire together).
    pub fired: Vec<(usize, f64)>,
    /// Work done in this call.
    pub stats: Stats,
}

/// An embedded Runge–Kutta integrator with dense output and event location, for systems of
/// a fixed dimension; the method `M` is DOPRI5 ([`Dopri5`](super::Dopri5)) or DOP853
/// ([`Dop853`](super::Dop853)). All work vectors are allocated in [`Integrator::new`];
/// stepping allocates nothing (apart from recording fired events and building error
/// values).
#[derive(Debug, Clone)]
pub struct Integrator<M> {
    dim: usize,
    options: Options,
    rtol: Vec<f64>,
    atol: Vec<f64>,
    setup_error: Option<String>,
    stages: M,
    dense: Dense,
    /// State at a located event.
    y_event: Vec<f64>,
    /// Scratch state (interpolated states during root finding, the Euler step of `hinit`).
    y_probe: Vec<f64>,
    /// Event function values at the start and end of the current step.
    g_old: Vec<f64>,
    g_new: Vec<f64>,
    /// Located roots of the events in the current step.
    roots: Vec<Option<f64>>,
    /// Indices of the events firing at the current event time.
    firing: Vec<usize>,
    stats: Stats,
    h_next: f64,
}

/// Expands and checks the options for dimension `dim`; the message names what is wrong.
fn configure(o: &Options, rtol: &mut [f64], atol: &mut [f64]) -> Result<(), String> {
    o.check()?;
    o.rtol.expand_into("rtol", rtol)?;
    o.atol.expand_into("atol", atol)?;
    match (0..rtol.len()).find(|&i| rtol[i] == 0.0 && atol[i] == 0.0) {
        Some(i) => Err(format!("rtol[{i}] and atol[{i}] are both zero")),
        None => Ok(()),
    }
}

/// The state of one `integrate` call's step loop.
struct Run {
    /// Current time (the state `y` is at it).
    t: f64,
    /// Step size of the next attempt (signed).
    h: f64,
    t_end: f64,
    /// Sign of `t_end − t0`.
    direction: f64,
    /// Largest step size.
    h_max: f64,
    /// Whether the attempt in progress ends at `t_end`.
    last: bool,
    /// Whether the event values at `t` are from a (re)start, not the end of a step.
    fresh: bool,
    /// Step attempts so far.
    attempts: usize,
    /// Fired events as `(index, time)`.
    fired: Vec<(usize, f64)>,
    /// Work counters at the call's start.
    start: Stats,
}

/// An attempt that passed the error test.
struct AcceptedStep {
    /// End of the step.
    t_new: f64,
    /// The controller's proposal for the next step size.
    h_proposed: f64,
    /// The step size before it was shortened to end at `t_end`.
    h_unclipped: f64,
}

impl<M: Method> Integrator<M> {
    /// An integrator for systems of dimension `dim`. Invalid options (or `dim == 0`) are
    /// reported by the first [`Integrator::integrate`] as [`OdeError::InvalidInput`].
    pub fn new(dim: usize, options: Options) -> Self {
        let mut solver = Integrator {
            dim,
            rtol: vec![0.0; dim],
            atol: vec![0.0; dim],
            setup_error: None,
            options: options.clone(),
            stages: M::new(dim),
            dense: Dense::new(dim, M::DENSE_TERMS),
            y_event: vec![0.0; dim],
            y_probe: vec![0.0; dim],
            g_old: Vec::new(),
            g_new: Vec::new(),
            roots: Vec::new(),
            firing: Vec::new(),
            stats: Stats::default(),
            h_next: options.h0.unwrap_or(0.0),
        };
        solver.set_options(options);
        solver
    }

    /// Replaces the options (checked at the next `integrate`).
    pub fn set_options(&mut self, options: Options) {
        self.setup_error = if self.dim == 0 {
            Some("the system dimension must be at least 1".into())
        } else {
            configure(&options, &mut self.rtol, &mut self.atol).err()
        };
        self.options = options;
    }

    /// Sets the initial step size of the following calls (`None`: Hairer's guess), e.g.
    /// `set_initial_step(Some(solver.last_step_size()))` when integrating in segments.
    pub fn set_initial_step(&mut self, h0: Option<f64>) {
        let h0 = h0.map(f64::abs);
        // Valid options stay valid with a valid h0: no need to re-check and re-expand the
        // tolerances (this is called at every restart of a segmented integration).
        if self.setup_error.is_none() && h0.is_none_or(|h| h.is_finite() && h > 0.0) {
            self.options.h0 = h0;
            return;
        }
        let mut o = self.options.clone();
        o.h0 = h0;
        self.set_options(o);
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// Dimension of the system.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Work counters accumulated since [`Integrator::new`] or [`Integrator::reset_stats`]; up to date
    /// after an error too.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Resets the work counters.
    pub fn reset_stats(&mut self) {
        self.stats = Stats::default();
    }

    /// The (signed) step size the integrator would try next. After a call that reached
    /// `t_end` with a last step shortened to hit it exactly, this is the larger of the
    /// controller's proposal and the step it would have taken without the shortening.
    pub fn last_step_size(&self) -> f64 {
        self.h_next
    }

    /// Integrates from `t0` to `t_end` (which is hit exactly; `t_end < t0` integrates
    /// backwards); `y` holds `y0` on entry and the final (or event) state on exit (on error,
    /// the last accepted state). `events` are located on the dense output after every
    /// accepted step; `observer` sees every accepted step.
    pub fn integrate(
        &mut self,
        rhs: &mut impl Rhs,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        events: &mut [Event],
        observer: &mut impl Observer,
    ) -> Result<Outcome, OdeError> {
        self.check_call(t0, y, t_end)?;
        let mut run = Run {
            t: t0,
            h: 0.0,
            t_end,
            direction: (t_end - t0).signum(),
            h_max: self.options.h_max.unwrap_or((t_end - t0).abs()),
            last: false,
            fresh: true,
            attempts: 0,
            fired: Vec::new(),
            start: self.stats,
        };
        if t_end == t0 {
            return Ok(self.finish(run, StopReason::Finished));
        }
        run.h = self.first_step(rhs, t0, y, &run, events)?;
        let mut ctl = Controller::new(&self.options, M::controller_exponent(self.options.beta));
        loop {
            self.h_next = run.h;
            let Some(step) = self.attempt(rhs, y, &mut run, &mut ctl)? else {
                continue;
            };
            let full = !events.is_empty() || observer.dense_needed(run.t, step.t_new);
            self.stages.complete(
                rhs,
                &mut self.stats,
                run.t,
                y,
                run.h,
                step.t_new,
                &mut self.dense,
                full,
            )?;
            let hit = self.locate_events(events, run.t, step.t_new, run.fresh)?;
            run.fresh = false;
            let stop = match hit {
                None => self.advance(y, &mut run, &step, &mut ctl, observer),
                Some(t_event) => self
                    .stop_at_event(rhs, y, &mut run, &step, t_event, &mut ctl, events, observer)?,
            };
            if let Some(reason) = stop {
                return Ok(self.finish(run, reason));
            }
        }
    }

    /// Checks the arguments of an `integrate` call.
    fn check_call(&self, t0: f64, y: &[f64], t_end: f64) -> Result<(), OdeError> {
        if let Some(m) = &self.setup_error {
            return Err(OdeError::invalid(m.clone()));
        }
        if y.len() != self.dim {
            return Err(OdeError::invalid(format!(
                "the state has {} components but the solver was created for dimension {}",
                y.len(),
                self.dim
            )));
        }
        if !(t0.is_finite() && t_end.is_finite()) {
            return Err(OdeError::invalid(format!(
                "t0 = {t0} and t_end = {t_end} must be finite"
            )));
        }
        if !y.iter().all(|v| v.is_finite()) {
            return Err(OdeError::NonFinite {
                t: t0,
                y: y.to_vec(),
            });
        }
        Ok(())
    }

    /// `f(t0, y0)`, the first step size (given or Hairer's guess) and the events' initial
    /// values.
    fn first_step(
        &mut self,
        rhs: &mut impl Rhs,
        t0: f64,
        y: &[f64],
        run: &Run,
        events: &mut [Event],
    ) -> Result<f64, OdeError> {
        eval_rhs(
            rhs,
            &mut self.stats,
            t0,
            y,
            self.stages.first_and_scratch().0,
            t0,
            y,
        )?;
        let h = match self.options.h0 {
            Some(h0) => h0.min(run.h_max) * run.direction,
            None => self.initial_step(rhs, t0, y, run.h_max, run.direction)?,
        };
        self.start_events(events, t0, y)?;
        Ok(h)
    }

    /// One step attempt from `run.t` with `run.h` (shortened to end exactly at `t_end`):
    /// `None` when the error test rejects it (with a smaller `run.h`), else the accepted
    /// step.
    fn attempt(
        &mut self,
        rhs: &mut impl Rhs,
        y: &[f64],
        run: &mut Run,
        ctl: &mut Controller,
    ) -> Result<Option<AcceptedStep>, OdeError> {
        let (t, h) = (run.t, run.h);
        if run.attempts >= self.options.max_steps {
            return Err(OdeError::TooManySteps { t, y: y.to_vec() });
        }
        if h.is_nan() || 0.1 * h.abs() <= t.abs() * UROUND {
            return Err(OdeError::StepSizeTooSmall {
                t,
                h,
                y: y.to_vec(),
            });
        }
        let h_unclipped = h;
        if (t + 1.01 * h - run.t_end) * run.direction > 0.0 {
            run.h = run.t_end - t;
            run.last = true;
        }
        run.attempts += 1;
        let t_new = if run.last { run.t_end } else { t + run.h };
        self.stages
            .attempt(rhs, &mut self.stats, t, y, run.h, t_new)?;
        let err = self.stages.error_norm(run.h, y, &self.rtol, &self.atol);
        // Stages and y1 are finite here; an infinite norm (overflow, or a zero error
        // scale) simply rejects the step.
        if err.is_nan() {
            return Err(OdeError::NonFinite { t, y: y.to_vec() });
        }
        if err > 1.0 {
            self.stats.rejected += 1;
            run.h = ctl.reject(err, run.h);
            run.last = false;
            return Ok(None);
        }
        self.stats.accepted += 1;
        Ok(Some(AcceptedStep {
            t_new,
            h_proposed: ctl.accept(err, run.h),
            h_unclipped,
        }))
    }

    /// Moves to the end of an accepted step without an event: the observer sees it, and the
    /// run ends there at `t_end` or when the observer stops it.
    fn advance(
        &mut self,
        y: &mut [f64],
        run: &mut Run,
        step: &AcceptedStep,
        ctl: &mut Controller,
        observer: &mut impl Observer,
    ) -> Option<StopReason> {
        let control = observer.step(&StepView {
            t_old: run.t,
            t_new: step.t_new,
            y_new: self.stages.y1(),
            dense: &self.dense,
            events: &[],
        });
        y.copy_from_slice(self.stages.y1());
        self.stages.advance();
        std::mem::swap(&mut self.g_old, &mut self.g_new);
        run.t = step.t_new;
        if run.last {
            let h = step
                .h_proposed
                .abs()
                .max(step.h_unclipped.abs())
                .min(run.h_max);
            self.h_next = run.direction * h;
            return Some(StopReason::Finished);
        }
        run.h = ctl.limit(step.h_proposed, run.h, run.h_max);
        if control == Control::Stop {
            self.h_next = run.h;
            return Some(StopReason::Stopped);
        }
        None
    }

    /// Cuts an accepted step at the event located at `t_event`: the observer sees the cut
    /// step, the firing events are recorded, and the run ends (a `Stop` event, the observer,
    /// `t_end`) or restarts there without FSAL (the right-hand side may switch at the event).
    #[allow(clippy::too_many_arguments)]
    fn stop_at_event(
        &mut self,
        rhs: &mut impl Rhs,
        y: &mut [f64],
        run: &mut Run,
        step: &AcceptedStep,
        t_event: f64,
        ctl: &mut Controller,
        events: &mut [Event],
        observer: &mut impl Observer,
    ) -> Result<Option<StopReason>, OdeError> {
        let control = observer.step(&StepView {
            t_old: run.t,
            t_new: t_event,
            y_new: &self.y_event,
            dense: &self.dense,
            events: &self.firing,
        });
        y.copy_from_slice(&self.y_event);
        run.t = t_event;
        run.fired.extend(self.firing.iter().map(|&j| (j, t_event)));
        let stop = self
            .firing
            .iter()
            .copied()
            .find(|&j| events[j].action == EventAction::Stop);
        self.start_events(events, run.t, y)?;
        run.h = ctl.limit(step.h_proposed, run.h, run.h_max);
        self.h_next = run.h;
        if let Some(index) = stop {
            return Ok(Some(StopReason::Event { index }));
        }
        if control == Control::Stop {
            return Ok(Some(StopReason::Stopped));
        }
        if run.t == run.t_end {
            return Ok(Some(StopReason::Finished));
        }
        eval_rhs(
            rhs,
            &mut self.stats,
            run.t,
            y,
            self.stages.first_and_scratch().0,
            run.t,
            y,
        )?;
        run.fresh = true;
        run.last = false;
        Ok(None)
    }

    /// The outcome of a run that ended at `run.t` for `reason`.
    fn finish(&self, run: Run, reason: StopReason) -> Outcome {
        Outcome {
            t: run.t,
            reason,
            fired: run.fired,
            stats: self.stats.since(&run.start),
        }
    }

    /// Hairer's initial step-size guess (`hinit` of `dopri5` / `dop853`); `k1 = f(t0, y0)`
    /// is in place.
    fn initial_step(
        &mut self,
        rhs: &mut impl Rhs,
        t0: f64,
        y: &[f64],
        h_max: f64,
        direction: f64,
    ) -> Result<f64, OdeError> {
        let (f0, f1) = self.stages.first_and_scratch();
        let inp = HinitInput {
            y0: y,
            f0,
            rtol: &self.rtol,
            atol: &self.atol,
            h_max,
            direction,
        };
        let (h, dnf) = hinit_trial(&inp);
        for (p, (yi, fi)) in self.y_probe.iter_mut().zip(y.iter().zip(inp.f0)) {
            *p = yi + h * fi;
        }
        eval_rhs(rhs, &mut self.stats, t0 + h, &self.y_probe, f1, t0, y)?;
        Ok(hinit_final(&inp, h, dnf, f1, M::HINIT_ORDER))
    }

    /// Evaluates every event function at `(t, y)` as the start values of the next step.
    fn start_events(&mut self, events: &mut [Event], t: f64, y: &[f64]) -> Result<(), OdeError> {
        let n = events.len();
        self.g_old.resize(n, 0.0);
        self.g_new.resize(n, 0.0);
        self.roots.resize(n, None);
        self.firing.clear();
        self.firing.reserve(n);
        for (j, ev) in events.iter_mut().enumerate() {
            let g = (ev.g)(t, y);
            if !g.is_finite() {
                return Err(OdeError::EventNonFinite {
                    index: j,
                    t,
                    y: y.to_vec(),
                });
            }
            self.g_old[j] = g;
        }
        Ok(())
    }

    /// Checks every event over the accepted step `t_old -> t_new` (dense output built),
    /// locates the crossings, and returns the earliest event time (with `y_event` set and
    /// `firing` listing the events that fire there), or `None`.
    fn locate_events(
        &mut self,
        events: &mut [Event],
        t_old: f64,
        t_new: f64,
        fresh: bool,
    ) -> Result<Option<f64>, OdeError> {
        if events.is_empty() {
            return Ok(None);
        }
        let tol = time_tolerance(t_old, t_new);
        let y1 = self.stages.y1();
        let mut earliest: Option<f64> = None;
        for (j, ev) in events.iter_mut().enumerate() {
            self.roots[j] = None;
            let g_new = (ev.g)(t_new, y1);
            if !g_new.is_finite() {
                return Err(OdeError::EventNonFinite {
                    index: j,
                    t: t_new,
                    y: y1.to_vec(),
                });
            }
            self.g_new[j] = g_new;
            let g_old = self.g_old[j];
            if !crosses(ev.direction, g_old, g_new) {
                continue;
            }
            let (dense, probe) = (&self.dense, &mut self.y_probe);
            let located = locate_root(t_old, g_old, t_new, g_new, tol, |t| {
                dense.eval(t, probe);
                (ev.g)(t, probe)
            });
            let root = located.map_err(|t| {
                dense.eval(t, probe);
                OdeError::EventNonFinite {
                    index: j,
                    t,
                    y: probe.to_vec(),
                }
            })?;
            if fresh && (root - t_old).abs() <= 2.0 * tol {
                // The crossing is the one at the start point (g numerically zero there).
                continue;
            }
            self.roots[j] = Some(root);
            if earliest.is_none_or(|e| (root - t_old).abs() < (e - t_old).abs()) {
                earliest = Some(root);
            }
        }
        let Some(mut t_event) = earliest else {
            return Ok(None);
        };
        // An event within the tolerance of the step end is put at the step end, so that no
        // step of negligible length (below round-off relative to t) is left to take.
        if (t_new - t_event).abs() <= tol {
            t_event = t_new;
        }
        // Every event located no later than t_event + tol fires now.
        let dir = (t_new - t_old).signum();
        self.firing.clear();
        for (j, root) in self.roots.iter().enumerate() {
            if root.is_some_and(|r| (r - t_event) * dir <= tol) {
                self.firing.push(j);
            }
        }
        if t_event == t_new {
            self.y_event.copy_from_slice(y1);
        } else {
            self.dense.eval(t_event, &mut self.y_event);
        }
        Ok(Some(t_event))
    }
}
