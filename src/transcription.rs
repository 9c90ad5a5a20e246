//! The standing-jump NLP, exactly as `shared/spec/standing-jump.md` pins it down, generic over
//! any reduced generated model (`&dyn Model`).
//!
//! Layout, stage-wise (the variables of each node and its following interval together, so
//! the KKT matrix is banded in this order):
//! - node `k = 0..=N`: `Q_k`, `Qd_k`, `q_k`;
//! - interval `k = 0..N`: the contact forces `F_k` (the fore pair only before liftoff; absent
//!   ones are the constant 0), `F_s,k` (models with an explicit spine), and the accelerations
//!   `Qdd_k^0`, `Qdd_k^1` at the interval's two ends under its input, so that
//!   `dynamics(Q, Qd, Qdd, q, F, F_s) = M Qdd + b + g - J_c^T F - S F_s = 0` needs no `M^-1`;
//! - once: `k_s`, `l_rest` (co-optimized spring), `v_cx`, `v_cz` at takeoff (the objective
//!   `min -v_cx v_cz` is bilinear in them; they are tied to `torso(Q_N, Qd_N)`).
//!
//! Fixed values (the initial state, locked spine coordinates) are variables with equal bounds.

use crate::assembly::{Arg, Nlp, NlpBuilder};
use crate::config::{HindKnee, RunConfig, SpringMode};
use crate::error::JumpError;
use crate::posture::{initial_posture, Geometry, Leg, Posture};
use crate::schedule::{Schedule, SpineMode};
use crate::variant::Mechanics;
use generated::{blocks, functions, FunctionInfo, Model, SpringForm};

/// Gravity used when a model has no parameter `g` (m/s^2).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Weight `w` (m^2/s^2) of the logarithmic objective `-w (ln v_cx + ln v_cz)`
/// ([`crate::config::ObjectiveForm::Log`]). From the static guess it does not matter for any
/// `w >= 1`: the gradient at `v_cx = v_cz = v_min = 0.01` is `100 w`, and the solver's
/// gradient-based scaling (target 100) divides `w` out. Near a solution (`v ≈ 4.8 m/s`,
/// `J ≈ 23 m^2/s^2`) the gradient is `w / v`, so `w` sets the objective's size against the
/// constraints for warm starts and moving guesses. Measured (`spinejump sweep --k 50:240:8
/// --lrest 0.6:1.0:9`, the warm recipe of `solve::warm_settings`), iterations per warm point:
/// `w` = 1: 55.7, 5: 46.1, 20: 42.3, 50: 40.2, 100: 39.9, 200: 40.7 (the product form: 41.5);
/// total with the cold points' 4 starts 4684, 4026, 3859, 3497, 3659, 3599 (product 3754).
pub const LOG_OBJECTIVE_WEIGHT: f64 = 50.0;

/// Variable indices of one node.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeVars {
    pub q_body: Vec<usize>,
    pub qd_body: Vec<usize>,
    pub q_legs: [usize; 4],
}

/// Variables (or constants) of one interval.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalVars {
    /// `[F_fx, F_fz, F_hx, F_hz]`.
    pub forces: [Arg; 4],
    /// `F_s`: the spine force of explicit spine models on every interval; for implicit
    /// models the lock (constraint) force on the locked intervals only, on top of the spring,
    /// which always acts through the model's potential.
    pub spring_force: Option<usize>,
    /// Accelerations at the interval's first and last node.
    pub qdd_start: Vec<usize>,
    pub qdd_end: Vec<usize>,
}

/// The pre-impact velocities of a plastic spine lock (variant `plastic-lock`): node `node`
/// (the lock node `K4`) holds the post-impact state; the interval before it ends at
/// `Q_K4`, `qd_minus`.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactVars {
    pub node: usize,
    pub qd_minus: Vec<usize>,
}

/// Time-scaled phases (variant `free-times`). The horizon is cut at every event node of the
/// configured schedule (`T0, T3, T1, T4, T2` in node order); each piece ("phase") keeps its
/// number of intervals and gets one time step `T_s (1 + sigma)` with `sigma` a decision
/// variable in `FREE_STEP_RANGE - 1`. The fixed events `T0`, `T1`, `T2` stay where they are
/// (the phases between two of them sum to their configured duration), so the free events
/// `T3`, `T4` move within their fixed neighbours and the schedule stays ordered. An event on
/// the same node as a fixed one stays on it. A model without a spine gets the same phases
/// (cut at the configured `T3`, `T4` nodes): the control for the freer grid.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeScale {
    /// `(first interval, number of intervals, sigma variable)` of each phase, in time order.
    pub phases: Vec<(usize, usize, usize)>,
    /// The nominal time step `T_s` (s).
    pub time_step: f64,
}

impl TimeScale {
    /// The `sigma` variable of interval `k`.
    pub fn sigma_of_interval(&self, k: usize) -> usize {
        self.phases
            .iter()
            .find(|(first, len, _)| k >= *first && k < first + len)
            .map(|p| p.2)
            .expect("every interval lies in a phase")
    }

    /// The time step (s) of every interval at decision vector `x`.
    pub fn steps(&self, x: &[f64]) -> Vec<f64> {
        let mut out = Vec::new();
        for &(_, len, sg) in &self.phases {
            out.extend(std::iter::repeat_n(self.time_step * (1.0 + x[sg]), len));
        }
        out
    }
}

/// Variables of a free initial spine length (variant `free-lsmin`).
#[derive(Debug, Clone, PartialEq)]
pub struct FreeLockVars {
    /// `l_s,min - nominal` (m).
    pub delta: usize,
    /// `[fore, hind]` foot `x` minus the nominal posture's (m).
    pub feet: [usize; 2],
}

/// Where every quantity lives in the decision vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub nodes: Vec<NodeVars>,
    pub intervals: Vec<IntervalVars>,
    /// The plastic lock's pre-impact velocities (variant `plastic-lock` only).
    pub impact: Option<ImpactVars>,
    /// Variant `free-times`: the phases' time scales.
    pub time_scale: Option<TimeScale>,
    /// Variant `free-lsmin`: the deviation of `l_s,min` from the model's value (m), and of
    /// the fore and hind feet's ground points `x` from the nominal posture's (m); the initial
    /// posture then follows from the constraints (torso CoM, pitch, virtual-leg angles).
    pub lock_initial: Option<FreeLockVars>,
    /// `[k_s, l_rest]` (models with a spine).
    pub spring: Option<[Arg; 2]>,
    pub vx: usize,
    pub vz: usize,
    pub n_variables: usize,
}

/// The spine as the transcription uses it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpineSetup {
    /// Index of the spine coordinate in `Q`.
    pub coordinate: usize,
    /// Value while locked before release (`l_s,min`) and after the lock (`l_s,max`).
    pub lock_initial: f64,
    pub lock_final: f64,
    /// Parameter indices of stiffness and rest.
    pub stiffness_param: usize,
    pub rest_param: usize,
    /// Whether the spring acts through a potential in the dynamics (implicit form).
    pub implicit: bool,
}

impl SpineSetup {
    /// The elastic range `[min, max]` of the coordinate between the locks.
    pub fn range(&self) -> [f64; 2] {
        [
            self.lock_initial.min(self.lock_final),
            self.lock_initial.max(self.lock_final),
        ]
    }
}

/// Indices of the standard generated functions in the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FunctionIds {
    pub dynamics: usize,
    pub points: usize,
    pub joint_torques: usize,
    pub torso: usize,
    pub energy: usize,
    pub spring_force: Option<usize>,
}

/// A fully set-up jump: model, parameters, schedule, posture and the NLP.
pub struct Jump {
    pub model: &'static dyn Model,
    pub config: RunConfig,
    /// Model parameters after the configuration's overrides (model order).
    pub params: Vec<f64>,
    pub schedule: Schedule,
    pub geometry: Geometry,
    pub posture: Posture,
    pub spine: Option<SpineSetup>,
    pub functions: FunctionIds,
    pub layout: Layout,
    pub nlp: Nlp,
    /// Gravitational acceleration (m/s^2), the model's `g`.
    pub gravity: f64,
    /// Transcription switches of the run's modelling variants (`config.variants`).
    pub mechanics: Mechanics,
}

/// Find a generated model by name, listing the valid names otherwise.
pub fn find_model(name: &str) -> Result<&'static dyn Model, JumpError> {
    let all = crate::models::all();
    all.iter()
        .copied()
        .find(|m| m.info().name == name)
        .ok_or_else(|| JumpError::UnknownModel {
            name: name.to_string(),
            valid: all
                .iter()
                .map(|m| m.info().name)
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// The model's parameters with `overrides` applied; unknown names list the valid ones.
pub fn model_params(
    model: &dyn Model,
    overrides: &std::collections::BTreeMap<String, f64>,
) -> Result<Vec<f64>, JumpError> {
    let info = model.info();
    let mut params = info.default_params();
    for (name, value) in overrides {
        // The model files carry the limits for reference; the run reads [limits]/[spring].
        if let Some((_, target)) = crate::config::CONSTRAINT_PARAMS
            .iter()
            .find(|(n, _)| n == name)
        {
            return Err(crate::config::ConfigError::invalid(
                format!("params.{name}"),
                format!(
                    "is a constraint constant, not a model parameter: set {} (or --param {name}=...)",
                    target.split(':').next().unwrap_or(target)
                ),
            )
            .into());
        }
        let i = info.param(name).ok_or_else(|| {
            crate::config::ConfigError::invalid(
                format!("params.{name}"),
                format!(
                    "model {} has no parameter {name:?}; its parameters are: {}",
                    info.name,
                    info.params
                        .iter()
                        .map(|p| p.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        params[i] = *value;
    }
    Ok(params)
}

/// Concatenate argument blocks in the order function `f` takes them.
pub fn bind(
    model: &str,
    f: &FunctionInfo,
    given: &[(&str, &[Arg])],
) -> Result<Vec<Arg>, JumpError> {
    let mut args = vec![Arg::Const(0.0); f.n_args];
    for b in f.blocks {
        let values = given.iter().find(|(name, _)| *name == b.name).map(|(_, v)| *v).ok_or_else(|| {
            JumpError::Unsupported {
                model: model.to_string(),
                what: format!("function `{}` takes block `{}`, which the jump transcription does not provide here", f.name, b.name),
            }
        })?;
        if values.len() != b.len() {
            return Err(JumpError::Unsupported {
                model: model.to_string(),
                what: format!(
                    "block `{}` of `{}` has {} elements, expected {}",
                    b.name,
                    f.name,
                    b.len(),
                    values.len()
                ),
            });
        }
        args[b.offset..b.offset + b.len()].copy_from_slice(values);
    }
    Ok(args)
}

fn vars(v: &[usize]) -> Vec<Arg> {
    v.iter().map(|&i| Arg::Var(i)).collect()
}

impl Jump {
    /// Set up the jump of `config` on the generated model it names.
    /// The configuration's variants are expanded first (e.g. `implicit` runs `NAME_implicit`).
    pub fn build(config: &RunConfig) -> Result<Jump, JumpError> {
        config.validate()?;
        let model = find_model(&config.model)?;
        let (effective, _) = Mechanics::resolve(config, model.info().spine.is_some())?;
        let model = find_model(&effective.model)?;
        Jump::build_with_model(&effective, model)
    }

    /// Set up the jump of `config` on `model` (its name in `config` is not used).
    pub fn build_with_model(
        config: &RunConfig,
        model: &'static dyn Model,
    ) -> Result<Jump, JumpError> {
        config.validate()?;
        let (config, mechanics) = Mechanics::resolve(config, model.info().spine.is_some())?;
        let config = &config;
        let info = model.info();
        let unsupported = |what: String| JumpError::Unsupported {
            model: info.name.to_string(),
            what,
        };
        if !info.reduced {
            return Err(unsupported(
                "is a full model (legs with mass); the jump transcription needs a reduced model"
                    .into(),
            ));
        }
        let params = model_params(model, &config.params)?;
        let f = |name: &str| {
            info.function(name)
                .ok_or_else(|| unsupported(format!("has no `{name}` function")))
        };
        let mut ids = FunctionIds {
            dynamics: f(functions::DYNAMICS)?,
            points: f(functions::POINTS)?,
            joint_torques: f(functions::JOINT_TORQUES)?,
            torso: f(functions::TORSO)?,
            energy: f(functions::ENERGY)?,
            spring_force: None,
        };
        let spine = match info.spine {
            None => None,
            Some(s) => {
                ids.spring_force = Some(f(functions::SPRING_FORCE)?);
                let p = |name: &str| {
                    info.param(name).ok_or_else(|| {
                        unsupported(format!("spine parameter `{name}` is not a model parameter"))
                    })
                };
                Some(SpineSetup {
                    coordinate: s.coordinate,
                    lock_initial: params[p(s.lock_initial)?],
                    lock_final: params[p(s.lock_final)?],
                    stiffness_param: p(s.stiffness)?,
                    rest_param: p(s.rest)?,
                    implicit: s.form == SpringForm::Implicit,
                })
            }
        };
        let gravity = info.param("g").map_or(STANDARD_GRAVITY, |i| params[i]);
        let schedule = Schedule::new(&config.schedule, spine.is_some())?;
        let geometry = Geometry::new(model)?;
        let posture = initial_posture(
            &geometry,
            &params,
            &config.pose,
            spine.map(|s| (s.coordinate, s.lock_initial)),
            config.limits.knee_range,
        )?;
        check_posture(config, &geometry, &params, &posture)?;
        let mut jump = Jump {
            model,
            config: config.clone(),
            params,
            schedule,
            geometry,
            posture,
            spine,
            functions: ids,
            layout: Layout {
                nodes: vec![],
                intervals: vec![],
                impact: None,
                lock_initial: None,
                time_scale: None,
                spring: None,
                vx: 0,
                vz: 0,
                n_variables: 0,
            },
            nlp: NlpBuilder::new(model, vec![]).finish(),
            gravity,
            mechanics,
        };
        let (layout, nlp) = jump.transcribe()?;
        jump.layout = layout;
        jump.nlp = nlp;
        Ok(jump)
    }

    /// Knee limits of each leg (signed, rad): fore knee-backward, hind as configured.
    pub fn knee_bounds(&self) -> [[f64; 2]; 2] {
        let [lo, hi] = self.config.limits.knee_range;
        let hind = match self.config.pose.hind_knee {
            HindKnee::Forward => [-hi, -lo],
            HindKnee::Backward => [lo, hi],
        };
        [[lo, hi], hind]
    }

    /// Bounds of each leg angle `q_1..q_4` (rad).
    pub fn joint_bounds(&self) -> [[f64; 2]; 4] {
        let hip = self.config.limits.hip_range;
        let [kf, kh] = self.knee_bounds();
        [hip, kf, hip, kh]
    }

    fn transcribe(&self) -> Result<(Layout, Nlp), JumpError> {
        let info = self.model.info();
        let name = info.name;
        let n = info.n_coordinates();
        let sch = self.schedule;
        let lim = &self.config.limits;
        let ts = sch.time_step;
        let inf = f64::INFINITY;
        let mut b = NlpBuilder::new(self.model, self.params.clone());
        let joint_bounds = self.joint_bounds();
        let mut nodes = Vec::with_capacity(sch.n_nodes());
        let mut intervals = Vec::with_capacity(sch.n_intervals);

        let mut impact = None;
        // Free initial spine length: deviations from the nominal posture, 0 at the guess.
        let free_lock = match (self.spine, self.mechanics.free_lock_initial) {
            (Some(s), Some([lo, hi])) => {
                let hi = hi.min(s.lock_final);
                if !(lo..=hi).contains(&s.lock_initial) {
                    return Err(crate::config::ConfigError::invalid(
                        "variants",
                        format!(
                            "free-lsmin: the model's l_s,min {} m lies outside the design bounds [{lo}, {hi}] m",
                            s.lock_initial
                        ),
                    )
                    .into());
                }
                let delta = b.variable(lo - s.lock_initial, hi - s.lock_initial, 0.0);
                let feet = [b.variable(-inf, inf, 0.0), b.variable(-inf, inf, 0.0)];
                Some(FreeLockVars { delta, feet })
            }
            _ => None,
        };
        // Free event times: one time scale per phase between event nodes.
        let time_scale = if self.mechanics.free_times {
            let mut cuts = vec![0, sch.liftoff, sch.n_intervals, sch.release, sch.lock];
            cuts.sort_unstable();
            cuts.dedup();
            let [lo, hi] = crate::variant::FREE_STEP_RANGE;
            let mut phases = Vec::new();
            for w in cuts.windows(2) {
                let sg = b.variable(lo - 1.0, hi - 1.0, 0.0);
                phases.push((w[0], w[1] - w[0], sg));
            }
            // The phases between consecutive fixed events keep their total duration.
            let fixed = [0, sch.liftoff, sch.n_intervals];
            for w in fixed.windows(2) {
                let r = b.row("schedule", 0.0, 0.0);
                for &(first, len, sg) in &phases {
                    if first >= w[0] && first < w[1] {
                        b.linear(r, sg, len as f64);
                    }
                }
            }
            Some(TimeScale {
                phases,
                time_step: ts,
            })
        } else {
            None
        };
        // Variables, stage-wise.
        for k in 0..=sch.n_intervals {
            if let (Some(s), true) = (self.spine, self.mechanics.plastic_lock) {
                if k == sch.lock {
                    // Pre-impact velocities; the spine moves towards its final lock.
                    let toward = if s.lock_final >= s.lock_initial {
                        [0.0, inf]
                    } else {
                        [-inf, 0.0]
                    };
                    let qd_minus = (0..n)
                        .map(|i| {
                            let [lo, hi] = if i == s.coordinate {
                                toward
                            } else {
                                [-inf, inf]
                            };
                            b.variable(lo, hi, 0.0)
                        })
                        .collect();
                    impact = Some(ImpactVars { node: k, qd_minus });
                }
            }
            let q_body: Vec<usize> = (0..n)
                .map(|i| b.variable(-inf, inf, self.posture.q_body[i]))
                .collect();
            let qd_body: Vec<usize> = (0..n).map(|_| b.variable(-inf, inf, 0.0)).collect();
            let q_legs: [usize; 4] = std::array::from_fn(|j| {
                b.variable(
                    joint_bounds[j][0],
                    joint_bounds[j][1],
                    self.posture.q_legs[j],
                )
            });
            if k == 0 {
                for i in 0..n {
                    b.fix(qd_body[i], 0.0);
                    if free_lock.is_none() || i == self.geometry.theta {
                        b.fix(q_body[i], self.posture.q_body[i]);
                    }
                }
                // Fixed by the posture (checked against the joint ranges before).
                if free_lock.is_none() {
                    for j in 0..4 {
                        b.fix(q_legs[j], self.posture.q_legs[j]);
                    }
                }
            }
            if let Some(s) = self.spine {
                let c = s.coordinate;
                match sch.spine_node(k) {
                    SpineMode::LockedInitial if free_lock.is_some() => {
                        // l_s = l_s,min (free): l_s - delta = nominal.
                        let r = b.row("spine_lock", s.lock_initial, s.lock_initial);
                        b.linear(r, q_body[c], 1.0);
                        if let Some(f) = &free_lock {
                            b.linear(r, f.delta, -1.0);
                        }
                        b.fix(qd_body[c], 0.0);
                    }
                    SpineMode::LockedInitial => {
                        b.fix(q_body[c], s.lock_initial);
                        b.fix(qd_body[c], 0.0);
                    }
                    SpineMode::LockedFinal => {
                        b.fix(q_body[c], s.lock_final);
                        b.fix(qd_body[c], 0.0);
                    }
                    SpineMode::Elastic => {
                        let [lo, hi] = s.range();
                        match (&free_lock, s.lock_final >= s.lock_initial) {
                            // Between the free l_s,min and l_s,max.
                            (Some(f), true) => {
                                let (dlo, _) = b.bounds(f.delta);
                                b.tighten(q_body[c], s.lock_initial + dlo, hi);
                                let r = b.row("spine_range", s.lock_initial, inf);
                                b.linear(r, q_body[c], 1.0);
                                b.linear(r, f.delta, -1.0);
                            }
                            _ => b.tighten(q_body[c], lo, hi),
                        }
                    }
                }
            }
            nodes.push(NodeVars {
                q_body,
                qd_body,
                q_legs,
            });
            if k < sch.n_intervals {
                let fore = sch.fore_stance_interval(k);
                let mut force = |present: bool, lower: f64| {
                    if present {
                        Arg::Var(b.variable(lower, inf, 0.0))
                    } else {
                        Arg::Const(0.0)
                    }
                };
                let forces = [
                    force(fore, -inf),
                    force(fore, lim.f_min),
                    force(true, -inf),
                    force(true, lim.f_min),
                ];
                let spring_force = self
                    .spine
                    .filter(|s| !s.implicit || !sch.spring_interval(k))
                    .map(|_| b.variable(-inf, inf, 0.0));
                let qdd_start = (0..n).map(|_| b.variable(-inf, inf, 0.0)).collect();
                let qdd_end = (0..n).map(|_| b.variable(-inf, inf, 0.0)).collect();
                intervals.push(IntervalVars {
                    forces,
                    spring_force,
                    qdd_start,
                    qdd_end,
                });
            }
        }
        let spring = match self.spine {
            None => None,
            Some(s) => Some(match self.config.spring.mode {
                SpringMode::Fixed => [
                    Arg::Const(self.config.spring.k_s),
                    Arg::Const(self.config.spring.l_rest),
                ],
                SpringMode::Free => {
                    let sc = &self.config.spring;
                    let rest_min = sc.l_rest_min.unwrap_or(s.lock_final);
                    if rest_min > sc.l_rest_max {
                        return Err(crate::config::ConfigError::invalid(
                            "spring.l_rest_max",
                            format!("must be >= the rest length's lower bound {rest_min} m"),
                        )
                        .into());
                    }
                    let k0 = sc.k_s.clamp(sc.k_s_bounds[0], sc.k_s_bounds[1]);
                    let l0 = sc.l_rest.clamp(rest_min, sc.l_rest_max);
                    let k = b.variable(sc.k_s_bounds[0], sc.k_s_bounds[1], k0);
                    let l = b.variable(rest_min, sc.l_rest_max, l0);
                    [Arg::Var(k), Arg::Var(l)]
                }
            }),
        };
        let vx = b.variable(lim.v_min, inf, lim.v_min);
        let vz = b.variable(lim.v_min, inf, lim.v_min);
        let n_variables = b.n_variables();
        let layout = Layout {
            nodes,
            intervals,
            impact,
            lock_initial: free_lock,
            time_scale,
            spring,
            vx,
            vz,
            n_variables,
        };

        let fns = &info.functions;
        let spring_args: Vec<Arg> = spring.map(|s| s.to_vec()).unwrap_or_default();

        // Interval families.
        for k in 0..sch.n_intervals {
            let iv = &layout.intervals[k];
            let (a, z) = (&layout.nodes[k], &layout.nodes[k + 1]);
            let implicit = self.spine.is_some_and(|s| s.implicit);
            let fs: Vec<Arg> = match (implicit, iv.spring_force) {
                (false, Some(v)) => vec![Arg::Var(v)],
                _ => vec![],
            };
            // The end velocity of the interval: the pre-impact one before a plastic lock.
            let z_qd: &[usize] = match &layout.impact {
                Some(im) if im.node == k + 1 => &im.qd_minus,
                _ => &z.qd_body,
            };
            // Dynamics at both ends under the interval's input.
            for (q_node, qd_node, legs_node, qdd) in [
                (&a.q_body, &a.qd_body[..], &a.q_legs, &iv.qdd_start),
                (&z.q_body, z_qd, &z.q_legs, &iv.qdd_end),
            ] {
                let args = bind(
                    name,
                    &fns[self.functions.dynamics],
                    &[
                        (blocks::Q, &vars(q_node)),
                        (blocks::QD, &vars(qd_node)),
                        (blocks::QDD, &vars(qdd)),
                        (blocks::LEG_ANGLES, &vars(legs_node)),
                        (blocks::CONTACT_FORCES, &iv.forces),
                        (blocks::SPRING_FORCE, &fs),
                        (blocks::SPRING, &spring_args),
                    ],
                )?;
                let rows: Vec<Option<(usize, f64)>> = (0..n)
                    .map(|_| Some((b.row("dynamics", 0.0, 0.0), 1.0)))
                    .collect();
                // Implicit spine, locked interval: the lock force acts along the spine.
                if let (Some(s), true, Some(lock_force)) = (self.spine, implicit, iv.spring_force) {
                    if let Some((r, _)) = rows[s.coordinate] {
                        b.linear(r, lock_force, -1.0);
                    }
                }
                b.function(self.functions.dynamics, args, rows);
            }
            // Implicit trapezoidal rule, with the step T_s (1 + sigma) of a free-time phase.
            let sigma = layout.time_scale.as_ref().map(|t| t.sigma_of_interval(k));
            let step_terms = |b: &mut NlpBuilder, r: usize, x: usize| {
                b.linear(r, x, -ts / 2.0);
                if let Some(sg) = sigma {
                    b.bilinear(r, sg, x, -ts / 2.0);
                }
            };
            for i in 0..n {
                let r = b.row("trapezoid", 0.0, 0.0);
                b.linear(r, z.q_body[i], 1.0);
                b.linear(r, a.q_body[i], -1.0);
                step_terms(&mut b, r, a.qd_body[i]);
                step_terms(&mut b, r, z_qd[i]);
                let r = b.row("trapezoid", 0.0, 0.0);
                b.linear(r, z_qd[i], 1.0);
                b.linear(r, a.qd_body[i], -1.0);
                step_terms(&mut b, r, iv.qdd_start[i]);
                step_terms(&mut b, r, iv.qdd_end[i]);
            }
            // Joint speeds as forward differences: |q_k+1 - q_k| <= qdot_max T_s (1 + sigma).
            for j in 0..4 {
                match sigma {
                    None => {
                        let r = b.row("joint_speed", -lim.qdot_max * ts, lim.qdot_max * ts);
                        b.linear(r, z.q_legs[j], 1.0);
                        b.linear(r, a.q_legs[j], -1.0);
                    }
                    Some(sg) => {
                        for sign in [1.0, -1.0] {
                            let r = b.row("joint_speed", -inf, lim.qdot_max * ts);
                            b.linear(r, z.q_legs[j], sign);
                            b.linear(r, a.q_legs[j], -sign);
                            b.linear(r, sg, -lim.qdot_max * ts);
                        }
                    }
                }
            }
            // Joint torques of the stance legs at the interval's first node.
            let args = bind(
                name,
                &fns[self.functions.joint_torques],
                &[
                    (blocks::Q, &vars(&a.q_body)),
                    (blocks::LEG_ANGLES, &vars(&a.q_legs)),
                    (blocks::CONTACT_FORCES, &iv.forces),
                ],
            )?;
            let fore = sch.fore_stance_interval(k);
            let rows = (0..4)
                .map(|j| {
                    (j >= 2 || fore).then(|| (b.row("torque", -lim.tau_max, lim.tau_max), 1.0))
                })
                .collect();
            b.function(self.functions.joint_torques, args, rows);
            // Friction cones |F_x| <= mu F_z (F_z >= F_min is a bound).
            for foot in 0..2 {
                if let (Arg::Var(fx), Arg::Var(fz)) = (iv.forces[2 * foot], iv.forces[2 * foot + 1])
                {
                    for sign in [1.0, -1.0] {
                        let r = b.row("friction", -inf, 0.0);
                        b.linear(r, fx, sign);
                        b.linear(r, fz, -lim.mu);
                    }
                }
            }
            // Hooke's law on elastic intervals, at the interval's first node.
            if let (Some(_), Some(fsv), Some(sf), false) = (
                self.spine,
                iv.spring_force,
                self.functions.spring_force,
                implicit,
            ) {
                if sch.spring_interval(k) {
                    let r = b.row("hooke", 0.0, 0.0);
                    b.linear(r, fsv, 1.0);
                    let args = bind(
                        name,
                        &fns[sf],
                        &[
                            (blocks::Q, &vars(&a.q_body)),
                            (blocks::SPRING, &spring_args),
                        ],
                    )?;
                    b.function(sf, args, vec![Some((r, -1.0))]);
                }
            }
        }

        // Node families (node 0 is fixed and checked before the solve, unless the initial
        // spine length is free: then its posture follows from these rows).
        let pts = self.geometry.clone();
        let n_points = fns[self.functions.points].outputs.len();
        let first = if layout.lock_initial.is_some() { 0 } else { 1 };
        for k in first..=sch.n_intervals {
            let node = &layout.nodes[k];
            let mut rows: Vec<Option<(usize, f64)>> = vec![None; n_points];
            let fore_stance = sch.fore_stance_node(k);
            let foot_rows = |leg: Leg| pts.rows(leg)[2];
            // Stance feet stay where they started.
            // A free ground point moves the row: foot_x - offset = nominal.
            let free_feet = layout.lock_initial.as_ref().map(|f| f.feet);
            let pin = |rows: &mut Vec<Option<(usize, f64)>>,
                       b: &mut NlpBuilder,
                       row: usize,
                       at: [f64; 2],
                       offset: Option<usize>| {
                let r = b.row("stance_foot", at[0], at[0]);
                if let Some(v) = offset {
                    b.linear(r, v, -1.0);
                }
                rows[row] = Some((r, 1.0));
                rows[row + 1] = Some((b.row("stance_foot", at[1], at[1]), 1.0));
            };
            pin(
                &mut rows,
                &mut b,
                foot_rows(Leg::Hind),
                self.posture.hind_foot,
                free_feet.map(|f| f[1]),
            );
            if fore_stance {
                pin(
                    &mut rows,
                    &mut b,
                    foot_rows(Leg::Fore),
                    self.posture.fore_foot,
                    free_feet.map(|f| f[0]),
                );
            } else {
                rows[foot_rows(Leg::Fore) + 1] = Some((b.row("clearance", lim.z_min, inf), 1.0));
            }
            for leg in [Leg::Fore, Leg::Hind] {
                let [hip, knee, _] = pts.rows(leg);
                rows[hip + 1] = Some((b.row("clearance", lim.z_min, inf), 1.0));
                rows[knee + 1] = Some((b.row("clearance", lim.z_min, inf), 1.0));
            }
            let args = bind(
                name,
                &fns[self.functions.points],
                &[
                    (blocks::Q, &vars(&node.q_body)),
                    (blocks::LEG_ANGLES, &vars(&node.q_legs)),
                ],
            )?;
            b.function(self.functions.points, args, rows);
        }
        if let Some(f) = &layout.lock_initial {
            self.free_initial_posture(&mut b, &layout, f)?;
        }

        // Plastic lock: M(Q_K4) (Qd+ - Qd-) = 0 in every row but the spine's (its impulse is
        // the lock's); M v is the dynamics residual at zero velocity, forces and spine force
        // minus the same at zero "acceleration" (b(Q, 0) + g(Q) cancels).
        if let (Some(s), Some(im)) = (self.spine, &layout.impact) {
            let node = &layout.nodes[im.node];
            let zero = vec![Arg::Const(0.0); n];
            let legs: Vec<Arg> = self.posture.q_legs.iter().map(|&v| Arg::Const(v)).collect();
            let spring_const = [
                Arg::Const(self.config.spring.k_s),
                Arg::Const(self.config.spring.l_rest),
            ];
            let spring_c: &[Arg] = if spring_args.is_empty() {
                &[]
            } else {
                &spring_const
            };
            let rows: Vec<Option<usize>> = (0..n)
                .map(|i| (i != s.coordinate).then(|| b.row("impact", 0.0, 0.0)))
                .collect();
            for (qd, coef) in [(&node.qd_body, 1.0), (&im.qd_minus, -1.0)] {
                let args = bind(
                    name,
                    &fns[self.functions.dynamics],
                    &[
                        (blocks::Q, &vars(&node.q_body)),
                        (blocks::QD, &zero),
                        (blocks::QDD, &vars(qd)),
                        (blocks::LEG_ANGLES, &legs),
                        (blocks::CONTACT_FORCES, &[Arg::Const(0.0); 4]),
                        (blocks::SPRING_FORCE, &[Arg::Const(0.0)]),
                        (blocks::SPRING, spring_c),
                    ],
                )?;
                let rows = rows.iter().map(|r| r.map(|r| (r, coef))).collect();
                b.function(self.functions.dynamics, args, rows);
            }
        }

        // Spring design: preload bound (co-optimized spring only).
        if let (Some(_), Some(sf), Some([Arg::Var(_), Arg::Var(_)])) =
            (self.spine, self.functions.spring_force, spring)
        {
            let r = b.row("preload", -inf, self.config.spring.preload_max);
            let args = bind(
                name,
                &fns[sf],
                &[
                    (blocks::Q, &vars(&layout.nodes[0].q_body)),
                    (blocks::SPRING, &spring_args),
                ],
            )?;
            b.function(sf, args, vec![Some((r, 1.0))]);
        }

        // Takeoff.
        let last = &layout.nodes[sch.n_intervals];
        let th = self.geometry.theta;
        b.tighten(last.q_body[th], -inf, 0.0);
        b.tighten(last.qd_body[th], 0.0, inf);
        let tf = &fns[self.functions.torso];
        if tf.outputs.len() < 4 {
            return Err(JumpError::Unsupported {
                model: name.into(),
                what: "`torso` must return [p_cx, p_cz, v_cx, v_cz]".into(),
            });
        }
        let rvx = b.row("takeoff", 0.0, 0.0);
        let rvz = b.row("takeoff", 0.0, 0.0);
        let mut rows = vec![None; tf.outputs.len()];
        rows[2] = Some((rvx, 1.0));
        rows[3] = Some((rvz, 1.0));
        b.linear(rvx, layout.vx, -1.0);
        b.linear(rvz, layout.vz, -1.0);
        let args = bind(
            name,
            tf,
            &[
                (blocks::Q, &vars(&last.q_body)),
                (blocks::QD, &vars(&last.qd_body)),
                (blocks::SPRING, &spring_args),
            ],
        )?;
        b.function(self.functions.torso, args, rows);
        // Symmetric flight: thetadot v_cz + g theta = 0.
        let r = b.row("takeoff", 0.0, 0.0);
        b.bilinear(r, last.qd_body[th], layout.vz, 1.0);
        b.linear(r, last.q_body[th], self.gravity);
        // Objective: maximize v_cx v_cz (or, with the same maximizers, w (ln v_cx + ln v_cz)).
        match self.config.solver.objective {
            crate::config::ObjectiveForm::Product => {
                b.objective_bilinear(layout.vx, layout.vz, -1.0)
            }
            crate::config::ObjectiveForm::Log => {
                b.objective_log(layout.vx, -LOG_OBJECTIVE_WEIGHT);
                b.objective_log(layout.vz, -LOG_OBJECTIVE_WEIGHT);
            }
        }
        Ok((layout, b.finish()))
    }
}

impl Jump {
    /// Node times (s) at decision vector `x`: the nominal grid, or the time-scaled one of
    /// variant `free-times`.
    pub fn node_times(&self, x: &[f64]) -> Vec<f64> {
        let sch = &self.schedule;
        match &self.layout.time_scale {
            None => (0..sch.n_nodes()).map(|k| sch.time(k)).collect(),
            Some(t) => {
                let mut out = vec![sch.start];
                for h in t.steps(x) {
                    out.push(out[out.len() - 1] + h);
                }
                out
            }
        }
    }

    /// The event times `[T0, T1, T2, T3, T4]` (s) at decision vector `x`.
    pub fn event_times(&self, x: &[f64]) -> [f64; 5] {
        let t = self.node_times(x);
        let s = &self.schedule;
        [
            t[0],
            t[s.liftoff],
            t[s.n_intervals],
            t[s.release],
            t[s.lock],
        ]
    }

    /// Rows of the initial posture when `l_s,min` is free: the torso CoM at the configured
    /// `(x, z)` and each virtual leg (foot to hip) at its configured angle `alpha`,
    /// `(hip_x - foot_x) sin(alpha) - hip_z cos(alpha) = 0` with the foot at
    /// `nominal + offset` on the ground (its `z = 0` is a stance row).
    fn free_initial_posture(
        &self,
        b: &mut NlpBuilder,
        layout: &Layout,
        f: &FreeLockVars,
    ) -> Result<(), JumpError> {
        let info = self.model.info();
        let name = info.name;
        let fns = &info.functions;
        let node = &layout.nodes[0];
        let n = node.q_body.len();
        let spring_args: Vec<Arg> = layout.spring.map(|s| s.to_vec()).unwrap_or_default();
        let pose = &self.config.pose;
        let tf = &fns[self.functions.torso];
        let mut rows = vec![None; tf.outputs.len()];
        rows[0] = Some((b.row("initial_state", pose.x, pose.x), 1.0));
        rows[1] = Some((b.row("initial_state", pose.z, pose.z), 1.0));
        let args = bind(
            name,
            tf,
            &[
                (blocks::Q, &vars(&node.q_body)),
                (blocks::QD, &vec![Arg::Const(0.0); n]),
                (blocks::SPRING, &spring_args),
            ],
        )?;
        b.function(self.functions.torso, args, rows);
        let pf = &fns[self.functions.points];
        let mut rows = vec![None; pf.outputs.len()];
        for (leg, alpha, foot, offset) in [
            (
                Leg::Fore,
                pose.alpha_f_deg.to_radians(),
                self.posture.fore_foot,
                f.feet[0],
            ),
            (
                Leg::Hind,
                pose.alpha_h_deg.to_radians(),
                self.posture.hind_foot,
                f.feet[1],
            ),
        ] {
            let hip = self.geometry.rows(leg)[0];
            let rhs = foot[0] * alpha.sin();
            let r = b.row("initial_state", rhs, rhs);
            rows[hip] = Some((r, alpha.sin()));
            rows[hip + 1] = Some((r, -alpha.cos()));
            b.linear(r, offset, -alpha.sin());
        }
        let args = bind(
            name,
            pf,
            &[
                (blocks::Q, &vars(&node.q_body)),
                (blocks::LEG_ANGLES, &vars(&node.q_legs)),
            ],
        )?;
        b.function(self.functions.points, args, rows);
        Ok(())
    }
}

/// The initial posture must satisfy the constraints it cannot be moved away from.
fn check_posture(
    config: &RunConfig,
    geometry: &Geometry,
    params: &[f64],
    posture: &Posture,
) -> Result<(), JumpError> {
    let lim = &config.limits;
    let hip = lim.hip_range;
    for (j, name) in [(0, "fore hip q_1"), (2, "hind hip q_3")] {
        let q = posture.q_legs[j];
        if q < hip[0] || q > hip[1] {
            return Err(crate::posture::PostureError::Unreachable(format!(
                "the {name} would be {q:.4} rad, outside the hip range {hip:?} rad"
            ))
            .into());
        }
    }
    let p = geometry.points(&posture.q_body, &posture.q_legs, params);
    for leg in [Leg::Fore, Leg::Hind] {
        let [h, k, _] = geometry.rows(leg);
        let names = leg.point_names();
        for (row, pname) in [(h, names[0]), (k, names[1])] {
            if p[row + 1] < lim.z_min {
                return Err(crate::posture::PostureError::Unreachable(format!(
                    "the {pname} would be at z = {:.4} m, below z_min = {} m",
                    p[row + 1],
                    lim.z_min
                ))
                .into());
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Body;
    use crate::testing::RefModel;
    use solver::Problem;

    fn rigid() -> Jump {
        Jump::build_with_model(&RunConfig::default(), RefModel::new(Body::Rigid)).unwrap()
    }

    #[test]
    fn posture_puts_feet_on_the_ground_at_the_virtual_leg_angles() {
        for body in [Body::Rigid, Body::Hybrid] {
            let j = Jump::build_with_model(&RunConfig::default(), RefModel::new(body)).unwrap();
            let p = &j.posture;
            let pts = j.geometry.points(&p.q_body, &p.q_legs, &j.params);
            let c = j
                .geometry
                .torso(&p.q_body, &vec![0.0; p.q_body.len()], &j.params);
            assert!((c[0] - 0.0).abs() < 1e-12 && (c[1] - 0.25).abs() < 1e-12);
            for (leg, alpha) in [(Leg::Fore, 100f64), (Leg::Hind, 80f64)] {
                let [h, _, f] = j.geometry.rows(leg);
                assert!(
                    pts[f + 1].abs() < 1e-12,
                    "{body:?} {leg:?} foot z {}",
                    pts[f + 1]
                );
                let angle = (pts[h + 1] - pts[f + 1])
                    .atan2(pts[h] - pts[f])
                    .to_degrees();
                assert!((angle - alpha).abs() < 1e-9, "{body:?} {leg:?}: {angle}");
            }
            assert!(p.q_legs[1] > 0.0 && p.q_legs[3] < 0.0);
        }
    }

    #[test]
    fn unreachable_posture_is_an_error_before_any_solve() {
        let mut c = RunConfig::default();
        c.pose.z = 0.9;
        let e = Jump::build_with_model(&c, RefModel::new(Body::Rigid))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("unreachable"), "{e}");
    }

    #[test]
    fn unknown_parameter_lists_the_valid_ones() {
        let mut c = RunConfig::default();
        c.params.insert("m_Q".into(), 1.0);
        let e = Jump::build_with_model(&c, RefModel::new(Body::Rigid))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("params.m_Q") && e.contains("m_B"), "{e}");
        // A limit written as a model parameter would be silently unused: refused.
        let mut c = RunConfig::default();
        c.params.insert("tau_max".into(), 230.0);
        let e = Jump::build_with_model(&c, RefModel::new(Body::Rigid))
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("params.tau_max") && e.contains("limits.tau_max"),
            "{e}"
        );
    }

    #[test]
    fn sizes_and_fixed_initial_state() {
        let j = rigid();
        // 51 nodes x (3 + 3 + 4) + 50 intervals x (3 + 3) + 25 x 2 fore + 50 x 2 hind + vx, vz.
        assert_eq!(
            j.nlp.num_variables(),
            51 * 10 + 50 * 6 + 25 * 2 + 50 * 2 + 2
        );
        let (lo, hi) = j.nlp.variable_bounds_ref();
        for &i in j.layout.nodes[0]
            .q_body
            .iter()
            .chain(&j.layout.nodes[0].qd_body)
        {
            assert_eq!(lo[i], hi[i]);
        }
    }

    /// The assembled Jacobian equals a central difference of the assembled constraints, and
    /// the assembled Hessian one of the Lagrangian gradient (both through the bindings).
    #[test]
    fn assembled_derivatives_match_finite_differences() {
        let j = Jump::build_with_model(&RunConfig::default(), RefModel::new(Body::Hybrid)).unwrap();
        let nlp = &j.nlp;
        let (n, m) = (nlp.num_variables(), nlp.num_constraints());
        let mut x = crate::guess::static_guess(&j);
        // Move off the symmetric point.
        for (i, v) in x.iter_mut().enumerate() {
            *v += 1e-2 * ((i * 7919 % 13) as f64 / 13.0 - 0.5);
        }
        let structure = nlp.jacobian_structure();
        let mut vals = vec![0.0; structure.len()];
        nlp.jacobian_values(&x, &mut vals).unwrap();
        let mut dense = vec![0.0; n * m];
        for (&(r, c), v) in structure.iter().zip(&vals) {
            dense[r * n + c] += v;
        }
        let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
        let mut worst = 0.0f64;
        for c in (0..n).step_by(7) {
            let h = 1e-6;
            let mut xp = x.clone();
            xp[c] += h;
            nlp.constraints(&xp, &mut cp).unwrap();
            xp[c] -= 2.0 * h;
            nlp.constraints(&xp, &mut cm).unwrap();
            for r in 0..m {
                let fd = (cp[r] - cm[r]) / (2.0 * h);
                worst = worst.max((fd - dense[r * n + c]).abs() / (1.0 + fd.abs()));
            }
        }
        assert!(worst < 1e-5, "Jacobian mismatch {worst}");
        // Hessian of sigma f + lambda^T c against differences of the Lagrangian gradient.
        let lambda: Vec<f64> = (0..m).map(|i| ((i * 31 % 17) as f64 - 8.0) / 8.0).collect();
        let hs = nlp.hessian_structure();
        let mut hv = vec![0.0; hs.len()];
        nlp.hessian_values(&x, 0.7, &lambda, &mut hv).unwrap();
        let mut hd = vec![0.0; n * n];
        for (&(r, c), v) in hs.iter().zip(&hv) {
            assert!(r >= c);
            hd[r * n + c] += v;
            if r != c {
                hd[c * n + r] += v;
            }
        }
        let grad_l = |x: &[f64]| {
            let mut g = vec![0.0; n];
            nlp.gradient(x, &mut g).unwrap();
            let mut jv = vec![0.0; structure.len()];
            nlp.jacobian_values(x, &mut jv).unwrap();
            let mut out: Vec<f64> = g.iter().map(|v| 0.7 * v).collect();
            for (&(r, c), v) in structure.iter().zip(&jv) {
                out[c] += lambda[r] * v;
            }
            out
        };
        let mut worst = 0.0f64;
        for c in (0..n).step_by(11) {
            let h = 1e-4;
            let mut xp = x.clone();
            xp[c] += h;
            let gp = grad_l(&xp);
            xp[c] -= 2.0 * h;
            let gm = grad_l(&xp);
            for r in 0..n {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                worst = worst.max((fd - hd[r * n + c]).abs() / (1.0 + fd.abs()));
            }
        }
        // The double's own Hessian is a finite difference too: a mapping error would be O(1).
        assert!(worst < 1e-2, "Hessian mismatch {worst}");
    }

    /// Both objective forms: the value (`-w (ln v_cx + ln v_cz)` or `-v_cx v_cz`), the gradient
    /// and the Hessian against central differences, and nothing but `v_cx`, `v_cz` involved.
    #[test]
    fn objective_forms_value_and_derivatives() {
        use crate::config::ObjectiveForm;
        for form in [ObjectiveForm::Log, ObjectiveForm::Product] {
            let mut c = RunConfig::default();
            c.solver.objective = form;
            let j = Jump::build_with_model(&c, RefModel::new(Body::Rigid)).unwrap();
            let nlp = &j.nlp;
            let (n, m) = (nlp.num_variables(), nlp.num_constraints());
            let (vx, vz) = (j.layout.vx, j.layout.vz);
            let mut x = crate::guess::static_guess(&j);
            x[vx] = 2.0;
            x[vz] = 3.0;
            let expect = match form {
                ObjectiveForm::Log => -LOG_OBJECTIVE_WEIGHT * (2f64.ln() + 3f64.ln()),
                ObjectiveForm::Product => -6.0,
            };
            assert!(
                (nlp.objective(&x).unwrap() - expect).abs() < 1e-12,
                "{form:?}"
            );
            let grad = |x: &[f64]| {
                let mut g = vec![0.0; n];
                nlp.gradient(x, &mut g).unwrap();
                g
            };
            let g = grad(&x);
            assert!((0..n).all(|i| i == vx || i == vz || g[i] == 0.0));
            let hs = nlp.hessian_structure();
            let mut hv = vec![0.0; hs.len()];
            nlp.hessian_values(&x, 1.0, &vec![0.0; m], &mut hv).unwrap();
            let entry = |a: usize, b: usize| -> f64 {
                hs.iter()
                    .zip(&hv)
                    .filter(|(&(r, c), _)| (r, c) == (a.max(b), a.min(b)))
                    .map(|(_, v)| v)
                    .sum()
            };
            let h = 1e-5;
            for a in [vx, vz] {
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[a] += h;
                xm[a] -= h;
                let fd = (nlp.objective(&xp).unwrap() - nlp.objective(&xm).unwrap()) / (2.0 * h);
                assert!(
                    (fd - g[a]).abs() < 1e-8 * (1.0 + g[a].abs()),
                    "{form:?} gradient {a}"
                );
                let (gp, gm) = (grad(&xp), grad(&xm));
                for b in [vx, vz] {
                    let fd = (gp[b] - gm[b]) / (2.0 * h);
                    assert!(
                        (fd - entry(a, b)).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{form:?} Hessian {a} {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn static_guess_satisfies_the_dynamics_rows() {
        let j = rigid();
        let x = crate::guess::static_guess(&j);
        let mut c = vec![0.0; j.nlp.num_constraints()];
        j.nlp.constraints(&x, &mut c).unwrap();
        for (v, r) in c.iter().zip(j.nlp.rows()) {
            if r.family == "dynamics" {
                assert!(v.abs() < 1e-9, "{} {v}", r.family);
            }
        }
    }
}
