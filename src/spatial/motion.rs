//! Spatial motion vectors: twists and spatial accelerations.

use super::products::{cross, dot};
use super::{Force, Vec3};
use crate::scalar::Scalar;
use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A spatial motion vector `(ω, v)`: angular velocity and the linear velocity of the body-fixed
/// point at the frame origin (or their time derivatives), in the coordinates of one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<T: Scalar> {
    /// Angular part ω.
    pub ang: Vec3<T>,
    /// Linear part v.
    pub lin: Vec3<T>,
}

impl<T: Scalar> Motion<T> {
    /// Builds a motion vector from its angular and linear parts.
    #[inline(always)]
    pub fn new(ang: Vec3<T>, lin: Vec3<T>) -> Self {
        Self { ang, lin }
    }

    /// The zero motion.
    #[inline(always)]
    pub fn zero() -> Self {
        Self::new(Vec3::zeros(), Vec3::zeros())
    }

    /// From a slice `[ωx, ωy, ωz, vx, vy, vz]`.
    #[inline(always)]
    pub fn from_slice(s: &[T]) -> Self {
        Self::new(Vec3::new(s[0], s[1], s[2]), Vec3::new(s[3], s[4], s[5]))
    }

    /// The values (real parts) of this motion vector.
    #[inline(always)]
    pub fn values(&self) -> Motion<f64> {
        Motion::new(self.ang.map(|x| x.val()), self.lin.map(|x| x.val()))
    }

    /// Writes `[ω, v]` into the first six entries of `out`.
    #[inline(always)]
    pub fn write_to(&self, out: &mut [T]) {
        out[..3].copy_from_slice(self.ang.as_slice());
        out[3..6].copy_from_slice(self.lin.as_slice());
    }

    /// Entry `k` of `[ω, v]`.
    #[inline(always)]
    pub fn get(&self, k: usize) -> T {
        if k < 3 { self.ang[k] } else { self.lin[k - 3] }
    }

    /// Spatial cross product for motions, `self × m` (Featherstone eq. 2.31).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            cross(&self.ang, &m.ang),
            cross(&self.ang, &m.lin) + cross(&self.lin, &m.ang),
        )
    }

    /// Spatial cross product for forces, `self ×* f` (Featherstone eq. 2.32).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            cross(&self.ang, &f.ang) + cross(&self.lin, &f.lin),
            cross(&self.ang, &f.lin),
        )
    }

    /// The scalar product with a force (power).
    #[inline(always)]
    pub fn dot(&self, f: &Force<T>) -> T {
        dot(&self.ang, &f.ang) + dot(&self.lin, &f.lin)
    }
}

impl<T: Scalar> Add for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.ang + o.ang, self.lin + o.lin)
    }
}

impl<T: Scalar> AddAssign for Motion<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

impl<T: Scalar> Sub for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.ang - o.ang, self.lin - o.lin)
    }
}

impl<T: Scalar> Neg for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.ang, -self.lin)
    }
}

impl<T: Scalar> Mul<T> for Motion<T> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: T) -> Self {
        Self::new(self.ang * s, self.lin * s)
    }
}
