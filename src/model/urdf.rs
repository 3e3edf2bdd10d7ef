//! URDF import of the arm.
//!
//! How a URDF becomes the arm of a [`Model`]:
//! - The URDF's **root link is the vehicle** (body 0, frame B). Its `<inertial>`, and that of
//!   every link welded to it by `fixed` joints, is by default **ignored with a warning**: the
//!   model file's `[base]` describes the vehicle. With [`RootMass::Add`] it is added to the base
//!   (centre of mass and inertia combined by the parallel-axis theorem).
//! - `revolute` and `continuous` joints become [`JointKind::Revolute`] links, `prismatic` joints
//!   [`JointKind::Prismatic`] links, in depth-first order from the root (children in document
//!   order), so parents precede children. `floating` and `planar` joints are rejected. A
//!   joint's `<limit lower upper velocity effort>` gives its [`JointLimits`]: each attribute
//!   is optional (an absent one is no limit; a velocity or effort of 0, URDF's "unset", too,
//!   with a warning), and a `continuous` joint has no range. Dynamics, visuals and collisions
//!   are not read; a `<mimic>` joint is read as an independent joint, with a warning.
//! - A joint's `<origin xyz rpy>` is the child link frame's pose in the parent link frame,
//!   rotation `Rz(yaw) Ry(pitch) Rx(roll)`; its `<axis xyz>` (default `1 0 0`) is in the child
//!   frame, exactly the [`Joint`] convention (joint frame = child frame at zero joint variable).
//! - `fixed` joints are merged: the child's inertial is moved into the frame of the body it is
//!   welded to and combined (mass, centre of mass, inertia about the combined centre).
//! - `<inertial>`: `<origin xyz rpy>` gives the centre of mass and the axes of `ixx…izz` in the
//!   link frame; the inertia is rotated into link axes, `R I Rᵀ`.
//! - Frames: every leaf link (no child joint) gives a frame of its name at its origin, or only the
//!   links the caller names ([`UrdfOptions::frames`]); a frame named `tip` is put first. A
//!   massless link welded at the end of the arm is thus the end-effector frame.

mod composite;
mod xml;

use crate::error::{Error, Result};
use crate::model::file::build::{prefixed, validate_named};
use crate::model::file::checks::unit_axis;
use crate::model::validate::check_inertia;
use crate::model::{Body, Frame, Joint, JointKind, JointLimits, Link, Model, Warning};
use crate::spatial::{Mat3, Transform, Vec3};
use composite::{Part, combine};
use roxmltree::{Document, Node};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// What to do with mass attached to the URDF's root link (which stands for the vehicle).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RootMass {
    /// Ignore it, with a warning (the model's base body describes the vehicle).
    #[default]
    Ignore,
    /// Add it to the base body.
    Add,
}

/// Options of the URDF reader.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UrdfOptions {
    /// Names of the URDF links that become frames; `None`: every leaf link.
    pub frames: Option<Vec<String>>,
    /// Mass on the root link: ignored (default) or added to the base.
    pub root_mass: RootMass,
}

/// An arm read from a URDF, ready to be attached to a vehicle body.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfArm {
    /// Name of the URDF root link, identified with the vehicle (body 0).
    pub root: String,
    /// The links, parents first; `parent` 0 is the vehicle.
    pub links: Vec<Link>,
    /// The frames (leaf links or the links named in the options).
    pub frames: Vec<Frame>,
    /// Mass rigidly attached to the root link (its inertial and fixed children), in the root
    /// frame, if any.
    pub root_body: Option<Body>,
    /// Whether [`UrdfArm::base`] adds `root_body` to the vehicle.
    pub root_mass: RootMass,
    /// Findings that are not errors, named after the URDF elements.
    pub warnings: Vec<Warning>,
}

impl UrdfArm {
    /// The vehicle body, with the root link's mass added if [`RootMass::Add`].
    pub fn base(&self, vehicle: &Body) -> Body {
        match (&self.root_body, self.root_mass) {
            (Some(r), RootMass::Add) => {
                let c = combine(&[part_of(vehicle), part_of(r)]);
                Body {
                    name: vehicle.name.clone(),
                    mass: c.mass,
                    com: c.com,
                    inertia: c.inertia,
                }
            }
            _ => vehicle.clone(),
        }
    }

    /// The model of `vehicle` carrying this arm, validated, with all warnings. `source` names
    /// the URDF in messages.
    pub fn attach(
        &self,
        vehicle: &Body,
        gravity: f64,
        source: &str,
    ) -> Result<(Model, Vec<Warning>)> {
        let model = Model {
            base: self.base(vehicle),
            links: self.links.clone(),
            frames: self.frames.clone(),
            gravity,
        };
        let link_field =
            |k: usize| prefixed(source, &format!("link '{}'", model.links[k].body.name));
        let frame_field = |k: usize| prefixed(source, &format!("link '{}'", model.frames[k].name));
        let mut warnings = self.warnings.clone();
        warnings.extend(validate_named(
            &model,
            "",
            &link_field,
            &frame_field,
            false,
        )?);
        Ok((model, warnings))
    }
}

fn part_of(b: &Body) -> Part {
    Part {
        mass: b.mass,
        com: b.com,
        inertia: b.inertia,
    }
}

/// The kind of a URDF joint that the model supports.
#[derive(Clone, Copy, Debug, PartialEq)]
enum UrdfJointKind {
    Fixed,
    Moving(JointKind),
}

struct UrdfJoint<'a> {
    name: &'a str,
    kind: UrdfJointKind,
    parent: usize,
    child: usize,
    /// `child_X_parent` of the link frames.
    origin: Transform<f64>,
    axis: Vec3<f64>,
    limits: JointLimits,
}

struct UrdfLink<'a> {
    name: &'a str,
    /// The inertial in the link frame, if any.
    inertial: Option<Part>,
}

/// Reads a URDF arm. `source` (the file name) prefixes every message; errors name the element
/// and attribute, e.g. `arm.urdf: joint 'shoulder': axis xyz: expected 3 finite numbers`.
pub fn load_urdf_arm(text: &str, source: &str, options: &UrdfOptions) -> Result<UrdfArm> {
    let fail = |e: Error| match e {
        e @ Error::Input { .. } => Error::input_line(prefixed(source, &e.to_string())),
        other => other,
    };
    read(text, options).map_err(fail).map(|mut arm| {
        for w in &mut arm.warnings {
            w.field = prefixed(source, &w.field);
        }
        arm
    })
}

fn read(text: &str, options: &UrdfOptions) -> Result<UrdfArm> {
    let doc = Document::parse(text).map_err(|e| Error::input_line(format!("XML error: {e}")))?;
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        return Err(Error::input_line(format!(
            "root element is <{}>, expected <robot>",
            robot.tag_name().name()
        )));
    }
    let mut warnings = Vec::new();
    let (links, index) = read_links(robot, &mut warnings)?;
    let (joints, parent_joint) = read_joints(robot, &links, &index, &mut warnings)?;
    let root = root_link(&links, &parent_joint)?;
    let mut tree = Tree {
        links: &links,
        joints: &joints,
        visited: vec![false; links.len()],
        placement: vec![(0, Transform::identity()); links.len()],
        parts: vec![Vec::new()],
        bodies: Vec::new(),
        order: Vec::new(),
    };
    tree.visit(root, 0, Transform::identity());
    if let Some(l) = tree.visited.iter().position(|v| !v) {
        return Err(Error::input_line(format!(
            "link '{}': not connected to the root link '{}' (the joints form a cycle)",
            links[l].name, links[root].name
        )));
    }
    let root_part = combine(&tree.parts[0]);
    let root_body = (root_part.mass != 0.0 || root_part.inertia != Mat3::zeros()).then(|| Body {
        name: links[root].name.to_string(),
        mass: root_part.mass,
        com: root_part.com,
        inertia: root_part.inertia,
    });
    if root_body.is_some() && options.root_mass == RootMass::Ignore {
        warnings.push(Warning {
            field: format!("link '{}'", links[root].name),
            message: format!(
                "the root link stands for the vehicle: its mass {} kg (with fixed children) is ignored; the model's base describes the vehicle (set root_mass = \"add\" to add it)",
                root_part.mass
            ),
        });
    }
    Ok(UrdfArm {
        root: links[root].name.to_string(),
        links: arm_links(&links, &joints, &tree),
        frames: frames(&links, &joints, &tree, options)?,
        root_body,
        root_mass: options.root_mass,
        warnings,
    })
}

/// The `<link>` elements, and their indices by name.
fn read_links<'a>(
    robot: roxmltree::Node<'a, '_>,
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<UrdfLink<'a>>, HashMap<&'a str, usize>)> {
    let mut links = Vec::new();
    let mut index = HashMap::new();
    for node in robot.children().filter(|n| n.has_tag_name("link")) {
        let name = xml::required(&format!("link (line {})", xml::line_of(node)), node, "name")?;
        let ctx = xml::element_name(node);
        if index.insert(name, links.len()).is_some() {
            return Err(Error::input_line(format!("{ctx}: duplicate link name")));
        }
        links.push(UrdfLink {
            name,
            inertial: inertial(&ctx, node, warnings)?,
        });
    }
    Ok((links, index))
}

/// The `<joint>` elements, and for each link the joint whose child it is.
fn read_joints<'a>(
    robot: roxmltree::Node<'a, '_>,
    links: &[UrdfLink<'a>],
    index: &HashMap<&'a str, usize>,
    warnings: &mut Vec<Warning>,
) -> Result<(Vec<UrdfJoint<'a>>, Vec<Option<usize>>)> {
    let mut joints = Vec::new();
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    for node in robot.children().filter(|n| n.has_tag_name("joint")) {
        let joint = joint(node, index, warnings)?;
        let ctx = xml::element_name(node);
        if joints.iter().any(|j: &UrdfJoint| j.name == joint.name) {
            return Err(Error::input_line(format!("{ctx}: duplicate joint name")));
        }
        if let Some(other) = parent_joint[joint.child] {
            return Err(Error::input_line(format!(
                "{ctx}: child: link '{}' is already the child of joint '{}'",
                links[joint.child].name, joints[other].name
            )));
        }
        parent_joint[joint.child] = Some(joints.len());
        joints.push(joint);
    }
    Ok((joints, parent_joint))
}

/// The one link that is no joint's child (the vehicle).
fn root_link(links: &[UrdfLink], parent_joint: &[Option<usize>]) -> Result<usize> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    match roots.as_slice() {
        [r] => Ok(*r),
        [] if links.is_empty() => Err(Error::input_line("robot: has no <link>")),
        [] => Err(Error::input_line(
            "robot: no root link (every link is a joint's child: the joints form a cycle)",
        )),
        many => {
            let names: Vec<&str> = many.iter().map(|&l| links[l].name).collect();
            Err(Error::input_line(format!(
                "robot: several root links ({}): an arm must be one tree",
                names.join(", ")
            )))
        }
    }
}

/// The model links of the walked tree: one per moving joint, carrying the combined body.
fn arm_links(links: &[UrdfLink], joints: &[UrdfJoint], tree: &Tree) -> Vec<Link> {
    tree.bodies
        .iter()
        .enumerate()
        .map(|(k, (j, kind, parent, placement))| {
            let joint = &joints[*j];
            let c = combine(&tree.parts[k + 1]);
            Link {
                parent: *parent,
                joint: Joint {
                    name: joint.name.to_string(),
                    kind: *kind,
                    axis: joint.axis,
                    placement: *placement,
                    limits: joint.limits,
                },
                body: Body {
                    name: links[joint.child].name.to_string(),
                    mass: c.mass,
                    com: c.com,
                    inertia: c.inertia,
                },
            }
        })
        .collect()
}

/// The depth-first walk that assigns links to bodies.
struct Tree<'t, 'a> {
    links: &'t [UrdfLink<'a>],
    joints: &'t [UrdfJoint<'a>],
    visited: Vec<bool>,
    /// For each link: its body and `link_X_body`.
    placement: Vec<(usize, Transform<f64>)>,
    /// For each body: its parts in the body frame.
    parts: Vec<Vec<Part>>,
    /// For each body ≥ 1: (joint index, kind, parent body, placement `joint_X_parent body`).
    bodies: Vec<(usize, JointKind, usize, Transform<f64>)>,
    /// The links in the order visited (depth first).
    order: Vec<usize>,
}

impl Tree<'_, '_> {
    fn visit(&mut self, link: usize, body: usize, x: Transform<f64>) {
        if self.visited[link] {
            return;
        }
        self.visited[link] = true;
        self.placement[link] = (body, x);
        self.order.push(link);
        if let Some(p) = self.links[link].inertial {
            self.parts[body].push(p.in_frame(&x));
        }
        let children: Vec<usize> = (0..self.joints.len())
            .filter(|&j| self.joints[j].parent == link)
            .collect();
        for j in children {
            let joint = &self.joints[j];
            let child_x = joint.origin.compose(&x);
            match joint.kind {
                UrdfJointKind::Fixed => self.visit(joint.child, body, child_x),
                UrdfJointKind::Moving(kind) => {
                    self.bodies.push((j, kind, body, child_x));
                    self.parts.push(Vec::new());
                    let new_body = self.bodies.len();
                    self.visit(joint.child, new_body, Transform::identity());
                }
            }
        }
    }
}

fn inertial(ctx: &str, link: Node<'_, '_>, warnings: &mut Vec<Warning>) -> Result<Option<Part>> {
    let Some(node) = xml::child(link, "inertial") else {
        return Ok(None);
    };
    let frame = xml::origin(&format!("{ctx}: inertial"), node)?;
    let mass_node = xml::child(node, "mass")
        .ok_or_else(|| Error::input_line(format!("{ctx}: inertial: missing <mass>")))?;
    let mass_ctx = format!("{ctx}: inertial");
    let mass = xml::number(
        &mass_ctx,
        "mass value",
        xml::required(&mass_ctx, mass_node, "value")?,
    )?;
    if mass < 0.0 {
        return Err(Error::input_line(format!(
            "{ctx}: inertial: mass value: must be non-negative (got {mass})"
        )));
    }
    let i_node = xml::child(node, "inertia")
        .ok_or_else(|| Error::input_line(format!("{ctx}: inertial: missing <inertia>")))?;
    let get = |attr: &str| -> Result<f64> {
        let text = xml::required(&mass_ctx, i_node, attr)?;
        xml::number(&mass_ctx, &format!("inertia {attr}"), text)
    };
    let (ixx, ixy, ixz) = (get("ixx")?, get("ixy")?, get("ixz")?);
    let (iyy, iyz, izz) = (get("iyy")?, get("iyz")?, get("izz")?);
    let i = Mat3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    check_inertia(&format!("{ctx}: inertial/inertia"), &i, warnings)?;
    // The inertial frame's pose in the link frame: centre of mass and principal axes.
    Ok(Some(
        Part {
            mass,
            com: Vec3::zeros(),
            inertia: i,
        }
        .in_frame(&frame),
    ))
}

fn joint<'a>(
    node: Node<'a, '_>,
    index: &HashMap<&'a str, usize>,
    warnings: &mut Vec<Warning>,
) -> Result<UrdfJoint<'a>> {
    let name = xml::required(
        &format!("joint (line {})", xml::line_of(node)),
        node,
        "name",
    )?;
    let ctx = xml::element_name(node);
    let kind = match xml::required(&ctx, node, "type")? {
        "fixed" => UrdfJointKind::Fixed,
        "revolute" | "continuous" => UrdfJointKind::Moving(JointKind::Revolute),
        "prismatic" => UrdfJointKind::Moving(JointKind::Prismatic),
        other => {
            return Err(Error::input_line(format!(
                "{ctx}: type: '{other}' is not supported (use revolute, continuous, prismatic or fixed)"
            )));
        }
    };
    let link_of = |tag: &str| -> Result<usize> {
        let n = xml::child(node, tag)
            .ok_or_else(|| Error::input_line(format!("{ctx}: missing <{tag}>")))?;
        let l = xml::required(&ctx, n, "link")?;
        index
            .get(l)
            .copied()
            .ok_or_else(|| Error::input_line(format!("{ctx}: {tag} link: no link named '{l}'")))
    };
    let (parent, child) = (link_of("parent")?, link_of("child")?);
    if parent == child {
        return Err(Error::input_line(format!(
            "{ctx}: child: a link cannot be its own parent"
        )));
    }
    let origin = xml::origin(&ctx, node)?;
    let axis = match (kind, xml::child(node, "axis")) {
        (UrdfJointKind::Fixed, _) => Vec3::x(),
        (_, None) => Vec3::x(),
        (_, Some(a)) => {
            let xyz = xml::triple(&ctx, "axis xyz", xml::required(&ctx, a, "xyz")?)?;
            unit_axis(&format!("{ctx}: axis xyz"), xyz, warnings)?
        }
    };
    let continuous = node.attribute("type") == Some("continuous");
    let limits = match (kind, xml::child(node, "limit")) {
        (UrdfJointKind::Moving(_), Some(l)) => limits(&ctx, l, continuous, warnings)?,
        _ => JointLimits::default(),
    };
    if kind != UrdfJointKind::Fixed && xml::child(node, "mimic").is_some() {
        warnings.push(Warning {
            field: ctx.clone(),
            message: "<mimic> is not supported: the joint is an independent degree of freedom"
                .into(),
        });
    }
    Ok(UrdfJoint {
        name,
        kind,
        parent,
        child,
        origin,
        axis,
        limits,
    })
}

/// A joint's `<limit>`: optional finite `lower ≤ upper` (ignored on a `continuous` joint),
/// optional positive `velocity` and `effort` (0, URDF's "unset", is no limit, with a warning).
fn limits(
    ctx: &str,
    node: Node<'_, '_>,
    continuous: bool,
    warnings: &mut Vec<Warning>,
) -> Result<JointLimits> {
    let get = |attr: &str| -> Result<Option<f64>> {
        node.attribute(attr)
            .map(|t| xml::number(ctx, &format!("limit {attr}"), t))
            .transpose()
    };
    let (lower, upper) = if continuous {
        (None, None)
    } else {
        (get("lower")?, get("upper")?)
    };
    if let (Some(l), Some(u)) = (lower, upper)
        && l > u
    {
        return Err(Error::input_line(format!(
            "{ctx}: limit: lower ({l}) is above upper ({u})"
        )));
    }
    let mut positive = |attr: &str| -> Result<Option<f64>> {
        match get(attr)? {
            Some(v) if v < 0.0 => Err(Error::input_line(format!(
                "{ctx}: limit {attr}: must be non-negative (got {v})"
            ))),
            Some(0.0) => {
                warnings.push(Warning {
                    field: ctx.to_string(),
                    message: format!("limit {attr} = 0 is read as no {attr} limit"),
                });
                Ok(None)
            }
            v => Ok(v),
        }
    };
    Ok(JointLimits {
        lower,
        upper,
        velocity: positive("velocity")?,
        effort: positive("effort")?,
    })
}

fn frames(
    links: &[UrdfLink<'_>],
    joints: &[UrdfJoint<'_>],
    tree: &Tree<'_, '_>,
    options: &UrdfOptions,
) -> Result<Vec<Frame>> {
    let placement = &tree.placement;
    let frame_of = |l: usize| Frame {
        name: links[l].name.to_string(),
        body: placement[l].0,
        position: placement[l].1.trans,
    };
    let mut frames: Vec<Frame> = match &options.frames {
        Some(names) => names
            .iter()
            .map(|n| {
                links
                    .iter()
                    .position(|l| l.name == n)
                    .map(frame_of)
                    .ok_or_else(|| Error::input_line(format!("frames: no link named '{n}'")))
            })
            .collect::<Result<_>>()?,
        None => {
            // Leaves in depth-first order (the order bodies were numbered in).
            let root = tree.order[0];
            let leaf = |l: &usize| *l != root && !joints.iter().any(|j| j.parent == *l);
            tree.order
                .iter()
                .copied()
                .filter(leaf)
                .map(frame_of)
                .collect()
        }
    };
    for (k, f) in frames.iter().enumerate() {
        if frames[..k].iter().any(|g| g.name == f.name) {
            return Err(Error::input_line(format!(
                "frames: link '{}' listed twice",
                f.name
            )));
        }
    }
    if let Some(tip) = frames.iter().position(|f| f.name == "tip") {
        let f = frames.remove(tip);
        frames.insert(0, f);
    }
    Ok(frames)
}
