//! The paper's figures, drawn from plain data (SVG and PNG, each with a CSV of exactly the data
//! drawn).
//!
//! Every figure function takes a small data struct defined here, independent of how the
//! application stores its runs, and a path *stem*: it writes `<stem>.svg`, `<stem>.png` and
//! `<stem>.csv` and returns their paths as [`FigureFiles`]. The parent directory must exist.
//!
//! - [`contour`]: maps over the spring parameters `(k_s, l_rest)` (the paper's Fig. 4);
//! - [`sequence`]: stick figures of a jump, takeoff and ballistic flight, to scale (Fig. 3);
//! - [`energy`]: joint torque magnitude and joint power over time (Fig. 2);
//! - [`convergence`]: objective and infeasibilities per solver iteration;
//! - [`animation`]: an animated SVG of a jump;
//! - [`isolines`]: marching squares, the iso-lines of the contour maps;
//! - [`canvas`]: one drawing routine rendered to both SVG and PNG, with the shipped font.
//!
//! Frames and units follow `shared/spec/standing-jump.md`: world `x` forward, `z` up, metres;
//! pitch `theta` positive nose-down, radians; SI units everywhere else.

pub mod animation;
pub mod canvas;
pub mod contour;
pub mod convergence;
pub mod energy;
pub mod gains;
pub mod isolines;
pub mod sequence;
mod style;
mod table;

use std::path::{Path, PathBuf};

use plotters::drawing::DrawingAreaErrorKind;

pub use animation::{animate_jump, AnimationFiles};
pub use canvas::{write_figure, Area, Canvas};
pub use contour::{contour_map, contour_panels, Grid, Optimum};
pub use convergence::{convergence, ConvergencePoint};
pub use energy::{energy, Event, JointSeries, JOINT_NAMES};
pub use sequence::{jump_sequence, Flight, JumpSequence, SequenceOptions, StickFrame, Takeoff};

/// The files one figure wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureFiles {
    /// `<stem>.svg`
    pub svg: PathBuf,
    /// `<stem>.png`
    pub png: PathBuf,
    /// `<stem>.csv`: exactly the data drawn.
    pub csv: PathBuf,
}

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The input data cannot be drawn (wrong lengths, non-finite values, empty series, ...).
    #[error("figure data: {0}")]
    InvalidData(String),
    /// A file could not be written.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    /// plotters reported an error while drawing.
    #[error("drawing: {0}")]
    Drawing(String),
}

impl FigureError {
    pub(crate) fn io(path: &Path, e: impl std::fmt::Display) -> FigureError {
        FigureError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }

    pub(crate) fn invalid(message: impl Into<String>) -> FigureError {
        FigureError::InvalidData(message.into())
    }
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for FigureError {
    fn from(e: DrawingAreaErrorKind<E>) -> FigureError {
        FigureError::Drawing(e.to_string())
    }
}
