//! Bounded outputs and failed writes as a user meets them: a run whose output would be too
//! large is refused before it starts, a sweep with a bad axis before any cell, a tolerance
//! f64 cannot honour up front, and a write that fails (disk full, file too large) is one line
//! naming the file with what was written kept.

use crate::cli::{muav, tmp};
use std::os::unix::process::CommandExt;
use std::process::{Command, Output};

/// The one line of an input error (exit code 2), checked to contain every needle.
fn refusal(o: &Output, needles: &[&str]) -> String {
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert_eq!(e.lines().count(), 1, "one line: {e}");
    for n in needles {
        assert!(e.contains(n), "'{n}' in {e}");
    }
    assert!(!e.contains("panicked") && !e.contains("NaN"), "{e}");
    e
}

#[test]
fn oversized_time_series_are_refused_before_the_run() {
    let d = tmp("limits-big");
    let out = d.to_str().unwrap();
    // 10^12 samples at the default 1 kHz: 39 columns, about 624 TB
    refusal(
        &muav(&["simulate", "--t-end", "1e9", "--no-plots", "--out", out]),
        &[
            "error: --t-end 1e9 with the scenario's output rate of 1000 Hz: timeseries.csv would get about 1e12 rows (624 TB)",
            "--max-output SIZE",
        ],
    );
    refusal(
        &muav(&["simulate", "--rate", "1e12", "--no-plots", "--out", out]),
        &["--rate 1e12", "2e13 rows"],
    );
    // the coupling comparison writes two files
    refusal(
        &muav(&[
            "simulate",
            "--scenario",
            "coupling",
            "--t-end",
            "3000",
            "--out",
            out,
        ]),
        &[
            "timeseries.csv and timeseries_uncompensated.csv",
            "6e6 rows",
        ],
    );
    assert!(!d.join("timeseries.csv").exists(), "nothing is written");
    // the limit is the user's: 2001 rows of 39 columns are about 1.2 MB
    let small = ["simulate", "--t-end", "2", "--no-plots", "--out", out];
    let e = refusal(
        &muav(&[&small[..], &["--max-output", "1M"]].concat()),
        &[
            "2001 rows (1.2 MB)",
            "above the limit of 1 MB and 10000 rows",
        ],
    );
    assert!(e.contains("--max-output 2M or more"), "{e}");
    let o = muav(&[&small[..], &["--max-output", "2M"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    refusal(
        &muav(&["simulate", "--max-output", "lots"]),
        &["--max-output: "],
    );
    // the history of a Lyapunov run, and a sweep's table
    refusal(
        &muav(&[
            "lyapunov",
            "--history",
            "100000000",
            "--t-end",
            "1e7",
            "--out",
            out,
        ]),
        &["--history 100000000", "spectrum.json", "1e8 rows"],
    );
    refusal(
        &muav(&[
            "sweep",
            "--x",
            "amplitude:0:3:10000",
            "--y",
            "frequency:1:30:10000",
            "--out",
            out,
        ]),
        &["--x amplitude:0:3:10000 × --y frequency:1:30:10000: sweep.csv would get about 1e8 rows"],
    );
}

#[test]
fn tolerances_beyond_f64_are_refused_up_front() {
    for cmd in [
        &["simulate", "--rtol", "1e-20"][..],
        &["lyapunov", "--rtol", "1e-20"],
        &["sweep", "--rtol", "1e-20"],
    ] {
        refusal(&muav(cmd), &["--rtol: 1e-20 is below 1e-14", "f64"]);
    }
    refusal(
        &muav(&["lyapunov", "--tangent-rtol", "1e-17"]),
        &["--tangent-rtol: 1e-17"],
    );
}

#[test]
fn bad_sweep_axes_are_refused_before_any_cell() {
    let d = tmp("limits-axes");
    let out = d.to_str().unwrap();
    let sweep = |x: &str, y: &str| muav(&["sweep", "--x", x, "--y", y, "--out", out]);
    refusal(
        &sweep("amplitude:2:0:8", "frequency:0.5:30:4"),
        &["--x: amplitude:2:0:8: min must be below max"],
    );
    refusal(
        &sweep("arm_mass:-1:0.2:4", "frequency:0.5:30:4"),
        &["--x arm_mass = -1", "links[0].body.mass", "non-negative"],
    );
    refusal(
        &sweep("amplitude:0:2:3", "amplitude:0:1:2"),
        &["--y: varies 'amplitude', as --x does"],
    );
    refusal(
        &sweep("amplitude:0:2:3", "wall_stiffness:-5:10:3"),
        &["--y", "wall_stiffness"],
    );
    assert!(!d.join("sweep.csv").exists(), "no cell was computed");
}

/// Runs `muav args` with writes beyond `bytes` failing (RLIMIT_FSIZE, the signal ignored,
/// so a write that would pass the limit fails with EFBIG as on a full disk).
fn with_file_size_limit(args: &[&str], bytes: u64) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_muav"));
    c.args(args).env("CI", "true");
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        c.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    c.output().unwrap()
}

#[test]
fn a_failed_write_names_the_file_and_keeps_what_was_written() {
    // a full disk: the file is /dev/full
    let d = tmp("limits-full");
    std::os::unix::fs::symlink("/dev/full", d.join("timeseries.csv")).unwrap();
    let out = d.to_str().unwrap();
    refusal(
        &muav(&["simulate", "--no-plots", "--out", out]),
        &["timeseries.csv: No space left on device"],
    );
    // a file that reaches its size limit mid-run: the rows before it are in the file
    let d = tmp("limits-fsize");
    let out = d.to_str().unwrap();
    let limit = 300_000;
    let o = with_file_size_limit(&["simulate", "--no-plots", "--out", out], limit);
    refusal(&o, &["timeseries.csv: File too large"]);
    let text = std::fs::read_to_string(d.join("timeseries.csv")).unwrap();
    assert!(
        text.len() as u64 > limit - 10_000,
        "{} bytes kept",
        text.len()
    );
    let lines: Vec<&str> = text.lines().collect();
    let width = lines[0].split(',').count();
    // every line but a last one cut off at the limit is a whole row of numbers
    for l in &lines[1..lines.len() - 1] {
        assert_eq!(l.split(',').count(), width);
        assert!(l.split(',').all(|v| v.parse::<f64>().is_ok()), "{l}");
    }
    assert!(!d.join("summary.json").exists());
}

#[test]
fn an_unwritable_directory_is_one_line() {
    let d = tmp("limits-readonly");
    let ro = d.join("ro");
    std::fs::create_dir(&ro).unwrap();
    let mut p = std::fs::metadata(&ro).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut p, 0o555);
    std::fs::set_permissions(&ro, p).unwrap();
    let mut c = Command::new(env!("CARGO_BIN_EXE_muav"));
    c.args(["simulate", "--no-plots", "--out", ro.to_str().unwrap()])
        .env("CI", "true");
    // root may write anywhere: run the program as the unprivileged user `nobody`
    if unsafe { libc::geteuid() } == 0 {
        // SAFETY: only async-signal-safe calls between fork and exec.
        unsafe {
            c.pre_exec(|| {
                let nobody = 65534;
                if libc::setgroups(0, std::ptr::null()) != 0
                    || libc::setgid(nobody) != 0
                    || libc::setuid(nobody) != 0
                {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    refusal(&c.output().unwrap(), &["timeseries.csv: Permission denied"]);
}
