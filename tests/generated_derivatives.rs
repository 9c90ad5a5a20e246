//! Every generated Jacobian and Hessian contraction agrees with central finite differences,
//! and the generated sparsity patterns contain every nonzero.
//!
//! For every model in `generated::all()` and every function of it, at random points:
//! - the Jacobian values (scattered into a dense matrix through `FunctionInfo::jacobian`)
//!   match central differences of `eval`;
//! - the Hessian contraction `sum_i w_i d2 f_i / dx2` (lower triangle through
//!   `FunctionInfo::hessian`, mirrored) matches central differences of `J(x)^T w`;
//! - an entry outside a pattern whose difference quotient is not zero fails the test, so a
//!   pattern that misses a nonzero is caught.
//!
//! Tolerance: `|analytic - fd| <= 1e-6 * max(1, |analytic|, |fd|)` (relative 1e-6, absolute
//! near zero), with step `h = 1e-6 * max(1, |x_j|)`.

use generated::{FunctionInfo, Model};

/// A small deterministic generator (SplitMix64) so the test needs no dependency and every
/// run checks the same points.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

const POINTS: usize = 12;
const TOL: f64 = 1e-6;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOL * 1f64.max(a.abs()).max(b.abs())
}

fn step(x: f64) -> f64 {
    1e-6 * 1f64.max(x.abs())
}

/// Dense `n_out x n_args` Jacobian from the generated sparse values.
fn dense_jacobian(m: &dyn Model, k: usize, f: &FunctionInfo, x: &[f64], p: &[f64]) -> Vec<f64> {
    let mut vals = vec![0.0; f.jacobian.len()];
    m.jacobian(k, x, p, &mut vals);
    let mut d = vec![0.0; f.outputs.len() * f.n_args];
    for (&(r, c), v) in f.jacobian.iter().zip(&vals) {
        d[r * f.n_args + c] = *v;
    }
    d
}

fn eval(m: &dyn Model, k: usize, f: &FunctionInfo, x: &[f64], p: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; f.outputs.len()];
    m.eval(k, x, p, &mut out);
    out
}

/// `J(x)^T w`, the gradient of `sum_i w_i f_i(x)`.
fn weighted_gradient(
    m: &dyn Model,
    k: usize,
    f: &FunctionInfo,
    x: &[f64],
    p: &[f64],
    w: &[f64],
) -> Vec<f64> {
    let j = dense_jacobian(m, k, f, x, p);
    (0..f.n_args)
        .map(|c| {
            (0..f.outputs.len())
                .map(|r| j[r * f.n_args + c] * w[r])
                .sum()
        })
        .collect()
}

fn random_point(rng: &mut Rng, n: usize) -> Vec<f64> {
    (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect()
}

#[test]
fn there_are_generated_models_with_functions() {
    let all = generated::all();
    assert!(!all.is_empty(), "no generated models");
    for m in all {
        assert!(
            !m.info().functions.is_empty(),
            "model `{}` has no functions",
            m.info().name
        );
    }
}

#[test]
fn jacobians_match_central_differences_and_patterns_hold_every_nonzero() {
    let mut rng = Rng(0x5eed_0001);
    let mut checked = 0usize;
    for m in generated::all() {
        let info = m.info();
        let p = info.default_params();
        for (k, f) in info.functions.iter().enumerate() {
            for _ in 0..POINTS {
                let x = random_point(&mut rng, f.n_args);
                let j = dense_jacobian(*m, k, f, &x, &p);
                for c in 0..f.n_args {
                    let h = step(x[c]);
                    let mut xp = x.clone();
                    let mut xm = x.clone();
                    xp[c] += h;
                    xm[c] -= h;
                    let (fp, fm) = (eval(*m, k, f, &xp, &p), eval(*m, k, f, &xm, &p));
                    for r in 0..f.outputs.len() {
                        let fd = (fp[r] - fm[r]) / (2.0 * h);
                        let a = j[r * f.n_args + c];
                        let in_pattern = f.jacobian.contains(&(r, c));
                        assert!(
                            close(a, fd),
                            "{}::{} d{}/d{}: generated {a} (in pattern: {in_pattern}), \
                             finite difference {fd}, at x = {x:?}",
                            info.name,
                            f.name,
                            f.outputs[r],
                            arg_name(f, c),
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 0);
}

#[test]
fn hessian_contractions_match_central_differences_and_patterns_hold_every_nonzero() {
    let mut rng = Rng(0x5eed_0002);
    for m in generated::all() {
        let info = m.info();
        let p = info.default_params();
        for (k, f) in info.functions.iter().enumerate() {
            for _ in 0..POINTS {
                let x = random_point(&mut rng, f.n_args);
                let w = random_point(&mut rng, f.outputs.len());
                let mut vals = vec![0.0; f.hessian.len()];
                m.hessian(k, &x, &p, &w, &mut vals);
                let n = f.n_args;
                let mut h_dense = vec![0.0; n * n];
                for (&(r, c), v) in f.hessian.iter().zip(&vals) {
                    assert!(
                        r >= c,
                        "{}::{} Hessian entry ({r}, {c}) above the diagonal",
                        info.name,
                        f.name
                    );
                    h_dense[r * n + c] = *v;
                    h_dense[c * n + r] = *v;
                }
                for c in 0..n {
                    let h = step(x[c]);
                    let mut xp = x.clone();
                    let mut xm = x.clone();
                    xp[c] += h;
                    xm[c] -= h;
                    let gp = weighted_gradient(*m, k, f, &xp, &p, &w);
                    let gm = weighted_gradient(*m, k, f, &xm, &p, &w);
                    for r in 0..n {
                        let fd = (gp[r] - gm[r]) / (2.0 * h);
                        let a = h_dense[r * n + c];
                        let (lo, hi) = (r.max(c), r.min(c));
                        let in_pattern = f.hessian.contains(&(lo, hi));
                        assert!(
                            close(a, fd),
                            "{}::{} Hessian ({}, {}): generated {a} (in pattern: {in_pattern}), \
                             finite difference {fd}, at x = {x:?}, w = {w:?}",
                            info.name,
                            f.name,
                            arg_name(f, r),
                            arg_name(f, c),
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn patterns_are_well_formed() {
    for m in generated::all() {
        let info = m.info();
        for f in info.functions {
            let n: usize = f.blocks.iter().map(|b| b.len()).sum();
            assert_eq!(n, f.n_args, "{}::{} block lengths", info.name, f.name);
            let mut offset = 0;
            for b in f.blocks {
                assert_eq!(
                    b.offset, offset,
                    "{}::{} block {}",
                    info.name, f.name, b.name
                );
                offset += b.len();
            }
            let mut j = f.jacobian.to_vec();
            j.sort_unstable();
            j.dedup();
            assert_eq!(
                j.len(),
                f.jacobian.len(),
                "{}::{} Jacobian duplicates",
                info.name,
                f.name
            );
            assert!(f
                .jacobian
                .iter()
                .all(|&(r, c)| r < f.outputs.len() && c < f.n_args));
            let mut h = f.hessian.to_vec();
            h.sort_unstable();
            h.dedup();
            assert_eq!(
                h.len(),
                f.hessian.len(),
                "{}::{} Hessian duplicates",
                info.name,
                f.name
            );
            assert!(f.hessian.iter().all(|&(r, c)| r >= c && r < f.n_args));
        }
    }
}

fn arg_name(f: &FunctionInfo, c: usize) -> String {
    for b in f.blocks {
        if c >= b.offset && c < b.offset + b.len() {
            return format!("{}.{}", b.name, b.elements[c - b.offset]);
        }
    }
    format!("#{c}")
}
