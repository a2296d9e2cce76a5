//! The crate's one error type: invalid input. What the analysis *finds* (an infeasible torque
//! command, an unbounded wrench set, a missing enveloping posture) is an outcome, not an error.

use crate::math::Real;

/// Invalid input to any part of the crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A value that must be finite is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which value.
        what: String,
    },
    /// A vector that must have a direction (a normal, an axis, a generator) is zero.
    #[error("{what} is a zero vector")]
    ZeroVector {
        /// Which vector.
        what: String,
    },
    /// The friction coefficient is negative.
    #[error("friction coefficient mu = {mu} is negative")]
    NegativeFriction {
        /// The offending coefficient.
        mu: Real,
    },
    /// A polyhedral cone needs at least three edges.
    #[error("a polyhedral friction cone needs at least 3 edges, got {edges}")]
    TooFewEdges {
        /// The requested number of edges.
        edges: usize,
    },
    /// Two sizes that must agree do not.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being sized.
        what: String,
        /// The size required.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// A contact names a link the finger does not have.
    #[error("finger {finger}: contact on link {link}, but the finger has {links} links")]
    LinkOutOfRange {
        /// Finger index.
        finger: usize,
        /// The link index given.
        link: usize,
        /// How many links the finger has.
        links: usize,
    },
    /// A finger without joints.
    #[error("finger {finger} has no joints")]
    NoJoints {
        /// Finger index.
        finger: usize,
    },
    /// An explicit generator list that is empty.
    #[error("{what}: an explicit generator list must not be empty")]
    EmptyGenerators {
        /// Which contact.
        what: String,
    },
    /// A value outside its documented range.
    #[error("{what} = {value} is out of range: {range}")]
    OutOfRange {
        /// Which value.
        what: String,
        /// The value given.
        value: Real,
        /// The allowed range, in words.
        range: String,
    },
    /// A shape description that does not describe a solid.
    #[error("invalid shape: {reason}")]
    InvalidShape {
        /// Why.
        reason: String,
    },
    /// Malformed JSON (or JSON that does not fit the schema).
    #[error("malformed JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// An I/O failure while reading a file (a mesh, a snapshot).
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn check_finite(what: impl FnOnce() -> String, v: &[Real]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what: what() })
    }
}
