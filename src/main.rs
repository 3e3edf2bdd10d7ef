//! The `muav` command-line program: a thin shell over the library. Every command parses its
//! flags, calls the library and reports; bad input is one line and exit code 2, a diverging
//! computation one line with time and state and exit code 1.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    // Writing into a closed pipe (`muav ... | head`) ends the program quietly, as Unix tools do,
    // instead of panicking on the failed print.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    if let Some(f) = cli::cpu::missing_feature() {
        eprintln!(
            "error: this build of muav was compiled for a CPU with {f}, which this one lacks; \
             rebuild here (cargo build --release) or with RUSTFLAGS=\"-C target-cpu=x86-64\""
        );
        return ExitCode::from(2);
    }
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) if !e.use_stderr() => {
            // --help and --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            // one line: clap's first line names the flag and the problem
            let text = e.to_string();
            let first = text.lines().next().unwrap_or("bad arguments");
            eprintln!("{first} (see --help)");
            return ExitCode::from(2);
        }
    };
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(cli::exit_code(&e))
        }
    }
}
