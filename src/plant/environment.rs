//! What the plant touches besides the paper's wall: surfaces of any shape, further contact
//! frames of the arm, and the vehicle's own geometry checked for collisions.

use crate::environment::Surface;
use crate::error::{Error, Result};
use crate::model::Model;

/// Default radius of a rotor disc (m), for the collision check.
pub const DEFAULT_ROTOR_RADIUS: f64 = 0.1;

/// Default size of the base box (m): 0.2 × 0.2 × 0.1, centred at the body origin.
pub const DEFAULT_BASE_SIZE: [f64; 3] = [0.2, 0.2, 0.1];

/// The vehicle's shape for the collision check: a disc of `rotor_radius` at each rotor hub in
/// its rotor plane, and the base as a box of `base_size` (full side lengths, body axes)
/// centred at the body origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleGeometry {
    /// Rotor disc radius (m).
    pub rotor_radius: f64,
    /// Base box side lengths (m).
    pub base_size: [f64; 3],
}

impl Default for VehicleGeometry {
    fn default() -> Self {
        Self {
            rotor_radius: DEFAULT_ROTOR_RADIUS,
            base_size: DEFAULT_BASE_SIZE,
        }
    }
}

impl VehicleGeometry {
    /// Checks the sizes are finite and positive; errors name `rotors.radius` or `base.size`.
    pub fn validate(&self) -> Result<()> {
        let r = self.rotor_radius;
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::input(
                "rotors.radius",
                format!("must be finite and > 0, got {r}"),
            ));
        }
        if self.base_size.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(Error::input(
                "base.size",
                format!("must be finite and > 0, got {:?}", self.base_size),
            ));
        }
        Ok(())
    }
}

/// Surfaces, contact points and vehicle geometry; the default (none, the tip only, the
/// default geometry) leaves a plant as the paper's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Environment {
    /// The surfaces (`[[surfaces]]`), each touched by every contact point and, unless
    /// tip-only, checked against the vehicle.
    pub surfaces: Vec<Surface>,
    /// The frames that touch the surfaces (`contact.points`); empty: the tip only.
    pub contact_points: Vec<String>,
    /// The vehicle's collision geometry.
    pub vehicle: VehicleGeometry,
}

impl Environment {
    /// The model's frames named in `contact_points` other than the tip (`tip_frame`), once
    /// each; errors name `contact.points`.
    pub(super) fn contact_frames(&self, model: &Model, tip_frame: usize) -> Result<Vec<usize>> {
        let mut frames = Vec::new();
        for name in &self.contact_points {
            let i = model.frame_index(name).ok_or_else(|| {
                let known: Vec<&str> = model.frames.iter().map(|f| f.name.as_str()).collect();
                Error::input(
                    "contact.points",
                    format!("no frame named \"{name}\" (frames: {})", known.join(", ")),
                )
            })?;
            if i != tip_frame && !frames.contains(&i) {
                frames.push(i);
            }
        }
        Ok(frames)
    }

    /// Whether any surface is checked against the vehicle.
    pub fn checks_collisions(&self) -> bool {
        self.surfaces.iter().any(|s| !s.tip_only())
    }
}
