//! modeler: model files -> symbolic planar multibody -> Euler-Lagrange terms, contact
//! kinematics and their derivatives.

pub mod expr;

// Model files and mechanics (engineer `mech`).
pub mod derivatives;
pub mod description;
pub mod error;
pub mod formula;
pub mod mechanics;
pub mod schema;
pub mod symbolic_model;
pub mod units;

pub use derivatives::{Block, SymbolicFunction};
pub use error::ModelError;
pub use symbolic_model::{load_model, parse_model, Param, Spine, SpineKind, SymbolicModel};
