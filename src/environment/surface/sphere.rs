//! A solid sphere.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{Geometry, finite, minus, norm, positive};
use crate::error::Result;
use crate::scalar::Scalar;

/// The sphere of centre `point` and `radius`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sphere {
    point: [f64; 3],
    radius: f64,
}

impl Sphere {
    /// The sphere of centre `point` and `radius > 0`; errors name the field.
    pub fn new(point: [f64; 3], radius: f64) -> Result<Self> {
        Self { point, radius }.validated()
    }
    /// Centre (world, m).
    pub fn centre(&self) -> [f64; 3] {
        self.point
    }
    /// Radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }
}

impl Geometry for Sphere {
    /// `|p − c| − r`.
    #[inline]
    fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T {
        norm(&minus(p, &self.point)) - self.radius
    }
    /// `(p − c) / |p − c|` (+z at the centre itself).
    #[inline]
    fn normal<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T> {
        let r = minus(p, &self.point);
        let len = norm(&r);
        if len.val() < 1e-15 {
            return Vector3::new(T::zero(), T::zero(), T::one());
        }
        r / len
    }
    fn validated(self) -> Result<Self> {
        finite("point", &self.point)?;
        positive("radius", self.radius)?;
        Ok(self)
    }
}
