//! The jump sequence (the paper's Fig. 3): stick figures over takeoff, then the ballistic
//! flight to landing, drawn to scale (one metre is as long on both axes) with the ground in
//! red and the distance annotated. One panel per model, stacked (rigid on top of hybrid), all
//! on the same horizontal range so the distances compare at a glance.
//!
//! During flight the legs are massless and the spine is locked, so the body moves rigidly: its
//! torso CoM on the parabola from the takeoff state, the body turning at its takeoff pitch rate.
//! With the symmetric-flight condition `thetadot v_z + g theta = 0` it lands (CoM back at its
//! takeoff height) at pitch `-theta`.

use std::path::Path;

use plotters::prelude::*;

use plotters::coord::types::RangedCoordf64;

use super::canvas::{write_figure, Area, Canvas};
use super::style::{finite, label_font, series_color, style_axes, tick, title_font, GROUND};
use super::table::{write_csv, Field};
use super::{FigureError, FigureFiles};

/// A world point `[x, z]` in metres (`x` forward, `z` up).
pub type Point = [f64; 2];

/// The pose of the stick figure at one instant, in world coordinates (m).
#[derive(Debug, Clone, PartialEq)]
pub struct StickFrame {
    /// Time, s.
    pub t: f64,
    /// Fore hip, knee and foot.
    pub hip_f: Point,
    pub knee_f: Point,
    pub foot_f: Point,
    /// Hind hip, knee and foot.
    pub hip_h: Point,
    pub knee_h: Point,
    pub foot_h: Point,
    /// Torso segments `[from, to]`: one for the rigid torso (hind hip to fore hip); two for the
    /// hybrid, hind half first, then fore half. Between the end of one segment and the start of
    /// the next a spring (the spine) is drawn.
    pub torso: Vec<[Point; 2]>,
}

impl StickFrame {
    /// The named points of this frame, in a fixed order (also the CSV's `point` names).
    pub fn points(&self) -> Vec<(String, Point)> {
        let mut p = vec![
            ("hip_f".to_string(), self.hip_f),
            ("knee_f".to_string(), self.knee_f),
            ("foot_f".to_string(), self.foot_f),
            ("hip_h".to_string(), self.hip_h),
            ("knee_h".to_string(), self.knee_h),
            ("foot_h".to_string(), self.foot_h),
        ];
        for (k, [a, b]) in self.torso.iter().enumerate() {
            p.push((format!("torso{k}_from"), *a));
            p.push((format!("torso{k}_to"), *b));
        }
        p
    }

    fn map(&self, t: f64, f: impl Fn(Point) -> Point) -> StickFrame {
        StickFrame {
            t,
            hip_f: f(self.hip_f),
            knee_f: f(self.knee_f),
            foot_f: f(self.foot_f),
            hip_h: f(self.hip_h),
            knee_h: f(self.knee_h),
            foot_h: f(self.foot_h),
            torso: self.torso.iter().map(|[a, b]| [f(*a), f(*b)]).collect(),
        }
    }
}

/// The state at takeoff (time `T_2`), from which the flight is propagated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Takeoff {
    /// Time of takeoff, s.
    pub t: f64,
    /// Torso CoM `p_c`, m.
    pub com: Point,
    /// Torso CoM velocity `v_c`, m/s.
    pub velocity: Point,
    /// Pitch `theta`, rad, positive nose-down.
    pub pitch: f64,
    /// Pitch rate `thetadot`, rad/s.
    pub pitch_rate: f64,
    /// Gravitational acceleration `g`, m/s^2 (9.81 in the paper's setup).
    pub gravity: f64,
}

/// The ballistic flight after takeoff, until the CoM is back at its takeoff height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flight {
    takeoff: Takeoff,
}

impl Flight {
    /// Checks the takeoff state: finite, `g > 0`, and `v_z > 0` (otherwise there is no flight).
    pub fn new(takeoff: Takeoff) -> Result<Flight, FigureError> {
        let Takeoff {
            t,
            com,
            velocity,
            pitch,
            pitch_rate,
            gravity,
        } = takeoff;
        for (what, v) in [
            ("takeoff time", t),
            ("takeoff CoM x", com[0]),
            ("takeoff CoM z", com[1]),
            ("takeoff v_x", velocity[0]),
            ("takeoff v_z", velocity[1]),
            ("takeoff pitch", pitch),
            ("takeoff pitch rate", pitch_rate),
            ("gravity", gravity),
        ] {
            finite(what, v)?;
        }
        if gravity <= 0.0 {
            return Err(FigureError::invalid(format!(
                "gravity must be positive, got {gravity}"
            )));
        }
        if velocity[1] <= 0.0 {
            return Err(FigureError::invalid(format!(
                "takeoff v_z = {} m/s: the body does not leave the ground",
                velocity[1]
            )));
        }
        Ok(Flight { takeoff })
    }

    /// Flight time `2 v_z / g`, s.
    pub fn duration(&self) -> f64 {
        2.0 * self.takeoff.velocity[1] / self.takeoff.gravity
    }

    /// Jump distance `D = v_x * duration = 2 v_x v_z / g`, m.
    pub fn distance(&self) -> f64 {
        self.takeoff.velocity[0] * self.duration()
    }

    /// The CoM `s` seconds after takeoff, m.
    pub fn com_at(&self, s: f64) -> Point {
        let Takeoff {
            com,
            velocity,
            gravity,
            ..
        } = self.takeoff;
        [
            com[0] + velocity[0] * s,
            com[1] + velocity[1] * s - 0.5 * gravity * s * s,
        ]
    }

    /// The pitch `s` seconds after takeoff, rad (positive nose-down).
    pub fn pitch_at(&self, s: f64) -> f64 {
        self.takeoff.pitch + self.takeoff.pitch_rate * s
    }

    /// Where a point fixed to the body, at `p` at takeoff, is `s` seconds later: translated with
    /// the CoM and turned by the pitch change (nose-down positive, i.e. clockwise with `x` right
    /// and `z` up).
    pub fn carry(&self, p: Point, s: f64) -> Point {
        let c0 = self.takeoff.com;
        let c = self.com_at(s);
        let (sn, cs) = (self.takeoff.pitch_rate * s).sin_cos();
        let (rx, rz) = (p[0] - c0[0], p[1] - c0[1]);
        [c[0] + cs * rx + sn * rz, c[1] - sn * rx + cs * rz]
    }

    /// The whole frame `frame` (the takeoff pose) moved `s` seconds into the flight.
    pub fn carry_frame(&self, frame: &StickFrame, s: f64) -> StickFrame {
        frame.map(self.takeoff.t + s, |p| self.carry(p, s))
    }
}

/// One model's jump.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpSequence {
    /// The model's name as shown, e.g. `"rigid"`, `"hybrid"`.
    pub label: String,
    /// The poses at the nodes of the takeoff, time increasing; the last one is the takeoff pose.
    pub frames: Vec<StickFrame>,
    /// The takeoff state.
    pub takeoff: Takeoff,
}

/// How many stick figures to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SequenceOptions {
    /// Draw every `takeoff_stride`-th takeoff frame (the last one always).
    pub takeoff_stride: usize,
    /// Number of stick figures in the flight, after takeoff, the last at landing.
    pub flight_frames: usize,
}

impl Default for SequenceOptions {
    /// Every 5th node (0.1 s at `T_s = 0.02 s`) and 5 figures in flight.
    fn default() -> Self {
        SequenceOptions {
            takeoff_stride: 5,
            flight_frames: 5,
        }
    }
}

/// What one panel draws, in world coordinates.
struct Drawn<'a> {
    seq: &'a JumpSequence,
    takeoff: Vec<&'a StickFrame>,
    flight: Vec<StickFrame>,
    com_path: Vec<Point>,
    distance: f64,
    start_x: f64,
}

fn prepare<'a>(seq: &'a JumpSequence, opt: &SequenceOptions) -> Result<Drawn<'a>, FigureError> {
    let last = seq
        .frames
        .last()
        .ok_or_else(|| FigureError::invalid(format!("{}: no takeoff frames", seq.label)))?;
    for (k, f) in seq.frames.iter().enumerate() {
        finite(&format!("{} frame {k} time", seq.label), f.t)?;
        if k > 0 && f.t <= seq.frames[k - 1].t {
            return Err(FigureError::invalid(format!(
                "{}: frame times must increase (frame {k} at {} s)",
                seq.label, f.t
            )));
        }
        for (name, p) in f.points() {
            finite(&format!("{} frame {k} {name} x", seq.label), p[0])?;
            finite(&format!("{} frame {k} {name} z", seq.label), p[1])?;
        }
    }
    let flight = Flight::new(seq.takeoff)?;
    let stride = opt.takeoff_stride.max(1);
    let n = seq.frames.len();
    let takeoff: Vec<&StickFrame> = (0..n)
        .filter(|k| k % stride == 0 || *k == n - 1)
        .map(|k| &seq.frames[k])
        .collect();
    let tf = flight.duration();
    let m = opt.flight_frames;
    let flight_frames = (1..=m)
        .map(|k| flight.carry_frame(last, tf * k as f64 / m as f64))
        .collect();
    const PATH: usize = 60;
    let com_path = (0..=PATH)
        .map(|k| flight.com_at(tf * k as f64 / PATH as f64))
        .collect();
    Ok(Drawn {
        seq,
        takeoff,
        flight: flight_frames,
        com_path,
        distance: flight.distance(),
        start_x: seq.takeoff.com[0],
    })
}

/// Draws the sequences one above the other: `<stem>.svg/.png` and `<stem>.csv` with columns
/// `row,model,t,point,x,z`: rows `takeoff` and `flight` (each drawn stick figure's points),
/// `com_path` (the drawn flight parabola), `ground` and `distance` (the annotation's ends).
pub fn jump_sequence(
    stem: &Path,
    sequences: &[JumpSequence],
    options: &SequenceOptions,
) -> Result<FigureFiles, FigureError> {
    if sequences.is_empty() {
        return Err(FigureError::invalid("no jump sequence to draw"));
    }
    let drawn: Vec<Drawn> = sequences
        .iter()
        .map(|s| prepare(s, options))
        .collect::<Result<_, _>>()?;

    // One horizontal range for all panels; each panel's vertical range fits its own content.
    let mut all: Vec<Point> = Vec::new();
    for d in &drawn {
        all.extend(
            d.takeoff
                .iter()
                .flat_map(|f| f.points().into_iter().map(|(_, p)| p)),
        );
        all.extend(
            d.flight
                .iter()
                .flat_map(|f| f.points().into_iter().map(|(_, p)| p)),
        );
        all.extend(d.com_path.iter().copied());
    }
    let x_lo = all.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min) - 0.2;
    let x_hi = all.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max) + 0.2;
    // Below the ground: room for the distance annotation.
    let z_lo = all.iter().map(|p| p[1]).fold(0.0, f64::min) - 0.3;
    let z_hi = all.iter().map(|p| p[1]).fold(f64::NEG_INFINITY, f64::max) + 0.15;

    const WIDTH: u32 = 1400;
    const MARGIN: u32 = 10;
    const Y_LABELS: u32 = 60;
    const X_LABELS: u32 = 45;
    const TITLE: u32 = 34;
    let plot_w = (WIDTH - 2 * MARGIN - Y_LABELS) as f64;
    let plot_h = (plot_w * (z_hi - z_lo) / (x_hi - x_lo))
        .ceil()
        .clamp(40.0, 4000.0);
    let panel_h = plot_h as u32 + 2 * MARGIN + X_LABELS + TITLE;
    let size = (WIDTH, panel_h * drawn.len() as u32);

    let (svg, png) = write_figure(stem, size, |root| {
        let panels = root.split_evenly((drawn.len(), 1));
        for (k, (d, area)) in drawn.iter().zip(&panels).enumerate() {
            draw_panel(area, d, k, (x_lo, x_hi), (z_lo, z_hi))?;
        }
        Ok(())
    })?;

    let header: Vec<String> = ["row", "model", "t", "point", "x", "z"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Vec::new();
    let mut push = |row: &str, model: &str, t: Option<f64>, point: &str, p: Point| {
        rows.push(vec![
            Field::from(row),
            Field::from(model),
            Field::opt(t),
            Field::from(point),
            p[0].into(),
            p[1].into(),
        ]);
    };
    for d in &drawn {
        let model = d.seq.label.as_str();
        for f in &d.takeoff {
            for (name, p) in f.points() {
                push("takeoff", model, Some(f.t), &name, p);
            }
        }
        for f in &d.flight {
            for (name, p) in f.points() {
                push("flight", model, Some(f.t), &name, p);
            }
        }
        let tf = d.com_path.len() - 1;
        let dt = Flight::new(d.seq.takeoff)?.duration() / tf as f64;
        for (k, p) in d.com_path.iter().enumerate() {
            push(
                "com_path",
                model,
                Some(d.seq.takeoff.t + k as f64 * dt),
                "com",
                *p,
            );
        }
        push("distance", model, None, "start", [d.start_x, 0.0]);
        push(
            "distance",
            model,
            None,
            "end",
            [d.start_x + d.distance, 0.0],
        );
    }
    push("ground", "", None, "from", [x_lo, 0.0]);
    push("ground", "", None, "to", [x_hi, 0.0]);
    let csv = write_csv(stem, &header, &rows)?;
    Ok(FigureFiles { svg, png, csv })
}

/// `z` range of the same metres per pixel as `x` on a plotting area of `w` x `h` pixels,
/// centred on the data's `z` range. plotters maps a range onto `pixels - 1` pixel steps.
pub(crate) fn equal_scale_z(x: (f64, f64), z: (f64, f64), w: u32, h: u32) -> (f64, f64) {
    let per_px = (x.1 - x.0) / (w.max(2) - 1) as f64;
    let span = per_px * (h.max(2) - 1) as f64;
    let mid = 0.5 * (z.0 + z.1);
    (mid - 0.5 * span, mid + 0.5 * span)
}

fn draw_panel(
    area: &Area,
    d: &Drawn,
    index: usize,
    x: (f64, f64),
    z: (f64, f64),
) -> Result<(), FigureError> {
    let title = format!("{}: D = {} m", d.seq.label, tick(d.distance));
    let (head, body) = area.split_vertically(34);
    head.draw_text(&title, &title_font(), (70, 8))?;
    // Measure the plotting area, then pick the z range with the same scale as x.
    let measure = |zr: (f64, f64)| {
        ChartBuilder::on(&body)
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x.0..x.1, zr.0..zr.1)
    };
    let (px, py) = measure(z)?.plotting_area().get_pixel_range();
    let zr = equal_scale_z(x, z, (px.end - px.start) as u32, (py.end - py.start) as u32);
    let mut chart = measure(zr)?;
    style_axes(
        chart
            .configure_mesh()
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v)),
        "x [m]",
        "z [m]",
    )
    .draw()?;

    // Ground.
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(x.0, 0.0), (x.1, 0.0)],
        GROUND.stroke_width(2),
    )))?;

    let base = series_color(index);
    let n = d.takeoff.len().max(1);
    for (k, f) in d.takeoff.iter().enumerate() {
        // Early frames pale, the takeoff pose in full colour.
        let alpha = 0.25 + 0.75 * (k + 1) as f64 / n as f64;
        draw_stick(&mut chart, f, base.mix(alpha))?;
    }
    for f in &d.flight {
        draw_stick(&mut chart, f, base.mix(0.55))?;
    }
    chart.draw_series(DashedLineSeries::new(
        d.com_path.iter().map(|p| (p[0], p[1])),
        6,
        4,
        BLACK.stroke_width(1),
    ))?;
    let ends = [d.com_path[0], d.com_path[d.com_path.len() - 1]];
    chart.draw_series(
        ends.iter()
            .map(|p| Circle::new((p[0], p[1]), 4, BLACK.filled())),
    )?;

    // Distance annotation below the ground: |<--- D = ... m --->|.
    let za = -0.15;
    let (xa, xb) = (d.start_x, d.start_x + d.distance);
    let dim = BLACK.stroke_width(1);
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(xa, za), (xb, za)],
        dim,
    )))?;
    for xe in [xa, xb] {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(xe, za - 0.06), (xe, 0.0)],
            dim,
        )))?;
    }
    chart.draw_series(std::iter::once(
        EmptyElement::at((0.5 * (xa + xb), za))
            + Text::new(
                format!("D = {} m", tick(d.distance)),
                (-45, -20),
                label_font().color(&BLACK),
            ),
    ))?;
    Ok(())
}

/// The chart type of a panel: metres on both axes.
type Chart<'a, 'b> = ChartContext<'a, Canvas<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn draw_stick(chart: &mut Chart, f: &StickFrame, colour: RGBAColor) -> Result<(), FigureError> {
    let xy = |p: Point| (p[0], p[1]);
    let leg = colour.stroke_width(2);
    for chain in [[f.hip_f, f.knee_f, f.foot_f], [f.hip_h, f.knee_h, f.foot_h]] {
        chart.draw_series(std::iter::once(PathElement::new(
            chain.map(xy).to_vec(),
            leg,
        )))?;
    }
    let torso = colour.stroke_width(5);
    for seg in &f.torso {
        chart.draw_series(std::iter::once(PathElement::new(
            seg.map(xy).to_vec(),
            torso,
        )))?;
    }
    for w in f.torso.windows(2) {
        let spring: Vec<(f64, f64)> = zigzag(w[0][1], w[1][0], 6, 0.03)
            .into_iter()
            .map(xy)
            .collect();
        chart.draw_series(std::iter::once(PathElement::new(
            spring,
            colour.stroke_width(1),
        )))?;
    }
    Ok(())
}

/// A zigzag spring from `a` to `b` with `teeth` teeth of half-height `amp` (m).
fn zigzag(a: Point, b: Point, teeth: usize, amp: f64) -> Vec<Point> {
    let (dx, dz) = (b[0] - a[0], b[1] - a[1]);
    let len = (dx * dx + dz * dz).sqrt();
    if len == 0.0 {
        return vec![a, b];
    }
    let (nx, nz) = (-dz / len, dx / len);
    let mut p = vec![a];
    let m = 2 * teeth;
    for k in 1..m {
        let s = k as f64 / m as f64;
        let side = if k % 2 == 1 { amp } else { -amp };
        p.push([a[0] + s * dx + side * nx, a[1] + s * dz + side * nz]);
    }
    p.push(b);
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn takeoff() -> Takeoff {
        // Symmetric flight: thetadot = -g theta / v_z.
        let (vz, theta) = (3.0, -0.2);
        Takeoff {
            t: 1.0,
            com: [0.5, 0.4],
            velocity: [3.5, vz],
            pitch: theta,
            pitch_rate: -9.81 * theta / vz,
            gravity: 9.81,
        }
    }

    #[test]
    fn flight_lands_at_the_distance_and_at_minus_theta() {
        let f = Flight::new(takeoff()).unwrap();
        let tf = f.duration();
        assert!((f.distance() - 2.0 * 3.5 * 3.0 / 9.81).abs() < 1e-12);
        let land = f.com_at(tf);
        assert!((land[0] - (0.5 + f.distance())).abs() < 1e-12);
        assert!((land[1] - 0.4).abs() < 1e-12, "lands at takeoff height");
        assert!((f.pitch_at(tf) - 0.2).abs() < 1e-12, "lands at -theta");
    }

    #[test]
    fn carried_points_keep_their_distances_and_turn_nose_down() {
        let f = Flight::new(takeoff()).unwrap();
        let tk = takeoff();
        // A point on the body axis ahead of the CoM: e(theta) = (cos theta, -sin theta).
        let e = [tk.pitch.cos(), -tk.pitch.sin()];
        let p = [tk.com[0] + 0.4 * e[0], tk.com[1] + 0.4 * e[1]];
        for s in [0.1, 0.3, f.duration()] {
            let q = f.carry(p, s);
            let c = f.com_at(s);
            let th = f.pitch_at(s);
            assert!((q[0] - (c[0] + 0.4 * th.cos())).abs() < 1e-12);
            assert!((q[1] - (c[1] - 0.4 * th.sin())).abs() < 1e-12);
        }
    }

    #[test]
    fn no_upward_velocity_is_no_flight() {
        let t = Takeoff {
            velocity: [2.0, 0.0],
            ..takeoff()
        };
        assert!(Flight::new(t)
            .unwrap_err()
            .to_string()
            .contains("does not leave the ground"));
        let t = Takeoff {
            gravity: 0.0,
            ..takeoff()
        };
        assert!(Flight::new(t).is_err());
    }

    #[test]
    fn equal_scale_z_matches_metres_per_pixel() {
        let (x, w, h) = ((-0.5, 5.5), 1301u32, 301u32);
        let z = equal_scale_z(x, (-0.3, 1.0), w, h);
        let mx = (x.1 - x.0) / (w - 1) as f64;
        let mz = (z.1 - z.0) / (h - 1) as f64;
        assert!((mx - mz).abs() < 1e-15);
        assert!((0.5 * (z.0 + z.1) - 0.35).abs() < 1e-12);
    }
}
