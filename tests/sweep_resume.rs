//! A sweep stopped mid-way (the process killed after its first rows) and run again ends with
//! every grid point exactly once, the rows finished before the kill untouched; a rerun with a
//! different grid or configuration is refused; shards merge into the same set of points.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sj-sweep-resume-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A coarse sample setup (0.05 s step) with few iterations, so each point takes seconds.
fn config(dir: &Path, max_iter: usize) -> PathBuf {
    let p = dir.join("quick.toml");
    std::fs::write(
        &p,
        format!(
            "model = \"hybrid\"\n[schedule]\ntime_step = 0.05\n[solver]\nmax_iter = {max_iter}\nmax_wall_time = 10000.0\n"
        ),
    )
    .unwrap();
    p
}

fn sweep_args(cfg: &Path, out: &Path, grid: [&str; 2]) -> Vec<String> {
    vec![
        "sweep".into(),
        "--k".into(),
        grid[0].into(),
        "--lrest".into(),
        grid[1].into(),
        "--config".into(),
        cfg.display().to_string(),
        "--starts".into(),
        "1".into(),
        "--jobs".into(),
        "1".into(),
        "--out".into(),
        out.display().to_string(),
    ]
}

/// The finished data lines of `sweep.csv` (without the column names and without a last
/// line cut short by the kill).
fn rows(out: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(out.join("sweep.csv")).unwrap_or_default();
    let complete = text.rfind('\n').map_or("", |i| &text[..=i]);
    complete.lines().skip(1).map(str::to_string).collect()
}

fn points(rows: &[String]) -> Vec<usize> {
    let mut p: Vec<usize> = rows
        .iter()
        .map(|r| r.split(',').next().unwrap().parse().unwrap())
        .collect();
    p.sort();
    p
}

const GRID: [&str; 2] = ["100:150:3", "0.7:0.8:3"];

#[test]
fn a_killed_sweep_resumes_without_losing_or_repeating_points() {
    let dir = scratch("kill");
    let cfg = config(&dir, 12);
    let out = dir.join("sweep");
    let mut child = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(sweep_args(&cfg, &out, GRID))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while rows(&out).is_empty() {
        assert!(t0.elapsed() < Duration::from_secs(600), "no row appeared");
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before its first row"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = rows(&out);
    assert!(
        !before.is_empty() && before.len() < 9,
        "{} rows at the kill",
        before.len()
    );
    // Rerun: resumes.
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(sweep_args(&cfg, &out, GRID))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let after = rows(&out);
    assert_eq!(points(&after), (0..9).collect::<Vec<_>>(), "{after:?}");
    assert_eq!(
        &after[..before.len()],
        &before[..],
        "finished rows were changed"
    );
    // A third run has nothing left to do and changes nothing.
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(sweep_args(&cfg, &out, GRID))
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("(0 this run)"));
    assert_eq!(rows(&out), after);
    // Another grid, or another configuration, in the same directory is refused.
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(sweep_args(&cfg, &out, ["100:150:4", "0.7:0.8:3"]))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the grid"));
    let other = config(&dir.join("other").tap_mkdir(), 13);
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(sweep_args(&other, &out, GRID))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the configuration"));
    assert_eq!(rows(&out), after);
    let _ = std::fs::remove_dir_all(&dir);
}

trait MkDir {
    fn tap_mkdir(self) -> Self;
}

impl MkDir for PathBuf {
    fn tap_mkdir(self) -> Self {
        std::fs::create_dir_all(&self).unwrap();
        self
    }
}

#[test]
fn shards_merge_into_every_point_once_and_mismatches_are_refused() {
    let dir = scratch("shards");
    let cfg = config(&dir, 3);
    let grid = ["100:150:2", "0.7:0.8:2"];
    let mut shard_dirs = Vec::new();
    for i in 0..2 {
        let out = dir.join(format!("shard-{i}"));
        let mut args = sweep_args(&cfg, &out, grid);
        args.extend(["--shard".into(), format!("{i}/2")]);
        let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let p = points(&rows(&out));
        assert_eq!(p, (0..4).filter(|q| q % 2 == i).collect::<Vec<_>>());
        shard_dirs.push(out);
    }
    let merged = dir.join("merged");
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(["sweep", "merge"])
        .args(&shard_dirs)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m = rows(&merged);
    assert_eq!(points(&m), vec![0, 1, 2, 3]);
    for s in &shard_dirs {
        for r in rows(s) {
            assert!(m.contains(&r), "{r} not merged unchanged");
        }
    }
    // The same shard twice, or a shard of another grid, is refused.
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(["sweep", "merge"])
        .args([&shard_dirs[0], &shard_dirs[0]])
        .arg("--out")
        .arg(dir.join("twice"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let other = dir.join("other");
    let mut args = sweep_args(&cfg, &other, ["100:150:2", "0.7:0.9:2"]);
    args.extend(["--shard".into(), "1/2".into()]);
    assert!(Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(&args)
        .output()
        .unwrap()
        .status
        .success());
    let o = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .args(["sweep", "merge"])
        .args([&shard_dirs[0], &other])
        .arg("--out")
        .arg(dir.join("mismatch"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("the grid"));
    let _ = std::fs::remove_dir_all(&dir);
}
