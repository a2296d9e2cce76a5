//! Force-flow diagrams: a hand around an object over a grid of object positions.

use crate::analysis::friction;
use crate::errors::{guard, invalid, to_py};
use crate::model::{PyHand, PyObject_};
use forceflow::diagram::{force_flow, Diagram, FlowAxis, Grid, Plane};
use forceflow::math::Real;
use forceflow::{render, report};
use pyo3::prelude::*;

/// A force-flow diagram: per cell of the grid, where the object is guaranteed to slide.
#[pyclass(name = "Diagram", module = "forceflow", frozen)]
pub struct PyDiagram {
    diagram: Diagram,
    figure: String,
    object: String,
    labels: render::Labels,
}

#[pymethods]
impl PyDiagram {
    /// The diagram as JSON text (`docs/formats.md`: cells with `p_g`, `state`, `flow`, ...).
    fn to_json(&self) -> PyResult<String> {
        guard(|| Ok(report::diagram_json(&self.diagram, &self.figure, &self.object).to_string()))
    }

    /// The diagram as an SVG document (the Rust crate's rendering).
    fn svg(&self) -> PyResult<String> {
        guard(|| Ok(render::diagram_svg(&self.diagram, &self.labels)))
    }

    /// Notebooks show the SVG.
    fn _repr_svg_(&self) -> PyResult<String> {
        self.svg()
    }

    /// Cells per state (`flow`, `outside`, `no_equilibrium`, ...).
    fn counts(&self) -> std::collections::BTreeMap<String, usize> {
        self.diagram
            .state_counts()
            .into_iter()
            .map(|(k, n)| (k.to_string(), n))
            .collect()
    }

    /// Points per grid axis.
    #[getter]
    fn n(&self) -> usize {
        self.diagram.grid.n
    }

    fn __repr__(&self) -> String {
        format!(
            "Diagram({}, {}, n={})",
            self.figure, self.object, self.diagram.grid.n
        )
    }
}

/// The force-flow diagram of `hand` around `obj` (its orientation and weight; its position is
/// each cell's) on the plane `plane` (`"xy"`, `"xz"` or `"yz"`) at offset `at` along its
/// normal, over `range = (u0, u1, v0, v1)` with `n` points per axis, under `torques` (one per
/// actuator, N m). `torque_tolerance` (a fraction of each torque, or one N m value per
/// actuator) makes every verdict hold for every command in the box around `torques`;
/// `robustness` adds each flow cell's `torque_robustness` (the relative torque error its verdict
/// survives) to the JSON and draws it as the arrows' weight.
#[pyfunction(name = "force_flow")]
#[pyo3(
    signature = (hand, obj, plane="xy", at=-0.22, range=vec![-0.1, 0.1, -0.15, 0.15], n=40, torques=None, mu=None, edges=8, cone="inscribed", tip_contacts=false, torque_tolerance=None, robustness=false),
    text_signature = "(hand, obj, plane='xy', at=-0.22, range=(-0.1, 0.1, -0.15, 0.15), n=40, torques=None, mu=None, edges=8, cone='inscribed', tip_contacts=False, torque_tolerance=None, robustness=False)"
)]
#[allow(clippy::too_many_arguments)]
pub fn force_flow_(
    py: Python<'_>,
    hand: &PyHand,
    obj: &PyObject_,
    plane: &str,
    at: Real,
    range: Vec<Real>,
    n: usize,
    torques: Option<&Bound<'_, PyAny>>,
    mu: Option<Real>,
    edges: usize,
    cone: &str,
    tip_contacts: bool,
    torque_tolerance: Option<&Bound<'_, PyAny>>,
    robustness: bool,
) -> PyResult<PyDiagram> {
    guard(|| {
        let tolerance =
            crate::analysis::torque_tolerance_of(torque_tolerance, hand.hand().actuators().len())?;
        let (pl, names) =
            Plane::named(plane, at).ok_or_else(|| invalid(format!("plane {plane:?}: xy, xz or yz")))?;
        let torques =
            torques.ok_or_else(|| invalid("force_flow: torques (one per actuator) are required"))?;
        let torques = crate::analysis::vec_of(torques, "torques")?;
        let fr = friction(mu, edges, cone)?;
        let boxed = tolerance.is_some();
        let scene = crate::analysis::scene_with(hand, obj, torques.clone(), fr, tip_contacts, tolerance)?;
        let [u0, u1, v0, v1] = range[..] else {
            return Err(invalid(format!(
                "range: four numbers (u0, u1, v0, v1), got {}",
                range.len()
            )));
        };
        if !(u0 < u1 && v0 < v1) {
            return Err(invalid(format!(
                "range ({u0}, {u1}, {v0}, {v1}): u0 < u1 and v0 < v1 (the grid runs from the first to the second of each)"
            )));
        }
        let grid = Grid {
            plane: pl,
            u_range: (u0, u1),
            v_range: (v0, v1),
            n,
        };
        let axes: Vec<FlowAxis> = names[..2].iter().filter_map(|a| FlowAxis::world(a)).collect();
        if robustness && boxed {
            return Err(invalid(
                "force_flow: robustness is measured from the exact command: give it without torque_tolerance",
            ));
        }
        let diagram = py
            .detach(|| {
                let mut d = force_flow(&scene, &grid, &axes)?;
                if robustness {
                    d.robustness = forceflow::diagram::torque_robustness(
                        &scene,
                        &d,
                        &forceflow::diagram::RobustnessOptions::default(),
                    )?;
                }
                Ok::<_, forceflow::Error>(d)
            })
            .map_err(to_py)?;
        let labels = render::Labels {
            title: format!("Force-flow diagram: {}, {}", hand.name, obj.spec),
            subtitle: format!(
                "{} = {at} m, N = {n}, tau = ({}) N m, mu = {}",
                names[2],
                torques
                    .iter()
                    .map(|t| format!("{t}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                // mu as given, or as the default is stated (the diagram tool's subtitle).
                mu.map_or_else(|| "tan(pi/18)".to_string(), |m| format!("{m}"))
            ),
            u_name: names[0].into(),
            v_name: names[1].into(),
        };
        Ok(PyDiagram {
            diagram,
            figure: hand.name.clone(),
            object: obj.spec.clone(),
            labels,
        })
    })
}

/// One of the paper's figures (`fig8a`, `fig8b`, `fig10`, `fig11`, `fig12`) with `n` points
/// per axis: the diagram `paper_figures` writes to `docs/`.
#[pyfunction]
#[pyo3(signature = (name, n=40))]
pub fn paper_figure(py: Python<'_>, name: &str, n: usize) -> PyResult<PyDiagram> {
    guard(|| {
        let fig = forceflow::paper::figure(name).ok_or_else(|| {
            invalid(format!(
                "paper figure {name:?}: fig8a, fig8b, fig10, fig11 or fig12"
            ))
        })?;
        let scene = fig.scene().validate().map_err(to_py)?;
        let (grid, axes) = (fig.grid(n), fig.axes());
        let diagram = py.detach(|| force_flow(&scene, &grid, &axes)).map_err(to_py)?;
        Ok(PyDiagram {
            diagram,
            figure: fig.name.into(),
            object: fig.object_name(),
            labels: render::Labels::of_paper_figure(&fig, n),
        })
    })
}
