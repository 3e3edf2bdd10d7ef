//! Settings of the spectrum computation.

use crate::error::{Error, Result};

/// How the engine gets the Jacobian of the system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JacobianMethod {
    /// The system's own [`jacobian`](super::DynamicalSystem::jacobian) (exact for an
    /// [`AdSystem`](super::AdSystem): forward-mode automatic differentiation).
    #[default]
    Ad,
    /// Central differences of the system's right-hand side (the fallback; `2n` extra
    /// evaluations per stage and about 1e-10 relative error in `J`).
    FiniteDifference,
}

/// The Runge–Kutta integrator of the augmented (state + tangent) system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Dormand–Prince 5(4), [`Dopri5`](crate::ode::Dopri5) with `dopri5`'s control
    /// parameters (the default: cheapest for loose tolerances and stiff closed loops).
    #[default]
    Dopri5,
    /// Dormand–Prince 8(5,3), [`Dop853`](crate::ode::Dop853), run with `dopri5`'s PI
    /// control parameters (fewer rejections on the restarted runs of the engine): half the
    /// evaluations at tight tolerances.
    Dop853,
}

/// How the variational equation `Y' = J Y` is integrated (measured trade-off:
/// `docs/performance.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TangentScheme {
    /// The augmented system `[x; Y; ∫tr J]` by the Runge–Kutta [`Integrator`], `J` at every
    /// stage, both parts error-controlled (the default: it assumes nothing about how smooth
    /// `J` is, copes with kinks such as rotor saturation, and for `k < n` needs only
    /// directional derivatives).
    #[default]
    Augmented,
    /// The state alone by the Runge–Kutta [`Integrator`]; `Y` by the fourth-order Magnus
    /// method with `J` at two Gauss points of its own, longer steps (whole QR intervals),
    /// applied as matrix exponentials (the module docs of `src/lyapunov/magnus.rs`). Exact for
    /// a constant Jacobian, free of any stability limit, and the sum of the exponents equals the
    /// quadrature of `tr J` by construction. For stiff systems, where `J` at every stage
    /// would be the dominant cost, and the default of the reference systems
    /// ([`default_reference_options`](super::default_reference_options)), where it needs
    /// less work than the augmented scheme needs for Liouville's identity alone.
    Magnus,
    /// The state alone by the Runge–Kutta [`Integrator`]; the `k` tangent vectors by
    /// Bogacki–Shampine 3(2) steps of their own whose stages need only directional
    /// derivatives `J·y` (one dual-number pass each, or central differences), at the state
    /// from the dense output (the module docs of `src/lyapunov/jacobian_free.rs`). No
    /// Jacobian is formed, so there is no `trace_average`. For the few leading exponents of
    /// a stiff system, whose state steps are much shorter than the tangent vectors need.
    JacobianFree,
}

/// Settings of [`lyapunov_spectrum`](super::lyapunov_spectrum).
///
/// The run integrates from `t0` to `t_end`, re-orthonormalising every `dt_qr`; the QR steps
/// that end within the first `transient` seconds only align the tangent vectors, and the
/// exponents are averaged over the rest (`t_end − t0 − transient`, rounded to whole QR
/// intervals).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct LyapunovOptions {
    /// Start time (default 0).
    pub t0: f64,
    /// End time of the integration (default 1100: 1000 averaged after the transient).
    pub t_end: f64,
    /// Interval Δt between re-orthonormalisations (default 0.01). Keep
    /// `(λ1 − λk) Δt` well below ~30 so the tangent vectors stay numerically independent.
    pub dt_qr: f64,
    /// Time discarded before averaging (default 100).
    pub transient: f64,
    /// Number of exponents `k ≤ n` (default all, `None`).
    pub k: Option<usize>,
    /// Relative tolerance of the integrator, on the state and (unless `tangent_rtol` is
    /// set) the tangent vectors (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance of the integrator (default 1e-8).
    pub atol: f64,
    /// Relative tolerance of the tangent vectors and the trace quadrature (default `None`:
    /// the same as [`rtol`](Self::rtol)). The exponents are rates, needed to about 1e-3
    /// relative accuracy, while a chaotic or stiff state may need tighter control.
    pub tangent_rtol: Option<f64>,
    /// Absolute tolerance of the tangent vectors and the trace quadrature (default `None`:
    /// the same as [`atol`](Self::atol)). The tangent columns are kept within a factor `e^2`
    /// of unit length, so this is effectively a relative tolerance too.
    pub tangent_atol: Option<f64>,
    /// Error-control the tangent vectors and the trace quadrature as well as the state
    /// (default `true`). `false` controls the state alone (the tangent part gets
    /// tolerances of 1e6, i.e. none), which is cheaper but leaves the accuracy of the
    /// exponents to chance.
    pub control_tangent_error: bool,
    /// Source of the Jacobian (default [`JacobianMethod::Ad`]).
    pub jacobian: JacobianMethod,
    /// Integrator of the augmented system (default [`Integrator::Dopri5`]).
    pub integrator: Integrator,
    /// How the tangent vectors are integrated (default [`TangentScheme::Augmented`]).
    pub tangent_scheme: TangentScheme,
    /// Attribute the exponents through covariant Lyapunov vectors (Ginelli's method,
    /// default `true`) instead of the Gram–Schmidt vectors.
    pub clv: bool,
    /// QR points at which covariant vectors are sampled (default 2000; the last part of the
    /// run, just before the convergence stretch).
    pub clv_steps: usize,
    /// QR intervals at the end of the run over which the backward iteration converges
    /// before sampling starts (default 1000).
    pub clv_convergence_steps: usize,
    /// Most points kept in the convergence history (default 10 000; the QR steps are
    /// decimated evenly to fit, the last one always kept). Every history point is a QR
    /// factorisation: in the augmented and Jacobian-free schemes also a renormalisation
    /// (so fewer points can cost accuracy there), in the Magnus scheme one that its lazy QR
    /// points could otherwise skip (there the exponents change only at round-off, and the
    /// reference systems keep 2 000:
    /// [`default_reference_options`](super::default_reference_options)).
    pub history_max: usize,
    /// Largest number of integrator steps between two renormalisations of the tangent
    /// vectors (default 1 000 000).
    pub max_steps: usize,
    /// End the run where the state leaves the system's envelope, if it has one
    /// ([`DynamicalSystem::envelope`](super::DynamicalSystem::envelope); default `true`).
    /// The exponents are then averaged up to that time and the spectrum says so
    /// ([`Spectrum::lost_control`](super::Spectrum::lost_control)). `false` integrates on
    /// to `t_end`.
    pub stop_at_envelope: bool,
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        LyapunovOptions {
            t0: 0.0,
            t_end: 1100.0,
            dt_qr: 0.01,
            transient: 100.0,
            k: None,
            rtol: 1e-8,
            atol: 1e-8,
            tangent_rtol: None,
            tangent_atol: None,
            control_tangent_error: true,
            jacobian: JacobianMethod::Ad,
            integrator: Integrator::Dopri5,
            tangent_scheme: TangentScheme::Augmented,
            clv: true,
            clv_steps: 2000,
            clv_convergence_steps: 1000,
            history_max: 10_000,
            max_steps: 1_000_000,
            stop_at_envelope: true,
        }
    }
}

impl LyapunovOptions {
    /// Points in the convergence history of a run that goes to `t_end`: one per QR interval,
    /// at most [`history_max`](Self::history_max).
    pub fn history_points(&self) -> f64 {
        ((self.t_end - self.t0) / self.dt_qr)
            .ceil()
            .max(1.0)
            .min(self.history_max as f64)
    }

    /// Checks the settings for a system of dimension `n`; returns the number of exponents `k`.
    pub fn check(&self, n: usize) -> Result<usize> {
        let finite = |name: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(Error::input(name, format!("{v} is not finite")))
            }
        };
        finite("t0", self.t0)?;
        finite("t_end", self.t_end)?;
        finite("dt_qr", self.dt_qr)?;
        finite("transient", self.transient)?;
        if self.dt_qr <= 0.0 {
            return Err(Error::input(
                "dt_qr",
                format!("{} must be positive", self.dt_qr),
            ));
        }
        if self.transient < 0.0 {
            return Err(Error::input(
                "transient",
                format!("{} must not be negative", self.transient),
            ));
        }
        if self.t_end - self.t0 - self.transient < self.dt_qr {
            return Err(Error::input(
                "t_end",
                format!(
                    "{} leaves less than one QR interval ({}) after t0 = {} and the transient {}",
                    self.t_end, self.dt_qr, self.t0, self.transient
                ),
            ));
        }
        for (name, v) in [
            ("rtol", self.rtol),
            ("atol", self.atol),
            ("tangent_rtol", self.tangent_rtol.unwrap_or(self.rtol)),
            ("tangent_atol", self.tangent_atol.unwrap_or(self.atol)),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::input(
                    name,
                    format!("{v} must be finite and positive"),
                ));
            }
        }
        for (name, v) in [
            ("rtol", self.rtol),
            ("tangent_rtol", self.tangent_rtol.unwrap_or(self.rtol)),
        ] {
            if let Some(problem) = crate::ode::rtol_problem(v) {
                return Err(Error::input(name, problem));
            }
        }
        if n == 0 {
            return Err(Error::input("system", "dimension is 0"));
        }
        let k = self.k.unwrap_or(n);
        if k == 0 || k > n {
            return Err(Error::input(
                "k",
                format!("{k} exponents requested; must be between 1 and the dimension {n}"),
            ));
        }
        if self.max_steps == 0 {
            return Err(Error::input("max_steps", "must be at least 1"));
        }
        if self.history_max == 0 {
            return Err(Error::input("history_max", "must be at least 1"));
        }
        Ok(k)
    }
}
