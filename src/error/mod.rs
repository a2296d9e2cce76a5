//! The crate's one error type: invalid input. What the analysis *finds* (an infeasible torque
//! command, an unbounded wrench set, a missing enveloping posture) is an outcome, not an error.

use crate::math::Real;

mod urdf;
pub use urdf::UrdfReason;

/// What an input error is about: a typed place in the input, so that callers can match on the
/// finger, joint or contact instead of parsing a message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Subject {
    /// Joint `joint` of finger `finger` (its origin or axis).
    Joint {
        /// Finger index.
        finger: usize,
        /// Joint index.
        joint: usize,
    },
    /// The torque command of finger `finger`.
    Torques {
        /// Finger index.
        finger: usize,
    },
    /// Contact `contact` of finger `finger` (its point, normal, generators or friction).
    Contact {
        /// Finger index.
        finger: usize,
        /// Contact index within the finger.
        contact: usize,
    },
    /// Palm contact `contact`.
    PalmContact {
        /// Palm contact index.
        contact: usize,
    },
    /// The object's weight force `Mg`.
    Weight,
    /// The centre of gravity `r_G`.
    CenterOfGravity,
    /// Orientation `index` of an orientation set.
    Orientation {
        /// Index in the set.
        index: usize,
    },
    /// Any other named quantity (`"joint axis"`, `"grid n"`, `"pipe radius"`, ...).
    Named(&'static str),
}

impl std::fmt::Display for Subject {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Subject::Joint { finger, joint } => write!(f, "finger {finger} joint {joint}"),
            Subject::Torques { finger } => write!(f, "finger {finger} torques"),
            Subject::Contact { finger, contact } => write!(f, "finger {finger} contact {contact}"),
            Subject::PalmContact { contact } => write!(f, "palm contact {contact}"),
            Subject::Weight => write!(f, "weight"),
            Subject::CenterOfGravity => write!(f, "center of gravity"),
            Subject::Orientation { index } => write!(f, "orientation {index}"),
            Subject::Named(s) => write!(f, "{s}"),
        }
    }
}

/// Invalid input to any part of the crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A value that must be finite is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// Which value.
        what: Subject,
    },
    /// A vector that must have a direction (a normal, an axis, a generator) is zero.
    #[error("{what} is a zero vector")]
    ZeroVector {
        /// Which vector.
        what: Subject,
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
    /// A computation came out NaN where a number was required (a closing's clearance, angle or
    /// contact): `place` names where. Never an answer ("outside U_G") in disguise.
    #[error("numerical failure in {place}")]
    NumericalFailure {
        /// Where, and what came out NaN.
        place: String,
    },
    /// A matrix whose shape (rows x columns) is not the one required.
    #[error("{what}: expected {} x {}, got {} x {}", expected.0, expected.1, got.0, got.1)]
    ShapeMismatch {
        /// What was being sized.
        what: Subject,
        /// The shape required, `(rows, columns)`.
        expected: (usize, usize),
        /// The shape given.
        got: (usize, usize),
    },
    /// Two sizes that must agree do not.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// What was being sized.
        what: Subject,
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
        what: Subject,
    },
    /// A value outside its documented range.
    #[error("{what} = {value} is out of range: {range}")]
    OutOfRange {
        /// Which value.
        what: Subject,
        /// The value given.
        value: Real,
        /// The allowed range, in words.
        range: &'static str,
    },
    /// An input past a documented size limit, refused before memory is spent on it.
    #[error("{what}: {size} is past the limit of {limit}")]
    TooLarge {
        /// Which input.
        what: Subject,
        /// Its size (bytes, edges, cells or samples, as the limit says).
        size: u64,
        /// The limit.
        limit: u64,
    },
    /// A URDF document that cannot be read as a hand (malformed XML, a missing link, a cycle,
    /// xacro text), or names that do not fit it: [`UrdfReason`] says which.
    #[error("URDF: {reason}")]
    Urdf {
        /// Why.
        reason: UrdfReason,
    },
    /// A URDF joint kind the hand model does not support (prismatic, planar, floating,
    /// spherical).
    #[error("URDF joint {joint:?}: unsupported joint type {kind}")]
    UnsupportedJoint {
        /// The joint's name.
        joint: String,
        /// Its type as written.
        kind: &'static str,
    },
    /// A mesh file (named by a URDF, or opened directly) cannot be used: a path outside the
    /// caller's directory, an unknown format, a missing file, one that is not a regular file.
    #[error("mesh {path:?}: {reason}")]
    Mesh {
        /// The path as written in the URDF.
        path: String,
        /// Why.
        reason: &'static str,
    },
    /// Joint coupling that is not valid for this hand (an index out of range, a joint driven
    /// by no actuator, a closing rule that needs a rigid coupling).
    #[error("coupling: {reason}")]
    Coupling {
        /// Why.
        reason: String,
    },
    /// A link penetrates the object deeper than the contact tolerance at the given posture.
    #[error("finger {finger} link {link} penetrates the object by {depth} m (tolerance {tolerance} m)")]
    Penetration {
        /// Finger index.
        finger: usize,
        /// Link index.
        link: usize,
        /// Penetration depth (m).
        depth: Real,
        /// The contact tolerance (m).
        tolerance: Real,
    },
    /// At given joint angles the object reaches through the palm plane deeper than the contact
    /// tolerance: that object position is outside U_G (the palm stops the object first).
    #[error("the object crosses the palm by {depth} m (tolerance {tolerance} m)")]
    CrossesPalm {
        /// How far the object reaches past the palm plane (m).
        depth: Real,
        /// The contact tolerance (m).
        tolerance: Real,
    },
    /// At given joint angles the object overlaps the palm's collision geometry deeper than the
    /// contact tolerance (`kinematics::Hand::with_palm_solid`): outside U_G.
    #[error("the object penetrates the palm by {depth} m (tolerance {tolerance} m)")]
    PenetratesPalm {
        /// Penetration depth (m).
        depth: Real,
        /// The contact tolerance (m).
        tolerance: Real,
    },
    /// An MJCF document that cannot be read as a hand (malformed XML, an element or attribute
    /// this reader does not take, a missing body), naming the element.
    #[error("MJCF: {message}")]
    Mjcf {
        /// What and where.
        message: String,
    },
    /// A shape description that does not describe a solid.
    #[error("invalid shape: {reason}")]
    InvalidShape {
        /// Why.
        reason: String,
    },
    /// Malformed JSON (or JSON that does not fit the schema).
    #[cfg(feature = "serde-serialize")]
    #[error("malformed JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// An I/O failure while reading a file (a mesh, a snapshot).
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
}

/// `Result` with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// `Ok` when every value of `v` is finite, else [`Error::NonFinite`] about `what`.
pub(crate) fn check_finite(what: Subject, v: &[Real]) -> Result<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(Error::NonFinite { what })
    }
}

/// `Ok` when `size <= limit`, else [`Error::TooLarge`] about `what`.
pub(crate) fn check_size(what: Subject, size: u64, limit: u64) -> Result<()> {
    if size <= limit {
        Ok(())
    } else {
        Err(Error::TooLarge { what, size, limit })
    }
}

/// Documented size limits on inputs: past them the crate returns [`Error::TooLarge`] before
/// reading or allocating.
pub mod limits {
    /// Pyramid edges per contact (`L`).
    pub const MAX_EDGES: usize = 1024;
    /// Bytes of a mesh file (STL, OBJ or COLLADA), checked when it is opened and enforced while
    /// it is read.
    pub const MAX_MESH_BYTES: u64 = 256 << 20;
    /// Bytes of all the mesh files one URDF names, each distinct file counted once (a file
    /// named twice is read once).
    pub const MAX_URDF_MESH_BYTES: u64 = 1 << 30;
    /// Triangles of all the meshes one URDF's collisions use, each use counted (a file named
    /// twice is two copies in the hand).
    pub const MAX_URDF_MESH_TRIANGLES: u64 = 8 << 20;
    /// Bytes of snapshot JSON text.
    pub const MAX_SNAPSHOT_BYTES: usize = 64 << 20;
    /// Cells of a force-flow diagram (`n * n`).
    pub const MAX_GRID_CELLS: usize = 4 << 20;
    /// Samples of one pipe.
    pub const MAX_PIPE_SAMPLES: usize = 1 << 20;
    /// Bytes of URDF text, checked before a file is read.
    pub const MAX_URDF_BYTES: u64 = 16 << 20;
    /// Links (and joints) of one URDF hand.
    pub const MAX_URDF_LINKS: usize = 4096;
    /// Element nesting of URDF text (a URDF is about five levels deep).
    pub const MAX_URDF_DEPTH: usize = 64;
    /// Active torque variables of a synthesis proof (a box has `2^n` corners).
    pub const MAX_PROOF_DIM: usize = 16;
}
