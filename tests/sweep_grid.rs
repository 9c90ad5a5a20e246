//! `spinejump sweep`: bad grids and unphysical springs are usage errors found before any
//! solve (no sweep directory is written), and the merge refuses mismatched inputs.

use std::path::PathBuf;
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sj-sweep-grid-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Runs `sweep` with `args` and expects exit code 2, every needle on stderr, and nothing
/// written to the output directory.
fn refused(name: &str, args: &[&str], needles: &[&str]) {
    let out = scratch(name);
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {n:?} not in {err}");
    }
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
}

#[test]
fn grid_syntax_errors_are_refused_before_any_solve() {
    refused(
        "syntax",
        &["--k", "50:240", "--lrest", "0.6:1.0:3"],
        &["--k", "3"],
    );
    refused(
        "number",
        &["--k", "50:abc:3", "--lrest", "0.6:1.0:3"],
        &["--k", "\"abc\""],
    );
    refused(
        "order",
        &["--k", "50:240:3", "--lrest", "1.0:0.6:3"],
        &["--lrest", "below"],
    );
    refused("missing", &["--k", "50:240:3"], &["--lrest", "required"]);
    refused(
        "shard",
        &["--k", "50:240:3", "--lrest", "0.6:1.0:3", "--shard", "3/3"],
        &["--shard", "below"],
    );
}

#[test]
fn an_empty_grid_is_refused() {
    refused(
        "empty",
        &["--k", "50:240:0", "--lrest", "0.6:1.0:3"],
        &["--k", "empty"],
    );
}

#[test]
fn unphysical_springs_are_refused() {
    refused(
        "k0",
        &["--k", "0:100:3", "--lrest", "0.6:1.0:3"],
        &["k_s = 0", "> 0"],
    );
    refused(
        "short",
        &["--k", "50:100:2", "--lrest", "0.5:1.0:3"],
        &["l_rest = 0.5", "l_s,max = 0.6"],
    );
    refused(
        "preload",
        &["--k", "100:300:2", "--lrest", "0.6:1.0:2"],
        &["preload", "150"],
    );
    refused(
        "rigid",
        &[
            "--k",
            "50:100:2",
            "--lrest",
            "0.6:1.0:2",
            "--model",
            "rigid",
        ],
        &["no spine"],
    );
}

#[test]
fn merge_refuses_nothing_and_non_sweeps() {
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(["sweep", "merge", "/nonexistent-sweep-dir"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not a sweep directory"));
}
