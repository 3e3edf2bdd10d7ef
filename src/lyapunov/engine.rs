//! The Benettin/QR spectrum engine (paper Sec. 3, eq. (6) made rigorous).
//!
//! The augmented system `[x; Y; q]` (see [`variational`](super::variational)) is integrated
//! with the project's Dormand–Prince 5(4) or 8(5,3) integrator, `Y` started orthonormal (fixed
//! pseudo-random columns). At every QR point `t_i = t0 + i Δt` the tangent vectors are factored,
//! `Y = Q R`, and after the transient the `ln R_jj` are accumulated; the exponents are the sums
//! divided by the elapsed averaging time, `λ_j = Σ ln R_jj / (t_N − t_{N_tr})`. The QR points
//! are read from the integrator's dense output, so Δt does not cap the step size; the
//! integrated `Y` is replaced by its `Q` whenever it has grown or shrunk by `e^2` (see
//! [`tracker`](super::tracker) for why this gives the same `R_i` as restarting every Δt).
//! The transient and the whole run end exactly on a QR point (the integrator stops there).
//!
//! **Error control.** The state and the tangent vectors are both error-controlled with the
//! same tolerances (the tangent columns are kept within a factor `e^2` of unit length, so
//! their entries are O(1) and a common absolute tolerance fits them): the tangent vectors
//! carry the quantity being measured, and controlling the state alone leaves their error
//! unchecked (20 times the Liouville error on Lorenz for 30 % less work).
//! [`LyapunovOptions::control_tangent_error`] switches to the state-only variant.
//!
//! **Trace.** `q' = tr J` is an extra quadrature state (reset at each renormalisation, read
//! at each QR point), so `trace_average` is integrated to the same accuracy as the rest;
//! with `k = n`, Liouville's formula `d ln det Y / dt = tr J` makes `sum == trace_average`
//! up to the integration error — the engine's built-in consistency check.
//!
//! **Separate tangent tolerances** ([`LyapunovOptions::tangent_rtol`],
//! [`tangent_atol`](LyapunovOptions::tangent_atol)). The exponents are rates needed to about
//! 1e-3 relative accuracy, and for a stiff system the tangent block sets the step size, so
//! a looser tangent tolerance saves most of the work at an error far below the finite-time
//! bias of the exponents.
//!
//! **Integrator** ([`LyapunovOptions::integrator`]). The Liouville error of the augmented
//! scheme is the systematic defect of the Runge–Kutta stability function along the
//! contracting directions, proportional to the tolerance; at the tight tolerances that
//! needs, DOP853 takes about half DOPRI5's evaluations. DOP853 runs with `dopri5`'s PI
//! control parameters (β = 0.04, step ratio in [0.2, 10]): the run restarts at every
//! renormalisation, and `dop853`'s own unstabilised controller rejects a quarter of the
//! steps there. DOPRI5, whose dense output costs nothing, is the default.
//!
//! **Tangent scheme** ([`LyapunovOptions::tangent_scheme`]). Everything above is the
//! augmented scheme ([`TangentScheme::Augmented`]), the library default, the right tool
//! where `J` has kinks or nothing is known about it, and the only one that can take `J·Y`
//! from directional derivatives (`k < n`). The Magnus scheme ([`TangentScheme::Magnus`],
//! [`magnus`](super::magnus)) integrates the state alone and propagates the tangent
//! vectors by matrix exponentials over whole QR intervals, with `J` at two Gauss points
//! per tangent step: exact for a constant Jacobian, and `sum == trace_average` to
//! round-off, for systems where `J` at every stage would be the whole cost. The
//! Jacobian-free scheme ([`TangentScheme::JacobianFree`], [`jacobian_free`](super::jacobian_free))
//! also integrates the state alone and gives the `k` tangent vectors Runge–Kutta steps of
//! their own on directional derivatives, for the few leading exponents of a stiff system;
//! it forms no Jacobian, so it has no trace. The measured cost and accuracy of the three
//! on the reference systems and the vehicle are in `docs/performance.md`.
//!
//! **Envelope** ([`LyapunovOptions::stop_at_envelope`]). A system may say where it stops
//! counting as under control ([`DynamicalSystem::envelope`]). Every scheme checks the
//! state at each accepted state step end ([`Tracker::check_envelope`]); at the first one
//! outside, the QR schedule is cut to end there, the tangent vectors are carried to that
//! time and factored, and the run stops: the exponents are finite-time exponents over the
//! shortened window, and [`Spectrum::lost_control`] says when and why.
//!
//! The inner loop allocates nothing: the augmented vector, the Jacobian and the QR buffers
//! are allocated once per run, and the integrator's own buffers once in `Integrator::new`.
//! The variational right-hand side calls `rhs_and_jacobian` once per stage.

use super::clv::{ClvRecorder, SplitMix};
use super::finite_difference::FiniteDifference;
use super::jacobian_free::{TangentTolerance, run_jacobian_free};
use super::magnus::run_magnus;
use super::options::{Integrator, JacobianMethod, LyapunovOptions, TangentScheme};
use super::qr::gram_schmidt;
use super::spectrum::{
    Attribution, AttributionMethod, Spectrum, StateWeight, kaplan_yorke_dimension,
};
use super::system::DynamicalSystem;
use super::tracker::{Schedule, Tracker};
use super::variational::{augmented_dim, tangent_rhs};
use crate::error::{Error, Result};
use crate::ode::{Dop853, Dopri5, Integrator as Solver, Method, OdeError, Options, Rhs, Tolerance};

/// The Lyapunov spectrum of `system` along the trajectory from `x0`.
pub fn lyapunov_spectrum<S: DynamicalSystem + ?Sized>(
    system: &mut S,
    x0: &[f64],
    options: &LyapunovOptions,
) -> Result<Spectrum> {
    lyapunov_spectrum_with_progress(system, x0, options, &mut |_| Ok(()))
}

/// [`lyapunov_spectrum`], reporting the fraction of the run done (0 to 1, at most about a
/// thousand calls) to `progress`, e.g. to drive a progress bar. An error from `progress`
/// (e.g. [`Error::Interrupted`] once the user cancels) stops the run with that error.
pub fn lyapunov_spectrum_with_progress<S: DynamicalSystem + ?Sized>(
    system: &mut S,
    x0: &[f64],
    options: &LyapunovOptions,
    progress: &mut dyn FnMut(f64) -> Result<()>,
) -> Result<Spectrum> {
    let n = system.dim();
    let k = options.check(n)?;
    let names = checked_names(system, x0)?;
    let schedule = qr_schedule(options);
    let mut z = vec![0.0; augmented_dim(n, k)];
    z[..n].copy_from_slice(x0);
    random_orthonormal(n, k, &mut z[n..n + n * k]);
    let clv = if options.clv {
        ClvRecorder::plan(
            n,
            k,
            schedule.transient,
            schedule.total,
            options.clv_steps,
            options.clv_convergence_steps,
        )
    } else {
        None
    };
    let envelope = if options.stop_at_envelope {
        system.envelope()
    } else {
        None
    };
    let mut tracker = Tracker::new(n, k, schedule, options.history_max, clv, envelope, progress);
    tracker.report(0.0)?;
    let run = run_scheme(system, &mut z, n, k, &mut tracker, options)?;
    tracker.report(1.0)?;
    assemble_spectrum(tracker, run, names, options)
}

/// Checks the initial state against the system (length, finiteness) and returns the
/// system's state names, one per state.
fn checked_names<S: DynamicalSystem + ?Sized>(system: &S, x0: &[f64]) -> Result<Vec<String>> {
    let n = system.dim();
    if x0.len() != n {
        return Err(Error::input(
            "initial state",
            format!("has {} entries, the system has dimension {n}", x0.len()),
        ));
    }
    if let Some(i) = x0.iter().position(|v| !v.is_finite()) {
        return Err(Error::input(
            "initial state",
            format!("entry {i} is not finite"),
        ));
    }
    let names = system.state_names();
    if names.len() != n {
        return Err(Error::input(
            "state names",
            format!("{} names for dimension {n}", names.len()),
        ));
    }
    Ok(names)
}

/// The QR schedule of `options`: `t_i = t0 + i dt` for `i = 0..=total` (the last point
/// clipped to `t_end`), the first `transient` intervals not averaged.
fn qr_schedule(options: &LyapunovOptions) -> Schedule {
    let span = options.t_end - options.t0;
    Schedule {
        t0: options.t0,
        dt: options.dt_qr,
        t_end: options.t_end,
        total: ((span / options.dt_qr) * (1.0 - 1e-12)).ceil() as usize,
        transient: ((options.transient / options.dt_qr) * (1.0 - 1e-12)).ceil() as usize,
    }
}

/// What a tangent scheme's run reports besides the tracker's sums.
struct SchemeRun {
    /// The state integrator's statistics.
    stats: crate::ode::Stats,
    /// Separate Jacobian (Magnus) or directional-derivative (Jacobian-free) evaluations.
    jacobian_evals: usize,
    /// Whether no Jacobian was formed (so there is no trace).
    direct: bool,
}

/// Integrates `z` by the tangent scheme of `options`, feeding `tracker`.
fn run_scheme<S: DynamicalSystem + ?Sized>(
    system: &mut S,
    z: &mut [f64],
    n: usize,
    k: usize,
    tracker: &mut Tracker,
    options: &LyapunovOptions,
) -> Result<SchemeRun> {
    Ok(match options.tangent_scheme {
        TangentScheme::Augmented => {
            let (stats, direct) = run_augmented(system, z, n, k, tracker, options)?;
            SchemeRun {
                stats,
                jacobian_evals: 0,
                direct,
            }
        }
        TangentScheme::Magnus | TangentScheme::JacobianFree => {
            let (stats, jacobian_evals) = run_split_scheme(system, z, n, k, tracker, options)?;
            SchemeRun {
                stats,
                jacobian_evals,
                direct: options.tangent_scheme == TangentScheme::JacobianFree,
            }
        }
    })
}

/// The spectrum from the tracker's sums after the run: the exponents in descending order,
/// with the history and attribution in the same order. A run cut short where the state left
/// the envelope ends at its own last QR point; one cut within the transient has no
/// exponents.
fn assemble_spectrum(
    mut tracker: Tracker<'_>,
    run: SchemeRun,
    names: Vec<String>,
    options: &LyapunovOptions,
) -> Result<Spectrum> {
    let (n, k) = (names.len(), tracker.log_sums.len());
    let lost_control = tracker.lost_control.take();
    let schedule = tracker.schedule;
    let transient = schedule.transient;
    if let Some(l) = &lost_control
        && schedule.total <= transient
    {
        return Err(Error::diverged(format!(
            "Lyapunov: the state left the envelope at t = {} ({}), within the transient of {} s: no exponents",
            l.t, l.reason, options.transient
        )));
    }
    let averaging_time = schedule.t_end - schedule.time(transient);
    let raw: Vec<f64> = tracker
        .log_sums
        .iter()
        .map(|s| s / averaging_time)
        .collect();
    let (weights, attribution_method) = match &tracker.clv {
        Some(c) => (c.weights(), AttributionMethod::Covariant),
        None => {
            let inv = 1.0 / tracker.gs_samples.max(1) as f64;
            (
                tracker.gs_weights.iter().map(|w| w * inv).collect(),
                AttributionMethod::GramSchmidt,
            )
        }
    };
    let mut history = std::mem::take(&mut tracker.history);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| raw[b].total_cmp(&raw[a]));
    let exponents: Vec<f64> = order.iter().map(|&j| raw[j]).collect();
    for row in history.exponents.iter_mut() {
        *row = order.iter().map(|&j| row[j]).collect();
    }
    let attribution = order
        .iter()
        .map(|&j| attribution_of(raw[j], &weights[j * n..(j + 1) * n], &names))
        .collect();
    Ok(Spectrum {
        sum: exponents.iter().sum(),
        trace_average: (!run.direct).then(|| tracker.trace_sum / averaging_time),
        kaplan_yorke_dimension: kaplan_yorke_dimension(&exponents),
        exponents,
        history,
        attribution,
        attribution_method,
        state_names: names,
        averaging_time,
        qr_steps: schedule.total - transient,
        steps_accepted: run.stats.accepted,
        steps_rejected: run.stats.rejected,
        rhs_evals: run.stats.rhs_evals,
        jacobian_evals: run.jacobian_evals,
        lost_control,
    })
}

/// The augmented scheme: `z = [x; Y; q]` integrated as one system; returns the integrator's
/// statistics and whether the tangent products came from directional derivatives (`k < n`,
/// no Jacobian formed, so no trace).
fn run_augmented<S: DynamicalSystem + ?Sized>(
    system: &mut S,
    z: &mut [f64],
    n: usize,
    k: usize,
    tracker: &mut Tracker,
    options: &LyapunovOptions,
) -> Result<(crate::ode::Stats, bool)> {
    let dim = z.len();
    let mut jac = vec![0.0; n * n];
    let mut fd = FiniteDifference::new(n);
    // Per-component tolerances: the state, then the tangent vectors and the trace quadrature.
    let tolerance = |state: f64, tangent: Option<f64>| {
        let tangent = if options.control_tangent_error {
            tangent.unwrap_or(state)
        } else {
            1e6
        };
        if tangent == state {
            Tolerance::Scalar(state)
        } else {
            let mut v = vec![tangent; dim];
            v[..n].fill(state);
            Tolerance::PerComponent(v)
        }
    };
    let ode_options = Options {
        rtol: tolerance(options.rtol, options.tangent_rtol),
        atol: tolerance(options.atol, options.tangent_atol),
        max_steps: options.max_steps,
        ..Options::default()
    };
    let method = options.jacobian;
    // Fewer exponents than states (a map of the maximal exponent): the tangent products
    // J·Y come straight from k directional derivatives, without forming J; the trace is then
    // not available.
    let direct = k < n && method == JacobianMethod::Ad && k <= system.tangent_directions();
    let mut rhs = |t: f64, z: &[f64], dz: &mut [f64]| -> std::result::Result<(), String> {
        let (x, yq) = z.split_at(n);
        let (dx, dyq) = dz.split_at_mut(n);
        if direct {
            let (dy, dq) = dyq.split_at_mut(n * k);
            system.rhs_and_tangent(t, x, &yq[..n * k], k, dx, dy)?;
            dq[0] = 0.0;
            return Ok(());
        }
        match method {
            JacobianMethod::Ad => system.rhs_and_jacobian(t, x, dx, &mut jac)?,
            JacobianMethod::FiniteDifference => {
                system.rhs(t, x, dx)?;
                fd.jacobian(system, t, x, &mut jac)?;
            }
        }
        tangent_rhs(n, k, &jac, &yq[..n * k], dyq);
        Ok(())
    };
    let schedule = tracker.schedule;
    let legs = [schedule.time(schedule.transient), options.t_end];
    // dopri5's PI control parameters for both methods, not dop853's: see the module docs.
    let stats = match options.integrator {
        Integrator::Dopri5 => run_legs(
            &mut Dopri5::new(dim, ode_options),
            &mut rhs,
            z,
            tracker,
            options.t0,
            legs,
            n,
        )?,
        Integrator::Dop853 => run_legs(
            &mut Dop853::new(dim, ode_options),
            &mut rhs,
            z,
            tracker,
            options.t0,
            legs,
            n,
        )?,
    };
    Ok((stats, direct))
}

/// The split schemes ([`magnus`](super::magnus), [`jacobian_free`](super::jacobian_free)):
/// the state `z[..n]` by the chosen integrator at the state tolerances, the tangent vectors
/// `z[n..n + nk]` by steps of their own at the tangent tolerance; returns the integrator's
/// statistics and the number of Jacobian (Magnus) or directional-derivative
/// (Jacobian-free) evaluations.
fn run_split_scheme<S: DynamicalSystem + ?Sized>(
    system: &mut S,
    z: &mut [f64],
    n: usize,
    k: usize,
    tracker: &mut Tracker,
    options: &LyapunovOptions,
) -> Result<(crate::ode::Stats, usize)> {
    let state_options = Options {
        rtol: Tolerance::Scalar(options.rtol),
        atol: Tolerance::Scalar(options.atol),
        max_steps: options.max_steps,
        ..Options::default()
    };
    let (x, yq) = z.split_at_mut(n);
    let y = &yq[..n * k];
    if options.tangent_scheme == TangentScheme::JacobianFree {
        // Central differences of the right-hand side stand in for the directional
        // derivatives themselves.
        return split_with(system, x, y, tracker, options, state_options);
    }
    match options.jacobian {
        JacobianMethod::Ad => split_with(system, x, y, tracker, options, state_options),
        JacobianMethod::FiniteDifference => split_with(
            &mut FdJacobian {
                system,
                fd: FiniteDifference::new(n),
            },
            x,
            y,
            tracker,
            options,
            state_options,
        ),
    }
}

/// [`run_split_scheme`] with the chosen state integrator.
fn split_with<S: DynamicalSystem + ?Sized>(
    system: &mut S,
    x: &mut [f64],
    y: &[f64],
    tracker: &mut Tracker,
    options: &LyapunovOptions,
    state_options: Options,
) -> Result<(crate::ode::Stats, usize)> {
    let n = x.len();
    match options.integrator {
        Integrator::Dopri5 => {
            let mut solver = Dopri5::new(n, state_options);
            let evals = split_tangent(&mut solver, system, x, y, tracker, options)?;
            Ok((solver.stats(), evals))
        }
        Integrator::Dop853 => {
            let mut solver = Dop853::new(n, state_options);
            let evals = split_tangent(&mut solver, system, x, y, tracker, options)?;
            Ok((solver.stats(), evals))
        }
    }
}

/// The tangent half of a split scheme over the state integration by `solver`.
fn split_tangent<M: Method, S: DynamicalSystem + ?Sized>(
    solver: &mut Solver<M>,
    system: &mut S,
    x: &mut [f64],
    y: &[f64],
    tracker: &mut Tracker,
    options: &LyapunovOptions,
) -> Result<usize> {
    let rtol = options.tangent_rtol.unwrap_or(options.rtol);
    if options.tangent_scheme == TangentScheme::Magnus {
        return run_magnus(solver, system, x, y, tracker, rtol);
    }
    let tolerance = TangentTolerance {
        rtol,
        atol: options.tangent_atol.unwrap_or(options.atol),
    };
    let finite_difference = options.jacobian == JacobianMethod::FiniteDifference;
    run_jacobian_free(solver, system, x, y, tracker, tolerance, finite_difference)
}

/// A system whose Jacobian is taken by central differences of its right-hand side.
struct FdJacobian<'a, S: ?Sized> {
    system: &'a mut S,
    fd: FiniteDifference,
}

impl<S: DynamicalSystem + ?Sized> DynamicalSystem for FdJacobian<'_, S> {
    fn dim(&self) -> usize {
        self.system.dim()
    }
    fn state_names(&self) -> Vec<String> {
        self.system.state_names()
    }
    fn envelope(&self) -> Option<super::system::EnvelopeTest> {
        self.system.envelope()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> std::result::Result<(), String> {
        self.system.rhs(t, x, dx)
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> std::result::Result<(), String> {
        self.fd.jacobian(self.system, t, x, jac)
    }
}

/// Integrates the augmented state `z` from `t0` over two legs, each ending exactly on a QR
/// point (the transient, then the averaging window), restarting wherever the tracker asks
/// for a renormalisation (after the last one, at the end of the run, none is done); returns
/// the integrator's statistics.
fn run_legs<M: Method>(
    solver: &mut Solver<M>,
    rhs: &mut impl Rhs,
    z: &mut [f64],
    tracker: &mut Tracker,
    t0: f64,
    legs: [f64; 2],
    n: usize,
) -> Result<crate::ode::Stats> {
    let t_end = legs[1];
    let mut t = t0;
    for leg_end in legs {
        while t < leg_end {
            let outcome = solver
                .integrate(rhs, t, z, leg_end, &mut [], tracker)
                .map_err(|e| integration_error(e, n))?;
            if let Some(e) = tracker.error.take() {
                return Err(e);
            }
            if tracker.lost_control.is_some() {
                return Ok(solver.stats());
            }
            t = outcome.t;
            solver.set_initial_step(Some(solver.last_step_size()));
            if t < t_end {
                tracker.renormalise(z, t)?;
            }
        }
    }
    Ok(solver.stats())
}

/// Fills the `n × k` column-major `y` with fixed pseudo-random orthonormal columns. A generic
/// start matters: from the unit vectors, a system whose eigenvectors are the axes (a diagonal
/// one) would keep the Gram–Schmidt columns in state order rather than in exponent order,
/// and the covariant-vector iteration (which needs that order) would fail.
pub fn random_orthonormal(n: usize, k: usize, y: &mut [f64]) {
    let mut rng = SplitMix(0x5eed_1a9a_0b0e_2007);
    let mut r = vec![0.0; k * k];
    for _attempt in 0..8 {
        y.iter_mut().for_each(|v| *v = rng.unit() - 0.5);
        if gram_schmidt(n, k, y, &mut r).is_ok() {
            return;
        }
    }
    // Practically unreachable (eight dependent random draws): fall back to unit vectors.
    y.fill(0.0);
    (0..k).for_each(|j| y[j * n + j] = 1.0);
}

/// The attribution of one exponent from its weights (one per state coordinate).
fn attribution_of(exponent: f64, weights: &[f64], names: &[String]) -> Attribution {
    let total: f64 = weights.iter().sum();
    let scale = if total > 0.0 { 1.0 / total } else { 0.0 };
    let mut list: Vec<StateWeight> = weights
        .iter()
        .zip(names)
        .map(|(w, name)| StateWeight {
            state: name.clone(),
            weight: w * scale,
        })
        .collect();
    list.sort_by(|a, b| b.weight.total_cmp(&a.weight));
    Attribution {
        exponent,
        dominant: list.first().map(|w| w.state.clone()).unwrap_or_default(),
        weights: list,
    }
}

/// A failed integration as a library error naming the time and the (physical) state.
pub(super) fn integration_error(e: OdeError, n: usize) -> Error {
    e.into_error(
        "Lyapunov integration",
        &[],
        |y| format!("{:?}", &y[..n.min(y.len())]),
        &[],
    )
}
