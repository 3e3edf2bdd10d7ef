//! `muav sweep`: stability maps over two parameters.

use super::progress::bar;
use super::simulate::check_rtol;
use clap::{Args, Subcommand};
use muav::analysis::sweep::{
    Axis, MapGrid, Shard, Sweep, SweepSettings, merge_to_dir, run_label, write_map,
};
use muav::error::{Error, Result};
use muav::output::{OutputLimit, Outputs};
use std::path::PathBuf;

/// Flags of `muav sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// Base scenario (default lyapunov-sine).
    #[arg(long, conflicts_with = "config")]
    scenario: Option<String>,
    /// Base scenario file.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Horizontal axis `name:min:max:count` (parameters: `muav sweep --list`). Default
    /// amplitude:0:3:40 on a scenario whose joint reference is a signal (lyapunov-sine),
    /// otherwise arm_mass:0.05:0.3:20.
    #[arg(long, allow_negative_numbers = true)]
    x: Option<String>,
    /// Vertical axis `name:min:max:count`. Default angular_frequency:0.5:30:40 on a scenario
    /// whose joint reference is a signal, otherwise wall_stiffness:50:500:20 on one with a
    /// wall; any other scenario needs it given.
    #[arg(long, allow_negative_numbers = true)]
    y: Option<String>,
    /// Duration of each run (s).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    t_end: f64,
    /// Transient discarded (s).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    transient: f64,
    /// QR interval (s).
    #[arg(long, default_value_t = 0.01, allow_negative_numbers = true)]
    dt_qr: f64,
    /// Exponents per cell (1 = the maximal exponent).
    #[arg(long, default_value_t = 1)]
    k: usize,
    /// Relative and absolute tolerance of the state (default: the cell's, 2e-5).
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Relative and absolute tolerance of the tangent vectors (default: the cell's, 1e-3).
    #[arg(long, allow_negative_numbers = true)]
    tangent_rtol: Option<f64>,
    /// How the tangent vectors are integrated (default: the cell's, jacobian-free).
    #[arg(long, value_enum)]
    scheme: Option<super::lyapunov::SchemeArg>,
    /// Integrate each cell on after the vehicle loses control (tilt beyond 1.45 rad or
    /// 100 m from its position reference) instead of ending it there.
    #[arg(long)]
    through_lost_control: bool,
    /// Compute shard i of N (`i/N`, 0-based) for a cluster job array; merge with `muav sweep merge`.
    #[arg(long)]
    shard: Option<String>,
    /// Reuse the finished cells of an earlier, interrupted run of the same sweep into the
    /// same --out (each cell is written as it finishes) and compute only the missing ones.
    #[arg(long)]
    resume: bool,
    /// Most the map may write (`500M`, `2G`, `none`; one row per 100 bytes of it): a grid
    /// whose table would be larger is refused before any cell is computed.
    #[arg(long, default_value = "1G")]
    max_output: String,
    /// Output directory; default ./out/sweep/.
    #[arg(long)]
    out: Option<PathBuf>,
    /// List the parameters a sweep can vary.
    #[arg(long)]
    list: bool,
    #[command(flatten)]
    outputs: super::outputs::OutputArgs,
}

#[derive(Subcommand, Debug)]
enum SweepCommand {
    /// Merge shard CSVs into sweep.csv, the heatmap and report.html.
    Merge {
        /// The shard files.
        files: Vec<PathBuf>,
        /// Output directory; default ./out/sweep/.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// The output directory (default ./out/sweep/), created.
fn out_dir(out: &Option<PathBuf>) -> Result<PathBuf> {
    let dir = out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("sweep"));
    std::fs::create_dir_all(&dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    Ok(dir)
}

/// The sweep of the flags, checked before any cell is computed.
fn sweep_of(a: &SweepArgs) -> Result<Sweep> {
    let base = match (&a.scenario, &a.config) {
        (None, None) => muav::scenario::builtin("lyapunov-sine")?,
        (s, c) => super::simulate::load(s, c)?,
    };
    let (x, y) = axes(&base, a.x.as_deref(), a.y.as_deref())?;
    let x = Axis::parse(x, "--x")?;
    let y = Axis::parse(y, "--y")?;
    let settings = SweepSettings {
        t_end: a.t_end,
        transient: a.transient,
        dt_qr: a.dt_qr,
        k: a.k,
        rtol: check_rtol("--rtol", a.rtol)?,
        tangent_rtol: check_rtol("--tangent-rtol", a.tangent_rtol)?,
        scheme: a.scheme.map(|s| s.scheme()),
        stop_at_lost_control: !a.through_lost_control,
    };
    let sweep = Sweep {
        base,
        x,
        y,
        options: settings.options(),
    };
    sweep.check(["--x", "--y"])?;
    Ok(sweep)
}

/// The axes of a sweep of `base`: those given, or defaults that the scenario can vary.
fn axes<'a>(
    base: &muav::scenario::Scenario,
    x: Option<&'a str>,
    y: Option<&'a str>,
) -> Result<(&'a str, &'a str)> {
    let signal =
        muav::analysis::sweep::apply_parameter(&mut base.clone(), "amplitude", 0.0).is_ok();
    let x = x.unwrap_or(if signal {
        "amplitude:0:3:40"
    } else {
        "arm_mass:0.05:0.3:20"
    });
    let y = match y {
        Some(y) => y,
        None if signal => "angular_frequency:0.5:30:40",
        None if base.system.wall.is_some() => "wall_stiffness:50:500:20",
        None => {
            return Err(Error::input(
                "--y",
                "this scenario has no joint signal and no wall to vary: give --y NAME:MIN:MAX:N (parameters: muav sweep --list)",
            ));
        }
    };
    Ok((x, y))
}

/// Runs `muav sweep`.
pub fn run(a: SweepArgs) -> Result<()> {
    if a.list {
        for (n, d) in muav::analysis::sweep::PARAMETERS {
            println!("{n:<16} {d}");
        }
        return Ok(());
    }
    if let Some(SweepCommand::Merge { files, out }) = &a.merge {
        return merge(files, out, &a.outputs.outputs());
    }
    let shard = match &a.shard {
        Some(s) => Shard::parse(s, "--shard")?,
        None => Shard::WHOLE,
    };
    let limit = OutputLimit::parse(&a.max_output, "--max-output")?;
    let sweep = sweep_of(&a)?;
    let estimate = sweep.output_estimate(shard);
    let (x, y) = axes(&sweep.base, a.x.as_deref(), a.y.as_deref())?;
    limit.check(&estimate, &format!("--x {x} × --y {y}"))?;
    let dir = out_dir(&a.out)?;
    let pb = bar(
        sweep.shard_cells(shard.index, shard.count).len() as u64,
        "sweep",
    );
    let run = sweep.run_to_dir(shard, &dir, a.resume, &|done, _| {
        pb.set_position(done as u64)
    });
    pb.finish_and_clear();
    let run = run?;
    let cells = &run.cells;
    let failed: Vec<_> = cells.iter().filter(|c| c.failure.is_some()).collect();
    for c in failed.iter().take(5) {
        eprintln!(
            "cell ({}, {}) {} = {}, {} = {} failed: {}",
            c.i,
            c.j,
            sweep.x.name,
            c.x,
            sweep.y.name,
            c.y,
            c.failure.as_deref().unwrap_or("")
        );
    }
    let lost = cells.iter().filter(|c| c.lost_control.is_some()).count();
    let reused = if run.reused > 0 {
        format!(", {} reused", run.reused)
    } else {
        String::new()
    };
    let reasons = if failed.is_empty() {
        String::new()
    } else {
        format!("; reasons in {}", run.metadata.display())
    };
    println!(
        "{} cells ({lost} lost control, {} failed without exponents{reused}{reasons}) → {}",
        cells.len(),
        failed.len(),
        run.csv.display()
    );
    if shard.count == 1 {
        for p in write_map(
            &dir,
            MapGrid {
                run: run_label(&sweep.base.name, sweep.options.t_end),
                ..MapGrid::from_cells(&sweep.x, &sweep.y, cells)
            },
            &a.outputs.outputs(),
        )? {
            println!("  → {}", p.display());
        }
    }
    Ok(())
}

/// Runs `muav sweep merge`.
fn merge(files: &[PathBuf], out: &Option<PathBuf>, outputs: &Outputs) -> Result<()> {
    let dir = out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("sweep"));
    let merged = merge_to_dir(files, &dir, outputs)?;
    println!(
        "merged {} cells ({} × {}) → {}",
        merged.map.rows.len(),
        merged.map.nx,
        merged.map.ny,
        merged.csv.display(),
    );
    for p in merged.files {
        println!("  → {}", p.display());
    }
    Ok(())
}
