//! Finger kinematics (paper 3.1-3.2): revolute chains, forward kinematics and the contact
//! Jacobian `J_ij` with `tau_i = J_i^T f_i` (Eq. 1-6, 11, 14-15).

mod actuator;
mod link;
mod tendon;

pub(crate) use actuator::check_actuators;
pub use actuator::{Actuator, Drive, MAX_RATIO};
pub use link::{LinkPart, LinkShape, LinkSolid, Primitive};
pub use tendon::{Tendon, TendonTerm};

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::{try_unit, DMatrix, DVector, Isometry3, Point3, Real, UnitVector3, Vector3};
use nalgebra::{Translation3, UnitQuaternion};

/// A revolute joint: a point on its axis and the axis direction. Positive angles turn by the
/// right-hand rule about `axis`. (Only revolute joints exist, so no other kind can be built.)
///
/// Fields are private: every joint comes from [`Joint::try_new`] (or [`Joint::new`]), so its
/// origin is finite and its axis a finite unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    origin: Point3,
    axis: UnitVector3,
}

impl Joint {
    /// A joint from an origin and any non-zero axis vector (normalized here).
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::ZeroVector`] for a bad origin or axis.
    pub fn try_new(origin: Point3, axis: Vector3) -> Result<Self> {
        check_finite(Subject::Named("joint origin"), origin.coords.as_slice())?;
        check_finite(Subject::Named("joint axis"), axis.as_slice())?;
        let axis = try_unit(axis).ok_or(Error::ZeroVector {
            what: Subject::Named("joint axis"),
        })?;
        Ok(Self { origin, axis })
    }

    /// A joint from a finite origin and a finite unit axis.
    ///
    /// # Panics
    /// On a non-finite origin or axis (a programmer error; use [`Joint::try_new`] for input).
    #[must_use]
    pub fn new(origin: Point3, axis: UnitVector3) -> Self {
        Self::try_new(origin, axis.into_inner()).expect("a finite origin and a finite unit axis")
    }

    /// A point on the joint axis.
    #[must_use]
    pub fn origin(&self) -> Point3 {
        self.origin
    }

    /// The joint axis (unit).
    #[must_use]
    pub fn axis(&self) -> UnitVector3 {
        self.axis
    }

    /// The same joint after a rigid motion.
    #[must_use]
    pub fn transformed(&self, iso: &Isometry3) -> Self {
        Self {
            origin: iso * self.origin,
            axis: iso.rotation * self.axis,
        }
    }

    /// [`Joint::rotation`] built directly (`p -> R (p - o) + o`, one rotation of the origin
    /// instead of three rigid-motion products): the same motion to rounding, for the closings'
    /// inner loops, whose results do not depend on the last bits of a link's pose.
    #[must_use]
    pub(crate) fn rotation_direct(&self, angle: Real) -> Isometry3 {
        let r = UnitQuaternion::from_axis_angle(&self.axis, angle);
        let t = self.origin.coords - r * self.origin.coords;
        Isometry3::from_parts(Translation3::from(t), r)
    }

    /// The point `p` turned by `angle` about this joint (Rodrigues' formula: one sine and
    /// cosine, no rigid-motion products).
    #[must_use]
    pub(crate) fn turn_point(&self, p: &Point3, angle: Real) -> Point3 {
        let (s, c) = angle.sin_cos();
        let a = self.axis.into_inner();
        let v = p - self.origin;
        self.origin + v * c + a.cross(&v) * s + a * (a.dot(&v) * (1.0 - c))
    }

    /// The rigid motion of turning by `angle` about this joint.
    #[must_use]
    pub fn rotation(&self, angle: Real) -> Isometry3 {
        let o = Translation3::from(self.origin.coords);
        let r = UnitQuaternion::from_axis_angle(&self.axis, angle);
        Isometry3::from_parts(o, UnitQuaternion::identity())
            * Isometry3::from_parts(Translation3::identity(), r)
            * Isometry3::from_parts(o.inverse(), UnitQuaternion::identity())
    }
}

/// The largest joint-limit magnitude (rad) a [`Finger`] accepts: angles past it are not
/// mechanisms, and the closing rule's steps must not round away against them.
pub const MAX_JOINT_ANGLE: Real = 1e3;

/// A line segment (a link's core; the link itself is the capsule of `radius` around it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Proximal end (the link's joint).
    pub a: Point3,
    /// Distal end (the next joint, or the fingertip).
    pub b: Point3,
}

/// A finger: a serial chain of revolute joints, described at zero joint angles in the hand
/// (world) frame, proximal first. Link `k` runs from joint `k` to joint `k + 1` (the last link
/// to `tip`) and is moved by joints `0..=k`; each link has a collision shape ([`LinkShape`]):
/// a capsule around that segment, or a solid.
#[derive(Clone, Debug, PartialEq)]
pub struct Finger {
    joints: Vec<Joint>,
    tip: Point3,
    shapes: Vec<LinkShape>,
    limits: Vec<(Real, Real)>,
}

impl Finger {
    /// A finger from its joints at zero angles, its fingertip, the capsule radius of its links
    /// and each joint's limits `(lo, hi)` in radians.
    ///
    /// # Errors
    /// No joints, limits of the wrong count, with `lo > hi` or past [`MAX_JOINT_ANGLE`], a
    /// negative radius or a non-finite value. A zero-length link (two joints at one point, a
    /// universal joint such as the Shadow hand's knuckles) is an ordinary link.
    pub fn try_new(
        joints: Vec<Joint>,
        tip: Point3,
        link_radius: Real,
        limits: Vec<(Real, Real)>,
    ) -> Result<Self> {
        let shapes = vec![LinkShape::Capsule { radius: link_radius }; joints.len()];
        Self::with_shapes(joints, tip, shapes, limits)
    }

    /// A finger whose links have their own shapes (`shapes[k]` for link `k`).
    ///
    /// # Errors
    /// As [`Finger::try_new`], and a shape count that differs from the joint count.
    pub fn with_shapes(
        joints: Vec<Joint>,
        tip: Point3,
        shapes: Vec<LinkShape>,
        limits: Vec<(Real, Real)>,
    ) -> Result<Self> {
        if joints.is_empty() {
            return Err(Error::NoJoints { finger: 0 });
        }
        if limits.len() != joints.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("joint limits"),
                expected: joints.len(),
                got: limits.len(),
            });
        }
        if shapes.len() != joints.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("link shapes"),
                expected: joints.len(),
                got: shapes.len(),
            });
        }
        check_finite(Subject::Named("fingertip"), tip.coords.as_slice())?;
        for s in &shapes {
            if let LinkShape::Capsule { radius } = s {
                check_finite(Subject::Named("link radius"), &[*radius])?;
                if *radius < 0.0 {
                    return Err(Error::OutOfRange {
                        what: Subject::Named("link radius"),
                        value: *radius,
                        range: ">= 0",
                    });
                }
            }
        }
        for &(lo, hi) in &limits {
            if !lo.is_finite() || !hi.is_finite() || lo > hi {
                return Err(Error::OutOfRange {
                    what: Subject::Named("joint limit lo"),
                    value: lo,
                    range: "a finite number <= the joint's finite upper limit",
                });
            }
            if lo.abs().max(hi.abs()) > MAX_JOINT_ANGLE {
                return Err(Error::OutOfRange {
                    what: Subject::Named("joint limit"),
                    value: if lo.abs() > hi.abs() { lo } else { hi },
                    range: "magnitude at most 1e3 rad",
                });
            }
        }
        let f = Self {
            joints,
            tip,
            shapes,
            limits,
        };
        Ok(f)
    }

    /// Number of joints (= number of links).
    #[must_use]
    pub fn links(&self) -> usize {
        self.joints.len()
    }

    /// The joints at zero angles.
    #[must_use]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The fingertip at zero angles.
    #[must_use]
    pub fn tip(&self) -> Point3 {
        self.tip
    }

    /// The collision shape of link `k`.
    ///
    /// # Panics
    /// If `k >= self.links()`.
    #[must_use]
    pub fn link_shape(&self, k: usize) -> &LinkShape {
        &self.shapes[k]
    }

    /// The largest distance of any point of link `k`'s collision shape from joint `k` (the
    /// core segment's length for a capsule, whose radius the clearance already subtracts).
    ///
    /// # Panics
    /// If `k >= self.links()`.
    #[must_use]
    pub fn link_reach(&self, k: usize) -> Real {
        match &self.shapes[k] {
            LinkShape::Capsule { .. } | LinkShape::None => self.link_length(k),
            LinkShape::Solid(s) => s.reach_from(&self.joints[k].origin).max(self.link_length(k)),
        }
    }

    /// The rigid motion of link `k` at `angles[..k]` with joint `k` at `angle`: zero-angle hand
    /// frame to its place (no allocation).
    ///
    /// # Panics
    /// If `k >= self.links()` or `angles.len() < k`.
    #[must_use]
    pub fn link_motion(&self, angles: &[Real], k: usize, angle: Real) -> Isometry3 {
        let mut t = Isometry3::identity();
        for (j, &q) in self.joints.iter().zip(&angles[..k]) {
            t *= j.rotation(q);
        }
        t * self.joints[k].rotation(angle)
    }

    /// [`Finger::link_motion`] of every link at `angles` (each at its own angle), into `out`:
    /// one rotation per joint instead of one per joint and link, each built directly
    /// ([`Joint::rotation_direct`]: the same motions to rounding).
    pub(crate) fn link_motions_into(&self, angles: &[Real], out: &mut Vec<Isometry3>) {
        out.clear();
        out.resize(self.joints.len().min(angles.len()), Isometry3::identity());
        let t = self.link_motions_from(angles, 0, Isometry3::identity(), out);
        let _ = t;
    }

    /// The motions of links `from..` into `out[from..]`, given `t`, the product of the
    /// rotations of the joints before `from` (as [`Finger::link_motions_into`] builds it);
    /// returns the product of them all. Links before `from` are left as they are.
    pub(crate) fn link_motions_from(
        &self,
        angles: &[Real],
        from: usize,
        mut t: Isometry3,
        out: &mut [Isometry3],
    ) -> Isometry3 {
        for ((j, &q), m) in self.joints.iter().zip(angles).zip(out.iter_mut()).skip(from) {
            t *= j.rotation_direct(q);
            *m = t;
        }
        t
    }

    /// The product of the rotations of joints `0..upto` at `angles`, as
    /// [`Finger::link_motions_from`] builds it.
    pub(crate) fn chain_prefix(&self, angles: &[Real], upto: usize) -> Isometry3 {
        let mut t = Isometry3::identity();
        for (j, &q) in self.joints.iter().zip(&angles[..upto]) {
            t *= j.rotation_direct(q);
        }
        t
    }

    /// Joint limits `(lo, hi)` in radians.
    #[must_use]
    pub fn limits(&self) -> &[(Real, Real)] {
        &self.limits
    }

    /// Length of link `k` (the distance between its joint and the next joint, or the tip).
    ///
    /// # Panics
    /// If `k >= self.links()`.
    #[must_use]
    pub fn link_length(&self, k: usize) -> Real {
        let s = self.link_at_zero(k);
        (s.b - s.a).norm()
    }

    fn link_at_zero(&self, k: usize) -> Segment {
        let b = self.joints.get(k + 1).map_or(self.tip, |j| j.origin);
        Segment {
            a: self.joints[k].origin,
            b,
        }
    }

    /// Forward kinematics: the joints and link segments in the world at `angles`.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for the wrong number of angles, [`Error::NonFinite`] for a
    /// non-finite angle.
    pub fn pose(&self, angles: &[Real]) -> Result<FingerPose> {
        if angles.len() != self.links() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("joint angles"),
                expected: self.links(),
                got: angles.len(),
            });
        }
        check_finite(Subject::Named("joint angles"), angles)?;
        let mut t = Isometry3::identity();
        let mut joints = Vec::with_capacity(self.links());
        let mut links = Vec::with_capacity(self.links());
        for (k, (j, &q)) in self.joints.iter().zip(angles).enumerate() {
            joints.push(j.transformed(&t));
            t *= j.rotation(q);
            let s = self.link_at_zero(k);
            links.push(Segment {
                a: t * s.a,
                b: t * s.b,
            });
        }
        Ok(FingerPose { joints, links })
    }

    /// Joint `k` and link `k` in the world, with `angles[..k]` for the joints before it and
    /// `angle` for joint `k` (later angles are irrelevant); no allocation.
    ///
    /// # Panics
    /// If `k >= self.links()` or `angles.len() < k`.
    #[must_use]
    pub fn link_pose(&self, angles: &[Real], k: usize, angle: Real) -> (Joint, Segment) {
        let mut t = Isometry3::identity();
        for (j, &q) in self.joints.iter().zip(&angles[..k]) {
            t *= j.rotation(q);
        }
        let joint = self.joints[k].transformed(&t);
        t *= self.joints[k].rotation(angle);
        let s = self.link_at_zero(k);
        (
            joint,
            Segment {
                a: t * s.a,
                b: t * s.b,
            },
        )
    }

    /// The same finger after a rigid motion of the whole hand.
    #[must_use]
    pub fn transformed(&self, iso: &Isometry3) -> Self {
        Self {
            joints: self.joints.iter().map(|j| j.transformed(iso)).collect(),
            tip: iso * self.tip,
            shapes: self
                .shapes
                .iter()
                .map(|s| match s {
                    LinkShape::Capsule { radius } => LinkShape::Capsule { radius: *radius },
                    LinkShape::Solid(solid) => LinkShape::Solid(solid.transformed(iso)),
                    LinkShape::None => LinkShape::None,
                })
                .collect(),
            limits: self.limits.clone(),
        }
    }
}

/// A finger at given joint angles: the world joints (what the wrench analysis needs) and links.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerPose {
    /// Joints in the world at these angles, proximal first.
    pub joints: Vec<Joint>,
    /// Link segments in the world at these angles.
    pub links: Vec<Segment>,
}

/// The contact Jacobian `J_ij` (3 x n) of a point `p` on link `link` of a chain whose world
/// joints are `joints`: column `k` is `a_k x (p - o_k)` for `k <= link`, zero beyond (Eq. 1).
/// With `f` the force the finger applies at `p`, the joint torques it holds are `J^T f`.
///
/// # Example
/// ```
/// use forceflow::kinematics::{contact_jacobian, Joint};
/// use forceflow::math::{Point3, Vector3};
/// let j = Joint::try_new(Point3::origin(), Vector3::z()).unwrap();
/// let jac = contact_jacobian(&[j], 0, &Point3::new(1.0, 0.0, 0.0));
/// // A force +y at (1, 0, 0) has moment +1 about +z.
/// approx::assert_relative_eq!((jac.transpose() * Vector3::y())[0], 1.0);
/// ```
#[must_use]
pub fn contact_jacobian(joints: &[Joint], link: usize, p: &Point3) -> DMatrix {
    let mut jac = DMatrix::zeros(3, joints.len());
    for (k, j) in joints.iter().enumerate().take(link + 1) {
        let col = j.axis.cross(&(p - j.origin));
        jac.fixed_view_mut::<3, 1>(0, k).copy_from(&col);
    }
    jac
}

/// Joint torques `J^T f` held by a force `f` applied by link `link` at `p` (Eq. 1).
#[must_use]
pub fn joint_torques(joints: &[Joint], link: usize, p: &Point3, f: &Vector3) -> DVector {
    contact_jacobian(joints, link, p).transpose() * f
}

/// How far outside its limits a held actuator may put a driven joint (rad; rounding of
/// `ratio * angle + offset`): within it the joint is placed on its limit.
pub const HELD_TOLERANCE: Real = 1e-9;

/// How close to a limit of its range a joint rests on it (rad): within it (or beyond the limit)
/// its stop can push back (`grasp::RestingJoint`). A closing leaves an unclosed joint
/// exactly on its limit; 1e-6 rad also takes in a joint state read back from a simulator or an
/// encoder at the stop, and moves a 0.1 m link by 1e-7 m, well inside the contact tolerance.
pub const LIMIT_TOLERANCE: Real = 1e-6;

/// A hand: fingers fixed to a palm. The palm is the plane through `palm_point` with unit normal
/// `palm_normal` pointing into the workspace (toward the fingers and the object).
///
/// By default each joint has its own actuator: the torque command of a hand is one torque per
/// joint, finger by finger (`torques[i][k]` for joint `k` of finger `i`). A coupled hand
/// ([`Hand::with_actuators`]) has one torque per actuator instead.
#[derive(Clone, Debug, PartialEq)]
pub struct Hand {
    fingers: Vec<Finger>,
    palm_point: Point3,
    palm_normal: UnitVector3,
    actuators: Option<Vec<Actuator>>,
    limit_reactions: bool,
    palm_solid: Option<LinkSolid>,
    tendons: Vec<Tendon>,
}

impl Hand {
    /// A validated hand.
    ///
    /// # Errors
    /// A non-finite palm point, or a zero or non-finite palm normal.
    pub fn try_new(fingers: Vec<Finger>, palm_point: Point3, palm_normal: Vector3) -> Result<Self> {
        check_finite(Subject::Named("palm point"), palm_point.coords.as_slice())?;
        check_finite(Subject::Named("palm normal"), palm_normal.as_slice())?;
        let palm_normal = try_unit(palm_normal).ok_or(Error::ZeroVector {
            what: Subject::Named("palm normal"),
        })?;
        Ok(Self {
            fingers,
            palm_point,
            palm_normal,
            actuators: None,
            limit_reactions: true,
            palm_solid: None,
            tendons: Vec::new(),
        })
    }

    /// The same hand with coupled joints: `actuators` lists every actuator (leader joint first
    /// in each). A list in which every actuator drives one joint one to one, in finger and joint
    /// order, is the uncoupled hand.
    ///
    /// # Errors
    /// [`Error::Coupling`] for an index out of range or a joint that no actuator drives.
    pub fn with_actuators(mut self, actuators: Vec<Actuator>) -> Result<Self> {
        let joints: Vec<usize> = self.fingers.iter().map(Finger::links).collect();
        actuator::check_actuators(&actuators, &joints, true)?;
        let plain: Vec<Actuator> = self.default_actuators();
        self.actuators = (actuators != plain).then_some(actuators);
        Ok(self)
    }

    fn default_actuators(&self) -> Vec<Actuator> {
        self.fingers
            .iter()
            .enumerate()
            .flat_map(|(i, f)| {
                (0..f.links()).map(move |k| Actuator::try_new(vec![Drive::direct(i, k)]).expect("one drive"))
            })
            .collect()
    }

    /// The same hand with actuator `actuator` held at `angle`: the limits of every joint it
    /// drives become that joint's angle (`ratio * angle + offset`), and the closing rule places
    /// a held joint there instead of closing it (a spread or abduction joint the planner sets).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] for an unknown actuator, an angle outside the leader's limits, or
    /// one that puts a driven joint more than [`HELD_TOLERANCE`] outside its own limits;
    /// [`Error::NonFinite`].
    pub fn with_held(mut self, actuator: usize, angle: Real) -> Result<Self> {
        check_finite(Subject::Named("held angle"), &[angle])?;
        let acts = self.actuators();
        let a = acts.get(actuator).ok_or(Error::OutOfRange {
            what: Subject::Named("held actuator"),
            value: actuator as Real,
            range: "an actuator index of the hand",
        })?;
        let lead = a.leader();
        let (lo, hi) = self.fingers[lead.finger].limits[lead.joint];
        if !(lo..=hi).contains(&angle) {
            return Err(Error::OutOfRange {
                what: Subject::Named("held angle"),
                value: angle,
                range: "within the leader joint's limits",
            });
        }
        // Every driven joint within its own limits (a follower's may be narrower than its
        // leader's image), to within `HELD_TOLERANCE` (then placed on the limit).
        let mut placed = Vec::with_capacity(a.drives().len());
        for d in a.drives() {
            let q = d.ratio * angle + d.offset;
            let (lo, hi) = self.fingers[d.finger].limits[d.joint];
            if !(lo - HELD_TOLERANCE..=hi + HELD_TOLERANCE).contains(&q) {
                return Err(Error::OutOfRange {
                    what: Subject::Joint {
                        finger: d.finger,
                        joint: d.joint,
                    },
                    value: q,
                    range: "a held actuator puts every joint it drives within that joint's limits",
                });
            }
            placed.push((d, q.clamp(lo, hi)));
        }
        for (d, q) in placed {
            self.fingers[d.finger].limits[d.joint] = (q, q);
        }
        Ok(self)
    }

    /// The same hand with the palm as built: `solid` (hand frame) is the palm's collision
    /// geometry, and the object meets it as a link meets it (an overlap deeper than the contact
    /// tolerance is outside U_G, `geometry::OutsideReason::PenetratesPalm`; a touch
    /// within it a palm contact when palm contacts are on). The palm plane then plays no part.
    #[must_use]
    pub fn with_palm_solid(mut self, solid: LinkSolid) -> Self {
        self.palm_solid = Some(solid);
        self
    }

    /// The same hand with its palm the plane through [`Hand::palm_point`] (its palm geometry, if
    /// any, dropped): the paper's palm.
    #[must_use]
    pub fn with_palm_plane(mut self) -> Self {
        self.palm_solid = None;
        self
    }

    /// The palm's collision geometry ([`Hand::with_palm_solid`]); `None` for a hand whose palm
    /// is the plane through [`Hand::palm_point`] (the paper hand).
    #[must_use]
    pub fn palm_solid(&self) -> Option<&LinkSolid> {
        self.palm_solid.as_ref()
    }

    /// The same hand with joint-limit reactions on (the default: a joint resting on a limit of
    /// its range takes a one-sided reaction from its stop, `grasp::RestingJoint`) or
    /// off (`false`: the paper's model, every joint exactly torque-controlled wherever it is).
    #[must_use]
    pub fn with_limit_reactions(mut self, on: bool) -> Self {
        self.limit_reactions = on;
        self
    }

    /// The same hand with fixed tendons ([`Tendon`]: one-sided reactions at their limits in
    /// the statics; a tendon's follower moves with its other joint in closings).
    ///
    /// # Errors
    /// [`Error::Coupling`] for a finger or joint out of range, or a follower whose joint is
    /// not the one joint, at ratio 1, of an actuator of its own, or whose other joint is
    /// itself a tendon's follower.
    pub fn with_tendons(mut self, tendons: Vec<Tendon>) -> Result<Self> {
        let acts = self.actuators();
        for t in &tendons {
            let err = |why: &str| Error::Coupling {
                reason: format!("tendon {:?}: {why}", t.name()),
            };
            let f = self
                .fingers
                .get(t.finger())
                .ok_or_else(|| err("no such finger"))?;
            if t.terms().iter().any(|u| u.joint >= f.links()) {
                return Err(err("no such joint"));
            }
            if let Some((fj, _, _, _)) = t.taut_follower() {
                let own = acts.iter().any(|a| a.drives() == [Drive::direct(t.finger(), fj)]);
                if !own {
                    return Err(err("its follower is not a joint with an actuator of its own"));
                }
            }
        }
        for t in &tendons {
            if let Some((_, lj, _, _)) = t.taut_follower() {
                let chained = tendons
                    .iter()
                    .filter_map(|u| u.taut_follower().map(|x| (u.finger(), x.0)))
                    .any(|x| x == (t.finger(), lj));
                if chained {
                    return Err(Error::Coupling {
                        reason: format!("tendon {:?}: its leader follows another tendon", t.name()),
                    });
                }
            }
        }
        self.tendons = tendons;
        Ok(self)
    }

    /// The hand's fixed tendons ([`Hand::with_tendons`]).
    #[must_use]
    pub fn tendons(&self) -> &[Tendon] {
        &self.tendons
    }

    /// Whether joints resting on a limit take reactions from their stops
    /// ([`Hand::with_limit_reactions`]).
    #[must_use]
    pub fn limit_reactions(&self) -> bool {
        self.limit_reactions
    }

    /// Whether actuator `a` is held (its leader joint's limits coincide): the closing rule places
    /// it, and the statics treat its joints as held in position (their torque is free).
    #[must_use]
    pub fn is_held(&self, a: &Actuator) -> bool {
        let l = a.leader();
        self.fingers
            .get(l.finger)
            .and_then(|f| f.limits.get(l.joint))
            .is_some_and(|&(lo, hi)| lo == hi)
    }

    /// Whether some actuator is held ([`Hand::is_held`]).
    #[must_use]
    pub fn has_held(&self) -> bool {
        // Without coupling every joint leads its own actuator: no list to build (the diagram
        // asks this once per cell).
        match &self.actuators {
            Some(acts) => acts.iter().any(|a| self.is_held(a)),
            None => self
                .fingers
                .iter()
                .flat_map(|f| &f.limits)
                .any(|&(lo, hi)| lo == hi),
        }
    }

    /// Whether some actuator drives more than one joint (or at a ratio other than 1).
    #[must_use]
    pub fn is_coupled(&self) -> bool {
        self.actuators.is_some()
    }

    /// Every actuator, in command order (one per joint, finger by finger, when uncoupled).
    #[must_use]
    pub fn actuators(&self) -> Vec<Actuator> {
        self.actuators.clone().unwrap_or_else(|| self.default_actuators())
    }

    /// Whether every joint is driven by exactly one actuator, so that joint angles follow from
    /// actuator angles (mimic groups; not a general transmission).
    #[must_use]
    pub fn is_rigid(&self) -> bool {
        let joints: Vec<usize> = self.fingers.iter().map(Finger::links).collect();
        actuator::is_rigid(&self.actuators(), &joints)
    }

    /// Joint angles, finger by finger, from one angle per actuator (`q_j = ratio_j q_a +
    /// offset_j`).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for the wrong count, [`Error::NonFinite`], or
    /// [`Error::Coupling`] when the coupling is not rigid.
    pub fn joint_angles(&self, actuator_angles: &[Real]) -> Result<Vec<Vec<Real>>> {
        let acts = self.actuators();
        if actuator_angles.len() != acts.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("actuator angles"),
                expected: acts.len(),
                got: actuator_angles.len(),
            });
        }
        check_finite(Subject::Named("actuator angles"), actuator_angles)?;
        if !self.is_rigid() {
            return Err(Error::Coupling {
                reason:
                    "joint angles follow from actuator angles only when every joint has exactly one actuator"
                        .into(),
            });
        }
        let mut q: Vec<Vec<Real>> = self.fingers.iter().map(|f| vec![0.0; f.links()]).collect();
        for (a, &qa) in acts.iter().zip(actuator_angles) {
            for d in a.drives() {
                q[d.finger][d.joint] = d.ratio * qa + d.offset;
            }
        }
        Ok(q)
    }

    /// One angle per actuator (the command order) from a posture's joint angles, finger by
    /// finger: each actuator's angle from its leader joint (`(q - offset) / ratio`), the
    /// inverse of [`Hand::joint_angles`] on the joints it reads.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when `joint_angles` does not have the hand's fingers and
    /// joints, [`Error::NonFinite`].
    pub fn actuator_angles(&self, joint_angles: &[Vec<Real>]) -> Result<Vec<Real>> {
        if joint_angles.len() != self.fingers.len()
            || joint_angles
                .iter()
                .zip(&self.fingers)
                .any(|(q, f)| q.len() != f.links())
        {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("joint angles (fingers and joints of the hand)"),
                expected: self.fingers.len(),
                got: joint_angles.len(),
            });
        }
        for q in joint_angles {
            check_finite(Subject::Named("joint angles"), q)?;
        }
        Ok(self
            .actuators()
            .iter()
            .map(|a| {
                let d = a.leader();
                (joint_angles[d.finger][d.joint] - d.offset) / d.ratio
            })
            .collect())
    }

    /// The fingers, in a fixed order.
    #[must_use]
    pub fn fingers(&self) -> &[Finger] {
        &self.fingers
    }

    /// A point on the palm plane.
    #[must_use]
    pub fn palm_point(&self) -> Point3 {
        self.palm_point
    }

    /// The palm normal, pointing into the workspace.
    #[must_use]
    pub fn palm_normal(&self) -> UnitVector3 {
        self.palm_normal
    }

    /// The same hand after a rigid motion.
    #[must_use]
    pub fn transformed(&self, iso: &Isometry3) -> Self {
        Self {
            fingers: self.fingers.iter().map(|f| f.transformed(iso)).collect(),
            palm_point: iso * self.palm_point,
            palm_normal: iso.rotation * self.palm_normal,
            actuators: self.actuators.clone(),
            limit_reactions: self.limit_reactions,
            palm_solid: self.palm_solid.as_ref().map(|s| s.transformed(iso)),
            tendons: self.tendons.clone(),
        }
    }
}
