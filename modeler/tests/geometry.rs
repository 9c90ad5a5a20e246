//! The models' geometry is the spec's, symbolically: hips, knees, feet and the torso centre
//! typed by hand from `shared/spec/standing-jump.md` equal the derived positions after
//! canonical simplification.

use std::path::PathBuf;

use modeler::{load_model, SymbolicModel};

fn model(name: &str) -> SymbolicModel {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(format!("{name}.toml"));
    load_model(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Compare output `name` of function `function` with the hand-typed `text`.
fn assert_output(m: &mut SymbolicModel, function: &str, name: &str, text: &str) {
    let f = m.function(function).unwrap();
    let got = f
        .outputs
        .iter()
        .find(|o| o.0 == name)
        .unwrap_or_else(|| panic!("no {name}"))
        .1;
    let e = m.arena.parse(text).unwrap();
    let want = m.arena.canonical(e).unwrap();
    assert_eq!(
        got,
        want,
        "{}: {name} derived {} vs spec {}",
        m.name,
        m.arena.to_plain(got),
        m.arena.to_plain(want)
    );
}

/// `knee = hip + l_a (sin(q_hip - theta), -cos(q_hip - theta))`,
/// `foot = knee + l_b (sin(q_hip + q_knee - theta), -cos(q_hip + q_knee - theta))`.
fn leg(
    hip: (&str, &str),
    la: &str,
    lb: &str,
    qh: &str,
    qk: &str,
    theta: &str,
) -> [(String, String); 2] {
    let knee = (
        format!("{} + {la}*sin({qh} - {theta})", hip.0),
        format!("{} - {la}*cos({qh} - {theta})", hip.1),
    );
    let foot = (
        format!("{} + {lb}*sin({qh} + {qk} - {theta})", knee.0),
        format!("{} - {lb}*cos({qh} + {qk} - {theta})", knee.1),
    );
    [knee, foot]
}

fn check_legs(
    m: &mut SymbolicModel,
    hip_f: (&str, &str),
    hip_h: (&str, &str),
    theta_f: &str,
    theta_h: &str,
) {
    assert_output(m, "points", "hip_f_x", hip_f.0);
    assert_output(m, "points", "hip_f_z", hip_f.1);
    assert_output(m, "points", "hip_h_x", hip_h.0);
    assert_output(m, "points", "hip_h_z", hip_h.1);
    let [knee_f, foot_f] = leg(hip_f, "l_1", "l_2", "q_1", "q_2", theta_f);
    let [knee_h, foot_h] = leg(hip_h, "l_3", "l_4", "q_3", "q_4", theta_h);
    for (name, (x, z)) in [
        ("knee_f", knee_f),
        ("foot_f", foot_f),
        ("knee_h", knee_h),
        ("foot_h", foot_h),
    ] {
        assert_output(m, "points", &format!("{name}_x"), &x);
        assert_output(m, "points", &format!("{name}_z"), &z);
    }
}

#[test]
fn rigid_geometry_is_the_specs() {
    for name in ["rigid", "rigid_full"] {
        let mut m = model(name);
        // Hips at p +- (l_B/2) e, e = (cos theta, -sin theta).
        check_legs(
            &mut m,
            ("x + l_B/2*cos(theta)", "z - l_B/2*sin(theta)"),
            ("x - l_B/2*cos(theta)", "z + l_B/2*sin(theta)"),
            "theta",
            "theta",
        );
        assert_output(&mut m, "torso", "p_cx", "x");
        assert_output(&mut m, "torso", "v_cz", "z_dot");
    }
}

#[test]
fn hybrid_geometry_is_the_specs() {
    for name in ["hybrid", "hybrid_implicit", "hybrid_full"] {
        let mut m = model(name);
        // Fore hip at p_h + (l_s + l_f/2) e, hind hip at p_h - (l_h/2) e.
        check_legs(
            &mut m,
            (
                "x_h + (l_s + l_f/2)*cos(theta)",
                "z_h - (l_s + l_f/2)*sin(theta)",
            ),
            ("x_h - l_h/2*cos(theta)", "z_h + l_h/2*sin(theta)"),
            "theta",
            "theta",
        );
        // Torso centre p_c = p_h + (l_s/2) e and its exact time derivative.
        assert_output(&mut m, "torso", "p_cx", "x_h + l_s/2*cos(theta)");
        assert_output(&mut m, "torso", "p_cz", "z_h - l_s/2*sin(theta)");
        assert_output(
            &mut m,
            "torso",
            "v_cx",
            "x_h_dot - l_s*sin(theta)*theta_dot/2 + l_s_dot*cos(theta)/2",
        );
        assert_output(
            &mut m,
            "torso",
            "v_cz",
            "z_h_dot - l_s*cos(theta)*theta_dot/2 - l_s_dot*sin(theta)/2",
        );
    }
}

#[test]
fn revolute_geometry() {
    let mut m = model("revolute");
    // The pin at p_h + (l_h/2) e(theta_h); the fore half turns by phi nose-down, so its axis is
    // e(theta_h + phi); the fore hip at its fore end, l_f beyond the pin.
    check_legs(
        &mut m,
        (
            "x_h + l_h/2*cos(theta_h) + l_f*cos(theta_h + phi)",
            "z_h - l_h/2*sin(theta_h) - l_f*sin(theta_h + phi)",
        ),
        ("x_h - l_h/2*cos(theta_h)", "z_h + l_h/2*sin(theta_h)"),
        "(theta_h + phi)",
        "theta_h",
    );
}

/// The check can fail: a hip on the wrong side is not accepted.
#[test]
fn a_wrong_hip_is_rejected() {
    let mut m = model("rigid");
    let f = m.function("points").unwrap();
    let got = f.outputs[0].1;
    let e = m.arena.parse("x - l_B/2*cos(theta)").unwrap();
    let wrong = m.arena.canonical(e).unwrap();
    assert_ne!(got, wrong);
}
