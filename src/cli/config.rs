//! `muav config` and file loading shared by the commands.

use clap::{Args, Subcommand};
use muav::error::Result;
use muav::model::Model;
use muav::scenario::Scenario;
use muav::vehicle::RotorSet;
use std::path::Path;

/// Flags of `muav config`.
#[derive(Args, Debug)]
pub struct ConfigArgs {
    #[command(subcommand)]
    what: ConfigCommand,
}

#[derive(Subcommand, Debug)]
enum ConfigCommand {
    /// Print the default model file, or with --scenario a complete scenario file.
    Default {
        /// Print this built-in scenario as a file instead of the model.
        #[arg(long)]
        scenario: Option<String>,
    },
}

/// Runs `muav config`.
pub fn run(a: ConfigArgs) -> Result<()> {
    match a.what {
        ConfigCommand::Default { scenario: None } => {
            print!("{}", muav::scenario::default_model_file())
        }
        ConfigCommand::Default {
            scenario: Some(name),
        } => print!(
            "{}",
            muav::scenario::scenario_file(&muav::scenario::builtin(&name)?)
        ),
    }
    Ok(())
}

/// Loads a model file (multibody + rotors), or the default model.
pub fn load_model(path: Option<&Path>) -> Result<(Model, RotorSet)> {
    match path {
        None => Ok((Model::paper(), RotorSet::paper_default())),
        Some(p) => {
            let text = super::read_file(p)?;
            let (m, r, warnings) = muav::scenario::load_model_file(&text, p)?;
            for w in warnings {
                eprintln!("{w}");
            }
            Ok((m, r))
        }
    }
}

/// Loads a scenario file, printing its warnings.
pub fn load_scenario_file(path: &Path) -> Result<Scenario> {
    let text = super::read_file(path)?;
    let (sc, warnings) = muav::scenario::load_scenario(&text, path)?;
    for w in warnings {
        eprintln!("{w}");
    }
    Ok(sc)
}
