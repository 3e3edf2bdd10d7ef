//! Runs one of the `muav bench` whole-run workloads once, for profilers
//! (`valgrind --tool=callgrind target/release/examples/profile_run lorenz`).
//!
//! Workloads: `lorenz`, `hold` (the two Lyapunov benchmark runs) and `tracking`
//! (the trajectory-tracking scenario without file output).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let which = std::env::args().nth(1).unwrap_or_else(|| "lorenz".into());
    let reps: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    for _ in 0..reps {
        match which.as_str() {
            "lorenz" => {
                let s = muav::lyapunov::lorenz_benchmark_run()?;
                println!("{:?} evals {}", s.exponents, s.rhs_evals);
            }
            "hold" => {
                let s = muav::lyapunov::hold_benchmark_run()?;
                println!("{:?} sum {} trace {:?} evals {} jac {} acc {} rej {}", &s.exponents, s.sum, s.trace_average, s.rhs_evals, s.jacobian_evals, s.steps_accepted, s.steps_rejected);
            }
            "tracking" => {
                let sc = muav::scenario::builtin("trajectory-tracking")?;
                let run = muav::scenario::simulate(&sc, None, None)?;
                println!("final state {:?}", &run.final_state[..3]);
            }
            other => return Err(format!("unknown workload {other}").into()),
        }
    }
    Ok(())
}
