//! One DOP853 step: the stage vectors (allocated once), the 12 stages of the step, the
//! combined 5th/3rd-order error estimate and the three dense-output stages, in the order
//! and arithmetic of Hairer's `dop853.f` (Hairer I, Sec. II.10).

use super::tableau::*;
use crate::ode::controller::error_scale;
use crate::ode::dense::Dense;
use crate::ode::error::OdeError;
use crate::ode::method::Method;
use crate::ode::rhs::Rhs;
use crate::ode::stages::eval_rhs;
use crate::ode::stats::Stats;

/// The DOP853 method: stage derivatives `k[0..16]` (`k[0] = f(t, y)` on entry, `k[12] =
/// f(t + h, y1)` after acceptance, `k[13..16]` the dense-output stages), the increment
/// `Σ b_i k_i`, the new solution `y1` and the stage argument `ys`.
#[derive(Debug, Clone)]
pub struct Dop853Stages {
    k: [Vec<f64>; 16],
    /// `Σ b_i k_i` of the last attempt (`y1 = y + h inc`).
    inc: Vec<f64>,
    y1: Vec<f64>,
    ys: Vec<f64>,
}

/// Writes `ys = y + h Σ_j w_j k[j]` over the listed `(j, w_j)` and evaluates `out =
/// f(t_stage, ys)`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stage<const M: usize>(
    rhs: &mut impl Rhs,
    stats: &mut Stats,
    k: &mut [Vec<f64>; 16],
    ys: &mut [f64],
    out: usize,
    terms: [(usize, f64); M],
    t: f64,
    y: &[f64],
    h: f64,
    t_stage: f64,
) -> Result<(), OdeError> {
    let n = y.len();
    // Stage vectors cut to length `n` up front, so the loop indexes without bounds checks.
    let kj = terms.map(|(j, w)| (&k[j][..n], w));
    for (i, (s, &yi)) in ys.iter_mut().zip(y).enumerate() {
        let mut acc = 0.0;
        for &(kv, w) in &kj {
            acc += w * kv[i];
        }
        *s = yi + h * acc;
    }
    eval_rhs(rhs, stats, t_stage, ys, &mut k[out], t, y)
}

impl Method for Dop853Stages {
    const HINIT_ORDER: f64 = 8.0;
    const DENSE_TERMS: usize = 8;

    fn new(dim: usize) -> Self {
        Dop853Stages {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            inc: vec![0.0; dim],
            y1: vec![0.0; dim],
            ys: vec![0.0; dim],
        }
    }

    fn controller_exponent(beta: f64) -> f64 {
        1.0 / 8.0 - 0.2 * beta
    }

    fn first_and_scratch(&mut self) -> (&mut [f64], &mut [f64]) {
        let [k1, k2, ..] = &mut self.k;
        (k1, k2)
    }

    fn attempt(
        &mut self,
        rhs: &mut impl Rhs,
        stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
    ) -> Result<(), OdeError> {
        let (k, ys) = (&mut self.k, &mut self.ys[..]);
        let tc = |c: f64| t + c * h;
        stage(rhs, stats, k, ys, 1, [(0, A21)], t, y, h, tc(C2))?;
        stage(rhs, stats, k, ys, 2, [(0, A31), (1, A32)], t, y, h, tc(C3))?;
        stage(rhs, stats, k, ys, 3, [(0, A41), (2, A43)], t, y, h, tc(C4))?;
        let w5 = [(0, A51), (2, A53), (3, A54)];
        stage(rhs, stats, k, ys, 4, w5, t, y, h, tc(C5))?;
        let w6 = [(0, A61), (3, A64), (4, A65)];
        stage(rhs, stats, k, ys, 5, w6, t, y, h, tc(C6))?;
        let w7 = [(0, A71), (3, A74), (4, A75), (5, A76)];
        stage(rhs, stats, k, ys, 6, w7, t, y, h, tc(C7))?;
        let w8 = [(0, A81), (3, A84), (4, A85), (5, A86), (6, A87)];
        stage(rhs, stats, k, ys, 7, w8, t, y, h, tc(C8))?;
        let w9 = [(0, A91), (3, A94), (4, A95), (5, A96), (6, A97), (7, A98)];
        stage(rhs, stats, k, ys, 8, w9, t, y, h, tc(C9))?;
        let w10 = [
            (0, A101),
            (3, A104),
            (4, A105),
            (5, A106),
            (6, A107),
            (7, A108),
            (8, A109),
        ];
        stage(rhs, stats, k, ys, 9, w10, t, y, h, tc(C10))?;
        let w11 = [
            (0, A111),
            (3, A114),
            (4, A115),
            (5, A116),
            (6, A117),
            (7, A118),
            (8, A119),
            (9, A1110),
        ];
        stage(rhs, stats, k, ys, 10, w11, t, y, h, tc(C11))?;
        let w12 = [
            (0, A121),
            (3, A124),
            (4, A125),
            (5, A126),
            (6, A127),
            (7, A128),
            (8, A129),
            (9, A1210),
            (10, A1211),
        ];
        stage(rhs, stats, k, ys, 11, w12, t, y, h, t_new)?;
        let n = y.len();
        let [k1, _, _, _, _, k6, k7, k8, k9, k10, k11, k12, ..] =
            self.k.each_ref().map(|v| &v[..n]);
        let (inc_out, y1) = (&mut self.inc[..n], &mut self.y1[..n]);
        for i in 0..n {
            let inc = B1 * k1[i]
                + B6 * k6[i]
                + B7 * k7[i]
                + B8 * k8[i]
                + B9 * k9[i]
                + B10 * k10[i]
                + B11 * k11[i]
                + B12 * k12[i];
            inc_out[i] = inc;
            y1[i] = y[i] + h * inc;
        }
        // Non-short-circuiting (branch-free), as in `eval_rhs`.
        if !y1.iter().fold(false, |bad, v| bad | !v.is_finite()) {
            Ok(())
        } else {
            Err(OdeError::NonFinite { t, y: y.to_vec() })
        }
    }

    /// `err = |h| S5 / sqrt(n (S5 + 0.01 S3))` with `S5`, `S3` the sums of the squared
    /// scaled 5th- and 3rd-order error estimates (without the factor `h`), as `dop853`.
    fn error_norm(&self, h: f64, y: &[f64], rtol: &[f64], atol: &[f64]) -> f64 {
        let n = y.len();
        let [k1, _, _, _, _, k6, k7, k8, k9, k10, k11, k12, ..] =
            self.k.each_ref().map(|v| &v[..n]);
        let (inc, y1, rtol, atol) = (&self.inc[..n], &self.y1[..n], &rtol[..n], &atol[..n]);
        let (mut s5, mut s3) = (0.0, 0.0);
        for i in 0..n {
            let sk = error_scale(i, y, y1, rtol, atol);
            let e3 = inc[i] - BHH1 * k1[i] - BHH2 * k9[i] - BHH3 * k12[i];
            let e5 = ER1 * k1[i]
                + ER6 * k6[i]
                + ER7 * k7[i]
                + ER8 * k8[i]
                + ER9 * k9[i]
                + ER10 * k10[i]
                + ER11 * k11[i]
                + ER12 * k12[i];
            s3 += (e3 / sk) * (e3 / sk);
            s5 += (e5 / sk) * (e5 / sk);
        }
        let mut deno = s5 + 0.01 * s3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * s5 * (1.0 / (y.len() as f64 * deno)).sqrt()
    }

    fn y1(&self) -> &[f64] {
        &self.y1
    }

    /// Evaluates `k13 = f(t_new, y1)`; with `full`, the stages 14–16 and the `contd8`
    /// coefficients `r5..r8 = h Σ d_ji k_i`, otherwise only the Hermite part.
    fn complete(
        &mut self,
        rhs: &mut impl Rhs,
        stats: &mut Stats,
        t: f64,
        y: &[f64],
        h: f64,
        t_new: f64,
        dense: &mut Dense,
        full: bool,
    ) -> Result<(), OdeError> {
        eval_rhs(rhs, stats, t_new, &self.y1, &mut self.k[12], t, y)?;
        dense.hermite(t, h, y, &self.y1, &self.k[0], &self.k[12]);
        if !full {
            return Ok(());
        }
        let (k, ys) = (&mut self.k, &mut self.ys[..]);
        let tc = |c: f64| t + c * h;
        let w14 = [
            (0, A141),
            (6, A147),
            (7, A148),
            (8, A149),
            (9, A1410),
            (10, A1411),
            (11, A1412),
            (12, A1413),
        ];
        stage(rhs, stats, k, ys, 13, w14, t, y, h, tc(C14))?;
        let w15 = [
            (0, A151),
            (5, A156),
            (6, A157),
            (7, A158),
            (10, A1511),
            (11, A1512),
            (12, A1513),
            (13, A1514),
        ];
        stage(rhs, stats, k, ys, 14, w15, t, y, h, tc(C15))?;
        let w16 = [
            (0, A161),
            (5, A166),
            (6, A167),
            (7, A168),
            (8, A169),
            (12, A1613),
            (13, A1614),
            (14, A1615),
        ];
        stage(rhs, stats, k, ys, 15, w16, t, y, h, tc(C16))?;
        // The weights D_j run over stages 1, 6, 7, ..., 16.
        let stage_of = |m: usize| if m == 0 { 0 } else { m + 4 };
        let n = y.len();
        for (r, d) in dense
            .higher_mut(8)
            .chunks_exact_mut(n.max(1))
            .zip([&D4, &D5, &D6, &D7])
        {
            for (i, ri) in r.iter_mut().enumerate() {
                let mut acc = 0.0;
                for (m, dm) in d.iter().enumerate() {
                    acc += dm * self.k[stage_of(m)][i];
                }
                *ri = h * acc;
            }
        }
        Ok(())
    }

    fn advance(&mut self) {
        self.k.swap(0, 12);
    }
}
