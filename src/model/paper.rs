//! The default model: the paper's vehicle and one-joint arm (Table 1).

use super::{Body, Frame, Joint, JointKind, Link, Model};
use crate::spatial::{Mat3, Transform, Vec3};

/// The parameters of the paper's MUAV (Table 1), as muav reads them (see docs/paper-notes.md).
#[derive(Clone, Debug, PartialEq)]
pub struct PaperParameters {
    /// Vehicle mass m1 (kg).
    pub m1: f64,
    /// Vehicle principal inertia (I_x, I_y, I_z) (kg·m²).
    pub inertia: [f64; 3],
    /// Arm link mass m2 (kg).
    pub m2: f64,
    /// Joint to link centre of mass, R (m).
    pub r: f64,
    /// Joint to end effector, S (m).
    pub s: f64,
    /// Link inertia about its centre of mass about the joint axis, J_y (kg·m²).
    pub j_y: f64,
    /// Gravity g (m/s²).
    pub g: f64,
}

impl Default for PaperParameters {
    fn default() -> Self {
        Self {
            m1: 0.875,
            inertia: [9.5065e-3, 1.00e-2, 1.658e-2],
            m2: 0.106,
            r: 0.1,
            s: 0.2,
            j_y: 2.37e-3,
            g: 9.8,
        }
    }
}

impl PaperParameters {
    /// Builds the multibody model: the joint sits at the body origin and turns about body −y,
    /// so that a positive joint angle swings the tip forward, tip in B at `(S sin a, 0, −S cos a)`.
    /// The link inertia is the paper's `diag(0, J_y, 0)` about the link's centre of
    /// mass at `(0, 0, −R)`: not physically realisable (it breaks the triangle inequality), kept
    /// because the paper's results depend on it; model validation warns about it.
    pub fn model(&self) -> Model {
        let [ix, iy, iz] = self.inertia;
        Model {
            base: Body {
                name: "vehicle".into(),
                mass: self.m1,
                com: Vec3::zeros(),
                inertia: Mat3::from_diagonal(&Vec3::new(ix, iy, iz)),
            },
            links: vec![Link {
                parent: 0,
                joint: Joint {
                    name: "shoulder".into(),
                    kind: JointKind::Revolute,
                    axis: Vec3::new(0.0, -1.0, 0.0),
                    placement: Transform::identity(),
                    limits: Default::default(),
                },
                body: Body {
                    name: "arm".into(),
                    mass: self.m2,
                    com: Vec3::new(0.0, 0.0, -self.r),
                    inertia: Mat3::from_diagonal(&Vec3::new(0.0, self.j_y, 0.0)),
                },
            }],
            frames: vec![Frame {
                name: "tip".into(),
                body: 1,
                position: Vec3::new(0.0, 0.0, -self.s),
            }],
            gravity: self.g,
        }
    }
}

impl Model {
    /// The default model (the paper's Table 1).
    pub fn paper() -> Model {
        PaperParameters::default().model()
    }
}
