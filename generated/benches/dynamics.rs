//! Generated hybrid `M, b, g` against a hand-written nalgebra version of the paper's
//! formulas, side by side.
//!
//! Run: `cargo bench -p generated --bench dynamics`. Goal: generated <= 1.2x hand-written.
//! Both evaluate the same 64 random states per iteration; before timing, the two are
//! checked to agree (so the baseline is the right formula, not just a fast one).

use criterion::{criterion_group, criterion_main, Criterion};
use generated::hybrid::{self, Params};
use nalgebra::{Matrix4, SVector, Vector4};
use std::hint::black_box;

type V4 = SVector<f64, 4>;

/// BASELINE, typed by hand: the paper's `M_s` (eq. springy_EoM_implicit_terms),
/// `Q = [x_h, z_h, theta, l_s]`.
#[rustfmt::skip]
fn paper_mass_matrix(q: &V4, p: &Params) -> Matrix4<f64> {
    let (s, c) = q[2].sin_cos();
    let ls = q[3];
    let (mf, mb, ib) = (p.m_f, p.m_f + p.m_h, p.I_f + p.I_h);
    Matrix4::new(
        mb,           0.0,          -mf * s * ls,      mf * c,
        0.0,          mb,           -mf * c * ls,      -mf * s,
        -mf * s * ls, -mf * c * ls, mf * ls * ls + ib, 0.0,
        mf * c,       -mf * s,      0.0,               mf,
    )
}

/// BASELINE, typed by hand: the paper's explicit-form `b_s` (eq. springy_EoM_explicit_terms).
fn paper_bias(q: &V4, qd: &V4, p: &Params) -> Vector4<f64> {
    let (s, c) = q[2].sin_cos();
    let (ls, thd, lsd) = (q[3], qd[2], qd[3]);
    let mf = p.m_f;
    Vector4::new(
        -mf * thd * (2.0 * s * lsd + c * ls * thd),
        mf * s * ls * thd * thd - 2.0 * mf * c * lsd * thd,
        2.0 * mf * lsd * ls * thd,
        -mf * ls * thd * thd,
    )
}

/// BASELINE, typed by hand: the paper's `g_s`.
fn paper_gravity(q: &V4, p: &Params) -> Vector4<f64> {
    let (s, c) = q[2].sin_cos();
    let ls = q[3];
    let (mf, mb) = (p.m_f, p.m_f + p.m_h);
    Vector4::new(0.0, p.g * mb, -p.g * mf * c * ls, -p.g * mf * s)
}

fn states() -> Vec<(V4, V4)> {
    let mut seed = 0x1234_5678_9abc_def0u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..64)
        .map(|_| {
            let q = V4::new(
                uniform(-1.0, 1.0),
                uniform(0.1, 0.5),
                uniform(-0.5, 0.5),
                uniform(0.4, 0.6),
            );
            let qd = V4::from_fn(|_, _| uniform(-2.0, 2.0));
            (q, qd)
        })
        .collect()
}

fn check_agreement(states: &[(V4, V4)], p: &Params) {
    for (q, qd) in states {
        let dm = (hybrid::mass_matrix(q, p) - paper_mass_matrix(q, p))
            .abs()
            .max();
        let db = (hybrid::bias(q, qd, p) - paper_bias(q, qd, p)).abs().max();
        let dg = (hybrid::gravity(q, p) - paper_gravity(q, p)).abs().max();
        assert!(
            dm < 1e-9 && db < 1e-9 && dg < 1e-9,
            "generated and hand-written differ at q = {q:?}: {dm} {db} {dg}"
        );
    }
}

fn bench(c: &mut Criterion) {
    let states = states();
    let p = Params::default();
    check_agreement(&states, &p);
    let mut g = c.benchmark_group("hybrid_M_b_g_64_states");
    g.bench_function("generated", |b| {
        b.iter(|| {
            for (q, qd) in black_box(&states) {
                black_box(hybrid::mass_matrix(q, &p));
                black_box(hybrid::bias(q, qd, &p));
                black_box(hybrid::gravity(q, &p));
            }
        })
    });
    g.bench_function("hand_written_baseline", |b| {
        b.iter(|| {
            for (q, qd) in black_box(&states) {
                black_box(paper_mass_matrix(q, &p));
                black_box(paper_bias(q, qd, &p));
                black_box(paper_gravity(q, &p));
            }
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
