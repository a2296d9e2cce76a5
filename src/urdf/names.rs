//! Joint angles and torques by name: a planner's joint state (a ROS `JointState`) into the
//! hand's angles and into an actuator command.

use super::NamedHand;
use crate::error::{check_finite, Result, Subject, UrdfReason};
use crate::math::Real;
use std::borrow::Borrow;
use std::collections::HashMap;

/// How far a mimic follower's given angle may be from the one its leader implies (rad).
pub const FOLLOWER_TOLERANCE: Real = 1e-9;

impl NamedHand {
    /// The actuators' names, in command order: each actuator is named by its leader joint.
    #[must_use]
    pub fn actuator_names(&self) -> Vec<&str> {
        self.actuators.iter().map(|n| n[0].as_str()).collect()
    }

    /// Where each movable joint's name sits: (actuator, index within its drives; 0 for the
    /// leader).
    fn joint_places(&self) -> HashMap<&str, (usize, usize)> {
        self.actuators
            .iter()
            .enumerate()
            .flat_map(|(a, names)| names.iter().enumerate().map(move |(k, n)| (n.as_str(), (a, k))))
            .collect()
    }

    /// The given values, by (actuator, drive), with names checked: each a movable joint, none
    /// twice, every value finite.
    fn by_place<K, V>(
        &self,
        values: impl IntoIterator<Item = (K, V)>,
    ) -> Result<HashMap<(usize, usize), Real>>
    where
        K: AsRef<str>,
        V: Borrow<Real>,
    {
        let places = self.joint_places();
        let mut out = HashMap::new();
        for (name, value) in values {
            let (name, value) = (name.as_ref(), *value.borrow());
            let place = *places.get(name).ok_or_else(|| UrdfReason::UnknownJoint {
                joint: name.to_string(),
            })?;
            check_finite(Subject::Named("joint state value"), &[value])?;
            if out.insert(place, value).is_some() {
                return Err(UrdfReason::RepeatedJoint {
                    joint: name.to_string(),
                }
                .into());
            }
        }
        Ok(out)
    }

    /// One angle per actuator (command order) from a joint state (`name -> angle`, rad):
    /// every actuator's leader must be given; a mimic follower may be, if it agrees with its
    /// leader within [`FOLLOWER_TOLERANCE`].
    ///
    /// # Errors
    /// [`UrdfReason::UnknownJoint`] for a name that is no movable joint of the hand,
    /// [`UrdfReason::RepeatedJoint`], [`UrdfReason::MissingJoint`] for a leader left out,
    /// [`UrdfReason::FollowerDisagrees`], [`crate::Error::NonFinite`].
    pub fn actuator_angles<K, V>(&self, joint_state: impl IntoIterator<Item = (K, V)>) -> Result<Vec<Real>>
    where
        K: AsRef<str>,
        V: Borrow<Real>,
    {
        let given = self.by_place(joint_state)?;
        let acts = self.hand.actuators();
        let mut q = Vec::with_capacity(acts.len());
        for (a, (act, names)) in acts.iter().zip(&self.actuators).enumerate() {
            let lead = *given.get(&(a, 0)).ok_or_else(|| UrdfReason::MissingJoint {
                joint: names[0].clone(),
            })?;
            for (k, d) in act.drives().iter().enumerate().skip(1) {
                let Some(&got) = given.get(&(a, k)) else {
                    continue;
                };
                let expected = d.ratio * lead + d.offset;
                if (got - expected).abs() > FOLLOWER_TOLERANCE {
                    return Err(UrdfReason::FollowerDisagrees {
                        joint: names[k].clone(),
                        leader: names[0].clone(),
                        got,
                        expected,
                    }
                    .into());
                }
            }
            q.push(lead);
        }
        Ok(q)
    }

    /// Joint angles, finger by finger, from a joint state: [`NamedHand::actuator_angles`], then
    /// each joint at `ratio * q_actuator + offset`.
    ///
    /// # Errors
    /// As [`NamedHand::actuator_angles`].
    pub fn joint_angles<K, V>(&self, joint_state: impl IntoIterator<Item = (K, V)>) -> Result<Vec<Vec<Real>>>
    where
        K: AsRef<str>,
        V: Borrow<Real>,
    {
        let q = self.actuator_angles(joint_state)?;
        self.hand.joint_angles(&q)
    }

    /// One torque per actuator (command order) from torques by name (N m): each actuator's by
    /// its leader's name, every actuator given.
    ///
    /// # Errors
    /// [`UrdfReason::UnknownJoint`], [`UrdfReason::RepeatedJoint`],
    /// [`UrdfReason::FollowerTorque`] for a mimic follower's name,
    /// [`UrdfReason::MissingJoint`] for an actuator left out, [`crate::Error::NonFinite`].
    pub fn actuator_command<K, V>(&self, torques: impl IntoIterator<Item = (K, V)>) -> Result<Vec<Real>>
    where
        K: AsRef<str>,
        V: Borrow<Real>,
    {
        let given = self.by_place(torques)?;
        if let Some(&(a, k)) = given.keys().filter(|&&(_, k)| k > 0).min() {
            return Err(UrdfReason::FollowerTorque {
                joint: self.actuators[a][k].clone(),
                leader: self.actuators[a][0].clone(),
            }
            .into());
        }
        (0..self.actuators.len())
            .map(|a| {
                given.get(&(a, 0)).copied().ok_or_else(|| {
                    UrdfReason::MissingJoint {
                        joint: self.actuators[a][0].clone(),
                    }
                    .into()
                })
            })
            .collect()
    }
}
