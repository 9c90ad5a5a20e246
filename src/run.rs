//! One `spinejump jump` run: set up, solve every start, check, account energy, write.

use crate::checker::{check, CheckReport};
use crate::config::RunConfig;
use crate::energy::Energetics;
use crate::error::JumpError;
use crate::output::{self, Summary};
use crate::solve::{best, StartResult};
use crate::trajectory::Trajectory;
use crate::transcription::Jump;
use std::path::Path;

/// Everything a run produced.
pub struct RunOutcome {
    pub jump: Jump,
    pub results: Vec<StartResult>,
    /// Index of the best start in `results`.
    pub best: usize,
    pub trajectory: Trajectory,
    pub energetics: Energetics,
    pub check: CheckReport,
    pub summary: Summary,
}

impl RunOutcome {
    /// The best start.
    pub fn best(&self) -> &StartResult {
        &self.results[self.best]
    }
}

/// Set up and solve the run `config` describes (no files written). Every configuration
/// error is reported before any solve.
pub fn run(config: &RunConfig) -> Result<RunOutcome, JumpError> {
    let jump = Jump::build(config)?;
    run_built(jump)
}

/// Solve an already set-up jump.
pub fn run_built(jump: Jump) -> Result<RunOutcome, JumpError> {
    let results = jump.solve_all()?;
    let b = best(&results).ok_or_else(|| JumpError::Solver("no start was run".into()))?;
    let trajectory = jump.decode(&results[b].solution.x);
    let energetics = jump.energetics(&trajectory);
    let check = check(&jump, &trajectory);
    let summary = output::summary(&jump, &results, b, &trajectory, &energetics, &check);
    Ok(RunOutcome {
        jump,
        results,
        best: b,
        trajectory,
        energetics,
        check,
        summary,
    })
}

/// Write a run's files into `dir`.
pub fn write(outcome: &RunOutcome, dir: &Path) -> Result<(), JumpError> {
    let csv = output::trajectory_csv(&outcome.jump, &outcome.trajectory, &outcome.energetics);
    output::write_run(dir, &outcome.jump, outcome.best(), &outcome.summary, &csv)?;
    // The iteration log, so that `spinejump plot` can draw the convergence figure.
    crate::plot::write_history(dir, &outcome.best().solution.history)?;
    Ok(())
}
