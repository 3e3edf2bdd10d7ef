//! Shared helpers of the integration tests: a small deterministic random generator and
//! random rigid-body trees.
#![allow(dead_code)]

pub mod strategies;

use muav::model::{Body, Frame, Joint, JointKind, Link, Model};
use muav::spatial::{Mat3, Transform, Vec3, euler_zyx};

/// A tiny xorshift generator, deterministic across platforms.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    pub fn vec3(&mut self, s: f64) -> Vec3<f64> {
        Vec3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
    pub fn unit(&mut self) -> Vec3<f64> {
        loop {
            let v = self.vec3(1.0);
            if v.norm() > 0.2 {
                return v.normalize();
            }
        }
    }
    /// A random physically valid inertia about the centre of mass.
    pub fn inertia(&mut self) -> Mat3<f64> {
        let d = Vec3::new(
            self.range(0.5, 2.0),
            self.range(0.5, 2.0),
            self.range(0.5, 2.0),
        ) * 1e-2;
        let r = euler_zyx(
            self.range(-3.0, 3.0),
            self.range(-1.5, 1.5),
            self.range(-3.0, 3.0),
        );
        let (a, b, c) = (d[1] + d[2], d[0] + d[2], d[0] + d[1]);
        r * Mat3::from_diagonal(&Vec3::new(a, b, c)) * r.transpose()
    }
}

/// A random tree of `n` links (branched: each parent drawn among earlier bodies), revolute
/// and prismatic joints with random axes and placements, and a tip frame on the last body.
pub fn random_tree(rng: &mut Rng, n: usize) -> Model {
    let mut m = Model::paper();
    m.base.inertia = rng.inertia();
    m.base.com = Vec3::zeros();
    m.links.clear();
    for k in 0..n {
        let parent = (rng.next_f64() * (k + 1) as f64) as usize;
        let kind = if rng.next_f64() < 0.7 {
            JointKind::Revolute
        } else {
            JointKind::Prismatic
        };
        let rot = euler_zyx(
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        );
        m.links.push(Link {
            parent,
            joint: Joint {
                name: format!("j{k}"),
                kind,
                axis: rng.unit(),
                placement: Transform::from_pose(rot, rng.vec3(0.2)),
                limits: Default::default(),
            },
            body: Body {
                name: format!("b{k}"),
                mass: rng.range(0.05, 0.3),
                com: rng.vec3(0.1),
                inertia: rng.inertia() * 0.1,
            },
        });
    }
    m.frames = vec![Frame {
        name: "tip".into(),
        body: n,
        position: rng.vec3(0.15),
    }];
    m
}

/// A random state for `model` with moderate angles and rates.
pub fn random_state(rng: &mut Rng, model: &Model) -> Vec<f64> {
    let nv = model.nv();
    let mut x = vec![0.0; 2 * nv];
    for (k, v) in x.iter_mut().enumerate() {
        *v = if k == 1 {
            rng.range(-1.0, 1.0)
        } else {
            rng.range(-1.5, 1.5)
        };
    }
    x
}
