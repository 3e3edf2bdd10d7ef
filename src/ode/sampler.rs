//! Fixed-rate output from a variable-step run: samples at `t0 + k dt`, `k = 0, 1, ...`,
//! evaluated on the dense output of each step as it is accepted.

use super::error::OdeError;
use super::observer::StepView;

/// Emits samples at the times `t0 + k dt` (computed by multiplication, never by
/// accumulation, so there is no drift) that fall inside each observed step. Call
/// [`Sampler::sample`] (or [`Sampler::try_sample`]) from an observer for every step: each
/// sample time is emitted exactly once, in the step that contains it (a time within
/// round-off of a step end is emitted with that step; at the end of a step the state
/// `y_new` itself is used). Sample times before the first observed step are skipped.
/// `dt < 0` samples a backward integration.
#[derive(Debug, Clone)]
pub struct Sampler {
    t0: f64,
    dt: f64,
    next: u64,
    buf: Vec<f64>,
}

impl Sampler {
    /// A sampler starting at `t0` with period `dt` (finite, non-zero).
    pub fn new(t0: f64, dt: f64) -> Result<Self, OdeError> {
        if !t0.is_finite() {
            return Err(OdeError::invalid(format!(
                "sampler t0 = {t0} must be finite"
            )));
        }
        if !(dt.is_finite() && dt != 0.0) {
            return Err(OdeError::invalid(format!(
                "sampler dt = {dt} must be finite and non-zero"
            )));
        }
        Ok(Sampler {
            t0,
            dt,
            next: 0,
            buf: Vec::new(),
        })
    }

    /// The `k`-th sample time, `t0 + k dt`.
    pub fn time(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.dt
    }

    /// The next sample time not yet emitted.
    pub fn next_time(&self) -> f64 {
        self.time(self.next)
    }

    /// Index of the next sample (the number of samples emitted or skipped so far).
    pub fn next_index(&self) -> u64 {
        self.next
    }

    /// Emits, through `emit(t, y)`, every sample time inside `step`.
    pub fn sample(&mut self, step: &StepView, mut emit: impl FnMut(f64, &[f64])) {
        let done: Result<(), std::convert::Infallible> = self.try_sample(step, |t, y| {
            emit(t, y);
            Ok(())
        });
        let Ok(()) = done;
    }

    /// As [`Sampler::sample`], stopping at (and returning) the first error of `emit`; the
    /// failed sample counts as emitted.
    pub fn try_sample<E>(
        &mut self,
        step: &StepView,
        mut emit: impl FnMut(f64, &[f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        let s = self.dt.signum();
        let span = step.t_new - step.t_old;
        if span * s < 0.0 {
            return Ok(()); // the step runs against the sampling direction
        }
        let slack = 4.0 * f64::EPSILON * step.t_old.abs().max(step.t_new.abs()).max(self.dt.abs());
        // Skip sample times before the step (only possible before the first step).
        if (self.next_time() - step.t_old) * s < -slack {
            let mut k = ((step.t_old - self.t0) / self.dt).floor().max(0.0) as u64;
            while (self.time(k) - step.t_old) * s < -slack {
                k += 1;
            }
            self.next = self.next.max(k);
        }
        if self.buf.len() != step.dim() {
            self.buf.resize(step.dim(), 0.0);
        }
        loop {
            let t = self.next_time();
            if (t - step.t_new) * s > slack {
                return Ok(());
            }
            self.next += 1;
            if t == step.t_new {
                emit(t, step.y_new)?;
            } else {
                step.eval(t, &mut self.buf);
                emit(t, &self.buf)?;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_periods() {
        assert!(Sampler::new(0.0, 0.0).is_err());
        assert!(Sampler::new(0.0, f64::NAN).is_err());
        assert!(Sampler::new(f64::INFINITY, 1.0).is_err());
        let s = Sampler::new(1.0, 0.001).unwrap();
        assert_eq!(s.time(1000), 1.0 + 1000.0 * 0.001);
    }
}
