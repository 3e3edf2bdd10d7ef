//! The QR bookkeeping of the engine, run as the integrator's observer: at every QR point
//! `t_i` inside an accepted step it reads the augmented state from the dense output,
//! factors the tangent vectors and accumulates the exponents, the trace, the Gram–Schmidt
//! weights, the history and the covariant-vector record.
//!
//! The tangent vectors inside the integrator are *not* replaced by `Q` at every QR point
//! (that would restart the integrator every Δt and cap its step at Δt). Instead, since the
//! variational flow is linear, the integrated `Y(t) = Φ(t, t_r) Q_r` since the last
//! renormalisation `t_r` is factored at each `t_i` as `Y(t_i) = Q_i R̃_i`, and the QR factor of
//! the interval is `R_i = R̃_i R̃_{i−1}⁻¹` — the same `Q_i`, `R_i` as re-orthonormalising every
//! Δt, in exact arithmetic. When the column growth since `t_r` exceeds `e^RENORMALISE_SPREAD`
//! the observer stops the integrator at the end of the step, the engine replaces `Y` by its
//! `Q` there and carries the factor over ([`Tracker::renormalise`]), so `Y` stays well
//! conditioned. The accumulated `ln R_jj` telescope within a block, so the exponents are
//! set by the states at step ends, not by the interpolant.
//!
//! **Lazy QR points.** Because the `ln R̃_jj` (and the trace quadrature) telescope within a
//! block, a QR point contributes nothing of its own to the exponents: skipping it changes
//! the accumulated sums only by rounding. So only the QR points whose factors are *used*
//! are factored: the history points (every `stride`-th averaging point), the end of the
//! transient and of the run, and the covariant-vector window. The renormalisation test
//! then runs at step ends instead ([`Tracker::spread_at`]). On Lorenz (T = 1000, Δt = 0.01,
//! 100 000 QR points of which about 13 000 are used) this removes most of the QR cost.
//! Without covariant vectors the Gram–Schmidt weights are averaged over the processed
//! points (the history points) rather than over every QR point.

use super::clv::ClvRecorder;
use super::qr::{gram_schmidt, right_divide_upper};
use super::spectrum::{History, LostControl};
use super::system::EnvelopeTest;
use crate::error::Error;
use crate::ode::{Control, Observer, StepView};

/// Largest `|ln R̃_jj|` (column growth or decay since the last renormalisation) tolerated
/// before the tangent vectors in the integrator are renormalised. With `e^2`, `cond Y`
/// stays below about 55 and a decaying column keeps at least `e^-2` of its norm, so the
/// absolute tolerance does not dominate its error control. Measured on Lorenz (rtol =
/// atol = 1e-6, T = 1000): spread 5 needs 12 % fewer evaluations than 2 but makes
/// `|sum − trace_average|` 4 times larger (7.6e-5 against 1.9e-5); 0.5 gives 7.5e-6 for
/// 10 % more evaluations.
pub(super) const RENORMALISE_SPREAD: f64 = 2.0;

/// The QR schedule `t_i = t0 + i Δt`, `i = 0..=total`, the last point clipped to `t_end`.
#[derive(Debug, Clone, Copy)]
pub(super) struct Schedule {
    pub t0: f64,
    pub dt: f64,
    pub t_end: f64,
    pub total: usize,
    pub transient: usize,
}

impl Schedule {
    /// Time of QR point `i`.
    pub fn time(&self, i: usize) -> f64 {
        if i >= self.total {
            self.t_end
        } else {
            self.t0 + i as f64 * self.dt
        }
    }
}

/// Accumulators and buffers of the QR iteration (all allocated in [`Tracker::new`]).
pub(super) struct Tracker<'p> {
    n: usize,
    k: usize,
    pub schedule: Schedule,
    /// Next QR point to process.
    next: usize,
    /// Dense-output buffer (augmented dimension).
    z_at: Vec<f64>,
    /// Tangent vectors at the QR point, factored into `Q_i`.
    q: Vec<f64>,
    /// `R̃_i` at the current QR point.
    r_cum: Vec<f64>,
    /// `R̃` of the previous QR point in the current block's basis.
    r_prev: Vec<f64>,
    /// Scratch `k × k`.
    r_tmp: Vec<f64>,
    /// Whether `r_prev` is the identity (the start, and after every Magnus QR step).
    prev_is_identity: bool,
    /// Trace quadrature at the previous QR point, in the current block.
    q_prev: f64,
    /// Largest `|ln R̃_jj|` at the last QR point.
    spread: f64,
    /// Time of the last processed QR point.
    t_processed: f64,
    /// Number of points accumulated into `gs_weights`.
    pub gs_samples: usize,
    pub log_sums: Vec<f64>,
    pub trace_sum: f64,
    pub gs_weights: Vec<f64>,
    pub history: History,
    stride: usize,
    pub clv: Option<ClvRecorder>,
    pub error: Option<Error>,
    /// The system's envelope test, checked at every accepted state step end.
    envelope: Option<EnvelopeTest>,
    /// Where the state left the envelope (the schedule then ends there).
    pub lost_control: Option<LostControl>,
    progress: &'p mut dyn FnMut(f64) -> Result<(), Error>,
    progress_every: usize,
    /// The next QR point at which progress is reported.
    next_progress: usize,
    /// The first history point after the last reported QR point: the cursor that spares
    /// [`needed`](Self::needed) an integer division per point (10–20 cycles each, at
    /// every QR point of a long run).
    next_history: usize,
}

impl<'p> Tracker<'p> {
    /// A tracker for `n` states and `k` tangent vectors, keeping at most `history_max`
    /// history points; `clv` is the covariant-vector recorder, if wanted, and `envelope`
    /// the test that ends the run early ([`check_envelope`](Self::check_envelope)).
    pub fn new(
        n: usize,
        k: usize,
        schedule: Schedule,
        history_max: usize,
        clv: Option<ClvRecorder>,
        envelope: Option<EnvelopeTest>,
        progress: &'p mut dyn FnMut(f64) -> Result<(), Error>,
    ) -> Self {
        let dim = super::variational::augmented_dim(n, k);
        let avg = schedule.total - schedule.transient;
        let stride = avg.div_ceil(history_max.max(1)).max(1);
        let mut identity = vec![0.0; k * k];
        (0..k).for_each(|j| identity[j * k + j] = 1.0);
        Tracker {
            n,
            k,
            schedule,
            next: 1,
            z_at: vec![0.0; dim],
            q: vec![0.0; n * k],
            r_cum: vec![0.0; k * k],
            r_prev: identity,
            r_tmp: vec![0.0; k * k],
            prev_is_identity: true,
            q_prev: 0.0,
            spread: 0.0,
            t_processed: f64::NAN,
            gs_samples: 0,
            log_sums: vec![0.0; k],
            trace_sum: 0.0,
            gs_weights: vec![0.0; k * n],
            history: History {
                t: Vec::with_capacity(avg / stride + 1),
                exponents: Vec::with_capacity(avg / stride + 1),
            },
            stride,
            clv,
            error: None,
            envelope,
            lost_control: None,
            progress,
            progress_every: schedule.total.div_ceil(1000).max(1),
            next_progress: 0,
            next_history: schedule.transient + stride,
        }
    }

    /// Checks the state `x` at the accepted state step end `t` against the envelope; the
    /// first time it lies outside, the schedule is cut to end at `t` (the QR point after
    /// the last one before `t` moves to `t`, and becomes the last) and the covariant-vector
    /// record, planned for the full run, is dropped. Returns whether the run ends at `t`.
    pub(super) fn check_envelope(&mut self, t: f64, x: &[f64]) -> bool {
        if self.lost_control.is_some() {
            return true;
        }
        let Some(reason) = self.envelope.as_ref().and_then(|test| test(t, x)) else {
            return false;
        };
        let s = &mut self.schedule;
        let last = (((t - s.t0) / s.dt) * (1.0 - 1e-12)).ceil() as usize;
        s.total = last.clamp(1, s.total);
        s.t_end = t;
        self.clv = None;
        self.lost_control = Some(LostControl { t, reason });
        true
    }

    /// Reports the fraction of the run done to the progress callback; its error stops the run.
    pub fn report(&mut self, fraction: f64) -> Result<(), Error> {
        (self.progress)(fraction)
    }

    /// Reports progress at QR point `i` (about every `progress_every`-th point), the points
    /// coming in order; moves the history cursor past `i`. The callback's error (a
    /// cancellation) stops the run.
    pub(super) fn report_point(&mut self, i: usize) -> Result<(), Error> {
        if i >= self.next_history {
            let tr = self.schedule.transient;
            self.next_history = tr + ((i - tr) / self.stride + 1) * self.stride;
        }
        if i >= self.next_progress {
            self.next_progress = (i / self.progress_every + 1) * self.progress_every;
            (self.progress)(i as f64 / self.schedule.total as f64)?;
        }
        Ok(())
    }

    /// Whether QR point `i` (not yet reported) is a history point: every `stride`-th
    /// point after the transient. Points before the cursor are not; beyond it (a tangent
    /// step looking several points ahead) the division decides.
    fn is_history_point(&self, i: usize) -> bool {
        let tr = self.schedule.transient;
        match i.cmp(&self.next_history) {
            std::cmp::Ordering::Less => false,
            std::cmp::Ordering::Equal => true,
            std::cmp::Ordering::Greater => (i - tr).is_multiple_of(self.stride),
        }
    }

    /// Processes QR point `i` from the augmented state `z` at its time.
    fn process(&mut self, i: usize, z: &[f64]) -> Result<(), Error> {
        let (n, k) = (self.n, self.k);
        self.process_parts(i, &z[..n], &z[n..n + n * k], z[n + n * k])
    }

    /// Processes QR point `i` from the state `x`, the tangent vectors `y` (`n × k`, in the
    /// basis of the last renormalisation) and the trace quadrature `q_now` at its time.
    fn process_parts(&mut self, i: usize, x: &[f64], y: &[f64], q_now: f64) -> Result<(), Error> {
        let (n, k) = (self.n, self.k);
        let t = self.schedule.time(i);
        self.q.copy_from_slice(y);
        gram_schmidt(n, k, &mut self.q, &mut self.r_cum).map_err(|m| {
            // (An empty `x`: the caller adds the state, which it computes only on failure.)
            let state = if x.is_empty() {
                String::new()
            } else {
                format!("; state {x:?}")
            };
            Error::diverged_at(format!("Lyapunov: at t = {t}: {m}{state}"), t, Vec::new())
        })?;
        let averaging = i > self.schedule.transient;
        self.spread = 0.0;
        for j in 0..k {
            let log_cum = self.r_cum[j * k + j].ln();
            self.spread = self.spread.max(log_cum.abs());
            if averaging {
                // (`ln 1 = 0`: after a Magnus QR step the previous factor is the identity.)
                let log_prev = if self.prev_is_identity {
                    0.0
                } else {
                    self.r_prev[j * k + j].ln()
                };
                self.log_sums[j] += log_cum - log_prev;
            }
        }
        if let Some(c) = self.clv.as_mut()
            && c.wants(i)
        {
            if self.prev_is_identity {
                c.record(i, &self.q, &self.r_cum);
            } else {
                right_divide_upper(k, &self.r_cum, &self.r_prev, &mut self.r_tmp);
                c.record(i, &self.q, &self.r_tmp);
            }
        }
        self.prev_is_identity = false;
        self.r_prev.copy_from_slice(&self.r_cum);
        if averaging {
            self.trace_sum += q_now - self.q_prev;
            for (w, v) in self.gs_weights.iter_mut().zip(&self.q) {
                *w += v * v;
            }
            self.gs_samples += 1;
            let done = i - self.schedule.transient;
            if done.is_multiple_of(self.stride) || i == self.schedule.total {
                let elapsed = t - self.schedule.time(self.schedule.transient);
                self.history.t.push(t);
                self.history
                    .exponents
                    .push(self.log_sums.iter().map(|s| s / elapsed).collect());
            }
        }
        self.q_prev = q_now;
        self.t_processed = t;
        Ok(())
    }

    /// The Magnus scheme's QR step ([`magnus`](super::magnus)): `y` holds the tangent
    /// vectors at QR point `i`, propagated from the orthonormal vectors of the last point
    /// processed, and `trace_integral` the integral of `tr J` since then. Factors and
    /// accumulates them as [`Tracker`]'s observer does, then replaces `y` by its orthonormal
    /// factor (no carried factor). `x` (the state, for error messages) may be empty.
    pub fn process_renormalised(
        &mut self,
        i: usize,
        x: &[f64],
        y: &mut [f64],
        trace_integral: f64,
    ) -> Result<(), Error> {
        self.process_parts(i, x, y, trace_integral)?;
        y.copy_from_slice(&self.q);
        let k = self.k;
        self.r_prev.fill(0.0);
        (0..k).for_each(|j| self.r_prev[j * k + j] = 1.0);
        self.prev_is_identity = true;
        self.q_prev = 0.0;
        self.next = i + 1;
        self.report_point(i)
    }

    /// Whether QR point `i` has to be factored: the end of the transient or of the run, a
    /// history point, or a point of the covariant-vector window.
    pub(super) fn needed(&self, i: usize) -> bool {
        let tr = self.schedule.transient;
        i == tr
            || i == self.schedule.total
            || self.is_history_point(i)
            || self.clv.as_ref().is_some_and(|c| c.wants(i))
    }

    /// Largest `|ln R̃_jj|` of the tangent vectors in the augmented state `z` (the
    /// renormalisation test at a step end without a processed QR point); `q` and `r_tmp`
    /// are scratch here.
    fn spread_at(&mut self, z: &[f64]) -> f64 {
        let (n, k) = (self.n, self.k);
        self.spread_of(&z[n..n + n * k])
    }

    /// Largest `|ln R̃_jj|` of the tangent vectors `y` (`n × k`, propagated from the
    /// orthonormal vectors of the last renormalisation): the renormalisation test, also of
    /// the Jacobian-free scheme ([`jacobian_free`](super::jacobian_free)); `q` and `r_tmp`
    /// are scratch here.
    pub(super) fn spread_of(&mut self, y: &[f64]) -> f64 {
        let k = self.k;
        self.q.copy_from_slice(y);
        match gram_schmidt(self.n, k, &mut self.q, &mut self.r_tmp) {
            // A breakdown is reported by the renormalisation that this forces.
            Err(_) => f64::INFINITY,
            // One logarithm: max_j |ln r_jj| = ln max_j max(r_jj, 1/r_jj).
            Ok(()) => (0..k)
                .map(|j| {
                    let r = self.r_tmp[j * k + j];
                    r.max(1.0 / r)
                })
                .fold(1.0, f64::max)
                .ln(),
        }
    }

    /// Replaces the tangent vectors of the augmented state `z` (at a step end) by their
    /// orthonormal factor, carrying the triangular factor and the trace quadrature over to
    /// the new block.
    pub fn renormalise(&mut self, z: &mut [f64], t: f64) -> Result<(), Error> {
        let (n, k) = (self.n, self.k);
        let (x, yq) = z.split_at_mut(n);
        gram_schmidt(n, k, &mut yq[..n * k], &mut self.r_cum).map_err(|m| {
            Error::diverged_at(
                format!("Lyapunov: at t = {t}: {m}; state {x:?}"),
                t,
                Vec::new(),
            )
        })?;
        right_divide_upper(k, &self.r_prev, &self.r_cum, &mut self.r_tmp);
        self.r_prev.copy_from_slice(&self.r_tmp);
        self.prev_is_identity = false;
        self.q_prev -= yq[n * k];
        yq[n * k] = 0.0;
        self.spread = 0.0;
        Ok(())
    }
}

impl Observer for Tracker<'_> {
    /// Dense output is needed only for a factored QR point strictly inside the step (one at
    /// the step end uses the step's end state): with lazy QR points that is a minority of
    /// steps, which spares DOP853 its three dense-output stages on the others.
    fn dense_needed(&mut self, _t_old: f64, t_new: f64) -> bool {
        (self.next..=self.schedule.total)
            .take_while(|&i| self.schedule.time(i) < t_new)
            .any(|i| self.needed(i))
    }

    fn step(&mut self, step: &StepView) -> Control {
        let n = self.n;
        let ends = self.check_envelope(step.t_new, &step.y_new[..n]);
        while self.next <= self.schedule.total {
            let i = self.next;
            let t = self.schedule.time(i);
            if t > step.t_new {
                break;
            }
            if self.needed(i) {
                // The dense-output buffer is moved out while `process` borrows `self`.
                let mut buf = std::mem::take(&mut self.z_at);
                let result = if t == step.t_new {
                    self.process(i, step.y_new)
                } else {
                    step.eval(t, &mut buf);
                    self.process(i, &buf)
                };
                self.z_at = buf;
                if let Err(e) = result {
                    self.error = Some(e);
                    return Control::Stop;
                }
            }
            self.next += 1;
            if let Err(e) = self.report_point(i) {
                self.error = Some(e);
                return Control::Stop;
            }
        }
        if ends {
            return Control::Stop;
        }
        if self.t_processed != step.t_new {
            self.spread = self.spread_at(step.y_new);
        }
        if self.spread > RENORMALISE_SPREAD {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}
