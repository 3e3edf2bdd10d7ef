//! Hand-unrolled 3-vector and 3×3 products.
//!
//! nalgebra's generic kernels loop over columns with copies of the scalar, which is slow when
//! the scalar is a large dual number; these write every entry out, so that `f64` and duals
//! both get straight-line code. Mixed forms take a constant `f64` operand, which is cheaper
//! than a dual–dual product (`T * f64` scales the derivative once instead of twice).

use super::{Mat3, Vec3};
use crate::scalar::Scalar;
use std::ops::{Div, Mul};

/// `a × b`.
#[inline(always)]
pub fn cross<T: Scalar>(a: &Vec3<T>, b: &Vec3<T>) -> Vec3<T> {
    Vec3::new(
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    )
}

/// `a · b`.
#[inline(always)]
pub fn dot<T: Scalar>(a: &Vec3<T>, b: &Vec3<T>) -> T {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `m v`.
#[inline(always)]
pub fn mat_vec<T: Scalar>(m: &Mat3<T>, v: &Vec3<T>) -> Vec3<T> {
    Vec3::new(
        m[(0, 0)] * v[0] + m[(0, 1)] * v[1] + m[(0, 2)] * v[2],
        m[(1, 0)] * v[0] + m[(1, 1)] * v[1] + m[(1, 2)] * v[2],
        m[(2, 0)] * v[0] + m[(2, 1)] * v[1] + m[(2, 2)] * v[2],
    )
}

/// `mᵀ v`.
#[inline(always)]
pub fn mat_tr_vec<T: Scalar>(m: &Mat3<T>, v: &Vec3<T>) -> Vec3<T> {
    Vec3::new(
        m[(0, 0)] * v[0] + m[(1, 0)] * v[1] + m[(2, 0)] * v[2],
        m[(0, 1)] * v[0] + m[(1, 1)] * v[1] + m[(2, 1)] * v[2],
        m[(0, 2)] * v[0] + m[(1, 2)] * v[1] + m[(2, 2)] * v[2],
    )
}

/// `a b`.
#[inline(always)]
pub fn mat_mul<T: Scalar>(a: &Mat3<T>, b: &Mat3<T>) -> Mat3<T> {
    let e =
        |r: usize, c: usize| a[(r, 0)] * b[(0, c)] + a[(r, 1)] * b[(1, c)] + a[(r, 2)] * b[(2, c)];
    Mat3::new(
        e(0, 0),
        e(0, 1),
        e(0, 2),
        e(1, 0),
        e(1, 1),
        e(1, 2),
        e(2, 0),
        e(2, 1),
        e(2, 2),
    )
}

/// `a × (x e_k)`: the cross product with `x` times the coordinate axis `e_k` (`k < 3`), with
/// no work on the zero components (the same values as [`cross`] on the full vector).
#[inline(always)]
pub fn cross_coordinate<T: Scalar>(a: &Vec3<T>, k: usize, x: T) -> Vec3<T> {
    let z = T::zero();
    match k {
        0 => Vec3::new(z, a[2] * x, -(a[1] * x)),
        1 => Vec3::new(-(a[2] * x), z, a[0] * x),
        _ => Vec3::new(a[1] * x, -(a[0] * x), z),
    }
}

/// `v s` for a constant scalar `s`.
#[inline(always)]
pub fn scale<T: Scalar>(v: &Vec3<T>, s: f64) -> Vec3<T> {
    Vec3::new(v[0] * s, v[1] * s, v[2] * s)
}

/// `v s` for a constant vector `v` and a scalar `s`.
#[inline(always)]
pub fn scale_f64<T: Scalar>(v: &Vec3<f64>, s: T) -> Vec3<T> {
    Vec3::new(s * v[0], s * v[1], s * v[2])
}

/// A scalar that multiplies and divides by the coefficient type `C`: `C` itself, or `f64` for
/// a dual number (whose derivative components a constant then scales, the cheaper product).
pub trait MulBy<C>: Scalar + Mul<C, Output = Self> + Div<C, Output = Self> {}

impl<C, U> MulBy<C> for U where U: Scalar + Mul<C, Output = U> + Div<C, Output = U> {}

/// `m v` with the coefficients of `m` of type `C` (e.g. a constant `f64` matrix, dual `v`).
#[inline(always)]
pub fn mat_vec_by<C: Scalar, U: MulBy<C>>(m: &Mat3<C>, v: &Vec3<U>) -> Vec3<U> {
    Vec3::new(
        v[0] * m[(0, 0)] + v[1] * m[(0, 1)] + v[2] * m[(0, 2)],
        v[0] * m[(1, 0)] + v[1] * m[(1, 1)] + v[2] * m[(1, 2)],
        v[0] * m[(2, 0)] + v[1] * m[(2, 1)] + v[2] * m[(2, 2)],
    )
}

/// `c × v` with `c` of the coefficient type `C`.
#[inline(always)]
pub fn cross_by<C: Scalar, U: MulBy<C>>(c: &Vec3<C>, v: &Vec3<U>) -> Vec3<U> {
    Vec3::new(
        v[2] * c[1] - v[1] * c[2],
        v[0] * c[2] - v[2] * c[0],
        v[1] * c[0] - v[0] * c[1],
    )
}

/// `v · c` with `c` of the coefficient type `C`.
#[inline(always)]
pub fn dot_by<C: Scalar, U: MulBy<C>>(v: &Vec3<U>, c: &Vec3<C>) -> U {
    v[0] * c[0] + v[1] * c[1] + v[2] * c[2]
}

/// `m v` for a constant matrix `m`.
#[inline(always)]
pub fn mat_f64_vec<T: Scalar>(m: &Mat3<f64>, v: &Vec3<T>) -> Vec3<T> {
    mat_vec_by(m, v)
}

/// `mᵀ c` for a constant vector `c` (`T × f64` products, cheaper than `T × T` for duals; the
/// same value as `mᵀ T::c(c)`).
#[inline(always)]
pub fn mat_tr_vec_f64<T: Scalar>(m: &Mat3<T>, c: &Vec3<f64>) -> Vec3<T> {
    Vec3::new(
        m[(0, 0)] * c[0] + m[(1, 0)] * c[1] + m[(2, 0)] * c[2],
        m[(0, 1)] * c[0] + m[(1, 1)] * c[1] + m[(2, 1)] * c[2],
        m[(0, 2)] * c[0] + m[(1, 2)] * c[1] + m[(2, 2)] * c[2],
    )
}

/// `c × v` for a constant vector `c`.
#[inline(always)]
pub fn cross_f64<T: Scalar>(c: &Vec3<f64>, v: &Vec3<T>) -> Vec3<T> {
    cross_by(c, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn agree_with_nalgebra() {
        let a = Mat3::new(0.3, -1.2, 0.7, 2.0, 0.1, -0.4, 0.9, 0.5, -1.5);
        let b = Mat3::new(-0.2, 0.8, 1.1, 0.6, -0.9, 0.3, 1.4, 0.2, -0.7);
        let u: Vec3<f64> = Vec3::new(0.4, -0.3, 1.2);
        let v = Vec3::new(-1.1, 0.25, 0.6);
        assert!((cross(&u, &v) - u.cross(&v)).norm() < 1e-15);
        assert!((dot(&u, &v) - u.dot(&v)).abs() < 1e-15);
        assert!((mat_vec(&a, &u) - a * u).norm() < 1e-15);
        assert!((mat_tr_vec(&a, &u) - a.transpose() * u).norm() < 1e-15);
        assert!((mat_mul(&a, &b) - a * b).norm() < 1e-15);
        assert!((scale(&u, 2.5) - u * 2.5).norm() < 1e-15);
        assert!((scale_f64(&u, 2.5) - u * 2.5).norm() < 1e-15);
        assert!((mat_f64_vec(&a, &u) - a * u).norm() < 1e-15);
        assert!((cross_f64(&u, &v) - u.cross(&v)).norm() < 1e-15);
        for k in 0..3 {
            let e = Vec3::ith(k, -1.7);
            assert_eq!(cross_coordinate(&u, k, -1.7), cross(&u, &e));
        }
    }
}
