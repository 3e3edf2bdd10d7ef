//! Per-evaluation buffers of the dynamics algorithms, allocated once per model.

use super::euler::{
    GIMBAL_LOCK_COS, check_gimbal_lock, rate_matrix_from_sin_cos, rate_matrix_of_sin_cos,
};
use super::first_order::{RealParts, is_first_order};
use super::mass_factor::MassFactor;
use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::products::cross_coordinate;
use crate::spatial::{CoordinateRotation, Force, Mat3, Motion, SpatialInertia, Transform, Vec3};
use nalgebra::Matrix6;

/// How a joint's axis sits in its frame, detected once when the workspace is built so that
/// the kinematics can skip products by zero axis components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AxisKind {
    /// The coordinate axis `sign · e_k`.
    Coordinate(usize, f64),
    /// Any other unit axis.
    General,
}

impl AxisKind {
    fn of(axis: &Vec3<f64>) -> Self {
        for k in 0..3 {
            let (i, j) = ((k + 1) % 3, (k + 2) % 3);
            if axis[i] == 0.0 && axis[j] == 0.0 && axis[k].abs() == 1.0 {
                return AxisKind::Coordinate(k, axis[k]);
            }
        }
        AxisKind::General
    }
}

/// Preallocated buffers for every algorithm of [`crate::dynamics`], for one model and one
/// scalar type. Creating it is the only allocation; the algorithms themselves allocate nothing.
/// Results that callers read are public: [`Workspace::mass`], [`Workspace::bias`],
/// [`Workspace::nudot`].
///
/// Per-body vectors are indexed by body (0 = the vehicle, `i ≥ 1` = the body of link
/// `i − 1`); "body `i` coordinates" is the frame of body `i` (for the vehicle, frame B at its
/// centre of mass), a joint's frame is its child body's. Generalized vectors (`mass`, `bias`,
/// `nudot`) follow `ν = [p, q, r, u, v, w, ȧ…]`, joint entries at
/// [`Model::body_joint_index`]. The constant entries are the model's, converted once to `T`
/// for speed; in debug builds every algorithm checks that the workspace was built for the
/// model it is given ([`Workspace::belongs_to`]) and that the slices have its dimensions.
#[derive(Clone, Debug)]
pub struct Workspace<T: Scalar> {
    /// Number of bodies, the vehicle included.
    pub(crate) nb: usize,
    /// Dimension of `q` and of `ν`: 6 + the number of joints.
    pub(crate) nv: usize,
    /// Spatial inertia of each body about the body origin, in body coordinates (constant).
    pub(crate) inertia: Vec<SpatialInertia<T>>,
    /// The same body inertias in `f64`, for `T × f64` products.
    pub(crate) inertia_re: Vec<SpatialInertia<f64>>,
    /// Joint placement `X_tree` of body `i`: parent coordinates to joint-frame coordinates at
    /// `q_i = 0` (constant; entry 0 the identity).
    pub(crate) tree: Vec<Transform<T>>,
    /// Motion subspace `S_i` of body `i`'s joint, in body `i` coordinates (constant).
    pub(crate) s: Vec<Motion<T>>,
    /// Joint axis of body `i`'s joint, unit, in its joint frame (constant).
    pub(crate) axis: Vec<Vec3<f64>>,
    /// Whether each joint axis is a signed coordinate axis.
    pub(crate) axis_kind: Vec<AxisKind>,
    /// Whether each joint placement's rotation is exactly the identity.
    pub(crate) tree_rot_identity: Vec<bool>,
    /// Revolute joints about a signed coordinate axis `(k, sign)` with an identity placement:
    /// their `i_X_parent` is a pure [`CoordinateRotation`].
    pub(crate) pure_axis: Vec<Option<(usize, f64)>>,
    /// That rotation (parent to body `i` coordinates) from the last kinematics pass, for the
    /// joints in `pure_axis`.
    pub(crate) coord_rot: Vec<Option<CoordinateRotation<T>>>,
    /// Kind of body `i`'s joint (constant).
    pub(crate) kind: Vec<JointKind>,
    /// Parent body of body `i` (constant; entry 0 unused).
    pub(crate) parent: Vec<usize>,
    /// `i_X_λ(i)`: parent coordinates to body `i` coordinates (entry 0 unused).
    pub(crate) xup: Vec<Transform<T>>,
    /// `i_X_0`: vehicle (body 0) coordinates to body `i` coordinates.
    pub(crate) x0: Vec<Transform<T>>,
    /// Body-to-world rotation of the vehicle, R(φ, θ, ψ).
    pub(crate) rot: Mat3<T>,
    /// `[sin, cos]` of the roll φ and the pitch θ from the last kinematics pass.
    pub(crate) euler_sin_cos: [[T; 2]; 2],
    /// Twist `v_i` of body `i`, in body `i` coordinates.
    pub(crate) v: Vec<Motion<T>>,
    /// Spatial acceleration `a_i` of body `i` (gravity folded into the base's), in body `i`
    /// coordinates.
    pub(crate) a: Vec<Motion<T>>,
    /// Net wrench `f_i` on body `i` (RNEA), in body `i` coordinates, accumulated toward the
    /// root by the backward pass.
    pub(crate) f: Vec<Force<T>>,
    /// Composite inertia `I^c_i` of the subtree at body `i` (CRBA), in body `i` coordinates.
    pub(crate) ic: Vec<SpatialInertia<T>>,
    /// Articulated-body inertia `I^A_i` (ABA), in body `i` coordinates.
    pub(crate) ia: Vec<Matrix6<T>>,
    /// Articulated bias wrench `p^A_i` (ABA), in body `i` coordinates.
    pub(crate) pa: Vec<Force<T>>,
    /// Velocity-product acceleration `c_i = v_i × S_i q̇_i` (ABA), in body `i` coordinates.
    pub(crate) c: Vec<Motion<T>>,
    /// `U_i = I^A_i S_i` (ABA), in body `i` coordinates.
    pub(crate) uf: Vec<Force<T>>,
    /// `D_i = S_iᵀ U_i` (ABA), per body.
    pub(crate) d: Vec<T>,
    /// `u_i = τ_i − S_iᵀ p^A_i` (ABA), per body.
    pub(crate) u: Vec<T>,
    /// Mass matrix M(q), row-major nv × nv (after [`crate::dynamics::crba`]).
    pub mass: Vec<T>,
    /// Bias h(q, ν) (after [`crate::dynamics::nonlinear_effects`]).
    pub bias: Vec<T>,
    /// Generalized acceleration ν̇ (after forward dynamics).
    pub nudot: Vec<T>,
    /// Block factorisation of the mass matrix (after forward dynamics by CRBA).
    pub(crate) mass_factor: MassFactor<T>,
    /// A generalized vector of scratch space (length nv).
    pub(crate) scratch: Vec<T>,
    /// The joint part of a right-hand side in the mass-matrix solve (by this workspace's factor,
    /// or for a first-order dual `T` by the `f64` factor in [`Self::real`]).
    pub(crate) joint_rhs: Vec<T>,
    /// For a first-order dual `T`: the `f64` workspace its real parts are computed in.
    pub(crate) real: Option<Box<RealParts>>,
}

impl<T: Scalar> Workspace<T> {
    /// Whether this workspace was built for `model`: the same tree, joints, placements and
    /// inertias (what it copied when created).
    pub fn belongs_to(&self, model: &Model) -> bool {
        self.nb == model.n_bodies()
            && self.nv == model.nv()
            && self.inertia_re[0] == model.base.spatial_inertia()
            && model.links.iter().enumerate().all(|(k, l)| {
                let i = k + 1;
                self.parent[i] == l.parent
                    && self.kind[i] == l.joint.kind
                    && self.axis[i] == l.joint.axis
                    && self.tree[i].values() == l.joint.placement
                    && self.inertia_re[i] == l.body.spatial_inertia()
            })
    }

    /// Debug builds: panics unless this workspace belongs to `model` and every length in
    /// `generalized` (of `q`, `ν`, `τ`, … slices) is its `nv`. Release builds: nothing.
    #[inline(always)]
    pub(crate) fn debug_check(&self, model: &Model, generalized: &[usize]) {
        debug_assert!(
            self.belongs_to(model),
            "dynamics workspace used with a model it was not built for"
        );
        debug_assert!(
            generalized.iter().all(|&n| n >= self.nv),
            "generalized vector shorter than nv = {} (got {generalized:?})",
            self.nv
        );
    }
}

impl<T: Scalar> Workspace<T> {
    /// Allocates the buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.n_bodies();
        let nv = model.nv();
        let mut inertia_re = vec![model.base.spatial_inertia()];
        let mut tree = vec![Transform::identity()];
        let mut s = vec![Motion::zero()];
        let mut axis = vec![Vec3::zeros()];
        let mut axis_kind = vec![AxisKind::General];
        let mut tree_rot_identity = vec![true];
        let mut pure_axis = vec![None];
        let mut kind = vec![JointKind::Revolute];
        let mut parent = vec![0];
        for l in &model.links {
            inertia_re.push(l.body.spatial_inertia());
            tree.push(Transform::from_f64(&l.joint.placement));
            let k = l.joint.axis.map(T::c);
            s.push(match l.joint.kind {
                JointKind::Revolute => Motion::new(k, Vec3::zeros()),
                JointKind::Prismatic => Motion::new(Vec3::zeros(), k),
            });
            axis.push(l.joint.axis);
            axis_kind.push(AxisKind::of(&l.joint.axis));
            let rot_identity = l.joint.placement.rot == Mat3::identity();
            tree_rot_identity.push(rot_identity);
            pure_axis.push(match (l.joint.kind, AxisKind::of(&l.joint.axis)) {
                (JointKind::Revolute, AxisKind::Coordinate(k, sign))
                    if rot_identity && l.joint.placement.trans == Vec3::zeros() =>
                {
                    Some((k, sign))
                }
                _ => None,
            });
            kind.push(l.joint.kind);
            parent.push(l.parent);
        }
        let zero = T::zero();
        Self {
            nb,
            nv,
            inertia: inertia_re.iter().map(SpatialInertia::from_f64).collect(),
            inertia_re,
            tree,
            s,
            axis,
            axis_kind,
            tree_rot_identity,
            pure_axis,
            coord_rot: vec![None; nb],
            kind,
            parent,
            xup: vec![Transform::identity(); nb],
            x0: vec![Transform::identity(); nb],
            rot: Mat3::identity(),
            euler_sin_cos: [[zero, T::one()]; 2],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            ic: vec![SpatialInertia::zero(); nb],
            ia: vec![Matrix6::zeros(); nb],
            pa: vec![Force::zero(); nb],
            c: vec![Motion::zero(); nb],
            uf: vec![Force::zero(); nb],
            d: vec![zero; nb],
            u: vec![zero; nb],
            mass: vec![zero; nv * nv],
            bias: vec![zero; nv],
            nudot: vec![zero; nv],
            mass_factor: MassFactor::new(nb - 1),
            scratch: vec![zero; nv],
            joint_rhs: vec![zero; nb - 1],
            real: is_first_order::<T>().then(|| Box::new(RealParts::new(model))),
        }
    }

    /// Number of bodies (base included).
    pub fn n_bodies(&self) -> usize {
        self.nb
    }

    /// Dimension of the generalized velocity.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// The vehicle's body-to-world rotation computed by the last kinematics pass.
    pub fn rotation(&self) -> Mat3<T> {
        self.rot
    }

    /// The Euler-rate matrix `W(φ, θ)` ([`crate::dynamics::euler_rate_matrix`]) of the last
    /// kinematics pass, from the sines and cosines it already holds. Errors at gimbal lock.
    pub fn euler_rates(&self) -> crate::error::Result<Mat3<T>> {
        let [phi, pitch] = self.euler_sin_cos;
        // the pitch angle only names itself in the gimbal-lock error
        let (st, ct) = (pitch[0].val(), pitch[1].val());
        let theta = if ct.abs() < GIMBAL_LOCK_COS {
            st.atan2(ct)
        } else {
            0.0
        };
        rate_matrix_from_sin_cos(phi, pitch, theta)
    }

    /// The gimbal-lock error of [`Self::euler_rates`], alone.
    #[inline(always)]
    pub fn check_attitude(&self) -> crate::error::Result<()> {
        let pitch = self.euler_sin_cos[1];
        let (st, ct) = (pitch[0].val(), pitch[1].val());
        if ct.abs() < GIMBAL_LOCK_COS {
            return check_gimbal_lock(ct, st.atan2(ct));
        }
        Ok(())
    }

    /// [`Self::euler_rates`] for a pitch that [`Self::check_attitude`] accepted.
    #[inline(always)]
    pub fn euler_rates_checked(&self) -> Mat3<T> {
        let [phi, pitch] = self.euler_sin_cos;
        rate_matrix_of_sin_cos(phi, pitch)
    }

    /// `cos φ cos θ` of the last kinematics pass (the vehicle's tilt factor).
    pub fn tilt(&self) -> T {
        self.euler_sin_cos[0][1] * self.euler_sin_cos[1][1]
    }

    /// Body `i`'s twist (body coordinates) from the last velocity pass.
    pub fn twist(&self, i: usize) -> Motion<T> {
        self.v[i]
    }

    /// `i_X_0`, vehicle coordinates to body `i` coordinates, from the last kinematics pass.
    pub fn body_from_base(&self, i: usize) -> Transform<T> {
        self.x0[i]
    }

    /// Writes the values (real parts) of the kinematics that the dynamics passes read — `R`,
    /// every `i_X_λ(i)` and coordinate rotation, the body twists — into the `f64` workspace
    /// `re` of the same model: what [`joint_transforms`](super::joint_transforms) and
    /// [`velocities`](super::velocities) would compute from the values of `(q, ν)`, since the
    /// value part of dual arithmetic is the `f64` arithmetic (up to the sign of a zero
    /// `sin`). `i_X_0` and the Euler sines are not copied.
    pub(crate) fn kinematics_values_into(&self, re: &mut Workspace<f64>) {
        re.rot = self.rot.map(|x| x.val());
        let bodies = re.xup.iter_mut().zip(&mut re.coord_rot).zip(&mut re.v);
        let from = self.xup.iter().zip(&self.coord_rot).zip(&self.v);
        for (((xup, coord_rot), v), ((xup_t, coord_rot_t), v_t)) in bodies.zip(from) {
            *xup = xup_t.values();
            *coord_rot = coord_rot_t.as_ref().map(CoordinateRotation::values);
            *v = v_t.values();
        }
    }

    /// Mass-matrix entry (row, column).
    pub fn mass_entry(&self, r: usize, c: usize) -> T {
        self.mass[r * self.nv + c]
    }
}

/// `x` times the sign of a coordinate axis (`±1`), exactly.
#[inline(always)]
fn signed<T: Scalar>(x: T, sign: f64) -> T {
    if sign < 0.0 { -x } else { x }
}

impl<T: Scalar> Workspace<T> {
    /// `m += S_i q̇`: adds joint `i`'s motion at rate (or acceleration) `qd` in place, touching
    /// only the axis components.
    #[inline(always)]
    pub(crate) fn add_joint_motion(&self, i: usize, m: &mut Motion<T>, qd: T) {
        let part = match self.kind[i] {
            JointKind::Revolute => &mut m.ang,
            JointKind::Prismatic => &mut m.lin,
        };
        match self.axis_kind[i] {
            AxisKind::Coordinate(k, sign) => part[k] += signed(qd, sign),
            AxisKind::General => *part += crate::spatial::products::scale_f64(&self.axis[i], qd),
        }
    }

    /// `v × S_i q̇`: the velocity-product term of joint `i` at rate `qd` (Featherstone's
    /// `c_i`), without the products by the zero components of `S_i q̇`.
    #[inline(always)]
    pub(crate) fn cross_joint_motion(&self, i: usize, v: &Motion<T>, qd: T) -> Motion<T> {
        let along = |a: &Vec3<T>| match self.axis_kind[i] {
            AxisKind::Coordinate(k, sign) => cross_coordinate(a, k, signed(qd, sign)),
            AxisKind::General => crate::spatial::products::cross(
                a,
                &crate::spatial::products::scale_f64(&self.axis[i], qd),
            ),
        };
        match self.kind[i] {
            // (ω, v) × (s, 0) = (ω × s, v × s)
            JointKind::Revolute => Motion::new(along(&v.ang), along(&v.lin)),
            // (ω, v) × (0, s) = (0, ω × s)
            JointKind::Prismatic => Motion::new(Vec3::zeros(), along(&v.ang)),
        }
    }

    /// `I S_i`: the wrench of the inertia `inertia` (in body `i` coordinates) moving with joint
    /// `i`'s unit motion, without the products by the zero components of `S_i`.
    #[inline(always)]
    pub(crate) fn inertia_times_joint(&self, i: usize, inertia: &SpatialInertia<T>) -> Force<T> {
        let AxisKind::Coordinate(k, sign) = self.axis_kind[i] else {
            return inertia.mul_motion(&self.s[i]);
        };
        let one = signed(T::one(), sign);
        match self.kind[i] {
            // I (s e_k, 0) = (s Ī e_k, −h × s e_k)
            JointKind::Revolute => {
                let col = Vec3::new(
                    signed(inertia.rot[(0, k)], sign),
                    signed(inertia.rot[(1, k)], sign),
                    signed(inertia.rot[(2, k)], sign),
                );
                Force::new(col, -cross_coordinate(&inertia.h, k, one))
            }
            // I (0, s e_k) = (h × s e_k, m s e_k)
            JointKind::Prismatic => {
                let mut lin = Vec3::zeros();
                lin[k] = signed(inertia.mass, sign);
                Force::new(cross_coordinate(&inertia.h, k, one), lin)
            }
        }
    }

    /// `i_X_λ(i) m`: a motion of the parent body in body `i` coordinates.
    #[inline(always)]
    pub(crate) fn xup_motion(&self, i: usize, m: &Motion<T>) -> Motion<T> {
        match &self.coord_rot[i] {
            Some(r) => Motion::new(r.apply(&m.ang), r.apply(&m.lin)),
            None => self.xup[i].apply_motion(m),
        }
    }

    /// `i_X_λ(i)ᵀ f`: a wrench on body `i` in parent coordinates.
    #[inline(always)]
    pub(crate) fn xup_tr_force(&self, i: usize, f: &Force<T>) -> Force<T> {
        match &self.coord_rot[i] {
            Some(r) => Force::new(r.apply_tr(&f.ang), r.apply_tr(&f.lin)),
            None => self.xup[i].inv_apply_force(f),
        }
    }

    /// `i_X_λ(i)ᵀ I i_X_λ(i)`: an inertia of body `i` in parent coordinates.
    #[inline(always)]
    pub(crate) fn inertia_to_parent(
        &self,
        i: usize,
        inertia: &SpatialInertia<T>,
    ) -> SpatialInertia<T> {
        match &self.coord_rot[i] {
            Some(r) => SpatialInertia {
                mass: inertia.mass,
                h: r.apply_tr(&inertia.h),
                rot: r.congruence_tr(&inertia.rot),
            },
            None => inertia.to_parent(&self.xup[i]),
        }
    }

    /// `S_iᵀ f`: the component of the wrench `f` along joint `i`'s motion subspace.
    #[inline(always)]
    pub(crate) fn joint_force(&self, i: usize, f: &Force<T>) -> T {
        let part = match self.kind[i] {
            JointKind::Revolute => &f.ang,
            JointKind::Prismatic => &f.lin,
        };
        match self.axis_kind[i] {
            AxisKind::Coordinate(k, sign) => signed(part[k], sign),
            AxisKind::General => {
                let a = &self.axis[i];
                part[0] * a[0] + part[1] * a[1] + part[2] * a[2]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's model with the arm link 10 g heavier: the same shape, other inertias.
    fn heavier_arm() -> Model {
        let mut m = Model::paper();
        m.links[0].body.mass += 0.01;
        m
    }

    #[test]
    fn a_workspace_belongs_only_to_its_model() {
        let ws = Workspace::<f64>::new(&Model::paper());
        assert!(ws.belongs_to(&Model::paper()));
        assert!(!ws.belongs_to(&heavier_arm()));
        let mut no_arm = Model::paper();
        no_arm.links.clear();
        no_arm.frames.clear();
        assert!(!ws.belongs_to(&no_arm));
    }

    #[test]
    #[cfg(debug_assertions)]
    #[should_panic(expected = "not built for")]
    fn debug_builds_refuse_a_workspace_of_another_model() {
        let mut ws = Workspace::<f64>::new(&Model::paper());
        let q = vec![0.0; 7];
        crate::dynamics::crba(&heavier_arm(), &mut ws, &q);
    }

    #[test]
    #[cfg(debug_assertions)]
    #[should_panic(expected = "shorter than nv")]
    fn debug_builds_refuse_short_generalized_vectors() {
        let mut ws = Workspace::<f64>::new(&Model::paper());
        crate::dynamics::crba(&Model::paper(), &mut ws, &[0.0; 6]);
    }
}
