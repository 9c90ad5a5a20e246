//! The small formula language of model files: `"l_B/2"`, `"-(l_h/2)"`, `"m_f + m_h"`.
//!
//! Body masses, inertias, centre-of-mass locations, joint origins and point locations may be
//! written as formulas over the model's parameters. Grammar (usual precedence, `^` binds
//! tightest and takes an integer exponent):
//!
//! ```text
//! sum     := product (("+" | "-") product)*
//! product := unary (("*" | "/") unary)*
//! unary   := "-" unary | power
//! power   := atom ("^" "-"? integer)?
//! atom    := number | parameter | ("sin" | "cos" | "sqrt") "(" sum ")" | "(" sum ")"
//! ```
//!
//! Numbers are decimal (`2`, `0.5`, `1e-3`) and are kept exact (`0.5` is the rational `1/2`).
//! Parsing also infers the physical [`Dimension`] of the formula, so that `mass = "l_B"` is
//! rejected. The parsed tree is then built into the expression arena by the model loader.

use crate::expr::{Arena, ExprError, ExprId, SymbolId};
use crate::units::Dimension;

/// An exact rational constant `num / den` as written in a formula (`den > 0`, not reduced).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Number {
    pub num: i128,
    pub den: i128,
}

/// A parsed formula. Parameters are referred to by their index in the model's parameter list.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Formula {
    Number(Number),
    Param(usize),
    Neg(Box<Formula>),
    Add(Box<Formula>, Box<Formula>),
    Sub(Box<Formula>, Box<Formula>),
    Mul(Box<Formula>, Box<Formula>),
    Div(Box<Formula>, Box<Formula>),
    Pow(Box<Formula>, i32),
    Sin(Box<Formula>),
    Cos(Box<Formula>),
    Sqrt(Box<Formula>),
}

impl Formula {
    /// The constant zero.
    pub fn zero() -> Formula {
        Formula::Number(Number { num: 0, den: 1 })
    }

    /// The formula as an arena expression, parameter `i` being the symbol `params[i]`.
    /// Exact-arithmetic failures (e.g. a division by the constant zero) are recorded in the
    /// arena; see [`Arena::check`].
    pub fn build(&self, arena: &mut Arena, params: &[SymbolId]) -> Result<ExprId, ExprError> {
        Ok(match self {
            Formula::Number(n) => arena.rational(n.num, n.den)?,
            Formula::Param(i) => arena.symbol_expr(params[*i]),
            Formula::Neg(a) => {
                let a = a.build(arena, params)?;
                arena.neg(a)
            }
            Formula::Add(a, b) | Formula::Sub(a, b) | Formula::Mul(a, b) | Formula::Div(a, b) => {
                let x = a.build(arena, params)?;
                let y = b.build(arena, params)?;
                match self {
                    Formula::Add(..) => arena.add(x, y),
                    Formula::Sub(..) => arena.sub(x, y),
                    Formula::Mul(..) => arena.mul(x, y),
                    _ => arena.div(x, y),
                }
            }
            Formula::Pow(a, k) => {
                let a = a.build(arena, params)?;
                arena.pow(a, *k)
            }
            Formula::Sin(a) => {
                let a = a.build(arena, params)?;
                arena.sin(a)
            }
            Formula::Cos(a) => {
                let a = a.build(arena, params)?;
                arena.cos(a)
            }
            Formula::Sqrt(a) => {
                let a = a.build(arena, params)?;
                arena.sqrt(a)
            }
        })
    }
}

/// A parse error: byte offset into the formula text and what was expected there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FormulaError {
    pub offset: usize,
    pub message: String,
}

/// Parse `text`, resolving identifiers with `lookup(name) -> Some((index, dimension))`.
/// Returns the formula and its inferred dimension.
pub fn parse_formula(
    text: &str,
    lookup: &dyn Fn(&str) -> Option<(usize, Dimension)>,
) -> Result<(Formula, Dimension), FormulaError> {
    let mut parser = Parser {
        text,
        pos: 0,
        lookup,
    };
    parser.skip_space();
    if parser.at_end() {
        return Err(parser.error("expected a formula such as \"l_B/2\" or \"0\", found nothing"));
    }
    let result = parser.sum()?;
    parser.skip_space();
    if !parser.at_end() {
        let found = parser.rest().chars().next().unwrap_or(' ');
        return Err(parser.error(&format!(
            "expected an operator (+ - * / ^) or the end of the formula, found `{found}`"
        )));
    }
    Ok(result)
}

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    lookup: &'a dyn Fn(&str) -> Option<(usize, Dimension)>,
}

type Parsed = Result<(Formula, Dimension), FormulaError>;

impl Parser<'_> {
    fn rest(&self) -> &str {
        &self.text[self.pos..]
    }
    fn at_end(&self) -> bool {
        self.pos >= self.text.len()
    }
    fn peek(&self) -> Option<char> {
        self.rest().chars().next()
    }
    fn skip_space(&mut self) {
        while let Some(c) = self.peek() {
            if c.is_whitespace() {
                self.pos += c.len_utf8();
            } else {
                break;
            }
        }
    }
    fn error(&self, message: &str) -> FormulaError {
        FormulaError {
            offset: self.pos,
            message: message.to_string(),
        }
    }
    fn error_at(&self, offset: usize, message: String) -> FormulaError {
        FormulaError { offset, message }
    }
    fn eat(&mut self, c: char) -> bool {
        self.skip_space();
        if self.peek() == Some(c) {
            self.pos += c.len_utf8();
            true
        } else {
            false
        }
    }

    fn sum(&mut self) -> Parsed {
        let (mut acc, dim) = self.product()?;
        loop {
            self.skip_space();
            let start = self.pos;
            let op = match self.peek() {
                Some(c @ ('+' | '-')) => c,
                _ => return Ok((acc, dim)),
            };
            self.pos += 1;
            let (rhs, rhs_dim) = self.product()?;
            if rhs_dim != dim {
                return Err(self.error_at(
                    start,
                    format!(
                        "expected both sides of `{op}` to have the same unit, found {dim} and {rhs_dim}"
                    ),
                ));
            }
            acc = if op == '+' {
                Formula::Add(Box::new(acc), Box::new(rhs))
            } else {
                Formula::Sub(Box::new(acc), Box::new(rhs))
            };
        }
    }

    fn product(&mut self) -> Parsed {
        let (mut acc, mut dim) = self.unary()?;
        loop {
            self.skip_space();
            let op = match self.peek() {
                Some(c @ ('*' | '/')) => c,
                _ => return Ok((acc, dim)),
            };
            self.pos += 1;
            let (rhs, rhs_dim) = self.unary()?;
            if op == '*' {
                acc = Formula::Mul(Box::new(acc), Box::new(rhs));
                dim = dim * rhs_dim;
            } else {
                acc = Formula::Div(Box::new(acc), Box::new(rhs));
                dim = dim / rhs_dim;
            }
        }
    }

    fn unary(&mut self) -> Parsed {
        if self.eat('-') {
            let (inner, dim) = self.unary()?;
            return Ok((Formula::Neg(Box::new(inner)), dim));
        }
        self.power()
    }

    fn power(&mut self) -> Parsed {
        let (base, dim) = self.atom()?;
        if !self.eat('^') {
            return Ok((base, dim));
        }
        self.skip_space();
        let start = self.pos;
        let negative = self.eat('-');
        self.skip_space();
        let digits_start = self.pos;
        while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
            self.pos += 1;
        }
        let digits = &self.text[digits_start..self.pos];
        let value: i32 = digits.parse().map_err(|_| {
            self.error_at(
                start,
                "expected an integer exponent after `^`, e.g. `l_s^2`".to_string(),
            )
        })?;
        let n = if negative { -value } else { value };
        Ok((Formula::Pow(Box::new(base), n), dim.powi(n)))
    }

    fn atom(&mut self) -> Parsed {
        self.skip_space();
        let start = self.pos;
        match self.peek() {
            None => {
                Err(self
                    .error("expected a number, a parameter or `(`, found the end of the formula"))
            }
            Some('(') => {
                self.pos += 1;
                let inner = self.sum()?;
                if !self.eat(')') {
                    return Err(self.error("expected `)`"));
                }
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => {
                while matches!(self.peek(), Some(c) if c.is_alphanumeric() || c == '_') {
                    self.pos += self.peek().map_or(1, char::len_utf8);
                }
                let name = &self.text[start..self.pos];
                if matches!(name, "sin" | "cos" | "sqrt") {
                    if !self.eat('(') {
                        return Err(self.error(&format!("expected `(` after `{name}`")));
                    }
                    let (arg, arg_dim) = self.sum()?;
                    if !self.eat(')') {
                        return Err(self.error("expected `)`"));
                    }
                    return match name {
                        "sqrt" => match arg_dim.sqrt() {
                            Some(d) => Ok((Formula::Sqrt(Box::new(arg)), d)),
                            None => Err(self.error_at(
                                start,
                                format!("expected the argument of `sqrt` to have a unit with even powers, found {arg_dim}"),
                            )),
                        },
                        _ if arg_dim != Dimension::NONE => Err(self.error_at(
                            start,
                            format!("expected the argument of `{name}` to be an angle (unit rad or 1), found {arg_dim}"),
                        )),
                        "sin" => Ok((Formula::Sin(Box::new(arg)), Dimension::NONE)),
                        _ => Ok((Formula::Cos(Box::new(arg)), Dimension::NONE)),
                    };
                }
                match (self.lookup)(name) {
                    Some((index, dim)) => Ok((Formula::Param(index), dim)),
                    None => Err(self.error_at(
                        start,
                        format!("expected a parameter declared in [parameters], found undefined symbol `{name}`"),
                    )),
                }
            }
            Some(c) => Err(self.error(&format!(
                "expected a number, a parameter or `(`, found `{c}`"
            ))),
        }
    }

    /// A decimal literal, kept exact: `12`, `0.25`, `.5`, `1e-3`, `2.5E2`.
    fn number(&mut self) -> Parsed {
        let start = self.pos;
        let mut mantissa: i128 = 0;
        let mut scale: i32 = 0;
        let mut digits = 0usize;
        let mut seen_point = false;
        let overflow =
            |p: &Self| p.error_at(start, "expected a number of at most 30 digits".to_string());
        while let Some(c) = self.peek() {
            if c.is_ascii_digit() {
                mantissa = mantissa
                    .checked_mul(10)
                    .and_then(|m| m.checked_add(i128::from(c as u8 - b'0')))
                    .ok_or_else(|| overflow(self))?;
                digits += 1;
                if seen_point {
                    scale -= 1;
                }
                self.pos += 1;
            } else if c == '.' && !seen_point {
                seen_point = true;
                self.pos += 1;
            } else {
                break;
            }
        }
        if digits == 0 {
            return Err(self.error_at(start, "expected digits in the number".to_string()));
        }
        if matches!(self.peek(), Some('e' | 'E')) {
            self.pos += 1;
            let negative = if self.peek() == Some('-') {
                self.pos += 1;
                true
            } else {
                if self.peek() == Some('+') {
                    self.pos += 1;
                }
                false
            };
            let exp_start = self.pos;
            while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
                self.pos += 1;
            }
            let exp: i32 = self.text[exp_start..self.pos].parse().map_err(|_| {
                self.error_at(
                    exp_start,
                    "expected the digits of an exponent after `e`".to_string(),
                )
            })?;
            scale += if negative { -exp } else { exp };
        }
        let mut num = mantissa;
        let mut den: i128 = 1;
        if scale > 0 {
            for _ in 0..scale {
                num = num.checked_mul(10).ok_or_else(|| overflow(self))?;
            }
        } else {
            for _ in 0..(-scale) {
                den = den.checked_mul(10).ok_or_else(|| overflow(self))?;
            }
        }
        Ok((Formula::Number(Number { num, den }), Dimension::NONE))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lookup(name: &str) -> Option<(usize, Dimension)> {
        match name {
            "l_B" => Some((0, Dimension::LENGTH)),
            "m_f" => Some((1, Dimension::MASS)),
            "phi" => Some((2, Dimension::NONE)),
            _ => None,
        }
    }

    fn parse(text: &str) -> Result<(Formula, Dimension), FormulaError> {
        parse_formula(text, &lookup)
    }

    fn num(num: i128, den: i128) -> Box<Formula> {
        Box::new(Formula::Number(Number { num, den }))
    }

    #[test]
    fn parses_with_precedence_and_exact_numbers() {
        let (f, d) = parse("l_B/2").unwrap();
        assert_eq!(f, Formula::Div(Box::new(Formula::Param(0)), num(2, 1)));
        assert_eq!(d, Dimension::LENGTH);
        let (f, d) = parse(" -0.25 * l_B ").unwrap();
        assert_eq!(
            f,
            Formula::Mul(
                Box::new(Formula::Neg(num(25, 100))),
                Box::new(Formula::Param(0))
            )
        );
        assert_eq!(d, Dimension::LENGTH);
        let (f, d) = parse("m_f*l_B^2 + m_f*(l_B/2)^2").unwrap();
        assert_eq!(d, Dimension::INERTIA);
        assert!(matches!(f, Formula::Add(_, _)));
        let (f, _) = parse("1e-3").unwrap();
        assert_eq!(f, Formula::Number(Number { num: 1, den: 1000 }));
        // `-` binds tighter than `^` only from the outside: -x^2 is -(x^2).
        let (f, _) = parse("-l_B^2").unwrap();
        assert_eq!(
            f,
            Formula::Neg(Box::new(Formula::Pow(Box::new(Formula::Param(0)), 2)))
        );
        let (_, d) = parse("l_B * cos(phi) - sqrt(l_B^2)").unwrap();
        assert_eq!(d, Dimension::LENGTH);
    }

    #[test]
    fn reports_position_and_expectation() {
        let e = parse("l_B / 2 + x_q").unwrap_err();
        assert_eq!(e.offset, 10);
        assert!(
            e.message.contains("undefined symbol `x_q`"),
            "{}",
            e.message
        );
        let e = parse("l_B + m_f").unwrap_err();
        assert_eq!(e.offset, 4);
        assert!(e.message.contains("same unit"), "{}", e.message);
        let e = parse("(l_B").unwrap_err();
        assert!(e.message.contains("expected `)`"));
        let e = parse("l_B ^ x").unwrap_err();
        assert!(e.message.contains("integer exponent"));
        let e = parse("sin(l_B)").unwrap_err();
        assert!(e.message.contains("angle"));
        let e = parse("l_B 2").unwrap_err();
        assert_eq!(e.offset, 4);
        assert!(parse("").is_err());
        assert!(parse("#").is_err());
    }
}
