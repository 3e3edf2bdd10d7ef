//! Hairer's Arenstorf orbit, the test problem of the `dopri5` distribution (driver
//! `dr_dopri5.f`; Hairer I, Sec. II.0 eq. (0.1) and Fig. II.4.2).
//!
//! Reference run: `dr_dopri5.f` with `RTOL = ATOL = 1e-7` (scalar, `ITOL = 0`), all other
//! parameters default (`WORK(7) = 0`, so the initial step comes from `HINIT`), `IOUT = 2`
//! with dense output at x = 0, 2, ..., 16. Its published output, reproduced in the comment
//! of the deSolve (R) example `Arenstorf` ("this is what DOPRI5 generates with
//! atol=rtol=1e-7") and in ASCEND's `dopri5` test model, reads
//!
//! ```text
//! X =  2.00    Y = -0.5798781411E+00  0.6090775251E+00    NSTEP =  60
//! X =  4.00    Y = -0.1983335270E+00  0.1137638086E+01    NSTEP =  73
//! X =  6.00    Y = -0.4735743943E+00  0.2239068118E+00    NSTEP =  91
//! X =  8.00    Y = -0.1174553350E+01 -0.2759466982E+00    NSTEP = 110
//! X = 10.00    Y = -0.8398073466E+00  0.4468302268E+00    NSTEP = 122
//! X = 12.00    Y =  0.1314712468E-01 -0.8385751499E+00    NSTEP = 145
//! X = 14.00    Y = -0.6031129504E+00 -0.9912598031E+00    NSTEP = 159
//! X = 16.00    Y =  0.2427110999E+00 -0.3899948833E+00    NSTEP = 177
//! X = XEND     Y =  0.9940021016E+00  0.8911185692E-05
//!     tol=0.10D-06   fcn= 1442 step= 240 accpt= 216 rejct= 22
//! ```
//!
//! (`NSTEP` there is the number of accepted steps up to the one containing X.)

use muav::ode::{Control, Dopri5, Options, StepView};

const MU: f64 = 0.012277471;
// The constants as printed in `dr_dopri5.f` (more digits than an f64 holds).
#[allow(clippy::excessive_precision)]
const X_END: f64 = 17.0652165601579625588917206249;
#[allow(clippy::excessive_precision)]
const Y0: [f64; 4] = [0.994, 0.0, 0.0, -2.00158510637908252240537862224];

/// `FAREN` of `dr_dopri5.f`, with the same operation order.
fn arenstorf(_t: f64, y: &[f64], f: &mut [f64]) -> Result<(), String> {
    let (amu, amup) = (MU, 1.0 - MU);
    f[0] = y[2];
    f[1] = y[3];
    let r1 = (y[0] + amu).powi(2) + y[1].powi(2);
    let r1 = r1 * r1.sqrt();
    let r2 = (y[0] - amup).powi(2) + y[1].powi(2);
    let r2 = r2 * r2.sqrt();
    f[2] = y[0] + 2.0 * y[3] - amup * (y[0] + amu) / r1 - amu * (y[0] - amup) / r2;
    f[3] = y[1] - 2.0 * y[2] - amup * y[1] / r1 - amu * y[1] / r2;
    Ok(())
}

/// Allowance for round-off differences between this run and the Fortran one.
const ROUND_OFF: f64 = 1e-12;

/// Whether `got` rounds to `printed`, a value printed by Fortran's `E18.10` (10 mantissa
/// digits, `0.dddddddddd E±ee`), up to [`ROUND_OFF`].
fn agrees_with_printed(got: f64, printed: f64) -> bool {
    let ulp = 10f64.powf(printed.abs().log10().floor() + 1.0 - 10.0);
    (got - printed).abs() <= 0.5 * ulp + ROUND_OFF
}

#[test]
fn matches_the_published_dopri5_run() {
    let mut solver = Dopri5::new(4, Options::with_tolerance(1e-7));
    let mut y = Y0;
    // Dense output at x = 2, 4, ..., 16 as the driver's SOLOUT: (x, y1, y2, accepted so far).
    let mut printed = Vec::new();
    let mut x_out = 2.0;
    let mut accepted = 0;
    let mut observer = |s: &StepView| {
        accepted += 1;
        while s.t_new >= x_out {
            printed.push((
                x_out,
                s.eval_component(0, x_out),
                s.eval_component(1, x_out),
                accepted,
            ));
            x_out += 2.0;
        }
        Control::Continue
    };
    let out = solver
        .integrate(&mut arenstorf, 0.0, &mut y, X_END, &mut [], &mut observer)
        .unwrap();
    assert_eq!(out.t, X_END);

    // Final state: y1 to all 10 printed digits; y2 ~ 9e-6 agrees to 2e-13 absolute (8 of
    // its 10 digits): round-off of a different compiler / arithmetic, amplified along the
    // orbit's close approaches to the earth, accounts for that (the global error of either
    // run is ~1e-5, so this is 1e-8 of it).
    eprintln!("y = {y:?}, stats {:?}", out.stats);
    assert!(agrees_with_printed(y[0], 0.9940021016), "{}", y[0]);
    assert!((y[1] - 0.8911185692e-05).abs() < ROUND_OFF, "{:e}", y[1]);

    // Counts: fcn = 1442 = 2 (f0 and HINIT's Euler step) + 6 * 240 steps. dopri5 does not
    // count rejections before the first accepted step (NREJCT grows only once NACCPT >= 1);
    // we count all, so ours is rejct + (step - accpt - rejct) = 22 + 2 = 24.
    let st = out.stats;
    assert_eq!(st.rhs_evals, 1442);
    assert_eq!(st.steps(), 240);
    assert_eq!(st.accepted, 216);
    assert_eq!(st.rejected, 24);
    assert_eq!(solver.stats(), st);

    let reference = [
        (2.0, -0.5798781411, 0.6090775251, 60),
        (4.0, -0.1983335270, 0.1137638086e1, 73),
        (6.0, -0.4735743943, 0.2239068118, 91),
        (8.0, -0.1174553350e1, -0.2759466982, 110),
        (10.0, -0.8398073466, 0.4468302268, 122),
        (12.0, 0.1314712468e-1, -0.8385751499, 145),
        (14.0, -0.6031129504, -0.9912598031, 159),
        (16.0, 0.2427110999, -0.3899948833, 177),
    ];
    assert_eq!(printed.len(), reference.len());
    for (got, want) in printed.iter().zip(reference) {
        assert_eq!(got.0, want.0);
        assert!(agrees_with_printed(got.1, want.1), "{got:?} vs {want:?}");
        assert!(agrees_with_printed(got.2, want.2), "{got:?} vs {want:?}");
        assert_eq!(got.3, want.3, "accepted steps up to x = {}", want.0);
    }
}

/// The orbit is periodic with period X_END: at tight tolerance the final state returns to
/// y0, with an error that shrinks in proportion to the tolerance (fifth-order method:
/// global error ~ tol).
#[test]
fn orbit_closes_with_tolerance_proportional_error() {
    let mut errors = Vec::new();
    for tol in [1e-8, 1e-10, 1e-12] {
        let mut solver = Dopri5::new(4, Options::with_tolerance(tol));
        let mut y = Y0;
        solver
            .integrate(&mut arenstorf, 0.0, &mut y, X_END, &mut [], &mut ())
            .unwrap();
        let e = y
            .iter()
            .zip(Y0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        errors.push((tol, e));
    }
    eprintln!("closure errors: {errors:?}");
    let (_, e12) = errors[2];
    assert!(e12 < 1e-7, "{errors:?}");
    for w in errors.windows(2) {
        let ratio = w[0].1 / w[1].1;
        // Tolerance /100 must reduce the error by a large factor (ideally ~100).
        assert!(ratio > 20.0 && ratio < 500.0, "{errors:?}");
    }
}
