//! `spinejump bench`: wall time of the sample setup from the static guess, with the solver's
//! split between function evaluation, factorization and the rest, and the same solves on one
//! thread (`parallel_factorization = false`: neither the factorization's second thread nor
//! the Hessian and constraints evaluated beside on it) as the baseline of its two threads; with `--vs-ipopt` (cargo
//! feature `ipopt`) the identical NLP from the identical start solved by IPOPT beside it;
//! with `--sweep-point` where the time of a warm-started sweep point goes; with
//! `--warm-recipes` what the warm-start options buy where the solver converges.

use crate::config::RunConfig;
use crate::error::JumpError;
use crate::transcription::Jump;
use solver::{Settings, Solution, Solver};
use std::fmt::Write as _;
use std::time::Instant;

/// One solver's measurements on one model (medians over the repetitions, seconds).
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    pub status: String,
    pub iterations: usize,
    /// KKT factorizations (0 where the solver does not report them, as IPOPT's adapter).
    pub factorizations: usize,
    pub wall: f64,
    /// The fastest repetition's wall time: on a shared machine the least disturbed one.
    pub wall_best: f64,
    /// Time in the NLP's callbacks.
    pub evaluation: f64,
    /// Time in the KKT factorization and solves (0 where the solver does not report it, as
    /// IPOPT's adapter; its rows do not print it).
    pub factorization: f64,
    /// The part of `factorization` spent in solves with the factors (0 likewise).
    pub solves: f64,
    /// The paper's objective at the returned point, `-v_cx v_cz` (m^2/s^2), whatever form
    /// ([`crate::config::ObjectiveForm`]) the solver minimized.
    pub objective: f64,
    /// Jump distance at the returned point (m).
    pub distance: f64,
}

/// Measurements of one model.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    pub model: String,
    /// Building the NLP and the static guess (s).
    pub setup: f64,
    pub ours: Timing,
    /// The same solves on one thread (`parallel_factorization = false`: no parallel subtree
    /// tasks, no Hessian and constraints evaluated beside): the baseline of the second thread, measured in the
    /// same run.
    pub one_thread: Timing,
    /// IPOPT on the same NLP and start (only with `--vs-ipopt`).
    pub ipopt: Option<Timing>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Solve `repeat` times with `solve` and keep the medians of the timers.
fn time(jump: &Jump, repeat: usize, solve: impl Fn() -> Solution) -> Timing {
    let (mut wall, mut eval, mut fact, mut solves) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..repeat.max(1) {
        let s = solve();
        wall.push(s.stats.wall_time.as_secs_f64());
        eval.push(s.stats.function_evaluation_time.as_secs_f64());
        fact.push(s.stats.factorization_time.as_secs_f64());
        solves.push(s.stats.solve_time.as_secs_f64());
        last = Some(s);
    }
    let s = last.expect("at least one repetition");
    Timing {
        status: format!("{:?}", s.status),
        iterations: s.stats.iterations,
        factorizations: s.stats.factorizations,
        wall_best: wall.iter().copied().fold(f64::INFINITY, f64::min),
        wall: median(wall),
        evaluation: median(eval),
        factorization: median(fact),
        solves: median(solves),
        objective: -s.x[jump.layout.vx] * s.x[jump.layout.vz],
        distance: jump.distance(&s.x),
    }
}

/// IPOPT on the jump NLP from `x0` with the run's settings.
#[cfg(feature = "ipopt")]
fn ipopt_solve(jump: &Jump, x0: &[f64], settings: &Settings) -> Solution {
    solver::ipopt::solve_with_ipopt(&crate::solve::StartedAt { nlp: &jump.nlp, x0 }, settings)
}

#[cfg(not(feature = "ipopt"))]
fn ipopt_solve(_: &Jump, _: &[f64], _: &Settings) -> Solution {
    unreachable!("measure refuses --vs-ipopt without the ipopt feature")
}

/// Whether this build can compare against IPOPT (cargo feature `ipopt`).
pub const WITH_IPOPT: bool = cfg!(feature = "ipopt");

/// Time the rigid and hybrid sample setups of `base` (`repeat` solves each, medians), and
/// IPOPT on the same NLP from the same static guess if `vs_ipopt`.
pub fn measure(
    base: &RunConfig,
    repeat: usize,
    vs_ipopt: bool,
) -> Result<Vec<BenchRow>, JumpError> {
    if vs_ipopt && !WITH_IPOPT {
        return Err(JumpError::Solver(
            "--vs-ipopt: this binary was built without IPOPT; rebuild with \
             `IPOPT_NO_PKG_CONFIG=1 cargo build --release --features ipopt` \
             (needs coinor-libipopt-dev)"
                .into(),
        ));
    }
    let mut rows = Vec::new();
    for model in ["rigid", "hybrid"] {
        let mut c = base.clone();
        c.model = model.into();
        c.guess.starts = 1;
        c.guess.warm_start = None;
        let t0 = Instant::now();
        let jump = Jump::build(&c)?;
        let x0 = crate::guess::static_guess(&jump);
        let setup = t0.elapsed().as_secs_f64();
        let settings = crate::solve::settings(&c.solver);
        let solver = Solver::new(settings.clone()).map_err(|e| JumpError::Solver(e.to_string()))?;
        let ours = time(&jump, repeat, || jump.solve_from(&solver, &x0, None));
        let sequential = Settings {
            parallel_factorization: false,
            ..settings.clone()
        };
        let sequential = Solver::new(sequential).map_err(|e| JumpError::Solver(e.to_string()))?;
        let one_thread = time(&jump, repeat, || jump.solve_from(&sequential, &x0, None));
        let ipopt = vs_ipopt.then(|| time(&jump, repeat, || ipopt_solve(&jump, &x0, &settings)));
        rows.push(BenchRow {
            model: model.into(),
            setup,
            ours,
            one_thread,
            ipopt,
        });
    }
    Ok(rows)
}

/// Run the benchmark and format its table, headed by the machine it ran on (timings differ
/// between machines by factors, so a figure is only worth its machine) and followed by the
/// host check before and after it (how undisturbed the core was).
pub fn run(base: &RunConfig, repeat: usize, vs_ipopt: bool) -> Result<String, JumpError> {
    let before = host_check_beside();
    let rows = measure(base, repeat, vs_ipopt)?;
    let after = host_check_beside();
    Ok(format!(
        "{}\n{}\nhost check before the solves: {before}\nhost check after the solves:  {after}\n",
        machine(),
        format_rows(&rows, repeat)
    ))
}

/// Timings of a fixed arithmetic load: the best and the median of [`HOST_CHECK_RUNS`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HostCheck {
    pub best_ms: f64,
    pub median_ms: f64,
}

/// Runs of the host check's load.
pub const HOST_CHECK_RUNS: usize = 40;

/// Times a throughput-bound load that lives in a 256 KB second-level cache (eighty
/// vectorizable multiply-add sweeps over 32 768 `f64`, about a millisecond),
/// [`HOST_CHECK_RUNS`] times. On a shared virtual machine such a load slows down when the
/// host runs something else on the same physical core (a latency-bound loop hardly does).
/// Measured on the 2026-12-17 machine (`spinejump bench`, thirteen runs): 0.43–0.45 ms at
/// best in some runs and 0.84–1.09 ms in others, each steady over its 40 repetitions, so the
/// host's other load comes and goes in phases longer than a solve, and the same binary's
/// benchmark figures move with it; the factorization's dense kernels are loads of this kind.
/// Printed before and after the solves, it says which phase a benchmark ran in.
pub fn host_check() -> HostCheck {
    let mut data = vec![1.0f64; 32 * 1024];
    let mut times: Vec<f64> = (0..HOST_CHECK_RUNS)
        .map(|_| {
            let t = std::time::Instant::now();
            for _ in 0..80 {
                for v in data.iter_mut() {
                    *v = *v * 0.999 + 0.001;
                }
            }
            std::hint::black_box(&data);
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    HostCheck {
        best_ms: times[0],
        median_ms: times[times.len() / 2],
    }
}

/// The host check on this thread and, at the same time, on a second one (if the machine has
/// a second CPU): the two-thread factorization needs both CPUs, and on a shared virtual
/// machine the host can slow either down alone. On the 2026-12-17 machine three
/// `spinejump bench --vs-ipopt` runs whose one-thread check was undisturbed (0.42–0.45 ms at
/// best) had two-thread solves at 0.65–1.18 × their one-thread time; with this check, in
/// four runs, the two threads loaded at once had medians of 0.79–1.09 ms, and a scratch
/// program timing the load on two threads at once found one at 0.50–0.52 ms and the other
/// at 0.92–1.06 ms in the same second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HostChecks {
    pub this_thread: HostCheck,
    pub second_thread: Option<HostCheck>,
}

/// [`host_check`] on this thread and on a second thread started at the same moment.
pub fn host_check_beside() -> HostChecks {
    let two_cpus = std::thread::available_parallelism().is_ok_and(|n| n.get() > 1);
    if !two_cpus {
        return HostChecks {
            this_thread: host_check(),
            second_thread: None,
        };
    }
    let start = std::sync::Barrier::new(2);
    std::thread::scope(|scope| {
        let second = scope.spawn(|| {
            start.wait();
            host_check()
        });
        start.wait();
        let this_thread = host_check();
        HostChecks {
            this_thread,
            // (The load cannot panic; a failed spawn would have panicked above.)
            second_thread: second.join().ok(),
        }
    })
}

impl std::fmt::Display for HostChecks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "this thread: {}", self.this_thread)?;
        if let Some(second) = &self.second_thread {
            write!(f, "; a second thread at the same time: {second}")?;
        }
        Ok(())
    }
}

impl std::fmt::Display for HostCheck {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "a 256 KB multiply-add load took {:.3} ms at best, median {:.3} ms ({:.2} x the best)",
            self.best_ms,
            self.median_ms,
            self.median_ms / self.best_ms
        )
    }
}

/// `machine: <CPU model>, <n> logical CPUs` (the model from `/proc/cpuinfo` where there is
/// one).
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines().find_map(|l| {
                l.strip_prefix("model name")?
                    .split_once(':')
                    .map(|(_, v)| v.trim().to_string())
            })
        })
        .unwrap_or_else(|| "CPU model unknown".into());
    let n = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("machine: {cpu}, {n} logical CPUs")
}

/// The benchmark table (and the IPOPT comparison, if measured).
pub fn format_rows(rows: &[BenchRow], repeat: usize) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "sample setup from the static guess, median of {repeat} solves, best = the fastest of them, \
         fact s = numeric factorization and solves, of which solves s ({} build)",
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        }
    );
    let _ = writeln!(
        o,
        "{:<8} {:<24} {:>5} {:>6} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}",
        "model",
        "status",
        "iter",
        "facts",
        "setup s",
        "wall s",
        "best s",
        "eval s",
        "fact s",
        "solves s",
        "rest s",
        "D m"
    );
    for r in rows {
        let s = &r.ours;
        let _ = writeln!(
            o,
            "{:<8} {:<24} {:>5} {:>6} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8.4}",
            r.model,
            s.status,
            s.iterations,
            s.factorizations,
            r.setup,
            s.wall,
            s.wall_best,
            s.evaluation,
            s.factorization,
            s.solves,
            s.wall - s.evaluation - s.factorization,
            s.distance
        );
    }
    let _ = writeln!(
        o,
        "\nthe same solves with the factorization on one thread (ratio = default / one thread)"
    );
    for r in rows {
        let (two, one) = (&r.ours, &r.one_thread);
        let same = two.iterations == one.iterations && two.distance == one.distance;
        let _ = writeln!(
            o,
            "{:<8} wall {:.4} s against {:.4} s (ratio {:.3}), factorization {:.4} s against \
             {:.4} s (ratio {:.3}), {}",
            r.model,
            two.wall,
            one.wall,
            two.wall / one.wall,
            two.factorization,
            one.factorization,
            two.factorization / one.factorization,
            if same {
                "same iterations and D"
            } else {
                "DIFFERENT iterations or D"
            }
        );
    }
    if rows.iter().any(|r| r.ipopt.is_some()) {
        let _ = writeln!(
            o,
            "\nsame NLP, same start: ours against IPOPT (ratio = ours / IPOPT)"
        );
        let _ = writeln!(
            o,
            "{:<8} {:<7} {:<24} {:>5} {:>9} {:>9} {:>14} {:>8}",
            "model", "solver", "status", "iter", "wall s", "eval s", "objective", "D m"
        );
        for r in rows {
            let Some(ip) = &r.ipopt else { continue };
            for (name, s) in [("ours", &r.ours), ("IPOPT", ip)] {
                let _ = writeln!(
                    o,
                    "{:<8} {:<7} {:<24} {:>5} {:>9.4} {:>9.4} {:>14.8} {:>8.4}",
                    r.model,
                    name,
                    s.status,
                    s.iterations,
                    s.wall,
                    s.evaluation,
                    s.objective,
                    s.distance
                );
            }
            let _ = writeln!(
                o,
                "{:<8} {:<7} wall-time ratio {:.3}, iteration ratio {:.3}, objective difference {:.3e}",
                r.model,
                "ratio",
                r.ours.wall / ip.wall,
                r.ours.iterations as f64 / ip.iterations.max(1) as f64,
                r.ours.objective - ip.objective
            );
        }
    }
    o
}

/// One warm-start recipe on a sweep point.
#[derive(Debug, Clone, PartialEq)]
pub struct WarmRow {
    /// What started the solve: `cold (static guess)` or the warm-start recipe.
    pub recipe: String,
    pub timing: Timing,
}

/// A warm-started sweep point: where its time goes, and what the warm-start recipe buys.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPointBench {
    /// The neighbour solved first (`k_s` N/m, `l_rest` m) and its solve from the static guess.
    pub source: [f64; 2],
    pub source_timing: Timing,
    /// The point measured: one grid step (20 x 21 grid over 50..240 N/m, 0.6..1.0 m) away.
    pub target: [f64; 2],
    pub rows: Vec<WarmRow>,
}

/// The hybrid model of `base` with the spring fixed at `(k_s, l_rest)`.
fn fixed_spring(base: &RunConfig, k_s: f64, l_rest: f64) -> Result<Jump, JumpError> {
    let mut c = base.clone();
    c.model = "hybrid".into();
    c.guess.starts = 1;
    c.guess.warm_start = None;
    c.spring.mode = crate::config::SpringMode::Fixed;
    c.spring.k_s = k_s;
    c.spring.l_rest = l_rest;
    Jump::build(&c)
}

/// Measure a sweep point of issue 5's 20 x 21 grid: the hybrid with the spring fixed at
/// (150 N/m, 0.80 m) solved from the static guess, then its grid neighbour (160 N/m, 0.80 m)
/// solved cold and warm-started from it with the sweep's recipe
/// ([`crate::solve::warm_settings`]: multipliers taken, small bound push and `mu_init`) and
/// with other `mu_init` values, `repeat` times each (medians). With `vs_ipopt`, also IPOPT on
/// the neighbour cold and from IPOPT's own solution of the source point (primal point only:
/// the adapter takes no multipliers), which shows what a warm start costs with a solver that
/// converges on this NLP.
pub fn measure_sweep_point(
    base: &RunConfig,
    repeat: usize,
    vs_ipopt: bool,
) -> Result<SweepPointBench, JumpError> {
    if vs_ipopt && !WITH_IPOPT {
        return Err(JumpError::Solver(
            "--vs-ipopt: this binary was built without IPOPT (cargo feature `ipopt`)".into(),
        ));
    }
    let (source, target) = ([150.0, 0.8], [160.0, 0.8]);
    let from = fixed_spring(base, source[0], source[1])?;
    let to = fixed_spring(base, target[0], target[1])?;
    let solver_error = |e: solver::SettingsError| JumpError::Solver(e.to_string());
    let cold = Solver::new(crate::solve::settings(&base.solver)).map_err(solver_error)?;
    let x_from = crate::guess::static_guess(&from);
    let first = from.solve_from(&cold, &x_from, None);
    let source_timing = time(&from, 1, || first.clone());
    let warm = first.warm_start();
    let mut rows = Vec::new();
    let x_to = crate::guess::static_guess(&to);
    rows.push(WarmRow {
        recipe: "cold (static guess)".into(),
        timing: time(&to, repeat, || to.solve_from(&cold, &x_to, None)),
    });
    let recipe = crate::solve::warm_settings(&base.solver);
    for mu_init in [recipe.mu_init, 1e-6, 1e-8] {
        let settings = Settings {
            mu_init,
            ..recipe.clone()
        };
        let solver = Solver::new(settings).map_err(solver_error)?;
        rows.push(WarmRow {
            recipe: format!(
                "warm, mu_init {mu_init:.0e}{}",
                if mu_init == recipe.mu_init {
                    " (sweep)"
                } else {
                    ""
                }
            ),
            timing: time(&to, repeat, || to.solve_from(&solver, &warm.x, Some(&warm))),
        });
    }
    // Only the primal point, multipliers as in a cold start (IPOPT's default warm start).
    rows.push(WarmRow {
        recipe: "primal x only, cold settings".into(),
        timing: time(&to, repeat, || to.solve_from(&cold, &warm.x, None)),
    });
    if vs_ipopt {
        let settings = crate::solve::settings(&base.solver);
        let ipopt_source = ipopt_solve(&from, &x_from, &settings);
        rows.push(WarmRow {
            recipe: format!(
                "IPOPT source, static guess ({:?}, {} it.)",
                ipopt_source.status, ipopt_source.stats.iterations
            ),
            timing: time(&from, 1, || ipopt_source.clone()),
        });
        rows.push(WarmRow {
            recipe: "IPOPT cold (static guess)".into(),
            timing: time(&to, repeat, || ipopt_solve(&to, &x_to, &settings)),
        });
        for mu_init in [settings.mu_init, 1e-4] {
            let s = Settings {
                mu_init,
                ..settings.clone()
            };
            rows.push(WarmRow {
                recipe: format!("IPOPT from IPOPT's source x, mu_init {mu_init:.0e}"),
                timing: time(&to, repeat, || ipopt_solve(&to, &ipopt_source.x, &s)),
            });
        }
    }
    Ok(SweepPointBench {
        source,
        source_timing,
        target,
        rows,
    })
}

/// The sweep-point table.
pub fn format_sweep_point(b: &SweepPointBench, repeat: usize) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "sweep point (hybrid, fixed spring) {:.0} N/m, {:.2} m warm-started from {:.0} N/m, {:.2} m \
         (source from the static guess: {}, {} it., {:.3} s); median of {repeat}",
        b.target[0],
        b.target[1],
        b.source[0],
        b.source[1],
        b.source_timing.status,
        b.source_timing.iterations,
        b.source_timing.wall
    );
    let _ = writeln!(
        o,
        "{:<44} {:<24} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}",
        "start", "status", "iter", "wall s", "eval s", "fact s", "rest s", "ms/iter", "D m"
    );
    for r in &b.rows {
        let s = &r.timing;
        let _ = writeln!(
            o,
            "{:<44} {:<24} {:>5} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.3} {:>8.4}",
            r.recipe,
            s.status,
            s.iterations,
            s.wall,
            s.evaluation,
            s.factorization,
            s.wall - s.evaluation - s.factorization,
            1e3 * s.wall / s.iterations.max(1) as f64,
            s.distance
        );
    }
    o
}

/// One warm start of the rigid neighbour: the recipe's bound push (`warm_start_bound_push`,
/// `_bound_frac` and `_mult_bound_push` alike) and `mu_init`, and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct RecipeRow {
    pub tau_max: f64,
    pub bound_push: f64,
    pub mu_init: f64,
    pub timing: Timing,
}

/// The warm-start recipe where the solver converges (the rigid model): the sample setup
/// solved from the static guess, then the same setup with a lower torque bound `tau_max`
/// (180 and 170 N m: a small and a larger step) solved cold (`bound_push` and `mu_init`
/// `NaN`) and warm-started from it over a grid of bound pushes and `mu_init` values, with the
/// multipliers taken ([`crate::solve::warm_settings`] otherwise).
pub fn measure_warm_recipes(base: &RunConfig) -> Result<Vec<RecipeRow>, JumpError> {
    let solver_error = |e: solver::SettingsError| JumpError::Solver(e.to_string());
    let mut c = base.clone();
    c.model = "rigid".into();
    c.guess.warm_start = None;
    let a = Jump::build(&c)?;
    let cold = Solver::new(crate::solve::settings(&c.solver)).map_err(solver_error)?;
    let source = a.solve_from(&cold, &crate::guess::static_guess(&a), None);
    let w = source.warm_start();
    let mut rows = Vec::new();
    for tau_max in [180.0, 170.0] {
        let mut ct = c.clone();
        ct.limits.tau_max = tau_max;
        let b = Jump::build(&ct)?;
        let x0 = crate::guess::static_guess(&b);
        rows.push(RecipeRow {
            tau_max,
            bound_push: f64::NAN,
            mu_init: f64::NAN,
            timing: time(&b, 1, || b.solve_from(&cold, &x0, None)),
        });
        let recipe = crate::solve::warm_settings(&ct.solver);
        for bound_push in [1e-9, 1e-6, 1e-3] {
            for mu_init in [1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9] {
                let s = Settings {
                    mu_init,
                    warm_start_bound_push: bound_push,
                    warm_start_bound_frac: bound_push,
                    warm_start_mult_bound_push: bound_push,
                    ..recipe.clone()
                };
                let solver = Solver::new(s).map_err(solver_error)?;
                rows.push(RecipeRow {
                    tau_max,
                    bound_push,
                    mu_init,
                    timing: time(&b, 1, || b.solve_from(&solver, &w.x, Some(&w))),
                });
            }
        }
    }
    Ok(rows)
}

/// The warm-start recipe table.
pub fn format_warm_recipes(rows: &[RecipeRow]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "rigid sample setup warm-started at a lower tau_max (the sweep's recipe: bound push {:.0e}, mu_init {:.0e})",
        crate::solve::WARM_BOUND_PUSH,
        crate::solve::WARM_MU_INIT
    );
    let _ = writeln!(
        o,
        "{:>8} {:>10} {:>8} {:<24} {:>5} {:>9} {:>8}",
        "tau_max", "bound push", "mu_init", "status", "iter", "wall s", "D m"
    );
    for r in rows {
        let (push, mu) = if r.bound_push.is_nan() {
            ("cold".to_string(), "-".to_string())
        } else {
            (
                format!("{:.0e}", r.bound_push),
                format!("{:.0e}", r.mu_init),
            )
        };
        let _ = writeln!(
            o,
            "{:>8.1} {:>10} {:>8} {:<24} {:>5} {:>9.4} {:>8.4}",
            r.tau_max,
            push,
            mu,
            r.timing.status,
            r.timing.iterations,
            r.timing.wall,
            r.timing.distance
        );
    }
    o
}
