//! The immutable description of a manipulating UAV's multibody system: a rigid-body tree on a
//! floating base (the vehicle), with revolute and prismatic joints and named frames (the tip).
//!
//! Bodies are numbered in topological order: body 0 is the floating base (the vehicle, frame B
//! at its centre of mass), body `i ≥ 1` is carried by link `i − 1` of [`Model::links`],
//! whose parent body index is smaller than `i`. The model never changes during a run; the
//! per-evaluation buffers live in [`crate::dynamics::Workspace`].

mod body;
mod file;
mod paper;
mod urdf;
mod validate;

pub use body::{Body, Frame, Joint, JointKind, JointLimits, Link};
pub use file::{
    ArmSpec, BaseSpec, DEFAULT_MODEL_HEADER, DocTables, FieldDoc, FrameSpec, InertiaSpec,
    JointKindSpec, LimitsSpec, LinkSpec, MODEL_DOCS, ModelSpec, commented_toml, default_model_toml,
    describe_toml_error, load_model_file, load_model_toml, load_model_toml_in, parse_toml,
};
pub use paper::PaperParameters;
pub use urdf::{RootMass, UrdfArm, UrdfOptions, load_urdf_arm};
pub use validate::Warning;

use crate::error::{Error, Result};
use crate::spatial::Vec3;

/// A rigid-body tree on a floating base.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// The floating base (the multirotor vehicle), frame B at its centre of mass.
    pub base: Body,
    /// The arm's links in topological order; link `k` carries body `k + 1`.
    pub links: Vec<Link>,
    /// Named frames fixed to bodies (the end effector "tip" first by convention).
    pub frames: Vec<Frame>,
    /// Gravitational acceleration g (m/s²) along world −z.
    pub gravity: f64,
}

impl Model {
    /// Degrees of freedom of the floating base: `q[..6] = [φ, θ, ψ, x, y, z]`,
    /// `ν[..6] = [p, q, r, u, v, w]`.
    pub const BASE_DOF: usize = 6;

    /// The index table of the joints (Pinocchio's `idx_q` / `idx_v`, equal here): the index
    /// in the configuration `q` and in the generalized velocity `ν` of link `k`'s joint.
    #[inline(always)]
    pub const fn joint_index(k: usize) -> usize {
        Self::BASE_DOF + k
    }

    /// The index in `q` and `ν` of the joint that carries body `i ≥ 1` (link `i − 1`'s).
    #[inline(always)]
    pub const fn body_joint_index(i: usize) -> usize {
        Self::joint_index(i - 1)
    }

    /// Number of joints n (one degree of freedom each).
    pub fn n_joints(&self) -> usize {
        self.links.len()
    }

    /// Number of bodies, base included.
    pub fn n_bodies(&self) -> usize {
        self.links.len() + 1
    }

    /// Dimension of the generalized velocity `ν = [p, q, r, u, v, w, b…]`: 6 + n.
    pub fn nv(&self) -> usize {
        Self::joint_index(self.links.len())
    }

    /// Dimension of the state `X = [φ, θ, ψ, x, y, z, a…, p, q, r, u, v, w, b…]` (paper eq. 8).
    pub fn n_state(&self) -> usize {
        2 * self.nv()
    }

    /// Parent body index of body `i ≥ 1`.
    pub fn parent(&self, body: usize) -> usize {
        self.links[body - 1].parent
    }

    /// Total mass of all bodies.
    pub fn total_mass(&self) -> f64 {
        self.base.mass + self.links.iter().map(|l| l.body.mass).sum::<f64>()
    }

    /// Index of the frame called `name`.
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }

    /// The end effector (the tip, the contact point of force control): the frame named
    /// "tip"; otherwise the one frame at the end of a chain of movable joints (on an arm
    /// body that carries no further joint). A frame fixed to the vehicle is never the tip.
    /// Several such frames: an error naming them and how to choose one.
    pub fn end_effector(&self) -> Result<usize> {
        if self.frames.is_empty() {
            return Err(Error::input(
                "frames",
                "needs a frame named \"tip\" (the end effector)",
            ));
        }
        if let Some(i) = self.frame_index("tip") {
            return Ok(i);
        }
        if self.links.is_empty() {
            return Ok(0);
        }
        let leaf = |body: usize| body != 0 && !self.links.iter().any(|l| l.parent == body);
        let ends: Vec<usize> = (0..self.frames.len())
            .filter(|&i| leaf(self.frames[i].body))
            .collect();
        match ends.as_slice() {
            [i] => Ok(*i),
            [] => self.frames.iter().position(|f| f.body != 0).ok_or_else(|| {
                Error::input(
                    "frames",
                    "every frame is fixed to the vehicle: the end effector must be on the arm (name it \"tip\")",
                )
            }),
            many => {
                let names: Vec<&str> = many.iter().map(|&i| self.frames[i].name.as_str()).collect();
                Err(Error::input(
                    "frames",
                    format!(
                        "several frames end chains of movable joints ({}): name the end effector \"tip\" ([[frame]] name), or keep only it with [arm] frames = [\"{}\"]",
                        names.join(", "),
                        names[0]
                    ),
                ))
            }
        }
    }

    /// The names of the state entries, in the order of paper eq. (8); joint entries are named
    /// by [`Model::joint_label`] (`a`/`b` for the paper's one-joint arm, `q_<joint>` /
    /// `qdot_<joint>` for several joints).
    pub fn state_names(&self) -> Vec<String> {
        let n = self.n_joints();
        let mut names: Vec<String> = ["phi", "theta", "psi", "x", "y", "z"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        names.extend((0..n).map(|k| self.joint_label(k, "a", "q")));
        names.extend(["p", "q", "r", "u", "v", "w"].iter().map(|s| s.to_string()));
        names.extend((0..n).map(|k| self.joint_label(k, "b", "qdot")));
        names
    }

    /// The name of joint `k`'s quantity in state vectors and output columns: a one-joint arm
    /// is the paper's and keeps the paper's symbol (`paper`, e.g. `a`, `int_a`, `a_ref`); with
    /// several joints the name is `prefix` and the model's joint name (`q_elbow`, `int_elbow`).
    pub fn joint_label(&self, k: usize, paper: &str, prefix: &str) -> String {
        if self.n_joints() == 1 {
            paper.to_string()
        } else {
            format!("{prefix}_{}", self.links[k].joint.name)
        }
    }

    /// A frame's position in its body, as given.
    pub fn frame_position(&self, frame: usize) -> Vec3<f64> {
        self.frames[frame].position
    }
}
