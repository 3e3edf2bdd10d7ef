//! Hairer's step-size control for DOPRI5 and DOP853 (Hairer I, Sec. II.4, eqs.
//! (4.11)–(4.13), and the PI / "Lund" stabilisation of Sec. IV.2 used by `dopri5` and
//! `dop853`), and the initial step-size guess `hinit` (Sec. II.4, "Starting step size").
//! The two codes differ only in the exponent of the controller (`expo1`) and the order in
//! `hinit`, which the method supplies.

use super::options::Options;

/// Unit round-off used by the step-size underflow test (`dopri5` `UROUND`).
pub(crate) const UROUND: f64 = 2.3e-16;

/// An error scale, with 0 (both tolerances zero at a zero state) replaced by the smallest
/// positive normal number so that quotients stay defined.
fn scale(sk: f64) -> f64 {
    if sk == 0.0 { f64::MIN_POSITIVE } else { sk }
}

/// The error scale `sk_i = atol_i + rtol_i max(|y0_i|, |y1_i|)` of component `i` (Hairer I,
/// eq. (4.11)), never 0.
#[inline]
pub(crate) fn error_scale(i: usize, y0: &[f64], y1: &[f64], rtol: &[f64], atol: &[f64]) -> f64 {
    scale(atol[i] + rtol[i] * y0[i].abs().max(y1[i].abs()))
}

/// Components per block of [`scaled_norm`]: the squares of a block are computed
/// independently of each other (vectorisable), then added to the sum in component order.
const NORM_BLOCK: usize = 4;

/// Scaled RMS norm `sqrt(mean((v_i / sk_i)^2))`, `sk_i = atol_i + rtol_i max(|y0_i|, |y1_i|)`
/// (Hairer I, eq. (4.11)), summed in component order. A zero scale (both tolerances zero
/// and both states zero) is replaced by the smallest positive normal number, so the norm
/// stays defined.
pub(crate) fn scaled_norm(v: &[f64], y0: &[f64], y1: &[f64], rtol: &[f64], atol: &[f64]) -> f64 {
    let n = v.len();
    // Cut to length `n` up front, so the loops index without bounds checks.
    let (y0, y1, rtol, atol) = (&y0[..n], &y1[..n], &rtol[..n], &atol[..n]);
    let square = |i: usize| {
        let q = v[i] / error_scale(i, y0, y1, rtol, atol);
        q * q
    };
    let mut sum = 0.0;
    let mut i = 0;
    while i + NORM_BLOCK <= n {
        let squares: [f64; NORM_BLOCK] = std::array::from_fn(|j| square(i + j));
        sum = squares.iter().fold(sum, |s, q2| s + q2);
        i += NORM_BLOCK;
    }
    for i in i..n {
        sum += square(i);
    }
    (sum / n as f64).sqrt()
}

/// `ln 1e-4`: the error of an accepted step enters the next step's control as at least
/// 1e-4 (`dopri5`'s `facold`).
const LN_ERR_OLD_MIN: f64 = -9.210_340_371_976_182;

/// The PI step-size controller of `dopri5` / `dop853`: with `err` the scaled error of a step
/// of size `h`, `fac = err^expo1 / err_old^beta / safety` (`expo1 = 1/5 - 0.75 beta` in
/// `dopri5`, `1/8 - 0.2 beta` in `dop853`), clipped to
/// `[1/fac_max, 1/fac_min]`, and `h_new = h / fac`; after a rejection the rejected step is
/// retried with `h / min(1/fac_min, err^expo1 / safety)` and the step following
/// it may not grow.
#[derive(Debug, Clone)]
pub(crate) struct Controller {
    expo1: f64,
    beta: f64,
    safety: f64,
    /// 1 / fac_min
    facc1: f64,
    /// 1 / fac_max
    facc2: f64,
    /// Logarithm of the error of the last accepted step (at least `ln 1e-4`).
    ln_err_old: f64,
    /// Whether the last attempt was rejected.
    rejected: bool,
}

impl Controller {
    /// A fresh controller (`err_old = 1e-4`, as `dopri5`) with the error exponent `expo1`.
    pub(crate) fn new(o: &Options, expo1: f64) -> Self {
        Controller {
            expo1,
            beta: o.beta,
            safety: o.safety,
            facc1: 1.0 / o.fac_min,
            facc2: 1.0 / o.fac_max,
            ln_err_old: LN_ERR_OLD_MIN,
            rejected: false,
        }
    }

    /// Step size proposed after accepting a step of size `h` with error `err <= 1` (not yet
    /// limited by `h_max` or the no-growth-after-rejection rule; see [`Controller::limit`]).
    /// The powers are taken as `exp(expo1 ln err − beta ln err_old)`: one logarithm and one
    /// exponential per step instead of two `powf` (a zero error gives `ln = −∞`, `fac = 0`,
    /// the maximal growth, as `0^expo1` does).
    pub(crate) fn accept(&mut self, err: f64, h: f64) -> f64 {
        let ln_err = err.ln();
        let fac = (self.expo1 * ln_err - self.beta * self.ln_err_old).exp();
        let fac = self.facc2.max(self.facc1.min(fac / self.safety));
        self.ln_err_old = ln_err.max(LN_ERR_OLD_MIN);
        h / fac
    }

    /// Applies `|h_new| <= h_max` and, right after a rejection, `|h_new| <= |h|`.
    pub(crate) fn limit(&mut self, h_new: f64, h: f64, h_max: f64) -> f64 {
        let sign = h_new.signum();
        let mut mag = h_new.abs().min(h_max);
        if self.rejected {
            mag = mag.min(h.abs());
        }
        self.rejected = false;
        sign * mag
    }

    /// Step size for retrying a rejected step of size `h` with error `err > 1`.
    pub(crate) fn reject(&mut self, err: f64, h: f64) -> f64 {
        let fac11 = (self.expo1 * err.ln()).exp();
        self.rejected = true;
        h / self.facc1.min(fac11 / self.safety)
    }
}

/// Inputs of the initial step-size guess.
pub(crate) struct HinitInput<'a> {
    pub y0: &'a [f64],
    pub f0: &'a [f64],
    pub rtol: &'a [f64],
    pub atol: &'a [f64],
    pub h_max: f64,
    pub direction: f64,
}

/// First half of `hinit`: the explicit-Euler trial step `h = 0.01 ||y0|| / ||f0||`
/// (1e-6 when either norm is negligible), limited by `h_max`, signed.
/// Norms here are the plain (not mean) weighted 2-norms with `sk_i = atol_i + rtol_i |y0_i|`,
/// exactly as in `dopri5`.
pub(crate) fn hinit_trial(inp: &HinitInput) -> (f64, f64) {
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..inp.y0.len() {
        let sk = scale(inp.atol[i] + inp.rtol[i] * inp.y0[i].abs());
        dnf += (inp.f0[i] / sk).powi(2);
        dny += (inp.y0[i] / sk).powi(2);
    }
    let h = if dnf <= 1e-10 || dny <= 1e-10 {
        1.0e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    let h = if h.is_finite() && h > 0.0 { h } else { 1.0e-6 };
    (h.min(inp.h_max) * inp.direction, dnf)
}

/// Second half of `hinit`: from `f1 = f(t0 + h, y0 + h f0)` estimate the second derivative
/// and choose `h` with `h^order max(||f0||, ||y''||) = 0.01` (`order` 5 in `dopri5`, 8 in
/// `dop853`), then `min(100 |h|, that, h_max)`.
pub(crate) fn hinit_final(inp: &HinitInput, h: f64, dnf: f64, f1: &[f64], order: f64) -> f64 {
    let mut der2 = 0.0;
    for (i, f1i) in f1.iter().enumerate() {
        let sk = scale(inp.atol[i] + inp.rtol[i] * inp.y0[i].abs());
        der2 += ((f1i - inp.f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        1.0e-6_f64.max(h.abs() * 1e-3)
    } else {
        (0.01 / der12).powf(1.0 / order)
    };
    let h = (100.0 * h.abs()).min(h1).min(inp.h_max);
    // Degenerate scales (a zero tolerance at a zero component) can make the guess 0 or
    // non-finite; fall back to dopri5's default of 1e-6 then.
    let h = if h.is_finite() && h > 0.0 {
        h
    } else {
        1.0e-6_f64.min(inp.h_max)
    };
    h * inp.direction
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_bounds_and_rejection_rule() {
        let mut c = Controller::new(&Options::default(), 0.2 - 0.04 * 0.75);
        // Zero error: maximal growth fac_max.
        let h = c.accept(0.0, 1.0);
        assert!((h - 10.0).abs() < 1e-12);
        // Huge error: maximal shrink fac_min.
        assert!((c.reject(1e10, 1.0) - 0.2).abs() < 1e-12);
        // After a rejection the next accepted step may not grow.
        let h_new = c.accept(1e-3, 0.2);
        assert!(h_new > 0.2);
        assert_eq!(c.limit(h_new, 0.2, 100.0), 0.2);
        // ... but the one after may.
        assert_eq!(c.limit(h_new, 0.2, 100.0), h_new);
        assert_eq!(c.limit(-50.0, 0.2, 3.0), -3.0);
    }

    #[test]
    fn norm_is_rms_of_scaled_values() {
        let n = scaled_norm(
            &[3.0, 4.0],
            &[0.0, 10.0],
            &[0.0, -20.0],
            &[0.1, 0.1],
            &[1.0, 0.0],
        );
        // sk = [1, 2] -> sqrt((9 + 4) / 2)
        assert!((n - (6.5f64).sqrt()).abs() < 1e-15);
        // A zero scale with a zero value contributes nothing (no 0/0).
        let n = scaled_norm(&[0.0], &[0.0], &[0.0], &[1e-6], &[0.0]);
        assert_eq!(n, 0.0);
    }
}
