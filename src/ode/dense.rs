//! Dense output of the Dormand–Prince integrators: Hairer's continuous extensions of DOPRI5
//! (`contd5`, Hairer I, Sec. II.6, eq. (6.12) with Shampine's (1986) fifth coefficient) and
//! of DOP853 (`contd8`, Sec. II.10, "Dense output"), which share one nested form.
//!
//! For a step from `t_old` with size `h`, `θ = (t - t_old) / h` and `θ1 = 1 - θ`,
//!
//! ```text
//! u(θ) = r1 + θ (r2 + θ1 (r3 + θ (r4 + θ1 (r5 + θ (r6 + θ1 (r7 + θ r8))))))
//! r1 = y0,  r2 = y1 - y0,  r3 = h f0 - r2,  r4 = r2 - h f1 - r3,
//! ```
//!
//! with `f0 = f(t_old, y0)` and `f1 = f(t_old + h, y1)`. The first four coefficients alone
//! are the cubic Hermite interpolant of `y0, y1, f0, f1`; every further coefficient is
//! multiplied by `θ² θ1²`, so it keeps the Hermite data at both ends. DOPRI5 adds `r5`
//! (degree 4, order 4), DOP853 `r5..r8` (degree 7, order 7); both `r_j` (`j ≥ 5`) are
//! `h Σ d_ji k_i` over the stage derivatives, computed by the method's stages.

/// The coefficient vectors of the interpolant of the last accepted step.
#[derive(Debug, Clone)]
pub struct Dense {
    /// `r1..r_terms`, one after the other, `dim` entries each (storage for the largest
    /// number of terms of the method): one contiguous buffer, so that a copy is one move.
    r: Vec<f64>,
    /// Dimension of the system.
    dim: usize,
    /// Number of coefficients in use (4: Hermite, 5: `contd5`, 8: `contd8`).
    terms: usize,
    t_old: f64,
    h: f64,
}

impl Dense {
    /// Storage for a system of dimension `dim` and at most `max_terms` (≥ 4) coefficients.
    pub(crate) fn new(dim: usize, max_terms: usize) -> Self {
        Dense {
            r: vec![0.0; max_terms.max(4) * dim],
            dim,
            terms: 4,
            t_old: 0.0,
            h: 1.0,
        }
    }

    /// Sets the cubic Hermite part `r1..r4` of the step `t_old -> t_old + h`, `y0 -> y1`,
    /// with the derivatives `f0` at the start and `f1` at the end, and uses only it. (The
    /// integrators pass vectors of the interpolant's dimension; others leave it unchanged.)
    #[inline]
    pub(crate) fn hermite(
        &mut self,
        t_old: f64,
        h: f64,
        y0: &[f64],
        y1: &[f64],
        f0: &[f64],
        f1: &[f64],
    ) {
        self.t_old = t_old;
        self.h = h;
        self.terms = 4;
        // `new` allocates at least four coefficients. Everything cut to one length first,
        // so the loop runs without bounds checks (and unrolls for a constant length).
        if y0.len() != self.dim {
            return;
        }
        let n = y0.len();
        let (r1, rest) = self.r.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let r4 = &mut rest[..n];
        let (y0, y1, f0, f1) = (&y0[..n], &y1[..n], &f0[..n], &f1[..n]);
        for i in 0..n {
            let ydiff = y1[i] - y0[i];
            let bspl = h * f0[i] - ydiff;
            r1[i] = y0[i];
            r2[i] = ydiff;
            r3[i] = bspl;
            r4[i] = ydiff - h * f1[i] - bspl;
        }
    }

    /// The higher coefficients `r5..r_terms`, to be filled by the method after
    /// [`Dense::hermite`], one after the other (`dim` entries each); the interpolant then
    /// uses `terms` coefficients.
    pub(crate) fn higher_mut(&mut self, terms: usize) -> &mut [f64] {
        self.terms = terms.clamp(4, self.max_terms());
        &mut self.r[4 * self.dim..self.terms * self.dim]
    }

    /// Number of coefficients the storage holds.
    fn max_terms(&self) -> usize {
        self.r.len().checked_div(self.dim).unwrap_or(4)
    }

    /// Coefficient `r_{j+1}` (0-based `j`).
    #[inline(always)]
    fn coefficient(&self, j: usize) -> &[f64] {
        &self.r[j * self.dim..(j + 1) * self.dim]
    }

    /// Makes `self` a copy of `other` (same dimension and term storage), reusing its
    /// buffers, so that a consumer can keep past steps' interpolants without allocating.
    pub(crate) fn copy_from(&mut self, other: &Dense) {
        let used = other.terms * other.dim;
        self.r.resize(other.r.len(), 0.0);
        self.r[..used].copy_from_slice(&other.r[..used]);
        self.dim = other.dim;
        self.terms = other.terms;
        self.t_old = other.t_old;
        self.h = other.h;
    }

    /// Dimension of the system.
    pub(crate) fn dim(&self) -> usize {
        self.dim
    }

    /// Start time and (full) size of the step the interpolant belongs to.
    pub(crate) fn span(&self) -> (f64, f64) {
        (self.t_old, self.h)
    }

    /// Polynomial degree of the interpolant in use (3: Hermite, 4: `contd5`, 7: `contd8`).
    pub(crate) fn degree(&self) -> usize {
        self.terms - 1
    }

    /// The nested form at component `i`: `r_j + f_j (...)` from the innermost term out,
    /// with `f_j = θ` for even `j` (0-based) and `θ1` for odd `j`.
    #[inline]
    fn nested(&self, i: usize, th: f64, th1: f64) -> f64 {
        let n = self.dim;
        let mut acc = self.r[(self.terms - 1) * n + i];
        for j in (0..self.terms - 1).rev() {
            let f = if j % 2 == 0 { th } else { th1 };
            acc = self.r[j * n + i] + f * acc;
        }
        acc
    }

    fn thetas(&self, t: f64) -> (f64, f64) {
        let theta = (t - self.t_old) / self.h;
        (theta, 1.0 - theta)
    }

    /// Interpolated state at `t` into `out` (the first `min(out.len(), dim)` components).
    pub(crate) fn eval(&self, t: f64, out: &mut [f64]) {
        let (th, th1) = self.thetas(t);
        let len = out.len().min(self.dim);
        let out = &mut out[..len];
        // The nested form of `nested`, one coefficient vector at a time (contiguous, so the
        // loop vectorises); the same operations in the same order per component.
        out.copy_from_slice(&self.coefficient(self.terms - 1)[..len]);
        for j in (0..self.terms - 1).rev() {
            let f = if j % 2 == 0 { th } else { th1 };
            for (o, c) in out.iter_mut().zip(&self.coefficient(j)[..len]) {
                *o = c + f * *o;
            }
        }
    }

    /// [`eval`](Self::eval) for a compile-time dimension `N ≤ dim` (a small system's
    /// state): the same operations on arrays, unrolled. Leaves `out` unchanged if the
    /// dimension is smaller than `N`.
    #[inline]
    pub(crate) fn eval_fixed<const N: usize>(&self, t: f64, out: &mut [f64; N]) {
        let (th, th1) = self.thetas(t);
        let Some(&last) = self.coefficient(self.terms - 1).first_chunk::<N>() else {
            return;
        };
        let mut acc = last;
        for j in (0..self.terms - 1).rev() {
            let f = if j % 2 == 0 { th } else { th1 };
            let Some(c) = self.coefficient(j).first_chunk::<N>() else {
                return;
            };
            for (a, c) in acc.iter_mut().zip(c) {
                *a = c + f * *a;
            }
        }
        *out = acc;
    }

    /// Interpolated component `i` at `t`, or `None` if `i >= dim`.
    pub(crate) fn eval_component(&self, i: usize, t: f64) -> Option<f64> {
        let (th, th1) = self.thetas(t);
        (i < self.dim()).then(|| self.nested(i, th, th1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For y' = 1 the Hermite part is exactly linear, and zero higher terms keep it so.
    #[test]
    fn linear_solution_is_reproduced() {
        let one = [1.0];
        let mut d = Dense::new(1, 8);
        d.hermite(2.0, 0.5, &[3.0], &[3.5], &one, &one);
        for terms in [4, 5, 8] {
            d.higher_mut(terms).iter_mut().for_each(|r| *r = 0.0);
            assert_eq!(d.degree(), terms - 1);
            for j in 0..=10 {
                let t = 2.0 + 0.05 * j as f64;
                assert!((d.eval_component(0, t).unwrap() - (3.0 + (t - 2.0))).abs() < 1e-15);
            }
        }
        assert_eq!(d.eval_component(1, 2.0), None);
        let mut out = [0.0];
        d.eval(2.0, &mut out);
        assert_eq!(out[0], 3.0);
    }

    /// The nested form with all eight coefficients equals its expanded sum.
    #[test]
    fn fixed_size_evaluation_matches_the_general_one() {
        let mut d = Dense::new(3, 8);
        d.hermite(
            1.0,
            0.5,
            &[0.3, -1.0, 2.0],
            &[0.4, -0.7, 1.5],
            &[1.0, 0.2, -3.0],
            &[0.9, 0.1, -2.0],
        );
        for (j, r) in d.higher_mut(8).chunks_exact_mut(3).enumerate() {
            r.iter_mut()
                .enumerate()
                .for_each(|(i, v)| *v = 0.1 * (j + i) as f64 - 0.3);
        }
        for t in [1.0, 1.1, 1.37, 1.5] {
            let mut general = [0.0; 3];
            let mut fixed = [0.0; 3];
            d.eval(t, &mut general);
            d.eval_fixed(t, &mut fixed);
            assert_eq!(general, fixed);
        }
        // A dimension above the interpolant's leaves the output alone.
        let mut four = [7.0; 4];
        d.eval_fixed(1.2, &mut four);
        assert_eq!(four, [7.0; 4]);
    }

    #[test]
    fn nested_form_matches_expansion() {
        let mut d = Dense::new(1, 8);
        d.hermite(0.0, 1.0, &[0.0], &[0.0], &[0.0], &[0.0]);
        let c = [0.3, -1.1, 0.7, 2.0, -0.4, 0.9, 1.3, -0.6];
        d.r.iter_mut().zip(c).for_each(|(r, c)| *r = c);
        d.higher_mut(8);
        let (th, th1) = (0.37, 0.63);
        let mut sum = 0.0;
        let mut prod = 1.0;
        for (j, cj) in c.iter().enumerate() {
            sum += cj * prod;
            prod *= if j % 2 == 0 { th } else { th1 };
        }
        assert!((d.eval_component(0, 0.37).unwrap() - sum).abs() < 1e-15);
    }
}
