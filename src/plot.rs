//! A run's figures: `spinejump plot RUN_DIR` and the paper's rigid-beside-hybrid figures.
//!
//! A run directory (written by `spinejump jump`) holds `config.toml` and `solution.json`: the
//! jump is set up again from the configuration and the solution decoded, so every figure is
//! drawn from exactly the solved decision vector (`trajectory.csv` and `summary.json` come
//! from the same vector). The solver's per-iteration history is read from `history.csv`
//! when the directory has one ([`write_history`] writes it); `spinejump jump` does not write
//! it yet, so the convergence figure is then left out and [`PlotReport::notes`] says so.
//!
//! Figures go to `<dir>/figures/`: `sequence` (stick figures over takeoff and flight, to
//! scale), `joints` (joint torque magnitude and power per joint, `T_1` and the spine's release
//! and lock marked), `convergence`, and the animation `animation.svg`; each with its CSV.

use crate::energy::Energetics;
use crate::error::JumpError;
use crate::figures::{
    animate_jump, convergence, energy, jump_sequence, ConvergencePoint, Event, FigureError,
    FigureFiles, JointSeries, JumpSequence, SequenceOptions, StickFrame, Takeoff,
};
use crate::run::RunOutcome;
use crate::trajectory::Trajectory;
use crate::transcription::Jump;
use std::path::{Path, PathBuf};

/// Why a run's figures could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Jump(#[from] JumpError),
    #[error(transparent)]
    Figure(#[from] FigureError),
    #[error("{path}: {message}")]
    Run { path: String, message: String },
}

fn run_err(path: &Path, message: impl Into<String>) -> PlotError {
    PlotError::Run {
        path: path.display().to_string(),
        message: message.into(),
    }
}

/// The files drawn, and what could not be drawn and why.
#[derive(Debug, Clone, Default)]
pub struct PlotReport {
    pub figures: Vec<FigureFiles>,
    /// The animation (SVG + CSV; no PNG).
    pub animation: Option<[PathBuf; 2]>,
    pub notes: Vec<String>,
}

impl PlotReport {
    /// Lines for stdout.
    pub fn text(&self) -> String {
        let mut o = String::new();
        for f in &self.figures {
            o.push_str(&format!("  figure {} (+ .png, .csv)\n", f.svg.display()));
        }
        if let Some([svg, _]) = &self.animation {
            o.push_str(&format!("  animation {} (+ .csv)\n", svg.display()));
        }
        for n in &self.notes {
            o.push_str(&format!("  note: {n}\n"));
        }
        o
    }
}

/// The pieces of a solved run the figures need.
pub struct RunView<'a> {
    /// Shown in legends, e.g. `"rigid"`, `"hybrid"`.
    pub label: String,
    pub jump: &'a Jump,
    pub trajectory: &'a Trajectory,
    pub energetics: &'a Energetics,
}

impl<'a> RunView<'a> {
    /// A view of an in-memory outcome, labelled with its model's name.
    pub fn of(outcome: &'a RunOutcome) -> RunView<'a> {
        RunView {
            label: outcome.summary.model.clone(),
            jump: &outcome.jump,
            trajectory: &outcome.trajectory,
            energetics: &outcome.energetics,
        }
    }

    /// The stick figure at node `k` (world frame, m).
    fn frame(&self, k: usize) -> Result<StickFrame, PlotError> {
        let j = self.jump;
        let t = self.trajectory;
        let g = &j.geometry;
        let pts = g.points(&t.q_body[k], &t.q_legs[k], &j.params);
        let at = |row: usize| [pts[row], pts[row + 1]];
        let [hf, kf, ff] = g.fore_rows.map(at);
        let [hh, kh, fh] = g.hind_rows.map(at);
        let torso = if j.spine.is_some() {
            // Each half body as a segment from its hip, the spring drawn between the two.
            let info = j.model.info();
            let param = |name: &str| {
                info.param(name).map(|i| j.params[i]).ok_or_else(|| {
                    run_err(
                        Path::new(info.name),
                        format!("model has a spine but no parameter {name:?}"),
                    )
                })
            };
            let (l_h, l_f) = (param("l_h")?, param("l_f")?);
            let th = t.q_body[k][g.theta];
            let e = [th.cos(), -th.sin()];
            vec![
                [hh, [hh[0] + l_h * e[0], hh[1] + l_h * e[1]]],
                [[hf[0] - l_f * e[0], hf[1] - l_f * e[1]], hf],
            ]
        } else {
            vec![[hh, hf]]
        };
        Ok(StickFrame {
            t: t.time[k],
            hip_f: hf,
            knee_f: kf,
            foot_f: ff,
            hip_h: hh,
            knee_h: kh,
            foot_h: fh,
            torso,
        })
    }

    /// Stick frames at every node and the takeoff state at the last one.
    pub fn sequence(&self) -> Result<JumpSequence, PlotError> {
        let t = self.trajectory;
        let n = t.time.len() - 1;
        let frames = (0..=n).map(|k| self.frame(k)).collect::<Result<_, _>>()?;
        let c = self
            .jump
            .geometry
            .torso(&t.q_body[n], &t.qd_body[n], &self.jump.params);
        let th = self.jump.geometry.theta;
        Ok(JumpSequence {
            label: self.label.clone(),
            frames,
            takeoff: Takeoff {
                t: t.time[n],
                com: [c[0], c[1]],
                velocity: [c[2], c[3]],
                pitch: t.q_body[n][th],
                pitch_rate: t.qd_body[n][th],
                gravity: self.jump.gravity,
            },
        })
    }

    /// Joint torques and powers per interval, with the events of this run's schedule:
    /// `T_1` (fore foot liftoff) and, with a spine, `T_3` (release) and `T_4` (lock).
    pub fn joints(&self) -> JointSeries {
        let e = self.energetics;
        let times = self.jump.config.schedule.times;
        let mut events = vec![Event {
            label: "T_1".into(),
            t: times[1],
        }];
        if self.jump.spine.is_some() {
            events.push(Event {
                label: "T_3".into(),
                t: times[3],
            });
            events.push(Event {
                label: "T_4".into(),
                t: times[4],
            });
        }
        JointSeries {
            label: self.label.clone(),
            node_times: self.trajectory.time.clone(),
            torque: e.torques.clone(),
            power: e
                .torques
                .iter()
                .zip(&e.joint_speeds)
                .map(|(tau, qd)| std::array::from_fn(|j| tau[j] * qd[j]))
                .collect(),
            events,
        }
    }
}

/// Draw one run's figures into `figures_dir` (created): sequence, joints, animation, and
/// convergence if `history` is given.
pub fn draw_run(
    view: &RunView<'_>,
    history: Option<&[ConvergencePoint]>,
    figures_dir: &Path,
) -> Result<PlotReport, PlotError> {
    std::fs::create_dir_all(figures_dir).map_err(|e| run_err(figures_dir, e.to_string()))?;
    let mut report = PlotReport::default();
    let seq = view.sequence()?;
    report.figures.push(jump_sequence(
        &figures_dir.join("sequence"),
        std::slice::from_ref(&seq),
        &SequenceOptions::default(),
    )?);
    report
        .figures
        .push(energy(&figures_dir.join("joints"), &[view.joints()])?);
    match history {
        Some(h) if !h.is_empty() => report.figures.push(convergence(
            &figures_dir.join("convergence"),
            &format!("{}: convergence", view.label),
            h,
        )?),
        _ => report
            .notes
            .push("no iteration history (history.csv) in the run: convergence not drawn".into()),
    }
    let a = animate_jump(&figures_dir.join("animation"), &[seq], 1.0)?;
    report.animation = Some([a.svg, a.csv]);
    Ok(report)
}

/// Draw an in-memory run's figures (convergence from its best start's history).
pub fn outcome_figures(outcome: &RunOutcome, figures_dir: &Path) -> Result<PlotReport, PlotError> {
    let history: Vec<ConvergencePoint> = outcome
        .best()
        .solution
        .history
        .iter()
        .map(ConvergencePoint::from)
        .collect();
    draw_run(&RunView::of(outcome), Some(&history), figures_dir)
}

/// Write a solve's per-iteration history as `<dir>/history.csv`
/// (`iter,objective,inf_pr,inf_du,restoration`), which [`plot_run_dir`] reads.
pub fn write_history(dir: &Path, history: &[solver::IterationLog]) -> Result<PathBuf, PlotError> {
    let path = dir.join("history.csv");
    let mut s = String::from("iter,objective,inf_pr,inf_du,restoration\n");
    for l in history {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            l.iter, l.objective, l.inf_pr, l.inf_du, l.restoration
        ));
    }
    std::fs::write(&path, s).map_err(|e| run_err(&path, e.to_string()))?;
    Ok(path)
}

/// Read `<dir>/history.csv` if present.
fn read_history(dir: &Path) -> Result<Option<Vec<ConvergencePoint>>, PlotError> {
    let path = dir.join("history.csv");
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path).map_err(|e| run_err(&path, e.to_string()))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || {
            run_err(
                &path,
                format!(
                    "line {}: expected iter,objective,inf_pr,inf_du,restoration",
                    n + 1
                ),
            )
        };
        if f.len() != 5 {
            return Err(bad());
        }
        out.push(ConvergencePoint {
            iter: f[0].parse().map_err(|_| bad())?,
            objective: f[1].parse().map_err(|_| bad())?,
            inf_pr: f[2].parse().map_err(|_| bad())?,
            inf_du: f[3].parse().map_err(|_| bad())?,
            restoration: f[4].parse().map_err(|_| bad())?,
        });
    }
    Ok(Some(out))
}

/// `spinejump plot RUN_DIR`: set the run up again from `config.toml`, decode `solution.json`,
/// and draw its figures into `RUN_DIR/figures/`.
pub fn plot_run_dir(dir: &Path) -> Result<PlotReport, PlotError> {
    let config_path = dir.join("config.toml");
    if !config_path.exists() {
        return Err(run_err(
            dir,
            "no config.toml: not a run directory written by `spinejump jump`",
        ));
    }
    let config = crate::config::RunConfig::from_file(&config_path).map_err(JumpError::from)?;
    let jump = Jump::build(&config)?;
    let warm = crate::output::read_warm_start(dir, &jump)?;
    let trajectory = jump.decode(&warm.x);
    let energetics = jump.energetics(&trajectory);
    let view = RunView {
        label: jump.model.info().name.to_string(),
        jump: &jump,
        trajectory: &trajectory,
        energetics: &energetics,
    };
    let history = read_history(dir)?;
    draw_run(&view, history.as_deref(), &dir.join("figures"))
}

/// The paper's comparison figures, rigid beside hybrid, into `out` (created):
/// `fig2_joints` (joint torque magnitude and power per joint, events marked) and
/// `fig3_sequence` (both jumps' stick figures over takeoff and flight, to scale), plus
/// `animation.svg` of both.
pub fn paper_figures(
    out: &Path,
    rigid: &RunOutcome,
    hybrid: &RunOutcome,
) -> Result<PlotReport, PlotError> {
    std::fs::create_dir_all(out).map_err(|e| run_err(out, e.to_string()))?;
    let views = [RunView::of(rigid), RunView::of(hybrid)];
    let mut report = PlotReport::default();
    let joints: Vec<JointSeries> = views.iter().map(RunView::joints).collect();
    report
        .figures
        .push(energy(&out.join("fig2_joints"), &joints)?);
    let seqs = views
        .iter()
        .map(RunView::sequence)
        .collect::<Result<Vec<_>, _>>()?;
    report.figures.push(jump_sequence(
        &out.join("fig3_sequence"),
        &seqs,
        &SequenceOptions::default(),
    )?);
    let a = animate_jump(&out.join("animation"), &seqs, 1.0)?;
    report.animation = Some([a.svg, a.csv]);
    Ok(report)
}

impl From<PlotError> for JumpError {
    /// For callers that report [`JumpError`] (e.g. `spinejump paper`).
    fn from(e: PlotError) -> JumpError {
        match e {
            PlotError::Jump(e) => e,
            other => JumpError::Io {
                path: "figures".into(),
                message: other.to_string(),
            },
        }
    }
}
