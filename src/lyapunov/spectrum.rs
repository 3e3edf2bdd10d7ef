//! The result of a spectrum computation and the quantities derived from the exponents.

use serde::Serialize;

/// Lyapunov spectrum of a trajectory (exponents, convergence, attribution).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spectrum {
    /// The `k` exponents, in descending order (1/s).
    pub exponents: Vec<f64>,
    /// Their sum.
    pub sum: f64,
    /// Time average of `tr J` over the averaging window, integrated as an extra quadrature
    /// state of the augmented system (so with the same error control as the rest). For
    /// `k = n` it equals `sum` up to the integration error (Liouville's formula). `None`
    /// (JSON `null`) when `k < n` exponents were computed from directional derivatives
    /// alone, without the Jacobian.
    pub trace_average: Option<f64>,
    /// Kaplan–Yorke (Lyapunov) dimension; see [`kaplan_yorke_dimension`].
    pub kaplan_yorke_dimension: f64,
    /// Running estimates over the averaging window.
    pub history: History,
    /// For each exponent (same order as `exponents`), the state coordinates that dominate its
    /// Lyapunov vector.
    pub attribution: Vec<Attribution>,
    /// Which vectors the attribution comes from.
    pub attribution_method: AttributionMethod,
    /// Names of the state coordinates.
    pub state_names: Vec<String>,
    /// Length of the averaging window (s).
    pub averaging_time: f64,
    /// Number of QR steps in the averaging window.
    pub qr_steps: usize,
    /// Integrator work over the whole run.
    pub steps_accepted: usize,
    /// Rejected integrator steps over the whole run.
    pub steps_rejected: usize,
    /// Evaluations of the integrated right-hand side: the augmented one (`f` and `J`, or
    /// `f` and `J·Y`) for [`TangentScheme::Augmented`](super::TangentScheme::Augmented), `f`
    /// alone for [`TangentScheme::Magnus`](super::TangentScheme::Magnus) and
    /// [`TangentScheme::JacobianFree`](super::TangentScheme::JacobianFree).
    pub rhs_evals: usize,
    /// Evaluations of the Jacobian `J` on their own (the Magnus scheme's Gauss points), or
    /// of directional derivatives `J·Y` (the Jacobian-free scheme's stages: dual-number
    /// passes, or right-hand sides for central differences); 0 for the augmented scheme,
    /// whose Jacobians are part of `rhs_evals`.
    pub jacobian_evals: usize,
    /// Where the run ended early because the state left the system's envelope (it lost
    /// control; [`LyapunovOptions::stop_at_envelope`](super::LyapunovOptions::stop_at_envelope)):
    /// the exponents are then finite-time exponents up to that time. `None` (JSON `null`)
    /// for a run to `t_end`.
    pub lost_control: Option<LostControl>,
}

/// The end of a run whose state left the system's envelope.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LostControl {
    /// Time of the first accepted step end outside the envelope (s); the run and the
    /// averaging window end there.
    pub t: f64,
    /// What the envelope test reported (e.g. "tilt beyond 1.45 rad").
    pub reason: String,
}

/// Running exponent estimates: `exponents[j][i]` is the estimate of exponent `i` (descending
/// order of the final result) from the averaging start up to time `t[j]`.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct History {
    /// Times of the estimates (QR points, possibly decimated; see
    /// [`LyapunovOptions::history_max`](super::LyapunovOptions::history_max)).
    pub t: Vec<f64>,
    /// One row of `k` estimates per time.
    pub exponents: Vec<Vec<f64>>,
}

/// The state coordinates behind one exponent.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Attribution {
    /// The exponent.
    pub exponent: f64,
    /// Name of the coordinate with the largest weight.
    pub dominant: String,
    /// Every coordinate with its weight, largest first. The weight of coordinate `c` is the
    /// time average of `v_c²` for the unit Lyapunov vector `v`, so the weights sum to 1.
    /// They depend on the units of the coordinates (a metre and a radian count alike).
    pub weights: Vec<StateWeight>,
}

/// One coordinate's share of a Lyapunov vector.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StateWeight {
    /// Name of the state coordinate.
    pub state: String,
    /// Time-averaged squared component of the unit vector.
    pub weight: f64,
}

/// Which vectors the attribution was computed from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum AttributionMethod {
    /// Covariant Lyapunov vectors (Ginelli et al. 2007): intrinsic, norm-independent
    /// directions, each growing at its own exponent.
    Covariant,
    /// Gram–Schmidt (backward) vectors, the columns of `Q` of the forward QR iteration:
    /// cheap, but vector `i` is only the component orthogonal to vectors `1..i−1`.
    GramSchmidt,
}

/// Kaplan–Yorke dimension `D = j + (λ1 + … + λj) / |λ_{j+1}|` of descending exponents, `j` the
/// largest index with a non-negative partial sum; 0 if `λ1 < 0`; the number of exponents if
/// every partial sum is non-negative (then only a lower bound when fewer than `n` exponents
/// were computed).
pub fn kaplan_yorke_dimension(descending: &[f64]) -> f64 {
    let mut partial = 0.0;
    for (j, &l) in descending.iter().enumerate() {
        if partial + l < 0.0 {
            return j as f64 + partial / l.abs();
        }
        partial += l;
    }
    descending.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kaplan_yorke_of_lorenz_and_edge_cases() {
        let d = kaplan_yorke_dimension(&[0.9056, 0.0, -14.5723]);
        assert!((d - (2.0 + 0.9056 / 14.5723)).abs() < 1e-12);
        assert_eq!(kaplan_yorke_dimension(&[-1.0, -2.0]), 0.0);
        assert_eq!(kaplan_yorke_dimension(&[1.0, 0.5]), 2.0);
        assert!((kaplan_yorke_dimension(&[1.0, -4.0]) - 1.25).abs() < 1e-15);
    }
}
