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
    if all_finite(dy) {
        Ok(())
    } else {
        Err(OdeError::NonFinite {
            t: t_step,
            y: y_step.to_vec(),
        })
    }
}

/// Whether every component is finite; non-short-circuiting (branch-free, vectorisable)
/// rather than `all`.
#[inline]
pub(crate) fn all_finite(v: &[f64]) -> bool {
    !v.iter().fold(false, |bad, x| bad | !x.is_finite())
}

/// `Σ_j w_j k_j[i]` over the listed `(w_j, k_j)`, summed left to right (`w_1 k_1 + w_2 k_2
/// + ...`, the grouping of `dopri5`).
#[inline(always)]
fn weighted_sum<const M: usize>(i: usize, terms: &[(f64, &[f64]); M]) -> f64 {
    let (w1, k1) = terms[0];
    let mut acc = w1 * k1[i];
    for &(w, k) in &terms[1..] {
        acc += w * k[i];
    }
    acc
}

/// The stage vectors of `terms` cut to length `n` up front, so that loops over `0..n`
/// index them without bounds checks.
#[inline(always)]
fn cut<const M: usize>(n: usize, mut terms: [(f64, &[f64]); M]) -> [(f64, &[f64]); M] {
    // (A loop in place rather than `array::map`, which is not always inlined.)
    for term in &mut terms {
        term.1 = &term.1[..n];
    }
    terms
}

/// `out = h Σ_j w_j k_j` (the error estimate, a dense-output coefficient).
#[inline(always)]
fn scaled_sum<const M: usize>(out: &mut [f64], h: f64, terms: [(f64, &[f64]); M]) {
    let n = out.len();
    let terms = cut(n, terms);
    for (i, o) in out.iter_mut().enumerate() {
        *o = h * weighted_sum(i, &terms);
    }
}

/// A stage argument (or the new solution) `out = y + h Σ_j w_j k_j`.
#[inline(always)]
fn combine<const M: usize>(out: &mut [f64], y: &[f64], h: f64, terms: [(f64, &[f64]); M]) {
    let n = y.len();
    let (out, terms) = (&mut out[..n], cut(n, terms));
    for i in 0..n {
        out[i] = y[i] + h * weighted_sum(i, &terms);
    }
}

/// The DOPRI5 method: stage derivatives `k1..k7` (`k1 = f(t, y)` on entry,
/// `k7 = f(t + h, y1)` after a step), the fifth-order solution `y1`, and the stage-6
/// argument `ysti`, and the local error estimate `err = h Σ e_i k_i` of the last attempt.
#[derive(Debug, Clone)]
pub struct Dopri5Stages {
    k: [Vec<f64>; 7],
    y1: Vec<f64>,
    ysti: Vec<f64>,
    err: Vec<f64>,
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
            err: vec![0.0; dim],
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
        // Three-dimensional flows (Lorenz, Rössler): the same arithmetic on a slice of
        // constant length, so the stage loops unroll.
        match y.first_chunk::<3>() {
            Some(y3) if y.len() == 3 => self.attempt_body(rhs, stats, t, y3, h, t_new),
            _ => self.attempt_body(rhs, stats, t, y, h, t_new),
        }
    }

    /// Scaled error `||h (e1 k1 + e3 k3 + ... + e7 k7)||` of the last attempt (Hairer I,
    /// eq. (4.11)), with scales from `y` (step start) and `y1`.
    fn error_norm(&self, _h: f64, y: &[f64], rtol: &[f64], atol: &[f64]) -> f64 {
        scaled_norm(&self.err, y, &self.y1, rtol, atol)
    }

    fn y1(&self) -> &[f64] {
        &self.y1
    }

    /// `k7 = f(t_new, y1)` is already there; with `full`, the `contd5` interpolant (Hairer I,
    /// eq. (6.12)) adds `r5 = h Σ d_i k_i` to the Hermite part (no evaluation, but `6 n`
    /// multiply-adds per step, spared when the observer declines dense output).
    fn complete(
        &mut self,
        _rhs: &mut impl Rhs,
        _stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        _t_new: f64,
        dense: &mut Dense,
        full: bool,
    ) -> Result<(), OdeError> {
        // Three-dimensional flows: a slice of constant length, so the loops unroll.
        match y.first_chunk::<3>() {
            Some(y3) if y.len() == 3 => self.complete_body(t, y3, h, dense, full),
            _ => self.complete_body(t, y, h, dense, full),
        }
        Ok(())
    }

    /// FSAL: the last stage of an accepted step becomes the first of the next.
    fn advance(&mut self) {
        self.k.swap(0, 6);
    }
}

impl Dopri5Stages {
    /// The body of [`Method::complete`], inlined so that a constant length of `y`
    /// propagates into its loops.
    #[inline(always)]
    fn complete_body(&self, t: f64, y: &[f64], h: f64, dense: &mut Dense, full: bool) {
        let n = y.len();
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let (k1, k3, k4, k5, k6, k7) = (&k1[..n], &k3[..n], &k4[..n], &k5[..n], &k6[..n], &k7[..n]);
        dense.hermite(t, h, y, &self.y1[..n], k1, k7);
        if !full {
            return;
        }
        let r5 = dense.higher_mut(5);
        if r5.len() == n {
            let wd = [(D1, k1), (D3, k3), (D4, k4), (D5, k5), (D6, k6), (D7, k7)];
            scaled_sum(&mut r5[..n], h, wd);
        }
    }

    /// The body of [`Method::attempt`], inlined so that a constant length of `y` propagates
    /// into the stage loops.
    #[inline(always)]
    fn attempt_body(
        &mut self,
        rhs: &mut impl Rhs,
        stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
    ) -> Result<(), OdeError> {
        let n = y.len();
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let (y1, ysti, err) = (&mut self.y1[..n], &mut self.ysti[..n], &mut self.err[..n]);
        // `(h a21) k1`, as `dopri5` groups it (not `h (a21 k1)` as in the later stages).
        for ((y1i, &yi), &k1i) in y1.iter_mut().zip(y).zip(k1.iter()) {
            *y1i = yi + h * A21 * k1i;
        }
        eval_rhs(rhs, stats, t + C2 * h, y1, k2, t, y)?;
        combine(y1, y, h, [(A31, &k1[..]), (A32, k2)]);
        eval_rhs(rhs, stats, t + C3 * h, y1, k3, t, y)?;
        combine(y1, y, h, [(A41, &k1[..]), (A42, k2), (A43, k3)]);
        eval_rhs(rhs, stats, t + C4 * h, y1, k4, t, y)?;
        let w5 = [(A51, &k1[..]), (A52, k2), (A53, k3), (A54, k4)];
        combine(y1, y, h, w5);
        eval_rhs(rhs, stats, t + C5 * h, y1, k5, t, y)?;
        let w6 = [(A61, &k1[..]), (A62, k2), (A63, k3), (A64, k4), (A65, k5)];
        combine(ysti, y, h, w6);
        eval_rhs(rhs, stats, t_new, ysti, k6, t, y)?;
        let w7 = [(A71, &k1[..]), (A73, k3), (A74, k4), (A75, k5), (A76, k6)];
        combine(y1, y, h, w7);
        if !all_finite(y1) {
            return Err(OdeError::NonFinite { t, y: y.to_vec() });
        }
        eval_rhs(rhs, stats, t_new, y1, k7, t, y)?;
        let we = [
            (E1, &k1[..]),
            (E3, k3),
            (E4, k4),
            (E5, k5),
            (E6, k6),
            (E7, k7),
        ];
        scaled_sum(err, h, we);
        Ok(())
    }
}
