//! `muav bench`: times the hot paths. The workloads live here, behind the command, and not in
//! the library.

mod figures;
mod sample;

use clap::Args;
use muav::error::Result;

/// Flags of `muav bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Print one flat JSON object of `*_ns` / `*_us` / `*_ms` medians.
    #[arg(long)]
    json: bool,
    /// Time one group of figures only: dynamics, closed-loop, lyapunov, optimal-control or
    /// mpc.
    #[arg(long)]
    only: Option<String>,
}

/// Runs `muav bench`.
pub fn run(a: BenchArgs) -> Result<()> {
    let figures = match &a.only {
        Some(group) => figures::group_figures(group)?,
        None => figures::all_figures()?,
    };
    if a.json {
        let map: serde_json::Map<String, serde_json::Value> = figures
            .iter()
            .map(|(k, v)| (k.clone(), serde_json::json!(v)))
            .collect();
        println!("{}", serde_json::Value::Object(map));
    } else {
        for (k, v) in figures {
            println!("{k:<36} {v:>12.1}");
        }
    }
    Ok(())
}
