//! Problems without second derivatives solve with the limited-memory BFGS Hessian.

#[path = "common/lbfgs.rs"]
mod lbfgs;

use lbfgs::first_order;
use solver::collection::hock_schittkowski;
use solver::{Settings, Solver, Status};

#[test]
fn lbfgs_solves_problems_without_hessian() {
    lbfgs::selection_reaches_the_optima(Settings::default());
}

#[test]
fn exact_hessian_requested_but_missing_is_invalid() {
    let p = first_order(hock_schittkowski::by_name("HS071").unwrap());
    let sol = Solver::new(Settings::default()).unwrap().solve(&p, None);
    assert_eq!(sol.status, Status::InvalidProblem);
    assert!(sol.message.contains("LimitedMemory"));
}
