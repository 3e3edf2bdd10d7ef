//! Splits one line of an equation file into tokens, each with its position.
//! `#` starts a comment; `−` (U+2212) is read as a minus sign and `**` as `^`.

use super::syntax_error::{Pos, SyntaxError};

/// A token of the equation language.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Num(f64),
    Ident(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LParen,
    RParen,
    Comma,
    Prime,
    Equals,
    LBracket,
    RBracket,
}

impl Tok {
    /// How the token reads in an error message.
    pub fn describe(&self) -> String {
        match self {
            Tok::Num(v) => format!("number {v}"),
            Tok::Ident(s) => format!("'{s}'"),
            Tok::Plus => "'+'".into(),
            Tok::Minus => "'-'".into(),
            Tok::Star => "'*'".into(),
            Tok::Slash => "'/'".into(),
            Tok::Caret => "'^'".into(),
            Tok::LParen => "'('".into(),
            Tok::RParen => "')'".into(),
            Tok::Comma => "','".into(),
            Tok::Prime => "'''".into(),
            Tok::Equals => "'='".into(),
            Tok::LBracket => "'['".into(),
            Tok::RBracket => "']'".into(),
        }
    }
}

/// A token and where it starts.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Token {
    pub tok: Tok,
    pub pos: Pos,
}

/// Tokens of line `line` (1-based), up to a `#` comment.
pub(super) fn tokenize(text: &str, line: usize) -> Result<Vec<Token>, SyntaxError> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let pos = Pos {
            line,
            column: i + 1,
        };
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        if c == '#' {
            break;
        }
        if c.is_ascii_digit() || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit)) {
            let (value, next) = number(&chars, i, pos)?;
            out.push(Token {
                tok: Tok::Num(value),
                pos,
            });
            i = next;
            continue;
        }
        if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Token {
                tok: Tok::Ident(chars[start..i].iter().collect()),
                pos,
            });
            continue;
        }
        let tok = match c {
            '+' => Tok::Plus,
            '-' | '\u{2212}' => Tok::Minus,
            '*' if chars.get(i + 1) == Some(&'*') => {
                i += 1;
                Tok::Caret
            }
            '*' | '\u{00d7}' | '\u{22c5}' => Tok::Star,
            '/' => Tok::Slash,
            '^' => Tok::Caret,
            '(' => Tok::LParen,
            ')' => Tok::RParen,
            ',' => Tok::Comma,
            '\'' => Tok::Prime,
            '=' => Tok::Equals,
            '[' => Tok::LBracket,
            ']' => Tok::RBracket,
            other => {
                return Err(SyntaxError::at(
                    pos,
                    format!("unexpected character '{other}'"),
                ));
            }
        };
        out.push(Token { tok, pos });
        i += 1;
    }
    Ok(out)
}

/// Reads `digits [. digits] [(e|E) [+|-] digits]` from `start`; returns the value and the
/// index after it.
fn number(chars: &[char], start: usize, pos: Pos) -> Result<(f64, usize), SyntaxError> {
    let mut i = start;
    let digits = |i: &mut usize| {
        while *i < chars.len() && chars[*i].is_ascii_digit() {
            *i += 1;
        }
    };
    digits(&mut i);
    if i < chars.len() && chars[i] == '.' {
        i += 1;
        digits(&mut i);
    }
    if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
        let mut j = i + 1;
        if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
            j += 1;
        }
        if j < chars.len() && chars[j].is_ascii_digit() {
            i = j;
            digits(&mut i);
        }
    }
    let text: String = chars[start..i].iter().collect();
    let value: f64 = text
        .parse()
        .map_err(|_| SyntaxError::at(pos, format!("malformed number '{text}'")))?;
    if !value.is_finite() {
        return Err(SyntaxError::at(
            pos,
            format!("number '{text}' is out of range"),
        ));
    }
    if i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == '.') {
        return Err(SyntaxError::at(
            Pos {
                line: pos.line,
                column: i + 1,
            },
            format!(
                "unexpected '{}' after number '{text}' (write '*' for a product)",
                chars[i]
            ),
        ));
    }
    Ok((value, i))
}
