//! `muav simulate`.

use super::progress::fraction_bar;
use clap::Args;
use muav::error::{Error, Result};
use muav::output::OutputLimit;
use muav::scenario::{DirOptions, Scenario, builtin, output_estimate, run_to_dir_with};
use std::path::PathBuf;

/// Flags of `muav simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Built-in scenario (see `muav scenarios`); default trajectory-tracking.
    #[arg(long, conflicts_with = "config")]
    scenario: Option<String>,
    /// Scenario file (TOML; `muav config default --scenario NAME` prints one).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory; default ./out/<scenario>/.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Duration (s), overriding the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Relative tolerance of the integrator.
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance of the integrator.
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Output sampling rate (Hz), overriding the scenario's.
    #[arg(long, allow_negative_numbers = true)]
    rate: Option<f64>,
    #[command(flatten)]
    outputs: super::outputs::OutputArgs,
    /// Most the run may write (`500M`, `2G`, `none`; one row per 100 bytes of it): a run
    /// whose time series would be larger is refused before it starts.
    #[arg(long, default_value = "1G")]
    max_output: String,
}

/// Loads the scenario of `--scenario`/`--config` with the overrides applied.
pub fn load(scenario: &Option<String>, config: &Option<PathBuf>) -> Result<Scenario> {
    match (scenario, config) {
        (_, Some(path)) => super::config::load_scenario_file(path),
        (Some(name), None) => builtin(name),
        (None, None) => builtin("trajectory-tracking"),
    }
}

fn check(flag: &str, v: Option<f64>) -> Result<Option<f64>> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => Err(Error::input(
            flag,
            format!("must be a positive number (got {x})"),
        )),
        v => Ok(v),
    }
}

impl Default for SimulateArgs {
    fn default() -> Self {
        SimulateArgs {
            scenario: None,
            config: None,
            out: None,
            t_end: None,
            rtol: None,
            atol: None,
            rate: None,
            outputs: Default::default(),
            max_output: "1G".into(),
        }
    }
}

/// A `--rtol` flag: positive and no tighter than f64 can honour.
pub fn check_rtol(flag: &str, v: Option<f64>) -> Result<Option<f64>> {
    if let Some(problem) = v.and_then(muav::ode::rtol_problem) {
        return Err(Error::input(flag, problem));
    }
    Ok(v)
}

/// A number as a person would type it: `1e12` rather than `1000000000000`.
pub fn short(v: f64) -> String {
    if v != 0.0 && !(1e-3..1e6).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The settings behind a run's output size, as the refusal names them: the flag where one
/// was given, the scenario's value otherwise.
fn output_causes(a: &SimulateArgs, sc: &Scenario) -> String {
    let t = match a.t_end {
        Some(t) => format!("--t-end {}", short(t)),
        None => format!("the scenario's t_end = {} s", short(sc.t_end)),
    };
    let r = match a.rate {
        Some(r) => format!("--rate {}", short(r)),
        None => format!("the scenario's output rate of {} Hz", short(sc.output_rate)),
    };
    format!("{t} with {r}")
}

/// Runs `muav simulate`.
pub fn run(a: SimulateArgs) -> Result<()> {
    let mut sc = load(&a.scenario, &a.config)?;
    let limit = OutputLimit::parse(&a.max_output, "--max-output")?;
    if let Some(t) = check("--t-end", a.t_end)? {
        sc.t_end = t;
    }
    if let Some(r) = check_rtol("--rtol", check("--rtol", a.rtol)?)? {
        sc.solver.rtol = r;
    }
    if let Some(x) = check("--atol", a.atol)? {
        sc.solver.atol = x;
    }
    if let Some(x) = check("--rate", a.rate)? {
        sc.output_rate = x;
    }
    limit.check(&output_estimate(&sc)?, &output_causes(&a, &sc))?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&sc.name));
    if let Some(w) = sc.closed_loop(None)?.force_law_warning(sc.t_end) {
        eprintln!("{w}");
    }
    if let Some(w) = sc.initial_contact_warning()? {
        eprintln!("{w}");
    }
    let pre_run = sc.static_balance_warnings()?;
    for w in &pre_run {
        eprintln!("{w}");
    }
    let pb = fraction_bar(&format!("simulate {}", sc.name));
    let w = run_to_dir_with(
        &sc,
        &dir,
        &mut DirOptions {
            outputs: &a.outputs.outputs(),
            progress: &mut |f| pb.set_fraction(f),
        },
    );
    pb.finish_and_clear();
    let w = w?;
    let s = &w.summary;
    println!(
        "{}: {} s simulated in {:.3} s ({} steps, {} rejected, {} RHS evaluations)",
        s.scenario, s.t_end, s.wall_time_s, s.steps_accepted, s.steps_rejected, s.rhs_evals
    );
    if let Some(t) = s.contact_onset_s {
        println!(
            "  contact onset {t:.4} s, final contact force {:.4} N",
            s.contact_force_final
        );
    }
    println!(
        "  final pitch {:.5} rad, position error {:.2e} m (max {:.2e} m), max joint angle {:.4} rad",
        s.pitch_final, s.position_error_final, s.max_position_error, s.max_joint_angle
    );
    if let (Some(u), Some(c)) = (s.pitch_rms_uncompensated, s.pitch_rms_compensated) {
        println!(
            "  pitch RMS {u:.5} rad without compensation, {c:.5} rad with ({:.0}%)",
            100.0 * c / u
        );
    }
    for w in s.warnings.iter().filter(|w| !pre_run.contains(w)) {
        eprintln!("{w}");
    }
    if let Some(w) = s.collision_warning() {
        eprintln!("{w}");
    }
    if let Some(w) = s.limits_warning() {
        eprintln!("{w}");
    }
    if s.tip_target_reachable == Some(false) {
        eprintln!(
            "warning: the tip target lies out of the arm's reach (within its joint limits) at the end of the run: the arm saturates short of it and the contact force cannot reach its reference"
        );
    }
    println!("  wrote {} files to {}", w.files.len(), dir.display());
    Ok(())
}
