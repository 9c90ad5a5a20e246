//! `spinejump paper`: the paper's sample setup for the rigid model, the hybrid with a
//! co-optimized spring and the hybrid with the paper's spring, beside the paper's numbers.

use crate::config::{RunConfig, SpringMode};
use crate::error::JumpError;
use crate::run::{self, RunOutcome};
use std::fmt::Write as _;
use std::path::Path;

/// The paper's reported figures (its Section V).
pub mod reported {
    /// Rigid jump distance (m).
    pub const RIGID_D: f64 = 4.5545;
    /// Hybrid jump distance with the co-optimized spring (m).
    pub const HYBRID_D: f64 = 5.6086;
    /// Co-optimized stiffness (N/m) and rest length (m).
    pub const K_S: f64 = 180.0;
    pub const L_REST: f64 = 0.7832;
    /// Rigid conversion rate (-).
    pub const RIGID_CVR: f64 = 0.3102;
}

/// One row of the table.
struct Row {
    name: &'static str,
    paper_d: Option<f64>,
    outcome: RunOutcome,
}

/// Run the three setups from `base` (its starts and seed) and write everything under `out`:
/// one run directory each, the rigid-beside-hybrid figures (Fig. 2, Fig. 3, an animation) in
/// `out/figures/`, and, with `sweep`, the reduced 8 x 9 spring sweep with its contour maps
/// (Fig. 4) in `out/sweep/`.
pub fn run(base: &RunConfig, out: &Path, sweep: bool) -> Result<String, JumpError> {
    let setups: [(&'static str, &str, Option<(f64, f64)>, Option<f64>); 3] = [
        ("rigid", "rigid", None, Some(reported::RIGID_D)),
        ("hybrid", "hybrid", None, Some(reported::HYBRID_D)),
        (
            "hybrid_paper_spring",
            "hybrid",
            Some((reported::K_S, reported::L_REST)),
            None,
        ),
    ];
    // Set every run up first, so that bad input fails before any solve.
    let mut jumps = Vec::new();
    for (name, model, spring, paper_d) in setups {
        let mut c = base.clone();
        c.model = model.to_string();
        if let Some((k, l)) = spring {
            c.spring.mode = SpringMode::Fixed;
            c.spring.k_s = k;
            c.spring.l_rest = l;
        }
        c.out = out.join(name);
        jumps.push((name, paper_d, crate::Jump::build(&c)?));
    }
    let mut rows = Vec::new();
    for (name, paper_d, jump) in jumps {
        let dir = jump.config.out.clone();
        let outcome = run::run_built(jump)?;
        run::write(&outcome, &dir)?;
        rows.push(Row {
            name,
            paper_d,
            outcome,
        });
    }
    let mut text = table(&rows);
    let outcome_of = |name: &str| rows.iter().find(|r| r.name == name).map(|r| &r.outcome);
    if let (Some(rigid), Some(hybrid)) = (outcome_of("rigid"), outcome_of("hybrid")) {
        crate::plot::paper_figures(&out.join("figures"), rigid, hybrid)?;
        let _ = writeln!(
            text,
            "figures (Fig. 2, Fig. 3, animation): {}",
            out.join("figures").display()
        );
        if sweep {
            let optimum = hybrid
                .summary
                .k_s
                .zip(hybrid.summary.l_rest)
                .map(|(k_s, l_rest)| crate::figures::Optimum { k_s, l_rest });
            let report = crate::sweep::paper_sweep(base, &out.join("sweep"), optimum)?;
            let _ = writeln!(
                text,
                "\nreduced spring sweep (Fig. 4: {}):\n{}",
                out.join("sweep/figures").display(),
                report.text()
            );
        }
    }
    std::fs::create_dir_all(out).map_err(|e| JumpError::io(out, e))?;
    let path = out.join("table.md");
    std::fs::write(&path, &text).map_err(|e| JumpError::io(&path, e))?;
    Ok(text)
}

fn table(rows: &[Row]) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "| run | status | D (m) | paper D (m) | k_s (N/m) | l_rest (m) | E_m (J) | E_s (J) | E_k (J) | CVR | B (m/J) | best of | iterations | solve (s) | checker max |");
    let _ = writeln!(
        o,
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let rigid_d = rows
        .iter()
        .find(|r| r.name == "rigid")
        .map(|r| r.outcome.summary.d);
    for r in rows {
        let s = &r.outcome.summary;
        let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
        let benefit = match (rigid_d, r.name) {
            (Some(d0), name) if name != "rigid" && s.e_s > 0.0 => Some((s.d - d0) / s.e_s),
            _ => None,
        };
        let solved = r
            .outcome
            .results
            .iter()
            .filter(|x| x.solution.status.is_success())
            .count();
        let _ = writeln!(
            o,
            "| {} | {} | {:.4} | {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} % | {} | {} ({} solved) | {} | {:.3} | {:.1e} |",
            r.name,
            s.status,
            s.d,
            opt(r.paper_d, 4),
            opt(s.k_s, 1),
            opt(s.l_rest, 4),
            s.e_m,
            s.e_s,
            s.e_k,
            100.0 * s.cvr,
            opt(benefit, 4),
            s.starts.len(),
            solved,
            s.iterations,
            s.solve_seconds,
            s.max_violation
        );
    }
    if let (Some(d0), Some(h)) = (rigid_d, rows.iter().find(|r| r.name == "hybrid")) {
        let gain = (h.outcome.summary.d - d0) / d0;
        let paper_gain = (reported::HYBRID_D - reported::RIGID_D) / reported::RIGID_D;
        let _ = writeln!(
            o,
            "\nhybrid vs rigid: {:+.1} % here, {:+.1} % in the paper",
            100.0 * gain,
            100.0 * paper_gain
        );
    }
    if let Some(r) = rows.iter().find(|r| r.name == "rigid") {
        let _ = writeln!(
            o,
            "rigid CVR: {:.2} % here, {:.2} % in the paper",
            100.0 * r.outcome.summary.cvr,
            100.0 * reported::RIGID_CVR
        );
    }
    let _ = writeln!(
        o,
        "paper's co-optimized spring: k_s = {} N/m, l_rest = {} m",
        reported::K_S,
        reported::L_REST
    );
    o
}

/// The variant rows beside the default ones: the fidelity study ([`crate::study`]) of
/// `variants` with the study's [`crate::study::DEFAULT_STARTS`] starts (the paper table's
/// few starts miss one of the study's optima), written under `out/study/`; returns its
/// table. Behind `spinejump paper --variants`, because every variant costs two more solves.
pub fn variant_rows(
    base: &RunConfig,
    out: &Path,
    variants: &[crate::variant::Variant],
    command: &str,
) -> Result<String, JumpError> {
    let o = crate::study::StudyOptions {
        base: base.clone(),
        starts: crate::study::DEFAULT_STARTS,
        variants: variants.to_vec(),
        out: out.join("study"),
        progress: true,
        command: command.to_string(),
    };
    let study = crate::study::run(&o)?;
    Ok(format!(
        "\nmodelling variants (best of {} starts each; {}):\n{}",
        study.starts,
        out.join("study/report.md").display(),
        crate::study::table(&study)
    ))
}
