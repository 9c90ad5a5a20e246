//! Every figure, drawn from synthetic but physically shaped data, is a valid SVG (parses as
//! XML, has drawing elements and text), a valid non-blank PNG of the stated size, and a CSV
//! holding exactly the data drawn.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use spinejump::figures::animation::animate_jump;
use spinejump::figures::contour::{contour_map, contour_panels, Grid, Optimum};
use spinejump::figures::convergence::{convergence, ConvergencePoint};
use spinejump::figures::energy::{energy, Event, JointSeries};
use spinejump::figures::sequence::{
    jump_sequence, Flight, JumpSequence, SequenceOptions, StickFrame, Takeoff,
};
use spinejump::figures::{FigureError, FigureFiles};

/// A fresh output directory for one test.
fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("figures")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Parses the SVG and returns its text contents; checks that it draws something.
fn check_svg(path: &Path, min_shapes: usize) -> Vec<String> {
    let src = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&src).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let shapes = doc
        .descendants()
        .filter(|n| {
            matches!(
                n.tag_name().name(),
                "line" | "polyline" | "path" | "rect" | "circle" | "polygon"
            )
        })
        .count();
    assert!(shapes >= min_shapes, "{path:?}: {shapes} drawing elements");
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "text")
        .map(|n| n.descendants().filter_map(|c| c.text()).collect::<String>())
        .filter(|t| !t.trim().is_empty())
        .collect();
    assert!(!texts.is_empty(), "{path:?} has no text");
    texts
}

/// Decodes the PNG, checks its size and that it is not blank.
fn check_png(path: &Path, size: (u32, u32)) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("{path:?}: {e}"))
        .to_rgb8();
    assert_eq!(img.dimensions(), size, "{path:?}");
    let colours: HashSet<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    assert!(
        colours.len() >= 8,
        "{path:?}: only {} distinct colours",
        colours.len()
    );
    // Text is rasterized: dark pixels exist.
    assert!(
        img.pixels().any(|p| p.0.iter().all(|c| *c < 60)),
        "{path:?}: nothing dark drawn"
    );
}

/// Reads the CSV: header and records.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|r| r.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

fn check_files(files: &FigureFiles, stem: &Path) {
    assert_eq!(files.svg, stem.with_extension("svg"));
    assert_eq!(files.png, stem.with_extension("png"));
    assert_eq!(files.csv, stem.with_extension("csv"));
}

fn linspace(n: usize, lo: f64, hi: f64) -> Vec<f64> {
    (0..n)
        .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
        .collect()
}

/// A smooth bump over the spring grid, peaking near (180 N/m, 0.78 m), with failed points.
fn spring_grid(label: &str, unit: &str, scale: f64, failed: &[(usize, usize)]) -> Grid {
    let k_s = linspace(8, 50.0, 240.0);
    let l_rest = linspace(9, 0.6, 1.0);
    let mut values = Vec::new();
    for (j, &l) in l_rest.iter().enumerate() {
        for (i, &k) in k_s.iter().enumerate() {
            let bump = (-((k - 180.0) / 60.0).powi(2) - ((l - 0.78) / 0.12).powi(2)).exp();
            let v = scale * (4.5 + 0.3 * bump);
            values.push(if failed.contains(&(i, j)) {
                None
            } else {
                Some(v)
            });
        }
    }
    Grid {
        k_s,
        l_rest,
        values,
        label: label.into(),
        unit: unit.into(),
    }
}

#[test]
fn contour_map_files_and_one_csv_value_per_grid_point() {
    let dir = out_dir("contour");
    let failed = [(0, 0), (3, 4), (7, 8)];
    let grid = spring_grid("D", "m", 1.0, &failed);
    let stem = dir.join("fig4_D");
    let files = contour_map(
        &stem,
        &grid,
        Some(Optimum {
            k_s: 180.0,
            l_rest: 0.7832,
        }),
    )
    .unwrap();
    check_files(&files, &stem);

    let texts = check_svg(&files.svg, 72 + 10);
    assert!(texts.iter().any(|t| t.contains("k_s [N/m]")), "{texts:?}");
    assert!(texts.iter().any(|t| t.contains("l_rest [m]")));
    assert!(texts.iter().any(|t| t.contains("3 failed")));
    assert!(texts.iter().any(|t| t.contains("k_s* = 180 N/m")));
    check_png(&files.png, (660, 500));

    let (header, rows) = read_csv(&files.csv);
    assert_eq!(header, ["row", "k_s", "l_rest", "D"]);
    assert_eq!(rows.len(), 8 * 9 + 1);
    for (p, row) in rows[..72].iter().enumerate() {
        let (i, j) = (p % 8, p / 8);
        assert_eq!(row[0], "grid");
        assert_eq!(row[1].parse::<f64>().unwrap(), grid.k_s[i]);
        assert_eq!(row[2].parse::<f64>().unwrap(), grid.l_rest[j]);
        match grid.at(i, j) {
            Some(v) => assert_eq!(row[3].parse::<f64>().unwrap(), v, "point {p}"),
            None => assert_eq!(row[3], "", "failed point {p} must be an empty field"),
        }
    }
    assert_eq!(rows[72][..3], ["optimum", "180", "0.7832"]);
}

#[test]
fn four_panel_contour_maps_share_one_csv() {
    let dir = out_dir("contour_panels");
    let grids = [
        spring_grid("D", "m", 1.0, &[(2, 2)]),
        spring_grid("E_m", "J", 120.0, &[(2, 2)]),
        spring_grid("B", "m/J", 0.01, &[(2, 2)]),
        spring_grid("CVR", "%", 7.0, &[(2, 2)]),
    ];
    let stem = dir.join("fig4");
    let files = contour_panels(&stem, &grids, None).unwrap();
    let texts = check_svg(&files.svg, 4 * 72);
    for label in ["D [m]", "E_m [J]", "B [m/J]", "CVR [%]"] {
        assert!(texts.iter().any(|t| t.contains(label)), "{label} missing");
    }
    check_png(&files.png, (1320, 1000));
    let (header, rows) = read_csv(&files.csv);
    assert_eq!(header, ["row", "k_s", "l_rest", "D", "E_m", "B", "CVR"]);
    assert_eq!(rows.len(), 72, "no optimum row without an optimum");
    let failed_row = &rows[2 * 8 + 2];
    assert!(failed_row[3..].iter().all(String::is_empty));
    assert_eq!(
        rows[0][4].parse::<f64>().unwrap(),
        grids[1].at(0, 0).unwrap()
    );

    // Grids over different springs cannot share panels.
    let mut other = grids[1].clone();
    other.k_s[0] = 40.0;
    let e = contour_panels(&dir.join("bad"), &[grids[0].clone(), other], None).unwrap_err();
    assert!(e.to_string().contains("different springs"), "{e}");
}

/// Two-link inverse kinematics: the knee of a leg from `hip` to `foot` with links of `l`,
/// bent to the side `side` (+1 behind, -1 ahead of the hip-foot line).
fn knee(hip: [f64; 2], foot: [f64; 2], l: f64, side: f64) -> [f64; 2] {
    let (dx, dz) = (foot[0] - hip[0], foot[1] - hip[1]);
    let d = (dx * dx + dz * dz).sqrt().min(2.0 * l - 1e-9);
    let h = (l * l - d * d / 4.0).sqrt();
    let (mx, mz) = (hip[0] + dx / 2.0, hip[1] + dz / 2.0);
    [mx - side * h * dz / d, mz + side * h * dx / d]
}

/// A synthetic takeoff: the torso rises and pitches up over 1 s from fixed feet, then leaves
/// with a symmetric-flight takeoff state.
fn jump(label: &str, halves: bool, vx: f64) -> JumpSequence {
    let (foot_f, foot_h) = ([0.55, 0.0], [-0.5, 0.0]);
    let n = 51;
    let mut frames = Vec::new();
    for k in 0..n {
        let s = k as f64 / (n - 1) as f64;
        let t = s;
        let com = [0.3 * s * s, 0.25 + 0.3 * s * s];
        let theta: f64 = 0.17 - 0.37 * s;
        let half = 0.4 + if halves { 0.05 * s } else { 0.0 };
        let e = [theta.cos(), -theta.sin()];
        let hip_f = [com[0] + half * e[0], com[1] + half * e[1]];
        let hip_h = [com[0] - half * e[0], com[1] - half * e[1]];
        let torso = if halves {
            vec![
                [hip_h, [hip_h[0] + 0.2 * e[0], hip_h[1] + 0.2 * e[1]]],
                [[hip_f[0] - 0.2 * e[0], hip_f[1] - 0.2 * e[1]], hip_f],
            ]
        } else {
            vec![[hip_h, hip_f]]
        };
        frames.push(StickFrame {
            t,
            hip_f,
            knee_f: knee(hip_f, foot_f, 0.34, 1.0),
            foot_f,
            hip_h,
            knee_h: knee(hip_h, foot_h, 0.34, -1.0),
            foot_h,
            torso,
        });
    }
    let (vz, theta) = (3.2, -0.2);
    JumpSequence {
        label: label.into(),
        frames,
        takeoff: Takeoff {
            t: 1.0,
            com: [0.3, 0.55],
            velocity: [vx, vz],
            pitch: theta,
            pitch_rate: -9.81 * theta / vz,
            gravity: 9.81,
        },
    }
}

#[test]
fn jump_sequence_is_drawn_to_scale_with_the_flight_in_the_csv() {
    let dir = out_dir("sequence");
    let seqs = [jump("rigid", false, 3.4), jump("hybrid", true, 3.5)];
    let stem = dir.join("fig3_sequence");
    let opt = SequenceOptions::default();
    let files = jump_sequence(&stem, &seqs, &opt).unwrap();
    check_files(&files, &stem);
    let d_rigid = Flight::new(seqs[0].takeoff).unwrap().distance();
    let texts = check_svg(&files.svg, 50);
    let annotated = format!("D = {d_rigid:.3} m");
    assert!(
        texts.iter().any(|t| t.contains(&annotated)),
        "{annotated} not in {texts:?}"
    );
    // To scale: the tick labels "0" and "1" are as far apart on the x axis (centred labels)
    // as on the z axis (right-aligned labels), in each panel.
    let src = std::fs::read_to_string(&files.svg).unwrap();
    let doc = roxmltree::Document::parse(&src).unwrap();
    let tick = |label: &str, anchor: &str, coord: &str| -> Vec<f64> {
        doc.descendants()
            .filter(|n| n.tag_name().name() == "text")
            .filter(|n| n.text().map(str::trim) == Some(label))
            .filter(|n| n.attribute("text-anchor") == Some(anchor))
            .map(|n| n.attribute(coord).unwrap().parse().unwrap())
            .collect()
    };
    let (x0, x1) = (tick("0", "middle", "x"), tick("1", "middle", "x"));
    let (z0, z1) = (tick("0", "end", "y"), tick("1", "end", "y"));
    assert_eq!(
        (x0.len(), x1.len(), z0.len(), z1.len()),
        (2, 2, 2, 2),
        "one of each per panel"
    );
    for p in 0..2 {
        let (px_per_m_x, px_per_m_z) = (x1[p] - x0[p], z0[p] - z1[p]);
        assert!(px_per_m_x > 100.0);
        assert!(
            (px_per_m_x - px_per_m_z).abs() <= 1.0,
            "{px_per_m_x} vs {px_per_m_z} px/m"
        );
    }
    let img = image::open(&files.png).unwrap();
    check_png(&files.png, (img.width(), img.height()));
    assert_eq!(img.width(), 1400);

    let (header, rows) = read_csv(&files.csv);
    assert_eq!(header, ["row", "model", "t", "point", "x", "z"]);
    let count =
        |row: &str, model: &str| rows.iter().filter(|r| r[0] == row && r[1] == model).count();
    // 51 frames, every 5th plus the last: 0, 5, ..., 50 = 11 frames.
    assert_eq!(count("takeoff", "rigid"), 11 * 8);
    assert_eq!(count("takeoff", "hybrid"), 11 * 10);
    assert_eq!(count("flight", "rigid"), opt.flight_frames * 8);
    assert_eq!(count("com_path", "hybrid"), 61);
    // The distance annotation spans exactly 2 v_x v_z / g, from the takeoff CoM.
    let dist: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| r[0] == "distance" && r[1] == "rigid")
        .collect();
    let x = |r: &Vec<String>| r[4].parse::<f64>().unwrap();
    assert_eq!(x(dist[0]), 0.3);
    assert!((x(dist[1]) - x(dist[0]) - 2.0 * 3.4 * 3.2 / 9.81).abs() < 1e-12);
    // The last flight frame lands: its CoM path ends at the takeoff height, and the rigid
    // torso's ends are at pitch -theta = +0.2 (nose-down).
    let last_t = rows
        .iter()
        .rfind(|r| r[0] == "flight" && r[1] == "rigid")
        .unwrap()[2]
        .clone();
    let at = |name: &str| {
        let r = rows
            .iter()
            .find(|r| r[0] == "flight" && r[1] == "rigid" && r[2] == last_t && r[3] == name)
            .unwrap();
        (r[4].parse::<f64>().unwrap(), r[5].parse::<f64>().unwrap())
    };
    let (a, b) = (at("torso0_from"), at("torso0_to"));
    let pitch = -(b.1 - a.1).atan2(b.0 - a.0);
    assert!((pitch - 0.2).abs() < 1e-9, "landing pitch {pitch}");
    let ground: Vec<_> = rows.iter().filter(|r| r[0] == "ground").collect();
    assert_eq!(ground.len(), 2);
}

fn joint_series(label: &str, t1: f64, spine: bool, gain: f64) -> JointSeries {
    let n = 50;
    let node_times: Vec<f64> = (0..=n).map(|k| 0.02 * k as f64).collect();
    let mut torque = Vec::new();
    let mut power = Vec::new();
    for &t_k in &node_times[..n] {
        let t = t_k + 0.01;
        let tau = [
            150.0 * (std::f64::consts::PI * t / t1).sin() * f64::from(t < t1),
            -80.0 * (3.0 * t).sin(),
            120.0 * t * t,
            -184.0 * t.powi(3),
        ]
        .map(|v| gain * v);
        let qdot = [
            2.0 * (5.0 * t).cos(),
            -3.0 * t,
            8.0 * t * t,
            -12.0 * t.powi(4),
        ];
        torque.push(tau);
        power.push([0, 1, 2, 3].map(|j| tau[j] * qdot[j]));
    }
    let mut events = vec![Event {
        label: "T_1".into(),
        t: t1,
    }];
    if spine {
        events.push(Event {
            label: "T_3".into(),
            t: 0.4,
        });
        events.push(Event {
            label: "T_4".into(),
            t: 0.8,
        });
    }
    JointSeries {
        label: label.into(),
        node_times,
        torque,
        power,
        events,
    }
}

#[test]
fn energy_panels_draw_torque_magnitude_and_power_with_events() {
    let dir = out_dir("energy");
    let series = [
        joint_series("rigid", 0.5, false, 1.0),
        joint_series("hybrid", 0.5, true, 0.8),
    ];
    let stem = dir.join("fig2_energy");
    let files = energy(&stem, &series).unwrap();
    check_files(&files, &stem);
    let texts = check_svg(&files.svg, 8 * 2);
    for t in [
        "fore hip |tau|",
        "hind knee power",
        "T_1",
        "T_3",
        "T_4",
        "rigid",
        "hybrid",
    ] {
        assert!(
            texts.iter().any(|s| s.contains(t)),
            "{t} missing from {texts:?}"
        );
    }
    check_png(&files.png, (1400, 1340));

    let (header, rows) = read_csv(&files.csv);
    assert_eq!(
        header,
        ["row", "model", "label", "t_start", "t_end", "value"]
    );
    assert_eq!(rows.len(), 2 * 2 * 4 * 50 + 1 + 3);
    // |tau| is what is drawn: the hind knee's torque is negative, its row positive.
    let t = &series[1].node_times;
    let num = |s: &String| s.parse::<f64>().unwrap();
    let r = rows
        .iter()
        .find(|r| {
            r[0] == "abs_torque" && r[1] == "hybrid" && r[2] == "hind_knee" && num(&r[3]) == t[45]
        })
        .unwrap();
    assert_eq!(num(&r[4]), t[46]);
    assert_eq!(r[5].parse::<f64>().unwrap(), series[1].torque[45][3].abs());
    assert!(series[1].torque[45][3] < 0.0);
    let p = rows
        .iter()
        .find(|r| r[0] == "power" && r[1] == "rigid" && r[2] == "fore_knee" && num(&r[3]) == t[15])
        .unwrap();
    assert_eq!(p[5].parse::<f64>().unwrap(), series[0].power[15][1]);
    let events: Vec<_> = rows.iter().filter(|r| r[0] == "event").collect();
    assert_eq!(events.len(), 4);
    assert_eq!(events[3][1..5], ["hybrid", "T_4", "0.8", "0.8"]);
}

#[test]
fn convergence_plot_shows_objective_and_log_infeasibilities() {
    let dir = out_dir("convergence");
    let points: Vec<ConvergencePoint> = (0..40)
        .map(|k| {
            let k_f = k as f64;
            ConvergencePoint {
                iter: k,
                objective: -10.0 * (1.0 - (-k_f / 6.0).exp()),
                // Feasible exactly at the end: a zero must not break the log scale.
                inf_pr: if k == 39 {
                    0.0
                } else {
                    10.0 * 0.6f64.powf(k_f)
                },
                inf_du: 50.0 * 0.7f64.powf(k_f),
                restoration: (10..13).contains(&k),
            }
        })
        .collect();
    let stem = dir.join("convergence");
    let files = convergence(&stem, "hybrid, sample setup", &points).unwrap();
    check_files(&files, &stem);
    let texts = check_svg(&files.svg, 20);
    for t in [
        "hybrid, sample setup (shaded: restoration phase)",
        "inf_pr",
        "inf_du",
        "objective",
        "iteration",
    ] {
        assert!(texts.iter().any(|s| s.contains(t)), "{t} missing");
    }
    check_png(&files.png, (1000, 800));
    let (header, rows) = read_csv(&files.csv);
    assert_eq!(
        header,
        ["iter", "objective", "inf_pr", "inf_du", "restoration"]
    );
    assert_eq!(rows.len(), 40);
    for (p, r) in points.iter().zip(&rows) {
        assert_eq!(r[0].parse::<usize>().unwrap(), p.iter);
        assert_eq!(r[1].parse::<f64>().unwrap(), p.objective);
        assert_eq!(r[2].parse::<f64>().unwrap(), p.inf_pr);
        assert_eq!(r[3].parse::<f64>().unwrap(), p.inf_du);
        assert_eq!(r[4] == "true", p.restoration);
    }
}

#[test]
fn animated_svg_moves_every_segment_through_takeoff_and_flight() {
    let dir = out_dir("animation");
    let seqs = [jump("rigid", false, 3.4), jump("hybrid", true, 3.5)];
    let stem = dir.join("jump");
    let files = animate_jump(&stem, &seqs, 2.0).unwrap();
    let src = std::fs::read_to_string(&files.svg).unwrap();
    let doc = roxmltree::Document::parse(&src).unwrap();
    let anims: Vec<_> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "animate")
        .collect();
    // Rigid: 2 legs + 1 torso; hybrid: 2 legs + 2 halves.
    assert_eq!(anims.len(), 3 + 4);
    // Flight sampled at the takeoff step 0.02 s: ceil(2 * 3.2 / 9.81 / 0.02) = 33 frames.
    let frames = 51 + 33;
    for a in &anims {
        assert_eq!(a.attribute("attributeName"), Some("points"));
        let values = a.attribute("values").unwrap().split(';').count();
        let keys: Vec<f64> = a
            .attribute("keyTimes")
            .unwrap()
            .split(';')
            .map(|k| k.parse().unwrap())
            .collect();
        assert_eq!(values, frames + 1, "every frame plus the held landing");
        assert_eq!(keys.len(), values);
        assert_eq!(keys[0], 0.0);
        assert_eq!(keys[keys.len() - 1], 1.0);
        assert!(keys.windows(2).all(|w| w[1] >= w[0]), "key times increase");
    }
    let (_, rows) = read_csv(&files.csv);
    assert_eq!(rows.len(), frames * 8 + frames * 10);
}

#[test]
fn bad_input_and_unwritable_paths_are_clear_errors() {
    let dir = out_dir("errors");
    let mut g = spring_grid("D", "m", 1.0, &[]);
    g.values.pop();
    let e = contour_map(&dir.join("short"), &g, None).unwrap_err();
    assert!(matches!(e, FigureError::InvalidData(_)), "{e}");
    assert!(e.to_string().contains("71 values for 8 x 9"), "{e}");

    let mut s = jump("rigid", false, 3.4);
    s.takeoff.velocity[1] = -1.0;
    let e = jump_sequence(&dir.join("down"), &[s], &SequenceOptions::default()).unwrap_err();
    assert!(e.to_string().contains("does not leave the ground"), "{e}");

    let mut j = joint_series("rigid", 0.5, false, 1.0);
    j.torque[3][2] = f64::NAN;
    let e = energy(&dir.join("nan"), &[j]).unwrap_err();
    assert!(e.to_string().contains("hind_hip on interval 3"), "{e}");

    let missing = dir.join("no_such_dir").join("fig");
    let e = contour_map(&missing, &spring_grid("D", "m", 1.0, &[]), None).unwrap_err();
    match e {
        FigureError::Io { path, .. } => assert!(path.contains("no_such_dir"), "{path}"),
        other => panic!("expected an I/O error, got {other}"),
    }
}

#[test]
fn degenerate_but_valid_inputs_still_draw() {
    let dir = out_dir("degenerate");
    // A constant 2 x 2 grid: no iso-line level inside, the colour bar still has a range.
    let flat = Grid {
        k_s: vec![100.0, 200.0],
        l_rest: vec![0.7, 0.9],
        values: vec![Some(4.5), Some(4.5), None, Some(4.5)],
        label: "D".into(),
        unit: "m".into(),
    };
    let f = contour_map(&dir.join("flat"), &flat, None).unwrap();
    check_svg(&f.svg, 4);
    assert_eq!(read_csv(&f.csv).1.len(), 4);

    // One takeoff frame, one interval, one iteration.
    let mut s = jump("rigid", false, 3.0);
    s.frames.drain(..s.frames.len() - 1);
    let f = jump_sequence(&dir.join("one_frame"), &[s], &SequenceOptions::default()).unwrap();
    check_svg(&f.svg, 10);

    let one = JointSeries {
        label: "rigid".into(),
        node_times: vec![0.0, 0.02],
        torque: vec![[10.0, -5.0, 0.0, 1.0]],
        power: vec![[0.0; 4]],
        events: vec![],
    };
    let f = energy(&dir.join("one_interval"), &[one]).unwrap();
    assert_eq!(read_csv(&f.csv).1.len(), 8);

    let p = ConvergencePoint {
        iter: 0,
        objective: 0.0,
        inf_pr: 0.0,
        inf_du: 0.0,
        restoration: false,
    };
    let f = convergence(&dir.join("one_iteration"), "start point only", &[p]).unwrap();
    check_png(&f.png, (1000, 800));
}
