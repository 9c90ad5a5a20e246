//! Shared by the L-BFGS tests: six Hock–Schittkowski problems with their Hessian hidden must
//! reach the published optimum to 1e-6 under the given settings' limited-memory Hessian.

use solver::collection::{fault::FaultInjected, hock_schittkowski, DenseProblem};
use solver::{HessianApproximation, Settings, Solver};

/// `problem` with its Hessian hidden.
pub fn first_order(problem: DenseProblem) -> FaultInjected<DenseProblem> {
    FaultInjected {
        has_hessian: false,
        ..FaultInjected::new(problem)
    }
}

/// Solves the selection with `base` plus the limited-memory Hessian (history 6).
pub fn selection_reaches_the_optima(base: Settings) {
    let solver = Solver::new(Settings {
        hessian_approximation: HessianApproximation::LimitedMemory { history: 6 },
        ..base
    })
    .unwrap();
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
