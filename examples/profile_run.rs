//! Runs one of the `muav bench` whole-run workloads once, for profilers
//! (`valgrind --tool=callgrind target/release/examples/profile_run lorenz`). The repository
//! builds for the host CPU; valgrind 3.19 does not decode every AVX instruction of such a
//! build, so for instruction counts build with `RUSTFLAGS="-C target-cpu=x86-64"`.
//!
//! Workloads: `lorenz`, `hold` (the two Lyapunov benchmark runs), `lorenz-noclv` (the
//! first without covariant vectors), `sine` and
//! `sine-augmented` (the `lyapunov-sine` spectrum with the benchmark's settings, by the
//! Magnus and the augmented scheme), `cell` and `cell-augmented` (one cell of the default
//! stability map, A = 1.5 rad, Ω = 15 rad/s, with the sweep's settings, by its
//! Jacobian-free scheme and by the augmented one) and `tracking` (the
//! trajectory-tracking scenario without file output).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let which = std::env::args().nth(1).unwrap_or_else(|| "lorenz".into());
    let reps: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    for _ in 0..reps {
        match which.as_str() {
            "lorenz" => {
                let s = lorenz(lorenz_options())?;
                println!("{:?} evals {}", s.exponents, s.rhs_evals);
            }
            "lorenz-noclv" => {
                let s = lorenz(muav::lyapunov::LyapunovOptions {
                    clv: false,
                    ..lorenz_options()
                })?;
                println!("{:?} evals {}", s.exponents, s.rhs_evals);
            }
            "hold" => {
                let s = spectrum(
                    &muav::scenario::builtin("lyapunov-hold")?,
                    &muav::analysis::default_vehicle_options(),
                )?;
                println!(
                    "{:?} sum {} trace {:?} evals {} jac {} acc {} rej {}",
                    &s.exponents,
                    s.sum,
                    s.trace_average,
                    s.rhs_evals,
                    s.jacobian_evals,
                    s.steps_accepted,
                    s.steps_rejected
                );
            }
            "sine" | "sine-augmented" => {
                let sc = muav::scenario::builtin("lyapunov-sine")?;
                let mut o = muav::analysis::default_vehicle_options();
                if which == "sine-augmented" {
                    o.tangent_scheme = muav::lyapunov::TangentScheme::Augmented;
                }
                let t = std::time::Instant::now();
                let s = spectrum(&sc, &o)?;
                println!(
                    "{:.1} ms: lambda1 {} lambda23 {} evals {} jac {}",
                    t.elapsed().as_secs_f64() * 1e3,
                    s.exponents[0],
                    s.exponents[22],
                    s.rhs_evals,
                    s.jacobian_evals
                );
            }
            "cell" | "cell-augmented" => {
                let mut sc = muav::scenario::builtin("lyapunov-sine")?;
                muav::analysis::sweep::apply_parameter(&mut sc, "amplitude", 1.5)?;
                muav::analysis::sweep::apply_parameter(&mut sc, "frequency", 15.0)?;
                let mut o = muav::analysis::sweep::cell_options(20.0, 0.0, 0.01, 1);
                if which == "cell-augmented" {
                    o.tangent_scheme = muav::lyapunov::TangentScheme::Augmented;
                }
                let s = spectrum(&sc, &o)?;
                println!(
                    "lambda1 {} evals {} acc {} rej {}",
                    s.exponents[0], s.rhs_evals, s.steps_accepted, s.steps_rejected
                );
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

/// The spectrum of a scenario's closed loop from its initial state.
fn spectrum(
    sc: &muav::scenario::Scenario,
    o: &muav::lyapunov::LyapunovOptions,
) -> Result<muav::lyapunov::Spectrum, Box<dyn std::error::Error>> {
    let sys = sc.closed_loop(None)?;
    let x0 = sys.initial_state(&sc.initial_plant_state());
    Ok(muav::lyapunov::lyapunov_spectrum(
        &mut muav::lyapunov::AdSystem::new(sys),
        &x0,
        o,
    )?)
}

/// The settings of the Lorenz workload of `muav bench`: the reference systems' defaults over
/// T = 1000 after a transient of 10.
fn lorenz_options() -> muav::lyapunov::LyapunovOptions {
    muav::lyapunov::LyapunovOptions {
        t_end: 1010.0,
        transient: 10.0,
        ..muav::lyapunov::default_reference_options()
    }
}

/// The Lorenz spectrum from `(1, 1, 1)`.
fn lorenz(
    o: muav::lyapunov::LyapunovOptions,
) -> Result<muav::lyapunov::Spectrum, Box<dyn std::error::Error>> {
    let lorenz = muav::lyapunov::Lorenz::default();
    Ok(muav::lyapunov::lyapunov_spectrum(
        &mut muav::lyapunov::AdSystem::new(lorenz),
        &lorenz.initial_state(),
        &o,
    )?)
}
