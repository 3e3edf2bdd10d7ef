//! From a [`ModelSpec`] to a validated [`Model`] and back.

use super::checks::{rotation_matrix, rpy_rotation, unit_axis};
use super::spec::{
    ArmSpec, BaseSpec, FrameSpec, InertiaSpec, JointKindSpec, LimitsSpec, LinkSpec, ModelSpec,
};
use crate::error::{Error, Result};
use crate::model::urdf::{UrdfOptions, load_urdf_arm};
use crate::model::{Body, Frame, Joint, JointKind, JointLimits, Link, Model, Warning};
use crate::spatial::{Mat3, Transform, Vec3};
use std::path::Path;

pub(in crate::model) fn prefixed(source: &str, field: &str) -> String {
    if source.is_empty() {
        field.to_string()
    } else {
        format!("{source}: {field}")
    }
}

fn input(source: &str, field: &str, problem: impl std::fmt::Display) -> Error {
    Error::input(&prefixed(source, field), problem)
}

impl InertiaSpec {
    /// The inertia matrix (not yet checked: [`Model::validate`] does that).
    pub fn matrix(&self) -> Mat3<f64> {
        match self {
            InertiaSpec::Principal([a, b, c]) => Mat3::from_diagonal(&Vec3::new(*a, *b, *c)),
            InertiaSpec::Full(rows) => Mat3::from_fn(|i, j| rows[i][j]),
        }
    }

    /// Principal moments when the matrix is diagonal (exactly), the full matrix otherwise.
    pub fn from_matrix(m: &Mat3<f64>) -> Self {
        if m == &Mat3::from_diagonal(&m.diagonal()) {
            InertiaSpec::Principal([m[(0, 0)], m[(1, 1)], m[(2, 2)]])
        } else {
            InertiaSpec::Full(std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)])))
        }
    }
}

impl ModelSpec {
    /// The spec of a model, every optional field written out (`com`, `joint_name`, and `rpy =
    /// [0, 0, 0]` for an unrotated joint frame or `rotation` otherwise), so that
    /// `ModelSpec::from_model(m).to_model()` gives back `m` exactly for any valid model whose
    /// body and frame names are unique.
    pub fn from_model(model: &Model) -> ModelSpec {
        let body_name = |i: usize| {
            if i == 0 {
                model.base.name.clone()
            } else {
                model.links[i - 1].body.name.clone()
            }
        };
        let a3 = |v: &Vec3<f64>| -> [f64; 3] { [v[0], v[1], v[2]] };
        let link = model
            .links
            .iter()
            .map(|l| {
                let r = l.joint.placement.orientation();
                let identity = r == Mat3::identity();
                LinkSpec {
                    name: l.body.name.clone(),
                    parent: body_name(l.parent),
                    joint: match l.joint.kind {
                        JointKind::Revolute => JointKindSpec::Revolute,
                        JointKind::Prismatic => JointKindSpec::Prismatic,
                    },
                    joint_name: Some(l.joint.name.clone()),
                    axis: a3(&l.joint.axis),
                    origin: a3(&l.joint.placement.trans),
                    rpy: identity.then_some([0.0; 3]),
                    rotation: (!identity)
                        .then(|| std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]))),
                    limits: l.joint.limits.any().then_some(LimitsSpec {
                        lower: l.joint.limits.lower,
                        upper: l.joint.limits.upper,
                        velocity: l.joint.limits.velocity,
                        effort: l.joint.limits.effort,
                    }),
                    mass: l.body.mass,
                    com: Some(a3(&l.body.com)),
                    inertia: InertiaSpec::from_matrix(&l.body.inertia),
                }
            })
            .collect();
        ModelSpec {
            gravity: model.gravity,
            base: BaseSpec {
                name: model.base.name.clone(),
                mass: model.base.mass,
                inertia: InertiaSpec::from_matrix(&model.base.inertia),
                com: Some(a3(&model.base.com)),
                size: None,
            },
            link,
            arm: None,
            frame: model
                .frames
                .iter()
                .map(|f| FrameSpec {
                    name: f.name.clone(),
                    body: body_name(f.body),
                    position: a3(&f.position),
                })
                .collect(),
            rotors: None,
        }
    }

    /// The model, validated; warnings are dropped (use [`ModelSpec::build`] to get them).
    /// A URDF arm path is taken relative to the current directory.
    pub fn to_model(&self) -> Result<Model> {
        self.build(None, "").map(|(m, _)| m)
    }

    /// The model and its warnings. `base_dir` is the directory a relative `[arm] urdf` path is
    /// taken from; `source` (the file name, may be empty) prefixes every message. Errors and
    /// warnings name the field as written in the file, e.g. `link[1].mass`.
    pub fn build(&self, base_dir: Option<&Path>, source: &str) -> Result<(Model, Vec<Warning>)> {
        let mut warnings = Vec::new();
        let base = Body {
            name: self.base.name.clone(),
            mass: self.base.mass,
            com: Vec3::from(self.base.com.unwrap_or([0.0; 3])),
            inertia: self.base.inertia.matrix(),
        };
        let mut names = vec![self.base.name.clone()];
        let mut links = Vec::with_capacity(self.link.len());
        let mut frames = Vec::new();
        let mut urdf_source = None;
        let mut base = base;
        if let Some(arm) = &self.arm {
            if !self.link.is_empty() {
                return Err(input(
                    source,
                    "arm",
                    "cannot be combined with [[link]] tables: describe the arm one way",
                ));
            }
            let (path, arm) = read_urdf_arm(arm, base_dir, source)?;
            base = arm.base(&base);
            for l in &arm.links {
                if names.contains(&l.body.name) {
                    return Err(input(
                        &path,
                        &format!("link '{}'", l.body.name),
                        "has the name of the [base] body; rename one of them",
                    ));
                }
                names.push(l.body.name.clone());
            }
            warnings.extend(arm.warnings);
            links = arm.links;
            frames = arm.frames;
            urdf_source = Some(path);
        }
        let mut joint_names: Vec<String> = links.iter().map(|l| l.joint.name.clone()).collect();
        for (k, l) in self.link.iter().enumerate() {
            links.push(link_from_spec(
                k,
                l,
                &names,
                &self.link,
                &mut joint_names,
                source,
                &mut warnings,
            )?);
            names.push(l.name.clone());
        }
        let n_urdf_frames = frames.len();
        for (k, f) in self.frame.iter().enumerate() {
            let field = format!("frame[{k}]");
            if frames.iter().any(|g: &Frame| g.name == f.name) {
                return Err(input(
                    source,
                    &format!("{field}.name"),
                    format!("duplicate frame name '{}'", f.name),
                ));
            }
            let body = names.iter().position(|n| n == &f.body).ok_or_else(|| {
                input(
                    source,
                    &format!("{field}.body"),
                    format!("no body named '{}' (bodies: {})", f.body, names.join(", ")),
                )
            })?;
            frames.push(Frame {
                name: f.name.clone(),
                body,
                position: Vec3::from(f.position),
            });
        }
        let model = Model {
            base,
            links,
            frames,
            gravity: self.gravity,
        };
        let link_field = |k: usize| match &urdf_source {
            Some(p) => format!("{p}: link '{}'", model.links[k].body.name),
            None => prefixed(source, &format!("link[{k}]")),
        };
        let frame_field = |k: usize| match &urdf_source {
            Some(p) if k < n_urdf_frames => format!("{p}: link '{}'", model.frames[k].name),
            _ => prefixed(source, &format!("frame[{}]", k - n_urdf_frames)),
        };
        let extra = validate_named(
            &model,
            source,
            &link_field,
            &frame_field,
            urdf_source.is_none(),
        )?;
        warnings.extend(extra);
        Ok((model, warnings))
    }
}

fn read_urdf_arm(
    arm: &ArmSpec,
    base_dir: Option<&Path>,
    source: &str,
) -> Result<(String, crate::model::UrdfArm)> {
    let path = match base_dir {
        Some(d) => d.join(&arm.urdf),
        None => Path::new(&arm.urdf).to_path_buf(),
    };
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(&path).map_err(|e| {
        Error::input_line(format!(
            "{}: could not read '{shown}': {e}",
            prefixed(source, "arm.urdf")
        ))
    })?;
    let options = UrdfOptions {
        frames: arm.frames.clone(),
        root_mass: arm.root_mass.unwrap_or_default(),
    };
    Ok((shown.clone(), load_urdf_arm(&text, &shown, &options)?))
}

fn link_from_spec(
    k: usize,
    l: &LinkSpec,
    names: &[String],
    all: &[LinkSpec],
    joint_names: &mut Vec<String>,
    source: &str,
    warnings: &mut Vec<Warning>,
) -> Result<Link> {
    let field = |f: &str| prefixed(source, &format!("link[{k}].{f}"));
    if l.name.is_empty() {
        return Err(Error::input(&field("name"), "must not be empty"));
    }
    if names.contains(&l.name) {
        return Err(Error::input(
            &field("name"),
            format!("duplicate body name '{}'", l.name),
        ));
    }
    let parent = match names.iter().position(|n| n == &l.parent) {
        Some(p) => p,
        None if l.parent == l.name => {
            return Err(Error::input(
                &field("parent"),
                "a link cannot be its own parent",
            ));
        }
        None => {
            return Err(match all.iter().position(|o| o.name == l.parent) {
                Some(j) => Error::input(
                    &field("parent"),
                    format!(
                        "'{}' is link[{j}], listed later: list parents before their children",
                        l.parent
                    ),
                ),
                None => Error::input(
                    &field("parent"),
                    format!(
                        "no body named '{}' (bodies so far: {})",
                        l.parent,
                        names.join(", ")
                    ),
                ),
            });
        }
    };
    let joint_name = l
        .joint_name
        .clone()
        .unwrap_or_else(|| format!("{}_joint", l.name));
    if joint_names.contains(&joint_name) {
        return Err(Error::input(
            &field("joint_name"),
            format!("duplicate joint name '{joint_name}'"),
        ));
    }
    joint_names.push(joint_name.clone());
    let orientation = match (l.rpy, l.rotation) {
        (Some(_), Some(_)) => {
            return Err(Error::input(
                &field("rotation"),
                "give rpy or rotation, not both",
            ));
        }
        (Some(rpy), None) => rpy_rotation(&field("rpy"), rpy)?,
        (None, Some(rows)) => rotation_matrix(&field("rotation"), rows)?,
        (None, None) => Mat3::identity(),
    };
    Ok(Link {
        parent,
        joint: Joint {
            name: joint_name,
            kind: match l.joint {
                JointKindSpec::Revolute => JointKind::Revolute,
                JointKindSpec::Prismatic => JointKind::Prismatic,
            },
            axis: unit_axis(&field("axis"), l.axis, warnings)?,
            placement: Transform::from_pose(orientation, Vec3::from(l.origin)),
            limits: joint_limits(&field("limits"), l.limits)?,
        },
        body: Body {
            name: l.name.clone(),
            mass: l.mass,
            com: Vec3::from(l.com.unwrap_or([0.0; 3])),
            inertia: l.inertia.matrix(),
        },
    })
}

/// A link's limits: finite numbers, `lower ≤ upper`, a positive speed and effort.
fn joint_limits(field: &str, spec: Option<LimitsSpec>) -> Result<JointLimits> {
    let Some(s) = spec else {
        return Ok(JointLimits::default());
    };
    let keys = [
        ("lower", s.lower),
        ("upper", s.upper),
        ("velocity", s.velocity),
        ("effort", s.effort),
    ];
    for (key, v) in keys {
        match v {
            Some(v) if !v.is_finite() => {
                return Err(Error::input(&format!("{field}.{key}"), "must be finite"));
            }
            Some(v) if key != "lower" && key != "upper" && v <= 0.0 => {
                return Err(Error::input(
                    &format!("{field}.{key}"),
                    format!("must be positive (got {v})"),
                ));
            }
            _ => {}
        }
    }
    if let (Some(l), Some(u)) = (s.lower, s.upper)
        && l > u
    {
        return Err(Error::input(
            field,
            format!("lower ({l}) is above upper ({u})"),
        ));
    }
    Ok(JointLimits {
        lower: s.lower,
        upper: s.upper,
        velocity: s.velocity,
        effort: s.effort,
    })
}

/// Runs [`Model::validate`] and renames its fields (`links[k].body.mass`, `frames[k]…`) to the
/// names the user wrote: `link_field(k)`, `frame_field(k)` (which include the file name), other
/// fields prefixed with `source`. Link warnings are dropped unless `keep_link_warnings` (the
/// URDF reader reports its links' warnings itself, named after the URDF elements).
pub(in crate::model) fn validate_named(
    model: &Model,
    source: &str,
    link_field: &dyn Fn(usize) -> String,
    frame_field: &dyn Fn(usize) -> String,
    keep_link_warnings: bool,
) -> Result<Vec<Warning>> {
    let rename = |field: &str| -> String {
        let indexed = |prefix: &str| -> Option<(usize, String)> {
            let (k, rest) = field.strip_prefix(prefix)?.split_once(']')?;
            Some((k.parse().ok()?, rest.to_string()))
        };
        if let Some((k, rest)) = indexed("links[") {
            let rest = rest
                .strip_prefix(".body")
                .or_else(|| rest.strip_prefix(".joint"))
                .unwrap_or(&rest);
            format!("{}{rest}", link_field(k))
        } else if let Some((k, rest)) = indexed("frames[") {
            format!("{}{rest}", frame_field(k))
        } else {
            prefixed(source, field)
        }
    };
    match model.validate() {
        Ok(w) => Ok(w
            .into_iter()
            .filter(|w| keep_link_warnings || !w.field.starts_with("links["))
            .map(|w| Warning {
                field: rename(&w.field),
                message: w.message,
            })
            .collect()),
        Err(Error::Input {
            origin,
            field,
            message,
        }) if !field.is_empty() => Err(Error::Input {
            origin,
            field: rename(&field),
            message,
        }),
        Err(e @ Error::Input { .. }) => Err(Error::input_line(prefixed(source, &e.to_string()))),
        Err(e) => Err(e),
    }
}
