//! A sparse NLP assembled from generated model functions.
//!
//! Every nonlinear constraint row is (a sum of) outputs of generated functions whose argument
//! elements are *bound* to decision variables or constants ([`Arg`]); the constraint Jacobian
//! and the Lagrangian Hessian come from the functions' own sparse derivative blocks, mapped
//! through the bindings. Linear and bilinear terms cover the rest (trapezoid rule, friction
//! cones, joint speeds, the takeoff product). The sparsity is fixed when the assembly is built;
//! repeated `(row, col)` entries are merged.

use generated::Model;
use solver::{EvalError, EvalResult, Problem};
use std::collections::HashMap;

/// What one argument element of a generated function is bound to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Arg {
    /// Decision variable with this index.
    Var(usize),
    /// A constant (e.g. an absent contact force, or a fixed spring).
    Const(f64),
}

impl Arg {
    fn value(self, x: &[f64]) -> f64 {
        match self {
            Arg::Var(i) => x[i],
            Arg::Const(v) => v,
        }
    }
}

/// One call of a generated function whose outputs feed constraint rows.
#[derive(Debug, Clone)]
struct FunctionTerm {
    function: usize,
    args: Vec<Arg>,
    /// Per output: the constraint row it is added to and its coefficient.
    rows: Vec<Option<(usize, f64)>>,
    /// Per Jacobian entry of the function: its slot in the NLP Jacobian values.
    jac_slots: Vec<Option<usize>>,
    /// Per Hessian entry of the function: slot in the NLP Hessian values and a multiplicity
    /// factor (2 when both arguments are bound to the same variable off the diagonal).
    hess_slots: Vec<Option<(usize, f64)>>,
}

/// `coef * x[var]` added to a row.
#[derive(Debug, Clone, Copy)]
struct LinearTerm {
    row: usize,
    var: usize,
    coef: f64,
    slot: usize,
}

/// `coef * x[a] * x[b]` added to a row (`row = None`: to the objective).
#[derive(Debug, Clone, Copy)]
struct BilinearTerm {
    row: Option<usize>,
    a: usize,
    b: usize,
    coef: f64,
    jac_a: usize,
    jac_b: usize,
    hess: usize,
}

/// `coef * ln(x[var])` added to the objective; `hess` is the slot of `(var, var)`.
#[derive(Debug, Clone, Copy)]
struct LogTerm {
    var: usize,
    coef: f64,
    hess: usize,
}

/// A row's bounds and the family it belongs to (for reports).
#[derive(Debug, Clone, PartialEq)]
pub struct RowInfo {
    pub family: &'static str,
    pub lower: f64,
    pub upper: f64,
}

/// Builder of an [`Nlp`]: add variables, rows and terms, then [`NlpBuilder::finish`].
pub struct NlpBuilder {
    model: &'static dyn Model,
    params: Vec<f64>,
    var_lower: Vec<f64>,
    var_upper: Vec<f64>,
    var_start: Vec<f64>,
    rows: Vec<RowInfo>,
    pending_functions: Vec<(usize, Vec<Arg>, Vec<Option<(usize, f64)>>)>,
    pending_linear: Vec<(usize, usize, f64)>,
    pending_bilinear: Vec<(Option<usize>, usize, usize, f64)>,
    pending_log: Vec<(usize, f64)>,
}

impl NlpBuilder {
    /// Start an NLP over `model` with its parameter vector `params` (model order).
    pub fn new(model: &'static dyn Model, params: Vec<f64>) -> NlpBuilder {
        NlpBuilder {
            model,
            params,
            var_lower: Vec::new(),
            var_upper: Vec::new(),
            var_start: Vec::new(),
            rows: Vec::new(),
            pending_functions: Vec::new(),
            pending_linear: Vec::new(),
            pending_bilinear: Vec::new(),
            pending_log: Vec::new(),
        }
    }

    /// Add a variable with bounds and a start value; returns its index.
    pub fn variable(&mut self, lower: f64, upper: f64, start: f64) -> usize {
        self.var_lower.push(lower);
        self.var_upper.push(upper);
        self.var_start.push(start);
        self.var_lower.len() - 1
    }

    /// Number of variables so far.
    pub fn n_variables(&self) -> usize {
        self.var_lower.len()
    }

    /// Tighten a variable's bounds (intersection with the current ones).
    pub fn tighten(&mut self, var: usize, lower: f64, upper: f64) {
        self.var_lower[var] = self.var_lower[var].max(lower);
        self.var_upper[var] = self.var_upper[var].min(upper);
    }

    /// Fix a variable to `value` (equal bounds; the solver treats it as a parameter).
    pub fn fix(&mut self, var: usize, value: f64) {
        self.var_lower[var] = value;
        self.var_upper[var] = value;
        self.var_start[var] = value;
    }

    /// Bounds of a variable.
    pub fn bounds(&self, var: usize) -> (f64, f64) {
        (self.var_lower[var], self.var_upper[var])
    }

    /// Set a variable's start value.
    pub fn set_start(&mut self, var: usize, value: f64) {
        self.var_start[var] = value;
    }

    /// Add a constraint row `lower <= sum of its terms <= upper`; returns its index.
    pub fn row(&mut self, family: &'static str, lower: f64, upper: f64) -> usize {
        self.rows.push(RowInfo {
            family,
            lower,
            upper,
        });
        self.rows.len() - 1
    }

    /// Add `coef_i * f_out_i(args)` to `rows[i]` for every output `i` of generated function
    /// `function` that has a row (`None` = output unused).
    pub fn function(&mut self, function: usize, args: Vec<Arg>, rows: Vec<Option<(usize, f64)>>) {
        let info = &self.model.info().functions[function];
        assert_eq!(args.len(), info.n_args, "bindings of {}", info.name);
        assert_eq!(rows.len(), info.outputs.len(), "rows of {}", info.name);
        self.pending_functions.push((function, args, rows));
    }

    /// Add `coef * x[var]` to a row.
    pub fn linear(&mut self, row: usize, var: usize, coef: f64) {
        self.pending_linear.push((row, var, coef));
    }

    /// Add `coef * x[a] * x[b]` to a row (`a != b`).
    pub fn bilinear(&mut self, row: usize, a: usize, b: usize, coef: f64) {
        self.pending_bilinear.push((Some(row), a, b, coef));
    }

    /// Add `coef * x[a] * x[b]` to the objective (minimized).
    pub fn objective_bilinear(&mut self, a: usize, b: usize, coef: f64) {
        self.pending_bilinear.push((None, a, b, coef));
    }

    /// Add `coef * ln(x[var])` to the objective (minimized). The variable's lower bound must
    /// be positive: the solver's iterates stay strictly inside it.
    pub fn objective_log(&mut self, var: usize, coef: f64) {
        self.pending_log.push((var, coef));
    }

    /// Fix the sparsity and produce the NLP.
    pub fn finish(self) -> Nlp {
        let mut jac = SlotMap::default();
        let mut hess = SlotMap::default();
        let model = self.model;
        let mut functions = Vec::with_capacity(self.pending_functions.len());
        for (function, args, rows) in self.pending_functions {
            let info = &model.info().functions[function];
            let jac_slots = info
                .jacobian
                .iter()
                .map(|&(r, c)| match (rows[r], args[c]) {
                    (Some((row, _)), Arg::Var(v)) => Some(jac.slot(row, v)),
                    _ => None,
                })
                .collect();
            let hess_slots = info
                .hessian
                .iter()
                .map(|&(i, j)| match (args[i], args[j]) {
                    (Arg::Var(a), Arg::Var(b)) => {
                        let factor = if i != j && a == b { 2.0 } else { 1.0 };
                        Some((hess.slot(a.max(b), a.min(b)), factor))
                    }
                    _ => None,
                })
                .collect();
            functions.push(FunctionTerm {
                function,
                args,
                rows,
                jac_slots,
                hess_slots,
            });
        }
        let linear = self
            .pending_linear
            .into_iter()
            .map(|(row, var, coef)| LinearTerm {
                row,
                var,
                coef,
                slot: jac.slot(row, var),
            })
            .collect();
        let bilinear = self
            .pending_bilinear
            .into_iter()
            .map(|(row, a, b, coef)| {
                let (jac_a, jac_b) = match row {
                    Some(r) => (jac.slot(r, a), jac.slot(r, b)),
                    None => (usize::MAX, usize::MAX),
                };
                BilinearTerm {
                    row,
                    a,
                    b,
                    coef,
                    jac_a,
                    jac_b,
                    hess: hess.slot(a.max(b), a.min(b)),
                }
            })
            .collect();
        let log = self
            .pending_log
            .into_iter()
            .map(|(var, coef)| LogTerm {
                var,
                coef,
                hess: hess.slot(var, var),
            })
            .collect();
        let max_args = functions.iter().map(|f| f.args.len()).max().unwrap_or(0);
        let max_out = functions
            .iter()
            .map(|f| {
                let i = &model.info().functions[f.function];
                i.outputs.len().max(i.jacobian.len()).max(i.hessian.len())
            })
            .max()
            .unwrap_or(0);
        Nlp {
            model,
            params: self.params,
            var_lower: self.var_lower,
            var_upper: self.var_upper,
            var_start: self.var_start,
            rows: self.rows,
            functions,
            linear,
            bilinear,
            log,
            jac_structure: jac.pairs,
            hess_structure: hess.pairs,
            max_args,
            max_out,
        }
    }
}

/// Deduplicating map from `(row, col)` to a value slot.
#[derive(Default)]
struct SlotMap {
    index: HashMap<(usize, usize), usize>,
    pairs: Vec<(usize, usize)>,
}

impl SlotMap {
    fn slot(&mut self, row: usize, col: usize) -> usize {
        let pairs = &mut self.pairs;
        *self.index.entry((row, col)).or_insert_with(|| {
            pairs.push((row, col));
            pairs.len() - 1
        })
    }
}

/// The assembled NLP; implements [`solver::Problem`].
pub struct Nlp {
    model: &'static dyn Model,
    params: Vec<f64>,
    var_lower: Vec<f64>,
    var_upper: Vec<f64>,
    var_start: Vec<f64>,
    rows: Vec<RowInfo>,
    functions: Vec<FunctionTerm>,
    linear: Vec<LinearTerm>,
    bilinear: Vec<BilinearTerm>,
    log: Vec<LogTerm>,
    jac_structure: Vec<(usize, usize)>,
    hess_structure: Vec<(usize, usize)>,
    max_args: usize,
    max_out: usize,
}

impl Nlp {
    /// The rows' bounds and families.
    pub fn rows(&self) -> &[RowInfo] {
        &self.rows
    }

    /// Replace the starting point.
    pub fn set_start(&mut self, x: &[f64]) {
        assert_eq!(x.len(), self.var_start.len());
        self.var_start.copy_from_slice(x);
    }

    /// The starting point.
    pub fn start(&self) -> &[f64] {
        &self.var_start
    }

    /// The variable bounds.
    pub fn variable_bounds_ref(&self) -> (&[f64], &[f64]) {
        (&self.var_lower, &self.var_upper)
    }

    fn gather(args: &[Arg], x: &[f64], buf: &mut [f64]) {
        for (b, a) in buf.iter_mut().zip(args) {
            *b = a.value(x);
        }
    }

    fn check_finite(values: &[f64], what: &str) -> EvalResult {
        if values.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(EvalError(format!("{what} is not finite")))
        }
    }
}

impl Problem for Nlp {
    /// Every evaluation works on its own scratch vectors: calls may run side by side.
    fn concurrent(&self) -> Option<&(dyn Problem + Sync)> {
        Some(self)
    }
    fn num_variables(&self) -> usize {
        self.var_lower.len()
    }

    fn num_constraints(&self) -> usize {
        self.rows.len()
    }

    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        lower.copy_from_slice(&self.var_lower);
        upper.copy_from_slice(&self.var_upper);
    }

    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for (i, r) in self.rows.iter().enumerate() {
            lower[i] = r.lower;
            upper[i] = r.upper;
        }
    }

    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.var_start);
    }

    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        let f: f64 = self
            .bilinear
            .iter()
            .filter(|t| t.row.is_none())
            .map(|t| t.coef * x[t.a] * x[t.b])
            .sum::<f64>()
            + self.log.iter().map(|t| t.coef * x[t.var].ln()).sum::<f64>();
        if f.is_finite() {
            Ok(f)
        } else {
            Err(EvalError("objective is not finite".into()))
        }
    }

    fn gradient(&self, x: &[f64], grad: &mut [f64]) -> EvalResult {
        grad.fill(0.0);
        for t in self.bilinear.iter().filter(|t| t.row.is_none()) {
            grad[t.a] += t.coef * x[t.b];
            grad[t.b] += t.coef * x[t.a];
        }
        for t in &self.log {
            grad[t.var] += t.coef / x[t.var];
        }
        Self::check_finite(grad, "objective gradient")
    }

    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        c.fill(0.0);
        let mut args = vec![0.0; self.max_args];
        let mut out = vec![0.0; self.max_out];
        for t in &self.functions {
            let info = &self.model.info().functions[t.function];
            let a = &mut args[..t.args.len()];
            Self::gather(&t.args, x, a);
            let o = &mut out[..info.outputs.len()];
            self.model.eval(t.function, a, &self.params, o);
            for (value, row) in o.iter().zip(&t.rows) {
                if let Some((r, coef)) = row {
                    c[*r] += coef * value;
                }
            }
        }
        for t in &self.linear {
            c[t.row] += t.coef * x[t.var];
        }
        for t in &self.bilinear {
            if let Some(r) = t.row {
                c[r] += t.coef * x[t.a] * x[t.b];
            }
        }
        Self::check_finite(c, "constraint vector")
    }

    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac_structure.clone()
    }

    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) -> EvalResult {
        values.fill(0.0);
        let mut args = vec![0.0; self.max_args];
        let mut out = vec![0.0; self.max_out];
        for t in &self.functions {
            let info = &self.model.info().functions[t.function];
            let a = &mut args[..t.args.len()];
            Self::gather(&t.args, x, a);
            let o = &mut out[..info.jacobian.len()];
            self.model.jacobian(t.function, a, &self.params, o);
            for ((value, slot), &(r, _)) in o.iter().zip(&t.jac_slots).zip(info.jacobian) {
                if let Some(s) = slot {
                    // The row's coefficient is known to exist when the slot does.
                    let coef = t.rows[r].map_or(0.0, |(_, c)| c);
                    values[*s] += coef * value;
                }
            }
        }
        for t in &self.linear {
            values[t.slot] += t.coef;
        }
        for t in &self.bilinear {
            if t.row.is_some() {
                values[t.jac_a] += t.coef * x[t.b];
                values[t.jac_b] += t.coef * x[t.a];
            }
        }
        Self::check_finite(values, "constraint Jacobian")
    }

    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess_structure.clone()
    }

    fn hessian_values(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> EvalResult {
        values.fill(0.0);
        let mut args = vec![0.0; self.max_args];
        let mut out = vec![0.0; self.max_out];
        let mut weights = Vec::new();
        for t in &self.functions {
            let info = &self.model.info().functions[t.function];
            if info.hessian.is_empty() {
                continue;
            }
            weights.clear();
            weights.extend(
                t.rows
                    .iter()
                    .map(|r| r.map_or(0.0, |(row, c)| c * lambda[row])),
            );
            if weights.iter().all(|w| *w == 0.0) {
                continue;
            }
            let a = &mut args[..t.args.len()];
            Self::gather(&t.args, x, a);
            let o = &mut out[..info.hessian.len()];
            self.model.hessian(t.function, a, &self.params, &weights, o);
            for (value, slot) in o.iter().zip(&t.hess_slots) {
                if let Some((s, factor)) = slot {
                    values[*s] += factor * value;
                }
            }
        }
        for t in &self.bilinear {
            let w = match t.row {
                Some(r) => lambda[r],
                None => sigma,
            };
            let factor = if t.a == t.b { 2.0 } else { 1.0 };
            values[t.hess] += factor * w * t.coef;
        }
        for t in &self.log {
            values[t.hess] -= sigma * t.coef / (x[t.var] * x[t.var]);
        }
        Self::check_finite(values, "Lagrangian Hessian")
    }
}
