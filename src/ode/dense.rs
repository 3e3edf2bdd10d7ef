//! Hairer's continuous extension of DOPRI5 (the `contd5` interpolant), Hairer I,
//! Sec. II.6, eq. (6.12) with Shampine's (1986) fifth coefficient.
//!
//! For a step from `t_old` with size `h`, `theta = (t - t_old) / h` and `theta1 = 1 - theta`,
//!
//! ```text
//! u(theta) = r1 + theta (r2 + theta1 (r3 + theta (r4 + theta1 r5)))
//! r1 = y0,  r2 = y1 - y0,  r3 = h k1 - r2,  r4 = r2 - h k7 - r3,
//! r5 = h (d1 k1 + d3 k3 + d4 k4 + d5 k5 + d6 k6 + d7 k7),
//! ```
//!
//! a polynomial of degree 4 in `theta` that interpolates `y0`, `y1` and the derivatives
//! `k1 = f(t_old, y0)`, `k7 = f(t_old + h, y1)` at both ends and is of order 4 inside.

use super::tableau::{D1, D3, D4, D5, D6, D7};

/// The five coefficient vectors of the interpolant of the last accepted step.
#[derive(Debug, Clone)]
pub(crate) struct Dense {
    r: [Vec<f64>; 5],
    t_old: f64,
    h: f64,
}

impl Dense {
    /// Storage for a system of dimension `dim`.
    pub(crate) fn new(dim: usize) -> Self {
        Dense {
            r: std::array::from_fn(|_| vec![0.0; dim]),
            t_old: 0.0,
            h: 1.0,
        }
    }

    /// Builds the interpolant of the step `t_old -> t_old + h`, `y0 -> y1`, from the seven
    /// stage derivatives `k` (the seventh is `f(t_old + h, y1)`).
    pub(crate) fn build(&mut self, t_old: f64, h: f64, y0: &[f64], y1: &[f64], k: &[Vec<f64>; 7]) {
        self.t_old = t_old;
        self.h = h;
        let [k1, _, k3, k4, k5, k6, k7] = k;
        let [r1, r2, r3, r4, r5] = &mut self.r;
        for i in 0..y0.len() {
            let ydiff = y1[i] - y0[i];
            let bspl = h * k1[i] - ydiff;
            r1[i] = y0[i];
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = -h * k7[i] + ydiff - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// Dimension of the system.
    pub(crate) fn dim(&self) -> usize {
        self.r[0].len()
    }

    /// Start time and (full) size of the step the interpolant belongs to.
    pub(crate) fn span(&self) -> (f64, f64) {
        (self.t_old, self.h)
    }

    fn thetas(&self, t: f64) -> (f64, f64) {
        let theta = (t - self.t_old) / self.h;
        (theta, 1.0 - theta)
    }

    /// Interpolated state at `t` into `out` (the first `min(out.len(), dim)` components).
    pub(crate) fn eval(&self, t: f64, out: &mut [f64]) {
        let (th, th1) = self.thetas(t);
        let [r1, r2, r3, r4, r5] = &self.r;
        for (i, o) in out.iter_mut().enumerate().take(r1.len()) {
            *o = r1[i] + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i])));
        }
    }

    /// Interpolated component `i` at `t`, or `None` if `i >= dim`.
    pub(crate) fn eval_component(&self, i: usize, t: f64) -> Option<f64> {
        let (th, th1) = self.thetas(t);
        let [r1, r2, r3, r4, r5] = &self.r;
        Some(*r1.get(i)? + th * (r2[i] + th1 * (r3[i] + th * (r4[i] + th1 * r5[i]))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For y' = 1 (all stages equal) the interpolant is exactly linear.
    #[test]
    fn linear_solution_is_reproduced() {
        let k: [Vec<f64>; 7] = std::array::from_fn(|_| vec![1.0]);
        let mut d = Dense::new(1);
        d.build(2.0, 0.5, &[3.0], &[3.5], &k);
        for j in 0..=10 {
            let t = 2.0 + 0.05 * j as f64;
            assert!((d.eval_component(0, t).unwrap() - (3.0 + (t - 2.0))).abs() < 1e-15);
        }
        assert_eq!(d.eval_component(1, 2.0), None);
        let mut out = [0.0];
        d.eval(2.0, &mut out);
        assert_eq!(out[0], 3.0);
    }
}
