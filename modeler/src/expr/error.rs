//! Errors of the expression engine.

use super::Rational;

/// Something the expression engine cannot do exactly, or a bad input it was given.
///
/// Construction never panics: an exact-arithmetic failure while building an expression is
/// recorded in the arena (see [`super::Arena::check`]) and the offending operation is kept
/// unevaluated. Operations that can fail on their own (parsing, slice evaluation,
/// canonicalization) return this error directly.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExprError {
    /// An exact rational computation left the range of `i128`.
    #[error("exact rational arithmetic overflowed i128 in {operation}")]
    Overflow { operation: &'static str },
    /// A constant was divided by the constant zero (or raised to a negative power).
    #[error("division by the constant zero")]
    DivisionByZero,
    /// The square root of a negative constant was requested.
    #[error("square root of the negative constant {value}")]
    NegativeSqrt { value: Rational },
    /// An integer exponent left the range of `i32`.
    #[error("integer exponent overflowed i32")]
    ExponentOverflow,
    /// A symbol needed a value that the caller did not supply.
    #[error("symbol `{name}` (index {index}) has no value: only {given} values were given")]
    UnboundSymbol {
        name: String,
        index: usize,
        given: usize,
    },
    /// Text given to [`super::Arena::parse`] is not an expression.
    #[error("column {column}: {message}")]
    Parse { column: usize, message: String },
    /// An output slice had the wrong length.
    #[error("output slice has length {given}, expected {expected}")]
    OutputLength { given: usize, expected: usize },
}
