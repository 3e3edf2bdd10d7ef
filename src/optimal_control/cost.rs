//! Cost terms: weighted sums of squared residuals (Crocoddyl's `CostModelResidual` with a
//! weighted-quadratic activation), each with a running and a terminal weight.
//!
//! A knot's cost is `ℓ = dt Σ_terms weight · ½ Σᵢ wᵢ rᵢ²` (running) or
//! `ℓ_N = Σ_terms terminal_weight · ½ Σᵢ wᵢ rᵢ²` (terminal); the derivatives are Gauss–Newton,
//! `ℓ_z = Rᵀ W r`, `ℓ_zz = Rᵀ W R`, with the residual Jacobian `R` exact from dual numbers.

use super::residual::{ErasedResidual, Residual};
use crate::dynamics::ControlledDynamics;
use crate::error::{Error, Result};

/// One cost term: a residual, its per-component weights and its running and terminal weights.
pub struct CostTerm<D: ControlledDynamics> {
    pub(crate) residual: Box<dyn ErasedResidual<D>>,
    pub(crate) weight: f64,
    pub(crate) terminal_weight: f64,
    pub(crate) weights: Vec<f64>,
}

impl<D: ControlledDynamics> std::fmt::Debug for CostTerm<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CostTerm")
            .field("name", &self.residual.name())
            .field("weight", &self.weight)
            .field("terminal_weight", &self.terminal_weight)
            .field("weights", &self.weights)
            .finish()
    }
}

impl<D: ControlledDynamics> CostTerm<D> {
    /// A term with running weight `weight`, terminal weight 0 and unit component weights.
    pub fn new(residual: impl Residual<D> + 'static, weight: f64) -> Self {
        let n = residual.dim();
        CostTerm {
            residual: Box::new(residual),
            weight,
            terminal_weight: 0.0,
            weights: vec![1.0; n],
        }
    }
    /// Sets the terminal weight.
    pub fn terminal(mut self, terminal_weight: f64) -> Self {
        self.terminal_weight = terminal_weight;
        self
    }
    /// Sets the per-component weights (length of the residual).
    pub fn weights(mut self, weights: Vec<f64>) -> Self {
        self.weights = weights;
        self
    }
    /// Name of the residual.
    pub fn name(&self) -> &str {
        self.residual.name()
    }
    pub(crate) fn check(&self) -> Result<()> {
        let name = self.residual.name();
        let field = |s: &str| format!("{name}.{s}");
        for (s, w) in [
            ("weight", self.weight),
            ("terminal_weight", self.terminal_weight),
        ] {
            crate::error::check_non_negative(&field(s), w)?;
        }
        if self.weights.len() != self.residual.dim() {
            return Err(Error::input(
                &field("weights"),
                format!(
                    "expected {} values, got {}",
                    self.residual.dim(),
                    self.weights.len()
                ),
            ));
        }
        for &w in &self.weights {
            crate::error::check_non_negative(&field("weights"), w)?;
        }
        if self.terminal_weight > 0.0 && self.residual.uses_control() {
            return Err(Error::input(
                &field("terminal_weight"),
                "this residual reads the control, which the terminal knot has not",
            ));
        }
        Ok(())
    }
}

/// The cost terms of a problem, shared by its running and terminal knots.
pub struct CostModel<D: ControlledDynamics> {
    pub(crate) terms: Vec<CostTerm<D>>,
}

impl<D: ControlledDynamics> std::fmt::Debug for CostModel<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(&self.terms).finish()
    }
}

impl<D: ControlledDynamics> CostModel<D> {
    /// The terms, each checked: weights finite and `≥ 0`, one weight per component, and no
    /// terminal weight on a residual that reads the control.
    pub fn new(terms: Vec<CostTerm<D>>) -> Result<Self> {
        for t in &terms {
            t.check()?;
        }
        Ok(CostModel { terms })
    }
    /// The terms.
    pub fn terms(&self) -> &[CostTerm<D>] {
        &self.terms
    }
}
