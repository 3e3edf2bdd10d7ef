//! The shell examples of the documentation, run as written: every `sh` and `console` block of
//! README.md, docs/*.md and examples/README.md, in a fresh directory per page with the
//! program on PATH. A block preceded by `<!-- not run: REASON -->` is skipped; any other one
//! must run. A `sh` block passes when it exits with 0; in a `console` block each `$ COMMAND`
//! (continued by a trailing `\`) is followed by the output it must print (stdout and stderr
//! together; `...` alone on a line stands for any lines, `[..]` for any text within one), and
//! exits with 0, or with N where the command ends in the comment `# exit code N`.
//!
//! After a page's blocks ran, each number of its prose followed by a marker
//! `<!-- check: FILE KEY … -->` is compared with the value KEY of the file FILE that the
//! blocks wrote, to the precision the number is written with (see [`Check`]): a number that
//! the program no longer gives fails the page's test.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// What a block of the documentation may take to run.
const BLOCK_LIMIT: Duration = Duration::from_secs(60);

/// A fenced block of a Markdown page.
#[derive(Debug)]
struct Block {
    /// 1-based line of the opening fence.
    line: usize,
    /// The info string's first word (`sh`, `console`, `python`, ...).
    lang: String,
    body: String,
    /// The reason given in a `<!-- not run: REASON -->` comment just before the block.
    not_run: Option<String>,
}

/// The fenced blocks of `text`.
fn blocks(text: &str) -> Vec<Block> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let Some(info) = lines[i].trim_start().strip_prefix("```") else {
            i += 1;
            continue;
        };
        let lang = info.split_whitespace().next().unwrap_or("").to_string();
        let not_run = lines[..i]
            .iter()
            .rev()
            .find(|l| !l.trim().is_empty())
            .and_then(|l| l.trim().strip_prefix("<!-- not run:"))
            .and_then(|l| l.strip_suffix("-->"))
            .map(|r| r.trim().to_string());
        let start = i;
        let mut body = String::new();
        i += 1;
        while i < lines.len() && !lines[i].trim_start().starts_with("```") {
            body.push_str(lines[i]);
            body.push('\n');
            i += 1;
        }
        out.push(Block {
            line: start + 1,
            lang,
            body,
            not_run,
        });
        i += 1;
    }
    out
}

/// One command of a `console` block with the output and exit code it must give.
#[derive(Debug)]
struct Step {
    command: String,
    expected: Vec<String>,
    code: i32,
}

/// The commands of a `console` block.
fn steps(body: &str) -> Vec<Step> {
    let mut out: Vec<Step> = Vec::new();
    let mut continued = false;
    for line in body.lines() {
        if continued {
            let s = out.last_mut().unwrap();
            s.command.push('\n');
            s.command.push_str(line);
            continued = line.ends_with('\\');
        } else if let Some(c) = line.strip_prefix("$ ") {
            out.push(Step {
                command: c.to_string(),
                expected: Vec::new(),
                code: 0,
            });
            continued = c.ends_with('\\');
        } else if let Some(s) = out.last_mut() {
            s.expected.push(line.to_string());
        }
    }
    for s in &mut out {
        if let Some((_, n)) = s.command.rsplit_once("# exit code ") {
            s.code = n.trim().parse().expect("a number after '# exit code'");
        }
    }
    out
}

/// Whether `line` matches the expected `pattern`, in which `[..]` stands for any text.
fn line_matches(pattern: &str, line: &str) -> bool {
    let parts: Vec<&str> = pattern.split("[..]").collect();
    if parts.len() == 1 {
        return pattern == line;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !line.starts_with(first) || line.len() < first.len() + last.len() || !line.ends_with(last) {
        return false;
    }
    let mut rest = &line[first.len()..line.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(k) => rest = &rest[k + p.len()..],
            None => return false,
        }
    }
    true
}

/// Whether the output lines match the expected ones, in which `...` stands for any lines.
fn output_matches(expected: &[String], actual: &[&str]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((e, rest)) if e == "..." => {
            (0..=actual.len()).any(|k| output_matches(rest, &actual[k..]))
        }
        Some((e, rest)) => {
            !actual.is_empty() && line_matches(e, actual[0]) && output_matches(rest, &actual[1..])
        }
    }
}

/// Runs `script` with bash in `dir`, the program on PATH: exit code and output (stdout and
/// stderr together).
fn run_shell(dir: &Path, script: &str) -> (i32, String) {
    let bin = Path::new(env!("CARGO_BIN_EXE_muav")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let o = Command::new("bash")
        .args(["-o", "pipefail", "-c", &format!("exec 2>&1\n{script}")])
        .current_dir(dir)
        .env("PATH", path)
        .env("CI", "true")
        .output()
        .expect("bash runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

/// A fresh working directory for the page `name`, with the repository's `examples/` in it.
fn workdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "muav-docs-{}-{}",
        std::process::id(),
        name.replace('/', "-")
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    std::os::unix::fs::symlink(examples, d.join("examples")).unwrap();
    d
}

/// Runs the shell blocks of the page `text` (named `name` in messages) in `dir`: one message
/// per failure.
fn run_page(name: &str, text: &str, dir: &Path) -> Vec<String> {
    let mut failures = Vec::new();
    for b in blocks(text) {
        if !matches!(b.lang.as_str(), "sh" | "console") {
            continue;
        }
        if let Some(reason) = &b.not_run {
            assert!(
                !reason.is_empty(),
                "{name}:{}: 'not run' needs a reason",
                b.line
            );
            continue;
        }
        let started = Instant::now();
        if b.lang == "sh" {
            let script = format!("set -eu\n{}", b.body);
            let (code, out) = run_shell(dir, &script);
            if code != 0 {
                failures.push(format!("{name}:{}: exit code {code}\n{out}", b.line));
            }
        } else {
            for s in steps(&b.body) {
                let (code, out) = run_shell(dir, &s.command);
                let lines: Vec<&str> = out.lines().collect();
                if code != s.code || !output_matches(&s.expected, &lines) {
                    failures.push(format!(
                        "{name}:{}: `{}` exited with {code} (expected {}) and printed\n{out}\
                         expected\n{}",
                        b.line,
                        s.command,
                        s.code,
                        s.expected.join("\n")
                    ));
                }
            }
        }
        let took = started.elapsed();
        // Unoptimised test builds run the simulations several times slower.
        if !cfg!(debug_assertions) && took > BLOCK_LIMIT {
            failures.push(format!(
                "{name}:{}: took {took:.0?}, over {BLOCK_LIMIT:?}: shorten it or mark it \
                 'not run' with the reason",
                b.line
            ));
        }
    }
    failures.extend(check_marked_numbers(name, text, dir));
    failures
}

/// A number of a page's prose with the marker `<!-- check: FILE KEY [×FACTOR] [±TOL] [≤] -->`
/// after it: the value KEY of FILE (written by the page's blocks, in its working directory),
/// times FACTOR, must equal the number to the precision it is written with (half a unit of
/// its last digit), or within TOL (`±0.05`, or `±5%` of the number) where given, or with
/// `≤` not exceed it.
#[derive(Debug, PartialEq)]
struct Check {
    /// 1-based line of the marker.
    line: usize,
    /// The number as written, its value and half a unit of its last digit.
    written: String,
    stated: f64,
    half_unit: f64,
    file: String,
    key: String,
    factor: f64,
    /// An explicit tolerance: absolute, or relative to the number when it ends in `%`.
    tolerance: Option<(f64, bool)>,
    /// `≤`: the number is a bound ("within 1e-7 m") that the value must not exceed.
    at_most: bool,
}

/// The last number written in `text` (`−0.261`, `9 407`, `1,600`, `3.49e-3`): its text,
/// value and half a unit of its last digit.
fn last_number(text: &str) -> Option<(String, f64, f64)> {
    let c: Vec<char> = text.chars().collect();
    let digit = |k: usize| c.get(k).is_some_and(|x| x.is_ascii_digit());
    let mut found = None;
    let mut i = 0;
    while i < c.len() {
        let sign = matches!(c[i], '-' | '−' | '+') && digit(i + 1);
        let starts = (digit(i) || sign)
            && (i == 0 || !(c[i - 1].is_alphanumeric() || c[i - 1] == '_' || c[i - 1] == '.'));
        if !starts {
            i += 1;
            continue;
        }
        let mut s: String = if sign {
            c[i].to_string()
        } else {
            String::new()
        };
        let mut k = i + usize::from(sign);
        let mut decimals = 0i32;
        while digit(k) {
            s.push(c[k]);
            k += 1;
            // Thousands separated by a space or a comma: exactly three digits follow.
            let group = matches!(c.get(k), Some(' ' | ',' | '\u{202f}'))
                && (1..=3).all(|d| digit(k + d))
                && !digit(k + 4);
            if group {
                k += 1;
            }
        }
        if c.get(k) == Some(&'.') && digit(k + 1) {
            s.push('.');
            k += 1;
            while digit(k) {
                s.push(c[k]);
                decimals += 1;
                k += 1;
            }
        }
        let mut exponent = 0i32;
        let e_sign = matches!(c.get(k + 1), Some('-' | '−' | '+'));
        if c.get(k) == Some(&'e') && digit(k + 1 + usize::from(e_sign)) {
            let negative = matches!(c[k + 1], '-' | '−');
            let mut e = String::from(if negative { "-" } else { "" });
            k += 1 + usize::from(e_sign);
            while digit(k) {
                e.push(c[k]);
                k += 1;
            }
            exponent = e.parse().unwrap();
        }
        let value: f64 = s.replace('−', "-").parse::<f64>().unwrap() * 10f64.powi(exponent);
        let written: String = c[i..k].iter().collect();
        found = Some((written, value, 0.5 * 10f64.powi(exponent - decimals)));
        i = k;
    }
    found
}

/// The checked numbers of a page (markers inside fenced blocks are not read).
fn checks(text: &str) -> Result<Vec<Check>, String> {
    const OPEN: &str = "<!-- check:";
    let mut out = Vec::new();
    let mut fenced = false;
    for (n, line) in text.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        if fenced {
            continue;
        }
        let mut from = 0;
        while let Some(k) = line[from..].find(OPEN).map(|k| k + from) {
            let at = |m: &str| format!("{}: {m}", n + 1);
            let end = line[k..].find("-->").ok_or_else(|| at("unclosed marker"))? + k;
            let (written, stated, half_unit) =
                last_number(&line[from..k]).ok_or_else(|| at("no number before the marker"))?;
            out.push(marker(
                &line[k + OPEN.len()..end],
                n + 1,
                written,
                stated,
                half_unit,
            )?);
            from = end + 3;
        }
    }
    Ok(out)
}

/// The fields of a marker's text `FILE KEY [×FACTOR] [±TOL] [≤]`.
fn marker(
    spec: &str,
    line: usize,
    written: String,
    stated: f64,
    half_unit: f64,
) -> Result<Check, String> {
    let words: Vec<&str> = spec.split_whitespace().collect();
    let [file, rest @ ..] = words.as_slice() else {
        return Err(format!("{line}: a marker names a file and a key"));
    };
    let (mut factor, mut tolerance, mut key, mut at_most) = (1.0, None, Vec::new(), false);
    for w in rest {
        let number = |s: &str| {
            s.parse::<f64>()
                .map_err(|_| format!("{line}: not a number in the marker: {w}"))
        };
        if *w == "≤" {
            at_most = true;
        } else if let Some(f) = w.strip_prefix('×') {
            factor = number(f)?;
        } else if let Some(t) = w.strip_prefix('±') {
            tolerance = Some(match t.strip_suffix('%') {
                Some(p) => (number(p)? / 100.0, true),
                None => (number(t)?, false),
            });
        } else {
            key.push(*w);
        }
    }
    if key.is_empty() {
        return Err(format!("{line}: the marker names no key in {file}"));
    }
    Ok(Check {
        line,
        written,
        stated,
        half_unit,
        file: file.to_string(),
        key: key.join(" "),
        factor,
        tolerance,
        at_most,
    })
}

/// The value `key` of the JSON file `v` (see also [`json_max_difference`]): a dotted path (`exponents.0`, `exponents.-1` for
/// the last, `exponent_of_state.theta`, `exponents.len` for a length), a number (`20`), or
/// `abs(A - B)` or `A / B` of two (`20 / steps_accepted`: the mean step over 20 s).
fn json_value(v: &serde_json::Value, key: &str) -> Result<f64, String> {
    if let Ok(x) = key.parse::<f64>() {
        return Ok(x);
    }
    if let Some((a, b)) = key
        .strip_prefix("abs(")
        .and_then(|k| k.strip_suffix(')'))
        .and_then(|k| k.split_once(" - "))
    {
        return Ok((json_value(v, a.trim())? - json_value(v, b.trim())?).abs());
    }
    if let Some((a, b)) = key.split_once(" / ") {
        return Ok(json_value(v, a.trim())? / json_value(v, b.trim())?);
    }
    let mut at = v;
    for part in key.split('.') {
        at = match (at, part.parse::<i64>()) {
            (serde_json::Value::Array(a), _) if part == "len" => return Ok(a.len() as f64),
            (serde_json::Value::Array(a), Ok(i)) => {
                let k = if i < 0 { a.len() as i64 + i } else { i };
                a.get(k as usize)
                    .ok_or(format!("no element {i} in {key}"))?
            }
            _ => at.get(part).ok_or(format!("no '{part}' in {key}"))?,
        };
    }
    at.as_f64().ok_or(format!("{key} is not a number: {at}"))
}

/// The largest difference `max |a_i − b_i|` between the arrays (or numbers) at the dotted path
/// `path` of the JSON file `v` and of the JSON file `other` in `dir`
/// (`maxdiff(exponents, other.json)`): how far two runs' spectra or summaries lie apart;
/// `exponents[..-1]` leaves the last entry out (every exponent but the fastest).
fn json_max_difference(
    v: &serde_json::Value,
    path: &str,
    dir: &Path,
    other: &str,
) -> Result<f64, String> {
    let (path, but_last) = match path.strip_suffix("[..-1]") {
        Some(p) => (p, true),
        None => (path, false),
    };
    let text = std::fs::read_to_string(dir.join(other)).map_err(|e| format!("{other}: {e}"))?;
    let w: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{other}: {e}"))?;
    let array = |v: &serde_json::Value| -> Result<Vec<f64>, String> {
        let mut at = v;
        for part in path.split('.') {
            at = match (at, part.parse::<usize>()) {
                (serde_json::Value::Array(a), Ok(i)) => a.get(i),
                _ => at.get(part),
            }
            .ok_or(format!("no '{part}' in {path}"))?;
        }
        let a = match at {
            serde_json::Value::Number(_) => std::slice::from_ref(at),
            _ => at.as_array().ok_or(format!("{path} is not an array"))?,
        };
        a.iter()
            .map(|x| x.as_f64().ok_or(format!("{path} holds a non-number: {x}")))
            .collect()
    };
    let (mut a, mut b) = (array(v)?, array(&w)?);
    if but_last {
        a.pop();
        b.pop();
    }
    if a.len() != b.len() {
        return Err(format!(
            "{path}: {} against {} entries in {other}",
            a.len(),
            b.len()
        ));
    }
    Ok(a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max))
}

/// The columns of a CSV file by name.
type Columns = std::collections::HashMap<String, Vec<f64>>;

/// The columns of the CSV file at `path` (an empty field is NaN).
fn read_csv(path: &Path) -> Columns {
    let mut r = csv::Reader::from_path(path).unwrap();
    let names: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for row in r.records() {
        for (c, v) in cols.iter_mut().zip(row.unwrap().iter()) {
            c.push(v.parse().unwrap_or(f64::NAN));
        }
    }
    names.into_iter().zip(cols).collect()
}

/// The value `key` of a CSV file's columns: `REDUCER(EXPR) [if COND [and COND…]]`.
/// REDUCER is `last`, `max`, `min`, `maxabs`, `median`, `mean`, `rms`, `settle` (the time
/// after which EXPR stays within 1 % of its last value) or `count` (of the rows where its
/// argument, a COND, holds); EXPR is a sum of columns and numbers (`x - x_ref`,
/// `tip_x_des + x_ref - x`), optionally in `abs(…)`; COND is `EXPR OP NUMBER` with OP one of
/// `>`, `<`, `>=`, `<=`, or `COLUMN empty`. Rows where EXPR is empty are left out.
fn csv_value(cols: &Columns, key: &str) -> Result<f64, String> {
    let (head, cond) = key.split_once(" if ").unwrap_or((key, ""));
    let (reducer, expr) = head
        .trim()
        .strip_suffix(')')
        .and_then(|h| h.split_once('('))
        .ok_or(format!("not REDUCER(EXPR): {key}"))?;
    let rows = cols.values().next().ok_or("an empty CSV")?.len();
    let mut keep = vec![true; rows];
    let mut conditions: Vec<&str> = cond
        .split(" and ")
        .filter(|c| !c.trim().is_empty())
        .collect();
    if reducer == "count" {
        conditions.push(expr);
    }
    for c in conditions {
        let holds = condition(cols, c)?;
        keep.iter_mut().zip(holds).for_each(|(k, h)| *k &= h);
    }
    if reducer == "count" {
        return Ok(keep.iter().filter(|k| **k).count() as f64);
    }
    let values = linear(cols, expr)?;
    let rows: Vec<usize> = (0..rows)
        .filter(|&r| keep[r] && !values[r].is_nan())
        .collect();
    let Some(&end) = rows.last() else {
        return Err(format!("no rows for {key}"));
    };
    if reducer == "settle" {
        let t = cols.get("t").ok_or("no column 't'")?;
        let tol = 0.01 * values[end].abs();
        let k = rows
            .iter()
            .rposition(|&r| (values[r] - values[end]).abs() > tol);
        return Ok(t[rows[k.map_or(0, |k| (k + 1).min(rows.len() - 1))]]);
    }
    let mut v: Vec<f64> = rows.iter().map(|&r| values[r]).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Ok(match reducer {
        "last" => values[end],
        "max" => v[n - 1],
        "min" => v[0],
        "maxabs" => v[0].abs().max(v[n - 1].abs()),
        "median" => 0.5 * (v[(n - 1) / 2] + v[n / 2]),
        "mean" => v.iter().sum::<f64>() / n as f64,
        "rms" => (v.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt(),
        _ => return Err(format!("unknown reducer '{reducer}' in {key}")),
    })
}

/// The rows' values of `expr`: columns and numbers joined by ` + ` and ` - `, optionally in
/// `abs(…)`.
fn linear(cols: &Columns, expr: &str) -> Result<Vec<f64>, String> {
    let expr = expr.trim();
    if let Some(inner) = expr.strip_prefix("abs(").and_then(|e| e.strip_suffix(')')) {
        return Ok(linear(cols, inner)?.into_iter().map(f64::abs).collect());
    }
    let rows = cols.values().next().map_or(0, Vec::len);
    let mut sum = vec![0.0; rows];
    let mut sign = 1.0;
    for (k, token) in expr.split_whitespace().enumerate() {
        match (k % 2, token) {
            (1, "+") => sign = 1.0,
            (1, "-") => sign = -1.0,
            (1, _) => return Err(format!("not + or - in '{expr}': {token}")),
            _ => match token.parse::<f64>() {
                Ok(x) => sum.iter_mut().for_each(|s| *s += sign * x),
                Err(_) => {
                    let col = cols.get(token).ok_or(format!("no column '{token}'"))?;
                    sum.iter_mut().zip(col).for_each(|(s, c)| *s += sign * c);
                }
            },
        }
    }
    Ok(sum)
}

/// Which rows satisfy `EXPR OP NUMBER` or `COLUMN empty`.
fn condition(cols: &Columns, c: &str) -> Result<Vec<bool>, String> {
    if let Some(name) = c.trim().strip_suffix(" empty") {
        let col = cols
            .get(name.trim())
            .ok_or(format!("no column '{}'", name.trim()))?;
        return Ok(col.iter().map(|x| x.is_nan()).collect());
    }
    /// A comparison of a row's value with the bound.
    type Compare = fn(f64, f64) -> bool;
    let ops: [(&str, Compare); 4] = [
        (">=", |a, b| a >= b),
        ("<=", |a, b| a <= b),
        (">", |a, b| a > b),
        ("<", |a, b| a < b),
    ];
    let (op, (lhs, bound)) = ops
        .iter()
        .find_map(|(s, f)| c.split_once(s).map(|p| (f, p)))
        .ok_or(format!("not EXPR OP NUMBER: {c}"))?;
    let bound: f64 = bound
        .trim()
        .parse()
        .map_err(|_| format!("not a number: {c}"))?;
    Ok(linear(cols, lhs)?.iter().map(|x| op(*x, bound)).collect())
}

/// The value a marker names, from the files in `dir`.
fn checked_value(dir: &Path, c: &Check) -> Result<f64, String> {
    let path = dir.join(&c.file);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", c.file))?;
    let v = if c.file.ends_with(".json") {
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", c.file))?;
        match c
            .key
            .strip_prefix("maxdiff(")
            .and_then(|k| k.strip_suffix(')'))
            .and_then(|k| k.split_once(", "))
        {
            Some((path, other)) => json_max_difference(&v, path.trim(), dir, other.trim())?,
            None => json_value(&v, &c.key)?,
        }
    } else if c.file.ends_with(".csv") {
        csv_value(&read_csv(&path), &c.key)?
    } else {
        return Err(format!("{}: a checked file is JSON or CSV", c.file));
    };
    Ok(v * c.factor)
}

/// Checks the marked numbers of the page `text` against the files its blocks wrote in `dir`:
/// one message per number that the program does not give.
fn check_marked_numbers(name: &str, text: &str, dir: &Path) -> Vec<String> {
    let checks = match checks(text) {
        Ok(c) => c,
        Err(e) => return vec![format!("{name}:{e}")],
    };
    let mut failures = Vec::new();
    for c in checks {
        let tol = match c.tolerance {
            Some((t, true)) => t * c.stated.abs(),
            Some((t, false)) => t,
            None => c.half_unit,
        };
        match checked_value(dir, &c) {
            Ok(v) if c.at_most && v <= c.stated => {}
            Ok(v) if !c.at_most && (v - c.stated).abs() <= tol * (1.0 + 1e-9) => {}
            Ok(v) => failures.push(format!(
                "{name}:{}: says {} (±{tol:.1e}), {} {} gives {v}",
                c.line, c.written, c.file, c.key
            )),
            Err(e) => failures.push(format!("{name}:{}: {e}", c.line)),
        }
    }
    failures
}

/// Runs the page at `path` (relative to the repository) and fails with every failure.
fn check_page(path: &str) {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(path)).unwrap();
    let dir = workdir(path);
    let failures = run_page(path, &text, &dir);
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every page with shell blocks or checked numbers has a test below, and every shell block
/// of the other pages is marked 'not run'.
#[test]
fn every_page_with_shell_blocks_is_tested() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![
        PathBuf::from("README.md"),
        PathBuf::from("examples/README.md"),
    ];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") {
            pages.push(p.strip_prefix(root).unwrap().to_path_buf());
        }
    }
    for p in pages {
        let text = std::fs::read_to_string(root.join(&p)).unwrap();
        let runs = blocks(&text)
            .iter()
            .any(|b| matches!(b.lang.as_str(), "sh" | "console") && b.not_run.is_none())
            || checks(&text).is_ok_and(|c| !c.is_empty());
        let name = p.display().to_string();
        assert!(
            !runs || TESTED.contains(&name.as_str()),
            "{name} has shell blocks or checked numbers: add it to TESTED and a test"
        );
    }
}

/// The pages whose shell blocks run, one test each.
const TESTED: [&str; 14] = [
    "README.md",
    "examples/README.md",
    "docs/controllers.md",
    "docs/lyapunov.md",
    "docs/reliability.md",
    "docs/performance.md",
    "docs/arm-control.md",
    "docs/figures.md",
    "docs/scenarios.md",
    "docs/paper-notes.md",
    "docs/optimal-control.md",
    "docs/model.md",
    "docs/glossary.md",
    "docs/python.md",
];

#[test]
fn readme() {
    check_page(TESTED[0]);
}

#[test]
fn examples_readme() {
    check_page(TESTED[1]);
}

#[test]
fn controllers() {
    check_page(TESTED[2]);
}

#[test]
fn lyapunov() {
    check_page(TESTED[3]);
}

#[test]
fn reliability() {
    check_page(TESTED[4]);
}

#[test]
fn performance() {
    check_page(TESTED[5]);
}

#[test]
fn arm_control() {
    check_page(TESTED[6]);
}

#[test]
fn figures() {
    check_page(TESTED[7]);
}

#[test]
fn scenarios() {
    check_page(TESTED[8]);
}

#[test]
fn paper_notes() {
    check_page(TESTED[9]);
}

#[test]
fn optimal_control() {
    check_page(TESTED[10]);
}

#[test]
fn model() {
    check_page(TESTED[11]);
}

#[test]
fn glossary() {
    check_page(TESTED[12]);
}

#[test]
fn python() {
    check_page(TESTED[13]);
}

/// The harness itself: a broken example fails, a correct one passes, a marked one is skipped.
#[test]
fn a_broken_example_fails() {
    let page = "\
# A page

```console
$ muav scenarios
trajectory-tracking[..]
...
$ muav simulate --scenario no-such-scenario   # exit code 2
error: [..]no-such-scenario[..]
```

<!-- not run: shows what the harness skips -->
```sh
exit 1
```

```console
$ muav scenarios
no-such-scenario   the output this page claims
```

```sh
muav simulate --t-end -1
```

```console
$ muav scenarios   # exit code 2
...
```
";
    let (lines, failures) = failing_lines("harness-self-test", page);
    assert_eq!(lines, [16, 21, 25], "{}", failures.join("\n\n"));
}

/// Runs `page` as `page.md` in a fresh work folder `name`: the line numbers of its failures,
/// and the failures' texts.
fn failing_lines(name: &str, page: &str) -> (Vec<usize>, Vec<String>) {
    let dir = workdir(name);
    let failures = run_page("page.md", page, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    let lines = failures
        .iter()
        .map(|f| f.split(':').nth(1).unwrap().parse().unwrap())
        .collect();
    (lines, failures)
}

/// The number checks: a number the program gives passes at the precision it is written
/// with, a drifted one fails, and so does a marker naming a key the file lacks.
#[test]
fn a_drifted_number_fails() {
    let page = "\
# A page

```console
$ muav simulate --no-plots --no-report
...
```

The force settles at 0.8621 N <!-- check: out/trajectory-tracking/summary.json contact_force_final -->,
to three digits 0.862 N <!-- check: out/trajectory-tracking/summary.json contact_force_final -->,
in mN 862.1 <!-- check: out/trajectory-tracking/summary.json contact_force_final ×1e3 -->;
x moves 17.4 mm <!-- check: out/trajectory-tracking/timeseries.csv max(x - x_ref) ×1e3 --> at most.
Drifted: 0.8630 N <!-- check: out/trajectory-tracking/summary.json contact_force_final -->,
or within 1 %: 0.87 N <!-- check: out/trajectory-tracking/summary.json contact_force_final ±1% -->.
Drifted: 18.4 mm <!-- check: out/trajectory-tracking/timeseries.csv max(x - x_ref) ×1e3 -->.
A key the file lacks: 1 <!-- check: out/trajectory-tracking/summary.json no_such_key -->.
";
    let (lines, failures) = failing_lines("numbers-self-test", page);
    assert_eq!(lines, [12, 14, 15], "{}", failures.join("\n\n"));
}

/// Two runs' arrays compared across files: the largest difference of their entries.
#[test]
fn cross_file_differences() {
    let d = workdir("maxdiff-self-test");
    std::fs::write(
        d.join("a.json"),
        r#"{"e": [1.0, -2.0], "s": {"x": [0.5]}, "f": 2.0}"#,
    )
    .unwrap();
    std::fs::write(
        d.join("b.json"),
        r#"{"e": [1.25, -2.5], "s": {"x": [0.5, 1]}, "f": 1.75}"#,
    )
    .unwrap();
    let value = |spec: &str| checked_value(&d, &marker(spec, 1, "0".into(), 0.0, 0.5).unwrap());
    assert_eq!(value("a.json maxdiff(e, b.json)"), Ok(0.5));
    assert_eq!(value("a.json maxdiff(f, b.json)"), Ok(0.25), "numbers too");
    assert_eq!(value("a.json 3 / f"), Ok(1.5), "a number over a key");
    assert_eq!(
        value("a.json maxdiff(e[..-1], b.json)"),
        Ok(0.25),
        "but the last"
    );
    assert!(
        value("a.json maxdiff(s.x, b.json)").is_err(),
        "lengths differ"
    );
    assert!(value("a.json maxdiff(e, c.json)").is_err(), "no such file");
    let _ = std::fs::remove_dir_all(&d);
}

/// Numbers as the pages write them: signs, thousands, exponents and their last digit.
#[test]
fn written_numbers() {
    let n = last_number;
    assert_eq!(n("λ1 = −0.261 /s"), Some(("−0.261".into(), -0.261, 0.0005)));
    assert_eq!(n("9 407 evaluations"), Some(("9 407".into(), 9407.0, 0.5)));
    assert_eq!(n("Of the 1,600 cells"), Some(("1,600".into(), 1600.0, 0.5)));
    assert_eq!(n("(1, 2 and 3)"), Some(("3".into(), 3.0, 0.5)));
    assert_eq!(n("λ1 = +0.035"), Some(("+0.035".into(), 0.035, 0.0005)));
    let (w, v, h) = n("error 3.49e-3 m").unwrap();
    assert_eq!(w, "3.49e-3");
    assert!((v - 3.49e-3).abs() < 1e-15 && (h - 5e-6).abs() < 1e-18);
    assert_eq!(n("the x_2 axis, DOP853"), None);
}

#[test]
fn output_patterns() {
    let e = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert!(output_matches(
        &e(&["a", "...", "d"]),
        &["a", "b", "c", "d"]
    ));
    assert!(output_matches(&e(&["a", "...", "d"]), &["a", "d"]));
    assert!(!output_matches(&e(&["a", "...", "d"]), &["a", "b"]));
    assert!(output_matches(&e(&["x = [..] m"]), &["x = 0.1 m"]));
    assert!(!output_matches(&e(&["x = [..] m"]), &["x = 0.1 s"]));
    assert!(output_matches(&e(&["[..]"]), &[""]));
    assert!(!output_matches(&e(&["a"]), &["a", "b"]));
}

/// The help text of `muav ARGS… --help`.
fn help(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_muav"))
        .args(args)
        .arg("--help")
        .output()
        .unwrap();
    assert!(o.status.success(), "muav {args:?} --help");
    String::from_utf8(o.stdout).unwrap()
}

/// The subcommands a help text lists under "Commands:" (without `help`).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| *l != "Commands:")
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(String::from)
        .collect()
}

/// docs/cli.md: the help of every command, as the program prints it.
fn cli_reference() -> String {
    let mut md = String::from(
        "# Command line\n\n\
         <!-- Generated from the program's help texts by the test `cli_reference_is_current` (tests/docs.rs);\n\
         regenerate with `UPDATE_DOCS=1 cargo test --test docs cli_reference`. -->\n\n\
         Every command and flag, as `muav COMMAND --help` prints them. Bad input (a file, flag or\n\
         value) is one line naming the field and the problem, exit code 2; a diverging simulation\n\
         stops with the time and the state, exit code 1, and keeps what it wrote\n\
         ([reliability.md](reliability.md)). File formats are in [file-formats.md](file-formats.md),\n\
         the figures in [figures.md](figures.md).\n",
    );
    let mut queue = vec![Vec::<String>::new()];
    while let Some(cmd) = queue.pop() {
        let args: Vec<&str> = cmd.iter().map(String::as_str).collect();
        let text = help(&args);
        let title = if cmd.is_empty() {
            "muav".to_string()
        } else {
            format!("muav {}", cmd.join(" "))
        };
        md.push_str(&format!("\n## `{title}`\n\n```text\n{}```\n", text));
        for sub in subcommands(&text).into_iter().rev() {
            let mut c = cmd.clone();
            c.push(sub);
            queue.push(c);
        }
    }
    md
}

/// docs/cli.md is the program's help; `UPDATE_DOCS=1` rewrites it.
#[test]
fn cli_reference_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md");
    let md = cli_reference();
    if std::env::var_os("UPDATE_DOCS").is_some() {
        std::fs::write(&path, &md).unwrap();
    }
    let on_disk = std::fs::read_to_string(&path).unwrap();
    assert!(
        on_disk == md,
        "docs/cli.md is stale: regenerate it with \
         `UPDATE_DOCS=1 cargo test --test docs cli_reference`"
    );
}

/// No help text names a Rust path (`muav::…`, `Type::method`) that a user cannot look up.
#[test]
fn help_names_no_rust_path() {
    let md = cli_reference();
    for (i, l) in md.lines().enumerate() {
        assert!(
            !l.contains("::") && !l.contains("src/"),
            "docs/cli.md:{}: a Rust path in a help text: {l}",
            i + 1
        );
    }
}

/// The pages name documentation sections, not Rust paths (`muav::…`, `Type::method`): only
/// docs/library.md, the page about the library, may.
#[test]
fn docs_name_no_rust_path() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md"), root.join("examples/README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") && !p.ends_with("library.md") {
            pages.push(p);
        }
    }
    for p in pages {
        for (i, l) in std::fs::read_to_string(&p).unwrap().lines().enumerate() {
            assert!(
                !l.contains("::"),
                "{}:{}: a Rust path: {l}",
                p.display(),
                i + 1
            );
        }
    }
}

/// Every figure `muav bench` prints (the `"…_ns"` and `"…_ms"` names of its source) is
/// described in docs/performance.md, which says how to measure it.
#[test]
fn every_bench_figure_is_described() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let source = std::fs::read_to_string(root.join("src/cli/bench/figures.rs")).unwrap();
    let page = std::fs::read_to_string(root.join("docs/performance.md")).unwrap();
    let names: Vec<&str> = source
        .split('"')
        .skip(1)
        .step_by(2)
        .filter(|s| {
            (s.ends_with("_ns") || s.ends_with("_ms"))
                && s.chars()
                    .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        })
        .collect();
    assert!(names.len() >= 10, "bench figures found: {names:?}");
    let missing: Vec<&&str> = names
        .iter()
        .filter(|n| !page.contains(&format!("`{n}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/performance.md does not describe {missing:?}"
    );
}

/// README.md is a user's first page: at most 150 lines, the rest in docs/.
#[test]
fn readme_stays_short() {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let n = text.lines().count();
    assert!(n <= 150, "README.md has {n} lines; move detail to docs/");
}

/// The terms of docs/glossary.md: on every other page, the first use of each (outside code)
/// links its definition.
#[test]
fn first_use_of_a_term_links_the_glossary() {
    const TERMS: [&str; 11] = [
        "RNEA",
        "CRBA",
        "ABA",
        "CLIK",
        "abi3",
        "Benettin",
        "Ginelli",
        "Kaplan–Yorke",
        "FSAL",
        "DOP853",
        "DOPRI5",
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md"), root.join("examples/README.md")];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "md") && !p.ends_with("glossary.md") {
            pages.push(p);
        }
    }
    let mut unlinked = Vec::new();
    for p in pages {
        let text = std::fs::read_to_string(&p).unwrap();
        let mut fenced = false;
        let mut seen = std::collections::HashSet::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                continue;
            }
            if fenced {
                continue;
            }
            for t in TERMS {
                if seen.contains(t) {
                    continue;
                }
                let first = line.match_indices(t).find(|&(k, _)| {
                    let before = &line[..k];
                    let after = line[k + t.len()..].chars().next();
                    before.matches('`').count() % 2 == 0
                        && !before.ends_with(|c: char| c.is_alphanumeric())
                        && !after.is_some_and(|c| c.is_alphanumeric() && c != 's')
                });
                if let Some((k, _)) = first {
                    seen.insert(t);
                    if !line[..k].ends_with('[') {
                        unlinked.push(format!("{}:{}: {t}", p.display(), i + 1));
                    }
                }
            }
        }
    }
    assert!(
        unlinked.is_empty(),
        "link the first use to docs/glossary.md:\n{}",
        unlinked.join("\n")
    );
}
