//! The sweep's contour maps over `(k_s, l_rest)`: `D` (m), `E_m` (J), `B` (m/J) and `CVR`
//! (%), the paper's Fig. 4, drawn from `sweep.csv`'s rows. Failed and missing points are
//! left empty (the maps mark them); the co-optimized spring is marked when known.

use super::engine::SweepReport;
use super::grid::SpringGrid;
use super::store::Row;
use super::SweepError;
use crate::figures::{contour_map, contour_panels, FigureFiles, Grid, Optimum};
use std::path::Path;

/// A mapped quantity: its CSV symbol, its unit, and its value in a row.
type Quantity = (&'static str, &'static str, fn(&Row) -> f64);

/// The four quantities.
const QUANTITIES: [Quantity; 4] = [
    ("D", "m", |r| r.d),
    ("E_m", "J", |r| r.e_m),
    ("B", "m/J", |r| r.b),
    ("CVR", "%", |r| 100.0 * r.cvr),
];

/// The maps' grids: one value per grid point, `None` where the point did not solve (converged and checked), is
/// missing or its value is not finite.
pub fn grids(grid: &SpringGrid, rows: &[Row]) -> Vec<Grid> {
    let mut by_point: Vec<Option<&Row>> = vec![None; grid.len()];
    for r in rows {
        if r.point < by_point.len() {
            by_point[r.point] = Some(r);
        }
    }
    QUANTITIES
        .iter()
        .map(|(label, unit, value)| Grid {
            k_s: grid.k_s.values(),
            l_rest: grid.l_rest.values(),
            values: by_point
                .iter()
                .map(|r| {
                    r.filter(|r| r.counts())
                        .map(value)
                        .filter(|v| v.is_finite())
                })
                .collect(),
            label: label.to_string(),
            unit: unit.to_string(),
        })
        .collect()
}

/// Draw `dir/figures/fig4_contours` (the four panels) and `dir/figures/contour_<Q>` (one map
/// each) for the report's rows; when the grid cannot be drawn (fewer than two values on an
/// axis, or no solved point) the report says why instead.
pub fn draw_into(
    report: &mut SweepReport,
    dir: &Path,
    optimum: Option<Optimum>,
) -> Result<(), SweepError> {
    let grid = &report.header.grid;
    if grid.k_s.count < 2 || grid.l_rest.count < 2 {
        report.figure_note = Some("a map needs at least two values on each axis".into());
        return Ok(());
    }
    if !report.rows.iter().any(|r| r.counts()) {
        report.figure_note = Some("no point solved (converged and checked)".into());
        return Ok(());
    }
    let figures = dir.join("figures");
    std::fs::create_dir_all(&figures).map_err(|e| super::StoreError::Io {
        path: figures.display().to_string(),
        message: e.to_string(),
    })?;
    let grids = grids(grid, &report.rows);
    let mut files: Vec<FigureFiles> = vec![contour_panels(
        &figures.join("fig4_contours"),
        &grids,
        optimum,
    )?];
    for g in &grids {
        if g.values.iter().any(Option::is_some) {
            files.push(contour_map(
                &figures.join(format!("contour_{}", g.label)),
                g,
                optimum,
            )?);
        }
    }
    report.figures = files;
    Ok(())
}
