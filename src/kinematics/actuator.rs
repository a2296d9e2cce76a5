//! Actuators and joint coupling: which joints each actuator drives, and at what ratio.
//!
//! An actuator drives one joint, a mimic group (URDF `<mimic>`: `q_j = ratio_j q + offset_j`,
//! `q` the actuator's angle, a rigid coupling), or a row of a general transmission matrix
//! (tendon-coupled hands). By virtual work, the actuator's torque balances
//! `sum_j ratio_j (J_j^T f)` over the joints it drives, so Phi's LP has one torque row per
//! actuator.

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::Real;

/// The largest magnitude of a coupling ratio or offset (rad) an [`Actuator`] accepts.
pub const MAX_RATIO: Real = 1e3;

/// One joint an actuator drives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Finger index.
    pub finger: usize,
    /// Joint index within the finger.
    pub joint: usize,
    /// `d q_joint / d q_actuator` (URDF's mimic multiplier; 1 for the leader).
    pub ratio: Real,
    /// `q_joint - ratio * q_actuator` (URDF's mimic offset; 0 for the leader).
    pub offset: Real,
}

impl Drive {
    /// A joint driven one to one.
    #[must_use]
    pub fn direct(finger: usize, joint: usize) -> Self {
        Self {
            finger,
            joint,
            ratio: 1.0,
            offset: 0.0,
        }
    }
}

/// An actuator: the joints it drives, the first being its leader (the joint whose angle and
/// limits are the actuator's).
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator {
    drives: Vec<Drive>,
}

impl Actuator {
    /// An actuator driving `drives` (leader first).
    ///
    /// # Errors
    /// [`Error::Coupling`] for no drives or one joint listed twice; [`Error::NonFinite`] for a
    /// non-finite ratio or offset; [`Error::OutOfRange`] for a ratio or offset past
    /// [`MAX_RATIO`] in magnitude (the closing rule steps the actuator angle by the clearance
    /// over the fastest link speed, so an absurd ratio would make it crawl).
    pub fn try_new(drives: Vec<Drive>) -> Result<Self> {
        if drives.is_empty() {
            return Err(Error::Coupling {
                reason: "an actuator must drive at least one joint".into(),
            });
        }
        for (k, d) in drives.iter().enumerate() {
            check_finite(Subject::Named("actuator ratio or offset"), &[d.ratio, d.offset])?;
            for v in [d.ratio, d.offset] {
                if v.abs() > MAX_RATIO {
                    return Err(Error::OutOfRange {
                        what: Subject::Named("actuator ratio or offset"),
                        value: v,
                        range: "magnitude at most 1e3",
                    });
                }
            }
            if drives[..k]
                .iter()
                .any(|e| (e.finger, e.joint) == (d.finger, d.joint))
            {
                return Err(Error::Coupling {
                    reason: format!(
                        "finger {} joint {} listed twice in one actuator",
                        d.finger, d.joint
                    ),
                });
            }
        }
        Ok(Self { drives })
    }

    /// The joints it drives, leader first.
    #[must_use]
    pub fn drives(&self) -> &[Drive] {
        &self.drives
    }

    /// The leader joint.
    #[must_use]
    pub fn leader(&self) -> Drive {
        self.drives[0]
    }
}

/// Checks actuators against the joint counts of each finger: every index in range and, with
/// `all_driven`, every joint driven by at least one actuator.
pub(crate) fn check_actuators(actuators: &[Actuator], joints: &[usize], all_driven: bool) -> Result<()> {
    let mut driven: Vec<Vec<bool>> = joints.iter().map(|&n| vec![false; n]).collect();
    for (a, act) in actuators.iter().enumerate() {
        for d in act.drives() {
            let slot = driven
                .get_mut(d.finger)
                .and_then(|f| f.get_mut(d.joint))
                .ok_or_else(|| Error::Coupling {
                    reason: format!(
                        "actuator {a} drives finger {} joint {}, which does not exist",
                        d.finger, d.joint
                    ),
                })?;
            *slot = true;
        }
    }
    for (i, f) in driven.iter().enumerate().filter(|_| all_driven) {
        if let Some(k) = f.iter().position(|d| !d) {
            return Err(Error::Coupling {
                reason: format!("finger {i} joint {k} is driven by no actuator"),
            });
        }
    }
    Ok(())
}

/// Whether every joint is driven by exactly one actuator (a rigid coupling: joint angles follow
/// from actuator angles).
pub(crate) fn is_rigid(actuators: &[Actuator], joints: &[usize]) -> bool {
    let mut count: Vec<Vec<u32>> = joints.iter().map(|&n| vec![0; n]).collect();
    for d in actuators.iter().flat_map(Actuator::drives) {
        if let Some(c) = count.get_mut(d.finger).and_then(|f| f.get_mut(d.joint)) {
            *c += 1;
        }
    }
    count.iter().flatten().all(|&c| c == 1)
}
