//! The independent checker: re-evaluates every constraint family of the spec on a returned
//! trajectory with the hand-written [`crate::reference`] physics (not the generated functions,
//! not the NLP's rows) and reports the largest violation of each family.
//!
//! Violations are in the units of the constraint (m, rad, N, N m, m/s, kg m/s); a satisfied
//! inequality contributes 0.
//!
//! Variants (`crate::variant`): the force-implicit spine is checked with the spring force
//! `k_s (l_rest - l_s)` at each node (plus the lock force on the locked intervals); a plastic lock with the pre-impact velocity `Qd-` recovered from the stored states by
//! the reference physics (the interval's velocity trapezoid solved for its end velocity), then
//! the interval's position trapezoid, the impact map `M(Q) (Qd+ - Qd-) = 0` off the spine row,
//! the torso's linear momentum across the lock (`impact_momentum`), and the spine moving into
//! its stop before the lock. The reference knows the rigid, hybrid and revolute bodies;
//! models it does not know get the model-independent families only (forces, joint ranges and
//! speeds, spine locks and spring) and a note in `unchecked`.

use crate::config::SpringMode;
use crate::reference::{Body, Params};
use crate::schedule::SpineMode;
use crate::trajectory::Trajectory;
use crate::transcription::Jump;
use serde::Serialize;

/// Largest violation of one family.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FamilyViolation {
    pub family: &'static str,
    pub max_violation: f64,
    /// Where (node or interval index) the largest violation occurs.
    pub at: usize,
}

/// The checker's report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    pub families: Vec<FamilyViolation>,
    /// Families that could not be checked independently, and why.
    pub unchecked: Vec<String>,
}

impl CheckReport {
    /// Largest violation over all families.
    pub fn max_violation(&self) -> f64 {
        self.families
            .iter()
            .map(|f| f.max_violation)
            .fold(0.0, f64::max)
    }

    /// The named family's violation.
    pub fn family(&self, name: &str) -> Option<f64> {
        self.families
            .iter()
            .find(|f| f.family == name)
            .map(|f| f.max_violation)
    }
}

#[derive(Default)]
struct Tally {
    families: Vec<FamilyViolation>,
}

impl Tally {
    fn add(&mut self, family: &'static str, at: usize, violation: f64) {
        let v = if violation.is_nan() {
            f64::INFINITY
        } else {
            violation.max(0.0)
        };
        match self.families.iter_mut().find(|f| f.family == family) {
            Some(f) => {
                if v > f.max_violation {
                    f.max_violation = v;
                    f.at = at;
                }
            }
            None => self.families.push(FamilyViolation {
                family,
                max_violation: v,
                at,
            }),
        }
    }
    fn eq(&mut self, family: &'static str, at: usize, residual: f64) {
        self.add(family, at, residual.abs());
    }
    fn range(&mut self, family: &'static str, at: usize, v: f64, lo: f64, hi: f64) {
        self.add(family, at, (lo - v).max(v - hi));
    }
}

/// The spine force acting on interval `k` at node `node`: the input `F_s`, or for the
/// force-implicit model the spring's own force `k_s (l_rest - l_s)` at that node (it always
/// acts, preloaded while locked) plus a locked interval's stored lock force.
fn spine_force(jump: &Jump, t: &Trajectory, k: usize, node: usize) -> f64 {
    match (jump.spine, t.spring) {
        (Some(s), Some([k_s, l_rest])) if s.implicit => {
            let lock = if jump.schedule.spring_interval(k) {
                0.0
            } else {
                t.spring_force[k]
            };
            k_s * (l_rest - t.q_body[node][s.coordinate]) + lock
        }
        _ => t.spring_force[k],
    }
}

/// Variant `free-times`: the time step of each phase as the trajectory implies it (least
/// squares of both trapezoid rows over the phase's intervals, with the reference
/// accelerations), checked against the step bounds and the fixed events' durations. The
/// dynamics family then checks every trapezoid row with these steps, so a trajectory whose
/// intervals in one phase disagree on the step fails there.
fn implied_steps(
    jump: &Jump,
    t: &Trajectory,
    body: Body,
    p: &Params,
    scale: &crate::transcription::TimeScale,
    tally: &mut Tally,
) -> Vec<f64> {
    let ts = scale.time_step;
    let mut steps = Vec::new();
    let mut phase_steps = Vec::new();
    for &(first, len, _) in &scale.phases {
        let (mut num, mut den) = (0.0, 0.0);
        for k in first..first + len {
            let (a, b) = (k, k + 1);
            let acc = |node: usize| {
                body.acceleration(
                    p,
                    &t.q_body[node],
                    &t.qd_body[node],
                    &t.q_legs[node],
                    &t.forces[k],
                    spine_force(jump, t, k, node),
                )
            };
            let (acc_a, acc_b) = (acc(a), acc(b));
            for i in 0..body.n() {
                let (dq, sq) = (
                    t.q_body[b][i] - t.q_body[a][i],
                    0.5 * (t.qd_body[a][i] + t.qd_body[b][i]),
                );
                let (dv, sv) = (
                    t.qd_body[b][i] - t.qd_body[a][i],
                    0.5 * (acc_a[i] + acc_b[i]),
                );
                num += dq * sq + dv * sv;
                den += sq * sq + sv * sv;
            }
        }
        let h = if den > 0.0 { num / den } else { ts };
        let [lo, hi] = crate::variant::FREE_STEP_RANGE;
        tally.range("design_bounds", first, h, lo * ts, hi * ts);
        phase_steps.push((first, len, h));
        steps.extend(std::iter::repeat_n(h, len));
    }
    let sch = &jump.schedule;
    let fixed = [0, sch.liftoff, sch.n_intervals];
    for w in fixed.windows(2) {
        let total: f64 = phase_steps
            .iter()
            .filter(|(first, _, _)| *first >= w[0] && *first < w[1])
            .map(|(_, len, h)| *len as f64 * h)
            .sum();
        tally.eq("schedule", w[0], total - (w[1] - w[0]) as f64 * ts);
    }
    steps
}

/// The end velocity `v` of an interval that solves its velocity trapezoid
/// `v = qd_a + ts/2 (acc_a + acc_b(v))` (fixed-point iteration: `ts/2 d acc/d qd` is small
/// for these bodies; stops at a change below 1e-15 m/s or after 100 rounds).
pub fn pre_impact_velocity(
    qd_a: &[f64],
    acc_a: &[f64],
    ts: f64,
    acc_b: impl Fn(&[f64]) -> Vec<f64>,
) -> Vec<f64> {
    let step = |v: &[f64]| -> Vec<f64> {
        let ab = acc_b(v);
        (0..qd_a.len())
            .map(|i| qd_a[i] + ts / 2.0 * (acc_a[i] + ab[i]))
            .collect()
    };
    let mut v = step(qd_a);
    for _ in 0..100 {
        let next = step(&v);
        let change = next
            .iter()
            .zip(&v)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        v = next;
        if change < 1e-15 || change.is_nan() {
            break;
        }
    }
    v
}

/// The plastic lock at node `k`: `M (Qd+ - Qd-)` vanishes off the spine row, the torso's
/// linear momentum is unchanged, and the spine moved into its stop.
#[allow(clippy::too_many_arguments)]
fn check_impact(
    tally: &mut Tally,
    body: Body,
    p: &Params,
    s: crate::transcription::SpineSetup,
    k: usize,
    q: &[f64],
    qd_minus: &[f64],
    qd_plus: &[f64],
) {
    let n = body.n();
    let m = body.mass_matrix(p, q);
    for i in (0..n).filter(|&i| i != s.coordinate) {
        let r: f64 = (0..n)
            .map(|j| m[i * n + j] * (qd_plus[j] - qd_minus[j]))
            .sum();
        tally.eq("impact", k, r);
    }
    let (before, after) = (
        body.linear_momentum(p, q, qd_minus),
        body.linear_momentum(p, q, qd_plus),
    );
    for d in 0..2 {
        tally.eq("impact_momentum", k, after[d] - before[d]);
    }
    let toward = if s.lock_final >= s.lock_initial {
        1.0
    } else {
        -1.0
    };
    tally.add("impact", k, -toward * qd_minus[s.coordinate]);
}

/// Whether the reference physics of `body` is the mechanics of `jump`'s model. A body is
/// recognized by its model's coordinate names, so a model file that keeps them but moves a
/// joint or a mass (a copied revolute spine with its pin elsewhere, say) must not be checked
/// against the wrong equations. Compared at the trajectory's first and last nodes: the hips,
/// knees and feet, and the mass matrix (the generated dynamics residual's change per unit
/// acceleration, in which every force term cancels). `Err` says what differs.
fn reference_matches(jump: &Jump, body: Body, p: &Params, t: &Trajectory) -> Result<(), String> {
    let n = body.n();
    let tol = |a: f64, b: f64| (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()));
    for k in [0, t.q_body.len() - 1] {
        let (q, ql) = (&t.q_body[k], &t.q_legs[k]);
        let points = jump.geometry.points(q, ql, &jump.params);
        let legs = body.legs(p, q, ql);
        let reference = legs.iter().flat_map(|l| [l.hip, l.knee, l.foot]).flatten();
        if points.len() != 12 || !points.iter().zip(reference).all(|(a, b)| tol(*a, b)) {
            return Err(format!("its hips, knees or feet at node {k}"));
        }
        let zero = vec![0.0; n];
        let residual =
            |qdd: &[f64]| jump.dynamics_residual(q, &zero, qdd, ql, &[0.0; 4], 0.0, &[1.0, 1.0]);
        let base = residual(&zero);
        let m = body.mass_matrix(p, q);
        for j in 0..n {
            let mut e = zero.clone();
            e[j] = 1.0;
            let column = residual(&e);
            if (0..n).any(|i| !tol(column[i] - base[i], m[i * n + j])) {
                return Err(format!("its mass matrix (column {j}) at node {k}"));
            }
        }
    }
    Ok(())
}

/// Check a trajectory of `jump` against the spec.
pub fn check(jump: &Jump, t: &Trajectory) -> CheckReport {
    let info = jump.model.info();
    let names: Vec<&str> = info.params.iter().map(|p| p.name).collect();
    let p = Params::from_named(&names, &jump.params);
    let mut unchecked = Vec::new();
    let body = Body::from_coordinates(info.coordinates).filter(|&b| {
        match reference_matches(jump, b, &p, t) {
            Ok(()) => true,
            Err(what) => {
                unchecked.push(format!(
                    "the reference physics' {b:?} body, which model {} names its coordinates \
                     after, differs from the model in {what}: the body's families are not checked",
                    info.name
                ));
                false
            }
        }
    });
    let cfg = &jump.config;
    let lim = &cfg.limits;
    let sch = &jump.schedule;
    let ts = sch.time_step;
    let g = jump.gravity;
    let mut tally = Tally::default();
    let n_int = sch.n_intervals;
    let spring = t.spring;
    // The time step of every interval (variant free-times: as the trajectory implies it).
    let steps: Vec<f64> = match (&jump.layout.time_scale, body) {
        (None, _) => vec![ts; n_int],
        (Some(scale), Some(body)) => implied_steps(jump, t, body, &p, scale, &mut tally),
        (Some(_), None) => {
            unchecked.push(format!(
                "time steps: the reference physics does not know model {}, the nominal step is used",
                info.name
            ));
            vec![ts; n_int]
        }
    };

    // Inputs and joints (model-independent).
    let bounds = jump.joint_bounds();
    for (k, q) in t.q_legs.iter().enumerate() {
        for j in 0..4 {
            tally.range("joint_range", k, q[j], bounds[j][0], bounds[j][1]);
        }
    }
    for k in 0..n_int {
        for j in 0..4 {
            let dq = t.q_legs[k + 1][j] - t.q_legs[k][j];
            tally.add("joint_speed", k, dq.abs() - lim.qdot_max * steps[k]);
        }
        let f = t.forces[k];
        let fore = sch.fore_stance_interval(k);
        for foot in 0..2 {
            let (fx, fz) = (f[2 * foot], f[2 * foot + 1]);
            if foot == 0 && !fore {
                // A swing foot carries no force.
                tally.eq("swing_force", k, fx.hypot(fz));
                continue;
            }
            tally.add("friction", k, fx.abs() - lim.mu * fz);
            tally.add("normal_force", k, lim.f_min - fz);
        }
    }

    // Spine locks, Hooke's law, spring design.
    let implicit = jump.spine.is_some_and(|s| s.implicit);
    if let Some(s) = jump.spine {
        let c = s.coordinate;
        // Variant free-lsmin: l_s,min is the trajectory's initial spine length, within bounds.
        let lock_initial = match jump.mechanics.free_lock_initial {
            Some([dlo, dhi]) => {
                let l0 = t.q_body[0][c];
                tally.range("design_bounds", 0, l0, dlo, dhi.min(s.lock_final));
                l0
            }
            None => s.lock_initial,
        };
        let s = crate::transcription::SpineSetup { lock_initial, ..s };
        let [lo, hi] = s.range();
        for k in 0..=n_int {
            let (l, ld) = (t.q_body[k][c], t.qd_body[k][c]);
            match sch.spine_node(k) {
                SpineMode::LockedInitial => {
                    tally.eq("spine_lock", k, l - s.lock_initial);
                    tally.eq("spine_lock", k, ld);
                }
                SpineMode::LockedFinal => {
                    tally.eq("spine_lock", k, l - s.lock_final);
                    tally.eq("spine_lock", k, ld);
                }
                SpineMode::Elastic => tally.range("spine_range", k, l, lo, hi),
            }
        }
        match spring {
            Some([k_s, l_rest]) => {
                for k in 0..n_int {
                    if sch.spring_interval(k) && !implicit {
                        tally.eq(
                            "hooke",
                            k,
                            t.spring_force[k] - k_s * (l_rest - t.q_body[k][c]),
                        );
                    }
                }
                let sc = &cfg.spring;
                match sc.mode {
                    SpringMode::Free => {
                        tally.range("spring_bounds", 0, k_s, sc.k_s_bounds[0], sc.k_s_bounds[1]);
                        tally.range(
                            "spring_bounds",
                            0,
                            l_rest,
                            sc.l_rest_min.unwrap_or(s.lock_final),
                            sc.l_rest_max,
                        );
                        tally.add(
                            "preload",
                            0,
                            k_s * (l_rest - s.lock_initial) - sc.preload_max,
                        );
                    }
                    SpringMode::Fixed => {
                        tally.eq("spring_bounds", 0, k_s - sc.k_s);
                        tally.eq("spring_bounds", 0, l_rest - sc.l_rest);
                    }
                }
            }
            None => unchecked.push("spring: the trajectory has no spring design".into()),
        }
    }

    let Some(body) = body else {
        unchecked.push(format!(
            "initial_state, dynamics, stance_foot, clearance, torque, takeoff: the reference physics does not know model {} (coordinates {:?})",
            info.name, info.coordinates
        ));
        return CheckReport {
            families: tally.families,
            unchecked,
        };
    };

    // Initial state.
    let q0 = &t.q_body[0];
    let legs0 = body.legs(&p, q0, &t.q_legs[0]);
    let c0 = body.torso(&p, q0, &t.qd_body[0]);
    let pose = &cfg.pose;
    tally.eq("initial_state", 0, c0[0] - pose.x);
    tally.eq("initial_state", 0, c0[1] - pose.z);
    tally.eq("initial_state", 0, q0[2] - pose.theta_deg.to_radians());
    if body != Body::Rigid {
        // (A free l_s,min is checked by `design_bounds` and `spine_lock`.)
        if let (Some(s), None) = (jump.spine, jump.mechanics.free_lock_initial) {
            tally.eq("initial_state", 0, q0[3] - s.lock_initial);
        }
    }
    for v in &t.qd_body[0] {
        tally.eq("initial_state", 0, *v);
    }
    for (leg, alpha) in legs0.iter().zip([pose.alpha_f_deg, pose.alpha_h_deg]) {
        tally.eq("initial_state", 0, leg.foot[1]);
        let angle = (leg.hip[1] - leg.foot[1]).atan2(leg.hip[0] - leg.foot[0]);
        tally.eq("initial_state", 0, angle - alpha.to_radians());
    }
    let feet0 = [legs0[0].foot, legs0[1].foot];

    // Dynamics: the trapezoidal rule with accelerations from the paper's M, b, g.
    let impact_node = jump.layout.impact.as_ref().map(|im| im.node);
    for k in 0..n_int {
        let (a, b) = (k, k + 1);
        let ts = steps[k];
        let (fs_a, fs_b) = (spine_force(jump, t, k, a), spine_force(jump, t, k, b));
        let acc_a = body.acceleration(
            &p,
            &t.q_body[a],
            &t.qd_body[a],
            &t.q_legs[a],
            &t.forces[k],
            fs_a,
        );
        let acc_at_b =
            |qd: &[f64]| body.acceleration(&p, &t.q_body[b], qd, &t.q_legs[b], &t.forces[k], fs_b);
        // Before a plastic lock the interval ends at the pre-impact velocity.
        let qd_b = if impact_node == Some(b) {
            pre_impact_velocity(&t.qd_body[a], &acc_a, ts, acc_at_b)
        } else {
            t.qd_body[b].clone()
        };
        let acc_b = acc_at_b(&qd_b);
        for i in 0..body.n() {
            tally.eq(
                "dynamics",
                k,
                t.q_body[b][i] - t.q_body[a][i] - ts / 2.0 * (t.qd_body[a][i] + qd_b[i]),
            );
            tally.eq(
                "dynamics",
                k,
                qd_b[i] - t.qd_body[a][i] - ts / 2.0 * (acc_a[i] + acc_b[i]),
            );
        }
        if impact_node == Some(b) {
            if let Some(s) = jump.spine {
                check_impact(
                    &mut tally,
                    body,
                    &p,
                    s,
                    b,
                    &t.q_body[b],
                    &qd_b,
                    &t.qd_body[b],
                );
            }
        }
        // Torques of the stance legs.
        let tau = body.joint_torques(&p, &t.q_body[k], &t.q_legs[k], &t.forces[k]);
        for (j, v) in tau.iter().enumerate() {
            if j >= 2 || sch.fore_stance_interval(k) {
                tally.add("torque", k, v.abs() - lim.tau_max);
            }
        }
    }

    // Feet and clearance.
    for k in 0..=n_int {
        let legs = body.legs(&p, &t.q_body[k], &t.q_legs[k]);
        for d in 0..2 {
            tally.eq("stance_foot", k, legs[1].foot[d] - feet0[1][d]);
        }
        if sch.fore_stance_node(k) {
            for d in 0..2 {
                tally.eq("stance_foot", k, legs[0].foot[d] - feet0[0][d]);
            }
        } else {
            tally.add("clearance", k, lim.z_min - legs[0].foot[1]);
        }
        for leg in &legs {
            tally.add("clearance", k, lim.z_min - leg.hip[1]);
            tally.add("clearance", k, lim.z_min - leg.knee[1]);
        }
    }

    // Takeoff.
    let (qn, qdn) = (&t.q_body[n_int], &t.qd_body[n_int]);
    let c = body.torso(&p, qn, qdn);
    tally.add("takeoff", n_int, lim.v_min - c[2]);
    tally.add("takeoff", n_int, lim.v_min - c[3]);
    tally.add("takeoff", n_int, qn[2]);
    tally.add("takeoff", n_int, -qdn[2]);
    tally.eq("takeoff", n_int, qdn[2] * c[3] + g * qn[2]);
    tally.eq("objective", n_int, t.vx - c[2]);
    tally.eq("objective", n_int, t.vz - c[3]);
    CheckReport {
        families: tally.families,
        unchecked,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RunConfig;

    /// The hybrid's sample setup, or the revolute model's own configuration.
    fn jump(model: &str) -> Jump {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        Jump::build(&RunConfig::for_model(root, model).unwrap()).unwrap()
    }

    /// The reference body is used only where it is the model's mechanics: each spine model
    /// matches its own body and not the other's (same number of coordinates, other joint and
    /// masses; the message names the first difference), and a matching model keeps every
    /// family.
    #[test]
    fn a_reference_body_is_used_only_for_the_mechanics_it_describes() {
        for (model, own, other) in [
            ("hybrid", Body::Hybrid, Body::Revolute),
            ("revolute", Body::Revolute, Body::Hybrid),
        ] {
            let j = jump(model);
            let names: Vec<&str> = j.model.info().params.iter().map(|p| p.name).collect();
            let p = Params::from_named(&names, &j.params);
            let t = j.decode(&crate::guess::static_guess(&j));
            assert_eq!(reference_matches(&j, own, &p, &t), Ok(()), "{model}");
            let e = reference_matches(&j, other, &p, &t).unwrap_err();
            assert!(e.contains("node 0"), "{model}: {e}");
        }
        // Through `check`: a model that is its body's mechanics keeps every family.
        let j = jump("hybrid");
        let t = j.decode(&crate::guess::static_guess(&j));
        let report = check(&j, &t);
        assert!(report.unchecked.is_empty(), "{:?}", report.unchecked);
        assert!(report.family("dynamics").is_some());
    }
}
