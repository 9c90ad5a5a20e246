//! Construction-time simplification, evaluation, differentiation and substitution of the
//! expression engine, on hand-picked cases with known answers.

use std::collections::HashMap;

use modeler::expr::{Arena, ExprError, Node, Rational};

fn q(n: i128, d: i128) -> Rational {
    Rational::new(n, d).unwrap()
}

#[test]
fn commutativity_and_associativity_give_equal_ids() {
    let mut a = Arena::new();
    let [x, y, z] = [a.symbol("x"), a.symbol("y"), a.symbol("z")];
    let xy = a.add(x, y);
    let yx = a.add(y, x);
    assert_eq!(xy, yx);
    let l = a.add(xy, z);
    let yz = a.add(y, z);
    let r = a.add(x, yz);
    assert_eq!(l, r);
    let m1 = a.mul(x, y);
    let m1 = a.mul(m1, z);
    let zy = a.mul(z, y);
    let m2 = a.mul(zy, x);
    assert_eq!(m1, m2);
    assert_ne!(l, m1);
}

#[test]
fn identities_at_construction() {
    let mut a = Arena::new();
    let x = a.symbol("x");
    let zero = a.zero();
    let one = a.one();
    assert_eq!(a.add(x, zero), x);
    assert_eq!(a.mul(x, one), x);
    assert_eq!(a.mul(x, zero), zero);
    assert_eq!(a.pow(x, 0), one);
    assert_eq!(a.pow(x, 1), x);
    assert_eq!(a.sub(x, x), zero);
    assert_eq!(a.div(x, x), one);
    let two = a.int(2);
    let three = a.int(3);
    assert_eq!(a.add(two, three), a.constant(q(5, 1)));
    let half = a.rational(1, 2).unwrap();
    assert_eq!(a.mul(half, two), one);
    // Like terms and like powers are collected.
    let x2 = a.mul(two, x);
    let x3 = a.mul(three, x);
    let five_x = a.add(x2, x3);
    let five = a.int(5);
    assert_eq!(five_x, a.mul(five, x));
    let xx = a.mul(x, x);
    assert_eq!(xx, a.pow(x, 2));
    let xsq = a.pow(x, 2);
    let inv = a.pow(x, -1);
    assert_eq!(a.mul(xsq, inv), x);
    // (x^2)^3 = x^6 and (2x)^2 = 4x^2.
    let x6 = a.pow(xsq, 3);
    assert_eq!(a.node(x6), &Node::Pow(x, 6));
    let sq = a.pow(x2, 2);
    let four = a.int(4);
    assert_eq!(sq, a.mul(four, xsq));
    // Exact square roots of constants, sqrt(x)^2 = x.
    let nine_quarters = a.rational(9, 4).unwrap();
    assert_eq!(a.sqrt(nine_quarters), a.rational(3, 2).unwrap());
    let r = a.sqrt(x);
    assert_eq!(a.pow(r, 2), x);
    assert_eq!(a.mul(r, r), x);
    // sin(0) = 0, cos(0) = 1, sin(-x) = -sin(x), cos(-x) = cos(x).
    assert_eq!(a.sin(zero), zero);
    assert_eq!(a.cos(zero), one);
    let mx = a.neg(x);
    let smx = a.sin(mx);
    let sx = a.sin(x);
    assert_eq!(smx, a.neg(sx));
    assert_eq!(a.cos(mx), a.cos(x));
    // Negation of a sum distributes: x - (x + y) = -y.
    let y = a.symbol("y");
    let xy = a.add(x, y);
    let d = a.sub(x, xy);
    assert_eq!(d, a.neg(y));
    assert!(a.check().is_ok());
}

#[test]
fn node_invariants_hold_for_sums_and_products() {
    let mut a = Arena::new();
    let [x, y] = [a.symbol("x"), a.symbol("y")];
    let three = a.int(3);
    let s = a.sum(&[y, three, x, x]);
    let Node::Add(ops) = a.node(s).clone() else {
        panic!("expected a sum")
    };
    assert_eq!(a.as_const(ops[0]), Some(q(3, 1)), "constant first");
    assert!(ops[1..].windows(2).all(|w| w[0] < w[1]), "sorted, distinct");
    let p = a.product(&[y, three, x]);
    let Node::Mul(ops) = a.node(p).clone() else {
        panic!("expected a product")
    };
    assert_eq!(a.as_const(ops[0]), Some(q(3, 1)), "coefficient first");
    assert!(ops[1..].windows(2).all(|w| w[0] < w[1]));
    for id in a.ids() {
        for c in a.node(id).children() {
            assert!(*c < id, "operands precede their node");
        }
    }
}

#[test]
fn errors_are_recorded_not_panicked() {
    let mut a = Arena::new();
    let x = a.symbol("x");
    let zero = a.zero();
    let bad = a.div(x, zero);
    assert_eq!(a.check(), Err(ExprError::DivisionByZero));
    assert!(a.eval(bad, &|_| 1.0).is_infinite());
    let mut b = Arena::new();
    let m = b.int(-4);
    b.sqrt(m);
    assert!(matches!(b.check(), Err(ExprError::NegativeSqrt { .. })));
    let mut c = Arena::new();
    let big = c.constant(Rational::new(i128::MAX / 2, 1).unwrap());
    let s = c.add(big, big);
    let s = c.add(s, big);
    assert!(matches!(c.check(), Err(ExprError::Overflow { .. })));
    // The overflowing sum is kept unevaluated and still evaluates.
    assert!(c.eval(s, &|_| 0.0) > 2.0e38);
    assert!(Arena::new().rational(1, 0).is_err());
}

#[test]
fn eval_and_compiled_program_agree() {
    let mut a = Arena::new();
    let [x, y] = [a.symbol("x"), a.symbol("y")];
    let sx = a.sin(x);
    let cy = a.cos(y);
    let p = a.mul(sx, cy);
    let y3 = a.pow(y, 3);
    let inv = a.pow(x, -2);
    let r = a.sqrt(y);
    let e = a.sum(&[p, y3, inv, r]);
    let (xv, yv) = (0.7_f64, 1.3_f64);
    let want = xv.sin() * yv.cos() + yv.powi(3) + 1.0 / (xv * xv) + yv.sqrt();
    let got = a.eval_slice(e, &[xv, yv]).unwrap();
    assert!((got - want).abs() < 1e-14 * want.abs());
    let prog = a.compile(&[e, p, x]);
    let out = prog.eval_vec(&[xv, yv]).unwrap();
    assert_eq!(out, vec![got, a.eval_slice(p, &[xv, yv]).unwrap(), xv]);
    // Missing values are errors, not panics.
    assert!(matches!(
        a.eval_slice(e, &[xv]),
        Err(ExprError::UnboundSymbol { index: 1, .. })
    ));
    assert!(prog.eval_vec(&[xv]).is_err());
    let mut short = [0.0; 2];
    assert!(prog.eval(&[xv, yv], &mut short).is_err());
}

#[test]
fn derivatives_of_elementary_functions() {
    let mut a = Arena::new();
    let x = a.symbol("x");
    let s = a.symbol_id("x").unwrap();
    let sx = a.sin(x);
    let cx = a.cos(x);
    assert_eq!(a.diff(sx, s), cx);
    let d = a.diff(cx, s);
    assert_eq!(d, a.neg(sx));
    let x3 = a.pow(x, 3);
    let d = a.diff(x3, s);
    let three = a.int(3);
    let x2 = a.pow(x, 2);
    assert_eq!(d, a.mul(three, x2));
    // d/dx sqrt(x) = 1/(2 sqrt(x)).
    let r = a.sqrt(x);
    let d = a.diff(r, s);
    let half = a.rational(1, 2).unwrap();
    let ir = a.pow(r, -1);
    assert_eq!(d, a.mul(half, ir));
    // Chain rule: d/dx sin(x^2) = 2x cos(x^2).
    let e = a.sin(x2);
    let d = a.diff(e, s);
    let two = a.int(2);
    let c = a.cos(x2);
    assert_eq!(d, a.product(&[two, x, c]));
    // Other symbols are constants; memoized results are the same id.
    let y = a.symbol("y");
    let sy = a.symbol_id("y").unwrap();
    let xy = a.mul(x, y);
    assert_eq!(a.diff(xy, sy), x);
    assert_eq!(a.diff(xy, sy), a.diff(xy, sy));
    let h = a.hessian(xy, &[s, sy]);
    let one = a.one();
    let zero = a.zero();
    assert_eq!(h, vec![vec![zero, one], vec![one, zero]]);
}

#[test]
fn substitution_sets_masses_to_zero_and_rewrites_coordinates() {
    let mut a = Arena::new();
    let [m1, l, t, u] = [a.symbol("m_1"), a.symbol("l"), a.symbol("t"), a.symbol("u")];
    let ct = a.cos(t);
    let l2 = a.pow(l, 2);
    let term = a.product(&[m1, l2, ct]);
    let e = a.add(term, l);
    let mut map = HashMap::new();
    map.insert(a.symbol_id("m_1").unwrap(), a.zero());
    assert_eq!(a.substitute(e, &map), l);
    // Simultaneous: t -> u + t, u -> t does not chain.
    let ut = a.add(u, t);
    let mut map = HashMap::new();
    map.insert(a.symbol_id("t").unwrap(), ut);
    map.insert(a.symbol_id("u").unwrap(), t);
    let e2 = a.mul(t, u);
    let got = a.substitute(e2, &map);
    assert_eq!(got, a.mul(ut, t));
}

#[test]
fn free_symbols_and_dependence() {
    let mut a = Arena::new();
    let [x, y, _z] = [a.symbol("x"), a.symbol("y"), a.symbol("z")];
    let sy = a.sin(y);
    let e = a.mul(x, sy);
    let ids: Vec<usize> = a.free_symbols(&[e]).iter().map(|s| s.index()).collect();
    assert_eq!(ids, vec![0, 1]);
    assert!(a.depends_on(e, a.symbol_id("y").unwrap()));
    assert!(!a.depends_on(e, a.symbol_id("z").unwrap()));
    assert_eq!(a.symbol_name(a.symbol_id("y").unwrap()), "y");
    // Interning the same name again gives the same symbol.
    assert_eq!(a.symbol("x"), x);
    assert_eq!(a.symbol_count(), 3);
}

#[test]
fn arena_and_program_can_move_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Arena>();
    send_sync::<modeler::expr::Program>();
    let mut a = Arena::new();
    let x = a.symbol("x");
    let e = a.mul(x, x);
    let c = std::thread::spawn(move || {
        let c = a.canonical(e).unwrap();
        a.to_plain(c)
    })
    .join()
    .unwrap();
    assert_eq!(c, "x^2");
}
