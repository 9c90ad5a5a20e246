//! The independent checker: re-evaluates every constraint family of the spec on a returned
//! trajectory with the hand-written [`crate::reference`] physics (not the generated functions,
//! not the NLP's rows) and reports the largest violation of each family.
//!
//! Violations are in the units of the constraint (m, rad, N, N m, m/s); a satisfied
//! inequality contributes 0. Models the reference does not know get the model-independent
//! families only (forces, joint ranges and speeds, spine locks and spring) and a note.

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

/// Check a trajectory of `jump` against the spec.
pub fn check(jump: &Jump, t: &Trajectory) -> CheckReport {
    let info = jump.model.info();
    let names: Vec<&str> = info.params.iter().map(|p| p.name).collect();
    let p = Params::from_named(&names, &jump.params);
    let body = Body::from_coordinates(info.coordinates);
    let cfg = &jump.config;
    let lim = &cfg.limits;
    let sch = &jump.schedule;
    let ts = sch.time_step;
    let g = jump.gravity;
    let mut tally = Tally::default();
    let mut unchecked = Vec::new();
    let n_int = sch.n_intervals;
    let spring = t.spring;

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
            tally.add("joint_speed", k, dq.abs() - lim.qdot_max * ts);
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
    if let Some(s) = jump.spine {
        let c = s.coordinate;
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
                    if sch.spring_interval(k) {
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
    let c0 = body.torso(q0, &t.qd_body[0]);
    let pose = &cfg.pose;
    tally.eq("initial_state", 0, c0[0] - pose.x);
    tally.eq("initial_state", 0, c0[1] - pose.z);
    tally.eq("initial_state", 0, q0[2] - pose.theta_deg.to_radians());
    if body == Body::Hybrid {
        if let Some(s) = jump.spine {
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
    for k in 0..n_int {
        let (a, b) = (k, k + 1);
        let fs = t.spring_force[k];
        let acc_a = body.acceleration(
            &p,
            &t.q_body[a],
            &t.qd_body[a],
            &t.q_legs[a],
            &t.forces[k],
            fs,
        );
        let acc_b = body.acceleration(
            &p,
            &t.q_body[b],
            &t.qd_body[b],
            &t.q_legs[b],
            &t.forces[k],
            fs,
        );
        for i in 0..body.n() {
            tally.eq(
                "dynamics",
                k,
                t.q_body[b][i] - t.q_body[a][i] - ts / 2.0 * (t.qd_body[a][i] + t.qd_body[b][i]),
            );
            tally.eq(
                "dynamics",
                k,
                t.qd_body[b][i] - t.qd_body[a][i] - ts / 2.0 * (acc_a[i] + acc_b[i]),
            );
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
    let c = body.torso(qn, qdn);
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
