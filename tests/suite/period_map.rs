//! The period map of sampled-data loops (`controller.rate`, `controller.kind = "mpc"`): its
//! dual-number Jacobian against central differences of the map, against `exp(A T_s)` of the
//! continuous linearization at a high rate, the Floquet multipliers of the MPC's hover, the
//! Lyapunov exponents of the product of period maps there, and the stability map of the MPC
//! loop under a sinusoidal arm motion.

use muav::analysis::sweep::{Axis, Sweep, SweepSettings};
use muav::analysis::{PeriodMap, Target, floquet, linearize};
use muav::closed_loop::SampleStep;
use muav::lyapunov::{AdSystem, LyapunovOptions};
use muav::scenario::builtin;

/// Central differences of the map `x_k → x_{k+1}` of `map` at sample `k` and state `x` over
/// the map's states, the control step of each evaluation chosen by `step`.
fn central_differences(
    map: &mut PeriodMap,
    k: u64,
    x: &[f64],
    step: SampleStep,
    h: f64,
) -> Vec<f64> {
    let (n, states) = (map.dim(), map.states().to_vec());
    let mut jac = vec![0.0; n * n];
    for (c, &s) in states.iter().enumerate() {
        let mut ends = [x.to_vec(), x.to_vec()];
        for (e, sign) in ends.iter_mut().zip([1.0, -1.0]) {
            e[s] += sign * h;
            map.advance(k, e, step).unwrap();
        }
        for (r, &sr) in states.iter().enumerate() {
            jac[r * n + c] = (ends[0][sr] - ends[1][sr]) / (2.0 * h);
        }
    }
    jac
}

/// Largest |a − b| relative to the largest |b|.
fn relative_gap(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn the_sampled_cascade_map_jacobian_equals_central_differences() {
    let mut sc = builtin("lyapunov-sine").unwrap();
    sc.system.options.rate = 200.0;
    let sys = sc.closed_loop(None).unwrap();
    let mut x = sys.initial_state(&sc.initial_plant_state());
    // off the equilibrium: a tilted, moving vehicle and a swinging arm
    for (i, v) in [
        (0, 0.05),
        (1, -0.03),
        (3, 0.9),
        (6, 0.2),
        (13, 0.3),
        (15, -0.1),
    ] {
        x[i] = v;
    }
    let mut map = PeriodMap::new(sys, &x).unwrap();
    let n = map.dim();
    let mut jac = vec![0.0; n * n];
    let mut end = x.clone();
    map.jacobian(3, &mut end, SampleStep::Receding, &mut jac)
        .unwrap();
    let fd = central_differences(&mut map, 3, &x, SampleStep::Receding, 1e-6);
    let gap = relative_gap(&jac, &fd);
    println!("cascade at 200 Hz: {n} states, relative gap {gap:.2e}");
    assert!(gap < 1e-6, "{gap}");
}

/// The MPC's map: the control's derivative is the gain of the converged step, so the
/// reference differences perturb `u_0` by `K_0 δx` (the step's law replayed from the
/// perturbed state, the solver's initial state moved with it).
#[test]
fn the_mpc_map_jacobian_equals_central_differences_with_the_gain() {
    let sc = builtin("mpc-hover").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let mut x = sys.initial_state(&sc.initial_plant_state());
    for (i, v) in [
        (0, 0.04),
        (2, 0.1),
        (3, 0.95),
        (6, 0.1),
        (7, 0.2),
        (11, -0.1),
    ] {
        x[i] = v;
    }
    let mut map = PeriodMap::new(sys, &x).unwrap();
    let n = map.dim();
    let mut jac = vec![0.0; n * n];
    let mut end = x.clone();
    map.jacobian(0, &mut end, SampleStep::Converged, &mut jac)
        .unwrap();
    let fd = central_differences(&mut map, 0, &x, SampleStep::Replay, 1e-6);
    let gap = relative_gap(&jac, &fd);
    println!("MPC: {n} states, relative gap {gap:.2e}");
    assert!(gap < 1e-6, "{gap}");
}

/// At a high rate the held cascade approaches the continuous loop: the period map's
/// Jacobian tends to `exp(A T_s)` of the continuous linearization, its gap shrinking in
/// proportion to T_s (the zero-order hold's first-order error).
#[test]
fn at_a_high_rate_the_cascade_map_tends_to_the_exponential_of_the_linearization() {
    let sc = builtin("lyapunov-hold").unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x = sys.initial_state(&sc.initial_plant_state());
    let a = linearize(&mut AdSystem::new(sys.clone()), 0.0, &x).unwrap();
    let n = x.len();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| a.jacobian[i][j]);
    let gap = |rate: f64| {
        let mut s = sc.clone();
        s.system.options.rate = rate;
        let mut map = PeriodMap::new(s.closed_loop(None).unwrap(), &x).unwrap();
        let mut jac = vec![0.0; n * n];
        map.jacobian(0, &mut x.clone(), SampleStep::Receding, &mut jac)
            .unwrap();
        let phi = nalgebra::DMatrix::from_row_slice(n, n, &jac);
        let e = (&a * (1.0 / rate)).exp();
        let id = nalgebra::DMatrix::<f64>::identity(n, n);
        (&phi - &e).norm() / (&e - id).norm()
    };
    let (g1, g2) = (gap(1000.0), gap(4000.0));
    println!("relative gap to exp(A T_s): 1 kHz {g1:.2e}, 4 kHz {g2:.2e}");
    assert!(g2 < 0.05, "{g2}");
    assert!(
        (g1 / g2 - 4.0).abs() < 1.0,
        "first order in T_s: {}",
        g1 / g2
    );
}

/// The MPC holds the hover: it is a fixed point of the period map, and every Floquet
/// multiplier lies inside the unit circle.
#[test]
fn the_mpc_hover_is_a_stable_fixed_point() {
    let sc = builtin("mpc-hover").unwrap();
    let target = Target::ClosedLoop(Box::new(sc.clone()));
    let lin = target.linearize().unwrap();
    let f = lin.floquet.as_ref().unwrap();
    println!("|mu| = {:.6?}", f.moduli);
    assert!(f.stable && f.moduli[0] < 1.0);
    assert_eq!(lin.jacobian.len(), 14);
    let sys = sc.closed_loop(None).unwrap();
    let x = sys.initial_state(&sc.initial_plant_state());
    let mut map = PeriodMap::new(sys, &x).unwrap();
    let mut end = x.clone();
    map.advance(0, &mut end, SampleStep::Converged).unwrap();
    let moved = end
        .iter()
        .zip(&x)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved < 1e-9, "{moved}");
    let again = floquet(&mut map, 0, &x).unwrap();
    assert_eq!(again.jacobian, lin.jacobian);
}

/// Along the MPC's receding run from the hover, every period map is the converged step's:
/// the Jacobian of each of the first periods against the linearization's.
#[test]
fn along_the_hover_the_receding_maps_are_the_converged_map() {
    let sc = builtin("mpc-hover").unwrap();
    let lin = Target::ClosedLoop(Box::new(sc.clone()))
        .linearize()
        .unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let mut x = sys.initial_state(&sc.initial_plant_state());
    let mut map = PeriodMap::new(sys, &x).unwrap();
    let n = map.dim();
    let flat: Vec<f64> = lin.jacobian.concat();
    let mut jac = vec![0.0; n * n];
    for k in 0..5 {
        map.jacobian(k, &mut x, SampleStep::Receding, &mut jac)
            .unwrap();
        let gap = relative_gap(&jac, &flat);
        assert!(gap < 1e-12, "period {k}: {gap}");
    }
}

/// At the hover fixed point the exponents of the product of period maps are the Floquet
/// rates log|μ| / T_s: the leading one, past a transient that turns the tangent vector onto
/// its mode, within 1e-6; the sum of all, log|det ∂Φ/∂x| / T_s, at once.
#[test]
fn at_the_hover_the_exponents_of_the_period_maps_are_the_floquet_rates() {
    let sc = builtin("mpc-hover").unwrap();
    let target = Target::ClosedLoop(Box::new(sc));
    let lin = target.linearize().unwrap();
    let rates = lin.floquet.unwrap().rates;
    let defaults = target.default_options();
    let leading = LyapunovOptions {
        t_end: 10.5,
        transient: 10.0,
        k: Some(1),
        ..defaults.clone()
    };
    let s = target.spectrum(&leading, &mut |_| Ok(())).unwrap();
    let gap = (s.exponents[0] - rates[0]).abs();
    println!(
        "lambda1 {:.9} vs log|mu1|/T_s {:.9}: {gap:.1e}",
        s.exponents[0], rates[0]
    );
    assert!(gap < 1e-6, "{gap}");
    let all = LyapunovOptions {
        t_end: 0.5,
        ..defaults
    };
    let s = target.spectrum(&all, &mut |_| Ok(())).unwrap();
    let total: f64 = rates.iter().sum();
    let gap = (s.sum - total).abs();
    println!("sum {:.9} vs {total:.9}: {gap:.1e}", s.sum);
    assert!(gap < 1e-9 * total.abs(), "{gap}");
    assert!((s.trace_average.unwrap() - total).abs() < 1e-9 * total.abs());
}

/// The stability map of the MPC loop under the paper's sinusoidal arm motion
/// `a_d = A sin(Ω t)`, each cell's exponents those of the product of its period maps: at
/// A = 0 the arm stays at the hover fixed point whatever Ω, and the sum of the exponents
/// is Σ log|μ| / T_s of its Floquet multipliers at once; a swinging arm changes the sum.
#[test]
fn the_mpc_stability_map_at_zero_amplitude_is_the_hover_floquet_sum() {
    let base = builtin("mpc-hover").unwrap();
    let lin = Target::ClosedLoop(Box::new(base.clone()))
        .linearize()
        .unwrap();
    let total: f64 = lin.floquet.unwrap().rates.iter().sum();
    let settings = SweepSettings {
        t_end: 0.5,
        k: 14,
        ..SweepSettings::default()
    };
    let sweep = Sweep {
        base,
        x: Axis::parse("amplitude:0:0.5:2", "--x").unwrap(),
        y: Axis::parse("angular_frequency:2:6:2", "--y").unwrap(),
        options: settings.options(),
    };
    let cells = sweep.run(0, 1, &|_, _| {}).unwrap();
    let sum = |i: usize, j: usize| -> f64 {
        let c = cells.iter().find(|c| (c.i, c.j) == (i, j)).unwrap();
        assert!(c.failure.is_none() && c.lost_control.is_none(), "{c:?}");
        c.exponents.iter().sum()
    };
    for j in 0..2 {
        let gap = (sum(0, j) - total).abs();
        println!(
            "A = 0, row {j}: sum {:.9} vs {total:.9}; A = 0.5: {:.9}",
            sum(0, j),
            sum(1, j)
        );
        assert!(gap < 1e-9 * total.abs(), "{gap}");
        assert!((sum(1, j) - total).abs() > 1e-6 * total.abs());
    }
}
