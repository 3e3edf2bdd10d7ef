//! Bodies, joints, links and frames.

use crate::spatial::{Mat3, SpatialInertia, Transform, Vec3};

/// A rigid body: mass, centre of mass and inertia about the centre of mass, in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name (for messages and files).
    pub name: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the body frame (m).
    pub com: Vec3<f64>,
    /// Inertia about the centre of mass, body axes (kg·m²).
    pub inertia: Mat3<f64>,
}

impl Body {
    /// The body's spatial inertia about its frame origin.
    pub fn spatial_inertia(&self) -> SpatialInertia<f64> {
        SpatialInertia::from_com(self.mass, self.com, self.inertia)
    }
}

/// The kind of a one-degree-of-freedom joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis (joint variable in rad).
    Revolute,
    /// Translation along the axis (joint variable in m).
    Prismatic,
}

/// A joint: its kind, unit axis (in the joint frame, which is also the child body's frame at
/// zero joint variable) and its placement in the parent body.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name (for messages and files).
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Unit joint axis in the joint frame.
    pub axis: Vec3<f64>,
    /// `joint_X_parent`: the fixed transform from the parent body's frame to the joint frame
    /// (Featherstone's `X_tree`).
    pub placement: Transform<f64>,
    /// The joint's range, speed and effort limits (none by default).
    pub limits: JointLimits,
}

/// A joint's limits, each optional (URDF `<limit lower upper velocity effort>`): the range
/// `[lower, upper]` (rad or m), the largest speed |q̇| (rad/s or m/s) and the largest
/// actuator effort |τ| (N·m or N).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointLimits {
    /// Lower end of the range.
    pub lower: Option<f64>,
    /// Upper end of the range.
    pub upper: Option<f64>,
    /// Largest speed.
    pub velocity: Option<f64>,
    /// Largest effort (torque of a revolute joint, force of a prismatic one).
    pub effort: Option<f64>,
}

impl JointLimits {
    /// Whether any limit is given.
    pub fn any(&self) -> bool {
        self.lower.is_some()
            || self.upper.is_some()
            || self.velocity.is_some()
            || self.effort.is_some()
    }

    /// `q` held within `[lower, upper]` (unchanged without a range).
    pub fn clamp_position(&self, q: f64) -> f64 {
        let q = self.lower.map_or(q, |l| q.max(l));
        self.upper.map_or(q, |u| q.min(u))
    }
}

/// A link of the arm: the joint that carries a body, and that body.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// Index of the parent body (0 = the vehicle).
    pub parent: usize,
    /// The joint connecting the parent body to this body.
    pub joint: Joint,
    /// The body carried by the joint.
    pub body: Body,
}

/// A named point fixed to a body (for example the end effector, "tip").
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Name.
    pub name: String,
    /// Index of the body it is fixed to.
    pub body: usize,
    /// Position in that body's frame (m).
    pub position: Vec3<f64>,
}
