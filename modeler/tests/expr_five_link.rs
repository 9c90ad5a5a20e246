//! The canonical form on a realistic matrix: the full elastic 5-link mass matrix
//! (built in `benches/fixtures/five_link.rs`). Canonical entries evaluate like the raw
//! Hessian, the matrix is structurally symmetric, and with massless legs the torso block is
//! exactly the paper's `M_s`.

use std::collections::HashMap;

use modeler::expr::{Arena, ExprId};
use rand::{Rng, SeedableRng};

#[path = "../benches/fixtures/five_link.rs"]
mod five_link;

#[test]
fn canonical_five_link_mass_matrix_is_symmetric_and_evaluates_like_the_hessian() {
    let mut model = five_link::build();
    let a = &mut model.arena;
    let n = model.rates.len();
    let raw: Vec<ExprId> = model.mass_matrix.iter().flatten().copied().collect();
    let canon = a.canonical_many(&raw).unwrap();
    for i in 0..n {
        for j in 0..n {
            assert_eq!(
                canon[i * n + j],
                canon[j * n + i],
                "M[{i}][{j}] vs M[{j}][{i}]"
            );
        }
    }
    // M does not depend on the rates, nor on the base position.
    for &r in &model.rates {
        assert!(canon.iter().all(|&e| !a.depends_on(e, r)));
    }
    assert!(canon
        .iter()
        .all(|&e| !a.depends_on(e, model.coordinates[0])));
    let raw_prog = a.compile(&raw);
    let canon_prog = a.compile(&canon);
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for _ in 0..200 {
        let values: Vec<f64> = (0..a.symbol_count())
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
        let x = raw_prog.eval_vec(&values).unwrap();
        let y = canon_prog.eval_vec(&values).unwrap();
        for (u, v) in x.iter().zip(&y) {
            assert!((u - v).abs() <= 1e-10 * (1.0 + u.abs()), "{u} vs {v}");
        }
    }
}

#[test]
fn massless_legs_leave_the_papers_hybrid_mass_matrix() {
    let mut model = five_link::build();
    let a: &mut Arena = &mut model.arena;
    let mut zero_legs = HashMap::new();
    for i in 1..=4 {
        for name in [format!("m_{i}"), format!("I_{i}")] {
            let s = a.symbol_id(&name).unwrap();
            zero_legs.insert(s, a.zero());
        }
    }
    let torso: Vec<ExprId> = (0..4)
        .flat_map(|i| model.mass_matrix[i][..4].to_vec())
        .collect();
    let reduced = a.substitute_many(&torso, &zero_legs);
    let got = a.canonical_many(&reduced).unwrap();
    // The paper's M_s with m_b = m_f + m_h and I_b = I_f + I_h, typed as text.
    let paper = [
        "m_f + m_h",
        "0",
        "-m_f*sin(theta)*l_s",
        "m_f*cos(theta)",
        "0",
        "m_f + m_h",
        "-m_f*cos(theta)*l_s",
        "-m_f*sin(theta)",
        "-m_f*sin(theta)*l_s",
        "-m_f*cos(theta)*l_s",
        "m_f*l_s^2 + I_f + I_h",
        "0",
        "m_f*cos(theta)",
        "-m_f*sin(theta)",
        "0",
        "m_f",
    ];
    for (k, text) in paper.iter().enumerate() {
        let e = a.parse(text).unwrap();
        let want = a.canonical(e).unwrap();
        assert_eq!(
            got[k],
            want,
            "M_s[{}][{}]: got {}",
            k / 4,
            k % 4,
            a.to_plain(got[k])
        );
    }
    // The leg rows are not zero in the full model: the test above is not vacuous.
    let full = a.canonical(model.mass_matrix[4][4]).unwrap();
    assert!(!a.is_zero(full));
}

#[test]
fn canonical_coriolis_vector_evaluates_like_the_raw_one_and_satisfies_the_energy_identity() {
    let mut model = five_link::build();
    let bias = model.bias();
    let a = &mut model.arena;
    let canon = a.canonical_many(&bias).unwrap();
    let raw_prog = a.compile(&bias);
    let canon_prog = a.compile(&canon);
    // Energy identity (the skew-symmetry of Mdot - 2C): with T = 1/2 Qdot^T M Qdot,
    // Qdot . dT/dQ = 1/2 Qdot^T Mdot Qdot, so Qdot . b = 1/2 Qdot^T Mdot Qdot exactly.
    let n = model.rates.len();
    let qd: Vec<ExprId> = model.rates.iter().map(|&r| a.symbol_expr(r)).collect();
    let mut mdot_terms = Vec::new();
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let d = a.diff(model.mass_matrix[i][j], model.coordinates[k]);
                mdot_terms.push(a.product(&[d, qd[k], qd[i], qd[j]]));
            }
        }
    }
    let quad = a.sum(&mdot_terms);
    let half = a.rational(1, 2).unwrap();
    let half_quad = a.mul(half, quad);
    let power: Vec<ExprId> = (0..n).map(|i| a.mul(qd[i], canon[i])).collect();
    let qb = a.sum(&power);
    assert!(a.equivalent(qb, half_quad).unwrap());
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for _ in 0..100 {
        let values: Vec<f64> = (0..a.symbol_count())
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
        let x = raw_prog.eval_vec(&values).unwrap();
        let y = canon_prog.eval_vec(&values).unwrap();
        for (u, v) in x.iter().zip(&y) {
            assert!((u - v).abs() <= 1e-9 * (1.0 + u.abs()), "{u} vs {v}");
        }
    }
}
