//! The NLP in the solver's internal form, and its construction from a user [`Problem`].
//!
//! Internally every problem reads
//! ```text
//! minimize f(w)  subject to  C(w) = 0,  w_L <= w <= w_U
//! ```
//! For a user problem, `w = (x_free, s)`: fixed variables (`x_L == x_U`) are removed and kept
//! as parameters (IPOPT's `make_parameter`), every two-sided or one-sided inequality row
//! `g_L <= c_i(x) <= g_U` gets a slack `s` with `C_i = d_i c_i(x) - s`, equality rows read
//! `C_i = d_i (c_i(x) - g_i)`, rows without bounds are dropped. The objective is multiplied by
//! `d_f` and row `i` by `d_i` (gradient-based scaling), and all inequality bounds are relaxed
//! by `bound_relax_factor`.

use std::cell::{Cell, RefCell};
use std::time::{Duration, Instant};

use crate::{EvalError, EvalResult, Problem, ScalingMethod, Settings};

/// `minimize f(w) s.t. C(w) = 0, w_L <= w <= w_U` with sparse derivatives.
pub(crate) trait InternalNlp {
    fn n(&self) -> usize;
    fn m(&self) -> usize;
    fn lower(&self) -> &[f64];
    fn upper(&self) -> &[f64];
    fn objective(&self, w: &[f64]) -> EvalResult<f64>;
    fn gradient(&self, w: &[f64], g: &mut [f64]) -> EvalResult;
    fn constraints(&self, w: &[f64], c: &mut [f64]) -> EvalResult;
    /// `(row, col)` pairs; duplicates are summed.
    fn jacobian_structure(&self) -> &[(usize, usize)];
    fn jacobian_values(&self, w: &[f64], v: &mut [f64]) -> EvalResult;
    /// Lower-triangle `(row, col)` pairs (`row >= col`); duplicates are summed.
    fn hessian_structure(&self) -> &[(usize, usize)];
    fn hessian_values(&self, w: &[f64], sigma: f64, y: &[f64], v: &mut [f64]) -> EvalResult;
    /// Informs problems whose definition follows the barrier parameter (restoration).
    fn set_barrier(&self, _mu: f64) {}
    /// Records an accepted step `s` and the change `y` of the Lagrangian gradient
    /// (for quasi-Newton Hessians; a no-op otherwise).
    fn quasi_newton_update(&self, _s: &[f64], _y: &[f64]) {}
    /// Whether [`InternalNlp::quasi_newton_update`] uses its pairs (else the driver does not
    /// form them: two products with `Jᵀ` per iteration).
    fn uses_quasi_newton_pairs(&self) -> bool {
        false
    }
    /// Runs `local` here and, if this NLP can, at the same time on `worker`
    /// [`InternalNlp::hessian_values`] at `(w, sigma, y)` into `v` and then
    /// [`InternalNlp::constraints`] at `w` into `c`; returns their outcomes if they were
    /// evaluated (`None`: only `local` ran, `v` and `c` are untouched). `local` must
    /// evaluate neither.
    #[allow(clippy::too_many_arguments)]
    fn evaluate_beside(
        &self,
        w: &[f64],
        sigma: f64,
        y: &[f64],
        v: &mut [f64],
        c: &mut [f64],
        worker: &crate::linear::SpinningWorker,
        local: &mut dyn FnMut(),
    ) -> Option<Beside> {
        let _ = (w, sigma, y, v, c, worker);
        local();
        None
    }
}

/// The outcomes of [`InternalNlp::evaluate_beside`].
pub(crate) struct Beside {
    pub hessian: EvalResult,
    pub constraints: EvalResult,
}

fn finite(values: &[f64], what: &str) -> EvalResult {
    if crate::linear::all_finite(values) {
        Ok(())
    } else {
        Err(EvalError(format!("{what} returned NaN or infinity")))
    }
}

/// A user problem seen in the internal form (fixed variables removed, slacks added, scaled).
pub(crate) struct ScaledProblem<'a> {
    problem: &'a dyn Problem,
    n_full: usize,
    m_full: usize,
    /// Indices of the free variables in the user's `x`.
    free: Vec<usize>,
    /// Values of all variables with the free ones overwritten per evaluation.
    x_full: RefCell<Vec<f64>>,
    /// The same for the evaluations that may run beside the others
    /// ([`InternalNlp::evaluate_beside`]).
    x_hessian: RefCell<Vec<f64>>,
    /// Kept rows: user row index.
    rows: Vec<usize>,
    /// Per kept row: `Some(slack index)` for inequality rows, `None` for equalities.
    slack_of: Vec<Option<usize>>,
    /// Per kept row: right-hand side of an equality row (0 for inequality rows).
    rhs: Vec<f64>,
    /// Objective scale `d_f` and row scales `d_i`.
    pub obj_scale: f64,
    pub row_scale: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    jac_structure: Vec<(usize, usize)>,
    /// For each user Jacobian triplet: `Some(index into jac_structure)`.
    jac_keep: Vec<Option<usize>>,
    jac_user: RefCell<Vec<f64>>,
    n_user_jac: usize,
    /// Number of user Jacobian entries kept (the slack entries follow them).
    n_kept_jac: usize,
    hess_structure: Vec<(usize, usize)>,
    hess_keep: Vec<Option<usize>>,
    hess_user: RefCell<Vec<f64>>,
    c_full: RefCell<Vec<f64>>,
    /// The user's constraint values evaluated beside the others.
    c_beside: RefCell<Vec<f64>>,
    g_full: RefCell<Vec<f64>>,
    lambda_full: RefCell<Vec<f64>>,
    pub eval_time: Cell<Duration>,
    /// Fixed variables: user index and value.
    pub fixed: Vec<(usize, f64)>,
    pub n_free: usize,
    pub n_slack: usize,
}

impl<'a> ScaledProblem<'a> {
    /// Checks the problem's data and builds the internal form. `x0` is the user start point
    /// (used for the gradient-based scaling). Errors: `Err(message)` for inconsistent data.
    pub fn new(
        problem: &'a dyn Problem,
        settings: &Settings,
        x0: &[f64],
        need_hessian: bool,
    ) -> Result<Result<ScaledProblem<'a>, String>, EvalError> {
        let n = problem.num_variables();
        let m = problem.num_constraints();
        let mut xl = vec![0.0; n];
        let mut xu = vec![0.0; n];
        problem.variable_bounds(&mut xl, &mut xu);
        let mut gl = vec![0.0; m];
        let mut gu = vec![0.0; m];
        problem.constraint_bounds(&mut gl, &mut gu);
        for i in 0..n {
            if xl[i].is_nan()
                || xu[i].is_nan()
                || xl[i] > xu[i]
                || xl[i] == f64::INFINITY
                || xu[i] == f64::NEG_INFINITY
            {
                return Ok(Err(format!(
                    "variable {i} has inconsistent bounds [{}, {}]",
                    xl[i], xu[i]
                )));
            }
        }
        for i in 0..m {
            if gl[i].is_nan()
                || gu[i].is_nan()
                || gl[i] > gu[i]
                || gl[i] == f64::INFINITY
                || gu[i] == f64::NEG_INFINITY
            {
                return Ok(Err(format!(
                    "constraint {i} has inconsistent bounds [{}, {}]",
                    gl[i], gu[i]
                )));
            }
        }
        if x0.len() != n || x0.iter().any(|v| !v.is_finite()) {
            return Ok(Err("the initial point is not finite".into()));
        }
        let jac_user_structure = problem.jacobian_structure();
        for &(r, c) in &jac_user_structure {
            if r >= m || c >= n {
                return Ok(Err(format!("Jacobian entry ({r}, {c}) outside {m} x {n}")));
            }
        }
        let hess_user_structure = if need_hessian {
            problem.hessian_structure()
        } else {
            Vec::new()
        };
        for &(r, c) in &hess_user_structure {
            if r >= n || c > r {
                return Ok(Err(format!(
                    "Hessian entry ({r}, {c}) is not in the lower triangle of {n} x {n}"
                )));
            }
        }

        let mut free = Vec::new();
        let mut fixed = Vec::new();
        let mut col_map = vec![None; n];
        for i in 0..n {
            if xl[i] == xu[i] {
                fixed.push((i, xl[i]));
            } else {
                col_map[i] = Some(free.len());
                free.push(i);
            }
        }
        let n_free = free.len();
        let mut rows = Vec::new();
        let mut row_map = vec![None; m];
        for i in 0..m {
            if gl[i].is_finite() || gu[i].is_finite() {
                row_map[i] = Some(rows.len());
                rows.push(i);
            }
        }
        let mut slack_of = Vec::with_capacity(rows.len());
        let mut n_slack = 0;
        let mut rhs = Vec::with_capacity(rows.len());
        for &r in &rows {
            if gl[r] == gu[r] {
                slack_of.push(None);
                rhs.push(gl[r]);
            } else {
                slack_of.push(Some(n_slack));
                n_slack += 1;
                rhs.push(0.0);
            }
        }

        // Start point with fixed values, for the scaling.
        let mut x_full = x0.to_vec();
        for &(i, v) in &fixed {
            x_full[i] = v;
        }
        let mut obj_scale = 1.0;
        let mut row_scale = vec![1.0; rows.len()];
        if settings.nlp_scaling_method == ScalingMethod::GradientBased {
            let gmax = settings.nlp_scaling_max_gradient;
            let gmin = settings.nlp_scaling_min_value;
            let mut g = vec![0.0; n];
            problem.gradient(&x_full, &mut g)?;
            finite(&g, "the gradient")?;
            let norm = free.iter().map(|&i| g[i].abs()).fold(0.0, f64::max);
            if norm > gmax {
                obj_scale = (gmax / norm).max(gmin);
            }
            let mut jv = vec![0.0; jac_user_structure.len()];
            problem.jacobian_values(&x_full, &mut jv)?;
            finite(&jv, "the Jacobian")?;
            // Row max-norms over free columns (duplicates summed first).
            let mut acc: std::collections::HashMap<(usize, usize), f64> = Default::default();
            for (t, &(r, c)) in jac_user_structure.iter().enumerate() {
                if let (Some(k), Some(j)) = (row_map[r], col_map[c]) {
                    *acc.entry((k, j)).or_insert(0.0) += jv[t];
                }
            }
            let mut row_norm = vec![0.0f64; rows.len()];
            for ((k, _), v) in acc {
                row_norm[k] = row_norm[k].max(v.abs());
            }
            for k in 0..rows.len() {
                if row_norm[k] > gmax {
                    row_scale[k] = (gmax / row_norm[k]).max(gmin);
                }
            }
        }

        let relax = |v: f64, sign: f64| {
            if v.is_finite() {
                v + sign * settings.bound_relax_factor * v.abs().max(1.0)
            } else {
                v
            }
        };
        let mut lower = Vec::with_capacity(n_free + n_slack);
        let mut upper = Vec::with_capacity(n_free + n_slack);
        for &i in &free {
            lower.push(relax(xl[i], -1.0));
            upper.push(relax(xu[i], 1.0));
        }
        for (k, &r) in rows.iter().enumerate() {
            if slack_of[k].is_some() {
                lower.push(relax(gl[r] * row_scale[k], -1.0));
                upper.push(relax(gu[r] * row_scale[k], 1.0));
            }
        }

        let mut jac_structure = Vec::new();
        let mut jac_keep = Vec::with_capacity(jac_user_structure.len());
        for &(r, c) in &jac_user_structure {
            match (row_map[r], col_map[c]) {
                (Some(k), Some(j)) => {
                    jac_keep.push(Some(jac_structure.len()));
                    jac_structure.push((k, j));
                }
                _ => jac_keep.push(None),
            }
        }
        for (k, s) in slack_of.iter().enumerate() {
            if let Some(s) = s {
                jac_structure.push((k, n_free + s));
            }
        }
        let mut hess_structure = Vec::new();
        let mut hess_keep = Vec::with_capacity(hess_user_structure.len());
        for &(r, c) in &hess_user_structure {
            match (col_map[r], col_map[c]) {
                (Some(i), Some(j)) => {
                    hess_keep.push(Some(hess_structure.len()));
                    hess_structure.push((i.max(j), i.min(j)));
                }
                _ => hess_keep.push(None),
            }
        }
        Ok(Ok(ScaledProblem {
            problem,
            n_full: n,
            m_full: m,
            free,
            x_hessian: RefCell::new(x_full.clone()),
            x_full: RefCell::new(x_full),
            rows,
            slack_of,
            rhs,
            obj_scale,
            row_scale,
            lower,
            upper,
            n_user_jac: jac_user_structure.len(),
            n_kept_jac: jac_keep.iter().flatten().count(),
            jac_user: RefCell::new(vec![0.0; jac_user_structure.len()]),
            jac_structure,
            jac_keep,
            hess_user: RefCell::new(vec![0.0; hess_user_structure.len()]),
            hess_structure,
            hess_keep,
            c_full: RefCell::new(vec![0.0; m]),
            c_beside: RefCell::new(vec![0.0; m]),
            g_full: RefCell::new(vec![0.0; n]),
            lambda_full: RefCell::new(vec![0.0; m]),
            eval_time: Cell::new(Duration::ZERO),
            fixed,
            n_free,
            n_slack,
        }))
    }

    fn timed<T>(&self, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let r = f();
        self.eval_time.set(self.eval_time.get() + t.elapsed());
        r
    }

    /// Writes the free part of `w` into the full user vector.
    fn load(&self, w: &[f64]) -> std::cell::RefMut<'_, Vec<f64>> {
        let mut x = self.x_full.borrow_mut();
        for (k, &i) in self.free.iter().enumerate() {
            x[i] = w[k];
        }
        x
    }

    /// The Hessian's user point for internal point `w` and the user multipliers for `y`.
    fn hessian_inputs(
        &self,
        w: &[f64],
        y: &[f64],
    ) -> (
        std::cell::RefMut<'_, Vec<f64>>,
        std::cell::RefMut<'_, Vec<f64>>,
    ) {
        let mut x = self.x_hessian.borrow_mut();
        for (k, &i) in self.free.iter().enumerate() {
            x[i] = w[k];
        }
        let mut lam = self.lambda_full.borrow_mut();
        lam.iter_mut().for_each(|l| *l = 0.0);
        for (k, &r) in self.rows.iter().enumerate() {
            lam[r] = y[k] * self.row_scale[k];
        }
        (x, lam)
    }

    /// The internal constraint values `c` at `w` from the user's `cf`: each kept row scaled,
    /// less its right-hand side or its slack.
    fn constraint_outputs(&self, w: &[f64], cf: &[f64], c: &mut [f64]) -> EvalResult {
        finite(cf, "the constraints")?;
        for (k, &r) in self.rows.iter().enumerate() {
            c[k] = match self.slack_of[k] {
                None => self.row_scale[k] * (cf[r] - self.rhs[k]),
                Some(s) => self.row_scale[k] * cf[r] - w[self.n_free + s],
            };
        }
        Ok(())
    }

    /// The internal Hessian values `v` from the user's `hu`.
    fn hessian_outputs(&self, hu: &[f64], v: &mut [f64]) -> EvalResult {
        finite(hu, "the Hessian")?;
        for (t, keep) in self.hess_keep.iter().enumerate() {
            if let Some(p) = keep {
                v[*p] = hu[t];
            }
        }
        Ok(())
    }

    /// The user vector for internal point `w`.
    pub fn user_x(&self, w: &[f64]) -> Vec<f64> {
        self.load(w).clone()
    }

    /// The internal free-variable vector of a user point.
    pub fn internal_x(&self, x: &[f64]) -> Vec<f64> {
        self.free.iter().map(|&i| x[i]).collect()
    }

    /// Number of user variables / constraints.
    pub fn user_sizes(&self) -> (usize, usize) {
        (self.n_full, self.m_full)
    }

    /// Kept rows (user indices) and their slack indices.
    pub fn rows(&self) -> &[usize] {
        &self.rows
    }
    pub fn slack_of(&self) -> &[Option<usize>] {
        &self.slack_of
    }
    pub fn free(&self) -> &[usize] {
        &self.free
    }

    /// Scaled values `d_i c_i(x)` of the kept rows at user point `x` (for slack starts).
    pub fn scaled_row_values(&self, w: &[f64]) -> EvalResult<Vec<f64>> {
        let x = self.load(w);
        let mut c = self.c_full.borrow_mut();
        self.timed(|| self.problem.constraints(&x, &mut c))?;
        finite(&c, "the constraints")?;
        Ok(self
            .rows
            .iter()
            .enumerate()
            .map(|(k, &r)| c[r] * self.row_scale[k])
            .collect())
    }

    /// The user problem.
    pub fn problem(&self) -> &dyn Problem {
        self.problem
    }
}

impl InternalNlp for ScaledProblem<'_> {
    fn n(&self) -> usize {
        self.n_free + self.n_slack
    }
    fn m(&self) -> usize {
        self.rows.len()
    }
    fn lower(&self) -> &[f64] {
        &self.lower
    }
    fn upper(&self) -> &[f64] {
        &self.upper
    }
    fn objective(&self, w: &[f64]) -> EvalResult<f64> {
        let x = self.load(w);
        let f = self.timed(|| self.problem.objective(&x))?;
        if !f.is_finite() {
            return Err(EvalError("the objective returned NaN or infinity".into()));
        }
        Ok(f * self.obj_scale)
    }
    fn gradient(&self, w: &[f64], g: &mut [f64]) -> EvalResult {
        let x = self.load(w);
        let mut gf = self.g_full.borrow_mut();
        self.timed(|| self.problem.gradient(&x, &mut gf))?;
        finite(&gf, "the gradient")?;
        for (k, &i) in self.free.iter().enumerate() {
            g[k] = gf[i] * self.obj_scale;
        }
        g[self.n_free..].iter_mut().for_each(|v| *v = 0.0);
        Ok(())
    }
    fn constraints(&self, w: &[f64], c: &mut [f64]) -> EvalResult {
        let x = self.load(w);
        let mut cf = self.c_full.borrow_mut();
        self.timed(|| self.problem.constraints(&x, &mut cf))?;
        self.constraint_outputs(w, &cf, c)
    }
    fn jacobian_structure(&self) -> &[(usize, usize)] {
        &self.jac_structure
    }
    fn jacobian_values(&self, w: &[f64], v: &mut [f64]) -> EvalResult {
        let x = self.load(w);
        let mut ju = self.jac_user.borrow_mut();
        debug_assert_eq!(ju.len(), self.n_user_jac);
        self.timed(|| self.problem.jacobian_values(&x, &mut ju))?;
        finite(&ju, "the Jacobian")?;
        for (t, keep) in self.jac_keep.iter().enumerate() {
            if let Some(p) = keep {
                v[*p] = ju[t] * self.row_scale[self.jac_structure[*p].0];
            }
        }
        // The slack entries (−1) follow the kept user entries.
        for val in v.iter_mut().skip(self.n_kept_jac) {
            *val = -1.0;
        }
        Ok(())
    }
    fn hessian_structure(&self) -> &[(usize, usize)] {
        &self.hess_structure
    }
    fn hessian_values(&self, w: &[f64], sigma: f64, y: &[f64], v: &mut [f64]) -> EvalResult {
        let (x, lam) = self.hessian_inputs(w, y);
        let mut hu = self.hess_user.borrow_mut();
        self.timed(|| {
            self.problem
                .hessian_values(&x, sigma * self.obj_scale, &lam, &mut hu)
        })?;
        self.hessian_outputs(&hu, v)
    }
    fn evaluate_beside(
        &self,
        w: &[f64],
        sigma: f64,
        y: &[f64],
        v: &mut [f64],
        c: &mut [f64],
        worker: &crate::linear::SpinningWorker,
        local: &mut dyn FnMut(),
    ) -> Option<Beside> {
        let Some(problem) = self.problem.concurrent() else {
            local();
            return None;
        };
        // Buffers of their own: `local`'s evaluations use the others. The constraints read
        // the Hessian's user point, which is `w`'s.
        let (x, lam) = self.hessian_inputs(w, y);
        let mut hu = self.hess_user.borrow_mut();
        let mut cu = self.c_beside.borrow_mut();
        let (x_user, lam_user, hu_user, cu_user) = (&x[..], &lam[..], &mut hu[..], &mut cu[..]);
        let sigma_user = sigma * self.obj_scale;
        // Their time is not added to `eval_time`: it overlaps the solving thread's work, and
        // `eval_time` is part of that thread's wall-time split.
        let ((hessian, constraints), ()) = worker.join(
            move || {
                let hessian = problem.hessian_values(x_user, sigma_user, lam_user, hu_user);
                (hessian, problem.constraints(x_user, cu_user))
            },
            local,
        );
        Some(Beside {
            hessian: hessian.and_then(|()| self.hessian_outputs(&hu, v)),
            constraints: constraints.and_then(|()| self.constraint_outputs(w, &cu, c)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::SpinningWorker;
    use crate::{EvalError, Problem};

    /// `min x0² + x1²` subject to `1 ≤ x0 + x1² ≤ 4` (a slack) and `x0 − x1 = 0.5`, whose
    /// first constraint fails for `x0 > 10`; its calls may run on two threads.
    struct Bowl;

    impl Problem for Bowl {
        fn num_variables(&self) -> usize {
            2
        }
        fn num_constraints(&self) -> usize {
            2
        }
        fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            lower.fill(-20.0);
            upper.fill(20.0);
        }
        fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
            lower.copy_from_slice(&[1.0, 0.5]);
            upper.copy_from_slice(&[4.0, 0.5]);
        }
        fn initial_point(&self, x: &mut [f64]) {
            x.copy_from_slice(&[1.0, 1.0]);
        }
        fn objective(&self, x: &[f64]) -> EvalResult<f64> {
            Ok(x[0] * x[0] + x[1] * x[1])
        }
        fn gradient(&self, x: &[f64], g: &mut [f64]) -> EvalResult {
            g.copy_from_slice(&[2.0 * x[0], 2.0 * x[1]]);
            Ok(())
        }
        fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
            if x[0] > 10.0 {
                return Err(EvalError("outside the domain".into()));
            }
            c.copy_from_slice(&[x[0] + x[1] * x[1], x[0] - x[1]]);
            Ok(())
        }
        fn jacobian_structure(&self) -> Vec<(usize, usize)> {
            vec![(0, 0), (0, 1), (1, 0), (1, 1)]
        }
        fn jacobian_values(&self, x: &[f64], v: &mut [f64]) -> EvalResult {
            v.copy_from_slice(&[1.0, 2.0 * x[1], 1.0, -1.0]);
            Ok(())
        }
        fn hessian_structure(&self) -> Vec<(usize, usize)> {
            vec![(0, 0), (1, 1)]
        }
        fn hessian_values(&self, _x: &[f64], sigma: f64, l: &[f64], v: &mut [f64]) -> EvalResult {
            v.copy_from_slice(&[2.0 * sigma, 2.0 * sigma + 2.0 * l[0]]);
            Ok(())
        }
        fn concurrent(&self) -> Option<&(dyn Problem + Sync)> {
            Some(self)
        }
    }

    /// Beside the local work, the Hessian and the constraints come out as the plain calls
    /// give them, bit for bit; a failing constraint evaluation there is reported as such,
    /// with the Hessian still delivered.
    #[test]
    fn evaluations_beside_equal_the_plain_ones_and_report_failures() {
        let sp = ScaledProblem::new(&Bowl, &Settings::default(), &[1.0, 1.0], true)
            .unwrap()
            .unwrap();
        assert_eq!(sp.m(), 2);
        let worker = SpinningWorker::start(std::time::Duration::from_millis(2), false)
            .expect("a worker thread");
        let y = [0.7, -1.3];
        for (w, constraints_ok) in [([0.4, 0.3, 2.5], true), ([12.0, 0.3, 2.5], false)] {
            let (mut h, mut c) = (vec![0.0; sp.hessian_structure().len()], vec![9.0; 2]);
            let mut local_ran = false;
            let beside = sp
                .evaluate_beside(&w, 0.5, &y, &mut h, &mut c, &worker, &mut || {
                    local_ran = true
                })
                .expect("a concurrent problem is evaluated beside");
            assert!(local_ran);
            let mut h_plain = vec![0.0; h.len()];
            sp.hessian_values(&w, 0.5, &y, &mut h_plain).unwrap();
            assert!(beside.hessian.is_ok());
            assert_eq!(h, h_plain);
            if constraints_ok {
                let mut c_plain = vec![0.0; 2];
                sp.constraints(&w, &mut c_plain).unwrap();
                assert!(beside.constraints.is_ok());
                assert_eq!(c, c_plain);
            } else {
                assert!(beside.constraints.is_err());
                assert_eq!(c, [9.0, 9.0], "untouched");
            }
        }
    }
}
