//! Rotor allocation with saturation, generic over the scalar type.

use nalgebra::Vector3;

use super::rotor_set::{MAX_ROTORS, RotorSet};
use crate::scalar::Scalar;

/// Result of allocating a commanded wrench to the rotors: rotor forces and speeds after
/// saturation, and the wrench they actually produce. Fixed capacity, no heap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation<T: Scalar> {
    /// Number of rotors n; entries beyond `n` of the arrays are zero.
    pub n: usize,
    /// Rotor forces before the clamp, `B⁺ [U1, tau]` (N).
    pub force_unclamped: [T; MAX_ROTORS],
    /// Rotor forces after the clamp `0 ≤ F_i ≤ k_T w_max²` (N).
    pub force: [T; MAX_ROTORS],
    /// Rotor speeds `w_i = sqrt(F_i / k_T)` (rad/s).
    pub speed: [T; MAX_ROTORS],
    /// Whether rotor i hit a limit (its force then carries no derivative).
    pub saturated: [bool; MAX_ROTORS],
    /// Produced body force `Σ F_i a_i` (N, body axes).
    pub body_force: Vector3<T>,
    /// Produced body torque about the centre of mass (N·m, body axes).
    pub body_torque: Vector3<T>,
}

impl<T: Scalar> Allocation<T> {
    /// The produced wrench `[U1, tau_x, tau_y, tau_z]`, U1 the thrust along body z.
    pub fn wrench(&self) -> [T; 4] {
        [
            self.body_force.z,
            self.body_torque.x,
            self.body_torque.y,
            self.body_torque.z,
        ]
    }
    /// The saturated rotor forces `F_1 … F_n`.
    pub fn forces(&self) -> &[T] {
        &self.force[..self.n]
    }
    /// The rotor speeds `w_1 … w_n`.
    pub fn speeds(&self) -> &[T] {
        &self.speed[..self.n]
    }
    /// Whether any rotor is at a limit.
    pub fn any_saturated(&self) -> bool {
        self.saturated[..self.n].iter().any(|&s| s)
    }
}

/// The wrench the rotors produce for a commanded `[U1, tau]` after the saturation clamp, as
/// [`RotorSet::produced_wrench`] computes it for the closed loop's right-hand side: the same
/// values as [`Allocation`]'s, without the per-rotor forces and speeds in `T`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProducedWrench<T: Scalar> {
    /// Produced body force `Σ F_i a_i` (N, body axes).
    pub body_force: Vector3<T>,
    /// Produced body torque about the centre of mass (N·m, body axes).
    pub body_torque: Vector3<T>,
    /// Rotor forces after the clamp, real parts (N); entries beyond n are zero.
    pub force: [f64; MAX_ROTORS],
    /// Whether any rotor is at a limit.
    pub saturated: bool,
}

impl RotorSet {
    /// Rotor forces (no clamp) that produce the wrench `[U1, tau_x, tau_y, tau_z]`:
    /// `F = B⁺ wrench` (the exact inverse of eq. (4) for the paper's quad, least-norm for
    /// more rotors). Entries beyond n are zero.
    pub fn forces_for_wrench<T: Scalar>(&self, wrench: &[T; 4]) -> [T; MAX_ROTORS] {
        let mut f = [T::zero(); MAX_ROTORS];
        for (fi, row) in f.iter_mut().zip(self.b_pinv.iter()).take(self.len()) {
            *fi = wrench[0] * row[0] + wrench[1] * row[1] + wrench[2] * row[2] + wrench[3] * row[3];
        }
        f
    }

    /// Body force and torque (body axes, about the centre of mass) of rotor forces
    /// `forces[..n]`: `Σ F_i a_i` and `Σ F_i (r_i × a_i + s_i (k_Q/k_T) a_i)`.
    pub fn wrench_of_forces<T: Scalar>(&self, forces: &[T]) -> (Vector3<T>, Vector3<T>) {
        let mut force = Vector3::zeros();
        let mut torque = Vector3::zeros();
        for ((&fi, dir), arm) in forces
            .iter()
            .zip(self.force_dir.iter())
            .zip(self.torque_arm.iter())
            .take(self.len())
        {
            // the geometry stays f64: f64 × dual products are cheaper than dual × dual
            force += Vector3::new(fi * dir.x, fi * dir.y, fi * dir.z);
            torque += Vector3::new(fi * arm.x, fi * arm.y, fi * arm.z);
        }
        (force, torque)
    }

    /// Body force and torque produced by rotors turning at `speeds[..n]`: `F_i = k_T w_i²`
    /// (used with the motor lag, where the speeds are states).
    pub fn wrench_of_speeds<T: Scalar>(&self, speeds: &[T]) -> (Vector3<T>, Vector3<T>) {
        let mut f = [T::zero(); MAX_ROTORS];
        for (fi, &w) in f.iter_mut().zip(speeds.iter()).take(self.len()) {
            *fi = w * w * self.k_t();
        }
        self.wrench_of_forces(&f[..self.len()])
    }

    /// The produced wrench of [`RotorSet::allocate`], cheaply: the rotor forces
    /// `F = B⁺ [u1, tau]` are formed on the real parts only, and while no rotor reaches a limit
    /// the produced wrench is the command itself, `B F = B B⁺ [u1, tau] = [u1, tau]` (B has
    /// full row rank), plus the lateral force `(D B⁺)_xy [u1, tau]` of tilted rotors (`D` the
    /// rotor axes; zero for upright ones). This equals [`Allocation`]'s wrench up to round-off
    /// and differentiates the same way; with a rotor at a limit it is [`RotorSet::allocate`]'s.
    #[inline(always)]
    pub fn produced_wrench<T: Scalar>(&self, u1: T, tau: &Vector3<T>) -> ProducedWrench<T> {
        let n = self.len();
        let f_max = self.f_max();
        let force = self.forces_for_wrench(&[u1.val(), tau.x.val(), tau.y.val(), tau.z.val()]);
        if !force[..n].iter().all(|&f| f > 0.0 && f < f_max) {
            // allocate's clamp and wrench, without the rotor speeds
            let (force, saturated) =
                self.clamp_forces(&self.forces_for_wrench(&[u1, tau.x, tau.y, tau.z]));
            let (body_force, body_torque) = self.wrench_of_forces(&force[..n]);
            return ProducedWrench {
                body_force,
                body_torque,
                force: force.map(|f| f.val()),
                saturated: saturated[..n].iter().any(|&s| s),
            };
        }
        let w = [u1, tau.x, tau.y, tau.z];
        let lateral =
            |row: &[f64; 4]| w[0] * row[0] + w[1] * row[1] + w[2] * row[2] + w[3] * row[3];
        let (fx, fy) = match &self.lateral {
            Some([gx, gy]) => (lateral(gx), lateral(gy)),
            None => (T::zero(), T::zero()),
        };
        ProducedWrench {
            body_force: Vector3::new(fx, fy, u1),
            body_torque: *tau,
            force,
            saturated: false,
        }
    }

    /// Allocation with saturation: from the commanded thrust `u1` along body z and
    /// body torque `tau`, the rotor forces `F = B⁺ [u1, tau]`, clamped to
    /// `0 ≤ F_i ≤ k_T w_max²`, the speeds `w_i = sqrt(F_i / k_T)` and the wrench actually
    /// produced.
    ///
    /// For dual numbers the clamp compares real parts; a clamped force is a constant (zero
    /// derivative). A zero force gives `w = 0` with zero derivative (never the infinite slope
    /// of `sqrt` at 0).
    pub fn allocate<T: Scalar>(&self, u1: T, tau: &Vector3<T>) -> Allocation<T> {
        let n = self.len();
        let force_unclamped = self.forces_for_wrench(&[u1, tau.x, tau.y, tau.z]);
        let (force, saturated) = self.clamp_forces(&force_unclamped);
        let mut speed = [T::zero(); MAX_ROTORS];
        for (w, &f) in speed.iter_mut().zip(&force).take(n) {
            if f.val() > 0.0 {
                *w = (f / self.k_t()).sqrt();
            }
        }
        let (body_force, body_torque) = self.wrench_of_forces(&force[..n]);
        Allocation {
            n,
            force_unclamped,
            force,
            speed,
            saturated,
            body_force,
            body_torque,
        }
    }

    /// The clamp `0 ≤ F_i ≤ k_T w_max²` of rotor forces `f[..n]`, and which
    /// rotors are beyond a limit. For dual numbers the comparisons use the real parts and a
    /// clamped force is a constant.
    #[inline(always)]
    fn clamp_forces<T: Scalar>(
        &self,
        f: &[T; MAX_ROTORS],
    ) -> ([T; MAX_ROTORS], [bool; MAX_ROTORS]) {
        let f_max = self.f_max();
        let mut force = [T::zero(); MAX_ROTORS];
        let mut saturated = [false; MAX_ROTORS];
        for ((fc, sat), &f) in force.iter_mut().zip(&mut saturated).zip(f).take(self.len()) {
            (*fc, *sat) = if f.val() <= 0.0 {
                (T::zero(), f.val() < 0.0)
            } else if f.val() >= f_max {
                (T::c(f_max), f.val() > f_max)
            } else {
                (f, false)
            };
        }
        (force, saturated)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cheap produced wrench equals the one of the full allocation (round-off), for
    /// upright and tilted layouts, inside and at the limits.
    #[test]
    fn produced_wrench_matches_allocate() {
        let mut tilted: Vec<_> = RotorSet::paper_default().rotors().to_vec();
        tilted[1].axis = [1.0, 0.0, 1.0];
        let sets = [
            RotorSet::paper_default(),
            RotorSet::hexa(0.225, 1.0792e-5, 1.8992e-7, 1000.0).unwrap(),
            RotorSet::new(tilted, 1.0792e-5, 1.8992e-7, 1000.0, None).unwrap(),
        ];
        let cmds = [
            (9.6, [0.01, -0.02, 0.003]),
            (4.0, [0.0, 1.0, 0.0]),
            (100.0, [0.0, 0.0, 0.0]),
        ];
        for set in &sets {
            assert_eq!(set.lateral.is_some(), set.rotors()[1].axis[0] != 0.0);
            for (u1, t) in cmds {
                let tau = Vector3::from(t);
                let a = set.allocate(u1, &tau);
                let p = set.produced_wrench(u1, &tau);
                assert_eq!(p.saturated, a.any_saturated());
                assert!((p.body_force - a.body_force).norm() < 1e-12);
                assert!((p.body_torque - a.body_torque).norm() < 1e-12);
                for i in 0..set.len() {
                    assert!((p.force[i] - a.force[i]).abs() < 1e-12);
                }
            }
        }
    }
}
