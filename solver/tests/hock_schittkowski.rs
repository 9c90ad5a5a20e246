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

#[test]
fn adaptive_barrier_update_solves_the_selection() {
    let solver = Solver::new(Settings {
        mu_strategy: solver::MuStrategy::Adaptive,
        ..Settings::default()
    })
    .unwrap();
    for p in hock_schittkowski::all() {
        let sol = solver.solve(&p, None);
        let err = (sol.objective - p.optimum).abs() / p.optimum.abs().max(1.0);
        assert!(
            sol.status.is_success() && err <= 1e-6,
            "{}: {:?} f = {}",
            p.name,
            sol.status,
            sol.objective
        );
    }
}

#[test]
fn warm_start_from_the_solution_converges_quickly() {
    let p = hock_schittkowski::by_name("HS071").unwrap();
    let cold = Solver::new(Settings::default()).unwrap().solve(&p, None);
    let settings = Settings {
        warm_start_init_point: true,
        mu_init: 1e-6,
        ..Settings::default()
    };
    let warm = Solver::new(settings)
        .unwrap()
        .solve(&p, Some(&cold.warm_start()));
    assert_eq!(warm.status, Status::Solved);
    assert!((warm.objective - cold.objective).abs() < 1e-8);
    assert!(
        warm.stats.iterations < cold.stats.iterations,
        "warm {} vs cold {}",
        warm.stats.iterations,
        cold.stats.iterations
    );
    // A warm start of the wrong length is rejected, not solved.
    let bad = solver::WarmStart {
        x: vec![1.0; 3],
        ..Default::default()
    };
    assert_eq!(
        Solver::new(Settings::default())
            .unwrap()
            .solve(&p, Some(&bad))
            .status,
        Status::InvalidProblem
    );
}
