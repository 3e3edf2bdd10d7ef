//! Spatial force vectors: wrenches.

use super::Vec3;
use super::products::cross;
use crate::scalar::Scalar;
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A spatial force vector `(n, f)`: the moment about the frame origin and the force, in the
/// coordinates of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Force<T: Scalar> {
    /// Moment n about the frame origin.
    pub ang: Vec3<T>,
    /// Force f.
    pub lin: Vec3<T>,
}

impl<T: Scalar> Force<T> {
    /// Builds a wrench from its moment and force parts.
    #[inline(always)]
    pub fn new(ang: Vec3<T>, lin: Vec3<T>) -> Self {
        Self { ang, lin }
    }

    /// The zero wrench.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(Vec3::zeros(), Vec3::zeros())
    }

    /// From a slice `[nx, ny, nz, fx, fy, fz]`.
    #[inline(always)]
    pub fn from_slice(s: &[T]) -> Self {
        Self::new(Vec3::new(s[0], s[1], s[2]), Vec3::new(s[3], s[4], s[5]))
    }

    /// A pure force `f` applied at the point `r` (moment `r × f` about the origin).
    #[inline(always)]
    pub fn at_point(r: &Vec3<T>, f: &Vec3<T>) -> Self {
        Self::new(cross(r, f), *f)
    }

    /// Writes `[n, f]` into the first six entries of `out`.
    #[inline(always)]
    pub fn write_to(&self, out: &mut [T]) {
        out[..3].copy_from_slice(self.ang.as_slice());
        out[3..6].copy_from_slice(self.lin.as_slice());
    }

    /// Entry `k` of `[n, f]`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> T {
        if k < 3 { self.ang[k] } else { self.lin[k - 3] }
    }
}

impl<T: Scalar> Add for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.ang + o.ang, self.lin + o.lin)
    }
}

impl<T: Scalar> AddAssign for Force<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

impl<T: Scalar> Sub for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.ang - o.ang, self.lin - o.lin)
    }
}

impl<T: Scalar> SubAssign for Force<T> {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        self.ang -= o.ang;
        self.lin -= o.lin;
    }
}

impl<T: Scalar> Neg for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.ang, -self.lin)
    }
}

impl<T: Scalar> Mul<T> for Force<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: T) -> Self {
        Self::new(self.ang * s, self.lin * s)
    }
}
