//! The figures' shared look: fonts, the colours of the compared models, tick formatting, and
//! the input checks every figure applies to its numbers.

use plotters::chart::{MeshStyle, SeriesLabelPosition, SeriesLabelStyle};
use plotters::coord::ranged1d::Ranged;
use plotters::coord::CoordTranslate;
use plotters::prelude::DrawingBackend;
use plotters::style::{Color, IntoFont, RGBColor, TextStyle, TRANSPARENT, WHITE};

use super::canvas::FONT;
use super::FigureError;

/// Colour-blind-safe colours (Okabe–Ito) for the series of one panel, in order: blue,
/// vermillion, bluish green, orange, reddish purple, sky blue.
const SERIES: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(230, 159, 0),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
];

/// The colour of the `i`-th compared series (model, quantity), cycling.
pub(crate) fn series_color(i: usize) -> RGBColor {
    SERIES[i % SERIES.len()]
}

/// The ground line's colour (the paper draws the ground in red).
pub(crate) const GROUND: RGBColor = RGBColor(220, 30, 30);

/// Text of a panel title.
pub(crate) fn title_font() -> TextStyle<'static> {
    (FONT, 20).into_font().into()
}

/// Text of axis descriptions and tick labels.
pub(crate) fn label_font() -> TextStyle<'static> {
    (FONT, 15).into_font().into()
}

/// Small annotations.
pub(crate) fn note_font() -> TextStyle<'static> {
    (FONT, 13).into_font().into()
}

/// The axes of every panel: the two descriptions, the label fonts and a light major grid
/// (no minor grid). Tick formatters stay with the caller, which knows its scale.
pub(crate) fn style_axes<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    x_desc: &str,
    y_desc: &str,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(label_font())
        .axis_desc_style(label_font())
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(225, 225, 225))
}

/// The legend box of every panel: upper right, on a translucent white ground, small text.
pub(crate) fn style_legend<'m, 'a, 'b, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    labels: &'m mut SeriesLabelStyle<'a, 'b, DB, CT>,
) -> &'m mut SeriesLabelStyle<'a, 'b, DB, CT> {
    labels
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(note_font())
}

/// A tick label: up to 4 significant digits, no trailing zeros, scientific outside 1e-3..1e5.
pub(crate) fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.2e}");
    }
    let decimals = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `Ok(v)` when `v` is finite, otherwise an error naming `what`.
pub(crate) fn finite(what: &str, v: f64) -> Result<f64, FigureError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(FigureError::invalid(format!(
            "{what} is {v}, not a finite number"
        )))
    }
}

/// Checks that `v` is finite and strictly increasing, with at least `min_len` entries.
pub(crate) fn increasing(what: &str, v: &[f64], min_len: usize) -> Result<(), FigureError> {
    if v.len() < min_len {
        return Err(FigureError::invalid(format!(
            "{what} has {} entries, at least {min_len} needed",
            v.len()
        )));
    }
    for (i, &x) in v.iter().enumerate() {
        finite(&format!("{what}[{i}]"), x)?;
        if i > 0 && x <= v[i - 1] {
            return Err(FigureError::invalid(format!(
                "{what} must increase strictly: entry {i} ({x}) follows {}",
                v[i - 1]
            )));
        }
    }
    Ok(())
}

/// `[lo, hi]` widened by `frac` of its span on both sides (or by 1 when the span is zero), so
/// that data never sits on a panel's frame.
pub(crate) fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 {
        (lo - frac * span, hi + frac * span)
    } else {
        let d = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - d, hi + d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_short_and_exact_enough() {
        assert_eq!(tick(0.0), "0");
        assert_eq!(tick(180.0), "180");
        assert_eq!(tick(0.7832), "0.7832");
        assert_eq!(tick(0.5), "0.5");
        assert_eq!(tick(-12.5), "-12.5");
        assert_eq!(tick(1.0e-6), "1.00e-6");
    }

    #[test]
    fn increasing_rejects_repeats_nan_and_short_axes() {
        assert!(increasing("k", &[1.0, 2.0, 3.0], 2).is_ok());
        assert!(increasing("k", &[1.0, 1.0], 2).is_err());
        assert!(increasing("k", &[1.0, f64::NAN], 2).is_err());
        assert!(increasing("k", &[1.0], 2).is_err());
    }

    #[test]
    fn padding_widens_and_handles_a_point() {
        assert_eq!(padded(0.0, 10.0, 0.1), (-1.0, 11.0));
        let (a, b) = padded(5.0, 5.0, 0.1);
        assert!(a < 5.0 && b > 5.0);
    }
}
