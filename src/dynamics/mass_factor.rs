//! Solving `M x = b` for the floating-base mass matrix by its block structure.
//!
//! `M = [[M_b, B], [Bᵀ, M_j]]` where the 6×6 base block `M_b` is the composite rigid-body
//! inertia of the whole system (mass m, centre of mass c, rotational inertia `I_c` about c), so
//! `M_b⁻¹` is explicit: `M_b (ω, v) = (n, f)` gives `ω = I_c⁻¹ (n − c × f)`,
//! `v = f / m + c × ω`. The joints then need only the Cholesky factor of the n × n Schur
//! complement `S = M_j − Bᵀ M_b⁻¹ B`; `M` is positive definite exactly when m > 0, `I_c` is and
//! `S` is.

use super::cholesky::cholesky_solve_by;
use super::cholesky_factor;
use crate::model::Model;
use crate::scalar::Scalar;
use crate::spatial::products::{MulBy, cross_by, dot_by, mat_vec_by};
use crate::spatial::{Force, Mat3, Motion, SpatialInertia, Vec3};

/// The factorisation of one mass matrix, sized once for a model with `n` joints.
#[derive(Clone, Debug)]
pub(crate) struct MassFactor<T: Scalar> {
    nj: usize,
    ic_inv: Mat3<T>,
    com: Vec3<T>,
    inv_mass: T,
    /// Columns of B as wrenches on the base.
    b: Vec<Force<T>>,
    /// Columns of `M_b⁻¹ B`.
    y: Vec<Motion<T>>,
    /// Cholesky factor of S (row-major n × n).
    schur: Vec<T>,
}

/// The inverse of a symmetric 3×3 matrix by cofactors, `None` unless it is positive definite
/// (Sylvester's criterion on the leading minors).
#[inline(always)]
fn spd_inverse<T: Scalar>(a: &Mat3<T>) -> Option<Mat3<T>> {
    let c00 = a[(1, 1)] * a[(2, 2)] - a[(1, 2)] * a[(1, 2)];
    let c01 = a[(0, 2)] * a[(1, 2)] - a[(0, 1)] * a[(2, 2)];
    let c02 = a[(0, 1)] * a[(1, 2)] - a[(0, 2)] * a[(1, 1)];
    let minor2 = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(0, 1)];
    let det = a[(0, 0)] * c00 + a[(0, 1)] * c01 + a[(0, 2)] * c02;
    if !(a[(0, 0)].val() > 0.0 && minor2.val() > 0.0 && det.val() > 0.0) {
        return None;
    }
    let c11 = a[(0, 0)] * a[(2, 2)] - a[(0, 2)] * a[(0, 2)];
    let c12 = a[(0, 1)] * a[(0, 2)] - a[(0, 0)] * a[(1, 2)];
    let inv = det.recip();
    let (c00, c01, c02, c11, c12, c22) = (
        c00 * inv,
        c01 * inv,
        c02 * inv,
        c11 * inv,
        c12 * inv,
        minor2 * inv,
    );
    Some(Mat3::new(c00, c01, c02, c01, c11, c12, c02, c12, c22))
}

impl<T: Scalar> MassFactor<T> {
    /// Buffers for `nj` joints.
    pub(crate) fn new(nj: usize) -> Self {
        let z = T::zero();
        Self {
            nj,
            ic_inv: Mat3::zeros(),
            com: Vec3::zeros(),
            inv_mass: z,
            b: vec![Force::zero(); nj],
            y: vec![Motion::zero(); nj],
            schur: vec![z; nj * nj],
        }
    }

    /// `M_b⁻¹ f`, for a wrench of any scalar that multiplies by `T`.
    #[inline(always)]
    fn base_solve<U: MulBy<T>>(&self, f: &Force<U>) -> Motion<U> {
        let ang = mat_vec_by(&self.ic_inv, &(f.ang - cross_by(&self.com, &f.lin)));
        let m = self.inv_mass;
        let lin = Vec3::new(f.lin[0] * m, f.lin[1] * m, f.lin[2] * m);
        Motion::new(ang, lin + cross_by(&self.com, &ang))
    }

    /// Factors the row-major `nv × nv` matrix `mass` whose base block is the composite inertia
    /// `base`. Returns `false` if the matrix is not positive definite.
    pub(crate) fn factor(&mut self, base: &SpatialInertia<T>, mass: &[T]) -> bool {
        let nj = self.nj;
        let nv = nj + 6;
        if base.mass.val().is_nan() || base.mass.val() <= 0.0 {
            return false;
        }
        self.inv_mass = base.mass.recip();
        self.com = base.h * self.inv_mass;
        // I_c = Ī − m ((c·c) 1 − c cᵀ) = Ī − (h·c) 1 + h cᵀ
        let (h, c) = (&base.h, &self.com);
        let hc = h[0] * c[0] + h[1] * c[1] + h[2] * c[2];
        let r = &base.rot;
        let ic = Mat3::new(
            r[(0, 0)] + h[0] * c[0] - hc,
            r[(0, 1)] + h[0] * c[1],
            r[(0, 2)] + h[0] * c[2],
            r[(1, 0)] + h[1] * c[0],
            r[(1, 1)] + h[1] * c[1] - hc,
            r[(1, 2)] + h[1] * c[2],
            r[(2, 0)] + h[2] * c[0],
            r[(2, 1)] + h[2] * c[1],
            r[(2, 2)] + h[2] * c[2] - hc,
        );
        match spd_inverse(&ic) {
            Some(inv) => self.ic_inv = inv,
            None => return false,
        }
        for (a, row) in mass.chunks_exact(nv).skip(6).enumerate() {
            // column 6 + a of B by symmetry: the first six entries of row 6 + a
            self.b[a] = Force::from_slice(row);
            self.y[a] = self.base_solve(&self.b[a]);
        }
        for a in 0..nj {
            for b in 0..=a {
                let s = mass[Model::joint_index(a) * nv + Model::joint_index(b)]
                    - self.y[b].dot(&self.b[a]);
                self.schur[a * nj + b] = s;
                self.schur[b * nj + a] = s;
            }
        }
        cholesky_factor(&mut self.schur, nj)
    }

    /// Solves `M x = b` in place (`b` becomes x, length nv) with the last [`Self::factor`], for
    /// a right-hand side of any scalar `U` that multiplies by `T`, with `rhs` a buffer of one
    /// entry per joint. With `T = f64` and a first-order dual `b`, the real part and every
    /// derivative component are solved by the one `f64` factor (`U × f64` products: the solve
    /// is linear in `b`).
    pub(crate) fn solve_by<U: MulBy<T>>(&self, b: &mut [U], rhs: &mut [U]) {
        let (base, joints) = b.split_at_mut(6);
        let yb = self.base_solve(&Force::from_slice(base));
        for ((r, &bj), f) in rhs.iter_mut().zip(joints.iter()).zip(&self.b) {
            *r = bj - (dot_by(&yb.ang, &f.ang) + dot_by(&yb.lin, &f.lin));
        }
        cholesky_solve_by(&self.schur, self.nj, rhs);
        let mut ab = yb;
        for (y, &r) in self.y.iter().zip(rhs.iter()) {
            for k in 0..3 {
                ab.ang[k] -= r * y.ang[k];
                ab.lin[k] -= r * y.lin[k];
            }
        }
        ab.write_to(base);
        joints.copy_from_slice(rhs);
    }
}
