//! A reader for the plain form printed by [`Arena::to_plain`], so printing round-trips.
//!
//! Grammar (usual precedence; `^` binds tighter than unary minus, so `-x^2 = -(x^2)`):
//!
//! ```text
//! sum     := product (("+" | "-") product)*
//! product := "-"? unary (("*" | "/") unary)*
//! unary   := "-" unary | power
//! power   := primary ("^" ("-"? integer | "(" "-"? integer ")"))?
//! primary := number | name | ("sin" | "cos" | "sqrt") "(" sum ")" | "(" sum ")"
//! ```
//!
//! Numbers are read exactly: `0.25` is the rational `1/4`, `1e-3` is `1/1000`. Unknown
//! names become symbols.

use super::{Arena, ExprError, ExprId, Rational};

impl Arena {
    /// Parse plain math into this arena (see the module documentation for the grammar).
    /// Errors name the 1-based character column and what was expected there.
    pub fn parse(&mut self, text: &str) -> Result<ExprId, ExprError> {
        let mut p = Parser {
            arena: self,
            chars: text.chars().collect(),
            pos: 0,
        };
        let e = p.sum()?;
        p.skip_space();
        if p.pos < p.chars.len() {
            return Err(p.error("an operator or the end of the expression"));
        }
        Ok(e)
    }
}

struct Parser<'a> {
    arena: &'a mut Arena,
    chars: Vec<char>,
    pos: usize,
}

impl Parser<'_> {
    fn error(&self, expected: &str) -> ExprError {
        let found = match self.chars.get(self.pos) {
            Some(c) => format!("`{c}`"),
            None => "the end of the input".to_owned(),
        };
        ExprError::Parse {
            column: self.pos + 1,
            message: format!("expected {expected}, found {found}"),
        }
    }

    fn skip_space(&mut self) {
        while self.chars.get(self.pos).is_some_and(|c| c.is_whitespace()) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.chars.get(self.pos).copied()
    }

    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char) -> Result<(), ExprError> {
        if self.eat(c) {
            Ok(())
        } else {
            Err(self.error(&format!("`{c}`")))
        }
    }

    fn sum(&mut self) -> Result<ExprId, ExprError> {
        let mut terms = vec![self.product()?];
        loop {
            if self.eat('+') {
                terms.push(self.product()?);
            } else if self.eat('-') {
                let t = self.product()?;
                terms.push(self.arena.neg(t));
            } else {
                return Ok(self.arena.sum(&terms));
            }
        }
    }

    /// A whole chain `a*b/c*d` is built as one n-ary product, so that `3*(a + b)*y` is
    /// not first distributed into `3*a + 3*b` (what the pairwise `3*(a + b)` would do).
    /// A leading minus belongs to the whole chain (`-a*b = (-1)*a*b`), for the same reason.
    fn product(&mut self) -> Result<ExprId, ExprError> {
        let mut factors = Vec::new();
        if self.eat('-') {
            factors.push(self.arena.int(-1));
        }
        factors.push(self.unary()?);
        loop {
            if self.eat('*') {
                factors.push(self.unary()?);
            } else if self.eat('/') {
                let f = self.unary()?;
                factors.push(self.arena.pow(f, -1));
            } else {
                return Ok(self.arena.product(&factors));
            }
        }
    }

    fn unary(&mut self) -> Result<ExprId, ExprError> {
        if self.eat('-') {
            let u = self.unary()?;
            return Ok(self.arena.neg(u));
        }
        self.power()
    }

    fn power(&mut self) -> Result<ExprId, ExprError> {
        let base = self.primary()?;
        if !self.eat('^') {
            return Ok(base);
        }
        let parenthesized = self.eat('(');
        let negative = self.eat('-');
        self.skip_space();
        let start = self.pos;
        while self.chars.get(self.pos).is_some_and(|c| c.is_ascii_digit()) {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(self.error("an integer exponent"));
        }
        let digits: String = self.chars[start..self.pos].iter().collect();
        let mut e: i32 = digits.parse().map_err(|_| ExprError::ExponentOverflow)?;
        if negative {
            e = -e;
        }
        if parenthesized {
            self.expect(')')?;
        }
        Ok(self.arena.pow(base, e))
    }

    fn primary(&mut self) -> Result<ExprId, ExprError> {
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                let e = self.sum()?;
                self.expect(')')?;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => {
                let start = self.pos;
                while self
                    .chars
                    .get(self.pos)
                    .is_some_and(|c| c.is_alphanumeric() || *c == '_')
                {
                    self.pos += 1;
                }
                let name: String = self.chars[start..self.pos].iter().collect();
                if self.peek() == Some('(') {
                    let column = start + 1;
                    self.pos += 1;
                    let arg = self.sum()?;
                    self.expect(')')?;
                    return match name.as_str() {
                        "sin" => Ok(self.arena.sin(arg)),
                        "cos" => Ok(self.arena.cos(arg)),
                        "sqrt" => Ok(self.arena.sqrt(arg)),
                        _ => Err(ExprError::Parse {
                            column,
                            message: format!(
                                "unknown function `{name}` (expected sin, cos or sqrt)"
                            ),
                        }),
                    };
                }
                Ok(self.arena.symbol(&name))
            }
            _ => Err(self.error("a number, a name or `(`")),
        }
    }

    /// An exact decimal: digits, optional fraction, optional exponent.
    fn number(&mut self) -> Result<ExprId, ExprError> {
        let start = self.pos;
        let digits = |p: &mut Self| {
            let s = p.pos;
            while p.chars.get(p.pos).is_some_and(|c| c.is_ascii_digit()) {
                p.pos += 1;
            }
            p.chars[s..p.pos].iter().collect::<String>()
        };
        let int_part = digits(self);
        let mut frac_part = String::new();
        if self.chars.get(self.pos) == Some(&'.') {
            self.pos += 1;
            frac_part = digits(self);
        }
        if int_part.is_empty() && frac_part.is_empty() {
            self.pos = start;
            return Err(self.error("a number"));
        }
        let mut exp: i64 = 0;
        if matches!(self.chars.get(self.pos), Some('e') | Some('E')) {
            let save = self.pos;
            self.pos += 1;
            let sign = match self.chars.get(self.pos) {
                Some('-') => {
                    self.pos += 1;
                    -1
                }
                Some('+') => {
                    self.pos += 1;
                    1
                }
                _ => 1,
            };
            let e = digits(self);
            if e.is_empty() {
                self.pos = save;
                return Err(self.error("exponent digits"));
            }
            exp = sign * e.parse::<i64>().map_err(|_| ExprError::ExponentOverflow)?;
        }
        let overflow = ExprError::Overflow {
            operation: "reading a number",
        };
        let mantissa: i128 = format!("{int_part}{frac_part}")
            .parse()
            .map_err(|_| overflow.clone())?;
        let scale = exp - frac_part.len() as i64;
        let ten = Rational::integer(10);
        let factor = ten.checked_pow(i32::try_from(scale).map_err(|_| overflow.clone())?)?;
        let value = Rational::new(mantissa, 1)?.checked_mul(&factor)?;
        Ok(self.arena.constant(value))
    }
}
