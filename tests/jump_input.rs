//! Bad input is reported, naming the field and the rule, before any solve.

use spinejump::{Jump, JumpError, RunConfig};

fn err(c: &RunConfig) -> String {
    match Jump::build(c) {
        Ok(_) => panic!("accepted a bad configuration"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn schedule_out_of_order() {
    let mut c = RunConfig {
        model: "hybrid".into(),
        ..RunConfig::default()
    };
    c.schedule.times = [0.0, 0.5, 1.0, 0.8, 0.4];
    let e = err(&c);
    assert!(e.contains("schedule.times") && e.contains("T3 < T4"), "{e}");
    c.schedule.times = [0.0, 1.2, 1.0, 0.4, 0.8];
    assert!(err(&c).contains("T1 < T2"));
}

#[test]
fn schedule_not_a_multiple_of_the_time_step() {
    let mut c = RunConfig::default();
    c.schedule.times = [0.0, 0.5, 1.01, 0.4, 0.8];
    let e = err(&c);
    assert!(
        e.contains("T2") && e.contains("whole number of time steps"),
        "{e}"
    );
}

#[test]
fn unreachable_posture() {
    let mut c = RunConfig::default();
    c.pose.z = 0.9;
    let e = err(&c);
    assert!(
        e.starts_with("pose") && e.contains("unreachable") && e.contains("reaches"),
        "{e}"
    );
}

#[test]
fn unknown_model_lists_the_generated_ones() {
    let c = RunConfig {
        model: "kangaroo".into(),
        ..RunConfig::default()
    };
    let e = Jump::build(&c).err().unwrap();
    assert!(matches!(e, JumpError::UnknownModel { .. }));
    let e = e.to_string();
    assert!(
        e.contains("kangaroo") && e.contains("rigid") && e.contains("hybrid"),
        "{e}"
    );
}

#[test]
fn negative_bound() {
    let mut c = RunConfig::default();
    c.limits.qdot_max = -21.0;
    let e = err(&c);
    assert!(e.starts_with("limits.qdot_max") && e.contains("> 0"), "{e}");
    let mut c = RunConfig::default();
    c.limits.f_min = -1.0;
    assert!(err(&c).starts_with("limits.f_min"));
}

#[test]
fn refinement_steps_beyond_the_solver_maximum() {
    let mut c = RunConfig::default();
    c.solver.min_refinement_steps = 11;
    let e = err(&c);
    assert!(
        e.starts_with("solver.min_refinement_steps") && e.contains("at most 10"),
        "{e}"
    );
    c.solver.min_refinement_steps = 10;
    assert!(Jump::build(&c).is_ok());
}

#[test]
fn malformed_config() {
    let e = RunConfig::from_toml("[schedule]\ntimes = [0.0, 0.5]\n", "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml") && e.contains("times"), "{e}");
    let e = RunConfig::from_toml("model = rigid\n", "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml") && e.contains("line 1"), "{e}");
    let e = RunConfig::from_toml("[pose]\nalpha = 3\n", "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("alpha"), "{e}");
}

/// (The force-implicit model is run since issue 6, variant `implicit`: see
/// `tests/variant_checks.rs`.)
#[test]
fn full_models_are_refused_with_the_reason() {
    for (model, why) in [("rigid_full", "reduced")] {
        let c = RunConfig {
            model: model.into(),
            ..RunConfig::default()
        };
        let e = err(&c);
        assert!(e.contains(model) && e.contains(why), "{e}");
    }
}
