//! Re-orthonormalisation of the tangent vectors: modified Gram–Schmidt with a
//! re-orthogonalisation pass where cancellation calls for it ("twice is enough"), so `Q` stays orthonormal to rounding level
//! even when the columns of `Y` are far from orthogonal; the diagonal of `R` is positive, so
//! `Q` varies continuously along the trajectory (needed by the covariant vectors).

/// Factors the `n × k` matrix `y` (column-major: column `j` is `y[j*n..(j+1)*n]`) as
/// `Y = Q R` in place: `y` becomes `Q`, `r` (row-major `k × k`, `r[i*k + j]`) becomes the upper
/// triangular `R` with `R_jj > 0`. Fails, naming the column, if a column is (numerically)
/// dependent on the previous ones or not finite.
pub(super) fn gram_schmidt(n: usize, k: usize, y: &mut [f64], r: &mut [f64]) -> Result<(), String> {
    // The full spectrum of a three-dimensional flow (Lorenz, Rössler), factored at every
    // step end by the tracker: the same arithmetic with the loop bounds known at compile time.
    if (n, k) == (3, 3) {
        gram_schmidt_body(3, 3, y, r)
    } else {
        gram_schmidt_body(n, k, y, r)
    }
}

/// The body of [`gram_schmidt`], inlined so that constant dimensions propagate into it.
#[inline(always)]
fn gram_schmidt_body(n: usize, k: usize, y: &mut [f64], r: &mut [f64]) -> Result<(), String> {
    r.fill(0.0);
    for j in 0..k {
        let (done, rest) = y.split_at_mut(j * n);
        let col = &mut rest[..n];
        let start_sq = dot(col, col);
        let mut norm_sq = start_sq;
        for pass in 0..2 {
            // The second pass is needed only if the first removed most of the column
            // (Kahan–Parlett criterion: the norm fell below 1/√2 of its start).
            if pass == 1 && norm_sq > 0.5 * start_sq {
                break;
            }
            for i in 0..j {
                let qi = &done[i * n..(i + 1) * n];
                let c = dot(qi, col);
                for (v, q) in col.iter_mut().zip(qi) {
                    *v -= c * q;
                }
                r[i * k + j] += c;
            }
            norm_sq = dot(col, col);
        }
        if !(norm_sq.is_finite() && norm_sq > 0.0 && norm_sq > 1e-300 * start_sq) {
            return Err(format!(
                "tangent vector {} has become dependent on the previous ones or not finite \
                 (norm {:e}); reduce dt_qr",
                j + 1,
                norm_sq.sqrt()
            ));
        }
        let norm = norm_sq.sqrt();
        r[j * k + j] = norm;
        let inv = 1.0 / norm;
        for v in col.iter_mut() {
            *v *= inv;
        }
    }
    Ok(())
}

/// `out = a · b⁻¹` for upper-triangular `k × k` matrices (row-major; `out` may not alias),
/// by forward substitution along each row: `out[r, c] = (a[r, c] − Σ_{l<c} out[r, l] b[l, c]) / b[c, c]`.
pub(super) fn right_divide_upper(k: usize, a: &[f64], b: &[f64], out: &mut [f64]) {
    for r in 0..k {
        for c in 0..k {
            if c < r {
                out[r * k + c] = 0.0;
                continue;
            }
            let mut s = a[r * k + c];
            for l in r..c {
                s -= out[r * k + l] * b[l * k + c];
            }
            out[r * k + c] = s / b[c * k + c];
        }
    }
}

/// Dot product of equal-length slices, with four independent partial sums so that the
/// compiler can vectorise it (a single running sum is a serial chain of additions, which
/// strict floating-point semantics forbid reordering). Used by Gram–Schmidt and by the
/// tangent product `J Y`, the engine's two `O(n k²)`/`O(n² k)` kernels.
#[inline]
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0; 4];
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (a4.remainder(), b4.remainder());
    for (x, y) in a4.zip(b4) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_an_ill_conditioned_matrix() {
        let (n, k) = (4, 3);
        // Columns nearly parallel: condition number ~1e10.
        let y0: Vec<f64> = vec![
            1.0,
            2.0,
            3.0,
            4.0, //
            1.0,
            2.0,
            3.0,
            4.0 + 1e-10, //
            -1.0,
            0.5,
            2.0,
            1.0,
        ];
        let mut q = y0.clone();
        let mut r = vec![0.0; k * k];
        gram_schmidt(n, k, &mut q, &mut r).unwrap();
        for a in 0..k {
            for b in 0..k {
                let d = dot(&q[a * n..(a + 1) * n], &q[b * n..(b + 1) * n]);
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-14, "Q^T Q [{a},{b}] = {d}");
            }
        }
        for j in 0..k {
            assert!(r[j * k + j] > 0.0);
            for i in 0..n {
                let qr: f64 = (0..=j).map(|l| q[l * n + i] * r[l * k + j]).sum();
                assert!((qr - y0[j * n + i]).abs() < 1e-13);
            }
        }
    }

    #[test]
    fn the_second_pass_keeps_q_orthonormal_where_one_pass_would_not() {
        // 23 columns `y_j = q_{j−1} + 0.012 q_j` for an orthonormal `q`: each keeps only
        // 1.2 % of its norm after projection, and their condition number is about 83²²,
        // so one-pass Gram–Schmidt compounds the loss of orthogonality column by column
        // (with a second pass only where less than 1 % is kept, |QᵀQ − I| reaches 0.88).
        // Q must still be orthonormal, and Q R reproduce Y.
        let (n, k) = (23, 23);
        let mut rng = crate::lyapunov::clv::SplitMix(7);
        let mut q: Vec<f64> = (0..n * k).map(|_| rng.unit() - 0.5).collect();
        gram_schmidt(n, k, &mut q, &mut vec![0.0; k * k]).unwrap();
        let mut y = q.clone();
        for j in 1..k {
            for i in 0..n {
                y[j * n + i] = q[(j - 1) * n + i] + 0.012 * q[j * n + i];
            }
        }
        let y0 = y.clone();
        let mut r = vec![0.0; k * k];
        gram_schmidt(n, k, &mut y, &mut r).unwrap();
        let mut worst = 0.0f64;
        for a in 0..k {
            for b in 0..k {
                let d = dot(&y[a * n..(a + 1) * n], &y[b * n..(b + 1) * n]);
                worst = worst.max((d - if a == b { 1.0 } else { 0.0 }).abs());
            }
        }
        assert!(worst < 1e-13, "|QᵀQ − I| = {worst:e}");
        for j in 0..k {
            let scale = dot(&y0[j * n..(j + 1) * n], &y0[j * n..(j + 1) * n]).sqrt();
            for i in 0..n {
                let qr: f64 = (0..=j).map(|l| y[l * n + i] * r[l * k + j]).sum();
                assert!((qr - y0[j * n + i]).abs() < 1e-15 * scale * n as f64);
            }
        }
    }

    #[test]
    fn right_division_inverts_the_product() {
        let k = 3;
        let a = [2.0, 1.0, -1.0, 0.0, 3.0, 0.5, 0.0, 0.0, 4.0];
        let b = [1.5, -0.5, 2.0, 0.0, 0.7, 1.0, 0.0, 0.0, 2.5];
        let mut ab = [0.0; 9];
        for r in 0..k {
            for c in 0..k {
                ab[r * k + c] = (0..k).map(|l| a[r * k + l] * b[l * k + c]).sum();
            }
        }
        let mut out = [f64::NAN; 9];
        right_divide_upper(k, &ab, &b, &mut out);
        for (o, w) in out.iter().zip(&a) {
            assert!((o - w).abs() < 1e-14);
        }
    }

    #[test]
    fn dependent_columns_are_an_error() {
        let mut y = vec![1.0, 2.0, 2.0, 4.0];
        let mut r = vec![0.0; 4];
        assert!(gram_schmidt(2, 2, &mut y, &mut r).is_err());
    }
}
