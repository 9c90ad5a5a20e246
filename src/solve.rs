//! Solving a jump: one start, or several (the static guess first, then random
//! forward-moving guesses), keeping the best solved one.

use crate::assembly::Nlp;
use crate::config::SolverConfig;
use crate::error::JumpError;
use crate::transcription::Jump;
use solver::{EvalResult, Problem, Settings, Solution, Solver, Status, WarmStart};

/// Relative relaxation of the inequality bounds inside the solver. IPOPT's default 1e-8
/// lets a torque row end at `184 (1 + 1e-8)`, i.e. 1.8e-6 N m over its bound, above the
/// checker's 1e-6; 1e-10 keeps every returned point within 1e-6 of every bound.
pub const BOUND_RELAX_FACTOR: f64 = 1e-10;

/// The solver settings of a run (everything else at the solver's IPOPT-like defaults).
pub fn settings(c: &SolverConfig) -> Settings {
    Settings {
        bound_relax_factor: BOUND_RELAX_FACTOR,
        tol: c.tol,
        max_iter: c.max_iter,
        max_wall_time: c.max_wall_time,
        print_level: c.print_level,
        inertia_free: c.inertia_free,
        parallel_factorization: c.parallel_factorization,
        min_refinement_steps: c.min_refinement_steps,
        ..Settings::default()
    }
}

/// Bound push of a warm start (IPOPT's `warm_start_bound_push`, `_bound_frac` and
/// `_mult_bound_push` alike). Measured with `spinejump bench --warm-recipes` (the rigid sample
/// setup warm-started at a lower torque bound, 180 / 170 N m) with main's solver at f5de643:
/// with `mu_init` 1e-4 a push of 1e-6 takes 30 / 40 iterations (cold 67 / 77), 1e-9 takes
/// 49 / 48 and IPOPT's default 1e-3 takes 39 / 50.
pub const WARM_BOUND_PUSH: f64 = 1e-6;

/// Barrier parameter a warm start begins with. With the push above: 1e-4 takes 30 / 40
/// iterations on the two rigid steps (1e-6: 29 / 92, 1e-3: 43 / 49), and on a step of the
/// hybrid sweep grid (`spinejump bench --sweep-point`: 150 -> 160 N/m) 38 against 55 for 1e-6
/// and 418 cold.
pub const WARM_MU_INIT: f64 = 1e-4;

/// Settings for a primal-dual warm start (IPOPT's usual warm-start recipe): take the
/// multipliers, push the point only slightly into its bounds, start with a small barrier.
pub fn warm_settings(c: &SolverConfig) -> Settings {
    Settings {
        warm_start_init_point: true,
        warm_start_bound_push: WARM_BOUND_PUSH,
        warm_start_bound_frac: WARM_BOUND_PUSH,
        warm_start_mult_bound_push: WARM_BOUND_PUSH,
        mu_init: WARM_MU_INIT,
        ..settings(c)
    }
}

/// The jump NLP started at a given point (so that starts can run side by side).
pub struct StartedAt<'a> {
    pub nlp: &'a Nlp,
    pub x0: &'a [f64],
}

impl Problem for StartedAt<'_> {
    fn num_variables(&self) -> usize {
        self.nlp.num_variables()
    }
    fn num_constraints(&self) -> usize {
        self.nlp.num_constraints()
    }
    fn variable_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.nlp.variable_bounds(lower, upper)
    }
    fn constraint_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        self.nlp.constraint_bounds(lower, upper)
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(self.x0)
    }
    fn objective(&self, x: &[f64]) -> EvalResult<f64> {
        self.nlp.objective(x)
    }
    fn gradient(&self, x: &[f64], grad: &mut [f64]) -> EvalResult {
        self.nlp.gradient(x, grad)
    }
    fn constraints(&self, x: &[f64], c: &mut [f64]) -> EvalResult {
        self.nlp.constraints(x, c)
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.jacobian_structure()
    }
    fn jacobian_values(&self, x: &[f64], values: &mut [f64]) -> EvalResult {
        self.nlp.jacobian_values(x, values)
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.nlp.hessian_structure()
    }
    fn hessian_values(
        &self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> EvalResult {
        self.nlp.hessian_values(x, sigma, lambda, values)
    }
    fn concurrent(&self) -> Option<&(dyn Problem + Sync)> {
        Some(self)
    }
}

/// Where a start came from.
#[derive(Debug, Clone, PartialEq)]
pub enum StartKind {
    Static,
    Random { seed: u64 },
    Warm,
}

impl StartKind {
    pub fn label(&self) -> String {
        match self {
            StartKind::Static => "static".into(),
            StartKind::Random { seed } => format!("random (seed {seed})"),
            StartKind::Warm => "warm start".into(),
        }
    }
}

/// One start's outcome.
#[derive(Debug, Clone)]
pub struct StartResult {
    pub kind: StartKind,
    pub solution: Solution,
    /// Jump distance `D = 2 v_cx v_cz / g` at the returned point (m).
    pub distance: f64,
}

impl Jump {
    /// Jump distance of a decision vector from the torso velocity at takeoff (m).
    pub fn distance(&self, x: &[f64]) -> f64 {
        let n = &self.layout.nodes[self.schedule.n_intervals];
        let q: Vec<f64> = n.q_body.iter().map(|&i| x[i]).collect();
        let qd: Vec<f64> = n.qd_body.iter().map(|&i| x[i]).collect();
        let c = self.geometry.torso(&q, &qd, &self.params);
        2.0 * c[2] * c[3] / self.gravity
    }

    /// Solve from `x0` (and a primal-dual warm start if given).
    pub fn solve_from(&self, solver: &Solver, x0: &[f64], warm: Option<&WarmStart>) -> Solution {
        solver.solve(&StartedAt { nlp: &self.nlp, x0 }, warm)
    }

    /// The starting points of this run's configuration: a warm start if configured, else the
    /// static guess, then `starts - 1` forward-moving guesses
    /// ([`crate::guess::seeded_guess`]) with seeds `seed, seed + 1, ...`.
    pub fn starts(&self) -> Result<Vec<(StartKind, Vec<f64>, Option<WarmStart>)>, JumpError> {
        let g = &self.config.guess;
        let mut out = Vec::new();
        match &g.warm_start {
            Some(dir) => {
                let w = crate::output::read_warm_start(dir, self)?;
                out.push((StartKind::Warm, w.x.clone(), Some(w)));
            }
            None => out.push((StartKind::Static, crate::guess::static_guess(self), None)),
        }
        for i in 1..g.starts {
            let seed = g.seed.wrapping_add(i as u64 - 1);
            out.push((
                StartKind::Random { seed },
                crate::guess::seeded_guess(self, seed),
                None,
            ));
        }
        Ok(out)
    }

    /// Run every start (in parallel) and return them all; see [`best`].
    pub fn solve_all(&self) -> Result<Vec<StartResult>, JumpError> {
        let solver = Solver::new(settings(&self.config.solver))
            .map_err(|e| JumpError::Solver(e.to_string()))?;
        let warm_solver = Solver::new(warm_settings(&self.config.solver))
            .map_err(|e| JumpError::Solver(e.to_string()))?;
        let starts = self.starts()?;
        use rayon::prelude::*;
        Ok(starts
            .into_par_iter()
            .map(|(kind, x0, warm)| {
                let s = if warm.is_some() {
                    &warm_solver
                } else {
                    &solver
                };
                let solution = self.solve_from(s, &x0, warm.as_ref());
                let distance = self.distance(&solution.x);
                StartResult {
                    kind,
                    solution,
                    distance,
                }
            })
            .collect())
    }
}

/// Index of the best start: the farthest solved one, else the farthest of all.
pub fn best(results: &[StartResult]) -> Option<usize> {
    let key = |r: &StartResult| {
        (
            r.solution.status.is_success(),
            if r.distance.is_finite() {
                r.distance
            } else {
                f64::MIN
            },
        )
    };
    (0..results.len()).max_by(|&a, &b| {
        let (ka, kb) = (key(&results[a]), key(&results[b]));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    })
}

/// Whether a status counts as solved.
pub fn solved(status: Status) -> bool {
    status.is_success()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Body;
    use crate::testing::RefModel;

    /// With the reference-physics double: the rigid sample setup solves from the static
    /// guess and the independent checker finds every family satisfied. Slow (about a minute:
    /// the double's Hessian is a finite difference); the generated models are tested in
    /// `tests/jump_*.rs`.
    #[test]
    #[ignore]
    fn rigid_double_solves_and_checks() {
        let mut config = crate::RunConfig::default();
        config.solver.print_level = std::env::var("SJ_PRINT")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(0);
        let jump = Jump::build_with_model(&config, RefModel::new(Body::Rigid)).unwrap();
        let results = jump.solve_all().unwrap();
        let r = &results[best(&results).unwrap()];
        let t = jump.decode(&r.solution.x);
        let check = crate::checker::check(&jump, &t);
        let e = jump.energetics(&t);
        eprintln!(
            "{:?} D = {} it {} {:?}\n{:?}\n{:?}",
            r.solution.status,
            r.distance,
            r.solution.stats.iterations,
            r.solution.stats.wall_time,
            check,
            e.audit
        );
        assert!(r.solution.status.is_success(), "{:?}", r.solution.status);
        assert!(check.max_violation() < 1e-6, "{check:?}");
    }
}
