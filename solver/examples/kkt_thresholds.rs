//! Factorizes a KKT matrix dumped by a run (`SPINEJUMP_DUMP_KKT=path:call`, see the solver
//! README) with the multifrontal LDLᵀ at several pivot thresholds, on the Ruiz-equilibrated
//! matrix as the default solver kind does, and prints for each threshold the inertia, the
//! delayed pivots, the time per factorization and the accuracy of one unrefined solve.
//!
//! `cargo run --release -p solver --example kkt_thresholds -- FILE [REPEATS]`

use std::path::Path;
use std::time::Instant;

use solver::linear::{
    ruiz_scaling, KktDump, LinearSolver, Multifrontal, MultifrontalParams, RUIZ_SWEEPS,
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
    let mut dump = match KktDump::read(Path::new(&path)) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(1);
        }
    };
    let pattern = dump.pattern.clone();
    let d = ruiz_scaling(&pattern, &dump.values, RUIZ_SWEEPS);
    for j in 0..pattern.dim {
        for k in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
            dump.values[k] *= d[pattern.row_idx[k]] * d[j];
        }
    }
    let values = &dump.values;
    println!(
        "{path}: n {} m {} dim {} nnz {} (equilibrated, {RUIZ_SWEEPS} Ruiz sweeps)",
        dump.n,
        dump.m,
        pattern.dim,
        pattern.nnz()
    );
    println!("threshold   inertia (+, -, 0)     delayed  2x2   ms/factorization  solve residual");
    // A right-hand side with a known solution.
    let x_true: Vec<f64> = (0..pattern.dim)
        .map(|i| ((i * 7919) % 13) as f64 - 6.0)
        .collect();
    let mut b = vec![0.0; pattern.dim];
    pattern.multiply(values, &x_true, &mut b);
    let bmax = b.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for threshold in [1e-8, 1e-6, 1e-4, 1e-3, 1e-2] {
        let params = MultifrontalParams {
            threshold,
            ..Default::default()
        };
        let mut mf = Multifrontal::with_params(KktOrdering::Amd, params);
        if let Err(e) = mf.analyze(&pattern) {
            println!("{threshold:9.0e}   analysis failed: {e}");
            continue;
        }
        let inertia = match mf.factorize(values) {
            Ok(i) => i,
            Err(e) => {
                println!("{threshold:9.0e}   factorization failed: {e}");
                continue;
            }
        };
        let (delayed, two) = (mf.delayed_pivots(), mf.two_by_two_pivots());
        let t = Instant::now();
        for _ in 0..repeats {
            let _ = mf.factorize(values);
        }
        let ms = t.elapsed().as_secs_f64() * 1e3 / repeats as f64;
        let mut x = b.clone();
        let residual = match mf.solve(&mut x) {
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
            "{threshold:9.0e}   ({:5}, {:5}, {:3})  {delayed:9}  {two:4}   {ms:10.3}        {residual}",
            inertia.positive, inertia.negative, inertia.zero
        );
    }
}
