//! Dynamics generated at build time from the model files in `models/`.
//!
//! Each model file `models/NAME.toml` becomes a module `generated::NAME` holding typed
//! functions over nalgebra statics, a `Params` struct whose `Default` is the model file's
//! values, and a unit struct implementing [`Model`]. Nothing in this crate is hand-written
//! dynamics: see `build.rs` and the `codegen` crate.

pub mod model;

pub use model::{
    blocks, functions, BlockInfo, FunctionInfo, JointKind, Model, ModelInfo, ParamInfo, SpineInfo,
    SpringForm,
};
