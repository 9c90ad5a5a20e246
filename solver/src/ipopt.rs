//! The same [`Problem`] solved by IPOPT (Debian's `coinor-libipopt-dev` through the `ipopt`
//! crate), for side-by-side comparisons. Only with the cargo feature `ipopt`.

use std::cell::Cell;
use std::time::{Duration, Instant};

use ipopt::{BasicProblem, ConstrainedProblem, Index, Ipopt, IpoptOption, Number, SolveStatus};

use crate::{
    HessianApproximation, IterationLog, MuStrategy, Problem, Settings, Solution, Statistics, Status,
};

struct Adapter<'a> {
    problem: &'a dyn Problem,
    jac: Vec<(usize, usize)>,
    hess: Vec<(usize, usize)>,
    eval_time: Cell<Duration>,
    failed: Cell<bool>,
    history: Vec<IterationLog>,
}

impl Adapter<'_> {
    fn timed(&self, f: impl FnOnce() -> bool) -> bool {
        let t = Instant::now();
        let ok = f();
        self.eval_time.set(self.eval_time.get() + t.elapsed());
        if !ok {
            self.failed.set(true);
        }
        ok
    }
}

impl BasicProblem for Adapter<'_> {
    fn num_variables(&self) -> usize {
        self.problem.num_variables()
    }
    fn bounds(&self, x_l: &mut [Number], x_u: &mut [Number]) -> bool {
        self.problem.variable_bounds(x_l, x_u);
        for v in x_l.iter_mut() {
            if *v == f64::NEG_INFINITY {
                *v = -2e19;
            }
        }
        for v in x_u.iter_mut() {
            if *v == f64::INFINITY {
                *v = 2e19;
            }
        }
        true
    }
    fn initial_point(&self, x: &mut [Number]) -> bool {
        self.problem.initial_point(x);
        true
    }
    fn objective(&self, x: &[Number], _new_x: bool, obj: &mut Number) -> bool {
        self.timed(|| match self.problem.objective(x) {
            Ok(f) if f.is_finite() => {
                *obj = f;
                true
            }
            _ => false,
        })
    }
    fn objective_grad(&self, x: &[Number], _new_x: bool, grad_f: &mut [Number]) -> bool {
        self.timed(|| self.problem.gradient(x, grad_f).is_ok())
    }
}

impl ConstrainedProblem for Adapter<'_> {
    fn num_constraints(&self) -> usize {
        self.problem.num_constraints()
    }
    fn num_constraint_jacobian_non_zeros(&self) -> usize {
        self.jac.len()
    }
    fn constraint(&self, x: &[Number], _new_x: bool, g: &mut [Number]) -> bool {
        self.timed(|| self.problem.constraints(x, g).is_ok())
    }
    fn constraint_bounds(&self, g_l: &mut [Number], g_u: &mut [Number]) -> bool {
        self.problem.constraint_bounds(g_l, g_u);
        for v in g_l.iter_mut() {
            if *v == f64::NEG_INFINITY {
                *v = -2e19;
            }
        }
        for v in g_u.iter_mut() {
            if *v == f64::INFINITY {
                *v = 2e19;
            }
        }
        true
    }
    fn constraint_jacobian_indices(&self, rows: &mut [Index], cols: &mut [Index]) -> bool {
        for (k, &(r, c)) in self.jac.iter().enumerate() {
            rows[k] = r as Index;
            cols[k] = c as Index;
        }
        true
    }
    fn constraint_jacobian_values(&self, x: &[Number], _new_x: bool, vals: &mut [Number]) -> bool {
        self.timed(|| self.problem.jacobian_values(x, vals).is_ok())
    }
    fn num_hessian_non_zeros(&self) -> usize {
        self.hess.len()
    }
    fn hessian_indices(&self, rows: &mut [Index], cols: &mut [Index]) -> bool {
        for (k, &(r, c)) in self.hess.iter().enumerate() {
            rows[k] = r as Index;
            cols[k] = c as Index;
        }
        true
    }
    fn hessian_values(
        &self,
        x: &[Number],
        _new_x: bool,
        obj_factor: Number,
        lambda: &[Number],
        vals: &mut [Number],
    ) -> bool {
        self.timed(|| {
            self.problem
                .hessian_values(x, obj_factor, lambda, vals)
                .is_ok()
        })
    }
}

fn record(p: &mut Adapter, d: ipopt::IntermediateCallbackData) -> bool {
    p.history.push(IterationLog {
        iter: d.iter_count as usize,
        restoration: d.alg_mod == ipopt::AlgorithmMode::RestorationPhase,
        objective: d.obj_value,
        inf_pr: d.inf_pr,
        inf_du: d.inf_du,
        lg_mu: d.mu.log10(),
        d_norm: d.d_norm,
        lg_rg: if d.regularization_size > 0.0 {
            d.regularization_size.log10()
        } else {
            f64::NEG_INFINITY
        },
        alpha_du: d.alpha_du,
        alpha_pr: d.alpha_pr,
        ls: d.ls_trials as usize,
        // (The callback does not say; IPOPT's log shows it in the α_pr column.)
        soft_restoration: false,
    });
    true
}

/// Solves `problem` with IPOPT from the problem's initial point, with the termination,
/// barrier and Hessian options of `settings` (`tol`, `max_iter`, `max_wall_time`,
/// `acceptable_*`, `mu_init`, `mu_strategy`, `hessian_approximation`, `print_level`).
/// The returned [`Solution`] uses IPOPT's iteration count and its own timers.
pub fn solve_with_ipopt(problem: &dyn Problem, settings: &Settings) -> Solution {
    let start = Instant::now();
    let n = problem.num_variables();
    let m = problem.num_constraints();
    let adapter = Adapter {
        problem,
        jac: problem.jacobian_structure(),
        hess: if problem.has_hessian() {
            problem.hessian_structure()
        } else {
            Vec::new()
        },
        eval_time: Cell::new(Duration::ZERO),
        failed: Cell::new(false),
        history: Vec::new(),
    };
    let failure = |status: Status, message: String| Solution {
        status,
        x: vec![f64::NAN; n],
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
        message,
    };
    let mut ipopt = match Ipopt::new(adapter) {
        Ok(i) => i,
        Err(e) => {
            return failure(
                Status::InvalidProblem,
                format!("IPOPT rejected the problem: {e:?}"),
            )
        }
    };
    let options: Vec<(&str, IpoptOption)> = vec![
        ("sb", "yes".into()),
        ("print_level", (settings.print_level.min(12) as i32).into()),
        ("tol", settings.tol.into()),
        (
            "max_iter",
            (settings.max_iter.min(i32::MAX as usize) as i32).into(),
        ),
        ("acceptable_tol", settings.acceptable_tol.into()),
        ("acceptable_iter", (settings.acceptable_iter as i32).into()),
        ("mu_init", settings.mu_init.into()),
        (
            "mu_strategy",
            if settings.mu_strategy == MuStrategy::Adaptive {
                "adaptive"
            } else {
                "monotone"
            }
            .into(),
        ),
        (
            "hessian_approximation",
            match settings.hessian_approximation {
                HessianApproximation::Exact => "exact",
                HessianApproximation::LimitedMemory { .. } => "limited-memory",
            }
            .into(),
        ),
    ];
    for (name, value) in options {
        if ipopt.set_option(name, value).is_none() {
            return failure(
                Status::InvalidProblem,
                format!("IPOPT rejected option {name}"),
            );
        }
    }
    if settings.max_wall_time < 1e6 {
        let _ = ipopt.set_option("max_cpu_time", settings.max_wall_time);
    }
    if let HessianApproximation::LimitedMemory { history } = settings.hessian_approximation {
        let _ = ipopt.set_option("limited_memory_max_history", history as i32);
    }
    ipopt.set_intermediate_callback(Some(record));
    let result = ipopt.solve();
    let status = match result.status {
        SolveStatus::SolveSucceeded => Status::Solved,
        SolveStatus::SolvedToAcceptableLevel | SolveStatus::FeasiblePointFound => {
            Status::SolvedToAcceptableLevel
        }
        SolveStatus::InfeasibleProblemDetected => Status::LocalInfeasibility,
        SolveStatus::DivergingIterates => Status::DivergingIterates,
        SolveStatus::MaximumIterationsExceeded => Status::MaxIterations,
        SolveStatus::MaximumCpuTimeExceeded => Status::MaxWallTime,
        SolveStatus::InvalidNumberDetected => Status::EvaluationError,
        SolveStatus::InvalidProblemDefinition
        | SolveStatus::InvalidOption
        | SolveStatus::NotEnoughDegreesOfFreedom => Status::InvalidProblem,
        _ => Status::NumericalTrouble,
    };
    let message = format!("IPOPT: {:?}", result.status);
    let sol = &result.solver_data.solution;
    let x = sol.primal_variables.to_vec();
    let lambda = if m > 0 {
        sol.constraint_multipliers.to_vec()
    } else {
        Vec::new()
    };
    let z_lower = sol.lower_bound_multipliers.to_vec();
    let z_upper = sol.upper_bound_multipliers.to_vec();
    let constraints = result.constraint_values.to_vec();
    let objective = result.objective_value;
    let adapter = &result.solver_data.problem;
    let history = adapter.history.clone();
    let eval_time = adapter.eval_time.get();
    let status = if adapter.failed.get() && !status.is_success() {
        Status::EvaluationError
    } else {
        status
    };
    let mut xl = vec![0.0; n];
    let mut xu = vec![0.0; n];
    problem.variable_bounds(&mut xl, &mut xu);
    let mut gl = vec![0.0; m];
    let mut gu = vec![0.0; m];
    problem.constraint_bounds(&mut gl, &mut gu);
    let mut primal = 0.0f64;
    for i in 0..m {
        primal = primal
            .max(gl[i] - constraints[i])
            .max(constraints[i] - gu[i]);
    }
    for i in 0..n {
        primal = primal.max(xl[i] - x[i]).max(x[i] - xu[i]);
    }
    Solution {
        status,
        objective,
        constraints,
        lambda,
        z_lower,
        z_upper,
        stats: Statistics {
            iterations: history.last().map(|h| h.iter).unwrap_or(0),
            wall_time: start.elapsed(),
            function_evaluation_time: eval_time,
            factorization_time: Duration::ZERO,
            solve_time: Duration::ZERO,
            // IPOPT does not report its factorizations through this interface.
            factorizations: 0,
            hessians_ahead: 0,
            // Not reported through this interface either.
            filter_resets: 0,
            primal_infeasibility: primal,
            dual_infeasibility: f64::NAN,
        },
        history,
        message,
        x,
    }
}
