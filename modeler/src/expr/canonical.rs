//! The canonical form: a polynomial normal form in which `sin^2 + cos^2 = 1` is applied.
//!
//! An expression is rewritten as a sum of monomials with exact rational coefficients in
//! the *atoms*
//! - symbols `s`,
//! - `sin(u)` and `cos(u)` of each *angle* `u`: a symbol, or an opaque angle (below),
//! - opaque atoms `sqrt(P)` and `P^-1` for canonical non-monomial polynomials `P`.
//!
//! The rewriting expands products and integer powers; expands the sine and cosine of
//! integer-linear combinations of symbols (`sin(a + b) = sin a cos b + cos a sin b`,
//! `cos(2a) = cos^2 a - sin^2 a`, ...); reduces `sin(u)^2 -> 1 - cos(u)^2` so every sine has
//! exponent 0 or 1; reduces `sqrt(P)^e -> sqrt(P)^(e mod 2) P^(e div 2)` for `e >= 2`; and
//! collects like monomials. Symbol powers
//! may be negative (Laurent monomials, from division by a monomial).
//!
//! The part of a trigonometric argument that is not an integer combination of symbols
//! (constants, rational multiples like `theta/2`, products, and multiples larger than
//! [`MAX_EXPANDED_MULTIPLE`]) becomes one opaque angle, sign-normalized so that
//! `sin(-u) = -sin(u)` and `cos(-u) = cos(u)` are applied.
//!
//! # What is guaranteed
//! For polynomials in symbols and in sines and cosines of integer-linear combinations of
//! symbols (multiples up to [`MAX_EXPANDED_MULTIPLE`]), with rational coefficients, division only by monomials in symbols and by
//! constants (the class of rigid-body mass matrices, Coriolis terms and kinematics):
//! two expressions are equal as functions exactly when their canonical ids are equal,
//! and `canonical` is idempotent.
//!
//! Outside that class the form is still a correct rewriting (it evaluates equal), but it
//! may miss identities: `P * P^-1` for a non-monomial `P` is not cancelled, square roots
//! are only reduced by `sqrt(P)^2 = P` (not `sqrt(4x) = 2 sqrt(x)` or `sqrt(P) sqrt(Q) =
//! sqrt(PQ)`), relations
//! between different opaque angles (`sin(theta)` vs `2 sin(theta/2) cos(theta/2)`) are not
//! found, and trigonometric and square-root atoms with negative exponents are not reduced.

use std::cmp::Ordering;
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use super::{Arena, ExprError, ExprId, Node, Rational, SymbolId};

/// Largest `|n|` for which `sin(n s)` and `cos(n s)` are expanded into powers of
/// `sin s` and `cos s`. The expansion has degree `|n|` and its coefficients grow like
/// `2^|n|`, so larger multiples (which no planar mechanism produces) stay in the opaque
/// part of the angle instead of costing time and floating-point accuracy.
pub const MAX_EXPANDED_MULTIPLE: i64 = 12;

/// What a trigonometric atom is the sine or cosine of.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
enum Angle {
    Symbol(SymbolId),
    /// A canonical, sign-normalized expression.
    Opaque(ExprId),
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
enum Atom {
    Symbol(SymbolId),
    Sin(Angle),
    Cos(Angle),
    /// `sqrt(P)` for a canonical `P`.
    Sqrt(ExprId),
    /// `P^-1` for a canonical, normalized, non-monomial `P`.
    Recip(ExprId),
}

/// Sorted by atom index; exponents nonzero.
type Mono = Vec<(u32, i32)>;

/// Monomial -> nonzero coefficient.
#[derive(Clone, Debug, Default, PartialEq)]
struct Poly {
    terms: BTreeMap<Mono, Rational>,
}

impl Poly {
    fn constant(c: Rational) -> Poly {
        let mut p = Poly::default();
        if !c.is_zero() {
            p.terms.insert(Vec::new(), c);
        }
        p
    }

    fn atom(a: u32) -> Poly {
        let mut p = Poly::default();
        p.terms.insert(vec![(a, 1)], Rational::ONE);
        p
    }

    fn as_constant(&self) -> Option<Rational> {
        match self.terms.len() {
            0 => Some(Rational::ZERO),
            1 => self.terms.get(&Vec::new()).copied(),
            _ => None,
        }
    }

    /// Add `c * m` in place.
    fn add_term(&mut self, m: Mono, c: Rational) -> Result<(), ExprError> {
        if c.is_zero() {
            return Ok(());
        }
        match self.terms.entry(m) {
            std::collections::btree_map::Entry::Vacant(v) => {
                v.insert(c);
            }
            std::collections::btree_map::Entry::Occupied(mut o) => {
                let s = o.get().checked_add(&c)?;
                if s.is_zero() {
                    o.remove();
                } else {
                    *o.get_mut() = s;
                }
            }
        }
        Ok(())
    }

    fn add(&self, other: &Poly) -> Result<Poly, ExprError> {
        let (big, small) = if self.terms.len() >= other.terms.len() {
            (self, other)
        } else {
            (other, self)
        };
        let mut out = big.clone();
        for (m, c) in &small.terms {
            out.add_term(m.clone(), *c)?;
        }
        Ok(out)
    }

    fn scale(&self, k: Rational) -> Result<Poly, ExprError> {
        let mut out = Poly::default();
        if k.is_zero() {
            return Ok(out);
        }
        for (m, c) in &self.terms {
            out.terms.insert(m.clone(), c.checked_mul(&k)?);
        }
        Ok(out)
    }
}

fn mono_mul(a: &[(u32, i32)], b: &[(u32, i32)]) -> Result<Mono, ExprError> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() && j < b.len() {
        match a[i].0.cmp(&b[j].0) {
            Ordering::Less => {
                out.push(a[i]);
                i += 1;
            }
            Ordering::Greater => {
                out.push(b[j]);
                j += 1;
            }
            Ordering::Equal => {
                let e = a[i]
                    .1
                    .checked_add(b[j].1)
                    .ok_or(ExprError::ExponentOverflow)?;
                if e != 0 {
                    out.push((a[i].0, e));
                }
                i += 1;
                j += 1;
            }
        }
    }
    out.extend_from_slice(&a[i..]);
    out.extend_from_slice(&b[j..]);
    Ok(out)
}

/// The state of one canonicalization: the atom table and the polynomials of visited nodes.
/// What canonicalization remembers between calls (kept in the arena): the atom table and
/// the polynomial of every node visited so far. Nodes never change, so entries stay valid.
#[derive(Clone, Debug, Default)]
pub(crate) struct CanonState {
    atoms: Vec<Atom>,
    atom_index: HashMap<Atom, u32>,
    /// For a sine atom, its cosine atom.
    cos_of_sin: HashMap<u32, u32>,
    /// For a `sqrt(P)` atom, the polynomial `P`.
    sqrt_arg: HashMap<u32, Arc<Poly>>,
    polys: HashMap<ExprId, Arc<Poly>>,
    /// Sine and cosine polynomials of already expanded trigonometric arguments.
    trig: HashMap<ExprId, (Arc<Poly>, Arc<Poly>)>,
}

/// One canonicalization pass over the arena, with the state taken out of it.
struct Canonicalizer<'a> {
    arena: &'a mut Arena,
    st: CanonState,
}

impl<'a> Canonicalizer<'a> {
    fn new(arena: &'a mut Arena) -> Self {
        let st = arena.canon.take().map(|b| *b).unwrap_or_default();
        Canonicalizer { arena, st }
    }

    /// Put the state back into the arena.
    fn finish(self) {
        self.arena.canon = Some(Box::new(self.st));
    }

    fn atom(&mut self, a: Atom) -> u32 {
        if let Some(&i) = self.st.atom_index.get(&a) {
            return i;
        }
        let i = self.st.atoms.len() as u32;
        self.st.atoms.push(a);
        self.st.atom_index.insert(a, i);
        if let Atom::Sin(angle) = a {
            let c = self.atom(Atom::Cos(angle));
            self.st.cos_of_sin.insert(i, c);
        }
        i
    }

    /// Insert `c * m` into `out`, applying `sin^2 = 1 - cos^2` and `sqrt(P)^2 = P`.
    fn add_reduced(&self, out: &mut Poly, m: Mono, c: Rational) -> Result<(), ExprError> {
        let reducible = m.iter().position(|&(a, e)| {
            e >= 2 && (self.st.cos_of_sin.contains_key(&a) || self.st.sqrt_arg.contains_key(&a))
        });
        let Some(k) = reducible else {
            return out.add_term(m, c);
        };
        let (a, e) = m[k];
        if let Some(&cos) = self.st.cos_of_sin.get(&a) {
            // s^e = s^(e-2) (1 - c^2)
            let mut rest = m.clone();
            if e == 2 {
                rest.remove(k);
            } else {
                rest[k].1 = e - 2;
            }
            let with_cos = mono_mul(&rest, &[(cos, 2)])?;
            self.add_reduced(out, rest, c)?;
            return self.add_reduced(out, with_cos, c.neg());
        }
        // sqrt(P)^e = sqrt(P)^(e mod 2) * P^(e div 2) for e >= 2.
        let arg = Arc::clone(&self.st.sqrt_arg[&a]);
        let (q, r) = (e / 2, e % 2);
        let mut rest = m.clone();
        if r == 0 {
            rest.remove(k);
        } else {
            rest[k].1 = r;
        }
        let mut acc = Poly {
            terms: BTreeMap::from([(rest, c)]),
        };
        for _ in 0..q {
            acc = self.mul(&acc, &arg)?;
        }
        for (m2, c2) in acc.terms {
            out.add_term(m2, c2)?;
        }
        Ok(())
    }

    fn mul(&self, p: &Poly, q: &Poly) -> Result<Poly, ExprError> {
        let mut out = Poly::default();
        for (m1, c1) in &p.terms {
            for (m2, c2) in &q.terms {
                let m = mono_mul(m1, m2)?;
                self.add_reduced(&mut out, m, c1.checked_mul(c2)?)?;
            }
        }
        Ok(out)
    }

    /// `p^n` for a single-term `p` and any integer `n` (Laurent).
    fn monomial_pow(&self, p: &Poly, n: i32) -> Result<Poly, ExprError> {
        let (m, c) = p.terms.iter().next().expect("monomial_pow needs one term");
        let c = c.checked_pow(n)?;
        let mut mono = Vec::with_capacity(m.len());
        for &(a, e) in m {
            mono.push((a, e.checked_mul(n).ok_or(ExprError::ExponentOverflow)?));
        }
        let mut out = Poly::default();
        self.add_reduced(&mut out, mono, c)?;
        Ok(out)
    }

    fn pow(&mut self, p: &Poly, n: i32) -> Result<Poly, ExprError> {
        if p.terms.is_empty() {
            return if n < 0 {
                Err(ExprError::DivisionByZero)
            } else if n == 0 {
                Ok(Poly::constant(Rational::ONE))
            } else {
                Ok(Poly::default())
            };
        }
        if p.terms.len() == 1 {
            return self.monomial_pow(p, n);
        }
        if n < 0 {
            // p = k * p' with p' normalized (leading coefficient 1): p^n = k^n * (p'^-1)^|n|.
            let k = self.leading_coefficient(p);
            let normalized = p.scale(k.checked_recip()?)?;
            let e = self.expr_of(&normalized);
            let r = self.atom(Atom::Recip(e));
            let m = vec![(r, n.checked_neg().ok_or(ExprError::ExponentOverflow)?)];
            let mut out = Poly::default();
            out.add_term(m, k.checked_pow(n)?)?;
            return Ok(out);
        }
        let mut result = Poly::constant(Rational::ONE);
        let mut square = p.clone();
        let mut e = n as u32;
        while e > 0 {
            if e & 1 == 1 {
                result = self.mul(&result, &square)?;
            }
            e >>= 1;
            if e > 0 {
                square = self.mul(&square, &square)?;
            }
        }
        Ok(result)
    }

    fn atom_cmp(&self, a: u32, b: u32) -> Ordering {
        fn rank(a: &Atom) -> u8 {
            match a {
                Atom::Symbol(_) => 0,
                Atom::Sin(_) => 1,
                Atom::Cos(_) => 2,
                Atom::Sqrt(_) => 3,
                Atom::Recip(_) => 4,
            }
        }
        let arena = &*self.arena;
        let angle_cmp = |x: &Angle, y: &Angle| match (x, y) {
            (Angle::Symbol(s), Angle::Symbol(t)) => {
                arena.symbol_name(*s).cmp(arena.symbol_name(*t))
            }
            (Angle::Symbol(_), Angle::Opaque(_)) => Ordering::Less,
            (Angle::Opaque(_), Angle::Symbol(_)) => Ordering::Greater,
            (Angle::Opaque(p), Angle::Opaque(q)) => arena.structural_cmp(*p, *q),
        };
        let (x, y) = (&self.st.atoms[a as usize], &self.st.atoms[b as usize]);
        rank(x).cmp(&rank(y)).then_with(|| match (x, y) {
            (Atom::Symbol(s), Atom::Symbol(t)) => arena.symbol_name(*s).cmp(arena.symbol_name(*t)),
            (Atom::Sin(p), Atom::Sin(q)) | (Atom::Cos(p), Atom::Cos(q)) => angle_cmp(p, q),
            (Atom::Sqrt(p), Atom::Sqrt(q)) | (Atom::Recip(p), Atom::Recip(q)) => {
                arena.structural_cmp(*p, *q)
            }
            _ => Ordering::Equal,
        })
    }

    /// The coefficient of the leading monomial under an id-independent order (total
    /// degree, then atoms by structure), so normalizations are reproducible.
    fn leading_coefficient(&self, p: &Poly) -> Rational {
        let key = |m: &Mono| {
            let mut v = m.clone();
            v.sort_by(|x, y| self.atom_cmp(y.0, x.0));
            v
        };
        let cmp = |m1: &Mono, m2: &Mono| {
            let d1: i64 = m1.iter().map(|&(_, e)| e as i64).sum();
            let d2: i64 = m2.iter().map(|&(_, e)| e as i64).sum();
            d1.cmp(&d2).then_with(|| {
                let (k1, k2) = (key(m1), key(m2));
                for (x, y) in k1.iter().zip(k2.iter()) {
                    let o = self.atom_cmp(x.0, y.0).then(x.1.cmp(&y.1));
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                k1.len().cmp(&k2.len())
            })
        };
        let (_, c) = p
            .terms
            .iter()
            .max_by(|a, b| cmp(a.0, b.0))
            .expect("leading_coefficient of a nonzero polynomial");
        *c
    }

    fn atom_expr(&mut self, a: u32) -> ExprId {
        let angle_expr = |arena: &mut Arena, u: Angle| match u {
            Angle::Symbol(s) => arena.symbol_expr(s),
            Angle::Opaque(e) => e,
        };
        match self.st.atoms[a as usize] {
            Atom::Symbol(s) => self.arena.symbol_expr(s),
            Atom::Sin(u) => {
                let e = angle_expr(self.arena, u);
                self.arena.sin(e)
            }
            Atom::Cos(u) => {
                let e = angle_expr(self.arena, u);
                self.arena.cos(e)
            }
            Atom::Sqrt(e) => self.arena.sqrt(e),
            Atom::Recip(e) => self.arena.pow(e, -1),
        }
    }

    fn expr_of(&mut self, p: &Poly) -> ExprId {
        let mut terms = Vec::with_capacity(p.terms.len());
        for (m, c) in &p.terms {
            let mut factors = Vec::with_capacity(m.len() + 1);
            factors.push(self.arena.constant(*c));
            for &(a, e) in m {
                let base = self.atom_expr(a);
                factors.push(self.arena.pow(base, e));
            }
            terms.push(self.arena.product(&factors));
        }
        self.arena.sum(&terms)
    }

    /// Sine and cosine polynomials of the angle with polynomial `arg`.
    fn sin_cos(&mut self, arg: &Poly) -> Result<(Poly, Poly), ExprError> {
        let mut linear: Vec<(SymbolId, i64)> = Vec::new();
        let mut rest = Poly::default();
        for (m, c) in &arg.terms {
            let single_symbol = match m.as_slice() {
                [(a, 1)] => match self.st.atoms[*a as usize] {
                    Atom::Symbol(s) => Some(s),
                    _ => None,
                },
                _ => None,
            };
            match (single_symbol, c.to_i64()) {
                (Some(s), Some(n)) if n.abs() <= MAX_EXPANDED_MULTIPLE => linear.push((s, n)),
                _ => {
                    rest.terms.insert(m.clone(), *c);
                }
            }
        }
        let mut sin = Poly::default();
        let mut cos = Poly::constant(Rational::ONE);
        if !rest.terms.is_empty() {
            let (s, c) = self.opaque_sin_cos(&rest)?;
            sin = s;
            cos = c;
        }
        for (s, n) in linear {
            let (sn, cn) = self.multiple_angle(s, n)?;
            let new_sin = self.mul(&sin, &cn)?.add(&self.mul(&cos, &sn)?)?;
            let new_cos = self
                .mul(&cos, &cn)?
                .add(&self.mul(&sin, &sn)?.scale(Rational::MINUS_ONE)?)?;
            sin = new_sin;
            cos = new_cos;
        }
        Ok((sin, cos))
    }

    /// `sin(u), cos(u)` for an opaque angle `u`, normalized so that `u` and `-u` share atoms.
    fn opaque_sin_cos(&mut self, rest: &Poly) -> Result<(Poly, Poly), ExprError> {
        let negative = self.leading_coefficient(rest).is_negative();
        let u = if negative {
            rest.scale(Rational::MINUS_ONE)?
        } else {
            rest.clone()
        };
        let e = self.expr_of(&u);
        let s = self.atom(Atom::Sin(Angle::Opaque(e)));
        let c = self.atom(Atom::Cos(Angle::Opaque(e)));
        let sin = Poly::atom(s).scale(if negative {
            Rational::MINUS_ONE
        } else {
            Rational::ONE
        })?;
        Ok((sin, Poly::atom(c)))
    }

    /// `sin(n s), cos(n s)` as polynomials in `sin s, cos s`.
    fn multiple_angle(&mut self, s: SymbolId, n: i64) -> Result<(Poly, Poly), ExprError> {
        let sa = self.atom(Atom::Sin(Angle::Symbol(s)));
        let ca = self.st.cos_of_sin[&sa];
        let (s1, c1) = (Poly::atom(sa), Poly::atom(ca));
        let mut sin = Poly::default();
        let mut cos = Poly::constant(Rational::ONE);
        for _ in 0..n.unsigned_abs() {
            let new_sin = self.mul(&sin, &c1)?.add(&self.mul(&cos, &s1)?)?;
            let new_cos = self
                .mul(&cos, &c1)?
                .add(&self.mul(&sin, &s1)?.scale(Rational::MINUS_ONE)?)?;
            sin = new_sin;
            cos = new_cos;
        }
        if n < 0 {
            sin = sin.scale(Rational::MINUS_ONE)?;
        }
        Ok((sin, cos))
    }

    fn trig_of(&mut self, arg: ExprId) -> Result<(Arc<Poly>, Arc<Poly>), ExprError> {
        if let Some(sc) = self.st.trig.get(&arg) {
            return Ok(sc.clone());
        }
        let p = Arc::clone(&self.st.polys[&arg]);
        let (s, c) = self.sin_cos(&p)?;
        let sc = (Arc::new(s), Arc::new(c));
        self.st.trig.insert(arg, sc.clone());
        Ok(sc)
    }

    fn sqrt(&mut self, arg: &Arc<Poly>) -> Result<Poly, ExprError> {
        if let Some(c) = arg.as_constant() {
            if let Some(r) = c.exact_sqrt() {
                return Ok(Poly::constant(r));
            }
        }
        let e = self.expr_of(arg);
        let a = self.atom(Atom::Sqrt(e));
        self.st.sqrt_arg.insert(a, Arc::clone(arg));
        Ok(Poly::atom(a))
    }

    fn poly_of(&mut self, root: ExprId) -> Result<Arc<Poly>, ExprError> {
        let polys = &self.st.polys;
        let pending = self
            .arena
            .topological_pending(&[root], |n| polys.contains_key(&n));
        for n in pending {
            let p = match self.arena.node(n).clone() {
                Node::Const(c) => Poly::constant(c),
                Node::Symbol(s) => Poly::atom(self.atom(Atom::Symbol(s))),
                Node::Add(ops) => {
                    let mut acc = Poly::default();
                    for o in ops.iter() {
                        acc = acc.add(&self.st.polys[o])?;
                    }
                    acc
                }
                Node::Mul(ops) => {
                    let mut acc = Poly::constant(Rational::ONE);
                    for o in ops.iter() {
                        let f = Arc::clone(&self.st.polys[o]);
                        acc = self.mul(&acc, &f)?;
                    }
                    acc
                }
                Node::Pow(b, e) => {
                    let base = Arc::clone(&self.st.polys[&b]);
                    self.pow(&base, e)?
                }
                Node::Sin(a) => (*self.trig_of(a)?.0).clone(),
                Node::Cos(a) => (*self.trig_of(a)?.1).clone(),
                Node::Sqrt(a) => {
                    let arg = Arc::clone(&self.st.polys[&a]);
                    self.sqrt(&arg)?
                }
            };
            self.st.polys.insert(n, Arc::new(p));
        }
        Ok(Arc::clone(&self.st.polys[&root]))
    }
}

impl Arena {
    /// The canonical form of `id` (see the module documentation of the rewriting and of
    /// the class on which it decides equality). Errors only on exact-arithmetic failure
    /// (coefficient overflow, division by a zero polynomial).
    pub fn canonical(&mut self, id: ExprId) -> Result<ExprId, ExprError> {
        Ok(self.canonical_many(&[id])?[0])
    }

    /// [`Arena::canonical`] of several expressions, sharing the work on common
    /// subexpressions (use it for whole matrices).
    pub fn canonical_many(&mut self, ids: &[ExprId]) -> Result<Vec<ExprId>, ExprError> {
        let mut c = Canonicalizer::new(self);
        let mut out = Vec::with_capacity(ids.len());
        let mut result = Ok(());
        for &id in ids {
            match c.poly_of(id) {
                Ok(p) => {
                    let e = c.expr_of(&p);
                    // The canonical form's own polynomial is the same one (idempotence),
                    // so canonicalizing it again is a lookup.
                    c.st.polys.entry(e).or_insert(p);
                    out.push(e);
                }
                Err(err) => {
                    result = Err(err);
                    break;
                }
            }
        }
        c.finish();
        result.map(|()| out)
    }

    /// True if `a` and `b` have the same canonical form (for the class described in the
    /// module documentation: exactly when they are equal as functions).
    pub fn equivalent(&mut self, a: ExprId, b: ExprId) -> Result<bool, ExprError> {
        let d = self.sub(a, b);
        let c = self.canonical(d)?;
        Ok(self.is_zero(c))
    }
}
