//! The static wrench balance a scenario asks of its rotors, checked before it runs: at the
//! desired contact (the position reference and the arm's nominal posture at the end of the
//! run, F_d pushing along the surface's normal), the rotors must carry the weight and hold
//! the push's moment within their thrust bounds, or the run will saturate.

use super::Scenario;
use crate::closed_loop::{ClosedLoop, ImpedanceMode, VehicleControl};
use crate::dynamics::{add_tip_force, frame_in_base, rnea};
use crate::error::Result;
use crate::plant::PlantWorkspace;
use crate::spatial::Vec3;
use crate::spatial::products::{cross, mat_tr_vec};

/// Roll and pitch `(φ, θ)` at yaw `ψ` that point the body z axis along `d` (Z-Y-X Euler
/// angles: `R e₃ = d / |d|`).
fn attitude_along(d: [f64; 3], yaw: f64) -> (f64, f64) {
    let (s, c) = yaw.sin_cos();
    let (dx, dy) = (c * d[0] + s * d[1], -s * d[0] + c * d[1]);
    let theta = dx.atan2(d[2]);
    let phi = (-dy).atan2((dx * dx + d[2] * d[2]).sqrt());
    (phi, theta)
}

/// The rotor thrusts (unclamped, N) that hold the vehicle at rest at the desired contact of
/// `sc`: the rigid-body balance `τ = g(q) − Jᵀ F` (paper eq. 19 at rest) with the contact
/// force `F = F_d n`, the base entries allocated to the rotors; `None` for the wrench
/// controller (whose level attitude takes the push by the body force).
pub(super) fn static_balance_thrusts(sc: &Scenario, sys: &ClosedLoop) -> Result<Option<Vec<f64>>> {
    let plant = sys.plant();
    let m = plant.model();
    let controller = sys.controller();
    if controller.options().vehicle == VehicleControl::Wrench {
        return Ok(None);
    }
    let refs = controller.references();
    let mut x = vec![0.0; m.n_state()];
    for k in 0..3 {
        x[3 + k] = refs.position[k].eval(sc.t_end)[0];
    }
    x[2] = refs.yaw;
    let posture = match sys.posture() {
        p if p.len() == m.n_joints() => p,
        _ => &sc.initial.joints[..],
    };
    x[6..6 + m.n_joints()].copy_from_slice(posture);
    let touchable = plant.wall().is_some() || !plant.surfaces().is_empty();
    let f_d = match controller.options().impedance {
        ImpedanceMode::Force { f_d } if touchable && f_d > 0.0 => f_d,
        _ => 0.0,
    };
    let mut pws = PlantWorkspace::new(plant);
    let n = plant.observe(&x, &mut pws)?.contact.normal;
    let force = [f_d * n[0], f_d * n[1], f_d * n[2]];
    let weight = m.total_mass() * m.gravity;
    let (phi, theta) = attitude_along([-force[0], -force[1], weight - force[2]], refs.yaw);
    x[0] = phi;
    x[1] = theta;
    let nv = m.nv();
    let ws = &mut pws.dynamics;
    let mut tau = vec![0.0; nv];
    rnea(m, ws, &x[..nv], &vec![0.0; nv], &vec![0.0; nv], &mut tau);
    let tip = plant.tip_frame();
    let r_b = frame_in_base(m, ws, tip);
    let f_b = mat_tr_vec(&ws.rotation(), &Vec3::new(force[0], force[1], force[2]));
    let moment = cross(&r_b, &f_b);
    add_tip_force(m, ws, tip, &r_b, &-f_b, &-moment, &mut tau);
    let torque = Vec3::new(tau[0], tau[1], tau[2]);
    let alloc = plant.rotors().allocate(tau[5], &torque);
    Ok(Some(alloc.force_unclamped[..alloc.n].to_vec()))
}

/// A warning line when the static balance of [`static_balance_thrusts`] needs a rotor
/// thrust outside `[0, k_T w_max²]`: the scenario is infeasible as posed (it runs, and its
/// rotors saturate). Empty when every thrust is within its bounds.
pub(super) fn static_balance_warning(sc: &Scenario, sys: &ClosedLoop) -> Result<Vec<String>> {
    let Some(thrusts) = static_balance_thrusts(sc, sys)? else {
        return Ok(Vec::new());
    };
    let f_max = sys.plant().rotors().f_max();
    let tol = 1e-9 * f_max;
    let out: Vec<String> = thrusts
        .iter()
        .enumerate()
        .filter(|(_, f)| **f < -tol || **f > f_max + tol)
        .map(|(i, f)| format!("rotor {} {f:.3} N", i + 1))
        .collect();
    if out.is_empty() {
        return Ok(Vec::new());
    }
    let push = match sys.controller().options().impedance {
        ImpedanceMode::Force { f_d } if f_d > 0.0 => format!(" and push F_d = {f_d} N"),
        _ => String::new(),
    };
    Ok(vec![format!(
        "warning: infeasible static balance: to hold the weight{push} at the desired contact the rotors need {} (bounds 0 to {f_max:.3} N); the rotors will saturate",
        out.join(", ")
    )])
}

impl Scenario {
    /// The warning of an infeasible static balance at the desired contact: holding the weight
    /// and pushing F_d there needs a rotor thrust outside its bounds. For a caller that
    /// reports it before the run; the run's summary carries it too.
    pub fn static_balance_warnings(&self) -> Result<Vec<String>> {
        static_balance_warning(self, &self.closed_loop(None)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hover with no push needs the weight shared among the rotors; the paper's wall at
    /// F_d = 1 N tilts the thrust by atan(f / (m g)) (paper §5), and the thrusts sum to
    /// the tilted thrust `sqrt(f² + (m g)²)`.
    #[test]
    fn the_paper_wall_balance_is_the_tilted_weight() {
        let sc = super::super::builtin("force-tracking").unwrap();
        let sys = sc.closed_loop(None).unwrap();
        let f = static_balance_thrusts(&sc, &sys).unwrap().unwrap();
        let m = sys.model();
        let w = m.total_mass() * m.gravity;
        let total: f64 = f.iter().sum();
        assert!((total - (1.0f64 + w * w).sqrt()).abs() < 1e-9, "{total}");
        assert!(static_balance_warning(&sc, &sys).unwrap().is_empty());
        let (phi, theta) = attitude_along([1.0, 0.0, w], 0.0);
        assert_eq!(phi, 0.0);
        assert!((theta - (1.0 / w).atan()).abs() < 1e-15);
    }
}
