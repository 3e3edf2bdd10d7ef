//! A solid infinite cylinder (a pipe).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{Geometry, constant, finite, minus, norm, positive, unit};
use crate::error::Result;
use crate::scalar::Scalar;

/// The cylinder of `radius` about the line through `point` along the unit `axis`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cylinder {
    point: [f64; 3],
    axis: [f64; 3],
    radius: f64,
}

impl Cylinder {
    /// The cylinder about the line through `point` along `axis` (normalised), `radius > 0`;
    /// errors name the field.
    pub fn new(point: [f64; 3], axis: [f64; 3], radius: f64) -> Result<Self> {
        Self {
            point,
            axis,
            radius,
        }
        .validated()
    }
    /// A point on the axis (world, m).
    pub fn point(&self) -> [f64; 3] {
        self.point
    }
    /// Unit axis direction.
    pub fn axis(&self) -> [f64; 3] {
        self.axis
    }
    /// Radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The part of `p − point` perpendicular to the axis.
    #[inline]
    fn radial<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T> {
        let w = minus(p, &self.point);
        let u = constant::<T>(&self.axis);
        let along = w.dot(&u);
        w - u * along
    }
}

impl Geometry for Cylinder {
    /// `|radial(p)| − r`.
    #[inline]
    fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T {
        norm(&self.radial(p)) - self.radius
    }
    /// `radial(p) / |radial(p)|` (on the axis itself: a fixed direction perpendicular to it).
    #[inline]
    fn normal<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T> {
        let r = self.radial(p);
        let len = norm(&r);
        if len.val() < 1e-15 {
            let u = Vector3::from(self.axis);
            let k = u.iamin();
            let e = Vector3::from_fn(|i, _| if i == k { 1.0 } else { 0.0 });
            let n = u.cross(&e).normalize();
            return constant(&[n[0], n[1], n[2]]);
        }
        r / len
    }
    fn validated(self) -> Result<Self> {
        finite("point", &self.point)?;
        positive("radius", self.radius)?;
        Ok(Self {
            axis: unit("axis", self.axis)?,
            ..self
        })
    }
}
