//! The model file's comments, and writing a [`ModelSpec`] as a commented TOML model file.

use super::commented::{FieldDoc, commented_toml};
use super::spec::ModelSpec;
use crate::model::Model;

const INERTIA_NOTE: &str = "kg·m², about the centre of mass, body axes: [Ixx, Iyy, Izz] principal moments, or a symmetric 3×3 [[..], [..], [..]]";

/// The comment on every field of a model file (paths relative to the file).
pub const MODEL_DOCS: &[FieldDoc] = &[
    FieldDoc::new(
        "gravity",
        "gravitational acceleration g, m/s², along world −z",
    ),
    FieldDoc::section("base", "").above(
        "The floating base: the multirotor vehicle. Frame B: origin at its centre of mass,\nx forward, y left, z up.",
    ),
    FieldDoc::new("base.name", "body name; links name it as their parent"),
    FieldDoc::new("base.mass", "kg, positive"),
    FieldDoc::new("base.inertia", INERTIA_NOTE),
    FieldDoc::new(
        "base.com",
        "m, centre of mass in B (optional, default zero: B sits at it)",
    ),
    FieldDoc::section("link", "")
        .above("The arm: one [[link]] table per joint, parents listed before their children."),
    FieldDoc::new("link.name", "name of the body this link carries"),
    FieldDoc::new("link.parent", "parent body: the base or an earlier link"),
    FieldDoc::new(
        "link.joint",
        "\"revolute\" (variable in rad) or \"prismatic\" (in m)",
    ),
    FieldDoc::new(
        "link.joint_name",
        "joint name (optional, default \"<name>_joint\")",
    ),
    FieldDoc::new(
        "link.axis",
        "joint axis in the joint frame (normalised; must not be zero)",
    ),
    FieldDoc::new("link.origin", "m, joint position in the parent body's frame"),
    FieldDoc::new(
        "link.rpy",
        "rad, joint frame orientation: R = Rz(yaw) Ry(pitch) Rx(roll), joint to parent (optional)",
    ),
    FieldDoc::new(
        "link.rotation",
        "joint-to-parent rotation matrix by rows (instead of rpy)",
    ),
    FieldDoc::new(
        "link.limits",
        "joint limits, each optional: lower <= upper (rad or m), velocity and effort > 0",
    ),
    FieldDoc::new("link.mass", "kg, non-negative"),
    FieldDoc::new(
        "link.com",
        "m, centre of mass in the link frame (optional, default zero)",
    ),
    FieldDoc::new("link.inertia", INERTIA_NOTE),
    FieldDoc::section("arm", "").above("The arm read from a URDF file (instead of [[link]] tables)."),
    FieldDoc::new("arm.urdf", "path of the URDF, relative to this file"),
    FieldDoc::new(
        "arm.frames",
        "URDF links that become frames (default: every leaf link)",
    ),
    FieldDoc::new(
        "arm.root_mass",
        "\"ignore\" or \"add\" the root link's mass to the base",
    ),
    FieldDoc::section("frame", "")
        .above("Named points fixed to bodies; the end effector \"tip\" comes first."),
    FieldDoc::new("frame.name", "frame name"),
    FieldDoc::new("frame.body", "body it is fixed to"),
    FieldDoc::new("frame.position", "m, position in that body's frame"),
    FieldDoc::section("rotors", "")
        .above("Rotors (paper eq. 4): thrust F_i = k_t w_i², reaction torque Q_i = k_q w_i²."),
];

/// The opening comment of the default model file.
pub const DEFAULT_MODEL_HEADER: &str = "\
# muav model file: the multibody system of a manipulating UAV.
# This is the default model, the paper's Table 1: a quadrotor carrying a one-joint arm.
# Units are SI: kg, m, kg·m², rad. Every table rejects unknown fields. Table 1's symbols:
# m1 = base.mass, (I_x, I_y, I_z) = base.inertia, m2 = link mass, R = −(link com z),
# J_y = link inertia about y, S = −(tip position z); L, k_T, k_Q belong to [rotors].
#
# The arm link's inertia diag(0, J_y, 0) about its centre of mass is the paper's value. No
# real body has it (it breaks the triangle inequality Ixx + Izz ≥ Iyy); it is kept because
# the paper's results depend on it, and loading this file reports a warning about it.
#
# A model file may instead describe any serial or branched arm: add [[link]] tables (any
# parent, revolute or prismatic joints, any axis, placement, mass and inertia), or replace
# them by a URDF:
#   [arm]
#   urdf = \"arm.urdf\"       # relative to this file; the URDF's root link is the vehicle
#   frames = [\"tip\"]        # optional: URDF links that become frames (default: leaf links)
#   root_mass = \"ignore\"    # optional: \"ignore\" (default) or \"add\" the root link's mass
# A [rotors] table, if present, is passed to the rotor-layout reader.
";

impl ModelSpec {
    /// The spec as a TOML model file with a comment on every field (meaning and unit). Reading
    /// the text back gives this spec exactly.
    pub fn to_toml_commented(&self) -> String {
        commented_toml(self, &[("", MODEL_DOCS)]).expect("a model spec is valid TOML")
    }
}

/// The default model file: complete and commented; it reads back to exactly
/// [`Model::paper`] (the paper's Table 1).
pub fn default_model_toml() -> String {
    format!(
        "{DEFAULT_MODEL_HEADER}{}",
        ModelSpec::from_model(&Model::paper()).to_toml_commented()
    )
}
