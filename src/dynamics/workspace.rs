//! Per-evaluation buffers of the dynamics algorithms, allocated once per model.

use super::euler::{GIMBAL_LOCK_COS, rate_matrix_from_sin_cos};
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
#[derive(Clone, Debug)]
pub struct Workspace<T: Scalar> {
    pub(crate) nb: usize,
    pub(crate) nv: usize,
    /// Body inertias (constant, converted once to `T`).
    pub(crate) inertia: Vec<SpatialInertia<T>>,
    /// The same body inertias in `f64`, for `T × f64` products.
    pub(crate) inertia_re: Vec<SpatialInertia<f64>>,
    /// Joint placements `X_tree` (constant).
    pub(crate) tree: Vec<Transform<T>>,
    /// Joint motion subspaces S (constant), index = body.
    pub(crate) s: Vec<Motion<T>>,
    pub(crate) axis: Vec<Vec3<f64>>,
    /// Whether each joint axis is a signed coordinate axis.
    pub(crate) axis_kind: Vec<AxisKind>,
    /// Whether each joint placement's rotation is exactly the identity.
    pub(crate) tree_rot_identity: Vec<bool>,
    /// Revolute joints about a signed coordinate axis `(k, sign)` with an identity placement:
    /// their `i_X_parent` is a pure [`CoordinateRotation`].
    pub(crate) pure_axis: Vec<Option<(usize, f64)>>,
    /// That rotation from the last kinematics pass (for the joints in `pure_axis`).
    pub(crate) coord_rot: Vec<Option<CoordinateRotation<T>>>,
    pub(crate) kind: Vec<JointKind>,
    pub(crate) parent: Vec<usize>,
    /// `i_X_parent(i)` for each body (entry 0 unused).
    pub(crate) xup: Vec<Transform<T>>,
    /// `i_X_0`: base coordinates to body coordinates.
    pub(crate) x0: Vec<Transform<T>>,
    /// Body-to-world rotation of the vehicle, R(φ, θ, ψ).
    pub(crate) rot: Mat3<T>,
    /// `[sin, cos]` of the roll φ and the pitch θ from the last kinematics pass.
    pub(crate) euler_sin_cos: [[T; 2]; 2],
    pub(crate) v: Vec<Motion<T>>,
    pub(crate) a: Vec<Motion<T>>,
    pub(crate) f: Vec<Force<T>>,
    pub(crate) ic: Vec<SpatialInertia<T>>,
    pub(crate) ia: Vec<Matrix6<T>>,
    pub(crate) pa: Vec<Force<T>>,
    pub(crate) c: Vec<Motion<T>>,
    pub(crate) uf: Vec<Force<T>>,
    pub(crate) d: Vec<T>,
    pub(crate) u: Vec<T>,
    /// Mass matrix M(q), row-major nv × nv (after [`crate::dynamics::crba`]).
    pub mass: Vec<T>,
    /// Bias h(q, ν) (after [`crate::dynamics::nonlinear_effects`]).
    pub bias: Vec<T>,
    /// Generalized acceleration ν̇ (after forward dynamics).
    pub nudot: Vec<T>,
    /// Block factorisation of the mass matrix (after forward dynamics by CRBA).
    pub(crate) mass_factor: MassFactor<T>,
    pub(crate) scratch: Vec<T>,
    /// The joint part of a right-hand side solved by the `f64` factor in [`Self::real`].
    pub(crate) joint_rhs: Vec<T>,
    /// For a first-order dual `T`: the `f64` workspace its real parts are computed in.
    pub(crate) real: Option<Box<RealParts>>,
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
