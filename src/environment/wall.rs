//! A plane wall fixed in the world.

use nalgebra::Vector3;

use super::contact::ContactLaw;
use crate::error::{Error, Result};
use crate::scalar::Scalar;

/// Paper §5: wall stiffness k_e (N/m).
pub const PAPER_WALL_STIFFNESS: f64 = 100.0;

/// A plane fixed in the world, given by a point on it and its unit normal pointing out of the
/// wall into free space, with stiffness `k_e`, optional normal damping `d` and optional
/// Coulomb friction coefficient `mu` (paper eq. 18).
///
/// Fields are private so that a wall always holds validated values; build with [`Wall::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall {
    point: [f64; 3],
    normal: [f64; 3],
    law: ContactLaw,
}

impl Wall {
    /// A frictionless, undamped wall through `point` with outward `normal` (normalised) and
    /// stiffness `k_e ≥ 0`. Errors name the field: `point` or `normal` not finite, `normal`
    /// zero, `stiffness` negative or not finite.
    pub fn new(point: [f64; 3], normal: [f64; 3], stiffness: f64) -> Result<Self> {
        if point.iter().any(|x| !x.is_finite()) {
            return Err(Error::input(
                "point",
                format!("must be finite, got {point:?}"),
            ));
        }
        let n = Vector3::from(normal);
        let norm = n.norm();
        if !norm.is_finite() {
            return Err(Error::input(
                "normal",
                format!("must be finite, got {normal:?}"),
            ));
        }
        if norm < 1e-12 {
            return Err(Error::input(
                "normal",
                format!("must be non-zero, got {normal:?}"),
            ));
        }
        Ok(Wall {
            point,
            normal: unit_fixed_point(n / norm).into(),
            law: ContactLaw::new(stiffness)?,
        })
    }

    /// The paper's wall: plane `x = x_wall` facing −x (the vehicle approaches from smaller x),
    /// k_e = 100 N/m.
    pub fn paper(x_wall: f64) -> Result<Self> {
        Wall::new([x_wall, 0.0, 0.0], [-1.0, 0.0, 0.0], PAPER_WALL_STIFFNESS)
    }

    /// The same wall (damping and friction kept) with stiffness `k_e ≥ 0` (N/m).
    pub fn with_stiffness(mut self, stiffness: f64) -> Result<Self> {
        self.law = self.law.with_stiffness(stiffness)?;
        Ok(self)
    }

    /// The same wall (stiffness, damping and friction kept) moved to pass through `point`.
    pub fn with_point(mut self, point: [f64; 3]) -> Result<Self> {
        if point.iter().any(|x| !x.is_finite()) {
            return Err(Error::input(
                "point",
                format!("must be finite, got {point:?}"),
            ));
        }
        self.point = point;
        Ok(self)
    }

    /// The same wall with normal damping `d ≥ 0` (N·s/m).
    pub fn with_damping(mut self, damping: f64) -> Result<Self> {
        self.law = self.law.with_damping(damping)?;
        Ok(self)
    }

    /// The same wall with Coulomb friction coefficient `mu ≥ 0`, regularised below the
    /// tangential speed `v_eps > 0` (m/s; [`super::DEFAULT_FRICTION_VELOCITY`] is a sensible
    /// choice).
    pub fn with_friction(mut self, mu: f64, v_eps: f64) -> Result<Self> {
        self.law = self.law.with_friction(mu, v_eps)?;
        Ok(self)
    }

    /// A point on the wall (world, m).
    pub fn point(&self) -> [f64; 3] {
        self.point
    }
    /// Unit normal out of the wall into free space (world).
    pub fn normal(&self) -> [f64; 3] {
        self.normal
    }
    /// The contact law: stiffness, damping, friction.
    pub fn law(&self) -> &ContactLaw {
        &self.law
    }
    /// Stiffness k_e (N/m).
    pub fn stiffness(&self) -> f64 {
        self.law.stiffness()
    }
    /// Normal damping d (N·s/m).
    pub fn damping(&self) -> f64 {
        self.law.damping()
    }
    /// Coulomb friction coefficient mu.
    pub fn friction(&self) -> f64 {
        self.law.friction()
    }
    /// Friction regularisation speed v_eps (m/s).
    pub fn friction_velocity(&self) -> f64 {
        self.law.friction_velocity()
    }

    /// Penetration depth `(point − tip) · n` (m): positive inside the wall, for any scalar.
    pub fn penetration<T: Scalar>(&self, tip: &Vector3<T>) -> T {
        let [p, n] = [self.point, self.normal];
        -((tip[0] - p[0]) * n[0]) - (tip[1] - p[1]) * n[1] - (tip[2] - p[2]) * n[2]
    }

    /// Event function for the integrator: the penetration depth of the tip (m); contact
    /// begins and ends where it crosses zero.
    pub fn depth(&self, tip: &[f64; 3]) -> f64 {
        self.penetration(&Vector3::from(*tip))
    }
}

/// `n` (unit to rounding) normalised again until normalising no longer changes it, so that
/// a wall written out and read back is the same wall to the last bit.
pub(crate) fn unit_fixed_point(mut n: Vector3<f64>) -> Vector3<f64> {
    for _ in 0..8 {
        let next = n / n.norm();
        if next == n {
            break;
        }
        n = next;
    }
    n
}
