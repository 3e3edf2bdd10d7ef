//! The serde image of a model file: what a TOML model file may contain, field by field.

use serde::de::{self, Deserializer};
use serde::{Deserialize, Serialize};

/// A model file: gravity, the vehicle, and the arm as `[[link]]` tables or as a URDF
/// (`[arm]`), plus named frames. Every table denies unknown fields; the optional `[rotors]` table
/// is passed through untouched for the rotor parser.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Gravitational acceleration g (m/s²), acting along world −z.
    pub gravity: f64,
    /// The floating base (the multirotor vehicle), frame B at its centre of mass.
    pub base: BaseSpec,
    /// The arm's links, parents listed before their children.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub link: Vec<LinkSpec>,
    /// The arm as a URDF file, instead of `[[link]]` tables.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm: Option<ArmSpec>,
    /// Named points fixed to bodies (the end effector `tip` first by convention).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub frame: Vec<FrameSpec>,
    /// The rotor layout, parsed elsewhere ([`crate::vehicle`]); kept verbatim here.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotors: Option<toml::Value>,
}

/// The `[base]` table: the vehicle body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// Body name; links name it as their `parent`.
    pub name: String,
    /// Mass (kg), positive.
    pub mass: f64,
    /// Inertia about the centre of mass, body axes (kg·m²).
    pub inertia: InertiaSpec,
    /// Centre of mass in frame B (m); default zero (B is at the centre of mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[f64; 3]>,
    /// Side lengths of the base as a box centred at B (m), for collision checks against
    /// surfaces; not part of the dynamics. Default 0.2 × 0.2 × 0.1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub size: Option<[f64; 3]>,
}

/// The kind of a link's joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKindSpec {
    /// Rotation about the axis.
    Revolute,
    /// Translation along the axis.
    Prismatic,
}

/// A `[[link]]` table: one joint and the body it carries.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkSpec {
    /// Name of the body this link carries (unique among bodies).
    pub name: String,
    /// Name of the parent body: the base or an earlier link.
    pub parent: String,
    /// Joint kind: `"revolute"` or `"prismatic"`.
    pub joint: JointKindSpec,
    /// Joint name; default `"<name>_joint"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint_name: Option<String>,
    /// Joint axis in the joint frame (normalised; a zero axis is an error).
    pub axis: [f64; 3],
    /// Joint position in the parent body's frame (m).
    pub origin: [f64; 3],
    /// Joint-frame orientation in the parent frame as roll, pitch, yaw (rad), URDF convention
    /// `R = Rz(yaw) Ry(pitch) Rx(roll)` (joint to parent). Default: no rotation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
    /// Joint-frame orientation as a rotation matrix (joint to parent, rows), instead of `rpy`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotation: Option<[[f64; 3]; 3]>,
    /// The joint's range, speed and effort limits; default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<LimitsSpec>,
    /// Mass (kg), non-negative.
    pub mass: f64,
    /// Centre of mass in the link frame (m); default zero.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[f64; 3]>,
    /// Inertia about the centre of mass, link axes (kg·m²).
    pub inertia: InertiaSpec,
}

/// A link's `limits` table, each key optional (as a URDF joint's `<limit>`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// Lower end of the range (rad or m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper end of the range (rad or m), not below `lower`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Largest speed |q̇| (rad/s or m/s), positive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<f64>,
    /// Largest effort |τ| (N·m or N), positive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub effort: Option<f64>,
}

/// The `[arm]` table: the arm read from a URDF file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmSpec {
    /// Path of the URDF file, relative to the model file's directory.
    pub urdf: String,
    /// URDF links that become frames; default: every leaf link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frames: Option<Vec<String>>,
    /// What to do with mass on the URDF's root link (the vehicle); default `"ignore"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root_mass: Option<crate::model::RootMass>,
}

/// A `[[frame]]` table: a named point fixed to a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameSpec {
    /// Frame name (unique).
    pub name: String,
    /// Name of the body it is fixed to.
    pub body: String,
    /// Position in that body's frame (m).
    pub position: [f64; 3],
}

/// An inertia about the centre of mass: three principal moments (the body axes are principal
/// axes) or a full symmetric 3×3 matrix, rows in order.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum InertiaSpec {
    /// `[Ixx, Iyy, Izz]`: a diagonal inertia.
    Principal([f64; 3]),
    /// `[[Ixx, Ixy, Ixz], [Iyx, Iyy, Iyz], [Izx, Izy, Izz]]`.
    Full([[f64; 3]; 3]),
}

const INERTIA_EXPECTED: &str =
    "expected 3 principal moments [Ixx, Iyy, Izz] or a 3×3 matrix [[..], [..], [..]] (kg·m²)";

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn triple(v: &toml::Value) -> Option<[f64; 3]> {
    match v.as_array()?.as_slice() {
        [a, b, c] => Some([number(a)?, number(b)?, number(c)?]),
        _ => None,
    }
}

impl<'de> Deserialize<'de> for InertiaSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = toml::Value::deserialize(d)?;
        if let Some(p) = triple(&v) {
            return Ok(InertiaSpec::Principal(p));
        }
        let rows = v.as_array().and_then(|rows| match rows.as_slice() {
            [a, b, c] => Some([triple(a)?, triple(b)?, triple(c)?]),
            _ => None,
        });
        rows.map(InertiaSpec::Full)
            .ok_or_else(|| de::Error::custom(INERTIA_EXPECTED))
    }
}
