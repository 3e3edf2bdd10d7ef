//! Dense square-matrix kernels of the Magnus tangent scheme ([`magnus`](super::magnus)):
//! the product of two `n × n` matrices and the matrix exponential, on row-major slices with
//! preallocated scratch, so the scheme's inner loop allocates nothing.
//!
//! **Exponential.** Scaling and squaring (Moler & Van Loan, "Nineteen dubious ways…",
//! method 3): `exp(B) = exp(B / 2^s)^(2^s)` with `s` the smallest integer such that
//! `‖B / 2^s‖₁ ≤ 1/8`, and `exp` of the scaled matrix by its Taylor polynomial of degree
//! [`TAYLOR_DEGREE`] = 9, evaluated by Paterson & Stockmeyer's scheme (4 products instead
//! of Horner's 8; Higham, "Functions of Matrices", Sec. 4.2). The truncation error of the scaled
//! exponential is below `(1/8)^10 / 10! ≈ 2.6e-16` relative, so the result is accurate to
//! a few units of round-off times the `2^s` amplification of the squarings; the tests
//! compare it with nalgebra's Padé-based exponential.

/// Degree of the Taylor polynomial applied to the scaled matrix.
pub(super) const TAYLOR_DEGREE: usize = 9;

/// The Taylor coefficients `1/j!`, `j = 0..=TAYLOR_DEGREE` (the Paterson–Stockmeyer
/// evaluation below is written for degree 9).
const TAYLOR: [f64; TAYLOR_DEGREE + 1] = {
    let mut c = [1.0; TAYLOR_DEGREE + 1];
    let mut j = 1;
    while j <= TAYLOR_DEGREE {
        c[j] = c[j - 1] / j as f64;
        j += 1;
    }
    c
};

/// Largest 1-norm of the scaled matrix (`‖B / 2^s‖₁ ≤ SCALED_NORM`).
const SCALED_NORM: f64 = 0.125;

/// `c = a · b` for row-major `n × n` matrices (`c` must not alias `a` or `b`). The inner
/// loop runs along contiguous rows of `b` and `c`, so it vectorises.
/// Inlined, so that a constant `n` propagates into it.
#[inline(always)]
pub(super) fn mat_mul(n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    // Three-dimensional flows (Lorenz, Rössler): the product written out.
    if n == 3
        && let (Some(a), Some(b), Some(c)) = (
            a.first_chunk::<9>(),
            b.first_chunk::<9>(),
            c.first_chunk_mut::<9>(),
        )
    {
        *c = mul3(a, b);
        return;
    }
    mat_mul_loop(n, a, b, c)
}

/// The general product loop of [`mat_mul`].
#[inline(always)]
fn mat_mul_loop(n: usize, a: &[f64], b: &[f64], c: &mut [f64]) {
    for (c_row, a_row) in c.chunks_exact_mut(n).zip(a.chunks_exact(n)).take(n) {
        c_row.fill(0.0);
        for (&a_il, b_row) in a_row.iter().zip(b.chunks_exact(n)) {
            for (c_ij, b_lj) in c_row.iter_mut().zip(b_row) {
                *c_ij += a_il * b_lj;
            }
        }
    }
}

/// `a · b` for row-major 3 × 3 matrices, written out so that it compiles to straight-line
/// code: each entry summed in the order of the general loop (`a_i0 b_0j + a_i1 b_1j +
/// a_i2 b_2j`, the loop's leading `0 +` being exact), so both give the same bits.
#[inline(always)]
fn mul3(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    std::array::from_fn(|idx| {
        let (i, j) = (idx / 3, idx % 3);
        a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j]
    })
}

/// `out = A Y` for `A` stored **column-major** (`a[l*n + i] = A[i, l]`; equivalently the
/// row-major `Aᵀ`) and the column-major `n × k` matrix `y`; `out` column-major, not
/// aliasing `y`. Each output column is a sum of contiguous columns of `A` (axpy form),
/// which vectorises along the columns.
#[inline]
pub(super) fn col_major_times_columns(n: usize, k: usize, a: &[f64], y: &[f64], out: &mut [f64]) {
    // Three-dimensional flows (Lorenz, Rössler): the same arithmetic with constant sizes.
    if let (3, 3, Some(a), Some(y), Some(out)) = (
        n,
        k,
        a.first_chunk::<9>(),
        y.first_chunk::<9>(),
        out.first_chunk_mut::<9>(),
    ) {
        col_major_body(3, 3, a, y, out)
    } else {
        col_major_body(n, k, a, y, out)
    }
}

/// The body of [`col_major_times_columns`], inlined so that constant sizes propagate.
#[inline(always)]
fn col_major_body(n: usize, k: usize, a: &[f64], y: &[f64], out: &mut [f64]) {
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
#[inline(always)]
fn norm1(n: usize, a: &[f64], col_sums: &mut [f64]) -> f64 {
    col_sums.fill(0.0);
    for row in a.chunks_exact(n) {
        for (s, v) in col_sums.iter_mut().zip(row) {
            *s += v.abs();
        }
    }
    col_sums.iter().fold(0.0, |m, &s| m.max(s))
}

/// Number of `n × n` scratch matrices the exponential needs.
const SCRATCH: usize = 5;

/// Largest dimension whose exponential uses stack scratch and constant loop bounds.
const SMALL: usize = 4;

/// Scratch space for [`MatrixExponential::compute`] on `n × n` matrices.
#[derive(Debug, Clone)]
pub(super) struct MatrixExponential {
    n: usize,
    /// `SCRATCH` matrices of `n²` entries, one after the other.
    scratch: Vec<f64>,
    col_sums: Vec<f64>,
}

impl MatrixExponential {
    /// Scratch for `n × n` matrices.
    pub fn new(n: usize) -> Self {
        MatrixExponential {
            n,
            scratch: vec![0.0; SCRATCH * n * n],
            col_sums: vec![0.0; n],
        }
    }

    /// Writes `exp(b)` into `out` (row-major `n × n`; `out` must not alias `b`) and returns
    /// `‖b‖₁`, so that `‖exp(±b)‖₁ ≤ e^‖b‖₁` bounds how much the exponential can stretch or
    /// shrink a vector. A non-finite `b` gives a non-finite `out` (the caller checks).
    pub fn compute(&mut self, b: &[f64], out: &mut [f64]) -> f64 {
        // Small systems (Lorenz, Rössler): the same arithmetic with constant sizes and
        // scratch on the stack, so the compiler unrolls it.
        match self.n {
            2 => small::<2>(b, out),
            3 => small::<3>(b, out),
            4 => small::<4>(b, out),
            n => exponential(n, b, out, &mut self.scratch, &mut self.col_sums),
        }
    }
}

/// [`exponential`] for a compile-time `N ≤ SMALL`, with stack scratch.
#[inline]
fn small<const N: usize>(b: &[f64], out: &mut [f64]) -> f64 {
    let mut scratch = [0.0; SCRATCH * SMALL * SMALL];
    let mut col_sums = [0.0; SMALL];
    exponential(
        N,
        &b[..N * N],
        &mut out[..N * N],
        &mut scratch[..SCRATCH * N * N],
        &mut col_sums[..N],
    )
}

/// `exp(b)` into `out` by scaling and squaring, the Taylor polynomial of degree 9 evaluated
/// by Paterson–Stockmeyer: with `B₂ = B²`, `B₃ = B³` and `A_i = c_{3i} I + c_{3i+1} B +
/// c_{3i+2} B₂` (`c_j = 1/j!`), `p(B) = A₀ + B₃ (A₁ + B₃ (A₂ + c₉ B₃))` — four products
/// instead of Horner's eight. Returns `‖b‖₁`.
#[inline(always)]
fn exponential(
    n: usize,
    b: &[f64],
    out: &mut [f64],
    scratch: &mut [f64],
    col_sums: &mut [f64],
) -> f64 {
    let nn = n * n;
    let (scaled, rest) = scratch.split_at_mut(nn);
    let (b2, rest) = rest.split_at_mut(nn);
    let (b3, rest) = rest.split_at_mut(nn);
    let (acc, rest) = rest.split_at_mut(nn);
    let tmp = &mut rest[..nn];
    let norm = norm1(n, b, col_sums);
    let squarings = squarings_for(norm);
    let scale = 0.5f64.powi(squarings);
    for (s, v) in scaled.iter_mut().zip(b) {
        *s = v * scale;
    }
    mat_mul(n, scaled, scaled, b2);
    mat_mul(n, b2, scaled, b3);
    let c = &TAYLOR;
    // A_i + (carry) into `dst`, where `carry` is already in `dst`.
    let add_block = |dst: &mut [f64], i: usize, scaled: &[f64], b2: &[f64]| {
        for (idx, ((d, s), s2)) in dst.iter_mut().zip(scaled).zip(b2).enumerate() {
            let diagonal = if idx % (n + 1) == 0 { c[3 * i] } else { 0.0 };
            *d += diagonal + c[3 * i + 1] * s + c[3 * i + 2] * s2;
        }
    };
    // acc = A₂ + c₉ B₃
    for (a, v) in acc.iter_mut().zip(b3.iter()) {
        *a = c[9] * v;
    }
    add_block(acc, 2, scaled, b2);
    // tmp = A₁ + B₃ acc
    mat_mul(n, b3, acc, tmp);
    add_block(tmp, 1, scaled, b2);
    // out = A₀ + B₃ tmp
    mat_mul(n, b3, tmp, out);
    add_block(out, 0, scaled, b2);
    for _ in 0..squarings {
        tmp.copy_from_slice(out);
        mat_mul(n, tmp, tmp, out);
    }
    norm
}

/// The number of squarings `s`: the smallest integer with `norm / 2^s ≤ SCALED_NORM`.
#[inline(always)]
fn squarings_for(norm: f64) -> i32 {
    // Halving is exact, so this is the smallest such `s` (a few iterations for the norms
    // of Magnus steps). A non-finite norm makes everything non-finite later; the bound
    // keeps an infinite one from looping.
    let (mut s, mut scaled) = (0, norm);
    while scaled > SCALED_NORM && s < 1100 {
        scaled *= 0.5;
        s += 1;
    }
    s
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
    fn small_sizes_match_the_general_path_bit_for_bit() {
        for n in 2..=SMALL {
            let b: Vec<f64> = (0..n * n).map(|i| 1.7 * (i as f64 * 0.61).sin()).collect();
            let mut fast = vec![0.0; n * n];
            let mut general = vec![0.0; n * n];
            let mut e = MatrixExponential::new(n);
            let norm = e.compute(&b, &mut fast);
            let both = exponential(n, &b, &mut general, &mut e.scratch, &mut e.col_sums);
            assert_eq!(norm, both);
            assert_eq!(fast, general, "n = {n}");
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
    fn three_by_three_product_matches_the_loop_bit_for_bit() {
        let a: [f64; 9] = std::array::from_fn(|i| (i as f64 * 0.731).sin() * 3.1);
        let b: [f64; 9] = std::array::from_fn(|i| (i as f64 * 0.417).cos() - 0.2);
        let mut general = [0.0; 9];
        mat_mul_loop(3, &a, &b, &mut general);
        assert_eq!(mul3(&a, &b), general);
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
