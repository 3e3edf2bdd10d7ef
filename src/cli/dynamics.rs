//! `muav dynamics`.

use clap::Args;
use muav::dynamics::{DynamicsInput, dynamics_report};
use muav::error::{Error, Result};
use std::path::PathBuf;

/// Flags of `muav dynamics`.
#[derive(Args, Debug)]
pub struct DynamicsArgs {
    /// JSON file `{"state": [14], "tau": [7]}` (state of paper eq. 8, generalized force).
    #[arg(long)]
    input: PathBuf,
    /// Model file (TOML); default: the paper's model.
    #[arg(long)]
    model: Option<PathBuf>,
    /// Also print the state-derivative Jacobian by automatic differentiation.
    #[arg(long)]
    jacobian: bool,
}

/// Runs `muav dynamics`.
pub fn run(a: DynamicsArgs) -> Result<()> {
    let (model, _) = super::config::load_model(a.model.as_deref())?;
    let text = super::read_file(&a.input)?;
    let input = DynamicsInput::from_json(&text, &a.input.display().to_string(), &model)?;
    let report = dynamics_report(&model, &input, a.jacobian)?;
    let s = serde_json::to_string_pretty(&report).map_err(|e| Error::input_line(e.to_string()))?;
    println!("{s}");
    Ok(())
}
