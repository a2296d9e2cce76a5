//! Postures a planner already has: the contacts of a hand at given joint angles and object
//! pose, counting every link-object pair whose gap is within a distance tolerance.

use super::closing::palm_clearance;
use super::ctx::Ctx;
use super::{solid, Object};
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
/// when a link is inside the object deeper than the tolerance (or the object crosses the palm,
/// reported as [`Error::OutOfRange`] on the palm).
pub fn posture_at(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    options: &ContactOptions,
) -> Result<Posture> {
    let fingers = hand.fingers();
    if angles.len() != fingers.len() {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("joint angles (fingers)"),
            expected: fingers.len(),
            got: angles.len(),
        });
    }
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
    let mut posture = Posture::default();
    for (i, (f, q)) in fingers.iter().zip(angles).enumerate() {
        // Checks the angle count and finiteness.
        let pose = f.pose(q)?;
        let mut contacts = Vec::new();
        for k in 0..f.links() {
            let scale = object.shape().bounding_radius() + f.link_reach(k);
            let penetration = |depth: Real| Error::Penetration {
                finger: i,
                link: k,
                depth,
                tolerance: tol,
            };
            match f.link_shape(k) {
                LinkShape::Capsule { radius } => {
                    let ctx = Ctx::new(object, *radius);
                    let seg = pose.links[k];
                    for (t, d) in ctx.minima(&seg) {
                        let gap = d - radius;
                        if gap < -tol {
                            return Err(penetration(-gap));
                        }
                        if gap > tol {
                            continue;
                        }
                        let c = ctx.contact_at(k, &(seg.a + (seg.b - seg.a) * t));
                        if !contacts
                            .iter()
                            .any(|d: &Contact| d.link == k && (d.point - c.point).norm() <= 1e-9 * scale)
                        {
                            contacts.push(c);
                        }
                    }
                }
                LinkShape::None => {}
                LinkShape::Solid(s) => {
                    let motion = f.link_motion(q, k, q[k]);
                    let hits = solid::hits(s, &motion, object, tol, solid::MERGE * f.link_reach(k), scale);
                    // No surface within the tolerance: clear, or wholly inside the object.
                    if hits.is_empty() {
                        let c = solid::clearance(s, &motion, object, scale);
                        if c < -tol {
                            return Err(penetration(-c));
                        }
                    }
                    for h in hits {
                        if h.gap < -tol {
                            return Err(penetration(-h.gap));
                        }
                        contacts.push(Contact::new(k, h.point, h.normal));
                    }
                }
            }
        }
        posture.angles.push(q.clone());
        posture.joints.push(pose.joints);
        posture.contacts.push(contacts);
    }
    let (gap, lowest) = palm_clearance(object, &hand.palm_point(), &hand.palm_normal());
    if gap < -tol {
        return Err(Error::OutOfRange {
            what: Subject::Named("object clearance above the palm"),
            value: gap,
            range: ">= minus the contact tolerance",
        });
    }
    if options.palm_contact && gap <= tol {
        posture.palm.push(PalmContact {
            point: lowest,
            normal: hand.palm_normal(),
            generators: None,
            mu: None,
        });
    }
    Ok(posture)
}
