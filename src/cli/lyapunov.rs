//! `muav lyapunov` and `muav linearize`.

use super::progress::fraction_bar;
use super::simulate::short;
use clap::Args;
use muav::analysis::{OptionOverrides, Target, write_spectrum};
use muav::error::{Error, Result};
use muav::lyapunov::{EquationSystem, LyapunovOptions, TangentScheme};
use muav::output::{OutputEstimate, OutputLimit};
use std::path::PathBuf;

/// Where the system comes from (shared by `lyapunov` and `linearize`).
#[derive(Args, Debug, Default, Clone)]
pub struct Source {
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
    fn target(&self) -> Result<Target> {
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

/// Flags of `muav lyapunov`.
#[derive(Args, Debug)]
pub struct LyapunovArgs {
    #[command(flatten)]
    source: Source,
    /// End time of the integration (s).
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Re-orthonormalisation interval Δt (s).
    #[arg(long, allow_negative_numbers = true)]
    dt_qr: Option<f64>,
    /// Transient discarded before averaging (s).
    #[arg(long, allow_negative_numbers = true)]
    transient: Option<f64>,
    /// Number of exponents (default all).
    #[arg(long)]
    k: Option<usize>,
    /// Relative tolerance.
    #[arg(long, allow_negative_numbers = true)]
    rtol: Option<f64>,
    /// Absolute tolerance.
    #[arg(long, allow_negative_numbers = true)]
    atol: Option<f64>,
    /// Relative and absolute tolerance of the tangent vectors (default 1e-2 for the vehicle's
    /// Magnus scheme, 5e-3 for Lorenz and Rössler; with a `--scheme` other than the default,
    /// the state's tolerances: docs/lyapunov.md, "The engine in one paragraph").
    #[arg(long, allow_negative_numbers = true)]
    tangent_rtol: Option<f64>,
    /// How the tangent vectors are integrated: `augmented` (with the state, J at every
    /// stage), `magnus` (4th-order Magnus steps; the vehicle's default) or `jacobian-free`
    /// (steps of their own on directional derivatives; the sweep's default).
    #[arg(long, value_enum)]
    scheme: Option<SchemeArg>,
    /// Jacobian by central finite differences instead of automatic differentiation.
    #[arg(long)]
    fd: bool,
    /// Attribute by Gram–Schmidt vectors instead of covariant Lyapunov vectors.
    #[arg(long)]
    no_clv: bool,
    /// Most points in the convergence history of spectrum.json and its figure (default
    /// 10 000, 2 000 for Lorenz and Rössler; the QR points are decimated evenly to fit).
    #[arg(long)]
    history: Option<usize>,
    /// Output directory; default ./out/lyapunov-<name>/.
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    outputs: super::outputs::OutputArgs,
    /// Integrate on after the vehicle loses control (tilt beyond 1.45 rad or 100 m from
    /// its position reference) instead of ending the run and its averages there.
    #[arg(long)]
    through_lost_control: bool,
    /// Most the run may write (`500M`, `2G`, `none`; one row per 100 bytes of it): a run
    /// whose convergence history would be larger is refused before it starts.
    #[arg(long, default_value = "1G")]
    max_output: String,
}

/// `--scheme` values.
#[derive(clap::ValueEnum, Debug, Clone, Copy)]
pub(super) enum SchemeArg {
    /// State and tangent vectors as one system, Jacobian products at every stage.
    Augmented,
    /// State alone; tangent vectors by fourth-order Magnus steps (exact for constant J).
    Magnus,
    /// State alone; tangent vectors by Bogacki–Shampine steps on directional derivatives.
    JacobianFree,
}

impl SchemeArg {
    /// The library's scheme.
    pub(super) fn scheme(self) -> TangentScheme {
        match self {
            SchemeArg::Augmented => TangentScheme::Augmented,
            SchemeArg::Magnus => TangentScheme::Magnus,
            SchemeArg::JacobianFree => TangentScheme::JacobianFree,
        }
    }
}

/// Applies the flags over the target's defaults.
fn options(a: &LyapunovArgs, target: &Target) -> Result<LyapunovOptions> {
    OptionOverrides {
        t_end: a.t_end,
        dt_qr: a.dt_qr,
        transient: a.transient,
        k: a.k,
        rtol: a.rtol,
        atol: a.atol,
        tangent_rtol: a.tangent_rtol,
        scheme: a.scheme.map(SchemeArg::scheme),
        finite_difference: a.fd,
        no_clv: a.no_clv,
        history: a.history,
        through_lost_control: a.through_lost_control,
    }
    .apply(target, &|field| format!("--{}", field.replace('_', "-")))
}

/// The settings behind the size of the convergence history, as the refusal names them.
fn history_causes(a: &LyapunovArgs, o: &LyapunovOptions) -> String {
    let history = match a.history {
        Some(h) => format!("--history {h}"),
        None => format!("the default history of {}", o.history_max),
    };
    format!(
        "{history} over {} QR intervals (t_end {} s, dt_qr {} s)",
        short(((o.t_end - o.t0) / o.dt_qr).ceil()),
        short(o.t_end),
        short(o.dt_qr)
    )
}

/// Runs `muav lyapunov`.
pub fn run(a: LyapunovArgs) -> Result<()> {
    let target = a.source.target()?;
    let o = options(&a, &target)?;
    let limit = OutputLimit::parse(&a.max_output, "--max-output")?;
    let k = o.k.unwrap_or(target.dim()?);
    let history = OutputEstimate::json(
        "the convergence history in spectrum.json",
        o.history_points(),
        k + 1,
    );
    limit.check(&history, &history_causes(&a, &o))?;
    let name = target.name();
    let pb = fraction_bar(&format!("lyapunov {name}"));
    let s = target.spectrum(&o, &mut |f| {
        pb.set_fraction(f);
        Ok(())
    });
    pb.finish_and_clear();
    let s = s?;
    let dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from("out").join(format!(
            "lyapunov-{}",
            name.split(' ').next().unwrap_or("run")
        ))
    });
    std::fs::create_dir_all(&dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        source: e,
    })?;
    let files = write_spectrum(&dir, &name, &s, &o, &a.outputs.outputs())?;
    println!(
        "{name}: {} exponents over {} s ({} steps, {} evaluations, {} separate Jacobians)",
        s.exponents.len(),
        s.averaging_time,
        s.steps_accepted,
        s.rhs_evals,
        s.jacobian_evals
    );
    for (i, (l, at)) in s.exponents.iter().zip(&s.attribution).enumerate() {
        let top: Vec<String> = at
            .weights
            .iter()
            .take(3)
            .map(|w| format!("{} {:.2}", w.state, w.weight))
            .collect();
        println!("  λ{:<2} = {l:>12.6}   {}", i + 1, top.join(", "));
    }
    let trace = s.trace_average.map_or_else(
        || "not computed (k < n, or no Jacobian formed)".to_string(),
        |t| format!("{t:.6}"),
    );
    println!(
        "  sum {:.6}, time-averaged trace {trace}, Kaplan–Yorke dimension {:.4}",
        s.sum, s.kaplan_yorke_dimension
    );
    println!("  wrote {} files to {}", files.len(), dir.display());
    match &s.lost_control {
        // A run that left the envelope is a diverged simulation (exit code 1), its
        // finite-time spectrum written.
        Some(l) => Err(Error::diverged(format!(
            "{name}: the vehicle lost control at t = {:.6} s ({}); the exponents above average up to then (--through-lost-control integrates on)",
            l.t, l.reason
        ))),
        None => Ok(()),
    }
}

/// Flags of `muav linearize`.
#[derive(Args, Debug)]
pub struct LinearizeArgs {
    #[command(flatten)]
    source: Source,
    /// Linearize at the end of the scenario's run (the settled state, e.g. the contact
    /// equilibrium) instead of the initial state.
    #[arg(long, conflicts_with = "state")]
    at_end: bool,
    /// Linearize at the closed-loop state in this JSON file: an array of numbers, or an
    /// object with "state" (and optionally "t"), one entry per state (see state_names).
    #[arg(long)]
    state: Option<PathBuf>,
}

/// Reads `--state FILE`: `(t, x)` with `x` of length `dim`.
fn read_state(path: &std::path::Path, dim: usize) -> Result<(f64, Vec<f64>)> {
    let field = "--state";
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::input(field, format!("{}: not JSON ({e})", path.display())))?;
    let (t, x) = match &v {
        serde_json::Value::Object(o) => (o.get("t").cloned(), o.get("state").cloned()),
        _ => (None, Some(v.clone())),
    };
    let x: Vec<f64> = x
        .and_then(|x| serde_json::from_value(x).ok())
        .ok_or_else(|| Error::input(field, "needs an array of numbers (or {\"state\": [...]})"))?;
    if x.len() != dim {
        return Err(Error::input(
            field,
            format!(
                "needs {dim} entries, one per closed-loop state (got {})",
                x.len()
            ),
        ));
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(Error::input(field, "entries must be finite"));
    }
    let t = match t {
        None => 0.0,
        Some(t) => t
            .as_f64()
            .filter(|t| t.is_finite())
            .ok_or_else(|| Error::input(field, "t must be a finite number"))?,
    };
    Ok((t, x))
}

/// Runs `muav linearize`: the exact Jacobian and its eigenvalues, JSON, at the initial state,
/// the end of the run (`--at-end`) or a given state (`--state`).
pub fn run_linearize(a: LinearizeArgs) -> Result<()> {
    let target = a.source.target()?;
    if (a.at_end || a.state.is_some()) && !matches!(target, Target::ClosedLoop(_)) {
        return Err(Error::input(
            if a.at_end { "--at-end" } else { "--state" },
            "needs a closed-loop scenario (--scenario or --config)",
        ));
    }
    let at = if a.at_end {
        Some(target.end_state()?)
    } else if let Some(p) = &a.state {
        Some(read_state(p, target.dim()?)?)
    } else {
        None
    };
    let lin = match &at {
        Some((t, x)) => target.linearize_at(*t, x)?,
        None => target.linearize()?,
    };
    let mut v = serde_json::to_value(&lin).map_err(|e| Error::input_line(e.to_string()))?;
    if let (Some((t, x)), serde_json::Value::Object(o)) = (at, &mut v) {
        o.insert("t".into(), t.into());
        o.insert("state".into(), x.into());
    }
    let s = serde_json::to_string(&v).map_err(|e| Error::input_line(e.to_string()))?;
    println!("{s}");
    Ok(())
}
