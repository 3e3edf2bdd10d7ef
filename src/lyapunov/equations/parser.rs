//! A Pratt (precedence-climbing) parser from tokens to an expression tree with names still
//! unresolved. Precedence, loosest first: `+ −` (left), `* /` (left), unary `−`/`+`,
//! `^` (right; so `−x^2 = −(x^2)` and `2^3^2 = 2^9`), then function calls and parentheses.

use super::lexer::{Tok, Token};
use super::syntax_error::{Pos, SyntaxError};

/// Binary operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

/// An expression as written, names not yet looked up.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Ast {
    Num(f64),
    Name(String, Pos),
    Neg(Box<Ast>),
    Bin(BinOp, Box<Ast>, Box<Ast>),
    Call(String, Pos, Vec<Ast>),
}

/// Deepest nesting accepted (of parentheses and prefix operators while parsing, and of the
/// resulting tree), so that a hostile file cannot overflow the stack when the tree is
/// parsed, resolved, evaluated or dropped.
const MAX_DEPTH: usize = 500;

/// Binding power of the prefix operators: above `*`, below `^`.
const PREFIX_BP: u8 = 5;

/// A cursor over the tokens of one line.
pub(super) struct Parser<'a> {
    toks: &'a [Token],
    i: usize,
    end: Pos,
    depth: usize,
}

impl<'a> Parser<'a> {
    /// A parser over `toks`; `end` is the position just past the line (for "end of line").
    pub fn new(toks: &'a [Token], end: Pos) -> Self {
        Parser {
            toks,
            i: 0,
            end,
            depth: 0,
        }
    }

    /// The next token, if any.
    pub fn peek(&self) -> Option<&'a Token> {
        self.toks.get(self.i)
    }

    /// Position of the next token, or the end of the line.
    pub fn pos(&self) -> Pos {
        self.peek().map_or(self.end, |t| t.pos)
    }

    /// Index of the next token.
    pub fn index(&self) -> usize {
        self.i
    }

    /// Consumes and returns the next token.
    pub fn next(&mut self) -> Option<&'a Token> {
        let t = self.toks.get(self.i);
        if t.is_some() {
            self.i += 1;
        }
        t
    }

    /// An error "expected …, found …" at the next token.
    pub fn unexpected(&self, expected: &str) -> SyntaxError {
        let found = self
            .peek()
            .map_or("the end of the line".to_string(), |t| t.tok.describe());
        SyntaxError::at(self.pos(), format!("expected {expected}, found {found}"))
    }

    /// Consumes `tok` or fails with "expected `what`".
    pub fn expect(&mut self, tok: &Tok, what: &str) -> Result<Pos, SyntaxError> {
        match self.peek() {
            Some(t) if &t.tok == tok => {
                self.i += 1;
                Ok(t.pos)
            }
            _ => Err(self.unexpected(what)),
        }
    }

    /// Fails unless every token has been consumed.
    pub fn expect_end(&self) -> Result<(), SyntaxError> {
        match self.peek() {
            None => Ok(()),
            Some(t) if t.tok == Tok::RParen => Err(SyntaxError::at(
                t.pos,
                "unmatched ')' (no '(' is open here)",
            )),
            Some(t) => Err(SyntaxError::at(
                t.pos,
                format!(
                    "unexpected {} after a complete expression (missing operator?)",
                    t.tok.describe()
                ),
            )),
        }
    }

    /// A whole expression.
    pub fn expression(&mut self) -> Result<Ast, SyntaxError> {
        Ok(self.expr_bp(0)?.0)
    }

    /// An expression whose operators bind at least as tightly as `min_bp`, with the depth
    /// of its tree.
    fn expr_bp(&mut self, min_bp: u8) -> Result<(Ast, usize), SyntaxError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(SyntaxError::at(self.pos(), "expression nested too deeply"));
        }
        let (mut lhs, mut lhs_depth) = self.prefix()?;
        while let Some(t) = self.peek() {
            let (op, left_bp, right_bp) = match t.tok {
                Tok::Plus => (BinOp::Add, 1, 2),
                Tok::Minus => (BinOp::Sub, 1, 2),
                Tok::Star => (BinOp::Mul, 3, 4),
                Tok::Slash => (BinOp::Div, 3, 4),
                Tok::Caret => (BinOp::Pow, 8, 7),
                _ => break,
            };
            if left_bp < min_bp {
                break;
            }
            let at = self.pos();
            self.i += 1;
            let (rhs, rhs_depth) = self.expr_bp(right_bp)?;
            lhs = Ast::Bin(op, Box::new(lhs), Box::new(rhs));
            lhs_depth = lhs_depth.max(rhs_depth) + 1;
            if lhs_depth > MAX_DEPTH {
                return Err(SyntaxError::at(
                    at,
                    "expression nested too deeply (split it with a parameter or shorten it)",
                ));
            }
        }
        self.depth -= 1;
        Ok((lhs, lhs_depth))
    }

    /// A number, name, call, parenthesised expression or prefix operation, with its depth.
    fn prefix(&mut self) -> Result<(Ast, usize), SyntaxError> {
        let Some(t) = self.peek() else {
            return Err(self.unexpected("an expression"));
        };
        match &t.tok {
            Tok::Num(v) => {
                self.i += 1;
                Ok((Ast::Num(*v), 1))
            }
            Tok::Minus => {
                self.i += 1;
                let (a, d) = self.expr_bp(PREFIX_BP)?;
                Ok((Ast::Neg(Box::new(a)), d + 1))
            }
            Tok::Plus => {
                self.i += 1;
                self.expr_bp(PREFIX_BP)
            }
            Tok::LParen => {
                self.i += 1;
                let inner = self.expr_bp(0)?;
                self.close_paren(t.pos)?;
                Ok(inner)
            }
            Tok::Ident(name) => {
                self.i += 1;
                if self.peek().is_some_and(|n| n.tok == Tok::LParen) {
                    let open = self.pos();
                    self.i += 1;
                    let mut args = Vec::new();
                    let mut depth = 1;
                    if self.peek().is_some_and(|n| n.tok == Tok::RParen) {
                        self.i += 1;
                    } else {
                        loop {
                            let (a, d) = self.expr_bp(0)?;
                            depth = depth.max(d + 1);
                            args.push(a);
                            if self.peek().is_some_and(|n| n.tok == Tok::Comma) {
                                self.i += 1;
                                continue;
                            }
                            self.close_paren(open)?;
                            break;
                        }
                    }
                    Ok((Ast::Call(name.clone(), t.pos, args), depth))
                } else {
                    Ok((Ast::Name(name.clone(), t.pos), 1))
                }
            }
            _ => Err(self.unexpected("an expression")),
        }
    }

    fn close_paren(&mut self, open: Pos) -> Result<(), SyntaxError> {
        match self.peek() {
            Some(t) if t.tok == Tok::RParen => {
                self.i += 1;
                Ok(())
            }
            other => {
                let found = other.map_or("the end of the line".to_string(), |t| t.tok.describe());
                Err(SyntaxError::at(
                    self.pos(),
                    format!(
                        "missing ')' to close the '(' at column {}, found {found}",
                        open.column
                    ),
                ))
            }
        }
    }
}
