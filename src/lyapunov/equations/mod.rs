//! User-defined ODE systems from an equation file.
//!
//! The file is read line by line. `#` starts a comment; blank lines are ignored. Three
//! sections, introduced by a header line:
//!
//! * `[parameters]` — `name = value`, one a line. A value is a constant expression: numbers,
//!   `pi`, `e` and parameters defined on earlier lines (`beta = 8/3`, `w = 2*pi*f`).
//! * `[variables]` — `name = initial value`, one a line, in state order (the order of the
//!   state vector and of the Jacobian's rows and columns).
//! * `[equations]` — `name' = right-hand side`, exactly one for each variable, in any order.
//!
//! Expressions use `+ - * /`, `^` (also `**`, right-associative, binding tighter than a unary
//! minus: `-x^2 = -(x^2)`), unary `-` and `+`, parentheses, numbers (`1`, `1.5`, `.5`,
//! `2e-3`), the constants `pi` and `e`, the time `t`, and the functions `sin cos tan exp ln
//! log sqrt abs tanh asin acos atan sinh cosh` of one argument (`log` is the natural
//! logarithm). The Unicode minus `−` is accepted as `-`.
//!
//! The right-hand sides are parsed once into expression trees and evaluated for any
//! [`Scalar`](crate::scalar::Scalar), so the Jacobian of the system is exact by automatic
//! differentiation. A bad file gives one [`SyntaxError`] naming the first problem and its
//! line and column (unknown identifier, unexpected token, missing `)`, unknown function,
//! wrong number of arguments, a variable without an equation, duplicate names…); parsing
//! never panics.
//!
//! The Lorenz system (the same arithmetic as the built-in
//! [`Lorenz`](crate::lyapunov::Lorenz), so it gives the same spectrum):
//!
//! ```text
//! # Lorenz (1963)
//! [parameters]
//! sigma = 10
//! rho   = 28
//! beta  = 8/3
//!
//! [variables]
//! x = 1
//! y = 1
//! z = 1
//!
//! [equations]
//! x' = sigma*(y - x)
//! y' = x*(rho - z) - y
//! z' = x*y - beta*z
//! ```
//!
//! ```
//! use muav::lyapunov::{AdSystem, DynamicalSystem, EquationSystem};
//! let text = "[variables]\nx = 1\n[equations]\nx' = -2*x + sin(t)\n";
//! let eqs = EquationSystem::parse(text).unwrap();
//! let x0 = eqs.initial_state();
//! let mut sys = AdSystem::new(eqs);
//! let mut jac = [0.0];
//! sys.jacobian(0.0, &x0, &mut jac).unwrap();
//! assert_eq!(jac[0], -2.0);
//! ```
mod expr;
mod lexer;
mod parser;
mod syntax_error;
mod system;

pub use syntax_error::SyntaxError;
pub use system::EquationSystem;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lyapunov::GenericRhs;

    fn eval1(rhs: &str, x: f64, t: f64) -> f64 {
        let text = format!("[parameters]\nk = 3\n[variables]\nx = 0\n[equations]\nx' = {rhs}\n");
        let sys = EquationSystem::parse(&text).unwrap_or_else(|e| panic!("{rhs}: {e}"));
        let mut dx = [0.0];
        sys.eval(t, &[x], &mut dx, &mut ()).unwrap();
        dx[0]
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(eval1("-x^2", 3.0, 0.0), -9.0);
        assert_eq!(eval1("2^3^2", 0.0, 0.0), 512.0);
        assert_eq!(eval1("2**3", 0.0, 0.0), 8.0);
        assert_eq!(eval1("1 - 2 - 3", 0.0, 0.0), -4.0);
        assert_eq!(eval1("8 / 4 / 2", 0.0, 0.0), 1.0);
        assert_eq!(eval1("1 + 2 * 3", 0.0, 0.0), 7.0);
        assert_eq!(eval1("(1 + 2) * 3", 0.0, 0.0), 9.0);
        assert_eq!(eval1("-x*k", 2.0, 0.0), -6.0);
        assert_eq!(eval1("2^-1", 0.0, 0.0), 0.5);
        assert_eq!(eval1("- -x", 2.0, 0.0), 2.0);
        assert_eq!(eval1("+x", 2.0, 0.0), 2.0);
        assert_eq!(eval1("x \u{2212} 1", 2.0, 0.0), 1.0);
    }

    #[test]
    fn numbers_constants_functions_and_time() {
        assert_eq!(eval1("2e-3", 0.0, 0.0), 2e-3);
        assert_eq!(eval1("1.5E+2", 0.0, 0.0), 150.0);
        assert_eq!(eval1(".5", 0.0, 0.0), 0.5);
        assert_eq!(eval1("pi", 0.0, 0.0), std::f64::consts::PI);
        assert_eq!(eval1("e", 0.0, 0.0), std::f64::consts::E);
        assert_eq!(eval1("ln(e)", 0.0, 0.0), 1.0);
        assert_eq!(eval1("log(x)", 2.0, 0.0), 2f64.ln());
        assert_eq!(eval1("t * k", 0.0, 2.0), 6.0);
        assert_eq!(eval1("x^0.5", 4.0, 0.0), 2.0);
        assert_eq!(eval1("x^x", 2.0, 0.0), 4.0);
        let x: f64 = 0.3;
        let all = "sin(x)+cos(x)+tan(x)+exp(x)+sqrt(x)+abs(-x)+tanh(x)+asin(x)+acos(x)+atan(x)+sinh(x)+cosh(x)";
        let want = x.sin()
            + x.cos()
            + x.tan()
            + x.exp()
            + x.sqrt()
            + x
            + x.tanh()
            + x.asin()
            + x.acos()
            + x.atan()
            + x.sinh()
            + x.cosh();
        assert!((eval1(all, x, 0.0) - want).abs() < 1e-14);
    }

    #[test]
    fn parameters_may_use_earlier_parameters_and_be_changed() {
        let text = "[parameters]\nf = 2\nw = 2*pi*f\n[variables]\nx = w\n[equations]\nx' = -w*x\n";
        let mut sys = EquationSystem::parse(text).unwrap();
        let w = 4.0 * std::f64::consts::PI;
        assert_eq!(sys.initial_state(), vec![w]);
        assert_eq!(sys.parameter("w"), Some(w));
        sys.set_parameter("w", 1.0).unwrap();
        let mut dx = [0.0];
        sys.eval(0.0, &[3.0], &mut dx, &mut ()).unwrap();
        assert_eq!(dx[0], -3.0);
        assert!(sys.set_parameter("nope", 1.0).is_err());
        assert!(sys.set_parameter("w", f64::NAN).is_err());
    }
}
