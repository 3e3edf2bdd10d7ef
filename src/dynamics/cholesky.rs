//! In-place Cholesky factorisation and solve for small dense symmetric positive-definite
//! matrices (row-major), allocation-free and generic over the scalar.

use crate::scalar::Scalar;
use crate::spatial::products::MulBy;

/// Factors the row-major `n × n` matrix `a = L Lᵀ` in place (lower triangle holds L; the
/// strict upper triangle is left untouched). Returns `false` if `a` is not positive definite.
#[inline(always)]
pub fn cholesky_factor<T: Scalar>(a: &mut [T], n: usize) -> bool {
    // one joint (the default model): inline, without the loops
    if n == 1 {
        return match pivot(a[0]) {
            Some(d) => {
                a[0] = d;
                true
            }
            None => false,
        };
    }
    cholesky_factor_loops(a, n)
}

/// The diagonal entry `√d` of L from the reduced pivot `d`, `None` unless `d > 0`.
#[inline(always)]
fn pivot<T: Scalar>(d: T) -> Option<T> {
    if d.val().is_nan() || d.val() <= 0.0 {
        None
    } else {
        Some(d.sqrt())
    }
}

fn cholesky_factor_loops<T: Scalar>(a: &mut [T], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        let Some(d) = pivot(d) else {
            return false;
        };
        a[j * n + j] = d;
        let inv = d.recip();
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s * inv;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place (`b` becomes x) with the factor from [`cholesky_factor`].
pub fn cholesky_solve<T: Scalar>(l: &[T], n: usize, b: &mut [T]) {
    cholesky_solve_by(l, n, b);
}

/// [`cholesky_solve`] for a right-hand side of another scalar type `U` that multiplies by the
/// factor's: with an `f64` factor and a first-order dual `b`, the value and every derivative
/// component are solved at once (the solve is linear in `b`).
#[inline(always)]
pub fn cholesky_solve_by<C: Scalar, U: MulBy<C>>(l: &[C], n: usize, b: &mut [U]) {
    if n == 1 {
        // the two substitutions of the loops below, inline
        b[0] = b[0] / l[0] / l[0];
        return;
    }
    cholesky_solve_loops(l, n, b);
}

fn cholesky_solve_loops<C: Scalar, U: MulBy<C>>(l: &[C], n: usize, b: &mut [U]) {
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= b[k] * l[i * n + k];
        }
        b[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= b[k] * l[k * n + i];
        }
        b[i] = s / l[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_spd_system() {
        let a0: [f64; 9] = [4.0, 2.0, 0.6, 2.0, 5.0, 1.0, 0.6, 1.0, 3.0];
        let mut a = a0;
        assert!(cholesky_factor(&mut a, 3));
        let x: [f64; 3] = [0.3, -1.2, 2.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            for j in 0..3 {
                b[i] += a0[i * 3 + j] * x[j];
            }
        }
        cholesky_solve(&a, 3, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
        let mut bad = [1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_factor(&mut bad, 2));
        // the inline 1 × 1 case
        let mut one = [4.0];
        assert!(cholesky_factor(&mut one, 1) && one[0] == 2.0);
        let mut b1 = [3.0];
        cholesky_solve(&one, 1, &mut b1);
        assert_eq!(b1[0], 0.75);
        assert!(!cholesky_factor(&mut [-1.0], 1) && !cholesky_factor(&mut [f64::NAN], 1));
    }
}
