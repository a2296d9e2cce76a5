//! The torque command: one torque per joint, or one per actuator of a coupled hand.

use super::{ActuatorCommand, GraspState, Posture};
use crate::error::{check_finite, Error, Result, Subject};
use crate::friction::FrictionModel;
use crate::kinematics::Hand;
use crate::math::{Point3, Real, Vector3};

/// A torque command (N m, positive = about the joint's, or the actuator leader's, axis).
///
/// A hand with one actuator per joint takes either form (its actuators are its joints, finger
/// by finger); a coupled hand ([`Hand::is_coupled`]) takes one torque per actuator.
/// [`Command::for_hand`] checks a command against a hand and puts it in the form the hand's
/// statics take.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde-serialize",
    derive(serde::Serialize, serde::Deserialize),
    serde(untagged)
)]
pub enum Command {
    /// One torque per joint, finger by finger (`[i][k]` for joint `k` of finger `i`).
    Joints(Vec<Vec<Real>>),
    /// One torque per actuator, in the hand's actuator order ([`Hand::actuators`]).
    Actuators(Vec<Real>),
}

impl From<Vec<Vec<Real>>> for Command {
    fn from(t: Vec<Vec<Real>>) -> Self {
        Command::Joints(t)
    }
}

impl From<Vec<Real>> for Command {
    fn from(t: Vec<Real>) -> Self {
        Command::Actuators(t)
    }
}

impl Command {
    /// The command checked against `hand` and in the form its statics take: per joint for a
    /// hand with one actuator per joint (an actuator list split finger by finger), per actuator
    /// for a coupled hand.
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] (naming the finger, or the actuator list),
    /// [`Error::NonFinite`], or [`Error::Coupling`] for a per-joint command of a coupled hand.
    pub fn for_hand(&self, hand: &Hand) -> Result<Command> {
        let fingers = hand.fingers();
        match self {
            Command::Joints(_) if hand.is_coupled() => Err(Error::Coupling {
                reason: "a coupled hand's command is one torque per actuator (Command::Actuators)".into(),
            }),
            Command::Joints(t) => {
                if t.len() != fingers.len() {
                    return Err(Error::DimensionMismatch {
                        what: Subject::Named("torque command (fingers)"),
                        expected: fingers.len(),
                        got: t.len(),
                    });
                }
                for (i, (t, f)) in t.iter().zip(fingers).enumerate() {
                    if t.len() != f.links() {
                        return Err(Error::DimensionMismatch {
                            what: Subject::Torques { finger: i },
                            expected: f.links(),
                            got: t.len(),
                        });
                    }
                    check_finite(Subject::Torques { finger: i }, t)?;
                }
                Ok(self.clone())
            }
            Command::Actuators(t) => {
                let n = if hand.is_coupled() {
                    hand.actuators().len()
                } else {
                    fingers.iter().map(|f| f.links()).sum()
                };
                if t.len() != n {
                    return Err(Error::DimensionMismatch {
                        what: Subject::Named("actuator torques"),
                        expected: n,
                        got: t.len(),
                    });
                }
                check_finite(Subject::Named("actuator torques"), t)?;
                if hand.is_coupled() {
                    return Ok(self.clone());
                }
                let mut it = t.iter().copied();
                Ok(Command::Joints(
                    fingers
                        .iter()
                        .map(|f| it.by_ref().take(f.links()).collect())
                        .collect(),
                ))
            }
        }
    }

    /// The per-joint torques, when the command has that form.
    #[must_use]
    pub fn joints(&self) -> Option<&[Vec<Real>]> {
        match self {
            Command::Joints(t) => Some(t),
            Command::Actuators(_) => None,
        }
    }

    /// The command as one list: per actuator, or per joint finger by finger (the actuator
    /// order of a hand with one actuator per joint).
    #[must_use]
    pub fn flat(&self) -> Vec<Real> {
        match self {
            Command::Joints(t) => t.concat(),
            Command::Actuators(t) => t.clone(),
        }
    }
}

impl GraspState {
    /// A posture of `hand` joined with a command in the hand's form ([`Command::for_hand`]),
    /// the friction model and the weight; the joints of held actuators are held in position
    /// ([`GraspState::hold_in_position`]).
    ///
    /// # Errors
    /// As [`GraspState::hold_in_position`], for a hand with held actuators whose fingers the
    /// posture or the command does not match.
    pub fn from_command(
        posture: Posture,
        hand: &Hand,
        command: &Command,
        friction: FrictionModel,
        weight: Vector3,
        center_of_gravity: Point3,
    ) -> Result<Self> {
        let angles = posture.angles.clone();
        let mut s = match command {
            Command::Joints(t) => Self::from_posture(posture, t, friction, weight, center_of_gravity),
            Command::Actuators(t) => {
                Self::from_posture_coupled(posture, &hand.actuators(), t, friction, weight, center_of_gravity)
            }
        };
        if hand.has_held() {
            s.hold_in_position(hand)?;
        }
        s.rest_on_limits(hand, &angles)?;
        Ok(s)
    }

    /// [`GraspState::from_command`] into this state's storage (the diagram's hot loop: the
    /// posture's vectors are swapped in, see [`GraspState::swap_in_posture`]).
    ///
    /// # Errors
    /// As [`GraspState::from_command`].
    pub(crate) fn swap_in_command(
        &mut self,
        posture: &mut Posture,
        hand: &Hand,
        command: &Command,
        friction: FrictionModel,
        weight: Vector3,
        center_of_gravity: Point3,
    ) -> Result<()> {
        let joints = command.joints().unwrap_or(&[]);
        self.swap_in_posture(posture, joints, friction, weight, center_of_gravity);
        if let Command::Actuators(t) = command {
            self.actuators.extend(
                hand.actuators()
                    .iter()
                    .zip(t)
                    .map(|(a, &torque)| ActuatorCommand {
                        drives: a.drives().to_vec(),
                        torque,
                    }),
            );
        }
        if hand.has_held() {
            self.hold_in_position(hand)?;
        }
        self.rest_on_limits(hand, &posture.angles)
    }
}
