//! The geometry's failure channel: a query or proof that cannot give a trustworthy value
//! (a NaN clearance, a parry query that refuses its shapes, a nearest point no proof settles)
//! returns [`Fault`], and every caller passes it on as a `Result`. A closing then ends as
//! [`super::Envelopment::Failed`], a posture at given angles as
//! [`crate::Error::NumericalFailure`], naming the finger, the link and the computation: never
//! as "outside U_G", "clear", an empty contact list nor a posture.

use crate::math::Real;

/// A geometric computation that did not give a value that can be trusted: what failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Fault(pub &'static str);

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// A geometric result: the value, or the [`Fault`] that stands in its place.
pub(crate) type Checked<T> = std::result::Result<T, Fault>;

#[cfg(test)]
thread_local! {
    /// Tests: every value checked on this thread whose description holds this text comes out
    /// NaN (the fault is then the check's own).
    pub(crate) static INJECT: std::cell::Cell<Option<&'static str>> = const { std::cell::Cell::new(None) };
}

/// `v`, or the fault `what` when `v` is NaN.
///
/// # Errors
/// `Fault(what)` for a NaN `v`.
pub(crate) fn check(v: Real, what: &'static str) -> Checked<Real> {
    #[cfg(test)]
    let v = if INJECT
        .with(std::cell::Cell::get)
        .is_some_and(|w| what.contains(w))
    {
        Real::NAN
    } else {
        v
    };
    if v.is_nan() {
        Err(Fault(what))
    } else {
        Ok(v)
    }
}

/// The fault of a parry query that refuses a pair of shapes (a solid link's queries).
pub(crate) const UNSUPPORTED: Fault =
    Fault("a solid link's parry query does not support this pair of shapes");
