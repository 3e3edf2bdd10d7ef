//! Running a scenario: integration with contact events, fixed-rate sampling, summary.

use super::Scenario;
use super::limits::{LimitReached, LimitWatch};
use super::metrics::Metrics;
use super::summary::{Collision, Divergence, MpcSummary, SaturationOnset, Summary};
use crate::cancel::Cancel;
use crate::closed_loop::{
    ClosedLoop, ClosedLoopWorkspace, ControllerMemory, Envelope, HeldCommand, ImpedanceMode,
    JointReferenceMode,
};
use crate::error::{Error, Result};
use crate::ode::{
    Control, Direction, Dopri5, Event, EventAction, OdeError, Options, Outcome, Sampler, Stats,
    StepView, StopReason, Tolerance,
};
use crate::plant::{Part, PlantWorkspace};
use std::cell::{Cell, RefCell};
use std::time::Instant;

/// Receives the sampled rows of a run (see [`timeseries_columns`]).
pub trait SampleSink {
    /// Takes one row.
    fn push(&mut self, row: &[f64]) -> Result<()>;

    /// Told after every accepted step how far the run has got, as the fraction of its
    /// time span in [0, 1] (for a progress bar); does nothing unless implemented.
    fn progress(&mut self, _fraction: f64) {}
}

/// An in-memory table of sampled rows.
#[derive(Clone, Debug, Default)]
pub struct TimeSeries {
    /// Column names.
    pub columns: Vec<String>,
    /// Row-major values.
    pub data: Vec<f64>,
}

impl TimeSeries {
    /// An empty table with these columns.
    pub fn new(columns: Vec<String>) -> Self {
        Self {
            columns,
            data: Vec::new(),
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        if self.columns.is_empty() {
            0
        } else {
            self.data.len() / self.columns.len()
        }
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of column `name`; an error naming it when the table has no such column.
    pub fn column(&self, name: &str) -> Result<Vec<f64>> {
        let nc = self.columns.len();
        match self.columns.iter().position(|c| c == name) {
            Some(k) => Ok(self.data.iter().skip(k).step_by(nc).copied().collect()),
            None => Err(Error::input(
                name,
                format!(
                    "is not a column of the time series (its columns: {})",
                    self.columns.join(", ")
                ),
            )),
        }
    }
}

impl SampleSink for TimeSeries {
    fn push(&mut self, row: &[f64]) -> Result<()> {
        self.data.extend_from_slice(row);
        Ok(())
    }
}

/// The columns of `timeseries.csv` ([`ClosedLoop::output_columns`]).
pub fn timeseries_columns(sys: &ClosedLoop) -> Vec<String> {
    sys.output_columns()
}

/// The outcome of a completed run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// The summary.
    pub summary: Summary,
    /// The final closed-loop state.
    pub final_state: Vec<f64>,
    /// The closed-loop state names.
    pub state_names: Vec<String>,
}

fn describe_state(names: &[String], y: &[f64]) -> String {
    names
        .iter()
        .zip(y)
        .map(|(n, v)| format!("{n}={v:.6e}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Simulates the scenario (with coupling compensation overridden by `compensation` when
/// given), streaming sampled rows into `sink` when given. A diverging run stops with an
/// [`Error::Diverged`] naming the time and state; what the sink received stays written.
pub fn simulate(
    sc: &Scenario,
    compensation: Option<bool>,
    sink: Option<&mut dyn SampleSink>,
) -> Result<RunResult> {
    simulate_with(sc, compensation, sink, &Cancel::new())
}

/// [`simulate`], checking `cancel` after every accepted step: a raised flag ends the run with
/// [`Error::Interrupted`] (what the sink received stays written).
pub fn simulate_with(
    sc: &Scenario,
    compensation: Option<bool>,
    sink: Option<&mut dyn SampleSink>,
    cancel: &Cancel,
) -> Result<RunResult> {
    simulate_diagnosed(sc, compensation, sink, cancel).map_err(|s| s.error)
}

/// A run that stopped early: its error and, when it left the flight envelope, the summary up
/// to there with the divergence and its likely cause ([`Summary::diverged`]).
#[derive(Debug)]
pub struct Stopped {
    /// Why the run stopped.
    pub error: Error,
    /// The summary up to the divergence (divergences only).
    pub summary: Option<Box<Summary>>,
}

impl From<Error> for Box<Stopped> {
    fn from(error: Error) -> Self {
        Box::new(Stopped {
            error,
            summary: None,
        })
    }
}

/// [`simulate_with`], returning with a divergence the summary up to it.
pub fn simulate_diagnosed(
    sc: &Scenario,
    compensation: Option<bool>,
    sink: Option<&mut dyn SampleSink>,
    cancel: &Cancel,
) -> std::result::Result<RunResult, Box<Stopped>> {
    sc.validate()?;
    let sys = sc.closed_loop(compensation)?;
    let started = Instant::now();
    let names = sys.state_names();
    check_initial_penetration(&sys, &sc.initial_plant_state())?;
    let pre_run = super::balance::static_balance_warning(sc, &sys)?;
    let mut x = sys.initial_state(&sc.initial_plant_state());
    let mut solver = Dopri5::new(sys.dim(), solver_options(sc));
    let depth0 = contact_depth(&sys)(&x);
    let parts = sys.plant().collision_parts();
    let (mut events, n_contact_events) = run_events(&sys, &parts);
    let saturation = SaturationWatch::default();
    let f_max = sys.plant().rotors().f_max();
    let mut watch = RunObserver::new(sc, &sys, sink, cancel)?;
    watch.causes = Causes {
        saturation: Some(&saturation),
        initial_depth: depth0,
    };
    let mut memory = sys.controller_memory(&x)?;
    let outcome = if sys.control_rate() > 0.0 {
        let mut run = Segments {
            solver: &mut solver,
            events: &mut events,
            watch: &mut watch,
        };
        run.integrate_sampled(&sys, &mut x, sc.t_end, &saturation, &mut memory)
    } else {
        let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
        // the output rows come from the sampler's own evaluations
        ws.output_signals = false;
        let mut rhs = |t: f64, y: &[f64], dy: &mut [f64]| {
            let r = sys.rhs(t, y, dy, &mut ws).map_err(|e| e.to_string());
            saturation.note_signals(t, &ws.signals, f_max);
            r
        };
        let mut observer = |s: &StepView| watch.observe(s);
        solver.integrate(&mut rhs, 0.0, &mut x, sc.t_end, &mut events, &mut observer)
    };
    drop(events);
    let summary_at_end = |outcome: &Outcome, watch: &RunObserver| {
        let end = EndOfRun {
            outcome,
            x: &x,
            stats: solver.stats(),
            metrics: &watch.metrics,
            limits_reached: watch.limits.as_ref().map_or(&[], |w| &w.reached[..]),
            initially_in_contact: depth0 > 0.0,
            n_contact_events,
            parts: &parts,
            saturation: &saturation,
            wall_time_s: started.elapsed().as_secs_f64(),
            held: watch.held.as_ref(),
            memory: &memory,
            pre_run: pre_run.clone(),
        };
        summarize(sc, &sys, &end)
    };
    let divergence = watch.divergence.take();
    let outcome = match (watch.stopped().err(), outcome) {
        (Some(error), Ok(outcome)) => {
            let summary = divergence.and_then(|d| {
                let mut s = summary_at_end(&outcome, &watch).ok()?;
                s.diverged = Some(d);
                Some(Box::new(s))
            });
            return Err(Box::new(Stopped { summary, error }));
        }
        (Some(error), Err(_)) => return Err(error.into()),
        (None, outcome) => outcome
            .map_err(|e| e.into_error("simulation", &names, |y| describe_state(&names, y), &x))?,
    };
    let summary = summary_at_end(&outcome, &watch)?;
    Ok(RunResult {
        summary,
        final_state: x,
        state_names: names,
    })
}

/// What a segmented integration carries from one sample period to the next.
struct Segments<'r, 'e, 'a, 'b> {
    solver: &'r mut Dopri5,
    events: &'r mut [Event<'e>],
    watch: &'r mut RunObserver<'a, 'b>,
}

impl Segments<'_, '_, '_, '_> {
    /// Integrates the sampled-data loop one sample period at a time: at each sample instant
    /// `t_k = k / rate` the controller's command is computed from the state there and held
    /// over `[t_k, t_k+1]`, so no step spans a sample. Tells `saturation` whether each held
    /// command saturated a rotor.
    fn integrate_sampled(
        &mut self,
        sys: &ClosedLoop,
        x: &mut [f64],
        t_end: f64,
        saturation: &SaturationWatch,
        memory: &mut ControllerMemory,
    ) -> std::result::Result<Outcome, OdeError> {
        let rate = sys.control_rate();
        let mut ws = ClosedLoopWorkspace::<f64>::new(sys);
        let mut held = HeldCommand::new(sys);
        let start = self.solver.stats();
        let mut fired = Vec::new();
        for k in 0u64.. {
            let t_k = k as f64 / rate;
            sys.sample_command(t_k, x, &mut ws, &mut held, memory)
                .map_err(|e| OdeError::Rhs {
                    t: t_k,
                    message: e.to_string(),
                })?;
            saturation.note_signals(t_k, &ws.signals, sys.plant().rotors().f_max());
            self.watch.hold(&held);
            let t_next = ((k + 1) as f64 / rate).min(t_end);
            let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| {
                sys.rhs_held(y, dy, &mut ws, &held)
                    .map_err(|e| e.to_string())
            };
            let watch = &mut *self.watch;
            let mut observer = |s: &StepView| watch.observe(s);
            let segment =
                self.solver
                    .integrate(&mut rhs, t_k, x, t_next, self.events, &mut observer)?;
            fired.extend(segment.fired);
            if segment.reason != StopReason::Finished || t_next >= t_end {
                return Ok(Outcome {
                    t: segment.t,
                    reason: segment.reason,
                    fired,
                    stats: self.solver.stats().since(&start),
                });
            }
            let h = self.solver.last_step_size();
            self.solver.set_initial_step(Some(h));
        }
        unreachable!("the sample loop ends at t_end")
    }
}

/// The integrator settings of the scenario.
fn solver_options(sc: &Scenario) -> Options {
    Options {
        rtol: Tolerance::Scalar(sc.solver.rtol),
        atol: Tolerance::Scalar(sc.solver.atol),
        max_steps: sc.solver.max_steps,
        ..Options::default()
    }
}

/// The run's events: the paper's wall's contact onsets and exits, those of every surface, then
/// the first touch of each vehicle part in `parts`; with how many are contact events.
fn run_events<'a>(sys: &'a ClosedLoop, parts: &[Part]) -> (Vec<Event<'a>>, usize) {
    let mut events = Vec::new();
    if sys.plant().wall().is_some() {
        let mut depth = contact_depth(sys);
        events.push(Event::new(
            move |_t, y| depth(y),
            Direction::Either,
            EventAction::Restart,
        ));
    }
    events.extend(surface_contact_events(sys));
    let n_contact_events = events.len();
    events.extend(collision_events(sys, parts));
    (events, n_contact_events)
}

/// The contact onset and exit events of the surfaces (`[[surfaces]]`) at the tip and of the
/// wall and the surfaces at the further contact frames: the depths' zero crossings.
fn surface_contact_events(sys: &ClosedLoop) -> Vec<Event<'_>> {
    let plant = sys.plant();
    let mut pairs: Vec<(usize, Option<usize>)> = Vec::new();
    let surfaces = 0..plant.surfaces().len();
    pairs.extend(surfaces.clone().map(|s| (plant.tip_frame(), Some(s))));
    for &frame in plant.contact_frames() {
        if plant.wall().is_some() {
            pairs.push((frame, None));
        }
        pairs.extend(surfaces.clone().map(|s| (frame, Some(s))));
    }
    pairs
        .into_iter()
        .map(|(frame, surface)| {
            let mut ws = PlantWorkspace::new(plant);
            Event::new(
                move |_t, y| plant.point_depth(y, &mut ws, frame, surface),
                Direction::Either,
                EventAction::Restart,
            )
        })
        .collect()
}

/// One event per vehicle part checked for collisions: its clearance falling through zero.
fn collision_events<'a>(sys: &'a ClosedLoop, parts: &[Part]) -> Vec<Event<'a>> {
    let plant = sys.plant();
    parts
        .iter()
        .map(|&part| {
            Event::new(
                move |_t, y| plant.clearance(y, part),
                Direction::Falling,
                EventAction::Restart,
            )
        })
        .collect()
}

/// The penetration depth of the tip into the wall at a closed-loop state (negative: free;
/// always −1 without a wall): its zero crossings are contact onset and exit.
fn contact_depth(sys: &ClosedLoop) -> impl FnMut(&[f64]) -> f64 + '_ {
    let mut ws = PlantWorkspace::new(sys.plant());
    move |y: &[f64]| sys.plant().contact_depth(y, &mut ws)
}

/// Whether the rotors saturated, as the right-hand side's evaluations saw it: for the
/// summary's flag and to name saturation as the likely cause of a divergence.
#[derive(Debug, Default)]
struct SaturationWatch {
    /// Whether any evaluation saturated.
    any: Cell<bool>,
    /// Whether the last evaluation did.
    now: Cell<bool>,
    /// The latest time of an evaluation without saturation.
    clear_until: Cell<f64>,
    /// Per rotor: which bound it touched first and when, and its bound now.
    rotors: RefCell<Vec<RotorBound>>,
}

impl SaturationWatch {
    /// Takes an evaluation at `t`.
    fn note(&self, t: f64, saturated: bool) {
        if saturated {
            self.any.set(true);
        } else {
            self.clear_until.set(self.clear_until.get().max(t));
        }
        self.now.set(saturated);
    }

    /// The time since which the rotors have stayed saturated, when they are now.
    fn since(&self) -> Option<f64> {
        self.now.get().then(|| self.clear_until.get())
    }

    /// Takes an evaluation at `t` with its signals `s` (rotor thrusts within `[0, f_max]`):
    /// [`SaturationWatch::note`], and which rotor sits at which bound.
    fn note_signals(&self, t: f64, s: &crate::closed_loop::Signals, f_max: f64) {
        self.note(t, s.saturated);
        let mut rotors = self.rotors.borrow_mut();
        if rotors.len() < s.n_rotors {
            rotors.resize(s.n_rotors, RotorBound::default());
        }
        for (r, &f) in rotors.iter_mut().zip(&s.rotor_forces[..s.n_rotors]) {
            let bound = if !s.saturated {
                None
            } else if f <= 0.0 {
                Some("zero")
            } else if f >= f_max * (1.0 - 1e-9) {
                Some("maximum")
            } else {
                None
            };
            match bound {
                Some(b) if r.first.is_none() => r.first = Some((t, b)),
                None => r.clear_until = r.clear_until.max(t),
                _ => {}
            }
            r.now = bound;
        }
    }

    /// Each rotor's first touch of a thrust bound, in time order.
    fn onsets(&self) -> Vec<SaturationOnset> {
        let mut v: Vec<SaturationOnset> = self
            .rotors
            .borrow()
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                r.first.map(|(t, b)| SaturationOnset {
                    rotor: i + 1,
                    bound: b.to_string(),
                    t,
                })
            })
            .collect();
        v.sort_by(|a, b| a.t.total_cmp(&b.t));
        v
    }

    /// The rotors at a bound now: `"rotor 3 at zero thrust since t ≈ 3.500 s"`, comma-separated.
    fn rotors_now(&self) -> String {
        let rotors = self.rotors.borrow();
        let now: Vec<String> = rotors
            .iter()
            .enumerate()
            .filter_map(|(i, r)| {
                r.now.map(|b| {
                    format!(
                        "rotor {} at {b} thrust since t ≈ {:.3} s",
                        i + 1,
                        r.clear_until
                    )
                })
            })
            .collect();
        now.join(", ")
    }
}

/// One rotor's saturation: its first bound reached, the bound now, the last time clear.
#[derive(Clone, Debug, Default)]
struct RotorBound {
    first: Option<(f64, &'static str)>,
    now: Option<&'static str>,
    clear_until: f64,
}

/// What a divergence's message names as its likely causes.
#[derive(Debug, Default)]
struct Causes<'a> {
    saturation: Option<&'a SaturationWatch>,
    /// The tip's depth in the wall at the start (m; positive: inside).
    initial_depth: f64,
}

impl Causes<'_> {
    /// The likely causes at a divergence, `"; "`-separated, each with `"; "` in front.
    fn describe(&self) -> String {
        let mut out = String::new();
        if let Some(w) = self.saturation
            && let Some(t) = w.since()
        {
            out += &format!("; the rotors have been saturated since t ≈ {t:.3} s");
            let which = w.rotors_now();
            if !which.is_empty() {
                out += &format!(" ({which})");
            }
        }
        if self.initial_depth > 0.0 {
            out += &format!(
                "; the tip started {:.1} mm inside the wall",
                1e3 * self.initial_depth
            );
        }
        out
    }
}

/// Watches the accepted steps: the cancel flag, summary metrics on every step, the flight
/// envelope, and fixed-rate samples into the sink.
struct RunObserver<'a, 'b> {
    sc: &'a Scenario,
    sys: &'a ClosedLoop,
    sink: Option<&'a mut (dyn SampleSink + 'b)>,
    cancel: &'a Cancel,
    metrics: Metrics,
    sampler: Sampler,
    sample_ws: ClosedLoopWorkspace<f64>,
    /// The command held since the last sample instant (sampled-data control only).
    held: Option<HeldCommand<f64>>,
    dbuf: Vec<f64>,
    row: Vec<f64>,
    envelope: Envelope,
    /// What a divergence's message names as likely causes.
    causes: Causes<'a>,
    /// The joint limits reached (when the arm has limits).
    limits: Option<LimitWatch>,
    /// Why the run stopped early: cancelled, the sink failed, or the state left the envelope.
    stop: Option<Error>,
    /// Where and why the state left the envelope, for the summary.
    divergence: Option<Divergence>,
}

impl<'a, 'b> RunObserver<'a, 'b> {
    fn new(
        sc: &'a Scenario,
        sys: &'a ClosedLoop,
        sink: Option<&'a mut (dyn SampleSink + 'b)>,
        cancel: &'a Cancel,
    ) -> Result<Self> {
        Ok(Self {
            sc,
            sys,
            sink,
            cancel,
            metrics: Metrics::new(sys.model()),
            sampler: Sampler::new(0.0, 1.0 / sc.output_rate)
                .map_err(|e| Error::input("output_rate", e))?,
            sample_ws: ClosedLoopWorkspace::<f64>::new(sys),
            held: None,
            dbuf: vec![0.0; sys.dim()],
            row: Vec::with_capacity(sys.output_columns().len()),
            envelope: Envelope::of(sys),
            causes: Causes::default(),
            limits: LimitWatch::of(sys),
            stop: None,
            divergence: None,
        })
    }

    fn observe(&mut self, s: &StepView) -> Control {
        if self.cancel.is_cancelled() {
            self.stop = Some(Error::Interrupted);
            return Control::Stop;
        }
        let sys = self.sys;
        let refs = &sys.controller().references().position;
        let eval = |t, i| s.eval_component(i, t);
        self.metrics.step(s.t_old, s.t_new, eval, refs);
        if let Some(why) = self.envelope.violation(s.t_new, s.y_new) {
            let names = sys.state_names();
            let causes = self.causes.describe();
            let reason = format!(
                "simulation diverged at t = {:.6} s ({why}{causes}); state: {}",
                s.t_new,
                describe_state(&names, s.y_new)
            );
            self.divergence = Some(Divergence {
                t: s.t_new,
                reason: why,
                likely_cause: causes.strip_prefix("; ").map(str::to_string),
            });
            let state = names.into_iter().zip(s.y_new.iter().copied()).collect();
            self.stop = Some(Error::diverged_at(reason, s.t_new, state));
            return Control::Stop;
        }
        if let Some(w) = &mut self.limits
            && let Err(e) = w.step(sys, s.t_new, s.y_new, self.held.as_ref())
        {
            self.stop = Some(e);
            return Control::Stop;
        }
        if let Err(e) = self.sample(s) {
            self.stop = Some(e);
            return Control::Stop;
        }
        Control::Continue
    }

    /// Pushes the output rows falling in the step into the sink.
    fn sample(&mut self, s: &StepView) -> Result<()> {
        let Some(sink) = self.sink.as_deref_mut() else {
            return Ok(());
        };
        let (sys, dbuf, ws, row) = (self.sys, &mut self.dbuf, &mut self.sample_ws, &mut self.row);
        let held = self.held.as_ref();
        self.sampler.try_sample(s, |t, ys| {
            match held {
                Some(h) => sys.rhs_held(ys, dbuf, ws, h)?,
                None => sys.rhs(t, ys, dbuf, ws)?,
            }
            sys.output_row(t, ys, &ws.signals, row);
            sink.push(row)
        })?;
        sink.progress(s.t_new / self.sc.t_end);
        Ok(())
    }

    /// Takes the command held from this sample instant on, for the output rows.
    fn hold(&mut self, held: &HeldCommand<f64>) {
        match &mut self.held {
            Some(h) => h.clone_from(held),
            None => self.held = Some(held.clone()),
        }
    }

    /// The error that stopped the run early, if any.
    fn stopped(&mut self) -> Result<()> {
        self.stop.take().map_or(Ok(()), Err)
    }
}

/// What the integration left for the summary.
struct EndOfRun<'a> {
    outcome: &'a Outcome,
    x: &'a [f64],
    stats: Stats,
    metrics: &'a Metrics,
    /// The joint limits reached, first time each.
    limits_reached: &'a [LimitReached],
    initially_in_contact: bool,
    /// How many of the events are contact onsets and exits (the rest: collisions of `parts`).
    n_contact_events: usize,
    parts: &'a [Part],
    /// The rotors' saturation over the run.
    saturation: &'a SaturationWatch,
    wall_time_s: f64,
    /// The command held at the end of a sampled-data run.
    held: Option<&'a HeldCommand<f64>>,
    /// The controller's run memory (the MPC's step statistics).
    memory: &'a ControllerMemory,
    /// The warnings found before the run (an infeasible static balance).
    pre_run: Vec<String>,
}

/// The pitch at which thrust along body z balances the weight `m g` and the contact force
/// `force` (world) at rest: `T b₃ = m g e₃ − F`, so b₃ is that vector's direction; with the
/// yaw ψ undone, `tan θ = d_x / d_z` (the paper's `tan θ = f / (m g)` for a wall facing −x).
fn balance_pitch(force: [f64; 3], weight: f64, yaw: f64) -> f64 {
    let d = [-force[0], -force[1], weight - force[2]];
    let (s, c) = (yaw.sin(), yaw.cos());
    let dx = if yaw == 0.0 {
        d[0]
    } else {
        c * d[0] + s * d[1]
    };
    if d[2] > 0.0 {
        (dx / d[2]).atan()
    } else {
        dx.atan2(d[2])
    }
}

/// The summary of a finished run: measured values beside the force law's predictions.
fn summarize(sc: &Scenario, sys: &ClosedLoop, end: &EndOfRun) -> Result<Summary> {
    let (x, outcome, metrics) = (end.x, end.outcome, end.metrics);
    let mut ws = ClosedLoopWorkspace::<f64>::new(sys);
    let mut dx = vec![0.0; sys.dim()];
    match end.held {
        // MPC runs only at sample instants: its signals are those of the held law
        Some(held) if sys.is_mpc() => sys.rhs_held(x, &mut dx, &mut ws, held)?,
        _ => sys.rhs(sc.t_end, x, &mut dx, &mut ws)?,
    }
    let sg = ws.signals;
    let fired: Vec<f64> = outcome
        .fired
        .iter()
        .filter(|&&(i, _)| i < end.n_contact_events)
        .map(|&(_, t)| t)
        .collect();
    let mut collisions: Vec<Collision> = Vec::new();
    for &(i, t) in &outcome.fired {
        let Some(part) = i.checked_sub(end.n_contact_events).map(|k| end.parts[k]) else {
            continue;
        };
        let part = part.to_string();
        if !collisions.iter().any(|c| c.part == part) {
            collisions.push(Collision { t, part });
        }
    }
    let onset = if end.initially_in_contact {
        Some(0.0)
    } else {
        fired.first().copied()
    };
    let p_ref = sg.position_ref;
    let pos_err = (0..3)
        .map(|k| (p_ref[k] - x[3 + k]).powi(2))
        .sum::<f64>()
        .sqrt();
    let expected_f = sys.force_law_prediction(sc.t_end).map(|p| p.force);
    // the cascade tilts to push; the wrench controller stays level
    let level = sys.controller().options().vehicle == crate::closed_loop::VehicleControl::Wrench;
    let touchable = sys.plant().wall().is_some() || !sys.plant().surfaces().is_empty();
    let expected_pitch = match touchable {
        true if !level => {
            let obs = sys
                .plant()
                .observe(&x[..sys.layout().n_plant], &mut ws.plant)?;
            let weight = sys.model().total_mass() * sys.model().gravity;
            let yaw = sys.controller().references().yaw;
            let force = obs.contact.force;
            Some(balance_pitch([force[0], force[1], force[2]], weight, yaw))
        }
        true => Some(0.0),
        false => None,
    };
    let mut warnings = end.pre_run.clone();
    let in_contact_now = sys
        .plant()
        .observe(&x[..sys.layout().n_plant], &mut ws.plant)?
        .contact
        .in_contact;
    warnings.extend(contact_warning(
        sys,
        touchable,
        onset,
        &fired,
        in_contact_now,
    ));
    warnings.extend(saturation_warning(&end.saturation.onsets()));
    Ok(Summary {
        scenario: sc.name.clone(),
        t_end: outcome.t,
        steps_accepted: end.stats.accepted,
        steps_rejected: end.stats.rejected,
        rhs_evals: end.stats.rhs_evals,
        wall_time_s: end.wall_time_s,
        contact_onset_s: onset,
        contact_events_s: fired,
        collisions,
        contact_force_final: sg.contact_force,
        pitch_final: x[1],
        position_error_final: pos_err,
        max_position_error: metrics.max_position_error,
        max_joint_angle: metrics.max_joint_angle,
        pitch_rms: (metrics.pitch_sq_integral / outcome.t).sqrt(),
        max_abs_pitch: metrics.max_abs_pitch,
        saturated: end.saturation.any.get(),
        contact_force_expected: expected_f,
        tip_target_reachable: (sys.controller().options().joint_reference
            == JointReferenceMode::Clik)
            .then_some(sg.reachable),
        limits_reached: end.limits_reached.to_vec(),
        pitch_expected: expected_pitch,
        pitch_rms_uncompensated: None,
        pitch_rms_compensated: None,
        mpc: end.memory.mpc_stats().map(MpcSummary::of),
        saturation_onsets: end.saturation.onsets(),
        diverged: None,
        warnings,
    })
}

/// How deep (m) the tip may start inside a surface or the wall: deeper is refused.
pub const INITIAL_PENETRATION_TOLERANCE: f64 = 2e-3;

/// Refuses a tip that starts more than [`INITIAL_PENETRATION_TOLERANCE`] inside the wall or a
/// surface (the contact would kick it out at once): an input error naming it.
fn check_initial_penetration(sys: &ClosedLoop, x0: &[f64]) -> Result<()> {
    let plant = sys.plant();
    let mut ws = PlantWorkspace::new(plant);
    let tip = plant.tip_frame();
    let mut depths: Vec<(String, f64)> = Vec::new();
    if plant.wall().is_some() {
        depths.push(("wall".into(), plant.point_depth(x0, &mut ws, tip, None)));
    }
    for i in 0..plant.surfaces().len() {
        let d = plant.point_depth(x0, &mut ws, tip, Some(i));
        depths.push((format!("surfaces[{i}]"), d));
    }
    match depths
        .into_iter()
        .find(|(_, d)| *d > INITIAL_PENETRATION_TOLERANCE)
    {
        Some((field, d)) => Err(Error::input(
            &field,
            format!(
                "the tip starts {:.1} mm inside it at t = 0 (at most {} mm is allowed): move the surface, initial.position or initial.joints",
                1e3 * d,
                1e3 * INITIAL_PENETRATION_TOLERANCE
            ),
        )),
        None => Ok(()),
    }
}

/// With F_d > 0 against a wall or surface: "contact never established" when the tip never
/// touched, "contact lost at t = …" when the run ends out of contact after touching.
fn contact_warning(
    sys: &ClosedLoop,
    touchable: bool,
    onset: Option<f64>,
    events: &[f64],
    in_contact_now: bool,
) -> Option<String> {
    let ImpedanceMode::Force { f_d } = sys.controller().options().impedance else {
        return None;
    };
    if !(touchable && f_d > 0.0) || in_contact_now {
        return None;
    }
    Some(match (onset, events.last()) {
        (None, _) => format!(
            "warning: contact never established: force tracking (F_d = {f_d} N) ended at 0 N; the surface lies beyond where the tip was sent (set controller.approach_speed to reach it, or move the tip reference)"
        ),
        (Some(_), last) => format!(
            "warning: contact lost at t = {:.4} s: force tracking (F_d = {f_d} N) ended out of contact, at 0 N",
            last.copied().unwrap_or(0.0)
        ),
    })
}

/// One warning line naming when each rotor first reached a thrust bound, if any did.
fn saturation_warning(onsets: &[SaturationOnset]) -> Option<String> {
    let hits: Vec<String> = onsets
        .iter()
        .map(|o| {
            format!(
                "rotor {} at {} thrust from t = {:.4} s",
                o.rotor, o.bound, o.t
            )
        })
        .collect();
    (!hits.is_empty()).then(|| {
        format!(
            "warning: rotor saturation: {} (the vehicle cannot produce the commanded wrench there)",
            hits.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vehicle::RotorSet;

    #[test]
    fn saturation_is_dated_from_the_last_evaluation_without_it() {
        let w = SaturationWatch::default();
        w.note(0.1, false);
        w.note(0.2, true);
        w.note(0.3, true);
        assert_eq!(w.since(), Some(0.1));
        w.note(0.4, false);
        assert_eq!(w.since(), None);
        assert!(w.any.get());
    }

    #[test]
    fn a_run_that_falls_for_want_of_thrust_names_the_saturation() {
        let mut sc = super::super::builtin("trajectory-tracking").unwrap();
        let r = sc.system.rotors.clone();
        let hover = r
            .hover_speed(sc.system.model.total_mass(), sc.system.model.gravity)
            .unwrap();
        let l = r.rotors()[0].position[0];
        sc.system.rotors = RotorSet::paper_quad_plus(l, r.k_t(), r.k_q(), 0.9 * hover).unwrap();
        sc.system.envelope.max_position_error = 0.2;
        match simulate(&sc, None, None) {
            Err(Error::Diverged { reason, .. }) => {
                assert!(reason.contains("position"), "{reason}");
                assert!(reason.contains("saturated since t ≈ 0.000 s"), "{reason}");
            }
            other => panic!("expected a divergence, got {:?}", other.map(|r| r.summary)),
        }
    }

    #[test]
    fn a_tip_that_starts_inside_the_wall_is_named_at_a_divergence() {
        let c = Causes {
            saturation: None,
            initial_depth: 0.002,
        };
        assert_eq!(c.describe(), "; the tip started 2.0 mm inside the wall");
        assert_eq!(Causes::default().describe(), "");
    }
}
