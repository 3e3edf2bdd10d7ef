//! Reading URDF attributes: numbers, triples and `<origin xyz rpy>` poses, with errors that
//! name the element and attribute.

use crate::error::{Error, Result};
use crate::model::file::checks::rpy_rotation;
use crate::spatial::{Transform, Vec3};
use roxmltree::Node;

/// Names an element in messages: `joint 'shoulder'`, `link 'arm'`.
pub(super) fn element_name(node: Node<'_, '_>) -> String {
    match node.attribute("name") {
        Some(n) => format!("{} '{n}'", node.tag_name().name()),
        None => format!("{} (line {})", node.tag_name().name(), line_of(node)),
    }
}

/// The 1-based line of a node in its document.
pub(super) fn line_of(node: Node<'_, '_>) -> u32 {
    node.document().text_pos_at(node.range().start).row
}

/// The first child element called `tag`.
pub(super) fn child<'a, 'i>(node: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == tag)
}

/// A required attribute; its absence is named `tag attr` (only `attr` on a `<joint>` or
/// `<link>` itself, which `ctx` already names).
pub(super) fn required<'a>(ctx: &str, node: Node<'a, '_>, attr: &str) -> Result<&'a str> {
    node.attribute(attr).ok_or_else(|| {
        let tag = node.tag_name().name();
        if tag == "joint" || tag == "link" {
            Error::input_line(format!("{ctx}: {attr}: missing attribute"))
        } else {
            Error::input_line(format!("{ctx}: {tag} {attr}: missing attribute"))
        }
    })
}

/// A finite number.
pub(super) fn number(ctx: &str, what: &str, text: &str) -> Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(Error::input_line(format!(
            "{ctx}: {what}: expected a finite number (got \"{text}\")"
        ))),
    }
}

/// Three finite numbers separated by white space.
pub(super) fn triple(ctx: &str, what: &str, text: &str) -> Result<[f64; 3]> {
    let bad = || {
        Error::input_line(format!(
            "{ctx}: {what}: expected 3 finite numbers (got \"{text}\")"
        ))
    };
    let v: Vec<f64> = text
        .split_whitespace()
        .map(|s| s.parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    <[f64; 3]>::try_from(v).map_err(|_| bad())
}

/// The pose of an optional `<origin xyz rpy>` child as `C_X_P`: C at `xyz` in P with axes
/// `Rz(yaw) Ry(pitch) Rx(roll)`; missing attributes are zero.
pub(super) fn origin(ctx: &str, parent: Node<'_, '_>) -> Result<Transform<f64>> {
    let Some(o) = child(parent, "origin") else {
        return Ok(Transform::identity());
    };
    let xyz = match o.attribute("xyz") {
        Some(t) => triple(ctx, "origin xyz", t)?,
        None => [0.0; 3],
    };
    let rpy = match o.attribute("rpy") {
        Some(t) => triple(ctx, "origin rpy", t)?,
        None => [0.0; 3],
    };
    Ok(Transform::from_pose(
        rpy_rotation(&format!("{ctx}: origin rpy"), rpy)?,
        Vec3::from(xyz),
    ))
}
