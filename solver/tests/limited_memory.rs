//! Problems without second derivatives solve with the limited-memory BFGS Hessian.

use solver::collection::{fault::FaultInjected, hock_schittkowski, DenseProblem};
use solver::{HessianApproximation, Settings, Solver, Status};

/// `problem` with its Hessian hidden.
fn first_order(problem: DenseProblem) -> FaultInjected<DenseProblem> {
    FaultInjected {
        has_hessian: false,
        ..FaultInjected::new(problem)
    }
}

#[test]
fn lbfgs_solves_problems_without_hessian() {
    let settings = Settings {
        hessian_approximation: HessianApproximation::LimitedMemory { history: 6 },
        ..Settings::default()
    };
    let solver = Solver::new(settings).unwrap();
    for name in ["HS006", "HS021", "HS035", "HS071", "HS076", "HS118"] {
        let p = first_order(hock_schittkowski::by_name(name).unwrap());
        let sol = solver.solve(&p, None);
        let err = (sol.objective - p.inner.optimum).abs() / p.inner.optimum.abs().max(1.0);
        assert!(
            sol.status.is_success() && err <= 1e-6,
            "{name}: {:?} f = {} after {} ({})",
            sol.status,
            sol.objective,
            sol.stats.iterations,
            sol.message
        );
    }
}

#[test]
fn exact_hessian_requested_but_missing_is_invalid() {
    let p = first_order(hock_schittkowski::by_name("HS071").unwrap());
    let sol = Solver::new(Settings::default()).unwrap().solve(&p, None);
    assert_eq!(sol.status, Status::InvalidProblem);
    assert!(sol.message.contains("LimitedMemory"));
}
