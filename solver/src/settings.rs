//! Options of the interior-point method, with IPOPT's defaults.
//!
//! Every field is documented with its IPOPT option name where one exists, so a setting can be
//! compared against IPOPT's documentation. [`Settings::validate`] rejects values that would make
//! the algorithm meaningless (e.g. a non-positive tolerance) with a [`SettingsError`].

use crate::linear::LinearSolverKind;

/// How the barrier parameter μ is updated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MuStrategy {
    /// Fiacco–McCormick: μ is decreased only when the barrier subproblem is solved to
    /// `barrier_tol_factor * μ` (IPOPT `mu_strategy monotone`, its default).
    #[default]
    Monotone,
    /// Mehrotra probing: μ is chosen every iteration from an affine-scaling predictor step,
    /// with a fall-back to the monotone rule when the line search struggles
    /// (IPOPT `mu_strategy adaptive`, `mu_oracle probing`).
    Adaptive,
}

/// Where the Hessian of the Lagrangian comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HessianApproximation {
    /// The problem's exact second derivatives (IPOPT `hessian_approximation exact`).
    #[default]
    Exact,
    /// A limited-memory BFGS approximation from the last `history` steps
    /// (IPOPT `hessian_approximation limited-memory`, `limited_memory_max_history` 6).
    LimitedMemory {
        /// Number of stored correction pairs (IPOPT default 6).
        history: usize,
    },
}

/// Fill-reducing ordering used by the sparse LDLᵀ factorization of the KKT matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KktOrdering {
    /// Approximate minimum degree (faer's AMD). Good for general sparse problems.
    #[default]
    Amd,
    /// The order in which the variables and constraints are numbered by the problem (primal
    /// variables first, then slacks, then constraint rows). Good when the problem is
    /// already laid out stage by stage.
    Natural,
}

/// Gradient-based scaling of the objective and constraint rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScalingMethod {
    /// Scale each function so that its gradient at the start point has max-norm at most
    /// `nlp_scaling_max_gradient` (IPOPT `nlp_scaling_method gradient-based`, its default).
    #[default]
    GradientBased,
    /// No scaling.
    None,
}

/// Options of [`crate::Solver`]. `Settings::default()` reproduces IPOPT's defaults.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    // ---------------------------------------------------------------- termination
    /// Desired convergence tolerance on the scaled optimality error (IPOPT `tol`, 1e-8).
    pub tol: f64,
    /// Maximum number of iterations (IPOPT `max_iter`, 3000).
    pub max_iter: usize,
    /// Maximum wall-clock time in seconds (IPOPT `max_wall_time`, 1e20).
    pub max_wall_time: f64,
    /// Absolute tolerance on the unscaled dual infeasibility (IPOPT `dual_inf_tol`, 1).
    pub dual_inf_tol: f64,
    /// Absolute tolerance on the unscaled constraint violation (IPOPT `constr_viol_tol`, 1e-4).
    pub constr_viol_tol: f64,
    /// Absolute tolerance on the unscaled complementarity (IPOPT `compl_inf_tol`, 1e-4).
    pub compl_inf_tol: f64,
    /// Scaling threshold `s_max` of the optimality error (IPOPT's `s_max`, 100).
    pub s_max: f64,
    /// "Acceptable" tolerance on the scaled optimality error (IPOPT `acceptable_tol`, 1e-6).
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterations before stopping (IPOPT `acceptable_iter`, 15;
    /// 0 disables the acceptable test).
    pub acceptable_iter: usize,
    /// Acceptable unscaled dual infeasibility (IPOPT `acceptable_dual_inf_tol`, 1e10).
    pub acceptable_dual_inf_tol: f64,
    /// Acceptable unscaled constraint violation (IPOPT `acceptable_constr_viol_tol`, 1e-2).
    pub acceptable_constr_viol_tol: f64,
    /// Acceptable unscaled complementarity (IPOPT `acceptable_compl_inf_tol`, 1e-2).
    pub acceptable_compl_inf_tol: f64,
    /// Acceptable relative objective change between iterations (IPOPT
    /// `acceptable_obj_change_tol`, 1e20).
    pub acceptable_obj_change_tol: f64,
    /// Iterates with a max-norm above this are declared diverging (IPOPT
    /// `diverging_iterates_tol`, 1e20).
    pub diverging_iterates_tol: f64,

    // ---------------------------------------------------------------- output
    /// 0: silent; 1–4: a summary at the end; 5 or more: an IPOPT-style line per iteration,
    /// on stderr (IPOPT `print_level`; IPOPT's default is 5, ours is silent for library use).
    pub print_level: u8,

    // ---------------------------------------------------------------- barrier parameter
    /// Initial barrier parameter (IPOPT `mu_init`, 0.1).
    pub mu_init: f64,
    /// Lower bound on μ (IPOPT `mu_min`, 1e-11).
    pub mu_min: f64,
    /// Update rule for μ (IPOPT `mu_strategy`, monotone).
    pub mu_strategy: MuStrategy,
    /// κ_ε: the barrier subproblem is solved when its error is below κ_ε μ (IPOPT
    /// `barrier_tol_factor`, 10).
    pub barrier_tol_factor: f64,
    /// κ_μ: linear decrease factor of μ (IPOPT `mu_linear_decrease_factor`, 0.2).
    pub mu_linear_decrease_factor: f64,
    /// θ_μ: superlinear decrease power of μ (IPOPT `mu_superlinear_decrease_power`, 1.5).
    pub mu_superlinear_decrease_power: f64,
    /// τ_min: lower bound of the fraction-to-the-boundary parameter τ = max(τ_min, 1 − μ)
    /// (IPOPT `tau_min`, 0.99).
    pub tau_min: f64,

    // ---------------------------------------------------------------- initialization
    /// κ₁: absolute push of the start point into the variable bounds (IPOPT `bound_push`, 1e-2).
    pub bound_push: f64,
    /// κ₂: relative push into the variable bounds (IPOPT `bound_frac`, 1e-2).
    pub bound_frac: f64,
    /// Absolute push of the slacks into the constraint bounds (IPOPT `slack_bound_push`, 1e-2).
    pub slack_bound_push: f64,
    /// Relative push of the slacks (IPOPT `slack_bound_frac`, 1e-2).
    pub slack_bound_frac: f64,
    /// Relative relaxation of all bounds, `x_L -= factor * max(1, |x_L|)` (IPOPT
    /// `bound_relax_factor`, 1e-8). Not applied to fixed variables or equality constraints.
    pub bound_relax_factor: f64,
    /// Initial value of the bound multipliers (IPOPT `bound_mult_init_val`, 1).
    pub bound_mult_init_val: f64,
    /// Least-squares constraint multipliers larger than this are discarded and set to 0
    /// (IPOPT `constr_mult_init_max`, 1000).
    pub constr_mult_init_max: f64,
    /// Scaling of objective and constraints (IPOPT `nlp_scaling_method`, gradient-based).
    pub nlp_scaling_method: ScalingMethod,
    /// Target max-norm of the scaled gradients (IPOPT `nlp_scaling_max_gradient`, 100).
    pub nlp_scaling_max_gradient: f64,
    /// Smallest scaling factor (IPOPT `nlp_scaling_min_value`, 1e-8).
    pub nlp_scaling_min_value: f64,
    /// Whether a [`crate::WarmStart`]'s multipliers are used (IPOPT `warm_start_init_point`,
    /// default false: only the warm start's `x` is used, the multipliers start as in a cold
    /// start). When true, its `lambda`, `z_lower`, `z_upper` are taken.
    pub warm_start_init_point: bool,
    /// Absolute push of a warm-start point into the bounds (IPOPT `warm_start_bound_push`, 1e-3).
    pub warm_start_bound_push: f64,
    /// Relative push of a warm-start point into the bounds (IPOPT `warm_start_bound_frac`, 1e-3).
    pub warm_start_bound_frac: f64,
    /// Lower limit of warm-start bound multipliers (IPOPT `warm_start_mult_bound_push`, 1e-3).
    pub warm_start_mult_bound_push: f64,

    // ---------------------------------------------------------------- barrier details
    /// κ_d: weight of the linear damping term for variables bounded on one side only
    /// (IPOPT `kappa_d`, 1e-5).
    pub kappa_d: f64,
    /// κ_Σ: bound multipliers are kept within [μ/(κ_Σ s), κ_Σ μ/s] (IPOPT `kappa_sigma`, 1e10).
    pub kappa_sigma: f64,

    // ---------------------------------------------------------------- filter line search
    /// θ_max = `theta_max_fact` · max(1, θ(x₀)) (IPOPT `theta_max_fact`, 1e4).
    pub theta_max_fact: f64,
    /// θ_min = `theta_min_fact` · max(1, θ(x₀)) (IPOPT `theta_min_fact`, 1e-4).
    pub theta_min_fact: f64,
    /// η_φ: Armijo relaxation (IPOPT `eta_phi`, 1e-8).
    pub eta_phi: f64,
    /// δ: multiplier of the switching condition (IPOPT `delta`, 1).
    pub delta: f64,
    /// s_φ: exponent of the objective in the switching condition (IPOPT `s_phi`, 2.3).
    pub s_phi: f64,
    /// s_θ: exponent of the infeasibility in the switching condition (IPOPT `s_theta`, 1.1).
    pub s_theta: f64,
    /// γ_φ: filter margin in the barrier objective (IPOPT `gamma_phi`, 1e-8).
    pub gamma_phi: f64,
    /// γ_θ: filter margin in the infeasibility (IPOPT `gamma_theta`, 1e-5).
    pub gamma_theta: f64,
    /// Safety factor of the minimal step size α_min (IPOPT `alpha_min_frac`, 0.05).
    pub alpha_min_frac: f64,
    /// Backtracking factor (IPOPT `alpha_red_factor`, 0.5).
    pub alpha_red_factor: f64,
    /// Maximum number of second-order corrections per iteration (IPOPT `max_soc`, 4).
    pub max_soc: usize,
    /// κ_soc: required infeasibility decrease of consecutive corrections (IPOPT `kappa_soc`,
    /// 0.99).
    pub kappa_soc: f64,
    /// Reject trial points whose barrier objective grows by more than this many orders of
    /// magnitude (IPOPT `obj_max_inc`, 5).
    pub obj_max_inc: f64,
    /// The soft restoration phase (IPOPT `soft_resto_pderror_reduction_factor`): when the
    /// backtracking line search fails, the step cut only by the fraction to the boundary (one
    /// length for primal and dual variables) is taken if the filter accepts it or it reduces
    /// the primal-dual error of the barrier problem by this factor, before the restoration
    /// phase proper is tried. Default 0, off, where IPOPT's is 0.9999: measured on the jump's
    /// multi-starts it sent two of the paper spring's four starts to worse optima and one
    /// hybrid start from 84 to 294 iterations, and HS065 from 27 to 31 (solver/README).
    pub soft_resto_pderror_reduction_factor: f64,
    /// Iterations in the soft restoration phase before the restoration phase proper
    /// (IPOPT `max_soft_resto_iters`, 10).
    pub max_soft_resto_iters: usize,
    /// The filter reset (IPOPT `filter_reset_trigger`, 5): when in this many consecutive
    /// iterations the last trial point the line search rejected was rejected by the filter
    /// alone (it made enough progress against the current point), the filter is cleared, at
    /// most [`Settings::max_filter_resets`] times per phase. Entries from a region the
    /// iterates have left (before a restoration phase, say) then stop blocking the way back:
    /// the revolute-spine jump creeps for 1 700 iterations without it.
    pub filter_reset_trigger: usize,
    /// Most filter resets per phase (IPOPT `max_filter_resets`, 5; 0 turns them off).
    pub max_filter_resets: usize,

    // ---------------------------------------------------------------- restoration phase
    /// κ_resto: the restoration phase returns once the infeasibility fell below this fraction
    /// of its value at entry (IPOPT `required_infeasibility_reduction`, 0.9).
    pub required_infeasibility_reduction: f64,
    /// ρ: penalty weight of the elastic variables in the restoration problem (IPOPT
    /// `resto_penalty_parameter`, 1000).
    pub resto_penalty_parameter: f64,
    /// Bound multipliers larger than this after restoration are reset to 1 (IPOPT
    /// `bound_mult_reset_threshold`, 1000).
    pub bound_mult_reset_threshold: f64,

    // ---------------------------------------------------------------- inertia correction
    /// δ̄_w⁰: first trial Hessian perturbation (IPOPT `first_hessian_perturbation`, 1e-4).
    pub first_hessian_perturbation: f64,
    /// δ_w^min (IPOPT `min_hessian_perturbation`, 1e-20).
    pub min_hessian_perturbation: f64,
    /// δ_w^max: larger perturbations are a failure (IPOPT `max_hessian_perturbation`, 1e20).
    pub max_hessian_perturbation: f64,
    /// κ̄_w⁺: increase factor when no earlier perturbation is known
    /// (IPOPT `perturb_inc_fact_first`, 100).
    pub perturb_inc_fact_first: f64,
    /// κ_w⁺: increase factor (IPOPT `perturb_inc_fact`, 8).
    pub perturb_inc_fact: f64,
    /// κ_w⁻: decrease factor (IPOPT `perturb_dec_fact`, 1/3).
    pub perturb_dec_fact: f64,
    /// δ̄_c: constraint regularization δ_c = δ̄_c μ^κ_c when the Jacobian looks rank
    /// deficient (IPOPT `jacobian_regularization_value`, 1e-8).
    pub jacobian_regularization_value: f64,
    /// κ_c (IPOPT `jacobian_regularization_exponent`, 0.25).
    pub jacobian_regularization_exponent: f64,
    /// Inertia-free regularization (Chiang & Zavala 2016, "An inertia-free filter line-search
    /// algorithm for large-scale nonlinear programming"; MadNLP's `InertiaFree`, HiOp's
    /// inertia-free mode). When true, the inertia reported by the factorization is ignored:
    /// a step of the regularized KKT system is accepted when its tangential component `t`
    /// (full step minus the normal step `n` that solves the system with right-hand side
    /// `(0, −c)`) satisfies the curvature test
    /// `tᵀ(W + Σ + δ_w I)t + max(tᵀ(W + Σ + δ_w I)n − ∇φᵀn, 0) ≥ inertia_free_tol · tᵀt`,
    /// with `∇φ` the gradient of the barrier Lagrangian; otherwise δ_w is raised with the
    /// factors above. A singular factorization gets δ_c first, as in IPOPT. Costs one extra
    /// triangular solve per trial. Default false: IPOPT's inertia-based correction.
    pub inertia_free: bool,
    /// κ of the inertia-free curvature test (dimensionless: curvature per squared step
    /// length). MadNLP's `inertia_free_tol` default 0: any non-negative curvature passes.
    pub inertia_free_tol: f64,

    // ---------------------------------------------------------------- linear algebra
    /// Fill-reducing ordering of the KKT matrix (AMD).
    pub kkt_ordering: KktOrdering,
    /// The sparse symmetric indefinite factorization of the KKT matrix (the project's
    /// multifrontal LDLᵀ with threshold pivoting on the equilibrated matrix,
    /// [`LinearSolverKind::Multifrontal`]; see `solver/README.md` for the measurements).
    pub linear_solver: LinearSolverKind,
    /// Let the multifrontal factorization run the two independent parts of its assembly
    /// tree on this thread and a second one that spins between jobs, when the machine has
    /// a spare core and the solve does not run inside a job of a rayon pool with several
    /// threads (a sweep or multi-start already keeps the cores busy). The equilibration in
    /// front of the factorization is split the same way, and between factorizations the same
    /// thread evaluates the trial point's Hessian and constraints for problems that allow it
    /// ([`crate::Problem::concurrent`]). Every result is bit-identical either way. Default true.
    pub parallel_factorization: bool,
    /// Minimum number of iterative refinement steps per solve (IPOPT `min_refinement_steps`, 1).
    pub min_refinement_steps: usize,
    /// Maximum number of iterative refinement steps per solve (IPOPT `max_refinement_steps`,
    /// 10).
    pub max_refinement_steps: usize,
    /// Refinement stops once the relative residual is below this (IPOPT `residual_ratio_max`,
    /// 1e-10).
    pub residual_ratio_max: f64,

    // ---------------------------------------------------------------- Hessian
    /// Exact or limited-memory Hessian (IPOPT `hessian_approximation`, exact).
    pub hessian_approximation: HessianApproximation,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tol: 1e-8,
            max_iter: 3000,
            max_wall_time: 1e20,
            dual_inf_tol: 1.0,
            constr_viol_tol: 1e-4,
            compl_inf_tol: 1e-4,
            s_max: 100.0,
            acceptable_tol: 1e-6,
            acceptable_iter: 15,
            acceptable_dual_inf_tol: 1e10,
            acceptable_constr_viol_tol: 1e-2,
            acceptable_compl_inf_tol: 1e-2,
            acceptable_obj_change_tol: 1e20,
            diverging_iterates_tol: 1e20,
            print_level: 0,
            mu_init: 0.1,
            mu_min: 1e-11,
            mu_strategy: MuStrategy::Monotone,
            barrier_tol_factor: 10.0,
            mu_linear_decrease_factor: 0.2,
            mu_superlinear_decrease_power: 1.5,
            tau_min: 0.99,
            bound_push: 1e-2,
            bound_frac: 1e-2,
            slack_bound_push: 1e-2,
            slack_bound_frac: 1e-2,
            bound_relax_factor: 1e-8,
            bound_mult_init_val: 1.0,
            constr_mult_init_max: 1e3,
            nlp_scaling_method: ScalingMethod::GradientBased,
            nlp_scaling_max_gradient: 100.0,
            nlp_scaling_min_value: 1e-8,
            warm_start_init_point: false,
            warm_start_bound_push: 1e-3,
            warm_start_bound_frac: 1e-3,
            warm_start_mult_bound_push: 1e-3,
            kappa_d: 1e-5,
            kappa_sigma: 1e10,
            theta_max_fact: 1e4,
            theta_min_fact: 1e-4,
            eta_phi: 1e-8,
            delta: 1.0,
            s_phi: 2.3,
            s_theta: 1.1,
            gamma_phi: 1e-8,
            gamma_theta: 1e-5,
            alpha_min_frac: 0.05,
            alpha_red_factor: 0.5,
            max_soc: 4,
            kappa_soc: 0.99,
            obj_max_inc: 5.0,
            soft_resto_pderror_reduction_factor: 0.0,
            max_soft_resto_iters: 10,
            filter_reset_trigger: 5,
            max_filter_resets: 5,
            required_infeasibility_reduction: 0.9,
            resto_penalty_parameter: 1000.0,
            bound_mult_reset_threshold: 1000.0,
            first_hessian_perturbation: 1e-4,
            min_hessian_perturbation: 1e-20,
            max_hessian_perturbation: 1e20,
            perturb_inc_fact_first: 100.0,
            perturb_inc_fact: 8.0,
            perturb_dec_fact: 1.0 / 3.0,
            jacobian_regularization_value: 1e-8,
            jacobian_regularization_exponent: 0.25,
            inertia_free: false,
            inertia_free_tol: 0.0,
            kkt_ordering: KktOrdering::Amd,
            linear_solver: LinearSolverKind::Multifrontal,
            parallel_factorization: true,
            min_refinement_steps: 1,
            max_refinement_steps: 10,
            residual_ratio_max: 1e-10,
            hessian_approximation: HessianApproximation::Exact,
        }
    }
}

/// A setting is out of its meaningful range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid setting `{name}` = {value}: {requirement}")]
pub struct SettingsError {
    /// The field name in [`Settings`].
    pub name: &'static str,
    /// The offending value, printed.
    pub value: String,
    /// What the value must satisfy.
    pub requirement: &'static str,
}

impl Settings {
    /// Checks every field; the first violation is returned.
    pub fn validate(&self) -> Result<(), SettingsError> {
        fn check(
            name: &'static str,
            value: f64,
            ok: bool,
            requirement: &'static str,
        ) -> Result<(), SettingsError> {
            if ok && !value.is_nan() {
                Ok(())
            } else {
                Err(SettingsError {
                    name,
                    value: format!("{value}"),
                    requirement,
                })
            }
        }
        let positive = "must be finite and > 0";
        let open01 = "must lie in (0, 1)";
        let nonneg = "must be >= 0";
        let s = self;
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let in01 = |v: f64| v > 0.0 && v < 1.0;
        check("tol", s.tol, pos(s.tol), positive)?;
        check(
            "max_wall_time",
            s.max_wall_time,
            s.max_wall_time > 0.0,
            "must be > 0",
        )?;
        check(
            "dual_inf_tol",
            s.dual_inf_tol,
            pos(s.dual_inf_tol),
            positive,
        )?;
        check(
            "constr_viol_tol",
            s.constr_viol_tol,
            pos(s.constr_viol_tol),
            positive,
        )?;
        check(
            "compl_inf_tol",
            s.compl_inf_tol,
            pos(s.compl_inf_tol),
            positive,
        )?;
        check(
            "s_max",
            s.s_max,
            s.s_max.is_finite() && s.s_max >= 1.0,
            "must be finite and >= 1",
        )?;
        check(
            "acceptable_tol",
            s.acceptable_tol,
            pos(s.acceptable_tol),
            positive,
        )?;
        check(
            "acceptable_dual_inf_tol",
            s.acceptable_dual_inf_tol,
            s.acceptable_dual_inf_tol > 0.0,
            positive,
        )?;
        check(
            "acceptable_constr_viol_tol",
            s.acceptable_constr_viol_tol,
            s.acceptable_constr_viol_tol > 0.0,
            positive,
        )?;
        check(
            "acceptable_compl_inf_tol",
            s.acceptable_compl_inf_tol,
            s.acceptable_compl_inf_tol > 0.0,
            positive,
        )?;
        check(
            "acceptable_obj_change_tol",
            s.acceptable_obj_change_tol,
            s.acceptable_obj_change_tol >= 0.0,
            nonneg,
        )?;
        check(
            "diverging_iterates_tol",
            s.diverging_iterates_tol,
            s.diverging_iterates_tol > 0.0,
            "must be > 0",
        )?;
        check("mu_init", s.mu_init, pos(s.mu_init), positive)?;
        check(
            "mu_min",
            s.mu_min,
            pos(s.mu_min) && s.mu_min <= s.mu_init,
            "must be > 0 and <= mu_init",
        )?;
        check(
            "barrier_tol_factor",
            s.barrier_tol_factor,
            pos(s.barrier_tol_factor),
            positive,
        )?;
        check(
            "mu_linear_decrease_factor",
            s.mu_linear_decrease_factor,
            in01(s.mu_linear_decrease_factor),
            open01,
        )?;
        check(
            "mu_superlinear_decrease_power",
            s.mu_superlinear_decrease_power,
            s.mu_superlinear_decrease_power > 1.0 && s.mu_superlinear_decrease_power < 2.0,
            "must lie in (1, 2)",
        )?;
        check("tau_min", s.tau_min, in01(s.tau_min), open01)?;
        check("bound_push", s.bound_push, pos(s.bound_push), positive)?;
        check(
            "bound_frac",
            s.bound_frac,
            s.bound_frac > 0.0 && s.bound_frac <= 0.5,
            "must lie in (0, 0.5]",
        )?;
        check(
            "slack_bound_push",
            s.slack_bound_push,
            pos(s.slack_bound_push),
            positive,
        )?;
        check(
            "slack_bound_frac",
            s.slack_bound_frac,
            s.slack_bound_frac > 0.0 && s.slack_bound_frac <= 0.5,
            "must lie in (0, 0.5]",
        )?;
        check(
            "bound_relax_factor",
            s.bound_relax_factor,
            s.bound_relax_factor.is_finite() && s.bound_relax_factor >= 0.0,
            nonneg,
        )?;
        check(
            "bound_mult_init_val",
            s.bound_mult_init_val,
            pos(s.bound_mult_init_val),
            positive,
        )?;
        check(
            "constr_mult_init_max",
            s.constr_mult_init_max,
            s.constr_mult_init_max >= 0.0,
            nonneg,
        )?;
        check(
            "nlp_scaling_max_gradient",
            s.nlp_scaling_max_gradient,
            pos(s.nlp_scaling_max_gradient),
            positive,
        )?;
        check(
            "nlp_scaling_min_value",
            s.nlp_scaling_min_value,
            pos(s.nlp_scaling_min_value) && s.nlp_scaling_min_value <= 1.0,
            "must lie in (0, 1]",
        )?;
        check(
            "warm_start_bound_push",
            s.warm_start_bound_push,
            pos(s.warm_start_bound_push),
            positive,
        )?;
        check(
            "warm_start_bound_frac",
            s.warm_start_bound_frac,
            s.warm_start_bound_frac > 0.0 && s.warm_start_bound_frac <= 0.5,
            "must lie in (0, 0.5]",
        )?;
        check(
            "warm_start_mult_bound_push",
            s.warm_start_mult_bound_push,
            pos(s.warm_start_mult_bound_push),
            positive,
        )?;
        check(
            "kappa_d",
            s.kappa_d,
            s.kappa_d.is_finite() && s.kappa_d >= 0.0,
            nonneg,
        )?;
        check(
            "kappa_sigma",
            s.kappa_sigma,
            s.kappa_sigma >= 1.0,
            "must be >= 1",
        )?;
        check(
            "theta_max_fact",
            s.theta_max_fact,
            pos(s.theta_max_fact),
            positive,
        )?;
        check(
            "theta_min_fact",
            s.theta_min_fact,
            pos(s.theta_min_fact) && s.theta_min_fact < s.theta_max_fact,
            "must be > 0 and < theta_max_fact",
        )?;
        check(
            "eta_phi",
            s.eta_phi,
            in01(s.eta_phi) && s.eta_phi < 0.5,
            "must lie in (0, 0.5)",
        )?;
        check("delta", s.delta, pos(s.delta), positive)?;
        check("s_phi", s.s_phi, s.s_phi > 1.0, "must be > 1")?;
        check("s_theta", s.s_theta, s.s_theta > 1.0, "must be > 1")?;
        check("gamma_phi", s.gamma_phi, in01(s.gamma_phi), open01)?;
        check("gamma_theta", s.gamma_theta, in01(s.gamma_theta), open01)?;
        check(
            "alpha_min_frac",
            s.alpha_min_frac,
            in01(s.alpha_min_frac),
            open01,
        )?;
        check(
            "alpha_red_factor",
            s.alpha_red_factor,
            in01(s.alpha_red_factor),
            open01,
        )?;
        check("kappa_soc", s.kappa_soc, pos(s.kappa_soc), positive)?;
        check(
            "obj_max_inc",
            s.obj_max_inc,
            s.obj_max_inc > 1.0,
            "must be > 1",
        )?;
        check(
            "soft_resto_pderror_reduction_factor",
            s.soft_resto_pderror_reduction_factor,
            s.soft_resto_pderror_reduction_factor >= 0.0
                && s.soft_resto_pderror_reduction_factor < 1.0,
            "must lie in [0, 1)",
        )?;
        check(
            "required_infeasibility_reduction",
            s.required_infeasibility_reduction,
            s.required_infeasibility_reduction >= 0.0 && s.required_infeasibility_reduction < 1.0,
            "must lie in [0, 1)",
        )?;
        check(
            "resto_penalty_parameter",
            s.resto_penalty_parameter,
            pos(s.resto_penalty_parameter),
            positive,
        )?;
        check(
            "bound_mult_reset_threshold",
            s.bound_mult_reset_threshold,
            s.bound_mult_reset_threshold >= 0.0,
            nonneg,
        )?;
        check(
            "first_hessian_perturbation",
            s.first_hessian_perturbation,
            pos(s.first_hessian_perturbation),
            positive,
        )?;
        check(
            "min_hessian_perturbation",
            s.min_hessian_perturbation,
            s.min_hessian_perturbation >= 0.0
                && s.min_hessian_perturbation <= s.first_hessian_perturbation,
            "must be >= 0 and <= first_hessian_perturbation",
        )?;
        check(
            "max_hessian_perturbation",
            s.max_hessian_perturbation,
            s.max_hessian_perturbation > s.first_hessian_perturbation,
            "must be > first_hessian_perturbation",
        )?;
        check(
            "perturb_inc_fact_first",
            s.perturb_inc_fact_first,
            s.perturb_inc_fact_first > 1.0,
            "must be > 1",
        )?;
        check(
            "perturb_inc_fact",
            s.perturb_inc_fact,
            s.perturb_inc_fact > 1.0,
            "must be > 1",
        )?;
        check(
            "perturb_dec_fact",
            s.perturb_dec_fact,
            in01(s.perturb_dec_fact),
            open01,
        )?;
        check(
            "jacobian_regularization_value",
            s.jacobian_regularization_value,
            s.jacobian_regularization_value > 0.0 && s.jacobian_regularization_value.is_finite(),
            positive,
        )?;
        check(
            "jacobian_regularization_exponent",
            s.jacobian_regularization_exponent,
            s.jacobian_regularization_exponent >= 0.0,
            nonneg,
        )?;
        check(
            "inertia_free_tol",
            s.inertia_free_tol,
            s.inertia_free_tol.is_finite() && s.inertia_free_tol >= 0.0,
            "must be finite and >= 0",
        )?;
        check(
            "residual_ratio_max",
            s.residual_ratio_max,
            in01(s.residual_ratio_max),
            open01,
        )?;
        if s.min_refinement_steps > s.max_refinement_steps {
            return Err(SettingsError {
                name: "min_refinement_steps",
                value: s.min_refinement_steps.to_string(),
                requirement: "must be <= max_refinement_steps",
            });
        }
        if s.filter_reset_trigger == 0 {
            return Err(SettingsError {
                name: "filter_reset_trigger",
                value: "0".into(),
                requirement: "must be >= 1 (turn the reset off with max_filter_resets = 0)",
            });
        }
        if let HessianApproximation::LimitedMemory { history } = s.hessian_approximation {
            if history == 0 {
                return Err(SettingsError {
                    name: "hessian_approximation",
                    value: "LimitedMemory { history: 0 }".into(),
                    requirement: "history must be >= 1",
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        Settings::default().validate().unwrap();
    }

    #[test]
    fn rejects_nonpositive_tolerance() {
        let s = Settings {
            tol: 0.0,
            ..Settings::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "tol");
        let s = Settings {
            mu_init: f64::NAN,
            ..Settings::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "mu_init");
        let s = Settings {
            hessian_approximation: HessianApproximation::LimitedMemory { history: 0 },
            ..Settings::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "hessian_approximation");
        let s = Settings {
            inertia_free_tol: -1e-8,
            ..Settings::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "inertia_free_tol");
        let s = Settings {
            filter_reset_trigger: 0,
            ..Settings::default()
        };
        assert_eq!(s.validate().unwrap_err().name, "filter_reset_trigger");
        let s = Settings {
            max_filter_resets: 0,
            ..Settings::default()
        };
        s.validate().unwrap();
    }
}
