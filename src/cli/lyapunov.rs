//! `muav lyapunov`: the Lyapunov spectrum of a system.

use super::progress::fraction_bar;
use super::simulate::short;
use super::source::Source;
use clap::Args;
use muav::analysis::{OptionOverrides, Target, write_spectrum};
use muav::error::{Error, Result};
use muav::lyapunov::{LyapunovOptions, TangentScheme};
use muav::output::{OutputEstimate, OutputLimit};
use std::path::PathBuf;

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
