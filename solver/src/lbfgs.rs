//! A limited-memory BFGS approximation of the Hessian of the Lagrangian for problems without
//! second derivatives (IPOPT `hessian_approximation limited-memory`).
//!
//! The approximation `B` is kept from the last `history` pairs `(s, y)` of primal steps and
//! changes of the Lagrangian gradient (pairs with `sᵀy <= 1e-8 ‖s‖ ‖y‖` are skipped, as
//! IPOPT does), starting from `σ I` with `σ = yᵀy / sᵀy` of the newest pair. It is handed to
//! the KKT system as a dense lower triangle over the problem's free variables, so this option
//! suits problems of up to a few thousand variables. The restoration phase reuses the
//! approximation of the main problem (IPOPT keeps a separate one).

use std::cell::RefCell;
use std::collections::VecDeque;

use crate::nlp::InternalNlp;
use crate::EvalResult;

/// An [`InternalNlp`] whose Hessian is the L-BFGS approximation over its first `n_x` variables.
pub(crate) struct LimitedMemory<'a> {
    inner: &'a dyn InternalNlp,
    n_x: usize,
    history: usize,
    pairs: RefCell<VecDeque<(Vec<f64>, Vec<f64>)>>,
    structure: Vec<(usize, usize)>,
}

impl<'a> LimitedMemory<'a> {
    pub fn new(inner: &'a dyn InternalNlp, n_x: usize, history: usize) -> LimitedMemory<'a> {
        LimitedMemory {
            inner,
            n_x,
            history,
            pairs: RefCell::new(VecDeque::new()),
            structure: (0..n_x)
                .flat_map(|i| (0..=i).map(move |j| (i, j)))
                .collect(),
        }
    }

    /// The dense approximation `B` (row-major `n_x × n_x`).
    fn matrix(&self) -> Vec<f64> {
        let n = self.n_x;
        let pairs = self.pairs.borrow();
        let sigma = match pairs.back() {
            Some((s, y)) => dot(y, y) / dot(s, y),
            None => 1.0,
        };
        let mut b = vec![0.0; n * n];
        for i in 0..n {
            b[i * n + i] = sigma;
        }
        let mut bs = vec![0.0; n];
        for (s, y) in pairs.iter() {
            for i in 0..n {
                bs[i] = (0..n).map(|j| b[i * n + j] * s[j]).sum();
            }
            let sbs = dot(s, &bs);
            let sy = dot(s, y);
            if sbs <= 0.0 || sy <= 0.0 {
                continue;
            }
            for i in 0..n {
                for j in 0..n {
                    b[i * n + j] += y[i] * y[j] / sy - bs[i] * bs[j] / sbs;
                }
            }
        }
        b
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl InternalNlp for LimitedMemory<'_> {
    fn n(&self) -> usize {
        self.inner.n()
    }
    fn m(&self) -> usize {
        self.inner.m()
    }
    fn lower(&self) -> &[f64] {
        self.inner.lower()
    }
    fn upper(&self) -> &[f64] {
        self.inner.upper()
    }
    fn objective(&self, w: &[f64]) -> EvalResult<f64> {
        self.inner.objective(w)
    }
    fn gradient(&self, w: &[f64], g: &mut [f64]) -> EvalResult {
        self.inner.gradient(w, g)
    }
    fn constraints(&self, w: &[f64], c: &mut [f64]) -> EvalResult {
        self.inner.constraints(w, c)
    }
    fn jacobian_structure(&self) -> &[(usize, usize)] {
        self.inner.jacobian_structure()
    }
    fn jacobian_values(&self, w: &[f64], v: &mut [f64]) -> EvalResult {
        self.inner.jacobian_values(w, v)
    }
    fn hessian_structure(&self) -> &[(usize, usize)] {
        &self.structure
    }
    fn hessian_values(&self, _w: &[f64], _sigma: f64, _y: &[f64], v: &mut [f64]) -> EvalResult {
        let n = self.n_x;
        let b = self.matrix();
        for (k, &(i, j)) in self.structure.iter().enumerate() {
            v[k] = b[i * n + j];
        }
        let _ = n;
        Ok(())
    }
    fn uses_quasi_newton_pairs(&self) -> bool {
        true
    }
    fn quasi_newton_update(&self, s: &[f64], y: &[f64]) {
        let (s, y) = (&s[..self.n_x], &y[..self.n_x]);
        let sy = dot(s, y);
        let (ns, ny) = (dot(s, s).sqrt(), dot(y, y).sqrt());
        if !(sy > 1e-8 * ns * ny) || !sy.is_finite() {
            return;
        }
        let mut pairs = self.pairs.borrow_mut();
        if pairs.len() == self.history {
            pairs.pop_front();
        }
        pairs.push_back((s.to_vec(), y.to_vec()));
    }
}
