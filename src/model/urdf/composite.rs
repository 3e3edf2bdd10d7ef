//! Rigid parts welded together (URDF `fixed` joints): total mass, centre of mass and inertia
//! about that centre by the parallel-axis theorem.

use crate::spatial::{Mat3, Transform, Vec3};

/// A rigid part in a common frame: mass, centre of mass, inertia about its centre of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(in crate::model) struct Part {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: Vec3<f64>,
    /// Inertia about the centre of mass (kg·m²).
    pub inertia: Mat3<f64>,
}

impl Part {
    /// The part given in a frame C, expressed in frame T, where `c_x_t` is `C_X_T`:
    /// centre `p + R c`, inertia `R I Rᵀ` with `R` = C's axes in T (symmetrised against
    /// rounding; exact when `R` is the identity).
    pub fn in_frame(&self, c_x_t: &Transform<f64>) -> Part {
        let r = c_x_t.orientation();
        let i = r * self.inertia * r.transpose();
        Part {
            mass: self.mass,
            com: c_x_t.point_to_parent(&self.com),
            inertia: (i + i.transpose()) * 0.5,
        }
    }

    fn is_void(&self) -> bool {
        self.mass == 0.0 && self.inertia == Mat3::zeros()
    }
}

/// The composite of `parts` (all in one frame): `M = Σ mₖ`, `c = Σ mₖ cₖ / M`,
/// `I = Σ [Iₖ + mₖ (|dₖ|² 1 − dₖ dₖᵀ)]` with `dₖ = cₖ − c`. A single non-void part (mass or
/// inertia non-zero) is returned unchanged, bit for bit; none gives a zero part at the origin.
pub(in crate::model) fn combine(parts: &[Part]) -> Part {
    let solid: Vec<&Part> = parts.iter().filter(|p| !p.is_void()).collect();
    match solid.as_slice() {
        [] => Part {
            mass: 0.0,
            com: Vec3::zeros(),
            inertia: Mat3::zeros(),
        },
        [one] => **one,
        _ => {
            let mass: f64 = solid.iter().map(|p| p.mass).sum();
            let com = if mass > 0.0 {
                solid.iter().map(|p| p.com * p.mass).sum::<Vec3<f64>>() / mass
            } else {
                Vec3::zeros()
            };
            let inertia = solid
                .iter()
                .map(|p| {
                    let d = p.com - com;
                    p.inertia + (Mat3::identity() * d.norm_squared() - d * d.transpose()) * p.mass
                })
                .sum();
            Part { mass, com, inertia }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::SpatialInertia;

    #[test]
    fn composite_matches_sum_of_spatial_inertias() {
        let a = Part {
            mass: 0.3,
            com: Vec3::new(0.1, -0.2, 0.05),
            inertia: Mat3::new(2e-3, 1e-4, 0.0, 1e-4, 3e-3, -2e-4, 0.0, -2e-4, 4e-3),
        };
        let b = Part {
            mass: 1.1,
            com: Vec3::new(-0.3, 0.0, 0.4),
            inertia: Mat3::from_diagonal(&Vec3::new(1e-2, 2e-2, 1.5e-2)),
        };
        let c = combine(&[a, b]);
        let sum = SpatialInertia::from_com(a.mass, a.com, a.inertia)
            + SpatialInertia::from_com(b.mass, b.com, b.inertia);
        let whole = SpatialInertia::from_com(c.mass, c.com, c.inertia);
        assert!((whole.mass - sum.mass).abs() < 1e-15);
        assert!((whole.h - sum.h).norm() < 1e-15);
        assert!((whole.rot - sum.rot).norm() < 1e-15);
    }
}
