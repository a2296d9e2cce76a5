//! Fixed tendons ([`Tendon`]).

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::Real;

/// One joint of a tendon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TendonTerm {
    /// Finger index.
    pub finger: usize,
    /// Joint index within the finger.
    pub joint: usize,
    /// The joint's coefficient in the tendon's length (m/rad), non-zero.
    pub coef: Real,
}

/// A fixed tendon (MJCF `<tendon><fixed>`): a length `L = sum_j coef_j q_j` over joints of one
/// finger, held within a range by one-sided reactions at its limits and free inside it.
///
/// In the statics a tendon at a limit (within [`crate::kinematics::LIMIT_TOLERANCE`] times its largest
/// coefficient) supplies a reaction `lambda * coef` on its joints, `lambda >= 0` at the lower
/// limit and `<= 0` at the upper one, the same machinery as a joint on its stop
/// ([`crate::grasp::TautTendon`]). In a closing a tendon with a `follower` (a joint no actuator drives)
/// moves that joint with the other one, the tendon at the limit the closing pulls taut
/// ([`Tendon::taut_follower`]); a follower whose tie would take it past its own limits rests on
/// them (the tendon slack).
#[derive(Clone, Debug, PartialEq)]
pub struct Tendon {
    name: String,
    terms: Vec<TendonTerm>,
    range: (Real, Real),
    follower: Option<usize>,
}

impl Tendon {
    /// A tendon named `name` over `terms` (one finger, each joint once), its length held within
    /// `range`; `follower`, when given, is the index of a term whose joint no actuator drives
    /// and which the closing moves with the other term's joint (two terms then).
    ///
    /// # Errors
    /// [`Error::Coupling`] for no terms, terms of several fingers, a joint twice, a zero or
    /// non-finite coefficient, a follower out of range or with other than two terms;
    /// [`Error::OutOfRange`] for `range.0 > range.1` or a non-finite range.
    pub fn try_new(
        name: impl Into<String>,
        terms: Vec<TendonTerm>,
        range: (Real, Real),
        follower: Option<usize>,
    ) -> Result<Self> {
        let name = name.into();
        let err = |why: &str| Error::Coupling {
            reason: format!("tendon {name:?}: {why}"),
        };
        if terms.is_empty() {
            return Err(err("no joints"));
        }
        for (k, t) in terms.iter().enumerate() {
            check_finite(Subject::Named("tendon coefficient"), &[t.coef])?;
            if t.coef == 0.0 {
                return Err(err("a zero coefficient"));
            }
            if t.finger != terms[0].finger {
                return Err(err("joints of several fingers (not read yet)"));
            }
            if terms[..k].iter().any(|u| u.joint == t.joint) {
                return Err(err("one joint twice"));
            }
        }
        check_finite(Subject::Named("tendon range"), &[range.0, range.1])?;
        if range.0 > range.1 {
            return Err(Error::OutOfRange {
                what: Subject::Named("tendon range"),
                value: range.0,
                range: "lower <= upper",
            });
        }
        if follower.is_some_and(|f| f >= terms.len() || terms.len() != 2) {
            return Err(err(
                "a follower needs exactly two joints and must name one of them",
            ));
        }
        Ok(Self {
            name,
            terms,
            range,
            follower,
        })
    }

    /// Its name (the file's).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its joints and coefficients.
    #[must_use]
    pub fn terms(&self) -> &[TendonTerm] {
        &self.terms
    }

    /// The range its length is held within (m).
    #[must_use]
    pub fn range(&self) -> (Real, Real) {
        self.range
    }

    /// The term the closing moves with the other one, if any.
    #[must_use]
    pub fn follower(&self) -> Option<usize> {
        self.follower
    }

    /// Its finger.
    #[must_use]
    pub fn finger(&self) -> usize {
        self.terms[0].finger
    }

    /// Its length at a finger's joint angles `q`.
    #[must_use]
    pub fn length(&self, q: &[Real]) -> Real {
        self.terms.iter().map(|t| t.coef * q[t.joint]).sum()
    }

    /// For a tendon with a follower: `(follower joint, leader joint, ratio, offset)` with the
    /// follower's angle `ratio * q_leader + offset` when the tendon is taut at the limit a
    /// closing of the leader pulls it to (the leader turning up from its lower limit, the
    /// follower lagging: the upper limit when the leader's coefficient is positive, else the
    /// lower one).
    #[must_use]
    pub fn taut_follower(&self) -> Option<(usize, usize, Real, Real)> {
        self.tie(self.follower?)
    }

    /// For a tendon of two joints: [`Tendon::taut_follower`]'s line with term `f` the one that
    /// lags (`None` for another count of joints or `f` out of range).
    #[must_use]
    pub fn tie(&self, f: usize) -> Option<(usize, usize, Real, Real)> {
        if self.terms.len() != 2 || f > 1 {
            return None;
        }
        let (tf, tl) = (self.terms[f], self.terms[1 - f]);
        let taut = if tl.coef > 0.0 { self.range.1 } else { self.range.0 };
        Some((tf.joint, tl.joint, -tl.coef / tf.coef, taut / tf.coef))
    }
}
