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
use generated::{blocks, functions, FunctionInfo, Model, SpringForm};

/// Gravity used when a model has no parameter `g` (m/s^2).
pub const STANDARD_GRAVITY: f64 = 9.81;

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
    /// `F_s` (explicit spine models).
    pub spring_force: Option<usize>,
    /// Accelerations at the interval's first and last node.
    pub qdd_start: Vec<usize>,
    pub qdd_end: Vec<usize>,
}

/// Where every quantity lives in the decision vector.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    pub nodes: Vec<NodeVars>,
    pub intervals: Vec<IntervalVars>,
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
    pub fn build(config: &RunConfig) -> Result<Jump, JumpError> {
        config.validate()?;
        let model = find_model(&config.model)?;
        Jump::build_with_model(config, model)
    }

    /// Set up the jump of `config` on `model` (its name in `config` is not used).
    pub fn build_with_model(
        config: &RunConfig,
        model: &'static dyn Model,
    ) -> Result<Jump, JumpError> {
        config.validate()?;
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
                if s.form != SpringForm::Explicit {
                    return Err(unsupported(
                        "uses the force-implicit spring form; the jump transcription needs the explicit form (a force input F_s)".into(),
                    ));
                }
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
                spring: None,
                vx: 0,
                vz: 0,
                n_variables: 0,
            },
            nlp: NlpBuilder::new(model, vec![]).finish(),
            gravity,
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

        // Variables, stage-wise.
        for k in 0..=sch.n_intervals {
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
                    b.fix(q_body[i], self.posture.q_body[i]);
                    b.fix(qd_body[i], 0.0);
                }
                // Fixed by the posture (checked against the joint ranges before).
                for j in 0..4 {
                    b.fix(q_legs[j], self.posture.q_legs[j]);
                }
            }
            if let Some(s) = self.spine {
                let c = s.coordinate;
                match sch.spine_node(k) {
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
                        b.tighten(q_body[c], lo, hi);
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
                let spring_force = self.spine.map(|_| b.variable(-inf, inf, 0.0));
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
            let fs: Vec<Arg> = iv
                .spring_force
                .map(|v| vec![Arg::Var(v)])
                .unwrap_or_default();
            // Dynamics at both ends under the interval's input.
            for (node, qdd) in [(a, &iv.qdd_start), (z, &iv.qdd_end)] {
                let args = bind(
                    name,
                    &fns[self.functions.dynamics],
                    &[
                        (blocks::Q, &vars(&node.q_body)),
                        (blocks::QD, &vars(&node.qd_body)),
                        (blocks::QDD, &vars(qdd)),
                        (blocks::LEG_ANGLES, &vars(&node.q_legs)),
                        (blocks::CONTACT_FORCES, &iv.forces),
                        (blocks::SPRING_FORCE, &fs),
                        (blocks::SPRING, &spring_args),
                    ],
                )?;
                let rows = (0..n)
                    .map(|_| Some((b.row("dynamics", 0.0, 0.0), 1.0)))
                    .collect();
                b.function(self.functions.dynamics, args, rows);
            }
            // Implicit trapezoidal rule.
            for i in 0..n {
                let r = b.row("trapezoid", 0.0, 0.0);
                b.linear(r, z.q_body[i], 1.0);
                b.linear(r, a.q_body[i], -1.0);
                b.linear(r, a.qd_body[i], -ts / 2.0);
                b.linear(r, z.qd_body[i], -ts / 2.0);
                let r = b.row("trapezoid", 0.0, 0.0);
                b.linear(r, z.qd_body[i], 1.0);
                b.linear(r, a.qd_body[i], -1.0);
                b.linear(r, iv.qdd_start[i], -ts / 2.0);
                b.linear(r, iv.qdd_end[i], -ts / 2.0);
            }
            // Joint speeds as forward differences.
            for j in 0..4 {
                let r = b.row("joint_speed", -lim.qdot_max * ts, lim.qdot_max * ts);
                b.linear(r, z.q_legs[j], 1.0);
                b.linear(r, a.q_legs[j], -1.0);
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
            if let (Some(_), Some(fsv), Some(sf)) =
                (self.spine, iv.spring_force, self.functions.spring_force)
            {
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

        // Node families (node 0 is fixed and checked before the solve).
        let pts = self.geometry.clone();
        let n_points = fns[self.functions.points].outputs.len();
        for k in 1..=sch.n_intervals {
            let node = &layout.nodes[k];
            let mut rows: Vec<Option<(usize, f64)>> = vec![None; n_points];
            let fore_stance = sch.fore_stance_node(k);
            let foot_rows = |leg: Leg| pts.rows(leg)[2];
            // Stance feet stay where they started.
            let pin = |rows: &mut Vec<Option<(usize, f64)>>,
                       b: &mut NlpBuilder,
                       row: usize,
                       at: [f64; 2]| {
                rows[row] = Some((b.row("stance_foot", at[0], at[0]), 1.0));
                rows[row + 1] = Some((b.row("stance_foot", at[1], at[1]), 1.0));
            };
            pin(
                &mut rows,
                &mut b,
                foot_rows(Leg::Hind),
                self.posture.hind_foot,
            );
            if fore_stance {
                pin(
                    &mut rows,
                    &mut b,
                    foot_rows(Leg::Fore),
                    self.posture.fore_foot,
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
        // Objective: maximize v_cx v_cz.
        b.objective_bilinear(layout.vx, layout.vz, -1.0);
        Ok((layout, b.finish()))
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
