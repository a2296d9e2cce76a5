//! Posture snapshots: a JSON exchange format for a posture with its torque command, so any case
//! can be saved, shared and re-evaluated (the schema is in `docs/formats.md`).

use crate::error::{check_finite, Error, Result, Subject};
use crate::friction::{ConeKind, FrictionModel};
use crate::grasp::{ActuatorCommand, Contact, FingerState, GraspState, PalmContact, RestingJoint};
use crate::kinematics::{Drive, Joint};
use crate::math::{try_unit, Point3, Real, UnitVector3, Vector3};
use serde::{Deserialize, Serialize};

/// Friction in a snapshot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SnapshotFriction {
    /// Friction coefficient.
    pub mu: Real,
    /// Pyramid edges `L` (ignored by the exact model; default 8).
    #[serde(default = "default_edges")]
    pub edges: usize,
    /// `"inscribed"`, `"circumscribed"` or `"exact"`.
    pub model: ConeKind,
}

fn default_edges() -> usize {
    8
}

/// A joint in a snapshot: world origin and axis at the posture's own angles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SnapshotJoint {
    /// A point on the axis.
    pub origin: [Real; 3],
    /// The axis (any non-zero length).
    pub axis: [Real; 3],
}

/// A contact in a snapshot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SnapshotContact {
    /// Link index (moved by joints `0..=link`). Ignored for palm contacts.
    #[serde(default)]
    pub link: usize,
    /// Contact point.
    pub point: [Real; 3],
    /// Inward normal (any non-zero length).
    pub normal: [Real; 3],
    /// Explicit generators replacing the model's cone (any non-zero lengths).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub generators: Option<Vec<[Real; 3]>>,
    /// This contact's own friction coefficient, replacing the model's `mu`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<Real>,
}

/// A finger in a snapshot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SnapshotFinger {
    /// Joints, proximal first.
    pub joints: Vec<SnapshotJoint>,
    /// Torque command, one per joint; empty (or absent) when the snapshot has `actuators`.
    #[serde(default)]
    pub torques: Vec<Real>,
    /// Contacts on this finger's links.
    #[serde(default)]
    pub contacts: Vec<SnapshotContact>,
}

/// A posture snapshot (the JSON document).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    /// The weight force `Mg` (N).
    pub gravity: [Real; 3],
    /// The centre of gravity; moments are about it.
    pub center_of_gravity: [Real; 3],
    /// Friction of every contact without explicit generators.
    pub friction: SnapshotFriction,
    /// The fingers.
    pub fingers: Vec<SnapshotFinger>,
    /// Palm contacts (forces no joint torque constrains); absent when empty.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub palm_contacts: Vec<SnapshotContact>,
    /// The actuators of a coupled hand, carrying the torque command; absent for a hand with one
    /// actuator per joint (older snapshots).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub actuators: Vec<SnapshotActuator>,
    /// Joints resting on a limit of their range, `{"finger", "joint", "limit": "lower" |
    /// "upper"}`: each takes a one-sided reaction from its stop ([`RestingJoint`]); absent when
    /// none (the paper's model).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub at_limit: Vec<RestingJoint>,
    /// Fixed tendons at a limit of their range, `{"name", "finger", "terms": [[joint, coef],
    /// ...], "limit"}`: each takes a one-sided reaction along its coefficients
    /// ([`crate::grasp::TautTendon`]); absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub taut_tendons: Vec<crate::grasp::TautTendon>,
    /// A tolerance per torque row (N m): per joint finger by finger, or per entry of
    /// `actuators`; the command is every torque within it ([`GraspState::torque_tolerance`]).
    /// Absent for an exact command.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub torque_tolerance: Vec<Real>,
}

/// An actuator in a snapshot: the joints it drives as `[finger, joint]` pairs, their
/// multipliers (default 1 each), and its torque.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SnapshotActuator {
    /// The joints it drives, `[finger, joint]`, leader first.
    pub joints: Vec<[usize; 2]>,
    /// `d q_joint / d q_actuator` per joint (absent: all 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multipliers: Option<Vec<Real>>,
    /// Commanded torque (N m).
    pub torque: Real,
}

fn unit(what: Subject, v: [Real; 3]) -> Result<UnitVector3> {
    check_finite(what, &v)?;
    try_unit(Vector3::from(v)).ok_or(Error::ZeroVector { what })
}

fn point(what: Subject, v: [Real; 3]) -> Result<Point3> {
    check_finite(what, &v)?;
    Ok(Point3::from(v))
}

fn gens(what: Subject, g: &Option<Vec<[Real; 3]>>) -> Result<Option<Vec<UnitVector3>>> {
    g.as_ref()
        .map(|g| {
            if g.is_empty() {
                return Err(Error::EmptyGenerators { what });
            }
            g.iter().map(|v| unit(what, *v)).collect()
        })
        .transpose()
}

fn arr(v: &Vector3) -> [Real; 3] {
    [v.x, v.y, v.z]
}

impl Snapshot {
    /// Parses a snapshot from JSON text.
    ///
    /// # Errors
    /// [`Error::Json`] for malformed JSON or a document that does not fit the schema,
    /// [`Error::TooLarge`] past [`crate::limits::MAX_SNAPSHOT_BYTES`].
    pub fn from_json(text: &str) -> Result<Self> {
        crate::error::check_size(
            Subject::Named("snapshot text (bytes)"),
            text.len() as u64,
            crate::limits::MAX_SNAPSHOT_BYTES as u64,
        )?;
        Ok(serde_json::from_str(text)?)
    }

    /// The snapshot as pretty JSON.
    #[must_use]
    pub fn to_json(&self) -> String {
        // Derived serialization of plain structs cannot fail (non-finite floats become null).
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The validated grasp state this snapshot describes.
    ///
    /// # Errors
    /// Non-finite values, zero normals, axes or generators, a bad friction model, and every
    /// check of [`GraspState::validate`] (link indices, torque counts, per-contact `mu`), each
    /// naming the finger, joint or contact.
    pub fn to_state(&self) -> Result<GraspState> {
        let friction = FrictionModel::try_new(self.friction.mu, self.friction.edges, self.friction.model)?;
        let fingers = self
            .fingers
            .iter()
            .enumerate()
            .map(|(i, f)| f.to_state(i))
            .collect::<Result<Vec<_>>>()?;
        let palm = self
            .palm_contacts
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let what = Subject::PalmContact { contact: k };
                Ok(PalmContact {
                    point: point(what, c.point)?,
                    normal: unit(what, c.normal)?,
                    generators: gens(what, &c.generators)?,
                    mu: c.mu,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        check_finite(Subject::Weight, &self.gravity)?;
        let actuators = self
            .actuators
            .iter()
            .map(|a| {
                let m = a.multipliers.clone().unwrap_or_else(|| vec![1.0; a.joints.len()]);
                if m.len() != a.joints.len() {
                    return Err(Error::DimensionMismatch {
                        what: Subject::Named("actuator multipliers"),
                        expected: a.joints.len(),
                        got: m.len(),
                    });
                }
                Ok(ActuatorCommand {
                    drives: a
                        .joints
                        .iter()
                        .zip(m)
                        .map(|(&[finger, joint], ratio)| Drive {
                            finger,
                            joint,
                            ratio,
                            offset: 0.0,
                        })
                        .collect(),
                    torque: a.torque,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let state = GraspState {
            fingers,
            palm,
            friction,
            weight: Vector3::from(self.gravity),
            center_of_gravity: point(Subject::CenterOfGravity, self.center_of_gravity)?,
            actuators,
            at_limit: self.at_limit.clone(),
            taut_tendons: self.taut_tendons.clone(),
            torque_tolerance: self.torque_tolerance.clone(),
        };
        state.validate()?;
        Ok(state)
    }

    /// The snapshot of a grasp state.
    #[must_use]
    pub fn from_state(s: &GraspState) -> Self {
        let contact = |link, p: &Point3, n: &UnitVector3, g: &Option<Vec<UnitVector3>>, mu| SnapshotContact {
            link,
            point: arr(&p.coords),
            normal: arr(n),
            generators: g.as_ref().map(|g| g.iter().map(|v| arr(v)).collect()),
            mu,
        };
        Self {
            gravity: arr(&s.weight),
            center_of_gravity: arr(&s.center_of_gravity.coords),
            friction: SnapshotFriction {
                mu: s.friction.mu(),
                edges: s.friction.edges(),
                model: s.friction.kind(),
            },
            fingers: s
                .fingers
                .iter()
                .map(|f| SnapshotFinger {
                    joints: f
                        .joints
                        .iter()
                        .map(|j| SnapshotJoint {
                            origin: arr(&j.origin().coords),
                            axis: arr(&j.axis()),
                        })
                        .collect(),
                    torques: f.torques.clone(),
                    contacts: f
                        .contacts
                        .iter()
                        .map(|c| contact(c.link, &c.point, &c.normal, &c.generators, c.mu))
                        .collect(),
                })
                .collect(),
            palm_contacts: s
                .palm
                .iter()
                .map(|c| contact(0, &c.point, &c.normal, &c.generators, c.mu))
                .collect(),
            actuators: s
                .actuators
                .iter()
                .map(|a| SnapshotActuator {
                    joints: a.drives.iter().map(|d| [d.finger, d.joint]).collect(),
                    multipliers: a
                        .drives
                        .iter()
                        .any(|d| d.ratio != 1.0)
                        .then(|| a.drives.iter().map(|d| d.ratio).collect()),
                    torque: a.torque,
                })
                .collect(),
            at_limit: s.at_limit.clone(),
            taut_tendons: s.taut_tendons.clone(),
            torque_tolerance: s.torque_tolerance.clone(),
        }
    }
}

impl SnapshotFinger {
    /// Finger `i` of a grasp state.
    fn to_state(&self, i: usize) -> Result<FingerState> {
        let joints = self
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                let what = Subject::Joint { finger: i, joint: k };
                Joint::try_new(
                    point(what, j.origin)?,
                    Vector3::from(unit(what, j.axis)?.into_inner()),
                )
            })
            .collect::<Result<Vec<_>>>()?;
        let contacts = self
            .contacts
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let what = Subject::Contact {
                    finger: i,
                    contact: k,
                };
                Ok(Contact {
                    link: c.link,
                    point: point(what, c.point)?,
                    normal: unit(what, c.normal)?,
                    generators: gens(what, &c.generators)?,
                    mu: c.mu,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(FingerState {
            joints,
            torques: self.torques.clone(),
            contacts,
        })
    }
}

/// The JSON report of Phi's twelve extremes printed by the `phi_extremes` example:
/// `{"status": "bounded" | "unbounded" | "infeasible" | "undetermined" | "solver_trouble",
/// "force_min": [..],
/// "force_max": [..], "moment_min": [..], "moment_max": [..], "accuracy": "full" | "reduced" | "unproven",
/// "gap": g}` with `null` for an infinite side; `gap` is [`crate::wrench::Extremes::gap`]. The
/// arrays are absent when infeasible, and `"detail"` names the trouble. Extremes reached only
/// at reduced accuracy are no verdict: their status is `"undetermined"` (the values are
/// given, with `"accuracy": "reduced"` and a `"detail"`).
#[must_use]
pub fn extremes_report(outcome: &crate::wrench::PhiOutcome) -> serde_json::Value {
    use crate::wrench::{Accuracy, PhiOutcome};
    use serde_json::json;
    let arrays = |e: &crate::wrench::Extremes, status: &str| {
        let side = |b: &[crate::wrench::Bound]| b.iter().map(|x| x.finite()).collect::<Vec<_>>();
        let full = e.accuracy == Accuracy::Full;
        let mut v = json!({
            "status": if full { status } else { "undetermined" },
            "force_min": side(&e.min[..3]),
            "force_max": side(&e.max[..3]),
            "moment_min": side(&e.min[3..]),
            "moment_max": side(&e.max[3..]),
            "accuracy": e.accuracy.code(),
            "gap": e.gap,
        });
        if !full {
            v["detail"] = json!(match e.accuracy {
                Accuracy::Unproven => format!("{status}, but its error bound could not be proven"),
                _ => format!("{status} at reduced accuracy"),
            });
        }
        v
    };
    match outcome {
        PhiOutcome::Bounded(e) => arrays(e, "bounded"),
        PhiOutcome::Unbounded(e) => arrays(e, "unbounded"),
        PhiOutcome::Infeasible => json!({"status": "infeasible"}),
        PhiOutcome::AlmostInfeasible => {
            json!({"status": "undetermined", "detail": "infeasible at reduced accuracy"})
        }
        PhiOutcome::SolverTrouble(t) => json!({"status": "solver_trouble", "detail": t.to_string()}),
    }
}
