//! Solves the Hock–Schittkowski selection and prints `NAME status objective iterations seconds`
//! per problem. With `--features ipopt` every problem is also solved by IPOPT from the same
//! start, and both iteration counts, both times and their ratios are printed.
//!
//! `cargo run --release -p solver --example hs [NAME ...] [-v] [--adaptive] [--inertia-free]
//! [--repeat N]` (`--inertia-free`: `Settings::inertia_free`, the curvature test instead of
//! the inertia).

use solver::collection::hock_schittkowski;
use solver::{MuStrategy, Settings, Solver};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let verbose = args.iter().any(|a| a == "-v");
    let adaptive = args.iter().any(|a| a == "--adaptive");
    let inertia_free = args.iter().any(|a| a == "--inertia-free");
    let repeat: usize = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
        .max(1);
    let names: Vec<&String> = args
        .iter()
        .filter(|a| !a.starts_with('-') && a.parse::<usize>().is_err())
        .collect();
    let settings = Settings {
        print_level: if verbose { 5 } else { 0 },
        mu_strategy: if adaptive {
            MuStrategy::Adaptive
        } else {
            MuStrategy::Monotone
        },
        inertia_free,
        ..Settings::default()
    };
    let solver = match Solver::new(settings.clone()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let mut failures = 0;
    #[allow(unused_mut)]
    let mut ratios: Vec<(f64, f64)> = Vec::new();
    for p in hock_schittkowski::all() {
        if !names.is_empty() && !names.iter().any(|n| n.eq_ignore_ascii_case(p.name)) {
            continue;
        }
        // Best of `repeat` runs for the time.
        let mut sol = solver.solve(&p, None);
        let mut secs = sol.stats.wall_time.as_secs_f64();
        for _ in 1..repeat {
            let again = solver.solve(&p, None);
            secs = secs.min(again.stats.wall_time.as_secs_f64());
            sol = again;
        }
        let ok = sol.status.is_success()
            && (sol.objective - p.optimum).abs() <= 1e-6 * p.optimum.abs().max(1.0);
        if !ok {
            failures += 1;
        }
        print!(
            "{} {:?} {:.10e} {} {:.6}",
            p.name, sol.status, sol.objective, sol.stats.iterations, secs
        );
        #[cfg(feature = "ipopt")]
        {
            let quiet = Settings {
                print_level: 0,
                ..settings.clone()
            };
            let mut ip = solver::ipopt::solve_with_ipopt(&p, &quiet);
            let mut ip_secs = ip.stats.wall_time.as_secs_f64();
            for _ in 1..repeat {
                let again = solver::ipopt::solve_with_ipopt(&p, &quiet);
                ip_secs = ip_secs.min(again.stats.wall_time.as_secs_f64());
                ip = again;
            }
            let it_ratio = sol.stats.iterations as f64 / (ip.stats.iterations.max(1)) as f64;
            let t_ratio = secs / ip_secs;
            ratios.push((it_ratio, t_ratio));
            print!(
                " | ipopt {:?} {:.10e} {} {:.6} | iter ratio {:.2} time ratio {:.2}",
                ip.status, ip.objective, ip.stats.iterations, ip_secs, it_ratio, t_ratio
            );
        }
        if !ok {
            print!("   <-- expected {:.10e} {}", p.optimum, sol.message);
        }
        println!();
    }
    if !ratios.is_empty() {
        let k = ratios.len() as f64;
        let mean_it = ratios.iter().map(|r| r.0).sum::<f64>() / k;
        let mean_t = ratios.iter().map(|r| r.1).sum::<f64>() / k;
        let max_t = ratios.iter().map(|r| r.1).fold(0.0, f64::max);
        let slower = ratios.iter().filter(|r| r.1 >= 1.0).count();
        println!(
            "mean iteration ratio {mean_it:.3}, mean time ratio {mean_t:.3}, max time ratio {max_t:.3}, slower than IPOPT on {slower} of {}",
            ratios.len()
        );
    }
    if failures > 0 {
        eprintln!("{failures} problem(s) did not reach the published optimum");
    }
}
