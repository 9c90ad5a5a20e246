//! Test problems shared by the tests, the examples and the benchmarks: a selection of the
//! Hock–Schittkowski collection ([`hock_schittkowski`]), with exact derivatives by forward
//! automatic differentiation ([`dual`]), and a discretized optimal control problem of any size
//! with banded structure ([`optimal_control`]), and fault-injected variants of any problem
//! ([`fault`]).

pub mod dual;
pub mod fault;
pub mod hock_schittkowski;
pub mod optimal_control;

use crate::{EvalError, EvalResult, Problem};
use dual::Dual;

/// A small dense NLP whose functions are written once over [`Dual`] numbers.
pub struct DenseProblem {
    /// Short name, e.g. `"HS071"`.
    pub name: &'static str,
    /// Standard starting point.
    pub x0: Vec<f64>,
    pub x_lower: Vec<f64>,
    pub x_upper: Vec<f64>,
    pub g_lower: Vec<f64>,
    pub g_upper: Vec<f64>,
    /// The objective.
    pub objective: fn(&[Dual]) -> Dual,
    /// The constraint functions (`g_lower <= c(x) <= g_upper`).
    pub constraints: fn(&[Dual]) -> Vec<Dual>,
    /// The published optimal objective value (NaN for the status tests' problems, which have none).
    pub optimum: f64,
}

impl DenseProblem {
    fn n(&self) -> usize {
        self.x0.len()
    }
    fn eval_constraints(&self, x: &[f64], order: u8) -> EvalResult<Vec<Dual>> {
        let c = (self.constraints)(&Dual::variables(x, order));
        if c.len() != self.g_lower.len() {
            return Err(EvalError(format!(
                "{} constraint functions, {} bounds",
                c.len(),
                self.g_lower.len()
            )));
        }
        Ok(c)
    }
}

impl Problem for DenseProblem {
    fn num_variables(&self) -> usize {
        self.n()
    }
    fn num_constraints(&self) -> usize {
        self.g_lower.len()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.x_lower);
        upper.copy_from_slice(&self.x_upper);
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.g_lower);
        upper.copy_from_slice(&self.g_upper);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        Ok((self.objective)(&Dual::variables(x, 0)).v)
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) -> EvalResult {
        let f = (self.objective)(&Dual::variables(x, 1));
        if f.g.is_empty() {
            grad.iter_mut().for_each(|g| *g = 0.0);
        } else {
            grad.copy_from_slice(&f.g);
        }
        Ok(())
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        for (ci, d) in c.iter_mut().zip(self.eval_constraints(x, 0)?) {
            *ci = d.v;
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.n();
        (0..self.g_lower.len())
            .flat_map(|r| (0..n).map(move |c| (r, c)))
            .collect()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) -> EvalResult {
        let n = self.n();
        for (r, d) in self.eval_constraints(x, 1)?.into_iter().enumerate() {
            for c in 0..n {
                values[r * n + c] = d.g.get(c).copied().unwrap_or(0.0);
            }
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        let n = self.n();
        (0..n).flat_map(|i| (0..=i).map(move |j| (i, j))).collect()
    }
    fn hessian_values(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> EvalResult {
        values.iter_mut().for_each(|v| *v = 0.0);
        let f = (self.objective)(&Dual::variables(x, 2));
        for (v, h) in values.iter_mut().zip(&f.h) {
            *v += sigma * h;
        }
        for (d, l) in self.eval_constraints(x, 2)?.iter().zip(lambda) {
            for (v, h) in values.iter_mut().zip(&d.h) {
                *v += l * h;
            }
        }
        Ok(())
    }
}
