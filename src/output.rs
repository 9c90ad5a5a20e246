//! A run's outputs: `summary.json`, `trajectory.csv`, `solution.json` (the primal-dual point,
//! for warm starts), `config.toml` (the configuration actually used), and the stdout table.

use crate::checker::CheckReport;
use crate::energy::Energetics;
use crate::error::JumpError;
use crate::solve::StartResult;
use crate::trajectory::Trajectory;
use crate::transcription::Jump;
use serde::{Deserialize, Serialize};
use solver::WarmStart;
use std::fmt::Write as _;
use std::path::Path;

/// One start in the summary.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct StartSummary {
    pub kind: String,
    pub seed: Option<u64>,
    pub status: String,
    #[serde(rename = "D")]
    pub d: f64,
    pub iterations: usize,
    pub seconds: f64,
}

/// The rigid baseline `D_rigid` of the benefit `B = (D - D_rigid) / E_s`: the run's own
/// configuration (schedule, posture, limits, starts, seed, solver settings) solved with the
/// rigid model, its best start kept (see [`crate::run::rigid_baseline`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Baseline {
    pub model: String,
    pub status: String,
    /// The baseline's best start passed the solver's convergence test.
    pub solved: bool,
    #[serde(rename = "D")]
    pub d: f64,
    /// Iterations of all its starts.
    pub iterations: usize,
    /// Sum of its starts' solve wall times (s; starts run side by side).
    pub seconds: f64,
}

impl Baseline {
    /// `D_rigid` if the baseline solved, else `NaN` (no benefit is computed from an
    /// unconverged baseline).
    pub fn distance(&self) -> f64 {
        if self.solved {
            self.d
        } else {
            f64::NAN
        }
    }
}

/// The benefit `B = (D - D_rigid) / E_s` (m/J); `NaN` without spring energy or baseline.
pub fn benefit(d: f64, d_rigid: f64, e_s: f64) -> f64 {
    if e_s > 0.0 {
        (d - d_rigid) / e_s
    } else {
        f64::NAN
    }
}

/// `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Summary {
    pub model: String,
    pub status: String,
    pub iterations: usize,
    pub solve_seconds: f64,
    #[serde(rename = "D")]
    pub d: f64,
    pub vx: f64,
    pub vz: f64,
    #[serde(rename = "theta_T2")]
    pub theta_t2: f64,
    #[serde(rename = "thetadot_T2")]
    pub thetadot_t2: f64,
    pub k_s: Option<f64>,
    pub l_rest: Option<f64>,
    #[serde(rename = "E_m")]
    pub e_m: f64,
    #[serde(rename = "E_m_positive")]
    pub e_m_positive: f64,
    #[serde(rename = "E_m_net")]
    pub e_m_net: f64,
    #[serde(rename = "E_m_per_joint")]
    pub e_m_per_joint: Vec<[f64; 3]>,
    #[serde(rename = "E_s")]
    pub e_s: f64,
    #[serde(rename = "E_k")]
    pub e_k: f64,
    #[serde(rename = "CVR")]
    pub cvr: f64,
    /// Benefit `B = (D - D_rigid) / E_s` (m/J) against [`Summary::baseline`]; `None` for
    /// models without a spine, or when the baseline did not solve or could not be set up.
    #[serde(rename = "B", default)]
    pub b: Option<f64>,
    /// The rigid baseline of `B` (models with a spine).
    #[serde(default)]
    pub baseline: Option<Baseline>,
    /// Why there is no `B` for a model with a spine (the baseline's setup error).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline_note: Option<String>,
    pub max_violation: f64,
    /// Largest checker violation per family.
    pub violations: std::collections::BTreeMap<String, f64>,
    pub unchecked: Vec<String>,
    pub energy_audit: serde_json::Value,
    /// `[T0, T1, T2, T3, T4]` (s) of the returned solution (its own T3, T4 under free-times).
    pub schedule: [f64; 5],
    pub time_step: f64,
    pub n_variables: usize,
    pub n_constraints: usize,
    pub starts: Vec<StartSummary>,
}

/// Build the summary of the best start; `baseline` is the rigid baseline of `B` for a model
/// with a spine (`Err` says why there is none).
pub fn summary(
    jump: &Jump,
    results: &[StartResult],
    best: usize,
    t: &Trajectory,
    e: &Energetics,
    check: &CheckReport,
    baseline: Option<Result<Baseline, String>>,
) -> Summary {
    use solver::Problem;
    let r = &results[best];
    let n = jump.schedule.n_intervals;
    let th = jump.geometry.theta;
    let c = jump
        .geometry
        .torso(&t.q_body[n], &t.qd_body[n], &jump.params);
    Summary {
        model: jump.model.info().name.to_string(),
        status: format!("{:?}", r.solution.status),
        iterations: r.solution.stats.iterations,
        solve_seconds: r.solution.stats.wall_time.as_secs_f64(),
        d: r.distance,
        vx: c[2],
        vz: c[3],
        theta_t2: t.q_body[n][th],
        thetadot_t2: t.qd_body[n][th],
        k_s: t.spring.map(|s| s[0]),
        l_rest: t.spring.map(|s| s[1]),
        e_m: e.e_m,
        e_m_positive: e.e_m_positive,
        e_m_net: e.e_m_net,
        e_m_per_joint: e
            .joints
            .iter()
            .map(|j| [j.absolute, j.positive, j.net])
            .collect(),
        e_s: e.e_s,
        e_k: e.e_k,
        cvr: e.cvr,
        b: match &baseline {
            Some(Ok(b)) => Some(benefit(r.distance, b.distance(), e.e_s)).filter(|v| v.is_finite()),
            _ => None,
        },
        baseline_note: match &baseline {
            Some(Err(why)) => Some(why.clone()),
            _ => None,
        },
        baseline: baseline.and_then(Result::ok),
        max_violation: check.max_violation(),
        violations: check
            .families
            .iter()
            .map(|f| (f.family.to_string(), f.max_violation))
            .collect(),
        unchecked: check.unchecked.clone(),
        energy_audit: serde_json::to_value(e.audit).unwrap_or_default(),
        schedule: jump.event_times(&r.solution.x),
        time_step: jump.config.schedule.time_step,
        n_variables: jump.nlp.num_variables(),
        n_constraints: jump.nlp.num_constraints(),
        starts: results
            .iter()
            .map(|s| StartSummary {
                kind: s.kind.label(),
                seed: match s.kind {
                    crate::solve::StartKind::Random { seed } => Some(seed),
                    _ => None,
                },
                status: format!("{:?}", s.solution.status),
                d: s.distance,
                iterations: s.solution.stats.iterations,
                seconds: s.solution.stats.wall_time.as_secs_f64(),
            })
            .collect(),
    }
}

/// `trajectory.csv`: one row per node; interval quantities (forces, `F_s`, torques, joint
/// speeds and power) on the row of the interval's first node, empty on the last row.
pub fn trajectory_csv(jump: &Jump, t: &Trajectory, e: &Energetics) -> String {
    let coords = jump.model.info().coordinates;
    let mut s = String::from("t");
    for c in coords {
        let _ = write!(s, ",{c}");
    }
    for c in coords {
        let _ = write!(s, ",{c}_dot");
    }
    s.push_str(",q_1,q_2,q_3,q_4,q_1_dot,q_2_dot,q_3_dot,q_4_dot,F_fx,F_fz,F_hx,F_hz,F_s");
    s.push_str(",tau_1,tau_2,tau_3,tau_4,P_1,P_2,P_3,P_4\n");
    for k in 0..t.time.len() {
        let _ = write!(s, "{}", t.time[k]);
        for v in t.q_body[k].iter().chain(&t.qd_body[k]).chain(&t.q_legs[k]) {
            let _ = write!(s, ",{v}");
        }
        if k < t.forces.len() {
            let tau = e.torques[k];
            let qd = e.joint_speeds[k];
            for v in qd
                .iter()
                .chain(&t.forces[k])
                .chain([t.spring_force[k]].iter())
                .chain(&tau)
            {
                let _ = write!(s, ",{v}");
            }
            for j in 0..4 {
                let _ = write!(s, ",{}", tau[j] * qd[j]);
            }
        } else {
            s.push_str(&",".repeat(4 + 4 + 1 + 4 + 4));
        }
        s.push('\n');
    }
    s
}

/// `solution.json`: the decision vector and multipliers with the NLP's shape.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SavedSolution {
    pub model: String,
    pub n_variables: usize,
    pub n_constraints: usize,
    pub x: Vec<f64>,
    pub lambda: Vec<f64>,
    pub z_lower: Vec<f64>,
    pub z_upper: Vec<f64>,
}

/// Write every output of a run into `dir`.
pub fn write_run(
    dir: &Path,
    jump: &Jump,
    best: &StartResult,
    summary: &Summary,
    csv: &str,
) -> Result<(), JumpError> {
    use solver::Problem;
    std::fs::create_dir_all(dir).map_err(|e| JumpError::io(dir, e))?;
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| JumpError::io(&p, e))
    };
    write(
        "summary.json",
        &serde_json::to_string_pretty(summary).unwrap_or_default(),
    )?;
    write("trajectory.csv", csv)?;
    let s = &best.solution;
    let saved = SavedSolution {
        model: jump.model.info().name.to_string(),
        n_variables: jump.nlp.num_variables(),
        n_constraints: jump.nlp.num_constraints(),
        x: s.x.clone(),
        lambda: s.lambda.clone(),
        z_lower: s.z_lower.clone(),
        z_upper: s.z_upper.clone(),
    };
    write(
        "solution.json",
        &serde_json::to_string(&saved).unwrap_or_default(),
    )?;
    write("config.toml", &jump.config.to_toml())?;
    Ok(())
}

/// Read a previous run's `solution.json` from `dir` as a warm start for `jump`; the model and
/// the NLP's shape must match.
pub fn read_warm_start(dir: &Path, jump: &Jump) -> Result<WarmStart, JumpError> {
    use solver::Problem;
    let path = if dir.is_dir() {
        dir.join("solution.json")
    } else {
        dir.to_path_buf()
    };
    let err = |message: String| JumpError::WarmStart {
        path: path.display().to_string(),
        message,
    };
    let text = std::fs::read_to_string(&path).map_err(|e| err(e.to_string()))?;
    let s: SavedSolution = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    let (n, m) = (jump.nlp.num_variables(), jump.nlp.num_constraints());
    if s.model != jump.model.info().name || s.n_variables != n || s.n_constraints != m {
        return Err(err(format!(
            "was solved for model {} with {} variables and {} constraints; this run has model {} with {n} and {m}",
            s.model,
            s.n_variables,
            s.n_constraints,
            jump.model.info().name
        )));
    }
    if s.x.len() != n || s.lambda.len() != m || s.z_lower.len() != n || s.z_upper.len() != n {
        return Err(err("vector lengths do not match the declared shape".into()));
    }
    Ok(WarmStart {
        x: s.x,
        lambda: s.lambda,
        z_lower: s.z_lower,
        z_upper: s.z_upper,
    })
}

/// The stdout table of a run.
pub fn table(s: &Summary) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "model {}  status {}  iterations {}  solve {:.3} s",
        s.model, s.status, s.iterations, s.solve_seconds
    );
    let _ = writeln!(o, "  distance D        {:>10.4} m", s.d);
    let _ = writeln!(o, "  takeoff v_cx/v_cz {:>10.4} / {:.4} m/s", s.vx, s.vz);
    let _ = writeln!(
        o,
        "  theta/thetadot T2 {:>10.4} rad / {:.4} rad/s",
        s.theta_t2, s.thetadot_t2
    );
    if let (Some(k), Some(l)) = (s.k_s, s.l_rest) {
        let _ = writeln!(o, "  spring k_s/l_rest {:>10.3} N/m / {:.4} m", k, l);
    }
    let _ = writeln!(
        o,
        "  E_m abs/pos/net   {:>10.3} / {:.3} / {:.3} J",
        s.e_m, s.e_m_positive, s.e_m_net
    );
    let _ = writeln!(o, "  E_s, E_k(T2)      {:>10.3} / {:.3} J", s.e_s, s.e_k);
    let _ = writeln!(o, "  CVR               {:>10.2} %", 100.0 * s.cvr);
    if let Some(b) = &s.baseline {
        let benefit = s.b.map_or("-".to_string(), |v| format!("{v:.5}"));
        let _ = writeln!(
            o,
            "  B                 {benefit:>10} m/J (rigid baseline {}: D = {:.4} m, {})",
            b.model, b.d, b.status
        );
    } else if let Some(why) = &s.baseline_note {
        let _ = writeln!(o, "  B                 no rigid baseline: {why}");
    }
    let _ = writeln!(o, "  checker max viol. {:>10.2e}", s.max_violation);
    if s.starts.len() > 1 {
        let _ = writeln!(o, "  starts:");
        for st in &s.starts {
            let _ = writeln!(
                o,
                "    {:<20} {:<24} D {:>8.4} m  {:>4} it  {:.3} s",
                st.kind, st.status, st.d, st.iterations, st.seconds
            );
        }
    }
    o
}
