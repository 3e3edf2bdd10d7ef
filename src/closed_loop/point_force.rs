//! A force at a body-fixed point as a generalized force, `τ += J_linᵀ F` (paper eq. 19),
//! without forming the Jacobian.

use crate::dynamics::Workspace;
use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::Vec3;
use crate::spatial::products::{cross, mat_vec};

/// Adds the arm's part of `J_linᵀ F` to `tau` (entries `6 + …`), for a force `F = R f_b`
/// with vehicle-axes components `f_b` acting at frame `frame`, whose vehicle-axes position is
/// `r_b` ([`frame_in_base`]); `J_lin` are the linear rows of
/// [`crate::dynamics::frame_jacobian`]. For joint j on the frame's chain, with `E_j` the
/// rotation of `body_from_base(j)` and `p_j` the point relative to the joint in body j axes,
/// the entry is `a_j · (p_j × E_j f_b)` (revolute) or `a_j · E_j f_b` (prismatic). The
/// vehicle's entries are `r_b × f_b` (rotation) and `f_b` (translation); the caller adds
/// those. Needs the joint transforms of the configuration in `ws`.
pub fn add_arm_point_force<T: Scalar>(
    model: &Model,
    ws: &Workspace<T>,
    frame: usize,
    r_b: &Vec3<T>,
    f_b: &Vec3<T>,
    tau: &mut [T],
) {
    let mut j = model.frames[frame].body;
    while j != 0 {
        let x = ws.body_from_base(j);
        let joint = &model.links[j - 1].joint;
        let f_j = mat_vec(&x.rot, f_b);
        let along = match joint.kind {
            JointKind::Revolute => cross(&mat_vec(&x.rot, &(r_b - x.trans)), &f_j),
            JointKind::Prismatic => f_j,
        };
        let a = &joint.axis;
        tau[5 + j] += along[0] * a[0] + along[1] * a[1] + along[2] * a[2];
        j = model.parent(j);
    }
}

/// The frame's position in vehicle (body B) coordinates, `i_X_0⁻¹ p` for a frame at `p` on
/// body i (the same as the dynamics' own `frame_in_base`, which the dynamics module does not
/// export).
pub fn frame_in_base<T: Scalar>(model: &Model, ws: &Workspace<T>, frame: usize) -> Vec3<T> {
    let fr = &model.frames[frame];
    let p = fr.position.map(T::c);
    if fr.body == 0 {
        p
    } else {
        ws.body_from_base(fr.body).point_to_parent(&p)
    }
}
