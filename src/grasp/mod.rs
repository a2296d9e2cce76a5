//! The data of one grasp: contacts, the posture that geometry finds, and the grasp state that
//! the wrench analysis takes. This module sits below both `geometry` (which produces
//! [`Posture`]s) and `wrench` (which consumes [`GraspState`]s); the torque command and the
//! friction model join a posture in one place, [`GraspState::from_posture`].

mod command;
pub use command::Command;

use crate::error::{check_finite, Error, Result, Subject};
use crate::friction::FrictionModel;
use crate::kinematics::{Drive, Joint};
use crate::math::{Point3, Real, UnitVector3, Vector3};

/// A contact between a finger link and the object.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The link that touches (link `k` is moved by joints `0..=k`).
    pub link: usize,
    /// The contact point (world).
    pub point: Point3,
    /// The inward normal: the direction in which the link pushes the object.
    pub normal: UnitVector3,
    /// Explicit cone generators replacing the friction model's cone at this contact.
    pub generators: Option<Vec<UnitVector3>>,
    /// A friction coefficient of this contact (links of different materials), replacing the
    /// model's `mu`; the model's cone kind and edge count still apply.
    pub mu: Option<Real>,
}

impl Contact {
    /// A contact with the model's cone and coefficient.
    #[must_use]
    pub fn new(link: usize, point: Point3, normal: UnitVector3) -> Self {
        Self {
            link,
            point,
            normal,
            generators: None,
            mu: None,
        }
    }
}

/// A contact between the palm and the object: no joint torque constrains its force.
#[derive(Clone, Debug, PartialEq)]
pub struct PalmContact {
    /// The contact point (world).
    pub point: Point3,
    /// The inward normal (palm pushing the object).
    pub normal: UnitVector3,
    /// Explicit cone generators replacing the friction model's cone.
    pub generators: Option<Vec<UnitVector3>>,
    /// A friction coefficient of this contact, replacing the model's `mu`.
    pub mu: Option<Real>,
}

/// An enveloping posture: per finger, its joint angles, its world joints and its contacts.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Posture {
    /// Joint angles per finger (radians).
    pub angles: Vec<Vec<Real>>,
    /// World joints at the posture, per finger.
    pub joints: Vec<Vec<Joint>>,
    /// Contacts per finger (each names its link).
    pub contacts: Vec<Vec<Contact>>,
    /// Palm contacts.
    pub palm: Vec<PalmContact>,
}

/// One finger of a grasp state: its joints at the posture's angles (world), its torque command
/// and its contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerState {
    /// World joints at the posture, proximal first.
    pub joints: Vec<Joint>,
    /// Commanded joint torques (N m, positive = about the joint axis), one per joint.
    pub torques: Vec<Real>,
    /// Contacts on this finger's links.
    pub contacts: Vec<Contact>,
}

/// One actuator of a coupled grasp state: the joints it drives (with their ratios) and its
/// commanded torque, which balances `sum_j ratio_j (J_j^T f)` (virtual work).
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorCommand {
    /// The joints it drives. Offsets play no part in the statics.
    pub drives: Vec<Drive>,
    /// Commanded torque (N m, positive = about the leader joint's axis).
    pub torque: Real,
}

impl ActuatorCommand {
    /// The actuators of a transmission matrix `t` (actuators x joints): row `a` drives joint
    /// `joints[j]` (as `(finger, joint)`) at ratio `t[(a, j)]` where it is non-zero, and carries
    /// `torques[a]`. The actuator's torque then balances `sum_j t[(a, j)] (J_j^T f)`, a joint in
    /// no row is held in position, and a joint in several rows is tendon-coupled.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`] (rows x columns) when `joints` or `torques` do not match the
    /// matrix,
    /// [`Error::NonFinite`], or [`Error::Coupling`] for a row without a non-zero entry.
    pub fn from_matrix(
        t: &crate::math::DMatrix,
        joints: &[(usize, usize)],
        torques: &[Real],
    ) -> Result<Vec<Self>> {
        if t.ncols() != joints.len() || t.nrows() != torques.len() {
            return Err(Error::ShapeMismatch {
                what: Subject::Named("transmission matrix (actuators x joints)"),
                expected: (torques.len(), joints.len()),
                got: (t.nrows(), t.ncols()),
            });
        }
        check_finite(Subject::Named("transmission matrix"), t.as_slice())?;
        check_finite(Subject::Named("actuator torques"), torques)?;
        (0..t.nrows())
            .map(|a| {
                let drives: Vec<Drive> = joints
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| t[(a, j)] != 0.0)
                    .map(|(j, &(finger, joint))| Drive {
                        finger,
                        joint,
                        ratio: t[(a, j)],
                        offset: 0.0,
                    })
                    .collect();
                if drives.is_empty() {
                    return Err(Error::Coupling {
                        reason: format!("transmission row {a} drives no joint"),
                    });
                }
                Ok(Self {
                    drives,
                    torque: torques[a],
                })
            })
            .collect()
    }
}

/// Which end of its range a joint rests on ([`RestingJoint`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde-serialize",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "lowercase")
)]
pub enum Limit {
    /// The lower limit: the stop pushes the joint toward larger angles (a reaction `r >= 0`).
    Lower,
    /// The upper limit: the stop pushes toward smaller angles (`r <= 0`).
    Upper,
}

impl Limit {
    /// The limit of the range `(lo, hi)` that `x` rests on, within `tol` of it or beyond it;
    /// none inside the range or for a range of one value (held in position).
    #[must_use]
    pub fn at(x: Real, (lo, hi): (Real, Real), tol: Real) -> Option<Self> {
        if lo == hi {
            None
        } else if x <= lo + tol {
            Some(Limit::Lower)
        } else if x >= hi - tol {
            Some(Limit::Upper)
        } else {
            None
        }
    }

    /// The sign of the torque the stop can apply about the joint's axis.
    #[must_use]
    pub fn sign(self) -> Real {
        match self {
            Limit::Lower => 1.0,
            Limit::Upper => -1.0,
        }
    }

    /// `"lower"` or `"upper"`, as the JSON outputs write it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Limit::Lower => "lower",
            Limit::Upper => "upper",
        }
    }
}

/// A joint resting on a limit of its range: besides its commanded torque it takes a one-sided
/// reaction `r` from its stop, so its torque balance is `tau_j + r = (J^T f)_j` with
/// `r` of [`Limit::sign`] (for a coupled hand the reaction enters every actuator row that drives
/// the joint at that row's ratio, by virtual work).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde-serialize", derive(serde::Serialize, serde::Deserialize))]
pub struct RestingJoint {
    /// Finger index.
    pub finger: usize,
    /// Joint index within the finger.
    pub joint: usize,
    /// Which limit it rests on.
    pub limit: Limit,
}

/// A fixed tendon at a limit of its range ([`crate::kinematics::Tendon`]): its reaction
/// `lambda * coef_j` enters the torque balance of each of its joints, `lambda` of
/// [`Limit::sign`] (`>= 0` at the lower limit), so joint `j`'s balance is
/// `tau_j + r_j + lambda coef_j = (J^T f)_j` (through every actuator row that drives `j`, at
/// that row's ratio, for a coupled hand).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde-serialize", derive(serde::Serialize, serde::Deserialize))]
pub struct TautTendon {
    /// The tendon's name.
    pub name: String,
    /// Finger index (a tendon's joints are of one finger).
    pub finger: usize,
    /// `(joint, coef)` per joint of the tendon.
    pub terms: Vec<(usize, Real)>,
    /// Which limit it is at.
    pub limit: Limit,
}

/// A posture with a torque command: everything Phi depends on.
///
/// Valid ([`GraspState::validate`]) when every value is finite, every finger has joints,
/// `torques` has one entry per joint, every contact names an existing link, explicit generator
/// lists are non-empty and per-contact coefficients are non-negative; unit types already exclude
/// zero normals.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspState {
    /// The fingers.
    pub fingers: Vec<FingerState>,
    /// Palm contacts (none in the paper's lifting phase).
    pub palm: Vec<PalmContact>,
    /// The friction model of every contact (its `mu` unless the contact has its own).
    pub friction: FrictionModel,
    /// The object's weight force `Mg` (N).
    pub weight: Vector3,
    /// The centre of gravity `r_G`: moments are taken about it.
    pub center_of_gravity: Point3,
    /// The actuators of a coupled hand, carrying the torque command; then every finger's
    /// `torques` is empty, and a joint that no actuator drives is held in position (its torque
    /// is free). Empty for a hand with one actuator per joint (the command is then
    /// `fingers[i].torques`).
    pub actuators: Vec<ActuatorCommand>,
    /// Joints resting on a limit of their range, each taking a one-sided reaction from its
    /// stop ([`RestingJoint`]; [`GraspState::rest_on_limits`] finds them). Empty in the paper's
    /// model: every joint exactly torque-controlled. A joint listed here that no actuator row
    /// drives (held in position) needs no reaction and gets none.
    pub at_limit: Vec<RestingJoint>,
    /// Fixed tendons at a limit of their range, each taking a one-sided reaction along its
    /// coefficients ([`TautTendon`]; [`GraspState::rest_on_limits`] finds them). Empty for a
    /// hand without tendons.
    pub taut_tendons: Vec<TautTendon>,
    /// A tolerance per torque row (N m, `>= 0`): the command is then every torque in
    /// `tau +- delta`, and Phi is the set of wrenches some command of that box produces (one
    /// polytope: the torques are bounded variables of the same LP). One entry per joint finger
    /// by finger (the per-joint form), or one per entry of `actuators`; empty for an exact
    /// command. [`GraspState::set_torque_tolerance`] fills it from a hand-level
    /// [`TorqueTolerance`].
    pub torque_tolerance: Vec<Real>,
}

/// How far the applied torques may stray from the command ([`GraspState::torque_tolerance`]).
#[derive(Clone, Debug, PartialEq)]
pub enum TorqueTolerance {
    /// `delta = fraction * |tau|` for every actuator (`0.05`: five percent).
    Relative(Real),
    /// `delta` per actuator of the hand, in command order (N m).
    Absolute(Vec<Real>),
}

impl TorqueTolerance {
    /// Checks the tolerance for a hand of `actuators` actuators: a finite fraction `>= 0`, or
    /// one finite tolerance `>= 0` per actuator.
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::OutOfRange`] for a negative value, or
    /// [`Error::DimensionMismatch`] for an absolute list of the wrong length.
    pub fn check(&self, actuators: usize) -> Result<()> {
        match self {
            TorqueTolerance::Relative(r) => {
                check_finite(Subject::Named("relative torque tolerance"), &[*r])?;
                if *r < 0.0 {
                    return Err(Error::OutOfRange {
                        what: Subject::Named("relative torque tolerance"),
                        value: *r,
                        range: "a fraction >= 0",
                    });
                }
            }
            TorqueTolerance::Absolute(d) => {
                if d.len() != actuators {
                    return Err(Error::DimensionMismatch {
                        what: Subject::Named("torque tolerance (one per actuator)"),
                        expected: actuators,
                        got: d.len(),
                    });
                }
                check_finite(Subject::Named("torque tolerance"), d)?;
                if let Some(&v) = d.iter().find(|v| **v < 0.0) {
                    return Err(Error::OutOfRange {
                        what: Subject::Named("torque tolerance"),
                        value: v,
                        range: "a tolerance >= 0 (N m)",
                    });
                }
            }
        }
        Ok(())
    }
}

impl GraspState {
    /// A posture joined with its torque command (`torques[i]` for finger `i`; a missing finger
    /// gets an empty command, which [`GraspState::validate`] refuses), the friction model and
    /// the object's weight `Mg` at its centre of gravity.
    /// No joint rests on a limit (this takes no hand):
    /// [`GraspState::rest_on_limits`] finds them, as [`GraspState::for_hand`] does.
    #[must_use]
    pub fn from_posture(
        posture: Posture,
        torques: &[Vec<Real>],
        friction: FrictionModel,
        weight: Vector3,
        center_of_gravity: Point3,
    ) -> Self {
        let fingers = posture
            .joints
            .into_iter()
            .zip(posture.contacts)
            .enumerate()
            .map(|(i, (joints, contacts))| FingerState {
                joints,
                torques: torques.get(i).cloned().unwrap_or_default(),
                contacts,
            })
            .collect();
        Self {
            fingers,
            palm: posture.palm,
            friction,
            weight,
            center_of_gravity,
            actuators: Vec::new(),
            at_limit: Vec::new(),
            taut_tendons: Vec::new(),
            torque_tolerance: Vec::new(),
        }
    }

    /// A posture of a coupled hand joined with one torque per actuator (`actuators[a]` and
    /// `torques[a]`), the friction model and the weight.
    #[must_use]
    pub fn from_posture_coupled(
        posture: Posture,
        actuators: &[crate::kinematics::Actuator],
        torques: &[Real],
        friction: FrictionModel,
        weight: Vector3,
        center_of_gravity: Point3,
    ) -> Self {
        let mut s = Self::from_posture(posture, &[], friction, weight, center_of_gravity);
        s.actuators = actuators
            .iter()
            .zip(torques)
            .map(|(a, &t)| ActuatorCommand {
                drives: a.drives().to_vec(),
                torque: t,
            })
            .collect();
        s
    }

    /// A posture of `hand` joined with one torque per actuator (`torques[a]` for
    /// `hand.actuators()[a]`, the command order a planner holds), the friction model and the
    /// weight at the centre of gravity: the per-joint form for a hand with one actuator per
    /// joint, the actuator form for a coupled one; the joints of held actuators are then held in
    /// position ([`GraspState::hold_in_position`]) and their entries of `torques` unused.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when `torques` has not one entry per actuator, or the
    /// posture's fingers and joints do not match the hand's; [`Error::NonFinite`] and the other
    /// errors of [`GraspState::validate`].
    pub fn for_hand(
        hand: &crate::kinematics::Hand,
        posture: Posture,
        torques: &[Real],
        friction: FrictionModel,
        weight: Vector3,
        center_of_gravity: Point3,
    ) -> Result<Self> {
        let acts = hand.actuators();
        if torques.len() != acts.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("torques (one per actuator)"),
                expected: acts.len(),
                got: torques.len(),
            });
        }
        let fingers = hand.fingers();
        let angles = posture.angles.clone();
        if posture.joints.len() != fingers.len()
            || posture
                .joints
                .iter()
                .zip(fingers)
                .any(|(j, f)| j.len() != f.links())
        {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("posture fingers and joints (for the hand)"),
                expected: fingers.len(),
                got: posture.joints.len(),
            });
        }
        let mut state = if hand.is_coupled() {
            Self::from_posture_coupled(posture, &acts, torques, friction, weight, center_of_gravity)
        } else {
            let mut it = torques.iter().copied();
            let per_finger: Vec<Vec<Real>> = fingers
                .iter()
                .map(|f| it.by_ref().take(f.links()).collect())
                .collect();
            Self::from_posture(posture, &per_finger, friction, weight, center_of_gravity)
        };
        if hand.has_held() {
            state.hold_in_position(hand)?;
        }
        state.rest_on_limits(hand, &angles)?;
        state.validate()?;
        Ok(state)
    }

    /// [`GraspState::from_posture`] into this state's storage, without copies: the posture's
    /// joints, contacts and palm contacts are swapped in (the posture keeps this state's old
    /// vectors, to be refilled by the next closing). The diagram's hot loop.
    pub(crate) fn swap_in_posture(
        &mut self,
        posture: &mut Posture,
        torques: &[Vec<Real>],
        friction: FrictionModel,
        weight: Vector3,
        center_of_gravity: Point3,
    ) {
        self.fingers.resize_with(posture.joints.len(), || FingerState {
            joints: vec![],
            torques: vec![],
            contacts: vec![],
        });
        for (i, (fs, (joints, contacts))) in self
            .fingers
            .iter_mut()
            .zip(posture.joints.iter_mut().zip(posture.contacts.iter_mut()))
            .enumerate()
        {
            std::mem::swap(&mut fs.joints, joints);
            std::mem::swap(&mut fs.contacts, contacts);
            fs.torques.clear();
            fs.torques
                .extend_from_slice(torques.get(i).map_or(&[][..], Vec::as_slice));
        }
        std::mem::swap(&mut self.palm, &mut posture.palm);
        self.actuators.clear();
        self.at_limit.clear();
        self.taut_tendons.clear();
        self.torque_tolerance.clear();
        self.friction = friction;
        self.weight = weight;
        self.center_of_gravity = center_of_gravity;
    }

    /// Holds the joints of the hand's held actuators ([`crate::kinematics::Hand::is_held`]) in
    /// position: their torque is free, so Phi gets no row for them. The state moves to the
    /// actuator form (one row per actuator that is not held); the command of the other joints
    /// is kept (from `fingers[i].torques`, or from the actuators already there) and the held
    /// ones' entries are dropped.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] when the state's fingers or joints do not match the hand's,
    /// or a per-joint command lacks a leader's torque; the state is then unchanged.
    pub fn hold_in_position(&mut self, hand: &crate::kinematics::Hand) -> Result<()> {
        let acts = hand.actuators();
        if self.fingers.len() != hand.fingers().len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("grasp state fingers (for the hand's held actuators)"),
                expected: hand.fingers().len(),
                got: self.fingers.len(),
            });
        }
        for (i, (s, f)) in self.fingers.iter().zip(hand.fingers()).enumerate() {
            if s.joints.len() != f.links() {
                return Err(Error::DimensionMismatch {
                    what: Subject::Named("grasp state joints of a finger (for the hand's held actuators)"),
                    expected: f.links(),
                    got: s.joints.len(),
                });
            }
            if self.actuators.is_empty() && s.torques.len() != f.links() {
                return Err(Error::DimensionMismatch {
                    what: Subject::Torques { finger: i },
                    expected: f.links(),
                    got: s.torques.len(),
                });
            }
        }
        let mut kept = Vec::with_capacity(acts.len());
        if self.actuators.is_empty() {
            for a in &acts {
                let d = a.leader();
                let torque = self.fingers[d.finger].torques[d.joint];
                if !hand.is_held(a) {
                    kept.push(ActuatorCommand {
                        drives: a.drives().to_vec(),
                        torque,
                    });
                }
            }
        } else {
            for c in self.actuators.drain(..) {
                let held = acts
                    .iter()
                    .find(|a| a.drives() == c.drives.as_slice())
                    .is_some_and(|a| hand.is_held(a));
                if !held {
                    kept.push(c);
                }
            }
        }
        for f in &mut self.fingers {
            f.torques.clear();
        }
        self.actuators = kept;
        Ok(())
    }

    /// Finds the joints of `hand` that rest on a limit of their range at `angles`
    /// ([`resting_joints`]); they replace [`GraspState::at_limit`].
    ///
    /// # Errors
    /// As [`resting_joints`]; the state is then unchanged.
    pub fn rest_on_limits(&mut self, hand: &crate::kinematics::Hand, angles: &[Vec<Real>]) -> Result<()> {
        check_angles(hand, angles)?;
        fill_resting(hand, angles, &mut self.at_limit);
        self.taut_tendons = taut_tendons(hand, angles);
        Ok(())
    }

    /// Sets [`GraspState::torque_tolerance`] from a hand-level tolerance: relative to each
    /// row's commanded torque, or one absolute `delta` per actuator of `hand` (command order;
    /// a held actuator's entry is unused, its torque being free already).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] for an absolute list that has not one entry per actuator
    /// (or a state whose rows do not match the hand's actuators), [`Error::NonFinite`] or
    /// [`Error::OutOfRange`] for a negative tolerance; the state is then unchanged.
    pub fn set_torque_tolerance(
        &mut self,
        hand: &crate::kinematics::Hand,
        tol: &TorqueTolerance,
    ) -> Result<()> {
        let acts = hand.actuators();
        tol.check(acts.len())?;
        let out = match tol {
            TorqueTolerance::Relative(r) => {
                if self.actuators.is_empty() {
                    self.fingers
                        .iter()
                        .flat_map(|f| &f.torques)
                        .map(|t| r * t.abs())
                        .collect()
                } else {
                    self.actuators.iter().map(|a| r * a.torque.abs()).collect()
                }
            }
            TorqueTolerance::Absolute(d) => {
                if self.actuators.is_empty() {
                    // The per-joint form: the hand's actuators are its joints, finger by finger.
                    let rows: usize = self.fingers.iter().map(|f| f.joints.len()).sum();
                    if rows != d.len() {
                        return Err(Error::DimensionMismatch {
                            what: Subject::Named("torque tolerance (one per joint)"),
                            expected: rows,
                            got: d.len(),
                        });
                    }
                    d.clone()
                } else {
                    self.actuators
                        .iter()
                        .map(|c| {
                            acts.iter()
                                .position(|a| a.drives() == c.drives.as_slice())
                                .map(|k| d[k])
                                .ok_or(Error::DimensionMismatch {
                                    what: Subject::Named("grasp state actuators (for the hand)"),
                                    expected: acts.len(),
                                    got: self.actuators.len(),
                                })
                        })
                        .collect::<Result<Vec<_>>>()?
                }
            }
        };
        self.torque_tolerance = out;
        Ok(())
    }

    /// The torque command, finger by finger.
    #[must_use]
    pub fn torques(&self) -> Vec<Vec<Real>> {
        self.fingers.iter().map(|f| f.torques.clone()).collect()
    }

    /// Checks the invariants of the type docs.
    ///
    /// # Errors
    /// [`Error::NonFinite`], [`Error::NoJoints`], [`Error::DimensionMismatch`],
    /// [`Error::LinkOutOfRange`], [`Error::EmptyGenerators`] or [`Error::OutOfRange`] (a
    /// negative per-contact coefficient), each naming the finger, joint or contact.
    pub fn validate(&self) -> Result<()> {
        check_finite(Subject::Weight, self.weight.as_slice())?;
        check_finite(Subject::CenterOfGravity, self.center_of_gravity.coords.as_slice())?;
        let coupled = !self.actuators.is_empty();
        for (i, f) in self.fingers.iter().enumerate() {
            validate_finger(i, f, coupled)?;
        }
        if coupled {
            let acts = self
                .actuators
                .iter()
                .map(|a| {
                    check_finite(Subject::Named("actuator torque"), &[a.torque])?;
                    crate::kinematics::Actuator::try_new(a.drives.clone())
                })
                .collect::<Result<Vec<_>>>()?;
            let joints: Vec<usize> = self.fingers.iter().map(|f| f.joints.len()).collect();
            crate::kinematics::check_actuators(&acts, &joints, false)?;
        }
        if !self.torque_tolerance.is_empty() {
            let rows = if coupled {
                self.actuators.len()
            } else {
                self.fingers.iter().map(|f| f.joints.len()).sum()
            };
            if self.torque_tolerance.len() != rows {
                return Err(Error::DimensionMismatch {
                    what: Subject::Named("torque tolerance (one per torque row)"),
                    expected: rows,
                    got: self.torque_tolerance.len(),
                });
            }
            check_finite(Subject::Named("torque tolerance"), &self.torque_tolerance)?;
            if let Some(&d) = self.torque_tolerance.iter().find(|d| **d < 0.0) {
                return Err(Error::OutOfRange {
                    what: Subject::Named("torque tolerance"),
                    value: d,
                    range: "a tolerance >= 0 (N m)",
                });
            }
        }
        for (k, r) in self.at_limit.iter().enumerate() {
            let n = self.fingers.get(r.finger).map(|f| f.joints.len());
            if n.is_none_or(|n| r.joint >= n) {
                return Err(Error::OutOfRange {
                    what: Subject::Named("joint at a limit (finger, joint)"),
                    value: r.joint as Real,
                    range: "a joint of the grasp state's fingers",
                });
            }
            if self.at_limit[..k]
                .iter()
                .any(|o| (o.finger, o.joint) == (r.finger, r.joint))
            {
                return Err(Error::OutOfRange {
                    what: Subject::Joint {
                        finger: r.finger,
                        joint: r.joint,
                    },
                    value: r.joint as Real,
                    range: "one limit per joint in at_limit",
                });
            }
        }
        for t in &self.taut_tendons {
            let n = self.fingers.get(t.finger).map(|f| f.joints.len());
            let bad_term = |&(j, c): &(usize, Real)| n.is_none_or(|n| j >= n) || !c.is_finite();
            if t.terms.is_empty() || t.terms.iter().any(bad_term) {
                return Err(Error::OutOfRange {
                    what: Subject::Named("taut tendon (finger, joint, coef)"),
                    value: t.finger as Real,
                    range: "joints of the grasp state's fingers with finite coefficients",
                });
            }
        }
        for (k, c) in self.palm.iter().enumerate() {
            let what = Subject::PalmContact { contact: k };
            check_finite(what, c.point.coords.as_slice())?;
            check_cone(what, &c.normal, &c.generators, c.mu)?;
        }
        Ok(())
    }
}

/// The joints of `hand` that rest on a limit of their range at `angles` (one list per finger,
/// radians): within [`crate::kinematics::LIMIT_TOLERANCE`] of a limit, or beyond it. None when
/// the hand's reactions are off
/// ([`Hand::with_limit_reactions`](crate::kinematics::Hand::with_limit_reactions)); a held joint
/// (limits that coincide) is held in position and is not listed.
///
/// # Errors
/// [`Error::DimensionMismatch`] when `angles` does not match the hand's fingers and joints,
/// [`Error::NonFinite`] for a non-finite angle.
pub fn resting_joints(hand: &crate::kinematics::Hand, angles: &[Vec<Real>]) -> Result<Vec<RestingJoint>> {
    check_angles(hand, angles)?;
    let mut out = Vec::new();
    fill_resting(hand, angles, &mut out);
    Ok(out)
}

/// The tendons of `hand` at a limit of their range at checked `angles`: within
/// [`crate::kinematics::LIMIT_TOLERANCE`] times the largest coefficient of a limit, or beyond
/// it (none when the hand's limit reactions are off).
fn taut_tendons(hand: &crate::kinematics::Hand, angles: &[Vec<Real>]) -> Vec<TautTendon> {
    if !hand.limit_reactions() {
        return Vec::new();
    }
    let mut out = Vec::new();
    for t in hand.tendons() {
        let q = &angles[t.finger()];
        let len = t.length(q);
        let scale = t.terms().iter().map(|u| u.coef.abs()).fold(0.0, Real::max);
        let tol = crate::kinematics::LIMIT_TOLERANCE * scale;
        let (lo, hi) = t.range();
        let limit = Limit::at(len, (lo, hi), tol);
        if let Some(limit) = limit {
            out.push(TautTendon {
                name: t.name().to_string(),
                finger: t.finger(),
                terms: t.terms().iter().map(|u| (u.joint, u.coef)).collect(),
                limit,
            });
        }
    }
    out
}

fn check_angles(hand: &crate::kinematics::Hand, angles: &[Vec<Real>]) -> Result<()> {
    let fingers = hand.fingers();
    if angles.len() != fingers.len() {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("joint angles (fingers)"),
            expected: fingers.len(),
            got: angles.len(),
        });
    }
    for (i, (q, f)) in angles.iter().zip(fingers).enumerate() {
        if q.len() != f.links() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("joint angles of a finger"),
                expected: f.links(),
                got: q.len(),
            });
        }
        for (joint, q) in q.iter().enumerate() {
            check_finite(Subject::Joint { finger: i, joint }, &[*q])?;
        }
    }
    Ok(())
}

/// [`resting_joints`] into `out` (cleared first) for checked `angles`.
fn fill_resting(hand: &crate::kinematics::Hand, angles: &[Vec<Real>], out: &mut Vec<RestingJoint>) {
    out.clear();
    if !hand.limit_reactions() {
        return;
    }
    let tol = crate::kinematics::LIMIT_TOLERANCE;
    for (finger, (q, f)) in angles.iter().zip(hand.fingers()).enumerate() {
        for (joint, (&q, &(lo, hi))) in q.iter().zip(f.limits()).enumerate() {
            let limit = Limit::at(q, (lo, hi), tol);
            if let Some(limit) = limit {
                out.push(RestingJoint { finger, joint, limit });
            }
        }
    }
}

fn validate_finger(i: usize, f: &FingerState, coupled: bool) -> Result<()> {
    let n = f.joints.len();
    if n == 0 {
        return Err(Error::NoJoints { finger: i });
    }
    let expected = if coupled { 0 } else { n };
    if f.torques.len() != expected {
        return Err(Error::DimensionMismatch {
            what: Subject::Torques { finger: i },
            expected,
            got: f.torques.len(),
        });
    }
    check_finite(Subject::Torques { finger: i }, &f.torques)?;
    for (k, j) in f.joints.iter().enumerate() {
        let what = Subject::Joint { finger: i, joint: k };
        check_finite(what, j.origin().coords.as_slice())?;
        check_finite(what, j.axis().as_slice())?;
    }
    for (k, c) in f.contacts.iter().enumerate() {
        if c.link >= n {
            return Err(Error::LinkOutOfRange {
                finger: i,
                link: c.link,
                links: n,
            });
        }
        let what = Subject::Contact {
            finger: i,
            contact: k,
        };
        check_finite(what, c.point.coords.as_slice())?;
        check_cone(what, &c.normal, &c.generators, c.mu)?;
    }
    Ok(())
}

/// Validates a contact's cone data: finite normal, non-empty finite generators, a finite
/// non-negative coefficient.
fn check_cone(
    what: Subject,
    normal: &UnitVector3,
    gens: &Option<Vec<UnitVector3>>,
    mu: Option<Real>,
) -> Result<()> {
    check_finite(what, normal.as_slice())?;
    if let Some(mu) = mu {
        check_finite(what, &[mu])?;
        if mu < 0.0 {
            return Err(Error::OutOfRange {
                what,
                value: mu,
                range: "a friction coefficient >= 0",
            });
        }
    }
    match gens {
        Some(g) if g.is_empty() => Err(Error::EmptyGenerators { what }),
        Some(g) => g.iter().try_for_each(|v| check_finite(what, v.as_slice())),
        None => Ok(()),
    }
}
