//! The `spinejump` binary: `jump` writes its outputs, warm starts from them, and bad input
//! exits with code 2 and an `error:` line saying what is valid.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_spinejump"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("spinejump-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn jump_writes_summary_and_trajectory_and_warm_starts() {
    let out = scratch("jump");
    let o = bin()
        .args(["jump", "--model", "rigid", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("distance D"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "model",
        "status",
        "iterations",
        "solve_seconds",
        "D",
        "vx",
        "vz",
        "theta_T2",
        "thetadot_T2",
        "k_s",
        "l_rest",
        "E_m",
        "E_m_positive",
        "E_m_net",
        "E_s",
        "E_k",
        "CVR",
        "max_violation",
        "starts",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
    assert_eq!(summary["model"], "rigid");
    let d = summary["D"].as_f64().unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 51, "header + one row per node");
    let cols = lines[0].split(',').count();
    assert!(lines.iter().all(|l| l.split(',').count() == cols));
    for c in [
        "t",
        "x",
        "theta_dot",
        "q_4",
        "q_1_dot",
        "F_hz",
        "F_s",
        "tau_3",
        "P_4",
    ] {
        assert!(
            lines[0].split(',').any(|h| h == c),
            "column {c} missing in {}",
            lines[0]
        );
    }
    // Warm start from the written solution: the same optimum, fewer iterations.
    let out2 = scratch("warm");
    let o = bin()
        .args(["jump", "--model", "rigid", "--warm"])
        .arg(&out)
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("summary.json")).unwrap()).unwrap();
    assert!(
        (s2["D"].as_f64().unwrap() - d).abs() < 1e-4 * d,
        "{} vs {d}",
        s2["D"]
    );
    eprintln!(
        "iterations: cold {}, warm {}",
        summary["iterations"], s2["iterations"]
    );
    assert!(s2["iterations"].as_u64().unwrap() < summary["iterations"].as_u64().unwrap());
    assert_eq!(s2["starts"][0]["kind"], "warm start");
    // A warm start for another model's NLP is refused.
    let o = bin()
        .args(["jump", "--model", "hybrid", "--warm"])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("was solved for model rigid"));
}

fn fails_with(args: &[&str], code: i32, needles: &[&str]) {
    let o = bin().args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {stderr}");
    for n in needles {
        assert!(stderr.contains(n), "{args:?}: {stderr:?} lacks {n:?}");
    }
}

#[test]
fn bad_input_is_a_usage_error_saying_what_is_valid() {
    fails_with(
        &["jump", "--model", "kangaroo"],
        2,
        &["error:", "kangaroo", "rigid", "hybrid"],
    );
    fails_with(
        &["jump", "--schedule", "0,0.5,1.0"],
        2,
        &["error:", "--schedule", "expects 5"],
    );
    fails_with(
        &[
            "jump",
            "--schedule",
            "0,0.5,1.0,0.8,0.4",
            "--model",
            "hybrid",
        ],
        2,
        &["T3 < T4"],
    );
    fails_with(
        &["jump", "--schedule", "0,0.51,1.0,0.4,0.8"],
        2,
        &["T1", "whole number"],
    );
    fails_with(&["jump", "--pose", "0,0.9,10,100,80"], 2, &["unreachable"]);
    // The revolute model cannot stand in the sample posture; run from the repository, the
    // error points at the configuration it ships.
    fails_with(
        &["jump", "--model", "revolute"],
        2,
        &[
            "unreachable",
            "fore knee",
            "hint:",
            "--config configs/revolute.toml",
        ],
    );
    fails_with(
        &["jump", "--hind", "sideways"],
        2,
        &["error:", "forward", "backward"],
    );
    fails_with(&["jump", "--spring", "soft"], 2, &["free", "K,L"]);
    fails_with(&["frobnicate"], 2, &["error:"]);
    let cfg = std::env::temp_dir().join(format!("spinejump-bad-{}.toml", std::process::id()));
    std::fs::write(&cfg, "[limits]\ntau_max = -5\n").unwrap();
    fails_with(
        &["jump", "--config", cfg.to_str().unwrap()],
        2,
        &["limits.tau_max", ">"],
    );
    std::fs::write(&cfg, "[limits\n").unwrap();
    fails_with(
        &["jump", "--config", cfg.to_str().unwrap()],
        2,
        &["error:", "spinejump-bad"],
    );
}
