//! Checks shared by the model-file and URDF readers: joint axes and joint-frame orientations.

use crate::error::{Error, Result};
use crate::model::Warning;
use crate::spatial::{Mat3, Vec3, euler_zyx};

/// Axes within this distance of unit length are kept bit for bit; others are normalised.
const UNIT_TOLERANCE: f64 = 1e-9;

/// A finite 3-vector from an array, or an error naming `field`.
pub(in crate::model) fn finite3(field: &str, v: [f64; 3]) -> Result<Vec3<f64>> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vec3::from(v))
    } else {
        Err(Error::input(field, format!("must be finite (got {v:?})")))
    }
}

/// A joint axis as a unit vector: a zero (or non-finite) axis is an error; an axis within
/// 1e-9 of unit length is kept as given; any other length is normalised with a warning.
pub(in crate::model) fn unit_axis(
    field: &str,
    v: [f64; 3],
    warnings: &mut Vec<Warning>,
) -> Result<Vec3<f64>> {
    let a = finite3(field, v)?;
    let n = a.norm();
    if n <= 1e-12 {
        return Err(Error::input(
            field,
            format!("must be a non-zero direction (got {v:?})"),
        ));
    }
    if (n - 1.0).abs() <= UNIT_TOLERANCE {
        return Ok(a);
    }
    warnings.push(Warning {
        field: field.to_string(),
        message: format!("axis {v:?} has length {n}; normalised to unit length"),
    });
    Ok(a / n)
}

/// The joint-to-parent rotation of roll, pitch, yaw (URDF): `Rz(yaw) Ry(pitch) Rx(roll)`.
pub(in crate::model) fn rpy_rotation(field: &str, rpy: [f64; 3]) -> Result<Mat3<f64>> {
    let [r, p, y] = finite3(field, rpy)?.into();
    Ok(euler_zyx(r, p, y))
}

/// A rotation matrix given by rows: finite, orthonormal to 1e-9 and right-handed.
pub(in crate::model) fn rotation_matrix(field: &str, rows: [[f64; 3]; 3]) -> Result<Mat3<f64>> {
    if !rows.iter().flatten().all(|x| x.is_finite()) {
        return Err(Error::input(field, "must be finite (got NaN or infinity)"));
    }
    let m = Mat3::from_fn(|i, j| rows[i][j]);
    let err = (m.transpose() * m - Mat3::identity()).abs().max();
    if err > 1e-9 || m.determinant() < 0.0 {
        return Err(Error::input(
            field,
            format!(
                "must be a rotation matrix (orthonormal, determinant +1); |RᵀR − 1| = {err:e}, det = {}",
                m.determinant()
            ),
        ));
    }
    Ok(m)
}
