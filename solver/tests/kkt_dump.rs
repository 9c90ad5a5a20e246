//! A KKT matrix dumped from a real run (`SPINEJUMP_DUMP_KKT=path[:call]`, see
//! `solver/README.md`): its inertia from a dense eigen-decomposition against every linear
//! solver's, and their factorization times. Ignored by default (needs the file; the dense
//! eigen-decomposition of a 3 567-dimensional matrix takes ~10 s):
//!
//! ```text
//! SPINEJUMP_DUMP_KKT=/tmp/kkt.txt:2000 cargo run --release -- jump --model hybrid
//! SPINEJUMP_KKT_FILE=/tmp/kkt.txt cargo test --release -p solver --test kkt_dump -- --ignored --nocapture
//! ```

use std::path::PathBuf;
use std::time::Instant;

use solver::linear::{Inertia, KktDump, LinearSolver, LinearSolverKind, Multifrontal};
use solver::KktOrdering;

#[test]
#[ignore = "needs SPINEJUMP_KKT_FILE, a matrix dumped with SPINEJUMP_DUMP_KKT"]
fn dumped_kkt_inertia_matches_dense_eigenvalues() {
    let path: PathBuf = std::env::var("SPINEJUMP_KKT_FILE")
        .expect("set SPINEJUMP_KKT_FILE to a file written with SPINEJUMP_DUMP_KKT")
        .into();
    let dump = KktDump::read(&path).unwrap();
    let p = &dump.pattern;
    let dim = p.dim;
    let mut dense = faer::Mat::<f64>::zeros(dim, dim);
    for j in 0..dim {
        for k in p.col_ptr[j]..p.col_ptr[j + 1] {
            let i = p.row_idx[k];
            dense[(i, j)] = dump.values[k];
            dense[(j, i)] = dump.values[k];
        }
    }
    let t = Instant::now();
    let eig = dense.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let exact = Inertia {
        positive: eig.iter().filter(|v| **v > 0.0).count(),
        negative: eig.iter().filter(|v| **v < 0.0).count(),
        zero: eig.iter().filter(|v| **v == 0.0).count(),
    };
    let amax = dump.values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let smallest = eig.iter().fold(f64::INFINITY, |m, v| m.min(v.abs()));
    println!(
        "n {} m {} nnz {}: dense eigen inertia {exact:?} ({:.1} s), max |a_ij| {amax:.3e}, \
         min |lambda| {smallest:.3e}",
        dump.n,
        dump.m,
        p.nnz(),
        t.elapsed().as_secs_f64()
    );
    let mut mf = Multifrontal::new(KktOrdering::Amd);
    mf.analyze(p).unwrap();
    let r = mf.factorize(&dump.values);
    println!(
        "Multifrontal unscaled: {r:?}, delayed {}, 2x2 {}, (largest front, fronts) {:?}",
        mf.delayed_pivots(),
        mf.two_by_two_pivots(),
        mf.largest_front()
    );
    let mut multifrontal = None;
    for kind in [
        LinearSolverKind::Multifrontal,
        LinearSolverKind::MultifrontalUnscaled,
        LinearSolverKind::FaerLdlt,
        LinearSolverKind::ScaledFaerLdlt,
    ] {
        let mut solver = kind.build(KktOrdering::Amd);
        let t = Instant::now();
        solver.analyze(p).unwrap();
        let analyze = t.elapsed().as_secs_f64();
        let reps = 20;
        let t = Instant::now();
        let mut result = None;
        for _ in 0..reps {
            result = Some(solver.factorize(&dump.values));
        }
        let factor = t.elapsed().as_secs_f64() / reps as f64;
        let result = result.unwrap();
        println!(
            "{kind:?}: {result:?}, analyze {:.2} ms, factorize {:.2} ms",
            analyze * 1e3,
            factor * 1e3
        );
        if kind == LinearSolverKind::Multifrontal {
            multifrontal = Some(result);
        }
    }
    // The dense eigenvalues decide the inertia only where they are resolved: the
    // eigen-decomposition is backward stable, so an eigenvalue smaller than about
    // dim · ε · max|a_ij| may have either sign and no factorization can be held to it.
    let resolution = dim as f64 * f64::EPSILON * amax;
    if smallest > resolution {
        assert_eq!(multifrontal.unwrap(), Ok(exact));
    } else {
        println!(
            "min |lambda| {smallest:.3e} is below the resolution {resolution:.3e}: the dense \
             inertia is not decisive for this matrix, nothing asserted"
        );
    }
}
