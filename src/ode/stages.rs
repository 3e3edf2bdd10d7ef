//! One Dormand–Prince 5(4) step (and the shared right-hand-side evaluation): the stage vectors (allocated once) and their evaluation
//! in the order and arithmetic of Hairer's `dopri5` (Hairer I, Sec. II.5, Table 5.2).

use super::controller::scaled_norm;
use super::dense::Dense;
use super::error::OdeError;
use super::method::Method;
use super::rhs::Rhs;
use super::stats::Stats;
use super::tableau::*;

/// Evaluates `dy = f(t, y)`, counting the call and turning an `Err` or a non-finite value
/// into an [`OdeError`]; `(t_step, y_step)` is the last good point, reported on failure.
pub(crate) fn eval_rhs(
    rhs: &mut impl Rhs,
    stats: &mut Stats,
    t: f64,
    y: &[f64],
    dy: &mut [f64],
    t_step: f64,
    y_step: &[f64],
) -> Result<(), OdeError> {
    stats.rhs_evals += 1;
    rhs.eval(t, y, dy)
        .map_err(|message| OdeError::Rhs { t, message })?;
    // A non-short-circuiting fold (branch-free, vectorisable) rather than `all`.
    if !dy.iter().fold(false, |bad, v| bad | !v.is_finite()) {
        Ok(())
    } else {
        Err(OdeError::NonFinite {
            t: t_step,
            y: y_step.to_vec(),
        })
    }
}

/// The DOPRI5 method: stage derivatives `k1..k7` (`k1 = f(t, y)` on entry,
/// `k7 = f(t + h, y1)` after a step), the fifth-order solution `y1`, and the stage-6
/// argument `ysti`.
#[derive(Debug, Clone)]
pub struct Dopri5Stages {
    k: [Vec<f64>; 7],
    y1: Vec<f64>,
    ysti: Vec<f64>,
}

impl Method for Dopri5Stages {
    const HINIT_ORDER: f64 = 5.0;
    const DENSE_TERMS: usize = 5;

    fn controller_exponent(beta: f64) -> f64 {
        0.2 - 0.75 * beta
    }

    fn new(dim: usize) -> Self {
        Dopri5Stages {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            y1: vec![0.0; dim],
            ysti: vec![0.0; dim],
        }
    }

    fn first_and_scratch(&mut self) -> (&mut [f64], &mut [f64]) {
        let [k1, k2, ..] = &mut self.k;
        (k1, k2)
    }

    /// Computes stages 2–7 of a step of size `h` from `(t, y)` (with `k1 = f(t, y)` already
    /// in place) and the new solution `y1` at `t_new` (`t + h`, or exactly `t_end` on the
    /// last step).
    fn attempt(
        &mut self,
        rhs: &mut impl Rhs,
        stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
    ) -> Result<(), OdeError> {
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let (y1, ysti) = (&mut self.y1, &mut self.ysti);
        let n = y.len();
        for i in 0..n {
            y1[i] = y[i] + h * A21 * k1[i];
        }
        eval_rhs(rhs, stats, t + C2 * h, y1, k2, t, y)?;
        for i in 0..n {
            y1[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
        }
        eval_rhs(rhs, stats, t + C3 * h, y1, k3, t, y)?;
        for i in 0..n {
            y1[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
        }
        eval_rhs(rhs, stats, t + C4 * h, y1, k4, t, y)?;
        for i in 0..n {
            y1[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
        }
        eval_rhs(rhs, stats, t + C5 * h, y1, k5, t, y)?;
        for i in 0..n {
            ysti[i] =
                y[i] + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
        }
        eval_rhs(rhs, stats, t_new, ysti, k6, t, y)?;
        for i in 0..n {
            y1[i] =
                y[i] + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
        }
        if !y1.iter().all(|v| v.is_finite()) {
            return Err(OdeError::NonFinite { t, y: y.to_vec() });
        }
        eval_rhs(rhs, stats, t_new, y1, k7, t, y)
    }

    /// Scaled error `||h (e1 k1 + e3 k3 + ... + e7 k7)||` of the last attempt (Hairer I,
    /// eq. (4.11)), with scales from `y` (step start) and `y1`.
    fn error_norm(&self, h: f64, y: &[f64], rtol: &[f64], atol: &[f64]) -> f64 {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let e = (0..y.len()).map(|i| {
            (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]) * h
        });
        scaled_norm(e, y, &self.y1, rtol, atol)
    }

    fn y1(&self) -> &[f64] {
        &self.y1
    }

    /// `k7 = f(t_new, y1)` is already there; the `contd5` interpolant (Hairer I, eq. (6.12))
    /// adds `r5 = h Σ d_i k_i` to the Hermite part, always (it is free).
    fn complete(
        &mut self,
        _rhs: &mut impl Rhs,
        _stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        _t_new: f64,
        dense: &mut Dense,
        _full: bool,
    ) -> Result<(), OdeError> {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        dense.hermite(t, h, y, &self.y1, k1, k7);
        if let [r5] = dense.higher_mut(5) {
            for i in 0..y.len() {
                r5[i] = h
                    * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
        }
        Ok(())
    }

    /// FSAL: the last stage of an accepted step becomes the first of the next.
    fn advance(&mut self) {
        self.k.swap(0, 6);
    }
}
