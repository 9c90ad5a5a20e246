//! One `spinejump jump` run: set up, solve every start, check, account energy, write.

use crate::checker::{check, CheckReport};
use crate::config::RunConfig;
use crate::energy::Energetics;
use crate::error::JumpError;
use crate::output::{self, Baseline, Summary};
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

/// The model of the rigid baseline of `B`.
pub const RIGID_BASELINE_MODEL: &str = "rigid";

/// The rigid baseline of the benefit `B`: `config` (schedule, posture, limits, starts, seed,
/// solver settings; no warm start) solved with `model`, its best start kept. Fails if that
/// configuration does not set up for `model` (e.g. a parameter override it does not have).
pub fn rigid_baseline(config: &RunConfig, model: &str) -> Result<Baseline, JumpError> {
    let mut c = config.clone();
    c.model = model.to_string();
    c.guess.warm_start = None;
    let jump = Jump::build(&c)?;
    let results = jump.solve_all()?;
    let b = best(&results).ok_or_else(|| JumpError::Solver("no start was run".into()))?;
    let r = &results[b];
    Ok(Baseline {
        model: model.to_string(),
        status: format!("{:?}", r.solution.status),
        solved: r.solution.status.is_success(),
        d: r.distance,
        iterations: results.iter().map(|s| s.solution.stats.iterations).sum(),
        seconds: results
            .iter()
            .map(|s| s.solution.stats.wall_time.as_secs_f64())
            .sum(),
    })
}

/// Solve an already set-up jump; a model with a spine also gets its rigid baseline
/// ([`rigid_baseline`] with [`RIGID_BASELINE_MODEL`]) for `B` in the summary.
pub fn run_built(jump: Jump) -> Result<RunOutcome, JumpError> {
    let results = jump.solve_all()?;
    let b = best(&results).ok_or_else(|| JumpError::Solver("no start was run".into()))?;
    let trajectory = jump.decode(&results[b].solution.x);
    let energetics = jump.energetics(&trajectory);
    let check = check(&jump, &trajectory);
    let baseline = jump
        .spine
        .map(|_| rigid_baseline(&jump.config, RIGID_BASELINE_MODEL).map_err(|e| e.to_string()));
    let summary = output::summary(
        &jump,
        &results,
        b,
        &trajectory,
        &energetics,
        &check,
        baseline,
    );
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The sample setup on a 0.05 s step, few iterations: what matters here is the
    /// bookkeeping of `B`, not the optimum.
    fn coarse(model: &str) -> RunConfig {
        let mut c = RunConfig {
            model: model.into(),
            ..RunConfig::default()
        };
        c.schedule.time_step = 0.05;
        c.solver.max_iter = 150;
        c
    }

    #[test]
    fn a_spine_run_reports_b_against_the_rigid_run_of_its_configuration() {
        let o = run(&coarse("hybrid")).unwrap();
        let s = &o.summary;
        let b = s
            .baseline
            .as_ref()
            .expect("a hybrid run has a rigid baseline");
        assert_eq!(b.model, "rigid");
        // The baseline is the independent rigid run of the same configuration.
        let rigid = run(&coarse("rigid")).unwrap();
        assert!(rigid.summary.baseline.is_none() && rigid.summary.b.is_none());
        assert_eq!(b.d, rigid.summary.d);
        assert_eq!(b.status, rigid.summary.status);
        if b.solved {
            let expected = (s.d - b.d) / s.e_s;
            assert!(s.e_s > 0.0);
            assert_eq!(s.b, Some(expected));
        } else {
            assert_eq!(s.b, None, "no B from an unconverged baseline");
        }
        // summary.json carries B and its baseline.
        let json = serde_json::to_value(s).unwrap();
        assert!(json.get("B").is_some() && json["baseline"]["D"].is_number());
    }

    #[test]
    fn a_baseline_that_cannot_be_set_up_is_named_instead_of_b() {
        // A parameter only the hybrid model has: the rigid baseline refuses it.
        let mut c = coarse("hybrid");
        c.solver.max_iter = 2;
        c.params.insert("l_f".into(), 0.2);
        let o = run(&c).unwrap();
        assert!(o.summary.b.is_none() && o.summary.baseline.is_none());
        let note = o.summary.baseline_note.as_deref().unwrap();
        assert!(note.contains("l_f"), "{note}");
        assert!(output::table(&o.summary).contains("no rigid baseline"));
    }
}
