//! The derivative machinery is right for every function of every model: Jacobians and
//! Hessian contractions agree with central finite differences of the outputs (evaluated by
//! the arena, independently of the code generator), and the sparsity patterns hold every
//! nonzero.

use std::path::PathBuf;

use modeler::expr::Program;
use modeler::{load_model, SymbolicFunction, SymbolicModel};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

fn model(name: &str) -> SymbolicModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(format!("{name}.toml"));
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

const MODELS: [&str; 6] = [
    "rigid",
    "hybrid",
    "hybrid_implicit",
    "revolute",
    "rigid_full",
    "hybrid_full",
];

struct Compiled {
    outputs: Program,
    jacobian: Program,
    hessian: Program,
}

fn compile(m: &SymbolicModel, f: &SymbolicFunction) -> Compiled {
    let outs: Vec<_> = f.outputs.iter().map(|o| o.1).collect();
    let jac: Vec<_> = f.jacobian.iter().map(|e| e.2).collect();
    let hess: Vec<_> = f.hessian.iter().map(|e| e.2).collect();
    Compiled {
        outputs: m.arena.compile(&outs),
        jacobian: m.arena.compile(&jac),
        hessian: m.arena.compile(&hess),
    }
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-6 * (1.0 + scale)
}

#[test]
fn jacobians_and_hessians_match_finite_differences() {
    let mut rng = StdRng::seed_from_u64(20261214);
    for name in MODELS {
        let m = model(name);
        let symbols = m.arena.symbol_count();
        for f in &m.functions {
            let c = compile(&m, f);
            let args = f.arguments();
            let (rows, cols) = (f.outputs.len(), args.len());
            for _trial in 0..5 {
                // Parameters at the file's values, arguments and weights at random.
                let mut x = vec![0.0; symbols];
                for p in &m.params {
                    x[p.symbol.index()] = p.default;
                }
                for &a in &args {
                    x[a.index()] = rng.random_range(-1.5..1.5);
                }
                for &w in &f.hessian_weights {
                    x[w.index()] = rng.random_range(-2.0..2.0);
                }
                let h = 1e-6;
                let shifted = |p: &Program, col: usize, s: f64| {
                    let mut y = x.clone();
                    y[args[col].index()] += s;
                    p.eval_vec(&y).unwrap()
                };
                // Jacobian: dense finite differences against the sparse symbolic values.
                let jac = c.jacobian.eval_vec(&x).unwrap();
                let mut dense = vec![vec![0.0; cols]; rows];
                for (k, &(r, col, _)) in f.jacobian.iter().enumerate() {
                    dense[r][col] = jac[k];
                }
                for col in 0..cols {
                    let (up, down) = (shifted(&c.outputs, col, h), shifted(&c.outputs, col, -h));
                    for r in 0..rows {
                        let fd = (up[r] - down[r]) / (2.0 * h);
                        assert!(
                            close(dense[r][col], fd, fd.abs()),
                            "{name}.{}: d{}/d{} symbolic {} vs fd {fd}",
                            f.name,
                            f.outputs[r].0,
                            f.blocks
                                .iter()
                                .flat_map(|b| &b.elements)
                                .nth(col)
                                .unwrap()
                                .0,
                            dense[r][col]
                        );
                    }
                }
                // Hessian of sum_i w_i f_i: finite differences of the weighted Jacobian.
                let weights: Vec<f64> = f.hessian_weights.iter().map(|w| x[w.index()]).collect();
                let gradient = |values: &[f64]| -> Vec<f64> {
                    let mut g = vec![0.0; cols];
                    for (k, &(r, col, _)) in f.jacobian.iter().enumerate() {
                        g[col] += weights[r] * values[k];
                    }
                    g
                };
                let hess = c.hessian.eval_vec(&x).unwrap();
                let mut dense = vec![vec![0.0; cols]; cols];
                for (k, &(r, col, _)) in f.hessian.iter().enumerate() {
                    assert!(
                        r >= col,
                        "{name}.{}: upper-triangle entry ({r}, {col})",
                        f.name
                    );
                    dense[r][col] = hess[k];
                }
                for col in 0..cols {
                    let up = gradient(&shifted(&c.jacobian, col, h));
                    let down = gradient(&shifted(&c.jacobian, col, -h));
                    for r in col..cols {
                        let fd = (up[r] - down[r]) / (2.0 * h);
                        assert!(
                            close(dense[r][col], fd, fd.abs()),
                            "{name}.{}: H[{r}][{col}] symbolic {} vs fd {fd}",
                            f.name,
                            dense[r][col]
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn patterns_are_sorted_and_structural() {
    for name in MODELS {
        let m = model(name);
        for f in &m.functions {
            let jp: Vec<(usize, usize)> = f.jacobian.iter().map(|e| (e.0, e.1)).collect();
            let mut sorted = jp.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(jp, sorted, "{name}.{}", f.name);
            let hp: Vec<(usize, usize)> = f.hessian.iter().map(|e| (e.0, e.1)).collect();
            let mut sorted = hp.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(hp, sorted, "{name}.{}", f.name);
            for e in f.jacobian.iter().chain(&f.hessian) {
                assert!(
                    !m.arena.is_zero(e.2),
                    "{name}.{}: explicit zero in a pattern",
                    f.name
                );
            }
            assert_eq!(f.hessian_weights.len(), f.outputs.len());
        }
    }
}

#[test]
fn block_layouts_follow_the_contract() {
    let blocks = |m: &SymbolicModel, f: &str| -> Vec<String> {
        m.function(f)
            .unwrap()
            .blocks
            .iter()
            .map(|b| b.name.clone())
            .collect()
    };
    let hybrid = model("hybrid");
    assert_eq!(
        blocks(&hybrid, "dynamics"),
        ["Q", "Qd", "Qdd", "q", "F", "F_s"]
    );
    assert_eq!(blocks(&hybrid, "points"), ["Q", "q"]);
    assert_eq!(blocks(&hybrid, "joint_torques"), ["Q", "q", "F"]);
    assert_eq!(blocks(&hybrid, "torso"), ["Q", "Qd"]);
    assert_eq!(blocks(&hybrid, "energy"), ["Q", "Qd", "spring"]);
    assert_eq!(blocks(&hybrid, "spring_force"), ["Q", "spring"]);
    let implicit = model("hybrid_implicit");
    assert_eq!(
        blocks(&implicit, "dynamics"),
        ["Q", "Qd", "Qdd", "q", "F", "spring"]
    );
    let spring = &implicit.function("dynamics").unwrap().blocks[5];
    let names: Vec<&str> = spring.elements.iter().map(|e| e.0.as_str()).collect();
    assert_eq!(names, ["k_s", "l_rest"]);
    // The spring block's symbols are the parameters' own.
    let k = implicit.params.iter().find(|p| p.name == "k_s").unwrap();
    assert_eq!(spring.elements[0].1, k.symbol);
    let rigid = model("rigid");
    assert_eq!(blocks(&rigid, "dynamics"), ["Q", "Qd", "Qdd", "q", "F"]);
    assert_eq!(blocks(&rigid, "energy"), ["Q", "Qd"]);
    assert!(rigid.function("spring_force").is_none());
    let full = model("hybrid_full");
    assert_eq!(
        blocks(&full, "dynamics"),
        ["Q", "Qd", "Qdd", "tau", "F", "F_s"]
    );
    assert_eq!(blocks(&full, "points"), ["Q"]);
    assert_eq!(blocks(&full, "contact_jacobian"), ["Q"]);
    assert_eq!(blocks(&full, "contact_bias"), ["Q", "Qd"]);
    assert_eq!(
        full.function("contact_jacobian").unwrap().outputs.len(),
        4 * 8
    );
    let revolute = model("revolute");
    let torques: Vec<&str> = revolute
        .function("joint_torques")
        .unwrap()
        .outputs
        .iter()
        .map(|o| o.0.as_str())
        .collect();
    assert_eq!(torques, ["tau_1", "tau_2", "tau_3", "tau_4"]);
}

/// The spec's generalized contact force for the hybrid model:
/// `J_{c,Q}^T F = [F_x, F_z, F_x r_z - F_z r_x, F . e (fore foot only)]` with `r = p - p_h`.
#[test]
fn hybrid_contact_forces_are_the_specs() {
    let mut m = model("hybrid");
    let f = m.function("dynamics").unwrap().clone();
    // Residual at Qd = Qdd = 0 and g = 0 is -J^T F - S F_s; compare numerically.
    let prog = m
        .arena
        .compile(&f.outputs.iter().map(|o| o.1).collect::<Vec<_>>());
    let points = m.function("points").unwrap().clone();
    let pprog = m
        .arena
        .compile(&points.outputs.iter().map(|o| o.1).collect::<Vec<_>>());
    let mut rng = StdRng::seed_from_u64(3);
    let sym = |m: &mut SymbolicModel, n: &str| {
        let e = m.arena.symbol(n);
        m.arena.as_symbol(e).unwrap().index()
    };
    let idx: Vec<usize> = [
        "x_h", "z_h", "theta", "l_s", "q_1", "q_2", "q_3", "q_4", "F_fx", "F_fz", "F_hx", "F_hz",
        "F_s", "g",
    ]
    .iter()
    .map(|n| sym(&mut m, n))
    .collect();
    for _ in 0..50 {
        let mut x = vec![0.0; m.arena.symbol_count()];
        for p in &m.params {
            x[p.symbol.index()] = p.default;
        }
        for &i in &idx[..13] {
            x[i] = rng.random_range(-1.0..1.0);
        }
        x[idx[13]] = 0.0; // no gravity
        let r = prog.eval_vec(&x).unwrap();
        let p = pprog.eval_vec(&x).unwrap();
        let (xh, zh, theta) = (x[idx[0]], x[idx[1]], x[idx[2]]);
        let (ffx, ffz, fhx, fhz, fs) = (x[idx[8]], x[idx[9]], x[idx[10]], x[idx[11]], x[idx[12]]);
        let (foot_f, foot_h) = ((p[4], p[5]), (p[10], p[11]));
        let torque = |foot: (f64, f64), fx: f64, fz: f64| fx * (foot.1 - zh) - fz * (foot.0 - xh);
        let e = (theta.cos(), -theta.sin());
        let want = [
            ffx + fhx,
            ffz + fhz,
            torque(foot_f, ffx, ffz) + torque(foot_h, fhx, fhz),
            ffx * e.0 + ffz * e.1 + fs,
        ];
        for k in 0..4 {
            assert!(
                (-r[k] - want[k]).abs() < 1e-12,
                "row {k}: {} vs {}",
                -r[k],
                want[k]
            );
        }
    }
}
