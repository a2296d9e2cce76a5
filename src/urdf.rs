//! Hands from URDF (through `urdf-rs`; feature `urdf`).
//!
//! # The model read
//! - **Palm and fingers.** The palm is a link the caller names (default: the link named
//!   `palm` if there is one, else the root link); with the links fixed to it, it is one rigid
//!   body. Each finger is the chain of movable joints from that body to a leaf link, in the
//!   order the file lists the joints; a chain without a movable joint (a sensor on a fixed
//!   joint, the palm link itself) is no finger. A movable joint shared by two leaves (a tree that branches below a movable joint)
//!   is refused: a finger is a serial chain.
//! - **Joints.** `revolute` (its `<limit>`; limits absent or infinite read as `[-pi, pi]`) and
//!   `continuous` (`[-pi, pi]`). `fixed` joints are folded into their parent: the child's
//!   collisions join the parent link's. `prismatic`, `planar`, `floating` and `spherical` are
//!   [`Error::UnsupportedJoint`], naming the joint.
//! - **Coupling.** `<mimic joint multiplier offset>` (URDF's defaults 1 and 0) puts the joint
//!   in its leader's actuator (chains of mimics compose). Actuators are listed leader by
//!   leader, in finger and joint order; the hand is coupled when some actuator drives more than
//!   one joint.
//! - **Palm plane.** Through the palm link's origin, normal along the palm link's `+z` (the
//!   side the fingers close toward); [`UrdfOptions::palm_normal`] overrides the axis.
//! - **Geometry.** Every `<collision>` of a link (and of links fixed to it), each with its own
//!   origin: `box`, `cylinder`, `sphere`, `capsule` (the common extension: along `z`,
//!   `length` between the cap centres) and `mesh` (STL or OBJ, with `scale`). A link whose
//!   single collision is a capsule whose core runs from its joint to the next joint (or to the
//!   fingertip) is the paper's capsule link and takes the analytic contact paths; any other
//!   geometry is a [`LinkSolid`]. A link without collisions never touches.
//! - **Fingertip.** The frame of a leaf fixed to the last link (a `tip` frame), else the far
//!   end of the last link's capsule, else the far point of its geometry.
//! - **Frames.** The hand frame is the root link's. Rotations within `1e-12` of a signed
//!   permutation (quarter turns in `rpy`) are made exact.
//!
//! # Untrusted input
//! Text past [`crate::limits::MAX_URDF_BYTES`] (checked before a file is read), XML nested
//! deeper than [`crate::limits::MAX_URDF_DEPTH`] (checked before parsing), more than
//! [`crate::limits::MAX_URDF_LINKS`] links or joints, and meshes past
//! [`crate::limits::MAX_MESH_BYTES`] are [`Error::TooLarge`]. A mesh path is resolved against
//! the caller's directory (`package://NAME/` is stripped first); a path with `..`, an absolute
//! path, or one that leaves the directory through a symbolic link is [`Error::Mesh`] unless
//! [`UrdfOptions::allow_outside_paths`] is set. xacro is not expanded: text with `xacro:` tags
//! is [`Error::Urdf`] saying so.

use crate::error::{check_size, Error, Result, Subject};
use crate::kinematics::{Actuator, Drive, Finger, Hand, Joint, LinkPart, LinkShape, LinkSolid, Primitive};
use crate::math::{Isometry3, Point3, Real, Rotation3, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Options of [`hand_from_urdf`].
#[derive(Clone, Debug, Default)]
pub struct UrdfOptions {
    /// The palm link (default: the link named `palm` if there is one, else the root link).
    pub palm: Option<String>,
    /// The palm normal in the palm link's frame (default `+z`).
    pub palm_normal: Option<Vector3>,
    /// The directory mesh paths resolve against (default for [`hand_from_urdf_file`]: the
    /// file's directory; for [`hand_from_urdf`] without it, a mesh is an error).
    pub mesh_dir: Option<PathBuf>,
    /// Allow mesh paths outside `mesh_dir` (absolute, `..`, symbolic links).
    pub allow_outside_paths: bool,
}

/// A hand read from URDF, with the names behind its indices.
#[derive(Clone, Debug)]
pub struct UrdfHand {
    /// The hand (coupled when the file has mimic joints).
    pub hand: Hand,
    /// Per finger: its leaf link and its joints' names, proximal first.
    pub fingers: Vec<UrdfFinger>,
    /// Per actuator (the command order): the names of the joints it drives, leader first.
    pub actuators: Vec<Vec<String>>,
}

/// Names of one finger read from URDF.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UrdfFinger {
    /// The leaf link that ends the finger.
    pub leaf: String,
    /// Its movable joints, proximal first.
    pub joints: Vec<String>,
}

fn urdf_err(reason: impl Into<String>) -> Error {
    Error::Urdf {
        reason: reason.into(),
    }
}

/// Reads a URDF file; meshes resolve against its directory unless `options.mesh_dir` says
/// otherwise.
///
/// # Errors
/// As [`hand_from_urdf`], and I/O errors; a file past [`crate::limits::MAX_URDF_BYTES`] is
/// refused before it is read.
pub fn hand_from_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<UrdfHand> {
    let path = path.as_ref();
    let size = std::fs::metadata(path)?.len();
    check_size(
        Subject::Named("URDF file (bytes)"),
        size,
        crate::limits::MAX_URDF_BYTES,
    )?;
    let text = std::fs::read_to_string(path)?;
    let mut opts = options.clone();
    if opts.mesh_dir.is_none() {
        opts.mesh_dir = Some(
            path.parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
        );
    }
    hand_from_urdf(&text, &opts)
}

/// Reads a hand from URDF text (module docs: the model read).
///
/// # Errors
/// [`Error::Urdf`] (malformed XML, xacro, a missing or repeated link, several roots, a cycle,
/// a branching finger, a bad limit or mimic), [`Error::UnsupportedJoint`], [`Error::Mesh`],
/// [`Error::TooLarge`], [`Error::InvalidShape`] and the checks of [`Finger::with_shapes`].
pub fn hand_from_urdf(text: &str, options: &UrdfOptions) -> Result<UrdfHand> {
    check_size(
        Subject::Named("URDF text (bytes)"),
        text.len() as u64,
        crate::limits::MAX_URDF_BYTES,
    )?;
    if text.contains("xacro:") {
        return Err(urdf_err(
            "the text holds xacro: tags; xacro is not expanded here (run xacro first)",
        ));
    }
    check_depth(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| urdf_err(format!("malformed: {e}")))?;
    Loader::new(&robot, options)?.hand()
}

/// Refuses XML nested deeper than [`crate::limits::MAX_URDF_DEPTH`] before the parser sees it
/// (the XML deserializer recurses per level, and a URDF is a few levels deep). A light scan:
/// comments, processing instructions, declarations and quoted attribute values are skipped.
fn check_depth(text: &str) -> Result<()> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0usize, 0usize);
    let find = |from: usize, pat: &[u8]| {
        b[from.min(b.len())..]
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| from + p + pat.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        match b.get(i + 1) {
            Some(b'!') if b[i..].starts_with(b"<!--") => i = find(i + 4, b"-->").unwrap_or(b.len()),
            Some(b'!') if b[i..].starts_with(b"<![CDATA[") => i = find(i + 9, b"]]>").unwrap_or(b.len()),
            Some(b'!') | Some(b'?') => i = find(i + 2, b">").unwrap_or(b.len()),
            Some(b'/') => {
                depth = depth.saturating_sub(1);
                i = find(i + 2, b">").unwrap_or(b.len());
            }
            _ => {
                // An opening tag: to its `>` outside quotes; `/>` closes it at once.
                let mut j = i + 1;
                let mut quote = None;
                while j < b.len() {
                    match (quote, b[j]) {
                        (None, b'"' | b'\'') => quote = Some(b[j]),
                        (Some(q), c) if c == q => quote = None,
                        (None, b'>') => break,
                        _ => {}
                    }
                    j += 1;
                }
                if j > 0 && b.get(j - 1) != Some(&b'/') {
                    depth += 1;
                    if depth > crate::limits::MAX_URDF_DEPTH {
                        return Err(Error::TooLarge {
                            what: Subject::Named("URDF element nesting"),
                            size: depth as u64,
                            limit: crate::limits::MAX_URDF_DEPTH as u64,
                        });
                    }
                }
                i = j + 1;
            }
        }
    }
    Ok(())
}

/// Rotation from URDF's roll-pitch-yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`), snapped to a signed
/// permutation when within `1e-12` of one.
fn rotation(rpy: [Real; 3]) -> Rotation3 {
    let r = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    let m = r.matrix();
    let snapped = m.map(|v| {
        if v.abs() <= 1e-12 {
            0.0
        } else if (v.abs() - 1.0).abs() <= 1e-12 {
            v.signum()
        } else {
            v
        }
    });
    let is_perm = m
        .iter()
        .all(|v| v.abs() <= 1e-12 || (v.abs() - 1.0).abs() <= 1e-12);
    if is_perm {
        Rotation3::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(snapped))
    } else {
        Rotation3::from_rotation_matrix(&r)
    }
}

fn pose(p: &urdf_rs::Pose) -> Result<Isometry3> {
    let (xyz, rpy) = (p.xyz.0, p.rpy.0);
    if !xyz.iter().chain(&rpy).all(|v| v.is_finite()) {
        return Err(urdf_err("an origin is not finite"));
    }
    Ok(Isometry3::from_parts(Vector3::from(xyz).into(), rotation(rpy)))
}

/// Rotates a vector by a (snapped) rotation: exact for signed permutations.
fn rotate(r: &Rotation3, v: &Vector3) -> Vector3 {
    r.to_rotation_matrix() * v
}

/// Composes two rigid motions, rotating translations by the snapped matrix (exact for the
/// quarter turns and identities of hand files).
fn compose(a: &Isometry3, b: &Isometry3) -> Isometry3 {
    let t = a.translation.vector + rotate(&a.rotation, &b.translation.vector);
    let r = if b.rotation == Rotation3::identity() {
        a.rotation
    } else if a.rotation == Rotation3::identity() {
        b.rotation
    } else {
        a.rotation * b.rotation
    };
    Isometry3::from_parts(t.into(), r)
}

struct Loader<'a> {
    robot: &'a urdf_rs::Robot,
    options: &'a UrdfOptions,
    link_index: HashMap<&'a str, usize>,
    /// Joints whose parent is each link, in file order.
    children: Vec<Vec<usize>>,
    /// The joint whose child is each link.
    parent: Vec<Option<usize>>,
}

/// A finger under construction: its movable joints and, per link, its parts and frames.
struct Chain {
    joints: Vec<usize>,
    /// Per movable link: collision parts in the hand frame, and the tip frames fixed to it.
    parts: Vec<Vec<(Isometry3, Primitive)>>,
    tips: Vec<Vec<Point3>>,
    frames: Vec<Isometry3>,
    leaf: usize,
}

impl<'a> Loader<'a> {
    fn new(robot: &'a urdf_rs::Robot, options: &'a UrdfOptions) -> Result<Self> {
        let n = robot.links.len();
        check_size(
            Subject::Named("URDF links"),
            n as u64,
            crate::limits::MAX_URDF_LINKS as u64,
        )?;
        check_size(
            Subject::Named("URDF joints"),
            robot.joints.len() as u64,
            crate::limits::MAX_URDF_LINKS as u64,
        )?;
        if n == 0 {
            return Err(urdf_err("no links"));
        }
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(urdf_err(format!("link {:?} is defined twice", l.name)));
            }
        }
        let mut children = vec![Vec::new(); n];
        let mut parent = vec![None; n];
        for (j, joint) in robot.joints.iter().enumerate() {
            let kind = match joint.joint_type {
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Fixed => {
                    None
                }
                urdf_rs::JointType::Prismatic => Some("prismatic"),
                urdf_rs::JointType::Planar => Some("planar"),
                urdf_rs::JointType::Floating => Some("floating"),
                urdf_rs::JointType::Spherical => Some("spherical"),
            };
            if let Some(kind) = kind {
                return Err(Error::UnsupportedJoint {
                    joint: joint.name.clone(),
                    kind,
                });
            }
            let find = |name: &str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| urdf_err(format!("joint {:?} names a missing link {name:?}", joint.name)))
            };
            let (p, c) = (find(&joint.parent.link)?, find(&joint.child.link)?);
            if parent[c].replace(j).is_some() {
                return Err(urdf_err(format!(
                    "link {:?} has two parent joints",
                    joint.child.link
                )));
            }
            children[p].push(j);
        }
        Ok(Self {
            robot,
            options,
            link_index,
            children,
            parent,
        })
    }

    fn is_movable(&self, j: usize) -> bool {
        self.robot.joints[j].joint_type != urdf_rs::JointType::Fixed
    }

    /// The palm link and its frame in the root's frame (joints at zero).
    fn palm(&self) -> Result<(usize, Isometry3)> {
        let roots: Vec<usize> = (0..self.robot.links.len())
            .filter(|&l| self.parent[l].is_none())
            .collect();
        let [root] = roots[..] else {
            return Err(urdf_err(if roots.is_empty() {
                "no root link (the joints form a cycle)".to_string()
            } else {
                format!("{} root links; a hand has one", roots.len())
            }));
        };
        let palm = match &self.options.palm {
            None => self.link_index.get("palm").copied().unwrap_or(root),
            Some(name) => *self
                .link_index
                .get(name.as_str())
                .ok_or_else(|| urdf_err(format!("no palm link {name:?}")))?,
        };
        // Walk up from the palm to the root.
        let mut frame = Isometry3::identity();
        let mut l = palm;
        let mut steps = 0;
        while let Some(j) = self.parent[l] {
            frame = compose(&pose(&self.robot.joints[j].origin)?, &frame);
            l = self.link_index[self.robot.joints[j].parent.link.as_str()];
            steps += 1;
            if steps > self.robot.links.len() {
                return Err(urdf_err("the joints form a cycle"));
            }
        }
        if l != root {
            return Err(urdf_err("the palm is not below the root"));
        }
        Ok((palm, frame))
    }

    /// The top link of the rigid body the palm belongs to (fixed joints fold a child into its
    /// parent), and its frame.
    fn palm_body(&self, palm: usize, palm_frame: Isometry3) -> Result<(usize, Isometry3)> {
        let (mut l, mut frame) = (palm, palm_frame);
        while let Some(j) = self.parent[l].filter(|&j| !self.is_movable(j)) {
            frame = compose(&frame, &pose(&self.robot.joints[j].origin)?.inverse());
            l = self.link_index[self.robot.joints[j].parent.link.as_str()];
        }
        Ok((l, frame))
    }

    fn hand(&self) -> Result<UrdfHand> {
        let (palm_link, palm_frame) = self.palm()?;
        let (palm, body_frame) = self.palm_body(palm_link, palm_frame)?;
        let mut chains = Vec::new();
        let start = Chain {
            joints: vec![],
            parts: vec![],
            tips: vec![],
            frames: vec![],
            leaf: palm,
        };
        self.walk(palm, body_frame, start, &mut chains, 0)?;
        let mut fingers = Vec::new();
        let mut names = Vec::new();
        let mut index_of: HashMap<usize, (usize, usize)> = HashMap::new();
        for chain in chains.into_iter().filter(|c| !c.joints.is_empty()) {
            let i = fingers.len();
            for (k, &j) in chain.joints.iter().enumerate() {
                if index_of.insert(j, (i, k)).is_some() {
                    return Err(urdf_err(format!(
                        "joint {:?} is shared by two fingers (the tree branches below it)",
                        self.robot.joints[j].name
                    )));
                }
            }
            names.push(UrdfFinger {
                leaf: self.robot.links[chain.leaf].name.clone(),
                joints: chain
                    .joints
                    .iter()
                    .map(|&j| self.robot.joints[j].name.clone())
                    .collect(),
            });
            fingers.push(self.finger(&chain)?);
        }
        if fingers.is_empty() {
            return Err(urdf_err("no finger: no movable joint below the palm"));
        }
        let normal = self.options.palm_normal.unwrap_or_else(Vector3::z);
        let hand = Hand::try_new(
            fingers,
            palm_frame * Point3::origin(),
            rotate(&palm_frame.rotation, &normal),
        )?;
        let (actuators, act_names) = self.actuators(&index_of)?;
        let hand = hand.with_actuators(actuators)?;
        Ok(UrdfHand {
            hand,
            fingers: names,
            actuators: act_names,
        })
    }

    /// Depth-first walk from `link` (at `frame`), extending `chain`; leaves end chains, in
    /// file order. Iterative (an explicit stack), so that a long chain cannot overflow the
    /// call stack.
    fn walk(
        &self,
        link: usize,
        frame: Isometry3,
        chain: Chain,
        out: &mut Vec<Chain>,
        _depth: usize,
    ) -> Result<()> {
        let mut stack = vec![(link, frame, chain)];
        let mut visited = 0usize;
        while let Some((link, frame, mut chain)) = stack.pop() {
            visited += 1;
            if visited > self.robot.links.len() {
                return Err(urdf_err("the joints form a cycle"));
            }
            // This link's collisions belong to the chain's last movable link.
            if let Some(k) = chain.joints.len().checked_sub(1) {
                for c in &self.robot.links[link].collision {
                    let parts = self.primitives(&c.geometry)?;
                    let at = compose(&frame, &pose(&c.origin)?);
                    chain.parts[k].extend(parts.into_iter().map(|p| (at, p)));
                }
            }
            let kids = &self.children[link];
            if kids.is_empty() {
                if let Some(k) = chain.joints.len().checked_sub(1) {
                    if self.parent[link].is_some_and(|j| !self.is_movable(j)) {
                        chain.tips[k].push(frame * Point3::origin());
                    }
                }
                chain.leaf = link;
                out.push(chain);
                continue;
            }
            // Children in reverse, so that the first in the file is walked first.
            for &j in kids.iter().rev() {
                let joint = &self.robot.joints[j];
                let child = self.link_index[joint.child.link.as_str()];
                let at = compose(&frame, &pose(&joint.origin)?);
                let mut next = Chain {
                    joints: chain.joints.clone(),
                    parts: chain.parts.clone(),
                    tips: chain.tips.clone(),
                    frames: chain.frames.clone(),
                    leaf: chain.leaf,
                };
                if self.is_movable(j) {
                    next.joints.push(j);
                    next.parts.push(Vec::new());
                    next.tips.push(Vec::new());
                    next.frames.push(at);
                }
                stack.push((child, at, next));
            }
        }
        Ok(())
    }

    fn primitives(&self, g: &urdf_rs::Geometry) -> Result<Vec<Primitive>> {
        Ok(vec![match g {
            urdf_rs::Geometry::Box { size } => Primitive::Cuboid {
                half_extents: Vector3::from(size.0) * 0.5,
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Primitive::Cylinder {
                radius: *radius,
                half_length: 0.5 * length,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Primitive::Capsule {
                radius: *radius,
                half_length: 0.5 * length,
            },
            urdf_rs::Geometry::Sphere { radius } => Primitive::Ball { radius: *radius },
            urdf_rs::Geometry::Mesh { filename, scale } => {
                self.mesh(filename, scale.as_ref().map(|s| s.0))?
            }
        }])
    }

    #[cfg(feature = "mesh-io")]
    fn mesh(&self, filename: &str, scale: Option<[Real; 3]>) -> Result<Primitive> {
        let err = |reason| Error::Mesh {
            path: filename.to_string(),
            reason,
        };
        let dir = self
            .options
            .mesh_dir
            .as_ref()
            .ok_or_else(|| err("no mesh directory was given"))?;
        let rel = if let Some(rest) = filename.strip_prefix("package://") {
            rest.split_once('/').map_or("", |(_, r)| r)
        } else {
            filename.strip_prefix("file://").unwrap_or(filename)
        };
        let rel_path = Path::new(rel);
        let escapes = rel_path.is_absolute()
            || rel_path
                .components()
                .any(|c| !matches!(c, std::path::Component::Normal(_) | std::path::Component::CurDir));
        if escapes && !self.options.allow_outside_paths {
            return Err(err("the path leaves the mesh directory (absolute or '..')"));
        }
        let full = dir.join(rel_path);
        if !full.exists() {
            return Err(err("file not found"));
        }
        if !self.options.allow_outside_paths {
            let (d, f) = (dir.canonicalize()?, full.canonicalize()?);
            if !f.starts_with(&d) {
                return Err(err("the path leaves the mesh directory through a link"));
            }
        }
        let ext = full
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        let (vertices, triangles) = match ext.as_deref() {
            Some("stl") => crate::geometry::mesh_io::read_stl(&full)?,
            Some("obj") => crate::geometry::mesh_io::read_obj(&full)?,
            _ => return Err(err("unsupported mesh format (STL and OBJ are read)")),
        };
        let s = Vector3::from(scale.unwrap_or([1.0; 3]));
        if !s.iter().all(|v| v.is_finite()) {
            return Err(err("the scale is not finite"));
        }
        let vertices = vertices
            .iter()
            .map(|p| Point3::from(p.coords.component_mul(&s)))
            .collect();
        Ok(Primitive::TriMesh { vertices, triangles })
    }

    #[cfg(not(feature = "mesh-io"))]
    fn mesh(&self, filename: &str, _scale: Option<[Real; 3]>) -> Result<Primitive> {
        Err(Error::Mesh {
            path: filename.to_string(),
            reason: "mesh files need the mesh-io feature",
        })
    }

    fn finger(&self, chain: &Chain) -> Result<Finger> {
        let n = chain.joints.len();
        let mut joints = Vec::with_capacity(n);
        let mut limits = Vec::with_capacity(n);
        for (&j, frame) in chain.joints.iter().zip(&chain.frames) {
            let joint = &self.robot.joints[j];
            let axis = rotate(&frame.rotation, &Vector3::from(joint.axis.xyz.0));
            joints.push(
                Joint::try_new(frame * Point3::origin(), axis)
                    .map_err(|e| urdf_err(format!("joint {:?}: {e}", joint.name)))?,
            );
            let pi = std::f64::consts::PI;
            let (lo, hi) = match joint.joint_type {
                urdf_rs::JointType::Continuous => (-pi, pi),
                _ => {
                    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
                    (
                        if lo.is_finite() { lo } else { -pi },
                        if hi.is_finite() { hi } else { pi },
                    )
                }
            };
            if lo > hi {
                return Err(urdf_err(format!(
                    "joint {:?}: lower limit {lo} > upper limit {hi}",
                    joint.name
                )));
            }
            limits.push((lo, hi));
        }
        // The fingertip: a tip frame, else the far end of a capsule, else the far point of the
        // last link's geometry.
        let last = &chain.parts[n - 1];
        let o = joints[n - 1].origin();
        let tip = if let Some(t) = chain.tips[n - 1].last() {
            *t
        } else if let [(at, Primitive::Capsule { half_length, .. })] = &last[..] {
            let (a, b) = capsule_ends(at, *half_length);
            if (a - o).norm() > (b - o).norm() {
                a
            } else {
                b
            }
        } else if !last.is_empty() {
            let solid = LinkSolid::try_new(
                last.iter()
                    .map(|(at, p)| LinkPart {
                        pose: *at,
                        primitive: p.clone(),
                    })
                    .collect(),
            )?;
            let reach = solid.reach_from(&o);
            let dir = last
                .iter()
                .map(|(at, _)| at.translation.vector - o.coords)
                .sum::<Vector3>();
            o + dir
                .try_normalize(1e-300)
                .unwrap_or_else(|| rotate(&chain.frames[n - 1].rotation, &Vector3::z()))
                * reach
        } else {
            return Err(urdf_err(format!(
                "finger ending at {:?}: its last link has no geometry and no tip frame",
                self.robot.links[chain.leaf].name
            )));
        };
        let ends: Vec<Point3> = (0..n)
            .map(|k| joints.get(k + 1).map_or(tip, Joint::origin))
            .collect();
        let shapes = (0..n)
            .map(|k| {
                let parts = &chain.parts[k];
                match &parts[..] {
                    [] => Ok(LinkShape::None),
                    [(at, Primitive::Capsule { radius, half_length })] => {
                        let (a, b) = capsule_ends(at, *half_length);
                        let (s, e) = (joints[k].origin(), ends[k]);
                        let tol = 1e-9 * (1.0 + s.coords.norm() + e.coords.norm());
                        if ((a - s).norm() <= tol && (b - e).norm() <= tol)
                            || ((b - s).norm() <= tol && (a - e).norm() <= tol)
                        {
                            Ok(LinkShape::Capsule { radius: *radius })
                        } else {
                            solid_of(parts)
                        }
                    }
                    _ => solid_of(parts),
                }
            })
            .collect::<Result<Vec<_>>>()?;
        Finger::with_shapes(joints, tip, shapes, limits)
    }

    fn actuators(
        &self,
        index_of: &HashMap<usize, (usize, usize)>,
    ) -> Result<(Vec<Actuator>, Vec<Vec<String>>)> {
        let by_name: HashMap<&str, usize> = self
            .robot
            .joints
            .iter()
            .enumerate()
            .map(|(j, jt)| (jt.name.as_str(), j))
            .collect();
        // Resolve each joint's leader through chains of mimics: (leader, ratio, offset).
        let resolve = |mut j: usize| -> Result<(usize, Real, Real)> {
            let (mut m, mut c) = (1.0, 0.0);
            for _ in 0..=self.robot.joints.len() {
                let Some(mimic) = &self.robot.joints[j].mimic else {
                    return Ok((j, m, c));
                };
                let leader = *by_name.get(mimic.joint.as_str()).ok_or_else(|| {
                    urdf_err(format!(
                        "joint {:?} mimics a missing joint {:?}",
                        self.robot.joints[j].name, mimic.joint
                    ))
                })?;
                let (mj, cj) = (mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0));
                if !(mj.is_finite() && cj.is_finite()) {
                    return Err(urdf_err(format!(
                        "joint {:?}: mimic values not finite",
                        self.robot.joints[j].name
                    )));
                }
                // q = m q_j + c and q_j = mj q_leader + cj: q = (m mj) q_leader + (c + m cj).
                c += m * cj;
                m *= mj;
                j = leader;
            }
            Err(urdf_err("mimic joints form a cycle"))
        };
        let mut order: Vec<(usize, usize, usize)> = index_of.iter().map(|(&j, &(i, k))| (i, k, j)).collect();
        order.sort_unstable();
        let mut groups: Vec<(usize, Vec<Drive>, Vec<String>)> = Vec::new();
        for &(i, k, j) in &order {
            let (leader, ratio, offset) = resolve(j)?;
            if !index_of.contains_key(&leader) {
                return Err(urdf_err(format!(
                    "joint {:?} mimics {:?}, which is not a finger joint",
                    self.robot.joints[j].name, self.robot.joints[leader].name
                )));
            }
            let drive = Drive {
                finger: i,
                joint: k,
                ratio,
                offset,
            };
            let name = self.robot.joints[j].name.clone();
            match groups.iter_mut().find(|g| g.0 == leader) {
                Some(g) if leader == j => {
                    g.1.insert(0, drive);
                    g.2.insert(0, name);
                }
                Some(g) => {
                    g.1.push(drive);
                    g.2.push(name);
                }
                None => groups.push((leader, vec![drive], vec![name])),
            }
        }
        // Order actuators by their leader's place (finger, joint).
        groups.sort_by_key(|g| index_of[&g.0]);
        let mut acts = Vec::with_capacity(groups.len());
        let mut names = Vec::with_capacity(groups.len());
        for (_, drives, n) in groups {
            acts.push(Actuator::try_new(drives)?);
            names.push(n);
        }
        Ok((acts, names))
    }
}

fn capsule_ends(at: &Isometry3, half_length: Real) -> (Point3, Point3) {
    let z = rotate(&at.rotation, &Vector3::z()) * half_length;
    let c = Point3::from(at.translation.vector);
    (c - z, c + z)
}

fn solid_of(parts: &[(Isometry3, Primitive)]) -> Result<LinkShape> {
    Ok(LinkShape::Solid(LinkSolid::try_new(
        parts
            .iter()
            .map(|(at, p)| LinkPart {
                pose: *at,
                primitive: p.clone(),
            })
            .collect(),
    )?))
}
