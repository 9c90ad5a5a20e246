//! The revolute-spine model (`models/revolute.toml`) end to end with its own configuration
//! (`configs/revolute.toml`: a posture its arched, locked spine can stand in, and a fixed
//! torsional spring), and the refusal of the sample posture with the reason.

#[path = "jump_common.rs"]
mod common;

use common::CHECK_TOL;
use spinejump::RunConfig;

fn revolute_config() -> RunConfig {
    common::model_config("revolute")
}

#[test]
fn the_sample_posture_is_refused_for_the_revolute_model_with_its_reason() {
    let c = RunConfig {
        model: "revolute".into(),
        ..RunConfig::default()
    };
    let e = spinejump::Jump::build(&c)
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("fore knee") && e.contains("3.0063"), "{e}");
}

#[test]
fn the_revolute_configuration_sets_up_its_own_posture() {
    let c = revolute_config();
    assert_eq!(c.model, "revolute");
    let jump = spinejump::Jump::build(&c).unwrap();
    let p = &jump.posture;
    // Spine locked arched at phi_init = 0.5 rad, hind half 15 deg nose-up.
    assert!((p.q_body[3] - 0.5).abs() < 1e-12, "{:?}", p.q_body);
    assert!((p.q_body[2] + 15f64.to_radians()).abs() < 1e-12);
    // Both feet on the ground, the knees inside their ranges with their arrangement's sign.
    assert_eq!(p.fore_foot[1], 0.0);
    assert_eq!(p.hind_foot[1], 0.0);
    assert!((0.1..=2.8).contains(&p.q_legs[1]), "{:?}", p.q_legs);
    assert!((-2.8..=-0.1).contains(&p.q_legs[3]), "{:?}", p.q_legs);
}

/// The whole run: solve, check, energetics. The checker must pass on whatever the solver
/// returns; the status and distance are reported.
#[test]
fn the_revolute_model_runs_and_the_checker_passes() {
    let c = revolute_config();
    let o = spinejump::run::run(&c).unwrap();
    let s = &o.summary;
    eprintln!(
        "revolute: {} D = {:.4} m after {} iterations, {:.1} s",
        s.status, s.d, s.iterations, s.solve_seconds
    );
    // The checker's reference physics knows this body too (written from the model file, not
    // generated): every family is checked, nothing is left out.
    for f in &o.check.families {
        assert!(
            f.max_violation <= CHECK_TOL,
            "checker family {} violated by {:.3e} at {}",
            f.family,
            f.max_violation,
            f.at
        );
    }
    for family in [
        "initial_state",
        "dynamics",
        "stance_foot",
        "clearance",
        "torque",
        "takeoff",
        "objective",
        "joint_range",
        "joint_speed",
        "friction",
        "normal_force",
        "swing_force",
        "spine_lock",
        "spine_range",
        "hooke",
        "spring_bounds",
    ] {
        assert!(
            o.check.family(family).is_some(),
            "family {family} not checked"
        );
    }
    assert!(o.check.unchecked.is_empty(), "{:?}", o.check.unchecked);
    // ... and the dynamics check has teeth: the spine's speed at one node of the elastic
    // phase, or the fore foot's normal force on one stance interval, nudged.
    let dynamics = |t: &spinejump::trajectory::Trajectory| {
        spinejump::checker::check(&o.jump, t)
            .family("dynamics")
            .unwrap()
    };
    let mut t = o.trajectory.clone();
    t.qd_body[o.jump.schedule.release + 2][3] += 1e-3;
    assert!(dynamics(&t) > 1e-5, "{}", dynamics(&t));
    let mut t = o.trajectory.clone();
    t.forces[1][1] += 1.0;
    assert!(dynamics(&t) > 1e-5, "{}", dynamics(&t));
    // A real jump forward and up, and D is the reported takeoff velocity's.
    assert!(s.vx > 0.0 && s.vz > 0.0 && s.d > 0.5, "{s:?}");
    assert!((s.d - 2.0 * s.vx * s.vz / 9.81).abs() < 1e-9);
    // Solved, without the 1 700-iteration creep that the filter's entries from before the
    // restoration phase forced before IPOPT's filter reset (1 913 iterations then; 231 with
    // it at the commit that added it; since cc92acb the solves' rounding takes a path without
    // the restoration phase, 167 iterations, and the reset is tested on HS065).
    assert_eq!(s.status, "Solved");
    assert!(s.iterations < 600, "{} iterations", s.iterations);
}
