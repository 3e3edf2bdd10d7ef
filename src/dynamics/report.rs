//! The dynamics quantities of one state, as `muav dynamics` prints them.

use super::{StateJacobian, Workspace, coupling_wrench, crba, nonlinear_effects, state_derivative};
use crate::error::{Error, Result};
use crate::model::Model;
use serde::{Deserialize, Serialize};

/// The input of `muav dynamics`: a state of paper eq. (8) and a generalized force.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsInput {
    /// `[φ, θ, ψ, x, y, z, a…, p, q, r, u, v, w, b…]`.
    pub state: Vec<f64>,
    /// `[τ_x, τ_y, τ_z, f_x, f_y, f_z, joint torques…]` (body axes).
    pub tau: Vec<f64>,
}

impl DynamicsInput {
    /// Parses and checks JSON text for `model`; errors name the field and say what is wrong,
    /// prefixed by `source`.
    pub fn from_json(text: &str, source: &str, model: &Model) -> Result<Self> {
        let input: DynamicsInput = serde_json::from_str(text).map_err(|e| {
            Error::input_line(format!(
                "{source}: line {}, column {}: {}",
                e.line(),
                e.column(),
                strip_position(&e.to_string())
            ))
        })?;
        input.checked(&format!("{source}: "), model)
    }

    /// Checks the lengths of `state` and `tau` for `model` and that the pitch is short of
    /// ±90°; messages start with `prefix` (a file name and `": "`, or nothing).
    pub fn checked(self, prefix: &str, model: &Model) -> Result<Self> {
        let check = |name: &str, v: &[f64], n: usize| -> Result<()> {
            if v.len() != n {
                return Err(Error::input_line(format!(
                    "{prefix}{name}: expected {n} numbers, got {}",
                    v.len()
                )));
            }
            Ok(())
        };
        check("state", &self.state, model.n_state())?;
        check("tau", &self.tau, model.nv())?;
        if self.state[1].abs() >= std::f64::consts::FRAC_PI_2 - 1e-6 {
            return Err(Error::input_line(format!(
                "{prefix}state[1]: pitch theta = {} is at or beyond ±90°, where the Euler rates are singular",
                self.state[1]
            )));
        }
        Ok(self)
    }
}

fn strip_position(msg: &str) -> String {
    match msg.find(" at line ") {
        Some(k) => msg[..k].to_string(),
        None => msg.to_string(),
    }
}

/// The dynamics at one state: mass matrix, bias, forward-dynamics acceleration,
/// state derivative, and the coupling wrench at that acceleration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DynamicsReport {
    /// M(q), nv × nv.
    pub mass_matrix: Vec<Vec<f64>>,
    /// h(q, ν).
    pub bias: Vec<f64>,
    /// ν̇ = M⁻¹ (τ − h).
    pub nudot: Vec<f64>,
    /// Ẋ of paper eq. (9).
    pub state_derivative: Vec<f64>,
    /// Force the arm exerts on the vehicle (body axes, N).
    pub coupling_force: [f64; 3],
    /// Torque the arm exerts on the vehicle about its centre of mass (body axes, N·m).
    pub coupling_torque: [f64; 3],
    /// ∂Ẋ/∂X by automatic differentiation, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub state_jacobian: Option<Vec<Vec<f64>>>,
}

/// Evaluates the dynamics report for `input` (with the AD Jacobian when `jacobian`).
pub fn dynamics_report(
    model: &Model,
    input: &DynamicsInput,
    jacobian: bool,
) -> Result<DynamicsReport> {
    let nv = model.nv();
    let n = model.n_state();
    let mut ws = Workspace::<f64>::new(model);
    let (q, nu) = input.state.split_at(nv);
    let mut dx = vec![0.0; n];
    state_derivative(model, &mut ws, &input.state, &input.tau, &mut dx)?;
    let nudot = ws.nudot.clone();
    crba(model, &mut ws, q);
    let mass_matrix = (0..nv)
        .map(|r| ws.mass[r * nv..(r + 1) * nv].to_vec())
        .collect();
    nonlinear_effects(model, &mut ws, q, nu);
    let bias = ws.bias.clone();
    let c = coupling_wrench(model, &mut ws, q, nu, &nudot);
    let state_jacobian = if jacobian {
        let mut j = vec![0.0; n * n];
        let mut f = vec![0.0; n];
        StateJacobian::<8>::new(model).compute(model, &input.state, &input.tau, &mut f, &mut j)?;
        Some((0..n).map(|r| j[r * n..(r + 1) * n].to_vec()).collect())
    } else {
        None
    };
    let all = dx.iter().chain(&nudot).chain(&bias);
    if !all.clone().all(|v| v.is_finite()) {
        return Err(Error::diverged("the dynamics are not finite at this state"));
    }
    Ok(DynamicsReport {
        mass_matrix,
        bias,
        nudot,
        state_derivative: dx,
        coupling_force: [c.lin[0], c.lin[1], c.lin[2]],
        coupling_torque: [c.ang[0], c.ang[1], c.ang[2]],
        state_jacobian,
    })
}
