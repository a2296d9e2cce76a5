//! Hands from URDF (through `urdf-rs`; feature `urdf`).
//!
//! # The model read
//! - **Palm and fingers.** The palm is a link the caller names (default: the link named
//!   `palm` if there is one, else the root link); with the links fixed to it, it is one rigid
//!   body. Each finger is the chain of movable joints from that body to a leaf link, in the
//!   order the file lists the joints. A branch that holds no movable joint (a sensor, IMU,
//!   camera or tip frame on fixed joints, with or without geometry) is part of the link it
//!   hangs from: its collisions join that link's, and it ends no finger. Only movable joints on
//!   two branches below one movable joint are refused ([`UrdfReason::Branching`]): a finger is
//!   a serial chain.
//! - **Joints.** `revolute` (its `<limit>`; limits absent or infinite read as `[-pi, pi]`) and
//!   `continuous` (`[-pi, pi]`). `fixed` joints are folded into their parent: the child's
//!   collisions join the parent link's. `prismatic`, `planar`, `floating` and `spherical` are
//!   [`Error::UnsupportedJoint`](crate::Error::UnsupportedJoint), naming the joint.
//! - **Coupling.** `<mimic joint multiplier offset>` (URDF's defaults 1 and 0) puts the joint
//!   in its leader's actuator (chains of mimics compose). Actuators are listed leader by
//!   leader, in finger and joint order; the hand is coupled when some actuator drives more than
//!   one joint.
//! - **Palm.** The palm body's collisions (the palm link's and those of the links fixed to it,
//!   a fixed knuckle included) are the palm's geometry ([`Hand::with_palm_solid`]): an object
//!   overlapping them is outside U_G (`penetrates_palm`), one touching them a palm contact when
//!   palm contacts are on. A palm body without collisions keeps the palm plane: through the
//!   palm link's origin, normal along the palm link's `+z` (the side the fingers close toward);
//!   [`UrdfOptions::palm_normal`] overrides the axis (it also says which side the fingers are
//!   on for the tools' checks).
//! - **Geometry.** Every `<collision>` of a link (and of links fixed to it), each with its own
//!   origin: `box`, `cylinder`, `sphere`, `capsule` (the common extension: along `z`,
//!   `length` between the cap centres) and `mesh` (STL, OBJ or COLLADA `.dae`, with `scale`;
//!   COLLADA's `<unit>` is honoured and its `<up_axis>` ignored, as RViz and MoveIt read it).
//!   A cylinder whose two cap centres carry spheres of its radius on the same link is the
//!   capsule it describes (URDF has no capsule: files write it so). A link whose single
//!   collision is a capsule whose core runs from its joint to the next joint (or to the
//!   fingertip) is the paper's capsule link and takes the analytic contact paths; any other
//!   geometry is a [`LinkSolid`]. A link without collisions never touches. Points are the
//!   same within `1e-9` times the size of their coordinates (plus one metre).
//! - **Fingertip.** The frame of a leaf fixed to the last link (one whose name holds `tip`
//!   when there are several, else the last in the file), else the far end of the last link's
//!   capsule, else the far point of its geometry.
//! - **Frames.** The hand frame is the root link's. Rotations within `1e-12` of a signed
//!   permutation (quarter turns in `rpy`) are made exact.
//!
//! # Untrusted input
//! Text past [`crate::limits::MAX_URDF_BYTES`], XML nested deeper than
//! [`crate::limits::MAX_URDF_DEPTH`] (checked before parsing), more than
//! [`crate::limits::MAX_URDF_LINKS`] links or joints, a mesh file past
//! [`crate::limits::MAX_MESH_BYTES`], and one URDF's meshes past
//! [`crate::limits::MAX_URDF_MESH_BYTES`] (each distinct file once) or
//! [`crate::limits::MAX_URDF_MESH_TRIANGLES`] (every use) are [`Error::TooLarge`](crate::Error::TooLarge). Each mesh
//! file is read once per load (a cache by the path of the file opened), and every file (the
//! URDF's and its meshes') is opened once, without blocking, and checked as opened: only a
//! regular file is read (a FIFO or a device is refused), and its size limit holds while it is
//! read. A mesh path is resolved against the caller's directory (`package://NAME/` is
//! stripped first, or resolved through [`UrdfOptions::packages`] when a map is given); a path with `..`, an absolute path, or a file that lies outside the
//! directory through a symbolic link (as opened) is [`Error::Mesh`](crate::Error::Mesh) unless
//! [`UrdfOptions::allow_outside_paths`] is set.
//!
//! xacro is not expanded. What xacro would still have to expand is refused with the element
//! and its line ([`UrdfReason::Xacro`], [`UrdfReason::XacroSubstitution`]): an element in the
//! xacro namespace, or a `${...}` or `$(...)` substitution in an attribute value. Comments,
//! the `xmlns:xacro` declaration and the word in text are fine: xacro's output loads.

mod frames;
mod links;
mod meshes;
mod mimic;
mod names;
pub use names::FOLLOWER_TOLERANCE;
mod tree;
mod xml;

use crate::error::{check_size, Result, Subject, UrdfReason};
use crate::kinematics::Hand;
#[cfg(doc)]
use crate::kinematics::LinkSolid;
use crate::math::{Point3, Real, Vector3};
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
    /// ROS package directories by package name. When not empty, `package://NAME/PATH`
    /// resolves to `PATH` under `packages[NAME]` (and must stay inside it, as a mesh path must
    /// stay inside `mesh_dir`), and a package not in the map is [`Error::Mesh`](crate::Error::Mesh); paths without
    /// `package://` still resolve against `mesh_dir`. When empty (the default), `package://NAME/`
    /// is stripped and the rest resolves against `mesh_dir`, so two packages' meshes with the
    /// same relative path are one file.
    pub packages: std::collections::BTreeMap<String, PathBuf>,
}

/// A hand read from a hand file (URDF or MJCF: one type serves both readers), with the names
/// behind its indices.
#[derive(Clone, Debug)]
pub struct NamedHand {
    /// The hand (coupled when the file has mimic joints or joint couplings).
    pub hand: Hand,
    /// Per finger: its leaf link and its joints' names, proximal first.
    pub fingers: Vec<NamedFinger>,
    /// Per actuator (the command order): the names of the joints it drives, leader first.
    pub actuators: Vec<Vec<String>>,
    /// Per actuator: the torque range the file states for it (N m), if any: an MJCF
    /// actuator's `forcerange` when it is force-limited (`forcelimited`, or `autolimits` with a
    /// range). Empty for a URDF hand (its `effort` limits are not read). A planner's default
    /// box for torque synthesis (Python `synthesize` without bounds).
    pub torque_ranges: Vec<Option<(Real, Real)>>,
    /// Per actuator: the torque it applies about its leader joint per unit of the file's
    /// actuator force (MJCF: the `gear`, times the tendon's coefficients and the coupling
    /// ratios for an actuator on a fixed tendon; [`crate::mjcf::actuator`]). A command is that
    /// torque (N m): a MuJoCo force `u` is the command `gain * u`, and `torque_ranges` are
    /// already scaled. Empty when every gain is 1 (every URDF hand).
    pub actuator_gains: Vec<Real>,
}

/// Names of one finger read from a hand file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct NamedFinger {
    /// The leaf link (URDF) or tip site or body (MJCF) that ends the finger.
    pub leaf: String,
    /// Its movable joints, proximal first.
    pub joints: Vec<String>,
}

/// The former name of [`NamedHand`] (before MJCF hands shared it).
#[deprecated(note = "renamed NamedHand: the MJCF reader returns it too")]
pub type UrdfHand = NamedHand;

/// The former name of [`NamedFinger`].
#[deprecated(note = "renamed NamedFinger: the MJCF reader returns it too")]
pub type UrdfFinger = NamedFinger;

/// Reads a URDF file; meshes resolve against its directory unless `options.mesh_dir` says
/// otherwise.
///
/// # Errors
/// As [`hand_from_urdf`], and I/O errors; the file is opened as the module docs say (a
/// regular file, [`crate::limits::MAX_URDF_BYTES`] enforced while it is read).
pub fn hand_from_urdf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<NamedHand> {
    let path = path.as_ref();
    let text = crate::files::read_text(
        path,
        Subject::Named("URDF file (bytes)"),
        crate::limits::MAX_URDF_BYTES,
    )?;
    hand_from_urdf_text_of(&text, path, options)
}

/// [`hand_from_urdf`] of the text read from the file at `path`: meshes resolve against the
/// file's directory unless `options.mesh_dir` says otherwise.
pub(crate) fn hand_from_urdf_text_of(text: &str, path: &Path, options: &UrdfOptions) -> Result<NamedHand> {
    let mut opts = options.clone();
    if opts.mesh_dir.is_none() {
        opts.mesh_dir = Some(crate::files::dir_of(path));
    }
    hand_from_urdf(text, &opts)
}

/// Reads a hand from URDF text (module docs: the model read).
///
/// # Errors
/// [`Error::Urdf`](crate::Error::Urdf) (malformed XML, xacro still to expand, a missing or repeated link, several
/// roots, a cycle, a branching finger, a bad limit or mimic: [`UrdfReason`]),
/// [`Error::UnsupportedJoint`](crate::Error::UnsupportedJoint), [`Error::Mesh`](crate::Error::Mesh), [`Error::TooLarge`](crate::Error::TooLarge),
/// [`Error::InvalidShape`](crate::Error::InvalidShape) and the checks of [`crate::kinematics::Finger::with_shapes`].
pub fn hand_from_urdf(text: &str, options: &UrdfOptions) -> Result<NamedHand> {
    check_size(
        Subject::Named("URDF text (bytes)"),
        text.len() as u64,
        crate::limits::MAX_URDF_BYTES,
    )?;
    xml::check_depth(text)?;
    xml::check_expanded(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| UrdfReason::Malformed {
        line: 0,
        message: e.to_string(),
    })?;
    build(&tree::Tree::new(&robot, options)?)
}

/// The hand of a checked tree: fingers, palm plane, actuators.
fn build(tree: &tree::Tree<'_>) -> Result<NamedHand> {
    let (palm_link, palm_frame) = tree.palm()?;
    let (palm, body_frame) = tree.palm_body(palm_link, palm_frame)?;
    let mut meshes = meshes::MeshCache::new(tree.options);
    let found = tree.fingers(palm, body_frame, &mut meshes)?;
    let mut fingers = Vec::with_capacity(found.chains.len());
    let mut names = Vec::with_capacity(found.chains.len());
    let mut place_of: HashMap<usize, mimic::Place> = HashMap::new();
    for (i, chain) in found.chains.iter().enumerate() {
        for (k, &j) in chain.joints.iter().enumerate() {
            place_of.insert(j, (i, k));
        }
        names.push(NamedFinger {
            leaf: tree.robot.links[chain.leaf].name.clone(),
            joints: chain
                .joints
                .iter()
                .map(|&j| tree.robot.joints[j].name.clone())
                .collect(),
        });
        fingers.push(tree.finger(chain, &found.links)?);
    }
    if fingers.is_empty() {
        return Err(UrdfReason::NoFinger.into());
    }
    let normal = tree.options.palm_normal.unwrap_or_else(Vector3::z);
    let hand = Hand::try_new(
        fingers,
        palm_frame * Point3::origin(),
        frames::rotate(&palm_frame.rotation, &normal),
    )?;
    let hand = match links::palm_solid(&found.palm)? {
        Some(solid) => hand.with_palm_solid(solid),
        None => hand,
    };
    let (actuators, act_names) = tree.actuators(&place_of)?;
    let hand = hand.with_actuators(actuators)?;
    Ok(NamedHand {
        actuator_gains: Vec::new(),
        hand,
        fingers: names,
        actuators: act_names,
        torque_ranges: Vec::new(),
    })
}
