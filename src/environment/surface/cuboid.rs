//! A solid box, optionally rotated.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::{Geometry, finite, minus, positive};
use crate::error::{Error, Result};
use crate::scalar::Scalar;
use crate::spatial::euler_zyx;

/// The box of centre `point` and `half_extents` along its own axes, which are the world's
/// turned by `rotation = [roll, pitch, yaw]` (rad, Z-Y-X as the vehicle's attitude).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cuboid {
    point: [f64; 3],
    half_extents: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    rotation: Option<[f64; 3]>,
    /// The box axes in world axes (columns), from `rotation`.
    #[serde(skip)]
    axes: Matrix3<f64>,
}

impl Cuboid {
    /// The box of centre `point`, `half_extents` (each > 0) and optional `rotation`; errors
    /// name the field.
    pub fn new(
        point: [f64; 3],
        half_extents: [f64; 3],
        rotation: Option<[f64; 3]>,
    ) -> Result<Self> {
        Self {
            point,
            half_extents,
            rotation,
            axes: Matrix3::identity(),
        }
        .validated()
    }
    /// Centre (world, m).
    pub fn centre(&self) -> [f64; 3] {
        self.point
    }
    /// Half the side lengths along the box axes (m).
    pub fn half_extents(&self) -> [f64; 3] {
        self.half_extents
    }
    /// The box axes in world axes (columns).
    pub fn axes(&self) -> &Matrix3<f64> {
        &self.axes
    }

    /// `p` in box axes from the centre, and per axis `|q_i| − h_i`.
    #[inline]
    fn local<T: Scalar>(&self, p: &Vector3<T>) -> (Vector3<T>, [T; 3]) {
        let w = minus(p, &self.point);
        let a = &self.axes;
        let q = Vector3::from_fn(|i, _| w[0] * a[(0, i)] + w[1] * a[(1, i)] + w[2] * a[(2, i)]);
        let d = std::array::from_fn(|i| q[i].abs() - self.half_extents[i]);
        (q, d)
    }
}

/// The index of the largest real part.
fn argmax<T: Scalar>(d: &[T; 3]) -> usize {
    (1..3).fold(0, |k, i| if d[i].val() > d[k].val() { i } else { k })
}

impl Geometry for Cuboid {
    /// Outside, the distance to the nearest box point `|max(d, 0)|`; inside, minus the
    /// distance to the nearest face `max_i d_i` (with `d_i = |q_i| − h_i` in box axes).
    #[inline]
    fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T {
        let (_, d) = self.local(p);
        let k = argmax(&d);
        if d[k].val() <= 0.0 {
            return d[k];
        }
        let mut s = T::zero();
        for di in d {
            if di.val() > 0.0 {
                s += di * di;
            }
        }
        s.sqrt()
    }
    /// The nearest face's outward normal, `sign(q_k)` times box axis k for the k of the
    /// largest `d_k` (the distance's gradient inside and in front of a face; the nearest
    /// face's off an edge or a corner).
    #[inline]
    fn normal<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T> {
        let (q, d) = self.local(p);
        let k = argmax(&d);
        let s = if q[k].val() < 0.0 { -1.0 } else { 1.0 };
        Vector3::from_fn(|i, _| T::c(s * self.axes[(i, k)]))
    }
    fn validated(self) -> Result<Self> {
        finite("point", &self.point)?;
        for (i, h) in self.half_extents.iter().enumerate() {
            positive(&format!("half_extents[{i}]"), *h).map_err(|_| {
                Error::input(
                    "half_extents",
                    format!("must be finite and > 0, got {:?}", self.half_extents),
                )
            })?;
        }
        let [roll, pitch, yaw] = self.rotation.unwrap_or([0.0; 3]);
        finite("rotation", &[roll, pitch, yaw])?;
        Ok(Self {
            axes: euler_zyx(roll, pitch, yaw),
            ..self
        })
    }
}
