//! Reference signals with their first two time derivatives.

use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

use crate::spatial::trig::sin_cos_f64;

/// A scalar reference signal r(t).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Signal {
    /// r(t) = value.
    Constant {
        /// The value.
        value: f64,
    },
    /// A quintic (minimum-jerk) ramp from `from` to `to` over `[start, start + duration]`,
    /// constant outside, with zero velocity and acceleration at both ends.
    QuinticRamp {
        /// Value before the ramp.
        from: f64,
        /// Value after the ramp.
        to: f64,
        /// Start time (s).
        start: f64,
        /// Duration (s), positive.
        duration: f64,
    },
    /// r(t) = offset + amplitude · sin(2π · frequency · t + phase).
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Frequency (Hz).
        frequency: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
        /// Offset.
        #[serde(default)]
        offset: f64,
    },
    /// r(t) = offset + amplitude · sin(phase + s(t)), s a quintic ramp from 0 to `sweep`
    /// (rad) over `[start, start + duration]`: one coordinate of a point sliding along a
    /// circular arc (e.g. around a pipe), at rest at both ends.
    Arc {
        /// Amplitude (the arc's radius).
        amplitude: f64,
        /// Phase at the start (rad).
        #[serde(default)]
        phase: f64,
        /// Offset.
        #[serde(default)]
        offset: f64,
        /// Angle swept (rad).
        sweep: f64,
        /// Start time (s).
        start: f64,
        /// Duration (s), positive.
        duration: f64,
    },
    /// The sum of several signals (e.g. a ramp to a point, then a slide from it).
    Sum {
        /// The terms.
        terms: Vec<Signal>,
    },
}

impl Signal {
    /// A constant signal.
    pub const fn constant(value: f64) -> Self {
        Signal::Constant { value }
    }

    /// `(r, r', r'')` at time t.
    ///
    /// Inlined for constants, which most references are, so the closed loop pays no call
    /// for them.
    #[inline]
    pub fn eval(&self, t: f64) -> [f64; 3] {
        match *self {
            Signal::Constant { value } => [value, 0.0, 0.0],
            _ => self.eval_varying(t),
        }
    }

    /// `(r, r', r'')` at time t of a signal that varies.
    #[inline(never)]
    fn eval_varying(&self, t: f64) -> [f64; 3] {
        match *self {
            Signal::Sum { ref terms } => terms.iter().fold([0.0; 3], |acc, s| {
                let v = s.eval(t);
                [acc[0] + v[0], acc[1] + v[1], acc[2] + v[2]]
            }),
            Signal::Constant { value } => [value, 0.0, 0.0],
            Signal::QuinticRamp {
                from,
                to,
                start,
                duration,
            } => {
                let s = ((t - start) / duration).clamp(0.0, 1.0);
                if t <= start || t >= start + duration {
                    return [if t <= start { from } else { to }, 0.0, 0.0];
                }
                let d = to - from;
                let (s2, s3) = (s * s, s * s * s);
                let p = s3 * (10.0 - 15.0 * s + 6.0 * s2);
                let dp = 30.0 * s2 * (1.0 - s) * (1.0 - s);
                let ddp = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
                [
                    from + d * p,
                    d * dp / duration,
                    d * ddp / (duration * duration),
                ]
            }
            Signal::Arc {
                amplitude,
                phase,
                offset,
                sweep,
                start,
                duration,
            } => {
                let ramp = Signal::QuinticRamp {
                    from: 0.0,
                    to: sweep,
                    start,
                    duration,
                };
                let [s, ds, dds] = ramp.eval_varying(t);
                let (sn, cs) = sin_cos_f64(phase + s);
                [
                    offset + amplitude * sn,
                    amplitude * cs * ds,
                    amplitude * (cs * dds - sn * ds * ds),
                ]
            }
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => {
                let w = TAU * frequency;
                let (s, c) = sin_cos_f64(w * t + phase);
                [
                    offset + amplitude * s,
                    amplitude * w * c,
                    -amplitude * w * w * s,
                ]
            }
        }
    }

    /// Checks the parameters are finite (and a ramp's duration positive); names `field`.
    pub fn validate(&self, field: &str) -> crate::error::Result<()> {
        let vals: Vec<f64> = match *self {
            Signal::Sum { ref terms } => {
                for (k, s) in terms.iter().enumerate() {
                    s.validate(&format!("{field}.terms[{k}]"))?;
                }
                vec![]
            }
            Signal::Constant { value } => vec![value],
            Signal::QuinticRamp {
                from,
                to,
                start,
                duration,
            } => {
                positive_duration(field, duration)?;
                vec![from, to, start, duration]
            }
            Signal::Sine {
                amplitude,
                frequency,
                phase,
                offset,
            } => vec![amplitude, frequency, phase, offset],
            Signal::Arc {
                amplitude,
                phase,
                offset,
                sweep,
                start,
                duration,
            } => {
                positive_duration(field, duration)?;
                vec![amplitude, phase, offset, sweep, start, duration]
            }
        };
        if vals.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(crate::error::Error::input(
                field,
                "parameters must be finite",
            ))
        }
    }
}

/// A ramp's or arc's `duration` must be positive; the error names `FIELD.duration`.
fn positive_duration(field: &str, duration: f64) -> crate::error::Result<()> {
    if duration.is_nan() || duration <= 0.0 {
        return Err(crate::error::Error::input(
            &format!("{field}.duration"),
            "must be positive",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let sigs = [
            Signal::QuinticRamp {
                from: 0.0,
                to: 0.1,
                start: 0.0,
                duration: 0.5,
            },
            Signal::Sine {
                amplitude: 0.5,
                frequency: 0.5,
                phase: 0.3,
                offset: 0.1,
            },
            Signal::Arc {
                amplitude: 0.1,
                phase: -1.2,
                offset: 0.05,
                sweep: 1.0,
                start: 0.0,
                duration: 1.0,
            },
        ];
        for s in &sigs {
            for &t in &[0.1, 0.25, 0.37] {
                let h = 1e-5;
                let [_, d, dd] = s.eval(t);
                let fd = (s.eval(t + h)[0] - s.eval(t - h)[0]) / (2.0 * h);
                let fdd = (s.eval(t + h)[1] - s.eval(t - h)[1]) / (2.0 * h);
                assert!((d - fd).abs() < 1e-8 && (dd - fdd).abs() < 1e-6);
            }
        }
        let r = &sigs[0];
        assert_eq!(r.eval(-1.0), [0.0, 0.0, 0.0]);
        assert_eq!(r.eval(0.5)[0], 0.1);
        assert!((r.eval(0.25)[0] - 0.05).abs() < 1e-15);
    }

    /// The sine's fast `sin_cos` agrees with the standard library's to round-off over the
    /// arguments of long, fast runs (Ω t up to ~10⁴ rad).
    #[test]
    fn sine_matches_the_standard_library() {
        let s = Signal::Sine {
            amplitude: 1.5,
            frequency: 30.0 / TAU,
            phase: 0.3,
            offset: 0.1,
        };
        for k in 0..20_000 {
            let t = k as f64 * 0.017;
            let x = 30.0 * t + 0.3;
            let want = [0.1 + 1.5 * x.sin(), 45.0 * x.cos(), -1350.0 * x.sin()];
            let got = s.eval(t);
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g - w).abs() <= 1e-12 * w.abs().max(1.0),
                    "t = {t}: {got:?} vs {want:?}"
                );
            }
        }
    }
}
