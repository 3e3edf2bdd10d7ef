//! Jacobians: automatic differentiation against the analytic Lorenz Jacobian and against
//! central differences.

use muav::lyapunov::*;

const POINTS: [[f64; 3]; 4] = [
    [1.0, 1.0, 1.0],
    [-8.3, 4.1, 27.0],
    [15.2, -20.0, 0.5],
    [1e-8, 3.0, -2.0],
];

#[test]
fn ad_jacobian_equals_the_analytic_lorenz_jacobian() {
    let lorenz = Lorenz::new(10.0, 28.0, 8.0 / 3.0);
    for strategy in [AdStrategy::Columns, AdStrategy::Chunks] {
        let mut sys = AdSystem::with_strategy(lorenz, strategy);
        for x in POINTS {
            let mut jac = [0.0; 9];
            sys.jacobian(0.0, &x, &mut jac).unwrap();
            // Exact: every entry is a single multiplication or constant.
            assert_eq!(jac, lorenz.analytic_jacobian(&x), "{strategy:?} at {x:?}");
            let trace = jac[0] + jac[4] + jac[8];
            assert!((trace - lorenz.trace()).abs() < 1e-15);
        }
    }
}

fn fd_jacobian(sys: &mut dyn DynamicalSystem, t: f64, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut jac = vec![0.0; n * n];
    FiniteDifference::new(n)
        .jacobian(sys, t, x, &mut jac)
        .unwrap();
    jac
}

fn assert_close(ad: &[f64], fd: &[f64], tol: f64) {
    for (i, (a, f)) in ad.iter().zip(fd).enumerate() {
        assert!(
            (a - f).abs() <= tol * a.abs().max(1.0),
            "entry {i}: AD {a} vs FD {f}"
        );
    }
}

#[test]
fn ad_jacobian_equals_central_differences() {
    let mut lorenz = AdSystem::new(Lorenz::default());
    let mut rossler = AdSystem::new(Rossler::default());
    for x in POINTS {
        let mut ad = vec![0.0; 9];
        lorenz.jacobian(0.0, &x, &mut ad).unwrap();
        // Lorenz is quadratic: central differences are exact up to rounding.
        assert_close(&ad, &fd_jacobian(&mut lorenz, 0.0, &x), 1e-9);
        rossler.jacobian(0.0, &x, &mut ad).unwrap();
        assert_close(&ad, &fd_jacobian(&mut rossler, 0.0, &x), 1e-9);
    }
}

#[test]
fn ad_jacobian_of_an_equation_file_with_every_function() {
    let text = "\
[parameters]
k = 0.7
[variables]
a = 0.3
b = 0.4
c = 1.2
[equations]
a' = sin(a)*cos(b) + tan(c/3) - exp(-a*b) + ln(c) + log(1 + a^2)
b' = sqrt(c)*abs(b - 1) + tanh(k*a) + asin(a) + acos(b) + atan(c)
c' = sinh(a) - cosh(b) + c^2.5 + a^b + 2^c - k*t + pi*e
";
    let eqs = EquationSystem::parse(text).unwrap();
    let x0 = eqs.initial_state();
    for strategy in [AdStrategy::Columns, AdStrategy::Chunks] {
        let mut sys = AdSystem::with_strategy(eqs.clone(), strategy);
        let mut ad = vec![0.0; 9];
        sys.jacobian(1.5, &x0, &mut ad).unwrap();
        assert_close(&ad, &fd_jacobian(&mut sys, 1.5, &x0), 1e-8);
        assert!(jacobian_discrepancy(&mut sys, 1.5, &x0).unwrap() < 1e-8);
    }
}

#[test]
fn ad_chunks_cover_a_large_system() {
    // A 23-state chain (the closed loop's size) with couplings across chunk boundaries.
    let n = 23;
    let mut text = String::from("[variables]\n");
    for i in 0..n {
        text += &format!("s{i} = {}\n", 0.1 * (i as f64 + 1.0));
    }
    text += "[equations]\n";
    for i in 0..n {
        let next = (i + 1) % n;
        let far = (i + 9) % n;
        text += &format!("s{i}' = sin(s{next})*s{i} - s{far}^2 + cos(s{i})\n");
    }
    let eqs = EquationSystem::parse(&text).unwrap();
    let x0 = eqs.initial_state();
    let mut chunks = AdSystem::new(eqs.clone());
    assert_eq!(chunks.strategy(), AdStrategy::Chunks);
    let mut columns = AdSystem::with_strategy(eqs, AdStrategy::Columns);
    let (mut j1, mut j2) = (vec![0.0; n * n], vec![0.0; n * n]);
    let (mut f1, mut f2) = (vec![0.0; n], vec![0.0; n]);
    chunks.rhs_and_jacobian(0.0, &x0, &mut f1, &mut j1).unwrap();
    columns
        .rhs_and_jacobian(0.0, &x0, &mut f2, &mut j2)
        .unwrap();
    assert_eq!(f1, f2);
    assert_close(&j1, &j2, 1e-15);
    assert_close(&j1, &fd_jacobian(&mut chunks, 0.0, &x0), 1e-8);
}

#[test]
fn wrong_buffer_sizes_are_errors() {
    let mut sys = AdSystem::new(Lorenz::default());
    let mut jac = [0.0; 8];
    assert!(sys.jacobian(0.0, &[1.0, 2.0, 3.0], &mut jac).is_err());
    let mut fd = FiniteDifference::new(2);
    let mut jac = [0.0; 9];
    assert!(
        fd.jacobian(&mut sys, 0.0, &[1.0, 2.0, 3.0], &mut jac)
            .is_err()
    );
}

/// A system whose evaluation needs a scratch buffer, like the closed loop: f = A (x ∘ x)
/// computed through the workspace.
#[derive(Clone)]
struct WithWorkspace {
    created: std::rc::Rc<std::cell::Cell<usize>>,
}

impl GenericRhs for WithWorkspace {
    type Workspace<T: muav::scalar::Scalar> = Vec<T>;
    fn workspace<T: muav::scalar::Scalar>(&self) -> Vec<T> {
        self.created.set(self.created.get() + 1);
        vec![T::c(0.0); 2]
    }
    fn dim(&self) -> usize {
        2
    }
    fn eval<T: muav::scalar::Scalar>(
        &self,
        _t: f64,
        x: &[T],
        dx: &mut [T],
        ws: &mut Vec<T>,
    ) -> Result<(), String> {
        ws[0] = x[0] * x[0];
        ws[1] = x[1] * x[1];
        dx[0] = ws[0] - ws[1] * 2.0;
        dx[1] = ws[0] * 3.0;
        Ok(())
    }
}

#[test]
fn workspaces_are_created_once_and_used() {
    for strategy in [AdStrategy::Columns, AdStrategy::Chunks] {
        let created = std::rc::Rc::new(std::cell::Cell::new(0));
        let mut sys = AdSystem::with_strategy(
            WithWorkspace {
                created: created.clone(),
            },
            strategy,
        );
        let mut jac = [0.0; 4];
        let mut f = [0.0; 2];
        for _ in 0..10 {
            sys.rhs_and_jacobian(0.0, &[1.5, -2.0], &mut f, &mut jac)
                .unwrap();
            sys.rhs(0.0, &[1.5, -2.0], &mut f).unwrap();
        }
        assert_eq!(f, [2.25 - 8.0, 6.75]);
        assert_eq!(jac, [3.0, 8.0, 9.0, 0.0]);
        // One for f64 values, one for the dual type of the strategy.
        assert_eq!(created.get(), 2);
    }
}
