//! `score_grasps`: Theorem 1 for a dataset of grasps given as object poses, actuator angles and
//! torque commands, on rayon with the GIL released; one bad row is a code in its row.

use crate::analysis::{axis_result, code, directions, friction};
use crate::errors::{guard, invalid, panic_text};
use crate::model::{pose_of, PyHand, PyObject_};
use forceflow::friction::FrictionModel;
use forceflow::geometry::{posture_at, ContactOptions, Object};
use forceflow::grasp::GraspState;
use forceflow::kinematics::Hand;
use forceflow::math::{Point3, Real, UnitVector3};
use forceflow::sliding::Theorem1;
use forceflow::wrench::{Method, Phi};
use forceflow::Error;
use numpy::ndarray::{Array1, Array2, ArrayView1, ArrayView2};
use numpy::{IntoPyArray, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;

/// One scored grasp.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The grasp's status code ([`code`]).
    pub status: i8,
    /// Per axis: `+1`, `-1`, `0`.
    pub slides: Vec<i8>,
    /// Per axis: `{f^min}^min` (NaN without a verdict).
    pub min_min: Vec<Real>,
    /// Per axis: `{f^max}^max` (NaN without a verdict).
    pub max_max: Vec<Real>,
    /// Contacts of the posture (0 when there is none).
    pub contacts: u32,
    /// Why the row has no verdict (an error's or a panic's text), empty otherwise.
    pub error: String,
    /// With gradients: per axis, the derivatives of `min_min` and `max_max`.
    pub gradients: Option<Vec<AxisGradients>>,
}

/// One axis' derivatives of a row's two values (NaN where there are none).
#[derive(Clone, Debug, PartialEq)]
pub struct AxisGradients {
    /// `d min_min / d torques` and `d max_max / d torques`, per actuator (held: 0).
    pub torques: [Vec<Real>; 2],
    /// `d / d pose`: position, then a rotation vector at the pose.
    pub pose: [[Real; 6]; 2],
    /// `d / d angles`, per actuator.
    pub angles: [Vec<Real>; 2],
    /// Whether these are derivatives.
    pub differentiable: bool,
}

impl AxisGradients {
    fn none(acts: usize) -> Self {
        Self {
            torques: [vec![Real::NAN; acts], vec![Real::NAN; acts]],
            pose: [[Real::NAN; 6]; 2],
            angles: [vec![Real::NAN; acts], vec![Real::NAN; acts]],
            differentiable: false,
        }
    }
}

impl Row {
    fn failed(status: i8, axes: usize, error: impl Into<String>) -> Self {
        Self {
            status,
            slides: vec![0; axes],
            min_min: vec![Real::NAN; axes],
            max_max: vec![Real::NAN; axes],
            contacts: 0,
            error: error.into(),
            gradients: None,
        }
    }

    /// A row stopped by `e`.
    fn stopped(e: &Error, axes: usize) -> Self {
        Self::failed(error_code(e), axes, e.to_string())
    }
}

/// A grasp's status from its axes': the worst (infeasible, then undetermined, then unbounded).
fn worst_status(codes: impl Iterator<Item = i8>) -> i8 {
    let rank = |c: i8| match c {
        code::INFEASIBLE => 3,
        code::UNDETERMINED => 2,
        code::UNBOUNDED => 1,
        code::OK => 0,
        _ => 4,
    };
    codes.max_by_key(|&c| rank(c)).unwrap_or(code::OK)
}

/// The status of a row that stops at an error: a proof or query that failed (no verdict
/// either way) is undetermined, bad input an error.
fn error_code(e: &Error) -> i8 {
    match e {
        Error::Penetration { .. } => code::PENETRATION,
        Error::CrossesPalm { .. } | Error::PenetratesPalm { .. } => code::OUTSIDE,
        Error::NumericalFailure { .. } => code::UNDETERMINED,
        _ => code::ERROR,
    }
}

/// Storage a thread reuses from row to row (no allocation once grown): Phi and Theorem 1's
/// accumulator. Reuse does not change a result.
#[derive(Default)]
pub struct Scratch {
    phi: Option<Phi>,
    theorem1: Theorem1,
}

/// What every row shares.
pub struct Batch<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// The objects rows index.
    pub objects: Vec<Object>,
    /// The friction model.
    pub friction: FrictionModel,
    /// Theorem 1's directions.
    pub dirs: Vec<UnitVector3>,
    /// Contact tolerance.
    pub tolerance: Option<Real>,
    /// The torque box around each row's command, if any.
    pub torque_tolerance: Option<forceflow::grasp::TorqueTolerance>,
    /// Whether rows carry their values' derivatives (torques, pose, angles).
    pub gradients: bool,
}

impl Batch<'_> {
    /// One grasp: object `index` at `pose` (x, y, z, roll, pitch, yaw), the hand at `angles`
    /// under `torques`.
    pub fn score(
        &self,
        scratch: &mut Scratch,
        index: i64,
        pose: ArrayView1<'_, Real>,
        angles: ArrayView1<'_, Real>,
        torques: ArrayView1<'_, Real>,
    ) -> Row {
        let axes = self.dirs.len();
        let Some(obj) = usize::try_from(index).ok().and_then(|i| self.objects.get(i)) else {
            return Row::failed(
                code::ERROR,
                axes,
                format!("object index {index} of {}", self.objects.len()),
            );
        };
        if !pose.iter().all(|x| x.is_finite()) {
            return Row::failed(code::ERROR, axes, "the pose is not finite");
        }
        let p = pose_of([pose[0], pose[1], pose[2]], [pose[3], pose[4], pose[5]]);
        let obj = obj.placed(&Point3::from(p.translation.vector), &p.rotation);
        let angles: Vec<Real> = angles.to_vec();
        let torques: Vec<Real> = torques.to_vec();
        let posture = self.hand.joint_angles(&angles).and_then(|q| {
            posture_at(
                self.hand,
                &obj,
                &q,
                &ContactOptions {
                    tolerance: self.tolerance,
                    palm_contact: false,
                },
            )
        });
        let posture = match posture {
            Ok(p) => p,
            Err(e) => return Row::stopped(&e, axes),
        };
        let contacts = posture.contacts.iter().map(Vec::len).sum::<usize>() + posture.palm.len();
        let state = GraspState::for_hand(
            self.hand,
            posture,
            &torques,
            self.friction,
            obj.weight(),
            obj.center_of_gravity(),
        )
        .and_then(|mut s| {
            if let Some(t) = &self.torque_tolerance {
                s.set_torque_tolerance(self.hand, t)?;
            }
            Ok(s)
        });
        let state = match state {
            Ok(s) => s,
            Err(e) => return Row::stopped(&e, axes),
        };
        let phi = match &mut scratch.phi {
            Some(phi) => phi.rebuild(&state).map(|()| &*phi),
            None => Phi::new(&state).map(|phi| &*scratch.phi.insert(phi)),
        };
        let phi = match phi {
            Ok(phi) => phi,
            Err(e) => {
                scratch.phi = None;
                return Row::stopped(&e, axes);
            }
        };
        let t = &mut scratch.theorem1;
        // With gradients, the values and their optima from one batch.
        let optima = if self.gradients {
            Some(forceflow::sensitivity::theorem1_and_optima(t, phi, &self.dirs))
        } else {
            t.reset(self.dirs.iter().map(|e| e.into_inner()));
            t.add(phi, Method::Auto);
            None
        };
        let per_axis: Vec<(i8, i8, Real, Real)> = t.outcomes().iter().map(axis_result).collect();
        let status = worst_status(per_axis.iter().map(|a| a.0));
        let error = if status == code::OK {
            String::new()
        } else {
            code::name(status).to_string()
        };
        let gradients = optima.map(|all| self.gradients_of(all, &state, &obj, &angles));
        Row {
            error,
            status,
            slides: per_axis.iter().map(|a| a.1).collect(),
            min_min: per_axis.iter().map(|a| a.2).collect(),
            max_max: per_axis.iter().map(|a| a.3).collect(),
            contacts: contacts as u32,
            gradients,
        }
    }

    /// Per axis, the derivatives of the row's two values (`sensitivity`): torques in actuator
    /// order (a held actuator's 0), pose and actuator angles at the given angles; NaN where a
    /// value has none (no bounded optimum, a shape not differentiated yet).
    fn gradients_of(
        &self,
        all: Vec<std::result::Result<forceflow::sensitivity::Optima, forceflow::sensitivity::NoGradient>>,
        state: &GraspState,
        obj: &Object,
        actuator_angles: &[Real],
    ) -> Vec<AxisGradients> {
        let acts = self.hand.actuators();
        let n = acts.len();
        let none = || vec![AxisGradients::none(n); self.dirs.len()];
        let Ok(q) = self.hand.joint_angles(actuator_angles) else {
            return none();
        };
        // Phi's torque rows in actuator order: a held actuator has none.
        let mut next = 0;
        let rows: Vec<Option<usize>> = acts
            .iter()
            .map(|a| {
                (!self.hand.is_held(a)).then(|| {
                    next += 1;
                    next - 1
                })
            })
            .collect();
        let spread = |t: &[Real]| -> Vec<Real> {
            rows.iter()
                .map(|r| r.map_or(0.0, |r| t.get(r).copied().unwrap_or(Real::NAN)))
                .collect()
        };
        let per_actuator = |g: &[Vec<Real>]| -> Vec<Real> {
            acts.iter()
                .map(|a| a.drives().iter().map(|d| d.ratio * g[d.finger][d.joint]).sum())
                .collect()
        };
        // The contacts' kinematics once for every axis (none where no axis has an optimum, or
        // the shape is not differentiated: pose and angles NaN then).
        let contacts = ContactOptions {
            tolerance: self.tolerance,
            palm_contact: false,
        };
        let states = std::slice::from_ref(state);
        let plan = all
            .iter()
            .any(|o| o.is_ok())
            .then(|| forceflow::sensitivity::GeometryPlan::new(self.hand, obj, &q, &contacts, states).ok())
            .flatten();
        all.into_iter()
            .map(|o| {
                let Ok(o) = o else {
                    return AxisGradients::none(n);
                };
                let mut out = AxisGradients::none(n);
                if let Ok(t) = o.torques() {
                    out.torques = [spread(&t.min_min.torques), spread(&t.max_max.torques)];
                    out.differentiable = t.min_min.differentiable && t.max_max.differentiable;
                }
                if let Some(Ok((lo, hi))) = plan.as_ref().map(|p| o.geometry_planned(p, states)) {
                    out.pose = [lo.pose, hi.pose];
                    out.angles = [per_actuator(&lo.angles), per_actuator(&hi.angles)];
                    out.differentiable &= lo.differentiable && hi.differentiable;
                }
                out
            })
            .collect()
    }

    /// Every row, in order, on the current rayon pool (each row independent: the same result
    /// for any thread count); a panic in a row is that row's error code.
    pub fn score_all(
        &self,
        index: ArrayView1<'_, i64>,
        poses: ArrayView2<'_, Real>,
        angles: ArrayView2<'_, Real>,
        torques: ArrayView2<'_, Real>,
    ) -> Vec<Row> {
        let axes = self.dirs.len();
        (0..index.len())
            .into_par_iter()
            .with_min_len(64)
            .map_init(Scratch::default, |scratch, i| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    self.score(scratch, index[i], poses.row(i), angles.row(i), torques.row(i))
                }))
                .unwrap_or_else(|p| {
                    // The scratch may be half-written: start the next row afresh.
                    *scratch = Scratch::default();
                    Row::failed(
                        code::ERROR,
                        axes,
                        format!("internal error (please report): {}", panic_text(&*p)),
                    )
                })
            })
            .collect()
    }
}

/// Scores `N` grasps: `object_index` `(N,)` into `objects`, `poses` `(N, 6)` (x, y, z, roll,
/// pitch, yaw of the object in the hand frame), `angles` and `torques` `(N, actuators)`.
/// Returns a dict of arrays: `status` `(N,)` int8, `slides` `(N, k)` int8, `min_min` and
/// `max_max` `(N, k)` float64 (`k` axes), `contacts` `(N,)` int32, and with `errors` a list
/// `errors` of `N` strings (why each row has no verdict; empty for `ok`). `torque_tolerance`
/// (a fraction of each torque, or one N m value per actuator) makes each row's verdict hold for
/// every command in the box around its torques.
#[pyfunction]
#[pyo3(signature = (hand, objects, object_index, poses, angles, torques, mu=None, edges=8, cone="inscribed", axes="xyz", tolerance=None, threads=None, errors=false, torque_tolerance=None, gradients=false))]
#[allow(clippy::too_many_arguments)]
pub fn score_grasps<'py>(
    py: Python<'py>,
    hand: &PyHand,
    objects: Vec<PyRef<'py, PyObject_>>,
    object_index: PyReadonlyArray1<'py, i64>,
    poses: PyReadonlyArray2<'py, Real>,
    angles: PyReadonlyArray2<'py, Real>,
    torques: PyReadonlyArray2<'py, Real>,
    mu: Option<Real>,
    edges: usize,
    cone: &str,
    axes: &str,
    tolerance: Option<Real>,
    threads: Option<usize>,
    errors: bool,
    torque_tolerance: Option<&Bound<'py, PyAny>>,
    gradients: bool,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let torque_tolerance =
            crate::analysis::torque_tolerance_of(torque_tolerance, hand.hand().actuators().len())?;
        let n = object_index.len();
        let acts = hand.hand().actuators().len();
        let check = |what: &str, shape: &[usize], cols: usize| {
            if shape != [n, cols] {
                Err(invalid(format!(
                    "{what}: shape {shape:?}, expected ({n}, {cols})"
                )))
            } else {
                Ok(())
            }
        };
        check("poses", poses.shape(), 6)?;
        check("angles", angles.shape(), acts)?;
        check("torques", torques.shape(), acts)?;
        if let Some(t) = tolerance {
            if !(t.is_finite() && t > 0.0) {
                return Err(invalid(format!("tolerance {t}: positive and finite")));
            }
        }
        if threads == Some(0) {
            return Err(invalid("threads: at least 1"));
        }
        let batch = Batch {
            hand: hand.hand(),
            objects: objects.iter().map(|o| o.object.clone()).collect(),
            friction: friction(mu, edges, cone)?,
            dirs: directions(axes)?,
            tolerance,
            torque_tolerance,
            gradients,
        };
        // Owned copies: another Python thread may write the arrays once the GIL is released.
        let (index, poses, angles, torques) = (
            object_index.as_array().to_owned(),
            poses.as_array().to_owned(),
            angles.as_array().to_owned(),
            torques.as_array().to_owned(),
        );
        let (index, poses, angles, torques) = (index.view(), poses.view(), angles.view(), torques.view());
        let rows = py.detach(|| match threads {
            None => Ok(batch.score_all(index, poses, angles, torques)),
            Some(t) => rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .map(|pool| pool.install(|| batch.score_all(index, poses, angles, torques))),
        });
        let rows = rows.map_err(|e| invalid(format!("threads: {e}")))?;
        let k = batch.dirs.len();
        let grid = |f: &dyn Fn(&Row) -> &[Real]| Array2::from_shape_fn((n, k), |(i, j)| f(&rows[i])[j]);
        let out = PyDict::new(py);
        out.set_item(
            "status",
            Array1::from_iter(rows.iter().map(|r| r.status)).into_pyarray(py),
        )?;
        out.set_item(
            "slides",
            Array2::from_shape_fn((n, k), |(i, j)| rows[i].slides[j]).into_pyarray(py),
        )?;
        out.set_item("min_min", grid(&|r| &r.min_min).into_pyarray(py))?;
        out.set_item("max_max", grid(&|r| &r.max_max).into_pyarray(py))?;
        out.set_item(
            "contacts",
            Array1::from_iter(rows.iter().map(|r| r.contacts as i32)).into_pyarray(py),
        )?;
        if gradients {
            let cube = |w: usize, f: &dyn Fn(&AxisGradients, usize) -> Real| {
                numpy::ndarray::Array3::from_shape_fn((n, k, w), |(i, j, c)| {
                    rows[i]
                        .gradients
                        .as_ref()
                        .and_then(|g| g.get(j))
                        .map_or(Real::NAN, |g| f(g, c))
                })
            };
            for (s, name) in [(0, "min_min"), (1, "max_max")] {
                out.set_item(
                    format!("d_{name}_d_torques"),
                    cube(acts, &|g, c| g.torques[s][c]).into_pyarray(py),
                )?;
                out.set_item(
                    format!("d_{name}_d_pose"),
                    cube(6, &|g, c| g.pose[s][c]).into_pyarray(py),
                )?;
                out.set_item(
                    format!("d_{name}_d_angles"),
                    cube(acts, &|g, c| g.angles[s][c]).into_pyarray(py),
                )?;
            }
            out.set_item(
                "differentiable",
                Array2::from_shape_fn((n, k), |(i, j)| {
                    rows[i]
                        .gradients
                        .as_ref()
                        .and_then(|g| g.get(j))
                        .is_some_and(|g| g.differentiable)
                })
                .into_pyarray(py),
            )?;
        }
        if errors {
            out.set_item(
                "errors",
                rows.iter().map(|r| r.error.as_str()).collect::<Vec<_>>(),
            )?;
        }
        Ok(out)
    })
}
