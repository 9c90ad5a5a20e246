//! Printing as plain math (`m_f*l_s^2 + I_b`, `sin(theta)`) and as LaTeX
//! (`m_{f} l_{s}^{2} + I_{b}`, `\sin\theta`).
//!
//! Both printers are deterministic and independent of node ids, so two arenas holding the
//! same expression print it the same way: sums show higher-degree terms first and their
//! constant last, products show the coefficient first and plain factors before powers, and
//! ties are broken by [`Arena::structural_cmp`]. Negative terms print as subtraction and
//! negative powers as a denominator; parentheses are minimal. The plain form is what
//! [`Arena::parse`](super::Arena::parse) reads back.
//!
//! Printing writes the expression as a tree: a DAG with much sharing prints much longer
//! than its node count (print canonical forms or small expressions; codegen works on the
//! DAG itself).

use super::{Arena, ExprId, Node, Rational};

/// Binding strength of the printed form of a node.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Sum,
    Product,
    Power,
    Atom,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Style {
    Plain,
    Latex,
}

/// A product split for printing: `sign * (num_coef * num...) / (den_coef * den...)`, with
/// every exponent in `num` and `den` positive.
struct Fraction {
    negative: bool,
    num_coef: i128,
    den_coef: i128,
    num: Vec<(ExprId, i32)>,
    den: Vec<(ExprId, i32)>,
}

impl Arena {
    /// Plain math, e.g. `m_f*l_s^2 + I_b - sin(theta)/2`.
    pub fn to_plain(&self, id: ExprId) -> String {
        Printer {
            arena: self,
            style: Style::Plain,
        }
        .expr(id)
    }

    /// LaTeX math (no surrounding `$`), e.g. `m_{f} l_{s}^{2} + I_{b}`.
    pub fn to_latex(&self, id: ExprId) -> String {
        Printer {
            arena: self,
            style: Style::Latex,
        }
        .expr(id)
    }

    /// LaTeX for a symbol name: Greek names become commands, the part after the first `_`
    /// (or trailing digits) becomes a subscript, and `_dot` / `_ddot` suffixes become
    /// accents: `theta_h` -> `\theta_{h}`, `q1` -> `q_{1}`, `theta_dot` -> `\dot{\theta}`.
    pub fn latex_symbol(name: &str) -> String {
        latex_symbol(name)
    }
}

const GREEK: &[&str] = &[
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi",
    "omega", "Gamma", "Delta", "Theta", "Lambda", "Xi", "Pi", "Sigma", "Upsilon", "Phi", "Psi",
    "Omega",
];

fn latex_base(base: &str) -> String {
    if GREEK.contains(&base) {
        format!("\\{base}")
    } else if base.chars().count() <= 1 {
        base.to_owned()
    } else {
        format!("\\mathrm{{{base}}}")
    }
}

fn latex_symbol(name: &str) -> String {
    for (suffix, accent) in [("_ddot", "ddot"), ("_dot", "dot")] {
        if let Some(stem) = name.strip_suffix(suffix) {
            if !stem.is_empty() {
                let inner = latex_symbol(stem);
                // Put the accent on the base, keep the subscript outside.
                return match inner.find('_') {
                    Some(i) => format!("\\{accent}{{{}}}{}", &inner[..i], &inner[i..]),
                    None => format!("\\{accent}{{{inner}}}"),
                };
            }
        }
    }
    let (base, sub) = match name.find('_') {
        Some(i) if i > 0 => (&name[..i], Some(name[i + 1..].replace('_', ","))),
        _ => {
            let digits = name.len() - name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
            if digits > 0 && digits < name.len() {
                let (b, d) = name.split_at(name.len() - digits);
                (b, Some(d.to_owned()))
            } else {
                (name, None)
            }
        }
    };
    match sub {
        Some(s) if !s.is_empty() => format!("{}_{{{}}}", latex_base(base), s),
        _ => latex_base(base),
    }
}

struct Printer<'a> {
    arena: &'a Arena,
    style: Style,
}

impl Printer<'_> {
    fn latex(&self) -> bool {
        self.style == Style::Latex
    }

    /// Binding strength of the printed form of `id`.
    fn prec(&self, id: ExprId) -> Prec {
        match self.arena.node(id) {
            Node::Const(c) => {
                if c.is_negative() {
                    Prec::Sum
                } else if c.is_integer() {
                    Prec::Atom
                } else {
                    Prec::Product
                }
            }
            Node::Symbol(_) | Node::Sin(_) | Node::Cos(_) | Node::Sqrt(_) => Prec::Atom,
            Node::Add(_) => Prec::Sum,
            Node::Mul(_) => {
                let f = self.fraction(id);
                if f.negative {
                    Prec::Sum
                } else {
                    Prec::Product
                }
            }
            Node::Pow(_, e) => {
                if *e < 0 {
                    Prec::Product
                } else {
                    Prec::Power
                }
            }
        }
    }

    fn expr(&self, id: ExprId) -> String {
        match self.arena.node(id) {
            Node::Const(c) => self.constant(c),
            Node::Symbol(s) => {
                let name = self.arena.symbol_name(*s);
                if self.latex() {
                    latex_symbol(name)
                } else {
                    name.to_owned()
                }
            }
            Node::Add(ops) => self.sum(ops),
            Node::Mul(_) => self.product(id),
            Node::Pow(_, e) if *e < 0 => self.product(id),
            Node::Pow(b, e) => self.power(*b, *e),
            Node::Sin(a) => self.function("sin", *a),
            Node::Cos(a) => self.function("cos", *a),
            Node::Sqrt(a) => {
                if self.latex() {
                    format!("\\sqrt{{{}}}", self.expr(*a))
                } else {
                    format!("sqrt({})", self.expr(*a))
                }
            }
        }
    }

    fn constant(&self, c: &Rational) -> String {
        if self.latex() && !c.is_integer() {
            let sign = if c.is_negative() { "-" } else { "" };
            format!("{sign}\\frac{{{}}}{{{}}}", c.numer().abs(), c.denom())
        } else {
            c.to_string()
        }
    }

    fn parens(&self, s: String) -> String {
        if self.latex() {
            format!("\\left({s}\\right)")
        } else {
            format!("({s})")
        }
    }

    /// `id` printed so that it binds at least as tightly as `min`.
    fn at_least(&self, id: ExprId, min: Prec) -> String {
        let s = self.expr(id);
        if self.prec(id) < min {
            self.parens(s)
        } else {
            s
        }
    }

    /// Degree of a term for ordering sums (highest first): the sum of the positive
    /// exponents of its factors.
    fn degree(&self, t: ExprId) -> i64 {
        let one = |id: ExprId| match self.arena.node(id) {
            Node::Const(_) => 0,
            Node::Pow(_, e) => (*e).max(0) as i64,
            _ => 1,
        };
        match self.arena.node(t) {
            Node::Mul(ops) => ops.iter().map(|&o| one(o)).sum(),
            _ => one(t),
        }
    }

    fn sum(&self, ops: &[ExprId]) -> String {
        // Terms in structural order (independent of node ids), the constant last.
        let mut order: Vec<ExprId> = ops
            .iter()
            .copied()
            .filter(|&o| self.arena.as_const(o).is_none())
            .collect();
        order.sort_by(|&x, &y| {
            self.degree(y)
                .cmp(&self.degree(x))
                .then_with(|| self.arena.structural_cmp(x, y))
        });
        order.extend(
            ops.iter()
                .copied()
                .filter(|&o| self.arena.as_const(o).is_some()),
        );
        let mut out = String::new();
        for (i, &t) in order.iter().enumerate() {
            let (negative, body) = self.signed_term(t);
            match (i, negative) {
                (0, false) => {}
                (0, true) => out.push('-'),
                (_, false) => out.push_str(" + "),
                (_, true) => out.push_str(" - "),
            }
            out.push_str(&body);
        }
        out
    }

    /// A sum's term as (is negative, printed magnitude).
    fn signed_term(&self, t: ExprId) -> (bool, String) {
        match self.arena.node(t) {
            Node::Const(c) if c.is_negative() => (true, self.constant(&c.abs())),
            Node::Mul(_) => {
                let mut f = self.fraction(t);
                let negative = f.negative;
                f.negative = false;
                (negative, self.fraction_string(&f))
            }
            _ => (false, self.expr(t)),
        }
    }

    fn fraction(&self, id: ExprId) -> Fraction {
        let mut f = Fraction {
            negative: false,
            num_coef: 1,
            den_coef: 1,
            num: Vec::new(),
            den: Vec::new(),
        };
        let factors: &[ExprId] = match self.arena.node(id) {
            Node::Mul(ops) => ops,
            _ => std::slice::from_ref(&id),
        };
        for &x in factors {
            match self.arena.node(x) {
                Node::Const(c) => {
                    f.negative = c.is_negative();
                    f.num_coef = c.numer().abs();
                    f.den_coef = c.denom();
                }
                Node::Pow(b, e) if *e < 0 => f.den.push((*b, e.unsigned_abs() as i32)),
                Node::Pow(b, e) => f.num.push((*b, *e)),
                _ => f.num.push((x, 1)),
            }
        }
        // Plain factors before powers, each group in structural order: `m_f*l_s^2`.
        let by_power = |x: &(ExprId, i32), y: &(ExprId, i32)| {
            (x.1 != 1)
                .cmp(&(y.1 != 1))
                .then_with(|| self.arena.structural_cmp(x.0, y.0))
        };
        f.num.sort_by(by_power);
        f.den.sort_by(by_power);
        f
    }

    fn product(&self, id: ExprId) -> String {
        let f = self.fraction(id);
        let body = self.fraction_string(&f);
        if f.negative {
            format!("-{body}")
        } else {
            body
        }
    }

    /// The factors of one side of a fraction, joined (`None` if the side is just `1`).
    fn side(&self, coef: i128, factors: &[(ExprId, i32)]) -> Option<(String, usize)> {
        // A lone factor of a LaTeX fraction needs no parentheses: \frac{1}{x + y}.
        if self.latex() && coef == 1 && factors.len() == 1 && factors[0].1 == 1 {
            return Some((self.expr(factors[0].0), 1));
        }
        let mut parts: Vec<String> = Vec::new();
        if coef != 1 {
            parts.push(coef.to_string());
        }
        for &(b, e) in factors {
            parts.push(if e == 1 {
                self.at_least(b, Prec::Power)
            } else {
                self.power(b, e)
            });
        }
        if parts.is_empty() {
            return None;
        }
        let n = parts.len();
        let sep = if self.latex() { " " } else { "*" };
        Some((parts.join(sep), n))
    }

    fn fraction_string(&self, f: &Fraction) -> String {
        let num = self.side(f.num_coef, &f.num);
        let den = self.side(f.den_coef, &f.den);
        match (num, den) {
            (None, None) => "1".to_owned(),
            (Some((n, _)), None) => n,
            (n, Some((d, dn))) => {
                let n = n.map(|(s, _)| s).unwrap_or_else(|| "1".to_owned());
                if self.latex() {
                    format!("\\frac{{{n}}}{{{d}}}")
                } else if dn == 1 {
                    format!("{n}/{d}")
                } else if f.den.len() == 1
                    && f.den[0].1 == 1
                    && matches!(self.arena.node(f.den[0].0), Node::Add(_))
                {
                    // `x/(2*(a + b))` would read back as `x/(2*a + 2*b)`: a rational
                    // factor times a sum is distributed on construction.
                    let sum = self.parens(self.expr(f.den[0].0));
                    format!("{n}/{}/{sum}", f.den_coef)
                } else {
                    format!("{n}/({d})")
                }
            }
        }
    }

    fn power(&self, b: ExprId, e: i32) -> String {
        let latex = self.latex();
        // LaTeX convention: sin^2 theta.
        if latex {
            if let Node::Sin(a) | Node::Cos(a) = self.arena.node(b) {
                let name = if matches!(self.arena.node(b), Node::Sin(_)) {
                    "sin"
                } else {
                    "cos"
                };
                return self.function_with(&format!("\\{name}^{{{e}}}"), *a);
            }
        }
        let base = self.at_least_strict(b);
        if latex {
            format!("{base}^{{{e}}}")
        } else {
            format!("{base}^{e}")
        }
    }

    /// A power's base: atoms as they are, everything else parenthesized.
    fn at_least_strict(&self, b: ExprId) -> String {
        let s = self.expr(b);
        if self.prec(b) == Prec::Atom {
            s
        } else {
            self.parens(s)
        }
    }

    fn function(&self, name: &str, arg: ExprId) -> String {
        if self.latex() {
            self.function_with(&format!("\\{name}"), arg)
        } else {
            format!("{name}({})", self.expr(arg))
        }
    }

    /// LaTeX `\sin\theta`, `\sin q_{1}`, `\sin\left(\theta + q_{1}\right)`.
    fn function_with(&self, head: &str, arg: ExprId) -> String {
        let s = self.expr(arg);
        if matches!(self.arena.node(arg), Node::Symbol(_)) {
            if s.starts_with('\\') {
                format!("{head}{s}")
            } else {
                format!("{head} {s}")
            }
        } else {
            format!("{head}{}", self.parens(s))
        }
    }
}
