//! The restoration phase, when entered on a feasible problem, returns to the main iteration
//! and the solve still ends at the optimum.
//!
//! With the defaults no Hock–Schittkowski problem of the collection enters it any more: on
//! HS065, the one that did, IPOPT's filter reset clears the filter first (29 iterations
//! instead of 27, the same optimum). These tests switch the reset off to reach the phase.

use solver::collection::hock_schittkowski;
use solver::{Settings, Solver, Status};

/// The defaults without IPOPT's filter reset.
fn without_filter_reset() -> Settings {
    Settings {
        max_filter_resets: 0,
        ..Settings::default()
    }
}

/// IPOPT's filter reset on HS065: after five iterations whose line search last rejected a
/// trial point for the filter alone, the filter is cleared once, and the solve reaches the
/// optimum without the restoration phase it needs when the reset is off.
#[test]
fn the_filter_reset_spares_hs065_the_restoration_phase() {
    let p = hock_schittkowski::by_name("HS065").unwrap();
    let with = Solver::new(Settings::default()).unwrap().solve(&p, None);
    assert_eq!(with.status, Status::Solved);
    assert!(
        (with.objective - 0.953_528_856_7).abs() < 1e-7,
        "{}",
        with.objective
    );
    assert_eq!(with.stats.filter_resets, 1);
    assert!(with.history.iter().all(|h| !h.restoration));
    let without = Solver::new(without_filter_reset()).unwrap().solve(&p, None);
    assert_eq!(without.status, Status::Solved);
    assert_eq!(without.stats.filter_resets, 0);
    assert!(without.history.iter().any(|h| h.restoration));
}

#[test]
fn problems_that_pass_through_restoration_are_solved() {
    let solver = Solver::new(without_filter_reset()).unwrap();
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

/// IPOPT's soft restoration phase (with IPOPT's factor 0.9999; off by default here): on
/// HS065 the backtracking search fails, and the step cut only by the fraction to the
/// boundary is taken instead (it reduces the primal-dual error); the solve still ends at the
/// problem's optimum. Switched off (the default), no such step is taken.
#[test]
fn the_soft_restoration_phase_steps_where_the_line_search_fails() {
    let p = hock_schittkowski::by_name("HS065").unwrap();
    let ipopt_like = Settings {
        soft_resto_pderror_reduction_factor: 0.9999,
        ..without_filter_reset()
    };
    let soft = Solver::new(ipopt_like).unwrap().solve(&p, None);
    assert_eq!(soft.status, Status::Solved);
    assert!(
        (soft.objective - 0.953_528_856_7).abs() < 1e-7,
        "{}",
        soft.objective
    );
    let steps: Vec<usize> = soft
        .history
        .iter()
        .filter(|h| h.soft_restoration)
        .map(|h| h.iter)
        .collect();
    assert!(!steps.is_empty(), "no soft restoration step");
    // A soft step is a full step to the boundary: one trial, no backtracking.
    for h in soft.history.iter().filter(|h| h.soft_restoration) {
        assert!(!h.restoration && h.ls >= 1 && h.alpha_pr > 0.0, "{h:?}");
    }
    let hard = Solver::new(without_filter_reset()).unwrap().solve(&p, None);
    assert_eq!(hard.status, Status::Solved);
    assert!(hard.history.iter().all(|h| !h.soft_restoration));
    assert!(hard.history.iter().any(|h| h.restoration));
}
