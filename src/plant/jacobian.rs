//! The plant right-hand side's Jacobians in closed form, `∂f/∂x` and `∂f/∂u` in `f64`, where
//! no contact acts: the configuration rates `q̇ = V(q) ν` differentiated by hand, the
//! accelerations `ν̇ = M⁻¹ (τ(u) − h(q, ν))` by `∂ν̇/∂(q, ν) = −M⁻¹ ∂ID/∂(q, ν)` at the fixed
//! `ν̇` ([`rnea_derivatives`]) and `∂ν̇/∂u = M⁻¹ ∂τ/∂u`. A few `f64` passes replace one
//! right-hand side on dual numbers per direction.

use super::{Plant, PlantWorkspace, RotorInput, v3};
use crate::dynamics::{
    ABA_THRESHOLD, RneaTangents, Workspace, crba_solve, rnea_at, rnea_derivatives,
};
use crate::error::Result;
use crate::model::Model;
use crate::spatial::products::{cross, mat_vec};
use crate::spatial::{Mat3, Vec3};
use crate::vehicle::MAX_ROTORS;

/// Buffers of [`rhs_jacobian`].
#[derive(Clone, Debug)]
pub(crate) struct JacobianScratch {
    tangents: RneaTangents,
    nudot: Vec<f64>,
    id: Vec<f64>,
    d_q: Vec<f64>,
    d_nu: Vec<f64>,
    col: Vec<f64>,
}

impl JacobianScratch {
    fn new(model: &Model) -> Self {
        let nv = model.nv();
        Self {
            tangents: RneaTangents::new(model),
            nudot: vec![0.0; nv],
            id: vec![0.0; nv],
            d_q: vec![0.0; nv * nv],
            d_nu: vec![0.0; nv * nv],
            col: vec![0.0; nv],
        }
    }
}

/// `ẋ = f(x, u)` into `xdot` and its Jacobians `∂f/∂x` into `fx` (`nx × nx`) and `∂f/∂u` into
/// `fu` (`nx × nu`), column-major, where they have a closed form: no motor lag and no contact
/// force at the state. Returns `Ok(false)` otherwise, for the caller to differentiate
/// [`Plant::rhs`] by dual numbers.
pub(crate) fn rhs_jacobian(
    plant: &Plant,
    x: &[f64],
    u: &[f64],
    xdot: &mut [f64],
    fx: &mut [f64],
    fu: &mut [f64],
    ws: &mut PlantWorkspace<f64>,
) -> Result<bool> {
    if plant.rotors.n_states() > 0 {
        return Ok(false);
    }
    // the observation first: in contact the caller differentiates on dual numbers
    let n = plant.model.n_state();
    let obs = plant.observe(x, ws)?;
    if obs.contact.in_contact || !ws.points.is_empty() {
        return Ok(false);
    }
    let nr = plant.rotors.len();
    let thrusts = RotorInput::Thrusts(&u[..nr]);
    plant.derivative(x, &[], &obs, thrusts, &u[nr..], ws, &mut xdot[..n], &mut [])?;
    let (m, nv) = (&plant.model, plant.model.nv());
    let (q, nu) = x.split_at(nv);
    let s = ws
        .jacobian
        .get_or_insert_with(|| Box::new(JacobianScratch::new(m)));
    let d = &mut ws.dynamics;
    // the factor of M: the right-hand side's own, unless it solved by ABA
    if m.n_joints() > ABA_THRESHOLD {
        crba_solve(m, d, nu, &ws.tau)?;
    }
    // RNEA's passes at the point's ν̇
    s.nudot.copy_from_slice(&d.nudot);
    rnea_at(m, d, nu, &s.nudot, &mut s.id);
    rnea_derivatives(m, d, nu, &mut s.tangents, &mut s.d_q, &mut s.d_nu);
    let nx = 2 * nv;
    fx[..nx * nx].fill(0.0);
    fu.fill(0.0);
    configuration_rate_jacobian(q, nu, fx, nx);
    // the yaw's and the position's columns are zero
    for j in (0..2).chain(6..nx) {
        let (src, from) = if j < nv {
            (&s.d_q, j)
        } else {
            (&s.d_nu, j - nv)
        };
        for (c, &v) in s.col.iter_mut().zip(&src[from * nv..(from + 1) * nv]) {
            *c = -v;
        }
        solve_into(d, &mut s.col, &mut fx[j * nx + nv..(j + 1) * nx]);
    }
    input_jacobian(plant, u, d, &mut s.col, fu, nx);
    Ok(true)
}

/// `∂ν̇/∂u = M⁻¹ ∂τ/∂u` into the acceleration rows of `fu`: a rotor's column is the body
/// wrench of a unit thrust, a joint's the unit torque; zero for a command clamped from outside
/// its bounds (a constant, as [`Plant::rhs`] holds it).
fn input_jacobian(
    plant: &Plant,
    u: &[f64],
    d: &mut Workspace<f64>,
    col: &mut [f64],
    fu: &mut [f64],
    nx: usize,
) {
    let (nr, nv) = (plant.rotors.len(), plant.model.nv());
    let f_max = plant.rotors.f_max();
    let mut unit = [0.0; MAX_ROTORS];
    for i in 0..nr {
        if !(0.0..=f_max).contains(&u[i]) {
            continue;
        }
        unit[i] = 1.0;
        let (force, torque) = plant.rotors.wrench_of_forces(&unit[..nr]);
        unit[i] = 0.0;
        col.fill(0.0);
        col[..3].copy_from_slice(torque.as_slice());
        col[3..6].copy_from_slice(force.as_slice());
        solve_into(d, col, &mut fu[i * nx + nv..(i + 1) * nx]);
    }
    for (j, link) in plant.model.links.iter().enumerate() {
        let e = link.joint.limits.effort.unwrap_or(f64::INFINITY);
        if u[nr + j].abs() > e {
            continue;
        }
        col.fill(0.0);
        col[6 + j] = 1.0;
        solve_into(d, col, &mut fu[(nr + j) * nx + nv..(nr + j + 1) * nx]);
    }
}

/// `M⁻¹ b` by the factor in `d` (`b` is overwritten) into `out`.
fn solve_into(d: &mut Workspace<f64>, b: &mut [f64], out: &mut [f64]) {
    d.mass_factor.solve_by(b, &mut d.joint_rhs);
    out.copy_from_slice(b);
}

/// The configuration-rate rows of `fx` (column-major, `nx` rows): `q̇ = (W(φ, θ) ω, R(η) v,
/// q̇_arm)` differentiated along the Euler angles and the velocities.
fn configuration_rate_jacobian(q: &[f64], nu: &[f64], fx: &mut [f64], nx: usize) {
    let nv = q.len();
    let (omega, v) = (v3(&nu[..3]), v3(&nu[3..6]));
    let (sf, cf) = q[0].sin_cos();
    let (st, ct) = q[1].sin_cos();
    let r = crate::spatial::euler_zyx(q[0], q[1], q[2]);
    let w = crate::dynamics::euler_rate_matrix(q[0], q[1]).unwrap_or_else(|_| Mat3::zeros());
    // η̇ = (p + (q sφ + r cφ) tθ, q cφ − r sφ, (q sφ + r cφ) / cθ)
    let (a, b) = (omega[1] * sf + omega[2] * cf, omega[1] * cf - omega[2] * sf);
    let d_roll = Vec3::new(b * st / ct, -a, b / ct);
    let d_pitch = Vec3::new(a / (ct * ct), 0.0, a * st / (ct * ct));
    // R = Rz(ψ) Ry(θ) Rx(φ): ∂R/∂φ v = R (e_x × v), ∂R/∂θ v = R ((0, cφ, −sφ) × v),
    // ∂R/∂ψ v = e_z × R v
    let rv = mat_vec(&r, &v);
    let p_roll = mat_vec(&r, &cross(&Vec3::x(), &v));
    let p_pitch = mat_vec(&r, &cross(&Vec3::new(0.0, cf, -sf), &v));
    let p_yaw = cross(&Vec3::z(), &rv);
    let columns = [
        (0, d_roll, p_roll),
        (1, d_pitch, p_pitch),
        (2, Vec3::zeros(), p_yaw),
    ];
    for (j, de, dp) in columns {
        for k in 0..3 {
            fx[j * nx + k] = de[k];
            fx[j * nx + 3 + k] = dp[k];
        }
    }
    for c in 0..3 {
        for k in 0..3 {
            fx[(nv + c) * nx + k] = w[(k, c)];
            fx[(nv + 3 + c) * nx + 3 + k] = r[(k, c)];
        }
    }
    for j in 6..nv {
        fx[(nv + j) * nx + j] = 1.0;
    }
}
