//! Contact geometry: objects, the enveloping posture (Assumption 6) and its contacts.
//!
//! [`envelop`] closes every finger of a [`Hand`] onto an [`Object`] by the closing rule (see
//! [`closing`](self#closing-rule)) and returns the joint angles and, per link, the contacts:
//! the point on the object's surface, the inward normal there (into the object: the direction
//! in which the link pushes), and the link index. When no enveloping posture exists the
//! [`OutsideReason`] says why; diagrams show such cells as "outside U_G".
//!
//! # Closing rule
//! Joint 1 turns in its closing direction (positive angles) from its lower limit until link 1
//! touches, then joint 2 until link 2 touches, and so on; while a joint closes the links beyond
//! it are not considered. Spheres, and solids of revolution whose axis is normal to a planar
//! finger's plane, take a closed-form circle-tangency path (no mesh queries, no iterative
//! time-of-impact); all other cases advance the joint angle conservatively and refine the touch
//! to `1e-12` rad, with
//! length tolerances [`LENGTH_TOL`] and [`MULTI_CONTACT_TOL`] relative to the object's
//! bounding radius plus the link length.

// # Layout
//
// - `shapes/`: shapes and profiles, their planar sections and bounds, the mesh formats;
// - `queries/`: pairwise queries of a link (capsule core or solid) against a shape;
// - `closing/`: the closing rules that drive those queries (one joint at a time, coupled
//   actuators, Newton on the joint angle with its probes);
// - `at_angles.rs`: postures at given joint angles; `fault.rs`: the failure channel of the
//   queries (`Fault`, `check`); `roots.rs`: the one-dimensional root finders and maximizers they share.
mod at_angles;
mod closing;
mod fault;
mod queries;
mod roots;
mod shapes;

// The files of the three rooms by their own names, as every file of `geometry` calls them.
use closing::{coupled, probe, sweep};
use queries::{cover, ctx, refine, revolution, solid};
#[cfg(feature = "mesh-io")]
use shapes::collada;
#[cfg(feature = "mesh-io")]
pub(crate) use shapes::mesh_io;
use shapes::{hull, profile, section, shape, slabs};

pub use at_angles::{posture_at, ContactOptions, DEFAULT_CONTACT_TOL};
pub use closing::{LENGTH_TOL, MULTI_CONTACT_TOL};
pub use profile::{Profile, ProfileFn};
pub use shape::Shape;

use crate::error::{check_finite, Result, Subject};
use crate::grasp::{PalmContact, Posture};
use crate::kinematics::Hand;
use crate::math::{Isometry3, Point3, Real, Rotation3, UnitVector3, Vector3};

/// An object: a shape placed at a pose (its local origin is the centre of gravity `p_G`), and
/// its weight force `Mg`.
///
/// Fields are private: every object comes from [`Object::try_new`], so its pose and weight are
/// finite.
#[derive(Clone, Debug)]
pub struct Object {
    shape: Shape,
    pose: Isometry3,
    weight: Vector3,
}

impl Object {
    /// A validated object.
    ///
    /// # Errors
    /// A non-finite pose or weight.
    pub fn try_new(shape: Shape, pose: Isometry3, weight: Vector3) -> Result<Self> {
        check_finite(
            Subject::Named("object position"),
            pose.translation.vector.as_slice(),
        )?;
        check_finite(
            Subject::Named("object orientation"),
            pose.rotation.coords.as_slice(),
        )?;
        check_finite(Subject::Weight, weight.as_slice())?;
        Ok(Self { shape, pose, weight })
    }

    /// The shape, in its local frame.
    #[must_use]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Local frame to world: translation `p_G`, rotation the object's orientation.
    #[must_use]
    pub fn pose(&self) -> &Isometry3 {
        &self.pose
    }

    /// The weight force `Mg` (N), applied at `p_G`.
    #[must_use]
    pub fn weight(&self) -> Vector3 {
        self.weight
    }

    /// The centre of gravity `p_G`.
    #[must_use]
    pub fn center_of_gravity(&self) -> Point3 {
        Point3::from(self.pose.translation.vector)
    }

    /// The same object moved to `p_g` with `orientation` (both finite: the caller's scene was
    /// validated).
    #[must_use]
    pub fn placed(&self, p_g: &Point3, orientation: &Rotation3) -> Self {
        Self {
            shape: self.shape.clone(),
            pose: Isometry3::from_parts(p_g.coords.into(), *orientation),
            weight: self.weight,
        }
    }
}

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
    /// The object reaches (crosses) the palm.
    ReachesPalm,
    /// The hand's coupling is not rigid (a joint driven by several actuators, a cycle), so the
    /// closing rule does not apply: give the posture's joint angles ([`posture_at`]).
    NoClosingRule,
}

impl OutsideReason {
    /// A short machine-readable name: `cannot_reach`, `joint_limit`, `penetrates`,
    /// `reaches_palm`, `no_closing_rule`.
    #[must_use]
    pub fn code(&self) -> &'static str {
        match self {
            OutsideReason::CannotReach { .. } => "cannot_reach",
            OutsideReason::JointLimit { .. } => "joint_limit",
            OutsideReason::Penetrates { .. } => "penetrates",
            OutsideReason::ReachesPalm => "reaches_palm",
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
            OutsideReason::NoClosingRule => write!(f, "no_closing_rule"),
        }
    }
}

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

/// Why [`envelop_into`] gives no posture.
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
    fn at(self, place: std::fmt::Arguments<'_>) -> Self {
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

/// The palm rule: `Err` when the object crosses the palm (or its clearance fails), the palm
/// contact when it touches and the options ask for one.
fn palm_check(
    hand: &Hand,
    object: &Object,
    options: &EnvelopOptions,
) -> std::result::Result<Option<PalmContact>, Stop> {
    let (gap, lowest) = closing::palm_clearance(object, &hand.palm_point(), &hand.palm_normal())
        .map_err(|f| Stop::from(f).at(format_args!("palm check")))?;
    let tol = LENGTH_TOL * object.shape.bounding_radius();
    if gap < -tol {
        return Err(Stop::Outside(OutsideReason::ReachesPalm));
    }
    Ok((options.palm_contact && gap <= tol).then_some(PalmContact {
        point: lowest,
        normal: hand.palm_normal(),
        generators: None,
        mu: None,
    }))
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
    if hand.is_coupled() || options.tip_contacts {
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

/// A tilt grid: every product `R(axes[0], t0) * R(axes[1], t1) * ...` over `angles` per axis.
/// With one axis, one rotation per angle. Include `0.0` in `angles` to keep the nominal pose.
#[must_use]
pub fn tilt_grid(axes: &[UnitVector3], angles: &[Real]) -> Vec<Rotation3> {
    let mut out = vec![Rotation3::identity()];
    for a in axes {
        out = out
            .iter()
            .flat_map(|r| angles.iter().map(move |t| r * Rotation3::from_axis_angle(a, *t)))
            .collect();
    }
    out
}

/// Tests: `n - 1` rings of `2 n` points on the ellipsoid of semi-axes `radii` (its poles left
/// out), a convex hull of about `4 n^2` triangles.
#[cfg(test)]
pub(crate) fn ellipsoid_points(n: usize, radii: [Real; 3]) -> Vec<Point3> {
    let mut pts = Vec::new();
    for i in 1..n {
        let th = std::f64::consts::PI * i as Real / n as Real;
        for j in 0..2 * n {
            let ph = std::f64::consts::PI * j as Real / n as Real;
            pts.push(Point3::new(
                radii[0] * th.sin() * ph.cos(),
                radii[1] * th.cos(),
                radii[2] * th.sin() * ph.sin(),
            ));
        }
    }
    pts
}
