//! `spinejump model list/show/eval`, run as a user would.

use std::process::{Command, Output};

fn spinejump(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(args)
        .output()
        .expect("run spinejump")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn list_names_every_model_with_coordinates_inputs_and_parameters() {
    let o = spinejump(&["model", "list"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for name in [
        "rigid",
        "hybrid",
        "hybrid_implicit",
        "rigid_full",
        "hybrid_full",
        "revolute",
    ] {
        assert!(
            text.contains(&format!("{name} (models/{name}.toml)")),
            "{name} missing:\n{text}"
        );
    }
    assert!(
        text.contains("coordinates: [x_h, z_h, theta, l_s]"),
        "{text}"
    );
    assert!(text.contains("q = [q_1, q_2, q_3, q_4]"), "{text}");
    assert!(text.contains("F = [F_fx, F_fz, F_hx, F_hz]"), "{text}");
    assert!(text.contains("F_s = [F_s]"), "{text}");
    assert!(
        text.contains("tau = [tau_1, tau_2, tau_3, tau_4]"),
        "{text}"
    );
    assert!(text.contains("m_B=22.5 kg"), "{text}");
    assert!(text.contains("k_s=153 N/m"), "{text}");
}

#[test]
fn show_prints_the_papers_terms() {
    let o = spinejump(&["model", "show", "hybrid_implicit"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("M[0][0] = m_f + m_h"), "{text}");
    assert!(text.contains("M[3][3] = m_f"), "{text}");
    assert!(
        text.contains("b[3] = -l_s*m_f*theta_dot^2 - k_s*l_rest + k_s*l_s"),
        "{text}"
    );
    assert!(text.contains("g[1] = g*m_f + g*m_h"), "{text}");
    let o = spinejump(&["model", "show", "rigid", "--latex"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(text.contains("\\begin{bmatrix}"), "{text}");
    assert!(text.contains("m_{B}"), "{text}");
}

#[test]
fn eval_prints_json_in_si_units() {
    let o = spinejump(&[
        "model",
        "eval",
        "hybrid_implicit",
        "--q",
        "0,0.3,0.1,0.5",
        "--qd",
        "1,0,2,0.3",
        "--param",
        "k_s=180",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let m = v["M"].as_array().unwrap();
    assert_eq!(m.len(), 4);
    let (mf, mh, ls, theta, thetad, lsd) = (11.25, 11.25, 0.5_f64, 0.1_f64, 2.0, 0.3);
    let m00 = m[0][0].as_f64().unwrap();
    assert!((m00 - (mf + mh)).abs() < 1e-12);
    let m02 = m[0][2].as_f64().unwrap();
    assert!((m02 + mf * theta.sin() * ls).abs() < 1e-12);
    // b_4 = -m_f l_s thetad^2 + k_s (l_s - l_rest) with the overridden k_s = 180.
    let b3 = v["b"][3].as_f64().unwrap();
    assert!(
        (b3 - (-mf * ls * thetad * thetad + 180.0 * (ls - 0.7499))).abs() < 1e-9,
        "{b3}"
    );
    let b2 = v["b"][2].as_f64().unwrap();
    assert!((b2 - 2.0 * mf * lsd * ls * thetad).abs() < 1e-12);
    let g1 = v["g"][1].as_f64().unwrap();
    assert!((g1 - 9.81 * (mf + mh)).abs() < 1e-12);
    // Negative values are numbers, not flags.
    let o = spinejump(&[
        "model",
        "eval",
        "rigid",
        "--q",
        "-1,0.2,-0.3",
        "--qd",
        "0,0,0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn bad_names_and_values_are_clear_errors() {
    let o = spinejump(&["model", "show", "quadcopter"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("unknown model `quadcopter`") && e.contains("hybrid_implicit"),
        "{e}"
    );

    let o = spinejump(&["model", "eval", "rigid", "--q", "0,0", "--qd", "0,0,0"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("has 3 coordinates [x, z, theta], got 2 values"),
        "{e}"
    );

    let o = spinejump(&["model", "eval", "rigid", "--q", "0,a,0", "--qd", "0,0,0"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("`a` is not a finite number"),
        "{}",
        stderr(&o)
    );

    let o = spinejump(&[
        "model", "eval", "rigid", "--q", "0,0,0", "--qd", "0,0,0", "--param", "k_s=1",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("no parameter `k_s`") && e.contains("m_B"), "{e}");

    let o = spinejump(&[
        "model", "eval", "rigid", "--q", "0,0,0", "--qd", "0,0,0", "--param", "m_B",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("expected NAME=VALUE"), "{}", stderr(&o));
}
