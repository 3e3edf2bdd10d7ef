//! The shell examples of the documentation, run as written: every `sh` and `console` block of
//! README.md, docs/*.md and examples/README.md, in a fresh directory per page with the
//! program on PATH. A block preceded by `<!-- not run: REASON -->` is skipped; any other one
//! must run. A `sh` block passes when it exits with 0; in a `console` block each `$ COMMAND`
//! (continued by a trailing `\`) is followed by the output it must print (stdout and stderr
//! together; `...` alone on a line stands for any lines, `[..]` for any text within one), and
//! exits with 0, or with N where the command ends in the comment `# exit code N`.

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

/// Every page with shell blocks has a test below, and every shell block of the other pages
/// is marked 'not run'.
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
            .any(|b| matches!(b.lang.as_str(), "sh" | "console") && b.not_run.is_none());
        let name = p.display().to_string();
        assert!(
            !runs || TESTED.contains(&name.as_str()),
            "{name} has shell blocks: add it to TESTED and a test"
        );
    }
}

/// The pages whose shell blocks run, one test each.
const TESTED: [&str; 5] = [
    "README.md",
    "examples/README.md",
    "docs/controllers.md",
    "docs/lyapunov.md",
    "docs/reliability.md",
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
    let dir = workdir("harness-self-test");
    let failures = run_page("page.md", page, &dir);
    let _ = std::fs::remove_dir_all(&dir);
    let lines: Vec<usize> = failures
        .iter()
        .map(|f| f.split(':').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(lines, [16, 21, 25], "{}", failures.join("\n\n"));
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

/// The columns of a CSV file by name.
fn read_csv(path: &Path) -> std::collections::HashMap<String, Vec<f64>> {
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

/// Runs `muav simulate` of the built-in `scenario` without figures into a fresh directory:
/// its columns and summary.
fn simulated(
    scenario: &str,
) -> (
    std::collections::HashMap<String, Vec<f64>>,
    serde_json::Value,
    PathBuf,
) {
    let dir = workdir(&format!("numbers-{scenario}"));
    let o = Command::new(env!("CARGO_BIN_EXE_muav"))
        .args([
            "simulate",
            "--scenario",
            scenario,
            "--no-plots",
            "--no-report",
            "--out",
        ])
        .arg(&dir)
        .env("CI", "true")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    (read_csv(&dir.join("timeseries.csv")), summary, dir)
}

/// Checks that the page's text holds each number as the runs give it, to the digits the
/// page states: `(template, value, decimals)`, `{}` standing for the value.
fn check_numbers(page: &str, numbers: &[(&str, f64, usize)]) {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(page))
        .unwrap()
        .replace('−', "-");
    let missing: Vec<String> = numbers
        .iter()
        .map(|(t, v, d)| t.replace("{}", &format!("{v:.d$}", d = *d)))
        .filter(|s| !text.contains(&s.replace('−', "-")))
        .collect();
    assert!(
        missing.is_empty(),
        "{page} does not say what the program gives; expected:\n{}",
        missing.join("\n")
    );
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

fn last(v: &[f64]) -> f64 {
    *v.last().unwrap()
}

/// The first time after which `v` stays within `tol` of its final value.
fn settling_time(t: &[f64], v: &[f64], tol: f64) -> f64 {
    let end = last(v);
    let k = v
        .iter()
        .rposition(|x| (x - end).abs() > tol)
        .map_or(0, |k| k + 1);
    t[k]
}

/// The numbers of docs/figures.md, from the runs they describe.
#[test]
fn figures_numbers_match_the_runs() {
    let (tt, tts, d1) = simulated("trajectory-tracking");
    let (ft, fts, d2) = simulated("force-tracking");
    let n = |s: &serde_json::Value, k: &str| s[k].as_f64().unwrap();
    let dev = |c: &std::collections::HashMap<String, Vec<f64>>, a: &str, sign: f64| {
        max_of(
            &c[a]
                .iter()
                .zip(&c[&format!("{a}_ref")])
                .map(|(x, r)| sign * (x - r))
                .collect::<Vec<_>>(),
        )
    };
    let abs_dev = |c: &std::collections::HashMap<String, Vec<f64>>, a: &str| {
        dev(c, a, 1.0).max(dev(c, a, -1.0))
    };
    let tip_err = |c: &std::collections::HashMap<String, Vec<f64>>| {
        (last(&c["tip_x"]) - last(&c["tip_x_des"])).abs()
    };
    let settle = |c: &std::collections::HashMap<String, Vec<f64>>, s: &serde_json::Value| {
        settling_time(
            &c["t"],
            &c["contact_force"],
            0.01 * n(s, "contact_force_final"),
        )
    };
    check_numbers(
        "docs/figures.md",
        &[
            ("x moves {} mm toward the wall", 1e3 * dev(&tt, "x", 1.0), 1),
            ("is pushed back {} mm at most", 1e3 * dev(&tt, "x", -1.0), 1),
            (
                "settles to {} mm of the reference",
                1e3 * (last(&tt["x"]) - 1.0).abs(),
                1,
            ),
            ("z within {} mm", 1e3 * abs_dev(&tt, "z"), 2),
            (
                "steady pitch {} rad (trajectory)",
                n(&tts, "pitch_final"),
                4,
            ),
            ("and {} rad (force)", n(&fts, "pitch_final"), 4),
            ("U1 {} N", last(&tt["U1"]), 3),
            ("settles at {} N", last(&tt["U3"]), 3),
            ("({} N) holding", last(&ft["U3"]), 3),
            ("contact at {} s", n(&tts, "contact_onset_s"), 4),
            ("({} s); x_d", n(&fts, "contact_onset_s"), 4),
            ("x_d settles at {} m", last(&tt["tip_x_des"]), 5),
            ("a peaks at {} rad", n(&tts, "max_joint_angle"), 3),
            ("({}), settles", n(&fts, "max_joint_angle"), 3),
            ("settles at {} rad", last(&tt["a"]), 3),
            ("rad ({}): above", last(&ft["a"]), 3),
            ("settles at {} N (law", n(&tts, "contact_force_final"), 4),
            ("(law: {})", n(&tts, "contact_force_expected"), 5),
            ("and {} N (law: 1)", n(&fts, "contact_force_final"), 5),
            ("within 1 % after {} s", settle(&tt, &tts), 2),
            ("({} s) |", settle(&ft, &fts), 2),
            ("T_a settles at {} N·m", last(&tt["joint_torque"]), 4),
            ("N·m ({}): holds", last(&ft["joint_torque"]), 4),
        ],
    );
    let (on, ons, d3) = simulated("coupling");
    let off = read_csv(&d3.join("timeseries_uncompensated.csv"));
    let peak = |c: &std::collections::HashMap<String, Vec<f64>>| {
        let after: Vec<f64> = c["t"]
            .iter()
            .zip(&c["theta"])
            .filter(|(t, _)| **t >= 2.0)
            .map(|(_, th)| th.abs())
            .collect();
        max_of(&after)
    };
    let (rms_off, rms_on) = (
        n(&ons, "pitch_rms_uncompensated"),
        n(&ons, "pitch_rms_compensated"),
    );
    check_numbers(
        "docs/figures.md",
        &[
            ("pitch RMS {} rad without", rms_off, 4),
            ("{} rad with compensation", rms_on, 4),
            ("({} %)", 100.0 * rms_on / rms_off, 0),
            ("after the first 2 s {} →", peak(&off), 4),
            ("→ {} rad |", peak(&on), 4),
        ],
    );
    let _ = std::fs::remove_dir_all(d3);
    // controllers.md: without the contact feed-forward the target leaves the arm's reach.
    let dir = workdir("numbers-plain");
    let (code, out) = run_shell(
        &dir,
        "muav config default --scenario trajectory-tracking \\
         | sed 's/^contact_feedforward = true/contact_feedforward = false/' > plain.toml
         muav simulate --config plain.toml --no-plots --no-report --out plain",
    );
    assert_eq!(code, 0, "{out}");
    let plain = read_csv(&dir.join("plain/timeseries.csv"));
    let out_of_reach = (0..plain["t"].len())
        .filter(|&k| {
            let reach = plain["tip_x_des"][k] + plain["x_ref"][k] - plain["x"][k];
            (reach / 0.2).abs() > 0.99
        })
        .count() as f64
        * 1e-3;
    check_numbers(
        "docs/controllers.md",
        &[
            ("leaves\nthe arm's reach for {} s", out_of_reach, 2),
            ("the joint peaks at {} rad", n(&tts, "max_joint_angle"), 2),
            ("settles within 1 % in about {} s", settle(&tt, &tts), 1),
        ],
    );
    let _ = std::fs::remove_dir_all(dir);
    assert!(abs_dev(&tt, "y") < 1e-7, "y stays at its reference");
    assert!(tip_err(&tt) < 2e-7, "the tip follows x_d");
    for d in [d1, d2] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Runs `muav ARGS… --no-plots --no-report --out DIR` and reads DIR/spectrum.json.
fn spectrum(name: &str, args: &[&str]) -> serde_json::Value {
    let dir = workdir(&format!("numbers-{name}"));
    let o = Command::new(env!("CARGO_BIN_EXE_muav"))
        .args(args)
        .args(["--no-plots", "--no-report", "--out"])
        .arg(&dir)
        .env("CI", "true")
        .output()
        .unwrap();
    assert!(
        o.status.code() == Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v =
        serde_json::from_str(&std::fs::read_to_string(dir.join("spectrum.json")).unwrap()).unwrap();
    let _ = std::fs::remove_dir_all(dir);
    v
}

/// The spectra of docs/lyapunov.md's table of Figs. 3–6, from the runs.
#[test]
fn lyapunov_table_matches_the_runs() {
    let hold = spectrum("hold", &["lyapunov", "--scenario", "lyapunov-hold"]);
    let sine = spectrum("sine", &["lyapunov", "--scenario", "lyapunov-sine"]);
    let row = |label: &str, f: &dyn Fn(&serde_json::Value) -> f64, d: usize| {
        format!("| {label} | {:.d$} | {:.d$} |", f(&hold), f(&sine))
    };
    let first = |s: &serde_json::Value| s["exponents"][0].as_f64().unwrap();
    let fastest = |s: &serde_json::Value| {
        let e = s["exponents"].as_array().unwrap();
        e[e.len() - 1].as_f64().unwrap()
    };
    let of = |state: &'static str| {
        move |s: &serde_json::Value| s["exponent_of_state"][state].as_f64().unwrap()
    };
    let sum = |s: &serde_json::Value| s["sum"].as_f64().unwrap();
    let rows = [
        row("λ1 (largest)", &first, 3),
        row(
            "exponent of θ (pitch, via its Lyapunov vector)",
            &of("theta"),
            3,
        ),
        row("exponent of the joint angle a", &of("a"), 3),
        row("exponent of φ (roll)", &of("phi"), 3),
        row("exponent of ψ (yaw)", &of("psi"), 3),
        row("λ23 (fastest)", &fastest, 2),
        row("sum = time-averaged tr J", &sum, 2),
    ];
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/lyapunov.md"))
            .unwrap()
            .replace('−', "-");
    let missing: Vec<&String> = rows.iter().filter(|r| !text.contains(r.as_str())).collect();
    assert!(
        missing.is_empty(),
        "docs/lyapunov.md should say:\n{missing:#?}"
    );
    check_numbers(
        "docs/figures.md",
        &[
            ("−0.26 … {} /s at 20 s", fastest(&hold), 1),
            ("largest {} /s", first(&sine), 3),
            ("({} at hover)", first(&hold), 4),
            ("most θ: {} →", of("theta")(&hold), 3),
            ("→ {} /s; most a", of("theta")(&sine), 3),
            ("most a (joint): {} →", of("a")(&hold), 3),
            ("→ {} /s | the paper's", of("a")(&sine), 3),
        ],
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
