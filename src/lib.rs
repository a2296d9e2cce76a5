#![doc = include_str!("../README.md")]
//!
//! # Layout
//!
//! Each layer is a public module, and every item has exactly one path, in its module (as in
//! parry): `forceflow::wrench::Phi`, `forceflow::geometry::Shape`. Only the error type sits at
//! the root. Data flows one way: [`kinematics`] and [`grasp`] -> [`geometry`] -> [`wrench`] ->
//! [`sliding`] / [`pipe`] -> [`diagram`] -> [`render`]; [`polytope`] (the shape of Phi) uses
//! [`wrench`]; [`synthesis`] (torque commands) uses [`pipe`]; [`certify`] (verdicts under the
//! exact cone and an orientation set) uses [`diagram`] and [`pipe`]; [`sensitivity`] (torque
//! derivatives of Theorem 1's values) uses [`wrench`] and [`sliding`].
//!
//! # Features
//!
//! - `parallel` (default): diagrams and pipes on the caller's rayon pool.
//! - `serde-serialize` (default): the JSON formats ([`snapshot`], [`report`]).
//! - `mesh-io` (default): STL, OBJ and COLLADA files ([`geometry::Shape::from_mesh_file`]).
//! - `urdf` (default): hands from URDF ([`urdf`]).
//! - `mjcf` (default, with `urdf`): hands from MJCF, MuJoCo's format ([`mjcf`]).
//!
//! The core (everything else) builds with `--no-default-features`.

pub mod certify;
pub mod diagram;
mod error;
#[cfg(any(feature = "mesh-io", feature = "urdf"))]
mod files;
pub mod friction;
pub mod geometry;
pub mod grasp;
pub mod kinematics;
pub mod math;
#[cfg(feature = "mjcf")]
pub mod mjcf;
pub mod paper;
pub mod pipe;
pub mod polytope;
pub mod render;
#[cfg(feature = "serde-serialize")]
pub mod report;
pub mod sensitivity;
pub mod sliding;
#[cfg(feature = "serde-serialize")]
pub mod snapshot;
pub mod synthesis;
#[cfg(feature = "urdf")]
pub mod urdf;
pub mod wrench;
#[cfg(any(feature = "mesh-io", feature = "urdf"))]
mod xml_depth;

#[cfg(test)]
mod reduced_accuracy;

pub use error::{limits, Error, Result, Subject, UrdfReason};
