//! The implicit treatment of the wall's velocity-dependent contact force in one semi-implicit
//! Euler knot: the sticking friction's stiff damping `μ f / v_eps` on a light arm, which the
//! explicit step turns into a multiplier far below −1, with the friction kept within its
//! Coulomb bound when the knot moves the tip past sticking.

use super::{Plant, PlantWorkspace};
use crate::dynamics::{crba, frame_jacobian, frame_velocity};
use crate::error::{Error, Result};
use crate::scalar::Scalar;
use nalgebra::Vector3;

/// Most Newton iterations of the implicit contact step.
const NEWTON_ITERATIONS: usize = 30;

/// Replaces the explicit velocity increment `dv = a = dt M⁻¹ (τ + Jᵀ F(v))` of the state `x`
/// by the one implicit in the tip velocity, `Δv = a + dt A (F(v + J Δv) − F(v))`, with `J`
/// the tip's linear Jacobian (world), `F` the wall's contact law at the knot's penetration
/// and `A = M⁻¹ Jᵀ`: the tip-velocity change `w = J Δv` solves the three equations
/// `w = J a + dt J A (F(v + w) − F(v))` by Newton's method, whose first iterate is the
/// linearly implicit step. Solved in full, the friction stays within its Coulomb bound `μ f`
/// however far the step moves the tip (the linearised friction, a damper `μ f / v_eps`,
/// would hold many times that). Out of contact, or for a wall without damping and friction,
/// `dv` stays explicit; the surfaces and further contact points stay explicit too.
pub(crate) fn implicit_contact_increment<T: Scalar>(
    plant: &Plant,
    x: &[T],
    dt: f64,
    dv: &mut [T],
    ws: &mut PlantWorkspace<T>,
) -> Result<()> {
    let Some(wall) = &plant.wall else {
        return Ok(());
    };
    let law = wall.law();
    if law.damping() == 0.0 && law.friction() == 0.0 {
        return Ok(());
    }
    let m = &plant.model;
    let nv = m.nv();
    let kin = plant.kinematics(&x[..2 * nv], &mut ws.dynamics)?;
    let depth = wall.penetration(&kin.tip);
    let n = wall.normal();
    let v = frame_velocity(m, &ws.dynamics, plant.tip_frame);
    let d = law.velocity_derivative(depth, &n, &v);
    if d.iter().flatten().all(|e| e.val() == 0.0) {
        return Ok(());
    }
    frame_jacobian(m, &ws.dynamics, plant.tip_frame, &mut ws.jac);
    let jac = &ws.jac[3 * nv..6 * nv];
    crba(m, &mut ws.dynamics, &x[..nv]);
    let dy = &mut ws.dynamics;
    if !dy.mass_factor.factor(&dy.ic[0], &dy.mass) {
        return Err(Error::diverged("mass matrix is not positive definite"));
    }
    ws.mass_inv_jt.copy_from_slice(jac);
    for col in ws.mass_inv_jt.chunks_exact_mut(nv) {
        dy.mass_factor.solve_by(col, &mut dy.joint_rhs);
    }
    let a_cols = &ws.mass_inv_jt;
    let dot = |row: &[T], v: &[T]| row.iter().zip(v).fold(T::zero(), |s, (&p, &q)| s + p * q);
    let rows: [&[T]; 3] = std::array::from_fn(|i| &jac[i * nv..(i + 1) * nv]);
    let ja: [[T; 3]; 3] = std::array::from_fn(|i| {
        std::array::from_fn(|j| dot(rows[i], &a_cols[j * nv..(j + 1) * nv]))
    });
    let j_dv: [T; 3] = std::array::from_fn(|i| dot(rows[i], dv));
    let force = |w: &[T; 3]| {
        let vw = Vector3::new(v[0] + w[0], v[1] + w[1], v[2] + w[2]);
        law.force(depth, &n, || vw).force
    };
    let f0 = force(&[T::zero(); 3]);
    let impulse = solve_tip_velocity(&ja, &j_dv, dt, &v, f0, force, |w| {
        let vw = Vector3::new(v[0] + w[0], v[1] + w[1], v[2] + w[2]);
        law.velocity_derivative(depth, &n, &vw)
    })?;
    for (j, col) in a_cols.chunks_exact(nv).enumerate() {
        for (d, &c) in dv.iter_mut().zip(col) {
            *d += c * impulse[j];
        }
    }
    Ok(())
}

/// The contact impulse change `y = dt (F(v + w) − F(v))` of the implicit step, `w` solving
/// `g(w) = w − b − G y(w) = 0` (`G = J A`, `b = J a`) by Newton's method from `w = 0` with
/// the Jacobian `I − dt G D(v + w)`, the step halved while it does not shrink `|g|`; one
/// iteration past convergence so that the derivative parts of a dual scalar converge too.
fn solve_tip_velocity<T: Scalar>(
    g_mat: &[[T; 3]; 3],
    b: &[T; 3],
    dt: f64,
    v: &Vector3<T>,
    f0: Vector3<T>,
    force: impl Fn(&[T; 3]) -> Vector3<T>,
    derivative: impl Fn(&[T; 3]) -> [[T; 3]; 3],
) -> Result<[T; 3]> {
    let h = T::c(dt);
    let impulse = |w: &[T; 3]| -> [T; 3] {
        let f = force(w);
        std::array::from_fn(|i| h * (f[i] - f0[i]))
    };
    let residual = |w: &[T; 3]| -> [T; 3] {
        let y = impulse(w);
        std::array::from_fn(|i| w[i] - b[i] - (0..3).fold(T::zero(), |s, k| s + g_mat[i][k] * y[k]))
    };
    let norm = |r: &[T; 3]| r.iter().map(|e| e.val() * e.val()).sum::<f64>().sqrt();
    let scale = b
        .iter()
        .chain(v.iter())
        .map(|e| e.val().abs())
        .fold(0.0, f64::max);
    let tol = 1e-12 * (scale + 1e-3);
    let mut w = [T::zero(); 3];
    let mut r = residual(&w);
    let mut last = false;
    for _ in 0..NEWTON_ITERATIONS {
        let dd = derivative(&w);
        let mut system = [[T::zero(); 3]; 3];
        for i in 0..3 {
            for (j, s) in system[i].iter_mut().enumerate() {
                *s = (0..3).fold(T::zero(), |acc, k| acc - h * g_mat[i][k] * dd[k][j]);
            }
            system[i][i] += T::one();
        }
        let step = solve3(&system, &r)
            .ok_or_else(|| Error::diverged("implicit contact step is singular"))?;
        let before = norm(&r);
        let mut alpha = 1.0;
        let trial = |alpha: f64| {
            let w_try: [T; 3] = std::array::from_fn(|i| w[i] - step[i] * T::c(alpha));
            let r_try = residual(&w_try);
            (w_try, r_try)
        };
        let (mut w_try, mut r_try) = trial(alpha);
        // halve the step while it does not shrink |g| (not once converged: rounding)
        while !last && norm(&r_try) >= before && alpha > 1e-3 {
            alpha *= 0.5;
            (w_try, r_try) = trial(alpha);
        }
        (w, r) = (w_try, r_try);
        if last {
            break;
        }
        last = norm(&r) <= tol;
    }
    Ok(impulse(&w))
}

/// `s⁻¹ b` for a 3 × 3 matrix `s` by its adjugate (Cramer's rule); `None` when singular.
fn solve3<T: Scalar>(s: &[[T; 3]; 3], b: &[T; 3]) -> Option<[T; 3]> {
    let cof =
        |r0: usize, r1: usize, c0: usize, c1: usize| s[r0][c0] * s[r1][c1] - s[r0][c1] * s[r1][c0];
    let adj = [
        [cof(1, 2, 1, 2), -cof(0, 2, 1, 2), cof(0, 1, 1, 2)],
        [-cof(1, 2, 0, 2), cof(0, 2, 0, 2), -cof(0, 1, 0, 2)],
        [cof(1, 2, 0, 1), -cof(0, 2, 0, 1), cof(0, 1, 0, 1)],
    ];
    let det = s[0][0] * adj[0][0] + s[0][1] * adj[1][0] + s[0][2] * adj[2][0];
    if det.val() == 0.0 || !det.val().is_finite() {
        return None;
    }
    Some(std::array::from_fn(|i| {
        (adj[i][0] * b[0] + adj[i][1] * b[1] + adj[i][2] * b[2]) / det
    }))
}
