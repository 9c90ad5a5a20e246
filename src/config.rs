//! The run configuration: one TOML file (every key optional, defaults = the paper's sample
//! setup) plus command-line overrides, validated before anything is solved.
//!
//! Times are in seconds, lengths in metres, angles in **degrees** in files and flags (radians
//! everywhere inside the program), forces in newtons, torques in newton metres.
//! `configs/sample.toml` lists every key with its default.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A configuration that cannot be used, naming the field and the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A field's value breaks a rule.
    #[error("{field}: {rule}")]
    Invalid { field: String, rule: String },
    /// The file could not be read.
    #[error("cannot read {path}: {message}")]
    Io { path: String, message: String },
    /// The file is not valid TOML or does not match the schema.
    #[error("{path}: {message}")]
    Parse { path: String, message: String },
}

impl ConfigError {
    pub fn invalid(field: impl Into<String>, rule: impl Into<String>) -> Self {
        ConfigError::Invalid {
            field: field.into(),
            rule: rule.into(),
        }
    }
}

/// Arrangement of the hind leg's knee (the fore leg is always knee-backward).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum HindKnee {
    /// `q_4 < 0`: knee in front of the hip–foot line (the spec's default).
    Forward,
    /// `q_4 > 0`: knee behind the hip–foot line, like the fore leg.
    Backward,
}

/// The event times `[T0, T1, T2, T3, T4]` (s) and the time step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScheduleConfig {
    /// `[T0, T1, T2, T3, T4]`: start, fore-foot liftoff, takeoff, spine release, spine lock (s).
    /// Default `[0, 0.5, 1.0, 0.4, 0.8]`.
    pub times: [f64; 5],
    /// Transcription time step `T_s` (s); every `T_i - T0` must be a multiple of it. Default 0.02.
    pub time_step: f64,
}

impl Default for ScheduleConfig {
    fn default() -> Self {
        ScheduleConfig {
            times: [0.0, 0.5, 1.0, 0.4, 0.8],
            time_step: 0.02,
        }
    }
}

/// The initial posture: torso CoM, pitch and the two virtual-leg angles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PoseConfig {
    /// Torso CoM `x` (m). Default 0.
    pub x: f64,
    /// Torso CoM height `z` (m). Default 0.25.
    pub z: f64,
    /// Pitch `theta`, positive nose-down (deg). Default 10.
    pub theta_deg: f64,
    /// Fore virtual leg (foot to hip) angle from `+x`, counter-clockwise (deg). Default 100.
    pub alpha_f_deg: f64,
    /// Hind virtual leg angle (deg). Default 80.
    pub alpha_h_deg: f64,
    /// Hind knee arrangement. Default `forward`.
    pub hind_knee: HindKnee,
}

impl Default for PoseConfig {
    fn default() -> Self {
        PoseConfig {
            x: 0.0,
            z: 0.25,
            theta_deg: 10.0,
            alpha_f_deg: 100.0,
            alpha_h_deg: 80.0,
            hind_knee: HindKnee::Forward,
        }
    }
}

/// Constraint constants (the spec's table).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitsConfig {
    /// Coulomb friction coefficient `mu` (-). Default 0.8.
    pub mu: f64,
    /// Minimum normal force of a stance foot `F_min` (N). Default 1.
    pub f_min: f64,
    /// Minimum height of hips, knees and the swing foot `z_min` (m). Default 0.02.
    pub z_min: f64,
    /// Hip angle range (rad), both hips. Default `[-2.8, 2.8]`.
    pub hip_range: [f64; 2],
    /// Knee angle range in magnitude (rad); the sign follows the arrangement. Default `[0.1, 2.8]`.
    pub knee_range: [f64; 2],
    /// Joint torque bound `tau_max` (N m). Default 184 (= 0.8 x 230).
    pub tau_max: f64,
    /// Joint speed bound `qdot_max` (rad/s). Default 21.
    pub qdot_max: f64,
    /// Lower bound of the takeoff CoM velocities `v_cx`, `v_cz` (m/s). Default 0.01.
    pub v_min: f64,
}

impl Default for LimitsConfig {
    fn default() -> Self {
        LimitsConfig {
            mu: 0.8,
            f_min: 1.0,
            z_min: 0.02,
            hip_range: [-2.8, 2.8],
            knee_range: [0.1, 2.8],
            tau_max: 184.0,
            qdot_max: 21.0,
            v_min: 0.01,
        }
    }
}

/// Whether the spine spring is a decision (co-optimized) or given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpringMode {
    /// `k_s`, `l_rest` are decision variables within the bounds below.
    Free,
    /// `k_s`, `l_rest` fixed to the given values.
    Fixed,
}

/// The spine spring (models with a spine only; ignored otherwise).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SpringConfig {
    /// `free` (co-optimized) or `fixed`. Default `free`.
    pub mode: SpringMode,
    /// Stiffness (N/m): the initial guess when free, the value when fixed. Default 153.
    pub k_s: f64,
    /// Rest length (m): the initial guess when free, the value when fixed. Default 0.7499.
    pub l_rest: f64,
    /// Bounds of a free stiffness (N/m). Default `[1, 300]`.
    pub k_s_bounds: [f64; 2],
    /// Bounds of a free rest length (m); `None` for the lower bound means the model's final
    /// lock value (`l_s_max`). Default `[l_s_max, 1.0]`.
    pub l_rest_min: Option<f64>,
    /// Upper bound of a free rest length (m). Default 1.0.
    pub l_rest_max: f64,
    /// Upper bound of the preload force `k_s (l_rest - l_s_min)` (N). Default 150.
    pub preload_max: f64,
}

impl Default for SpringConfig {
    fn default() -> Self {
        SpringConfig {
            mode: SpringMode::Free,
            k_s: 153.0,
            l_rest: 0.7499,
            k_s_bounds: [1.0, 300.0],
            l_rest_min: None,
            l_rest_max: 1.0,
            preload_max: 150.0,
        }
    }
}

/// How the initial guesses are made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GuessConfig {
    /// Number of starts: the first is the static guess, the others random forward-moving
    /// guesses. Default 1.
    pub starts: usize,
    /// Seed of the random guesses. Default 0.
    pub seed: u64,
    /// A previous run's output directory (its `solution.json`) to warm-start from. Default none.
    pub warm_start: Option<PathBuf>,
}

impl Default for GuessConfig {
    fn default() -> Self {
        GuessConfig {
            starts: 1,
            seed: 0,
            warm_start: None,
        }
    }
}

/// The form in which the objective `J = v_cx v_cz` (maximized) is handed to the solver. Both
/// forms have the same local maximizers and KKT points (`ln` is increasing and `v_cx, v_cz >=
/// v_min > 0`); the reported figures (`D`, `J`) are the same, only the solver's objective value
/// and its path differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObjectiveForm {
    /// Minimize `-w (ln v_cx + ln v_cz)`, `w` =
    /// [`crate::transcription::LOG_OBJECTIVE_WEIGHT`]. At the static guess (`v_cx = v_cz =
    /// v_min`) the product's gradient is `v_min` small and its Hessian indefinite (a saddle),
    /// so the first barrier subproblems are solved at the saddle and μ collapses before the
    /// jump starts; the logarithm's gradient there is `w / v_min` and its Hessian positive
    /// definite. Measured from the static guess (`spinejump bench`): hybrid 85 against 162
    /// iterations, rigid 70 against 69, the paper's spring 104 against 91, same optima
    /// (README).
    #[default]
    Log,
    /// Minimize `-v_cx v_cz`, the paper's `J` as written.
    Product,
}

/// The solver settings a run exposes (the rest keep the solver's defaults).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Convergence tolerance on the scaled optimality error. Default 1e-8.
    pub tol: f64,
    /// Iteration limit. Default 3000.
    pub max_iter: usize,
    /// Wall-time limit per solve (s). Default 60.
    pub max_wall_time: f64,
    /// 0 = silent, 5 = per-iteration log on stderr. Default 0.
    pub print_level: u8,
    /// Regularize the KKT system by the inertia-free curvature test (Chiang & Zavala) instead
    /// of IPOPT's inertia-based correction. Default false (IPOPT's). Measured on the sample
    /// setup: hybrid 117 against 287 iterations, the paper's fixed spring 323 against 197
    /// (solver/README.md).
    pub inertia_free: bool,
    /// The objective's form for the solver: `"log"` (`-w (ln v_cx + ln v_cz)`) or `"product"`
    /// (`-v_cx v_cz`); same maximizers ([`ObjectiveForm`]). Default `"log"`.
    pub objective: ObjectiveForm,
    /// Run the factorization's two independent subtree tasks on two threads when a core is
    /// free (not inside sweeps with several jobs or multi-start, which already use the
    /// cores), the second thread also evaluating the trial point's Hessian and constraints
    /// during the line search; results are bit-identical either way. Default true.
    pub parallel_factorization: bool,
    /// Iterative refinement steps every KKT solve takes even when its first residual already
    /// passes the accuracy test (IPOPT's `min_refinement_steps`, whose default is 1); more
    /// are taken while the residual ratio stays above 1e-10 (at most 10). Default 0: on the
    /// jump's KKT matrices the unrefined residual ratio is about 1e-14, the obligatory step
    /// doubled the solves' time and left the iterations and optima as they were (README,
    /// "Benchmarks").
    pub min_refinement_steps: usize,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            tol: 1e-8,
            max_iter: 3000,
            max_wall_time: 60.0,
            print_level: 0,
            inertia_free: false,
            objective: ObjectiveForm::Log,
            parallel_factorization: true,
            min_refinement_steps: 0,
        }
    }
}

/// A whole run configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// Name of a generated model (`spinejump model list`). Default `rigid`.
    pub model: String,
    pub schedule: ScheduleConfig,
    pub pose: PoseConfig,
    pub limits: LimitsConfig,
    pub spring: SpringConfig,
    /// Model parameter overrides, `name = value` in SI units (names from `spinejump model list`).
    pub params: BTreeMap<String, f64>,
    pub guess: GuessConfig,
    pub solver: SolverConfig,
    /// Output directory. Default `out/jump`.
    pub out: PathBuf,
    /// Named modelling variants (see [`crate::variant::Variant`]), e.g. `["plastic-lock"]`.
    /// Default none: the spec's conventions.
    pub variants: Vec<crate::variant::Variant>,
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            model: "rigid".into(),
            schedule: ScheduleConfig::default(),
            pose: PoseConfig::default(),
            limits: LimitsConfig::default(),
            spring: SpringConfig::default(),
            params: BTreeMap::new(),
            guess: GuessConfig::default(),
            solver: SolverConfig::default(),
            out: PathBuf::from("out/jump"),
            variants: Vec::new(),
        }
    }
}

impl RunConfig {
    /// Parse a configuration from TOML text; `origin` names the source in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<RunConfig, ConfigError> {
        toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// Read a configuration file.
    pub fn from_file(path: &Path) -> Result<RunConfig, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        RunConfig::from_toml(&text, &path.display().to_string())
    }

    /// The configuration a model ships, if there is one: `configs/<model>.toml` under `root`
    /// (the repository). A model that cannot stand in the sample posture (the revolute
    /// spine's arched, locked spine) brings its own posture and spring there.
    pub fn own_file(root: &Path, model: &str) -> Option<std::path::PathBuf> {
        let path = root.join("configs").join(format!("{model}.toml"));
        path.is_file().then_some(path)
    }

    /// The configuration a run of `model` starts from: the one it ships under `root`
    /// ([`RunConfig::own_file`]), else the defaults (the paper's sample setup) with `model`.
    pub fn for_model(root: &Path, model: &str) -> Result<RunConfig, ConfigError> {
        match RunConfig::own_file(root, model) {
            Some(path) => RunConfig::from_file(&path),
            None => Ok(RunConfig {
                model: model.into(),
                ..RunConfig::default()
            }),
        }
    }

    /// The configuration as TOML (written beside a run's outputs).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// Check the model-independent rules (the model-dependent ones are checked when the
    /// problem is built): finite numbers, non-negative bounds, ordered ranges.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite = |field: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::invalid(
                    field,
                    format!("must be a finite number, got {v}"),
                ))
            }
        };
        let non_negative = |field: &str, v: f64| {
            finite(field, v)?;
            if v >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::invalid(
                    field,
                    format!("must be >= 0, got {v}"),
                ))
            }
        };
        let positive = |field: &str, v: f64| {
            finite(field, v)?;
            if v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::invalid(field, format!("must be > 0, got {v}")))
            }
        };
        let range = |field: &str, r: [f64; 2]| {
            finite(field, r[0])?;
            finite(field, r[1])?;
            if r[0] <= r[1] {
                Ok(())
            } else {
                Err(ConfigError::invalid(
                    field,
                    format!("lower {} exceeds upper {}", r[0], r[1]),
                ))
            }
        };
        if self.model.trim().is_empty() {
            return Err(ConfigError::invalid("model", "must name a generated model"));
        }
        for (i, t) in self.schedule.times.iter().enumerate() {
            finite(&format!("schedule.times[{i}]"), *t)?;
        }
        positive("schedule.time_step", self.schedule.time_step)?;
        let p = &self.pose;
        finite("pose.x", p.x)?;
        positive("pose.z", p.z)?;
        finite("pose.theta_deg", p.theta_deg)?;
        for (field, a) in [
            ("pose.alpha_f_deg", p.alpha_f_deg),
            ("pose.alpha_h_deg", p.alpha_h_deg),
        ] {
            finite(field, a)?;
            if !(a > 0.0 && a < 180.0) {
                return Err(ConfigError::invalid(
                    field,
                    format!(
                        "a virtual leg must point up from the ground: 0 < alpha < 180 deg, got {a}"
                    ),
                ));
            }
        }
        let l = &self.limits;
        non_negative("limits.mu", l.mu)?;
        non_negative("limits.f_min", l.f_min)?;
        non_negative("limits.z_min", l.z_min)?;
        range("limits.hip_range", l.hip_range)?;
        range("limits.knee_range", l.knee_range)?;
        if l.knee_range[0] < 0.0 {
            return Err(ConfigError::invalid(
                "limits.knee_range",
                "is a range of magnitudes (the sign follows the arrangement): both ends must be >= 0",
            ));
        }
        positive("limits.tau_max", l.tau_max)?;
        positive("limits.qdot_max", l.qdot_max)?;
        non_negative("limits.v_min", l.v_min)?;
        let s = &self.spring;
        positive("spring.k_s", s.k_s)?;
        positive("spring.l_rest", s.l_rest)?;
        range("spring.k_s_bounds", s.k_s_bounds)?;
        non_negative("spring.k_s_bounds", s.k_s_bounds[0])?;
        if let Some(v) = s.l_rest_min {
            positive("spring.l_rest_min", v)?;
        }
        positive("spring.l_rest_max", s.l_rest_max)?;
        non_negative("spring.preload_max", s.preload_max)?;
        for (name, v) in &self.params {
            finite(&format!("params.{name}"), *v)?;
        }
        if self.guess.starts == 0 {
            return Err(ConfigError::invalid("guess.starts", "must be at least 1"));
        }
        positive("solver.tol", self.solver.tol)?;
        positive("solver.max_wall_time", self.solver.max_wall_time)?;
        if self.solver.max_iter == 0 {
            return Err(ConfigError::invalid(
                "solver.max_iter",
                "must be at least 1",
            ));
        }
        let max_refinement = solver::Settings::default().max_refinement_steps;
        if self.solver.min_refinement_steps > max_refinement {
            return Err(ConfigError::invalid(
                "solver.min_refinement_steps",
                format!("must be at most {max_refinement} (the solver's max_refinement_steps)"),
            ));
        }
        Ok(())
    }
}

/// The constraint constants settable by name (`--param NAME=VALUE`), with what they set.
/// Names that are also model parameters (`tau_max`, `mu`, ...) set the constraint: the model
/// files carry those values for reference only, the transcription reads `[limits]`/`[spring]`.
pub const CONSTRAINT_PARAMS: [(&str, &str); 18] = [
    ("mu", "limits.mu: Coulomb friction coefficient (-)"),
    (
        "f_min",
        "limits.f_min: minimum normal force of a stance foot (N)",
    ),
    ("F_min", "limits.f_min (the model files' name)"),
    (
        "z_min",
        "limits.z_min: minimum height of hips, knees, swing foot (m)",
    ),
    ("q_hip_min", "limits.hip_range[0] (rad)"),
    ("q_hip_max", "limits.hip_range[1] (rad)"),
    ("q_knee_min", "limits.knee_range[0], magnitude (rad)"),
    ("q_knee_max", "limits.knee_range[1], magnitude (rad)"),
    ("tau_max", "limits.tau_max: joint torque bound (N m)"),
    ("qdot_max", "limits.qdot_max: joint speed bound (rad/s)"),
    (
        "v_min",
        "limits.v_min: lower bound of the takeoff v_cx, v_cz (m/s)",
    ),
    (
        "k_s",
        "spring.k_s: stiffness, guess (free) or value (fixed) (N/m)",
    ),
    (
        "l_rest",
        "spring.l_rest: rest length, guess (free) or value (fixed) (m)",
    ),
    ("k_s_min", "spring.k_s_bounds[0] (N/m)"),
    ("k_s_max", "spring.k_s_bounds[1] (N/m)"),
    ("l_rest_min", "spring.l_rest_min (m)"),
    ("l_rest_max", "spring.l_rest_max (m)"),
    (
        "preload_max",
        "spring.preload_max: bound of k_s (l_rest - l_s_min) (N)",
    ),
];

impl RunConfig {
    /// Set one parameter by name: a constraint constant of [`CONSTRAINT_PARAMS`], else a model
    /// parameter (an override in `params`) if `model_params` (the names of the models the run
    /// may use) has it; any other name is an error listing the valid ones.
    pub fn set_param(
        &mut self,
        name: &str,
        value: f64,
        model_params: &[&str],
    ) -> Result<(), ConfigError> {
        let field = format!("--param {name}");
        if !value.is_finite() {
            return Err(ConfigError::invalid(
                field,
                format!("must be a finite number, got {value}"),
            ));
        }
        let (l, s) = (&mut self.limits, &mut self.spring);
        match name {
            "mu" => l.mu = value,
            "f_min" | "F_min" => l.f_min = value,
            "z_min" => l.z_min = value,
            "q_hip_min" => l.hip_range[0] = value,
            "q_hip_max" => l.hip_range[1] = value,
            "q_knee_min" => l.knee_range[0] = value,
            "q_knee_max" => l.knee_range[1] = value,
            "tau_max" => l.tau_max = value,
            "qdot_max" => l.qdot_max = value,
            "v_min" => l.v_min = value,
            "k_s" => s.k_s = value,
            "l_rest" => s.l_rest = value,
            "k_s_min" => s.k_s_bounds[0] = value,
            "k_s_max" => s.k_s_bounds[1] = value,
            "l_rest_min" => s.l_rest_min = Some(value),
            "l_rest_max" => s.l_rest_max = value,
            "preload_max" => s.preload_max = value,
            _ if model_params.contains(&name) => {
                self.params.insert(name.to_string(), value);
            }
            _ => {
                let mut valid: Vec<&str> = CONSTRAINT_PARAMS.iter().map(|p| p.0).collect();
                for p in model_params {
                    if !valid.contains(p) {
                        valid.push(p);
                    }
                }
                return Err(ConfigError::invalid(
                    field,
                    format!(
                        "unknown parameter {name:?}; the parameters are: {}",
                        valid.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Parse `NAME=VALUE` (a `--param` flag).
pub fn parse_param(text: &str) -> Result<(String, f64), ConfigError> {
    let (name, value) = text.split_once('=').ok_or_else(|| {
        ConfigError::invalid("--param", format!("expects NAME=VALUE, got {text:?}"))
    })?;
    let name = name.trim();
    let v = value.trim().parse::<f64>().map_err(|_| {
        ConfigError::invalid(
            format!("--param {name}"),
            format!("{:?} is not a number", value.trim()),
        )
    })?;
    Ok((name.to_string(), v))
}

/// Parse a comma-separated list of exactly `N` numbers (for flags like `--schedule`).
pub fn parse_list<const N: usize>(field: &str, text: &str) -> Result<[f64; N], ConfigError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(ConfigError::invalid(
            field,
            format!(
                "expects {N} comma-separated numbers, got {} in {text:?}",
                parts.len()
            ),
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p.parse::<f64>().map_err(|_| {
            ConfigError::invalid(field, format!("{p:?} is not a number (in {text:?})"))
        })?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A model's own configuration is found under the repository (the revolute spine's, with
    /// its arched posture); the others start from the defaults with their model set.
    #[test]
    fn a_model_s_own_configuration_is_found_and_the_others_get_the_defaults() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        assert_eq!(
            RunConfig::own_file(root, "revolute"),
            Some(root.join("configs/revolute.toml"))
        );
        assert_eq!(RunConfig::own_file(root, "hybrid"), None);
        let revolute = RunConfig::for_model(root, "revolute").unwrap();
        assert_eq!(revolute.model, "revolute");
        assert_eq!(revolute.pose.theta_deg, -15.0);
        let hybrid = RunConfig::for_model(root, "hybrid").unwrap();
        assert_eq!(hybrid.model, "hybrid");
        assert_eq!(hybrid.pose.theta_deg, RunConfig::default().pose.theta_deg);
    }

    #[test]
    fn defaults_are_the_sample_setup_and_valid() {
        let c = RunConfig::default();
        c.validate().unwrap();
        assert_eq!(c.schedule.times, [0.0, 0.5, 1.0, 0.4, 0.8]);
        assert_eq!(c.pose.alpha_f_deg, 100.0);
        assert_eq!(c.limits.tau_max, 184.0);
    }

    #[test]
    fn empty_file_gives_defaults_and_round_trips() {
        let c = RunConfig::from_toml("", "x").unwrap();
        assert_eq!(c, RunConfig::default());
        let back = RunConfig::from_toml(&c.to_toml(), "y").unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn unknown_key_and_wrong_type_are_named() {
        let e = RunConfig::from_toml("[limits]\nmuu = 0.3\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("muu"), "{e}");
        let e = RunConfig::from_toml("[limits]\nmu = \"a\"\n", "f.toml").unwrap_err();
        assert!(e.to_string().contains("f.toml"), "{e}");
    }

    #[test]
    fn negative_bound_is_rejected_with_its_field() {
        let mut c = RunConfig::default();
        c.limits.tau_max = -1.0;
        let e = c.validate().unwrap_err();
        assert!(e.to_string().starts_with("limits.tau_max"), "{e}");
        let mut c = RunConfig::default();
        c.limits.mu = -0.1;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("limits.mu"));
    }

    #[test]
    fn set_param_routes_constraints_and_model_parameters() {
        let mut c = RunConfig::default();
        c.set_param("tau_max", 230.0, &["m_B"]).unwrap();
        c.set_param("F_min", 2.0, &[]).unwrap();
        c.set_param("k_s_max", 5000.0, &[]).unwrap();
        c.set_param("q_knee_min", 0.2, &[]).unwrap();
        c.set_param("m_B", 20.0, &["m_B"]).unwrap();
        assert_eq!(c.limits.tau_max, 230.0);
        assert_eq!(c.limits.f_min, 2.0);
        assert_eq!(c.spring.k_s_bounds[1], 5000.0);
        assert_eq!(c.limits.knee_range[0], 0.2);
        assert_eq!(c.params.get("m_B"), Some(&20.0));
        assert!(!c.params.contains_key("tau_max"));
        let e = c
            .set_param("m_Q", 1.0, &["m_B", "l_s_min"])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("m_Q") && e.contains("l_s_min") && e.contains("preload_max"),
            "{e}"
        );
        assert!(c.set_param("mu", f64::NAN, &[]).is_err());
        assert_eq!(parse_param(" mu = 0.5").unwrap(), ("mu".to_string(), 0.5));
        assert!(parse_param("mu")
            .unwrap_err()
            .to_string()
            .contains("NAME=VALUE"));
        assert!(parse_param("mu=x")
            .unwrap_err()
            .to_string()
            .contains("--param mu"));
    }

    #[test]
    fn list_parsing() {
        assert_eq!(parse_list::<2>("f", "1, 2.5").unwrap(), [1.0, 2.5]);
        assert!(parse_list::<2>("f", "1")
            .unwrap_err()
            .to_string()
            .contains("expects 2"));
        assert!(parse_list::<2>("f", "1,x")
            .unwrap_err()
            .to_string()
            .contains("\"x\""));
    }
}

#[cfg(test)]
mod sample_file {
    use super::*;

    /// `configs/sample.toml` documents every key with exactly the built-in defaults.
    #[test]
    fn sample_file_is_the_defaults() {
        let text = include_str!("../configs/sample.toml");
        assert_eq!(
            RunConfig::from_toml(text, "configs/sample.toml").unwrap(),
            RunConfig::default()
        );
        let keys = toml::to_string(&RunConfig::default()).unwrap();
        for line in keys.lines().filter(|l| l.contains(" = ")) {
            let key = line.split(" = ").next().unwrap();
            assert!(
                text.contains(&format!("{key} = ")),
                "configs/sample.toml does not document `{key}`"
            );
        }
    }
}
