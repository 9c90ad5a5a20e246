//! The modelling variants (issue 6): their NLP rows against hand-written physics on
//! constructed states (fast), short solves of the rigid model, and (ignored, slow) full hybrid
//! solves whose returned trajectories the independent checker accepts on every family.

#[path = "jump_common.rs"]
mod common;

use solver::Problem;
use spinejump::reference::{Body, Params};
use spinejump::variant::Variant;
use spinejump::{Jump, RunConfig};

fn config(model: &str, variants: &[Variant]) -> RunConfig {
    RunConfig {
        model: model.into(),
        variants: variants.to_vec(),
        ..RunConfig::default()
    }
}

/// Values of the NLP's rows of `family` at `x`.
fn rows_of(jump: &Jump, x: &[f64], family: &str) -> Vec<f64> {
    let mut c = vec![0.0; jump.nlp.num_constraints()];
    jump.nlp.constraints(x, &mut c).unwrap();
    c.iter()
        .zip(jump.nlp.rows())
        .filter(|(_, r)| r.family == family)
        .map(|(v, r)| v - r.lower)
        .collect()
}

/// The post-impact velocity of a plastic lock, solved here from the reference mass matrix:
/// `M (Qd+ - Qd-) = 0` off the spine row and `ldot+ = 0`.
fn plastic_map(q: &[f64], qd_minus: &[f64]) -> Vec<f64> {
    let p = Params::spec();
    let m = Body::Hybrid.mass_matrix(&p, q);
    let a = nalgebra::Matrix3::from_fn(|i, j| m[i * 4 + j]);
    let rhs = nalgebra::Vector3::from_fn(|i, _| (0..4).map(|j| m[i * 4 + j] * qd_minus[j]).sum());
    let v = a.lu().solve(&rhs).unwrap();
    vec![v[0], v[1], v[2], 0.0]
}

#[test]
fn plastic_lock_rows_are_the_inelastic_collision_and_conserve_momentum() {
    let jump = Jump::build(&config("hybrid", &[Variant::PlasticLock])).unwrap();
    let im = jump
        .layout
        .impact
        .clone()
        .expect("plastic lock has impact variables");
    assert_eq!(im.node, jump.schedule.lock);
    let mut x = spinejump::guess::static_guess(&jump);
    let node = jump.layout.nodes[im.node].clone();
    let q: Vec<f64> = node.q_body.iter().map(|&i| x[i]).collect();
    assert!((q[3] - 0.6).abs() < 1e-12, "locked at l_s,max");
    let qd_minus = [1.3, 0.8, -0.7, 0.9];
    let qd_plus = plastic_map(&q, &qd_minus);
    for i in 0..4 {
        x[im.qd_minus[i]] = qd_minus[i];
        x[node.qd_body[i]] = qd_plus[i];
    }
    let rows = rows_of(&jump, &x, "impact");
    assert_eq!(rows.len(), 3);
    for r in &rows {
        assert!(r.abs() < 1e-12, "impact row {r}");
    }
    // The torso's linear momentum, from the bodies' velocities (not the mass matrix).
    let p = Params::spec();
    let before = Body::Hybrid.linear_momentum(&p, &q, &qd_minus);
    let after = Body::Hybrid.linear_momentum(&p, &q, &qd_plus);
    for d in 0..2 {
        assert!(
            (after[d] - before[d]).abs() < 1e-9,
            "momentum {d}: {before:?} -> {after:?}"
        );
    }
    // The relative spine velocity is removed and energy is lost, not gained.
    let (t_minus, _) = Body::Hybrid.energy(&p, &q, &qd_minus);
    let (t_plus, _) = Body::Hybrid.energy(&p, &q, &qd_plus);
    assert!(t_plus < t_minus, "{t_plus} >= {t_minus}");
    // A post-impact velocity that keeps the spine's motion breaks the rows.
    x[node.qd_body[0]] += 0.01;
    assert!(rows_of(&jump, &x, "impact").iter().any(|r| r.abs() > 1e-3));
    // The trapezoid before the lock ends at the pre-impact velocity.
    let k = im.node - 1;
    let a = &jump.layout.nodes[k];
    let mut t = jump.decode(&x);
    t.qd_body[k] = vec![0.0; 4];
    let x2 = {
        let mut x2 = jump.encode(&t);
        for i in 0..4 {
            x2[im.qd_minus[i]] = x[im.qd_minus[i]];
        }
        x2
    };
    let trap = rows_of(&jump, &x2, "trapezoid");
    // Interval k's position rows: Q_K4 - Q_k - T_s/2 (Qd_k + Qd-) with Q constant = -T_s/2 Qd-.
    let first = 4 * k * 2;
    for i in 0..4 {
        let expect =
            -0.01 * qd_minus[i] + (x2[jump.layout.nodes[k + 1].q_body[i]] - x2[a.q_body[i]]);
        assert!(
            (trap[first + 2 * i] - expect).abs() < 1e-12,
            "row {i}: {} vs {expect}",
            trap[first + 2 * i]
        );
    }
}

#[test]
fn pre_impact_velocity_solves_the_velocity_trapezoid() {
    let p = Params::spec();
    let q = [0.1, 0.3, 0.2, 0.55];
    let ql = [0.3, 1.2, -0.2, -1.0];
    let f = [0.0, 0.0, 10.0, 150.0];
    let qd_a = [1.0, 0.5, -0.3, 0.4];
    let acc = |qd: &[f64]| Body::Hybrid.acceleration(&p, &q, qd, &ql, &f, 20.0);
    let acc_a = acc(&qd_a);
    let v = spinejump::checker::pre_impact_velocity(&qd_a, &acc_a, 0.02, acc);
    let acc_b = Body::Hybrid.acceleration(&p, &q, &v, &ql, &f, 20.0);
    for i in 0..4 {
        let r = v[i] - qd_a[i] - 0.01 * (acc_a[i] + acc_b[i]);
        assert!(r.abs() < 1e-13, "{i}: {r}");
    }
}

#[test]
fn implicit_model_transcribes_with_lock_forces_only_while_locked() {
    let jump = Jump::build(&config("hybrid", &[Variant::Implicit])).unwrap();
    assert_eq!(jump.model.info().name, "hybrid_implicit");
    let s = jump.spine.unwrap();
    assert!(s.implicit);
    let sch = jump.schedule;
    for (k, iv) in jump.layout.intervals.iter().enumerate() {
        assert_eq!(
            iv.spring_force.is_some(),
            !sch.spring_interval(k),
            "interval {k}"
        );
    }
    assert!(jump.nlp.rows().iter().all(|r| r.family != "hooke"));
    // The implicit dynamics equal the explicit ones with F_s = k_s (l_rest - l_s) + lock.
    let explicit = Jump::build(&config("hybrid", &[])).unwrap();
    let q = [0.1, 0.3, 0.2, 0.55];
    let qd = [1.0, 0.5, -0.3, 0.4];
    let qdd = [0.3, -2.0, 1.0, 4.0];
    let ql = [0.3, 1.2, -0.2, -1.0];
    let f = [3.0, 40.0, -5.0, 60.0];
    let spring = [150.0, 0.8];
    let fs = 150.0 * (0.8 - 0.55);
    let ri = jump.dynamics_residual(&q, &qd, &qdd, &ql, &f, 0.0, &spring);
    let re = explicit.dynamics_residual(&q, &qd, &qdd, &ql, &f, fs, &spring);
    for i in 0..4 {
        assert!((ri[i] - re[i]).abs() < 1e-10, "{i}: {} vs {}", ri[i], re[i]);
    }
}

#[test]
fn free_lsmin_rows_reproduce_the_inverse_kinematics_posture_at_another_length() {
    let c = config("hybrid", &[Variant::FreeLsMin]);
    let jump = Jump::build(&c).unwrap();
    let f = jump.layout.lock_initial.clone().unwrap();
    // The nominal posture satisfies the posture rows with zero deviations.
    let x = spinejump::guess::static_guess(&jump);
    // (The static guess ramps the spine while the fore foot still stands: only node 0's
    // stance rows, the first four, hold there.)
    for (fam, count) in [("initial_state", 4), ("stance_foot", 4), ("spine_lock", 21)] {
        let rows = rows_of(&jump, &x, fam);
        assert!(rows.len() >= count, "{fam}");
        for r in &rows[..count] {
            assert!(r.abs() < 1e-12, "{fam}: {r}");
        }
    }
    // The posture built by inverse kinematics with l_s,min = 0.45 m satisfies them too.
    let mut other = c.clone();
    other.variants.clear();
    other.params.insert("l_s_min".into(), 0.45);
    let j45 = Jump::build(&other).unwrap();
    let p45 = &j45.posture;
    let mut x = x.clone();
    let n0 = &jump.layout.nodes[0];
    for i in 0..4 {
        x[n0.q_body[i]] = p45.q_body[i];
    }
    for j in 0..4 {
        x[n0.q_legs[j]] = p45.q_legs[j];
    }
    x[f.delta] = 0.05;
    x[f.feet[0]] = p45.fore_foot[0] - jump.posture.fore_foot[0];
    x[f.feet[1]] = p45.hind_foot[0] - jump.posture.hind_foot[0];
    let init = rows_of(&jump, &x, "initial_state");
    assert!(init.iter().all(|r| r.abs() < 1e-12), "{init:?}");
    // Node 0's stance rows (the first four) and its spine-lock row hold.
    let stance = rows_of(&jump, &x, "stance_foot");
    assert!(stance[..4].iter().all(|r| r.abs() < 1e-12), "{stance:?}");
    assert!(rows_of(&jump, &x, "spine_lock")[0].abs() < 1e-12);
    // A wrong length breaks them.
    x[f.delta] = 0.0;
    assert!(rows_of(&jump, &x, "spine_lock")[0].abs() > 1e-3);
    assert!(jump
        .variant_design(&spinejump::guess::static_guess(&jump))
        .contains("l_s,min = 0.4000 m"));
}

#[test]
fn stiff_spring_and_torque_variants_change_the_bounds_only() {
    let j = Jump::build(&config(
        "hybrid",
        &[Variant::StiffSpring, Variant::Torque230],
    ))
    .unwrap();
    assert_eq!(j.config.spring.k_s_bounds, [1.0, 5000.0]);
    assert_eq!(j.config.spring.preload_max, 3000.0);
    assert_eq!(j.config.limits.tau_max, 230.0);
    let torque_rows = j.nlp.rows().iter().filter(|r| r.family == "torque");
    for r in torque_rows {
        assert_eq!((r.lower, r.upper), (-230.0, 230.0));
    }
    let d = Jump::build(&config("hybrid", &[])).unwrap();
    assert_eq!(j.nlp.num_variables(), d.nlp.num_variables());
    assert_eq!(j.nlp.num_constraints(), d.nlp.num_constraints());
}

/// A short solve: the rigid model on the time-scaled grid of `free-times` (its control).
/// Whatever the status, the checker (with the steps the trajectory implies) accepts it, the
/// phases keep the fixed events, and the phase steps stay in their bounds.
#[test]
fn free_times_rigid_control_solves_and_checks() {
    let o = spinejump::run::run(&config("rigid", &[Variant::FreeTimes])).unwrap();
    common::assert_checked(
        &o,
        &["dynamics", "schedule", "design_bounds", "joint_speed"],
    );
    let x = &o.best().solution.x;
    let t = o.jump.event_times(x);
    assert!(
        (t[1] - 0.5).abs() < 1e-9 && (t[2] - 1.0).abs() < 1e-9,
        "{t:?}"
    );
    assert!(
        t[3] > 0.0 && t[3] < t[1] && t[4] > t[1] && t[4] < t[2],
        "{t:?}"
    );
    let steps = o.jump.layout.time_scale.as_ref().unwrap().steps(x);
    assert!(steps
        .iter()
        .all(|h| (0.01 - 1e-9..=0.03 + 1e-9).contains(h)));
    assert!(o.summary.d > 4.0, "D = {}", o.summary.d);
    // The outputs carry the solution's own grid: node times, event times, joint speeds.
    let time = &o.trajectory.time;
    assert_eq!(time.len(), steps.len() + 1);
    for (k, h) in steps.iter().enumerate() {
        assert!((time[k + 1] - time[k] - h).abs() < 1e-12, "node {k}");
    }
    assert_eq!(o.summary.schedule, t);
    let k = o.jump.schedule.release; // an interval of a stretched phase
    let speed = (o.trajectory.q_legs[k + 1][0] - o.trajectory.q_legs[k][0]) / steps[k];
    assert!((o.energetics.joint_speeds[k][0] - speed).abs() < 1e-9);
}

/// The checker catches a trajectory whose phases disagree on their time step.
#[test]
fn free_times_checker_catches_an_inconsistent_step() {
    let o = spinejump::run::run(&config("rigid", &[Variant::FreeTimes])).unwrap();
    let mut t = o.trajectory.clone();
    // Move one node of the first phase: its trapezoid rows no longer share the phase's step.
    t.q_body[5][0] += 1e-3;
    let c = spinejump::checker::check(&o.jump, &t);
    assert!(c.family("dynamics").unwrap() > 1e-5, "{c:?}");
}

/// Each hybrid variant solves and its returned trajectory passes the independent checker on
/// every family; the plastic lock conserves the torso's linear momentum across T4 to 1e-9.
#[test]
fn every_hybrid_variant_solves_and_passes_the_checker() {
    for v in [
        Variant::PlasticLock,
        Variant::Implicit,
        Variant::FreeLsMin,
        Variant::StiffSpring,
        Variant::FreeTimes,
        Variant::TorqueMixedReverse,
    ] {
        let o = spinejump::run::run(&config("hybrid", &[v])).unwrap();
        eprintln!(
            "{}: {} D = {:.4} it {}",
            v.name(),
            o.summary.status,
            o.summary.d,
            o.summary.iterations
        );
        assert!(
            o.best().solution.status.is_success(),
            "{}: {}",
            v.name(),
            o.summary.status
        );
        common::assert_checked(&o, &["dynamics", "torque", "takeoff"]);
        if v == Variant::PlasticLock {
            let m = o.check.family("impact_momentum").unwrap();
            assert!(m <= 1e-9, "momentum change {m:.3e}");
            assert!(o.check.family("impact").unwrap() <= 1e-6);
        }
        if v == Variant::FreeTimes {
            assert!(o.check.family("schedule").unwrap() <= 1e-9);
        }
    }
}
