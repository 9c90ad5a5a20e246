//! A discretized optimal control problem (banded, nonlinear, fixed initial state, active
//! control bounds) solves, including an instance with more than 10 000 variables.

use solver::collection::optimal_control::Pendulum;
use solver::{Problem, Settings, Solver, Status};

fn check(steps: usize) {
    let p = Pendulum::new(steps);
    let sol = Solver::new(Settings::default()).unwrap().solve(&p, None);
    assert_eq!(
        sol.status,
        Status::Solved,
        "{} after {} iterations",
        sol.message,
        sol.stats.iterations
    );
    // The fixed initial state is reported back with its value and a multiplier.
    assert_eq!(sol.x[0], 1.0);
    assert_eq!(sol.x[1], 0.0);
    assert!(
        sol.stats.dual_infeasibility < 1e-6,
        "{}",
        sol.stats.dual_infeasibility
    );
    assert!(sol.stats.primal_infeasibility < 1e-8);
    // The torque bound |u| <= 0.2 (weaker than gravity at 1 rad) is active somewhere.
    let umax = (0..=steps)
        .map(|k| sol.x[3 * k + 2].abs())
        .fold(0.0, f64::max);
    assert!(umax <= 0.2 + 1e-9 && umax > 0.2 - 1e-6, "max |u| = {umax}");
    assert!(sol.stats.iterations < 100);
    // The time split is reported and consistent.
    let st = &sol.stats;
    assert!(st.factorization_time > std::time::Duration::ZERO);
    assert!(st.function_evaluation_time > std::time::Duration::ZERO);
    assert!(st.factorization_time + st.function_evaluation_time <= st.wall_time);
    // Solves with the factors are part of the factorization time, and there is at least
    // one per iteration.
    assert!(st.solve_time > std::time::Duration::ZERO);
    assert!(st.solve_time < st.factorization_time);
    assert_eq!(sol.history.len(), st.iterations + 1);
    assert_eq!(p.num_variables(), 3 * (steps + 1));
}

#[test]
fn pendulum_200_steps() {
    check(200);
}

/// 10 203 variables, 6 800 constraints (about a second in the test profile).
#[test]
fn pendulum_10_000_variables() {
    check(3400);
}

#[test]
fn natural_ordering_and_adaptive_mu_solve_it_too() {
    let p = Pendulum::new(300);
    for settings in [
        Settings {
            kkt_ordering: solver::KktOrdering::Natural,
            ..Settings::default()
        },
        Settings {
            mu_strategy: solver::MuStrategy::Adaptive,
            ..Settings::default()
        },
    ] {
        let sol = Solver::new(settings.clone()).unwrap().solve(&p, None);
        assert_eq!(sol.status, Status::Solved, "{settings:?}: {}", sol.message);
        assert!(sol.stats.dual_infeasibility < 1e-6);
    }
}
