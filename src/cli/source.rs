//! Where `muav lyapunov` and `muav linearize` take their system from.

use clap::Args;
use muav::analysis::Target;
use muav::error::Result;
use muav::lyapunov::EquationSystem;
use std::path::PathBuf;

/// Where the system comes from (shared by `lyapunov` and `linearize`).
#[derive(Args, Debug, Default, Clone)]
pub(super) struct Source {
    /// Built-in scenario (default lyapunov-hold).
    #[arg(long, conflicts_with_all = ["config", "system", "equations"])]
    scenario: Option<String>,
    /// Scenario file (TOML).
    #[arg(long, conflicts_with_all = ["system", "equations"])]
    config: Option<PathBuf>,
    /// Built-in reference system: lorenz or rossler.
    #[arg(long, conflicts_with = "equations")]
    system: Option<String>,
    /// User-defined ODE system: an equation file (docs/file-formats.md, "Equation files").
    #[arg(long)]
    equations: Option<PathBuf>,
    /// Analyse the open-loop plant (hover thrust, joint loop only) instead of the closed loop.
    #[arg(long)]
    plant: bool,
}

impl Source {
    pub(super) fn target(&self) -> Result<Target> {
        if let Some(s) = &self.system {
            return Target::reference(s);
        }
        if let Some(p) = &self.equations {
            let e = EquationSystem::from_file(p)?;
            return Ok(Target::Equations(Box::new(e), p.display().to_string()));
        }
        let sc = if self.scenario.is_none() && self.config.is_none() {
            muav::scenario::builtin("lyapunov-hold")?
        } else {
            super::simulate::load(&self.scenario, &self.config)?
        };
        Ok(if self.plant {
            Target::Plant(Box::new(sc))
        } else {
            Target::ClosedLoop(Box::new(sc))
        })
    }
}
