//! A plane: the boundary of the half-space behind it.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{Geometry, constant, finite, unit};
use crate::environment::Wall;
use crate::error::Result;
use crate::scalar::Scalar;

/// The plane through `point` with outward unit `normal` (into free space).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plane {
    point: [f64; 3],
    normal: [f64; 3],
}

impl Plane {
    /// The plane through `point` with outward `normal` (normalised); errors name the field.
    pub fn new(point: [f64; 3], normal: [f64; 3]) -> Result<Self> {
        Self { point, normal }.validated()
    }
    /// The plane of a wall.
    pub fn of_wall(w: &Wall) -> Self {
        Self {
            point: w.point(),
            normal: w.normal(),
        }
    }
    /// A point on the plane (world, m).
    pub fn point(&self) -> [f64; 3] {
        self.point
    }
    /// Outward unit normal (the same everywhere).
    pub fn unit_normal(&self) -> [f64; 3] {
        self.normal
    }
}

impl Geometry for Plane {
    /// `(p − point) · n`, the same products as [`Wall::penetration`] (so a plane surface
    /// gives the wall's numbers bit for bit).
    #[inline]
    fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T {
        let [c, n] = [self.point, self.normal];
        (p[0] - c[0]) * n[0] + (p[1] - c[1]) * n[1] + (p[2] - c[2]) * n[2]
    }
    #[inline]
    fn normal<T: Scalar>(&self, _p: &Vector3<T>) -> Vector3<T> {
        constant(&self.normal)
    }
    fn validated(self) -> Result<Self> {
        finite("point", &self.point)?;
        Ok(Self {
            point: self.point,
            normal: unit("normal", self.normal)?,
        })
    }
}
