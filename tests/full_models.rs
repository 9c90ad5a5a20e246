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
//! - The revolute-spine model's `M`, `g` and points equal hand-written mechanics of its
//!   two torso halves (independent of the modeler; no paper matrices exist for it).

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

/// The revolute-spine model against hand-written mechanics of its model file's description
/// (not the modeler's): hind-half CoM `p_h = (x_h, z_h)`, body axis `e(θ) = (cos θ, −sin θ)`
/// (pitch nose-down positive), pin at `p_h + l_h/2 e(θ_h)`, fore CoM `l_f/2` further along
/// `e(θ_h + φ)`, fore hip at `l_f`, hind hip at `−l_h/2 e(θ_h)`; legs massless, a segment
/// at joint angle `q` of a parent with pitch `θ` pointing along `(sin(q − θ), −cos(q − θ))`.
/// `M = Σ m J_pᵀ J_p + Σ I ω_Qᵀ ω_Q` with the CoM Jacobians `J_p` by central differences,
/// `g = ∂V/∂Q` of `V = g Σ m z` by central differences, and every point of `points`
/// (hips, knees, feet), at random states.
#[test]
fn revolute_model_matches_hand_written_mechanics() {
    let m = generated_model("revolute");
    let info = m.info();
    let params = info.default_params();
    let p = |name: &str| params[info.param(name).unwrap_or_else(|| panic!("no {name}"))];
    let (m_f, m_h, i_f, i_h) = (p("m_f"), p("m_h"), p("I_f"), p("I_h"));
    let (l_f, l_h, grav) = (p("l_f"), p("l_h"), p("g"));
    let (l_1, l_2, l_3, l_4) = (p("l_1"), p("l_2"), p("l_3"), p("l_4"));
    let axis = |t: f64| [t.cos(), -t.sin()];
    let along = |o: [f64; 2], d: [f64; 2], l: f64| [o[0] + l * d[0], o[1] + l * d[1]];
    let segment = |q: f64, parent_pitch: f64| [(q - parent_pitch).sin(), -(q - parent_pitch).cos()];
    // The two CoMs for Q = [x_h, z_h, theta_h, phi].
    let coms = |q: &[f64]| -> [[f64; 2]; 2] {
        let hind = [q[0], q[1]];
        let pin = along(hind, axis(q[2]), l_h / 2.0);
        [hind, along(pin, axis(q[2] + q[3]), l_f / 2.0)]
    };
    let points_fn = info
        .functions
        .iter()
        .position(|f| f.name == "points")
        .expect("revolute has points");
    let h = 1e-6;
    let state = (
        proptest::collection::vec(-1.5..1.5f64, 4),
        proptest::collection::vec(-2.0..2.0f64, 4),
    );
    runner(50)
        .run(&state, |(q, legs)| {
            // CoM Jacobians by central differences: jac[body][coordinate] = d p / d Q_k.
            let mut jac = [[[0.0f64; 2]; 4]; 2];
            let mut dz = [0.0f64; 4];
            for k in 0..4 {
                let (mut plus, mut minus) = (q.clone(), q.clone());
                plus[k] += h;
                minus[k] -= h;
                let (cp, cm) = (coms(&plus), coms(&minus));
                for b in 0..2 {
                    for c in 0..2 {
                        jac[b][k][c] = (cp[b][c] - cm[b][c]) / (2.0 * h);
                    }
                }
                dz[k] =
                    grav * (m_h * (cp[0][1] - cm[0][1]) + m_f * (cp[1][1] - cm[1][1])) / (2.0 * h);
            }
            let omega = [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0]];
            let (masses, inertias) = ([m_h, m_f], [i_h, i_f]);
            let mut mass = vec![0.0; 16];
            m.mass_matrix(&q, &params, &mut mass);
            let mut gravity = vec![0.0; 4];
            m.gravity(&q, &params, &mut gravity);
            for r in 0..4 {
                for c in 0..4 {
                    let mut want = 0.0;
                    for b in 0..2 {
                        let dot = jac[b][r][0] * jac[b][c][0] + jac[b][r][1] * jac[b][c][1];
                        want += masses[b] * dot + inertias[b] * omega[b][r] * omega[b][c];
                    }
                    let got = mass[r * 4 + c];
                    prop_assert!(
                        (got - want).abs() <= 1e-6 * (1.0 + want.abs()),
                        "M[{r}][{c}] = {got}, hand-written {want} at {q:?}"
                    );
                }
                prop_assert!(
                    (gravity[r] - dz[r]).abs() <= 1e-6 * (1.0 + dz[r].abs()),
                    "g[{r}] = {}, hand-written {} at {q:?}",
                    gravity[r],
                    dz[r]
                );
            }
            // Points: hips on the halves, knees and feet down the legs.
            let (theta_h, theta_f) = (q[2], q[2] + q[3]);
            let pin = along([q[0], q[1]], axis(theta_h), l_h / 2.0);
            let hip_f = along(pin, axis(theta_f), l_f);
            let knee_f = along(hip_f, segment(legs[0], theta_f), l_1);
            let foot_f = along(knee_f, segment(legs[0] + legs[1], theta_f), l_2);
            let hip_h = along([q[0], q[1]], axis(theta_h), -l_h / 2.0);
            let knee_h = along(hip_h, segment(legs[2], theta_h), l_3);
            let foot_h = along(knee_h, segment(legs[2] + legs[3], theta_h), l_4);
            let want = [
                ("hip_f", hip_f),
                ("knee_f", knee_f),
                ("foot_f", foot_f),
                ("hip_h", hip_h),
                ("knee_h", knee_h),
                ("foot_h", foot_h),
            ];
            let f = &info.functions[points_fn];
            let args: Vec<f64> = q.iter().chain(&legs).copied().collect();
            prop_assert_eq!(f.n_args, args.len(), "points takes Q and the leg angles");
            let mut out = vec![0.0; f.outputs.len()];
            m.eval(points_fn, &args, &params, &mut out);
            for (name, xz) in want {
                for (c, axis_name) in ["x", "z"].iter().enumerate() {
                    let label = format!("{name}_{axis_name}");
                    let k = f
                        .outputs
                        .iter()
                        .position(|o| *o == label)
                        .unwrap_or_else(|| panic!("points has no {label}"));
                    prop_assert!(
                        (out[k] - xz[c]).abs() <= 1e-12,
                        "{label} = {}, hand-written {} at {q:?}, {legs:?}",
                        out[k],
                        xz[c]
                    );
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("revolute: {e}"));
}
