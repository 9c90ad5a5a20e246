//! Maps of a quantity over the spring parameters `(k_s, l_rest)`: the paper's Fig. 4.
//!
//! Each grid point is drawn as a cell coloured by its value (viridis, with a colour bar), with
//! iso-lines at round levels over it (marching squares, [`super::isolines`]); a failed point is
//! a grey cell with a black cross, and the co-optimized spring `(k_s*, l_rest*)`, when known, a
//! red star.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::{write_figure, Area};
use super::isolines::isolines;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::style::{finite, increasing, label_font, note_font, tick, title_font};
use super::table::{write_csv, Field};
use super::{FigureError, FigureFiles};

/// A quantity sampled on the sweep's regular grid of springs.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Spring stiffnesses `k_s` in N/m, strictly increasing (the horizontal axis).
    pub k_s: Vec<f64>,
    /// Spring rest lengths `l_rest` in m, strictly increasing (the vertical axis).
    pub l_rest: Vec<f64>,
    /// Row-major by `l_rest`: `values[j * k_s.len() + i]` belongs to `(k_s[i], l_rest[j])`;
    /// `None` where the solve failed.
    pub values: Vec<Option<f64>>,
    /// The quantity's symbol, e.g. `"D"`, `"E_m"`, `"B"`, `"CVR"` (also its CSV column name).
    pub label: String,
    /// Its unit, e.g. `"m"`, `"J"`, `"m/J"`, `"%"`; empty for a pure number.
    pub unit: String,
}

impl Grid {
    /// The value at `(k_s[i], l_rest[j])`.
    pub fn at(&self, i: usize, j: usize) -> Option<f64> {
        self.values[j * self.k_s.len() + i]
    }

    fn validate(&self) -> Result<(), FigureError> {
        let what = |s: &str| format!("grid {:?}: {s}", self.label);
        if self.label.trim().is_empty() {
            return Err(FigureError::invalid(
                "a grid needs a label (its quantity's symbol)",
            ));
        }
        increasing(&what("k_s"), &self.k_s, 2)?;
        increasing(&what("l_rest"), &self.l_rest, 2)?;
        let n = self.k_s.len() * self.l_rest.len();
        if self.values.len() != n {
            return Err(FigureError::invalid(what(&format!(
                "{} values for {} x {} = {n} grid points",
                self.values.len(),
                self.k_s.len(),
                self.l_rest.len()
            ))));
        }
        for (p, v) in self.values.iter().enumerate() {
            if let Some(v) = v {
                finite(&what(&format!("value {p}")), *v)?;
            }
        }
        if self.values.iter().all(Option::is_none) {
            return Err(FigureError::invalid(what(
                "every grid point failed: nothing to draw",
            )));
        }
        Ok(())
    }

    fn axis_title(&self) -> String {
        if self.unit.is_empty() {
            self.label.clone()
        } else {
            format!("{} [{}]", self.label, self.unit)
        }
    }
}

/// The co-optimized spring, marked on the maps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Optimum {
    /// `k_s*` in N/m.
    pub k_s: f64,
    /// `l_rest*` in m.
    pub l_rest: f64,
}

/// One map: `<stem>.svg/.png` and `<stem>.csv` with columns `row,k_s,l_rest,<label>`, one
/// `grid` row per grid point (row-major as in [`Grid::values`], empty value where failed) and
/// an `optimum` row when `optimum` is given.
pub fn contour_map(
    stem: &Path,
    grid: &Grid,
    optimum: Option<Optimum>,
) -> Result<FigureFiles, FigureError> {
    contour_panels(stem, std::slice::from_ref(grid), optimum)
}

/// Several maps over the same grid in one figure (two per row, as the paper's Fig. 4 with
/// `D, E_m, B, CVR`). The CSV has columns `row,k_s,l_rest,<label 1>,<label 2>,...`.
pub fn contour_panels(
    stem: &Path,
    grids: &[Grid],
    optimum: Option<Optimum>,
) -> Result<FigureFiles, FigureError> {
    let first = grids
        .first()
        .ok_or_else(|| FigureError::invalid("no grid to draw"))?;
    for g in grids {
        g.validate()?;
        if g.k_s != first.k_s || g.l_rest != first.l_rest {
            return Err(FigureError::invalid(format!(
                "grids {:?} and {:?} are sampled at different springs",
                first.label, g.label
            )));
        }
    }
    if let Some(o) = optimum {
        finite("k_s*", o.k_s)?;
        finite("l_rest*", o.l_rest)?;
    }

    let cols = grids.len().min(2);
    let rows = grids.len().div_ceil(2);
    let size = (660 * cols as u32, 500 * rows as u32);
    let (svg, png) = write_figure(stem, size, |root| {
        let panels = root.split_evenly((rows, cols));
        for (g, area) in grids.iter().zip(&panels) {
            draw_map(area, g, optimum)?;
        }
        Ok(())
    })?;

    let mut header: Vec<String> = vec!["row".into(), "k_s".into(), "l_rest".into()];
    header.extend(grids.iter().map(|g| g.label.clone()));
    let mut records = Vec::new();
    for (j, &l) in first.l_rest.iter().enumerate() {
        for (i, &k) in first.k_s.iter().enumerate() {
            let mut r = vec![Field::from("grid"), k.into(), l.into()];
            r.extend(grids.iter().map(|g| Field::opt(g.at(i, j))));
            records.push(r);
        }
    }
    if let Some(o) = optimum {
        let mut r = vec![Field::from("optimum"), o.k_s.into(), o.l_rest.into()];
        r.extend(grids.iter().map(|_| Field::Empty));
        records.push(r);
    }
    let csv = write_csv(stem, &header, &records)?;
    Ok(FigureFiles { svg, png, csv })
}

/// Cell boundaries around the samples `v`: midpoints between neighbours, half a spacing beyond
/// the ends.
fn cell_edges(v: &[f64]) -> Vec<f64> {
    let n = v.len();
    let mut e = Vec::with_capacity(n + 1);
    e.push(v[0] - 0.5 * (v[1] - v[0]));
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
    e
}

/// About `target` round levels strictly inside `(lo, hi)`: multiples of 1, 2, 2.5 or 5 times a
/// power of ten.
pub(crate) fn nice_levels(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    if !lo.is_finite() || !hi.is_finite() || hi <= lo {
        return Vec::new();
    }
    let raw = (hi - lo) / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut levels = Vec::new();
    let mut k = (lo / step).floor() as i64;
    loop {
        let v = k as f64 * step;
        if v >= hi {
            break;
        }
        if v > lo {
            levels.push(v);
        }
        k += 1;
    }
    levels
}

fn draw_map(area: &Area, g: &Grid, optimum: Option<Optimum>) -> Result<(), FigureError> {
    let present: Vec<f64> = g.values.iter().flatten().copied().collect();
    let lo = present.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = present.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (c_lo, c_hi) = if hi > lo {
        (lo, hi)
    } else {
        super::style::padded(lo, hi, 0.0)
    };
    let colour = |v: f64| ViridisRGB::get_color_normalized(v, c_lo, c_hi);
    let levels = nice_levels(lo, hi, 8);
    let failed = g.values.iter().filter(|v| v.is_none()).count();

    let mut title = format!("{} over the spring parameters", g.axis_title());
    if failed > 0 {
        let s = if failed == 1 { "" } else { "s" };
        title.push_str(&format!(": {failed} failed point{s} (\u{d7})"));
    }
    let area = area.titled(&title, title_font())?;
    let (map_area, bar_area) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 100);

    let ke = cell_edges(&g.k_s);
    let le = cell_edges(&g.l_rest);
    let (x0, x1) = (ke[0], ke[ke.len() - 1]);
    let (y0, y1) = (le[0], le[le.len() - 1]);
    let mut chart = ChartBuilder::on(&map_area)
        .margin(8)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("k_s [N/m]")
        .y_desc("l_rest [m]")
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style(label_font())
        .axis_desc_style(label_font())
        .draw()?;

    let grey = RGBColor(200, 200, 200);
    let mut cells = Vec::with_capacity(g.values.len());
    for j in 0..g.l_rest.len() {
        for i in 0..g.k_s.len() {
            let fill = g.at(i, j).map_or(grey, colour);
            cells.push(Rectangle::new(
                [(ke[i], le[j]), (ke[i + 1], le[j + 1])],
                fill.filled(),
            ));
        }
    }
    chart.draw_series(cells)?;

    // Iso-lines, each level labelled once, at the middle of its longest line (in pixels).
    let mut labels = Vec::new();
    for &level in &levels {
        let lines = isolines(&g.k_s, &g.l_rest, &g.values, level);
        let pixel_length = |line: &Vec<(f64, f64)>| -> f64 {
            line.windows(2)
                .map(|w| {
                    let (a, b) = (chart.backend_coord(&w[0]), chart.backend_coord(&w[1]));
                    f64::from(a.0 - b.0).hypot(f64::from(a.1 - b.1))
                })
                .sum()
        };
        if let Some(longest) = lines
            .iter()
            .max_by(|a, b| pixel_length(a).total_cmp(&pixel_length(b)))
        {
            if pixel_length(longest) > 60.0 {
                labels.push((longest[longest.len() / 2], level));
            }
        }
        for line in lines {
            chart.draw_series(std::iter::once(PathElement::new(
                line,
                BLACK.stroke_width(1),
            )))?;
        }
    }
    let label_style = note_font()
        .color(&BLACK)
        .pos(Pos::new(HPos::Center, VPos::Center));
    for (at, level) in labels {
        let text = tick(level);
        let (w, h) = map_area.estimate_text_size(&text, &label_style)?;
        let (w, h) = (w as i32 / 2 + 2, h as i32 / 2 + 1);
        chart.draw_series(std::iter::once(
            EmptyElement::at(at)
                + Rectangle::new([(-w, -h), (w, h)], WHITE.mix(0.8).filled())
                + Text::new(text, (0, 0), label_style.clone()),
        ))?;
    }

    let mut crosses = Vec::new();
    for j in 0..g.l_rest.len() {
        for i in 0..g.k_s.len() {
            if g.at(i, j).is_none() {
                crosses.push(Cross::new(
                    (g.k_s[i], g.l_rest[j]),
                    5,
                    BLACK.stroke_width(2),
                ));
            }
        }
    }
    chart.draw_series(crosses)?;

    if let Some(o) = optimum {
        let star = star_points(9.0, 4.0);
        let at = (o.k_s, o.l_rest);
        chart.draw_series(std::iter::once(
            EmptyElement::at(at) + Polygon::new(star.clone(), RED.filled()),
        ))?;
        let mut outline = star;
        outline.push(outline[0]);
        chart.draw_series(std::iter::once(
            EmptyElement::at(at) + PathElement::new(outline, BLACK.stroke_width(1)),
        ))?;
        // The optimum's values, boxed in the plot's upper-left corner.
        let note = format!(
            "\u{2605} k_s* = {} N/m, l_rest* = {} m",
            tick(o.k_s),
            tick(o.l_rest)
        );
        let plot = chart.plotting_area().strip_coord_spec();
        let font = label_font().color(&BLACK);
        let (w, h) = plot.estimate_text_size(&note, &font)?;
        plot.draw(&Rectangle::new(
            [(4, 4), (w as i32 + 14, h as i32 + 12)],
            WHITE.mix(0.85).filled(),
        ))?;
        plot.draw_text(&note, &font, (9, 8))?;
    }

    draw_colour_bar(&bar_area, c_lo, c_hi, &levels, g)
}

/// The vertices of a five-pointed star centred at the origin, in pixels (y down), pointing up.
fn star_points(outer: f64, inner: f64) -> Vec<(i32, i32)> {
    (0..10)
        .map(|k| {
            let r = if k % 2 == 0 { outer } else { inner };
            let a = std::f64::consts::PI * (k as f64) / 5.0;
            ((r * a.sin()).round() as i32, (-r * a.cos()).round() as i32)
        })
        .collect()
}

fn draw_colour_bar(
    area: &Area,
    lo: f64,
    hi: f64,
    levels: &[f64],
    g: &Grid,
) -> Result<(), FigureError> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(8)
        .margin_bottom(53)
        .margin_right(8)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(g.axis_title())
        .y_label_formatter(&|v| tick(*v))
        .label_style(label_font())
        .axis_desc_style(label_font())
        .draw()?;
    const STEPS: usize = 64;
    let dv = (hi - lo) / STEPS as f64;
    bar.draw_series((0..STEPS).map(|s| {
        let v0 = lo + s as f64 * dv;
        Rectangle::new(
            [(0.0, v0), (1.0, v0 + dv)],
            ViridisRGB::get_color_normalized(v0 + 0.5 * dv, lo, hi).filled(),
        )
    }))?;
    for &l in levels {
        bar.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, l), (1.0, l)],
            BLACK,
        )))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_are_round_and_inside() {
        assert_eq!(
            nice_levels(0.0, 1.0, 5),
            vec![0.2, 0.4, 0.6000000000000001, 0.8]
        );
        let l = nice_levels(3.91, 4.72, 8);
        assert!(l.len() >= 4 && l.len() <= 9, "{l:?}");
        assert!(l.iter().all(|v| *v > 3.91 && *v < 4.72));
        assert!(nice_levels(1.0, 1.0, 8).is_empty());
    }

    #[test]
    fn cells_surround_their_samples() {
        assert_eq!(cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
    }

    #[test]
    fn bad_grids_are_refused_with_their_reason() {
        let g = Grid {
            k_s: vec![50.0, 100.0],
            l_rest: vec![0.6, 0.8],
            values: vec![Some(1.0); 3],
            label: "D".into(),
            unit: "m".into(),
        };
        let e = g.validate().unwrap_err().to_string();
        assert!(e.contains("3 values for 2 x 2"), "{e}");
        let g2 = Grid {
            values: vec![None; 4],
            ..g.clone()
        };
        assert!(g2
            .validate()
            .unwrap_err()
            .to_string()
            .contains("every grid point failed"));
        let g3 = Grid {
            k_s: vec![100.0, 50.0],
            values: vec![Some(1.0); 4],
            ..g
        };
        assert!(g3.validate().unwrap_err().to_string().contains("increase"));
    }
}
