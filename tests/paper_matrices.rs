//! The derived reduced terms are the paper's matrices.
//!
//! The paper's `M_r, b_r, g_r` (eq. rigid_EoM_terms), `M_s, b_s, g_s` (eq.
//! springy_EoM_implicit_terms) and the explicit `b_s` (eq. springy_EoM_explicit_terms) are
//! typed below by hand, in the paper's notation (`m_b = m_f + m_h`, `I_b = I_f + I_h`).
//! They are compared with what the modeler derives from `models/*.toml`
//! - symbolically: after canonical simplification the ids are equal;
//! - numerically: the generated Rust (`generated::by_name`) agrees with the hand-typed
//!   matrices at 1000 random states and parameter sets each.

use std::collections::HashMap;
use std::path::PathBuf;

use modeler::expr::{ExprId, SymbolId};
use modeler::{load_model, SymbolicModel};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn model(name: &str) -> SymbolicModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(format!("{name}.toml"));
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The paper's terms, typed by hand into the model's arena and canonicalized.
struct PaperTerms {
    mass: Vec<Vec<ExprId>>,
    bias: Vec<ExprId>,
    gravity: Vec<ExprId>,
}

fn typed(m: &mut SymbolicModel, mass: &[&[&str]], bias: &[&str], gravity: &[&str]) -> PaperTerms {
    let mut parse = |text: &str| {
        let e = m.arena.parse(text).unwrap();
        m.arena.canonical(e).unwrap()
    };
    PaperTerms {
        mass: mass
            .iter()
            .map(|row| row.iter().map(|t| parse(t)).collect())
            .collect(),
        bias: bias.iter().map(|t| parse(t)).collect(),
        gravity: gravity.iter().map(|t| parse(t)).collect(),
    }
}

/// Paper eq. rigid_EoM_terms.
fn paper_rigid(m: &mut SymbolicModel) -> PaperTerms {
    typed(
        m,
        &[&["m_B", "0", "0"], &["0", "m_B", "0"], &["0", "0", "I_B"]],
        &["0", "0", "0"],
        &["0", "g*m_B", "0"],
    )
}

/// Paper eq. springy_EoM_implicit_terms (M_s, b_s, g_s), with s_theta = sin(theta) etc.
const M_S: [[&str; 4]; 4] = [
    ["(m_f + m_h)", "0", "-m_f*sin(theta)*l_s", "m_f*cos(theta)"],
    ["0", "(m_f + m_h)", "-m_f*cos(theta)*l_s", "-m_f*sin(theta)"],
    [
        "-m_f*sin(theta)*l_s",
        "-m_f*cos(theta)*l_s",
        "m_f*l_s^2 + (I_f + I_h)",
        "0",
    ],
    ["m_f*cos(theta)", "-m_f*sin(theta)", "0", "m_f"],
];
const B_S_COMMON: [&str; 3] = [
    "-m_f*theta_dot*(2*sin(theta)*l_s_dot + cos(theta)*l_s*theta_dot)",
    "m_f*sin(theta)*l_s*theta_dot^2 - 2*m_f*cos(theta)*l_s_dot*theta_dot",
    "2*m_f*l_s_dot*l_s*theta_dot",
];
const G_S: [&str; 4] = [
    "0",
    "g*(m_f + m_h)",
    "-g*m_f*cos(theta)*l_s",
    "-g*m_f*sin(theta)",
];

fn paper_hybrid(m: &mut SymbolicModel, implicit: bool) -> PaperTerms {
    let last = if implicit {
        "-m_f*l_s*theta_dot^2 - k_s*l_rest + k_s*l_s"
    } else {
        "-m_f*l_s*theta_dot^2"
    };
    let bias = [B_S_COMMON[0], B_S_COMMON[1], B_S_COMMON[2], last];
    let rows: Vec<&[&str]> = M_S.iter().map(|r| r.as_slice()).collect();
    typed(m, &rows, &bias, &G_S)
}

fn assert_symbolically_equal(m: &SymbolicModel, paper: &PaperTerms) {
    let show = |e: ExprId| m.arena.to_plain(e);
    let n = m.coordinates.len();
    for i in 0..n {
        for j in 0..n {
            assert_eq!(
                m.mass_matrix[i][j],
                paper.mass[i][j],
                "{}: M[{i}][{j}] derived {} vs paper {}",
                m.name,
                show(m.mass_matrix[i][j]),
                show(paper.mass[i][j])
            );
        }
        assert_eq!(
            m.bias[i],
            paper.bias[i],
            "{}: b[{i}] derived {} vs paper {}",
            m.name,
            show(m.bias[i]),
            show(paper.bias[i])
        );
        assert_eq!(
            m.gravity[i],
            paper.gravity[i],
            "{}: g[{i}] derived {} vs paper {}",
            m.name,
            show(m.gravity[i]),
            show(paper.gravity[i])
        );
    }
}

#[test]
fn rigid_terms_are_the_papers_symbolically() {
    let mut m = model("rigid");
    let paper = paper_rigid(&mut m);
    assert_symbolically_equal(&m, &paper);
}

#[test]
fn hybrid_implicit_terms_are_the_papers_symbolically() {
    let mut m = model("hybrid_implicit");
    let paper = paper_hybrid(&mut m, true);
    assert_symbolically_equal(&m, &paper);
}

#[test]
fn hybrid_explicit_terms_are_the_papers_symbolically() {
    let mut m = model("hybrid");
    let paper = paper_hybrid(&mut m, false);
    assert_symbolically_equal(&m, &paper);
    // The explicit b_s holds no spring term: the implicit row is not what it derives.
    let implicit_row = m
        .arena
        .parse("-m_f*l_s*theta_dot^2 - k_s*l_rest + k_s*l_s")
        .unwrap();
    let implicit_row = m.arena.canonical(implicit_row).unwrap();
    assert_ne!(m.bias[3], implicit_row);
}

/// A deliberately wrong paper term (sign of the Coriolis term flipped) is not accepted: the
/// comparison can fail.
#[test]
fn a_wrong_term_is_detected() {
    let mut m = model("hybrid_implicit");
    let wrong = m
        .arena
        .parse("m_f*l_s*theta_dot^2 - k_s*l_rest + k_s*l_s")
        .unwrap();
    let wrong = m.arena.canonical(wrong).unwrap();
    assert_ne!(m.bias[3], wrong);
}

/// Values for every symbol of the model: state `(q, qd)` and parameters `params`.
fn values(m: &SymbolicModel, q: &[f64], qd: &[f64], params: &[f64]) -> HashMap<SymbolId, f64> {
    let mut v = HashMap::new();
    for (s, x) in m.q.iter().zip(q) {
        v.insert(*s, *x);
    }
    for (s, x) in m.qd.iter().zip(qd) {
        v.insert(*s, *x);
    }
    for (p, x) in m.params.iter().zip(params) {
        v.insert(p.symbol, *x);
    }
    v
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-10 * (1.0 + a.abs().max(b.abs()))
}

/// The generated model agrees with the hand-typed paper terms at 1000 random states, with
/// the physical parameters drawn at random too (positive masses, inertias, lengths).
fn numeric_check(name: &str, paper_of: fn(&mut SymbolicModel) -> PaperTerms) {
    let mut m = model(name);
    let paper = paper_of(&mut m);
    let generated = generated::by_name(name).expect("generated model");
    let info = generated.info();
    assert_eq!(info.coordinates, m.coordinates.as_slice());
    let names: Vec<&str> = info.params.iter().map(|p| p.name).collect();
    let ours: Vec<&str> = m.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ours, "parameter order");
    let n = m.coordinates.len();
    let np = m.params.len();
    let state = (
        proptest::collection::vec(-3.0..3.0f64, n),
        proptest::collection::vec(-5.0..5.0f64, n),
        proptest::collection::vec(0.05..30.0f64, np),
    );
    let mut runner = TestRunner::new(Config {
        cases: 1000,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&state, |(q, qd, params)| {
            let v = values(&m, &q, &qd, &params);
            let eval = |e: ExprId| m.arena.eval(e, &|s| v[&s]);
            let mut mass = vec![0.0; n * n];
            let mut bias = vec![0.0; n];
            let mut gravity = vec![0.0; n];
            generated.mass_matrix(&q, &params, &mut mass);
            generated.bias(&q, &qd, &params, &mut bias);
            generated.gravity(&q, &params, &mut gravity);
            for i in 0..n {
                for j in 0..n {
                    let want = eval(paper.mass[i][j]);
                    prop_assert!(
                        close(mass[i * n + j], want),
                        "M[{i}][{j}]: {} vs {want}",
                        mass[i * n + j]
                    );
                }
                let want = eval(paper.bias[i]);
                prop_assert!(close(bias[i], want), "b[{i}]: {} vs {want}", bias[i]);
                let want = eval(paper.gravity[i]);
                prop_assert!(close(gravity[i], want), "g[{i}]: {} vs {want}", gravity[i]);
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
}

#[test]
fn generated_rigid_matches_the_paper_at_random_states() {
    numeric_check("rigid", paper_rigid);
}

#[test]
fn generated_hybrid_implicit_matches_the_paper_at_random_states() {
    numeric_check("hybrid_implicit", |m| paper_hybrid(m, true));
}

#[test]
fn generated_hybrid_explicit_matches_the_paper_at_random_states() {
    numeric_check("hybrid", |m| paper_hybrid(m, false));
}
