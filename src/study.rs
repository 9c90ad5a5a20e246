//! `spinejump study`: the fidelity study of issue 6. The rigid and the hybrid model are solved
//! under the default conventions and under each named modelling variant
//! ([`crate::variant::Variant`]), best of the same number of starts for both, and the gain of
//! the hybrid over the rigid jump is reported per variant with every solve's status.
//!
//! A variant that does not touch a model without a spine (all but the torque variants) is
//! compared against the default rigid run, which is solved once. Outputs under `out`:
//! `report.md` (the table and the command), `study.csv` (the same numbers), one run directory
//! per solve (`<variant>/<model>/`, as `spinejump jump` writes them) and the bar chart of the
//! gains `gains.{svg,png,csv}`.

use crate::config::RunConfig;
use crate::error::JumpError;
use crate::run::{self, RunOutcome};
use crate::variant::Variant;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Starts per model and variant unless asked otherwise: with 4 the rigid model at 230 N m
/// ends at its lesser optimum (5.2265 m instead of 5.4709 m), which changes two gains.
pub const DEFAULT_STARTS: usize = 8;

/// What to run.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// The base configuration (its model is ignored: `rigid` and `hybrid` are run).
    pub base: RunConfig,
    /// Starts per solve (the same for both models).
    pub starts: usize,
    /// The variants besides the default (which always runs first).
    pub variants: Vec<Variant>,
    /// Output directory.
    pub out: PathBuf,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// The command line that made the study (written into the report).
    pub command: String,
}

/// One model's result under one variant.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ModelResult {
    /// The model solved (e.g. `hybrid_implicit` under `implicit`).
    pub model: String,
    /// Solver status of the best start, e.g. `Solved`, `MaxWallTime`.
    pub status: String,
    /// Whether the best start's status counts as solved.
    pub solved: bool,
    /// Starts run and starts solved.
    pub starts: usize,
    pub starts_solved: usize,
    /// Jump distance (m).
    pub d: f64,
    /// Spring design (N/m, m), models with a spine.
    pub k_s: Option<f64>,
    pub l_rest: Option<f64>,
    /// Absolute motor work, spring preload energy, takeoff kinetic energy (J), conversion rate.
    pub e_m: f64,
    pub e_s: f64,
    pub e_k: f64,
    pub cvr: f64,
    /// Iterations and solve wall time (s) of the best start.
    pub iterations: usize,
    pub seconds: f64,
    /// Iterations and solve wall time (s) summed over all starts.
    pub total_iterations: usize,
    pub total_seconds: f64,
    /// The independent checker's largest violation on the best start.
    pub max_violation: f64,
    /// The design of variant-specific decision variables, as `name = value` text
    /// (e.g. `l_s_min = 0.43 m`), empty for the default transcription.
    pub design: String,
    /// The event times `[T0, T1, T2, T3, T4]` (s) of the best start (free under
    /// `free-times`).
    pub events: [f64; 5],
}

impl ModelResult {
    /// Summarize a run.
    pub fn of(outcome: &RunOutcome) -> ModelResult {
        let s = &outcome.summary;
        let best = outcome.best();
        ModelResult {
            model: s.model.clone(),
            status: s.status.clone(),
            solved: best.solution.status.is_success(),
            starts: outcome.results.len(),
            starts_solved: outcome
                .results
                .iter()
                .filter(|r| r.solution.status.is_success())
                .count(),
            d: s.d,
            k_s: s.k_s,
            l_rest: s.l_rest,
            e_m: s.e_m,
            e_s: s.e_s,
            e_k: s.e_k,
            cvr: s.cvr,
            iterations: best.solution.stats.iterations,
            seconds: best.solution.stats.wall_time.as_secs_f64(),
            total_iterations: outcome
                .results
                .iter()
                .map(|r| r.solution.stats.iterations)
                .sum(),
            total_seconds: outcome
                .results
                .iter()
                .map(|r| r.solution.stats.wall_time.as_secs_f64())
                .sum(),
            max_violation: s.max_violation,
            design: outcome.jump.variant_design(&best.solution.x),
            events: outcome.jump.event_times(&best.solution.x),
        }
    }
}

/// One row of the study: a variant (`None` = the default) and both models.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StudyRow {
    pub variant: Option<Variant>,
    /// The row's name: the variant's, `default`, or [`UNIFORM_CHECK`].
    pub label: String,
    /// What the row changes.
    pub note: String,
    pub rigid: ModelResult,
    /// Whether the rigid result is the default one (the variant does not change it).
    pub rigid_is_default: bool,
    pub hybrid: ModelResult,
}

impl StudyRow {
    /// The row's name (`default` for none).
    pub fn name(&self) -> &str {
        &self.label
    }

    /// Relative gain of the hybrid over the rigid jump, `(D_h - D_r) / D_r`.
    pub fn gain(&self) -> f64 {
        (self.hybrid.d - self.rigid.d) / self.rigid.d
    }
}

/// The label of the row that re-solves the `free-times` hybrid optimum's `T3`, `T4`
/// (rounded to the grid) on the uniform grid: a longer jump there is the timing's, one that
/// vanishes was the stretched grid's.
pub const UNIFORM_CHECK: &str = "free-times-uniform";

/// The study's outcome.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Study {
    pub rows: Vec<StudyRow>,
    pub starts: usize,
    pub command: String,
    /// Wall time of the whole study (s).
    pub seconds: f64,
}

/// The configuration of one solve: `model` under `variant`, `starts` starts, writing to `dir`.
/// Model parameters the model does not have (e.g. `l_s_min` for the rigid model) are dropped.
pub fn config_for(
    base: &RunConfig,
    model: &str,
    variant: Option<Variant>,
    starts: usize,
    dir: &Path,
) -> Result<RunConfig, JumpError> {
    let mut c = base.clone();
    c.model = model.to_string();
    let info = crate::transcription::find_model(model)?.info();
    c.params.retain(|name, _| info.param(name).is_some());
    // The base configuration's own variants apply to every row.
    if let Some(v) = variant {
        if !c.variants.contains(&v) {
            c.variants.push(v);
        }
    }
    c.guess.starts = starts;
    c.out = dir.to_path_buf();
    Ok(c)
}

/// Run the study and write its files (see the module documentation).
pub fn run(o: &StudyOptions) -> Result<Study, JumpError> {
    let clock = std::time::Instant::now();
    if o.starts == 0 {
        return Err(crate::config::ConfigError::invalid("--starts", "must be at least 1").into());
    }
    let rows_spec: Vec<Option<Variant>> = std::iter::once(None)
        .chain(o.variants.iter().copied().map(Some))
        .collect();
    // Set every solve up first, so that bad input fails before any solve.
    let mut jobs: Vec<(Option<Variant>, &'static str, crate::Jump)> = Vec::new();
    for v in &rows_spec {
        let name = v.map_or("default", Variant::name);
        for model in ["rigid", "hybrid"] {
            let changes = model == "hybrid" || v.is_none_or(|v| v.affects_rigid());
            if !changes {
                continue;
            }
            let dir = o.out.join(name).join(model);
            let c = config_for(&o.base, model, *v, o.starts, &dir)?;
            jobs.push((*v, model, crate::Jump::build(&c)?));
        }
    }
    let bar = if o.progress {
        let extra = u64::from(o.variants.contains(&Variant::FreeTimes));
        let b = indicatif::ProgressBar::new(jobs.len() as u64 + extra);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "study [{elapsed_precise}] {bar:30} {pos}/{len} solves  {msg}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut results: Vec<(Option<Variant>, &'static str, ModelResult)> = Vec::new();
    for (v, model, jump) in jobs {
        bar.set_message(format!("{} / {model}", v.map_or("default", Variant::name)));
        let dir = jump.config.out.clone();
        let outcome = run::run_built(jump)?;
        run::write(&outcome, &dir)?;
        results.push((v, model, ModelResult::of(&outcome)));
        bar.inc(1);
    }
    let find = |v: Option<Variant>, model: &str| {
        results
            .iter()
            .find(|(rv, m, _)| *rv == v && *m == model)
            .map(|(_, _, r)| r.clone())
    };
    let mut rows = Vec::new();
    for v in rows_spec {
        let own = find(v, "rigid");
        let rigid_is_default = own.is_none();
        let (Some(rigid), Some(hybrid)) = (own.or_else(|| find(None, "rigid")), find(v, "hybrid"))
        else {
            continue;
        };
        rows.push(StudyRow {
            variant: v,
            label: v.map_or("default", Variant::name).to_string(),
            note: v
                .map_or("the spec's conventions", Variant::describe)
                .to_string(),
            rigid,
            rigid_is_default,
            hybrid,
        });
    }
    // The free-times optimum's schedule, rounded to the grid, on the uniform grid.
    let free = rows
        .iter()
        .find(|r| r.variant == Some(Variant::FreeTimes))
        .map(|r| r.hybrid.events);
    if let (Some(ev), Some(rigid)) = (free, find(None, "rigid")) {
        let ts = o.base.schedule.time_step;
        let t0 = o.base.schedule.times[0];
        let snap = |t: f64| t0 + ((t - t0) / ts).round() * ts;
        let (t3, mut t4) = (snap(ev[3]), snap(ev[4]));
        if t4 <= t3 {
            t4 = t3 + ts;
        }
        let dir = o.out.join(UNIFORM_CHECK).join("hybrid");
        let mut c = config_for(&o.base, "hybrid", None, o.starts, &dir)?;
        c.schedule.times[3] = t3;
        c.schedule.times[4] = t4;
        bar.set_message(format!("{UNIFORM_CHECK} / hybrid"));
        let outcome = run::run(&c)?;
        run::write(&outcome, &dir)?;
        rows.push(StudyRow {
            variant: None,
            label: UNIFORM_CHECK.to_string(),
            note: format!(
                "the free-times hybrid's T3 = {t3:.2} s, T4 = {t4:.2} s (rounded to the grid) on the uniform grid, against the default rigid"
            ),
            rigid,
            rigid_is_default: true,
            hybrid: ModelResult::of(&outcome),
        });
    }
    bar.finish_and_clear();
    let study = Study {
        rows,
        starts: o.starts,
        command: o.command.clone(),
        seconds: clock.elapsed().as_secs_f64(),
    };
    write(&study, &o.out)?;
    Ok(study)
}

/// Write `report.md`, `study.csv`, `study.json` and the gains chart into `out`.
pub fn write(study: &Study, out: &Path) -> Result<(), JumpError> {
    std::fs::create_dir_all(out).map_err(|e| JumpError::io(out, e))?;
    let report = report(study);
    let path = out.join("report.md");
    std::fs::write(&path, &report).map_err(|e| JumpError::io(&path, e))?;
    let path = out.join("study.csv");
    std::fs::write(&path, csv(study)).map_err(|e| JumpError::io(&path, e))?;
    let path = out.join("study.json");
    let json = serde_json::to_string_pretty(study).map_err(|e| JumpError::io(&path, e))?;
    std::fs::write(&path, json).map_err(|e| JumpError::io(&path, e))?;
    let bars: Vec<crate::figures::gains::GainBar> = study
        .rows
        .iter()
        .map(|r| crate::figures::gains::GainBar {
            label: r.name().to_string(),
            gain: r.gain(),
            converged: r.rigid.solved && r.hybrid.solved,
        })
        .collect();
    crate::figures::gains::gains(&out.join("gains"), &bars, PAPER_GAIN)
        .map_err(|e| JumpError::io(&out.join("gains"), e))?;
    Ok(())
}

/// The paper's gain `(5.6086 - 4.5545) / 4.5545`.
pub const PAPER_GAIN: f64 = (crate::paper::reported::HYBRID_D - crate::paper::reported::RIGID_D)
    / crate::paper::reported::RIGID_D;

fn opt(v: Option<f64>, p: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.p$}"))
}

fn status(r: &ModelResult) -> String {
    format!("{} ({}/{} solved)", r.status, r.starts_solved, r.starts)
}

/// The report's table (Markdown), one row per variant.
pub fn table(study: &Study) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "| variant | rigid D (m) | hybrid D (m) | gain | k_s* (N/m) | l_rest* (m) | other design | E_m rigid / hybrid (J) | E_s (J) | CVR rigid / hybrid | iterations rigid / hybrid | time rigid / hybrid (s) | status rigid | status hybrid | checker max rigid / hybrid |");
    let _ = writeln!(
        o,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &study.rows {
        let (a, b) = (&r.rigid, &r.hybrid);
        let _ = writeln!(
            o,
            "| {}{} | {:.4}{} | {:.4} | {:+.1} % | {} | {} | {} | {:.1} / {:.1} | {:.2} | {:.1} % / {:.1} % | {} / {} | {:.1} / {:.1} | {} | {} | {:.0e} / {:.0e} |",
            r.name(),
            if b.model != "hybrid" { format!(" ({})", b.model) } else { String::new() },
            a.d,
            if r.rigid_is_default && r.label != "default" { " (default)" } else { "" },
            b.d,
            100.0 * r.gain(),
            opt(b.k_s, 1),
            opt(b.l_rest, 4),
            if b.design.is_empty() { "-".to_string() } else { b.design.clone() },
            a.e_m,
            b.e_m,
            b.e_s,
            100.0 * a.cvr,
            100.0 * b.cvr,
            a.iterations,
            b.iterations,
            a.seconds,
            b.seconds,
            status(a),
            status(b),
            a.max_violation,
            b.max_violation,
        );
    }
    o
}

/// The whole report (Markdown).
pub fn report(study: &Study) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "# spinejump fidelity study\n");
    let _ = writeln!(o, "Command: `{}`\n", study.command);
    let _ = writeln!(
        o,
        "Best of {} start(s) per model and variant (static guess first, then random guesses). \
         Gain = (hybrid D - rigid D) / rigid D; the paper reports {:+.1} % (4.5545 m -> 5.6086 m). \
         A status other than Solved/SolvedAcceptable means the solve did NOT converge: its row \
         shows the best iterate (the checker's largest violation says how feasible it is). \
         Iterations and time are the best start's; study wall time {:.0} s.\n",
        study.starts,
        100.0 * PAPER_GAIN,
        study.seconds
    );
    o.push_str(&table(study));
    let _ = writeln!(o, "\nVariants:\n");
    for r in &study.rows {
        let _ = writeln!(o, "- `{}`: {}", r.name(), r.note);
    }
    let _ = writeln!(
        o,
        "\nFigure: `gains.svg` / `gains.png` (data `gains.csv`); numbers: `study.csv`, `study.json`; \
         every solve's run directory: `<variant>/<model>/`."
    );
    o
}

/// The table as CSV (one row per variant and model).
pub fn csv(study: &Study) -> String {
    let mut o = String::from(
        "variant,model,status,solved,starts,starts_solved,D,gain,k_s,l_rest,design,E_m,E_s,E_k,CVR,iterations,seconds,total_iterations,total_seconds,max_violation\n",
    );
    for r in &study.rows {
        for (m, gain) in [(&r.rigid, None), (&r.hybrid, Some(r.gain()))] {
            let _ = writeln!(
                o,
                "{},{},{},{},{},{},{},{},{},{},\"{}\",{},{},{},{},{},{},{},{},{}",
                r.name(),
                m.model,
                m.status,
                m.solved,
                m.starts,
                m.starts_solved,
                m.d,
                gain.map_or(String::new(), |g| g.to_string()),
                m.k_s.map_or(String::new(), |v| v.to_string()),
                m.l_rest.map_or(String::new(), |v| v.to_string()),
                m.design,
                m.e_m,
                m.e_s,
                m.e_k,
                m.cvr,
                m.iterations,
                m.seconds,
                m.total_iterations,
                m.total_seconds,
                m.max_violation
            );
        }
    }
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(model: &str, status: &str, solved: bool, d: f64) -> ModelResult {
        ModelResult {
            model: model.into(),
            status: status.into(),
            solved,
            starts: 2,
            starts_solved: usize::from(solved),
            d,
            k_s: (model != "rigid").then_some(180.0),
            l_rest: (model != "rigid").then_some(0.95),
            e_m: 900.0,
            e_s: if model == "rigid" { 0.0 } else { 30.0 },
            e_k: 500.0,
            cvr: 0.5,
            iterations: 100,
            seconds: 3.0,
            total_iterations: 180,
            total_seconds: 5.0,
            max_violation: 1e-10,
            design: String::new(),
            events: [0.0, 0.5, 1.0, 0.4, 0.8],
        }
    }

    fn study() -> Study {
        Study {
            rows: vec![
                StudyRow {
                    variant: None,
                    label: "default".into(),
                    note: "spec".into(),
                    rigid: result("rigid", "Solved", true, 4.5),
                    rigid_is_default: true,
                    hybrid: result("hybrid", "MaxWallTime", false, 4.5 * 1.1),
                },
                StudyRow {
                    variant: Some(Variant::Implicit),
                    label: "implicit".into(),
                    note: "implicit".into(),
                    rigid: result("rigid", "Solved", true, 4.5),
                    rigid_is_default: true,
                    hybrid: result("hybrid_implicit", "Solved", true, 4.5 * 0.98),
                },
            ],
            starts: 2,
            command: "spinejump study --starts 2".into(),
            seconds: 12.0,
        }
    }

    #[test]
    fn report_shows_every_status_and_the_gain() {
        let s = study();
        assert!((s.rows[0].gain() - 0.1).abs() < 1e-12);
        let t = table(&s);
        assert!(t.contains("| default | 4.5000 | 4.9500 | +10.0 % |"), "{t}");
        assert!(t.contains("MaxWallTime (0/2 solved)"), "{t}");
        assert!(
            t.contains("implicit (hybrid_implicit) | 4.5000 (default)"),
            "{t}"
        );
        let r = report(&s);
        assert!(r.contains("spinejump study --starts 2") && r.contains("did NOT converge"));
        let c = csv(&s);
        assert_eq!(c.lines().count(), 1 + 2 * 2, "{c}");
        assert!(c.contains("default,hybrid,MaxWallTime,false,2,0,"), "{c}");
    }

    #[test]
    fn write_makes_report_csv_json_and_chart() {
        let dir = std::env::temp_dir().join(format!("sj_study_{}", std::process::id()));
        write(&study(), &dir).unwrap();
        for f in [
            "report.md",
            "study.csv",
            "study.json",
            "gains.svg",
            "gains.png",
            "gains.csv",
        ] {
            assert!(dir.join(f).exists(), "{f}");
        }
        let g = std::fs::read_to_string(dir.join("gains.csv")).unwrap();
        assert!(g.contains("default,") && g.contains(",false"), "{g}");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn rigid_params_drop_spine_only_names() {
        let mut base = RunConfig::default();
        base.params.insert("l_s_min".into(), 0.45);
        base.params.insert("g".into(), 9.81);
        let dir = Path::new("/tmp/x");
        let r = config_for(&base, "rigid", Some(Variant::Torque230), 3, dir).unwrap();
        assert!(!r.params.contains_key("l_s_min") && r.params.contains_key("g"));
        assert_eq!(
            (r.guess.starts, r.variants.clone()),
            (3, vec![Variant::Torque230])
        );
        let h = config_for(&base, "hybrid", None, 3, dir).unwrap();
        assert!(h.params.contains_key("l_s_min") && h.variants.is_empty());
    }
}
