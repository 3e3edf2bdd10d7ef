//! Command definitions and dispatch.

mod bench;
mod config;
pub mod cpu;
mod dynamics;
mod linearize;
mod lyapunov;
mod optimize;
mod outputs;
mod progress;
mod simulate;
mod source;
mod sweep;

use clap::{Parser, Subcommand};
use muav::error::Error;

/// Modelling, control, simulation and Lyapunov stability analysis of manipulating UAVs
/// (a multirotor with a robot arm touching a wall).
#[derive(Parser, Debug)]
#[command(name = "muav", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Simulate a scenario: timeseries.csv, summary.json, the paper's figures and report.html.
    Simulate(simulate::SimulateArgs),
    /// List the built-in scenarios.
    Scenarios,
    /// Print configuration files.
    Config(config::ConfigArgs),
    /// Dynamics of one state from a JSON file: mass matrix, bias, accelerations, coupling.
    Dynamics(dynamics::DynamicsArgs),
    /// Lyapunov spectrum: exponents, convergence, attribution to states (spectrum.json, figures,
    /// report.html).
    Lyapunov(lyapunov::LyapunovArgs),
    /// The exact closed-loop Jacobian and its eigenvalues (JSON), at the initial state, the
    /// settled end of the run (--at-end) or a given state (--state).
    Linearize(linearize::LinearizeArgs),
    /// Stability map: maximal Lyapunov exponent over a grid of two parameters (CSV, heatmap,
    /// report.html).
    Sweep(sweep::SweepArgs),
    /// Plan a trajectory by optimal control (Box-FDDP over the plant) and fly it in the
    /// continuous plant: trajectory.csv, solution.json, plan.png.
    Optimize(optimize::OptimizeArgs),
    /// Time the hot paths (medians over many calls).
    Bench(bench::BenchArgs),
}

/// Runs the parsed command; with no command, `simulate` with its defaults.
pub fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        None => simulate::run(simulate::SimulateArgs::default()),
        Some(Command::Simulate(a)) => simulate::run(a),
        Some(Command::Scenarios) => {
            for (name, what) in muav::scenario::BUILTIN {
                println!("{name:<20} {what}");
            }
            Ok(())
        }
        Some(Command::Config(a)) => config::run(a),
        Some(Command::Dynamics(a)) => dynamics::run(a),
        Some(Command::Lyapunov(a)) => lyapunov::run(a),
        Some(Command::Linearize(a)) => linearize::run(a),
        Some(Command::Sweep(a)) => sweep::run(a),
        Some(Command::Optimize(a)) => optimize::run(a),
        Some(Command::Bench(a)) => bench::run(a),
    }
}

/// Exit code for an error: 1 for a computation that diverged, 2 for bad input.
pub fn exit_code(e: &Error) -> u8 {
    match e {
        Error::Diverged { .. } => 1,
        _ => 2,
    }
}

/// Reads a file, naming it in the error.
pub fn read_file(path: &std::path::Path) -> Result<String, Error> {
    std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: e,
    })
}
