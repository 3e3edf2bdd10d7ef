//! The linearly implicit treatment of the wall's velocity-dependent contact force in one
//! semi-implicit Euler knot: the sticking friction's stiff damping `μ f / v_eps` on a light
//! arm, which the explicit step turns into a multiplier far below −1.

use super::{Plant, PlantWorkspace};
use crate::dynamics::{crba, frame_jacobian, frame_velocity};
use crate::error::{Error, Result};
use crate::scalar::Scalar;

/// Replaces the explicit velocity increment `dv = a = dt M⁻¹ (τ + Jᵀ F)` of the state `x`
/// by the linearly implicit `Δv = a + dt A D J Δv`, with `J` the tip's linear Jacobian
/// (world), `D = ∂F/∂v_tip` the wall's contact law's velocity derivative and
/// `A = M⁻¹ Jᵀ`; by Woodbury `Δv = a + A (I₃ − dt D J A)⁻¹ dt D J a`, one 3 × 3 solve.
/// Out of contact, or for a wall without damping and friction, `dv` stays explicit; the
/// surfaces and further contact points stay explicit too.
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
    let v = frame_velocity(m, &ws.dynamics, plant.tip_frame);
    let d = law.velocity_derivative(depth, &wall.normal(), &v);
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
    let h = T::c(dt);
    let mut system = [[T::zero(); 3]; 3];
    let mut rhs = [T::zero(); 3];
    for i in 0..3 {
        for k in 0..3 {
            rhs[i] += h * d[i][k] * j_dv[k];
            for (j, s) in system[i].iter_mut().enumerate() {
                *s -= h * d[i][k] * ja[k][j];
            }
        }
        system[i][i] += T::one();
    }
    let y = solve3(&system, &rhs)
        .ok_or_else(|| Error::diverged("implicit contact step is singular"))?;
    for (j, col) in a_cols.chunks_exact(nv).enumerate() {
        for (d, &c) in dv.iter_mut().zip(col) {
            *d += c * y[j];
        }
    }
    Ok(())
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
