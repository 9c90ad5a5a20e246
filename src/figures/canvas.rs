//! One drawing routine, two files: every figure is drawn once onto a [`Canvas`], which is either
//! an SVG document or a PNG bitmap, so the vector and raster versions cannot drift apart.
//!
//! Text needs a font even in SVG (plotters measures labels to lay them out). plotters is built
//! without a system font library, so the project ships DejaVu Sans (`assets/DejaVuSans.ttf`) and
//! registers it once as the `sans-serif` family before anything is drawn.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::backend::{BitMapBackend, DrawingBackend, SVGBackend};
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, IntoDrawingArea};
use plotters::style::{FontStyle, WHITE};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

use super::FigureError;

/// The shipped font: DejaVu Sans 2.37 (licence in `assets/README.md`).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The font family every figure uses for its text.
pub const FONT: &str = "sans-serif";

/// Registers the shipped font as [`FONT`] (once per process; later calls return the first
/// outcome).
pub fn register_shipped_font() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, DEJAVU_SANS).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(FigureError::Drawing(
            "the shipped font assets/DejaVuSans.ttf could not be loaded".into(),
        ))
    }
}

/// A drawing backend that is an SVG document or an RGB bitmap: the figure code is written once
/// against `DrawingArea<Canvas, Shift>` and [`write_figure`] runs it for both.
pub enum Canvas<'a> {
    /// Vector output (text stays text).
    Svg(SVGBackend<'a>),
    /// Raster output, encoded as PNG when presented.
    Png(BitMapBackend<'a>),
}

/// An error of either backend, as text.
#[derive(Debug)]
pub struct CanvasError(String);

impl std::fmt::Display for CanvasError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CanvasError {}

fn lift<E: std::error::Error + Send + Sync>(
    e: DrawingErrorKind<E>,
) -> DrawingErrorKind<CanvasError> {
    match e {
        DrawingErrorKind::DrawingError(e) => {
            DrawingErrorKind::DrawingError(CanvasError(e.to_string()))
        }
        DrawingErrorKind::FontError(e) => DrawingErrorKind::FontError(e),
    }
}

/// Runs the same call on whichever backend the canvas holds, unifying the error type.
macro_rules! both {
    ($self:ident, $b:ident => $call:expr) => {
        match $self {
            Canvas::Svg($b) => $call.map_err(lift),
            Canvas::Png($b) => $call.map_err(lift),
        }
    };
}

impl DrawingBackend for Canvas<'_> {
    type ErrorType = CanvasError;

    fn get_size(&self) -> (u32, u32) {
        match self {
            Canvas::Svg(b) => b.get_size(),
            Canvas::Png(b) => b.get_size(),
        }
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.ensure_prepared())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.present())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_pixel(point, color))
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_line(from, to, style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_rect(upper_left, bottom_right, style, fill))
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_path(path, style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_circle(center, radius, style, fill))
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.fill_polygon(vert, style))
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.draw_text(text, style, pos))
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.estimate_text_size(text, style))
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<CanvasError>> {
        both!(self, b => b.blit_bitmap(pos, size, src))
    }
}

/// The drawing surface a figure routine receives.
pub type Area<'a> = DrawingArea<Canvas<'a>, Shift>;

/// Draws `draw` twice, into `<stem>.svg` and `<stem>.png`, both `size` pixels (width, height)
/// on a white background, and returns the two paths (SVG first). The parent directory must
/// exist. The SVG is written first: if the PNG then fails, the error names the PNG's path and
/// the SVG stays.
pub fn write_figure<F>(
    stem: &Path,
    size: (u32, u32),
    draw: F,
) -> Result<(PathBuf, PathBuf), FigureError>
where
    F: for<'a> Fn(&Area<'a>) -> Result<(), FigureError>,
{
    register_shipped_font()?;
    if size.0 < 16 || size.1 < 16 || size.0 > 20_000 || size.1 > 20_000 {
        return Err(FigureError::InvalidData(format!(
            "figure size {}x{} px is outside 16..=20000 px",
            size.0, size.1
        )));
    }
    let svg_path = with_extension(stem, "svg");
    let png_path = with_extension(stem, "png");

    let mut svg = String::new();
    {
        let area = Canvas::Svg(SVGBackend::with_string(&mut svg, size)).into_drawing_area();
        area.fill(&WHITE)?;
        draw(&area)?;
        area.present()?;
    }
    std::fs::write(&svg_path, svg).map_err(|e| FigureError::io(&svg_path, e))?;

    {
        let area = Canvas::Png(BitMapBackend::new(&png_path, size)).into_drawing_area();
        area.fill(&WHITE)?;
        draw(&area)?;
        area.present().map_err(|e| FigureError::io(&png_path, e))?;
    }
    Ok((svg_path, png_path))
}

/// `stem` with `ext` appended (not replacing a dot already in the stem's name, so
/// `out/fig.sweep` becomes `out/fig.sweep.svg`).
pub(crate) fn with_extension(stem: &Path, ext: &str) -> PathBuf {
    let mut name = stem.as_os_str().to_os_string();
    name.push(".");
    name.push(ext);
    PathBuf::from(name)
}
