//! Postures (`envelop`, `posture_at`), snapshots, Phi and Theorem 1.

use crate::errors::{guard, invalid, to_py};
use crate::model::{PyHand, PyObject_};
use forceflow::diagram::{FlowAxis, Scene, ValidScene};
use forceflow::friction::{ConeKind, FrictionModel};
use forceflow::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment, Object};
use forceflow::grasp::{Command, GraspState, Posture};
use forceflow::math::{Real, UnitVector3, Wrench};
use forceflow::sensitivity::GeometryGradient;
use forceflow::sliding::{Sense, SlidingOutcome, Theorem1};
use forceflow::snapshot::Snapshot;
use forceflow::urdf::NamedHand;
use forceflow::wrench::{LpWorkspace, Method, Phi, SupportOutcome};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyList};
use std::sync::Arc;

/// The status codes of [`crate::score`] and of `sliding_test`, per grasp or axis.
pub mod code {
    /// A verdict: Phi non-empty and bounded along the axis.
    pub const OK: i8 = 0;
    /// The object position is outside U_G (at given angles: it crosses the palm).
    pub const OUTSIDE: i8 = 1;
    /// A link is inside the object deeper than the contact tolerance.
    pub const PENETRATION: i8 = 2;
    /// Phi is empty: no equilibrium holds the torque command.
    pub const INFEASIBLE: i8 = 3;
    /// Phi is unbounded along the axis.
    pub const UNBOUNDED: i8 = 4;
    /// No verdict at full accuracy (a reduced-accuracy solve, or solver trouble).
    pub const UNDETERMINED: i8 = 5;
    /// Input the row cannot use (a NaN, a bad index) or a numerical failure.
    pub const ERROR: i8 = 6;

    /// The names of the codes, in order (`forceflow.STATUS`).
    pub const NAMES: [&str; 7] = [
        "ok",
        "outside",
        "penetration",
        "infeasible",
        "unbounded",
        "undetermined",
        "error",
    ];

    /// The name of a code.
    #[must_use]
    pub fn name(c: i8) -> &'static str {
        usize::try_from(c)
            .ok()
            .and_then(|i| NAMES.get(i))
            .copied()
            .unwrap_or("error")
    }
}

/// A float vector from a 1-D float64 numpy array (no copy through Python objects) or any
/// sequence of numbers.
pub fn vec_of(x: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Real>> {
    if let Ok(a) = x.extract::<PyReadonlyArray1<'_, Real>>() {
        return a
            .as_slice()
            .map(<[Real]>::to_vec)
            .or_else(|_| Ok(a.as_array().to_vec()));
    }
    if let Ok(a) = x.extract::<numpy::PyReadonlyArrayDyn<'_, Real>>() {
        return Err(invalid(format!(
            "{what}: shape {:?}, expected one dimension",
            a.shape()
        )));
    }
    x.extract::<Vec<Real>>()
        .map_err(|_| invalid(format!("{what}: a sequence of numbers")))
}

/// The friction model of `mu` (default `tan 10 deg`, the paper's), `edges` and `cone`.
pub fn friction(mu: Option<Real>, edges: usize, cone: &str) -> PyResult<FrictionModel> {
    let kind = ConeKind::from_name(cone)
        .ok_or_else(|| invalid(format!("cone {cone:?}: inscribed, circumscribed or exact")))?;
    let mu = mu.unwrap_or((std::f64::consts::PI / 18.0).tan());
    FrictionModel::try_new(mu, edges, kind).map_err(to_py)
}

/// A Python torque tolerance: a float is a fraction of each torque (`0.05`), a sequence one
/// tolerance per actuator (N m); `None` is the exact command.
pub fn torque_tolerance_of(
    t: Option<&Bound<'_, PyAny>>,
    actuators: usize,
) -> PyResult<Option<forceflow::grasp::TorqueTolerance>> {
    use forceflow::grasp::TorqueTolerance;
    let Some(t) = t.filter(|t| !t.is_none()) else {
        return Ok(None);
    };
    let tol = match t.extract::<Real>() {
        Ok(f) => TorqueTolerance::Relative(f),
        Err(_) => TorqueTolerance::Absolute(vec_of(t, "torque_tolerance")?),
    };
    tol.check(actuators).map_err(to_py)?;
    Ok(Some(tol))
}

/// The scene of `hand` around `obj` (its orientation the only one) under `torques` (one per
/// actuator) with the friction model, closed by the paper's rule or the tip rule.
pub fn scene(
    hand: &PyHand,
    obj: &PyObject_,
    torques: Vec<Real>,
    friction: FrictionModel,
    tip_contacts: bool,
) -> PyResult<ValidScene> {
    scene_with(hand, obj, torques, friction, tip_contacts, None)
}

/// [`scene`] with a torque box around the command.
pub fn scene_with(
    hand: &PyHand,
    obj: &PyObject_,
    torques: Vec<Real>,
    friction: FrictionModel,
    tip_contacts: bool,
    torque_tolerance: Option<forceflow::grasp::TorqueTolerance>,
) -> PyResult<ValidScene> {
    Scene {
        hand: hand.hand().clone(),
        torques: Command::Actuators(torques),
        object: obj.object.clone(),
        friction,
        orientations: vec![obj.object.pose().rotation],
        envelop: EnvelopOptions {
            palm_contact: false,
            tip_contacts,
        },
        method: Method::Auto,
        skip_palm_crossing: false,
        torque_tolerance,
    }
    .validate()
    .map_err(to_py)
}

/// World force directions of an `axes` string such as `"xyz"` or `"xz"`.
pub fn directions(axes: &str) -> PyResult<Vec<UnitVector3>> {
    let mut out = Vec::new();
    for c in axes.chars() {
        let e = FlowAxis::world(c.encode_utf8(&mut [0; 4]))
            .ok_or_else(|| invalid(format!("axes {axes:?}: letters x, y and z")))?
            .dir;
        if out.contains(&e) {
            return Err(invalid(format!("axes {axes:?}: an axis given twice")));
        }
        out.push(e);
    }
    if out.is_empty() {
        return Err(invalid("axes: at least one of x, y, z"));
    }
    Ok(out)
}

/// One axis of Theorem 1 as `(code, slides, min_min, max_max)` (`NaN` values without a verdict).
#[must_use]
pub fn axis_result(o: &SlidingOutcome) -> (i8, i8, Real, Real) {
    match o {
        SlidingOutcome::Verdict(v) => {
            let s = match v.slides {
                Some(Sense::Positive) => 1,
                Some(Sense::Negative) => -1,
                None => 0,
            };
            (code::OK, s, v.min_min, v.max_max)
        }
        SlidingOutcome::Infeasible { .. } => (code::INFEASIBLE, 0, Real::NAN, Real::NAN),
        SlidingOutcome::Unbounded { .. } => (code::UNBOUNDED, 0, Real::NAN, Real::NAN),
        SlidingOutcome::Undetermined { .. } | SlidingOutcome::SolverTrouble { .. } => {
            (code::UNDETERMINED, 0, Real::NAN, Real::NAN)
        }
        SlidingOutcome::NoOrientations => (code::ERROR, 0, Real::NAN, Real::NAN),
    }
}

/// A posture of a hand around an object.
#[pyclass(name = "Posture", module = "forceflow", frozen)]
pub struct PyPosture {
    /// The hand, with its names.
    pub hand: Arc<NamedHand>,
    /// The object.
    pub object: PyObject_,
    /// The posture.
    pub posture: Posture,
    /// How its angles came: a closing (`envelop`) or given (`posture_at`, with its contact
    /// options).
    pub closing: Origin,
}

/// How a posture's angles came.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Origin {
    /// From a closing (`envelop`), by the tip rule or the paper's.
    Closing {
        /// The tip rule.
        tip_contacts: bool,
    },
    /// Given (`posture_at`), its contacts those within these options' tolerance.
    At(ContactOptions),
}

/// No enveloping posture: the object position is outside U_G.
#[pyclass(name = "Outside", module = "forceflow", frozen)]
pub struct PyOutside {
    /// `cannot_reach: finger 0 link 1` and the like.
    #[pyo3(get)]
    reason: String,
    /// The reason's code: `cannot_reach`, `joint_limit`, `penetrates`, `reaches_palm`, `penetrates_palm`,
    /// `no_closing_rule`.
    #[pyo3(get)]
    code: String,
}

#[pymethods]
impl PyOutside {
    fn __repr__(&self) -> String {
        format!("Outside({:?})", self.reason)
    }

    fn __bool__(&self) -> bool {
        false
    }
}

impl PyPosture {
    /// The grasp state under one torque per actuator.
    pub fn state(&self, torques: &[Real], friction: FrictionModel) -> PyResult<GraspState> {
        let o = &self.object.object;
        GraspState::for_hand(
            &self.hand.hand,
            self.posture.clone(),
            torques,
            friction,
            o.weight(),
            o.center_of_gravity(),
        )
        .map_err(to_py)
    }
}

#[pymethods]
impl PyPosture {
    /// The posture's angles, one per actuator (command order), radians.
    #[getter]
    fn angles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<Real>>> {
        let q = self
            .hand
            .hand
            .actuator_angles(&self.posture.angles)
            .map_err(to_py)?;
        Ok(PyArray1::from_vec(py, q))
    }

    /// The joints resting on a limit of their range, as `(finger, joint, "lower" | "upper")`:
    /// each takes a one-sided reaction from its stop in every analysis of this posture (none
    /// when the hand's limit reactions are off).
    #[getter]
    fn at_limit(&self) -> PyResult<Vec<(usize, usize, &'static str)>> {
        let r = forceflow::grasp::resting_joints(&self.hand.hand, &self.posture.angles).map_err(to_py)?;
        Ok(r.iter().map(|r| (r.finger, r.joint, r.limit.name())).collect())
    }

    /// Per finger, its joint angles (radians), proximal first.
    #[getter]
    fn joint_angles(&self) -> Vec<Vec<Real>> {
        self.posture.angles.clone()
    }

    /// The contacts as a numpy structured array with fields `finger` (int64; -1 for the palm),
    /// `link` (int64; -1 for the palm), `point` (3 float64, world) and `normal` (3 float64:
    /// the inward normal, the direction the link pushes the object).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut rows: Vec<(i64, i64, [Real; 3], [Real; 3])> = Vec::new();
        for (i, cs) in self.posture.contacts.iter().enumerate() {
            for c in cs {
                let (p, n) = (c.point, c.normal);
                rows.push((i as i64, c.link as i64, [p.x, p.y, p.z], [n.x, n.y, n.z]));
            }
        }
        for c in &self.posture.palm {
            let (p, n) = (c.point, c.normal);
            rows.push((-1, -1, [p.x, p.y, p.z], [n.x, n.y, n.z]));
        }
        let np = py.import("numpy")?;
        let fields = PyDict::new(py);
        fields.set_item("names", ["finger", "link", "point", "normal"])?;
        fields.set_item("formats", ["i8", "i8", "(3,)f8", "(3,)f8"])?;
        let dtype = np.call_method1("dtype", (fields,))?;
        let list = PyList::new(py, rows)?;
        np.call_method("array", (list,), Some(&[("dtype", dtype)].into_py_dict(py)?))
    }

    /// The number of contacts (finger links and palm).
    #[getter]
    fn contact_count(&self) -> usize {
        self.posture.contacts.iter().map(Vec::len).sum::<usize>() + self.posture.palm.len()
    }

    /// The posture with `torques` (one per actuator, N m) and the friction model as a
    /// snapshot: JSON text in the format of `docs/formats.md`, the input of the Rust tools.
    #[pyo3(signature = (torques, mu=None, edges=8, cone="inscribed"))]
    fn snapshot(
        &self,
        torques: &Bound<'_, PyAny>,
        mu: Option<Real>,
        edges: usize,
        cone: &str,
    ) -> PyResult<String> {
        guard(|| {
            let torques = vec_of(torques, "torques")?;
            let state = self.state(&torques, friction(mu, edges, cone)?)?;
            Ok(Snapshot::from_state(&state).to_json())
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Posture({} contacts, object {})",
            self.contact_count(),
            self.object.spec
        )
    }

    fn __bool__(&self) -> bool {
        true
    }
}

/// Closes the hand onto the object by the closing rule: a `Posture`, or an `Outside` (falsy)
/// whose `code` says why the object's centre lies outside U_G: `cannot_reach` (a link's touch
/// would lie beyond its ends), `joint_limit` (a joint would pass its limit to touch),
/// `penetrates` (a link is inside the object at its open limit), `reaches_palm` (the object
/// crosses the palm) or `no_closing_rule` (a coupling the rule cannot close: give the angles to
/// `posture_at`); `reason` names the finger and link or joint.
///
/// `tip_contacts=False` is the paper's rule: each joint turns from its lower limit until its
/// link touches the object at a tangent point, and a touch at a link's end means outside U_G.
/// `tip_contacts=True` is the rule for real fingers: a touch at a link's end (a fingertip) is a
/// contact, a joint stops when any link beyond it touches, and links that touch nothing stay
/// free.
#[pyfunction(name = "envelop")]
#[pyo3(signature = (hand, obj, tip_contacts=false))]
pub fn envelop_(py: Python<'_>, hand: &PyHand, obj: &PyObject_, tip_contacts: bool) -> PyResult<Py<PyAny>> {
    guard(|| {
        let opts = EnvelopOptions {
            palm_contact: false,
            tip_contacts,
        };
        let h = hand.urdf.clone();
        let o = obj.object.clone();
        let out = py.detach(move || envelop(&h.hand, &o, &opts));
        match out {
            Envelopment::Posture(posture) => Ok(Py::new(
                py,
                PyPosture {
                    hand: hand.urdf.clone(),
                    object: obj.clone(),
                    posture,
                    closing: Origin::Closing { tip_contacts },
                },
            )?
            .into_any()),
            Envelopment::Outside(r) => Ok(Py::new(
                py,
                PyOutside {
                    reason: r.to_string(),
                    code: r.code().into(),
                },
            )?
            .into_any()),
            Envelopment::Failed { place } => Err(to_py(forceflow::Error::NumericalFailure { place })),
        }
    })
}

/// Actuator angles from an array (command order) or a `{joint name: angle}` dict.
pub fn actuator_angles(hand: &PyHand, angles: &Bound<'_, PyAny>) -> PyResult<Vec<Real>> {
    if let Ok(d) = angles.cast::<PyDict>() {
        let map: std::collections::BTreeMap<String, Real> = d
            .extract()
            .map_err(|_| invalid("angles: a dict maps joint names (str) to angles (float)"))?;
        return hand.angles_from_names(&map);
    }
    vec_of(angles, "angles (one per actuator, or a {joint name: angle} dict)")
}

/// The posture at given angles (one per actuator, or a `{joint name: angle}` dict): every link
/// within `tolerance` (m; default 1e-3 of the object's bounding radius) of the object touches
/// it. Raises `PenetrationError` when a link, or the object through the palm, goes deeper.
#[pyfunction(name = "posture_at")]
#[pyo3(signature = (hand, obj, angles, tolerance=None))]
pub fn posture_at_(
    py: Python<'_>,
    hand: &PyHand,
    obj: &PyObject_,
    angles: &Bound<'_, PyAny>,
    tolerance: Option<Real>,
) -> PyResult<PyPosture> {
    guard(|| {
        let q = actuator_angles(hand, angles)?;
        let joints = hand.hand().joint_angles(&q).map_err(to_py)?;
        let opts = ContactOptions {
            tolerance,
            palm_contact: false,
        };
        let (h, o) = (hand.urdf.clone(), obj.object.clone());
        let posture = py
            .detach(move || posture_at(&h.hand, &o, &joints, &opts))
            .map_err(to_py)?;
        Ok(PyPosture {
            hand: hand.urdf.clone(),
            object: obj.clone(),
            posture,
            closing: Origin::At(opts),
        })
    })
}

/// Phi, the set of external wrenches the hand holds in a posture under a torque command.
/// The hand, object and joint angles behind a Phi, and how the angles came
/// (`PyPosture::closing`).
pub type PhiGeometry = (Arc<NamedHand>, Object, Vec<Vec<Real>>, Origin);

#[pyclass(name = "Phi", module = "forceflow", frozen)]
pub struct PyPhi {
    /// Phi.
    pub phi: Phi,
    /// Per actuator of its hand (command order), the torque row of Phi that carries it; `None`
    /// for a held actuator (its torque is free). Empty for a Phi from a snapshot (no hand: its
    /// rows as they are).
    pub rows: Vec<Option<usize>>,
    /// The grasp state it was built from (its contacts, for the friction derivative).
    pub state: GraspState,
    /// The hand, object and joint angles of its posture (for the pose and angle derivatives);
    /// `None` for a Phi from a snapshot.
    /// With how its angles came (`PyPosture::closing`).
    pub geometry: Option<PhiGeometry>,
}

#[pymethods]
impl PyPhi {
    /// Phi of `posture` under `torques` (one per actuator, N m) with the friction model.
    #[new]
    #[pyo3(signature = (posture, torques, mu=None, edges=8, cone="inscribed"))]
    fn new(
        posture: &PyPosture,
        torques: Vec<Real>,
        mu: Option<Real>,
        edges: usize,
        cone: &str,
    ) -> PyResult<Self> {
        guard(|| {
            let state = posture.state(&torques, friction(mu, edges, cone)?)?;
            let hand = &posture.hand.hand;
            let mut next = 0;
            let rows = hand
                .actuators()
                .iter()
                .map(|a| {
                    (!hand.is_held(a)).then(|| {
                        next += 1;
                        next - 1
                    })
                })
                .collect();
            Ok(Self {
                phi: Phi::new(&state).map_err(to_py)?,
                rows,
                state,
                geometry: Some((
                    posture.hand.clone(),
                    posture.object.object.clone(),
                    posture.posture.angles.clone(),
                    posture.closing,
                )),
            })
        })
    }

    /// Phi of a snapshot (JSON text, `docs/formats.md`).
    #[staticmethod]
    fn from_snapshot(py: Python<'_>, snapshot_json: &str) -> PyResult<Self> {
        guard(|| {
            // Parsing (up to 64 MB of text) and assembly without the GIL.
            let (phi, state) = py
                .detach(|| {
                    Snapshot::from_json(snapshot_json)
                        .and_then(|s| s.to_state())
                        .and_then(|state| Phi::new(&state).map(|phi| (phi, state)))
                })
                .map_err(to_py)?;
            Ok(Self {
                phi,
                rows: Vec::new(),
                state,
                geometry: None,
            })
        })
    }

    /// Phi's twelve axis extremes as a dict, equal to the `phi_extremes` tool's JSON:
    /// `status` (`bounded`, `unbounded`, `infeasible`, `undetermined`, `solver_trouble`),
    /// `force_min`, `force_max`, `moment_min`, `moment_max` (`None` for an infinite side),
    /// `accuracy` (`full`, `reduced`: then the status is `undetermined`) and `gap` (the largest
    /// solver gap among the finite extremes).
    fn extremes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.extremes_json(py)?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// Phi's twelve axis extremes as JSON text (the `phi_extremes` tool's output).
    fn extremes_json(&self, py: Python<'_>) -> PyResult<String> {
        guard(|| Ok(py.detach(|| forceflow::snapshot::extremes_report(&self.phi.extremes()).to_string())))
    }

    /// The support function `max d . u` over Phi for each row of `directions` (`(k, 6)`:
    /// force then moment): `(k,)` values, `NaN` where Phi is unbounded along `d`, empty, or
    /// the solver gave no full-accuracy answer (see `support_status`).
    fn support<'py>(
        &self,
        py: Python<'py>,
        directions: PyReadonlyArray2<'py, Real>,
    ) -> PyResult<Bound<'py, PyArray1<Real>>> {
        let (v, _) = self.supports(py, directions)?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// The outcome behind each value of `support`: `(k,)` int8 codes (0 bounded, 3 Phi empty,
    /// 4 unbounded, 5 no full-accuracy answer).
    fn support_status<'py>(
        &self,
        py: Python<'py>,
        directions: PyReadonlyArray2<'py, Real>,
    ) -> PyResult<Bound<'py, PyArray1<i8>>> {
        let (_, c) = self.supports(py, directions)?;
        Ok(PyArray1::from_vec(py, c))
    }
}

impl PyPhi {
    fn supports(
        &self,
        py: Python<'_>,
        directions: PyReadonlyArray2<'_, Real>,
    ) -> PyResult<(Vec<Real>, Vec<i8>)> {
        guard(|| {
            if directions.shape()[1] != 6 {
                return Err(invalid(format!(
                    "directions: shape {:?}, expected (k, 6)",
                    directions.shape()
                )));
            }
            let dirs: Vec<Wrench> = directions
                .as_array()
                .rows()
                .into_iter()
                .map(|r| Wrench::from_iterator(r.iter().copied()))
                .collect();
            if dirs.iter().any(|d| !d.iter().all(|x| x.is_finite())) {
                return Err(invalid("directions must be finite"));
            }
            Ok(py.detach(|| {
                let mut ws = LpWorkspace::default();
                let mut out = Vec::new();
                self.phi.support_batch(&dirs, Method::Auto, &mut ws, &mut out);
                out.iter()
                    .map(|o| match o {
                        SupportOutcome::Bounded { value, .. } if o.is_full_accuracy() => (*value, code::OK),
                        SupportOutcome::Unbounded { .. } if o.is_full_accuracy() => {
                            (Real::NAN, code::UNBOUNDED)
                        }
                        SupportOutcome::Infeasible => (Real::NAN, code::INFEASIBLE),
                        _ => (Real::NAN, code::UNDETERMINED),
                    })
                    .unzip()
            }))
        })
    }
}

/// Phi's extremes of a snapshot (JSON text) as the `phi_extremes` tool's JSON text.
#[pyfunction]
pub fn phi_extremes_json(py: Python<'_>, snapshot_json: &str) -> PyResult<String> {
    guard(|| {
        py.detach(|| {
            Snapshot::from_json(snapshot_json)
                .and_then(|s| s.to_state())
                .and_then(|state| Phi::new(&state))
                .map(|phi| forceflow::snapshot::extremes_report(&phi.extremes()).to_string())
        })
        .map_err(to_py)
    })
}

/// Theorem 1 over the Phis of an orientation set (one `Phi` or a list) along the world
/// force `axes`: a dict of per-axis arrays `slides` (int8 +1, -1, 0), `min_min`, `max_max`
/// (N; NaN without a verdict), `status` (int8 codes) and `status_names`. With `gradients`, also
/// `d_min_min` and `d_max_max`, dicts whose `"torques"` is a `(k, actuators)` array of the
/// values' derivatives with respect to the command (a held actuator's column zero; NaN rows
/// without a value) and `"mu"` a `(k,)` array of their derivatives with respect to the
/// friction coefficient (NaN at mu = 0), and `differentiable` `(k,)` bool
/// (`False` at a tie between orientations or a degenerate optimum, where the row is one element
/// of the generalized gradient).
#[pyfunction]
#[pyo3(signature = (phis, axes="xyz", gradients=false))]
pub fn sliding_test<'py>(
    py: Python<'py>,
    phis: &Bound<'py, PyAny>,
    axes: &str,
    gradients: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let dirs = directions(axes)?;
        let list: Vec<Py<PyPhi>> = if let Ok(one) = phis.extract::<Py<PyPhi>>() {
            vec![one]
        } else {
            phis.try_iter()
                .and_then(|it| {
                    it.map(|p| p.and_then(|p| p.extract::<Py<PyPhi>>().map_err(Into::into)))
                        .collect()
                })
                .map_err(|_| invalid("sliding_test: a Phi or an iterable of Phi"))?
        };
        let refs: Vec<&Phi> = list.iter().map(|p| &p.get().phi).collect();
        let rows: Vec<(i8, i8, Real, Real)> = py.detach(|| {
            let mut t = Theorem1::new(&dirs);
            for phi in refs {
                t.add(phi, Method::Auto);
            }
            t.outcomes().iter().map(axis_result).collect()
        });
        let out = PyDict::new(py);
        out.set_item("axes", axes)?;
        out.set_item("slides", PyArray1::from_iter(py, rows.iter().map(|r| r.1)))?;
        out.set_item("min_min", PyArray1::from_iter(py, rows.iter().map(|r| r.2)))?;
        out.set_item("max_max", PyArray1::from_iter(py, rows.iter().map(|r| r.3)))?;
        out.set_item("status", PyArray1::from_iter(py, rows.iter().map(|r| r.0)))?;
        out.set_item(
            "status_names",
            rows.iter().map(|r| code::name(r.0)).collect::<Vec<_>>(),
        )?;
        if gradients {
            let phis: Vec<Phi> = list.iter().map(|p| p.get().phi.clone()).collect();
            let map = list[0].get().rows.clone();
            if list.iter().any(|p| p.get().rows != map) {
                return Err(invalid(
                    "sliding_test: gradients need Phis of one hand and one held set",
                ));
            }
            let states: Vec<GraspState> = list.iter().map(|p| p.get().state.clone()).collect();
            // One hand, object and set of angles behind every Phi, or no pose and angle rows.
            let geometry = list[0].get().geometry.clone().filter(|(h, o, q, how)| {
                list.iter().all(|p| {
                    p.get().geometry.as_ref().is_some_and(|(h2, o2, q2, how2)| {
                        // The same placement of one shape (orientations may differ).
                        Arc::ptr_eq(h, h2)
                            && o.pose().translation == o2.pose().translation
                            && o.shape().bounding_radius() == o2.shape().bounding_radius()
                            && q == q2
                            && how == how2
                    })
                })
            });
            // Pose: at given angles, or through the paper's closing (the angles following the
            // object; no angle derivative then); NaN where neither is differentiated.
            // Each axis' optima once, read by every derivative. An exact cone's come from the
            // SOCP: torque and mu derivatives; pose and angles NaN.
            type Geo = Option<(
                [Real; 6],
                [Real; 6],
                Option<(GeometryGradient, GeometryGradient)>,
                bool,
            )>;
            let (per_axis, per_axis_mu, per_axis_geometry) = py
                .detach(|| {
                    let (mut t, mut m, mut geo) = (Vec::new(), Vec::new(), Vec::<Geo>::new());
                    // Given angles: the contacts' kinematics once for every axis.
                    let mut plan: Option<Option<forceflow::sensitivity::GeometryPlan>> = None;
                    for o in forceflow::sensitivity::optima_along(&phis, &dirs)? {
                        let o = match o {
                            Ok(o) => o,
                            Err(why) => {
                                t.push(Err(why));
                                m.push(None);
                                geo.push(None);
                                continue;
                            }
                        };
                        t.push(Ok(o.torques()?));
                        // mu = 0: no friction derivative (NaN), not an error.
                        m.push(o.friction(&states).ok());
                        // Pose: at given angles, or through the paper's closing (the angles
                        // following the object; no angle derivative then); NaN where neither
                        // is differentiated.
                        geo.push(geometry.as_ref().and_then(|(h, ob, q, how)| {
                            match how {
                                Origin::At(contacts) => plan
                                    .get_or_insert_with(|| {
                                        forceflow::sensitivity::GeometryPlan::new(
                                            &h.hand, ob, q, contacts, &states,
                                        )
                                        .ok()
                                    })
                                    .as_ref()
                                    .and_then(|p| o.geometry_planned(p, &states).ok())
                                    .map(|(lo, hi)| {
                                        let d = lo.differentiable && hi.differentiable;
                                        (lo.pose, hi.pose, Some((lo, hi)), d)
                                    }),
                                Origin::Closing { tip_contacts: false } => {
                                    o.closing(&h.hand, ob, q, &states).ok().map(|(lo, hi)| {
                                        (lo.pose, hi.pose, None, lo.differentiable && hi.differentiable)
                                    })
                                }
                                Origin::Closing { tip_contacts: true } => None,
                            }
                        }));
                    }
                    Ok::<_, forceflow::Error>((t, m, geo))
                })
                .map_err(to_py)?;
            // In the hand's actuator order (held columns zero), or the rows as they are.
            let width = if map.is_empty() {
                per_axis
                    .iter()
                    .find_map(|g| g.as_ref().ok().map(|g| g.min_min.torques.len()))
                    .unwrap_or(0)
            } else {
                map.len()
            };
            let spread = |t: &[Real]| -> Vec<Real> {
                if map.is_empty() {
                    t.to_vec()
                } else {
                    map.iter()
                        .map(|r| r.map_or(0.0, |r| t.get(r).copied().unwrap_or(Real::NAN)))
                        .collect()
                }
            };
            let (mut dmin, mut dmax, mut diff) = (Vec::new(), Vec::new(), Vec::new());
            for g in &per_axis {
                match g {
                    Ok(g) => {
                        dmin.extend(spread(&g.min_min.torques));
                        dmax.extend(spread(&g.max_max.torques));
                        diff.push(g.min_min.differentiable && g.max_max.differentiable);
                    }
                    Err(_) => {
                        dmin.extend(std::iter::repeat_n(Real::NAN, width));
                        dmax.extend(std::iter::repeat_n(Real::NAN, width));
                        diff.push(false);
                    }
                }
            }
            let k = per_axis.len();
            let (mut mmin, mut mmax) = (Vec::with_capacity(k), Vec::with_capacity(k));
            for (g, d) in per_axis_mu.iter().zip(diff.iter_mut()) {
                match g {
                    Some((lo, hi)) => {
                        mmin.push(lo.mu);
                        mmax.push(hi.mu);
                        *d &= lo.differentiable && hi.differentiable;
                    }
                    None => {
                        mmin.push(Real::NAN);
                        mmax.push(Real::NAN);
                        *d = false;
                    }
                }
            }
            // Pose (k, 6) and actuator angles (k, actuators): d/dq_a = sum_j ratio_j d/dq_j.
            let acts: Vec<forceflow::kinematics::Actuator> = geometry
                .as_ref()
                .map(|(h, _, _, _)| h.hand.actuators())
                .unwrap_or_default();
            let n_act = acts.len();
            let per_actuator = |g: &forceflow::sensitivity::GeometryGradient| -> Vec<Real> {
                acts.iter()
                    .map(|a| {
                        a.drives()
                            .iter()
                            .map(|d| d.ratio * g.angles[d.finger][d.joint])
                            .sum()
                    })
                    .collect()
            };
            let (mut pmin, mut pmax, mut qmin, mut qmax) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            for (g, d) in per_axis_geometry.iter().zip(diff.iter_mut()) {
                match g {
                    Some((lo, hi, angles, smooth)) => {
                        pmin.extend(lo);
                        pmax.extend(hi);
                        match angles {
                            Some((a, b)) => {
                                qmin.extend(per_actuator(a));
                                qmax.extend(per_actuator(b));
                            }
                            None => {
                                for v in [&mut qmin, &mut qmax] {
                                    v.extend(std::iter::repeat_n(Real::NAN, n_act));
                                }
                            }
                        }
                        *d &= smooth;
                    }
                    None => {
                        for v in [&mut pmin, &mut pmax] {
                            v.extend([Real::NAN; 6]);
                        }
                        for v in [&mut qmin, &mut qmax] {
                            v.extend(std::iter::repeat_n(Real::NAN, n_act));
                        }
                    }
                }
            }
            let shaped = |v: Vec<Real>,
                          mu: Vec<Real>,
                          pose: Vec<Real>,
                          q: Vec<Real>|
             -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                let a = PyArray1::from_vec(py, v).reshape([k, width])?;
                d.set_item("torques", a)?;
                d.set_item("mu", PyArray1::from_vec(py, mu))?;
                d.set_item("pose", PyArray1::from_vec(py, pose).reshape([k, 6])?)?;
                d.set_item("angles", PyArray1::from_vec(py, q).reshape([k, n_act])?)?;
                Ok(d)
            };
            out.set_item("d_min_min", shaped(dmin, mmin, pmin, qmin)?)?;
            out.set_item("d_max_max", shaped(dmax, mmax, pmax, qmax)?)?;
            out.set_item("differentiable", PyArray1::from_vec(py, diff))?;
        }
        Ok(out)
    })
}
