//! A sparse primal-dual interior-point solver for nonlinear programs, after Wächter & Biegler
//! (2006) and coin-or/Ipopt: barrier subproblems, filter line search with second-order
//! corrections, inertia correction driven by a sparse LDLᵀ factorization (faer), and a
//! feasibility restoration phase. It knows nothing of robots.
//!
//! ```no_run
//! # use solver::{Problem, Settings, Solver};
//! # fn demo(problem: &dyn Problem) {
//! let solution = Solver::new(Settings::default()).unwrap().solve(problem, None);
//! println!("{:?} f = {} after {} iterations", solution.status, solution.objective,
//!          solution.stats.iterations);
//! # }
//! ```

pub mod collection;
pub mod derivative_check;
mod filter;
mod ipm;
#[cfg(feature = "ipopt")]
pub mod ipopt;
mod kkt;
mod lbfgs;
pub mod linear;
mod log;
mod nlp;
mod problem;
mod restoration;
mod settings;

pub use derivative_check::{
    derivative_check, DerivativeCheckOptions, DerivativeKind, Mismatch, Report,
};
pub use problem::{EvalError, EvalResult, Problem};
pub use settings::{
    HessianApproximation, KktOrdering, MuStrategy, ScalingMethod, Settings, SettingsError,
};

use std::time::Duration;

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// The scaled optimality error is below `tol` (and the unscaled tests hold).
    Solved,
    /// The acceptable-level test held for `acceptable_iter` consecutive iterations.
    SolvedToAcceptableLevel,
    /// The restoration phase converged to a stationary point of the infeasibility.
    LocalInfeasibility,
    /// `max_iter` iterations without convergence.
    MaxIterations,
    /// `max_wall_time` exceeded.
    MaxWallTime,
    /// The iterates grew beyond `diverging_iterates_tol` (e.g. an unbounded problem).
    DivergingIterates,
    /// An evaluation failed or returned NaN/Inf and cutting the step back did not help.
    EvaluationError,
    /// The linear algebra or the line search could not make progress.
    NumericalTrouble,
    /// The problem's data are inconsistent (e.g. `x_L > x_U`, wrong structure indices,
    /// a limited-memory Hessian missing for a problem without one); nothing was solved.
    InvalidProblem,
}

impl Status {
    /// `Solved` or `SolvedToAcceptableLevel`.
    pub fn is_success(self) -> bool {
        matches!(self, Status::Solved | Status::SolvedToAcceptableLevel)
    }
}

/// A primal-dual point to start from (all vectors in the problem's own, unscaled terms).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WarmStart {
    /// Primal point (length `n`).
    pub x: Vec<f64>,
    /// Constraint multipliers (length `m`).
    pub lambda: Vec<f64>,
    /// Multipliers of the lower and upper variable bounds (length `n` each, `>= 0`).
    pub z_lower: Vec<f64>,
    pub z_upper: Vec<f64>,
}

/// Counters and timers of one solve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Statistics {
    pub iterations: usize,
    pub wall_time: Duration,
    /// Time spent in the problem's callbacks on the solving thread (the Hessian and
    /// constraints evaluated beside on the second thread, see [`Statistics::hessians_ahead`],
    /// overlap other work and are not counted).
    pub function_evaluation_time: Duration,
    /// Time spent in the numeric factorization and solves of the KKT system.
    pub factorization_time: Duration,
    /// The part of `factorization_time` spent in solves with the factors (forward and
    /// backward substitution, iterative refinement with its residuals).
    pub solve_time: Duration,
    /// Numeric factorizations of the KKT matrix (more than one per iteration when the
    /// inertia correction retries with larger δ_w, δ_c).
    pub factorizations: usize,
    /// Hessians evaluated on the linear solver's second thread beside a line search's first
    /// trial point and used in the next iteration ([`Problem::concurrent`]).
    pub hessians_ahead: usize,
    /// Times the filter was cleared by IPOPT's reset heuristic
    /// ([`Settings::filter_reset_trigger`]), in all phases.
    pub filter_resets: usize,
    /// Final unscaled primal infeasibility (max-norm of the constraint violation).
    pub primal_infeasibility: f64,
    /// Final unscaled dual infeasibility (max-norm of the Lagrangian gradient).
    pub dual_infeasibility: f64,
}

/// The outcome of a solve: a status and the best iterate found, never a panic.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    pub status: Status,
    /// Final (or best) primal point.
    pub x: Vec<f64>,
    pub objective: f64,
    /// `c(x)` at the returned point.
    pub constraints: Vec<f64>,
    /// Constraint multipliers, IPOPT's sign convention (`grad f + J^T lambda - z_L + z_U = 0`).
    pub lambda: Vec<f64>,
    pub z_lower: Vec<f64>,
    pub z_upper: Vec<f64>,
    pub stats: Statistics,
    /// One entry per iteration (iteration 0 is the start point), the columns of IPOPT's log.
    pub history: Vec<IterationLog>,
    /// A human-readable reason when `status` is not a success (empty otherwise).
    pub message: String,
}

/// One line of the per-iteration log, in IPOPT's columns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterationLog {
    /// Iteration number (0 = start point).
    pub iter: usize,
    /// Whether the iteration belongs to the feasibility restoration phase (IPOPT prints `r`).
    pub restoration: bool,
    /// Unscaled objective `f(x)`.
    pub objective: f64,
    /// Max-norm of the (scaled) constraint violation, including slack rows.
    pub inf_pr: f64,
    /// Max-norm of the (scaled) gradient of the Lagrangian.
    pub inf_du: f64,
    /// log10 of the barrier parameter μ.
    pub lg_mu: f64,
    /// Max-norm of the primal step (0 at iteration 0).
    pub d_norm: f64,
    /// log10 of the Hessian perturbation δ_w (`f64::NEG_INFINITY` when none).
    pub lg_rg: f64,
    /// Step size of the bound multipliers.
    pub alpha_du: f64,
    /// Step size of the primal variables.
    pub alpha_pr: f64,
    /// Number of backtracking trials of the line search.
    pub ls: usize,
    /// The step was one of the soft restoration phase (IPOPT marks it `s` or `S`), taken
    /// after the backtracking search failed; see `Settings::soft_resto_pderror_reduction_factor`.
    pub soft_restoration: bool,
}

impl Solution {
    /// The point as a warm start for a neighbouring problem.
    pub fn warm_start(&self) -> WarmStart {
        WarmStart {
            x: self.x.clone(),
            lambda: self.lambda.clone(),
            z_lower: self.z_lower.clone(),
            z_upper: self.z_upper.clone(),
        }
    }
}

/// The interior-point solver: validated settings, reusable for many solves.
#[derive(Debug, Clone)]
pub struct Solver {
    settings: Settings,
}

impl Solver {
    /// Validates `settings` (see [`Settings::validate`]).
    pub fn new(settings: Settings) -> Result<Solver, SettingsError> {
        settings.validate()?;
        Ok(Solver { settings })
    }

    /// The settings this solver runs with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Solves `problem` from its initial point, or from `warm_start` when given (its `x`
    /// always; its multipliers when `settings.warm_start_init_point`). Never panics: any
    /// failure is reported through [`Solution::status`] with the best iterate found.
    pub fn solve(&self, problem: &dyn Problem, warm_start: Option<&WarmStart>) -> Solution {
        ipm::solve(&self.settings, problem, warm_start)
    }
}
