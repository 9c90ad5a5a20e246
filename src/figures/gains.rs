//! The fidelity study's bar chart: the hybrid model's gain in jump distance over the rigid
//! one, `(D_hybrid - D_rigid) / D_rigid` in percent, one bar per modelling variant, with the
//! paper's claimed gain as a dashed reference line. A bar whose solves did not both converge
//! is drawn hollow, so a non-converged result never looks like a converged one.

use std::path::Path;

use plotters::prelude::*;

use super::canvas::write_figure;
use super::style::{
    finite, label_font, note_font, padded, series_color, style_legend, tick, title_font,
};
use super::table::{write_csv, Field};
use super::{FigureError, FigureFiles};

/// One bar.
#[derive(Debug, Clone, PartialEq)]
pub struct GainBar {
    /// The variant's name.
    pub label: String,
    /// Relative gain (-), e.g. `0.23` for +23 %.
    pub gain: f64,
    /// Whether both solves (rigid and hybrid) converged.
    pub converged: bool,
}

/// Draws the gains (`<stem>.svg/.png`) and writes `<stem>.csv` with columns
/// `variant,gain_percent,converged`; `paper_gain` (relative) is drawn as a reference line.
pub fn gains(stem: &Path, bars: &[GainBar], paper_gain: f64) -> Result<FigureFiles, FigureError> {
    if bars.is_empty() {
        return Err(FigureError::invalid("no variants to draw"));
    }
    for b in bars {
        finite(&format!("gain of {}", b.label), b.gain)?;
    }
    finite("paper gain", paper_gain)?;
    let pct: Vec<f64> = bars.iter().map(|b| 100.0 * b.gain).collect();
    let paper = 100.0 * paper_gain;
    let lo = pct.iter().copied().fold(0.0f64, f64::min).min(paper);
    let hi = pct.iter().copied().fold(0.0f64, f64::max).max(paper);
    let (y_lo, y_hi) = padded(lo, hi, 0.08);
    let n = bars.len();
    let labels: Vec<String> = bars.iter().map(|b| b.label.clone()).collect();
    let width = (160 + 150 * n as u32).max(600);
    let (svg, png) = write_figure(stem, (width, 560), |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(
                "Hybrid vs rigid jump distance per modelling variant",
                title_font(),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            // Segments 0..=last: one per bar (plotters' segmented ranges include their end).
            .build_cartesian_2d((0..(n as i32 - 1).max(1)).into_segmented(), y_lo..y_hi)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|v| match v {
                SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                    labels.get(*i as usize).cloned().unwrap_or_default()
                }
                SegmentValue::Last => String::new(),
            })
            .y_desc("gain (D_hybrid - D_rigid) / D_rigid  (%)")
            .y_label_formatter(&|v| tick(*v))
            .label_style(note_font())
            .axis_desc_style(label_font())
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()?;
        let c = series_color(0);
        for (i, (b, v)) in bars.iter().zip(&pct).enumerate() {
            let i = i as i32;
            let style = if b.converged {
                c.filled()
            } else {
                c.stroke_width(2)
            };
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(i), 0.0),
                    (SegmentValue::Exact(i + 1), *v),
                ],
                style,
            );
            bar.set_margin(0, 0, 18, 18);
            chart.draw_series(std::iter::once(bar))?;
            let text = format!("{v:+.1} %{}", if b.converged { "" } else { " (not conv.)" });
            let y = if *v >= 0.0 { *v } else { 0.0 };
            chart.draw_series(std::iter::once(Text::new(
                text,
                (SegmentValue::Exact(i), y + 0.03 * (y_hi - y_lo)),
                note_font(),
            )))?;
        }
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(SegmentValue::Exact(0), 0.0), (SegmentValue::Last, 0.0)],
            BLACK.stroke_width(1),
        )))?;
        let red = series_color(1);
        chart
            .draw_series(DashedLineSeries::new(
                vec![(SegmentValue::Exact(0), paper), (SegmentValue::Last, paper)],
                8,
                5,
                red.stroke_width(2),
            ))?
            .label(format!("paper: {paper:+.1} %"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
        style_legend(&mut chart.configure_series_labels()).draw()?;
        Ok(())
    })?;
    let header: Vec<String> = ["variant", "gain_percent", "converged"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let rows: Vec<Vec<Field>> = bars
        .iter()
        .zip(&pct)
        .map(|(b, v)| {
            vec![
                Field::from(b.label.as_str()),
                (*v).into(),
                Field::from(if b.converged { "true" } else { "false" }),
            ]
        })
        .collect();
    let csv = write_csv(stem, &header, &rows)?;
    Ok(FigureFiles { svg, png, csv })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_three_files_with_the_drawn_numbers() {
        let dir = std::env::temp_dir().join(format!("sj_gains_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bars = vec![
            GainBar {
                label: "default".into(),
                gain: -0.004,
                converged: true,
            },
            GainBar {
                label: "plastic-lock".into(),
                gain: 0.012,
                converged: false,
            },
        ];
        let f = gains(&dir.join("gains"), &bars, 0.2314).unwrap();
        let csv = std::fs::read_to_string(&f.csv).unwrap();
        assert!(csv.contains("default,-0.4,true"), "{csv}");
        assert!(csv.contains("plastic-lock,1.2,false"), "{csv}");
        let svg = std::fs::read_to_string(&f.svg).unwrap();
        assert!(svg.contains("not conv.") && svg.contains("paper: +23.1 %"));
        assert!(std::fs::metadata(&f.png).unwrap().len() > 1000);
        assert!(gains(&dir.join("x"), &[], 0.2).is_err());
        let nan = [GainBar {
            label: "a".into(),
            gain: f64::NAN,
            converged: true,
        }];
        assert!(gains(&dir.join("y"), &nan, 0.2).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
