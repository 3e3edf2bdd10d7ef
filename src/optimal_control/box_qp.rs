//! The box-constrained quadratic program of a Box-DDP backward pass,
//! `min ½ δuᵀ H δu + qᵀ δu  s.t.  lb ≤ δu ≤ ub`, by projected Newton (Tassa, Mansard and
//! Todorov, "Control-Limited Differential Dynamic Programming", ICRA 2014, Algorithm 3).
//!
//! Each iteration splits the variables into clamped (at a bound with the gradient pointing
//! out) and free ones, takes the Newton step on the free ones (a Cholesky factor of
//! `H_ff`) and an Armijo line search along its projection onto the box. The factor of the
//! final free block is kept: the feedback gains are `K_f = −H_ff⁻¹ Q_ux,f`, zero on the
//! clamped rows. All buffers are allocated at construction.

use super::dense::axpy;
use nalgebra::DMatrixView;

/// Why the box-QP could not be solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotPositiveDefinite;

/// A projected-Newton box-QP solver of fixed dimension.
#[derive(Debug, Clone)]
pub struct BoxQp {
    n: usize,
    /// Largest number of Newton iterations.
    pub max_iterations: usize,
    /// Converged when the free gradient's largest component is `≤ tolerance · (1 + ‖q‖∞)`.
    pub tolerance: f64,
    /// Armijo fraction of the line search.
    pub armijo: f64,
    x: Vec<f64>,
    xnew: Vec<f64>,
    g: Vec<f64>,
    dx: Vec<f64>,
    hx: Vec<f64>,
    free: Vec<usize>,
    is_free: Vec<bool>,
    /// Lower Cholesky factor of the free block, row-major with row stride `n`.
    chol: Vec<f64>,
    iterations: usize,
}

impl BoxQp {
    /// A solver for `n` variables.
    pub fn new(n: usize) -> Self {
        BoxQp {
            n,
            max_iterations: 100,
            tolerance: 1e-11,
            armijo: 0.1,
            x: vec![0.0; n],
            xnew: vec![0.0; n],
            g: vec![0.0; n],
            dx: vec![0.0; n],
            hx: vec![0.0; n],
            free: Vec::with_capacity(n),
            is_free: vec![true; n],
            chol: vec![0.0; n * n],
            iterations: 0,
        }
    }

    /// The solution of the last solve.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// Indices of the free variables at the solution (increasing).
    pub fn free(&self) -> &[usize] {
        &self.free
    }
    /// Whether variable `i` is free at the solution.
    pub fn is_free(&self, i: usize) -> bool {
        self.is_free[i]
    }
    /// Newton iterations of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// `(H + reg I) v` into `out`.
    fn hess_mul(h: &DMatrixView<'_, f64>, reg: f64, v: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let mut s = reg * v[i];
            for (j, &vj) in v.iter().enumerate() {
                s += h[(i, j)] * vj;
            }
            *o = s;
        }
    }

    fn value(&mut self, h: &DMatrixView<'_, f64>, reg: f64, q: &[f64], which_new: bool) -> f64 {
        let v = if which_new { &self.xnew } else { &self.x };
        Self::hess_mul(h, reg, v, &mut self.hx);
        v.iter()
            .zip(&self.hx)
            .zip(q)
            .map(|((&vi, &hi), &qi)| vi * (0.5 * hi + qi))
            .sum()
    }

    /// Factors `(H + reg I)_ff` over the current free set.
    fn factor(&mut self, h: &DMatrixView<'_, f64>, reg: f64) -> Result<(), NotPositiveDefinite> {
        let (n, nf) = (self.n, self.free.len());
        for a in 0..nf {
            for b in 0..=a {
                let (ia, ib) = (self.free[a], self.free[b]);
                let mut s = h[(ia, ib)] + if a == b { reg } else { 0.0 };
                for c in 0..b {
                    s -= self.chol[a * n + c] * self.chol[b * n + c];
                }
                if a == b {
                    if !(s.is_finite() && s > 0.0) {
                        return Err(NotPositiveDefinite);
                    }
                    self.chol[a * n + a] = s.sqrt();
                } else {
                    self.chol[a * n + b] = s / self.chol[b * n + b];
                }
            }
        }
        Ok(())
    }

    /// Solves `H_ff y = b` in place for `b` of the free length, with the factor of the last
    /// solve.
    pub fn solve_free(&self, b: &mut [f64]) {
        let (n, nf) = (self.n, self.free.len());
        let l = &self.chol;
        for a in 0..nf {
            let s: f64 = (0..a).map(|c| l[a * n + c] * b[c]).sum();
            b[a] = (b[a] - s) / l[a * n + a];
        }
        for a in (0..nf).rev() {
            let s: f64 = (a + 1..nf).map(|c| l[c * n + a] * b[c]).sum();
            b[a] = (b[a] - s) / l[a * n + a];
        }
    }

    /// Solves `(H_ff + μ I) X = B` in place with the kept factor, for `B` stored by rows
    /// (one row of `ncols` per free variable, in [`Self::free`]'s order): the feedback
    /// gains' solve for all columns at once.
    pub fn solve_free_rows(&self, b: &mut [f64], ncols: usize) {
        let (n, nf) = (self.n, self.free.len());
        let l = &self.chol;
        for a in 0..nf {
            let (done, rest) = b.split_at_mut(a * ncols);
            let row = &mut rest[..ncols];
            for (c, prev) in done.chunks_exact(ncols).enumerate() {
                axpy(row, -l[a * n + c], prev);
            }
            row.iter_mut().for_each(|v| *v /= l[a * n + a]);
        }
        for a in (0..nf).rev() {
            let (head, later) = b.split_at_mut((a + 1) * ncols);
            let row = &mut head[a * ncols..];
            for (c, next) in (a + 1..nf).zip(later.chunks_exact(ncols)) {
                axpy(row, -l[c * n + a], next);
            }
            row.iter_mut().for_each(|v| *v /= l[a * n + a]);
        }
    }

    /// The unconstrained minimiser `x = −(H + reg I)⁻¹ q` (all variables free).
    pub fn solve_unconstrained(
        &mut self,
        h: DMatrixView<'_, f64>,
        q: &[f64],
        reg: f64,
    ) -> Result<(), NotPositiveDefinite> {
        self.free.clear();
        self.free.extend(0..self.n);
        self.is_free.fill(true);
        self.iterations = 1;
        self.factor(&h, reg)?;
        for (x, &qi) in self.x.iter_mut().zip(q) {
            *x = -qi;
        }
        let mut x = std::mem::take(&mut self.x);
        self.solve_free(&mut x);
        self.x = x;
        Ok(())
    }

    /// Solves the box-QP with Hessian `H + reg I` from the warm start `x0` (projected onto the
    /// box first). `lb ≤ ub` componentwise; infinite bounds are allowed.
    pub fn solve(
        &mut self,
        h: DMatrixView<'_, f64>,
        q: &[f64],
        reg: f64,
        lb: &[f64],
        ub: &[f64],
        x0: &[f64],
    ) -> Result<(), NotPositiveDefinite> {
        let n = self.n;
        for i in 0..n {
            self.x[i] = x0[i].min(ub[i]).max(lb[i]);
        }
        let qnorm = q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let tol = self.tolerance * (1.0 + qnorm);
        self.iterations = 0;
        loop {
            // gradient and active set at x
            Self::hess_mul(&h, reg, &self.x, &mut self.g);
            for (g, &qi) in self.g.iter_mut().zip(q) {
                *g += qi;
            }
            self.free.clear();
            let mut gnorm = 0.0f64;
            for i in 0..n {
                let (xi, gi) = (self.x[i], self.g[i]);
                let clamped = (xi <= lb[i] && gi > 0.0) || (xi >= ub[i] && gi < 0.0);
                self.is_free[i] = !clamped;
                if !clamped {
                    self.free.push(i);
                    gnorm = gnorm.max(gi.abs());
                }
            }
            self.factor(&h, reg)?;
            if gnorm <= tol || self.iterations >= self.max_iterations {
                return Ok(());
            }
            self.iterations += 1;
            // Newton step on the free variables
            let nf = self.free.len();
            for a in 0..nf {
                self.dx[a] = -self.g[self.free[a]];
            }
            let mut dxf = std::mem::take(&mut self.dx);
            self.solve_free(&mut dxf[..nf]);
            // scatter into a full-length direction (clamped components do not move)
            let mut full = std::mem::take(&mut self.hx);
            full.fill(0.0);
            for a in 0..nf {
                full[self.free[a]] = dxf[a];
            }
            dxf.copy_from_slice(&full);
            self.dx = dxf;
            self.hx = full;
            // projected Armijo line search
            let fold = self.value(&h, reg, q, false);
            let mut alpha = 1.0;
            let mut accepted = false;
            for _ in 0..30 {
                let mut decrease = 0.0;
                for i in 0..n {
                    self.xnew[i] = (self.x[i] + alpha * self.dx[i]).min(ub[i]).max(lb[i]);
                    decrease += self.g[i] * (self.x[i] - self.xnew[i]);
                }
                let fnew = self.value(&h, reg, q, true);
                if fold - fnew > self.armijo * decrease {
                    accepted = true;
                    break;
                }
                alpha *= 0.5;
            }
            if !accepted {
                return Ok(());
            }
            std::mem::swap(&mut self.x, &mut self.xnew);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;
    use nalgebra::DMatrix;

    /// On random convex QPs with random boxes the solution satisfies the KKT conditions:
    /// inside the box, free gradient zero, clamped gradient pointing out of the box.
    #[test]
    fn random_box_qps_satisfy_kkt() {
        let mut rng = Rng(0x1234_5678_9abc);
        let mut most = 0;
        let mut clamped_seen = 0;
        for n in [1, 2, 3, 4, 6, 8] {
            let mut qp = BoxQp::new(n);
            for _ in 0..50 {
                let a = DMatrix::from_fn(n, n, |_, _| rng.next());
                let h = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
                let q: Vec<f64> = (0..n).map(|_| 3.0 * rng.next()).collect();
                let lb: Vec<f64> = (0..n).map(|_| -rng.next().abs()).collect();
                let ub: Vec<f64> = (0..n)
                    .map(|i| {
                        if i % 3 == 2 {
                            f64::INFINITY
                        } else {
                            rng.next().abs()
                        }
                    })
                    .collect();
                let x0: Vec<f64> = (0..n).map(|_| rng.next()).collect();
                qp.solve(h.as_view(), &q, 0.0, &lb, &ub, &x0).unwrap();
                most = most.max(qp.iterations());
                let x = qp.x();
                let g =
                    &h * DMatrix::from_column_slice(n, 1, x) + DMatrix::from_column_slice(n, 1, &q);
                for i in 0..n {
                    assert!(x[i] >= lb[i] && x[i] <= ub[i]);
                    if qp.is_free(i) {
                        assert!(g[i].abs() < 1e-9, "free gradient {} (n = {n})", g[i]);
                    } else {
                        clamped_seen += 1;
                        assert!(x[i] == lb[i] && g[i] > 0.0 || x[i] == ub[i] && g[i] < 0.0);
                    }
                }
            }
        }
        assert!(clamped_seen > 50);
        assert!(most <= 20, "{most} iterations");
    }

    #[test]
    fn unconstrained_solution_and_free_solves() {
        let h = DMatrix::from_row_slice(2, 2, &[4.0, 1.0, 1.0, 3.0]);
        let mut qp = BoxQp::new(2);
        qp.solve_unconstrained(h.as_view(), &[1.0, 2.0], 0.0)
            .unwrap();
        let x = qp.x();
        // 4x + y = -1, x + 3y = -2  →  x = -1/11, y = -7/11
        assert!((x[0] + 1.0 / 11.0).abs() < 1e-15 && (x[1] + 7.0 / 11.0).abs() < 1e-15);
        let bad = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert_eq!(
            qp.solve_unconstrained(bad.as_view(), &[1.0, 2.0], 0.0),
            Err(NotPositiveDefinite)
        );
        assert!(
            qp.solve_unconstrained(bad.as_view(), &[1.0, 2.0], 1.5)
                .is_ok()
        );
        // several right-hand sides by rows: H X = B with B = [[1, 0, 2], [0, 1, 5]]
        qp.solve_unconstrained(h.as_view(), &[0.0, 0.0], 0.0)
            .unwrap();
        let mut rows = [1.0, 0.0, 2.0, 0.0, 1.0, 5.0];
        qp.solve_free_rows(&mut rows, 3);
        let x = DMatrix::from_row_slice(2, 3, &rows);
        let b = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 2.0, 0.0, 1.0, 5.0]);
        assert!((&h * x - b).amax() < 1e-15);
    }
}
