//! The primal-dual KKT system of a barrier subproblem and IPOPT's inertia correction.
//!
//! ```text
//! [ W + Σ + δ_w I   Jᵀ      ] [dw]   [r_w]
//! [ J              −δ_c I   ] [dy] = [r_c]
//! ```
//! with `Σ = Z_L/(w − w_L) + Z_U/(w_U − w)` (the bound multipliers eliminated). For the
//! barrier direction to be a descent direction the matrix must have exactly `n` positive and
//! `m` negative eigenvalues; [`InertiaCorrection`] chooses δ_w, δ_c until it has
//! (Wächter & Biegler 2006, Algorithm IC).

use std::time::{Duration, Instant};

use crate::linear::{Inertia, LinearSolver, LinearSolverError, RowProduct, SymmetricPattern};
use crate::Settings;

/// The KKT matrix of fixed structure, its factorization and solves with refinement.
pub(crate) struct Kkt {
    n: usize,
    m: usize,
    pattern: SymmetricPattern,
    /// `K x` row by row, for the residuals; with the linear solver's second thread the
    /// rows before `product_split` (half the entries) are this thread's, the rest its.
    product: RowProduct,
    product_split: usize,
    /// Entries of the Hessian and the Jacobian structures.
    n_hess: usize,
    n_jac: usize,
    /// The assembly in two halves of the positions (this thread's, the second thread's
    /// when the linear solver has one): each position gets its terms in the same order.
    assembly: [AssemblyPart; 2],
    values: Vec<f64>,
    /// `max |values|` of the assembled matrix, for the refinement's residual ratio.
    values_max: f64,
    solver: Box<dyn LinearSolver>,
    /// Time in the numeric factorizations and the solves with them.
    pub factor_time: Duration,
    /// The part of `factor_time` spent in solves (substitution and iterative refinement).
    pub solve_time: Duration,
    min_refine: usize,
    max_refine: usize,
    residual_ratio_max: f64,
    residual: Vec<f64>,
    correction: Vec<f64>,
    /// The solution before a refinement step (restored if the step makes it worse).
    backup: Vec<f64>,
    /// `SPINEJUMP_DUMP_KKT=path[:call]`: write the matrix of factorization number `call`
    /// (1-based), or of every factorization (the last one stays), to `path`.
    dump: Option<(std::path::PathBuf, Option<usize>)>,
    factorizations: usize,
    /// Inertia of the last successful factorization.
    inertia: Option<Inertia>,
    /// Constraint rows without a Jacobian entry (a row whose variables are all fixed): with
    /// one, the matrix is singular for δ_c = 0 whatever the values.
    empty_constraint_rows: usize,
    /// Times the factorization was redone more accurately because refinement could not make a
    /// solve accurate ([`LinearSolver::increase_quality`]).
    quality_increases: usize,
}

/// A share of the KKT assembly: the positions `range` of the values, and the terms that land
/// there (`(position, index)` of the Hessian's, the Jacobian's and the primal rows'
/// diagonal terms, the positions of the constraint rows' `−δ_c`), each list in the order
/// of the whole assembly.
#[derive(Default)]
struct AssemblyPart {
    range: std::ops::Range<usize>,
    hess: Vec<(usize, usize)>,
    jac: Vec<(usize, usize)>,
    primal: Vec<(usize, usize)>,
    constraint: Vec<usize>,
}

impl AssemblyPart {
    fn new(
        range: std::ops::Range<usize>,
        hess_pos: &[usize],
        jac_pos: &[usize],
        diag_pos: &[usize],
        n: usize,
    ) -> AssemblyPart {
        let ours = |list: &[usize]| -> Vec<(usize, usize)> {
            list.iter()
                .enumerate()
                .filter(|&(_, p)| range.contains(p))
                .map(|(k, &p)| (p, k))
                .collect()
        };
        AssemblyPart {
            hess: ours(hess_pos),
            jac: ours(jac_pos),
            primal: ours(&diag_pos[..n]),
            constraint: diag_pos[n..]
                .iter()
                .copied()
                .filter(|p| range.contains(p))
                .collect(),
            range,
        }
    }

    /// Assembles the part into `values` (its positions, from `range.start`); returns their
    /// largest magnitude.
    fn assemble(
        &self,
        values: &mut [f64],
        hess: &[f64],
        jac: &[f64],
        diag: &[f64],
        delta_w: f64,
        delta_c: f64,
    ) -> f64 {
        let at = self.range.start;
        values.iter_mut().for_each(|v| *v = 0.0);
        // `hess` is empty for a zero Hessian.
        if !hess.is_empty() {
            for &(p, k) in &self.hess {
                values[p - at] += hess[k];
            }
        }
        for &(p, k) in &self.jac {
            values[p - at] += jac[k];
        }
        for &(p, i) in &self.primal {
            values[p - at] += diag[i] + delta_w;
        }
        for &p in &self.constraint {
            values[p - at] -= delta_c;
        }
        // A select, not `f64::max` (whose NaN handling costs more); the same value: the
        // entries are finite or the factorization refuses them.
        values
            .iter()
            .fold(0.0f64, |a, v| if v.abs() > a { v.abs() } else { a })
    }
}

/// Parses `SPINEJUMP_DUMP_KKT` (see [`Kkt::dump`]).
fn dump_request() -> Option<(std::path::PathBuf, Option<usize>)> {
    let spec = std::env::var("SPINEJUMP_DUMP_KKT").ok()?;
    match spec.rsplit_once(':') {
        Some((path, call)) if call.parse::<usize>().is_ok() => {
            Some((path.into(), call.parse().ok()))
        }
        _ => Some((spec.into(), None)),
    }
}

/// Relative residual above which a solve counts as failed (IPOPT `residual_ratio_singular`).
const RESIDUAL_RATIO_SINGULAR: f64 = 1e-5;

impl Kkt {
    /// Analyzes the pattern of the KKT matrix for `n` primal variables and `m` constraints.
    pub fn new(
        n: usize,
        m: usize,
        hess_structure: &[(usize, usize)],
        jac_structure: &[(usize, usize)],
        settings: &Settings,
    ) -> Result<Kkt, LinearSolverError> {
        let dim = n + m;
        let mut entries = Vec::with_capacity(hess_structure.len() + jac_structure.len() + dim);
        entries.extend_from_slice(hess_structure);
        entries.extend(jac_structure.iter().map(|&(r, c)| (n + r, c)));
        entries.extend((0..dim).map(|i| (i, i)));
        let (pattern, pos) = SymmetricPattern::from_entries(dim, &entries);
        let nh = hess_structure.len();
        let nj = jac_structure.len();
        let (hess_pos, jac_pos, diag_pos) = (&pos[..nh], &pos[nh..nh + nj], &pos[nh + nj..]);
        let mut solver = settings
            .linear_solver
            .build_with(settings.kkt_ordering, settings.parallel_factorization);
        let t = Instant::now();
        solver.analyze(&pattern)?;
        let values = vec![0.0; pattern.nnz()];
        // The halves split at a column boundary near half the entries.
        let half = pattern.col_ptr[pattern
            .col_ptr
            .partition_point(|&p| 2 * p < pattern.nnz())
            .min(dim)];
        let assembly = [
            AssemblyPart::new(0..half, hess_pos, jac_pos, diag_pos, n),
            AssemblyPart::new(half..pattern.nnz(), hess_pos, jac_pos, diag_pos, n),
        ];
        let product = RowProduct::new(&pattern);
        let total: usize = (0..dim).map(|i| product.row_entries(&pattern, i)).sum();
        let mut product_split = 0;
        let mut before = 0;
        while product_split < dim && 2 * before < total {
            before += product.row_entries(&pattern, product_split);
            product_split += 1;
        }
        let mut row_used = vec![false; m];
        for &(r, _) in jac_structure {
            row_used[r] = true;
        }
        let empty_constraint_rows = row_used.iter().filter(|&&used| !used).count();
        Ok(Kkt {
            n,
            m,
            n_hess: nh,
            n_jac: nj,
            assembly,
            values,
            values_max: 0.0,
            solver,
            factor_time: t.elapsed(),
            solve_time: Duration::ZERO,
            min_refine: settings.min_refinement_steps,
            max_refine: settings.max_refinement_steps,
            residual_ratio_max: settings.residual_ratio_max,
            residual: vec![0.0; dim],
            product,
            product_split,
            correction: vec![0.0; dim],
            backup: vec![0.0; dim],
            pattern,
            dump: dump_request(),
            factorizations: 0,
            inertia: None,
            empty_constraint_rows,
            quality_increases: 0,
        })
    }

    /// Whether the matrix is singular without δ_c whatever the values: some constraint row
    /// has no Jacobian entry (its variables are all fixed, so it is `0 = 0`).
    pub fn singular_without_delta_c(&self) -> bool {
        self.empty_constraint_rows > 0
    }

    /// The linear solver's second thread, if it has one ([`LinearSolver::helper`]).
    pub fn helper(&self) -> Option<&crate::linear::SpinningWorker> {
        self.solver.helper()
    }

    /// Numeric factorizations so far (including the more accurate repeats of
    /// [`Kkt::solve`]).
    pub fn factorizations(&self) -> usize {
        self.factorizations
    }

    /// Assembles `[[H + diag + δ_w I, Jᵀ], [J, −δ_c I]]` into `values` (and `values_max`),
    /// each half of the positions on one thread when the linear solver has a second one.
    /// `hess` may be empty (a zero Hessian). Measured in the jump (`spinejump bench
    /// --repeat 9`, a temporary switch alternating with the one-thread scatter at every
    /// factorization, three runs): 11–14 against 21–24 µs on the rigid, 14–21 against
    /// 26–35 µs on the hybrid, and the factorization with it 0.97 × as long.
    fn assemble(&mut self, hess: &[f64], jac: &[f64], diag: &[f64], delta_w: f64, delta_c: f64) {
        // `hess` is empty for a zero Hessian, else it has an entry per position.
        debug_assert!(hess.is_empty() || hess.len() == self.n_hess);
        debug_assert_eq!(jac.len(), self.n_jac);
        let [first, second] = &self.assembly;
        let (low, high) = self.values.split_at_mut(second.range.start);
        let (max_low, max_high) = match self.solver.helper() {
            Some(worker) => {
                let (high_max, low_max) = worker.join(
                    || second.assemble(high, hess, jac, diag, delta_w, delta_c),
                    || first.assemble(low, hess, jac, diag, delta_w, delta_c),
                );
                (low_max, high_max)
            }
            None => (
                first.assemble(low, hess, jac, diag, delta_w, delta_c),
                second.assemble(high, hess, jac, diag, delta_w, delta_c),
            ),
        };
        self.values_max = if max_high > max_low {
            max_high
        } else {
            max_low
        };
    }

    /// Assembles `[[H + diag + δ_w I, Jᵀ], [J, −δ_c I]]` and factorizes it.
    /// `hess` may be empty (a zero Hessian).
    pub fn factorize(
        &mut self,
        hess: &[f64],
        jac: &[f64],
        diag: &[f64],
        delta_w: f64,
        delta_c: f64,
    ) -> Result<Inertia, LinearSolverError> {
        self.assemble(hess, jac, diag, delta_w, delta_c);
        self.factorizations += 1;
        if let Some((path, call)) = &self.dump {
            if call.is_none_or(|c| c == self.factorizations) {
                let dump = crate::linear::KktDump {
                    n: self.n,
                    m: self.m,
                    pattern: self.pattern.clone(),
                    values: self.values.clone(),
                };
                if let Err(e) = dump.write(path) {
                    eprintln!("SPINEJUMP_DUMP_KKT: cannot write {}: {e}", path.display());
                }
            }
        }
        let t = Instant::now();
        let result = self.solver.factorize(&self.values);
        self.factor_time += t.elapsed();
        self.inertia = result.as_ref().ok().copied();
        result
    }

    /// Solves with the last factorization and iterative refinement against the factored
    /// matrix. Returns the final relative residual `‖b − K x‖∞ / (‖K‖ ‖x‖∞ + ‖b‖∞)`;
    /// `Err(Singular)` when it stays above 1e-5 (the factorization is too inaccurate).
    ///
    /// When refinement cannot bring the residual below `residual_ratio_max`, the matrix is
    /// factorized once more with a larger pivot threshold and solved again, as IPOPT does
    /// (`IncreaseQuality`); the threshold stays raised for later factorizations. Should the
    /// more accurate factorization report another inertia, the solve fails (`Singular`), so
    /// that the inertia correction decides again.
    pub fn solve(&mut self, rhs: &[f64], sol: &mut [f64]) -> Result<f64, LinearSolverError> {
        let t = Instant::now();
        let mut refactorization = Duration::ZERO;
        let mut result = self.solve_refined(rhs, sol);
        let inaccurate = match result {
            Ok(ratio) => ratio > self.residual_ratio_max,
            Err(LinearSolverError::Singular) => true,
            Err(_) => false,
        };
        if inaccurate && self.inertia.is_some() && self.solver.increase_quality() {
            self.quality_increases += 1;
            self.factorizations += 1;
            let before = self.inertia;
            let tf = Instant::now();
            let refactorized = self.solver.factorize(&self.values);
            refactorization = tf.elapsed();
            result = match refactorized {
                Ok(inertia) if Some(inertia) == before => self.solve_refined(rhs, sol),
                Ok(_) => Err(LinearSolverError::Singular),
                Err(e) => Err(e),
            };
            self.inertia = result.as_ref().ok().and(before);
        }
        let elapsed = t.elapsed();
        self.factor_time += elapsed;
        self.solve_time += elapsed - refactorization;
        result
    }

    fn solve_refined(&mut self, rhs: &[f64], sol: &mut [f64]) -> Result<f64, LinearSolverError> {
        sol.copy_from_slice(rhs);
        self.solver.solve(sol)?;
        let kmax = self.values_max;
        let bmax = rhs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let ratio = |kkt: &mut Kkt, sol: &[f64]| -> f64 {
            // `b − K x` of the rows `rows` into `r`; its largest magnitude.
            let (product, pattern, values) = (&kkt.product, &kkt.pattern, &kkt.values);
            let part = |rows: std::ops::Range<usize>, r: &mut [f64]| -> f64 {
                product.rows(pattern, values, sol, rows.clone(), r);
                let mut rmax = 0.0f64;
                for (r, b) in r.iter_mut().zip(&rhs[rows]) {
                    *r = b - *r;
                    rmax = rmax.max(r.abs());
                }
                rmax
            };
            let dim = kkt.residual.len();
            let rmax = match kkt.solver.helper() {
                Some(worker) => {
                    let split = kkt.product_split;
                    let (low, high) = kkt.residual.split_at_mut(split);
                    let (high_max, low_max) =
                        worker.join(|| part(split..dim, high), || part(0..split, low));
                    low_max.max(high_max)
                }
                None => part(0..dim, &mut kkt.residual),
            };
            let xmax = sol.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let denom = kmax * xmax + bmax;
            if denom == 0.0 {
                0.0
            } else {
                rmax / denom
            }
        };
        let mut current = ratio(self, sol);
        if !current.is_finite() {
            return Err(LinearSolverError::Singular);
        }
        let mut steps = 0;
        while steps < self.max_refine
            && (steps < self.min_refine || current > self.residual_ratio_max)
        {
            self.correction.copy_from_slice(&self.residual);
            self.solver.solve(&mut self.correction)?;
            self.backup.copy_from_slice(sol);
            for (s, c) in sol.iter_mut().zip(&self.correction) {
                *s += c;
            }
            let next = ratio(self, sol);
            steps += 1;
            if !next.is_finite() || next > 0.9 * current && steps > self.min_refine {
                if !(next.is_finite() && next <= current) {
                    sol.copy_from_slice(&self.backup);
                    // Recompute the residual of the restored solution for consistency.
                    let _ = ratio(self, sol);
                } else {
                    current = next;
                }
                break;
            }
            current = next;
        }
        if current > RESIDUAL_RATIO_SINGULAR {
            return Err(LinearSolverError::Singular);
        }
        Ok(current)
    }
}

/// IPOPT's inertia-correction state carried across iterations.
#[derive(Debug, Clone, Default)]
pub(crate) struct InertiaCorrection {
    /// δ_w of the last iteration that needed one (0 if none yet).
    delta_w_last: f64,
    /// Consecutive iterations that needed δ_c > 0.
    jac_degenerate_iters: usize,
    /// After 3 such iterations δ_c is used from the start (IPOPT's `jac_degenerate`).
    jac_degenerate: bool,
    /// Consecutive iterations whose trial with δ_w = 0 had the wrong inertia.
    hess_degenerate_iters: usize,
    /// After 3 such iterations the trials start from `κ_w⁻ δ_w_last` instead of δ_w = 0
    /// (IPOPT's `hess_degenerate`): on a KKT matrix that is singular without δ_w the
    /// unperturbed trial costs a factorization per iteration and always fails. IPOPT
    /// decides this only in its first iterations (until one succeeds unperturbed); here, as
    /// for `jac_degenerate`, 3 consecutive such iterations at any time decide it, for good.
    hess_degenerate: bool,
    /// The perturbations used in the last successful factorization.
    pub delta_w: f64,
    pub delta_c: f64,
}

/// Why the correction gave up.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CorrectionFailure {
    /// δ_w exceeded `max_hessian_perturbation`.
    TooLarge,
    /// The linear solver failed for another reason.
    Linear(LinearSolverError),
}

impl InertiaCorrection {
    /// The correction's state before the first iteration on `kkt`. When the matrix cannot be
    /// factorized without δ_c ([`Kkt::singular_without_delta_c`]), δ_c is used from the
    /// start: IPOPT finds that out with a failed factorization in each of its first three
    /// iterations and then sets `jac_degenerate`; the factorizations that succeed are the
    /// same.
    pub fn new(kkt: &Kkt) -> InertiaCorrection {
        InertiaCorrection {
            jac_degenerate: kkt.singular_without_delta_c(),
            ..InertiaCorrection::default()
        }
    }

    /// IPOPT's next trial δ_w after `current` (0: the first perturbed trial): from the
    /// last iteration's δ_w down by `perturb_dec_fact`, then up by `perturb_inc_fact`, or by
    /// `perturb_inc_fact_first` while there is no last δ_w or the trial has grown past
    /// 1e5 times it (`get_deltas_for_wrong_inertia`).
    fn next_delta_w(&self, current: f64, s: &Settings) -> f64 {
        if current == 0.0 {
            if self.delta_w_last == 0.0 {
                s.first_hessian_perturbation
            } else {
                (s.perturb_dec_fact * self.delta_w_last).max(s.min_hessian_perturbation)
            }
        } else if self.delta_w_last == 0.0 || 1e5 * self.delta_w_last < current {
            s.perturb_inc_fact_first * current
        } else {
            s.perturb_inc_fact * current
        }
    }

    /// Factorizes the KKT matrix with the smallest perturbation that gives inertia `(n, m, 0)`.
    /// With `at_least` > 0 the search starts above that δ_w (used when a solve with the
    /// previous factorization was too inaccurate).
    pub fn factorize(
        &mut self,
        kkt: &mut Kkt,
        hess: &[f64],
        jac: &[f64],
        diag: &[f64],
        mu: f64,
        at_least: f64,
        s: &Settings,
    ) -> Result<(), CorrectionFailure> {
        let (n, m) = (kkt.n, kkt.m);
        let delta_c_value =
            s.jacobian_regularization_value * mu.powf(s.jacobian_regularization_exponent);
        let mut delta_c = if self.jac_degenerate {
            delta_c_value
        } else {
            0.0
        };
        let mut delta_w = if at_least > 0.0 {
            self.next_delta_w(at_least, s)
        } else if self.hess_degenerate && self.delta_w_last > 0.0 {
            self.next_delta_w(0.0, s)
        } else {
            0.0
        };
        let tried_unperturbed = delta_w == 0.0;
        let mut used_delta_c = delta_c > 0.0;
        loop {
            if delta_w > s.max_hessian_perturbation {
                return Err(CorrectionFailure::TooLarge);
            }
            match kkt.factorize(hess, jac, diag, delta_w, delta_c) {
                Ok(Inertia {
                    positive,
                    negative,
                    zero,
                }) if positive == n && negative == m && zero == 0 => {
                    break;
                }
                Ok(Inertia { negative, .. }) if negative < m && delta_c == 0.0 => {
                    // Too few negative eigenvalues: the Jacobian looks rank deficient.
                    delta_c = delta_c_value;
                    used_delta_c = true;
                }
                Ok(_) => delta_w = self.next_delta_w(delta_w, s),
                Err(LinearSolverError::Singular) => {
                    if delta_c == 0.0 {
                        delta_c = delta_c_value;
                        used_delta_c = true;
                    } else {
                        delta_w = self.next_delta_w(delta_w, s);
                    }
                }
                Err(e) => return Err(CorrectionFailure::Linear(e)),
            }
        }
        if tried_unperturbed {
            if delta_w > 0.0 {
                self.hess_degenerate_iters += 1;
                if self.hess_degenerate_iters >= 3 {
                    self.hess_degenerate = true;
                }
            } else {
                self.hess_degenerate_iters = 0;
            }
        }
        self.record(delta_w, delta_c, used_delta_c);
        Ok(())
    }

    /// Remembers the accepted perturbations (δ_w for the next iteration's first trial, and
    /// IPOPT's `jac_degenerate` count of iterations that needed δ_c).
    fn record(&mut self, delta_w: f64, delta_c: f64, used_delta_c: bool) {
        if delta_w > 0.0 {
            self.delta_w_last = delta_w;
        }
        if used_delta_c {
            self.jac_degenerate_iters += 1;
            if self.jac_degenerate_iters >= 3 {
                self.jac_degenerate = true;
            }
        } else {
            self.jac_degenerate_iters = 0;
        }
        self.delta_w = delta_w;
        self.delta_c = delta_c;
    }

    /// The inertia-free counterpart of [`InertiaCorrection::factorize`] (Chiang & Zavala
    /// 2016; `Settings::inertia_free`): factorizes with the smallest perturbation whose step
    /// passes the curvature test, and leaves that step in `sol`.
    ///
    /// `rhs = (−∇φ − Jᵀy, −c)` is the Newton right-hand side, so `g = −rhs[..n]` is the
    /// gradient of the barrier Lagrangian. Each trial solves for the full step `d` and for
    /// the normal step `n` (right-hand side `(0, −c)`); the tangential part is `t = d_x − n_x`
    /// and the step is accepted when
    /// `tᵀ(W + Σ + δ_w I)t + max(tᵀ(W + Σ + δ_w I)n − gᵀn, 0) ≥ κ tᵀt`.
    /// With δ_c = 0 the tangential part lies in the null space of `J`, where
    /// `tᵀ(W + Σ + δ_w I)t = −gᵀt`: the test asks for a descent direction of the barrier
    /// function's quadratic model along the constraints. A factorization that reports
    /// singularity gets δ_c first and then δ_w, as in IPOPT; a solve that stays inaccurate
    /// raises δ_w. The inertia itself is never consulted.
    #[allow(clippy::too_many_arguments)]
    pub fn factorize_curvature_tested(
        &mut self,
        kkt: &mut Kkt,
        hess_structure: &[(usize, usize)],
        hess: &[f64],
        jac: &[f64],
        diag: &[f64],
        mu: f64,
        rhs: &[f64],
        sol: &mut [f64],
        s: &Settings,
    ) -> Result<(), CorrectionFailure> {
        let n = kkt.n;
        let delta_c_value =
            s.jacobian_regularization_value * mu.powf(s.jacobian_regularization_exponent);
        let mut delta_c = if self.jac_degenerate {
            delta_c_value
        } else {
            0.0
        };
        let mut delta_w = 0.0;
        let mut used_delta_c = delta_c > 0.0;
        let mut rhs_normal = rhs.to_vec();
        rhs_normal[..n].iter_mut().for_each(|v| *v = 0.0);
        let mut normal = vec![0.0; rhs.len()];
        let mut tangential = vec![0.0; n];
        let mut product = vec![0.0; n];
        loop {
            if delta_w > s.max_hessian_perturbation {
                return Err(CorrectionFailure::TooLarge);
            }
            let singular = match kkt.factorize(hess, jac, diag, delta_w, delta_c) {
                Ok(inertia) => inertia.zero > 0,
                Err(LinearSolverError::Singular) => true,
                Err(e) => return Err(CorrectionFailure::Linear(e)),
            };
            if singular {
                if delta_c == 0.0 {
                    delta_c = delta_c_value;
                    used_delta_c = true;
                } else {
                    delta_w = self.next_delta_w(delta_w, s);
                }
                continue;
            }
            let solved = match (kkt.solve(rhs, sol), kkt.solve(&rhs_normal, &mut normal)) {
                (Ok(_), Ok(_)) => true,
                (Err(LinearSolverError::Singular), _) | (_, Err(LinearSolverError::Singular)) => {
                    false
                }
                (Err(e), _) | (_, Err(e)) => return Err(CorrectionFailure::Linear(e)),
            };
            if solved {
                for i in 0..n {
                    tangential[i] = sol[i] - normal[i];
                }
                let curvature = curvature_margin(
                    hess_structure,
                    hess,
                    diag,
                    delta_w,
                    &tangential,
                    &normal[..n],
                    &rhs[..n],
                    s.inertia_free_tol,
                    &mut product,
                );
                if curvature >= 0.0 {
                    break;
                }
            }
            delta_w = self.next_delta_w(delta_w, s);
        }
        self.record(delta_w, delta_c, used_delta_c);
        Ok(())
    }
}

/// The margin of the inertia-free curvature test (accepted when `>= 0`):
/// `tᵀH t + max(tᵀH n − gᵀn, 0) − κ tᵀt` with `H = W + Σ + δ_w I`, `W` given by its lower
/// triangle (`hess_structure`, `hess`; an empty `hess` is a zero Hessian), `Σ = diag`, and
/// `g = −minus_g`. `product` is workspace of length `t.len()` (it ends holding `H t`).
/// A non-finite margin (a NaN step) is reported as `-∞`.
#[allow(clippy::too_many_arguments)]
fn curvature_margin(
    hess_structure: &[(usize, usize)],
    hess: &[f64],
    diag: &[f64],
    delta_w: f64,
    t: &[f64],
    normal: &[f64],
    minus_g: &[f64],
    kappa: f64,
    product: &mut [f64],
) -> f64 {
    for i in 0..t.len() {
        product[i] = (diag[i] + delta_w) * t[i];
    }
    for (&(i, j), &h) in hess_structure.iter().zip(hess) {
        product[i] += h * t[j];
        if i != j {
            product[j] += h * t[i];
        }
    }
    let dot = |a: &[f64], b: &[f64]| -> f64 { a.iter().zip(b).map(|(x, y)| x * y).sum() };
    let tht = dot(product, t);
    let thn = dot(product, normal);
    let gn = -dot(minus_g, normal);
    let margin = tht + (thn - gn).max(0.0) - kappa * dot(t, t);
    if margin.is_finite() {
        margin
    } else {
        f64::NEG_INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2-variable, 1-constraint KKT matrix: W = diag(1, -1) is indefinite but positive
    /// on the null space of J = [0, 1]; the inertia is right without correction.
    /// The assembly in two halves of the positions gives the bits of one scatter of the
    /// Hessian's, the Jacobian's and the diagonal's terms in that order, with duplicate
    /// entries of either structure and with a zero (empty) Hessian.
    #[test]
    fn the_assembly_in_halves_has_the_bits_of_one_scatter() {
        let (n, m) = (25, 15);
        let mut seed = 7u64;
        let mut next = move |k: usize| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as usize % k
        };
        let hess_structure: Vec<(usize, usize)> = (0..120).map(|_| (next(n), next(n))).collect();
        let jac_structure: Vec<(usize, usize)> = (0..80).map(|_| (next(m), next(n))).collect();
        let s = Settings::default();
        let mut kkt = Kkt::new(n, m, &hess_structure, &jac_structure, &s).unwrap();
        let value = |k: usize| (k as f64 * 0.37).sin() * 10f64.powi(k as i32 % 9 - 4);
        let hess: Vec<f64> = (0..hess_structure.len()).map(value).collect();
        let jac: Vec<f64> = (0..jac_structure.len()).map(|k| value(k + 500)).collect();
        let diag: Vec<f64> = (0..n).map(|i| value(i + 900).abs()).collect();
        let (delta_w, delta_c) = (1e-4, 1e-9);
        let (_, pos) = {
            let mut entries = hess_structure.clone();
            entries.extend(jac_structure.iter().map(|&(r, c)| (n + r, c)));
            entries.extend((0..n + m).map(|i| (i, i)));
            SymmetricPattern::from_entries(n + m, &entries)
        };
        let (nh, nj) = (hess_structure.len(), jac_structure.len());
        for hess in [&hess[..], &[]] {
            let mut want = vec![0.0; kkt.values.len()];
            for (&p, h) in pos[..nh].iter().zip(hess) {
                want[p] += h;
            }
            for (&p, j) in pos[nh..nh + nj].iter().zip(&jac) {
                want[p] += j;
            }
            for i in 0..n {
                want[pos[nh + nj + i]] += diag[i] + delta_w;
            }
            for r in 0..m {
                want[pos[nh + nj + n + r]] -= delta_c;
            }
            kkt.assemble(hess, &jac, &diag, delta_w, delta_c);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&kkt.values), bits(&want));
            let max = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            assert_eq!(kkt.values_max, max);
        }
        assert!(kkt.assembly[0].range.end > 0 && kkt.assembly[1].range.start < kkt.values.len());
    }

    #[test]
    fn inertia_correct_without_perturbation() {
        let s = Settings::default();
        let mut kkt = Kkt::new(2, 1, &[(0, 0), (1, 1)], &[(0, 1)], &s).unwrap();
        let mut ic = InertiaCorrection::default();
        ic.factorize(&mut kkt, &[1.0, -1.0], &[1.0], &[0.0, 0.0], 0.1, 0.0, &s)
            .unwrap();
        assert_eq!(ic.delta_w, 0.0);
        // J = [1, 0] leaves the negative curvature in the null space: δ_w must exceed 1.
        let mut kkt = Kkt::new(2, 1, &[(0, 0), (1, 1)], &[(0, 0)], &s).unwrap();
        let mut ic = InertiaCorrection::default();
        ic.factorize(&mut kkt, &[1.0, -1.0], &[1.0], &[0.0, 0.0], 0.1, 0.0, &s)
            .unwrap();
        assert!(ic.delta_w > 1.0, "delta_w = {}", ic.delta_w);
        let rhs = [1.0, 2.0, 3.0];
        let mut sol = [0.0; 3];
        kkt.solve(&rhs, &mut sol).unwrap();
        // Check K sol = rhs with K = [[1+dw, 0, 1], [0, -1+dw, 0], [1, 0, -dc]].
        let (dw, dc) = (ic.delta_w, ic.delta_c);
        assert!(((1.0 + dw) * sol[0] + sol[2] - 1.0).abs() < 1e-10);
        assert!(((-1.0 + dw) * sol[1] - 2.0).abs() < 1e-10);
        assert!((sol[0] - dc * sol[2] - 3.0).abs() < 1e-10);
    }

    /// A constraint row without Jacobian entries (J = [[1, 0], [0, 0]]) makes the matrix
    /// singular without δ_c: the correction built for it factorizes with δ_c from the first
    /// trial on and gets the same matrix the default correction reaches after its failure.
    #[test]
    fn an_empty_constraint_row_starts_with_delta_c() {
        let s = Settings::default();
        let (hess, jac, diag) = ([1.0, 1.0], [1.0], [0.0, 0.0]);
        let mut kkt = Kkt::new(2, 2, &[(0, 0), (1, 1)], &[(0, 0)], &s).unwrap();
        assert!(kkt.singular_without_delta_c());
        let mut ic = InertiaCorrection::new(&kkt);
        ic.factorize(&mut kkt, &hess, &jac, &diag, 0.1, 0.0, &s)
            .unwrap();
        assert_eq!(kkt.factorizations(), 1);
        assert!(ic.delta_c > 0.0 && ic.delta_w == 0.0);
        let mut plain = Kkt::new(2, 2, &[(0, 0), (1, 1)], &[(0, 0)], &s).unwrap();
        let mut ic_plain = InertiaCorrection::default();
        ic_plain
            .factorize(&mut plain, &hess, &jac, &diag, 0.1, 0.0, &s)
            .unwrap();
        assert_eq!(plain.factorizations(), 2);
        assert_eq!(
            (ic_plain.delta_w, ic_plain.delta_c),
            (ic.delta_w, ic.delta_c)
        );
        // A full Jacobian keeps the unperturbed first trial.
        let full = Kkt::new(2, 2, &[(0, 0), (1, 1)], &[(0, 0), (1, 1)], &s).unwrap();
        assert!(!full.singular_without_delta_c());
        assert!(!InertiaCorrection::new(&full).jac_degenerate);
    }

    /// A solve that refinement cannot make accurate enough refactorizes with a larger pivot
    /// threshold and solves again. `[[ε, b], [b, −δ_c]]` with ε = 1.2e-7 |b|: the default
    /// threshold 1e-8 takes ε as a 1×1 pivot; no refinement and an unreachable
    /// `residual_ratio_max` make every solve ask for more quality, until the threshold is
    /// at its maximum (three raises), after which solves are returned as they are.
    #[test]
    fn inaccurate_solves_raise_the_pivot_threshold() {
        let s = Settings {
            min_refinement_steps: 0,
            max_refinement_steps: 0,
            residual_ratio_max: 1e-300,
            ..Settings::default()
        };
        let mut kkt = Kkt::new(1, 1, &[(0, 0)], &[(0, 0)], &s).unwrap();
        let (eps, b, dc) = (1.234_567e-7, 0.987_654_321, 1.111_111);
        let inertia = kkt.factorize(&[eps], &[b], &[0.0], 0.0, dc).unwrap();
        assert_eq!((inertia.positive, inertia.negative), (1, 1));
        let rhs = [1.0, 2.0];
        let mut sol = [0.0; 2];
        for expected in [1, 2, 3, 3] {
            let ratio = kkt.solve(&rhs, &mut sol).unwrap();
            assert_eq!(kkt.quality_increases, expected);
            assert!(ratio < 1e-15, "ratio {ratio:e} after {expected} raises");
            assert!((eps * sol[0] + b * sol[1] - 1.0).abs() < 1e-12);
            assert!((b * sol[0] - dc * sol[1] - 2.0).abs() < 1e-12);
        }
    }

    /// The same matrices through the inertia-free driver. With `J = [0, 1]` the negative
    /// curvature of `W = diag(1, −1)` is in the range of `Jᵀ`, the tangential step sees only
    /// the positive curvature and δ_w = 0 passes. With `J = [1, 0]` it lies in the null space;
    /// for `g = (0, 1)` the unperturbed tangential step `t₂ = 1/(1 − δ_w)` goes uphill
    /// (`gᵀt > 0`), so the test must push δ_w above 1, where the step turns downhill.
    #[test]
    fn curvature_test_raises_delta_w_only_for_null_space_negative_curvature() {
        let s = Settings {
            inertia_free: true,
            ..Settings::default()
        };
        let hs = [(0, 0), (1, 1)];
        let rhs = [0.0, -1.0, -0.5];
        let mut sol = [0.0; 3];
        let mut kkt = Kkt::new(2, 1, &hs, &[(0, 1)], &s).unwrap();
        let mut ic = InertiaCorrection::default();
        ic.factorize_curvature_tested(
            &mut kkt,
            &hs,
            &[1.0, -1.0],
            &[1.0],
            &[0.0, 0.0],
            0.1,
            &rhs,
            &mut sol,
            &s,
        )
        .unwrap();
        assert_eq!(ic.delta_w, 0.0);
        assert!((sol[1] - (-0.5)).abs() < 1e-12, "sol = {sol:?}");

        let mut kkt = Kkt::new(2, 1, &hs, &[(0, 0)], &s).unwrap();
        let mut ic = InertiaCorrection::default();
        ic.factorize_curvature_tested(
            &mut kkt,
            &hs,
            &[1.0, -1.0],
            &[1.0],
            &[0.0, 0.0],
            0.1,
            &rhs,
            &mut sol,
            &s,
        )
        .unwrap();
        assert!(ic.delta_w > 1.0, "delta_w = {}", ic.delta_w);
        // The returned step is the one of the accepted matrix, and it descends: g·dx < 0.
        let dw = ic.delta_w;
        assert!(
            (sol[1] - (-1.0 / (dw - 1.0))).abs() < 1e-10,
            "sol = {sol:?}"
        );
        assert!(sol[1] < 0.0);
        // The normal step carries the constraint: J dx = −c (up to the δ_c that the
        // singular trial at δ_w = 1 switched on).
        assert!((sol[0] - (-0.5)).abs() < 1e-6, "sol = {sol:?}");
    }

    /// IPOPT's trial sequence for δ_w: with no last δ_w, `1e-4` then ×100; with one, from a
    /// third of it up by ×8 until the trial passes 1e5 times it, then by ×100.
    #[test]
    fn delta_w_trials_follow_ipopt() {
        let s = Settings::default();
        let trials = |last: f64, count: usize| -> Vec<f64> {
            let ic = InertiaCorrection {
                delta_w_last: last,
                ..Default::default()
            };
            let mut out = vec![ic.next_delta_w(0.0, &s)];
            while out.len() < count {
                out.push(ic.next_delta_w(*out.last().unwrap(), &s));
            }
            out
        };
        assert_eq!(trials(0.0, 3), [1e-4, 1e-2, 1.0]);
        let from_last = trials(1e-10, 9);
        let mut want = 1e-10 / 3.0;
        for (k, &t) in from_last.iter().enumerate() {
            assert!(
                (t - want).abs() <= 1e-12 * want,
                "trial {k}: {t:e} against {want:e}"
            );
            want *= if want > 1e5 * 1e-10 { 100.0 } else { 8.0 };
        }
        // The ninth trial is ×100 from the eighth (7e-5 > 1e5 · 1e-10), not ×8.
        assert!(from_last[8] > 5e-3, "{from_last:?}");
    }

    /// The margin of the test itself on a hand-computed case:
    /// `H = [[2, 1], [1, 3]] + diag(0.5, 0) + 0.25 I`, `t = (1, −1)`, `n = (0, 2)`,
    /// `g = (1, −1)`: `tᵀHt = 2.75 − 2 + 3.25 = 4`, `tᵀHn = 2 (1 − 3.25) = −4.5`,
    /// `gᵀn = −2`, so the margin is `4 + max(−4.5 + 2, 0) − κ·2`.
    #[test]
    fn curvature_margin_by_hand() {
        let mut work = [0.0; 2];
        let m = curvature_margin(
            &[(0, 0), (1, 0), (1, 1)],
            &[2.0, 1.0, 3.0],
            &[0.5, 0.0],
            0.25,
            &[1.0, -1.0],
            &[0.0, 2.0],
            &[-1.0, 1.0],
            0.5,
            &mut work,
        );
        assert!((m - 3.0).abs() < 1e-14, "margin = {m}");
        // A normal step that goes uphill in g (gᵀn < tᵀHn) adds the difference.
        let m = curvature_margin(
            &[(0, 0), (1, 0), (1, 1)],
            &[2.0, 1.0, 3.0],
            &[0.5, 0.0],
            0.25,
            &[1.0, -1.0],
            &[0.0, -2.0],
            &[-1.0, 1.0],
            0.0,
            &mut work,
        );
        // tᵀHn = 4.5, gᵀn = 2: margin = 4 + 2.5.
        assert!((m - 6.5).abs() < 1e-14, "margin = {m}");
    }

    /// `W = diag(1, 0)`, `J = [1, 0]`: the second variable has neither curvature nor
    /// Jacobian coupling, so the matrix is singular for every δ_c when δ_w = 0. The first
    /// three iterations try δ_w = 0 (and then δ_c) before the perturbed trial; from the fourth
    /// on the trials start at `κ_w⁻ δ_w_last`, which succeeds at once: one factorization per
    /// iteration instead of three, with δ_w decaying by `κ_w⁻` as before.
    #[test]
    fn unperturbed_trial_is_skipped_after_three_hessian_degenerate_iterations() {
        let s = Settings::default();
        let mut kkt = Kkt::new(2, 1, &[(0, 0), (1, 1)], &[(0, 0)], &s).unwrap();
        let mut ic = InertiaCorrection::default();
        let mut trials = Vec::new();
        let mut delta_w = Vec::new();
        for _ in 0..6 {
            let before = kkt.factorizations;
            ic.factorize(&mut kkt, &[1.0, 0.0], &[1.0], &[0.0, 0.0], 0.1, 0.0, &s)
                .unwrap();
            trials.push(kkt.factorizations - before);
            delta_w.push(ic.delta_w);
        }
        assert_eq!(trials, [3, 3, 3, 1, 1, 1]);
        assert_eq!(delta_w[0], s.first_hessian_perturbation);
        for k in 1..6 {
            let expected = s.perturb_dec_fact * delta_w[k - 1];
            assert!(
                (delta_w[k] - expected).abs() <= 1e-15 * expected,
                "{delta_w:?}"
            );
        }
    }

    /// An iteration whose unperturbed matrix has the right inertia resets the count: with a
    /// regular matrix (`W = I`) every third iteration, every singular iteration keeps trying
    /// δ_w = 0 first (two or more factorizations), as IPOPT does for a Hessian that is not
    /// degenerate.
    #[test]
    fn a_regular_iteration_resets_the_hessian_degeneracy_count() {
        let s = Settings::default();
        let mut kkt = Kkt::new(2, 1, &[(0, 0), (1, 1)], &[(0, 0)], &s).unwrap();
        let mut ic = InertiaCorrection::default();
        for iteration in 0..9 {
            let regular = iteration % 3 == 2;
            let hess = if regular { [1.0, 1.0] } else { [1.0, 0.0] };
            let before = kkt.factorizations;
            ic.factorize(&mut kkt, &hess, &[1.0], &[0.0, 0.0], 0.1, 0.0, &s)
                .unwrap();
            let trials = kkt.factorizations - before;
            if regular {
                assert_eq!((trials, ic.delta_w), (1, 0.0), "iteration {iteration}");
            } else {
                assert!(trials >= 2, "iteration {iteration}: {trials} trials");
                assert!(ic.delta_w > 0.0);
            }
        }
    }
}
