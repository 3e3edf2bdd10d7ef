//! Rigid-body spatial inertia.

use super::products::{cross, cross_f64, dot, mat_f64_vec, mat_mul, mat_tr_vec, mat_vec, scale};
use super::{Force, Mat3, Motion, Transform, Vec3, skew};
use crate::scalar::Scalar;
use nalgebra::Matrix6;
use std::ops::{Add, AddAssign};

/// The spatial inertia of a rigid body (or composite) about a frame origin, in that frame's
/// coordinates (Featherstone eq. 2.63): mass `m`, first moment `h = m c` and rotational
/// inertia `Ī` about the origin (not the centre of mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia<T: Scalar> {
    /// Mass m.
    pub mass: T,
    /// First moment of mass h = m c.
    pub h: Vec3<T>,
    /// Rotational inertia about the frame origin, `Ī = I_c − m [c]×²`.
    pub rot: Mat3<T>,
}

impl<T: Scalar> SpatialInertia<T> {
    /// The zero inertia.
    #[inline(always)]
    pub fn zero() -> Self {
        Self {
            mass: T::zero(),
            h: Vec3::zeros(),
            rot: Mat3::zeros(),
        }
    }

    /// From mass, centre of mass `c` and the inertia `i_com` about the centre of mass.
    pub fn from_com(mass: T, com: Vec3<T>, i_com: Mat3<T>) -> Self {
        let cx = skew(&com);
        Self {
            mass,
            h: com * mass,
            rot: i_com - cx * cx * mass,
        }
    }

    /// The centre of mass `h / m` (origin for a massless body).
    pub fn com(&self) -> Vec3<T> {
        if self.mass.val() == 0.0 {
            Vec3::zeros()
        } else {
            self.h / self.mass
        }
    }

    /// The momentum `I v` of a body moving with twist `v`.
    #[inline(always)]
    pub fn mul_motion(&self, v: &Motion<T>) -> Force<T> {
        Force::new(
            mat_vec(&self.rot, &v.ang) + cross(&self.h, &v.lin),
            v.lin * self.mass - cross(&self.h, &v.ang),
        )
    }

    /// This inertia, given in child coordinates, expressed in parent coordinates, where
    /// `x = child_X_parent = (E, r)`: `Xᵀ I X` (Featherstone eq. 2.66), evaluated in the
    /// efficient form `h' = Eᵀ h + m r`, `Ī' = Eᵀ Ī E + 2 (r·w) 1 − w rᵀ − r wᵀ` with
    /// `w = Eᵀ h + m r / 2` (the expansion of `− [r]× [Eᵀh]× − [Eᵀh]× [r]× − m [r]×²`).
    /// The rotational part is symmetrised (upper triangle mirrored).
    #[inline(always)]
    pub fn to_parent(&self, x: &Transform<T>) -> SpatialInertia<T> {
        let hr = mat_tr_vec(&x.rot, &self.h);
        let r = x.trans;
        let mr = r * self.mass;
        let w = hr + scale(&mr, 0.5);
        let d = dot(&r, &w) * 2.0;
        let a = mat_mul(&self.rot, &x.rot);
        let e = &x.rot;
        let b = |i: usize, j: usize| {
            e[(0, i)] * a[(0, j)] + e[(1, i)] * a[(1, j)] + e[(2, i)] * a[(2, j)]
                - (w[i] * r[j] + r[i] * w[j])
        };
        let (b01, b02, b12) = (b(0, 1), b(0, 2), b(1, 2));
        SpatialInertia {
            mass: self.mass,
            h: hr + mr,
            rot: Mat3::new(
                b(0, 0) + d,
                b01,
                b02,
                b01,
                b(1, 1) + d,
                b12,
                b02,
                b12,
                b(2, 2) + d,
            ),
        }
    }

    /// The 6×6 matrix `[[Ī, [h]×], [[h]×ᵀ, m 1]]`.
    pub fn matrix(&self) -> Matrix6<T> {
        let mut m = Matrix6::zeros();
        let hx = skew(&self.h);
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        for k in 3..6 {
            m[(k, k)] = self.mass;
        }
        m
    }

    /// Converts an `f64` inertia to this scalar type.
    pub fn from_f64(i: &SpatialInertia<f64>) -> Self {
        SpatialInertia {
            mass: T::c(i.mass),
            h: i.h.map(T::c),
            rot: i.rot.map(T::c),
        }
    }
}

impl SpatialInertia<f64> {
    /// The momentum `I v` of a twist of any scalar type under this constant inertia (the same
    /// as [`SpatialInertia::mul_motion`], with `T × f64` products, cheaper for duals).
    #[inline(always)]
    pub fn mul_motion_of<T: Scalar>(&self, v: &Motion<T>) -> Force<T> {
        Force::new(
            mat_f64_vec(&self.rot, &v.ang) + cross_f64(&self.h, &v.lin),
            scale(&v.lin, self.mass) - cross_f64(&self.h, &v.ang),
        )
    }

    /// [`Self::mul_motion_of`] for the pure linear motion `(0, l)`: `(h × l, m l)`, skipping
    /// the products by the zero angular part (e.g. gravity as a base acceleration).
    #[inline(always)]
    pub fn mul_linear_of<T: Scalar>(&self, l: &Vec3<T>) -> Force<T> {
        Force::new(cross_f64(&self.h, l), scale(l, self.mass))
    }
}

impl<T: Scalar> Add for SpatialInertia<T> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        SpatialInertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            rot: self.rot + o.rot,
        }
    }
}

impl<T: Scalar> AddAssign for SpatialInertia<T> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.mass += o.mass;
        self.h += o.h;
        self.rot += o.rot;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::euler_zyx;

    #[test]
    fn to_parent_equals_congruence_with_motion_matrix() {
        let i = SpatialInertia::from_com(
            0.7,
            Vec3::new(0.1, -0.2, 0.05),
            Mat3::new(0.02, 0.001, 0.0, 0.001, 0.03, -0.002, 0.0, -0.002, 0.025),
        );
        let x = Transform::new(euler_zyx(0.4, 0.3, -0.8), Vec3::new(0.2, 0.5, -0.3));
        let xm = x.motion_matrix();
        let expect = xm.transpose() * i.matrix() * xm;
        assert!((i.to_parent(&x).matrix() - expect).norm() < 1e-14);
    }

    #[test]
    fn kinetic_energy_of_point_mass() {
        let i = SpatialInertia::from_com(2.0, Vec3::new(1.0, 0.0, 0.0), Mat3::zeros());
        // spinning about z at 3 rad/s around the origin: speed of the mass is 3 m/s
        let v = Motion::new(Vec3::new(0.0, 0.0, 3.0), Vec3::zeros());
        let e: f64 = 0.5 * v.dot(&i.mul_motion(&v));
        assert!((e - 9.0).abs() < 1e-14);
        assert_eq!(i.mul_motion_of(&v), i.mul_motion(&v));
        let l = Vec3::new(0.3, -0.4, 9.8);
        let pure = Motion::new(Vec3::zeros(), l);
        assert_eq!(i.mul_linear_of(&l), i.mul_motion_of(&pure));
    }
}
