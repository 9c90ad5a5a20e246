//! Dynamics generated at build time from the model files in `models/`.
//!
//! Each model file `models/NAME.toml` becomes a module `generated::NAME` holding typed
//! functions over nalgebra statics (`mass_matrix`, `bias`, `gravity`, and every function of
//! the model with its `_jacobian` and `_hessian`), a `Params` struct whose `Default` is the
//! model file's values, a `static INFO: ModelInfo`, and a unit struct implementing
//! [`Model`]. Nothing in this crate is hand-written dynamics: `build.rs` runs the `codegen`
//! crate over the model files.

pub mod model;

pub use model::{
    blocks, functions, BlockInfo, FunctionInfo, JointKind, Model, ModelInfo, ParamInfo, SpineInfo,
    SpringForm,
};

include!(concat!(env!("OUT_DIR"), "/models.rs"));

/// Every generated model, sorted by name.
pub fn all() -> &'static [&'static dyn Model] {
    &ALL
}

/// The generated model called `name` (the model file's stem), if there is one.
pub fn by_name(name: &str) -> Option<&'static dyn Model> {
    ALL.iter().copied().find(|m| m.info().name == name)
}
