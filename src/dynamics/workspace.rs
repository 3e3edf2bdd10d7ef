//! Per-evaluation buffers of the dynamics algorithms, allocated once per model.

use crate::model::{JointKind, Model};
use crate::scalar::Scalar;
use crate::spatial::{Force, Mat3, Motion, SpatialInertia, Transform, Vec3};
use nalgebra::Matrix6;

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
    /// Joint placements `X_tree` (constant).
    pub(crate) tree: Vec<Transform<T>>,
    /// Joint motion subspaces S (constant), index = body.
    pub(crate) s: Vec<Motion<T>>,
    pub(crate) axis: Vec<Vec3<f64>>,
    pub(crate) kind: Vec<JointKind>,
    pub(crate) parent: Vec<usize>,
    /// `i_X_parent(i)` for each body (entry 0 unused).
    pub(crate) xup: Vec<Transform<T>>,
    /// `i_X_0`: base coordinates to body coordinates.
    pub(crate) x0: Vec<Transform<T>>,
    /// Body-to-world rotation of the vehicle, R(φ, θ, ψ).
    pub(crate) rot: Mat3<T>,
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
    pub(crate) zero: Vec<T>,
    pub(crate) chol: Vec<T>,
    pub(crate) scratch: Vec<T>,
}

impl<T: Scalar> Workspace<T> {
    /// Allocates the buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.n_bodies();
        let nv = model.nv();
        let mut inertia = vec![SpatialInertia::from_f64(&model.base.spatial_inertia())];
        let mut tree = vec![Transform::identity()];
        let mut s = vec![Motion::zero()];
        let mut axis = vec![Vec3::zeros()];
        let mut kind = vec![JointKind::Revolute];
        let mut parent = vec![0];
        for l in &model.links {
            inertia.push(SpatialInertia::from_f64(&l.body.spatial_inertia()));
            tree.push(Transform::from_f64(&l.joint.placement));
            let k = l.joint.axis.map(T::c);
            s.push(match l.joint.kind {
                JointKind::Revolute => Motion::new(k, Vec3::zeros()),
                JointKind::Prismatic => Motion::new(Vec3::zeros(), k),
            });
            axis.push(l.joint.axis);
            kind.push(l.joint.kind);
            parent.push(l.parent);
        }
        let zero = T::zero();
        Self {
            nb,
            nv,
            inertia,
            tree,
            s,
            axis,
            kind,
            parent,
            xup: vec![Transform::identity(); nb],
            x0: vec![Transform::identity(); nb],
            rot: Mat3::identity(),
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
            zero: vec![zero; nv],
            chol: vec![zero; nv * nv],
            scratch: vec![zero; nv],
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

    /// Body `i`'s twist (body coordinates) from the last velocity pass.
    pub fn twist(&self, i: usize) -> Motion<T> {
        self.v[i]
    }

    /// `i_X_0`, vehicle coordinates to body `i` coordinates, from the last kinematics pass.
    pub fn body_from_base(&self, i: usize) -> Transform<T> {
        self.x0[i]
    }

    /// Mass-matrix entry (row, column).
    pub fn mass_entry(&self, r: usize, c: usize) -> T {
        self.mass[r * self.nv + c]
    }
}
