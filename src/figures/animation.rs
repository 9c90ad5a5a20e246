//! An animated SVG of a jump: each model's stick figure moves through its takeoff frames and
//! the ballistic flight to landing, in real time (slowed by a chosen factor), looping. SVG's
//! own animation (SMIL `<animate>` on each polyline's `points`) plays in any browser with no
//! script. One lane per model, stacked, to scale, the ground in red, the CoM's flight parabola
//! dashed. The spine's spring is not drawn (the gap between the two torso halves shows it).
//!
//! The flight is sampled at the takeoff frames' mean time step, from [`Flight`].

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::canvas::with_extension;
use super::sequence::{Flight, JumpSequence, Point, StickFrame};
use super::style::series_color;
use super::table::{write_csv, Field};
use super::FigureError;

/// The files the animation wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnimationFiles {
    /// `<stem>.svg`, the animation.
    pub svg: PathBuf,
    /// `<stem>.csv`: `model,frame,t,point,x,z`, every animated point of every frame.
    pub csv: PathBuf,
}

/// A model's frames over takeoff and flight.
fn frames_of(seq: &JumpSequence) -> Result<Vec<StickFrame>, FigureError> {
    let last = seq
        .frames
        .last()
        .ok_or_else(|| FigureError::invalid(format!("{}: no takeoff frames", seq.label)))?;
    for (k, f) in seq.frames.iter().enumerate() {
        if !f.t.is_finite() || (k > 0 && f.t <= seq.frames[k - 1].t) {
            return Err(FigureError::invalid(format!(
                "{}: frame times must be finite and increasing (frame {k} at {} s)",
                seq.label, f.t
            )));
        }
        if f.points()
            .iter()
            .any(|(_, p)| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(FigureError::invalid(format!(
                "{}: frame {k} has a non-finite point",
                seq.label
            )));
        }
    }
    let flight = Flight::new(seq.takeoff)?;
    let n = seq.frames.len();
    let dt = if n > 1 {
        (last.t - seq.frames[0].t) / (n - 1) as f64
    } else {
        0.02
    };
    let tf = flight.duration();
    let m = ((tf / dt).ceil() as usize).clamp(1, 10_000);
    let mut out = seq.frames.clone();
    out.extend((1..=m).map(|k| flight.carry_frame(last, tf * k as f64 / m as f64)));
    Ok(out)
}

/// The polylines of a frame: fore leg, hind leg, then each torso segment.
fn polylines(f: &StickFrame) -> Vec<Vec<Point>> {
    let mut p = vec![
        vec![f.hip_f, f.knee_f, f.foot_f],
        vec![f.hip_h, f.knee_h, f.foot_h],
    ];
    p.extend(f.torso.iter().map(|s| s.to_vec()));
    p
}

/// Writes `<stem>.svg`, the animation, and `<stem>.csv`. `slowdown` >= 1 stretches time (2 =
/// half speed); the animation then holds the landing pose for half a second and loops.
pub fn animate_jump(
    stem: &Path,
    sequences: &[JumpSequence],
    slowdown: f64,
) -> Result<AnimationFiles, FigureError> {
    if sequences.is_empty() {
        return Err(FigureError::invalid("no jump sequence to animate"));
    }
    if !(slowdown.is_finite() && (1.0..=1000.0).contains(&slowdown)) {
        return Err(FigureError::invalid(format!(
            "slowdown {slowdown} is not in 1..=1000"
        )));
    }
    let lanes: Vec<Vec<StickFrame>> = sequences.iter().map(frames_of).collect::<Result<_, _>>()?;
    for (seq, frames) in sequences.iter().zip(&lanes) {
        let shape = polylines(&frames[0])
            .iter()
            .map(Vec::len)
            .collect::<Vec<_>>();
        if frames
            .iter()
            .any(|f| polylines(f).iter().map(Vec::len).collect::<Vec<_>>() != shape)
        {
            return Err(FigureError::invalid(format!(
                "{}: every frame needs the same number of torso segments",
                seq.label
            )));
        }
    }

    let pts = lanes
        .iter()
        .flatten()
        .flat_map(|f| f.points().into_iter().map(|(_, p)| p));
    let (mut x_lo, mut x_hi, mut z_hi) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for p in pts {
        x_lo = x_lo.min(p[0]);
        x_hi = x_hi.max(p[0]);
        z_hi = z_hi.max(p[1]);
    }
    let z_lo = lanes
        .iter()
        .flatten()
        .flat_map(|f| f.points().into_iter().map(|(_, p)| p[1]))
        .fold(0.0f64, f64::min);
    let (x_lo, x_hi, z_lo, z_hi) = (x_lo - 0.2, x_hi + 0.2, z_lo - 0.1, z_hi + 0.1);
    const WIDTH: f64 = 1200.0;
    const LABEL: f64 = 28.0;
    let scale = WIDTH / (x_hi - x_lo); // pixels per metre, both axes
    let lane_h = (z_hi - z_lo) * scale + LABEL;
    let height = lane_h * lanes.len() as f64;
    let px = |p: Point, lane: usize| -> (f64, f64) {
        (
            (p[0] - x_lo) * scale,
            lane as f64 * lane_h + LABEL + (z_hi - p[1]) * scale,
        )
    };

    let t0 = lanes.iter().map(|f| f[0].t).fold(f64::INFINITY, f64::min);
    let t_end = lanes
        .iter()
        .map(|f| f[f.len() - 1].t)
        .fold(f64::NEG_INFINITY, f64::max);
    let hold = 0.5;
    let dur = (t_end - t0) * slowdown + hold;

    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w:.0}" height="{h:.0}" viewBox="0 0 {w:.0} {h:.0}">"#,
        w = WIDTH,
        h = height
    );
    let _ = writeln!(
        svg,
        r#"<rect x="0" y="0" width="{WIDTH:.0}" height="{height:.1}" fill="white"/>"#
    );
    for (lane, (seq, frames)) in sequences.iter().zip(&lanes).enumerate() {
        let colour = series_color(lane);
        let rgb = format!("rgb({},{},{})", colour.0, colour.1, colour.2);
        let (gx0, gy) = px([x_lo, 0.0], lane);
        let (gx1, _) = px([x_hi, 0.0], lane);
        let _ = writeln!(
            svg,
            r#"<line x1="{gx0:.1}" y1="{gy:.1}" x2="{gx1:.1}" y2="{gy:.1}" stroke="rgb(220,30,30)" stroke-width="2"/>"#
        );
        let flight = Flight::new(seq.takeoff)?;
        let d = flight.distance();
        // The CoM's flight parabola, static and dashed.
        let path: Vec<String> = (0..=40)
            .map(|k| {
                let (x, y) = px(flight.com_at(flight.duration() * k as f64 / 40.0), lane);
                format!("{x:.1},{y:.1}")
            })
            .collect();
        let _ = writeln!(
            svg,
            r#"<polyline points="{}" fill="none" stroke="black" stroke-width="1" stroke-dasharray="6 4"/>"#,
            path.join(" ")
        );
        let _ = writeln!(
            svg,
            r#"<text x="10" y="{:.1}" font-family="sans-serif" font-size="18" fill="{rgb}">{}: D = {:.3} m</text>"#,
            lane as f64 * lane_h + 20.0,
            xml_escape(&seq.label),
            d
        );
        // Key times: each frame at its real time, then the hold.
        let key: Vec<String> = frames
            .iter()
            .map(|f| format!("{:.5}", (f.t - t0) * slowdown / dur))
            .chain(std::iter::once("1".to_string()))
            .collect();
        let key_times = key.join(";");
        let shapes: Vec<Vec<Vec<Point>>> = frames.iter().map(polylines).collect();
        for (k, first) in shapes[0].iter().enumerate() {
            let fmt = |line: &[Point]| {
                line.iter()
                    .map(|p| {
                        let (x, y) = px(*p, lane);
                        format!("{x:.1},{y:.1}")
                    })
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            let mut values: Vec<String> = shapes.iter().map(|s| fmt(&s[k])).collect();
            values.push(values[values.len() - 1].clone());
            let width = if k < 2 { 3 } else { 7 };
            let _ = writeln!(
                svg,
                r#"<polyline points="{}" fill="none" stroke="{rgb}" stroke-width="{width}" stroke-linecap="round" stroke-linejoin="round"><animate attributeName="points" dur="{dur:.3}s" repeatCount="indefinite" keyTimes="{key_times}" values="{}"/></polyline>"#,
                fmt(first),
                values.join(";")
            );
        }
    }
    svg.push_str("</svg>\n");
    let svg_path = with_extension(stem, "svg");
    std::fs::write(&svg_path, svg).map_err(|e| FigureError::io(&svg_path, e))?;

    let header: Vec<String> = ["model", "frame", "t", "point", "x", "z"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Vec::new();
    for (seq, frames) in sequences.iter().zip(&lanes) {
        for (k, f) in frames.iter().enumerate() {
            for (name, p) in f.points() {
                rows.push(vec![
                    Field::from(seq.label.as_str()),
                    Field::Int(k),
                    f.t.into(),
                    Field::from(name.as_str()),
                    p[0].into(),
                    p[1].into(),
                ]);
            }
        }
    }
    let csv = write_csv(stem, &header, &rows)?;
    Ok(AnimationFiles { svg: svg_path, csv })
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
