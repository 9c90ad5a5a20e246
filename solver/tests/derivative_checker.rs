//! The derivative checker passes exact derivatives and catches a deliberately wrong one.

use solver::collection::{hock_schittkowski, optimal_control::Pendulum};
use solver::{derivative_check, DerivativeCheckOptions, DerivativeKind, EvalResult, Problem};

#[test]
fn exact_derivatives_pass() {
    for p in hock_schittkowski::all() {
        let r = derivative_check(
            &p,
            &p.x0.iter().map(|v| v + 0.1).collect::<Vec<_>>(),
            &DerivativeCheckOptions::default(),
        )
        .unwrap();
        assert!(r.is_ok(), "{}: {:?}", p.name, r.mismatches);
        assert!(r.checked > 0);
    }
    let p = Pendulum::new(20);
    let mut x = vec![0.0; p.num_variables()];
    p.initial_point(&mut x);
    let r = derivative_check(&p, &x, &DerivativeCheckOptions::default()).unwrap();
    assert!(r.is_ok(), "{:?}", r.mismatches);
}

/// HS071 with one wrong Jacobian entry and one wrong Hessian entry.
struct Wrong(solver::collection::DenseProblem);
impl Problem for Wrong {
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
        self.0.jacobian_values(x, v)?;
        v[4 + 2] *= 1.5; // d c_1 / d x_2 wrong by 50 %
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.0.hessian_structure()
    }
    fn hessian_values(&self, x: &[f64], s: f64, l: &[f64], v: &mut [f64]) -> EvalResult {
        self.0.hessian_values(x, s, l, v)?;
        v[0] += s * 0.5; // d²f/dx_0² off by 0.5
        Ok(())
    }
}

#[test]
fn wrong_derivatives_are_listed() {
    let p = Wrong(hock_schittkowski::by_name("HS071").unwrap());
    let r = derivative_check(
        &p,
        &[1.0, 5.0, 5.0, 1.0],
        &DerivativeCheckOptions::default(),
    )
    .unwrap();
    let found: Vec<(DerivativeKind, usize, usize)> = r
        .mismatches
        .iter()
        .map(|m| (m.kind, m.row, m.col))
        .collect();
    // The wrong Jacobian entry also disagrees with the (right) Hessian of the constraints,
    // whose finite differences are taken from the Jacobian.
    assert_eq!(
        found,
        vec![
            (DerivativeKind::ObjectiveHessian, 0, 0),
            (DerivativeKind::Jacobian, 1, 2),
            (DerivativeKind::ConstraintHessian, 2, 2)
        ],
        "{:?}",
        r.mismatches
    );
}
