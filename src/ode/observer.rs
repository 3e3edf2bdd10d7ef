//! Per-step output: the observer called after every accepted step with a view of the step
//! and its dense output.

use super::dense::Dense;

/// What the observer wants after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on integrating.
    Continue,
    /// Stop now; `integrate` returns with [`StopReason::Stopped`](super::StopReason::Stopped)
    /// and the state at the end of this step.
    Stop,
}

/// Receives every accepted step (or the part of it up to an event).
pub trait Observer {
    /// Called once per accepted step, in order; the steps tile `[t0, t_end]` without gaps
    /// (the initial point is the start of the first step, not a separate call).
    fn step(&mut self, step: &StepView) -> Control;

    /// Whether the step `t_old -> t_new` about to be passed to [`Observer::step`] needs the
    /// method's full dense output (default `true`). When this returns `false` (and no
    /// events are being located) the step's [`StepView`] interpolates with the cubic
    /// Hermite polynomial of the step's end values and derivatives instead (free, but only
    /// of order 3). For [`Dop853`](super::Dop853) that spares the three extra evaluations
    /// of `f` of its 7th-order interpolant; for [`Dopri5`](super::Dopri5) only the
    /// arithmetic of the fifth `contd5` coefficient.
    fn dense_needed(&mut self, _t_old: f64, _t_new: f64) -> bool {
        true
    }
}

impl Observer for () {
    fn step(&mut self, _step: &StepView) -> Control {
        Control::Continue
    }
}

impl<F: FnMut(&StepView) -> Control> Observer for F {
    fn step(&mut self, step: &StepView) -> Control {
        self(step)
    }
}

/// One accepted step `t_old -> t_new` with the state at `t_new` and dense output valid on
/// `[t_old, t_new]` (evaluating outside extrapolates the polynomial). When the step was cut
/// at an event, `t_new` is the event time and `y_new` the interpolated state there.
#[derive(Debug, Clone, Copy)]
pub struct StepView<'s> {
    /// Start of the step.
    pub t_old: f64,
    /// End of the step (an event time if the step was cut).
    pub t_new: f64,
    /// State at `t_new`.
    pub y_new: &'s [f64],
    pub(crate) dense: &'s Dense,
    pub(crate) events: &'s [usize],
}

impl StepView<'_> {
    /// Dense output of the whole state at `t` (the method's interpolant: DOPRI5's
    /// 4th-order `contd5`, DOP853's 7th-order `contd8`, or the cubic Hermite polynomial
    /// when the observer declined either; see [`StepView::interpolant_degree`]),
    /// written into `out`; if `out` is shorter than the dimension only its length is filled.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        self.dense.eval(t, out);
    }

    /// Dense output of component `i` at `t`. Returns NaN if `i` is not a component index
    /// (`i >= dim`); use [`StepView::try_eval_component`] to get `None` instead.
    pub fn eval_component(&self, i: usize, t: f64) -> f64 {
        self.dense.eval_component(i, t).unwrap_or(f64::NAN)
    }

    /// Dense output of component `i` at `t`, `None` if `i >= dim`.
    pub fn try_eval_component(&self, i: usize, t: f64) -> Option<f64> {
        self.dense.eval_component(i, t)
    }

    /// Indices of the events that fired at `t_new` (the step was cut there); empty for an
    /// ordinary step. An observer can use this to switch the mode of a hybrid right-hand
    /// side before a `Restart` re-evaluates it at the event state.
    pub fn fired_events(&self) -> &[usize] {
        self.events
    }

    /// Polynomial degree of the interpolant behind this view: 4 (DOPRI5), 7 (DOP853) or
    /// 3 (the cubic Hermite fallback, see [`Observer::dense_needed`]).
    pub fn interpolant_degree(&self) -> usize {
        self.dense.degree()
    }

    /// Dimension of the system.
    pub fn dim(&self) -> usize {
        self.dense.dim()
    }

    /// Size of the step the integrator took (`t_new - t_old` unless the step was cut at an
    /// event, in which case it is the size of the full step the interpolant belongs to).
    pub fn step_size(&self) -> f64 {
        self.dense.span().1
    }
}
