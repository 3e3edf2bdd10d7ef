//! A force at a body-fixed point as a generalized force, `τ += J_linᵀ F` (paper eq. 19),
//! without forming the Jacobian.

use super::Workspace;
use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::spatial::products::{cross, mat_tr_vec_f64};

/// Adds the arm's part of `J_linᵀ F` to `tau` (joint entries at [`Model::joint_index`]), for a force `F = R f_b`
/// with vehicle-axes components `f_b` acting at frame `frame`, whose vehicle-axes position is
/// `r_b` ([`crate::dynamics::frame_in_base`]); `J_lin` are the linear rows of
/// [`crate::dynamics::frame_jacobian`]. For joint j on the frame's chain, with `i_X_0 =
/// (E_j, r_j)` and `a_j` its axis in vehicle axes `E_jᵀ a`, the entry is
/// `a_j · ((r_b − r_j) × f_b)` (revolute) or `a_j · f_b` (prismatic). The vehicle's entries
/// are `r_b × f_b` (rotation) and `f_b` (translation); the caller adds those. Needs the joint
/// transforms of the configuration in `ws`.
pub fn add_arm_point_force<T: Scalar>(
    model: &Model,
    ws: &Workspace<T>,
    frame: usize,
    r_b: &Vec3<T>,
    f_b: &Vec3<T>,
    tau: &mut [T],
) {
    add_body_point_force(model, ws, model.frames[frame].body, r_b, f_b, tau);
}

/// [`add_arm_point_force`] for a point of body `body` (vehicle-axes position `r_b`).
pub fn add_body_point_force<T: Scalar>(
    model: &Model,
    ws: &Workspace<T>,
    body: usize,
    r_b: &Vec3<T>,
    f_b: &Vec3<T>,
    tau: &mut [T],
) {
    let mut j = body;
    while j != 0 {
        let x = &ws.x0[j];
        let joint = &model.links[j - 1].joint;
        let a = mat_tr_vec_f64(&x.rot, &joint.axis);
        let along = match joint.kind {
            JointKind::Revolute => cross(&(r_b - x.trans), f_b),
            JointKind::Prismatic => *f_b,
        };
        tau[Model::body_joint_index(j)] += a[0] * along[0] + a[1] * along[1] + a[2] * along[2];
        j = model.parent(j);
    }
}

/// Adds the arm's gravity torque `g_q(q)` to the joint entries of `tau`: the joint torques
/// that hold every link's weight at the configuration in `ws` (the joint part of
/// `−Σ_i J_iᵀ m_i g` over the links' centres of mass, gravity along world −z).
pub fn add_gravity_torque<T: Scalar>(model: &Model, ws: &Workspace<T>, tau: &mut [T]) {
    let r = &ws.rot;
    // world +z in vehicle axes: the third row of R
    let up = Vec3::new(r[(2, 0)], r[(2, 1)], r[(2, 2)]);
    for (i, link) in model.links.iter().enumerate() {
        let x = &ws.x0[i + 1];
        let com = x.trans + mat_tr_vec_f64(&x.rot, &link.body.com);
        let w = link.body.mass * model.gravity;
        let lift = Vec3::new(up[0] * w, up[1] * w, up[2] * w);
        add_body_point_force(model, ws, i + 1, &com, &lift, tau);
    }
}

/// Adds a force at the tip, in full: `τ += J_linᵀ F` for the vehicle's rotation (`moment =
/// r_b × f_b`), translation (`f_b`) and the arm (`add_arm_point_force`); `moment` is passed
/// in because the closed loop's contact feed-forward has it at hand.
pub fn add_tip_force<T: Scalar>(
    model: &Model,
    ws: &Workspace<T>,
    frame: usize,
    r_b: &Vec3<T>,
    f_b: &Vec3<T>,
    moment: &Vec3<T>,
    tau: &mut [T],
) {
    for k in 0..3 {
        tau[k] += moment[k];
        tau[3 + k] += f_b[k];
    }
    add_arm_point_force(model, ws, frame, r_b, f_b, tau);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{frame_in_base, frame_jacobian, frame_position, joint_transforms};
    use crate::spatial::products::mat_tr_vec;

    /// `J_linᵀ F` without the Jacobian equals the product with [`frame_jacobian`], and
    /// [`frame_in_base`] agrees with [`frame_position`].
    #[test]
    fn matches_the_jacobian_transpose() {
        let m = Model::paper();
        let nv = m.nv();
        let tip = m.frame_index("tip").unwrap();
        let mut ws = Workspace::<f64>::new(&m);
        let q = [0.1, -0.2, 0.3, 1.0, 2.0, 3.0, 0.7];
        joint_transforms(&m, &mut ws, &q);
        let pos = Vec3::new(1.0, 2.0, 3.0);
        let f_world = Vec3::new(-1.5, 0.4, 0.9);
        let rot = ws.rotation();
        let r_b = frame_in_base(&m, &ws, tip);
        assert!((pos + rot * r_b - frame_position(&m, &ws, &pos, tip)).norm() < 1e-15);
        let mut jac = vec![0.0; 6 * nv];
        frame_jacobian(&m, &ws, tip, &mut jac);
        let f_b = mat_tr_vec(&rot, &f_world);
        let moment = cross(&r_b, &f_b);
        let mut tau = vec![0.0; nv];
        for k in 0..3 {
            tau[k] = moment[k];
            tau[3 + k] = f_b[k];
        }
        add_arm_point_force(&m, &ws, tip, &r_b, &f_b, &mut tau);
        for (col, t) in tau.iter().enumerate() {
            let want: f64 = (0..3).map(|i| jac[(3 + i) * nv + col] * f_world[i]).sum();
            assert!((t - want).abs() < 1e-14, "column {col}: {t} vs {want}");
        }
    }

    /// The gravity torque balances the joint part of the generalized gravity force, which is
    /// the bias `h(q, 0)` of the dynamics at rest.
    #[test]
    fn gravity_torque_is_the_bias_at_rest() {
        use crate::dynamics::nonlinear_effects;
        let m = Model::paper();
        let nv = m.nv();
        let mut ws = Workspace::<f64>::new(&m);
        let q = [0.1, -0.2, 0.3, 1.0, 2.0, 3.0, 0.7];
        nonlinear_effects(&m, &mut ws, &q, &vec![0.0; nv]);
        let h = ws.bias.clone();
        joint_transforms(&m, &mut ws, &q);
        let mut tau = vec![0.0; nv];
        add_gravity_torque(&m, &ws, &mut tau);
        assert!((tau[6] - h[6]).abs() < 1e-14, "{} vs {}", tau[6], h[6]);
        assert!(tau[6].abs() > 0.01);
    }
}
