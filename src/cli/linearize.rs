//! `muav linearize`: the exact Jacobian and its eigenvalues.

use super::source::Source;
use clap::Args;
use muav::analysis::Target;
use muav::error::{Error, Result};
use std::path::PathBuf;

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
pub fn run(a: LinearizeArgs) -> Result<()> {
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
