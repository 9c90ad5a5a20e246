//! The application's error type: every failure before a solve names what is wrong.

use crate::config::ConfigError;
use crate::posture::PostureError;

/// Why a run could not be set up or its results not written.
#[derive(Debug, thiserror::Error)]
pub enum JumpError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Posture(#[from] PostureError),
    #[error("model: unknown model {name:?}; the generated models are: {valid}")]
    UnknownModel { name: String, valid: String },
    #[error("model {model}: {what}")]
    Unsupported { model: String, what: String },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("solver settings: {0}")]
    Solver(String),
    #[error("warm start {path}: {message}")]
    WarmStart { path: String, message: String },
}

impl JumpError {
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> JumpError {
        JumpError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
