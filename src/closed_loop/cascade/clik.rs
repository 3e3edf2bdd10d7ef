//! Closed-loop inverse kinematics (CLIK) for any arm: the joint references q_d are
//! controller states driven by the damped-least-squares pseudo-inverse of the tip Jacobian on
//! the task axes S, with a null-space pull toward the nominal posture:
//!
//! `q_d' = J_S⁺ (X_T' − J_base ν_base + K_ik e)_S + (I − J_S⁺ J_S) k_0 (q_0 − q_d)`,
//! `e = X_T − tip(p, R, q_d)`, `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹`,
//!
//! with the tip Jacobian J = [J_base | J_q] in world axes at the measured vehicle pose and the
//! joint references, and the adaptive damping `λ² = λ_max² (1 − (σ_min/ε)²)` while the
//! smallest singular value σ_min of J_S is below ε (zero above). An arm with joint ranges
//! takes its rates from the bounded least-squares problem of `bounded.rs` instead, which keeps
//! each reference's rate toward an end of its range at most `K_ik` × the distance left.

use super::Cascade;
use super::arm::ArmReference;
use super::bounded::BoundedRates;
use super::stages::{Correction, ReferencePoint, v3};
use crate::closed_loop::ClosedLoopWorkspace;
use crate::control::Pid;
use crate::dynamics::{Workspace, crba, frame_in_base, frame_jacobian, joint_transforms};
use crate::error::{Error, Result};
use crate::model::{JointLimits, Model};
use crate::plant::Plant;
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::spatial::products::{cross, mat_vec};

/// Largest tip error (m) on the task axes at which the target counts as reachable.
pub const REACH_TOLERANCE: f64 = 5e-3;

/// Scratch of the CLIK stage.
#[derive(Clone, Debug)]
pub(crate) struct ClikWorkspace<T: Scalar> {
    /// Kinematics at the measured vehicle pose and the joint references.
    dynamics: Workspace<T>,
    /// Configuration (η, p, q_d).
    q: Vec<T>,
    /// The tip's 6 × nv Jacobian.
    jac: Vec<T>,
    /// Its task rows on the joints, `3 × n` row by row (the held joints' columns zero).
    js: Vec<T>,
    /// The null-space pull `k_0 (q_0 − q_d)`.
    z: Vec<T>,
    /// The bounded least-squares problem of an arm with joint ranges.
    bounded: BoundedRates<T>,
}

impl<T: Scalar> ClikWorkspace<T> {
    pub(crate) fn new(model: &Model) -> Self {
        let nv = model.nv();
        Self {
            dynamics: Workspace::new(model),
            q: vec![T::zero(); nv],
            jac: vec![T::zero(); 6 * nv],
            js: vec![T::zero(); 3 * (nv - 6)],
            z: vec![T::zero(); nv - 6],
            bounded: BoundedRates::new(nv - 6),
        }
    }
}

/// The task rows of the tip's linear Jacobian J_q: row `i` of S, column `k` of the joints.
fn task_jacobian<T: Scalar>(jac: &[T], nv: usize, axes: &[usize; 3], i: usize, k: usize) -> T {
    jac[(3 + axes[i]) * nv + Model::joint_index(k)]
}

/// The desired tip (world) and its rate: `X_T = p_ref + x_r + c (−n)`, n the outward normal
/// at the contact (no surface: n = 0, no c term).
fn tip_target<T: Scalar>(refs: &ReferencePoint, corr: &Correction<T>) -> (Vec3<T>, Vec3<T>) {
    let n = &corr.normal;
    let target = Vec3::from_fn(|k, _| corr.c * (-n[k]) + (refs.p_ref[k] + refs.tip[k][0]));
    let rate = Vec3::from_fn(|k, _| corr.c_dot * (-n[k]) + (refs.v_ref[k] + refs.tip[k][1]));
    (target, rate)
}

impl Cascade {
    /// CLIK stage: the joint references are the states q_d; their rates from the
    /// damped-least-squares law, written into `dx` and `ws.q_d_dot`.
    pub(crate) fn clik_stage<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        refs: &ReferencePoint,
        corr: &Correction<T>,
        ws: &mut ClosedLoopWorkspace<T>,
        dx: &mut [T],
    ) -> Result<ArmReference> {
        let m = plant.model();
        let (nv, n) = (m.nv(), m.n_joints());
        let o = self
            .layout
            .joint_references
            .expect("CLIK has joint-reference states");
        let cw = &mut ws.clik;
        cw.q[..6].copy_from_slice(&x[..6]);
        cw.q[6..].copy_from_slice(&x[o..o + n]);
        joint_transforms(m, &mut cw.dynamics, &cw.q);
        frame_jacobian(m, &cw.dynamics, plant.tip_frame(), &mut cw.jac);
        let rot = &cw.dynamics.rot;
        let r_tip = frame_in_base(m, &cw.dynamics, plant.tip_frame());
        let pos = v3(&x[3..6]);
        let tip = pos + mat_vec(rot, &r_tip);
        // the vehicle's share of the tip velocity, J_base ν_base = R (v + ω × r)
        let omega = v3(&x[nv..nv + 3]);
        let v_body = v3(&x[nv + 3..nv + 6]);
        let v_base = mat_vec(rot, &(v_body + cross(&omega, &r_tip)));
        let (target, target_rate) = tip_target(refs, corr);
        let e = -(tip - target);
        let k_ik = self.options.clik.k_ik;
        let (axes, ns) = self.task_axes();
        let mut v = [T::zero(); 3];
        let mut err2 = 0.0;
        for i in 0..ns {
            let a = axes[i];
            v[i] = target_rate[a] - v_base[a] + e[a] * k_ik;
            err2 += e[a].val() * e[a].val();
        }
        if m.links.iter().any(|l| has_range(&l.joint.limits)) {
            self.bounded_rates(plant, x, o, &v, ns, ws);
        } else {
            self.clik_rates(plant, x, o, &v, ns, ws);
        }
        cap_joint_speeds(m, &mut ws.q_d_dot);
        for k in 0..n {
            ws.q_d[k] = x[o + k];
            dx[o + k] = ws.q_d_dot[k];
            ws.nudot_ref[Model::joint_index(k)] = T::zero();
        }
        Ok(ArmReference {
            reachable: err2.sqrt() < REACH_TOLERANCE,
        })
    }

    /// The rates of an arm with joint ranges into `ws.q_d_dot`: the bounded least squares
    /// `min ‖J_S q̇ − v‖² + (λ² + w) ‖q̇ − z‖²` with each rate toward an end of its range at
    /// most `K_ik` × the distance left (`bounded.rs`), λ² the adaptive damping of the whole
    /// J_S and w = `PULL_WEIGHT` λ_max², z the null-space pull (zero without spare joints).
    fn bounded_rates<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        o: usize,
        v: &[T; 3],
        ns: usize,
        ws: &mut ClosedLoopWorkspace<T>,
    ) {
        let m = plant.model();
        let n = m.n_joints();
        let c = &self.options.clik;
        let cw = &mut ws.clik;
        let a = self.task_rows(plant, ns, cw);
        let weight = self.dls_damping(&a, ns) + PULL_WEIGHT * c.lambda_max * c.lambda_max;
        self.posture_pull(x, o, n > ns, &mut cw.z);
        for (k, link) in m.links.iter().enumerate() {
            let (l, q) = (&link.joint.limits, x[o + k]);
            cw.bounded.lower[k] = l.lower.map(|end| -(q - end) * c.k_ik);
            cw.bounded.upper[k] = l.upper.map(|end| -(q - end) * c.k_ik);
        }
        let (js, z) = (&mut cw.js, &mut cw.z);
        cw.bounded.solve(js, n, ns, v, weight, z, &mut ws.q_d_dot);
    }

    /// The joint-reference rates `q_d' = J_S⁺ v + (I − J_S⁺ J_S) k_0 (q_0 − q_d)` of an arm
    /// without joint ranges into `ws.q_d_dot` (the pull only when the arm has spare joints).
    fn clik_rates<T: Scalar>(
        &self,
        plant: &Plant,
        x: &[T],
        o: usize,
        v: &[T; 3],
        ns: usize,
        ws: &mut ClosedLoopWorkspace<T>,
    ) {
        let n = plant.model().n_joints();
        let cw = &mut ws.clik;
        let mut a = self.task_rows(plant, ns, cw);
        let damping = self.dls_damping(&a, ns);
        for (i, row) in a.iter_mut().enumerate().take(ns) {
            row[i] += damping;
        }
        let pull = n > ns;
        if pull {
            self.posture_pull(x, o, true, &mut cw.z);
        }
        damped_rates(
            &cw.js,
            n,
            ns,
            &a,
            v,
            pull.then_some(&cw.z[..]),
            &mut ws.q_d_dot,
        );
    }

    /// The task rows J_S of the tip Jacobian into `cw.js` (`ns` rows of one entry per joint)
    /// and their Gram matrix `J_S J_Sᵀ`.
    fn task_rows<T: Scalar>(
        &self,
        plant: &Plant,
        ns: usize,
        cw: &mut ClikWorkspace<T>,
    ) -> [[T; 3]; 3] {
        let (nv, n) = (plant.model().nv(), plant.model().n_joints());
        let (axes, _) = self.task_axes();
        fill_task_rows(&cw.jac, nv, &axes, n, ns, &mut cw.js);
        task_gram(&cw.js, n, ns)
    }

    /// The null-space pull `k_0 (q_0 − q_d)` into `z` (zero if not `on`).
    fn posture_pull<T: Scalar>(&self, x: &[T], o: usize, on: bool, z: &mut [T]) {
        let k0 = self.options.clik.k_0;
        for (k, zk) in z.iter_mut().enumerate() {
            *zk = if on {
                -(x[o + k] - self.posture[k]) * k0
            } else {
                T::zero()
            };
        }
    }

    /// The task axes as indices (first `ns` entries) and their number.
    fn task_axes(&self) -> ([usize; 3], usize) {
        let mut axes = [0; 3];
        let mut ns = 0;
        for (a, &on) in self.options.clik.task_axes.iter().enumerate() {
            if on {
                axes[ns] = a;
                ns += 1;
            }
        }
        (axes, ns)
    }

    /// The adaptive damping `λ² = λ_max² (1 − (σ_min/ε)²)` for `σ_min < ε`, from the Gram
    /// matrix `J_S J_Sᵀ` (`ns × ns`), whose smallest eigenvalue is σ_min².
    fn dls_damping<T: Scalar>(&self, a: &[[T; 3]; 3], ns: usize) -> T {
        let c = &self.options.clik;
        let s2 = smallest_eigenvalue(a, ns);
        let eps2 = c.epsilon * c.epsilon;
        if s2.val() >= eps2 {
            return T::zero();
        }
        (T::one() - s2 * (1.0 / eps2)) * (c.lambda_max * c.lambda_max)
    }

    /// Prepares the arm control before a run: with CLIK, the nominal posture (the inverse
    /// kinematics of the final tip reference with the vehicle level at its final position
    /// reference) and the tip-rule joint gains when asked for.
    pub(crate) fn prepare_arm_control(&mut self, plant: &Plant) -> Result<()> {
        let clik = matches!(
            self.options.joint_reference,
            super::JointReferenceMode::Clik
        );
        if clik {
            let (_, ns) = self.task_axes();
            if ns > plant.model().n_joints() {
                return Err(Error::input(
                    "controller.task_axes",
                    format!(
                        "{ns} task axes need at least {ns} joints (the arm has {})",
                        plant.model().n_joints()
                    ),
                ));
            }
            self.posture = self.nominal_posture(plant);
        }
        let n = plant.model().n_joints();
        let q = if clik {
            self.posture.clone()
        } else {
            vec![0.0; n]
        };
        let (model, tip) = (plant.model(), plant.tip_frame());
        self.joint_gains = self
            .gains
            .joint
            .resolve(n, || tip_rule_gains(model, tip, &q));
        Ok(())
    }

    /// The inverse kinematics of the final tip reference (damped Newton iterations from the
    /// zero posture, each projected onto the joints' ranges, the vehicle level at the final
    /// position reference).
    fn nominal_posture(&self, plant: &Plant) -> Vec<f64> {
        let m = plant.model();
        let (nv, n) = (m.nv(), m.n_joints());
        let far = 1e9;
        let p_ref = self.references.position.each_ref().map(|s| s.eval(far)[0]);
        let target = Vec3::from_fn(|k, _| p_ref[k] + self.references.tip[k].eval(far)[0]);
        let mut ws = Workspace::<f64>::new(m);
        let mut q = vec![0.0; nv];
        q[3..6].copy_from_slice(&p_ref);
        let mut jac = vec![0.0; 6 * nv];
        let (axes, ns) = self.task_axes();
        for _ in 0..500 {
            joint_transforms(m, &mut ws, &q);
            frame_jacobian(m, &ws, plant.tip_frame(), &mut jac);
            let tip = Vec3::from_fn(|k, _| p_ref[k])
                + mat_vec(&ws.rot, &frame_in_base(m, &ws, plant.tip_frame()));
            let e = target - tip;
            let mut a = [[0.0; 3]; 3];
            let mut v = [0.0; 3];
            for i in 0..ns {
                v[i] = e[axes[i]];
                for (j, entry) in a[i].iter_mut().enumerate().take(ns) {
                    *entry = (0..n)
                        .map(|k| {
                            task_jacobian(&jac, nv, &axes, i, k)
                                * task_jacobian(&jac, nv, &axes, j, k)
                        })
                        .sum::<f64>();
                }
                a[i][i] += 1e-4;
            }
            let y = solve_small(&a, &v, ns);
            for k in 0..n {
                let j = Model::joint_index(k);
                q[j] += (0..ns)
                    .map(|i| task_jacobian(&jac, nv, &axes, i, k) * y[i])
                    .sum::<f64>();
                // projected onto the joint's range
                q[j] = m.links[k].joint.limits.clamp_position(q[j]);
            }
            if e.norm() < 1e-12 {
                break;
            }
        }
        q[6..].to_vec()
    }
}

/// Whether the joint has a lower or upper end of its range.
fn has_range(l: &JointLimits) -> bool {
    l.lower.is_some() || l.upper.is_some()
}

/// Weight w of the pull in the bounded least squares as a fraction of λ_max²: it keeps the
/// problem strictly convex where the adaptive damping is zero, and shifts the tip rate by a
/// fraction of about `w / σ²` of the task (1e-4 at σ = 0.02 m with the default λ_max).
const PULL_WEIGHT: f64 = 1e-2;

/// The task rows of J_q into `js` (`ns × n`, row by row).
fn fill_task_rows<T: Scalar>(
    jac: &[T],
    nv: usize,
    axes: &[usize; 3],
    n: usize,
    ns: usize,
    js: &mut [T],
) {
    for i in 0..ns {
        for k in 0..n {
            js[i * n + k] = task_jacobian(jac, nv, axes, i, k);
        }
    }
}

/// The Gram matrix `J_S J_Sᵀ` (leading `ns × ns` block) of the task rows `js`.
pub(super) fn task_gram<T: Scalar>(js: &[T], n: usize, ns: usize) -> [[T; 3]; 3] {
    let gram = |i: usize, j: usize| -> T {
        let (ri, rj) = (&js[i * n..(i + 1) * n], &js[j * n..(j + 1) * n]);
        ri.iter().zip(rj).fold(T::zero(), |s, (&a, &b)| s + a * b)
    };
    let mut a = [[T::zero(); 3]; 3];
    for (i, row) in a.iter_mut().enumerate().take(ns) {
        for (j, entry) in row.iter_mut().enumerate().take(ns) {
            *entry = gram(i, j);
        }
    }
    a
}

/// The damped least squares `q̇ = J_Sᵀ A⁻¹ v + (z − J_Sᵀ A⁻¹ J_S z)` into `rates`, with
/// `A = J_S J_Sᵀ + c I` given as `a`: the minimiser of `‖J_S q̇ − v‖² + c ‖q̇ − z‖²` (no pull
/// term without `z`).
pub(super) fn damped_rates<T: Scalar>(
    js: &[T],
    n: usize,
    ns: usize,
    a: &[[T; 3]; 3],
    v: &[T; 3],
    z: Option<&[T]>,
    rates: &mut [T],
) {
    let y = solve_small(a, v, ns);
    for (k, rate) in rates.iter_mut().enumerate().take(n) {
        let mut r = T::zero();
        for (i, yi) in y.iter().enumerate().take(ns) {
            r += js[i * n + k] * *yi;
        }
        *rate = r;
    }
    let Some(z) = z else {
        return;
    };
    let mut jz = [T::zero(); 3];
    for (i, v) in jz.iter_mut().enumerate().take(ns) {
        let row = &js[i * n..(i + 1) * n];
        *v = row.iter().zip(z).fold(T::zero(), |s, (&j, &z)| s + j * z);
    }
    let y = solve_small(a, &jz, ns);
    for (k, rate) in rates.iter_mut().enumerate().take(n) {
        let mut r = z[k];
        for (i, yi) in y.iter().enumerate().take(ns) {
            r -= js[i * n + k] * *yi;
        }
        *rate += r;
    }
}

/// Scales all joint-reference rates by one factor so that none exceeds its joint's velocity
/// limit (the tip's direction of motion is kept); unchanged when none does.
fn cap_joint_speeds<T: Scalar>(m: &Model, rates: &mut [T]) {
    let mut worst: Option<(usize, f64)> = None;
    for (k, link) in m.links.iter().enumerate() {
        if let Some(v) = link.joint.limits.velocity {
            let excess = rates[k].val().abs() / v;
            if excess > 1.0 && worst.is_none_or(|(_, e)| excess > e) {
                worst = Some((k, excess));
            }
        }
    }
    let Some((k, _)) = worst else {
        return;
    };
    let v = m.links[k].joint.limits.velocity.unwrap_or(f64::INFINITY);
    let r = rates[k];
    let scale = if r.val() > 0.0 {
        T::c(v) / r
    } else {
        T::c(-v) / r
    };
    for rate in rates.iter_mut() {
        *rate *= scale;
    }
}

/// ω₀² of the joint-inertia rule (1/s²): the paper arm's `Kp / M_jj` (2.14 / 3.43e-3) at
/// its posture.
pub const JOINT_INERTIA_RULE: f64 = 624.0;

/// `|J_j|²` (m²) below which a joint's tip-Jacobian column counts as vanishing (the joint
/// does not move the tip, as a wrist roll with the tool on its axis).
const VANISHING_COLUMN: f64 = 1e-10;

/// The tip-rule joint gains at the posture `q`: `Kp_j = 53.5 N/m · |J_j|²` (J_j the tip's
/// linear-Jacobian column of joint j), `Ki_j = 2.34 Kp_j`, `Kd_j = 2 · 0.899 · sqrt(Kp_j M_jj)`
/// (M_jj the joint's mass-matrix entry): the paper's joint gains (2.14, 5.0, 0.154) for its
/// arm, scaled to the lever each joint moves the tip with. A joint whose column vanishes gets
/// `Kp_j = ω₀² M_jj` from its own inertia (`JOINT_INERTIA_RULE`) instead of zero, so it
/// does not float.
pub fn tip_rule_gains(model: &Model, tip_frame: usize, q: &[f64]) -> Vec<Pid> {
    let nv = model.nv();
    let mut ws = Workspace::<f64>::new(model);
    let mut full = vec![0.0; nv];
    full[6..].copy_from_slice(q);
    crba(model, &mut ws, &full);
    let mut jac = vec![0.0; 6 * nv];
    frame_jacobian(model, &ws, tip_frame, &mut jac);
    (0..model.n_joints())
        .map(|k| {
            let col2: f64 = (3..6)
                .map(|r| jac[r * nv + Model::joint_index(k)].powi(2))
                .sum();
            let m_jj = ws.mass_entry(Model::joint_index(k), Model::joint_index(k));
            let kp = if col2 < VANISHING_COLUMN {
                JOINT_INERTIA_RULE * m_jj
            } else {
                53.5 * col2
            };
            Pid::new(kp, 2.34 * kp, 2.0 * 0.899 * (kp * m_jj).sqrt())
        })
        .collect()
}

/// Solves `a y = v` for the leading `ns × ns` block (ns ≤ 3) of a symmetric positive
/// definite `a` by Cramer's rule.
fn solve_small<T: Scalar>(a: &[[T; 3]; 3], v: &[T; 3], ns: usize) -> [T; 3] {
    match ns {
        1 => [v[0] / a[0][0], T::zero(), T::zero()],
        2 => {
            let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
            [
                (v[0] * a[1][1] - a[0][1] * v[1]) / det,
                (a[0][0] * v[1] - v[0] * a[1][0]) / det,
                T::zero(),
            ]
        }
        _ => {
            let det3 = |c0: [T; 3], c1: [T; 3], c2: [T; 3]| {
                c0[0] * (c1[1] * c2[2] - c1[2] * c2[1]) - c1[0] * (c0[1] * c2[2] - c0[2] * c2[1])
                    + c2[0] * (c0[1] * c1[2] - c0[2] * c1[1])
            };
            let col = |j: usize| [a[0][j], a[1][j], a[2][j]];
            let det = det3(col(0), col(1), col(2));
            [
                det3(*v, col(1), col(2)) / det,
                det3(col(0), *v, col(2)) / det,
                det3(col(0), col(1), *v) / det,
            ]
        }
    }
}

/// The smallest eigenvalue of the leading `ns × ns` block (ns ≤ 3) of a symmetric positive
/// semi-definite matrix, in closed form (the trigonometric solution of the cubic for 3 × 3).
fn smallest_eigenvalue<T: Scalar>(a: &[[T; 3]; 3], ns: usize) -> T {
    match ns {
        1 => a[0][0],
        2 => {
            let half_tr = (a[0][0] + a[1][1]) * 0.5;
            let d = (a[0][0] - a[1][1]) * 0.5;
            half_tr - (d * d + a[0][1] * a[0][1]).sqrt()
        }
        _ => {
            let p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
            let q = (a[0][0] + a[1][1] + a[2][2]) * (1.0 / 3.0);
            let p2 = (a[0][0] - q) * (a[0][0] - q)
                + (a[1][1] - q) * (a[1][1] - q)
                + (a[2][2] - q) * (a[2][2] - q)
                + p1 * 2.0;
            if p2.val() <= 1e-300 {
                return q;
            }
            let p = (p2 * (1.0 / 6.0)).sqrt();
            let b = |i: usize, j: usize| {
                let d = if i == j { q } else { T::zero() };
                (a[i][j] - d) / p
            };
            let det_b = b(0, 0) * (b(1, 1) * b(2, 2) - b(1, 2) * b(2, 1))
                - b(0, 1) * (b(1, 0) * b(2, 2) - b(1, 2) * b(2, 0))
                + b(0, 2) * (b(1, 0) * b(2, 1) - b(1, 1) * b(2, 0));
            let r = crate::control::clamp(det_b * 0.5, -1.0, 1.0);
            let phi = r.acos() * (1.0 / 3.0);
            // eigenvalues q + 2p cos(φ + 2πk/3); the smallest is k = 1
            q + p * 2.0 * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_solves_and_eigenvalues() {
        let a = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let v = [1.0, 2.0, 3.0];
        for ns in 1..=3 {
            let y = solve_small(&a, &v, ns);
            for i in 0..ns {
                let r: f64 = (0..ns).map(|j| a[i][j] * y[j]).sum();
                assert!((r - v[i]).abs() < 1e-14);
            }
            let m = nalgebra::DMatrix::from_fn(ns, ns, |i, j| a[i][j]);
            let want = m.symmetric_eigenvalues().min();
            assert!((smallest_eigenvalue(&a, ns) - want).abs() < 1e-13, "{ns}");
        }
    }

    /// The paper's arm: the tip rule gives its joint gains.
    #[test]
    fn tip_rule_gives_the_paper_gains() {
        let m = Model::paper();
        let tip = m.frame_index("tip").unwrap();
        let g = tip_rule_gains(&m, tip, &[std::f64::consts::FRAC_PI_6])[0];
        assert!((g.kp - 2.14).abs() < 1e-12, "{g:?}");
        assert!((g.ki - 5.0076).abs() < 1e-12, "{g:?}");
        assert!((g.kd - 0.154).abs() < 5e-4, "{g:?}");
    }
}
