//! The restoration phase, when entered on a feasible problem, returns to the main iteration
//! and the solve still ends at the optimum.

use solver::collection::hock_schittkowski;
use solver::{Settings, Solver, Status};

#[test]
fn problems_that_pass_through_restoration_are_solved() {
    let solver = Solver::new(Settings::default()).unwrap();
    let mut through = Vec::new();
    for p in hock_schittkowski::all() {
        let sol = solver.solve(&p, None);
        if sol.history.iter().any(|h| h.restoration) {
            assert_eq!(sol.status, Status::Solved, "{}", p.name);
            through.push(p.name);
        }
    }
    println!("through restoration: {through:?}");
    assert!(!through.is_empty());
}
