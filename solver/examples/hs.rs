//! Solves the Hock–Schittkowski selection and prints `NAME status objective iterations seconds`
//! per problem (`cargo run --release -p solver --example hs [NAME ...] [-v]`).

use solver::collection::hock_schittkowski;
use solver::{Settings, Solver};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v");
    let names: Vec<&String> = args.iter().filter(|a| !a.starts_with('-')).collect();
    let settings = Settings {
        print_level: if verbose { 5 } else { 0 },
        ..Settings::default()
    };
    let solver = match Solver::new(settings) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut failures = 0;
    for p in hock_schittkowski::all() {
        if !names.is_empty() && !names.iter().any(|n| n.eq_ignore_ascii_case(p.name)) {
            continue;
        }
        let sol = solver.solve(&p, None);
        let ok = sol.status.is_success()
            && (sol.objective - p.optimum).abs() <= 1e-6 * p.optimum.abs().max(1.0);
        if !ok {
            failures += 1;
        }
        println!(
            "{} {:?} {:.10e} {} {:.6}{}",
            p.name,
            sol.status,
            sol.objective,
            sol.stats.iterations,
            sol.stats.wall_time.as_secs_f64(),
            if ok {
                String::new()
            } else {
                format!("   <-- expected {:.10e} {}", p.optimum, sol.message)
            }
        );
    }
    if failures > 0 {
        eprintln!("{failures} problem(s) did not reach the published optimum");
    }
}
