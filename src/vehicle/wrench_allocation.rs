//! The 6-row allocation of any rotor layout: the body force and torque of unit thrusts, and
//! the allocation of a commanded body wrench within the thrust bounds, generic over the scalar.
//!
//! Column i of the 6×n matrix `A` is `[a_i; r_i × a_i + s_i (k_Q/k_T) a_i]`, the wrench of a
//! unit thrust of rotor i. A layout is fully actuated when `A` has rank 6: then every body
//! force and torque near hover is reachable, and the vehicle can push sideways without tilting.

use nalgebra::{DMatrix, Matrix6, SMatrix, Vector3};

use super::rotor_set::{MAX_ROTORS, RotorSet};
use crate::scalar::Scalar;

/// The normal matrix of the bounded least squares, one row and column per rotor slot.
type Square = SMatrix<f64, MAX_ROTORS, MAX_ROTORS>;

/// Relative size below which an eigenvalue of `A Aᵀ` counts as zero (rank test).
const RANK_TOLERANCE: f64 = 1e-10;

/// Result of allocating a commanded body wrench (force and torque) to the rotors within
/// their bounds. Fixed capacity, no heap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchAllocation<T: Scalar> {
    /// Number of rotors n; entries beyond `n` of the arrays are zero.
    pub n: usize,
    /// Rotor forces within `0 ≤ F_i ≤ k_T w_max²` (N).
    pub force: [T; MAX_ROTORS],
    /// Whether rotor i is held at a limit (its force then carries no derivative).
    pub saturated: [bool; MAX_ROTORS],
    /// Produced body force `Σ F_i a_i` (N, body axes).
    pub body_force: Vector3<T>,
    /// Produced body torque about the centre of mass (N·m, body axes).
    pub body_torque: Vector3<T>,
}

impl<T: Scalar> WrenchAllocation<T> {
    /// The rotor forces `F_1 … F_n`.
    pub fn forces(&self) -> &[T] {
        &self.force[..self.n]
    }
    /// Whether any rotor is at a limit.
    pub fn any_saturated(&self) -> bool {
        self.saturated[..self.n].iter().any(|&s| s)
    }
}

/// Entry `(r, i)` of the 6×n allocation from the rotors' unit axes and torque arms.
fn entry(force_dir: &[Vector3<f64>], torque_arm: &[Vector3<f64>], r: usize, i: usize) -> f64 {
    if r < 3 {
        force_dir[i][r]
    } else {
        torque_arm[i][r - 3]
    }
}

/// Least-norm right inverse `Aᵀ (A Aᵀ)⁻¹` of the 6×n allocation, `None` when its rank is below
/// 6 (scale-free test on the eigenvalues of `A Aᵀ`).
pub(super) fn full_pseudo_inverse(
    force_dir: &[Vector3<f64>; MAX_ROTORS],
    torque_arm: &[Vector3<f64>; MAX_ROTORS],
    n: usize,
) -> Option<[[f64; 6]; MAX_ROTORS]> {
    let a = |r: usize, i: usize| entry(force_dir, torque_arm, r, i);
    let gram = Matrix6::from_fn(|r, c| (0..n).map(|i| a(r, i) * a(c, i)).sum::<f64>());
    let eig = gram.symmetric_eigenvalues();
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &e| {
        (lo.min(e), hi.max(e))
    });
    if n < 6 || !(hi > 0.0 && lo > RANK_TOLERANCE * hi) {
        return None;
    }
    let inv = gram.try_inverse()?;
    let mut p = [[0.0; 6]; MAX_ROTORS];
    for (i, row) in p.iter_mut().enumerate().take(n) {
        for (c, pc) in row.iter_mut().enumerate() {
            *pc = (0..6).map(|r| a(r, i) * inv[(r, c)]).sum();
        }
    }
    Some(p)
}

impl RotorSet {
    /// The 6×n allocation matrix `A`: `[force; torque] = A [F_1 … F_n]ᵀ`, column i the body
    /// force `a_i` and torque `r_i × a_i + s_i (k_Q/k_T) a_i` of a unit thrust of rotor i.
    pub fn full_allocation_matrix(&self) -> DMatrix<f64> {
        let n = self.len();
        DMatrix::from_fn(6, n, |r, c| entry(&self.force_dir, &self.torque_arm, r, c))
    }

    /// The rank of the 6×n allocation matrix (6: fully actuated).
    pub fn full_allocation_rank(&self) -> usize {
        let a = self.full_allocation_matrix();
        let s = a.singular_values();
        let top = s.iter().fold(0.0f64, |m, &v| m.max(v));
        s.iter()
            .filter(|&&v| v > RANK_TOLERANCE.sqrt() * top)
            .count()
    }

    /// Whether the rotors produce every body force and torque: the 6×n allocation has rank 6.
    pub fn fully_actuated(&self) -> bool {
        self.a_pinv.is_some()
    }

    /// Weights of the allocation's least squares, per wrench row: 1 on the force (N), `1/ℓ²`
    /// on the torque (N·m), ℓ the mean distance of the rotors from the centre of mass, so that
    /// a torque error counts as much as the force at a rotor that would make it.
    fn wrench_weights(&self) -> [f64; 6] {
        let n = self.len();
        let l = (0..n)
            .map(|i| Vector3::from(self.rotors()[i].position).norm())
            .sum::<f64>()
            / n as f64;
        let wt = if l > 1e-6 { 1.0 / (l * l) } else { 1.0 };
        [1.0, 1.0, 1.0, wt, wt, wt]
    }

    /// Allocation of the commanded body wrench `(force, torque)` (body axes, about the centre
    /// of mass) within the thrust bounds `0 ≤ F_i ≤ k_T w_max²`. Unsaturated, `F = A⁺ w` (the
    /// least-norm exact solution of a fully actuated layout, so the produced wrench is the
    /// command). Otherwise a bounded weighted least squares by an active set: the rotor most
    /// beyond a limit is held there and the others solved again, until all are within.
    ///
    /// For dual numbers the comparisons use the real parts and a held force is a constant.
    pub fn allocate_wrench<T: Scalar>(
        &self,
        force: &Vector3<T>,
        torque: &Vector3<T>,
    ) -> WrenchAllocation<T> {
        let n = self.len();
        let w = [force.x, force.y, force.z, torque.x, torque.y, torque.z];
        let exact = self.a_pinv.as_ref().map(|p| {
            let mut f = [T::zero(); MAX_ROTORS];
            for (fi, row) in f.iter_mut().zip(p.iter()).take(n) {
                *fi = (1..6).fold(w[0] * row[0], |acc, k| acc + w[k] * row[k]);
            }
            f
        });
        let f_max = self.f_max();
        let (force, saturated) = match exact {
            Some(f) if f[..n].iter().all(|fi| fi.val() >= 0.0 && fi.val() <= f_max) => {
                (f, [false; MAX_ROTORS])
            }
            _ => self.bounded_least_squares(&w),
        };
        let (body_force, body_torque) = self.wrench_of_forces(&force[..n]);
        WrenchAllocation {
            n,
            force,
            saturated,
            body_force,
            body_torque,
        }
    }

    /// The active-set bounded least squares of [`RotorSet::allocate_wrench`]: minimises
    /// `Σ_k W_k (A F − w)_k² + ε |F|²` (ε tiny, for uniqueness) with the held rotors at
    /// their limits; at most one rotor more is held per pass.
    fn bounded_least_squares<T: Scalar>(
        &self,
        w: &[T; 6],
    ) -> ([T; MAX_ROTORS], [bool; MAX_ROTORS]) {
        let n = self.len();
        let f_max = self.f_max();
        let mut held: [Option<f64>; MAX_ROTORS] = [None; MAX_ROTORS];
        let mut f = [T::zero(); MAX_ROTORS];
        for _ in 0..=n {
            self.solve_free(w, &held, &mut f);
            let worst = (0..n)
                .filter(|&i| held[i].is_none())
                .map(|i| {
                    let v = f[i].val();
                    let excess = (-v).max(v - f_max);
                    (i, excess, if v < 0.0 { 0.0 } else { f_max })
                })
                .filter(|&(_, excess, _)| excess > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1));
            match worst {
                Some((i, _, bound)) => held[i] = Some(bound),
                None => break,
            }
        }
        let saturated = std::array::from_fn(|i| held[i].is_some());
        (f, saturated)
    }

    /// The weighted least squares for the free rotors with the held ones at their limits:
    /// `(A_fᵀ W A_f + ε I) F_f = A_fᵀ W (w − A_h F_h)`, solved with f64 matrices so that dual
    /// numbers pass through linearly. Writes every rotor's force into `f`.
    fn solve_free<T: Scalar>(
        &self,
        w: &[T; 6],
        held: &[Option<f64>; MAX_ROTORS],
        f: &mut [T; MAX_ROTORS],
    ) {
        let n = self.len();
        let a = |r: usize, i: usize| entry(&self.force_dir, &self.torque_arm, r, i);
        let weights = self.wrench_weights();
        let free = |i: usize| i < n && held[i].is_none();
        let mut m = Square::identity();
        for i in (0..n).filter(|&i| free(i)) {
            for j in (0..n).filter(|&j| free(j)) {
                m[(i, j)] = (0..6).map(|r| a(r, i) * weights[r] * a(r, j)).sum();
            }
        }
        let scale = (0..n).filter(|&i| free(i)).map(|i| m[(i, i)]).sum::<f64>();
        for i in (0..n).filter(|&i| free(i)) {
            m[(i, i)] += 1e-12 * scale.max(1.0);
        }
        let inv = m
            .cholesky()
            .map(|c| c.inverse())
            .unwrap_or_else(Square::zeros);
        let mut r = *w;
        for (j, bound) in held.iter().enumerate().take(n) {
            if let Some(b) = bound {
                for (k, rk) in r.iter_mut().enumerate() {
                    *rk -= a(k, j) * b;
                }
            }
        }
        let g: [T; MAX_ROTORS] = std::array::from_fn(|j| {
            if free(j) {
                (1..6).fold(r[0] * (a(0, j) * weights[0]), |acc, k| {
                    acc + r[k] * (a(k, j) * weights[k])
                })
            } else {
                T::zero()
            }
        });
        for (i, fi) in f.iter_mut().enumerate().take(n) {
            *fi = match held[i] {
                Some(b) => T::c(b),
                None => (0..n)
                    .filter(|&j| free(j))
                    .fold(T::zero(), |acc, j| acc + g[j] * inv[(i, j)]),
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bounded allocation keeps every thrust within its limits and, for a wrench beyond
    /// reach, holds the rotors that saturate.
    #[test]
    fn saturating_wrench_stays_within_bounds() {
        let r = RotorSet::hexa_tilted(0.225, 0.5, 1.0792e-5, 1.8992e-7, 1000.0).unwrap();
        let big = r.allocate_wrench(&Vector3::new(20.0, 0.0, 10.0), &Vector3::zeros());
        assert!(big.any_saturated());
        assert!(
            big.forces()
                .iter()
                .all(|&f| (0.0..=r.f_max() + 1e-12).contains(&f))
        );
        // the produced force still points the commanded way
        assert!(big.body_force.x > 1.0 && big.body_force.z > 1.0);
    }
}
