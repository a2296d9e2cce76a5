//! `Hand` and `Object`: the crate's hand (with the names behind its indices) and an object
//! with its pose and weight.

use crate::errors::{guard, invalid, to_py};
use forceflow::geometry::{Object, Shape};
use forceflow::kinematics::Hand;
use forceflow::math::{Isometry3, Point3, Real, Rotation3, Vector3};
use forceflow::urdf::{NamedFinger, NamedHand};
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A hand: fingers, palm, actuators, and the names behind their indices (the library's
/// [`NamedHand`], for the paper's hand too).
#[pyclass(name = "Hand", module = "forceflow", frozen)]
pub struct PyHand {
    /// The hand with its names.
    pub urdf: Arc<NamedHand>,
    /// Where it came from (`"paper"` or the URDF file's stem), for reports.
    pub name: String,
}

impl PyHand {
    /// A hand read from the file at `path`, named by the file's stem.
    fn of_file(h: NamedHand, path: &std::path::Path) -> Self {
        Self {
            urdf: Arc::new(h),
            name: path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("hand")
                .to_string(),
        }
    }

    /// The hand.
    pub fn hand(&self) -> &Hand {
        &self.urdf.hand
    }

    /// Actuator angles from a `{joint name: angle}` map: [`NamedHand::actuator_angles`] (every
    /// leader given; a mimic follower, if given, agreeing with its leader).
    pub fn angles_from_names(&self, map: &std::collections::BTreeMap<String, Real>) -> PyResult<Vec<Real>> {
        self.urdf.actuator_angles(map).map_err(to_py)
    }
}

#[pymethods]
impl PyHand {
    /// A hand from a URDF file: every chain from the palm to a leaf link is a finger, mimic
    /// joints couple into actuators. `palm` names the palm link (default: `palm`, else the
    /// root), `palm_normal` is the palm's normal in that link's frame (default `+z`), and
    /// `mesh_dir` the directory mesh paths resolve against (default: the file's), and
    /// `packages` maps ROS package names to directories (`package://NAME/PATH` is `PATH` under
    /// `packages[NAME]`; without a map `package://NAME/` is stripped).
    #[staticmethod]
    #[pyo3(signature = (path, palm=None, palm_normal=None, mesh_dir=None, packages=None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        palm: Option<String>,
        palm_normal: Option<[Real; 3]>,
        mesh_dir: Option<PathBuf>,
        packages: Option<std::collections::BTreeMap<String, PathBuf>>,
    ) -> PyResult<Self> {
        guard(|| {
            let options = forceflow::urdf::UrdfOptions {
                palm,
                palm_normal: palm_normal.map(Vector3::from),
                mesh_dir,
                packages: packages.unwrap_or_default(),
                ..Default::default()
            };
            // Reading and parsing (the URDF and its meshes) without the GIL.
            let h = py
                .detach(|| forceflow::urdf::hand_from_urdf_file(&path, &options))
                .map_err(to_py)?;
            Ok(Self::of_file(h, &path))
        })
    }

    /// A hand from MJCF (MuJoCo's format; docs/hands.md says what is read and what is
    /// refused). `palm` names the palm body (default: the body whose name is or ends with
    /// `palm`, else the first body), `palm_normal` is the palm's normal in its frame (default
    /// `+z`), `mesh_dir` the directory included files and meshes must stay inside (default: the
    /// file's own; give a parent for a `meshdir` that climbs, such as the Shadow's
    /// `../stls/hand`).
    #[staticmethod]
    #[pyo3(signature = (path, palm=None, palm_normal=None, mesh_dir=None))]
    fn from_mjcf(
        py: Python<'_>,
        path: PathBuf,
        palm: Option<String>,
        palm_normal: Option<[Real; 3]>,
        mesh_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        guard(|| {
            let options = forceflow::urdf::UrdfOptions {
                palm,
                palm_normal: palm_normal.map(Vector3::from),
                mesh_dir,
                ..Default::default()
            };
            let h = py
                .detach(|| forceflow::mjcf::hand_from_mjcf_file(&path, &options))
                .map_err(to_py)?;
            Ok(Self::of_file(h, &path))
        })
    }

    /// A hand from MJCF text (as [`Hand.from_mjcf`]; its `<include>`s resolve against
    /// `directory`, and without one an include is refused). `Hand.from_mujoco` writes the text
    /// of a compiled model and reads it here.
    #[staticmethod]
    #[pyo3(signature = (text, directory=None, palm=None, palm_normal=None, name=None))]
    fn from_mjcf_text(
        py: Python<'_>,
        text: String,
        directory: Option<PathBuf>,
        palm: Option<String>,
        palm_normal: Option<[Real; 3]>,
        name: Option<String>,
    ) -> PyResult<Self> {
        guard(|| {
            let options = forceflow::urdf::UrdfOptions {
                palm,
                palm_normal: palm_normal.map(Vector3::from),
                mesh_dir: directory,
                ..Default::default()
            };
            let h = py
                .detach(|| forceflow::mjcf::hand_from_mjcf(&text, &options))
                .map_err(to_py)?;
            Ok(Self {
                urdf: Arc::new(h),
                name: name.unwrap_or_else(|| "hand".into()),
            })
        })
    }

    /// A hand from a compiled MuJoCo model (`mujoco.MjModel`): its body, joint, geom, site,
    /// equality, tendon and actuator arrays, read as the MJCF reader reads a file (so any file
    /// MuJoCo compiles, edited with `MjSpec` or not, is a hand; `mujoco` itself is needed only
    /// by the caller). `palm` and `palm_normal` as for [`Hand.from_mjcf`].
    #[staticmethod]
    #[pyo3(signature = (model, palm=None, palm_normal=None))]
    fn from_mujoco(
        py: Python<'_>,
        model: &Bound<'_, PyAny>,
        palm: Option<String>,
        palm_normal: Option<[Real; 3]>,
    ) -> PyResult<Self> {
        let h = py
            .import("forceflow._mujoco")?
            .call_method1("from_mujoco", (model, palm, palm_normal))?;
        let h = h.cast::<Self>()?.get();
        Ok(Self {
            urdf: Arc::clone(&h.urdf),
            name: h.name.clone(),
        })
    }

    /// The paper's hand: three fingers of two joints each (links 0.40 and 0.30 m, radius
    /// 0.025 m), palm at the origin facing `-z`. Joint `k` of finger `i` is named
    /// `f{i}_j{k}`; every joint is its own actuator.
    #[staticmethod]
    fn paper() -> Self {
        let hand = forceflow::paper::hand();
        let fingers: Vec<NamedFinger> = hand
            .fingers()
            .iter()
            .enumerate()
            .map(|(i, f)| NamedFinger {
                leaf: format!("f{i}_tip"),
                joints: (0..f.links()).map(|k| format!("f{i}_j{k}")).collect(),
            })
            .collect();
        Self {
            urdf: Arc::new(NamedHand {
                actuators: fingers
                    .iter()
                    .flat_map(|f| f.joints.iter().map(|n| vec![n.clone()]))
                    .collect(),
                fingers,
                hand,
                torque_ranges: Vec::new(),
                actuator_gains: Vec::new(),
            }),
            name: "paper".into(),
        }
    }

    /// This hand with the actuators named in `held` (`{actuator name: angle}`) held at those
    /// angles: closings (`envelop`, `force_flow`) leave them there, and Phi holds their joints
    /// in position (their torques are free; their entries of a command are unused).
    fn with_held(&self, held: std::collections::BTreeMap<String, Real>) -> PyResult<Self> {
        guard(|| {
            let mut urdf = (*self.urdf).clone();
            for (name, q) in &held {
                let a = urdf.actuators.iter().position(|n| &n[0] == name).ok_or_else(|| {
                    invalid(format!(
                        "with_held: {name:?} is no actuator (see Hand.actuator_names)"
                    ))
                })?;
                urdf.hand = urdf.hand.with_held(a, *q).map_err(to_py)?;
            }
            Ok(Self {
                urdf: Arc::new(urdf),
                name: self.name.clone(),
            })
        })
    }

    /// This hand with joint-limit reactions on (the default: a joint resting on a limit of its
    /// range takes a one-sided reaction from its stop) or off (`False`: the paper's model,
    /// every joint exactly torque-controlled).
    #[pyo3(signature = (on))]
    fn with_limit_reactions(&self, on: bool) -> Self {
        let mut urdf = (*self.urdf).clone();
        urdf.hand = urdf.hand.with_limit_reactions(on);
        Self {
            urdf: Arc::new(urdf),
            name: self.name.clone(),
        }
    }

    /// Whether joints resting on a limit take reactions from their stops.
    #[getter]
    fn limit_reactions(&self) -> bool {
        self.urdf.hand.limit_reactions()
    }

    /// The actuators' names in command order (each actuator by its leader joint).
    #[getter]
    fn actuator_names(&self) -> Vec<String> {
        self.urdf.actuators.iter().map(|n| n[0].clone()).collect()
    }

    /// Per actuator, every joint it drives (leader first): a mimic group of a coupled hand.
    #[getter]
    fn actuator_joint_names(&self) -> Vec<Vec<String>> {
        self.urdf.actuators.clone()
    }

    /// Per actuator, `d q_joint / d q_actuator` of every joint it drives, in
    /// `actuator_joint_names` order (1 for the leader; a coupling's multiplier for a follower).
    #[getter]
    fn actuator_ratios(&self) -> Vec<Vec<Real>> {
        self.hand()
            .actuators()
            .iter()
            .map(|a| a.drives().iter().map(|d| d.ratio).collect())
            .collect()
    }

    /// Per actuator, the torque it applies about its leader joint per unit of the file's
    /// actuator force: an MJCF actuator's `gear`, times its tendon's coefficients and the
    /// coupling ratios on a tendon (docs/hands.md). A command is that torque (N m): a MuJoCo
    /// force `u` is the command `gain * u` (`torque_ranges` are already scaled). Empty when
    /// every gain is 1 (every URDF hand).
    #[getter]
    fn actuator_gains(&self) -> Vec<Real> {
        self.urdf.actuator_gains.clone()
    }

    /// Per finger, its joints' names, proximal first.
    #[getter]
    fn finger_joint_names(&self) -> Vec<Vec<String>> {
        self.urdf.fingers.iter().map(|f| f.joints.clone()).collect()
    }

    /// Per finger, each joint's limits `(lower, upper)` (rad) as read (a one-joint MJCF tendon
    /// narrows them; a held actuator's joints have equal limits).
    #[getter]
    fn joint_limits(&self) -> Vec<Vec<(Real, Real)>> {
        self.hand()
            .fingers()
            .iter()
            .map(|f| f.limits().to_vec())
            .collect()
    }

    /// Per actuator, the torque range `(lower, upper)` (N m) its file states (an MJCF
    /// actuator's `forcerange` when force-limited), or `None`; empty when the file states none
    /// (URDF hands). `synthesize` without bounds searches this box.
    #[getter]
    fn torque_ranges(&self) -> Vec<Option<(Real, Real)>> {
        self.urdf.torque_ranges.clone()
    }

    /// The names of the hand's fixed tendons (MJCF tendons that can bind; docs/hands.md).
    #[getter]
    fn tendon_names(&self) -> Vec<String> {
        self.hand()
            .tendons()
            .iter()
            .map(|t| t.name().to_string())
            .collect()
    }

    /// The hand's collision geometry at zero joint angles, in the hand frame: one tuple
    /// `(finger, link, kind, pose, size, vertices)` per part, `finger` and `link` `None` for the
    /// palm's parts; `kind` is `"box"` (size: half extents), `"cylinder"` or `"capsule"`
    /// (radius, half length, along the pose's z), `"sphere"` (radius), `"hull"` or `"mesh"`
    /// (vertices in the part's frame), or `"capsule_link"` (a link's capsule: radius, and the
    /// segment's two ends as `vertices`); `pose` is the part's 4x4 transform.
    #[allow(clippy::type_complexity)]
    fn collision_parts(
        &self,
    ) -> Vec<(
        Option<usize>,
        Option<usize>,
        String,
        [[Real; 4]; 4],
        Vec<Real>,
        Vec<[Real; 3]>,
    )> {
        use forceflow::kinematics::{LinkShape, Primitive};
        let matrix = |iso: &Isometry3| {
            let m = iso.to_homogeneous();
            std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
        };
        let pt = |p: &Point3| [p.x, p.y, p.z];
        let part = |finger: Option<usize>, link: Option<usize>, p: &forceflow::kinematics::LinkPart| {
            let (kind, size, vertices): (&str, Vec<Real>, Vec<[Real; 3]>) = match &p.primitive {
                Primitive::Cuboid { half_extents: h } => ("box", vec![h.x, h.y, h.z], vec![]),
                Primitive::Cylinder { radius, half_length } => {
                    ("cylinder", vec![*radius, *half_length], vec![])
                }
                Primitive::Capsule { radius, half_length } => {
                    ("capsule", vec![*radius, *half_length], vec![])
                }
                Primitive::Ball { radius } => ("sphere", vec![*radius], vec![]),
                Primitive::ConvexHull { points } => ("hull", vec![], points.iter().map(pt).collect()),
                Primitive::TriMesh { vertices, .. } => ("mesh", vec![], vertices.iter().map(pt).collect()),
                _ => ("unknown", vec![], vec![]),
            };
            (finger, link, kind.to_string(), matrix(&p.pose), size, vertices)
        };
        let h = self.hand();
        let mut out = Vec::new();
        for (i, f) in h.fingers().iter().enumerate() {
            let zero = vec![0.0; f.links()];
            let pose = f.pose(&zero).ok();
            for k in 0..f.links() {
                match f.link_shape(k) {
                    LinkShape::Solid(s) => out.extend(s.parts().iter().map(|p| part(Some(i), Some(k), p))),
                    LinkShape::Capsule { radius } => {
                        if let Some(pose) = &pose {
                            let seg = pose.links[k];
                            out.push((
                                Some(i),
                                Some(k),
                                "capsule_link".into(),
                                matrix(&Isometry3::identity()),
                                vec![*radius],
                                vec![pt(&seg.a), pt(&seg.b)],
                            ));
                        }
                    }
                    _ => {}
                }
            }
        }
        if let Some(s) = h.palm_solid() {
            out.extend(s.parts().iter().map(|p| part(None, None, p)));
        }
        out
    }

    /// Whether some actuator drives several joints (mimic joints).
    #[getter]
    fn coupled(&self) -> bool {
        self.hand().is_coupled()
    }

    /// The palm plane's point and its normal (toward the object), world frame.
    #[getter]
    fn palm(&self) -> ([Real; 3], [Real; 3]) {
        let (p, n) = (self.hand().palm_point(), self.hand().palm_normal());
        ([p.x, p.y, p.z], [n.x, n.y, n.z])
    }

    fn __repr__(&self) -> String {
        format!(
            "Hand({:?}: {} fingers, {} actuators{})",
            self.name,
            self.urdf.fingers.len(),
            self.urdf.actuators.len(),
            if self.hand().is_coupled() { ", coupled" } else { "" }
        )
    }
}

/// An object: a solid with its pose in the hand frame and its weight force.
#[pyclass(name = "Object", module = "forceflow", frozen)]
#[derive(Clone)]
pub struct PyObject_ {
    /// The object.
    pub object: Object,
    /// A short description (`sphere:0.2`), for reports.
    pub spec: String,
}

/// The pose of `position` and roll-pitch-yaw `rpy` (URDF's convention: `R = Rz(y) Ry(p) Rx(r)`).
pub fn pose_of(position: [Real; 3], rpy: [Real; 3]) -> Isometry3 {
    Isometry3::from_parts(
        Point3::from(position).coords.into(),
        Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
    )
}

fn placed(
    shape: forceflow::Result<Shape>,
    spec: String,
    position: [Real; 3],
    rpy: [Real; 3],
    weight: [Real; 3],
) -> PyResult<PyObject_> {
    guard(|| {
        let object = Object::try_new(
            shape.map_err(to_py)?,
            pose_of(position, rpy),
            Vector3::from(weight),
        )
        .map_err(to_py)?;
        Ok(PyObject_ { object, spec })
    })
}

#[pymethods]
impl PyObject_ {
    /// A sphere of `radius` (m) centred at `position`.
    #[staticmethod]
    #[pyo3(
        signature = (radius, position=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0], weight=[0.0, 0.0, -1.0]),
        text_signature = "(radius, position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), weight=(0.0, 0.0, -1.0))"
    )]
    fn sphere(radius: Real, position: [Real; 3], rpy: [Real; 3], weight: [Real; 3]) -> PyResult<Self> {
        placed(
            Shape::sphere(radius),
            format!("sphere:{radius}"),
            position,
            rpy,
            weight,
        )
    }

    /// The paper's tsuzumi (a drum: radius `r` at its middle, `R` at its ends, half-length
    /// `h`), its axis along the object's `y`.
    #[staticmethod]
    #[pyo3(
        signature = (r, R=0.2, h=0.3, position=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0], weight=[0.0, 0.0, -1.0]),
        text_signature = "(r, R=0.2, h=0.3, position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), weight=(0.0, 0.0, -1.0))"
    )]
    #[allow(non_snake_case)]
    fn tsuzumi(
        r: Real,
        R: Real,
        h: Real,
        position: [Real; 3],
        rpy: [Real; 3],
        weight: [Real; 3],
    ) -> PyResult<Self> {
        placed(
            Shape::tsuzumi(r, R, h),
            format!("tsuzumi:{r}"),
            position,
            rpy,
            weight,
        )
    }

    /// A cylinder of `radius` and full `height` (m), its axis along the object's `y`.
    #[staticmethod]
    #[pyo3(
        signature = (radius, height, position=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0], weight=[0.0, 0.0, -1.0]),
        text_signature = "(radius, height, position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), weight=(0.0, 0.0, -1.0))"
    )]
    fn cylinder(
        radius: Real,
        height: Real,
        position: [Real; 3],
        rpy: [Real; 3],
        weight: [Real; 3],
    ) -> PyResult<Self> {
        placed(
            Shape::cylinder(radius, 0.5 * height),
            format!("cylinder:{radius},{height}"),
            position,
            rpy,
            weight,
        )
    }

    /// A mesh: a file (STL, OBJ or COLLADA `.dae`) or a `(V, 3)` vertex array with a `(T, 3)`
    /// triangle index array. Closed meshes are solids; the object frame is the mesh's.
    #[staticmethod]
    #[pyo3(
        signature = (path_or_vertices, triangles=None, position=[0.0, 0.0, 0.0], rpy=[0.0, 0.0, 0.0], weight=[0.0, 0.0, -1.0]),
        text_signature = "(path_or_vertices, triangles=None, position=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0), weight=(0.0, 0.0, -1.0))"
    )]
    fn mesh(
        py: Python<'_>,
        path_or_vertices: &Bound<'_, PyAny>,
        triangles: Option<&Bound<'_, PyAny>>,
        position: [Real; 3],
        rpy: [Real; 3],
        weight: [Real; 3],
    ) -> PyResult<Self> {
        if let Ok(path) = path_or_vertices.extract::<PathBuf>() {
            if triangles.is_some() {
                return Err(invalid(
                    "Object.mesh: triangles go with a vertex array, not a file",
                ));
            }
            let spec = format!("mesh:{}", path.display());
            return placed(
                guard(|| Ok(py.detach(|| Shape::from_mesh_file(&path))))?,
                spec,
                position,
                rpy,
                weight,
            );
        }
        let vertices: PyReadonlyArray2<'_, Real> = path_or_vertices
            .extract()
            .map_err(|_| invalid("Object.mesh: a file path, or a (V, 3) float64 vertex array"))?;
        let tris = triangles.ok_or_else(|| invalid("Object.mesh: a vertex array needs triangles (T, 3)"))?;
        let tris: PyReadonlyArray2<'_, i64> = tris
            .extract()
            .map_err(|_| invalid("Object.mesh: triangles must be a (T, 3) integer array"))?;
        if vertices.shape()[1] != 3 || tris.shape()[1] != 3 {
            return Err(invalid(format!(
                "Object.mesh: vertices {:?} and triangles {:?} must both have 3 columns",
                vertices.shape(),
                tris.shape()
            )));
        }
        let v = vertices.as_array();
        let points: Vec<Point3> = v
            .rows()
            .into_iter()
            .map(|r| Point3::new(r[0], r[1], r[2]))
            .collect();
        let n = points.len() as i64;
        let mut t = Vec::with_capacity(tris.shape()[0]);
        for r in tris.as_array().rows() {
            if r.iter().any(|&i| i < 0 || i >= n) {
                return Err(invalid(format!(
                    "Object.mesh: triangle {:?} indexes past the {n} vertices",
                    r.to_vec()
                )));
            }
            t.push([r[0] as u32, r[1] as u32, r[2] as u32]);
        }
        let spec = format!("mesh:{} vertices", points.len());
        placed(
            guard(|| Ok(Shape::mesh(&points, &t)))?,
            spec,
            position,
            rpy,
            weight,
        )
    }

    /// The same object at another pose.
    #[pyo3(signature = (position, rpy=[0.0, 0.0, 0.0]), text_signature = "($self, position, rpy=(0.0, 0.0, 0.0))")]
    fn at(&self, position: [Real; 3], rpy: [Real; 3]) -> PyResult<Self> {
        guard(|| {
            let p = pose_of(position, rpy);
            if !(position.iter().chain(&rpy).all(|x| x.is_finite())) {
                return Err(invalid("Object.at: position and rpy must be finite"));
            }
            Ok(Self {
                object: self
                    .object
                    .placed(&Point3::from(p.translation.vector), &p.rotation),
                spec: self.spec.clone(),
            })
        })
    }

    /// The centre of gravity (the object frame's origin), world frame.
    #[getter]
    fn position(&self) -> [Real; 3] {
        let t = self.object.pose().translation.vector;
        [t.x, t.y, t.z]
    }

    /// The weight force `Mg` (N).
    #[getter]
    fn weight(&self) -> [Real; 3] {
        let w = self.object.weight();
        [w.x, w.y, w.z]
    }

    /// The object's bounding radius about its origin (m).
    #[getter]
    fn bounding_radius(&self) -> Real {
        self.object.shape().bounding_radius()
    }

    fn __repr__(&self) -> String {
        let p = self.position();
        format!("Object({}, position=({}, {}, {}))", self.spec, p[0], p[1], p[2])
    }
}
