//! The vehicle's own geometry against the surfaces: rotor discs and the base box, for the
//! collision events of a run and the environments' termination.

use nalgebra::Vector3;

use super::Environment;
use crate::environment::Surface;
use crate::spatial::{Mat3, euler_zyx};
use crate::vehicle::RotorSet;

/// A part of the vehicle that can hit a surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The disc of rotor i (0-based; named 1-based, "rotor 2").
    Rotor(usize),
    /// The base box.
    Base,
}

impl std::fmt::Display for Part {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Part::Rotor(i) => write!(f, "rotor {}", i + 1),
            Part::Base => write!(f, "base"),
        }
    }
}

impl Environment {
    /// The parts of a vehicle flown by `rotors` checked for collisions: every rotor disc and
    /// the base, when any surface is not tip-only; none otherwise.
    pub fn collision_parts(&self, rotors: &RotorSet) -> Vec<Part> {
        if !self.checks_collisions() {
            return Vec::new();
        }
        let mut parts: Vec<Part> = (0..rotors.len()).map(Part::Rotor).collect();
        parts.push(Part::Base);
        parts
    }

    /// The clearance of `part` of a vehicle flown by `rotors` at the model state `x` (m): the smallest signed distance of
    /// its points from the surfaces that are not tip-only (negative: it is inside one;
    /// +∞ without such a surface). The event function of a collision.
    pub fn clearance(&self, rotors: &RotorSet, x: &[f64], part: Part) -> f64 {
        let pos = Vector3::new(x[3], x[4], x[5]);
        let rot = euler_zyx(x[0], x[1], x[2]);
        self.surfaces
            .iter()
            .filter(|s| !s.tip_only())
            .map(|s| match part {
                Part::Rotor(i) => self.disc_clearance(s, &pos, &rot, rotors, i),
                Part::Base => self.base_clearance(s, &pos, &rot),
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// A rotor disc's distance: of its hub and of its rim point toward the surface (the rim
    /// point against the surface's normal at the hub, projected into the rotor plane; exact
    /// for planes and spheres).
    fn disc_clearance(
        &self,
        s: &Surface,
        pos: &Vector3<f64>,
        rot: &Mat3<f64>,
        rotors: &RotorSet,
        i: usize,
    ) -> f64 {
        let r = &rotors.rotors()[i];
        let hub = pos + rot * Vector3::from(r.position);
        let axis = rot * Vector3::from(r.axis);
        let n = s.normal(&hub);
        let toward = -(n - axis * n.dot(&axis));
        let mut d = s.distance(&hub);
        let len = toward.norm();
        if len > 1e-12 {
            let rim = hub + toward * (self.vehicle.rotor_radius / len);
            d = d.min(s.distance(&rim));
        }
        d
    }

    /// The base box's distance: of its eight corners and of its point nearest the surface
    /// point closest to its centre (exact for planes).
    fn base_clearance(&self, s: &Surface, pos: &Vector3<f64>, rot: &Mat3<f64>) -> f64 {
        let h = self.vehicle.base_size.map(|a| 0.5 * a);
        let mut d = f64::INFINITY;
        for k in 0..8 {
            let sign = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
            let corner = Vector3::new(sign(0) * h[0], sign(1) * h[1], sign(2) * h[2]);
            d = d.min(s.distance(&(pos + rot * corner)));
        }
        let foot = pos - s.normal(pos) * s.distance(pos);
        let local = rot.transpose() * (foot - pos);
        let clamped = Vector3::from_fn(|i, _| local[i].clamp(-h[i], h[i]));
        d.min(s.distance(&(pos + rot * clamped)))
    }
}
