//! The symbolic expression engine: a hash-consed DAG in a flat arena.
//!
//! Expressions live in an [`Arena`] as [`Node`]s that refer to earlier nodes by [`ExprId`]
//! (egg style). Every distinct node is stored once, so structural equality is id equality
//! and shared subexpressions are shared ids. Constants are exact [`Rational`]s; symbols are
//! interned by name ([`SymbolId`]). Constructors apply light, exact simplification
//! (constant folding, `x+0`, `x*1`, `x*0`, flattening and sorting of sums and products,
//! collection of like terms and powers), so `a + b` and `b + a` are the same id.
//!
//! On top of the arena:
//! - numeric evaluation ([`Arena::eval`], [`Arena::eval_slice`], and the compiled
//!   [`Program`] for many outputs at many points),
//! - exact differentiation ([`Arena::diff`], memoized), gradients, Jacobians, Hessians,
//! - substitution ([`Arena::substitute`]),
//! - a canonical form that applies `sin^2 + cos^2 = 1` ([`Arena::canonical`]), so that
//!   "is this the paper's matrix?" is an id comparison,
//! - printing as plain math and LaTeX ([`Arena::to_plain`], [`Arena::to_latex`]), and a
//!   reader for the plain form ([`Arena::parse`]).
//!
//! Mechanics (bodies, joints, Lagrangians) is not here; this module only knows algebra.
//!
//! # Errors
//! Constructors never fail and never panic. An exact-arithmetic failure (overflow of
//! `i128`, division by the constant zero, square root of a negative constant) is recorded
//! in the arena and the failing operation is kept unevaluated; [`Arena::check`] reports the
//! first such error, so code building from untrusted input should call it.

mod arena;
mod canonical;
mod construct;
mod diff;
mod error;
mod eval;
mod order;
mod parse;
mod print;
mod rational;
mod substitute;

pub use arena::{Arena, ExprId, Node, SymbolId};
pub use canonical::MAX_EXPANDED_MULTIPLE;
pub use error::ExprError;
pub use eval::Program;
pub use rational::Rational;
