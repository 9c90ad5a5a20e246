//! Time per iteration versus size on the banded pendulum OCP, and the split of the time into
//! KKT factorization/solves, function evaluations and the rest.
//!
//! `cargo run --release -p solver --example ocp_scaling [STEPS ...]`

use solver::collection::optimal_control::Pendulum;
use solver::{KktOrdering, Problem, Settings, Solver};

fn main() {
    let mut sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    if sizes.is_empty() {
        sizes = vec![500, 1000, 2000, 4000, 8000];
    }
    println!("steps variables constraints ordering status iterations total_s per_iter_ms factor_% eval_% rest_%");
    for &steps in &sizes {
        for ordering in [KktOrdering::Amd, KktOrdering::Natural] {
            let p = Pendulum::new(steps);
            let solver = Solver::new(Settings {
                kkt_ordering: ordering,
                ..Settings::default()
            })
            .unwrap();
            let sol = solver.solve(&p, None);
            let total = sol.stats.wall_time.as_secs_f64();
            let fact = sol.stats.factorization_time.as_secs_f64();
            let eval = sol.stats.function_evaluation_time.as_secs_f64();
            let iters = sol.stats.iterations.max(1) as f64;
            println!(
                "{steps} {} {} {ordering:?} {:?} {} {:.4} {:.3} {:.1} {:.1} {:.1}",
                p.num_variables(),
                p.num_constraints(),
                sol.status,
                sol.stats.iterations,
                total,
                1e3 * total / iters,
                100.0 * fact / total,
                100.0 * eval / total,
                100.0 * (total - fact - eval) / total
            );
        }
    }
}
