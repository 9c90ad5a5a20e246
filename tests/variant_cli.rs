//! `--param`, `--variant` and `spinejump study` on the command line: bad input is rejected
//! before any solve, with the valid names.

use std::process::Command;

fn spinejump(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(args)
        .output()
        .expect("run spinejump");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn unknown_param_is_rejected_with_the_valid_names() {
    for cmd in ["jump", "paper", "sweep"] {
        let mut args = vec![cmd, "--param", "tau_maks=230"];
        if cmd == "sweep" {
            args.extend(["--k", "100:200:2", "--lrest", "0.7:0.8:2"]);
        }
        let (code, _, err) = spinejump(&args);
        assert_eq!(code, 2, "{cmd}: {err}");
        assert!(
            err.contains("tau_maks") && err.contains("tau_max") && err.contains("l_s_min"),
            "{cmd}: {err}"
        );
    }
    let (code, _, err) = spinejump(&["jump", "--param", "mu=lots"]);
    assert_eq!(code, 2);
    assert!(err.contains("--param mu") && err.contains("lots"), "{err}");
    let (code, _, err) = spinejump(&["jump", "--param", "mu"]);
    assert_eq!(code, 2);
    assert!(err.contains("NAME=VALUE"), "{err}");
}

#[test]
fn help_lists_the_parameters_and_variants() {
    let (code, out, _) = spinejump(&["jump", "--help"]);
    assert_eq!(code, 0);
    for name in [
        "tau_max",
        "preload_max",
        "l_s_min",
        "m_B",
        "plastic-lock",
        "free-times",
        "torque-230",
        "free-lsmin",
    ] {
        assert!(out.contains(name), "--help lacks {name}");
    }
    let (code, out, _) = spinejump(&["study", "--help"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("--starts") && out.contains("--variants"),
        "{out}"
    );
}

#[test]
fn bad_variants_fail_before_any_solve() {
    let (code, _, err) = spinejump(&["jump", "--variant", "plastic-lock"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("spine") && err.contains("rigid"), "{err}");
    let (code, _, err) = spinejump(&["jump", "--variant", "plastik"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("plastic-lock"), "{err}");
    let dir = std::env::temp_dir().join(format!("sj_study_cli_{}", std::process::id()));
    let (code, _, err) = spinejump(&[
        "study",
        "--variants",
        "plastic-lock,nope",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("nope") && err.contains("free-times"), "{err}");
    assert!(
        !dir.exists(),
        "nothing is written before the input is valid"
    );
    let (code, _, err) = spinejump(&["paper", "--variants", "nope", "--no-sweep"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = spinejump(&[
        "jump",
        "--model",
        "hybrid",
        "--variant",
        "plastic-lock",
        "--variant",
        "free-times",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("cannot be combined"), "{err}");
}
