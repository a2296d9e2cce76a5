//! The enveloping posture (Assumption 6): the palm rule, then every finger closed in turn
//! (or the coupled closing), each result checked finite before it counts.

use super::closing::LENGTH_TOL;
use super::closing::{self, coupled};
use super::object::Object;
use super::stop::{OutsideReason, Stop};
use crate::grasp::{PalmContact, Posture};
use crate::kinematics::Hand;
use crate::math::Real;

/// Options of [`envelop`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct EnvelopOptions {
    /// Add a palm contact when the object touches the palm (within [`LENGTH_TOL`] of the
    /// object's size); otherwise touching is allowed and adds nothing.
    pub palm_contact: bool,
    /// The rule for real fingers: a touch at a link's distal end (a fingertip cap, a box's end
    /// face) is a contact, a joint stops when any link distal to it touches (so a finger may
    /// touch with its tip alone), and links that touch nothing stay free. Off by default: the
    /// paper's rule, under which every link touches at a tangent point and a touch at a link's
    /// end means "outside U_G".
    pub tip_contacts: bool,
}

/// The outcome of [`envelop`].
#[derive(Clone, Debug, PartialEq)]
pub enum Envelopment {
    /// Every link touches.
    Posture(Posture),
    /// No enveloping posture: `p_G` is outside U_G.
    Outside(OutsideReason),
    /// The closing failed numerically (a NaN clearance, angle or contact): an error naming
    /// the finger and the computation, neither a posture nor "outside U_G"
    /// ([`Envelopment::into_result`] makes it a [`crate::Error::NumericalFailure`]).
    Failed {
        /// Where, and what came out NaN.
        place: String,
    },
}

impl Envelopment {
    /// The posture or the reason it is outside U_G, with a numerical failure as the error.
    ///
    /// # Errors
    /// [`crate::Error::NumericalFailure`] for [`Envelopment::Failed`].
    pub fn into_result(self) -> crate::Result<std::result::Result<Posture, OutsideReason>> {
        match self {
            Envelopment::Posture(p) => Ok(Ok(p)),
            Envelopment::Outside(r) => Ok(Err(r)),
            Envelopment::Failed { place } => Err(crate::Error::NumericalFailure { place }),
        }
    }
}

/// Closes the hand onto the object (module docs: closing rule).
#[must_use]
pub fn envelop(hand: &Hand, object: &Object, options: &EnvelopOptions) -> Envelopment {
    let mut posture = Posture::default();
    match envelop_into(
        hand,
        object,
        options,
        &mut posture,
        &mut EnvelopScratch::default(),
    ) {
        Ok(()) => Envelopment::Posture(posture),
        Err(Stop::Outside(r)) => Envelopment::Outside(r),
        Err(Stop::Failed(place)) => Envelopment::Failed { place },
    }
}

/// The numerical failure of `place` when the closing's angles or contacts are not finite (a
/// closing that ended `Ok` is checked here before it counts as a posture).
fn numerical(
    place: std::fmt::Arguments<'_>,
    angles: &[Vec<Real>],
    contacts: &[Vec<crate::grasp::Contact>],
) -> Option<Stop> {
    let bad_contact = contacts
        .iter()
        .flatten()
        .any(|c| !(c.point.coords.iter().all(|v| v.is_finite()) && c.normal.iter().all(|v| v.is_finite())));
    let what = if angles.iter().flatten().any(|a| !a.is_finite()) {
        "a joint angle is not finite"
    } else if bad_contact {
        "a contact point or normal is not finite"
    } else {
        return None;
    };
    Some(Stop::Failed(format!("{place}: {what}")))
}

/// The palm rule: `Err` when the object crosses the palm plane or penetrates the palm's
/// collision geometry (or its clearance fails), the palm contacts when it touches and the
/// options ask for them.
fn palm_check(
    hand: &Hand,
    object: &Object,
    options: &EnvelopOptions,
) -> std::result::Result<Vec<PalmContact>, Stop> {
    let tol = LENGTH_TOL * object.shape.bounding_radius();
    if let Some(solid) = hand.palm_solid() {
        let scale = object.shape.bounding_radius();
        return palm_solid_contacts(solid, object, tol, scale, options.palm_contact)
            .map_err(|f| Stop::from(f).at(format_args!("palm check")))?
            .ok_or(Stop::Outside(OutsideReason::PenetratesPalm));
    }
    let (gap, lowest) = closing::palm_clearance(object, &hand.palm_point(), &hand.palm_normal())
        .map_err(|f| Stop::from(f).at(format_args!("palm check")))?;
    if gap < -tol {
        return Err(Stop::Outside(OutsideReason::ReachesPalm));
    }
    Ok(if options.palm_contact && gap <= tol {
        vec![PalmContact {
            point: lowest,
            normal: hand.palm_normal(),
            generators: None,
            mu: None,
        }]
    } else {
        Vec::new()
    })
}

/// The object against the palm's collision geometry: `None` when it overlaps it deeper than
/// `tol`, else its palm contacts within `tol` when `contacts` asks for them (the surface points
/// of [`crate::geometry::queries::solid::hits`], as a solid link's).
///
/// # Errors
/// A query or proof that failed (never "clear").
pub(crate) fn palm_solid_contacts(
    solid: &crate::kinematics::LinkSolid,
    object: &Object,
    tol: Real,
    scale: Real,
    contacts: bool,
) -> crate::geometry::fault::Checked<Option<Vec<PalmContact>>> {
    use crate::geometry::queries::solid;
    let at = crate::math::Isometry3::identity();
    let c = solid::clearance(solid, &at, object, scale)?;
    if c < -tol {
        return Ok(None);
    }
    if !contacts || c > tol {
        return Ok(Some(Vec::new()));
    }
    let reach = scale + solid.reach_from(&crate::math::Point3::origin());
    let hits = solid::hits(solid, &at, object, tol, solid::MERGE * reach, scale)?;
    if hits.iter().any(|h| h.gap < -tol) {
        return Ok(None);
    }
    Ok(Some(
        hits.into_iter()
            .map(|h| PalmContact {
                point: h.point,
                normal: h.normal,
                generators: None,
                mu: None,
            })
            .collect(),
    ))
}

/// Working storage of [`envelop_into`].
#[derive(Default)]
pub(crate) struct EnvelopScratch {
    closed: closing::Closed,
}

/// [`envelop`] into a reused posture (the diagram's hot loop: no allocation once the vectors
/// have grown). On `Err` the posture is partial.
pub(crate) fn envelop_into(
    hand: &Hand,
    object: &Object,
    options: &EnvelopOptions,
    posture: &mut Posture,
    scratch: &mut EnvelopScratch,
) -> std::result::Result<(), Stop> {
    let palm = palm_check(hand, object, options)?;
    posture.palm.clear();
    posture.palm.extend(palm);
    if hand.is_coupled() || options.tip_contacts || !hand.tendons().is_empty() {
        coupled::close_coupled(hand, object, options.tip_contacts, posture)
            .map_err(|s| s.at(format_args!("coupled closing")))?;
        if let Some(f) = numerical(
            format_args!("coupled closing"),
            &posture.angles,
            &posture.contacts,
        ) {
            return Err(f);
        }
        return closing::poses_of(hand, posture).map_err(|e| Stop::Failed(format!("coupled closing: {e}")));
    }
    let n = hand.fingers().len();
    posture.angles.resize_with(n, Vec::new);
    posture.joints.resize_with(n, Vec::new);
    posture.contacts.resize_with(n, Vec::new);
    let c = &mut scratch.closed;
    for (i, f) in hand.fingers().iter().enumerate() {
        std::mem::swap(&mut c.angles, &mut posture.angles[i]);
        std::mem::swap(&mut c.joints, &mut posture.joints[i]);
        std::mem::swap(&mut c.contacts, &mut posture.contacts[i]);
        let r = closing::close_into(f, i, object, options.tip_contacts, c)
            .map_err(|s| s.at(format_args!("closing finger {i}")));
        if r.is_ok() {
            if let Some(f) = numerical(
                format_args!("closing finger {i}"),
                std::slice::from_ref(&c.angles),
                std::slice::from_ref(&c.contacts),
            ) {
                return Err(f);
            }
        }
        std::mem::swap(&mut c.angles, &mut posture.angles[i]);
        std::mem::swap(&mut c.joints, &mut posture.joints[i]);
        std::mem::swap(&mut c.contacts, &mut posture.contacts[i]);
        r?;
    }
    Ok(())
}
