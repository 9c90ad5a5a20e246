//! Factorizes a KKT matrix dumped by a run (`SPINEJUMP_DUMP_KKT=path:call`, see the solver
//! README) as the default solver kind does (the multifrontal LDLᵀ on the Ruiz-equilibrated
//! matrix) at several pivot thresholds, and prints for each threshold the inertia, the
//! delayed pivots, the time per factorization (equilibration included; the median and the
//! best of blocks of ten) and the accuracy of one unrefined solve; before that, the time of
//! the equilibration alone. First it counts the primal rows whose equilibrated diagonal is
//! weak (`|a_ii| ≤ 0.01 max_j |a_ij|`), the rows a threshold of 0.01 cannot take as 1×1
//! pivots.
//!
//! `cargo run --release -p solver --example kkt_thresholds -- FILE [REPEATS]`

use std::path::Path;
use std::time::Instant;

use solver::linear::{
    ruiz_scaling, KktDump, LinearSolver, Multifrontal, MultifrontalParams, Scaled,
    SymmetricPattern, RUIZ_SWEEPS,
};
use solver::KktOrdering;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: kkt_thresholds FILE [REPEATS]   (FILE written by SPINEJUMP_DUMP_KKT)");
        std::process::exit(2);
    };
    let repeats: usize = match args.next().map(|s| s.parse()) {
        None => 100,
        Some(Ok(r)) if r > 0 => r,
        Some(_) => {
            eprintln!("REPEATS must be a positive integer");
            std::process::exit(2);
        }
    };
    let dump = match KktDump::read(Path::new(&path)) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let (pattern, values) = (&dump.pattern, &dump.values);
    println!(
        "{path}: n {} m {} dim {} nnz {} ({RUIZ_SWEEPS} Ruiz sweeps per factorization)",
        dump.n,
        dump.m,
        pattern.dim,
        pattern.nnz()
    );
    // A right-hand side with a known solution.
    let x_true: Vec<f64> = (0..pattern.dim)
        .map(|i| ((i * 7919) % 13) as f64 - 6.0)
        .collect();
    let mut b = vec![0.0; pattern.dim];
    pattern.multiply(values, &x_true, &mut b);
    let bmax = b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let mut header = true;
    for threshold in [1e-8, 1e-6, 1e-4, 1e-3, 1e-2] {
        let params = MultifrontalParams {
            threshold,
            ..Default::default()
        };
        let mut solver = Scaled::new(
            Multifrontal::with_params(KktOrdering::Amd, params),
            RUIZ_SWEEPS,
        );
        if let Err(e) = solver.analyze(pattern) {
            println!("{threshold:9.0e}   analysis failed: {e}");
            continue;
        }
        let inertia = match solver.factorize(values) {
            Ok(i) => i,
            Err(e) => {
                println!("{threshold:9.0e}   factorization failed: {e}");
                continue;
            }
        };
        if header {
            let weak = weak_primal_diagonals(pattern, values, solver.scaling(), dump.n);
            println!(
                "{weak} of {} primal diagonals are weak after equilibration",
                dump.n
            );
            let t = Instant::now();
            for _ in 0..repeats {
                std::hint::black_box(ruiz_scaling(pattern, values, RUIZ_SWEEPS));
            }
            let us = t.elapsed().as_secs_f64() * 1e6 / repeats as f64;
            println!("equilibration alone: {us:.1} us per call");
            println!(
                "threshold   inertia (+, -, 0)     delayed  2x2   ms/factorization (median, best)  solve residual"
            );
            header = false;
        }
        let mf = solver.inner();
        let (delayed, two) = (mf.delayed_pivots(), mf.two_by_two_pivots());
        // Blocks of ten factorizations: the median block and the best one (this host's
        // noise comes in bursts longer than a factorization; the best block is the cost).
        let mut blocks: Vec<f64> = (0..repeats.div_ceil(10))
            .map(|_| {
                let t = Instant::now();
                for _ in 0..10 {
                    let _ = solver.factorize(values);
                }
                t.elapsed().as_secs_f64() * 1e3 / 10.0
            })
            .collect();
        blocks.sort_by(f64::total_cmp);
        let (ms, best) = (blocks[blocks.len() / 2], blocks[0]);
        let mut x = b.clone();
        let residual = match solver.solve(&mut x) {
            Ok(()) => {
                let mut ax = vec![0.0; pattern.dim];
                pattern.multiply(values, &x, &mut ax);
                let r = ax
                    .iter()
                    .zip(&b)
                    .fold(0.0f64, |a, (p, q)| a.max((p - q).abs()));
                format!("{:.2e}", r / bmax)
            }
            Err(e) => format!("failed: {e}"),
        };
        println!(
            "{threshold:9.0e}   ({:5}, {:5}, {:3})  {delayed:9}  {two:4}   {ms:10.3} {best:7.3}               {residual}",
            inertia.positive, inertia.negative, inertia.zero
        );
    }
}

/// Primal rows `i < n` of `D A D` with `|a_ii| ≤ 0.01 max_{j≠i} |a_ij|`.
fn weak_primal_diagonals(pattern: &SymmetricPattern, values: &[f64], d: &[f64], n: usize) -> usize {
    let mut diag = vec![0.0f64; pattern.dim];
    let mut off = vec![0.0f64; pattern.dim];
    for j in 0..pattern.dim {
        for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
            let i = pattern.row_idx[k];
            let a = (d[i] * values[k] * d[j]).abs();
            if i == j {
                diag[i] = a;
            } else {
                off[i] = off[i].max(a);
                off[j] = off[j].max(a);
            }
        }
    }
    (0..n)
        .filter(|&i| off[i] > 0.0 && diag[i] <= 0.01 * off[i])
        .count()
}
