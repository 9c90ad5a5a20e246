//! Straight-line Rust for a set of outputs of one [`Graph`]: common-subexpression
//! elimination and precedence-aware printing.
//!
//! For the nodes reachable from the outputs (walked in id order, which is topological):
//! - a node used more than once (by other reachable nodes or as an output) becomes one
//!   `let tK = ...;`, so shared subexpressions are computed once and in dependency order;
//! - `sin(x)` and `cos(x)` of the same `x` both needed become one
//!   `let (sK, cK) = crate::model::sin_cos(x);` (the generated crate's per-thread memory of
//!   `x.sin_cos()`: the functions of one trajectory point share their angles), or
//!   `x.sin_cos()` for a constant `x`;
//! - squares and cubes become multiplications of a named base (`t3 * t3`), other integer
//!   powers `powi`;
//! - constants are printed as unsuffixed `f64` literals: the exact rational `p/q` is written as
//!   the correctly rounded `f64` of `p/q` (Rust's shortest round-trip decimal form), so the
//!   emitted value is the best double for the exact constant;
//! - everything else is inlined into its single user with the minimal parentheses that keep
//!   the graph's evaluation order (`a - (b + c)` stays parenthesized).
//!
//! Names depend only on the order in which lets are emitted, never on hash-map iteration,
//! so identical input gives identical tokens.

use crate::graph::{Graph, Node, NodeId, Rational, Symbol};
use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream, TokenTree};
use quote::quote;
use std::collections::BTreeMap;

/// Straight-line code computing some outputs.
#[derive(Debug, Clone)]
pub struct Kernel {
    /// `let` statements in dependency order.
    pub statements: Vec<TokenStream>,
    /// One expression per requested output, valid after the statements.
    pub outputs: Vec<TokenStream>,
}

impl Kernel {
    /// Number of `let` statements (shared subexpressions and sin/cos pairs).
    pub fn n_lets(&self) -> usize {
        self.statements.len()
    }
}

/// A free variable reached by the outputs that the caller's binding does not know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct UnboundSymbol(pub Symbol);

/// Operator precedence of an emitted expression, weakest first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Prec {
    Add,
    Mul,
    Unary,
    Atom,
}

/// An expression under construction. Its value is `-(ts)` when `neg`, else `ts`; `neg` is
/// only set when `ts` binds at least as tightly as a product, so that sums can turn it into
/// a subtraction. `literal` marks constant-only expressions, whose float type Rust cannot
/// infer for a method call (`f64::sin(2.0)` instead of `2.0.sin()`).
#[derive(Debug, Clone)]
struct Emitted {
    ts: TokenStream,
    prec: Prec,
    neg: bool,
    literal: bool,
}

impl Emitted {
    fn atom(ts: TokenStream, literal: bool) -> Self {
        Emitted {
            ts,
            prec: Prec::Atom,
            neg: false,
            literal,
        }
    }

    /// The expression without its sign, parenthesized to bind at least as tightly as `need`.
    fn magnitude(self, need: Prec) -> TokenStream {
        wrap(self.ts, self.prec, need)
    }

    /// The expression with its sign, parenthesized to bind at least as tightly as `need`.
    fn value(self, need: Prec) -> TokenStream {
        if !self.neg {
            return self.magnitude(need);
        }
        // `-a * b` parses as `(-a) * b`, which is exactly `-(a * b)` in IEEE arithmetic.
        let (inner, prec) = match self.prec {
            Prec::Add => (parenthesized(self.ts), Prec::Unary),
            Prec::Mul => (self.ts, Prec::Mul),
            _ => (self.ts, Prec::Unary),
        };
        let mut ts = punct('-');
        ts.extend(inner);
        wrap(ts, prec, need)
    }

    /// A method call `x.name(args)` (or `f64::name(x, args)` for a constant receiver).
    fn method(self, name: &str, args: TokenStream) -> Emitted {
        let m = Ident::new(name, Span::call_site());
        let comma = if args.is_empty() { quote!() } else { quote!(,) };
        let literal = self.literal;
        let ts = if literal {
            let x = self.value(Prec::Add);
            quote!(f64::#m(#x #comma #args))
        } else {
            let x = self.value(Prec::Atom);
            quote!(#x.#m(#args))
        };
        Emitted::atom(ts, literal)
    }
}

/// A single punctuation token.
fn punct(c: char) -> TokenStream {
    TokenStream::from(TokenTree::Punct(Punct::new(c, Spacing::Alone)))
}

/// `(ts)` without copying `ts`.
fn parenthesized(ts: TokenStream) -> TokenStream {
    TokenStream::from(TokenTree::Group(Group::new(Delimiter::Parenthesis, ts)))
}

/// `lhs op rhs`, appending in place (building long sums by re-quoting would copy the
/// growing left side for every term).
fn append(lhs: &mut TokenStream, op: char, rhs: TokenStream) {
    lhs.extend(punct(op));
    lhs.extend(rhs);
}

fn wrap(ts: TokenStream, prec: Prec, need: Prec) -> TokenStream {
    if prec < need {
        parenthesized(ts)
    } else {
        ts
    }
}

/// An unsuffixed float literal for a non-negative rational.
fn literal(r: &Rational) -> TokenStream {
    let v = r.to_f64().abs();
    let lit = Literal::f64_unsuffixed(v);
    quote!(#lit)
}

fn ident(prefix: &str, k: usize) -> Ident {
    Ident::new(&format!("{prefix}{k}"), Span::call_site())
}

/// Emits straight-line code for `roots`. `bind` gives the Rust expression (a place such as
/// `q[2]` or `p.m_f`, treated as an atom) of each free variable.
pub fn emit_kernel(
    graph: &Graph,
    roots: &[NodeId],
    bind: &dyn Fn(Symbol) -> Option<TokenStream>,
) -> Result<Kernel, UnboundSymbol> {
    let top = match roots.iter().max() {
        Some(t) => t.0 as usize + 1,
        None => {
            return Ok(Kernel {
                statements: Vec::new(),
                outputs: Vec::new(),
            })
        }
    };
    // Reachability (descending ids: parents before children).
    let mut reach = vec![false; top];
    for r in roots {
        reach[r.0 as usize] = true;
    }
    for i in (0..top).rev() {
        if reach[i] {
            graph
                .node(NodeId(i as u32))
                .for_each_child(|c| reach[c.0 as usize] = true);
        }
    }
    // Use counts, forced names (bases of expanded powers) and sin/cos pairs.
    let mut uses = vec![0u32; top];
    let mut force = vec![false; top];
    for r in roots {
        uses[r.0 as usize] += 1;
    }
    let mut sin_of: BTreeMap<NodeId, NodeId> = BTreeMap::new();
    let mut cos_of: BTreeMap<NodeId, NodeId> = BTreeMap::new();
    for (i, _) in reach.iter().enumerate().filter(|(_, r)| **r) {
        let node = graph.node(NodeId(i as u32));
        node.for_each_child(|c| uses[c.0 as usize] += 1);
        match node {
            Node::Powi(b, 2 | 3) => force[b.0 as usize] = true,
            Node::Sin(a) => {
                sin_of.insert(*a, NodeId(i as u32));
            }
            Node::Cos(a) => {
                cos_of.insert(*a, NodeId(i as u32));
            }
            _ => {}
        }
    }
    // partner[sin or cos node] = (sin node, cos node) when both are needed.
    let mut paired: BTreeMap<NodeId, (NodeId, NodeId)> = BTreeMap::new();
    for (arg, s) in &sin_of {
        if let Some(c) = cos_of.get(arg) {
            paired.insert(*s, (*s, *c));
            paired.insert(*c, (*s, *c));
        }
    }

    let mut exprs: Vec<Option<Emitted>> = vec![None; top];
    let mut statements = Vec::new();
    let mut n_names = 0usize;
    for i in 0..top {
        if !reach[i] {
            continue;
        }
        let id = NodeId(i as u32);
        if exprs[i].is_some() {
            continue; // the cosine half of a sin_cos pair emitted earlier
        }
        let node = graph.node(id);
        let leaf = matches!(node, Node::Const(_) | Node::Symbol(_));
        if let Some(&(s, c)) = paired.get(&id) {
            let arg = match node {
                Node::Sin(a) | Node::Cos(a) => *a,
                _ => unreachable!("only sine and cosine nodes are paired"),
            };
            let x = take_child(&mut exprs, &uses, arg);
            let k = n_names;
            n_names += 1;
            let (sn, cn) = (ident("s", k), ident("c", k));
            let literal = x.literal;
            let call = if literal {
                x.method("sin_cos", quote!()).ts
            } else {
                let v = x.value(Prec::Add);
                quote!(crate::model::sin_cos(#v))
            };
            statements.push(quote!(let (#sn, #cn) = #call;));
            exprs[s.0 as usize] = Some(Emitted::atom(quote!(#sn), literal));
            exprs[c.0 as usize] = Some(Emitted::atom(quote!(#cn), literal));
            continue;
        }
        let e = build(graph, node, &mut exprs, &uses, bind)?;
        if !leaf && (uses[i] >= 2 || force[i]) {
            let k = n_names;
            n_names += 1;
            let name = ident("t", k);
            let literal = e.literal;
            let v = e.value(Prec::Add);
            statements.push(quote!(let #name = #v;));
            exprs[i] = Some(Emitted::atom(quote!(#name), literal));
        } else {
            exprs[i] = Some(e);
        }
    }
    let outputs = roots
        .iter()
        .map(|r| take_child(&mut exprs, &uses, *r).value(Prec::Add))
        .collect();
    Ok(Kernel {
        statements,
        outputs,
    })
}

/// The expression of an operand: shared (named or leaf) expressions are cloned, an inline
/// single-use expression is moved out.
fn take_child(exprs: &mut [Option<Emitted>], uses: &[u32], c: NodeId) -> Emitted {
    let slot = &mut exprs[c.0 as usize];
    let e = slot
        .as_ref()
        .expect("operands are emitted before their users, single-use ones once");
    if uses[c.0 as usize] <= 1 {
        slot.take().expect("checked above")
    } else {
        e.clone()
    }
}

fn build(
    graph: &Graph,
    node: &Node,
    exprs: &mut [Option<Emitted>],
    uses: &[u32],
    bind: &dyn Fn(Symbol) -> Option<TokenStream>,
) -> Result<Emitted, UnboundSymbol> {
    let mut child = |c: &NodeId| take_child(exprs, uses, *c);
    Ok(match node {
        Node::Const(r) => Emitted {
            ts: literal(r),
            prec: Prec::Atom,
            neg: r.is_negative(),
            literal: true,
        },
        Node::Symbol(s) => Emitted::atom(bind(*s).ok_or(UnboundSymbol(*s))?, false),
        Node::Neg(a) => {
            let mut e = child(a);
            if e.prec == Prec::Add {
                let literal = e.literal;
                e = Emitted::atom(e.magnitude(Prec::Atom), literal);
            }
            e.neg = !e.neg;
            e
        }
        Node::Add(terms) => {
            let mut ts = TokenStream::new();
            let mut literal = true;
            for (k, t) in terms.iter().enumerate() {
                let e = child(t);
                literal &= e.literal;
                if k == 0 {
                    ts = e.value(Prec::Add);
                } else {
                    let op = if e.neg { '-' } else { '+' };
                    append(&mut ts, op, e.magnitude(Prec::Mul));
                }
            }
            Emitted {
                ts,
                prec: Prec::Add,
                neg: false,
                literal,
            }
        }
        Node::Mul(factors) => {
            let mut neg = false;
            let mut literal = true;
            let mut parts: Vec<Emitted> = Vec::with_capacity(factors.len());
            for f in factors {
                let e = child(f);
                neg ^= e.neg;
                literal &= e.literal;
                parts.push(e);
            }
            // A unit constant factor (after taking its sign) multiplies by one: drop it.
            let is_one = |f: &NodeId| matches!(graph.node(*f), Node::Const(r) if r.numerator().abs() == 1 && r.denominator() == 1);
            let mut kept: Vec<Emitted> = parts
                .into_iter()
                .zip(factors)
                .filter(|(_, f)| !is_one(f))
                .map(|(e, _)| e)
                .collect();
            if kept.is_empty() {
                // Only unit constants: the product is the (signed) constant one.
                return Ok(Emitted {
                    ts: quote!(1.0),
                    prec: Prec::Atom,
                    neg,
                    literal: true,
                });
            }
            let prec = if kept.len() == 1 {
                kept[0].prec.max(Prec::Mul)
            } else {
                Prec::Mul
            };
            let rest = kept.split_off(1);
            let mut ts = kept.pop().expect("one kept factor").magnitude(Prec::Mul);
            for e in rest {
                append(&mut ts, '*', e.magnitude(Prec::Unary));
            }
            Emitted {
                ts,
                prec,
                neg,
                literal,
            }
        }
        Node::Div(a, b) => {
            let (ea, eb) = (child(a), child(b));
            let neg = ea.neg ^ eb.neg;
            let literal = ea.literal && eb.literal;
            let mut ts = ea.magnitude(Prec::Mul);
            append(&mut ts, '/', eb.magnitude(Prec::Unary));
            Emitted {
                ts,
                prec: Prec::Mul,
                neg,
                literal,
            }
        }
        Node::Powi(a, n) => {
            let e = child(a);
            match *n {
                0 => Emitted::atom(quote!(1.0), true),
                1 => e,
                2 | 3 => {
                    // The base is a name or a leaf (forced above), so copying it is cheap.
                    let (neg, literal) = (e.neg && *n == 3, e.literal);
                    let m = e.magnitude(Prec::Unary);
                    let ts = if *n == 2 {
                        quote!(#m * #m)
                    } else {
                        quote!(#m * #m * #m)
                    };
                    Emitted {
                        ts,
                        prec: Prec::Mul,
                        neg,
                        literal,
                    }
                }
                -1 => e.method("recip", quote!()),
                n => {
                    let lit = Literal::i32_unsuffixed(n.abs());
                    let arg = if n < 0 { quote!(-#lit) } else { quote!(#lit) };
                    e.method("powi", arg)
                }
            }
        }
        Node::Sin(a) => child(a).method("sin", quote!()),
        Node::Cos(a) => child(a).method("cos", quote!()),
        Node::Sqrt(a) => child(a).method("sqrt", quote!()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Formats a kernel as the body of a function returning a tuple, through prettyplease.
    fn render(k: &Kernel) -> String {
        let st = &k.statements;
        let out = &k.outputs;
        let f: syn::File = syn::parse2(quote! {
            fn f() { #(#st)* (#(#out,)*) }
        })
        .expect("emitted code parses");
        prettyplease::unparse(&f)
    }

    fn bind_xyz(s: Symbol) -> Option<TokenStream> {
        ["x", "y", "z"].get(s.0 as usize).map(|n| {
            let i = Ident::new(n, Span::call_site());
            quote!(#i)
        })
    }

    fn setup() -> (Graph, NodeId, NodeId, NodeId) {
        let mut g = Graph::new();
        let x = g.symbol(Symbol(0));
        let y = g.symbol(Symbol(1));
        let z = g.symbol(Symbol(2));
        (g, x, y, z)
    }

    #[test]
    fn shared_subexpressions_get_one_let_and_singles_are_inlined() {
        let (mut g, x, y, z) = setup();
        let xy = g.add(Node::Add(vec![x, y])).unwrap();
        let a = g.add(Node::Mul(vec![xy, z])).unwrap();
        let b = g.add(Node::Sqrt(xy)).unwrap();
        let k = emit_kernel(&g, &[a, b], &bind_xyz).unwrap();
        let s = render(&k);
        assert!(s.contains("let t0 = x + y;"), "{s}");
        assert!(s.contains("(t0 * z, t0.sqrt())"), "{s}");
        assert_eq!(k.n_lets(), 1);
    }

    #[test]
    fn sine_and_cosine_of_one_argument_use_sin_cos() {
        let (mut g, x, _, _) = setup();
        let s = g.add(Node::Sin(x)).unwrap();
        let c = g.add(Node::Cos(x)).unwrap();
        let e = g.add(Node::Mul(vec![s, c])).unwrap();
        let only_sin = g.add(Node::Sin(e)).unwrap();
        let k = emit_kernel(&g, &[only_sin], &bind_xyz).unwrap();
        let r = render(&k);
        assert!(
            r.contains("let (s0, c0) = crate::model::sin_cos(x);"),
            "{r}"
        );
        assert!(r.contains("(s0 * c0).sin()"), "{r}");
    }

    #[test]
    fn signs_and_parentheses_follow_the_graph() {
        let (mut g, x, y, z) = setup();
        let yz = g.add(Node::Add(vec![y, z])).unwrap();
        let nyz = g.add(Node::Neg(yz)).unwrap();
        let d = g.add(Node::Add(vec![x, nyz])).unwrap(); // x - (y + z)
        let half = g.constant(Rational::new(-1, 2).unwrap());
        let m = g.add(Node::Mul(vec![half, x, y])).unwrap(); // -0.5 * x * y
        let s = g.add(Node::Add(vec![z, m])).unwrap(); // z - 0.5 * x * y
        let q = g.add(Node::Div(x, yz)).unwrap(); // x / (y + z)
        let p = g.add(Node::Powi(d, 2)).unwrap(); // forced name for the base
        let r = g.add(Node::Powi(x, -2)).unwrap();
        let k = emit_kernel(&g, &[d, s, q, p, r], &bind_xyz).unwrap();
        let txt = render(&k);
        assert!(txt.contains("let t0 = y + z;"), "{txt}");
        assert!(txt.contains("let t1 = x - t0;"), "{txt}");
        assert!(txt.contains("z - 0.5 * x * y"), "{txt}");
        assert!(txt.contains("x / t0"), "{txt}");
        assert!(txt.contains("t1 * t1"), "{txt}");
        assert!(txt.contains("x.powi(-2)"), "{txt}");
    }

    #[test]
    fn constants_are_unsuffixed_and_method_calls_on_them_are_typed() {
        let (mut g, _, _, _) = setup();
        let two = g.integer(2);
        let r = g.add(Node::Sqrt(two)).unwrap();
        let third = g.constant(Rational::new(1, 3).unwrap());
        let k = emit_kernel(&g, &[r, third], &bind_xyz).unwrap();
        let txt = render(&k);
        assert!(txt.contains("f64::sqrt(2.0)"), "{txt}");
        assert!(txt.contains(&format!("{}", 1.0f64 / 3.0)), "{txt}");
        assert!(!txt.contains("f64,") && !txt.contains("usize"), "{txt}");
    }

    #[test]
    fn unbound_symbols_are_reported() {
        let mut g = Graph::new();
        let w = g.symbol(Symbol(7));
        let e = g.add(Node::Sin(w)).unwrap();
        assert_eq!(
            emit_kernel(&g, &[e], &bind_xyz).unwrap_err(),
            UnboundSymbol(Symbol(7))
        );
    }

    #[test]
    fn output_is_deterministic() {
        let (mut g, x, y, z) = setup();
        let s = g.add(Node::Sin(y)).unwrap();
        let c = g.add(Node::Cos(y)).unwrap();
        let a = g.add(Node::Mul(vec![x, s])).unwrap();
        let b = g.add(Node::Mul(vec![z, c, s])).unwrap();
        let k1 = render(&emit_kernel(&g, &[a, b, a], &bind_xyz).unwrap());
        let k2 = render(&emit_kernel(&g.clone(), &[a, b, a], &bind_xyz).unwrap());
        assert_eq!(k1, k2);
    }
}
