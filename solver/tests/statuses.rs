//! The solver ends with a clear status on infeasible, unbounded, failing and invalid problems.

use solver::collection::{dual::Dual, fault::FaultInjected, DenseProblem};
use solver::{EvalError, Settings, Solver, Status};

const INF: f64 = f64::INFINITY;

/// min x² + y²  s.t.  x² + y² <= 1  and  x + y >= 3  (locally and globally infeasible).
fn infeasible() -> DenseProblem {
    DenseProblem {
        name: "infeasible",
        x0: vec![0.3, -0.2],
        x_lower: vec![-INF; 2],
        x_upper: vec![INF; 2],
        g_lower: vec![-INF, 3.0],
        g_upper: vec![1.0, INF],
        objective: |x| &x[0] * &x[0] + &x[1] * &x[1],
        constraints: |x| vec![&x[0] * &x[0] + &x[1] * &x[1], &x[0] + &x[1]],
        optimum: f64::NAN,
    }
}

#[test]
fn infeasible_problem_reports_local_infeasibility() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&infeasible(), None);
    assert_eq!(sol.status, Status::LocalInfeasibility, "{}", sol.message);
    // The log marks the restoration iterations.
    assert!(sol.history.iter().any(|h| h.restoration));
    assert!(sol.history.iter().any(|h| !h.restoration));
    // The point returned is the least-infeasible one: x = y = 1/√2 on the circle.
    let s = 0.5f64.sqrt();
    assert!(
        (sol.x[0] - s).abs() < 1e-3 && (sol.x[1] - s).abs() < 1e-3,
        "x = {:?}",
        sol.x
    );
}

/// min −x − y²  s.t. x − y = 0,  x >= 0: unbounded below.
fn unbounded() -> DenseProblem {
    DenseProblem {
        name: "unbounded",
        x0: vec![1.0, 1.0],
        x_lower: vec![0.0, -INF],
        x_upper: vec![INF; 2],
        g_lower: vec![0.0],
        g_upper: vec![0.0],
        objective: |x| -&x[0] - &x[1] * &x[1],
        constraints: |x| vec![&x[0] - &x[1]],
        optimum: f64::NAN,
    }
}

#[test]
fn unbounded_problem_reports_diverging_iterates() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&unbounded(), None);
    assert_eq!(
        sol.status,
        Status::DivergingIterates,
        "{} after {} iterations",
        sol.message,
        sol.stats.iterations
    );
    assert!(sol.stats.iterations < 200);
}

/// min (x − 2)⁴ − 10 x, with the objective NaN for x < 0.5 (the minimizer lies inside the
/// domain; trial steps that leave it must be cut back), or NaN everywhere.
fn nan_outside(nan_everywhere: bool) -> DenseProblem {
    DenseProblem {
        name: "nan outside",
        x0: vec![3.0],
        x_lower: vec![-INF],
        x_upper: vec![INF],
        g_lower: vec![],
        g_upper: vec![],
        objective: if nan_everywhere {
            |_| Dual::constant(f64::NAN)
        } else {
            |x| {
                if x[0].v < 0.5 {
                    Dual::constant(f64::NAN)
                } else {
                    (&x[0] - 2.0).powi(4) - 10.0 * &x[0]
                }
            }
        },
        constraints: |_| vec![],
        optimum: f64::NAN,
    }
}

#[test]
fn nan_at_the_start_ends_with_evaluation_error() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&nan_outside(true), None);
    assert_eq!(sol.status, Status::EvaluationError);
    assert!(!sol.message.is_empty());
}

#[test]
fn nan_at_trial_points_is_cut_back() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&nan_outside(false), None);
    assert_eq!(sol.status, Status::Solved, "{}", sol.message);
    let x = 2.0 + 2.5f64.cbrt();
    assert!((sol.x[0] - x).abs() < 1e-6);
}

/// A problem whose Jacobian callback fails.
fn failing_jacobian() -> FaultInjected<DenseProblem> {
    FaultInjected {
        jacobian: |_, _| Err(EvalError("model undefined".into())),
        ..FaultInjected::new(DenseProblem {
            name: "failing jacobian",
            x0: vec![0.5],
            x_lower: vec![-1.0],
            x_upper: vec![1.0],
            g_lower: vec![0.0],
            g_upper: vec![0.0],
            objective: |x| x[0].clone(),
            constraints: |x| vec![x[0].clone()],
            optimum: f64::NAN,
        })
    }
}

#[test]
fn failing_callbacks_end_cleanly() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&failing_jacobian(), None);
    assert_eq!(sol.status, Status::EvaluationError);
    assert!(sol.message.contains("model undefined"), "{}", sol.message);
}

/// Bounds in the wrong order are reported, not solved.
fn bad_bounds() -> DenseProblem {
    DenseProblem {
        name: "bad bounds",
        x0: vec![0.5],
        x_lower: vec![1.0],
        x_upper: vec![0.0],
        g_lower: vec![],
        g_upper: vec![],
        objective: |x| x[0].clone(),
        constraints: |_| vec![],
        optimum: f64::NAN,
    }
}

#[test]
fn inconsistent_bounds_are_invalid() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&bad_bounds(), None);
    assert_eq!(sol.status, Status::InvalidProblem);
    assert!(sol.message.contains("bounds"));
}

#[test]
fn max_iterations_and_settings_validation() {
    let p = solver::collection::hock_schittkowski::by_name("HS071").unwrap();
    let sol = Solver::new(Settings {
        max_iter: 3,
        ..Settings::default()
    })
    .unwrap()
    .solve(&p, None);
    assert_eq!(sol.status, Status::MaxIterations);
    assert_eq!(sol.stats.iterations, 3);
    assert!(Solver::new(Settings {
        tol: -1.0,
        ..Settings::default()
    })
    .is_err());
}

/// Every variable fixed: nothing to iterate on; the point is reported with its multipliers.
fn all_fixed(with_row: bool) -> DenseProblem {
    let rows = usize::from(with_row);
    DenseProblem {
        name: "all fixed",
        x0: vec![0.0, 0.0],
        x_lower: vec![1.0, 2.0],
        x_upper: vec![1.0, 2.0],
        g_lower: vec![0.0; rows],
        g_upper: vec![10.0; rows],
        objective: |x| &x[0] * &x[0] + 3.0 * &x[1],
        constraints: if with_row {
            |x| vec![&x[0] + &x[1]]
        } else {
            |_| vec![]
        },
        optimum: 7.0,
    }
}

#[test]
fn all_variables_fixed() {
    for with_row in [true, false] {
        let sol = Solver::new(Settings::default())
            .unwrap()
            .solve(&all_fixed(with_row), None);
        assert_eq!(sol.status, Status::Solved, "{}", sol.message);
        assert_eq!(sol.x, vec![1.0, 2.0]);
        assert!((sol.objective - 7.0).abs() < 1e-12);
        // The constraint is inactive, so the multipliers of the fixed variables are the gradient.
        assert!(sol.lambda.iter().all(|l| l.abs() < 1e-6));
        assert!((sol.z_lower[0] - 2.0).abs() < 1e-6 && (sol.z_lower[1] - 3.0).abs() < 1e-6);
    }
}
