//! Model files: the multibody system as TOML, optionally with the arm from a URDF.
//!
//! ```toml
//! gravity = 9.8                      # m/s², along world −z
//! [base]                             # the vehicle; frame B at its centre of mass
//! name = "vehicle"
//! mass = 0.875                       # kg
//! inertia = [9.5065e-3, 1e-2, 1.658e-2]  # kg·m²: principal moments or a 3×3 [[..],[..],[..]]
//! com = [0.0, 0.0, 0.0]              # optional, m
//! [[link]]                           # one per joint; parents before children
//! name = "arm"                       # the body this link carries
//! parent = "vehicle"                 # a body name: the base or an earlier link
//! joint = "revolute"                 # or "prismatic"
//! joint_name = "shoulder"            # optional, default "<name>_joint"
//! axis = [0.0, -1.0, 0.0]            # in the joint frame; normalised (with a warning)
//! origin = [0.0, 0.0, 0.0]           # m, joint position in the parent frame
//! rpy = [0.0, 0.0, 0.0]              # optional, rad: R = Rz(yaw) Ry(pitch) Rx(roll), joint→parent
//! # rotation = [[..],[..],[..]]      # or the joint→parent rotation matrix (not with rpy)
//! mass = 0.106                       # kg
//! com = [0.0, 0.0, -0.1]             # optional, m, in the link frame
//! inertia = [0.0, 2.37e-3, 0.0]      # kg·m², about the centre of mass
//! [[frame]]
//! name = "tip"
//! body = "arm"
//! position = [0.0, 0.0, -0.2]        # m, in the body frame
//! ```
//!
//! Instead of `[[link]]` tables, `[arm] urdf = "arm.urdf"` (with optional `frames` and
//! `root_mass`) reads the arm from a URDF (see [`crate::model::load_urdf_arm`]); `[[frame]]`
//! tables may then name its bodies. An optional `[rotors]` table is returned verbatim.
//!
//! Links must list their parent before themselves (a forward reference is an error that says
//! so): this keeps the body numbering of [`Model`] equal to the order in the file, so that
//! every message's `link[k]` is the k-th `[[link]]` table. Every failure is one line naming
//! the file and field (`model.toml: link[1].mass: must be non-negative (got -0.1)`), with line
//! and column for TOML syntax and type errors.

pub(in crate::model) mod build;
pub(in crate::model) mod checks;
mod commented;
mod spec;
mod toml_error;
mod write;

pub use commented::{DocTables, FieldDoc, commented_toml};
pub use spec::{
    ArmSpec, BaseSpec, FrameSpec, InertiaSpec, JointKindSpec, LimitsSpec, LinkSpec, ModelSpec,
};
pub use toml_error::{describe_toml_error, parse_toml};
pub use write::{DEFAULT_MODEL_HEADER, MODEL_DOCS, default_model_toml};

use crate::error::{Error, Result};
use crate::model::{Model, Warning};
use std::path::Path;

impl ModelSpec {
    /// Parses a model file's text (no validation yet: see [`ModelSpec::build`]).
    pub fn from_toml(text: &str, source: &str) -> Result<ModelSpec> {
        parse_toml(text, source)
    }
}

/// Reads a model file: the validated model, its warnings and the untouched `[rotors]` table.
/// `source` names the file in messages; a relative `[arm] urdf` path is taken from the
/// current directory (see [`load_model_toml_in`]).
pub fn load_model_toml(
    text: &str,
    source: &str,
) -> Result<(Model, Vec<Warning>, Option<toml::Value>)> {
    load_model_toml_in(text, source, None)
}

/// As [`load_model_toml`], with a relative `[arm] urdf` path taken from `base_dir`.
pub fn load_model_toml_in(
    text: &str,
    source: &str,
    base_dir: Option<&Path>,
) -> Result<(Model, Vec<Warning>, Option<toml::Value>)> {
    let spec = ModelSpec::from_toml(text, source)?;
    let (model, warnings) = spec.build(base_dir, source)?;
    Ok((model, warnings, spec.rotors))
}

/// Reads the model file at `path` (a URDF arm relative to the file's directory).
pub fn load_model_file(path: &Path) -> Result<(Model, Vec<Warning>, Option<toml::Value>)> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.display().to_string(),
        source,
    })?;
    load_model_toml_in(&text, &path.display().to_string(), path.parent())
}
