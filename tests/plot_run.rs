//! `spinejump plot RUN_DIR` on a real run directory: every figure is written, is a valid SVG
//! / PNG, is not blank, and its CSV holds exactly the run's numbers.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sj-plot-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn csv(path: &Path) -> Vec<HashMap<String, String>> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let h: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    r.records()
        .map(|rec| {
            let rec = rec.unwrap();
            h.iter()
                .cloned()
                .zip(rec.iter().map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * b.abs().max(1.0)
}

fn assert_valid_svg(path: &Path, min_elements: usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    assert!(
        doc.descendants().filter(|n| n.is_element()).count() >= min_elements,
        "{path:?} is nearly empty"
    );
}

fn assert_png_not_blank(path: &Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{path:?}: {e}"))
        .to_rgb8();
    let first = *img.get_pixel(0, 0);
    let other = img.pixels().filter(|p| **p != first).count();
    assert!(other > 1000, "{path:?} is blank ({other} pixels differ)");
}

#[test]
fn plot_draws_a_runs_figures_from_its_numbers() {
    let dir = scratch("run");
    let mut c = spinejump::RunConfig::default();
    c.model = "hybrid".into();
    c.schedule.time_step = 0.05;
    c.solver.max_iter = 20;
    c.solver.max_wall_time = 1e4;
    c.spring.mode = spinejump::config::SpringMode::Fixed;
    c.spring.k_s = 150.0;
    c.spring.l_rest = 0.8;
    let o = spinejump::run::run(&c).unwrap();
    spinejump::run::write(&o, &dir).unwrap();
    spinejump::plot::write_history(&dir, &o.best().solution.history).unwrap();

    let out = Command::new(env!("CARGO_BIN_EXE_spinejump"))
        .arg("plot")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let fig = dir.join("figures");
    for stem in ["sequence", "joints", "convergence"] {
        assert_valid_svg(&fig.join(format!("{stem}.svg")), 20);
        assert_png_not_blank(&fig.join(format!("{stem}.png")));
    }
    assert_valid_svg(&fig.join("animation.svg"), 3);
    assert!(std::fs::read_to_string(fig.join("animation.svg"))
        .unwrap()
        .contains("<animate"));

    // Joint torques and powers are the run's trajectory.csv columns.
    let traj = csv(&dir.join("trajectory.csv"));
    let joints = csv(&fig.join("joints.csv"));
    let names = ["fore_hip", "fore_knee", "hind_hip", "hind_knee"];
    let mut compared = 0;
    for r in joints.iter().filter(|r| r["row"] != "event") {
        let j = names.iter().position(|n| *n == r["label"]).unwrap();
        let k = traj
            .iter()
            .position(|t| num(t, "t") == num(r, "t_start"))
            .unwrap();
        let want = match r["row"].as_str() {
            "abs_torque" => num(&traj[k], &format!("tau_{}", j + 1)).abs(),
            "power" => num(&traj[k], &format!("P_{}", j + 1)),
            other => panic!("row {other}"),
        };
        assert!(close(num(r, "value"), want), "{r:?} vs {want}");
        compared += 1;
    }
    assert_eq!(compared, 2 * 4 * (traj.len() - 1));
    let events: Vec<_> = joints
        .iter()
        .filter(|r| r["row"] == "event")
        .map(|r| r["label"].clone())
        .collect();
    assert_eq!(events, ["T_1", "T_3", "T_4"]);

    // The jump sequence's distance is the run's D; its takeoff frames are at node times.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let d = summary["D"].as_f64().unwrap();
    let seq = csv(&fig.join("sequence.csv"));
    let end = |p: &str| {
        seq.iter()
            .find(|r| r["row"] == "distance" && r["point"] == p)
            .map(|r| num(r, "x"))
            .unwrap()
    };
    assert!(
        close(end("end") - end("start"), d),
        "{} vs {d}",
        end("end") - end("start")
    );
    for r in seq.iter().filter(|r| r["row"] == "takeoff") {
        assert!(traj.iter().any(|t| num(t, "t") == num(r, "t")), "{r:?}");
    }
    // The first frame is the fixed initial posture: both feet on the ground.
    for r in seq
        .iter()
        .filter(|r| r["row"] == "takeoff" && num(r, "t") == 0.0 && r["point"].starts_with("foot"))
    {
        assert!(num(r, "z").abs() < 1e-9, "{r:?}");
    }

    // The convergence figure is the history.
    let conv = csv(&fig.join("convergence.csv"));
    let hist = &o.best().solution.history;
    assert_eq!(conv.len(), hist.len());
    for (r, h) in conv.iter().zip(hist) {
        assert_eq!(num(r, "iter") as usize, h.iter);
        assert!(close(num(r, "inf_pr"), h.inf_pr));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_without_history_draws_the_rest_and_says_so() {
    let dir = scratch("nohistory");
    let mut c = spinejump::RunConfig::default();
    c.schedule.time_step = 0.05;
    c.solver.max_iter = 5;
    c.solver.max_wall_time = 1e4;
    let o = spinejump::run::run(&c).unwrap();
    spinejump::run::write(&o, &dir).unwrap();
    // `run::write` saves the iteration log; a run directory from elsewhere may lack it.
    std::fs::remove_file(dir.join("history.csv")).unwrap();
    let report = spinejump::plot::plot_run_dir(&dir).unwrap();
    assert_eq!(report.figures.len(), 2);
    assert!(report
        .notes
        .iter()
        .any(|n| n.contains("convergence not drawn")));
    assert!(!dir.join("figures/convergence.svg").exists());
    // Rigid: no spine events.
    let joints = csv(&dir.join("figures/joints.csv"));
    assert_eq!(joints.iter().filter(|r| r["row"] == "event").count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_refuses_a_directory_that_is_not_a_run() {
    let dir = scratch("empty");
    std::fs::create_dir_all(&dir).unwrap();
    let e = spinejump::plot::plot_run_dir(&dir).unwrap_err();
    assert!(e.to_string().contains("not a run directory"), "{e}");
}
