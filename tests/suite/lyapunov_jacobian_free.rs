//! The Jacobian-free tangent scheme (`TangentScheme::JacobianFree`) against the augmented
//! scheme and known spectra.

use muav::analysis::sweep::{apply_parameter, cell_options};
use muav::lyapunov::*;

#[test]
fn lorenz_by_the_jacobian_free_scheme() {
    // All three exponents from directional derivatives (one three-wide dual pass per
    // stage), T = 1000 after a transient of 10.
    let lorenz = Lorenz::default();
    let x0 = lorenz.initial_state();
    let o = LyapunovOptions {
        t_end: 1010.0,
        transient: 10.0,
        rtol: 1e-6,
        atol: 1e-6,
        tangent_rtol: Some(1e-6),
        tangent_atol: Some(1e-6),
        tangent_scheme: TangentScheme::JacobianFree,
        ..LyapunovOptions::default()
    };
    let s = lyapunov_spectrum(&mut AdSystem::new(lorenz), &x0, &o).unwrap();
    println!(
        "Lorenz (Jacobian-free): {:?}, sum {}, {} f, {} directional passes",
        s.exponents, s.sum, s.rhs_evals, s.jacobian_evals
    );
    assert!(s.trace_average.is_none());
    let want = [0.9056, 0.0, -14.5723];
    for j in [0, 2] {
        assert!(
            (s.exponents[j] - want[j]).abs() < 0.01 * want[j].abs(),
            "λ{}",
            j + 1
        );
    }
    assert!(s.exponents[1].abs() < 0.01);
    // tr J = −(σ + 1 + β) everywhere.
    assert!((s.sum + 10.0 + 1.0 + 8.0 / 3.0).abs() < 1e-3, "{}", s.sum);
}

/// The closed loop of `lyapunov-sine` with the arm swinging at amplitude `a` and
/// frequency `w`: the system and its initial state.
fn swinging_arm(a: f64, w: f64) -> (AdSystem<muav::closed_loop::ClosedLoop>, Vec<f64>) {
    let mut sc = muav::scenario::builtin("lyapunov-sine").unwrap();
    apply_parameter(&mut sc, "amplitude", a).unwrap();
    apply_parameter(&mut sc, "frequency", w).unwrap();
    let sys = sc.closed_loop(None).unwrap();
    let x0 = sys.initial_state(&sc.initial_plant_state());
    (AdSystem::new(sys), x0)
}

#[test]
fn sweep_cells_match_the_tight_augmented_run() {
    // The map's cell settings (Jacobian-free, state at 2e-5, tangent vectors at 1e-3)
    // against the augmented scheme with state and tangent vectors at 1e-8, over the
    // default map's range: the slow hover mode, a fast swing, and a large one.
    for (a, w) in [(0.5, 5.0), (1.5, 15.0), (2.5, 8.0)] {
        let (mut sys, x0) = swinging_arm(a, w);
        let cell = cell_options(20.0, 0.0, 0.01, 1);
        assert_eq!(cell.tangent_scheme, TangentScheme::JacobianFree);
        let fast = lyapunov_spectrum(&mut sys, &x0, &cell).unwrap();
        let tight = LyapunovOptions {
            tangent_scheme: TangentScheme::Augmented,
            rtol: 1e-8,
            atol: 1e-8,
            tangent_rtol: None,
            tangent_atol: None,
            ..cell.clone()
        };
        let reference = lyapunov_spectrum(&mut sys, &x0, &tight).unwrap();
        println!(
            "A = {a}, Ω = {w}: λ1 {} vs {} ({} f + {} directional, reference {} dual f)",
            fast.exponents[0],
            reference.exponents[0],
            fast.rhs_evals,
            fast.jacobian_evals,
            reference.rhs_evals
        );
        assert!(
            (fast.exponents[0] - reference.exponents[0]).abs() < 1e-3,
            "A = {a}, Ω = {w}"
        );
        // Fewer dual passes than the augmented run has stages at the cell's own tolerance.
        let augmented = LyapunovOptions {
            tangent_scheme: TangentScheme::Augmented,
            ..cell.clone()
        };
        let aug = lyapunov_spectrum(&mut sys, &x0, &augmented).unwrap();
        assert!(fast.jacobian_evals < aug.rhs_evals / 2);
    }
}

#[test]
fn central_differences_stand_in_for_the_directional_derivatives() {
    // The same state trajectory (the state integration does not depend on the tangent
    // products), tangent products by dual numbers or by central differences: the three
    // leading exponents agree far below the tangent tolerance.
    let (mut sys, x0) = swinging_arm(1.0, 6.0);
    let o = LyapunovOptions {
        k: Some(3),
        ..cell_options(10.0, 0.0, 0.01, 3)
    };
    let ad = lyapunov_spectrum(&mut sys, &x0, &o).unwrap();
    let fd = lyapunov_spectrum(
        &mut sys,
        &x0,
        &LyapunovOptions {
            jacobian: JacobianMethod::FiniteDifference,
            ..o.clone()
        },
    )
    .unwrap();
    println!("AD {:?}\nFD {:?}", ad.exponents, fd.exponents);
    assert_eq!(ad.rhs_evals, fd.rhs_evals);
    for (a, f) in ad.exponents.iter().zip(&fd.exponents) {
        assert!((a - f).abs() < 1e-6, "{a} vs {f}");
    }
}
