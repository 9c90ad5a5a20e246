//! `spinejump sweep`: the hybrid jump solved over a grid of fixed springs `(k_s, l_rest)`
//! (the paper's Section V.C), in parallel, warm-started, resumable, shardable.
//!
//! - [`grid`]: the `start:stop:count` axes, the grid's points and the shards;
//! - [`store`]: the sweep directory, `sweep.json` + `sweep.csv` (resume and merge read it);
//! - [`engine`]: the worker pool that solves the points, each warm-started from a neighbour
//!   fixed in advance (a tree over the grid, [`SpringGrid::warm_parent`]), falling back to the
//!   configuration's starts where that fails: the same results with any number of workers;
//! - [`merge`]: joining shards' directories into one;
//! - [`maps`]: the contour maps of `D`, `E_m`, `B`, `CVR` (the paper's Fig. 4).
//!
//! Units: `k_s` in N/m, `l_rest` in m, energies in J, `D` in m, `B = (D - D_rigid) / E_s` in
//! m/J (the rigid baseline `D_rigid` is solved once per sweep and recorded in `sweep.json`),
//! `CVR = E_k / (E_m + E_s)` as a fraction in the CSV and in % on the maps.

pub mod engine;
pub mod grid;
pub mod maps;
pub mod merge;
pub mod store;

pub use engine::{run, SweepOptions, SweepReport};
pub use grid::{Axis, GridError, Shard, SpringGrid};
pub use merge::merge;
pub use store::{Baseline, Header, Method, Row, StoreError};

use crate::error::JumpError;
use crate::figures::FigureError;

/// Why a sweep could not be run, resumed or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A grid spring that is not physical for the model (found before any solve).
    #[error("spring (k_s = {k_s} N/m, l_rest = {l_rest} m): {rule}")]
    Spring { k_s: f64, l_rest: f64, rule: String },
    #[error(transparent)]
    Jump(#[from] JumpError),
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// Bad command-line usage (missing flags, nothing to merge, ...).
    #[error("{0}")]
    Usage(String),
}

impl SweepError {
    /// Whether the error is the user's input (exit code 2) rather than a failure.
    pub fn is_usage(&self) -> bool {
        match self {
            SweepError::Grid(_) | SweepError::Spring { .. } | SweepError::Usage(_) => true,
            SweepError::Store(StoreError::Mismatch { .. }) => true,
            SweepError::Jump(e) => matches!(
                e,
                JumpError::Config(_)
                    | JumpError::UnknownModel { .. }
                    | JumpError::Posture(_)
                    | JumpError::Unsupported { .. }
            ),
            _ => false,
        }
    }
}

/// The reduced grid `spinejump paper` sweeps: 8 stiffnesses over 50..240 N/m by 9 rest
/// lengths over 0.6..1.0 m (the paper's ranges, Section V.C), 72 points.
pub fn paper_grid() -> SpringGrid {
    SpringGrid {
        k_s: Axis {
            start: 50.0,
            stop: 240.0,
            count: 8,
        },
        l_rest: Axis {
            start: 0.6,
            stop: 1.0,
            count: 9,
        },
    }
}

/// The sweep of `spinejump paper`: [`paper_grid`] over `base` on the `hybrid` model, one
/// start (the static guess) where no warm start is available, into `out` (resumed if it
/// holds the same sweep), the co-optimized spring `optimum` marked on the maps.
pub fn paper_sweep(
    base: &crate::config::RunConfig,
    out: &std::path::Path,
    optimum: Option<crate::figures::Optimum>,
) -> Result<SweepReport, SweepError> {
    let mut c = base.clone();
    c.model = "hybrid".into();
    c.guess.starts = 1;
    let mut o = SweepOptions::new(c, paper_grid(), out.to_path_buf());
    o.optimum = optimum;
    run(&o)
}

impl From<SweepError> for JumpError {
    /// For callers that report [`JumpError`] (e.g. `spinejump paper`).
    fn from(e: SweepError) -> JumpError {
        match e {
            SweepError::Jump(e) => e,
            other => JumpError::Io {
                path: "sweep".into(),
                message: other.to_string(),
            },
        }
    }
}
