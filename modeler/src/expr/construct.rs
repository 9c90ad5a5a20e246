//! Constructors with light simplification: constant folding, identities (`x+0`, `x*1`,
//! `x*0`, `x^0`, `x^1`), flattening and sorting of commutative operands, collection of like
//! terms (`2x + 3x = 5x`) and like factors (`x * x^2 = x^3`), distribution of a rational
//! factor over a sum (`-(a+b) = -a - b`), and the odd/even symmetry of sine and cosine.
//! Everything here is an exact identity (for `x*x^-1 = 1` and `(x^-1)^-1 = x`, wherever `x`
//! is nonzero; for `sqrt(x)^2 = x`, wherever `sqrt(x)` is real).

use std::collections::BTreeMap;

use super::{Arena, ExprError, ExprId, Node, Rational};

impl Arena {
    /// The constant 0.
    pub fn zero(&self) -> ExprId {
        ExprId(0)
    }

    /// The constant 1.
    pub fn one(&self) -> ExprId {
        ExprId(1)
    }

    /// An exact rational constant.
    pub fn constant(&mut self, value: Rational) -> ExprId {
        self.intern(Node::Const(value))
    }

    /// An integer constant.
    pub fn int(&mut self, value: i64) -> ExprId {
        self.constant(Rational::integer(value))
    }

    /// The constant `num / den`; errors on `den == 0`.
    pub fn rational(&mut self, num: i128, den: i128) -> Result<ExprId, ExprError> {
        Ok(self.constant(Rational::new(num, den)?))
    }

    /// `a + b`.
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sum(&[a, b])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.sum(&[a, nb])
    }

    /// `-a`.
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        self.scale(Rational::MINUS_ONE, a)
    }

    /// `a * b`.
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.product(&[a, b])
    }

    /// `c * a` for a rational `c`.
    pub fn scale(&mut self, c: Rational, a: ExprId) -> ExprId {
        let k = self.constant(c);
        self.product(&[k, a])
    }

    /// `a / b`, i.e. `a * b^-1`. Dividing by the constant zero records
    /// [`ExprError::DivisionByZero`] (see [`Arena::check`]).
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let r = self.pow(b, -1);
        self.product(&[a, r])
    }

    /// `a^2`.
    pub fn square(&mut self, a: ExprId) -> ExprId {
        self.pow(a, 2)
    }

    /// The sum of `terms` (0 for none).
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
        match self.try_sum(terms) {
            Ok(id) => id,
            Err(e) => {
                self.record(e);
                self.raw_nary(terms, true)
            }
        }
    }

    /// The product of `factors` (1 for none).
    pub fn product(&mut self, factors: &[ExprId]) -> ExprId {
        match self.try_product(factors) {
            Ok(id) => id,
            Err(e) => {
                self.record(e);
                self.raw_nary(factors, false)
            }
        }
    }

    /// `base^exp` for an integer exponent.
    pub fn pow(&mut self, base: ExprId, exp: i32) -> ExprId {
        match self.try_pow(base, exp) {
            Ok(id) => id,
            Err(e) => {
                self.record(e);
                self.intern(Node::Pow(base, exp))
            }
        }
    }

    /// `sin(a)` (radians). `sin(0) = 0`, `sin(-x) = -sin(x)`.
    pub fn sin(&mut self, a: ExprId) -> ExprId {
        if self.is_zero(a) {
            return self.zero();
        }
        if let Some(pos) = self.negated_if_negative(a) {
            let s = self.intern(Node::Sin(pos));
            return self.neg(s);
        }
        self.intern(Node::Sin(a))
    }

    /// `cos(a)` (radians). `cos(0) = 1`, `cos(-x) = cos(x)`.
    pub fn cos(&mut self, a: ExprId) -> ExprId {
        if self.is_zero(a) {
            return self.one();
        }
        if let Some(pos) = self.negated_if_negative(a) {
            return self.intern(Node::Cos(pos));
        }
        self.intern(Node::Cos(a))
    }

    /// The principal square root. Exact for constants that are squares of rationals;
    /// the square root of a negative constant records [`ExprError::NegativeSqrt`].
    pub fn sqrt(&mut self, a: ExprId) -> ExprId {
        if let Some(c) = self.as_const(a) {
            if c.is_negative() {
                self.record(ExprError::NegativeSqrt { value: c });
            } else if let Some(r) = c.exact_sqrt() {
                return self.constant(r);
            }
        }
        self.intern(Node::Sqrt(a))
    }

    /// If `a` has a negative leading rational factor (a negative constant, or a product
    /// whose coefficient is negative), return `-a`.
    fn negated_if_negative(&mut self, a: ExprId) -> Option<ExprId> {
        let negative = match self.node(a) {
            Node::Const(c) => c.is_negative(),
            Node::Mul(ops) => self.as_const(ops[0]).is_some_and(|c| c.is_negative()),
            _ => false,
        };
        negative.then(|| self.neg(a))
    }

    /// An unsimplified n-ary node, used only after an arithmetic error was recorded.
    fn raw_nary(&mut self, ops: &[ExprId], is_add: bool) -> ExprId {
        match ops.len() {
            0 => {
                if is_add {
                    self.zero()
                } else {
                    self.one()
                }
            }
            1 => ops[0],
            _ => {
                let mut ops = ops.to_vec();
                ops.sort_unstable();
                let ops = ops.into_boxed_slice();
                self.intern(if is_add {
                    Node::Add(ops)
                } else {
                    Node::Mul(ops)
                })
            }
        }
    }

    /// Split a term into its rational coefficient and its non-constant factors.
    fn split_coefficient(&self, term: ExprId) -> (Rational, Vec<ExprId>) {
        match self.node(term) {
            Node::Const(c) => (*c, Vec::new()),
            Node::Mul(ops) => match self.as_const(ops[0]) {
                Some(c) => (c, ops[1..].to_vec()),
                None => (Rational::ONE, ops.to_vec()),
            },
            _ => (Rational::ONE, vec![term]),
        }
    }

    fn try_sum(&mut self, terms: &[ExprId]) -> Result<ExprId, ExprError> {
        let mut constant = Rational::ZERO;
        // Non-constant part (sorted factor list) -> accumulated coefficient.
        let mut like: BTreeMap<Vec<ExprId>, Rational> = BTreeMap::new();
        let mut flat: Vec<ExprId> = Vec::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Add(ops) => flat.extend(ops.iter().copied()),
                _ => flat.push(t),
            }
        }
        for t in flat {
            let (c, rest) = self.split_coefficient(t);
            if rest.is_empty() {
                constant = constant.checked_add(&c)?;
            } else {
                let slot = like.entry(rest).or_insert(Rational::ZERO);
                *slot = slot.checked_add(&c)?;
            }
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(like.len() + 1);
        for (rest, c) in like {
            if c.is_zero() {
                continue;
            }
            out.push(self.term_from_parts(c, rest));
        }
        out.sort_unstable();
        if !constant.is_zero() {
            let k = self.constant(constant);
            out.insert(0, k);
        }
        Ok(match out.len() {
            0 => self.zero(),
            1 => out[0],
            _ => self.intern(Node::Add(out.into_boxed_slice())),
        })
    }

    /// `c * f1 * ... * fn` from a coefficient and sorted, already merged factors.
    fn term_from_parts(&mut self, c: Rational, rest: Vec<ExprId>) -> ExprId {
        if c.is_one() && rest.len() == 1 {
            return rest[0];
        }
        let mut ops = Vec::with_capacity(rest.len() + 1);
        if !c.is_one() {
            ops.push(self.constant(c));
        }
        ops.extend(rest);
        self.intern(Node::Mul(ops.into_boxed_slice()))
    }

    fn try_product(&mut self, factors: &[ExprId]) -> Result<ExprId, ExprError> {
        let mut coefficient = Rational::ONE;
        let mut exps: BTreeMap<ExprId, i64> = BTreeMap::new();
        let mut flat: Vec<ExprId> = Vec::with_capacity(factors.len());
        for &f in factors {
            match self.node(f) {
                Node::Mul(ops) => flat.extend(ops.iter().copied()),
                _ => flat.push(f),
            }
        }
        for f in flat {
            match self.node(f) {
                Node::Const(c) => coefficient = coefficient.checked_mul(c)?,
                Node::Pow(b, e) => *exps.entry(*b).or_insert(0) += *e as i64,
                _ => *exps.entry(f).or_insert(0) += 1,
            }
        }
        if coefficient.is_zero() {
            return Ok(self.zero());
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(exps.len());
        let mut simplified = false;
        for (base, e) in exps {
            if e == 0 {
                continue;
            }
            let e = i32::try_from(e).map_err(|_| ExprError::ExponentOverflow)?;
            let p = self.try_pow(base, e)?;
            // A power of an atom is `base` or `Pow(base, e)` unless it simplified
            // (`sqrt(x)^2 = x`); then the factors must be merged again.
            simplified |= p != base && self.node(p) != &Node::Pow(base, e);
            out.push(p);
        }
        if simplified {
            let k = self.constant(coefficient);
            out.push(k);
            return self.try_product(&out);
        }
        out.sort_unstable();
        if out.is_empty() {
            return Ok(self.constant(coefficient));
        }
        if out.len() == 1 && !coefficient.is_one() {
            // c * (a + b) = c*a + c*b: keeps negations and scalings of sums flat.
            if let Node::Add(ops) = self.node(out[0]).clone() {
                let scaled: Vec<ExprId> = ops.iter().map(|&t| self.scale(coefficient, t)).collect();
                return self.try_sum(&scaled);
            }
        }
        Ok(self.term_from_parts(coefficient, out))
    }

    fn try_pow(&mut self, base: ExprId, exp: i32) -> Result<ExprId, ExprError> {
        if exp == 0 {
            return Ok(self.one());
        }
        if exp == 1 {
            return Ok(base);
        }
        match self.node(base).clone() {
            Node::Const(c) => Ok(self.constant(c.checked_pow(exp)?)),
            Node::Pow(b, e) => {
                let e = e.checked_mul(exp).ok_or(ExprError::ExponentOverflow)?;
                self.try_pow(b, e)
            }
            Node::Mul(ops) => {
                let mut powered = Vec::with_capacity(ops.len());
                for &f in ops.iter() {
                    powered.push(self.try_pow(f, exp)?);
                }
                self.try_product(&powered)
            }
            Node::Sqrt(a) if exp % 2 == 0 => self.try_pow(a, exp / 2),
            _ => Ok(self.intern(Node::Pow(base, exp))),
        }
    }
}
