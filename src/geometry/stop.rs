//! Why a closing ends without a posture: outside U_G (a verdict) or a numerical failure.

use super::fault;

/// Why there is no enveloping posture: `p_G` lies outside U_G.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum OutsideReason {
    /// The link cannot reach the object: its touching point would lie beyond its ends (or its
    /// plane misses the object).
    CannotReach {
        /// Finger index.
        finger: usize,
        /// Link index.
        link: usize,
    },
    /// The joint would have to pass its limit to touch.
    JointLimit {
        /// Finger index.
        finger: usize,
        /// Joint index.
        joint: usize,
    },
    /// The link would penetrate the object (at its open limit, or at its joint).
    Penetrates {
        /// Finger index.
        finger: usize,
        /// Link index.
        link: usize,
    },
    /// The object reaches (crosses) the palm plane.
    ReachesPalm,
    /// The object overlaps the palm's collision geometry deeper than the contact tolerance
    /// ([`crate::kinematics::Hand::with_palm_solid`]).
    PenetratesPalm,
    /// The hand's coupling is not rigid (a joint driven by several actuators, a cycle), so the
    /// closing rule does not apply: give the posture's joint angles ([`posture_at`](crate::geometry::posture_at)).
    NoClosingRule,
}

impl OutsideReason {
    /// A short machine-readable name: `cannot_reach`, `joint_limit`, `penetrates`,
    /// `reaches_palm`, `penetrates_palm`, `no_closing_rule`.
    #[must_use]
    pub fn code(&self) -> &'static str {
        match self {
            OutsideReason::CannotReach { .. } => "cannot_reach",
            OutsideReason::JointLimit { .. } => "joint_limit",
            OutsideReason::Penetrates { .. } => "penetrates",
            OutsideReason::ReachesPalm => "reaches_palm",
            OutsideReason::PenetratesPalm => "penetrates_palm",
            OutsideReason::NoClosingRule => "no_closing_rule",
        }
    }
}

impl std::fmt::Display for OutsideReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OutsideReason::CannotReach { finger, link } => {
                write!(f, "cannot_reach: finger {finger} link {link}")
            }
            OutsideReason::JointLimit { finger, joint } => {
                write!(f, "joint_limit: finger {finger} joint {joint}")
            }
            OutsideReason::Penetrates { finger, link } => {
                write!(f, "penetrates: finger {finger} link {link}")
            }
            OutsideReason::ReachesPalm => write!(f, "reaches_palm"),
            OutsideReason::PenetratesPalm => write!(f, "penetrates_palm"),
            OutsideReason::NoClosingRule => write!(f, "no_closing_rule"),
        }
    }
}

/// Why a closing gives no posture ([`super::envelop::envelop_into`]).
#[derive(Debug)]
pub(crate) enum Stop {
    /// Outside U_G.
    Outside(OutsideReason),
    /// A numerical failure ([`Envelopment::Failed`]): where.
    Failed(String),
}

impl From<OutsideReason> for Stop {
    fn from(r: OutsideReason) -> Self {
        Stop::Outside(r)
    }
}

impl From<fault::Fault> for Stop {
    fn from(f: fault::Fault) -> Self {
        Stop::Failed(f.0.to_string())
    }
}

impl Stop {
    /// The same stop with a failure's place prefixed by `place` (the finger, the step).
    pub(crate) fn at(self, place: std::fmt::Arguments<'_>) -> Self {
        match self {
            Stop::Failed(what) => Stop::Failed(format!("{place}: {what}")),
            outside => outside,
        }
    }
}

impl Stop {
    /// As an error when it is a numerical failure; the reason when outside.
    pub(crate) fn outside(self) -> crate::Result<OutsideReason> {
        match self {
            Stop::Outside(r) => Ok(r),
            Stop::Failed(place) => Err(crate::Error::NumericalFailure { place }),
        }
    }
}
