//! modeler: model files -> symbolic planar multibody -> Euler-Lagrange terms, contact
//! kinematics and their derivatives.

pub mod expr;

// Model files and mechanics (engineer `mech`).
pub mod description;
pub mod error;
pub mod formula;
pub mod schema;
pub mod units;
