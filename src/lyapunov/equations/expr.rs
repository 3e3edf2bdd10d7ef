//! Resolved expression trees and their evaluation, generic over [`Scalar`] so that the
//! Jacobian of a user-defined system is exact by automatic differentiation.

use super::parser::{Ast, BinOp};
use super::syntax_error::SyntaxError;
use crate::scalar::Scalar;

/// The functions of the equation language (all of one argument).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Func {
    Sin,
    Cos,
    Tan,
    Exp,
    Ln,
    Sqrt,
    Abs,
    Tanh,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
}

impl Func {
    /// The function called `name` (`log` is the natural logarithm, like `ln`).
    pub fn from_name(name: &str) -> Option<Func> {
        Some(match name {
            "sin" => Func::Sin,
            "cos" => Func::Cos,
            "tan" => Func::Tan,
            "exp" => Func::Exp,
            "ln" | "log" => Func::Ln,
            "sqrt" => Func::Sqrt,
            "abs" => Func::Abs,
            "tanh" => Func::Tanh,
            "asin" => Func::Asin,
            "acos" => Func::Acos,
            "atan" => Func::Atan,
            "sinh" => Func::Sinh,
            "cosh" => Func::Cosh,
            _ => return None,
        })
    }

    fn apply<T: Scalar>(self, x: T) -> T {
        match self {
            Func::Sin => x.sin(),
            Func::Cos => x.cos(),
            Func::Tan => x.tan(),
            Func::Exp => x.exp(),
            Func::Ln => x.ln(),
            Func::Sqrt => x.sqrt(),
            Func::Abs => x.abs(),
            Func::Tanh => x.tanh(),
            Func::Asin => x.asin(),
            Func::Acos => x.acos(),
            Func::Atan => x.atan(),
            Func::Sinh => x.sinh(),
            Func::Cosh => x.cosh(),
        }
    }
}

/// What a name stands for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Leaf {
    /// A number known at parse time.
    Const(f64),
    /// State variable number `i`.
    Var(usize),
    /// Parameter number `i` (read at evaluation time, so it can be changed).
    Param(usize),
    /// The time `t`.
    Time,
}

/// A resolved expression.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Expr {
    Leaf(Leaf),
    Neg(Box<Expr>),
    Add(Box<Expr>, Box<Expr>),
    Sub(Box<Expr>, Box<Expr>),
    Mul(Box<Expr>, Box<Expr>),
    Div(Box<Expr>, Box<Expr>),
    /// Power with a constant integer exponent.
    PowI(Box<Expr>, i32),
    /// Power with a constant real exponent.
    PowF(Box<Expr>, f64),
    /// Power with a variable exponent.
    Pow(Box<Expr>, Box<Expr>),
    Call(Func, Box<Expr>),
}

/// Names the language reserves: constants, time and function names.
pub(super) fn is_reserved(name: &str) -> bool {
    matches!(name, "t" | "pi" | "e") || Func::from_name(name).is_some()
}

impl Expr {
    /// The value if the expression is a constant.
    pub fn constant(&self) -> Option<f64> {
        match self {
            Expr::Leaf(Leaf::Const(c)) => Some(*c),
            _ => None,
        }
    }

    /// Resolves the names of `ast` with `lookup` (which gives an error message for a name it
    /// rejects), folding constant sub-expressions.
    pub fn resolve(
        ast: &Ast,
        lookup: &dyn Fn(&str) -> Result<Leaf, String>,
    ) -> Result<Expr, SyntaxError> {
        let e = match ast {
            Ast::Num(v) => Expr::Leaf(Leaf::Const(*v)),
            Ast::Name(name, pos) => match name.as_str() {
                "pi" => Expr::Leaf(Leaf::Const(std::f64::consts::PI)),
                "e" => Expr::Leaf(Leaf::Const(std::f64::consts::E)),
                n if Func::from_name(n).is_some() => {
                    return Err(SyntaxError::at(
                        *pos,
                        format!("'{n}' is a function: write {n}(...)"),
                    ));
                }
                n => Expr::Leaf(lookup(n).map_err(|m| SyntaxError::at(*pos, m))?),
            },
            Ast::Neg(a) => Expr::Neg(Box::new(Expr::resolve(a, lookup)?)),
            Ast::Bin(op, a, b) => {
                let a = Box::new(Expr::resolve(a, lookup)?);
                let b = Box::new(Expr::resolve(b, lookup)?);
                match op {
                    BinOp::Add => Expr::Add(a, b),
                    BinOp::Sub => Expr::Sub(a, b),
                    BinOp::Mul => Expr::Mul(a, b),
                    BinOp::Div => Expr::Div(a, b),
                    BinOp::Pow => match b.constant() {
                        Some(n) if n.fract() == 0.0 && n.abs() <= 1024.0 => Expr::PowI(a, n as i32),
                        Some(p) => Expr::PowF(a, p),
                        None => Expr::Pow(a, b),
                    },
                }
            }
            Ast::Call(name, pos, args) => {
                let Some(f) = Func::from_name(name) else {
                    return Err(SyntaxError::at(
                        *pos,
                        format!(
                            "unknown function '{name}' (known: sin cos tan exp ln log sqrt abs \
                             tanh asin acos atan sinh cosh)"
                        ),
                    ));
                };
                if args.len() != 1 {
                    return Err(SyntaxError::at(
                        *pos,
                        format!("function '{name}' takes 1 argument, {} given", args.len()),
                    ));
                }
                Expr::Call(f, Box::new(Expr::resolve(&args[0], lookup)?))
            }
        };
        Ok(e.folded())
    }

    /// The expression with a constant value replaced by that value.
    fn folded(self) -> Expr {
        let is_const = match &self {
            Expr::Leaf(_) => false,
            Expr::Neg(a) | Expr::PowI(a, _) | Expr::PowF(a, _) | Expr::Call(_, a) => {
                a.constant().is_some()
            }
            Expr::Add(a, b)
            | Expr::Sub(a, b)
            | Expr::Mul(a, b)
            | Expr::Div(a, b)
            | Expr::Pow(a, b) => a.constant().is_some() && b.constant().is_some(),
        };
        if is_const {
            Expr::Leaf(Leaf::Const(self.eval::<f64>(0.0, &[], &[])))
        } else {
            self
        }
    }

    /// The value at time `t`, state `x` and parameters `p`.
    ///
    /// Products and quotients by a constant or a parameter use the scalar operation
    /// (`T * f64`), which gives the same numbers as the dual-by-dual product but is cheaper.
    pub fn eval<T: Scalar>(&self, t: f64, x: &[T], p: &[f64]) -> T {
        match self {
            Expr::Leaf(leaf) => match *leaf {
                Leaf::Const(c) => T::c(c),
                Leaf::Var(i) => x[i],
                Leaf::Param(i) => T::c(p[i]),
                Leaf::Time => T::c(t),
            },
            Expr::Neg(a) => -a.eval(t, x, p),
            Expr::Add(a, b) => a.eval(t, x, p) + b.eval(t, x, p),
            Expr::Sub(a, b) => a.eval(t, x, p) - b.eval(t, x, p),
            Expr::Mul(a, b) => match (a.plain(p), b.plain(p)) {
                (Some(ca), _) => b.eval(t, x, p) * ca,
                (_, Some(cb)) => a.eval(t, x, p) * cb,
                _ => a.eval(t, x, p) * b.eval(t, x, p),
            },
            Expr::Div(a, b) => match b.plain(p) {
                Some(cb) => a.eval(t, x, p) / cb,
                None => a.eval(t, x, p) / b.eval(t, x, p),
            },
            Expr::PowI(a, n) => a.eval(t, x, p).powi(*n),
            Expr::PowF(a, q) => a.eval(t, x, p).powf(*q),
            Expr::Pow(a, b) => a.eval(t, x, p).powd(b.eval(t, x, p)),
            Expr::Call(f, a) => f.apply(a.eval(t, x, p)),
        }
    }

    /// The plain number this node stands for if it is a constant or a parameter.
    #[inline]
    fn plain(&self, p: &[f64]) -> Option<f64> {
        match self {
            Expr::Leaf(Leaf::Const(c)) => Some(*c),
            Expr::Leaf(Leaf::Param(i)) => Some(p[*i]),
            _ => None,
        }
    }
}
