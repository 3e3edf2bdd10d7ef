//! Work counters of the integrator.

/// Counters of the work done: steps and right-hand-side evaluations.
///
/// Unlike Hairer's `dopri5`, which does not count rejections before the first accepted step
/// (`NREJCT` only grows once `NACCPT >= 1`), `rejected` counts every rejected step, so
/// `accepted + rejected` is the number of attempted steps (`dopri5`'s `NSTEP`). `rhs_evals`
/// counts the calls actually made (including one that returned an error).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps (a step cut at an event counts once).
    pub accepted: usize,
    /// Rejected step attempts.
    pub rejected: usize,
    /// Evaluations of the right-hand side.
    pub rhs_evals: usize,
}

impl Stats {
    /// Attempted steps, `accepted + rejected`.
    pub fn steps(&self) -> usize {
        self.accepted + self.rejected
    }

    /// The counts accumulated since `earlier` was taken (fieldwise difference).
    pub fn since(&self, earlier: &Stats) -> Stats {
        Stats {
            accepted: self.accepted - earlier.accepted,
            rejected: self.rejected - earlier.rejected,
            rhs_evals: self.rhs_evals - earlier.rhs_evals,
        }
    }
}
