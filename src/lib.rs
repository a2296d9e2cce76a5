#![doc = include_str!("../README.md")]

pub mod diagram;
mod error;
mod friction;
pub mod geometry;
mod kinematics;
mod math;
pub mod paper;
pub mod pipe;
pub mod render;
pub mod report;
mod sliding;
mod snapshot;
pub mod tools;
pub mod wrench;

pub use diagram::{evaluate, force_flow, AxisFlow, Cell, CellState, Diagram, FlowAxis, Grid, Plane, Scene};
pub use error::{Error, Result};
pub use friction::{inscribed_worst_loss, pyramid, tangent_basis, Cone, ConeKind, FrictionModel};
pub use geometry::{
    envelop, tilt_grid, EnvelopOptions, Envelopment, Object, OutsideReason, Posture, Profile, Shape,
};
pub use kinematics::{contact_jacobian, joint_torques, Finger, FingerPose, Hand, Joint, Segment};
pub use math::{DMatrix, DVector, Isometry3, Point3, Real, Rotation3, UnitVector3, Vector3, Wrench};
pub use sliding::{sliding_test, theorem1, Sense, SlidingOutcome, SlidingVerdict};
pub use snapshot::{
    extremes_report, Snapshot, SnapshotContact, SnapshotFinger, SnapshotFriction, SnapshotJoint,
};
pub use wrench::{
    Accuracy, Axis, Bound, Contact, Extremes, FingerState, GraspState, Membership, Method, PalmContact, Phi,
    PhiOutcome, SolverTrouble, SupportOutcome,
};
