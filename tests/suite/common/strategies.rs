//! Proptest strategies for random rigid-body trees, shared by the property tests.

use muav::model::{Body, Frame, Joint, JointKind, Link, Model};
use muav::spatial::{Mat3, Transform, Vec3, euler_zyx};
use proptest::prelude::*;
use proptest::sample::Index;
use std::f64::consts::PI;

/// A rotation from ZYX Euler angles, pitch within ±1.5 rad.
pub fn rotation() -> impl Strategy<Value = Mat3<f64>> {
    (-PI..PI, -1.5..1.5f64, -PI..PI).prop_map(|(a, b, c)| euler_zyx(a, b, c))
}

/// A vector with components in (−r, r).
pub fn vec3(r: f64) -> impl Strategy<Value = Vec3<f64>> {
    [-r..r, -r..r, -r..r].prop_map(Vec3::from)
}

/// A unit vector (drawn away from zero, then normalised).
pub fn unit() -> impl Strategy<Value = Vec3<f64>> {
    vec3(1.0)
        .prop_filter("not near zero", |v| v.norm() > 0.1)
        .prop_map(|v| v.normalize())
}

/// The inertia about the centre of mass of a body with second moments `s` (kg·m², along its
/// principal axes, rotated by a random `R`): `R diag(s_y + s_z, s_x + s_z, s_x + s_y) Rᵀ`,
/// whose moments satisfy the triangle inequality because the `s` are positive.
pub fn inertia(scale: f64) -> impl Strategy<Value = Mat3<f64>> {
    ([0.01..1.0f64, 0.01..1.0f64, 0.01..1.0f64], rotation()).prop_map(move |(s, r)| {
        let d = Vec3::new(s[1] + s[2], s[0] + s[2], s[0] + s[1]) * scale;
        let i = r * Mat3::from_diagonal(&d) * r.transpose();
        (i + i.transpose()) * 0.5
    })
}

/// A positive semi-definite symmetric matrix `A Aᵀ` (exactly symmetric) plus `d 1`; not
/// always a physical inertia.
pub fn psd(d: f64) -> impl Strategy<Value = Mat3<f64>> {
    prop::array::uniform9(-0.1..0.1f64).prop_map(move |a| {
        let a = Mat3::from_row_slice(&a);
        let m = a * a.transpose() + Mat3::identity() * d;
        (m + m.transpose()) * 0.5
    })
}

/// One drawn link: parent (among the earlier bodies), prismatic or not, axis, joint
/// placement, and the body's mass, centre of mass and inertia.
pub type LinkDraw = (
    Index,
    bool,
    Vec3<f64>,
    Transform<f64>,
    (f64, Vec3<f64>, Mat3<f64>),
);

/// A link with a unit axis, its placement and body from the given strategies.
pub fn link(
    placement: impl Strategy<Value = Transform<f64>>,
    body: impl Strategy<Value = (f64, Vec3<f64>, Mat3<f64>)>,
) -> impl Strategy<Value = LinkDraw> {
    (any::<Index>(), any::<bool>(), unit(), placement, body)
}

/// A tree on the vehicle `base` (mass, centre of mass, inertia) with the drawn links and
/// frames (the first called `tip`, the others `f1`, `f2`, …) and gravity.
pub fn tree(
    base: impl Strategy<Value = (f64, Vec3<f64>, Mat3<f64>)>,
    links: impl Strategy<Value = Vec<LinkDraw>>,
    frames: impl Strategy<Value = Vec<(Index, Vec3<f64>)>>,
    gravity: impl Strategy<Value = f64>,
) -> impl Strategy<Value = Model> {
    (base, links, frames, gravity).prop_map(|((m0, c0, i0), links, frames, gravity)| {
        let links: Vec<Link> = links.into_iter().enumerate().map(build_link).collect();
        let n = links.len() + 1;
        Model {
            base: Body {
                name: "vehicle".into(),
                mass: m0,
                com: c0,
                inertia: i0,
            },
            frames: frames
                .into_iter()
                .enumerate()
                .map(|(k, (b, p))| Frame {
                    name: if k == 0 {
                        "tip".into()
                    } else {
                        format!("f{k}")
                    },
                    body: b.index(n),
                    position: p,
                })
                .collect(),
            links,
            gravity,
        }
    })
}

/// Link `k` (joint `j<k>`, body `b<k>`) of a draw.
fn build_link((k, (parent, prismatic, axis, placement, body)): (usize, LinkDraw)) -> Link {
    Link {
        parent: parent.index(k + 1),
        joint: Joint {
            name: format!("j{k}"),
            kind: if prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            axis,
            placement,
            limits: Default::default(),
        },
        body: Body {
            name: format!("b{k}"),
            mass: body.0,
            com: body.1,
            inertia: body.2,
        },
    }
}
