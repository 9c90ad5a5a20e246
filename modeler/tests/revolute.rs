//! The revolute-spine model loads and its terms are sane: M symmetric positive definite,
//! the energy identity `Qd^T b = Qd^T Mdot Qd / 2`, and straight (`phi = 0`) it is the rigid
//! torso of Table I.

use std::path::PathBuf;

use modeler::mechanics::time_derivative;
use modeler::{load_model, SpineKind, SymbolicModel};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn model() -> SymbolicModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models/revolute.toml");
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Cholesky of a small dense symmetric matrix; `None` unless positive definite.
fn cholesky(a: &[Vec<f64>]) -> Option<Vec<Vec<f64>>> {
    let n = a.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = a[i][i] - s;
                if d <= 0.0 {
                    return None;
                }
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (a[i][j] - s) / l[j][j];
            }
        }
    }
    Some(l)
}

#[test]
fn loads_with_a_revolute_spine() {
    let m = model();
    assert_eq!(m.coordinates, ["x_h", "z_h", "theta_h", "phi"]);
    let spine = m.spine.as_ref().unwrap();
    assert_eq!(spine.kind, SpineKind::Revolute);
    assert_eq!(spine.coordinate, 3);
    assert_eq!(
        (spine.stiffness.as_str(), spine.rest.as_str()),
        ("k_phi", "phi_rest")
    );
    assert_eq!(
        (spine.lock_initial.as_str(), spine.lock_final.as_str()),
        ("phi_init", "phi_final")
    );
}

#[test]
fn mass_matrix_is_spd_at_random_states() {
    let m = model();
    let mut rng = StdRng::seed_from_u64(11);
    let n = 4;
    for _ in 0..500 {
        let q: Vec<f64> = (0..n).map(|_| rng.random_range(-3.2..3.2)).collect();
        let value = |s: modeler::expr::SymbolId| {
            if let Some(i) = m.q.iter().position(|&x| x == s) {
                return q[i];
            }
            m.params
                .iter()
                .find(|p| p.symbol == s)
                .map(|p| p.default)
                .expect("a parameter")
        };
        let mm: Vec<Vec<f64>> = m
            .mass_matrix
            .iter()
            .map(|row| row.iter().map(|&e| m.arena.eval(e, &value)).collect())
            .collect();
        for i in 0..n {
            for j in 0..n {
                assert_eq!(m.mass_matrix[i][j], m.mass_matrix[j][i]);
            }
        }
        assert!(cholesky(&mm).is_some(), "not SPD at {q:?}: {mm:?}");
    }
}

#[test]
fn coriolis_terms_are_passive() {
    let mut m = model();
    let (q, qd) = (m.q.clone(), m.qd.clone());
    let a = &mut m.arena;
    let minus_half = a.rational(-1, 2).unwrap();
    let mut terms = Vec::new();
    for i in 0..4 {
        let vi = a.symbol_expr(qd[i]);
        terms.push(a.mul(vi, m.bias[i]));
        for j in 0..4 {
            let vj = a.symbol_expr(qd[j]);
            let mdot = time_derivative(a, m.mass_matrix[i][j], &q, &qd);
            terms.push(a.product(&[minus_half, vi, mdot, vj]));
        }
    }
    let total = a.sum(&terms);
    let c = a.canonical(total).unwrap();
    assert!(a.is_zero(c), "{}", a.to_plain(c));
    // And b is not trivially zero (the identity is not vacuous).
    assert!(!a.is_zero(m.bias[3]));
}

#[test]
fn straight_it_is_the_rigid_torso_of_table_one() {
    let m = model();
    let value = |s: modeler::expr::SymbolId| {
        if m.q.contains(&s) {
            return 0.0; // theta_h = phi = 0 (x_h, z_h do not enter M)
        }
        m.params
            .iter()
            .find(|p| p.symbol == s)
            .map(|p| p.default)
            .expect("a parameter")
    };
    let total = m.arena.eval(m.mass_matrix[0][0], &value);
    assert!((total - 22.5).abs() < 1e-12);
    // About the hind CoM the pitch inertia is I_B + m_B d^2, d = 0.2 m to the torso centre.
    let pitch = m.arena.eval(m.mass_matrix[2][2], &value);
    assert!((pitch - (1.05 + 22.5 * 0.2 * 0.2)).abs() < 1e-12, "{pitch}");
}
