//! Evaluates the closed loop's right-hand side many times at the `muav bench` closed-loop states,
//! for instruction counts: `valgrind --tool=callgrind rhs_loop arm3 2001` less the count of
//! `rhs_loop arm3 1` is the cost of 2000 evaluations (`docs/performance.md`). Build it with
//! `RUSTFLAGS="-C target-cpu=x86-64-v2"`: valgrind 3.19 does not decode every AVX instruction.
//!
//! Cases: `tt` (trajectory-tracking in contact), `arm2` (arm2-force), `arm3` (arm3-slide);
//! the second argument is the number of calls (default 10000). Prints the last derivative's
//! bits, to compare two builds.

use muav::closed_loop::{ClosedLoop, ClosedLoopWorkspace};
use muav::scenario::builtin;
use std::hint::black_box;

fn state(case: &str) -> Result<(ClosedLoop, Vec<f64>), Box<dyn std::error::Error>> {
    if case == "tt" {
        let sc = builtin("trajectory-tracking")?;
        let sys = sc.closed_loop(None)?;
        let mut x = sys.initial_state(&sc.initial_plant_state());
        x[6] = 0.55;
        x[1] = 0.05;
        x[7] = 0.01;
        x[13] = 0.02;
        return Ok((sys, x));
    }
    let name = if case == "arm2" {
        "arm2-force"
    } else {
        "arm3-slide"
    };
    let sc = builtin(name)?;
    let sys = sc.closed_loop(None)?;
    let mut plant = sc.initial_plant_state();
    let n = sys.posture().len();
    plant[6..6 + n].copy_from_slice(sys.posture());
    plant[1] = 0.05;
    plant[6 + n + 7] = 0.01;
    let mut x = sys.initial_state(&plant);
    x[sys.layout().impedance] = 0.002;
    Ok((sys, x))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let case = std::env::args().nth(1).unwrap_or_else(|| "tt".into());
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000);
    let (sys, x) = state(&case)?;
    let mut ws = ClosedLoopWorkspace::<f64>::new(&sys);
    // as `muav bench` and a run's integrator evaluate it; a third argument `signals` records
    // the output signals too
    ws.output_signals = std::env::args().nth(3).is_some_and(|a| a == "signals");
    let mut dx = vec![0.0; x.len()];
    for _ in 0..n {
        sys.rhs(black_box(1.0), black_box(&x), &mut dx, &mut ws)?;
        black_box(&dx);
    }
    let bits: Vec<String> = dx.iter().map(|v| format!("{:016x}", v.to_bits())).collect();
    println!("{case} n={} dx={}", dx.len(), bits.join(" "));
    Ok(())
}
