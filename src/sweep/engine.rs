//! Solving the sweep's points on a pool of workers.
//!
//! Each point first tries a primal-dual warm start from a neighbour fixed in advance
//! ([`SpringGrid::warm_parent`]: the tree of one-step neighbours rooted at point 0, its
//! nearest ancestor this run solves and the checker confirms); where there is none, or the
//! warm start does not solve, it runs the configuration's starts (the static guess, then
//! random guesses) and keeps the best. A worker takes the first point, in a snake through the
//! grid, whose source is settled, so the results are the same whatever the number of
//! workers and whichever finishes first.
//! Every finished point is appended to `sweep.csv` at once, so a stopped sweep resumes by
//! skipping the rows already there.

use super::grid::{Point, Shard, SpringGrid};
use super::store::{self, Baseline, Header, Method, Row, RowWriter};
use super::SweepError;
use crate::config::{RunConfig, SpringMode};
use crate::figures::{FigureFiles, Optimum};
use crate::solve::{best, warm_settings, StartKind, StartResult};
use crate::transcription::Jump;
use solver::{Solver, WarmStart};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::Instant;

/// Largest constraint violation (checker, unscaled units) of a solved point that counts as a
/// valid jump: the tolerance of the project's checker tests. A point counts (is drawn on the
/// maps and serves as a warm start) only when its solve converged (`Solved` or
/// `SolvedToAcceptableLevel`) and the checker confirms it; a best iterate of an unconverged
/// solve is recorded in `sweep.csv` but counted as failed, however feasible it is.
pub const FEASIBLE_TOL: f64 = 1e-6;

/// What to sweep and how.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// The configuration every point shares (its model must have a spine); each point fixes
    /// the spring to its grid values. `guess.starts` is the number of starts of a point
    /// solved without a warm start.
    pub base: RunConfig,
    pub grid: SpringGrid,
    pub shard: Shard,
    /// The sweep directory (`sweep.json`, `sweep.csv`, `figures/`).
    pub out: PathBuf,
    /// Worker threads (at least 1).
    pub jobs: usize,
    /// No warm starts (every point from the configuration's starts), to measure what warm
    /// starts save.
    pub cold: bool,
    /// The model of the rigid baseline for `B` (default `rigid`).
    pub rigid_model: String,
    /// The co-optimized spring, marked on the maps if known.
    pub optimum: Option<Optimum>,
    /// Draw the progress bar on stderr (when it is a terminal).
    pub progress: bool,
    /// Draw the contour maps into `out/figures/` at the end.
    pub figures: bool,
}

impl SweepOptions {
    /// Options for `grid` over `base` with the defaults: whole grid, both cores, warm starts,
    /// rigid baseline `rigid`, maps drawn, no progress bar.
    pub fn new(base: RunConfig, grid: SpringGrid, out: PathBuf) -> SweepOptions {
        SweepOptions {
            base,
            grid,
            shard: Shard::ALL,
            out,
            jobs: std::thread::available_parallelism().map_or(2, |n| n.get()),
            cold: false,
            rigid_model: "rigid".into(),
            optimum: None,
            progress: false,
            figures: true,
        }
    }
}

/// What a sweep did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    pub header: Header,
    /// Every finished row of this directory (earlier runs' and this one's), by point index.
    pub rows: Vec<Row>,
    /// Points solved by this invocation (the others were already in `sweep.csv`).
    pub solved_now: usize,
    /// The maps drawn (empty if not asked for or nothing could be drawn), and why not.
    pub figures: Vec<FigureFiles>,
    pub figure_note: Option<String>,
}

impl SweepReport {
    /// Mean iterations of the accepted start over the rows whose accepted start was (`true`)
    /// or was not (`false`) a warm start; `None` without such rows.
    pub fn mean_iterations(&self, warm: bool) -> Option<f64> {
        let v: Vec<usize> = self
            .rows
            .iter()
            .filter(|r| r.warm_started == warm)
            .map(|r| r.iterations)
            .collect();
        (!v.is_empty()).then(|| v.iter().sum::<usize>() as f64 / v.len() as f64)
    }

    /// A short text summary (stdout of `spinejump sweep`).
    pub fn text(&self) -> String {
        use std::fmt::Write as _;
        let mut o = String::new();
        let n = self.rows.len();
        let counted = self.rows.iter().filter(|r| r.counts()).count();
        let unconverged = self.rows.iter().filter(|r| !r.solved).count();
        let rejected = self.rows.iter().filter(|r| r.solved && !r.feasible).count();
        let warm = self.rows.iter().filter(|r| r.warm_started).count();
        let _ = writeln!(
            o,
            "sweep: {n} of {} points of shard {}/{} done ({} this run), {counted} solved and checked, {} failed ({unconverged} not converged, {rejected} converged but rejected by the checker)",
            self.header.shard.indices(&self.header.grid).len(),
            self.header.shard.index,
            self.header.shard.count,
            self.solved_now,
            n - counted,
        );
        let r = &self.header.rigid;
        let _ = writeln!(
            o,
            "  rigid baseline ({}): D = {:.4} m, {}",
            r.model, r.d, r.status
        );
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.1}"));
        let _ = writeln!(
            o,
            "  iterations per point: warm {} ({warm} points), cold {} ({} points); total {} iterations in {:.1} s of solves",
            fmt(self.mean_iterations(true)),
            fmt(self.mean_iterations(false)),
            n - warm,
            self.rows.iter().map(|r| r.total_iterations).sum::<usize>(),
            self.rows.iter().map(|r| r.seconds).sum::<f64>()
        );
        if let Some(b) = self
            .rows
            .iter()
            .filter(|r| r.counts() && r.d.is_finite())
            .max_by(|a, b| a.d.total_cmp(&b.d))
        {
            let _ = writeln!(
                o,
                "  farthest: D = {:.4} m at k_s = {} N/m, l_rest = {} m (B = {:.4} m/J, CVR = {:.2} %)",
                b.d,
                b.k_s,
                b.l_rest,
                b.b,
                100.0 * b.cvr
            );
        }
        for f in &self.figures {
            let _ = writeln!(o, "  figure {}", f.svg.display());
        }
        if let Some(note) = &self.figure_note {
            let _ = writeln!(o, "  no maps: {note}");
        }
        o
    }
}

/// The configuration of one grid point.
fn point_config(base: &RunConfig, p: &Point) -> RunConfig {
    let mut c = base.clone();
    c.spring.mode = SpringMode::Fixed;
    c.spring.k_s = p.k_s;
    c.spring.l_rest = p.l_rest;
    c.guess.warm_start = None;
    c
}

/// Check every point's spring against the model's spine before any solve: `k_s > 0`,
/// `l_rest >= l_s,max` (or `spring.l_rest_min`) and the preload `k_s (l_rest - l_s,min)`
/// within `spring.preload_max`.
fn check_springs(base: &RunConfig, grid: &SpringGrid) -> Result<(), SweepError> {
    for p in grid.points() {
        if p.k_s <= 0.0 {
            return Err(SweepError::Spring {
                k_s: p.k_s,
                l_rest: p.l_rest,
                rule: "the stiffness must be > 0".into(),
            });
        }
    }
    let jump = Jump::build(&point_config(base, &grid.point(0)))?;
    let spine = jump.spine.ok_or_else(|| {
        SweepError::Usage(format!(
            "model {} has no spine spring to sweep (use --model hybrid)",
            base.model
        ))
    })?;
    let rest_min = base.spring.l_rest_min.unwrap_or(spine.lock_final);
    for p in grid.points() {
        let bad = |rule: String| SweepError::Spring {
            k_s: p.k_s,
            l_rest: p.l_rest,
            rule,
        };
        if p.l_rest < rest_min {
            return Err(bad(format!(
                "the rest length must be at least the spine's locked length l_s,max = {rest_min} m (spring.l_rest_min)"
            )));
        }
        let preload = p.k_s * (p.l_rest - spine.lock_initial);
        if preload > base.spring.preload_max {
            return Err(bad(format!(
                "the preload force k_s (l_rest - l_s,min) = {preload:.2} N exceeds spring.preload_max = {} N",
                base.spring.preload_max
            )));
        }
    }
    Ok(())
}

/// Solve the rigid baseline once.
fn solve_baseline(base: &RunConfig, model: &str) -> Result<Baseline, SweepError> {
    Ok(crate::run::rigid_baseline(base, model)?)
}

/// The header this sweep writes, without its baseline.
fn header(o: &SweepOptions, rigid: Baseline) -> Header {
    let config = store::canonical_config(&o.base).to_toml();
    Header {
        grid: o.grid.clone(),
        shard: o.shard,
        config_hash: store::fnv1a(&config),
        config,
        method: Method {
            cold: o.cold,
            rigid_model: o.rigid_model.clone(),
        },
        rigid,
    }
}

/// Solve one point: a warm start if given, else (or if it does not solve to a checked point)
/// the configuration's starts. Returns its row and, if it counts (solved and checked), its
/// solution (for later warm starts).
fn solve_point(
    jump: &Jump,
    p: &Point,
    warm: Source,
    d_rigid: f64,
) -> Result<(Row, Option<WarmStart>), SweepError> {
    let t0 = Instant::now();
    let mut total_iterations = 0;
    let mut tried: Vec<StartResult> = Vec::new();
    let warm_from = warm.as_ref().map(|w| w.0);
    if let Some((_, w)) = &warm {
        // The same recipe as `spinejump jump --warm`.
        let warm_solver = Solver::new(warm_settings(&jump.config.solver))
            .map_err(|e| crate::error::JumpError::Solver(e.to_string()))?;
        let solution = jump.solve_from(&warm_solver, &w.x, Some(w));
        total_iterations += solution.stats.iterations;
        let distance = jump.distance(&solution.x);
        tried.push(StartResult {
            kind: StartKind::Warm,
            solution,
            distance,
        });
    }
    let warm_accepted = tried.first().is_some_and(|r| {
        r.solution.status.is_success()
            && crate::checker::check(jump, &jump.decode(&r.solution.x)).max_violation()
                <= FEASIBLE_TOL
    });
    if !warm_accepted {
        // The warm start failed (or there was none): the configuration's starts, and the
        // best of everything tried (solved first, then the farthest).
        let results = jump.solve_all()?;
        total_iterations += results
            .iter()
            .map(|r| r.solution.stats.iterations)
            .sum::<usize>();
        tried.extend(results);
    }
    let b =
        best(&tried).ok_or_else(|| crate::error::JumpError::Solver("no start was run".into()))?;
    let r = tried.swap_remove(b);
    let t = jump.decode(&r.solution.x);
    let e = jump.energetics(&t);
    let check = crate::checker::check(jump, &t);
    let solved = r.solution.status.is_success();
    let feasible = solved && check.max_violation() <= FEASIBLE_TOL;
    let row = Row {
        point: p.index,
        k_s: p.k_s,
        l_rest: p.l_rest,
        status: format!("{:?}", r.solution.status),
        solved,
        feasible,
        d: r.distance,
        e_m: e.e_m,
        e_s: e.e_s,
        e_k: e.e_k,
        b: crate::output::benefit(r.distance, d_rigid, e.e_s),
        cvr: e.cvr,
        iterations: r.solution.stats.iterations,
        total_iterations,
        seconds: t0.elapsed().as_secs_f64(),
        max_violation: check.max_violation(),
        warm_started: r.kind == StartKind::Warm,
        warm_from,
        start: match r.kind {
            StartKind::Warm => "warm".into(),
            StartKind::Static => "static".into(),
            StartKind::Random { seed } => format!("random {seed}"),
        },
    };
    let solution = feasible.then(|| WarmStart {
        x: as_saved(&r.solution.x),
        lambda: as_saved(&r.solution.lambda),
        z_lower: as_saved(&r.solution.z_lower),
        z_upper: as_saved(&r.solution.z_upper),
    });
    Ok((row, solution))
}

/// `v` as `solution.json` stores it and `spinejump jump --warm` reads it back (serde_json
/// parses floats best-effort, which can move the last bit). A warm start that has been through
/// the same text is what makes every sweep point reproducible bit for bit by
/// `spinejump jump --spring K,L --warm <the source point's run>`: the hybrid NLP often ends
/// without converging, and thousands of such iterations turn a last-bit difference into a
/// different iterate.
fn as_saved(v: &[f64]) -> Vec<f64> {
    serde_json::to_string(v)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_else(|| v.to_vec())
}

/// A point's warm start: the index of the point it comes from and that point's solution
/// (`None`: a cold start).
type Source = Option<(usize, Arc<WarmStart>)>;

/// Where a point of this run stands.
enum PointState {
    /// Not in this run (done before, another shard's).
    Absent,
    Pending,
    Running,
    /// Finished; its solution if it counts (solved and checked).
    Done(Option<Arc<WarmStart>>),
}

/// The warm start of `index`: its nearest ancestor in `grid`'s warm-start tree that this run
/// solved and that counts. `Err(())` while an ancestor it would have to look at is not yet
/// finished; `Ok(None)` when no ancestor counts (the point starts cold). Ancestors not in
/// this run are passed over.
fn warm_source(grid: &SpringGrid, state: &[PointState], index: usize) -> Result<Source, ()> {
    let mut at = grid.warm_parent(index);
    while let Some(q) = at {
        match &state[q] {
            PointState::Pending | PointState::Running => return Err(()),
            PointState::Done(Some(w)) => return Ok(Some((q, Arc::clone(w)))),
            PointState::Done(None) | PointState::Absent => at = grid.warm_parent(q),
        }
    }
    Ok(None)
}

/// The points of one run and their states, shared by the workers.
struct Schedule {
    /// The points to solve, in the order workers prefer them.
    todo: Vec<usize>,
    state: Mutex<Vec<PointState>>,
    changed: Condvar,
    /// Set when the run stops early (a failure): no further point is handed out.
    stopped: AtomicBool,
}

/// Abandons the schedule if the worker holding it unwinds (a bug): the other workers may be
/// waiting for the point it held and would otherwise wait for ever instead of letting the
/// panic through.
struct AbandonOnUnwind<'a>(&'a Schedule);

impl Drop for AbandonOnUnwind<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.abandon();
        }
    }
}

impl Schedule {
    fn new(grid: &SpringGrid, todo: Vec<usize>) -> Schedule {
        let mut state: Vec<PointState> = (0..grid.len()).map(|_| PointState::Absent).collect();
        for &p in &todo {
            state[p] = PointState::Pending;
        }
        Schedule {
            todo,
            state: Mutex::new(state),
            changed: Condvar::new(),
            stopped: AtomicBool::new(false),
        }
    }

    /// The next point to solve and its warm start (`None` for a cold sweep): the first
    /// pending point whose source is settled, waiting while there is none yet; `None` when
    /// every point is taken or the schedule was abandoned.
    fn take(&self, grid: &SpringGrid, cold: bool) -> Option<(usize, Source)> {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        loop {
            if self.stopped.load(Ordering::SeqCst) {
                return None;
            }
            let mut pending = false;
            for &p in &self.todo {
                if !matches!(state[p], PointState::Pending) {
                    continue;
                }
                pending = true;
                let source = if cold {
                    Ok(None)
                } else {
                    warm_source(grid, &state, p)
                };
                if let Ok(source) = source {
                    state[p] = PointState::Running;
                    return Some((p, source));
                }
            }
            if !pending {
                return None;
            }
            state = self
                .changed
                .wait(state)
                .unwrap_or_else(PoisonError::into_inner);
        }
    }

    /// Record that `index` finished, with its solution if it counts.
    fn finish(&self, index: usize, solution: Option<Arc<WarmStart>>) {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        state[index] = PointState::Done(solution);
        drop(state);
        self.changed.notify_all();
    }

    /// Hand out no further point and wake every waiting worker. The flag is set under the
    /// lock, so that a worker between its look at it and its wait cannot miss the wake-up.
    fn abandon(&self) {
        let state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        self.stopped.store(true, Ordering::SeqCst);
        drop(state);
        self.changed.notify_all();
    }
}

/// Run (or resume) the sweep `o` describes. Every input error (grid, springs, configuration,
/// a directory holding another sweep) is reported before any solve.
pub fn run(o: &SweepOptions) -> Result<SweepReport, SweepError> {
    if o.jobs == 0 {
        return Err(SweepError::Usage("--jobs must be at least 1".into()));
    }
    if o.grid.is_empty() {
        return Err(SweepError::Usage("the grid is empty".into()));
    }
    check_springs(&o.base, &o.grid)?;
    // The baseline's setup is checked here too (its solve comes later).
    let mut rigid_config = o.base.clone();
    rigid_config.model = o.rigid_model.clone();
    Jump::build(&rigid_config)?;
    let existing = store::read_header(&o.out)?;
    if existing.is_none() && o.out.join(store::RESULTS_FILE).exists() {
        return Err(SweepError::Usage(format!(
            "{} has a {} but no {}: not a sweep directory this program wrote",
            o.out.display(),
            store::RESULTS_FILE,
            store::HEADER_FILE
        )));
    }
    let wanted = header(
        o,
        Baseline {
            model: o.rigid_model.clone(),
            status: String::new(),
            solved: false,
            d: f64::NAN,
            iterations: 0,
            seconds: 0.0,
        },
    );
    let header = match existing {
        Some(h) => {
            h.check_same_sweep(&wanted, &o.out.join(store::HEADER_FILE), true)?;
            h
        }
        None => {
            let rigid = solve_baseline(&o.base, &o.rigid_model)?;
            let h = Header { rigid, ..wanted };
            store::write_header(&o.out, &h)?;
            h
        }
    };
    let done = store::read_rows(&o.out, &header, true)?;
    let done_set: std::collections::BTreeSet<usize> = done.iter().map(|r| r.point).collect();
    let todo: Vec<usize> = o
        .grid
        .snake_order(&o.shard.indices(&o.grid))
        .into_iter()
        .filter(|p| !done_set.contains(p))
        .collect();
    let writer = Mutex::new(RowWriter::open(&o.out)?);
    let schedule = Schedule::new(&o.grid, todo);
    let new_rows: Mutex<Vec<Row>> = Mutex::new(Vec::new());
    let failure: Mutex<Option<SweepError>> = Mutex::new(None);
    let failures = AtomicUsize::new(done.iter().filter(|r| !r.counts()).count());
    let bar = progress_bar(o.progress, o.shard.indices(&o.grid).len(), done.len());
    bar.set_message(format!(
        "{} failed (not solved and checked)",
        failures.load(Ordering::SeqCst)
    ));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.jobs)
        .build()
        .map_err(|e| SweepError::Usage(format!("--jobs: {e}")))?;
    let d_rigid = header.rigid.distance();
    let work = || loop {
        let abandon_on_unwind = AbandonOnUnwind(&schedule);
        let Some((index, warm)) = schedule.take(&o.grid, o.cold) else {
            return;
        };
        let p = o.grid.point(index);
        let result = Jump::build(&point_config(&o.base, &p))
            .map_err(SweepError::from)
            .and_then(|jump| solve_point(&jump, &p, warm, d_rigid))
            .and_then(|(row, solution)| {
                writer.lock().unwrap().append(&row)?;
                Ok((row, solution))
            });
        match result {
            Ok((row, solution)) => {
                if !row.counts() {
                    failures.fetch_add(1, Ordering::SeqCst);
                }
                schedule.finish(index, solution.map(Arc::new));
                new_rows.lock().unwrap().push(row);
                bar.set_message(format!(
                    "{} failed (not solved and checked)",
                    failures.load(Ordering::SeqCst)
                ));
                bar.inc(1);
            }
            Err(e) => {
                failure.lock().unwrap().get_or_insert(e);
                schedule.abandon();
                return;
            }
        }
        drop(abandon_on_unwind);
    };
    pool.scope(|s| {
        for _ in 0..o.jobs {
            s.spawn(|_| work());
        }
    });
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().unwrap() {
        return Err(e);
    }
    let new_rows = new_rows.into_inner().unwrap();
    let solved_now = new_rows.len();
    let mut rows = done;
    rows.extend(new_rows);
    rows.sort_by_key(|r| r.point);
    let mut report = SweepReport {
        header,
        rows,
        solved_now,
        figures: Vec::new(),
        figure_note: None,
    };
    if o.figures {
        super::maps::draw_into(&mut report, &o.out, o.optimum)?;
    }
    Ok(report)
}

/// The progress bar: points done of `total`, failures, time left; hidden if not asked for
/// (indicatif also hides it when stderr is not a terminal).
fn progress_bar(show: bool, total: usize, done: usize) -> indicatif::ProgressBar {
    if !show {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_position(done as u64);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {pos}/{len} points, {msg}, {elapsed} elapsed, ETA {eta}",
    ) {
        bar.set_style(style);
    }
    bar
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Axis;

    fn grid() -> SpringGrid {
        SpringGrid {
            k_s: Axis::parse("--k", "100:200:3").unwrap(),
            l_rest: Axis::parse("--lrest", "0.7:0.9:3").unwrap(),
        }
    }

    fn solution() -> Option<Arc<WarmStart>> {
        Some(Arc::new(WarmStart {
            x: vec![1.0],
            lambda: Vec::new(),
            z_lower: Vec::new(),
            z_upper: Vec::new(),
        }))
    }

    /// A point's source is its nearest ancestor that counts: an unfinished ancestor on the
    /// way makes it wait, a failed or absent one is passed over, none makes it cold.
    #[test]
    fn a_warm_source_is_the_nearest_ancestor_that_counts() {
        let g = grid();
        let mut state: Vec<PointState> = (0..g.len()).map(|_| PointState::Pending).collect();
        // 7 = (1, 2) -> 4 = (1, 1) -> 1 = (1, 0) -> 0.
        assert!(warm_source(&g, &state, 7).is_err());
        assert!(matches!(warm_source(&g, &state, 0), Ok(None)));
        state[4] = PointState::Running;
        assert!(warm_source(&g, &state, 7).is_err());
        state[4] = PointState::Done(solution());
        assert_eq!(warm_source(&g, &state, 7).unwrap().map(|w| w.0), Some(4));
        state[4] = PointState::Done(None);
        assert!(warm_source(&g, &state, 7).is_err());
        state[1] = PointState::Absent;
        state[0] = PointState::Done(solution());
        assert_eq!(warm_source(&g, &state, 7).unwrap().map(|w| w.0), Some(0));
        state[0] = PointState::Done(None);
        assert!(matches!(warm_source(&g, &state, 7), Ok(None)));
    }

    /// The schedule hands out a point only once its source is settled, each point once, and
    /// ends when all are taken; a cold sweep takes them in order at once.
    #[test]
    fn the_schedule_waits_for_sources_and_hands_each_point_out_once() {
        let g = grid();
        let s = Schedule::new(&g, g.snake_order(&(0..g.len()).collect::<Vec<_>>()));
        let (first, source) = s.take(&g, false).unwrap();
        assert_eq!((first, source.is_none()), (0, true));
        // Nothing else is settled until point 0 finishes: another worker would wait.
        s.finish(0, solution());
        let mut taken = vec![0];
        while let Some((p, source)) = s.take(&g, false) {
            assert_eq!(source.map(|w| w.0), g.warm_parent(p), "{p}");
            taken.push(p);
            s.finish(p, solution());
        }
        taken.sort_unstable();
        assert_eq!(taken, (0..g.len()).collect::<Vec<_>>());
        let cold = Schedule::new(&g, vec![4, 2]);
        assert_eq!(cold.take(&g, true).map(|t| t.0), Some(4));
        assert_eq!(cold.take(&g, true).map(|t| t.0), Some(2));
        assert!(cold.take(&g, true).is_none());
    }

    /// A worker waiting for a point another one holds is released when that one abandons
    /// the schedule, by a failure or by unwinding from a panic, instead of waiting for ever.
    #[test]
    fn a_waiting_worker_is_released_when_another_fails_or_panics() {
        let g = grid();
        for panic in [false, true] {
            let s = Schedule::new(&g, vec![0, 1]);
            let (first, _) = s.take(&g, false).unwrap();
            assert_eq!(first, 0);
            std::thread::scope(|scope| {
                // Point 1 comes from point 0, which this thread holds: the waiter blocks.
                let waiter = scope.spawn(|| s.take(&g, false));
                std::thread::sleep(std::time::Duration::from_millis(20));
                if panic {
                    let unwound = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        let _guard = AbandonOnUnwind(&s);
                        panic!("a bug while solving point 0");
                    }));
                    assert!(unwound.is_err());
                } else {
                    s.abandon();
                }
                // A waiter left blocked fails the test (after being let go, not hanging it).
                let deadline = std::time::Instant::now() + std::time::Duration::from_secs(10);
                while !waiter.is_finished() && std::time::Instant::now() < deadline {
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                let released = waiter.is_finished();
                s.abandon();
                assert!(
                    released,
                    "the waiting worker was not released (panic: {panic})"
                );
                assert!(waiter.join().unwrap().is_none());
            });
        }
    }
}
