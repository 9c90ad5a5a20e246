//! Problems without second derivatives solve with the limited-memory BFGS Hessian.

use solver::collection::{hock_schittkowski, DenseProblem};
use solver::{EvalResult, HessianApproximation, Problem, Settings, Solver, Status};

/// A problem that hides its Hessian.
struct FirstOrder(DenseProblem);
impl Problem for FirstOrder {
    fn num_variables(&self) -> usize {
        self.0.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.0.num_constraints()
    }
    fn variable_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.0.variable_bounds(l, u)
    }
    fn constraint_bounds(&self, l: &mut [f64], u: &mut [f64]) {
        self.0.constraint_bounds(l, u)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.0.initial_point(x)
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        self.0.objective(x)
    }
    fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
        self.0.gradient(x, g)
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        self.0.constraints(x, c)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.0.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> EvalResult {
        self.0.jacobian_values(x, v)
    }
    fn has_hessian(&self) -> bool {
        false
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
        let p = FirstOrder(hock_schittkowski::by_name(name).unwrap());
        let sol = solver.solve(&p, None);
        let err = (sol.objective - p.0.optimum).abs() / p.0.optimum.abs().max(1.0);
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
    let p = FirstOrder(hock_schittkowski::by_name("HS071").unwrap());
    let sol = Solver::new(Settings::default()).unwrap().solve(&p, None);
    assert_eq!(sol.status, Status::InvalidProblem);
    assert!(sol.message.contains("LimitedMemory"));
}
