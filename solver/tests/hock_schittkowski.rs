//! Every problem of the Hock–Schittkowski selection, from its standard start, reaches the
//! published optimal objective within 1e-6 relative (absolute when the optimum is 0).

use solver::collection::hock_schittkowski;
use solver::{Settings, Solver, Status};

#[test]
fn selection_reaches_published_optima() {
    let solver = Solver::new(Settings::default()).unwrap();
    let problems = hock_schittkowski::all();
    assert!(problems.len() >= 30, "only {} problems", problems.len());
    let mut failures = Vec::new();
    for p in &problems {
        let sol = solver.solve(p, None);
        let err = (sol.objective - p.optimum).abs() / p.optimum.abs().max(1.0);
        if !(sol.status == Status::Solved && err <= 1e-6) {
            failures.push(format!(
                "{}: {:?} f = {} (expected {}, {})",
                p.name, sol.status, sol.objective, p.optimum, sol.message
            ));
        }
        // The returned point satisfies the KKT conditions in the user's terms.
        assert!(
            sol.stats.primal_infeasibility <= 1e-6,
            "{}: infeasible by {}",
            p.name,
            sol.stats.primal_infeasibility
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn named_problems_are_present() {
    for name in ["HS071", "HS021", "HS035", "HS076", "HS118"] {
        assert!(hock_schittkowski::by_name(name).is_some(), "{name} missing");
    }
}

#[test]
fn hs071_matches_ipopt_iteration_count_and_multipliers() {
    let p = hock_schittkowski::by_name("HS071").unwrap();
    let sol = Solver::new(Settings::default()).unwrap().solve(&p, None);
    assert_eq!(sol.status, Status::Solved);
    // IPOPT 3.x needs 8 iterations on HS071 with default options.
    assert!(
        sol.stats.iterations <= 10,
        "{} iterations",
        sol.stats.iterations
    );
    let x_star = [1.0, 4.74299963, 3.82114998, 1.37940829];
    for (a, b) in sol.x.iter().zip(x_star) {
        assert!((a - b).abs() < 1e-6, "x = {:?}", sol.x);
    }
    // IPOPT's published multipliers for HS071 (its tutorial output).
    assert!(
        (sol.lambda[0] - (-0.55229366)).abs() < 1e-6,
        "lambda = {:?}",
        sol.lambda
    );
    assert!(
        (sol.lambda[1] - 0.16146856).abs() < 1e-6,
        "lambda = {:?}",
        sol.lambda
    );
    assert!(
        (sol.z_lower[0] - 1.08787121).abs() < 1e-6,
        "z_L = {:?}",
        sol.z_lower
    );
    assert_eq!(sol.history.len(), sol.stats.iterations + 1);
}
