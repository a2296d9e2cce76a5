//! Phi's exact shape (projections) and the paper's presets.

use crate::errors::{guard, invalid, to_py};
use forceflow::math::Real;
use forceflow::polytope::{projection, ProjectionOptions, Subspace};
use forceflow::snapshot::Snapshot;
use forceflow::wrench::{Axis, Phi};
use pyo3::prelude::*;

/// The axes of `"fx,fz"`.
fn parse_axes(s: &str) -> PyResult<Vec<Axis>> {
    s.split(',')
        .map(|a| {
            let a = a.trim();
            Axis::from_name(a)
                .ok_or_else(|| invalid(format!("axes: {a:?} is not one of fx, fy, fz, mx, my, mz")))
        })
        .collect()
}

/// Phi's exact projection onto `axes` (`"fx,fz"`, two or three of fx, fy, fz, mx, my, mz) of
/// a snapshot, as the `phi_projection` tool's JSON text.
#[pyfunction]
#[pyo3(signature = (snapshot_json, axes="fx,fz"))]
pub fn project_json(py: Python<'_>, snapshot_json: &str, axes: &str) -> PyResult<String> {
    guard(|| {
        let axes = parse_axes(axes)?;
        let sub = Subspace::axes(&axes).map_err(to_py)?;
        let state = Snapshot::from_json(snapshot_json)
            .and_then(|s| s.to_state())
            .map_err(to_py)?;
        let phi = Phi::new(&state).map_err(to_py)?;
        let dim = axes.len();
        Ok(py.detach(|| {
            forceflow::report::projection_json(&projection(&phi, &sub, &ProjectionOptions::default()), dim)
                .to_string()
        }))
    })
}

/// The paper's torque command in the paper hand's actuator order (N m).
#[pyfunction]
pub fn paper_torques() -> Vec<Real> {
    forceflow::paper::torques().concat()
}
