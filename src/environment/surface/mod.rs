//! Surfaces of any shape fixed in the world: each kind a signed distance with an outward
//! normal (one file per kind), all pushing back through the one [`ContactLaw`].
//!
//! Adding a kind: a new file here with its geometry (a type implementing [`Geometry`] and
//! deriving serde with its file keys), and one variant plus its three match arms in
//! [`Shape`] below. The scenario files, the plant, the controller and the figures take every
//! kind through [`Surface`].

mod cuboid;
mod cylinder;
mod plane;
mod sphere;

pub use cuboid::Cuboid;
pub use cylinder::Cylinder;
pub use plane::Plane;
pub use sphere::Sphere;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::contact::{Contact, ContactLaw};
use super::wall::Wall;
use crate::error::{Error, Result};
use crate::scalar::Scalar;

/// The geometry of one surface kind, generic over the scalar so that contact forces have
/// exact derivatives.
pub trait Geometry: Sized {
    /// Signed distance of the world point `p` from the surface (m): positive outside, in
    /// free space; negative inside the solid.
    fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T;
    /// Outward unit normal at the surface point closest to `p` (world): the gradient of the
    /// distance wherever it is differentiable.
    fn normal<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T>;
    /// The same geometry checked (finite, positive sizes, non-zero directions; errors name
    /// the field) with its directions normalised.
    fn validated(self) -> Result<Self>;
}

/// The kinds of surface, by their file key `kind`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Shape {
    /// A plane (half-space behind it).
    Plane(Plane),
    /// A solid sphere.
    Sphere(Sphere),
    /// A solid infinite cylinder.
    Cylinder(Cylinder),
    /// A solid box, optionally rotated.
    Box(Cuboid),
}

impl Geometry for Shape {
    #[inline]
    fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T {
        match self {
            Shape::Plane(g) => g.distance(p),
            Shape::Sphere(g) => g.distance(p),
            Shape::Cylinder(g) => g.distance(p),
            Shape::Box(g) => g.distance(p),
        }
    }
    #[inline]
    fn normal<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T> {
        match self {
            Shape::Plane(g) => Geometry::normal(g, p),
            Shape::Sphere(g) => Geometry::normal(g, p),
            Shape::Cylinder(g) => Geometry::normal(g, p),
            Shape::Box(g) => Geometry::normal(g, p),
        }
    }
    fn validated(self) -> Result<Self> {
        Ok(match self {
            Shape::Plane(g) => Shape::Plane(g.validated()?),
            Shape::Sphere(g) => Shape::Sphere(g.validated()?),
            Shape::Cylinder(g) => Shape::Cylinder(g.validated()?),
            Shape::Box(g) => Shape::Box(g.validated()?),
        })
    }
}

/// A surface: a shape, its contact law, and whether only the arm's contact points touch it
/// (`tip_only`) or the vehicle's rotors and base are checked against it too.
///
/// Fields are private so that the shape is always validated; build with [`Surface::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    shape: Shape,
    law: ContactLaw,
    tip_only: bool,
}

/// A point's contact with a surface: the force and the outward normal at the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact<T: Scalar> {
    /// Force, normal force, depth.
    pub contact: Contact<T>,
    /// Outward unit normal at the surface point closest to the contact point (world).
    pub normal: Vector3<T>,
}

impl Surface {
    /// A surface of `shape` (validated) pushing back with `law`, checked against the vehicle.
    pub fn new(shape: Shape, law: ContactLaw) -> Result<Self> {
        Ok(Self {
            shape: shape.validated()?,
            law,
            tip_only: false,
        })
    }

    /// The plane of `wall`, with its contact law, touched by the arm only (as the paper's).
    pub fn of_wall(wall: &Wall) -> Self {
        Self {
            shape: Shape::Plane(Plane::of_wall(wall)),
            law: *wall.law(),
            tip_only: true,
        }
    }

    /// The same surface, touched by the arm only (`true`) or also checked against the
    /// vehicle's rotors and base.
    pub fn with_tip_only(mut self, tip_only: bool) -> Self {
        self.tip_only = tip_only;
        self
    }
    /// The same surface with another contact law.
    pub fn with_law(mut self, law: ContactLaw) -> Self {
        self.law = law;
        self
    }

    /// The shape.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }
    /// The contact law.
    pub fn law(&self) -> &ContactLaw {
        &self.law
    }
    /// Whether only the arm's contact points touch it.
    pub fn tip_only(&self) -> bool {
        self.tip_only
    }

    /// The surface as a circle in the world x–z plane (centre (x, z), radius), for side
    /// views: a cylinder along y, or a sphere (its outline); `None` for other surfaces.
    pub fn side_section(&self) -> Option<([f64; 2], f64)> {
        match &self.shape {
            Shape::Cylinder(c) if c.axis()[1].abs() > 1.0 - 1e-9 => {
                let p = c.point();
                Some(([p[0], p[2]], c.radius()))
            }
            Shape::Sphere(s) => {
                let p = s.centre();
                Some(([p[0], p[2]], s.radius()))
            }
            _ => None,
        }
    }

    /// Signed distance of `p` (m; positive in free space).
    #[inline]
    pub fn distance<T: Scalar>(&self, p: &Vector3<T>) -> T {
        self.shape.distance(p)
    }
    /// Outward unit normal at the surface point closest to `p`.
    #[inline]
    pub fn normal<T: Scalar>(&self, p: &Vector3<T>) -> Vector3<T> {
        self.shape.normal(p)
    }

    /// The force on a point at `p` moving with `velocity()` (called only when needed):
    /// [`ContactLaw::force`] at depth `−distance(p)` along the normal at `p`.
    #[inline]
    pub fn contact_by<T: Scalar>(
        &self,
        p: &Vector3<T>,
        velocity: impl FnOnce() -> Vector3<T>,
    ) -> SurfaceContact<T> {
        let depth = -self.distance(p);
        let n = self.normal(p);
        SurfaceContact {
            contact: self.law.force(depth, &[n[0], n[1], n[2]], velocity),
            normal: n,
        }
    }
}

/// `v` normalised; errors name `field` when `v` is not finite or zero.
pub(crate) fn unit(field: &str, v: [f64; 3]) -> Result<[f64; 3]> {
    let n = Vector3::from(v);
    let norm = n.norm();
    if !norm.is_finite() {
        return Err(Error::input(field, format!("must be finite, got {v:?}")));
    }
    if norm < 1e-12 {
        return Err(Error::input(field, format!("must be non-zero, got {v:?}")));
    }
    Ok(super::wall::unit_fixed_point(n / norm).into())
}

/// Checks that every entry of `v` is finite; errors name `field`.
pub(crate) fn finite(field: &str, v: &[f64]) -> Result<()> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(Error::input(field, format!("must be finite, got {v:?}")));
    }
    Ok(())
}

/// Checks that `x` is finite and > 0; errors name `field`.
pub(crate) fn positive(field: &str, x: f64) -> Result<()> {
    if !(x.is_finite() && x > 0.0) {
        return Err(Error::input(
            field,
            format!("must be finite and > 0, got {x}"),
        ));
    }
    Ok(())
}

/// `p − c` for a constant point `c`.
#[inline(always)]
pub(crate) fn minus<T: Scalar>(p: &Vector3<T>, c: &[f64; 3]) -> Vector3<T> {
    Vector3::new(p[0] - c[0], p[1] - c[1], p[2] - c[2])
}

/// The constant vector `v`.
#[inline(always)]
pub(crate) fn constant<T: Scalar>(v: &[f64; 3]) -> Vector3<T> {
    Vector3::new(T::c(v[0]), T::c(v[1]), T::c(v[2]))
}

/// The Euclidean length `sqrt(v · v)`, for any scalar.
#[inline(always)]
pub(crate) fn norm<T: Scalar>(v: &Vector3<T>) -> T {
    v.dot(v).sqrt()
}
