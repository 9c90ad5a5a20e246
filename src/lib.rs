//! spinejump's application: a quadruped's standing long jump with an elastic, preloaded,
//! lockable spine, transcribed into a sparse NLP over a generated model and solved by the
//! project's own interior-point solver.
//!
//! - [`config`]: the run configuration (TOML + flags), defaults = the paper's sample setup;
//! - [`schedule`]: event times as node indices;
//! - [`posture`]: initial posture from virtual legs and inverse kinematics;
//! - [`assembly`]: an NLP assembled from generated functions' values and derivative blocks;
//! - [`transcription`]: the jump NLP itself, [`trajectory`] its physical reading;
//! - [`guess`]: static and random initial guesses, [`solve`]: single and multi-start solves;
//! - [`reference`]: hand-written physics from the spec, used by the independent [`checker`];
//! - [`energy`]: reported energy figures and the energy audit; [`output`]: files and tables.

pub mod assembly;
pub mod bench;
pub mod checker;
pub mod config;
pub mod energy;
pub mod error;
pub mod figures;
pub mod guess;
pub mod models;
pub mod output;
pub mod paper;
pub mod plot;
pub mod posture;
pub mod reference;
pub mod run;
pub mod schedule;
pub mod solve;
pub mod study;
pub mod sweep;
pub mod trajectory;
pub mod transcription;
pub mod variant;

pub use config::RunConfig;
pub use error::JumpError;
pub use transcription::Jump;
#[cfg(test)]
mod testing;
