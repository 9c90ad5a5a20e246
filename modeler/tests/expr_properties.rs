//! Property tests on random expressions: derivatives against finite differences, the
//! canonical form (value-preserving, idempotent, deciding identities), substitution and
//! printing round trips.

use std::collections::HashMap;

use modeler::expr::{Arena, ExprId, SymbolId};
use proptest::prelude::*;

const NAMES: [&str; 3] = ["x", "theta", "l_s"];

/// A random expression tree; divisions and square roots are of strictly positive
/// arguments so every expression is smooth on the whole sampling box.
#[derive(Debug, Clone)]
enum Tree {
    Const(i64, i64),
    Sym(usize),
    Add(Box<Tree>, Box<Tree>),
    Sub(Box<Tree>, Box<Tree>),
    Mul(Box<Tree>, Box<Tree>),
    /// `a / (1 + b^2)`
    Div(Box<Tree>, Box<Tree>),
    /// `a / s` for a symbol `s` (Laurent; only where values are not sampled near 0)
    DivSym(Box<Tree>, usize),
    Pow(Box<Tree>, i32),
    Sin(Box<Tree>),
    Cos(Box<Tree>),
    /// `sqrt(1 + a^2)`
    Sqrt(Box<Tree>),
}

/// Random smooth expressions, including division by non-monomial polynomials.
fn tree() -> impl Strategy<Value = Tree> {
    tree_with(true)
}

/// Random expressions of the class on which the canonical form decides equality:
/// division only by symbols (no division by non-monomial polynomials).
fn tree_in_decided_class() -> impl Strategy<Value = Tree> {
    tree_with(false)
}

fn tree_with(poly_division: bool) -> impl Strategy<Value = Tree> {
    let leaf = prop_oneof![
        (-4i64..5, 1i64..4).prop_map(|(n, d)| Tree::Const(n, d)),
        (0usize..NAMES.len()).prop_map(Tree::Sym),
        (0usize..NAMES.len()).prop_map(Tree::Sym),
    ];
    leaf.prop_recursive(5, 40, 3, move |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Add(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Sub(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Tree::Mul(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone(), 0usize..NAMES.len()).prop_map(move |(a, b, k)| {
                if poly_division {
                    Tree::Div(Box::new(a), Box::new(b))
                } else {
                    Tree::DivSym(Box::new(a), k)
                }
            }),
            (inner.clone(), 0i32..4).prop_map(|(a, e)| Tree::Pow(Box::new(a), e)),
            inner.clone().prop_map(|a| Tree::Sin(Box::new(a))),
            inner.clone().prop_map(|a| Tree::Cos(Box::new(a))),
            inner.prop_map(|a| Tree::Sqrt(Box::new(a))),
        ]
    })
}

fn build(a: &mut Arena, t: &Tree) -> ExprId {
    match t {
        Tree::Const(n, d) => a.rational(*n as i128, *d as i128).unwrap(),
        Tree::Sym(i) => a.symbol(NAMES[*i]),
        Tree::Add(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.add(x, y)
        }
        Tree::Sub(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.sub(x, y)
        }
        Tree::Mul(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.mul(x, y)
        }
        Tree::Div(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            let y2 = a.square(y);
            let one = a.one();
            let den = a.add(one, y2);
            a.div(x, den)
        }
        Tree::DivSym(x, k) => {
            let x = build(a, x);
            let s = a.symbol(NAMES[*k]);
            a.div(x, s)
        }
        Tree::Pow(x, e) => {
            let x = build(a, x);
            a.pow(x, *e)
        }
        Tree::Sin(x) => {
            let x = build(a, x);
            a.sin(x)
        }
        Tree::Cos(x) => {
            let x = build(a, x);
            a.cos(x)
        }
        Tree::Sqrt(x) => {
            let x = build(a, x);
            let x2 = a.square(x);
            let one = a.one();
            let arg = a.add(one, x2);
            a.sqrt(arg)
        }
    }
}

/// An arena with the symbols interned in a fixed order, so slice index i is NAMES[i].
fn arena() -> (Arena, Vec<SymbolId>) {
    let mut a = Arena::new();
    for n in NAMES {
        a.symbol(n);
    }
    let ids = NAMES.iter().map(|n| a.symbol_id(n).unwrap()).collect();
    (a, ids)
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-1.5f64..1.5, -1.5f64..1.5, -1.5f64..1.5]
}

fn close(x: f64, y: f64, rel: f64) -> bool {
    (x - y).abs() <= rel * (1.0 + x.abs().max(y.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 500,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn derivative_matches_central_differences(t in tree(), p in point(), k in 0usize..3) {
        let (mut a, syms) = arena();
        let f = build(&mut a, &t);
        let d = a.diff(f, syms[k]);
        let prog = a.compile(&[f]);
        let at = |h: f64| {
            let mut q = p;
            q[k] += h;
            prog.eval_vec(&q).unwrap()[0]
        };
        // Fourth-order central stencil.
        let h = 1e-3;
        let fd = (at(-2.0 * h) - 8.0 * at(-h) + 8.0 * at(h) - at(2.0 * h)) / (12.0 * h);
        let exact = a.eval_slice(d, &p).unwrap();
        let scale = at(0.0).abs().max(1.0);
        prop_assert!(
            (exact - fd).abs() <= 1e-6 * (scale + exact.abs()),
            "d/d{} of {} = {} at {:?}: exact {exact}, fd {fd}",
            NAMES[k], a.to_plain(f), a.to_plain(d), p
        );
    }

    #[test]
    fn canonical_preserves_value_and_is_idempotent(t in tree(), p in point()) {
        let (mut a, _) = arena();
        let e = build(&mut a, &t);
        let c = a.canonical(e).unwrap();
        prop_assert_eq!(a.canonical(c).unwrap(), c, "not idempotent on {}", a.to_plain(e));
        let (ve, vc) = (a.eval_slice(e, &p).unwrap(), a.eval_slice(c, &p).unwrap());
        prop_assert!(close(ve, vc, 1e-9), "{} = {ve} but canonical {} = {vc}", a.to_plain(e), a.to_plain(c));
    }

    #[test]
    fn canonical_decides_identities_on_random_subterms(
        t in tree_in_decided_class(),
        u in tree_in_decided_class(),
    ) {
        let (mut a, _) = arena();
        let (x, y) = (build(&mut a, &t), build(&mut a, &u));
        // sin^2 + cos^2 of any argument is 1.
        let (s, c) = (a.sin(x), a.cos(x));
        let (s2, c2) = (a.square(s), a.square(c));
        let pyth = a.add(s2, c2);
        prop_assert_eq!(a.canonical(pyth).unwrap(), a.one());
        // (x + y)^2 - x^2 - 2xy - y^2 = 0.
        let sum = a.add(x, y);
        let sq = a.square(sum);
        let (x2, y2) = (a.square(x), a.square(y));
        let two = a.int(2);
        let xy2 = a.product(&[two, x, y]);
        let parts = a.sum(&[x2, xy2, y2]);
        let zero = a.sub(sq, parts);
        prop_assert_eq!(a.canonical(zero).unwrap(), a.zero());
        // sin(x + y) = sin x cos y + cos x sin y.
        let lhs = a.sin(sum);
        let (sx, cx, sy, cy) = (a.sin(x), a.cos(x), a.sin(y), a.cos(y));
        let (p1, p2) = (a.mul(sx, cy), a.mul(cx, sy));
        let rhs = a.add(p1, p2);
        // Holds exactly when both arguments are integer combinations of symbols; in
        // general it holds numerically, so compare canonical forms only in value.
        let (cl, cr) = (a.canonical(lhs).unwrap(), a.canonical(rhs).unwrap());
        let pt = [0.3, -0.7, 1.1];
        let (vl, vr) = (a.eval_slice(cl, &pt).unwrap(), a.eval_slice(cr, &pt).unwrap());
        // Expanded multiple angles lose a few digits to cancellation.
        prop_assert!(close(vl, vr, 1e-6), "{vl} vs {vr}");
    }

    #[test]
    fn equal_functions_get_equal_canonical_ids(t in tree_in_decided_class()) {
        let (mut a, syms) = arena();
        let e = build(&mut a, &t);
        let c = a.canonical(e).unwrap();
        // Multiply a coordinate by sin^2 + cos^2 of another: the same function.
        let x = a.symbol("x");
        let l = a.symbol("l_s");
        let (s, co) = (a.sin(l), a.cos(l));
        let (s2, c2) = (a.square(s), a.square(co));
        let one = a.add(s2, c2);
        let x_one = a.mul(x, one);
        let mut map = HashMap::new();
        map.insert(syms[0], x_one);
        let disguised = a.substitute(e, &map);
        prop_assert_eq!(a.canonical(disguised).unwrap(), c, "{}", a.to_plain(e));
        // Distribute by hand: e*(x + 1) = e*x + e.
        let one = a.one();
        let x1 = a.add(x, one);
        let lhs = a.mul(e, x1);
        let ex = a.mul(e, x);
        let rhs = a.add(ex, e);
        prop_assert!(a.equivalent(lhs, rhs).unwrap());
    }

    #[test]
    fn substitution_agrees_with_evaluation(t in tree(), u in tree(), p in point()) {
        let (mut a, syms) = arena();
        let e = build(&mut a, &t);
        let r = build(&mut a, &u);
        let mut map = HashMap::new();
        map.insert(syms[0], r);
        let s = a.substitute(e, &map);
        let mut q = p;
        q[0] = a.eval_slice(r, &p).unwrap();
        let (vs, ve) = (a.eval_slice(s, &p).unwrap(), a.eval_slice(e, &q).unwrap());
        prop_assert!(close(vs, ve, 1e-9), "{vs} vs {ve}");
    }

    #[test]
    fn plain_printing_round_trips(t in tree()) {
        let (mut a, _) = arena();
        let e = build(&mut a, &t);
        let printed = a.to_plain(e);
        prop_assert_eq!(a.parse(&printed).unwrap(), e, "{}", printed);
        let latex1 = a.to_latex(e);
        let (mut b, _) = arena();
        let e2 = b.parse(&printed).unwrap();
        prop_assert_eq!(b.to_plain(e2), printed);
        prop_assert_eq!(b.to_latex(e2), latex1);
    }

    #[test]
    fn integer_angle_sums_expand_exactly(n in -3i64..4, m in -3i64..4, p in point()) {
        let (mut a, _) = arena();
        let (x, th) = (a.symbol("x"), a.symbol("theta"));
        let nx = { let k = a.int(n); a.mul(k, x) };
        let mt = { let k = a.int(m); a.mul(k, th) };
        let arg = a.add(nx, mt);
        let lhs = a.cos(arg);
        // cos(nx + mt) = cos(nx) cos(mt) - sin(nx) sin(mt)
        let (cn, cm, sn, sm) = (a.cos(nx), a.cos(mt), a.sin(nx), a.sin(mt));
        let (p1, p2) = (a.mul(cn, cm), a.mul(sn, sm));
        let rhs = a.sub(p1, p2);
        prop_assert!(a.equivalent(lhs, rhs).unwrap());
        let c = a.canonical(lhs).unwrap();
        let want = ((n as f64) * p[0] + (m as f64) * p[1]).cos();
        prop_assert!(close(a.eval_slice(c, &p).unwrap(), want, 1e-12));
    }
}
