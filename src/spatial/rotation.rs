//! Rotation matrices: skew matrices, axis–angle, ZYX Euler angles (SPEC §1).

use super::{Mat3, Vec3};
use crate::scalar::Scalar;

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
#[inline(always)]
pub fn skew<T: Scalar>(v: &Vec3<T>) -> Mat3<T> {
    let z = T::zero();
    Mat3::new(z, -v[2], v[1], v[2], z, -v[0], -v[1], v[0], z)
}

/// The active rotation by angle `q` about the unit axis `k` (Rodrigues' formula):
/// `R = I + sin q [k]× + (1 − cos q) [k]×²`.
#[inline(always)]
pub fn axis_angle<T: Scalar>(k: &Vec3<f64>, q: T) -> Mat3<T> {
    let (s, c) = q.sin_cos();
    let v = T::one() - c;
    let (x, y, z) = (k[0], k[1], k[2]);
    Mat3::new(
        c + v * (x * x),
        v * (x * y) - s * z,
        v * (x * z) + s * y,
        v * (x * y) + s * z,
        c + v * (y * y),
        v * (y * z) - s * x,
        v * (x * z) - s * y,
        v * (y * z) + s * x,
        c + v * (z * z),
    )
}

/// Body-to-world rotation for ZYX Euler angles, `R = Rz(ψ) Ry(θ) Rx(φ)` (SPEC §1).
#[inline(always)]
pub fn euler_zyx<T: Scalar>(phi: T, theta: T, psi: T) -> Mat3<T> {
    let (sf, cf) = phi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sp, cp) = psi.sin_cos();
    euler_zyx_from_sin_cos([sf, cf], [st, ct], [sp, cp])
}

/// [`euler_zyx`] from the sines and cosines `[sin, cos]` of φ, θ and ψ already at hand.
#[inline(always)]
pub fn euler_zyx_from_sin_cos<T: Scalar>(phi: [T; 2], theta: [T; 2], psi: [T; 2]) -> Mat3<T> {
    let [sf, cf] = phi;
    let [st, ct] = theta;
    let [sp, cp] = psi;
    let (cp_st, sp_st) = (cp * st, sp * st);
    Mat3::new(
        cp * ct,
        cp_st * sf - sp * cf,
        cp_st * cf + sp * sf,
        sp * ct,
        sp_st * sf + cp * cf,
        sp_st * cf - cp * sf,
        -st,
        ct * sf,
        ct * cf,
    )
}

/// The passive rotation `R(s e_k, q)ᵀ` for a joint turning by `q` about the coordinate axis
/// `s e_k` (`s = ±1`), given `[sin q, cos q]`: [`axis_angle`] transposed, without the
/// products by the axis' zero components.
#[inline(always)]
pub fn coordinate_rotation_tr<T: Scalar>(k: usize, sign: f64, sin_cos: [T; 2]) -> Mat3<T> {
    let [s, c] = sin_cos;
    let s = if sign < 0.0 { -s } else { s };
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    let mut e = Mat3::identity();
    e[(i, i)] = c;
    e[(j, j)] = c;
    e[(i, j)] = s;
    e[(j, i)] = -s;
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_matches_product_of_elementary_rotations() {
        let (phi, theta, psi) = (0.3, -0.7, 1.9);
        let rx = axis_angle(&Vec3::x(), phi);
        let ry = axis_angle(&Vec3::y(), theta);
        let rz = axis_angle(&Vec3::z(), psi);
        let r = euler_zyx(phi, theta, psi);
        assert!((r - rz * ry * rx).norm() < 1e-15);
        assert!((r.transpose() * r - Mat3::identity()).norm() < 1e-15);
    }

    #[test]
    fn coordinate_rotation_is_axis_angle_transposed() {
        let q: f64 = 0.83;
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let axis = Vec3::ith(k, sign);
                let e = coordinate_rotation_tr(k, sign, [q.sin(), q.cos()]);
                assert!((e - axis_angle(&axis, q).transpose()).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn skew_is_cross_product() {
        let a = Vec3::new(1.0, -2.0, 0.5);
        let b = Vec3::new(0.3, 0.7, -1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}
