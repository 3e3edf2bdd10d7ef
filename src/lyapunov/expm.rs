//! Dense square-matrix kernels of the Magnus tangent scheme ([`magnus`](super::magnus)):
//! the product of two `n × n` matrices and the matrix exponential, on row-major slices with
//! preallocated scratch, so the scheme's inner loop allocates nothing.
//!
//! **Exponential.** Scaling and squaring (Moler & Van Loan, "Nineteen dubious ways…",
//! method 3): `exp(B) = exp(B / 2^s)^(2^s)` with `s` the smallest integer such that
//! `‖B / 2^s‖₁ ≤ 1/8`, and `exp` of the scaled matrix by its Taylor polynomial of degree
//! [`TAYLOR_DEGREE`] = 9 in Horner form (8 products). The truncation error of the scaled
//! exponential is below `(1/8)^10 / 10! ≈ 2.6e-16` relative, so the result is accurate to
//! a few units of round-off times the `2^s` amplification of the squarings; the tests
//! compare it with nalgebra's Padé-based exponential.

/// Degree of the Taylor polynomial applied to the scaled matrix.
pub(super) const TAYLOR_DEGREE: usize = 9;

/// Largest 1-norm of the scaled matrix (`‖B / 2^s‖₁ ≤ SCALED_NORM`).
const SCALED_NORM: f64 = 0.125;

/// `c = a · b` for row-major `n × n` matrices (`c` must not alias `a` or `b`). The inner
/// loop runs along contiguous rows of `b` and `c`, so it vectorises.
#[inline]
pub(super) fn mat_mul(n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    for (c_row, a_row) in c.chunks_exact_mut(n).zip(a.chunks_exact(n)).take(n) {
        c_row.fill(0.0);
        for (&a_il, b_row) in a_row.iter().zip(b.chunks_exact(n)) {
            for (c_ij, b_lj) in c_row.iter_mut().zip(b_row) {
                *c_ij += a_il * b_lj;
            }
        }
    }
}

/// `out = A Y` for `A` stored **column-major** (`a[l*n + i] = A[i, l]`; equivalently the
/// row-major `Aᵀ`) and the column-major `n × k` matrix `y`; `out` column-major, not
/// aliasing `y`. Each output column is a sum of contiguous columns of `A` (axpy form),
/// which vectorises along the columns.
#[inline]
pub(super) fn col_major_times_columns(n: usize, k: usize, a: &[f64], y: &[f64], out: &mut [f64]) {
    for (y_col, out_col) in y.chunks_exact(n).zip(out.chunks_exact_mut(n)).take(k) {
        out_col.fill(0.0);
        for (&y_l, a_col) in y_col.iter().zip(a.chunks_exact(n)) {
            for (o, a_il) in out_col.iter_mut().zip(a_col) {
                *o += a_il * y_l;
            }
        }
    }
}

/// 1-norm (largest absolute column sum) of the row-major `n × n` matrix `a`.
fn norm1(n: usize, a: &[f64], col_sums: &mut [f64]) -> f64 {
    col_sums.fill(0.0);
    for row in a.chunks_exact(n) {
        for (s, v) in col_sums.iter_mut().zip(row) {
            *s += v.abs();
        }
    }
    col_sums.iter().fold(0.0, |m, &s| m.max(s))
}

/// Scratch space for [`MatrixExponential::compute`] on `n × n` matrices.
#[derive(Debug, Clone)]
pub(super) struct MatrixExponential {
    n: usize,
    scaled: Vec<f64>,
    tmp: Vec<f64>,
    col_sums: Vec<f64>,
}

impl MatrixExponential {
    /// Scratch for `n × n` matrices.
    pub fn new(n: usize) -> Self {
        MatrixExponential {
            n,
            scaled: vec![0.0; n * n],
            tmp: vec![0.0; n * n],
            col_sums: vec![0.0; n],
        }
    }

    /// Writes `exp(b)` into `out` (row-major `n × n`; `out` must not alias `b`). A
    /// non-finite `b` gives a non-finite `out` (the caller checks).
    pub fn compute(&mut self, b: &[f64], out: &mut [f64]) {
        let n = self.n;
        let norm = norm1(n, b, &mut self.col_sums);
        let squarings = if norm > SCALED_NORM {
            // Finite for finite b; a non-finite norm makes everything non-finite below.
            ((norm / SCALED_NORM).log2().ceil() as i32).clamp(0, 1000)
        } else {
            0
        };
        let scale = 0.5f64.powi(squarings);
        for (s, v) in self.scaled.iter_mut().zip(b) {
            *s = v * scale;
        }
        // Horner: T_m = I + B/m, T_j = I + (B T_{j+1}) / j, exp ≈ T_1.
        let d = TAYLOR_DEGREE;
        for (i, (o, s)) in out.iter_mut().zip(&self.scaled).enumerate() {
            *o = s / d as f64 + if i % (n + 1) == 0 { 1.0 } else { 0.0 };
        }
        for j in (1..d).rev() {
            mat_mul(n, &self.scaled, out, &mut self.tmp);
            let inv = 1.0 / j as f64;
            for (i, (o, t)) in out.iter_mut().zip(&self.tmp).enumerate() {
                *o = t * inv + if i % (n + 1) == 0 { 1.0 } else { 0.0 };
            }
        }
        for _ in 0..squarings {
            self.tmp.copy_from_slice(out);
            mat_mul(n, &self.tmp, &self.tmp, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn check_against_nalgebra(n: usize, b: &[f64], tol: f64) {
        let mut out = vec![0.0; n * n];
        MatrixExponential::new(n).compute(b, &mut out);
        let reference = DMatrix::from_row_slice(n, n, b).exp();
        let scale = reference.amax().max(1.0);
        for i in 0..n {
            for j in 0..n {
                let e = (out[i * n + j] - reference[(i, j)]).abs() / scale;
                assert!(
                    e < tol,
                    "entry ({i},{j}): {} vs {}",
                    out[i * n + j],
                    reference[(i, j)]
                );
            }
        }
    }

    #[test]
    fn rotation_generator_gives_rotation() {
        // exp([[0, -w], [w, 0]] t) is the rotation by w t.
        let a = 2.5;
        let mut out = [0.0; 4];
        MatrixExponential::new(2).compute(&[0.0, -a, a, 0.0], &mut out);
        let expected = [a.cos(), -a.sin(), a.sin(), a.cos()];
        for (o, e) in out.iter().zip(expected) {
            assert!((o - e).abs() < 1e-14, "{out:?}");
        }
    }

    #[test]
    fn diagonal_and_nilpotent() {
        let mut out = [0.0; 9];
        MatrixExponential::new(3)
            .compute(&[-50.0, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0, 1e-9], &mut out);
        assert!((out[0] / (-50f64).exp() - 1.0).abs() < 1e-12);
        // Nine squarings (‖B‖₁ = 50) cost a few ulps of relative accuracy.
        assert!((out[4] / 0.3f64.exp() - 1.0).abs() < 1e-13);
        assert!((out[8] / (1e-9f64).exp() - 1.0).abs() < 1e-13);
        // exp of a nilpotent Jordan block: I + N + N²/2.
        MatrixExponential::new(3).compute(&[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], &mut out);
        assert_eq!(out, [1.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn agrees_with_nalgebra_on_random_matrices() {
        let mut seed = 0x1234_5678_9abc_def0u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for (n, size) in [(1, 0.1), (4, 1.0), (7, 3.0), (23, 0.5), (23, 4.0)] {
            let b: Vec<f64> = (0..n * n).map(|_| size * next()).collect();
            check_against_nalgebra(n, &b, 1e-12);
        }
    }

    #[test]
    fn column_major_product_matches_nalgebra() {
        let (n, k) = (6, 4);
        let a: Vec<f64> = (0..n * n).map(|i| (i as f64 * 0.29).sin()).collect();
        let y: Vec<f64> = (0..n * k).map(|i| (i as f64 * 0.13).cos()).collect();
        let mut out = vec![0.0; n * k];
        col_major_times_columns(n, k, &a, &y, &mut out);
        let r = DMatrix::from_column_slice(n, n, &a) * DMatrix::from_column_slice(n, k, &y);
        for (o, w) in out.iter().zip(r.as_slice()) {
            assert!((o - w).abs() < 1e-14);
        }
    }

    #[test]
    fn product_matches_nalgebra() {
        let n = 5;
        let a: Vec<f64> = (0..n * n).map(|i| (i as f64 * 0.37).sin()).collect();
        let b: Vec<f64> = (0..n * n).map(|i| (i as f64 * 0.11).cos()).collect();
        let mut c = vec![0.0; n * n];
        mat_mul(n, &a, &b, &mut c);
        let r = DMatrix::from_row_slice(n, n, &a) * DMatrix::from_row_slice(n, n, &b);
        for i in 0..n {
            for j in 0..n {
                assert!((c[i * n + j] - r[(i, j)]).abs() < 1e-14);
            }
        }
    }
}
