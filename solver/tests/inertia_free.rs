//! The inertia-free regularization (`Settings::inertia_free`, Chiang & Zavala 2016): the
//! Hock–Schittkowski selection and the pendulum OCP solve with it, and problems with
//! negative curvature along the constraints get a δ_w large enough to turn the step
//! downhill and end at the local minimum on the side of the start.

#[path = "common/lbfgs.rs"]
mod lbfgs;

use solver::collection::dual::Dual;
use solver::collection::optimal_control::Pendulum;
use solver::collection::{hock_schittkowski, DenseProblem};
use solver::{Settings, Solver, Status};

fn inertia_free() -> Settings {
    Settings {
        inertia_free: true,
        ..Settings::default()
    }
}

/// Other local minima reachable from a standard start. The curvature test checks the step,
/// not the matrix, so the path can differ from the inertia-based one and, on a non-convex
/// problem, end in another basin (as HS002, HS016 and HS044 do for IPOPT itself, see the
/// README). HS061 (`min 4x₁² + 2x₂² + 2x₃² − 33x₁ + 16x₂ − 24x₃` s.t. `3x₁ − 2x₂² = 7`,
/// `4x₁ − x₃² = 11`) has one minimum per sign branch of `x₂, x₃`; the published −143.646 is on
/// `x₂ < 0, x₃ > 0`, and the branch `x₂ = +√((3x₁ − 7)/2)`, `x₃ = +√(4x₁ − 11)` has its own
/// interior minimum at `x₁ = 4.291221394`, f = −81.919096095 (a 1-D golden-section search on
/// the branch). With the multifrontal factorization on main the inertia-free path ends there.
const OTHER_LOCAL_MINIMA: &[(&str, f64)] = &[("HS061", -81.919096094627)];

#[test]
fn hock_schittkowski_selection_reaches_published_optima() {
    let solver = Solver::new(inertia_free()).unwrap();
    let problems = hock_schittkowski::all();
    assert!(problems.len() >= 30);
    let close = |f: f64, target: f64| (f - target).abs() / target.abs().max(1.0) <= 1e-6;
    let mut failures = Vec::new();
    let mut published = 0;
    for p in &problems {
        let sol = solver.solve(p, None);
        let other = OTHER_LOCAL_MINIMA
            .iter()
            .any(|&(name, f)| name == p.name && close(sol.objective, f));
        if close(sol.objective, p.optimum) {
            published += 1;
        }
        if !(sol.status == Status::Solved
            && (close(sol.objective, p.optimum) || other)
            && sol.stats.primal_infeasibility <= 1e-6)
        {
            failures.push(format!(
                "{}: {:?} f = {} (expected {}), infeasibility {:e}, {}",
                p.name,
                sol.status,
                sol.objective,
                p.optimum,
                sol.stats.primal_infeasibility,
                sol.message
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(
        published >= problems.len() - OTHER_LOCAL_MINIMA.len(),
        "{published} of {} at the published optimum",
        problems.len()
    );
}

#[test]
fn hs071_in_ipopt_iteration_count() {
    let p = hock_schittkowski::by_name("HS071").unwrap();
    let sol = Solver::new(inertia_free()).unwrap().solve(&p, None);
    assert_eq!(sol.status, Status::Solved);
    assert!(sol.stats.iterations <= 10, "{}", sol.stats.iterations);
    assert!((sol.objective - 17.0140173).abs() < 1e-6);
}

#[test]
fn pendulum_ocp_solves() {
    for steps in [200, 3400] {
        let p = Pendulum::new(steps);
        let sol = Solver::new(inertia_free()).unwrap().solve(&p, None);
        assert_eq!(sol.status, Status::Solved, "{steps} steps: {}", sol.message);
        let reference = Solver::new(Settings::default()).unwrap().solve(&p, None);
        assert_eq!(reference.status, Status::Solved);
        assert!(
            (sol.objective - reference.objective).abs()
                <= 1e-8 * reference.objective.abs().max(1.0),
            "{steps} steps: {} vs inertia-based {}",
            sol.objective,
            reference.objective
        );
        assert!(sol.stats.primal_infeasibility < 1e-8);
        assert!(sol.stats.iterations < 100, "{}", sol.stats.iterations);
    }
}

/// `(x² − 1)² + y²` from `(0.2, 0)`, where `f'' = 12x² − 4 = −3.52`: the Newton step
/// `−f'/f''` heads for the local maximum `x = 0`. The curvature test must perturb the first
/// step by more than 3.52 and the solve must end at the minimum `x = 1`. (From `y ≠ 0` the
/// positive curvature in `y` can outweigh the negative one in `x`: the step is then a
/// descent direction, passes the test, and may end at `x = −1`; the test checks the step,
/// not the matrix.)
#[test]
fn negative_curvature_unconstrained_goes_to_the_near_minimum() {
    let p = DenseProblem {
        name: "double-well",
        x0: vec![0.2, 0.0],
        x_lower: vec![f64::NEG_INFINITY; 2],
        x_upper: vec![f64::INFINITY; 2],
        g_lower: vec![],
        g_upper: vec![],
        objective: |x: &[Dual]| (&(&x[0] * &x[0]) - 1.0).powi(2) + &x[1] * &x[1],
        constraints: |_: &[Dual]| Vec::new(),
        optimum: 0.0,
    };
    let sol = Solver::new(inertia_free()).unwrap().solve(&p, None);
    assert_eq!(sol.status, Status::Solved, "{}", sol.message);
    assert!((sol.x[0] - 1.0).abs() < 1e-6, "x = {:?}", sol.x);
    assert!(sol.x[1].abs() < 1e-6, "x = {:?}", sol.x);
    assert!(sol.objective < 1e-10);
    // history[1] logs the perturbation of the first step.
    let lg_rg = sol.history[1].lg_rg;
    assert!(lg_rg > 3.52f64.log10(), "first δ_w = 10^{lg_rg}");
    // Every accepted step went downhill (the objective is the barrier function here).
    for w in sol.history.windows(2) {
        assert!(w[1].objective <= w[0].objective, "{:?}", sol.history);
    }
}

/// `min 10 x₁x₂  s.t.  x₁ + x₂ = 2,  0 ≤ x ≤ 3` from the infeasible `(1.3, 0.9)`. Along the
/// constraint the objective `10 x₁(2 − x₁)` has curvature −20 (more than the barrier's
/// ≈ 3 at the start): its stationary point `(1, 1)` is a maximum (f = 10), and the local
/// minimum on the start's side is `(2, 0)` with f = 0. The step needs the normal part (the
/// start is infeasible) and a perturbed tangential part.
#[test]
fn negative_curvature_along_the_constraint_goes_to_the_near_minimum() {
    let p = DenseProblem {
        name: "saddle-on-a-line",
        x0: vec![1.3, 0.9],
        x_lower: vec![0.0; 2],
        x_upper: vec![3.0; 2],
        g_lower: vec![2.0],
        g_upper: vec![2.0],
        objective: |x: &[Dual]| 10.0 * (&x[0] * &x[1]),
        constraints: |x: &[Dual]| vec![&x[0] + &x[1]],
        optimum: 0.0,
    };
    for settings in [inertia_free(), Settings::default()] {
        let sol = Solver::new(settings.clone()).unwrap().solve(&p, None);
        let which = if settings.inertia_free {
            "inertia-free"
        } else {
            "inertia-based"
        };
        assert_eq!(sol.status, Status::Solved, "{which}: {}", sol.message);
        assert!(
            (sol.x[0] - 2.0).abs() < 1e-6 && sol.x[1].abs() < 1e-6,
            "{which}: x = {:?}",
            sol.x
        );
        assert!(sol.objective.abs() < 1e-6, "{which}: f = {}", sol.objective);
        // The first step needed a perturbation.
        assert!(
            sol.history[1].lg_rg.is_finite(),
            "{which}: {:?}",
            sol.history[1]
        );
    }
}

#[test]
fn invalid_tolerance_is_rejected() {
    for tol in [f64::NAN, -1e-12, f64::INFINITY] {
        let err = Solver::new(Settings {
            inertia_free: true,
            inertia_free_tol: tol,
            ..Settings::default()
        })
        .err()
        .unwrap_or_else(|| panic!("inertia_free_tol = {tol} accepted"));
        assert_eq!(err.name, "inertia_free_tol");
    }
}

/// The curvature test multiplies with the L-BFGS block too (the Hessian the KKT matrix holds).
#[test]
fn limited_memory_hessian_solves_with_the_option() {
    lbfgs::selection_reaches_the_optima(inertia_free());
}
