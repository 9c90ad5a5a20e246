//! A sweep equals independent fixed-spring runs: every grid point has the status and the
//! distance `D` of `spinejump jump --spring K,L` from the same start (the static guess for a
//! point the sweep solved cold, `--warm` from the neighbour's own independent run for a point
//! it warm-started), so warm starts and parallel workers change nothing but the cost.

use spinejump::config::SpringMode;
use spinejump::sweep::{self, Axis, SpringGrid, SweepOptions};
use spinejump::RunConfig;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sj-sweep-eq-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Solve `row`'s point independently (recursively its warm-start source first), writing each
/// run to `runs/<point>`; returns (status, D).
fn independent(
    base: &RunConfig,
    rows: &BTreeMap<usize, sweep::Row>,
    point: usize,
    runs: &Path,
    done: &mut BTreeMap<usize, (String, f64, f64)>,
) -> (String, f64, f64) {
    if let Some(r) = done.get(&point) {
        return r.clone();
    }
    let row = &rows[&point];
    let mut c = base.clone();
    c.spring.mode = SpringMode::Fixed;
    c.spring.k_s = row.k_s;
    c.spring.l_rest = row.l_rest;
    if row.warm_started {
        let from = row.warm_from.expect("a warm-started row names its source");
        independent(base, rows, from, runs, done);
        c.guess.warm_start = Some(runs.join(from.to_string()));
        // The sweep's warm start is the accepted start only when it solved: one start.
        c.guess.starts = 1;
    }
    let o = spinejump::run::run(&c).unwrap();
    spinejump::run::write(&o, &runs.join(point.to_string())).unwrap();
    let r = (
        o.summary.status.clone(),
        o.summary.d,
        o.summary.max_violation,
    );
    done.insert(point, r.clone());
    r
}

fn sweep_equals_independent_runs(base: RunConfig, grid: SpringGrid, name: &str) {
    let out = scratch(name);
    let mut o = SweepOptions::new(base.clone(), grid.clone(), out.clone());
    o.jobs = 2;
    let report = sweep::run(&o).unwrap();
    eprint!("{}", report.text());
    assert_eq!(report.rows.len(), grid.len());
    let rows: BTreeMap<usize, sweep::Row> =
        report.rows.iter().map(|r| (r.point, r.clone())).collect();
    // Each point's warm start came from its nearest ancestor in the grid's warm-start tree
    // that counts, whichever worker finished first (so the sweep is the same with any
    // number of workers).
    for (&p, row) in &rows {
        let mut expected = grid.warm_parent(p);
        while let Some(q) = expected {
            if rows[&q].counts() {
                break;
            }
            expected = grid.warm_parent(q);
        }
        assert_eq!(row.warm_from, expected, "point {p}");
    }
    let runs = out.join("runs");
    let mut done = BTreeMap::new();
    for (&p, row) in &rows {
        let pt = grid.point(p);
        assert_eq!((row.k_s, row.l_rest), (pt.k_s, pt.l_rest));
        let (status, d, violation) = independent(&base, &rows, p, &runs, &mut done);
        assert_eq!(
            row.status, status,
            "point {p} ({}, {})",
            row.k_s, row.l_rest
        );
        // A point counts only when it converged and the checker confirms it.
        let converged = status == "Solved" || status == "SolvedToAcceptableLevel";
        assert_eq!(row.solved, converged, "point {p}");
        assert_eq!(
            row.feasible,
            converged && violation <= sweep::engine::FEASIBLE_TOL,
            "point {p}"
        );
        // The criterion is D to 1e-6 where both solve. The sweep warm-starts from
        // exactly what `--warm` reads back, so every point is the same computation as its
        // independent run: D agrees bit for bit, also where the solver did not converge.
        assert_eq!(
            row.d, d,
            "point {p} ({}, warm from {:?})",
            row.status, row.warm_from
        );
        // E_s is the preload energy of the point's spring.
        let e_s = 0.5 * row.k_s * (row.l_rest - 0.4).powi(2);
        assert!((row.e_s - e_s).abs() < 1e-9 * e_s, "{} vs {e_s}", row.e_s);
    }
    // B uses the recorded rigid baseline.
    let d0 = report.header.rigid.d;
    for r in rows.values().filter(|_| report.header.rigid.solved) {
        assert!((r.b - (r.d - d0) / r.e_s).abs() < 1e-12);
    }
    // The maps have one value per grid point.
    if let Some(f) = report.figures.first() {
        let text = std::fs::read_to_string(&f.csv).unwrap();
        let grid_rows = text.lines().filter(|l| l.starts_with("grid")).count();
        assert_eq!(grid_rows, grid.len(), "{text}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The 3 x 3 check on the sample setup itself (0.02 s step).
#[test]
fn a_3x3_sweep_of_the_sample_setup_equals_nine_independent_runs() {
    let mut c = RunConfig::default();
    c.model = "hybrid".into();
    c.guess.starts = 1;
    c.solver.max_wall_time = 1e4;
    let grid = SpringGrid {
        k_s: Axis::parse("--k", "100:200:3").unwrap(),
        l_rest: Axis::parse("--lrest", "0.7:0.9:3").unwrap(),
    };
    sweep_equals_independent_runs(c, grid, "3x3");
}
