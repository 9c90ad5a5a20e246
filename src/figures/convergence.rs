//! A solve's convergence: the objective (top, linear scale) and the primal and dual
//! infeasibilities `inf_pr`, `inf_du` (bottom, log scale) per iteration, as in IPOPT's log.
//! Iterations of the feasibility restoration phase are shaded.
//!
//! A log scale cannot show zero: an infeasibility of exactly 0 is drawn at the panel's floor
//! (a tenth of the smallest positive value drawn, or 1e-16 when there is none); the CSV keeps
//! the exact value.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{write_figure, Area};
use super::style::{finite, padded, series_color, style_axes, style_legend, tick, title_font};
use super::table::{write_csv, Field};
use super::{FigureError, FigureFiles};

/// One iteration of a solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConvergencePoint {
    /// Iteration number (0 = the start point).
    pub iter: usize,
    /// Objective value `f(x)` (the jump's objective is `-v_cx v_cz`, m^2/s^2).
    pub objective: f64,
    /// Primal infeasibility (max-norm of the constraint violation), >= 0.
    pub inf_pr: f64,
    /// Dual infeasibility (max-norm of the Lagrangian's gradient), >= 0.
    pub inf_du: f64,
    /// Whether the iteration belongs to the feasibility restoration phase.
    pub restoration: bool,
}

impl From<&solver::IterationLog> for ConvergencePoint {
    fn from(l: &solver::IterationLog) -> ConvergencePoint {
        ConvergencePoint {
            iter: l.iter,
            objective: l.objective,
            inf_pr: l.inf_pr,
            inf_du: l.inf_du,
            restoration: l.restoration,
        }
    }
}

fn validate(points: &[ConvergencePoint]) -> Result<(), FigureError> {
    if points.is_empty() {
        return Err(FigureError::invalid("no iterations to draw"));
    }
    for (k, p) in points.iter().enumerate() {
        finite(&format!("objective at iteration {}", p.iter), p.objective)?;
        for (what, v) in [("inf_pr", p.inf_pr), ("inf_du", p.inf_du)] {
            finite(&format!("{what} at iteration {}", p.iter), v)?;
            if v < 0.0 {
                return Err(FigureError::invalid(format!(
                    "{what} at iteration {} is {v}: an infeasibility is a norm, never negative",
                    p.iter
                )));
            }
        }
        if k > 0 && p.iter <= points[k - 1].iter {
            return Err(FigureError::invalid(format!(
                "iteration numbers must increase: {} follows {}",
                p.iter,
                points[k - 1].iter
            )));
        }
    }
    Ok(())
}

/// Draws the convergence of one solve titled `title`: `<stem>.svg/.png` and `<stem>.csv` with
/// columns `iter,objective,inf_pr,inf_du,restoration` (one row per iteration).
pub fn convergence(
    stem: &Path,
    title: &str,
    points: &[ConvergencePoint],
) -> Result<FigureFiles, FigureError> {
    validate(points)?;
    let title = if points.iter().any(|p| p.restoration) {
        format!("{title} (shaded: restoration phase)")
    } else {
        title.to_string()
    };
    let (svg, png) = write_figure(stem, (1000, 800), |root| {
        let root = root.titled(&title, title_font())?;
        let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 as i32 / 2);
        draw_objective(&top, points)?;
        draw_infeasibility(&bottom, points)
    })?;
    let header: Vec<String> = ["iter", "objective", "inf_pr", "inf_du", "restoration"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<Field>> = points
        .iter()
        .map(|p| {
            vec![
                Field::Int(p.iter),
                p.objective.into(),
                p.inf_pr.into(),
                p.inf_du.into(),
                Field::from(if p.restoration { "true" } else { "false" }),
            ]
        })
        .collect();
    let csv = write_csv(stem, &header, &rows)?;
    Ok(FigureFiles { svg, png, csv })
}

fn iter_range(points: &[ConvergencePoint]) -> (f64, f64) {
    let (a, b) = (points[0].iter as f64, points[points.len() - 1].iter as f64);
    if b > a {
        (a, b)
    } else {
        (a - 0.5, a + 0.5)
    }
}

fn draw_objective(area: &Area, points: &[ConvergencePoint]) -> Result<(), FigureError> {
    let lo = points
        .iter()
        .map(|p| p.objective)
        .fold(f64::INFINITY, f64::min);
    let hi = points
        .iter()
        .map(|p| p.objective)
        .fold(f64::NEG_INFINITY, f64::max);
    let (y_lo, y_hi) = padded(lo, hi, 0.05);
    let (x_lo, x_hi) = iter_range(points);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
    style_axes(
        chart
            .configure_mesh()
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v)),
        "iteration",
        "objective",
    )
    .draw()?;
    shade_restoration(&mut chart, points, (y_lo, y_hi))?;
    let c = series_color(0);
    chart.draw_series(LineSeries::new(
        points.iter().map(|p| (p.iter as f64, p.objective)),
        c.stroke_width(2),
    ))?;
    chart.draw_series(
        points
            .iter()
            .map(|p| Circle::new((p.iter as f64, p.objective), 2, c.filled())),
    )?;
    Ok(())
}

fn shade_restoration<Y: Ranged<ValueType = f64>>(
    chart: &mut ChartContext<
        '_,
        super::Canvas<'_>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, Y>,
    >,
    points: &[ConvergencePoint],
    (y_lo, y_hi): (f64, f64),
) -> Result<(), FigureError> {
    let shade = RGBColor(255, 235, 200).filled();
    chart.draw_series(points.iter().filter(|p| p.restoration).map(|p| {
        let x = p.iter as f64;
        Rectangle::new([(x - 0.5, y_lo), (x + 0.5, y_hi)], shade)
    }))?;
    Ok(())
}

fn draw_infeasibility(area: &Area, points: &[ConvergencePoint]) -> Result<(), FigureError> {
    let positive = points
        .iter()
        .flat_map(|p| [p.inf_pr, p.inf_du])
        .filter(|v| *v > 0.0);
    let min_pos = positive.clone().fold(f64::INFINITY, f64::min);
    let max_pos = positive.fold(f64::NEG_INFINITY, f64::max);
    let floor = if min_pos.is_finite() {
        min_pos / 10.0
    } else {
        1e-16
    };
    let top = if max_pos.is_finite() {
        max_pos * 3.0
    } else {
        1.0
    };
    let (x_lo, x_hi) = iter_range(points);
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(75)
        .build_cartesian_2d(x_lo..x_hi, (floor..top).log_scale())?;
    style_axes(
        chart
            .configure_mesh()
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| format!("{v:.0e}")),
        "iteration",
        "infeasibility",
    )
    .draw()?;
    shade_restoration(&mut chart, points, (floor, top))?;
    let clamp = |v: f64| v.max(floor);
    for (k, (name, get)) in [
        (
            "inf_pr",
            (|p: &ConvergencePoint| p.inf_pr) as fn(&ConvergencePoint) -> f64,
        ),
        ("inf_du", |p: &ConvergencePoint| p.inf_du),
    ]
    .into_iter()
    .enumerate()
    {
        let c = series_color(k);
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.iter as f64, clamp(get(p)))),
                c.stroke_width(2),
            ))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    style_legend(&mut chart.configure_series_labels()).draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(iter: usize, inf_pr: f64) -> ConvergencePoint {
        ConvergencePoint {
            iter,
            objective: -1.0,
            inf_pr,
            inf_du: 1.0,
            restoration: false,
        }
    }

    #[test]
    fn bad_logs_are_refused() {
        assert!(validate(&[]).is_err());
        assert!(validate(&[p(0, -1.0)])
            .unwrap_err()
            .to_string()
            .contains("never negative"));
        assert!(validate(&[p(0, f64::NAN)]).is_err());
        assert!(validate(&[p(1, 1.0), p(1, 0.5)])
            .unwrap_err()
            .to_string()
            .contains("increase"));
        assert!(validate(&[p(0, 1.0), p(1, 0.0)]).is_ok());
    }
}
