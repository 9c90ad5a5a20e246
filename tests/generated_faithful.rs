//! The emission is faithful: every generated model evaluates exactly what the modeler
//! derived. For each model file, `modeler::load_model` is run again and its expressions
//! (M, b, g, and every function's outputs, Jacobian and Hessian entries) are evaluated with
//! the arena's own evaluator at random states; the generated code (through the `Model`
//! trait) must agree to 1e-10 (relative, absolute below 1: the two evaluators differ only in rounding). The patterns in `INFO` must be the modeler's.

use modeler::expr::{Arena, ExprId, SymbolId};
use std::collections::HashMap;
use std::path::Path;

/// SplitMix64: deterministic points without a dependency.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

const POINTS: usize = 25;

fn assert_close(what: &str, generated: f64, arena: f64) {
    let tol = 1e-10 * 1f64.max(generated.abs()).max(arena.abs());
    assert!(
        (generated - arena).abs() <= tol,
        "{what}: generated {generated}, arena {arena}"
    );
}

fn eval(arena: &Arena, e: ExprId, values: &HashMap<SymbolId, f64>) -> f64 {
    arena.eval(e, &|s| {
        *values
            .get(&s)
            .unwrap_or_else(|| panic!("symbol `{}` has no value", arena.symbol_name(s)))
    })
}

fn model_files() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("models");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("models/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_model_file_has_a_generated_model_and_back() {
    let names: Vec<String> = model_files()
        .iter()
        .map(|p| p.file_stem().unwrap().to_str().unwrap().to_string())
        .collect();
    let generated: Vec<&str> = generated::all().iter().map(|m| m.info().name).collect();
    assert_eq!(
        names, generated,
        "all() lists every model file, sorted by name"
    );
    for n in &names {
        let m = generated::by_name(n).expect("by_name finds every model");
        assert_eq!(m.info().name, n);
    }
    assert!(generated::by_name("no_such_model").is_none());
}

#[test]
fn generated_terms_and_functions_equal_the_arena_evaluation() {
    let mut rng = Rng(0xfa17_4f01);
    for path in model_files() {
        let sm = modeler::load_model(&path).unwrap_or_else(|e| panic!("{e}"));
        let m = generated::by_name(&sm.name).expect("generated");
        let info = m.info();
        assert_eq!(info.coordinates, sm.coordinates.as_slice());
        assert_eq!(info.params.len(), sm.params.len());
        for (pi, ps) in info.params.iter().zip(&sm.params) {
            assert_eq!((pi.name, pi.default), (ps.name.as_str(), ps.default));
        }
        let n = sm.coordinates.len();
        let params: Vec<f64> = info.default_params();
        for _ in 0..POINTS {
            let mut values: HashMap<SymbolId, f64> = HashMap::new();
            for (p, v) in sm.params.iter().zip(&params) {
                values.insert(p.symbol, *v);
            }
            let q: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let qd: Vec<f64> = (0..n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            for i in 0..n {
                values.insert(sm.q[i], q[i]);
                values.insert(sm.qd[i], qd[i]);
            }
            let mut mm = vec![0.0; n * n];
            m.mass_matrix(&q, &params, &mut mm);
            let mut b = vec![0.0; n];
            m.bias(&q, &qd, &params, &mut b);
            let mut g = vec![0.0; n];
            m.gravity(&q, &params, &mut g);
            for r in 0..n {
                for c in 0..n {
                    let a = eval(&sm.arena, sm.mass_matrix[r][c], &values);
                    assert_close(&format!("{} M[{r}][{c}]", sm.name), mm[r * n + c], a);
                }
                assert_close(
                    &format!("{} b[{r}]", sm.name),
                    b[r],
                    eval(&sm.arena, sm.bias[r], &values),
                );
                assert_close(
                    &format!("{} g[{r}]", sm.name),
                    g[r],
                    eval(&sm.arena, sm.gravity[r], &values),
                );
            }

            for (k, f) in sm.functions.iter().enumerate() {
                let fi = &info.functions[k];
                assert_eq!(fi.name, f.name);
                let pattern: Vec<(usize, usize)> = f.jacobian.iter().map(|e| (e.0, e.1)).collect();
                assert_eq!(
                    fi.jacobian,
                    pattern.as_slice(),
                    "{}::{} Jacobian pattern",
                    sm.name,
                    f.name
                );
                let pattern: Vec<(usize, usize)> = f.hessian.iter().map(|e| (e.0, e.1)).collect();
                assert_eq!(
                    fi.hessian,
                    pattern.as_slice(),
                    "{}::{} Hessian pattern",
                    sm.name,
                    f.name
                );
                let mut vals = values.clone();
                let args: Vec<f64> = f
                    .arguments()
                    .iter()
                    .map(|s| {
                        let v = rng.uniform(-1.0, 1.0);
                        vals.insert(*s, v);
                        v
                    })
                    .collect();
                let w: Vec<f64> = f
                    .hessian_weights
                    .iter()
                    .map(|s| {
                        let v = rng.uniform(-1.0, 1.0);
                        vals.insert(*s, v);
                        v
                    })
                    .collect();
                let mut out = vec![0.0; f.outputs.len()];
                m.eval(k, &args, &params, &mut out);
                for (i, (name, e)) in f.outputs.iter().enumerate() {
                    assert_close(
                        &format!("{}::{} {name}", sm.name, f.name),
                        out[i],
                        eval(&sm.arena, *e, &vals),
                    );
                }
                let mut jv = vec![0.0; f.jacobian.len()];
                m.jacobian(k, &args, &params, &mut jv);
                for (i, (r, c, e)) in f.jacobian.iter().enumerate() {
                    assert_close(
                        &format!("{}::{} J({r},{c})", sm.name, f.name),
                        jv[i],
                        eval(&sm.arena, *e, &vals),
                    );
                }
                let mut hv = vec![0.0; f.hessian.len()];
                m.hessian(k, &args, &params, &w, &mut hv);
                for (i, (r, c, e)) in f.hessian.iter().enumerate() {
                    assert_close(
                        &format!("{}::{} H({r},{c})", sm.name, f.name),
                        hv[i],
                        eval(&sm.arena, *e, &vals),
                    );
                }
            }
        }
    }
}
