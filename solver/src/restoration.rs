//! The feasibility restoration problem (IPOPT's formulation, Wächter & Biegler 2006 §3.3):
//! ```text
//! minimize    ρ Σ (p_i + n_i) + ζ/2 ‖D_R (w − w_R)‖²
//! subject to  C(w) − p + n = 0,   w_L <= w <= w_U,   p, n >= 0
//! ```
//! with `w_R` the point where restoration started, `D_R = diag(min(1, 1/|w_R|))` and
//! `ζ = √μ` following the restoration's own barrier parameter. Its solution is a point of
//! least ℓ₁ infeasibility near `w_R`; when that infeasibility is not zero the original problem
//! is (locally) infeasible.

use std::cell::{Cell, RefCell};

use crate::nlp::InternalNlp;
use crate::EvalResult;

/// The restoration problem over `(w, p, n)` built around an [`InternalNlp`].
pub(crate) struct RestorationNlp<'a> {
    inner: &'a dyn InternalNlp,
    n: usize,
    m: usize,
    rho: f64,
    zeta: Cell<f64>,
    reference: Vec<f64>,
    weight: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    jac_structure: Vec<(usize, usize)>,
    hess_structure: Vec<(usize, usize)>,
    inner_hess_len: usize,
    inner_jac_len: usize,
    scratch: RefCell<Vec<f64>>,
}

impl<'a> RestorationNlp<'a> {
    pub fn new(
        inner: &'a dyn InternalNlp,
        reference: &[f64],
        rho: f64,
        mu: f64,
    ) -> RestorationNlp<'a> {
        let n = inner.n();
        let m = inner.m();
        let mut lower = inner.lower().to_vec();
        let mut upper = inner.upper().to_vec();
        lower.extend(std::iter::repeat_n(0.0, 2 * m));
        upper.extend(std::iter::repeat_n(f64::INFINITY, 2 * m));
        let mut jac_structure = inner.jacobian_structure().to_vec();
        let inner_jac_len = jac_structure.len();
        for r in 0..m {
            jac_structure.push((r, n + r));
            jac_structure.push((r, n + m + r));
        }
        let mut hess_structure = inner.hessian_structure().to_vec();
        let inner_hess_len = hess_structure.len();
        hess_structure.extend((0..n).map(|i| (i, i)));
        RestorationNlp {
            inner,
            n,
            m,
            rho,
            zeta: Cell::new(mu.sqrt()),
            weight: reference.iter().map(|v| (1.0 / v.abs()).min(1.0)).collect(),
            reference: reference.to_vec(),
            lower,
            upper,
            jac_structure,
            hess_structure,
            inner_hess_len,
            inner_jac_len,
            scratch: RefCell::new(vec![0.0; m]),
        }
    }

    /// The starting elastic variables for constraint values `c` (IPOPT's closed form, which
    /// makes the elastic variables optimal for the barrier problem with `w` frozen).
    pub fn elastic_start(&self, c: &[f64], mu: f64) -> (Vec<f64>, Vec<f64>) {
        let rho = self.rho;
        let mut p = Vec::with_capacity(c.len());
        let mut nn = Vec::with_capacity(c.len());
        for &ci in c {
            let a = (mu - rho * ci) / (2.0 * rho);
            let nv = a + (a * a + mu * ci / (2.0 * rho)).sqrt();
            let nv = nv.max(1e-300);
            nn.push(nv);
            p.push((ci + nv).max(1e-300));
        }
        (p, nn)
    }
}

impl InternalNlp for RestorationNlp<'_> {
    fn n(&self) -> usize {
        self.n + 2 * self.m
    }
    fn m(&self) -> usize {
        self.m
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn objective(&self, w: &[f64]) -> EvalResult<f64> {
        let (n, m) = (self.n, self.m);
        let elastic: f64 = w[n..n + 2 * m].iter().sum();
        let prox: f64 = (0..n)
            .map(|i| {
                let d = self.weight[i] * (w[i] - self.reference[i]);
                d * d
            })
            .sum();
        Ok(self.rho * elastic + 0.5 * self.zeta.get() * prox)
    }
    fn gradient(&self, w: &[f64], g: &mut [f64]) -> EvalResult {
        let n = self.n;
        let z = self.zeta.get();
        for i in 0..n {
            g[i] = z * self.weight[i] * self.weight[i] * (w[i] - self.reference[i]);
        }
        g[n..].iter_mut().for_each(|v| *v = self.rho);
        Ok(())
    }
    fn constraints(&self, w: &[f64], c: &mut [f64]) -> EvalResult {
        let (n, m) = (self.n, self.m);
        self.inner.constraints(&w[..n], c)?;
        for r in 0..m {
            c[r] += -w[n + r] + w[n + m + r];
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> &[(usize, usize)] {
        &self.jac_structure
    }
    fn jacobian_values(&self, w: &[f64], v: &mut [f64]) -> EvalResult {
        let k = self.inner_jac_len;
        self.inner.jacobian_values(&w[..self.n], &mut v[..k])?;
        for r in 0..self.m {
            v[k + 2 * r] = -1.0;
            v[k + 2 * r + 1] = 1.0;
        }
        Ok(())
    }
    fn hessian_structure(&self) -> &[(usize, usize)] {
        &self.hess_structure
    }
    fn hessian_values(&self, w: &[f64], sigma: f64, y: &[f64], v: &mut [f64]) -> EvalResult {
        let k = self.inner_hess_len;
        let mut scratch = self.scratch.borrow_mut();
        scratch.copy_from_slice(y);
        self.inner
            .hessian_values(&w[..self.n], 0.0, &scratch, &mut v[..k])?;
        let z = self.zeta.get();
        for i in 0..self.n {
            v[k + i] = sigma * z * self.weight[i] * self.weight[i];
        }
        Ok(())
    }
    fn set_barrier(&self, mu: f64) {
        self.zeta.set(mu.sqrt());
    }
}
