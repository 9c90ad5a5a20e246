//! The solver ends with a clear status on infeasible, unbounded, failing and invalid problems.

use solver::{EvalError, EvalResult, Problem, Settings, Solver, Status};

/// min x² + y²  s.t.  x² + y² <= 1  and  x + y >= 3  (locally and globally infeasible).
struct Infeasible;
impl Problem for Infeasible {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        2
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.fill(f64::NEG_INFINITY);
        u.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&[f64::NEG_INFINITY, 3.0]);
        u.copy_from_slice(&[1.0, f64::INFINITY]);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.3, -0.2]);
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        Ok(x[0] * x[0] + x[1] * x[1])
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = 2.0 * x[0];
        g[1] = 2.0 * x[1];
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        c[0] = x[0] * x[0] + x[1] * x[1];
        c[1] = x[0] + x[1];
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1), (1, 0), (1, 1)]
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> EvalResult {
        v.copy_from_slice(&[2.0 * x[0], 2.0 * x[1], 1.0, 1.0]);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (1, 1)]
    }
    fn hessian_values(&self, _x: &[f64], s: f64, l: &[f64], v: &mut [f64]) -> EvalResult {
        v[0] = 2.0 * s + 2.0 * l[0];
        v[1] = 2.0 * s + 2.0 * l[0];
        Ok(())
    }
}

#[test]
fn infeasible_problem_reports_local_infeasibility() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&Infeasible, None);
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

/// min −x − y  s.t. x − y = 0,  x >= 0: unbounded below.
struct Unbounded;
impl Problem for Unbounded {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&[0.0, f64::NEG_INFINITY]);
        u.fill(f64::INFINITY);
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l[0] = 0.0;
        u[0] = 0.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[1.0, 1.0]);
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        Ok(-x[0] - x[1] * x[1])
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = -1.0;
        g[1] = -2.0 * x[1];
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        c[0] = x[0] - x[1];
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0), (0, 1)]
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) -> EvalResult {
        v.copy_from_slice(&[1.0, -1.0]);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(1, 1)]
    }
    fn hessian_values(&self, _x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) -> EvalResult {
        v[0] = -2.0 * s;
        Ok(())
    }
}

#[test]
fn unbounded_problem_reports_diverging_iterates() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&Unbounded, None);
    assert_eq!(
        sol.status,
        Status::DivergingIterates,
        "{} after {} iterations",
        sol.message,
        sol.stats.iterations
    );
    assert!(sol.stats.iterations < 200);
}

/// min (x − 2)² with ln(x) in the objective: NaN for x < 0.5 (the minimizer of the smooth part
/// lies inside the domain; trial steps that leave it must be cut back).
struct NanOutside {
    nan_everywhere: bool,
}
impl Problem for NanOutside {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l[0] = f64::NEG_INFINITY;
        u[0] = f64::INFINITY;
    }
    fn constraint_bounds(&self, _l: &mut [f64], _u: &mut [f64]) {}
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 3.0;
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        if self.nan_everywhere {
            return Ok(f64::NAN);
        }
        Ok(if x[0] < 0.5 {
            f64::NAN
        } else {
            (x[0] - 2.0).powi(4) - 10.0 * x[0]
        })
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = 4.0 * (x[0] - 2.0).powi(3) - 10.0;
        Ok(())
    }
    fn constraints(&self, _x: &[f64], _c: &mut [f64]) -> EvalResult {
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn jacobian_values(&self, _x: &[f64], _v: &mut [f64]) -> EvalResult {
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn hessian_values(&self, x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) -> EvalResult {
        v[0] = s * 12.0 * (x[0] - 2.0).powi(2);
        Ok(())
    }
}

#[test]
fn nan_at_the_start_ends_with_evaluation_error() {
    let sol = Solver::new(Settings::default()).unwrap().solve(
        &NanOutside {
            nan_everywhere: true,
        },
        None,
    );
    assert_eq!(sol.status, Status::EvaluationError);
    assert!(!sol.message.is_empty());
}

#[test]
fn nan_at_trial_points_is_cut_back() {
    let sol = Solver::new(Settings::default()).unwrap().solve(
        &NanOutside {
            nan_everywhere: false,
        },
        None,
    );
    assert_eq!(sol.status, Status::Solved, "{}", sol.message);
    let x = 2.0 + 2.5f64.cbrt();
    assert!((sol.x[0] - x).abs() < 1e-6);
}

struct FailingJacobian;
impl Problem for FailingJacobian {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        1
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l[0] = -1.0;
        u[0] = 1.0;
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l[0] = 0.0;
        u[0] = 0.0;
    }
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 0.5;
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        Ok(x[0])
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = 1.0;
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        c[0] = x[0];
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn jacobian_values(&self, _x: &[f64], _v: &mut [f64]) -> EvalResult {
        Err(EvalError("model undefined".into()))
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn hessian_values(&self, _x: &[f64], _s: f64, _l: &[f64], _v: &mut [f64]) -> EvalResult {
        Ok(())
    }
}

#[test]
fn failing_callbacks_end_cleanly() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&FailingJacobian, None);
    assert_eq!(sol.status, Status::EvaluationError);
    assert!(sol.message.contains("model undefined"), "{}", sol.message);
}

/// Bounds in the wrong order are reported, not solved.
struct BadBounds;
impl Problem for BadBounds {
    fn num_variables(&self) -> usize {
        1
    }
    fn num_constraints(&self) -> usize {
        0
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l[0] = 1.0;
        u[0] = 0.0;
    }
    fn constraint_bounds(&self, _l: &mut [f64], _u: &mut [f64]) {}
    fn initial_point(&self, x: &mut [f64]) {
        x[0] = 0.5;
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        Ok(x[0])
    }
    fn gradient(&self, _x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = 1.0;
        Ok(())
    }
    fn constraints(&self, _x: &[f64], _c: &mut [f64]) -> EvalResult {
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn jacobian_values(&self, _x: &[f64], _v: &mut [f64]) -> EvalResult {
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn hessian_values(&self, _x: &[f64], _s: f64, _l: &[f64], _v: &mut [f64]) -> EvalResult {
        Ok(())
    }
}

#[test]
fn inconsistent_bounds_are_invalid() {
    let sol = Solver::new(Settings::default())
        .unwrap()
        .solve(&BadBounds, None);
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
struct AllFixed {
    with_row: bool,
}
impl Problem for AllFixed {
    fn num_variables(&self) -> usize {
        2
    }
    fn num_constraints(&self) -> usize {
        usize::from(self.with_row)
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        l.copy_from_slice(&[1.0, 2.0]);
        u.copy_from_slice(&[1.0, 2.0]);
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        if self.with_row {
            l[0] = 0.0;
            u[0] = 10.0;
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&[0.0, 0.0]);
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        Ok(x[0] * x[0] + 3.0 * x[1])
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        g[0] = 2.0 * x[0];
        g[1] = 3.0;
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        if self.with_row {
            c[0] = x[0] + x[1];
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        if self.with_row {
            vec![(0, 0), (0, 1)]
        } else {
            vec![]
        }
    }
    fn jacobian_values(&self, _x: &[f64], v: &mut [f64]) -> EvalResult {
        v.fill(1.0);
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn hessian_values(&self, _x: &[f64], s: f64, _l: &[f64], v: &mut [f64]) -> EvalResult {
        v[0] = 2.0 * s;
        Ok(())
    }
}

#[test]
fn all_variables_fixed() {
    for with_row in [true, false] {
        let sol = Solver::new(Settings::default())
            .unwrap()
            .solve(&AllFixed { with_row }, None);
        assert_eq!(sol.status, Status::Solved, "{}", sol.message);
        assert_eq!(sol.x, vec![1.0, 2.0]);
        assert!((sol.objective - 7.0).abs() < 1e-12);
        // The constraint is inactive, so the multipliers of the fixed variables are the gradient.
        assert!(sol.lambda.iter().all(|l| l.abs() < 1e-6));
        assert!((sol.z_lower[0] - 2.0).abs() < 1e-6 && (sol.z_lower[1] - 3.0).abs() < 1e-6);
    }
}
