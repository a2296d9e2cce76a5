//! Postures a planner already has: the contacts of a hand at given joint angles and object
//! pose, counting every link-object pair whose gap is within a distance tolerance.

use super::closing::palm_clearance;
use super::fault::Fault;
use super::object::Object;
use super::queries::ctx::Ctx;
use super::queries::solid;
use crate::error::{Error, Result, Subject};
use crate::grasp::{Contact, PalmContact, Posture};
use crate::kinematics::{Hand, LinkShape};
use crate::math::Real;

/// Relative default of [`ContactOptions::tolerance`]: `1e-3` times the object's bounding
/// radius (40 um on a 0.04 m sphere).
pub const DEFAULT_CONTACT_TOL: Real = 1e-3;

/// Options of [`posture_at`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct ContactOptions {
    /// A link-object pair whose gap is at most this (m) is a contact; a penetration deeper than
    /// it is an error. `None`: [`DEFAULT_CONTACT_TOL`] times the object's bounding radius.
    pub tolerance: Option<Real>,
    /// Add a palm contact when the object is within the tolerance of the palm.
    pub palm_contact: bool,
}

/// The posture of `hand` at joint `angles` (`angles[i][k]`, finger by finger) around `object`:
/// every link whose gap to the object is within the tolerance touches it, at each local
/// minimum of the gap (several on a link across a concave region), the contact point on the
/// object's surface with its inward normal.
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`] for bad angles, a non-positive
/// tolerance ([`Error::OutOfRange`]), and [`Error::Penetration`] naming the finger and link
/// when a link is inside the object deeper than the tolerance, [`Error::CrossesPalm`] when the
/// object reaches through the palm plane deeper than it, [`Error::NumericalFailure`] for a NaN
/// gap or a nearest-point proof that did not close, naming the finger, the link and the
/// computation (a link is never reported clear because its proof failed).
pub fn posture_at(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    options: &ContactOptions,
) -> Result<Posture> {
    let fingers = hand.fingers();
    let tol = checked(hand, object, angles, options)?;
    let mut posture = Posture::default();
    for (i, (f, q)) in fingers.iter().zip(angles).enumerate() {
        // Checks the angle count and finiteness.
        let pose = f.pose(q)?;
        let mut contacts = Vec::new();
        for k in 0..f.links() {
            let at = Gauge {
                finger: i,
                link: k,
                tol,
                scale: object.shape().bounding_radius() + f.link_reach(k),
            };
            match f.link_shape(k) {
                LinkShape::Capsule { radius } => {
                    capsule_contacts(&Ctx::new(object, *radius), &pose.links[k], &at, &mut contacts)?;
                }
                LinkShape::None => {}
                LinkShape::Solid(s) => {
                    let motion = f.link_motion(q, k, q[k]);
                    solid_contacts(s, &motion, object, f.link_reach(k), &at, &mut contacts)?;
                }
            }
        }
        posture.angles.push(q.clone());
        posture.joints.push(pose.joints);
        posture.contacts.push(contacts);
    }
    posture.palm.extend(palm_contact(hand, object, options, tol)?);
    Ok(posture)
}

/// One angle list per finger, and the contact tolerance `options` give for `object`
/// (positive and finite).
///
/// # Errors
/// [`Error::DimensionMismatch`] for another finger count, [`Error::OutOfRange`] for a bad
/// tolerance.
pub(crate) fn checked(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    options: &ContactOptions,
) -> Result<Real> {
    check_fingers(hand, angles)?;
    let tol = options
        .tolerance
        .unwrap_or(DEFAULT_CONTACT_TOL * object.shape().bounding_radius());
    if !(tol.is_finite() && tol > 0.0) {
        return Err(Error::OutOfRange {
            what: Subject::Named("contact tolerance"),
            value: tol,
            range: "> 0 and finite",
        });
    }
    Ok(tol)
}

/// Refuses angles that are not one list per finger of `hand`.
///
/// # Errors
/// [`Error::DimensionMismatch`].
pub(crate) fn check_fingers(hand: &Hand, angles: &[Vec<Real>]) -> Result<()> {
    let fingers = hand.fingers().len();
    if angles.len() != fingers {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("joint angles (fingers)"),
            expected: fingers,
            got: angles.len(),
        });
    }
    Ok(())
}

/// Where a link's gaps are measured and against what: finger and link, the tolerance, and
/// the length scale of coincidence tests.
struct Gauge {
    finger: usize,
    link: usize,
    tol: Real,
    scale: Real,
}

impl Gauge {
    /// A gap's verdict: `Ok(true)` a contact, `Ok(false)` clear, an error for a penetration
    /// deeper than the tolerance or a NaN gap (never a contact nor "clear").
    fn touches(&self, gap: Real) -> Result<bool> {
        if gap.is_nan() {
            return Err(Error::NumericalFailure {
                place: format!(
                    "contacts at given angles, finger {} link {}: a gap is NaN",
                    self.finger, self.link
                ),
            });
        }
        if gap < -self.tol {
            return Err(Error::Penetration {
                finger: self.finger,
                link: self.link,
                depth: -gap,
                tolerance: self.tol,
            });
        }
        Ok(gap <= self.tol)
    }

    /// A failed proof or query on this link as the typed error naming finger, link and
    /// computation (never an empty contact list).
    fn failed(&self, what: &str, fault: Fault) -> Error {
        Error::NumericalFailure {
            place: format!(
                "contacts at given angles, finger {} link {}, {what}: {fault}",
                self.finger, self.link
            ),
        }
    }
}

/// A capsule link's contacts: one at each local minimum of its core's distance within the
/// tolerance (distinct points only).
fn capsule_contacts(
    ctx: &Ctx<'_>,
    seg: &crate::kinematics::Segment,
    at: &Gauge,
    contacts: &mut Vec<Contact>,
) -> Result<()> {
    let minima = ctx
        .minima(seg, (0.0, ctx.rc + at.tol))
        .map_err(|e| at.failed("the capsule's gap minima", e))?;
    for (t, d) in minima {
        if !at.touches(d - ctx.rc)? {
            continue;
        }
        let c = ctx.contact_at(at.link, &(seg.a + (seg.b - seg.a) * t));
        if !contacts
            .iter()
            .any(|d: &Contact| d.link == at.link && (d.point - c.point).norm() <= 1e-9 * at.scale)
        {
            contacts.push(c);
        }
    }
    Ok(())
}

/// A solid link's contacts: the surface points within the tolerance ([`solid::hits`]); with
/// none, the link is clear or wholly inside the object (a penetration).
fn solid_contacts(
    s: &crate::kinematics::LinkSolid,
    motion: &crate::math::Isometry3,
    object: &Object,
    reach: Real,
    at: &Gauge,
    contacts: &mut Vec<Contact>,
) -> Result<()> {
    let hits = solid::hits(s, motion, object, at.tol, solid::MERGE * reach, at.scale)
        .map_err(|e| at.failed("the solid's surface points within the tolerance", e))?;
    if hits.is_empty() {
        // Only a penetration matters here: no surface point is within the tolerance.
        let c = solid::clearance(s, motion, object, at.scale)
            .map_err(|e| at.failed("the solid's clearance", e))?;
        if c < -at.tol {
            at.touches(c)?;
        }
    }
    for h in hits {
        at.touches(h.gap)?;
        contacts.push(Contact::new(at.link, h.point, h.normal));
    }
    Ok(())
}

/// The palm contacts when asked for and the object is within the tolerance of the palm; an
/// error when it crosses the palm plane, or penetrates the palm's collision geometry, deeper
/// than that.
fn palm_contact(
    hand: &Hand,
    object: &Object,
    options: &ContactOptions,
    tol: Real,
) -> Result<Vec<PalmContact>> {
    if let Some(solid) = hand.palm_solid() {
        let scale = object.shape.bounding_radius();
        let failed = |e| Error::NumericalFailure {
            place: format!("contacts at given angles, the object against the palm's geometry: {e}"),
        };
        return match crate::geometry::envelop::palm_solid_contacts(
            solid,
            object,
            tol,
            scale,
            options.palm_contact,
        )
        .map_err(failed)?
        {
            Some(c) => Ok(c),
            None => {
                let depth = -crate::geometry::queries::solid::clearance(
                    solid,
                    &crate::math::Isometry3::identity(),
                    object,
                    scale,
                )
                .map_err(failed)?;
                Err(Error::PenetratesPalm {
                    depth,
                    tolerance: tol,
                })
            }
        };
    }
    let (gap, lowest) = palm_clearance(object, &hand.palm_point(), &hand.palm_normal()).map_err(|e| {
        Error::NumericalFailure {
            place: format!("contacts at given angles, the object's clearance above the palm: {e}"),
        }
    })?;
    if gap < -tol {
        return Err(Error::CrossesPalm {
            depth: -gap,
            tolerance: tol,
        });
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

/// How far the contact set of [`posture_at`] (same arguments) is from changing: the smallest
/// `|gap - tolerance|` over every local minimum of every link's gap to the object (and the
/// palm's, with palm contacts on), capped at the tolerance (a minimum farther than twice the
/// tolerance is at least that far). A contact appears or vanishes where a gap crosses the
/// tolerance, so a derivative of [`posture_at`]'s values holds while the object and the links
/// move by less than this (at unit rate of the gap); where it is 0 the values jump.
///
/// # Errors
/// As [`posture_at`], for the angles, the tolerance and a failed gap query (never a margin
/// read from a failed proof).
pub fn contact_margin(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    options: &ContactOptions,
) -> Result<Real> {
    let fingers = hand.fingers();
    let scale = object.shape().bounding_radius();
    let tol = checked(hand, object, angles, options)?;
    let mut margin = tol;
    let mut note = |gap: Real| {
        if gap.is_nan() {
            return Err(Error::NumericalFailure {
                place: "the contact margin at given angles: a gap is NaN".into(),
            });
        }
        margin = margin.min((gap - tol).abs());
        Ok(())
    };
    for (i, (f, q)) in fingers.iter().zip(angles).enumerate() {
        let pose = f.pose(q)?;
        for k in 0..f.links() {
            let at = Gauge {
                finger: i,
                link: k,
                tol,
                scale: scale + f.link_reach(k),
            };
            match f.link_shape(k) {
                LinkShape::Capsule { radius } => {
                    let ctx = Ctx::new(object, *radius);
                    let minima = ctx
                        .minima(&pose.links[k], (0.0, ctx.rc + 2.0 * tol))
                        .map_err(|e| at.failed("the capsule's gap minima", e))?;
                    for (_, d) in minima {
                        note(d - ctx.rc)?;
                    }
                }
                LinkShape::None => {}
                LinkShape::Solid(s) => {
                    let motion = f.link_motion(q, k, q[k]);
                    let hits = solid::hits(
                        s,
                        &motion,
                        object,
                        2.0 * tol,
                        solid::MERGE * f.link_reach(k),
                        at.scale,
                    )
                    .map_err(|e| at.failed("the solid's surface points within twice the tolerance", e))?;
                    for h in hits {
                        note(h.gap)?;
                    }
                }
            }
        }
    }
    if options.palm_contact {
        let failed = |e| Error::NumericalFailure {
            place: format!("the contact margin at given angles, the object against the palm: {e}"),
        };
        if let Some(palm) = hand.palm_solid() {
            let at = crate::math::Isometry3::identity();
            let reach = scale + palm.reach_from(&crate::math::Point3::origin());
            for h in solid::hits(palm, &at, object, 2.0 * tol, solid::MERGE * reach, scale).map_err(failed)? {
                note(h.gap)?;
            }
        } else {
            let (gap, _) = palm_clearance(object, &hand.palm_point(), &hand.palm_normal()).map_err(failed)?;
            note(gap)?;
        }
    }
    Ok(margin)
}
