//! Energy consumption during takeoff (the paper's Fig. 2): per joint, the motor torque
//! magnitude `|tau|` (left column) and the joint power `tau * qdot` (right column) over time,
//! every compared model in the same panel, with vertical markers at the events (`T_1` fore
//! foot liftoff; the spine's release `T_3` and lock `T_4`).
//!
//! Torques and joint speeds are held constant over an interval in the transcription, so both
//! quantities are drawn as steps over their interval.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{write_figure, Area};
use super::style::{
    finite, increasing, label_font, note_font, padded, series_color, style_axes, tick, title_font,
};
use super::table::{write_csv, Field};
use super::{FigureError, FigureFiles};

/// The joints in the order of `q = [q_1, q_2, q_3, q_4]`.
pub const JOINT_NAMES: [&str; 4] = ["fore_hip", "fore_knee", "hind_hip", "hind_knee"];

/// An instant marked on every panel, e.g. `T_1` (fore foot liftoff), `T_3` (spine release).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Shown beside the marker, e.g. `"T_1"`.
    pub label: String,
    /// Time, s.
    pub t: f64,
}

/// One model's joint torques and powers over the takeoff's intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSeries {
    /// The model's name as shown, e.g. `"rigid"`, `"hybrid"`.
    pub label: String,
    /// Node times `t_0 < t_1 < ... < t_N`, s; interval `k` is `[t_k, t_{k+1})`.
    pub node_times: Vec<f64>,
    /// Motor torque `tau` of each joint ([`JOINT_NAMES`] order) on each interval, N m
    /// (`node_times.len() - 1` entries). The figure draws `|tau|`.
    pub torque: Vec<[f64; 4]>,
    /// Joint power `tau * qdot` on each interval, W (same length as `torque`).
    pub power: Vec<[f64; 4]>,
    /// This model's events (drawn in its colour).
    pub events: Vec<Event>,
}

impl JointSeries {
    fn validate(&self) -> Result<(), FigureError> {
        let who = &self.label;
        increasing(&format!("{who}: node times"), &self.node_times, 2)?;
        let n = self.node_times.len() - 1;
        for (what, v) in [("torque", &self.torque), ("power", &self.power)] {
            if v.len() != n {
                return Err(FigureError::invalid(format!(
                    "{who}: {} {what} intervals for {} node times (expected {n})",
                    v.len(),
                    n + 1
                )));
            }
            for (k, row) in v.iter().enumerate() {
                for (j, x) in row.iter().enumerate() {
                    finite(
                        &format!("{who}: {what} of {} on interval {k}", JOINT_NAMES[j]),
                        *x,
                    )?;
                }
            }
        }
        for e in &self.events {
            finite(&format!("{who}: event {}", e.label), e.t)?;
        }
        Ok(())
    }
}

/// The step curve of `values` over `node_times`.
fn steps(node_times: &[f64], values: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    for (k, v) in values.enumerate() {
        pts.push((node_times[k], v));
        pts.push((node_times[k + 1], v));
    }
    pts
}

/// Draws the 4 x 2 panels: `<stem>.svg/.png` and `<stem>.csv` with columns
/// `row,model,label,t_start,t_end,value`: rows `abs_torque` (N m) and `power` (W) per joint
/// (`label` = the joint) and interval, and `event` rows (`label` = the event, `t_start` =
/// `t_end` = its time).
pub fn energy(stem: &Path, series: &[JointSeries]) -> Result<FigureFiles, FigureError> {
    if series.is_empty() {
        return Err(FigureError::invalid("no joint series to draw"));
    }
    for s in series {
        s.validate()?;
    }
    let t_lo = series
        .iter()
        .map(|s| s.node_times[0])
        .fold(f64::INFINITY, f64::min);
    let t_hi = series
        .iter()
        .map(|s| s.node_times[s.node_times.len() - 1])
        .fold(f64::NEG_INFINITY, f64::max);

    let (svg, png) = write_figure(stem, (1400, 1340), |root| {
        let (head, body) = root.split_vertically(40);
        draw_legend(&head, series)?;
        let panels = body.split_evenly((4, 2));
        for j in 0..4 {
            draw_panel(&panels[2 * j], series, j, Quantity::Torque, (t_lo, t_hi))?;
            draw_panel(&panels[2 * j + 1], series, j, Quantity::Power, (t_lo, t_hi))?;
        }
        Ok(())
    })?;

    let header: Vec<String> = ["row", "model", "label", "t_start", "t_end", "value"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut rows = Vec::new();
    for s in series {
        for (row, data, abs) in [("abs_torque", &s.torque, true), ("power", &s.power, false)] {
            for (j, joint) in JOINT_NAMES.iter().enumerate() {
                for (k, v) in data.iter().enumerate() {
                    let v = if abs { v[j].abs() } else { v[j] };
                    rows.push(vec![
                        Field::from(row),
                        Field::from(s.label.as_str()),
                        Field::from(*joint),
                        s.node_times[k].into(),
                        s.node_times[k + 1].into(),
                        v.into(),
                    ]);
                }
            }
        }
        for e in &s.events {
            rows.push(vec![
                Field::from("event"),
                Field::from(s.label.as_str()),
                Field::from(e.label.as_str()),
                e.t.into(),
                e.t.into(),
                Field::Empty,
            ]);
        }
    }
    let csv = write_csv(stem, &header, &rows)?;
    Ok(FigureFiles { svg, png, csv })
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Quantity {
    Torque,
    Power,
}

fn draw_panel(
    area: &Area,
    series: &[JointSeries],
    joint: usize,
    q: Quantity,
    t: (f64, f64),
) -> Result<(), FigureError> {
    let value = |s: &JointSeries, k: usize| match q {
        Quantity::Torque => s.torque[k][joint].abs(),
        Quantity::Power => s.power[k][joint],
    };
    let all = series
        .iter()
        .flat_map(|s| (0..s.torque.len()).map(move |k| value(s, k)));
    let (lo, hi) = all.fold((0.0f64, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    let (y_lo, y_hi) = padded(lo, hi, 0.05);
    let y_lo = if q == Quantity::Torque { 0.0 } else { y_lo };
    let (name, unit) = match q {
        Quantity::Torque => ("|tau|", "N m"),
        Quantity::Power => ("power", "W"),
    };
    let title = format!("{} {name}", JOINT_NAMES[joint].replace('_', " "));
    let mut chart = ChartBuilder::on(area)
        .caption(title, title_font())
        .margin(8)
        .x_label_area_size(38)
        .y_label_area_size(65)
        .build_cartesian_2d(t.0..t.1, y_lo..y_hi)?;
    style_axes(
        chart
            .configure_mesh()
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v)),
        "t [s]",
        &format!("{name} [{unit}]"),
    )
    .draw()?;

    if q == Quantity::Power && y_lo < 0.0 {
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(t.0, 0.0), (t.1, 0.0)],
            BLACK.stroke_width(1),
        )))?;
    }
    for (m, s) in series.iter().enumerate() {
        let colour = series_color(m);
        chart
            .draw_series(LineSeries::new(
                steps(&s.node_times, (0..s.torque.len()).map(|k| value(s, k))),
                colour.stroke_width(2),
            ))?
            .label(s.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        for e in &s.events {
            chart.draw_series(DashedLineSeries::new(
                [(e.t, y_lo), (e.t, y_hi)],
                6,
                4,
                colour.stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(
                EmptyElement::at((e.t, y_hi))
                    + Text::new(
                        e.label.clone(),
                        (3, 2 + 14 * m as i32),
                        note_font().color(&colour),
                    ),
            ))?;
        }
    }
    Ok(())
}

/// One legend for the whole figure: each model's colour and name, and what the dashed lines
/// are.
fn draw_legend(area: &Area, series: &[JointSeries]) -> Result<(), FigureError> {
    let font = title_font();
    let mut x = 80;
    for (m, s) in series.iter().enumerate() {
        let colour = series_color(m);
        area.draw(&PathElement::new(
            vec![(x, 20), (x + 30, 20)],
            colour.stroke_width(3),
        ))?;
        area.draw_text(&s.label, &font.color(&colour), (x + 38, 14))?;
        x += 60 + area.estimate_text_size(&s.label, &font)?.0 as i32;
    }
    let note = "dashed lines: events, in their model's colour";
    area.draw_text(note, &label_font().color(&BLACK), (x + 20, 17))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_hold_each_value_over_its_interval() {
        let p = steps(&[0.0, 0.02, 0.04], [1.0, -2.0].into_iter());
        assert_eq!(p, vec![(0.0, 1.0), (0.02, 1.0), (0.02, -2.0), (0.04, -2.0)]);
    }

    #[test]
    fn mismatched_lengths_are_refused() {
        let s = JointSeries {
            label: "rigid".into(),
            node_times: vec![0.0, 0.02, 0.04],
            torque: vec![[1.0; 4]; 2],
            power: vec![[1.0; 4]; 3],
            events: vec![],
        };
        let e = s.validate().unwrap_err().to_string();
        assert!(e.contains("3 power intervals for 3 node times"), "{e}");
    }
}
