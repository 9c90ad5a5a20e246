//! Named modelling variants of the jump (issue 6, the fidelity study).
//!
//! The default conventions are `shared/spec/standing-jump.md`'s; each variant changes one
//! modelling choice the paper leaves open or names as future work, so that its effect on the
//! rigid-against-hybrid comparison can be measured beside the default. A run may combine
//! variants (`variants = ["plastic-lock", "stiff-spring"]` in the configuration, or
//! `--variant` repeated); the list is expanded once, when the jump is set up
//! ([`Mechanics::resolve`]): the configuration-only variants rewrite the effective
//! configuration (kept in `Jump::config`), the others switch parts of the transcription.

use crate::config::{ConfigError, RunConfig};
use serde::{Deserialize, Serialize};

/// The joint torque bound of the paper's Table I (N m); the spec enforces `0.8 x` it.
pub const TAU_TABLE: f64 = 230.0;
/// The enforced torque bound of the spec (N m).
pub const TAU_ENFORCED: f64 = 184.0;
/// Upper stiffness bound (N/m) of the stiff-spring variant (the paper's future work).
pub const STIFF_K_MAX: f64 = 5000.0;
/// Upper preload bound (N) of the stiff-spring variant.
pub const STIFF_PRELOAD_MAX: f64 = 3000.0;
/// Bounds of the initial spine length `l_s,min` (m) when it is a design variable.
pub const LOCK_INITIAL_BOUNDS: [f64; 2] = [0.3, 0.5];
/// Smallest and largest time step (as multiples of `T_s`) of a spine phase whose duration is
/// free: keeps every phase non-degenerate and the grid from stretching to a coarse one.
pub const FREE_STEP_RANGE: [f64; 2] = [0.5, 1.5];

/// One named modelling variant.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum Variant {
    /// Torque bound 230 N m (the paper's Table I) for every model.
    #[serde(rename = "torque-230")]
    #[value(name = "torque-230")]
    Torque230,
    /// Torque bound 230 N m for models without a spine (rigid), 184 N m with one (hybrid).
    TorqueMixed,
    /// Torque bound 184 N m without a spine (rigid), 230 N m with one (hybrid).
    TorqueMixedReverse,
    /// The spine lock at `T4` as an instantaneous inelastic collision of the two halves
    /// (momentum conserved, relative spine velocity removed) instead of a smooth arrival.
    PlasticLock,
    /// The force-implicit model (spring potential in `b`), switching discretely between the
    /// locked and the elastic sub-model at `T3` and `T4`; a model `NAME` becomes
    /// `NAME_implicit`.
    Implicit,
    /// The initial (locked) spine length `l_s,min` a design variable in [0.3, 0.5] m.
    #[serde(rename = "free-lsmin")]
    #[value(name = "free-lsmin")]
    FreeLsMin,
    /// Stiffer springs: `k_s <= 5000 N/m`, preload `<= 3000 N`.
    StiffSpring,
    /// The spine's release and lock times `T3`, `T4` design variables (time-scaled phases);
    /// a model without a spine gets the same time-scaled grid as a control.
    FreeTimes,
}

impl Variant {
    /// Every variant, in the study's order.
    pub const ALL: [Variant; 8] = [
        Variant::Torque230,
        Variant::TorqueMixed,
        Variant::TorqueMixedReverse,
        Variant::PlasticLock,
        Variant::Implicit,
        Variant::FreeLsMin,
        Variant::StiffSpring,
        Variant::FreeTimes,
    ];

    /// The variant's name as in configurations and flags (`plastic-lock`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Variant::Torque230 => "torque-230",
            Variant::TorqueMixed => "torque-mixed",
            Variant::TorqueMixedReverse => "torque-mixed-reverse",
            Variant::PlasticLock => "plastic-lock",
            Variant::Implicit => "implicit",
            Variant::FreeLsMin => "free-lsmin",
            Variant::StiffSpring => "stiff-spring",
            Variant::FreeTimes => "free-times",
        }
    }

    /// One line saying what the variant changes.
    pub fn describe(self) -> &'static str {
        match self {
            Variant::Torque230 => "tau_max = 230 N m for both models",
            Variant::TorqueMixed => "tau_max = 230 N m rigid, 184 N m hybrid",
            Variant::TorqueMixedReverse => "tau_max = 184 N m rigid, 230 N m hybrid",
            Variant::PlasticLock => "inelastic spine lock at T4 (momentum conserved)",
            Variant::Implicit => "force-implicit hybrid model, discrete switching at T3/T4",
            Variant::FreeLsMin => "l_s,min a design variable in [0.3, 0.5] m",
            Variant::StiffSpring => "k_s <= 5000 N/m, preload <= 3000 N",
            Variant::FreeTimes => "T3, T4 design variables (time-scaled spine phases)",
        }
    }

    /// Parse a name (as in `--variant`); unknown names list the valid ones.
    pub fn parse(field: &str, name: &str) -> Result<Variant, ConfigError> {
        Variant::ALL
            .iter()
            .copied()
            .find(|v| v.name() == name.trim())
            .ok_or_else(|| {
                ConfigError::invalid(
                    field,
                    format!(
                        "unknown variant {name:?}; the variants are: {}",
                        Variant::ALL.map(Variant::name).join(", ")
                    ),
                )
            })
    }

    /// Whether the variant is one of the torque-bound choices (at most one per run).
    pub fn is_torque(self) -> bool {
        matches!(
            self,
            Variant::Torque230 | Variant::TorqueMixed | Variant::TorqueMixedReverse
        )
    }

    /// Whether the variant changes anything for a model without a spine: the torque bounds,
    /// and `free-times`, whose time-scaled grid (cut at the same nodes) the rigid model gets
    /// too, so that a longer jump cannot come from the freer grid alone.
    pub fn affects_rigid(self) -> bool {
        self.is_torque() || self == Variant::FreeTimes
    }
}

/// The transcription switches that the variants of a run select.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Mechanics {
    /// The spine lock at `T4` is a plastic collision.
    pub plastic_lock: bool,
    /// Bounds of `l_s,min` as a design variable (m), if it is one.
    pub free_lock_initial: Option<[f64; 2]>,
    /// `T3`, `T4` are design variables.
    pub free_times: bool,
}

impl Mechanics {
    /// Expand `config.variants` for a model (`has_spine`): returns the effective configuration
    /// (torque bounds, spring bounds, model name rewritten) and the transcription switches.
    /// Variants that need a spine are errors on a model without one only when the run asks
    /// for that model alone; the study applies spine-only variants to the hybrid model and
    /// runs the rigid model under its default.
    pub fn resolve(
        config: &RunConfig,
        has_spine: bool,
    ) -> Result<(RunConfig, Mechanics), ConfigError> {
        let mut c = config.clone();
        let mut m = Mechanics::default();
        let torque: Vec<Variant> = c
            .variants
            .iter()
            .copied()
            .filter(|v| v.is_torque())
            .collect();
        if torque.len() > 1 {
            return Err(ConfigError::invalid(
                "variants",
                format!(
                    "at most one torque variant, got {}",
                    torque
                        .iter()
                        .map(|v| v.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        if c.variants.contains(&Variant::PlasticLock) && c.variants.contains(&Variant::FreeTimes) {
            return Err(ConfigError::invalid(
                "variants",
                "plastic-lock and free-times cannot be combined (the checker recovers the \
                 pre-impact velocity with the nominal time step)",
            ));
        }
        for v in config.variants.clone() {
            match v {
                Variant::Torque230 => c.limits.tau_max = TAU_TABLE,
                Variant::TorqueMixed => {
                    c.limits.tau_max = if has_spine { TAU_ENFORCED } else { TAU_TABLE }
                }
                Variant::TorqueMixedReverse => {
                    c.limits.tau_max = if has_spine { TAU_TABLE } else { TAU_ENFORCED }
                }
                Variant::StiffSpring if has_spine => {
                    c.spring.k_s_bounds[1] = c.spring.k_s_bounds[1].max(STIFF_K_MAX);
                    c.spring.preload_max = c.spring.preload_max.max(STIFF_PRELOAD_MAX);
                }
                Variant::PlasticLock if has_spine => m.plastic_lock = true,
                Variant::Implicit if has_spine => {
                    if !c.model.ends_with("_implicit") {
                        c.model = format!("{}_implicit", c.model);
                    }
                }
                Variant::FreeLsMin if has_spine => m.free_lock_initial = Some(LOCK_INITIAL_BOUNDS),
                Variant::FreeTimes => m.free_times = true,
                other => {
                    return Err(ConfigError::invalid(
                        "variants",
                        format!(
                            "variant {} changes the spine; model {} has none",
                            other.name(),
                            c.model
                        ),
                    ))
                }
            }
        }
        Ok((c, m))
    }
}

impl crate::transcription::Jump {
    /// The values of the variants' own decision variables in decision vector `x`, as short
    /// text for tables (e.g. `ldot_s- = 0.41 m/s, impact loss 1.2 J`); empty without any.
    pub fn variant_design(&self, x: &[f64]) -> String {
        let mut parts = Vec::new();
        if let (Some(s), Some(im)) = (self.spine, &self.layout.impact) {
            let node = &self.layout.nodes[im.node];
            let q: Vec<f64> = node.q_body.iter().map(|&i| x[i]).collect();
            let plus: Vec<f64> = node.qd_body.iter().map(|&i| x[i]).collect();
            let minus: Vec<f64> = im.qd_minus.iter().map(|&i| x[i]).collect();
            let spring: Vec<f64> = self
                .layout
                .spring
                .map(|sp| sp.iter().map(|a| arg_value(*a, x)).collect())
                .unwrap_or_default();
            let kinetic = |qd: &[f64]| {
                self.call(
                    self.functions.energy,
                    &[
                        (generated::blocks::Q, &q),
                        (generated::blocks::QD, qd),
                        (generated::blocks::SPRING, &spring),
                    ],
                )[0]
            };
            parts.push(format!(
                "spine speed at lock {:.3}, impact loss {:.2} J",
                minus[s.coordinate],
                kinetic(&minus) - kinetic(&plus)
            ));
        }
        if self.layout.time_scale.is_some() {
            let t = self.event_times(x);
            parts.push(format!("T3 = {:.4} s, T4 = {:.4} s", t[3], t[4]));
        }
        if let (Some(s), Some(f)) = (self.spine, &self.layout.lock_initial) {
            parts.push(format!("l_s,min = {:.4} m", s.lock_initial + x[f.delta]));
        }
        parts.join(", ")
    }
}

fn arg_value(a: crate::assembly::Arg, x: &[f64]) -> f64 {
    match a {
        crate::assembly::Arg::Var(i) => x[i],
        crate::assembly::Arg::Const(v) => v,
    }
}

/// Parse a comma-separated variant list (`--variants a,b`); `default` alone is the empty list.
pub fn parse_list(field: &str, text: &str) -> Result<Vec<Variant>, ConfigError> {
    let mut out = Vec::new();
    for name in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        if name == "default" {
            continue;
        }
        let v = Variant::parse(field, name)?;
        if !out.contains(&v) {
            out.push(v);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_lists_valid() {
        for v in Variant::ALL {
            assert_eq!(Variant::parse("f", v.name()).unwrap(), v);
            let toml = toml::to_string(&RunConfig {
                variants: vec![v],
                ..RunConfig::default()
            })
            .unwrap();
            assert!(toml.contains(v.name()), "{toml}");
        }
        let e = Variant::parse("--variant", "plastik")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("plastic-lock") && e.contains("free-times"),
            "{e}"
        );
    }

    #[test]
    fn torque_variants_depend_on_the_model() {
        let mut c = RunConfig {
            variants: vec![Variant::TorqueMixed],
            ..RunConfig::default()
        };
        assert_eq!(
            Mechanics::resolve(&c, false).unwrap().0.limits.tau_max,
            230.0
        );
        assert_eq!(
            Mechanics::resolve(&c, true).unwrap().0.limits.tau_max,
            184.0
        );
        c.variants = vec![Variant::TorqueMixedReverse];
        assert_eq!(
            Mechanics::resolve(&c, false).unwrap().0.limits.tau_max,
            184.0
        );
        assert_eq!(
            Mechanics::resolve(&c, true).unwrap().0.limits.tau_max,
            230.0
        );
        c.variants = vec![Variant::Torque230, Variant::TorqueMixed];
        assert!(Mechanics::resolve(&c, true).is_err());
    }

    #[test]
    fn spine_variants_set_switches_and_refuse_a_rigid_model() {
        let mut c = RunConfig {
            model: "hybrid".into(),
            ..RunConfig::default()
        };
        c.variants = vec![
            Variant::StiffSpring,
            Variant::Implicit,
            Variant::PlasticLock,
        ];
        let (e, m) = Mechanics::resolve(&c, true).unwrap();
        assert_eq!(e.spring.k_s_bounds, [1.0, 5000.0]);
        assert_eq!(e.spring.preload_max, 3000.0);
        assert_eq!(e.model, "hybrid_implicit");
        assert!(m.plastic_lock && !m.free_times && m.free_lock_initial.is_none());
        c.model = "rigid".into();
        let err = Mechanics::resolve(&c, false).unwrap_err().to_string();
        assert!(err.contains("variants") && err.contains("spine"), "{err}");
        // The default is unchanged.
        let (d, m) = Mechanics::resolve(&RunConfig::default(), true).unwrap();
        assert_eq!(d, RunConfig::default());
        assert_eq!(m, Mechanics::default());
    }

    #[test]
    fn list_parsing() {
        assert_eq!(
            parse_list("--variants", "default, plastic-lock,plastic-lock").unwrap(),
            vec![Variant::PlasticLock]
        );
        assert!(parse_list("--variants", "nope").is_err());
    }
}
