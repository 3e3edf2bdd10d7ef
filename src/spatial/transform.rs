//! Plücker coordinate transforms between frames.

use super::products::{cross, mat_mul, mat_tr_vec, mat_vec};
use super::{Force, Mat3, Motion, Vec3};
use crate::scalar::Scalar;
use nalgebra::Matrix6;

/// The coordinate transform `B_X_A` from frame A to frame B (Featherstone §2.8):
/// `rot` = E maps A coordinates to B coordinates, `trans` = r is the position of B's origin
/// relative to A's, in A coordinates. `B_X_A = rot(E) · xlt(r)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<T: Scalar> {
    /// E: rotation from A coordinates to B coordinates.
    pub rot: Mat3<T>,
    /// r: B's origin relative to A's origin, in A coordinates.
    pub trans: Vec3<T>,
}

impl<T: Scalar> Transform<T> {
    /// The identity transform.
    #[inline(always)]
    pub fn identity() -> Self {
        Self {
            rot: Mat3::identity(),
            trans: Vec3::zeros(),
        }
    }

    /// From E and r.
    #[inline(always)]
    pub fn new(rot: Mat3<T>, trans: Vec3<T>) -> Self {
        Self { rot, trans }
    }

    /// The transform whose frame B sits at `position` (in A) with axes given by the
    /// B-to-A rotation `orientation` (columns: B's axes in A coordinates).
    #[inline(always)]
    pub fn from_pose(orientation: Mat3<T>, position: Vec3<T>) -> Self {
        Self::new(orientation.transpose(), position)
    }

    /// The B-to-A rotation (B's axes in A coordinates), `Eᵀ`.
    #[inline(always)]
    pub fn orientation(&self) -> Mat3<T> {
        self.rot.transpose()
    }

    /// Motion in A to motion in B: `ω_B = E ω`, `v_B = E (v − r × ω)`.
    #[inline(always)]
    pub fn apply_motion(&self, m: &Motion<T>) -> Motion<T> {
        Motion::new(
            mat_vec(&self.rot, &m.ang),
            mat_vec(&self.rot, &(m.lin - cross(&self.trans, &m.ang))),
        )
    }

    /// Force in A to force in B: `n_B = E (n − r × f)`, `f_B = E f`.
    #[inline(always)]
    pub fn apply_force(&self, f: &Force<T>) -> Force<T> {
        Force::new(
            mat_vec(&self.rot, &(f.ang - cross(&self.trans, &f.lin))),
            mat_vec(&self.rot, &f.lin),
        )
    }

    /// Motion in B back to A (`A_X_B m`).
    #[inline(always)]
    pub fn inv_apply_motion(&self, m: &Motion<T>) -> Motion<T> {
        let ang = mat_tr_vec(&self.rot, &m.ang);
        Motion::new(
            ang,
            mat_tr_vec(&self.rot, &m.lin) + cross(&self.trans, &ang),
        )
    }

    /// Force in B back to A (`B_X_Aᵀ f = A_X*_B f`), as used in the backward passes.
    #[inline(always)]
    pub fn inv_apply_force(&self, f: &Force<T>) -> Force<T> {
        let lin = mat_tr_vec(&self.rot, &f.lin);
        Force::new(
            mat_tr_vec(&self.rot, &f.ang) + cross(&self.trans, &lin),
            lin,
        )
    }

    /// Composition `C_X_A = self · other` with `self = C_X_B`, `other = B_X_A`.
    #[inline(always)]
    pub fn compose(&self, other: &Transform<T>) -> Transform<T> {
        Transform::new(
            mat_mul(&self.rot, &other.rot),
            other.trans + mat_tr_vec(&other.rot, &self.trans),
        )
    }

    /// The inverse transform `A_X_B`.
    #[inline(always)]
    pub fn inverse(&self) -> Transform<T> {
        Transform::new(self.rot.transpose(), -mat_vec(&self.rot, &self.trans))
    }

    /// A point given in B coordinates, expressed in A coordinates.
    #[inline(always)]
    pub fn point_to_parent(&self, p: &Vec3<T>) -> Vec3<T> {
        self.trans + mat_tr_vec(&self.rot, p)
    }

    /// The 6×6 motion-transform matrix `[[E, 0], [−E [r]×, E]]`.
    pub fn motion_matrix(&self) -> Matrix6<T> {
        let mut x = Matrix6::zeros();
        let erx = -(self.rot * super::skew(&self.trans));
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&erx);
        x
    }

    /// The values (real parts) of this transform.
    #[inline(always)]
    pub fn values(&self) -> Transform<f64> {
        Transform::new(self.rot.map(|x| x.val()), self.trans.map(|x| x.val()))
    }

    /// Converts an `f64` transform to this scalar type.
    pub fn from_f64(x: &Transform<f64>) -> Self {
        Transform::new(x.rot.map(T::c), x.trans.map(T::c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{axis_angle, euler_zyx};

    fn sample() -> (Transform<f64>, Transform<f64>, Motion<f64>, Force<f64>) {
        let x1 = Transform::new(euler_zyx(0.2, -0.4, 1.1), Vec3::new(0.3, -0.1, 0.7));
        let x2 = Transform::new(
            axis_angle(&Vec3::new(0.6, 0.0, 0.8), 0.9),
            Vec3::new(-1.0, 0.4, 0.2),
        );
        let m = Motion::new(Vec3::new(0.1, 0.2, -0.3), Vec3::new(1.0, -0.5, 0.25));
        let f = Force::new(Vec3::new(-0.7, 0.3, 0.2), Vec3::new(0.4, 0.9, -1.3));
        (x1, x2, m, f)
    }

    #[test]
    fn matches_matrix_form_and_power_is_invariant() {
        let (x, _, m, f) = sample();
        let mm = x.motion_matrix();
        let mv = nalgebra::Vector6::new(m.ang[0], m.ang[1], m.ang[2], m.lin[0], m.lin[1], m.lin[2]);
        let out = mm * mv;
        let xm = x.apply_motion(&m);
        for k in 0..6 {
            assert!((out[k] - xm.get(k)).abs() < 1e-14);
        }
        // m_A · X^T f_B = (X m_A) · f_B
        assert!((m.dot(&x.inv_apply_force(&f)) - xm.dot(&f)).abs() < 1e-14);
        let back = x.inv_apply_motion(&xm);
        assert!((back - m).ang.norm() + (back - m).lin.norm() < 1e-14);
        let fb = x.inv_apply_force(&x.apply_force(&f));
        assert!((fb - f).ang.norm() + (fb - f).lin.norm() < 1e-14);
    }

    #[test]
    fn composition_and_inverse() {
        let (x1, x2, m, _) = sample();
        let a = x1.compose(&x2).apply_motion(&m);
        let b = x1.apply_motion(&x2.apply_motion(&m));
        assert!((a - b).ang.norm() + (a - b).lin.norm() < 1e-14);
        let id = x1.compose(&x1.inverse());
        assert!((id.rot - Mat3::identity()).norm() < 1e-14 && id.trans.norm() < 1e-14);
    }
}
