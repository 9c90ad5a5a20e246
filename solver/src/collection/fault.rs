//! Deliberately broken problems: a wrapper that answers like another problem except where a
//! fault is injected (a wrong derivative entry, a failing callback, a hidden Hessian). The
//! derivative checker, the L-BFGS option and the failure statuses are tested with it.

use crate::{EvalResult, Problem};

/// A change applied to the values a callback of the wrapped problem computed. The `f64` is
/// the objective factor σ for the Hessian and 1 for the Jacobian.
pub type Fault = fn(f64, &mut [f64]) -> EvalResult;

fn unchanged(_: f64, _: &mut [f64]) -> EvalResult {
    Ok(())
}

/// `inner`, with the Jacobian and Hessian values passed through `jacobian` and `hessian`, and
/// the Hessian offered only when `has_hessian`.
pub struct FaultInjected<P> {
    pub inner: P,
    /// Applied to the Jacobian values (`σ = 1`).
    pub jacobian: Fault,
    /// Applied to the Lagrangian Hessian values with the objective factor σ.
    pub hessian: Fault,
    /// `false` hides the Hessian, so that the solver must use its quasi-Newton option.
    pub has_hessian: bool,
}

impl<P: Problem> FaultInjected<P> {
    /// The wrapper without any fault (set the fields to inject one).
    pub fn new(inner: P) -> FaultInjected<P> {
        let has_hessian = inner.has_hessian();
        FaultInjected {
            inner,
            jacobian: unchanged,
            hessian: unchanged,
            has_hessian,
        }
    }
}

impl<P: Problem> Problem for FaultInjected<P> {
    fn num_variables(&self) -> usize {
        self.inner.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.inner.num_constraints()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.inner.variable_bounds(lower, upper)
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.inner.constraint_bounds(lower, upper)
    }
    fn initial_point(&self, x: &mut [f64]) {
        self.inner.initial_point(x)
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        self.inner.objective(x)
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) -> EvalResult {
        self.inner.gradient(x, grad)
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        self.inner.constraints(x, c)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) -> EvalResult {
        self.inner.jacobian_values(x, values)?;
        (self.jacobian)(1.0, values)
    }
    fn has_hessian(&self) -> bool {
        self.has_hessian
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.inner.hessian_structure()
    }
    fn hessian_values(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> EvalResult {
        self.inner.hessian_values(x, sigma, lambda, values)?;
        (self.hessian)(sigma, values)
    }
}
