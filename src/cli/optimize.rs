//! `muav optimize`.

use clap::Args;
use muav::error::Result;
use std::path::PathBuf;

/// Flags of `muav optimize`.
#[derive(Args, Debug)]
pub struct OptimizeArgs {
    /// Built-in scenario with an [optimal_control] section; default optimize-reach.
    #[arg(long, conflicts_with = "config")]
    scenario: Option<String>,
    /// Scenario file (TOML) with an [optimal_control] section.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory; default ./out/<scenario>/.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Warm start from a trajectory.csv (a previous plan of the same problem, or one made
    /// elsewhere with the same columns) instead of the hover guess.
    #[arg(long)]
    guess: Option<PathBuf>,
}

/// Runs `muav optimize`: solves, re-simulates, writes the files and prints a summary.
pub fn run(a: OptimizeArgs) -> Result<()> {
    let name = a.scenario.or(Some("optimize-reach".into()));
    let sc = super::simulate::load(&name, &a.config)?;
    let plant = muav::scenario::plant_of(&sc)?;
    let guess = match (&a.guess, &sc.optimal_control) {
        (Some(path), Some(oc)) => Some(muav::scenario::guess_from_csv(
            &plant,
            &super::read_file(path)?,
            &path.display().to_string(),
            oc.knots,
        )?),
        _ => None,
    };
    let plan = muav::scenario::optimize_from(&sc, guess.as_ref())?;
    let dir = a.out.unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    let written = muav::scenario::write_plan(&plant, &plan, &dir)?;
    let r = &plan.report;
    let tip = plan.tips.last().copied().unwrap_or_default();
    println!(
        "{}: {} after {} iterations, cost {:.6}, {:.3} ms per iteration",
        sc.name,
        r.stop_reason.as_str(),
        r.iterations,
        r.cost,
        1e3 * r.solve_time_s / r.iterations.max(1) as f64
    );
    println!(
        "final tip ({:.4}, {:.4}, {:.4}) m; flown in the continuous plant: largest tip deviation {:.2e} m",
        tip[0], tip[1], tip[2], plan.max_tip_deviation
    );
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(())
}
