//! `spinejump bench`: wall time of the sample setup from the static guess, with the solver's
//! split between function evaluation, factorization and the rest.

use crate::config::RunConfig;
use crate::error::JumpError;
use crate::transcription::Jump;
use solver::Solver;
use std::fmt::Write as _;
use std::time::Instant;

/// Measurements of one model (medians over the repetitions, seconds).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchRow {
    pub model: String,
    pub status: String,
    pub iterations: usize,
    pub setup: f64,
    pub wall: f64,
    pub evaluation: f64,
    pub factorization: f64,
    pub distance: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Time the rigid and hybrid sample setups (`repeat` solves each).
pub fn measure(base: &RunConfig, repeat: usize) -> Result<Vec<BenchRow>, JumpError> {
    let mut rows = Vec::new();
    for model in ["rigid", "hybrid"] {
        let mut c = base.clone();
        c.model = model.into();
        c.guess.starts = 1;
        let t0 = Instant::now();
        let jump = Jump::build(&c)?;
        let x0 = crate::guess::static_guess(&jump);
        let setup = t0.elapsed().as_secs_f64();
        let solver = Solver::new(crate::solve::settings(&c.solver))
            .map_err(|e| JumpError::Solver(e.to_string()))?;
        let (mut wall, mut eval, mut fact) = (Vec::new(), Vec::new(), Vec::new());
        let mut last = None;
        for _ in 0..repeat {
            let s = jump.solve_from(&solver, &x0, None);
            wall.push(s.stats.wall_time.as_secs_f64());
            eval.push(s.stats.function_evaluation_time.as_secs_f64());
            fact.push(s.stats.factorization_time.as_secs_f64());
            last = Some(s);
        }
        let s = last.expect("repeat >= 1");
        rows.push(BenchRow {
            model: model.into(),
            status: format!("{:?}", s.status),
            iterations: s.stats.iterations,
            setup,
            wall: median(wall),
            evaluation: median(eval),
            factorization: median(fact),
            distance: jump.distance(&s.x),
        });
    }
    Ok(rows)
}

/// Run the benchmark and format its table.
pub fn run(base: &RunConfig, repeat: usize) -> Result<String, JumpError> {
    let rows = measure(base, repeat)?;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "sample setup from the static guess, median of {repeat} solves ({} build)",
        if cfg!(debug_assertions) {
            "debug"
        } else {
            "release"
        }
    );
    let _ = writeln!(
        o,
        "{:<8} {:<24} {:>5} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8}",
        "model", "status", "iter", "setup s", "wall s", "eval s", "fact s", "rest s", "D m"
    );
    for r in &rows {
        let _ = writeln!(
            o,
            "{:<8} {:<24} {:>5} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>8.4}",
            r.model,
            r.status,
            r.iterations,
            r.setup,
            r.wall,
            r.evaluation,
            r.factorization,
            r.wall - r.evaluation - r.factorization,
            r.distance
        );
    }
    Ok(o)
}
