//! The augmented system integrated by the engine (SPEC §7): the state `x`, the tangent
//! vectors `Y` of the variational equation `Y' = J(t, x) Y`, and the quadrature
//! `q' = tr J(t, x)` whose integral over a QR interval gives the time average of the trace.
//!
//! Layout of the augmented vector `z` (length `n + n k + 1`): `z[..n] = x`, then the `k`
//! columns of `Y` one after the other (column `j` at `n + j n`), then `q`.

use super::qr::dot;

/// Dimension of the augmented vector for `n` states and `k` tangent vectors.
pub(super) fn augmented_dim(n: usize, k: usize) -> usize {
    n + n * k + 1
}

/// Writes the tangent part of the derivative, `dY = J Y` and `dq = tr J`, from the row-major
/// `n × n` Jacobian `jac` and the column-major tangent vectors `y` (`n × k`); `dyq` holds
/// `dY` then `dq`. Allocation-free.
#[inline]
pub(super) fn tangent_rhs(n: usize, k: usize, jac: &[f64], y: &[f64], dyq: &mut [f64]) {
    let (dy, dq) = dyq.split_at_mut(n * k);
    matrix_times_columns(n, k, jac, y, dy);
    dq[0] = (0..n).map(|i| jac[i * n + i]).sum();
}

/// `out = A Y` for the row-major `n × n` matrix `a` and the column-major `n × k` matrix `y`
/// (`out` column-major like `y`, not aliasing it). Allocation-free.
#[inline]
pub(super) fn matrix_times_columns(n: usize, k: usize, a: &[f64], y: &[f64], out: &mut [f64]) {
    // Small systems (Lorenz, Rössler) get a kernel unrolled for their dimension.
    match n {
        2 => product_fixed::<2>(k, a, y, out),
        3 => product_fixed::<3>(k, a, y, out),
        4 => product_fixed::<4>(k, a, y, out),
        _ => {
            for (col, dcol) in y.chunks_exact(n).zip(out.chunks_exact_mut(n)).take(k) {
                for (row, d) in a.chunks_exact(n).zip(dcol.iter_mut()) {
                    *d = dot(row, col);
                }
            }
        }
    }
}

/// `dY = J Y` for a compile-time dimension `N` (same layout as [`tangent_rhs`]).
#[inline]
fn product_fixed<const N: usize>(k: usize, jac: &[f64], y: &[f64], dy: &mut [f64]) {
    let mut j = [[0.0; N]; N];
    for (row, src) in j.iter_mut().zip(jac.chunks_exact(N)) {
        row.copy_from_slice(src);
    }
    for (col, dcol) in y.chunks_exact(N).zip(dy.chunks_exact_mut(N)).take(k) {
        for (d, row) in dcol.iter_mut().zip(&j) {
            let mut s = 0.0;
            for l in 0..N {
                s += row[l] * col[l];
            }
            *d = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn product_and_trace() {
        let jac = [1.0, 2.0, 3.0, 4.0];
        let y = [1.0, 0.0, 0.5, -1.0];
        let mut out = [0.0; 5];
        tangent_rhs(2, 2, &jac, &y, &mut out);
        assert_eq!(out, [1.0, 3.0, -1.5, -2.5, 5.0]);
        assert_eq!(augmented_dim(3, 3), 13);
    }
}
