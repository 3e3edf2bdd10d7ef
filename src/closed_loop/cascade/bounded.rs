//! The joint-reference rates of an arm with joint ranges as a bounded damped least-squares
//! problem:
//!
//! `min ‖J_S q̇ − v‖² + c ‖q̇ − z‖²  s.t.  lb ≤ q̇ ≤ ub`,
//!
//! z the null-space pull toward the nominal posture and `c = λ² + w` the adaptive damping plus a
//! small weight w, so the damping is measured from the pull (with no bound active the minimiser
//! is the unbounded law `z + J_S⁺ (v − J_S z)`, which is `J_S⁺ v + (I − J_S⁺ J_S) z`) and the
//! problem stays strictly convex where λ = 0. The bounds keep each reference's rate toward an
//! end of its range at most `K_ik` × the distance left. A strictly convex problem has one
//! minimiser, Lipschitz in the state, so the rates do not jump where a joint reaches or leaves
//! its bound.
//!
//! The set of joints at a bound comes from a primal active-set method in f64 (a joint leaves
//! the set when its KKT multiplier, the gradient at its bound, turns to point into the box);
//! the final rates are the reduced least squares over the free joints in the generic scalar,
//! so derivatives by automatic differentiation see the held joints' bounds and the free
//! joints' solve. (The projected Newton of the optimal-control box QP can stop a hair off a
//! bound with the joint still free when the weight is small: its line search then fails to
//! rounding.)

use super::clik::{damped_rates, task_gram};
use crate::scalar::Scalar;
use nalgebra::DMatrix;

/// The bounded least-squares problem of the joint-reference rates and its scratch.
#[derive(Clone, Debug)]
pub(crate) struct BoundedRates<T: Scalar> {
    /// Each joint's lowest rate (toward the lower end of its range), `None` if unbounded.
    pub(crate) lower: Vec<Option<T>>,
    /// Each joint's highest rate (toward the upper end of its range), `None` if unbounded.
    pub(crate) upper: Vec<Option<T>>,
    /// The bound each joint is held at in the last solution (`None`: free).
    held: Vec<Option<T>>,
    /// The f64 box QP that decides the held set.
    qp: BoxActiveSet,
    /// Its Hessian `J_Sᵀ J_S + c I`.
    hess: DMatrix<f64>,
    /// Its linear term `−(J_Sᵀ v + c z)`.
    lin: Vec<f64>,
    /// Its bounds.
    lb: Vec<f64>,
    ub: Vec<f64>,
}

impl<T: Scalar> BoundedRates<T> {
    /// The problem of `n` joints, unbounded.
    pub(crate) fn new(n: usize) -> Self {
        Self {
            lower: vec![None; n],
            upper: vec![None; n],
            held: vec![None; n],
            qp: BoxActiveSet::new(n),
            hess: DMatrix::zeros(n, n),
            lin: vec![0.0; n],
            lb: vec![0.0; n],
            ub: vec![0.0; n],
        }
    }

    /// Whether joint `k` is held at a bound in the last solution.
    #[cfg(test)]
    fn is_held(&self, k: usize) -> bool {
        self.held[k].is_some()
    }

    /// The minimiser into `rates`, for the task rows `js` (`ns × n`, row by row; the held
    /// joints' columns are zeroed on return), the task rate `v`, the weight `c` and the pull `z`
    /// (the held joints' entries zeroed on return).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve(
        &mut self,
        js: &mut [T],
        n: usize,
        ns: usize,
        v: &[T; 3],
        c: T,
        z: &mut [T],
        rates: &mut [T],
    ) {
        self.held_set(js, n, ns, v, c.val(), z);
        // the free joints' least squares with the held ones moving at their bounds
        let mut v_free = *v;
        for k in 0..n {
            if let Some(r) = self.held[k] {
                for (i, vi) in v_free.iter_mut().enumerate().take(ns) {
                    *vi -= js[i * n + k] * r;
                    js[i * n + k] = T::zero();
                }
                z[k] = T::zero();
            }
        }
        let mut a = task_gram(js, n, ns);
        for (i, row) in a.iter_mut().enumerate().take(ns) {
            row[i] += c;
        }
        damped_rates(js, n, ns, &a, &v_free, Some(z), rates);
        for (rate, held) in rates.iter_mut().zip(&self.held) {
            if let Some(r) = held {
                *rate = *r;
            }
        }
    }

    /// The held set of the box QP in f64: the joints at a bound whose multiplier (the
    /// gradient there) pushes out of the box. All joints free if the QP fails (a non-finite
    /// state).
    fn held_set(&mut self, js: &[T], n: usize, ns: usize, v: &[T; 3], c: f64, z: &[T]) {
        for k in 0..n {
            for l in 0..n {
                let s: f64 = (0..ns)
                    .map(|i| js[i * n + k].val() * js[i * n + l].val())
                    .sum();
                self.hess[(k, l)] = if k == l { s + c } else { s };
            }
            let jv: f64 = (0..ns).map(|i| js[i * n + k].val() * v[i].val()).sum();
            self.lin[k] = -(jv + c * z[k].val());
            self.lb[k] = self.lower[k].map_or(f64::NEG_INFINITY, |b| b.val());
            self.ub[k] = self.upper[k].map_or(f64::INFINITY, |b| b.val());
        }
        let solved = self.qp.solve(&self.hess, &self.lin, &self.lb, &self.ub);
        for k in 0..n {
            self.held[k] = match self.qp.at[k] {
                _ if !solved => None,
                At::Free => None,
                At::Lower => self.lower[k],
                At::Upper => self.upper[k],
            };
        }
    }
}

/// Where a variable of the box QP is: free, or held at its lower or upper bound.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum At {
    Free,
    Lower,
    Upper,
}

/// A primal active-set solver of the strictly convex box QP `min ½ xᵀ H x + linᵀ x` s.t.
/// `lb ≤ x ≤ ub`: from a feasible start, each iteration minimises over the free variables
/// with the held ones at their bounds, stepping to the first bound in the way (which joins
/// the held set) or, at the free minimiser, releasing the held variable of the most negative
/// multiplier, until every multiplier is non-negative.
#[derive(Clone, Debug)]
struct BoxActiveSet {
    x: Vec<f64>,
    at: Vec<At>,
    /// The free variables' indices and the minimiser over them.
    free: Vec<usize>,
    target: Vec<f64>,
    /// Lower Cholesky factor of `H_ff`, row-major with row stride n.
    chol: Vec<f64>,
}

impl BoxActiveSet {
    fn new(n: usize) -> Self {
        Self {
            x: vec![0.0; n],
            at: vec![At::Free; n],
            free: Vec::with_capacity(n),
            target: vec![0.0; n],
            chol: vec![0.0; n * n],
        }
    }

    /// Solves from the start 0 projected onto the box; whether it converged.
    fn solve(&mut self, h: &DMatrix<f64>, lin: &[f64], lb: &[f64], ub: &[f64]) -> bool {
        let n = self.x.len();
        for k in 0..n {
            self.x[k] = 0.0f64.max(lb[k]).min(ub[k]);
            self.at[k] = At::Free;
        }
        let scale = lin.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for _ in 0..4 * n + 8 {
            if !self.free_minimiser(h, lin) {
                return false;
            }
            if self.step_to_blocking_bound(lb, ub) {
                continue;
            }
            // at the free minimiser: release the most negative multiplier, if any
            let mut worst: Option<(usize, f64)> = None;
            for k in 0..n {
                let g: f64 = lin[k] + (0..n).map(|l| h[(k, l)] * self.x[l]).sum::<f64>();
                let mu = match self.at[k] {
                    At::Free => continue,
                    At::Lower => g,
                    At::Upper => -g,
                };
                if mu < -1e-12 * scale && worst.is_none_or(|(_, w)| mu < w) {
                    worst = Some((k, mu));
                }
            }
            match worst {
                Some((k, _)) => self.at[k] = At::Free,
                None => return true,
            }
        }
        false
    }

    /// The minimiser over the free variables, the held ones at their values, into
    /// `target` (one entry per free variable); false if `H_ff` is not positive definite.
    fn free_minimiser(&mut self, h: &DMatrix<f64>, lin: &[f64]) -> bool {
        let n = self.x.len();
        self.free.clear();
        self.free.extend((0..n).filter(|&k| self.at[k] == At::Free));
        let (f, l) = (&self.free, &mut self.chol);
        for a in 0..f.len() {
            for b in 0..=a {
                let s = h[(f[a], f[b])] - (0..b).map(|c| l[a * n + c] * l[b * n + c]).sum::<f64>();
                if a == b {
                    if !(s.is_finite() && s > 0.0) {
                        return false;
                    }
                    l[a * n + a] = s.sqrt();
                } else {
                    l[a * n + b] = s / l[b * n + b];
                }
            }
        }
        for (a, &k) in f.iter().enumerate() {
            let held: f64 = (0..n)
                .filter(|&j| self.at[j] != At::Free)
                .map(|j| h[(k, j)] * self.x[j])
                .sum();
            self.target[a] = -(lin[k] + held);
        }
        let t = &mut self.target;
        for a in 0..f.len() {
            t[a] = (t[a] - (0..a).map(|c| l[a * n + c] * t[c]).sum::<f64>()) / l[a * n + a];
        }
        for a in (0..f.len()).rev() {
            t[a] =
                (t[a] - (a + 1..f.len()).map(|c| l[c * n + a] * t[c]).sum::<f64>()) / l[a * n + a];
        }
        true
    }

    /// Moves the free variables toward `target` up to the first bound in the way, which then
    /// holds its variable; whether one was in the way.
    fn step_to_blocking_bound(&mut self, lb: &[f64], ub: &[f64]) -> bool {
        let mut alpha = 1.0;
        let mut blocking = None;
        for (a, &k) in self.free.iter().enumerate() {
            let (x, t) = (self.x[k], self.target[a]);
            let (bound, at) = if t < lb[k] {
                (lb[k], At::Lower)
            } else if t > ub[k] {
                (ub[k], At::Upper)
            } else {
                continue;
            };
            let reach = ((bound - x) / (t - x)).clamp(0.0, 1.0);
            if reach < alpha {
                alpha = reach;
                blocking = Some((k, bound, at));
            }
        }
        for (a, &k) in self.free.iter().enumerate() {
            self.x[k] += alpha * (self.target[a] - self.x[k]);
        }
        let Some((k, bound, at)) = blocking else {
            return false;
        };
        self.x[k] = bound;
        self.at[k] = at;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_rng::Rng;
    use nalgebra::{DMatrix, DVector};

    /// A random problem: 3 task rows on `n` joints, task rate, pull and rate bounds (each
    /// side three times in four; some ranges exclude zero, as for a reference beyond an end).
    struct Problem {
        js: Vec<f64>,
        v: [f64; 3],
        z: Vec<f64>,
        lower: Vec<Option<f64>>,
        upper: Vec<Option<f64>>,
    }

    impl Problem {
        fn random(rng: &mut Rng, n: usize) -> Self {
            let js = (0..3 * n).map(|_| 0.3 * rng.next()).collect();
            let v = [rng.next(), rng.next(), rng.next()];
            let z = (0..n).map(|_| 0.2 * rng.next()).collect();
            let (mut lower, mut upper) = (vec![None; n], vec![None; n]);
            for k in 0..n {
                // a rate range [lo, hi] of width 0.2 to 1.2, some above or below zero
                let lo = rng.next() - 0.3;
                let hi = lo + 0.7 + 0.5 * rng.next();
                lower[k] = (rng.next() > -0.5).then_some(lo);
                upper[k] = (rng.next() > -0.5).then_some(hi);
            }
            Self {
                js,
                v,
                z,
                lower,
                upper,
            }
        }

        /// The minimiser and the held joints.
        fn solve(&self, c: f64) -> (Vec<f64>, Vec<bool>) {
            let n = self.z.len();
            let mut b = BoundedRates::<f64>::new(n);
            b.lower.clone_from(&self.lower);
            b.upper.clone_from(&self.upper);
            let (mut js, mut z) = (self.js.clone(), self.z.clone());
            let mut rates = vec![0.0; n];
            b.solve(&mut js, n, 3, &self.v, c, &mut z, &mut rates);
            let held = (0..n).map(|k| b.is_held(k)).collect();
            (rates, held)
        }

        /// The gradient of `½ (‖J q̇ − v‖² + c ‖q̇ − z‖²)` at `rates`.
        fn gradient(&self, c: f64, rates: &[f64]) -> DVector<f64> {
            let n = self.z.len();
            let j = DMatrix::from_row_slice(3, n, &self.js);
            let r = DVector::from_column_slice(rates);
            j.transpose() * (&j * &r - DVector::from_column_slice(&self.v))
                + (r - DVector::from_column_slice(&self.z)) * c
        }
    }

    /// On random Jacobians the bounded rates satisfy the KKT conditions: within the bounds,
    /// the gradient zero on the free joints, and on a held joint at its upper (lower) bound a
    /// gradient that pushes up (down), a non-negative multiplier.
    #[test]
    fn bounded_rates_satisfy_kkt() {
        let mut rng = Rng(0x5eed_1234_abcd);
        let mut held_seen = 0;
        for n in [3, 4, 6, 7] {
            for _ in 0..200 {
                let p = Problem::random(&mut rng, n);
                let c = 1e-4 + 1e-2 * rng.next().abs();
                let (r, held) = p.solve(c);
                let g = p.gradient(c, &r);
                for k in 0..n {
                    let (lo, hi) = (p.lower[k], p.upper[k]);
                    assert!(lo.is_none_or(|b| r[k] >= b - 1e-12), "{k}: {r:?}");
                    assert!(hi.is_none_or(|b| r[k] <= b + 1e-12), "{k}: {r:?}");
                    if !held[k] {
                        assert!(g[k].abs() < 1e-10, "free joint {k}: gradient {}", g[k]);
                    } else if hi == Some(r[k]) {
                        held_seen += 1;
                        assert!(g[k] <= 1e-12, "at upper bound, gradient {}", g[k]);
                    } else {
                        held_seen += 1;
                        assert_eq!(lo, Some(r[k]));
                        assert!(g[k] >= -1e-12, "at lower bound, gradient {}", g[k]);
                    }
                }
            }
        }
        assert!(held_seen > 200, "{held_seen} held joints");
    }

    /// The rates are continuous across a change of the held set: along a line of task rates
    /// that crosses several, the rates are piecewise linear without jumps (no step across a
    /// change moves them more than the steps on either side), and two states 1e-9 apart on
    /// either side of a change give rates 1e-9-close.
    #[test]
    fn bounded_rates_are_continuous_across_a_held_set_change() {
        let mut rng = Rng(0xc0ff_ee00_1234);
        let n = 6;
        let mut p = Problem::random(&mut rng, n);
        let (v0, dv) = ([-2.0, 1.0, -1.0], [4.0, -2.0, 3.0]);
        let at = |p: &mut Problem, s: f64| {
            p.v = [0, 1, 2].map(|i| v0[i] + s * dv[i]);
            p.solve(1e-3)
        };
        let steps = 4000;
        let h = 1.0 / steps as f64;
        let runs: Vec<(Vec<f64>, Vec<bool>)> =
            (0..=steps).map(|i| at(&mut p, i as f64 * h)).collect();
        let dist = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let change: Vec<f64> = runs.windows(2).map(|w| dist(&w[0].0, &w[1].0)).collect();
        let mut crossings = 0;
        for i in 1..steps - 1 {
            if runs[i].1 != runs[i + 1].1 {
                crossings += 1;
                let around = change[i - 1].max(change[i + 1]);
                assert!(
                    change[i] <= around * (1.0 + 1e-6) + 1e-12,
                    "step {i}: {} vs {around}",
                    change[i]
                );
                // bisect to the change and compare the two sides
                let (mut a, mut b) = (i as f64 * h, (i + 1) as f64 * h);
                while b - a > 1e-9 {
                    let mid = 0.5 * (a + b);
                    if at(&mut p, mid).1 == runs[i].1 {
                        a = mid
                    } else {
                        b = mid
                    }
                }
                let (ra, rb) = (at(&mut p, a).0, at(&mut p, b).0);
                let slope = change.iter().fold(0.0f64, |m, &c| m.max(c)) / h;
                let jump = dist(&ra, &rb);
                assert!(
                    jump <= 2.0 * slope * (b - a) + 1e-13,
                    "jump {jump} at s = {a}"
                );
            }
        }
        assert!(crossings >= 2, "{crossings} held-set changes");
    }

    /// The derivatives by dual numbers of the rates with respect to a parameter that moves
    /// the task rate, the weight and every bound (as the state moves them) equal central
    /// differences, at a point with at least two joints held.
    #[test]
    fn dual_derivatives_of_the_bounded_rates_equal_differences() {
        use num_dual::Dual64;
        let mut rng = Rng(0xd0a1_5eed_7777);
        let n = 6;
        let p = Problem::random(&mut rng, n);
        let dv = [0.3, -0.2, 0.5];
        let at = |s: Dual64| {
            let shift = |b: Option<f64>| b.map(|b| s * 0.4 + b);
            let mut b = BoundedRates::<Dual64>::new(n);
            b.lower = p.lower.iter().map(|&l| shift(l)).collect();
            b.upper = p.upper.iter().map(|&u| shift(u)).collect();
            let mut js: Vec<Dual64> = p.js.iter().map(|&j| Dual64::from(j)).collect();
            let mut z: Vec<Dual64> = p.z.iter().map(|&z| Dual64::from(z)).collect();
            let v = [0, 1, 2].map(|i| s * dv[i] + p.v[i]);
            let c = s * 1e-3 + 2e-3;
            let mut rates = vec![Dual64::from(0.0); n];
            b.solve(&mut js, n, 3, &v, c, &mut z, &mut rates);
            (rates, (0..n).filter(|&k| b.is_held(k)).count())
        };
        let (rates, held) = at(Dual64::from(0.0).derivative());
        assert!(held >= 2, "{held} held joints");
        let h = 1e-6;
        let (up, _) = at(Dual64::from(h));
        let (down, _) = at(Dual64::from(-h));
        for k in 0..n {
            let fd = (up[k].re - down[k].re) / (2.0 * h);
            assert!(
                (rates[k].eps - fd).abs() < 1e-6,
                "{k}: {} vs {fd}",
                rates[k].eps
            );
        }
    }
}
