//! The nonlinear program the solver accepts.
//!
//! ```text
//! minimize    f(x)
//! subject to  g_L <= c(x) <= g_U      (equality where g_L == g_U)
//!             x_L <= x    <= x_U      (either side may be +-infinity)
//! ```
//!
//! Derivatives are given in sparse triplet form: the structure once, the values per call
//! in the same order. Repeated `(row, col)` entries are summed.

/// An evaluation failed (e.g. the model is undefined at `x`). The solver cuts the step back
/// or, if that does not help, ends with [`crate::Status::EvaluationError`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("evaluation failed: {0}")]
pub struct EvalError(pub String);

/// Result of an evaluation callback.
pub type EvalResult<T = ()> = Result<T, EvalError>;

/// A smooth NLP with sparse first and second derivatives.
pub trait Problem {
    /// Number of variables `n`.
    fn num_variables(&self) -> usize;
    /// Number of constraints `m`.
    fn num_constraints(&self) -> usize;
    /// Variable bounds `x_L`, `x_U` (length `n`; `f64::INFINITY` / `NEG_INFINITY` for none).
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// Constraint bounds `g_L`, `g_U` (length `m`).
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]);
    /// The starting point (length `n`).
    fn initial_point(&self, x: &mut [f64]);

    /// `f(x)`.
    fn objective(&self, x: &[f64]) -> EvalResult<f64>;
    /// `grad f(x)` (length `n`).
    fn gradient(&self, x: &[f64], grad: &mut [f64]) -> EvalResult;
    /// `c(x)` (length `m`).
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult;

    /// Structure of the constraint Jacobian as `(row, col)` pairs, `row < m`, `col < n`.
    fn jacobian_structure(&self) -> Vec<(usize, usize)>;
    /// Values of the constraint Jacobian in the order of [`Problem::jacobian_structure`].
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) -> EvalResult;

    /// Whether [`Problem::hessian_structure`] / [`Problem::hessian_values`] are provided.
    /// When `false` the solver must be run with a limited-memory Hessian approximation.
    fn has_hessian(&self) -> bool {
        true
    }
    /// Structure of the lower triangle (`row >= col`) of the Hessian of the Lagrangian.
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        Vec::new()
    }
    /// Values of the lower triangle of `sigma * hess f(x) + sum_j lambda_j hess c_j(x)`,
    /// in the order of [`Problem::hessian_structure`].
    fn hessian_values(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> EvalResult {
        let _ = (x, sigma, lambda, values);
        Err(EvalError(
            "no exact Hessian; use a limited-memory Hessian".into(),
        ))
    }
    /// This problem, if its evaluation methods may run on two threads at the same time
    /// (`Some(self)` for a problem that is `Sync`). The solver then evaluates the Hessian and
    /// the constraints at the line search's first trial point on its second thread while it
    /// evaluates the objective, gradient and Jacobian there, and uses the Hessian in the next
    /// iteration if that point is accepted; the results are the same either way. `None` (the default) keeps every call on the solving
    /// thread.
    fn concurrent(&self) -> Option<&(dyn Problem + Sync)> {
        None
    }
}
