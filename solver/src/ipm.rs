//! The primal-dual interior-point iteration (Wächter & Biegler 2006): barrier subproblems
//! solved by Newton steps on the perturbed KKT conditions, a filter line search with
//! second-order corrections, IPOPT's monotone μ update and termination tests, and the
//! feasibility restoration phase (the same iteration applied to [`RestorationNlp`]).

use std::time::Instant;

use crate::filter::Filter;
use crate::kkt::{InertiaCorrection, Kkt};
use crate::lbfgs::LimitedMemory;
use crate::log::{print_header, print_line};
use crate::nlp::{InternalNlp, ScaledProblem};
use crate::restoration::RestorationNlp;
use crate::{
    HessianApproximation, IterationLog, MuStrategy, Problem, Settings, Solution, Statistics,
    Status, WarmStart,
};

/// A primal-dual point of an internal NLP.
#[derive(Debug, Clone)]
pub(crate) struct Iterate {
    pub w: Vec<f64>,
    pub y: Vec<f64>,
    pub zl: Vec<f64>,
    pub zu: Vec<f64>,
}

/// How to convert internal quantities into the user's terms for the unscaled tests and the log.
struct Unscaling {
    /// `f_user = f / obj`.
    obj: f64,
    /// Per internal row: `c_user = C / row`.
    row: Vec<f64>,
}

/// Shared state of one solve (counters, timers, log).
struct Context<'s> {
    settings: &'s Settings,
    start: Instant,
    iter: usize,
    history: Vec<IterationLog>,
    printed_lines: usize,
    factor_time: std::time::Duration,
    solve_time: std::time::Duration,
    factorizations: usize,
    /// Hessians evaluated beside a first trial point and used in the next iteration.
    hessians_ahead: usize,
    filter_resets: usize,
}

impl Context<'_> {
    /// Adds the KKT times and factorizations of `kkt` since `recorded` to the totals and
    /// moves `recorded` up to them.
    fn charge_kkt(&mut self, kkt: &Kkt, recorded: &mut KktCharged) {
        self.factor_time += kkt.factor_time - recorded.factor_time;
        self.solve_time += kkt.solve_time - recorded.solve_time;
        self.factorizations += kkt.factorizations() - recorded.factorizations;
        *recorded = KktCharged {
            factor_time: kkt.factor_time,
            solve_time: kkt.solve_time,
            factorizations: kkt.factorizations(),
        };
    }
}

/// A [`Kkt`]'s totals already added to the [`Context`]'s.
#[derive(Default)]
struct KktCharged {
    factor_time: std::time::Duration,
    solve_time: std::time::Duration,
    factorizations: usize,
}

enum Mode<'a> {
    Main,
    /// Return as soon as `exit(w)` accepts the restoration iterate.
    Restoration {
        exit: &'a dyn Fn(&[f64]) -> bool,
    },
}

enum Outcome {
    Converged(Status),
    RestorationExit,
    Fail(Status, String),
}

struct RunResult {
    outcome: Outcome,
    iterate: Iterate,
    mu: f64,
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

fn norm1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

/// Largest α in (0, 1] with `v + α dv` keeping a fraction `1 − τ` of the distance to the bounds.
fn primal_step_max(w: &[f64], dw: &[f64], lo: &[f64], hi: &[f64], tau: f64) -> f64 {
    let mut alpha = 1.0f64;
    for i in 0..w.len() {
        if dw[i] < 0.0 && lo[i].is_finite() {
            alpha = alpha.min(-tau * (w[i] - lo[i]) / dw[i]);
        }
        if dw[i] > 0.0 && hi[i].is_finite() {
            alpha = alpha.min(tau * (hi[i] - w[i]) / dw[i]);
        }
    }
    alpha
}

/// Largest α in (0, 1] with `z + α dz >= (1 − τ) z`.
fn dual_step_max(z: &[f64], dz: &[f64], tau: f64) -> f64 {
    let mut alpha = 1.0f64;
    for i in 0..z.len() {
        if dz[i] < 0.0 && z[i] > 0.0 {
            alpha = alpha.min(-tau * z[i] / dz[i]);
        }
    }
    alpha
}

/// Pushes `v` strictly inside `[lo, hi]` (IPOPT's κ₁/κ₂ rule).
fn push_inside(v: f64, lo: f64, hi: f64, k1: f64, k2: f64) -> f64 {
    match (lo.is_finite(), hi.is_finite()) {
        (true, true) => {
            let pl = (k1 * lo.abs().max(1.0)).min(k2 * (hi - lo));
            let pu = (k1 * hi.abs().max(1.0)).min(k2 * (hi - lo));
            if lo + pl > hi - pu {
                0.5 * (lo + hi)
            } else {
                v.max(lo + pl).min(hi - pu)
            }
        }
        (true, false) => v.max(lo + k1 * lo.abs().max(1.0)),
        (false, true) => v.min(hi - k1 * hi.abs().max(1.0)),
        (false, false) => v,
    }
}

/// Function values and first derivatives at a point.
#[derive(Clone)]
struct Evals {
    f: f64,
    grad: Vec<f64>,
    c: Vec<f64>,
    jac: Vec<f64>,
}

fn evaluate(nlp: &dyn InternalNlp, w: &[f64]) -> Result<Evals, String> {
    with_constraints(nlp, w, evaluate_except_constraints(nlp, w))
}

/// `ev` with the constraints at `w` evaluated into it.
fn with_constraints(
    nlp: &dyn InternalNlp,
    w: &[f64],
    ev: Result<Evals, String>,
) -> Result<Evals, String> {
    let mut ev = ev?;
    nlp.constraints(w, &mut ev.c).map_err(|e| e.to_string())?;
    Ok(ev)
}

/// [`evaluate`] without the constraints (`c` left zero), for when they are evaluated beside.
fn evaluate_except_constraints(nlp: &dyn InternalNlp, w: &[f64]) -> Result<Evals, String> {
    let mut grad = vec![0.0; nlp.n()];
    let c = vec![0.0; nlp.m()];
    let mut jac = vec![0.0; nlp.jacobian_structure().len()];
    let f = nlp.objective(w).map_err(|e| e.to_string())?;
    nlp.gradient(w, &mut grad).map_err(|e| e.to_string())?;
    nlp.jacobian_values(w, &mut jac)
        .map_err(|e| e.to_string())?;
    Ok(Evals { f, grad, c, jac })
}

/// The verdict of the line search's tests on a trial point.
#[derive(Clone, Copy)]
enum Judgement {
    /// Accepted; `augment` when the filter takes the current point (not an Armijo step).
    Accept { augment: bool },
    /// Progress enough against the current point, but the filter blocks the trial point.
    Filter,
    /// Not progress enough against the current point.
    NoProgress,
    /// Above the infeasibility ceiling, not finite, or the barrier function up too far.
    Ceiling,
}

impl Judgement {
    fn accepted(self) -> Option<bool> {
        match self {
            Judgement::Accept { augment } => Some(augment),
            _ => None,
        }
    }
}

/// IPOPT's filter reset heuristic, for one phase: consecutive iterations whose line search
/// last rejected a trial point for the filter alone, the resets so far, and why the last
/// trial point was rejected.
#[derive(Default)]
struct FilterReset {
    filter_rejections: usize,
    resets: usize,
    last_rejection_filter: bool,
}

impl FilterReset {
    /// Takes in the line search's `judgement` of a trial point, and clears `filter` when
    /// an acceptance completes the trigger's count of iterations; `true` if it did.
    fn observe(&mut self, judgement: Judgement, filter: &mut Filter, s: &Settings) -> bool {
        let mut cleared = false;
        match judgement {
            Judgement::Accept { .. } => {
                if self.resets < s.max_filter_resets {
                    if self.last_rejection_filter {
                        self.filter_rejections += 1;
                        if self.filter_rejections >= s.filter_reset_trigger {
                            filter.clear();
                            self.resets += 1;
                            self.filter_rejections = 0;
                            cleared = true;
                        }
                    } else {
                        self.filter_rejections = 0;
                    }
                }
                self.last_rejection_filter = false;
            }
            Judgement::Filter => self.last_rejection_filter = true,
            Judgement::NoProgress => self.last_rejection_filter = false,
            Judgement::Ceiling => {}
        }
        cleared
    }
}

/// Whether `a` and `b` hold the same numbers bit for bit.
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// `out = Jᵀ y`.
fn jac_t_times(structure: &[(usize, usize)], values: &[f64], y: &[f64], out: &mut [f64]) {
    out.iter_mut().for_each(|v| *v = 0.0);
    for (k, &(r, c)) in structure.iter().enumerate() {
        out[c] += values[k] * y[r];
    }
}

/// The barrier function pieces of one internal NLP.
struct Barrier<'a> {
    lo: &'a [f64],
    hi: &'a [f64],
    kappa_d: f64,
}

impl Barrier<'_> {
    /// φ_μ(w) = f − μ Σ ln(slacks) + κ_d μ Σ (slacks of one-sided variables); `None` if a slack
    /// is not positive.
    fn phi(&self, f: f64, w: &[f64], mu: f64) -> Option<f64> {
        let mut phi = f;
        for i in 0..w.len() {
            let (l, u) = (self.lo[i].is_finite(), self.hi[i].is_finite());
            if l {
                let s = w[i] - self.lo[i];
                if s <= 0.0 {
                    return None;
                }
                phi -= mu * s.ln();
                if !u {
                    phi += self.kappa_d * mu * s;
                }
            }
            if u {
                let s = self.hi[i] - w[i];
                if s <= 0.0 {
                    return None;
                }
                phi -= mu * s.ln();
                if !l {
                    phi += self.kappa_d * mu * s;
                }
            }
        }
        Some(phi)
    }

    fn grad_phi(&self, grad: &[f64], w: &[f64], mu: f64, out: &mut [f64]) {
        for i in 0..w.len() {
            let (l, u) = (self.lo[i].is_finite(), self.hi[i].is_finite());
            let mut g = grad[i];
            if l {
                g -= mu / (w[i] - self.lo[i]);
                if !u {
                    g += self.kappa_d * mu;
                }
            }
            if u {
                g += mu / (self.hi[i] - w[i]);
                if !l {
                    g -= self.kappa_d * mu;
                }
            }
            out[i] = g;
        }
    }
}

/// Least-squares constraint multipliers: `min ‖∇f − z_L + z_U + Jᵀ y‖²` via the system
/// `[[I, Jᵀ], [J, 0]]`. Zero when too large (IPOPT `constr_mult_init_max`).
fn least_squares_multipliers(
    kkt: &mut Kkt,
    ev: &Evals,
    zl: &[f64],
    zu: &[f64],
    limit: f64,
) -> Vec<f64> {
    let n = ev.grad.len();
    let m = ev.c.len();
    if m == 0 {
        return Vec::new();
    }
    let ones = vec![1.0; n];
    let mut rhs = vec![0.0; n + m];
    for i in 0..n {
        rhs[i] = -(ev.grad[i] - zl[i] + zu[i]);
    }
    let mut sol = vec![0.0; n + m];
    // δ_c = 0 first, unless the matrix is singular without it whatever the values.
    let first = usize::from(kkt.singular_without_delta_c());
    for delta_c in [0.0, 1e-8].into_iter().skip(first) {
        if kkt.factorize(&[], &ev.jac, &ones, 0.0, delta_c).is_ok()
            && kkt.solve(&rhs, &mut sol).is_ok()
        {
            let y = sol[n..].to_vec();
            if max_abs(&y) <= limit && y.iter().all(|v| v.is_finite()) {
                return y;
            }
            break;
        }
    }
    vec![0.0; m]
}

struct OptimalityErrors {
    inf_du: f64,
    /// Scaled optimality error E_μ.
    error: f64,
    /// The same at the second μ asked for (E_μ₂, from the same pass).
    error_at: f64,
    unscaled_du: f64,
    unscaled_pr: f64,
    unscaled_compl: f64,
}

/// The optimality errors at `mu`, and (`error_at`) the scaled error at `mu2` too.
#[allow(clippy::too_many_arguments)]
fn optimality_errors(
    it: &Iterate,
    ev: &Evals,
    grad_lag: &[f64],
    lo: &[f64],
    hi: &[f64],
    [mu, mu2]: [f64; 2],
    s_max: f64,
    un: &Unscaling,
) -> OptimalityErrors {
    let inf_du = max_abs(grad_lag);
    let inf_pr = max_abs(&ev.c);
    let mut compl = 0.0f64;
    let mut compl2 = 0.0f64;
    let mut compl_raw = 0.0f64;
    let mut nz = 0usize;
    let mut z1 = 0.0;
    for i in 0..it.w.len() {
        if lo[i].is_finite() {
            let p = (it.w[i] - lo[i]) * it.zl[i];
            compl = compl.max((p - mu).abs());
            compl2 = compl2.max((p - mu2).abs());
            compl_raw = compl_raw.max(p.abs());
            nz += 1;
            z1 += it.zl[i].abs();
        }
        if hi[i].is_finite() {
            let p = (hi[i] - it.w[i]) * it.zu[i];
            compl = compl.max((p - mu).abs());
            compl2 = compl2.max((p - mu2).abs());
            compl_raw = compl_raw.max(p.abs());
            nz += 1;
            z1 += it.zu[i].abs();
        }
    }
    let y1 = norm1(&it.y);
    let count = it.y.len() + nz;
    let s_d = if count > 0 {
        s_max.max((y1 + z1) / count as f64) / s_max
    } else {
        1.0
    };
    let s_c = if nz > 0 {
        s_max.max(z1 / nz as f64) / s_max
    } else {
        1.0
    };
    let error = (inf_du / s_d).max(inf_pr).max(compl / s_c);
    let error_at = (inf_du / s_d).max(inf_pr).max(compl2 / s_c);
    let unscaled_pr =
        ev.c.iter()
            .zip(&un.row)
            .fold(0.0f64, |a, (c, d)| a.max((c / d).abs()));
    OptimalityErrors {
        inf_du,
        error,
        error_at,
        unscaled_du: inf_du / un.obj,
        unscaled_pr,
        unscaled_compl: compl_raw / un.obj,
    }
}

/// Average complementarity `Σ (w − w_L) z_L + (w_U − w) z_U` over the bounded sides.
fn average_complementarity(it: &Iterate, lo: &[f64], hi: &[f64]) -> f64 {
    let (mut sum, mut count) = (0.0, 0usize);
    for i in 0..it.w.len() {
        if lo[i].is_finite() {
            sum += (it.w[i] - lo[i]) * it.zl[i];
            count += 1;
        }
        if hi[i].is_finite() {
            sum += (hi[i] - it.w[i]) * it.zu[i];
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}

/// The bound multipliers' Newton steps for the primal step `dw` at `mu`:
/// `dz_L = μ/s_L − z_L − (z_L/s_L) dw`, `dz_U = μ/s_U − z_U + (z_U/s_U) dw` (0 where
/// unbounded).
fn bound_multiplier_steps(
    it: &Iterate,
    dw: &[f64],
    lo: &[f64],
    hi: &[f64],
    mu: f64,
    dzl: &mut [f64],
    dzu: &mut [f64],
) {
    for i in 0..it.w.len() {
        dzl[i] = 0.0;
        dzu[i] = 0.0;
        if lo[i].is_finite() {
            let sl = it.w[i] - lo[i];
            dzl[i] = mu / sl - it.zl[i] - it.zl[i] / sl * dw[i];
        }
        if hi[i].is_finite() {
            let su = hi[i] - it.w[i];
            dzu[i] = mu / su - it.zu[i] + it.zu[i] / su * dw[i];
        }
    }
}

/// IPOPT's primal-dual system error of the barrier problem at `mu` (the soft restoration
/// phase's measure): the 1-norms of the Lagrangian gradient, of the constraints and of
/// `s z − μ` over the bounded sides, each divided by its length, summed.
fn primal_dual_error(
    grad_lag: &[f64],
    c: &[f64],
    (w, zl, zu): (&[f64], &[f64], &[f64]),
    lo: &[f64],
    hi: &[f64],
    mu: f64,
) -> f64 {
    let per = |sum: f64, len: usize| if len > 0 { sum / len as f64 } else { 0.0 };
    let (mut compl, mut sides) = (0.0, 0usize);
    for i in 0..w.len() {
        if lo[i].is_finite() {
            compl += ((w[i] - lo[i]) * zl[i] - mu).abs();
            sides += 1;
        }
        if hi[i].is_finite() {
            compl += ((hi[i] - w[i]) * zu[i] - mu).abs();
            sides += 1;
        }
    }
    per(norm1(grad_lag), grad_lag.len()) + per(norm1(c), c.len()) + per(compl, sides)
}

/// Everything the main loop needs from the restoration phase when it is invoked.
struct RestorationRequest<'a> {
    filter: &'a Filter,
    theta: f64,
    mu: f64,
}

#[allow(clippy::too_many_arguments)]
fn run(
    nlp: &dyn InternalNlp,
    ctx: &mut Context,
    mut it: Iterate,
    mu_start: f64,
    init_multipliers: bool,
    mode: Mode,
    un: &Unscaling,
) -> RunResult {
    let s = ctx.settings;
    let n = nlp.n();
    let m = nlp.m();
    let lo = nlp.lower().to_vec();
    let hi = nlp.upper().to_vec();
    let barrier = Barrier {
        lo: &lo,
        hi: &hi,
        kappa_d: s.kappa_d,
    };
    let in_resto = matches!(mode, Mode::Restoration { .. });
    let mut mu = mu_start;
    nlp.set_barrier(mu);
    let mut tau = s.tau_min.max(1.0 - mu);
    let fail = |it: Iterate, mu: f64, status: Status, msg: String| RunResult {
        outcome: Outcome::Fail(status, msg),
        iterate: it,
        mu,
    };

    let mut ev = match evaluate(nlp, &it.w) {
        Ok(ev) => ev,
        Err(e) => {
            return fail(
                it,
                mu,
                Status::EvaluationError,
                format!("at the starting point: {e}"),
            )
        }
    };
    let hess_structure = nlp.hessian_structure().to_vec();
    let jac_structure = nlp.jacobian_structure().to_vec();
    let mut kkt = match Kkt::new(n, m, &hess_structure, &jac_structure, s) {
        Ok(k) => k,
        Err(e) => {
            return fail(
                it,
                mu,
                Status::NumericalTrouble,
                format!("KKT analysis: {e}"),
            )
        }
    };
    if init_multipliers {
        it.y = least_squares_multipliers(&mut kkt, &ev, &it.zl, &it.zu, s.constr_mult_init_max);
    }
    let theta0 = norm1(&ev.c);
    let theta_max = s.theta_max_fact * theta0.max(1.0);
    let theta_min = s.theta_min_fact * theta0.max(1.0);
    let mut filter = Filter::default();
    let mut ic = InertiaCorrection::new(&kkt);
    let mut acceptable_count = 0usize;
    let mut last_obj = f64::NAN;
    let mut hess = vec![0.0; hess_structure.len()];
    // The Hessian evaluated beside the first trial point of the last line search, and the
    // point and multipliers it was evaluated at.
    let mut hess_ahead = vec![0.0; hess_structure.len()];
    let mut ahead_at: Option<(Vec<f64>, Vec<f64>)> = None;
    // The barrier function at the last accepted point: `(f, μ, φ, w)` (the logarithms are
    // a good part of an iteration's own work; φ is reused when f, μ and w are the same).
    let mut phi_known: Option<(f64, f64, f64, Vec<f64>)> = None;
    let mut grad_lag = vec![0.0; n];
    let mut jty = vec![0.0; n];
    let mut grad_phi = vec![0.0; n];
    let mut diag = vec![0.0; n];
    let mut rhs = vec![0.0; n + m];
    let mut sol = vec![0.0; n + m];
    let mut dzl = vec![0.0; n];
    let mut dzu = vec![0.0; n];
    let mut log = IterationLog {
        iter: 0,
        restoration: in_resto,
        objective: 0.0,
        inf_pr: 0.0,
        inf_du: 0.0,
        lg_mu: mu.log10(),
        d_norm: 0.0,
        lg_rg: f64::NEG_INFINITY,
        alpha_du: 0.0,
        alpha_pr: 0.0,
        ls: 0,
        soft_restoration: false,
    };
    let mu_floor = s
        .mu_min
        .max(s.tol.min(s.compl_inf_tol) / (s.barrier_tol_factor + 1.0));
    let mut resto_returns = 0usize;
    let mut reset = FilterReset::default();
    // IPOPT's soft restoration phase: in it (`Some(iterations so far)`), the backtracking
    // search is skipped and only the step cut by the fraction to the boundary is tried.
    let mut soft_resto: Option<usize> = None;
    let mut recorded = KktCharged::default();
    let mut free_mode = s.mu_strategy == MuStrategy::Adaptive && !in_resto;
    let mut best_error = f64::INFINITY;
    let mut stalled = 0usize;

    loop {
        jac_t_times(&jac_structure, &ev.jac, &it.y, &mut jty);
        for i in 0..n {
            grad_lag[i] = ev.grad[i] + jty[i] - it.zl[i] + it.zu[i];
        }
        // E_0, and E_μ at this μ for the barrier update below (one pass for both).
        let e0 = optimality_errors(&it, &ev, &grad_lag, &lo, &hi, [0.0, mu], s.s_max, un);
        let mu_of_e0 = mu;
        log.iter = ctx.iter;
        log.objective = ev.f / un.obj;
        log.inf_pr = e0.unscaled_pr;
        log.inf_du = e0.inf_du;
        log.lg_mu = mu.log10();
        ctx.history.push(log);
        if s.print_level >= 5 {
            if ctx.printed_lines % 10 == 0 {
                print_header();
            }
            print_line(&log);
            ctx.printed_lines += 1;
        }

        if let Mode::Restoration { exit } = &mode {
            if ctx.iter > 0 && exit(&it.w) {
                return RunResult {
                    outcome: Outcome::RestorationExit,
                    iterate: it,
                    mu,
                };
            }
        }
        if e0.error <= s.tol
            && e0.unscaled_du <= s.dual_inf_tol
            && e0.unscaled_pr <= s.constr_viol_tol
            && e0.unscaled_compl <= s.compl_inf_tol
        {
            return RunResult {
                outcome: Outcome::Converged(Status::Solved),
                iterate: it,
                mu,
            };
        }
        let obj_change = if last_obj.is_finite() {
            (ev.f - last_obj).abs() / last_obj.abs().max(1.0)
        } else {
            f64::INFINITY
        };
        last_obj = ev.f;
        if s.acceptable_iter > 0
            && e0.error <= s.acceptable_tol
            && e0.unscaled_du <= s.acceptable_dual_inf_tol
            && e0.unscaled_pr <= s.acceptable_constr_viol_tol
            && e0.unscaled_compl <= s.acceptable_compl_inf_tol
            && obj_change <= s.acceptable_obj_change_tol
        {
            acceptable_count += 1;
            if acceptable_count >= s.acceptable_iter {
                return RunResult {
                    outcome: Outcome::Converged(Status::SolvedToAcceptableLevel),
                    iterate: it,
                    mu,
                };
            }
        } else {
            acceptable_count = 0;
        }
        if ctx.iter >= s.max_iter {
            return fail(
                it,
                mu,
                Status::MaxIterations,
                format!("{} iterations", s.max_iter),
            );
        }
        if ctx.start.elapsed().as_secs_f64() > s.max_wall_time {
            return fail(
                it,
                mu,
                Status::MaxWallTime,
                format!("{} s", s.max_wall_time),
            );
        }
        if max_abs(&it.w) > s.diverging_iterates_tol {
            return fail(
                it,
                mu,
                Status::DivergingIterates,
                "the iterates exceed diverging_iterates_tol".into(),
            );
        }

        // ---------------------------------------------------------------- barrier parameter
        let mut mu_changed = false;
        if free_mode {
            // Leave free mode when the optimality error stalls (IPOPT's adaptive globalization,
            // simplified: 5 iterations without a 1 % decrease of the best error so far).
            if e0.error < 0.99 * best_error {
                best_error = e0.error;
                stalled = 0;
            } else {
                stalled += 1;
            }
            if stalled >= 5 {
                free_mode = false;
                mu = (0.8 * average_complementarity(&it, &lo, &hi)).max(mu_floor);
                tau = s.tau_min.max(1.0 - mu);
                filter.clear();
                soft_resto = None;
                mu_changed = true;
            }
        }
        if !free_mode {
            loop {
                let e_mu = if mu.to_bits() == mu_of_e0.to_bits() {
                    e0.error_at
                } else {
                    optimality_errors(&it, &ev, &grad_lag, &lo, &hi, [mu, mu], s.s_max, un).error
                };
                if e_mu > s.barrier_tol_factor * mu {
                    break;
                }
                let new_mu = (s.mu_linear_decrease_factor * mu)
                    .min(mu.powf(s.mu_superlinear_decrease_power))
                    .max(mu_floor);
                if new_mu >= mu {
                    break;
                }
                mu = new_mu;
                tau = s.tau_min.max(1.0 - mu);
                // A new barrier problem resets the line search (IPOPT's `Reset`): a new
                // filter, and no soft restoration phase.
                filter.clear();
                soft_resto = None;
                mu_changed = true;
            }
        }
        if mu_changed && in_resto {
            nlp.set_barrier(mu);
            match evaluate(nlp, &it.w) {
                Ok(e) => ev = e,
                Err(e) => return fail(it, mu, Status::EvaluationError, e),
            }
        }

        // ---------------------------------------------------------------- Newton step
        match ahead_at.take() {
            // Bit for bit the point and multipliers of this iteration: the same values.
            Some((w, y)) if same_bits(&w, &it.w) && same_bits(&y, &it.y) => {
                std::mem::swap(&mut hess, &mut hess_ahead);
                ctx.hessians_ahead += 1;
            }
            _ => {
                if let Err(e) = nlp.hessian_values(&it.w, 1.0, &it.y, &mut hess) {
                    return fail(it, mu, Status::EvaluationError, format!("Hessian: {e}"));
                }
            }
        }
        for i in 0..n {
            let mut d = 0.0;
            if lo[i].is_finite() {
                d += it.zl[i] / (it.w[i] - lo[i]);
            }
            if hi[i].is_finite() {
                d += it.zu[i] / (hi[i] - it.w[i]);
            }
            diag[i] = d;
        }
        barrier.grad_phi(&ev.grad, &it.w, mu, &mut grad_phi);
        for i in 0..n {
            rhs[i] = -(grad_phi[i] + jty[i]);
        }
        for r in 0..m {
            rhs[n + r] = -ev.c[r];
        }
        let solved = if s.inertia_free {
            // The curvature test needs the step, so the driver solves as well.
            if let Err(e) = ic.factorize_curvature_tested(
                &mut kkt,
                &hess_structure,
                &hess,
                &ev.jac,
                &diag,
                mu,
                &rhs,
                &mut sol,
                s,
            ) {
                ctx.charge_kkt(&kkt, &mut recorded);
                return fail(
                    it,
                    mu,
                    Status::NumericalTrouble,
                    format!("inertia-free regularization failed: {e:?}"),
                );
            }
            true
        } else {
            let mut at_least = 0.0;
            let mut solved = false;
            for _ in 0..20 {
                if let Err(e) = ic.factorize(&mut kkt, &hess, &ev.jac, &diag, mu, at_least, s) {
                    ctx.charge_kkt(&kkt, &mut recorded);
                    return fail(
                        it,
                        mu,
                        Status::NumericalTrouble,
                        format!("inertia correction failed: {e:?}"),
                    );
                }
                if kkt.solve(&rhs, &mut sol).is_ok() {
                    solved = true;
                    break;
                }
                at_least = ic.delta_w.max(s.min_hessian_perturbation.max(1e-20));
            }
            solved
        };
        ctx.charge_kkt(&kkt, &mut recorded);
        if !solved {
            return fail(
                it,
                mu,
                Status::NumericalTrouble,
                "the KKT solves stayed inaccurate".into(),
            );
        }
        if free_mode {
            // Mehrotra probing: an affine-scaling step (μ = 0) with the same factorization
            // predicts how far complementarity can drop; μ = σ · average complementarity with
            // σ = (μ_aff / μ_avg)³.
            let avg = average_complementarity(&it, &lo, &hi);
            if avg > 0.0 {
                let mut rhs_aff = rhs.clone();
                barrier.grad_phi(&ev.grad, &it.w, 0.0, &mut grad_phi);
                for i in 0..n {
                    rhs_aff[i] = -(grad_phi[i] + jty[i]);
                }
                let mut sol_aff = vec![0.0; n + m];
                if kkt.solve(&rhs_aff, &mut sol_aff).is_ok() {
                    let dw_aff = &sol_aff[..n];
                    let alpha_p = primal_step_max(&it.w, dw_aff, &lo, &hi, 1.0);
                    let (mut sum, mut count) = (0.0, 0usize);
                    let mut alpha_d = 1.0f64;
                    let mut dz = Vec::with_capacity(2 * n);
                    for i in 0..n {
                        if lo[i].is_finite() {
                            let sl = it.w[i] - lo[i];
                            let d = -it.zl[i] - it.zl[i] / sl * dw_aff[i];
                            if d < 0.0 {
                                alpha_d = alpha_d.min(-it.zl[i] / d);
                            }
                            dz.push((sl, dw_aff[i], it.zl[i], d));
                        }
                        if hi[i].is_finite() {
                            let su = hi[i] - it.w[i];
                            let d = -it.zu[i] + it.zu[i] / su * dw_aff[i];
                            if d < 0.0 {
                                alpha_d = alpha_d.min(-it.zu[i] / d);
                            }
                            dz.push((su, -dw_aff[i], it.zu[i], d));
                        }
                    }
                    for (sl, ds, z, d) in dz {
                        sum += (sl + alpha_p * ds) * (z + alpha_d * d);
                        count += 1;
                    }
                    let mu_aff = sum / count.max(1) as f64;
                    let sigma = (mu_aff / avg).powi(3).min(1.0);
                    let new_mu = (sigma * avg).max(mu_floor).min(1e5);
                    if new_mu != mu {
                        mu = new_mu;
                        tau = s.tau_min.max(1.0 - mu);
                        filter.clear();
                        soft_resto = None;
                    }
                }
                barrier.grad_phi(&ev.grad, &it.w, mu, &mut grad_phi);
                for i in 0..n {
                    rhs[i] = -(grad_phi[i] + jty[i]);
                }
                if kkt.solve(&rhs, &mut sol).is_err() {
                    return fail(
                        it,
                        mu,
                        Status::NumericalTrouble,
                        "the KKT solve failed".into(),
                    );
                }
            }
        }
        let mut dw: Vec<f64> = sol[..n].to_vec();
        let mut dy: Vec<f64> = sol[n..].to_vec();

        // ---------------------------------------------------------------- line search
        let theta = norm1(&ev.c);
        let phi = match phi_known.take() {
            Some((f, m, p, w))
                if f.to_bits() == ev.f.to_bits()
                    && m.to_bits() == mu.to_bits()
                    && same_bits(&w, &it.w) =>
            {
                Some(p)
            }
            _ => barrier.phi(ev.f, &it.w, mu),
        };
        let phi = match phi {
            Some(p) => p,
            None => {
                return fail(
                    it,
                    mu,
                    Status::NumericalTrouble,
                    "iterate left the bounds".into(),
                )
            }
        };
        let gd: f64 = grad_phi.iter().zip(&dw).map(|(a, b)| a * b).sum();
        let alpha_max = primal_step_max(&it.w, &dw, &lo, &hi, tau);
        let alpha_min = {
            let base = if gd < 0.0 {
                let mut a = s.gamma_theta.min(-s.gamma_phi * theta / gd);
                if theta <= theta_min {
                    a = a.min(s.delta * theta.powf(s.s_theta) / (-gd).powf(s.s_phi));
                }
                a
            } else {
                s.gamma_theta
            };
            s.alpha_min_frac * base
        };
        // The tests of a trial point, in IPOPT's order: the ceilings, the progress against
        // the current point, the filter.
        let judge = |theta_t: f64, phi_t: f64, alpha: f64, filter: &Filter| -> Judgement {
            if !(theta_t <= theta_max) || !phi_t.is_finite() {
                return Judgement::Ceiling;
            }
            if phi_t > phi {
                let inc = (phi_t - phi).log10();
                if inc > s.obj_max_inc + phi.abs().log10().max(1.0) {
                    return Judgement::Ceiling;
                }
            }
            let switching =
                gd < 0.0 && alpha * (-gd).powf(s.s_phi) > s.delta * theta.powf(s.s_theta);
            let progress = if theta <= theta_min && switching {
                (phi_t <= phi + s.eta_phi * alpha * gd).then_some(false)
            } else if theta_t <= (1.0 - s.gamma_theta) * theta || phi_t <= phi - s.gamma_phi * theta
            {
                Some(true)
            } else {
                None
            };
            match progress {
                None => Judgement::NoProgress,
                Some(_) if !filter.acceptable(theta_t, phi_t) => Judgement::Filter,
                Some(augment) => Judgement::Accept { augment },
            }
        };
        let tiny = dw
            .iter()
            .zip(&it.w)
            .all(|(d, w)| d.abs() / (1.0 + w.abs()) < 10.0 * f64::EPSILON);
        let mut trial_w = vec![0.0; n];
        let mut alpha = alpha_max;
        let mut trials = 0usize;
        let mut accepted: Option<(Vec<f64>, Vec<f64>, Vec<f64>, f64, bool, Evals)> = None;
        let mut soc_tried = false;
        let mut eval_failures = 0usize;
        loop {
            if soft_resto.is_some() {
                break;
            }
            trials += 1;
            for i in 0..n {
                trial_w[i] = it.w[i] + alpha * dw[i];
            }
            // The barrier function at the trial point, when computed while the helper
            // thread evaluates (the same call as below, earlier).
            let mut phi_ahead = None;
            let trial = match kkt.helper() {
                // The first trial is usually accepted: its Hessian (for the next iteration,
                // at the multipliers the step then gives) is evaluated on the helper thread
                // meanwhile, and so are its constraints, which take about as long as the
                // objective, gradient and Jacobian here take beyond the Hessian.
                Some(worker) if trials == 1 && !in_resto => {
                    let y_trial: Vec<f64> =
                        it.y.iter().zip(&dy).map(|(y, d)| y + alpha * d).collect();
                    let mut c = vec![0.0; m];
                    let mut rest = None;
                    let beside = nlp.evaluate_beside(
                        &trial_w,
                        1.0,
                        &y_trial,
                        &mut hess_ahead,
                        &mut c,
                        worker,
                        &mut || {
                            let ev = evaluate_except_constraints(nlp, &trial_w);
                            if let Ok(ev) = &ev {
                                phi_ahead = Some(barrier.phi(ev.f, &trial_w, mu));
                            }
                            rest = Some(ev);
                        },
                    );
                    let rest = rest.expect("evaluate_beside runs the local evaluation");
                    match beside {
                        Some(beside) => {
                            if beside.hessian.is_ok() {
                                ahead_at = Some((trial_w.clone(), y_trial));
                            }
                            rest.and_then(|ev| {
                                beside.constraints.map_err(|e| e.to_string())?;
                                Ok(Evals { c, ..ev })
                            })
                        }
                        None => with_constraints(nlp, &trial_w, rest),
                    }
                }
                _ => evaluate(nlp, &trial_w),
            };
            match trial {
                Err(_) => {
                    eval_failures += 1;
                }
                Ok(tev) => {
                    let theta_t = norm1(&tev.c);
                    let phi_t = phi_ahead
                        .unwrap_or_else(|| barrier.phi(tev.f, &trial_w, mu))
                        .unwrap_or(f64::NAN);
                    let verdict = if tiny {
                        Some(false)
                    } else {
                        let judgement = judge(theta_t, phi_t, alpha, &filter);
                        ctx.filter_resets += usize::from(reset.observe(judgement, &mut filter, s));
                        judgement.accepted()
                    };
                    if let Some(augment) = verdict {
                        if phi_t.is_finite() {
                            phi_known = Some((tev.f, mu, phi_t, trial_w.clone()));
                        }
                        // The loop ends here: the vectors move into the result.
                        accepted = Some((
                            std::mem::take(&mut trial_w),
                            std::mem::take(&mut dw),
                            std::mem::take(&mut dy),
                            alpha,
                            augment,
                            tev,
                        ));
                        break;
                    }
                    // Second-order correction at the first trial point.
                    if !soc_tried && trials == 1 && theta_t >= theta && s.max_soc > 0 {
                        soc_tried = true;
                        let mut c_soc: Vec<f64> =
                            ev.c.iter()
                                .zip(&tev.c)
                                .map(|(a, b)| alpha * a + b)
                                .collect();
                        let mut theta_old = theta;
                        let mut theta_t = theta_t;
                        for _ in 0..s.max_soc {
                            for r in 0..m {
                                rhs[n + r] = -c_soc[r];
                            }
                            let mut sol_soc = vec![0.0; n + m];
                            if kkt.solve(&rhs, &mut sol_soc).is_err() {
                                break;
                            }
                            let dw_soc = sol_soc[..n].to_vec();
                            let alpha_soc = primal_step_max(&it.w, &dw_soc, &lo, &hi, tau);
                            let w_soc: Vec<f64> =
                                it.w.iter()
                                    .zip(&dw_soc)
                                    .map(|(w, d)| w + alpha_soc * d)
                                    .collect();
                            trials += 1;
                            let Ok(sev) = evaluate(nlp, &w_soc) else {
                                break;
                            };
                            let theta_soc = norm1(&sev.c);
                            let phi_soc = barrier.phi(sev.f, &w_soc, mu).unwrap_or(f64::NAN);
                            let judgement = judge(theta_soc, phi_soc, alpha_soc, &filter);
                            ctx.filter_resets +=
                                usize::from(reset.observe(judgement, &mut filter, s));
                            if let Some(augment) = judgement.accepted() {
                                if phi_soc.is_finite() {
                                    phi_known = Some((sev.f, mu, phi_soc, w_soc.clone()));
                                }
                                accepted = Some((
                                    w_soc,
                                    dw_soc,
                                    sol_soc[n..].to_vec(),
                                    alpha_soc,
                                    augment,
                                    sev,
                                ));
                                break;
                            }
                            if theta_soc > s.kappa_soc * theta_old {
                                break;
                            }
                            theta_old = theta_soc;
                            theta_t = theta_soc;
                            c_soc = c_soc
                                .iter()
                                .zip(&sev.c)
                                .map(|(a, b)| alpha_soc * a + b)
                                .collect();
                        }
                        let _ = theta_t;
                        for r in 0..m {
                            rhs[n + r] = -ev.c[r];
                        }
                        if accepted.is_some() {
                            break;
                        }
                    }
                }
            }
            alpha *= s.alpha_red_factor;
            if alpha < alpha_min && eval_failures < trials {
                break;
            }
            if alpha < 1e-16 {
                break;
            }
        }
        if eval_failures > 0 && accepted.is_none() && eval_failures == trials {
            return fail(
                it,
                mu,
                Status::EvaluationError,
                "every trial point failed to evaluate".into(),
            );
        }

        // ---------------------------------------------------------- soft restoration phase
        // (IPOPT's `TrySoftRestoStep`): in the main phase, when the backtracking search found
        // nothing (or is skipped in the soft phase), try the step cut only by the fraction to
        // the boundary, primal and dual alike; the filter accepts it, or it must reduce the
        // primal-dual error. Entering the phase puts the current point into the filter, as
        // the restoration phase proper would.
        let mut soft_alpha_du = None;
        if accepted.is_none()
            && !in_resto
            && !free_mode
            && s.soft_resto_pderror_reduction_factor > 0.0
        {
            let count = match soft_resto {
                Some(k) => k + 1,
                None => {
                    filter.add((1.0 - s.gamma_theta) * theta, phi - s.gamma_phi * theta);
                    0
                }
            };
            if count <= s.max_soft_resto_iters {
                bound_multiplier_steps(&it, &dw, &lo, &hi, mu, &mut dzl, &mut dzu);
                let alpha = alpha_max
                    .min(dual_step_max(&it.zl, &dzl, tau))
                    .min(dual_step_max(&it.zu, &dzu, tau));
                let w_t: Vec<f64> = it.w.iter().zip(&dw).map(|(w, d)| w + alpha * d).collect();
                trials += 1;
                if let Ok(tev) = evaluate(nlp, &w_t) {
                    let theta_t = norm1(&tev.c);
                    let phi_t = barrier.phi(tev.f, &w_t, mu).unwrap_or(f64::NAN);
                    // (Outside the filter reset's count, unlike IPOPT's, which runs its
                    // acceptance test here too; the soft phase is off by default.)
                    let original = judge(theta_t, phi_t, 0.0, &filter).accepted().is_some();
                    let reduces = original || {
                        let y_t: Vec<f64> =
                            it.y.iter().zip(&dy).map(|(y, d)| y + alpha * d).collect();
                        let step = |z: &[f64], dz: &[f64]| -> Vec<f64> {
                            z.iter().zip(dz).map(|(z, d)| z + alpha * d).collect()
                        };
                        let (zl_t, zu_t) = (step(&it.zl, &dzl), step(&it.zu, &dzu));
                        let mut lag_t = vec![0.0; n];
                        jac_t_times(&jac_structure, &tev.jac, &y_t, &mut lag_t);
                        for i in 0..n {
                            lag_t[i] += tev.grad[i] - zl_t[i] + zu_t[i];
                        }
                        let trial_error =
                            primal_dual_error(&lag_t, &tev.c, (&w_t, &zl_t, &zu_t), &lo, &hi, mu);
                        let error = primal_dual_error(
                            &grad_lag,
                            &ev.c,
                            (&it.w, &it.zl, &it.zu),
                            &lo,
                            &hi,
                            mu,
                        );
                        trial_error <= s.soft_resto_pderror_reduction_factor * error
                    };
                    if reduces && phi_t.is_finite() {
                        soft_resto = if original { None } else { Some(count) };
                        soft_alpha_du = Some(alpha);
                        phi_known = Some((tev.f, mu, phi_t, w_t.clone()));
                        accepted = Some((
                            w_t,
                            std::mem::take(&mut dw),
                            std::mem::take(&mut dy),
                            alpha,
                            false,
                            tev,
                        ));
                    }
                }
            }
        }

        let Some((new_w, step_w, step_y, alpha_pr, augment, tev)) = accepted else {
            // ------------------------------------------------------------ restoration
            if free_mode {
                free_mode = false;
                mu = (0.8 * average_complementarity(&it, &lo, &hi)).max(mu_floor);
                tau = s.tau_min.max(1.0 - mu);
                filter.clear();
                ctx.iter += 1;
                continue;
            }
            if in_resto {
                return fail(
                    it,
                    mu,
                    Status::NumericalTrouble,
                    "the restoration phase's line search failed".into(),
                );
            }
            if s.soft_resto_pderror_reduction_factor == 0.0 {
                // (Otherwise the soft restoration phase's start put it there.)
                filter.add((1.0 - s.gamma_theta) * theta, phi - s.gamma_phi * theta);
            }
            soft_resto = None;
            resto_returns += 1;
            if resto_returns > 20 {
                return fail(
                    it,
                    mu,
                    Status::NumericalTrouble,
                    "too many restoration phases".into(),
                );
            }
            let request = RestorationRequest {
                filter: &filter,
                theta,
                mu,
            };
            match restore(nlp, ctx, &it, &ev, &request, un) {
                Ok(next) => {
                    it = next;
                    ev = match evaluate(nlp, &it.w) {
                        Ok(e) => e,
                        Err(e) => return fail(it, mu, Status::EvaluationError, e),
                    };
                    it.y = least_squares_multipliers(
                        &mut kkt,
                        &ev,
                        &it.zl,
                        &it.zu,
                        s.constr_mult_init_max,
                    );
                    ctx.iter += 1;
                    log = IterationLog {
                        restoration: false,
                        d_norm: 0.0,
                        alpha_du: 0.0,
                        alpha_pr: 0.0,
                        ls: 0,
                        soft_restoration: false,
                        ..log
                    };
                    continue;
                }
                Err((status, msg, last)) => {
                    // Report the restoration's point: it is the least-infeasible one found.
                    let keep = if status == Status::LocalInfeasibility {
                        last
                    } else {
                        it
                    };
                    return fail(keep, mu, status, msg);
                }
            }
        };
        if augment {
            filter.add((1.0 - s.gamma_theta) * theta, phi - s.gamma_phi * theta);
        }
        // Bound multiplier steps for the accepted primal direction (a soft restoration step
        // takes them with the primal step's length).
        bound_multiplier_steps(&it, &step_w, &lo, &hi, mu, &mut dzl, &mut dzu);
        let alpha_du = soft_alpha_du.unwrap_or_else(|| {
            dual_step_max(&it.zl, &dzl, tau).min(dual_step_max(&it.zu, &dzu, tau))
        });
        for r in 0..m {
            it.y[r] += alpha_pr * step_y[r];
        }
        let old_w = std::mem::replace(&mut it.w, new_w);
        for i in 0..n {
            if lo[i].is_finite() {
                let sl = it.w[i] - lo[i];
                let z = it.zl[i] + alpha_du * dzl[i];
                it.zl[i] = z
                    .min(s.kappa_sigma * mu / sl)
                    .max(mu / (s.kappa_sigma * sl));
            }
            if hi[i].is_finite() {
                let su = hi[i] - it.w[i];
                let z = it.zu[i] + alpha_du * dzu[i];
                it.zu[i] = z
                    .min(s.kappa_sigma * mu / su)
                    .max(mu / (s.kappa_sigma * su));
            }
        }
        if !in_resto && nlp.uses_quasi_newton_pairs() {
            // Quasi-Newton pair: step and change of the Lagrangian gradient at the new y.
            let step: Vec<f64> = (0..n).map(|i| it.w[i] - old_w[i]).collect();
            let mut jty_new = vec![0.0; n];
            jac_t_times(&jac_structure, &tev.jac, &it.y, &mut jty_new);
            jac_t_times(&jac_structure, &ev.jac, &it.y, &mut jty);
            let change: Vec<f64> = (0..n)
                .map(|i| tev.grad[i] + jty_new[i] - ev.grad[i] - jty[i])
                .collect();
            nlp.quasi_newton_update(&step, &change);
        }
        ev = tev;
        ctx.iter += 1;
        log = IterationLog {
            iter: ctx.iter,
            restoration: in_resto,
            objective: 0.0,
            inf_pr: 0.0,
            inf_du: 0.0,
            lg_mu: mu.log10(),
            d_norm: max_abs(&step_w) * alpha_pr,
            lg_rg: if ic.delta_w > 0.0 {
                ic.delta_w.log10()
            } else {
                f64::NEG_INFINITY
            },
            alpha_du,
            alpha_pr,
            ls: trials,
            soft_restoration: soft_alpha_du.is_some(),
        };
    }
}

/// Runs the restoration phase from `it`; returns the point to continue the main iteration
/// from, or the final status (`LocalInfeasibility` when the restoration problem converged to a
/// point that is still infeasible).
fn restore(
    nlp: &dyn InternalNlp,
    ctx: &mut Context,
    it: &Iterate,
    ev: &crate::ipm::Evals,
    request: &RestorationRequest,
    un: &Unscaling,
) -> Result<Iterate, (Status, String, Iterate)> {
    let s = ctx.settings;
    let n = nlp.n();
    let m = nlp.m();
    let rho = s.resto_penalty_parameter;
    let mu_r = request.mu.max(max_abs(&ev.c));
    let resto = RestorationNlp::new(nlp, &it.w, rho, mu_r);
    let (p, nn) = resto.elastic_start(&ev.c, mu_r);
    let mut w = it.w.clone();
    w.extend_from_slice(&p);
    w.extend_from_slice(&nn);
    let mut zl: Vec<f64> = it.zl.iter().map(|z| z.min(rho)).collect();
    zl.extend(p.iter().map(|v| mu_r / v));
    zl.extend(nn.iter().map(|v| mu_r / v));
    let mut zu: Vec<f64> = it.zu.iter().map(|z| z.min(rho)).collect();
    zu.extend(std::iter::repeat_n(0.0, 2 * m));
    let start = Iterate {
        w,
        y: vec![0.0; m],
        zl,
        zu,
    };
    let lo = nlp.lower().to_vec();
    let hi = nlp.upper().to_vec();
    let barrier = Barrier {
        lo: &lo,
        hi: &hi,
        kappa_d: s.kappa_d,
    };
    let theta_entry = request.theta;
    let kappa = s.required_infeasibility_reduction;
    let mu_main = request.mu;
    let filter = request.filter;
    let exit = |wr: &[f64]| -> bool {
        let w = &wr[..n];
        let mut c = vec![0.0; m];
        if nlp.constraints(w, &mut c).is_err() {
            return false;
        }
        let theta = norm1(&c);
        if theta > kappa * theta_entry {
            return false;
        }
        let Ok(f) = nlp.objective(w) else {
            return false;
        };
        match barrier.phi(f, w, mu_main) {
            Some(phi) => filter.acceptable(theta, phi),
            None => false,
        }
    };
    let resto_un = Unscaling {
        obj: 1.0,
        row: vec![1.0; m],
    };
    let _ = un;
    let result = run(
        &resto,
        ctx,
        start,
        mu_r,
        false,
        Mode::Restoration { exit: &exit },
        &resto_un,
    );
    let wr = &result.iterate.w;
    let reset = |z: f64| {
        if z > s.bound_mult_reset_threshold {
            s.bound_mult_init_val
        } else {
            z
        }
    };
    let back = Iterate {
        w: wr[..n].to_vec(),
        y: vec![0.0; m],
        zl: result.iterate.zl[..n].iter().map(|&z| reset(z)).collect(),
        zu: result.iterate.zu[..n].iter().map(|&z| reset(z)).collect(),
    };
    match result.outcome {
        Outcome::RestorationExit => Ok(back),
        Outcome::Converged(_) => {
            let mut c = vec![0.0; m];
            let infeasible = match nlp.constraints(&back.w, &mut c) {
                Ok(()) => c
                    .iter()
                    .zip(&un.row)
                    .any(|(c, d)| (c / d).abs() > s.constr_viol_tol),
                Err(_) => true,
            };
            if infeasible {
                Err((
                    Status::LocalInfeasibility,
                    "the restoration phase converged to a point of nonzero infeasibility".into(),
                    back,
                ))
            } else {
                Ok(back)
            }
        }
        Outcome::Fail(Status::NumericalTrouble, msg) => Err((
            Status::NumericalTrouble,
            format!("restoration failed: {msg}"),
            back,
        )),
        Outcome::Fail(status, msg) => Err((status, msg, back)),
    }
}

/// Solves a user problem (the body of [`crate::Solver::solve`]).
pub(crate) fn solve(
    settings: &Settings,
    problem: &dyn Problem,
    warm_start: Option<&WarmStart>,
) -> Solution {
    let start = Instant::now();
    let n = problem.num_variables();
    let m = problem.num_constraints();
    let invalid = |x: Vec<f64>, msg: String| Solution {
        status: Status::InvalidProblem,
        objective: f64::NAN,
        constraints: vec![f64::NAN; m],
        lambda: vec![0.0; m],
        z_lower: vec![0.0; n],
        z_upper: vec![0.0; n],
        stats: Statistics {
            wall_time: start.elapsed(),
            ..Default::default()
        },
        history: Vec::new(),
        message: msg,
        x,
    };
    let mut x0 = vec![0.0; n];
    problem.initial_point(&mut x0);
    if let Some(ws) = warm_start {
        if ws.x.len() != n {
            return invalid(
                x0,
                format!("warm start has {} values for {n} variables", ws.x.len()),
            );
        }
        if settings.warm_start_init_point
            && (ws.lambda.len() != m || ws.z_lower.len() != n || ws.z_upper.len() != n)
        {
            return invalid(x0, "warm start multipliers have wrong lengths".into());
        }
        x0 = ws.x.clone();
    }
    let exact = settings.hessian_approximation == HessianApproximation::Exact;
    if exact && !problem.has_hessian() {
        return invalid(
            x0,
            "the problem has no Hessian: use HessianApproximation::LimitedMemory".into(),
        );
    }
    let sp = match ScaledProblem::new(problem, settings, &x0, exact) {
        Ok(Ok(sp)) => sp,
        Ok(Err(msg)) => return invalid(x0, msg),
        Err(e) => {
            let mut sol = invalid(x0, format!("at the starting point: {e}"));
            sol.status = Status::EvaluationError;
            return sol;
        }
    };
    let nw = InternalNlp::n(&sp);
    let mi = InternalNlp::m(&sp);
    let lo = sp.lower().to_vec();
    let hi = sp.upper().to_vec();
    let warm = warm_start.is_some();
    let (k1, k2) = if warm {
        (
            settings.warm_start_bound_push,
            settings.warm_start_bound_frac,
        )
    } else {
        (settings.bound_push, settings.bound_frac)
    };
    let (ks1, ks2) = if warm {
        (
            settings.warm_start_bound_push,
            settings.warm_start_bound_frac,
        )
    } else {
        (settings.slack_bound_push, settings.slack_bound_frac)
    };
    let mut w = sp.internal_x(&x0);
    for i in 0..w.len() {
        w[i] = push_inside(w[i], lo[i], hi[i], k1, k2);
    }
    let nf = sp.n_free;
    match sp.scaled_row_values(&w) {
        Ok(rows) => {
            let mut slacks = vec![0.0; sp.n_slack];
            for (k, sl) in sp.slack_of().iter().enumerate() {
                if let Some(j) = sl {
                    slacks[*j] = push_inside(rows[k], lo[nf + j], hi[nf + j], ks1, ks2);
                }
            }
            w.extend_from_slice(&slacks);
        }
        Err(e) => {
            let mut sol = invalid(x0, format!("at the starting point: {e}"));
            sol.status = Status::EvaluationError;
            return sol;
        }
    }
    // Bound multipliers start at `bound_mult_init_val` where the bound exists.
    let initial_multipliers = |bounds: &[f64]| -> Vec<f64> {
        bounds
            .iter()
            .map(|b| {
                if b.is_finite() {
                    settings.bound_mult_init_val
                } else {
                    0.0
                }
            })
            .collect()
    };
    let mut zl = initial_multipliers(&lo);
    let mut zu = initial_multipliers(&hi);
    let mut y = vec![0.0; mi];
    let mut init_multipliers = true;
    if let (Some(ws), true) = (warm_start, settings.warm_start_init_point) {
        init_multipliers = false;
        let push = settings.warm_start_mult_bound_push;
        let obj = sp.obj_scale;
        for (k, &i) in sp.free().iter().enumerate() {
            if lo[k].is_finite() {
                zl[k] = (ws.z_lower[i] * obj).max(push);
            }
            if hi[k].is_finite() {
                zu[k] = (ws.z_upper[i] * obj).max(push);
            }
        }
        for (k, &r) in sp.rows().iter().enumerate() {
            y[k] = ws.lambda[r] * obj / sp.row_scale[k];
            if let Some(j) = sp.slack_of()[k] {
                let idx = nf + j;
                if lo[idx].is_finite() {
                    zl[idx] = (-y[k]).max(push);
                }
                if hi[idx].is_finite() {
                    zu[idx] = y[k].max(push);
                }
            }
        }
    }
    let _ = nw;
    let un = Unscaling {
        obj: sp.obj_scale,
        row: sp.row_scale.clone(),
    };
    let mut ctx = Context {
        settings,
        start,
        iter: 0,
        history: Vec::new(),
        printed_lines: 0,
        factor_time: Default::default(),
        solve_time: Default::default(),
        factorizations: 0,
        hessians_ahead: 0,
        filter_resets: 0,
    };
    let limited;
    let nlp: &dyn InternalNlp = match settings.hessian_approximation {
        HessianApproximation::Exact => &sp,
        HessianApproximation::LimitedMemory { history } => {
            limited = LimitedMemory::new(&sp, sp.n_free, history);
            &limited
        }
    };
    let result = run(
        nlp,
        &mut ctx,
        Iterate { w, y, zl, zu },
        settings.mu_init,
        init_multipliers,
        Mode::Main,
        &un,
    );
    let _ = result.mu;
    let (status, message) = match result.outcome {
        Outcome::Converged(st) => (st, String::new()),
        Outcome::RestorationExit => (
            Status::NumericalTrouble,
            "unexpected restoration exit".into(),
        ),
        Outcome::Fail(st, msg) => (st, msg),
    };
    finish(&sp, &result.iterate, status, message, ctx, settings)
}

/// Converts the final internal iterate into the user's terms.
fn finish(
    sp: &ScaledProblem,
    it: &Iterate,
    status: Status,
    message: String,
    ctx: Context,
    settings: &Settings,
) -> Solution {
    let problem = sp.problem();
    let (n, m) = sp.user_sizes();
    let x = sp.user_x(&it.w[..sp.n_free]);
    let objective = problem.objective(&x).unwrap_or(f64::NAN);
    let mut constraints = vec![f64::NAN; m];
    let _ = problem.constraints(&x, &mut constraints);
    let obj = sp.obj_scale;
    let mut lambda = vec![0.0; m];
    for (k, &r) in sp.rows().iter().enumerate() {
        lambda[r] = it.y[k] * sp.row_scale[k] / obj;
    }
    let mut z_lower = vec![0.0; n];
    let mut z_upper = vec![0.0; n];
    for (k, &i) in sp.free().iter().enumerate() {
        z_lower[i] = it.zl[k] / obj;
        z_upper[i] = it.zu[k] / obj;
    }
    // Gradient of the Lagrangian in user terms (gives the fixed variables' multipliers).
    let mut grad = vec![0.0; n];
    let mut dual_inf = f64::NAN;
    if problem.gradient(&x, &mut grad).is_ok() {
        let structure = problem.jacobian_structure();
        let mut jv = vec![0.0; structure.len()];
        if problem.jacobian_values(&x, &mut jv).is_ok() {
            for (k, &(r, c)) in structure.iter().enumerate() {
                grad[c] += jv[k] * lambda[r];
            }
            for &(i, _) in &sp.fixed {
                if grad[i] >= 0.0 {
                    z_lower[i] = grad[i];
                } else {
                    z_upper[i] = -grad[i];
                }
            }
            dual_inf = (0..n)
                .map(|i| (grad[i] - z_lower[i] + z_upper[i]).abs())
                .fold(0.0, f64::max);
        }
    }
    let mut xl = vec![0.0; n];
    let mut xu = vec![0.0; n];
    problem.variable_bounds(&mut xl, &mut xu);
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    problem.constraint_bounds(&mut gl, &mut gu);
    let mut primal_inf = 0.0f64;
    for i in 0..m {
        primal_inf = primal_inf
            .max(gl[i] - constraints[i])
            .max(constraints[i] - gu[i]);
    }
    for i in 0..n {
        primal_inf = primal_inf.max(xl[i] - x[i]).max(x[i] - xu[i]);
    }
    if settings.print_level >= 1 {
        eprintln!(
            "solver: {status:?} after {} iterations, objective {objective:.10e}, constraint violation {primal_inf:.2e}, dual infeasibility {dual_inf:.2e}{}",
            ctx.iter,
            if message.is_empty() { String::new() } else { format!(" ({message})") }
        );
    }
    Solution {
        status,
        x,
        objective,
        constraints,
        lambda,
        z_lower,
        z_upper,
        stats: Statistics {
            iterations: ctx.iter,
            wall_time: ctx.start.elapsed(),
            function_evaluation_time: sp.eval_time.get(),
            factorization_time: ctx.factor_time,
            solve_time: ctx.solve_time,
            factorizations: ctx.factorizations,
            hessians_ahead: ctx.hessians_ahead,
            filter_resets: ctx.filter_resets,
            primal_infeasibility: primal_inf,
            dual_infeasibility: dual_inf,
        },
        history: ctx.history,
        message,
    }
}
