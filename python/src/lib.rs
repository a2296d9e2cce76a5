//! The Python package `forceflow` (its native module `forceflow._forceflow`): hands from URDF,
//! objects, postures, Phi, Theorem 1, force-flow diagrams and a batch scorer for grasp
//! datasets. The Python layer (`forceflow/__init__.py`) shapes the results (dicts, structured
//! arrays); `docs/python.md` documents the API and the status codes.

mod analysis;
mod diagram;
mod errors;
mod model;
mod pipes;
mod score;
mod tools;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _forceflow(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyHand>()?;
    m.add_class::<model::PyObject_>()?;
    m.add_class::<analysis::PyPosture>()?;
    m.add_class::<analysis::PyOutside>()?;
    m.add_class::<analysis::PyPhi>()?;
    m.add_class::<diagram::PyDiagram>()?;
    m.add_function(wrap_pyfunction!(analysis::envelop_, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::posture_at_, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::phi_extremes_json, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::sliding_test, m)?)?;
    m.add_function(wrap_pyfunction!(score::score_grasps, m)?)?;
    m.add_function(wrap_pyfunction!(diagram::force_flow_, m)?)?;
    m.add_function(wrap_pyfunction!(diagram::paper_figure, m)?)?;
    m.add_function(wrap_pyfunction!(tools::project_json, m)?)?;
    m.add_function(wrap_pyfunction!(pipes::transition_report_json, m)?)?;
    m.add_function(wrap_pyfunction!(pipes::synthesize_json, m)?)?;
    m.add_function(wrap_pyfunction!(tools::paper_torques, m)?)?;
    m.add("STATUS_NAMES", analysis::code::NAMES.to_vec())?;
    Ok(())
}
