//! modeler: model files -> symbolic planar multibody -> Euler-Lagrange terms, contact
//! kinematics and their derivatives.

pub mod expr;
