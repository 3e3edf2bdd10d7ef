//! The small dense products of the backward pass and of the Gauss–Newton Hessian, written
//! as column updates `c_j += b_kj a_k` over contiguous columns of column-major storage so
//! that they vectorise. Every sum runs in one fixed order, so the results do not depend on
//! the vector width the code is built for.

use nalgebra::DMatrix;

/// `c += s a`, entry by entry.
#[inline(always)]
pub(crate) fn axpy(c: &mut [f64], s: f64, a: &[f64]) {
    for (c, a) in c.iter_mut().zip(a) {
        *c += s * a;
    }
}

/// `c[..R] += Σ s a_k[..R]` over the `(k, s)` terms, `a_k = a[k lda..]`, summed in a
/// register block.
#[inline(always)]
fn block_update<const R: usize, I>(c: &mut [f64], a: &[f64], lda: usize, terms: I)
where
    I: Iterator<Item = (usize, f64)>,
{
    let mut acc = [0.0; R];
    acc.copy_from_slice(&c[..R]);
    for (k, s) in terms {
        let ak = &a[k * lda..][..R];
        for r in 0..R {
            acc[r] += s * ak[r];
        }
    }
    c[..R].copy_from_slice(&acc);
}

/// `c += Σ s a_k` over the `(k, s)` terms, the columns `a_k = a[k lda..][..c.len()]` of a
/// column-major matrix; each entry is summed in the terms' order.
pub(crate) fn add_terms<I>(c: &mut [f64], a: &[f64], lda: usize, terms: I)
where
    I: Iterator<Item = (usize, f64)> + Clone,
{
    if terms.clone().next().is_none() {
        return;
    }
    let n = c.len();
    let mut i = 0;
    while n - i >= 8 {
        block_update::<8, _>(&mut c[i..], &a[i..], lda, terms.clone());
        i += 8;
    }
    if n - i >= 4 {
        block_update::<4, _>(&mut c[i..], &a[i..], lda, terms.clone());
        i += 4;
    }
    if n - i >= 2 {
        block_update::<2, _>(&mut c[i..], &a[i..], lda, terms.clone());
        i += 2;
    }
    if n > i {
        block_update::<1, _>(&mut c[i..], &a[i..], lda, terms);
    }
}

/// `c += Σ_k s_k a_k` (a matrix-vector product `c += A s` by columns), the columns
/// `a_k = a[k lda..][..c.len()]`; each entry is summed in the order of `k`.
#[inline(always)]
pub(crate) fn add_columns(c: &mut [f64], a: &[f64], lda: usize, s: &[f64]) {
    add_terms(c, a, lda, s.iter().copied().enumerate());
}

/// The entries of `m` from `(r0, c0)` on, as `add_columns` reads a block.
#[inline(always)]
pub(crate) fn from(m: &DMatrix<f64>, r0: usize, c0: usize) -> &[f64] {
    m.as_slice().get(c0 * m.nrows() + r0..).unwrap_or(&[])
}

/// Rows `r0..r0 + len` of column `j` of `m`.
#[inline(always)]
pub(crate) fn col(m: &DMatrix<f64>, j: usize, r0: usize, len: usize) -> &[f64] {
    let at = j * m.nrows() + r0;
    &m.as_slice()[at..at + len]
}

/// Rows `r0..r0 + len` of column `j` of `m`, mutable.
#[inline(always)]
pub(crate) fn col_mut(m: &mut DMatrix<f64>, j: usize, r0: usize, len: usize) -> &mut [f64] {
    let at = j * m.nrows() + r0;
    &mut m.as_mut_slice()[at..at + len]
}

/// `t = mᵀ` (`t` already of the transposed shape).
pub(crate) fn transpose_into(m: &DMatrix<f64>, t: &mut DMatrix<f64>) {
    let (r, c) = m.shape();
    debug_assert_eq!(t.shape(), (c, r));
    for j in 0..c {
        for (i, &v) in col(m, j, 0, r).iter().enumerate() {
            t[(j, i)] = v;
        }
    }
}

/// `c = a b` for a symmetric `a` (n × n, its columns standing for its rows) and `b` n × p.
pub(crate) fn symmetric_mul(c: &mut DMatrix<f64>, a: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (n, p) = b.shape();
    debug_assert_eq!((a.shape(), c.shape()), ((n, n), (n, p)));
    for j in 0..p {
        let cj = col_mut(c, j, 0, n);
        cj.fill(0.0);
        add_columns(cj, a.as_slice(), n, col(b, j, 0, n));
    }
}

/// `c += aᵀ b` where the sum is symmetric (as `aᵀ V a` with `b = V a`), from `at = aᵀ`
/// (p × n) and `b` (n × p): the lower triangle of `c` (p × p) is formed, then mirrored.
pub(crate) fn add_symmetric_tn(c: &mut DMatrix<f64>, at: &DMatrix<f64>, b: &DMatrix<f64>) {
    let (n, p) = b.shape();
    debug_assert_eq!((at.shape(), c.shape()), ((p, n), (p, p)));
    for j in 0..p {
        let lo = aligned_start(j, p);
        add_columns(
            col_mut(c, j, lo, p - lo),
            from(at, lo, 0),
            p,
            col(b, j, 0, n),
        );
    }
    mirror_lower(c);
}

/// The first row to form of column `j` of a lower triangle of size `n`: at most `j`, such
/// that the length `n − row` is a multiple of four where it can be, for whole register
/// blocks. The entries above the diagonal this adds are overwritten by [`mirror_lower`].
#[inline(always)]
pub(crate) fn aligned_start(j: usize, n: usize) -> usize {
    n.saturating_sub((n - j).next_multiple_of(4))
}

/// Copies the lower triangle of the square `c` onto its upper triangle.
pub(crate) fn mirror_lower(c: &mut DMatrix<f64>) {
    let n = c.ncols();
    for j in 1..n {
        for i in 0..j {
            c[(i, j)] = c[(j, i)];
        }
    }
}

/// `ℓ_zz = Jᵀ J` (Gauss–Newton) from `jt = Jᵀ` (nz × m, one column per residual row),
/// column by column of its lower triangle over the residual rows that touch that column's
/// direction: most rows (state, control) touch one or a few of the nz directions, so this
/// costs a fraction of the dense product. `rows` is scratch.
pub(crate) fn gauss_newton_hessian(
    jt: &DMatrix<f64>,
    lzz: &mut DMatrix<f64>,
    rows: &mut Vec<(usize, f64)>,
) {
    let (nz, m) = jt.shape();
    for a in 0..nz {
        rows.clear();
        rows.extend((0..m).map(|r| (r, jt[(a, r)])).filter(|&(_, v)| v != 0.0));
        let lo = aligned_start(a, nz);
        let la = col_mut(lzz, a, lo, nz - lo);
        la.fill(0.0);
        add_terms(la, from(jt, lo, 0), nz, rows.iter().copied());
    }
    mirror_lower(lzz);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;

    fn random(rng: &mut Rng, r: usize, c: usize) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| rng.next())
    }

    #[test]
    fn products_equal_nalgebra_s() {
        let mut rng = Rng(0x5eed_0fde_75e1);
        let (n, p) = (7, 11);
        let a = random(&mut rng, n, p);
        let v0 = random(&mut rng, n, n);
        let v = &v0 + v0.transpose();
        let mut vb = DMatrix::zeros(n, p);
        symmetric_mul(&mut vb, &v, &a);
        assert!((&vb - &v * &a).amax() < 1e-13);
        let mut at = DMatrix::zeros(p, n);
        transpose_into(&a, &mut at);
        assert_eq!(at, a.transpose());
        let l0 = random(&mut rng, p, p);
        let l = &l0 + l0.transpose();
        let mut c = l.clone();
        add_symmetric_tn(&mut c, &at, &vb);
        assert!((&c - (&l + a.transpose() * &v * &a)).amax() < 1e-12);
        // a Jacobian with zero spans at both ends of some rows and an empty row
        let mut j = random(&mut rng, 5, p);
        for c in 0..3 {
            j[(1, c)] = 0.0;
            j[(2, p - 1 - c)] = 0.0;
        }
        j.row_mut(3).fill(0.0);
        j[(4, 5)] = 0.0;
        let mut jt = DMatrix::zeros(p, 5);
        transpose_into(&j, &mut jt);
        let mut h = DMatrix::zeros(p, p);
        gauss_newton_hessian(&jt, &mut h, &mut Vec::new());
        assert!((&h - j.transpose() * &j).amax() < 1e-13);
        // no residual at all (a terminal knot without terminal costs)
        gauss_newton_hessian(&DMatrix::zeros(p, 0), &mut h, &mut Vec::new());
        assert_eq!(h.amax(), 0.0);
    }
}
