//! The full 5-link models (and the reduced spine models) are sound mechanics.
//!
//! - `M` is symmetric positive definite at random states (generated code, Cholesky).
//! - Energy identity: with `b = Mdot Qd - dT/dQ` and `T = Qd^T M Qd / 2`,
//!   `Qd^T dT/dQ = Qd^T Mdot Qd / 2`, hence `Qd^T b = Qd^T Mdot Qd / 2`, i.e.
//!   `Qd^T (Mdot - 2 C) Qd = 0` for `b = C Qd` (the passivity of the Coriolis terms). Checked
//!   symbolically (canonical form is exactly zero) and numerically on the generated code.
//! - A passive simulation without contact (RK4, step 0.25 ms, 1 s) conserves `T + V_g + V_s` to 1e-9
//!   relative; the explicit spine force is fed Hooke's law `F_s = k (rest - c)`.
//! - With leg masses and inertias zero the torso rows of `M`, `b`, `g` and of `J_c` are
//!   exactly the reduced model's.

use std::collections::HashMap;
use std::path::PathBuf;

use generated::Model;
use modeler::expr::{Arena, ExprId, SymbolId};
use modeler::mechanics::time_derivative;
use modeler::{load_model, SymbolicModel};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn model(name: &str) -> SymbolicModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("models")
        .join(format!("{name}.toml"));
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn generated_model(name: &str) -> &'static dyn Model {
    generated::by_name(name).unwrap_or_else(|| panic!("no generated model {name}"))
}

fn runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

const MODELS: [&str; 4] = ["rigid_full", "hybrid_full", "revolute", "hybrid"];

#[test]
fn mass_matrix_is_symmetric_positive_definite_at_random_states() {
    for name in MODELS {
        let m = generated_model(name);
        let n = m.info().n_coordinates();
        let params = m.info().default_params();
        let mut run = runner(300);
        run.run(&proptest::collection::vec(-3.0..3.0f64, n), |mut q| {
            if let Some(spine) = m.info().spine {
                // A prismatic spine length stays positive (a negative one is unphysical but
                // still SPD; keep the physical range).
                if spine.kind == generated::JointKind::Prismatic {
                    q[spine.coordinate] = 0.3 + q[spine.coordinate].abs() / 10.0;
                }
            }
            let mut mass = vec![0.0; n * n];
            m.mass_matrix(&q, &params, &mut mass);
            let mm = DMatrix::from_row_slice(n, n, &mass);
            for i in 0..n {
                for j in 0..n {
                    prop_assert!(
                        (mm[(i, j)] - mm[(j, i)]).abs() <= 1e-12 * (1.0 + mm[(i, j)].abs())
                    );
                }
            }
            let eig = mm.clone().symmetric_eigen();
            let min = eig.eigenvalues.min();
            prop_assert!(min > 0.0, "{name}: smallest eigenvalue {min} at {q:?}");
            prop_assert!(mm.cholesky().is_some());
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// `Qd^T b - Qd^T Mdot Qd / 2` is exactly zero for the models without a spring term in `b`.
#[test]
fn coriolis_terms_are_passive_symbolically() {
    for name in MODELS {
        let mut m = model(name);
        let n = m.coordinates.len();
        let (q, qd) = (m.q.clone(), m.qd.clone());
        let a: &mut Arena = &mut m.arena;
        let mut terms = Vec::new();
        let half = a.rational(-1, 2).unwrap();
        for i in 0..n {
            let vi = a.symbol_expr(qd[i]);
            terms.push(a.mul(vi, m.bias[i]));
            for j in 0..n {
                let vj = a.symbol_expr(qd[j]);
                let mdot = time_derivative(a, m.mass_matrix[i][j], &q, &qd);
                terms.push(a.product(&[half, vi, mdot, vj]));
            }
        }
        let total = a.sum(&terms);
        let c = a.canonical(total).unwrap();
        assert!(
            a.is_zero(c),
            "{name}: Qd^T (b - Mdot Qd / 2) = {}",
            a.to_plain(c)
        );
    }
}

/// The same identity on the generated code, with `Mdot` by a central difference of `M`
/// along `Qd`.
#[test]
fn coriolis_terms_are_passive_numerically() {
    for name in MODELS {
        let m = generated_model(name);
        let n = m.info().n_coordinates();
        let params = m.info().default_params();
        let mut run = runner(200);
        let state = (
            proptest::collection::vec(-2.0..2.0f64, n),
            proptest::collection::vec(-3.0..3.0f64, n),
        );
        run.run(&state, |(q, qd)| {
            let mut b = vec![0.0; n];
            m.bias(&q, &qd, &params, &mut b);
            let h = 1e-5;
            let shifted = |s: f64| -> DMatrix<f64> {
                let qs: Vec<f64> = q.iter().zip(&qd).map(|(x, v)| x + s * v).collect();
                let mut mass = vec![0.0; n * n];
                m.mass_matrix(&qs, &params, &mut mass);
                DMatrix::from_row_slice(n, n, &mass)
            };
            let mdot = (shifted(h) - shifted(-h)) / (2.0 * h);
            let v = DVector::from_column_slice(&qd);
            let lhs: f64 = v.dot(&DVector::from_column_slice(&b));
            let rhs = 0.5 * v.dot(&(&mdot * &v));
            let spring = match m.info().spine {
                Some(s) if s.form == generated::SpringForm::Implicit => {
                    let k = params[m.info().param(s.stiffness).unwrap()];
                    let rest = params[m.info().param(s.rest).unwrap()];
                    qd[s.coordinate] * k * (q[s.coordinate] - rest)
                }
                _ => 0.0,
            };
            prop_assert!(
                (lhs - spring - rhs).abs() <= 1e-6 * (1.0 + lhs.abs()),
                "{name}: Qd.b = {lhs}, Qd.Mdot.Qd/2 = {rhs}"
            );
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

/// Passive dynamics `M(Q) Qdd = -b - g + S F_s` with `F_s = k (rest - c)` (explicit spine).
struct Passive {
    m: &'static dyn Model,
    params: Vec<f64>,
    n: usize,
    energy: usize,
}

impl Passive {
    fn new(name: &str) -> Passive {
        let m = generated_model(name);
        let info = m.info();
        Passive {
            m,
            params: info.default_params(),
            n: info.n_coordinates(),
            energy: info.function("energy").expect("energy function"),
        }
    }

    fn spring(&self) -> Option<(usize, f64, f64)> {
        let s = self.m.info().spine?;
        let k = self.params[self.m.info().param(s.stiffness).unwrap()];
        let rest = self.params[self.m.info().param(s.rest).unwrap()];
        Some((s.coordinate, k, rest))
    }

    /// `(Qd, Qdd)` at state `(Q, Qd)`.
    fn rate(&self, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        let (q, qd) = x.split_at(n);
        let mut mass = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        let mut g = vec![0.0; n];
        self.m.mass_matrix(q, &self.params, &mut mass);
        self.m.bias(q, qd, &self.params, &mut b);
        self.m.gravity(q, &self.params, &mut g);
        let mut rhs = DVector::from_iterator(n, b.iter().zip(&g).map(|(b, g)| -b - g));
        if let Some((c, k, rest)) = self.spring() {
            if self.m.info().spine.unwrap().form == generated::SpringForm::Explicit {
                rhs[c] += k * (rest - q[c]);
            }
        }
        let a = DMatrix::from_row_slice(n, n, &mass)
            .cholesky()
            .expect("M is SPD")
            .solve(&rhs);
        qd.iter().copied().chain(a.iter().copied()).collect()
    }

    /// `[T, V_g, V_s]` from the generated `energy` function.
    fn energy(&self, x: &[f64]) -> [f64; 3] {
        let f = &self.m.info().functions[self.energy];
        let mut args = x.to_vec();
        if let Some(block) = f.block("spring") {
            let (_, k, rest) = self.spring().unwrap();
            args.truncate(block.offset);
            args.extend([k, rest]);
        }
        assert_eq!(args.len(), f.n_args);
        let mut out = [0.0; 3];
        self.m.eval(self.energy, &args, &self.params, &mut out);
        out
    }

    fn rk4(&self, x: &[f64], dt: f64) -> Vec<f64> {
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| a + s * b).collect()
        };
        let k1 = self.rate(x);
        let k2 = self.rate(&add(x, &k1, dt / 2.0));
        let k3 = self.rate(&add(x, &k2, dt / 2.0));
        let k4 = self.rate(&add(x, &k3, dt));
        (0..x.len())
            .map(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect()
    }
}

#[test]
fn passive_simulation_conserves_energy() {
    // Start 1 m up, legs bent, everything moving.
    let cases: [(&str, Vec<f64>, Vec<f64>); 3] = [
        (
            "rigid_full",
            vec![0.0, 1.0, 0.2, 0.3, 0.8, -0.2, -0.9],
            vec![1.0, 0.5, -1.0, 2.0, -3.0, 1.5, 2.5],
        ),
        (
            "hybrid_full",
            vec![0.0, 1.0, 0.2, 0.45, 0.3, 0.8, -0.2, -0.9],
            vec![1.0, 0.5, -1.0, 0.3, 2.0, -3.0, 1.5, 2.5],
        ),
        (
            "revolute",
            vec![0.0, 1.0, 0.1, 0.3],
            vec![1.0, 0.5, -1.0, 2.0],
        ),
    ];
    for (name, q0, qd0) in cases {
        let sim = Passive::new(name);
        let mut x: Vec<f64> = q0.iter().chain(&qd0).copied().collect();
        let e0 = sim.energy(&x);
        let total0: f64 = e0.iter().sum();
        let dt = 2.5e-4;
        let mut max_drift: f64 = 0.0;
        let mut kinetic_range = (e0[0], e0[0]);
        for _ in 0..4000 {
            x = sim.rk4(&x, dt);
            let e = sim.energy(&x);
            let total: f64 = e.iter().sum();
            max_drift = max_drift.max((total - total0).abs());
            kinetic_range = (kinetic_range.0.min(e[0]), kinetic_range.1.max(e[0]));
        }
        let relative = max_drift / total0.abs();
        eprintln!("{name}: E0 = {total0:.6} J, max |E - E0| / |E0| = {relative:.3e}, T in [{:.3}, {:.3}] J", kinetic_range.0, kinetic_range.1);
        // Not vacuous: the body falls and swings, so energy really moves between its forms.
        assert!(
            kinetic_range.1 - kinetic_range.0 > 10.0,
            "{name}: T barely changed"
        );
        assert!(
            relative < 1e-9,
            "{name}: relative energy drift {relative:e}"
        );
    }
}

/// Copy an expression of another arena into `to` through its plain form (which the expression
/// engine guarantees to read back), canonical.
fn transfer(from: &Arena, e: ExprId, to: &mut Arena) -> ExprId {
    let text = from.to_plain(e);
    let parsed = to.parse(&text).unwrap();
    to.canonical(parsed).unwrap()
}

#[test]
fn massless_legs_reduce_to_the_reduced_model() {
    for (full_name, reduced_name, torso) in
        [("rigid_full", "rigid", 3), ("hybrid_full", "hybrid", 4)]
    {
        let mut full = model(full_name);
        let reduced = model(reduced_name);
        let zero = full.arena.zero();
        let massless: HashMap<SymbolId, ExprId> = full
            .params
            .iter()
            .filter(|p| {
                ["m_1", "m_2", "m_3", "m_4", "I_1", "I_2", "I_3", "I_4"].contains(&p.name.as_str())
            })
            .map(|p| (p.symbol, zero))
            .collect();
        assert_eq!(massless.len(), 8);
        let reduce = |a: &mut Arena, e: ExprId| {
            let s = a.substitute(e, &massless);
            a.canonical(s).unwrap()
        };
        for i in 0..torso {
            for j in 0..torso {
                let got = reduce(&mut full.arena, full.mass_matrix[i][j]);
                let want = transfer(&reduced.arena, reduced.mass_matrix[i][j], &mut full.arena);
                assert_eq!(
                    got,
                    want,
                    "{full_name}: M[{i}][{j}] {}",
                    full.arena.to_plain(got)
                );
            }
            let got = reduce(&mut full.arena, full.bias[i]);
            let want = transfer(&reduced.arena, reduced.bias[i], &mut full.arena);
            assert_eq!(
                got,
                want,
                "{full_name}: b[{i}] {}",
                full.arena.to_plain(got)
            );
            let got = reduce(&mut full.arena, full.gravity[i]);
            let want = transfer(&reduced.arena, reduced.gravity[i], &mut full.arena);
            assert_eq!(got, want, "{full_name}: g[{i}]");
            // The contact Jacobians' torso columns: the same feet, the same generalized forces.
            for (c, rows) in full.mechanics.contact_jacobians.iter().enumerate() {
                for axis in 0..2 {
                    let want = transfer(
                        &reduced.arena,
                        reduced.mechanics.contact_jacobians[c][axis][i],
                        &mut full.arena,
                    );
                    assert_eq!(rows[axis][i], want, "{full_name}: J_c[{c}][{axis}][{i}]");
                }
            }
        }
        // The leg rows are not trivially zero before the substitution (the test can fail).
        assert!(!full.arena.is_zero(full.mass_matrix[torso][torso]));
        let legs_off = reduce(&mut full.arena, full.mass_matrix[0][torso]);
        assert!(full.arena.is_zero(legs_off));
        assert!(!full.arena.is_zero(full.mass_matrix[0][torso]));
    }
}
