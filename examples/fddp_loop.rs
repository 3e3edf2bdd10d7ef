//! Runs the Box-FDDP workloads of `docs/performance.md` a fixed number of times, for
//! instruction counts (`valgrind --tool=callgrind --dump-instr=no fddp_loop borinot 3`, then
//! `callgrind_annotate --inclusive=yes`; the inclusive count of `BoxFddp::solve` over the
//! iterations printed is the cost of one iteration). Build it with
//! `RUSTFLAGS="-C target-cpu=x86-64-v3"`: valgrind 3.19 does not decode AVX-512.
//!
//! Cases: `borinot` (Crocoddyl's aerial-manipulator example as
//! `python/benchmarks/crocoddyl_borinot.py` poses it to `muav optimize`, integrator
//! `euler_se3`; the URDF from `BORINOT_URDF`), `reach` (`optimize-reach` at 30 knots, as
//! `muav bench` times it) and `mpc` (`mpc-force` over its first `T` seconds, default 0.2:
//! one control step every 10 ms); the second argument is the number of solves (default 1).
//! Prints the iterations and the cost's bits, to compare two builds.

use muav::scenario::{builtin, initial_plant_state, load_scenario, plant_of, simulate};
use std::path::Path;

/// Where `pip install example-robot-data` puts Borinot's URDF in the benchmark's environment.
const DEFAULT_URDF: &str = "/tmp/croc/lib/python3.11/site-packages/cmeel.prefix/share/\
example-robot-data/robots/borinot_description/urdf/borinot_flying_arm_2.urdf";

/// The benchmark's state weights: Euler angles, position, joints, then the velocities.
const STATE_WEIGHTS: &str = "[10.0, 10.0, 10.0, 0.1, 0.1, 0.1, 10.0, 10.0, \
10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0]";

/// The Borinot reach scenario of the Crocoddyl benchmark, written next to its model file.
fn borinot() -> Result<muav::scenario::Scenario, Box<dyn std::error::Error>> {
    let urdf = std::env::var("BORINOT_URDF").unwrap_or_else(|_| DEFAULT_URDF.into());
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let model = std::fs::read_to_string(root.join("examples/models/borinot.toml"))?;
    let model = model.replace(
        "urdf = \"borinot_flying_arm_2.urdf\"",
        &format!("urdf = \"{urdf}\""),
    );
    let dir = std::env::temp_dir().join(format!("fddp_loop_{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    std::fs::write(dir.join("borinot.toml"), model)?;
    let scenario = format!(
        "name = \"borinot-reach\"\nt_end = 1.0\nmodel_file = \"borinot.toml\"\n\
[initial]\nposition = [0.0, 0.0, 0.0]\n[references]\nposition = [0.0, 0.0, 0.0]\n\
[controller]\n[optimal_control]\nknots = 33\ndt = 0.03\nintegrator = \"euler_se3\"\n\
max_iterations = 200\ntolerance = 5e-5\ncosts = [\n\
  {{ kind = \"state\", weight = 1e-3, weights = {STATE_WEIGHTS} }},\n\
  {{ kind = \"control\", weight = 1e-3, reference = \"zero\" }},\n\
  {{ kind = \"acceleration\", weight = 0.5 }},\n\
  {{ kind = \"tip_position\", target = [1.0, 0.0, 1.0], terminal_weight = 1e4 }},\n]\n"
    );
    let path = dir.join("reach.toml");
    std::fs::write(&path, &scenario)?;
    let (sc, _) = load_scenario(&scenario, &path)?;
    std::fs::remove_dir_all(&dir)?;
    Ok(sc)
}

/// One solve of the scenario's problem from the hover guess, as `muav optimize` starts it;
/// returns its time per iteration (s).
fn solve(sc: &muav::scenario::Scenario) -> Result<f64, Box<dyn std::error::Error>> {
    let spec = sc.optimal_control.clone().ok_or("no [optimal_control]")?;
    let plant = plant_of(sc)?;
    let x0 = initial_plant_state(sc, &plant)?;
    let mut solver = spec.solver(&plant, &x0)?;
    let r = solver.solve()?;
    println!(
        "{} iterations, cost {:.12} ({:#018x})",
        r.iterations,
        r.cost,
        r.cost.to_bits()
    );
    Ok(r.solve_time_s / r.iterations.max(1) as f64)
}

/// `reps` solves of the scenario's problem; prints the shortest time per iteration.
fn solves(sc: &muav::scenario::Scenario, reps: usize) -> Result<(), Box<dyn std::error::Error>> {
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        best = best.min(solve(sc)?);
    }
    println!("shortest time per iteration {:.1} us", best * 1e6);
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let case = std::env::args().nth(1).unwrap_or_else(|| "borinot".into());
    let arg = std::env::args().nth(2);
    let reps: usize = arg.as_deref().and_then(|s| s.parse().ok()).unwrap_or(1);
    match case.as_str() {
        "borinot" => {
            solves(&borinot()?, reps)?;
        }
        "reach" => {
            let mut sc = builtin("optimize-reach")?;
            if let Some(oc) = sc.optimal_control.as_mut() {
                oc.knots = 30;
            }
            solves(&sc, reps)?;
        }
        "mpc" => {
            let mut sc = builtin("mpc-force")?;
            sc.t_end = arg.as_deref().and_then(|s| s.parse().ok()).unwrap_or(0.2);
            let run = simulate(&sc, None, None)?;
            let m = run.summary.mpc.ok_or("no MPC")?;
            let last = run
                .final_state
                .iter()
                .map(|v| v.to_bits())
                .fold(0, u64::wrapping_add);
            println!("{} steps, final-state bits {last:#018x}", m.steps);
        }
        other => return Err(format!("unknown case {other}").into()),
    }
    Ok(())
}
