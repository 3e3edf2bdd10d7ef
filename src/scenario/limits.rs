//! The joint limits a run reached: for the summary's `limits_reached` and the command line's
//! warning.

use crate::closed_loop::{ClosedLoop, ClosedLoopWorkspace, HeldCommand};
use crate::error::Result;
use crate::model::{JointLimits, Model};
use serde::Serialize;

/// How close (rad or m) a joint or its reference comes to an end of its range to count as
/// reaching it.
pub const RANGE_TOLERANCE: f64 = 1e-4;

/// The first time a joint reached one of its limits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitReached {
    /// The joint's name.
    pub joint: String,
    /// Which limit: "lower", "upper", "velocity" or "effort".
    pub limit: String,
    /// The first time (s) it was reached.
    pub t: f64,
}

/// Which limits of the joint `l` the values reach: the position `q` or its reference `q_d`
/// within [`RANGE_TOLERANCE`] of an end or beyond; the speed `|q̇|` or the reference rate
/// `|q̇_d|` at the velocity limit (to 0.1 %); the commanded torque at the effort limit.
fn reached(l: &JointLimits, q: [f64; 2], rate: [f64; 2], torque: f64) -> [bool; 4] {
    let lower = l
        .lower
        .is_some_and(|lo| q.iter().any(|&v| v <= lo + RANGE_TOLERANCE));
    let upper = l
        .upper
        .is_some_and(|up| q.iter().any(|&v| v >= up - RANGE_TOLERANCE));
    let speed = l
        .velocity
        .is_some_and(|v| rate.iter().any(|r| r.abs() >= v * (1.0 - 1e-3)));
    let effort = l.effort.is_some_and(|e| torque.abs() >= e);
    [lower, upper, speed, effort]
}

const KINDS: [&str; 4] = ["lower", "upper", "velocity", "effort"];

/// Watches the accepted steps of a run whose arm has limits.
#[derive(Debug)]
pub(super) struct LimitWatch {
    ws: ClosedLoopWorkspace<f64>,
    dx: Vec<f64>,
    /// Reached so far, in order.
    pub(super) reached: Vec<LimitReached>,
}

impl LimitWatch {
    /// A watch for `sys`, `None` when no joint has a limit.
    pub(super) fn of(sys: &ClosedLoop) -> Option<Self> {
        let any = sys.model().links.iter().any(|l| l.joint.limits.any());
        any.then(|| Self {
            ws: ClosedLoopWorkspace::new(sys),
            dx: vec![0.0; sys.dim()],
            reached: Vec::new(),
        })
    }

    /// Takes the accepted state `y` at `t` (with the command held since the last sample,
    /// in sampled-data control).
    pub(super) fn step(
        &mut self,
        sys: &ClosedLoop,
        t: f64,
        y: &[f64],
        held: Option<&HeldCommand<f64>>,
    ) -> Result<()> {
        match held {
            Some(h) => sys.rhs_held(y, &mut self.dx, &mut self.ws, h)?,
            None => sys.rhs(t, y, &mut self.dx, &mut self.ws)?,
        }
        let m = sys.model();
        let nv = m.nv();
        let refs = sys.layout().joint_references;
        for (k, link) in m.links.iter().enumerate() {
            let j = Model::joint_index(k);
            let (q_d, q_d_dot) = match refs {
                Some(o) => (y[o + k], self.dx[o + k]),
                None => (y[j], y[nv + j]),
            };
            let hit = reached(
                &link.joint.limits,
                [y[j], q_d],
                [y[nv + j], q_d_dot],
                self.ws.signals.joint_torque[k],
            );
            for (kind, _) in KINDS.iter().zip(hit).filter(|(_, h)| *h) {
                let name = &link.joint.name;
                if !self
                    .reached
                    .iter()
                    .any(|r| &r.joint == name && r.limit == *kind)
                {
                    self.reached.push(LimitReached {
                        joint: name.clone(),
                        limit: kind.to_string(),
                        t,
                    });
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_count_as_reached_at_their_ends() {
        let l = JointLimits {
            lower: Some(-0.4),
            upper: Some(0.4),
            velocity: Some(2.0),
            effort: Some(0.5),
        };
        assert_eq!(reached(&l, [0.0, 0.0], [0.0, 0.0], 0.0), [false; 4]);
        assert_eq!(
            reached(&l, [0.0, 0.4], [0.0, -2.0], -0.5),
            [false, true, true, true]
        );
        assert_eq!(
            reached(&l, [-0.39995, 0.0], [1.9, 0.0], 0.49),
            [true, false, false, false]
        );
        assert_eq!(
            reached(&JointLimits::default(), [9.0, 9.0], [9.0, 9.0], 9.0),
            [false; 4]
        );
    }
}
