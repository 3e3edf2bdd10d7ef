//! The equation-file format and the [`EquationSystem`] it defines (see the module docs of
//! [`equations`](super) for the format).

use super::expr::{Expr, Leaf, is_reserved};
use super::lexer::{Tok, Token, tokenize};
use super::parser::Parser;
use super::syntax_error::{Pos, SyntaxError};
use crate::error::{Error, Result};
use crate::lyapunov::system::GenericRhs;
use crate::scalar::Scalar;
use std::path::Path;

/// A system of ODEs read from an equation file: named variables with initial values,
/// named parameters, and one right-hand side per variable. Implements [`GenericRhs`], so
/// `AdSystem::new(system)` gives it an exact Jacobian.
#[derive(Debug, Clone, PartialEq)]
pub struct EquationSystem {
    variables: Vec<String>,
    initial: Vec<f64>,
    parameters: Vec<String>,
    values: Vec<f64>,
    equations: Vec<Expr>,
}

/// Which `[section]` the lines belong to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Section {
    Parameters,
    Variables,
    Equations,
}

/// A name declared in `[parameters]` or `[variables]`, with where it was declared.
struct Declared {
    pos: Pos,
}

impl EquationSystem {
    /// Parses an equation file's text. Errors carry the line and column of the first problem.
    pub fn parse(text: &str) -> std::result::Result<Self, SyntaxError> {
        Builder::default().run(text)
    }

    /// Reads and parses the equation file at `path`; errors read `path:line:column: message`.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text).map_err(|e| e.into_error(&path.display().to_string()))
    }

    /// The initial values of the variables, in declaration order.
    pub fn initial_state(&self) -> Vec<f64> {
        self.initial.clone()
    }

    /// Names of the parameters, in declaration order.
    pub fn parameter_names(&self) -> &[String] {
        &self.parameters
    }

    /// The value of parameter `name`, if there is one.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        let i = self.parameters.iter().position(|p| p == name)?;
        Some(self.values[i])
    }

    /// Changes parameter `name` (for sweeps). Only the equations see the change: values
    /// computed from it when the file was read (other parameters, initial values) keep theirs.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        let Some(i) = self.parameters.iter().position(|p| p == name) else {
            return Err(Error::input(
                "parameter",
                format!(
                    "no parameter '{name}' (the file defines: {})",
                    self.parameters.join(", ")
                ),
            ));
        };
        if !value.is_finite() {
            return Err(Error::input(name, format!("value {value} is not finite")));
        }
        self.values[i] = value;
        Ok(())
    }
}

impl GenericRhs for EquationSystem {
    type Workspace<T: Scalar> = ();
    fn workspace<T: Scalar>(&self) {}
    fn dim(&self) -> usize {
        self.variables.len()
    }
    fn state_names(&self) -> Vec<String> {
        self.variables.clone()
    }
    fn eval<T: Scalar>(
        &self,
        t: f64,
        x: &[T],
        dx: &mut [T],
        _ws: &mut (),
    ) -> std::result::Result<(), String> {
        for (d, e) in dx.iter_mut().zip(&self.equations) {
            *d = e.eval(t, x, &self.values);
        }
        Ok(())
    }
}

/// State of the line-by-line reading.
#[derive(Default)]
struct Builder {
    section: Option<Section>,
    parameters: Vec<(String, f64, Declared)>,
    variables: Vec<(String, f64, Declared)>,
    /// Equations as (variable name, its position, tokens of the right-hand side, end of line).
    equations: Vec<(String, Pos, Vec<Token>, Pos)>,
}

impl Builder {
    fn run(mut self, text: &str) -> std::result::Result<EquationSystem, SyntaxError> {
        let mut last_line = 1;
        for (index, line) in text.lines().enumerate() {
            let line_no = index + 1;
            last_line = line_no;
            let toks = tokenize(line, line_no)?;
            if toks.is_empty() {
                continue;
            }
            let end = Pos {
                line: line_no,
                column: line.chars().count() + 1,
            };
            self.line(toks, end)?;
        }
        self.finish(last_line)
    }

    fn line(&mut self, toks: Vec<Token>, end: Pos) -> std::result::Result<(), SyntaxError> {
        let mut p = Parser::new(&toks, end);
        if p.peek().is_some_and(|t| t.tok == Tok::LBracket) {
            p.next();
            let section = match p.next() {
                Some(Token {
                    tok: Tok::Ident(name),
                    pos,
                }) => match name.as_str() {
                    "parameters" => Section::Parameters,
                    "variables" => Section::Variables,
                    "equations" => Section::Equations,
                    other => {
                        return Err(SyntaxError::at(
                            *pos,
                            format!(
                                "unknown section [{other}] (expected [parameters], [variables] \
                                 or [equations])"
                            ),
                        ));
                    }
                },
                _ => {
                    return Err(SyntaxError::at(
                        toks[0].pos,
                        "expected a section name after '['",
                    ));
                }
            };
            p.expect(&Tok::RBracket, "']'")?;
            p.expect_end()?;
            self.section = Some(section);
            return Ok(());
        }
        let Some(section) = self.section else {
            return Err(SyntaxError::at(
                toks[0].pos,
                "expected a section header ([parameters], [variables] or [equations]) first",
            ));
        };
        let (name, pos) = match p.next() {
            Some(Token {
                tok: Tok::Ident(name),
                pos,
            }) => (name.clone(), *pos),
            Some(t) => {
                return Err(SyntaxError::at(
                    t.pos,
                    format!("expected a name, found {}", t.tok.describe()),
                ));
            }
            None => return Err(p.unexpected("a name")),
        };
        match section {
            Section::Parameters | Section::Variables => {
                self.check_new_name(&name, pos)?;
                p.expect(&Tok::Equals, "'=' and a value")?;
                let value = self.constant(&mut p)?;
                let entry = (name, value, Declared { pos });
                if section == Section::Parameters {
                    self.parameters.push(entry);
                } else {
                    self.variables.push(entry);
                }
            }
            Section::Equations => {
                p.expect(&Tok::Prime, &format!("an apostrophe, as in {name}' = ..."))?;
                p.expect(&Tok::Equals, "'='")?;
                if p.peek().is_none() {
                    return Err(p.unexpected("an expression"));
                }
                let rest = toks[p.index()..].to_vec();
                self.equations.push((name, pos, rest, end));
            }
        }
        Ok(())
    }

    /// A constant expression (numbers, pi, e, parameters defined above) ending the line.
    fn constant(&self, p: &mut Parser) -> std::result::Result<f64, SyntaxError> {
        let at = p.pos();
        let ast = p.expression()?;
        p.expect_end()?;
        let lookup = |n: &str| -> std::result::Result<Leaf, String> {
            if let Some((_, v, _)) = self.parameters.iter().find(|(p, _, _)| p == n) {
                return Ok(Leaf::Const(*v));
            }
            if n == "t" || self.variables.iter().any(|(v, _, _)| v == n) {
                return Err(format!(
                    "'{n}' is not a constant: values may use numbers, pi, e and parameters \
                     defined above"
                ));
            }
            Err(format!(
                "unknown identifier '{n}' (parameters must be defined before they are used)"
            ))
        };
        let value = Expr::resolve(&ast, &lookup)?.eval::<f64>(0.0, &[], &[]);
        if !value.is_finite() {
            return Err(SyntaxError::at(
                at,
                format!("value is not finite ({value})"),
            ));
        }
        Ok(value)
    }

    fn check_new_name(&self, name: &str, pos: Pos) -> std::result::Result<(), SyntaxError> {
        if is_reserved(name) {
            return Err(SyntaxError::at(
                pos,
                format!("'{name}' is reserved (t, pi, e and function names cannot be redefined)"),
            ));
        }
        let earlier = self
            .parameters
            .iter()
            .chain(&self.variables)
            .find(|(n, _, _)| n == name);
        if let Some((_, _, d)) = earlier {
            return Err(SyntaxError::at(
                pos,
                format!(
                    "duplicate name '{name}' (first defined on line {})",
                    d.pos.line
                ),
            ));
        }
        Ok(())
    }

    fn finish(self, last_line: usize) -> std::result::Result<EquationSystem, SyntaxError> {
        if self.variables.is_empty() {
            return Err(SyntaxError::at(
                Pos {
                    line: last_line,
                    column: 1,
                },
                "no variables declared (add a [variables] section with name = initial value)",
            ));
        }
        let var_index = |n: &str| self.variables.iter().position(|(v, _, _)| v == n);
        let lookup = |n: &str| -> std::result::Result<Leaf, String> {
            if n == "t" {
                return Ok(Leaf::Time);
            }
            if let Some(i) = var_index(n) {
                return Ok(Leaf::Var(i));
            }
            if let Some(i) = self.parameters.iter().position(|(p, _, _)| p == n) {
                return Ok(Leaf::Param(i));
            }
            Err(format!("unknown identifier '{n}'"))
        };
        let mut equations: Vec<Option<(Expr, Pos)>> = vec![None; self.variables.len()];
        for (name, pos, toks, end) in &self.equations {
            let Some(i) = var_index(name) else {
                let what = if self.parameters.iter().any(|(p, _, _)| p == name) {
                    "a parameter, not a variable"
                } else {
                    "not a declared variable"
                };
                return Err(SyntaxError::at(
                    *pos,
                    format!("equation for '{name}', which is {what}"),
                ));
            };
            if let Some((_, first)) = &equations[i] {
                return Err(SyntaxError::at(
                    *pos,
                    format!(
                        "duplicate equation for '{name}' (first on line {})",
                        first.line
                    ),
                ));
            }
            let mut p = Parser::new(toks, *end);
            let ast = p.expression()?;
            p.expect_end()?;
            equations[i] = Some((Expr::resolve(&ast, &lookup)?, *pos));
        }
        let mut exprs = Vec::with_capacity(equations.len());
        for (eq, (name, _, d)) in equations.into_iter().zip(&self.variables) {
            match eq {
                Some((e, _)) => exprs.push(e),
                None => {
                    return Err(SyntaxError::at(
                        d.pos,
                        format!(
                            "variable '{name}' has no equation (add {name}' = ... under [equations])"
                        ),
                    ));
                }
            }
        }
        Ok(EquationSystem {
            variables: self.variables.iter().map(|(n, _, _)| n.clone()).collect(),
            initial: self.variables.iter().map(|(_, v, _)| *v).collect(),
            parameters: self.parameters.iter().map(|(n, _, _)| n.clone()).collect(),
            values: self.parameters.iter().map(|(_, v, _)| *v).collect(),
            equations: exprs,
        })
    }
}
