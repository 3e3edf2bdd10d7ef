//! Featherstone spatial algebra, generic over the scalar.
//!
//! Motion vectors ([`Motion`], twists and spatial accelerations) and force vectors
//! ([`Force`], wrenches) are stored as an angular and a linear 3-vector, angular part first,
//! which is also the order of the paper's quasi-velocity `[p, q, r, u, v, w]` (eq. 2).
//! [`Transform`] is a Plücker coordinate transform `B_X_A`, [`SpatialInertia`] a rigid body's
//! inertia about a frame origin. Conventions follow Featherstone, *Rigid Body Dynamics
//! Algorithms* (2008), ch. 2.

mod exponential;
mod force;
mod inertia;
mod motion;
pub mod products;
mod rotation;
mod transform;
pub mod trig;

pub use exponential::{euler_zyx_angles, se3_exp_step, se3_log};
pub use force::Force;
pub use inertia::SpatialInertia;
pub use motion::Motion;
pub use rotation::{CoordinateRotation, axis_angle, euler_zyx, euler_zyx_from_sin_cos, skew};
pub use transform::Transform;

/// 3-vector of scalars.
pub type Vec3<T> = nalgebra::Vector3<T>;
/// 3×3 matrix of scalars.
pub type Mat3<T> = nalgebra::Matrix3<T>;
