//! The environment the vehicle and its arm touch: surfaces fixed in the world (a plane wall
//! as in the paper, planes, spheres, cylinders and boxes), each a signed distance with an
//! outward normal, pushing back with a spring contact (paper eq. 18), optional damping and
//! regularised Coulomb friction.

mod contact;
pub mod surface;
mod wall;

pub use contact::{Contact, ContactLaw, DEFAULT_FRICTION_VELOCITY};
pub use surface::{Geometry, Shape, Surface, SurfaceContact};
pub use wall::{PAPER_WALL_STIFFNESS, Wall};
