//! Running metrics over accepted steps, evaluated on the dense output.

use crate::control::Signal;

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
    pub max_joint_angle: f64,
    pub max_abs_pitch: f64,
}

impl Metrics {
    fn point(&mut self, t: f64, theta: f64, pos: [f64; 3], joint: Option<f64>, refs: &[Signal; 3]) {
        let e: f64 = (0..3)
            .map(|k| (refs[k].eval(t)[0] - pos[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        self.max_position_error = self.max_position_error.max(e);
        self.max_abs_pitch = self.max_abs_pitch.max(theta.abs());
        if let Some(a) = joint {
            self.max_joint_angle = self.max_joint_angle.max(a.abs());
        }
    }

    /// Takes one step `[t0, t1]`, with `at(t, i)` the dense output of component i.
    pub fn step(
        &mut self,
        t0: f64,
        t1: f64,
        at: impl Fn(f64, usize) -> f64,
        has_joint: bool,
        refs: &[Signal; 3],
    ) {
        let h = t1 - t0;
        for (node, w) in GAUSS {
            let t = t0 + node * h;
            let th = at(t, 1);
            self.pitch_sq_integral += w * h * th * th;
            self.point(
                t,
                th,
                [at(t, 3), at(t, 4), at(t, 5)],
                has_joint.then(|| at(t, 6)),
                refs,
            );
        }
        self.point(
            t1,
            at(t1, 1),
            [at(t1, 3), at(t1, 4), at(t1, 5)],
            has_joint.then(|| at(t1, 6)),
            refs,
        );
    }
}
