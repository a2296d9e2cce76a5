//! Why a URDF document cannot be read as a hand: one variant per reason, so that callers can
//! match on it.

use crate::math::Real;

/// Why a URDF document cannot be read as a hand ([`crate::Error::Urdf`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum UrdfReason {
    /// The text is not well-formed XML (or not a URDF `urdf-rs` reads).
    #[error("malformed at line {line}: {message}")]
    Malformed {
        /// The line (1-based) where the parser stopped, 0 when it does not say.
        line: u32,
        /// The parser's message.
        message: String,
    },
    /// An element xacro would still have to expand (`xacro:macro`, `xacro:include`, a macro
    /// call, ...).
    #[error("<{element}> at line {line} is xacro, not URDF: run xacro on the file first")]
    Xacro {
        /// The element, with its `xacro:` prefix.
        element: String,
        /// Its line (1-based).
        line: u32,
    },
    /// A `${...}` or `$(...)` substitution xacro would still have to expand.
    #[error(
        "<{element} {attribute}=...> at line {line} holds a xacro substitution: run xacro on the file first"
    )]
    XacroSubstitution {
        /// The element.
        element: String,
        /// The attribute whose value holds the substitution.
        attribute: String,
        /// Its line (1-based).
        line: u32,
    },
    /// The document has no link.
    #[error("no links")]
    NoLinks,
    /// Two links share a name.
    #[error("link {link:?} is defined twice")]
    DuplicateLink {
        /// The name.
        link: String,
    },
    /// A joint names a link the document does not define.
    #[error("joint {joint:?} names a missing link {link:?}")]
    MissingLink {
        /// The joint.
        joint: String,
        /// The link it names.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link {link:?} has two parent joints")]
    TwoParents {
        /// The link.
        link: String,
    },
    /// Not one root link: `roots` of them (0 when the joints form a cycle).
    #[error("{roots} root links; a hand has one (0: the joints form a cycle)")]
    Roots {
        /// How many links have no parent joint.
        roots: usize,
    },
    /// The joints form a cycle.
    #[error("the joints form a cycle")]
    Cycle,
    /// The palm link the caller named does not exist.
    #[error("no palm link {link:?}")]
    NoPalm {
        /// The name asked for.
        link: String,
    },
    /// Movable joints on two branches below one movable joint: a finger is a serial chain.
    #[error("movable joints on two branches below joint {joint:?} (a finger is a serial chain)")]
    Branching {
        /// The last movable joint the branches share.
        joint: String,
    },
    /// No movable joint below the palm.
    #[error("no finger: no movable joint below the palm")]
    NoFinger,
    /// An `<origin>` is not finite.
    #[error("an origin is not finite")]
    NonFiniteOrigin,
    /// A joint axis that is zero or not finite.
    #[error("joint {joint:?}: its axis is zero or not finite")]
    BadAxis {
        /// The joint.
        joint: String,
    },
    /// A joint whose lower limit exceeds its upper limit.
    #[error("joint {joint:?}: lower limit {lower} > upper limit {upper}")]
    BadLimits {
        /// The joint.
        joint: String,
        /// Its lower limit.
        lower: Real,
        /// Its upper limit.
        upper: Real,
    },
    /// A `<mimic>` that names a joint the document does not define, or one outside the
    /// fingers.
    #[error("joint {joint:?} mimics {leader:?}, which is not a finger joint")]
    MimicLeader {
        /// The mimicking joint.
        joint: String,
        /// The joint it names.
        leader: String,
    },
    /// A `<mimic>` multiplier or offset that is not finite.
    #[error("joint {joint:?}: mimic values not finite")]
    MimicNotFinite {
        /// The joint.
        joint: String,
    },
    /// Mimic joints that form a cycle.
    #[error("mimic joints form a cycle")]
    MimicCycle,
    /// A finger whose last link has neither geometry nor a tip frame: its fingertip is unknown.
    #[error("finger ending at {leaf:?}: its last link has no geometry and no tip frame")]
    NoTip {
        /// The finger's leaf link.
        leaf: String,
    },
    /// A joint name that is no movable joint of the hand (in a joint state or command).
    #[error("{joint:?} is not a movable joint of this hand")]
    UnknownJoint {
        /// The name given.
        joint: String,
    },
    /// A joint named twice in one joint state or command.
    #[error("joint {joint:?} is given twice")]
    RepeatedJoint {
        /// The joint.
        joint: String,
    },
    /// A movable joint (or an actuator's leader) a joint state or command leaves out.
    #[error("joint {joint:?} is missing")]
    MissingJoint {
        /// The joint.
        joint: String,
    },
    /// A mimic follower's angle that disagrees with its leader's (more than `1e-9` rad).
    #[error("joint {joint:?} is {got} rad but its leader {leader:?} puts it at {expected} rad")]
    FollowerDisagrees {
        /// The follower.
        joint: String,
        /// Its actuator's leader.
        leader: String,
        /// The angle given.
        got: Real,
        /// The angle the leader's implies.
        expected: Real,
    },
    /// A torque given for a mimic follower: its torque is its actuator's, named by the leader.
    #[error("joint {joint:?} follows {leader:?}: give the actuator's torque by its leader's name")]
    FollowerTorque {
        /// The follower.
        joint: String,
        /// Its actuator's leader.
        leader: String,
    },
}

impl From<UrdfReason> for crate::Error {
    fn from(reason: UrdfReason) -> Self {
        crate::Error::Urdf { reason }
    }
}
