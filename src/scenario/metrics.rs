//! Running metrics over accepted steps, evaluated on the dense output.

use crate::control::Signal;
use crate::model::{JointKind, Model};

/// 3-point Gauss–Legendre nodes on [0, 1] and weights (exact for degree-5 polynomials, so the
/// time integral of θ² over each step is as accurate as the 4th-order interpolant).
const GAUSS: [(f64, f64); 3] = [
    (0.112_701_665_379_258_31, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Accumulates the summary's extrema and the time integral of θ².
#[derive(Clone, Debug, Default)]
pub struct Metrics {
    pub pitch_sq_integral: f64,
    pub max_position_error: f64,
    /// The largest |q| over the revolute joints.
    pub max_joint_angle: f64,
    pub max_abs_pitch: f64,
    /// The state indices of the revolute joints' angles.
    angles: Vec<usize>,
}

impl Metrics {
    /// Metrics of a run of `model` (its revolute joints' angles enter `max_joint_angle`).
    pub fn new(model: &Model) -> Self {
        let angles = (0..model.n_joints())
            .filter(|&k| model.links[k].joint.kind == JointKind::Revolute)
            .map(Model::joint_index)
            .collect();
        Self {
            angles,
            ..Self::default()
        }
    }

    fn point(&mut self, t: f64, at: &impl Fn(f64, usize) -> f64, refs: &[Signal; 3]) {
        let e: f64 = (0..3)
            .map(|k| (refs[k].eval(t)[0] - at(t, 3 + k)).powi(2))
            .sum::<f64>()
            .sqrt();
        self.max_position_error = self.max_position_error.max(e);
        self.max_abs_pitch = self.max_abs_pitch.max(at(t, 1).abs());
        for &i in &self.angles {
            self.max_joint_angle = self.max_joint_angle.max(at(t, i).abs());
        }
    }

    /// Takes one step `[t0, t1]`, with `at(t, i)` the dense output of component i.
    pub fn step(&mut self, t0: f64, t1: f64, at: impl Fn(f64, usize) -> f64, refs: &[Signal; 3]) {
        let h = t1 - t0;
        for (node, w) in GAUSS {
            let t = t0 + node * h;
            let th = at(t, 1);
            self.pitch_sq_integral += w * h * th * th;
            self.point(t, &at, refs);
        }
        self.point(t1, &at, refs);
    }
}
