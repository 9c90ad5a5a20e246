//! The canonical form decides the trigonometric-polynomial identities the project relies
//! on, and reproduces the paper's hybrid mass matrix from a kinetic energy.

use modeler::expr::{Arena, ExprId, SymbolId};

fn sym(a: &mut Arena, name: &str) -> (ExprId, SymbolId) {
    let e = a.symbol(name);
    (e, a.symbol_id(name).unwrap())
}

#[test]
fn pythagorean_identity_is_one() {
    let mut a = Arena::new();
    let t = a.symbol("theta");
    let s = a.sin(t);
    let c = a.cos(t);
    let s2 = a.square(s);
    let c2 = a.square(c);
    let e = a.add(s2, c2);
    assert_ne!(e, a.one(), "construction alone does not apply the identity");
    assert_eq!(a.canonical(e).unwrap(), a.one());
    // Also for an angle sum and with a coefficient: 3 sin^2(a+b) + 3 cos^2(a+b) = 3.
    let b = a.symbol("b");
    let ab = a.add(t, b);
    let s = a.sin(ab);
    let c = a.cos(ab);
    let s2 = a.square(s);
    let c2 = a.square(c);
    let sum = a.add(s2, c2);
    let three = a.int(3);
    let e = a.mul(three, sum);
    assert_eq!(a.canonical(e).unwrap(), three);
}

#[test]
fn binomial_square_minus_its_expansion_is_zero() {
    let mut a = Arena::new();
    let [x, y] = [a.symbol("a"), a.symbol("b")];
    let s = a.add(x, y);
    let sq = a.square(s);
    let x2 = a.square(x);
    let y2 = a.square(y);
    let two = a.int(2);
    let xy2 = a.product(&[two, x, y]);
    let (n1, n2, n3) = (a.neg(x2), a.neg(xy2), a.neg(y2));
    let e = a.sum(&[sq, n1, n2, n3]);
    assert_ne!(e, a.zero());
    assert_eq!(a.canonical(e).unwrap(), a.zero());
}

#[test]
fn angle_sum_formulas() {
    let mut a = Arena::new();
    let [x, y] = [a.symbol("a"), a.symbol("b")];
    let xy = a.add(x, y);
    let (sa, ca, sb, cb) = (a.sin(x), a.cos(x), a.sin(y), a.cos(y));
    let lhs = a.sin(xy);
    let t1 = a.mul(sa, cb);
    let t2 = a.mul(ca, sb);
    let rhs = a.add(t1, t2);
    assert!(a.equivalent(lhs, rhs).unwrap());
    let lhs = a.cos(xy);
    let t1 = a.mul(ca, cb);
    let t2 = a.mul(sa, sb);
    let rhs = a.sub(t1, t2);
    assert!(a.equivalent(lhs, rhs).unwrap());
    // cos(a - b) and a triple angle: sin(3a) = 3 sin a - 4 sin^3 a.
    let amb = a.sub(x, y);
    let lhs = a.cos(amb);
    let t1 = a.mul(ca, cb);
    let t2 = a.mul(sa, sb);
    let rhs = a.add(t1, t2);
    assert!(a.equivalent(lhs, rhs).unwrap());
    let three = a.int(3);
    let x3 = a.mul(three, x);
    let lhs = a.sin(x3);
    let four = a.int(4);
    let sa3 = a.pow(sa, 3);
    let t1 = a.mul(three, sa);
    let t2 = a.mul(four, sa3);
    let rhs = a.sub(t1, t2);
    assert!(a.equivalent(lhs, rhs).unwrap());
    // A wrong identity is not accepted: sin(a+b) != sin a + sin b.
    let wrong = a.add(sa, sb);
    let lhs = a.sin(xy);
    assert!(!a.equivalent(lhs, wrong).unwrap());
}

#[test]
fn opaque_angles_are_sign_normalized_and_keep_the_identity() {
    let mut a = Arena::new();
    let t = a.symbol("t");
    let half = a.rational(1, 2).unwrap();
    let h = a.mul(half, t); // t/2 is not an integer combination: an opaque angle
    let mh = a.neg(h);
    let s1 = a.sin(h);
    let s2 = a.sin(mh);
    let e = a.add(s1, s2);
    assert_eq!(a.canonical(e).unwrap(), a.zero());
    let c = a.cos(mh);
    let s2sq = a.square(s1);
    let csq = a.square(c);
    let e = a.add(s2sq, csq);
    assert_eq!(a.canonical(e).unwrap(), a.one());
    // sin(t + 1) expands with opaque sin(1), cos(1).
    let one = a.one();
    let t1 = a.add(t, one);
    let lhs = a.sin(t1);
    let (st, ct, s1c, c1c) = (a.sin(t), a.cos(t), a.sin(one), a.cos(one));
    let p = a.mul(st, c1c);
    let q = a.mul(ct, s1c);
    let rhs = a.add(p, q);
    assert!(a.equivalent(lhs, rhs).unwrap());
}

#[test]
fn rigid_body_mass_matrix_entry_reduces() {
    // m_f*(cos(t)^2*l^2 + sin(t)^2*l^2) -> m_f*l^2
    let mut a = Arena::new();
    let [m, t, l] = [a.symbol("m_f"), a.symbol("t"), a.symbol("l")];
    let (s, c) = (a.sin(t), a.cos(t));
    let l2 = a.square(l);
    let c2 = a.square(c);
    let s2 = a.square(s);
    let p = a.mul(c2, l2);
    let q = a.mul(s2, l2);
    let inner = a.add(p, q);
    let e = a.mul(m, inner);
    let want = a.mul(m, l2);
    assert_eq!(a.canonical(e).unwrap(), want);
    assert_eq!(a.to_plain(want), "m_f*l^2");
}

#[test]
fn canonical_is_idempotent_and_deterministic() {
    let mut a = Arena::new();
    let [t, q1, q2, l] = [
        a.symbol("theta"),
        a.symbol("q1"),
        a.symbol("q2"),
        a.symbol("l"),
    ];
    let tq = a.sum(&[q1, q2]);
    let ang = a.sub(tq, t);
    let c = a.cos(ang);
    let s = a.sin(ang);
    let two = a.int(2);
    let cl = a.product(&[two, l, c]);
    let sq = a.square(s);
    let e = a.add(cl, sq);
    let inv = a.pow(l, -1);
    let e = a.mul(e, inv);
    let c1 = a.canonical(e).unwrap();
    assert_eq!(a.canonical(c1).unwrap(), c1);
    assert_eq!(a.canonical(e).unwrap(), c1);
    let printed = a.to_plain(c1);
    // A fresh arena built in a different order prints the same canonical form.
    let mut b = Arena::new();
    let [l, q2, q1, t] = [
        b.symbol("l"),
        b.symbol("q2"),
        b.symbol("q1"),
        b.symbol("theta"),
    ];
    let _ = (l, q1, q2, t);
    let e2 = b.parse(&a.to_plain(e)).unwrap();
    let c2 = b.canonical(e2).unwrap();
    assert!(b.canonical(c2).unwrap() == c2);
    let back = b.parse(&printed).unwrap();
    assert_eq!(b.canonical(back).unwrap(), c2);
    assert_eq!(
        b.to_plain(c2),
        printed,
        "printing does not depend on creation order"
    );
    assert_eq!(b.to_latex(c2), a.to_latex(c1));
}

#[test]
fn division_by_polynomials_is_normalized() {
    let mut a = Arena::new();
    let [x, y] = [a.symbol("x"), a.symbol("y")];
    let s = a.add(x, y);
    let two = a.int(2);
    let s2 = a.mul(two, s); // 2x + 2y
    let one = a.one();
    let lhs = a.div(one, s2);
    let half = a.rational(1, 2).unwrap();
    let inv = a.pow(s, -1);
    let rhs = a.mul(half, inv);
    assert!(a.equivalent(lhs, rhs).unwrap());
    // Laurent monomials: x/x^3 = x^-2, and sqrt(x)^3 = x sqrt(x).
    let x3 = a.pow(x, 3);
    let q = a.div(x, x3);
    let x_2 = a.pow(x, -2);
    assert_eq!(a.canonical(q).unwrap(), x_2);
    let r = a.sqrt(s);
    let r3 = a.pow(r, 3);
    let rs = a.mul(s, r);
    assert!(a.equivalent(r3, rs).unwrap());
    // Division by the zero polynomial is an error, not a panic.
    let d = a.sub(s, s);
    let zero_poly = a.sub(x, x);
    assert_eq!(d, zero_poly);
    let xy = a.mul(x, y);
    let yx = a.mul(y, x);
    let z = {
        let diff = a.sub(xy, yx);
        a.sin(diff)
    };
    assert_eq!(z, a.zero());
    let c = a.cos(x);
    let c2 = a.square(c);
    let s = a.sin(x);
    let s2 = a.square(s);
    let pyth = a.add(c2, s2);
    let pm1 = a.sub(pyth, one); // zero as a function, not structurally
    let bad = a.pow(pm1, -1);
    assert!(a.canonical(bad).is_err());
}

/// Kinetic energy of the two spine halves (spec: fore CoM at p_h + l_s e(theta),
/// e = (cos theta, -sin theta)); its velocity Hessian must be the paper's M_s.
#[test]
fn hybrid_mass_matrix_from_kinetic_energy_is_the_papers() {
    let mut a = Arena::new();
    let (_xh, _) = sym(&mut a, "x_h");
    let (_zh, _) = sym(&mut a, "z_h");
    let (th, _) = sym(&mut a, "theta");
    let (ls, _) = sym(&mut a, "l_s");
    let (xd, sxd) = sym(&mut a, "x_h_dot");
    let (zd, szd) = sym(&mut a, "z_h_dot");
    let (td, std) = sym(&mut a, "theta_dot");
    let (ld, sld) = sym(&mut a, "l_s_dot");
    let [mf, mh, ib] = [a.symbol("m_f"), a.symbol("m_h"), a.symbol("I_b")];
    let (s, c) = (a.sin(th), a.cos(th));
    // Fore CoM velocity: d/dt (x_h + l_s cos th, z_h - l_s sin th).
    let ldc = a.mul(ld, c);
    let lstd_s = a.product(&[ls, td, s]);
    let n = a.neg(lstd_s);
    let vfx = a.sum(&[xd, ldc, n]);
    let lds = a.mul(ld, s);
    let lstd_c = a.product(&[ls, td, c]);
    let (n1, n2) = (a.neg(lds), a.neg(lstd_c));
    let vfz = a.sum(&[zd, n1, n2]);
    let half = a.rational(1, 2).unwrap();
    let vh2 = {
        let x2 = a.square(xd);
        let z2 = a.square(zd);
        a.add(x2, z2)
    };
    let vf2 = {
        let x2 = a.square(vfx);
        let z2 = a.square(vfz);
        a.add(x2, z2)
    };
    let t2 = a.square(td);
    let th_ = a.mul(mh, vh2);
    let tf = a.mul(mf, vf2);
    let tr = a.mul(ib, t2);
    let two_t = a.sum(&[th_, tf, tr]);
    let kinetic = a.mul(half, two_t);
    let qd = [sxd, szd, std, sld];
    let hess = a.hessian(kinetic, &qd);
    // The paper's matrix, typed by hand (m_b = m_f + m_h).
    let mb = a.add(mf, mh);
    let z = a.zero();
    let mfsl = a.product(&[mf, s, ls]);
    let mfcl = a.product(&[mf, c, ls]);
    let mfc = a.mul(mf, c);
    let mfs = a.mul(mf, s);
    let ls2 = a.square(ls);
    let mfl2 = a.mul(mf, ls2);
    let m33 = a.add(mfl2, ib);
    let (nsl, ncl, ns) = (a.neg(mfsl), a.neg(mfcl), a.neg(mfs));
    let paper = [
        [mb, z, nsl, mfc],
        [z, mb, ncl, ns],
        [nsl, ncl, m33, z],
        [mfc, ns, z, mf],
    ];
    for i in 0..4 {
        let got = a.canonical_many(&hess[i]).unwrap();
        let want = a.canonical_many(&paper[i]).unwrap();
        assert_eq!(
            got,
            want,
            "row {i}: got {:?}",
            got.iter().map(|&e| a.to_plain(e)).collect::<Vec<_>>()
        );
    }
}
