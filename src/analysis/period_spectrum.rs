//! The Lyapunov spectrum of a sampled-data loop: the exponents of the product of its period
//! maps' Jacobians, `Y_{k+1} = (∂Φ_k/∂x_k) Y_k`, re-orthonormalised by QR after every period
//! (the discrete Benettin method), `λ_i = Σ log R_ii / (N T_s)` over the periods after the
//! transient. At a fixed point every `Φ_k` is one matrix, and the exponents are
//! `log|μ_i| / T_s` of its Floquet multipliers.

use super::PeriodMap;
use crate::closed_loop::{Envelope, SampleStep};
use crate::error::{Error, Result};
use crate::lyapunov::{
    Attribution, AttributionMethod, History, LostControl, LyapunovOptions, Spectrum, StateWeight,
    kaplan_yorke_dimension, random_orthonormal,
};
use nalgebra::DMatrix;

/// The running sums of one spectrum over the periods.
struct Sums {
    /// Σ log R_ii over the averaging window.
    log_r: Vec<f64>,
    /// Σ log|det ∂Φ/∂x| over the window (the discrete analogue of ∫ tr J).
    log_det: f64,
    /// Σ Q_ci² per exponent, for the attribution.
    q2: DMatrix<f64>,
    periods: usize,
}

/// The spectrum of `map` from the closed-loop state `x0` (full length) at t = 0, over
/// `options.t_end` (whole periods), the first `options.transient` discarded; `k` exponents
/// (`options.k`, default all). The MPC runs its receding steps as in a run; the envelope
/// test ends the run as for a continuous loop. `progress(fraction)` is called along the way.
pub fn period_map_spectrum(
    map: &mut PeriodMap,
    x0: &[f64],
    options: &LyapunovOptions,
    progress: &mut dyn FnMut(f64) -> Result<()>,
) -> Result<Spectrum> {
    let n = map.dim();
    let k = options.k.unwrap_or(n);
    if k == 0 || k > n {
        return Err(Error::input(
            "k",
            format!("must be between 1 and {n}, the states of the period map (got {k})"),
        ));
    }
    let period = map.period();
    let total = (options.t_end / period).round() as u64;
    let skip = (options.transient / period).round() as u64;
    if total <= skip {
        return Err(Error::input(
            "t_end",
            format!("must exceed the transient by at least one period ({period} s)"),
        ));
    }
    let envelope = Envelope::of(map.closed_loop());
    let mut x = x0.to_vec();
    // a generic start: from the unit vectors a mode with a small state component would take
    // long to reach the first column
    let mut start = vec![0.0; n * k];
    random_orthonormal(n, k, &mut start);
    let mut q = DMatrix::from_column_slice(n, k, &start);
    let mut jac = vec![0.0; n * n];
    let mut sums = Sums {
        log_r: vec![0.0; k],
        log_det: 0.0,
        q2: DMatrix::zeros(n, k),
        periods: 0,
    };
    let every = ((total - skip) as f64 / options.history_max as f64).ceil() as u64;
    let mut history = History::default();
    let mut lost = None;
    for s in 0..total {
        map.jacobian(s, &mut x, SampleStep::Receding, &mut jac)
            .map_err(|e| Error::diverged(format!("t = {} s: {e}", s as f64 * period)))?;
        let j = DMatrix::from_row_slice(n, n, &jac);
        let r = reorthonormalise(&j, &mut q)?;
        let t = (s + 1) as f64 * period;
        if s >= skip {
            accumulate(&mut sums, &j, &q, &r, k == n);
            let done = s + 1 - skip;
            if done.is_multiple_of(every.max(1)) || s + 1 == total {
                history.t.push(t);
                history.exponents.push(estimates(&sums, period));
            }
        }
        if options.stop_at_envelope
            && let Some(reason) = envelope.violation(t, &x)
        {
            lost = Some(LostControl { t, reason });
            break;
        }
        if s.is_multiple_of((total / 100).max(1)) {
            progress(s as f64 / total as f64)?;
        }
    }
    Ok(spectrum(map, sums, history, lost, k))
}

/// `Y = J Q`, factored `Y = Q R` with `R_ii > 0`: `q` becomes the new `Q`; returns `R`.
fn reorthonormalise(j: &DMatrix<f64>, q: &mut DMatrix<f64>) -> Result<DMatrix<f64>> {
    let y = j * &*q;
    let qr = y.qr();
    let (mut qn, mut r) = (qr.q(), qr.r());
    for i in 0..r.nrows() {
        if r[(i, i)] < 0.0 {
            r.row_mut(i).neg_mut();
            qn.column_mut(i).neg_mut();
        }
        if !(r[(i, i)] > 0.0 && r[(i, i)].is_finite()) {
            return Err(Error::diverged(format!(
                "tangent vector {} of the period-map product collapsed or is not finite",
                i + 1
            )));
        }
    }
    *q = qn;
    Ok(r)
}

/// Adds one period's `log R_ii`, `log|det J|` (all exponents only) and `Q²` to the sums.
fn accumulate(s: &mut Sums, j: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, full: bool) {
    for (i, l) in s.log_r.iter_mut().enumerate() {
        *l += r[(i, i)].ln();
    }
    if full {
        s.log_det += j.clone().lu().determinant().abs().ln();
    }
    s.q2 += q.component_mul(q);
    s.periods += 1;
}

/// The current exponent estimates, in the order of the QR columns.
fn estimates(s: &Sums, period: f64) -> Vec<f64> {
    let time = s.periods as f64 * period;
    s.log_r.iter().map(|l| l / time).collect()
}

/// The spectrum of the sums: exponents in descending order with their Gram–Schmidt
/// attribution, and the average of log|det| / T_s where all exponents were computed.
fn spectrum(
    map: &PeriodMap,
    sums: Sums,
    mut history: History,
    lost: Option<LostControl>,
    k: usize,
) -> Spectrum {
    let period = map.period();
    let names = map.state_names();
    let raw = estimates(&sums, period);
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| raw[b].total_cmp(&raw[a]));
    let exponents: Vec<f64> = order.iter().map(|&i| raw[i]).collect();
    for row in &mut history.exponents {
        *row = order.iter().map(|&i| row[i]).collect();
    }
    let attribution = order
        .iter()
        .map(|&i| {
            let col = sums.q2.column(i);
            let total: f64 = col.sum();
            let mut weights: Vec<StateWeight> = names
                .iter()
                .zip(col.iter())
                .map(|(s, w)| StateWeight {
                    state: s.clone(),
                    weight: w / total,
                })
                .collect();
            weights.sort_by(|a, b| b.weight.total_cmp(&a.weight));
            Attribution {
                exponent: raw[i],
                dominant: weights[0].state.clone(),
                weights,
            }
        })
        .collect();
    let time = sums.periods as f64 * period;
    let calls = sums.periods * map.substeps();
    Spectrum {
        sum: exponents.iter().sum(),
        trace_average: (k == map.dim()).then(|| sums.log_det / time),
        kaplan_yorke_dimension: kaplan_yorke_dimension(&exponents),
        exponents,
        history,
        attribution,
        attribution_method: AttributionMethod::GramSchmidt,
        state_names: names,
        averaging_time: time,
        qr_steps: sums.periods,
        steps_accepted: calls,
        steps_rejected: 0,
        rhs_evals: 4 * calls * map.dim().div_ceil(crate::lyapunov::CHUNK),
        jacobian_evals: sums.periods,
        lost_control: lost,
    }
}
