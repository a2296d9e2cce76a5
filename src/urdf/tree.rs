//! The kinematic tree of a URDF: links, joints, the palm's rigid body, and the fingers as the
//! serial chains of movable joints below it, with fixed branches folded into the link they
//! hang from.

use super::frames::{compose, pose};
use super::meshes::MeshCache;
use super::UrdfOptions;
use crate::error::{check_size, Error, Result, Subject, UrdfReason};
use crate::kinematics::Primitive;
use crate::math::{Isometry3, Point3};
use parry3d_f64::shape::SharedShape;
use std::collections::HashMap;

/// A parsed URDF with its links and joints indexed.
pub(super) struct Tree<'a> {
    pub(super) robot: &'a urdf_rs::Robot,
    pub(super) options: &'a UrdfOptions,
    pub(super) link_index: HashMap<&'a str, usize>,
    /// Joints whose parent is each link, in file order.
    children: Vec<Vec<usize>>,
    /// The joint whose child is each link.
    parent: Vec<Option<usize>>,
}

/// A finger's chain: its movable joints (proximal first) and the frame of each at zero
/// angles, in the hand frame.
pub(super) struct Chain {
    pub(super) joints: Vec<usize>,
    pub(super) frames: Vec<Isometry3>,
    /// The leaf link that ends the chain.
    pub(super) leaf: usize,
}

/// One collision part in the hand frame at zero angles, with its parry shape when the load
/// has built it already (a mesh).
#[derive(Clone)]
pub(super) struct Part {
    pub(super) at: Isometry3,
    pub(super) primitive: Primitive,
    pub(super) built: Option<SharedShape>,
}

/// What hangs on the link after each movable joint: collision parts (in the hand frame) and
/// the frames of fixed leaves (name, origin), in file order.
#[derive(Default)]
pub(super) struct LinkParts {
    pub(super) parts: Vec<Part>,
    pub(super) leaves: Vec<(String, Point3)>,
}

/// The fingers found by [`Tree::fingers`]: chains in file order, and what each movable
/// joint's link carries, and the palm body's collisions (hand frame).
pub(super) struct Fingers {
    pub(super) chains: Vec<Chain>,
    pub(super) links: HashMap<usize, LinkParts>,
    pub(super) palm: Vec<Part>,
}

fn err(reason: UrdfReason) -> Error {
    reason.into()
}

impl<'a> Tree<'a> {
    pub(super) fn new(robot: &'a urdf_rs::Robot, options: &'a UrdfOptions) -> Result<Self> {
        let n = robot.links.len();
        let max = crate::limits::MAX_URDF_LINKS as u64;
        check_size(Subject::Named("URDF links"), n as u64, max)?;
        check_size(Subject::Named("URDF joints"), robot.joints.len() as u64, max)?;
        if n == 0 {
            return Err(err(UrdfReason::NoLinks));
        }
        let mut link_index = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(err(UrdfReason::DuplicateLink { link: l.name.clone() }));
            }
        }
        let mut children = vec![Vec::new(); n];
        let mut parent = vec![None; n];
        for (j, joint) in robot.joints.iter().enumerate() {
            check_kind(joint)?;
            let find = |name: &str| {
                link_index.get(name).copied().ok_or_else(|| {
                    err(UrdfReason::MissingLink {
                        joint: joint.name.clone(),
                        link: name.to_string(),
                    })
                })
            };
            let (p, c) = (find(&joint.parent.link)?, find(&joint.child.link)?);
            if parent[c].replace(j).is_some() {
                return Err(err(UrdfReason::TwoParents {
                    link: joint.child.link.clone(),
                }));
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

    pub(super) fn is_movable(&self, j: usize) -> bool {
        self.robot.joints[j].joint_type != urdf_rs::JointType::Fixed
    }

    fn parent_link(&self, j: usize) -> usize {
        self.link_index[self.robot.joints[j].parent.link.as_str()]
    }

    /// The palm link and its frame in the root's frame (joints at zero).
    pub(super) fn palm(&self) -> Result<(usize, Isometry3)> {
        let roots: Vec<usize> = (0..self.robot.links.len())
            .filter(|&l| self.parent[l].is_none())
            .collect();
        let [root] = roots[..] else {
            return Err(err(UrdfReason::Roots { roots: roots.len() }));
        };
        let palm = match &self.options.palm {
            None => self.link_index.get("palm").copied().unwrap_or(root),
            Some(name) => *self
                .link_index
                .get(name.as_str())
                .ok_or_else(|| err(UrdfReason::NoPalm { link: name.clone() }))?,
        };
        // Walk up from the palm to the root (one root and one parent per link: no cycle can
        // hold the palm, but the walk is bounded all the same).
        let mut frame = Isometry3::identity();
        let mut l = palm;
        for _ in 0..=self.robot.links.len() {
            let Some(j) = self.parent[l] else {
                return Ok((palm, frame));
            };
            frame = compose(&pose(&self.robot.joints[j].origin)?, &frame);
            l = self.parent_link(j);
        }
        Err(err(UrdfReason::Cycle))
    }

    /// The top link of the rigid body the palm belongs to (fixed joints fold a child into its
    /// parent), and its frame.
    pub(super) fn palm_body(&self, palm: usize, palm_frame: Isometry3) -> Result<(usize, Isometry3)> {
        let (mut l, mut frame) = (palm, palm_frame);
        while let Some(j) = self.parent[l].filter(|&j| !self.is_movable(j)) {
            frame = compose(&frame, &pose(&self.robot.joints[j].origin)?.inverse());
            l = self.parent_link(j);
        }
        Ok((l, frame))
    }

    /// The fingers below the palm body `palm` (at `frame`): a depth-first walk (an explicit
    /// stack, so that a long chain cannot overflow the call stack) that gives every link's
    /// collisions and fixed leaves to the last movable joint above it. A leaf chain whose
    /// movable joints all lie on another chain (a sensor, IMU, camera or tip frame on a fixed
    /// branch) ends no finger; two chains that share a movable joint and part below it are
    /// [`UrdfReason::Branching`].
    pub(super) fn fingers(&self, palm: usize, frame: Isometry3, meshes: &mut MeshCache) -> Result<Fingers> {
        let mut links: HashMap<usize, LinkParts> = HashMap::new();
        let mut palm_parts: Vec<Part> = Vec::new();
        let mut leaves: Vec<Chain> = Vec::new();
        let start = Chain {
            joints: vec![],
            frames: vec![],
            leaf: palm,
        };
        let mut stack = vec![(palm, frame, start)];
        let mut visited = 0usize;
        while let Some((link, frame, chain)) = stack.pop() {
            visited += 1;
            if visited > self.robot.links.len() {
                return Err(err(UrdfReason::Cycle));
            }
            if let Some(&owner) = chain.joints.last() {
                let entry = links.entry(owner).or_default();
                for c in &self.robot.links[link].collision {
                    let at = compose(&frame, &pose(&c.origin)?);
                    let (primitive, built) = meshes.primitive(&c.geometry)?;
                    entry.parts.push(Part { at, primitive, built });
                }
                if self.children[link].is_empty() && self.parent[link].is_some_and(|j| !self.is_movable(j)) {
                    let name = self.robot.links[link].name.clone();
                    entry.leaves.push((name, frame * Point3::origin()));
                }
            } else {
                // No movable joint above: the palm body (the palm link and the links fixed to
                // it), whose collisions are the palm's geometry.
                for c in &self.robot.links[link].collision {
                    let at = compose(&frame, &pose(&c.origin)?);
                    let (primitive, built) = meshes.primitive(&c.geometry)?;
                    palm_parts.push(Part { at, primitive, built });
                }
            }
            if self.children[link].is_empty() {
                leaves.push(Chain { leaf: link, ..chain });
                continue;
            }
            // Children in reverse, so that the first in the file is walked first.
            for &j in self.children[link].iter().rev() {
                let child = self.link_index[self.robot.joints[j].child.link.as_str()];
                let at = compose(&frame, &pose(&self.robot.joints[j].origin)?);
                let mut next = Chain {
                    joints: chain.joints.clone(),
                    frames: chain.frames.clone(),
                    leaf: chain.leaf,
                };
                if self.is_movable(j) {
                    next.joints.push(j);
                    next.frames.push(at);
                }
                stack.push((child, at, next));
            }
        }
        let chains = self.serial_chains(leaves)?;
        Ok(Fingers {
            chains,
            links,
            palm: palm_parts,
        })
    }

    /// The leaf chains that end fingers: those with a movable joint that are not a prefix of
    /// another (a fixed branch off a finger's link), checked to share no joint.
    fn serial_chains(&self, leaves: Vec<Chain>) -> Result<Vec<Chain>> {
        let joints: Vec<Vec<usize>> = leaves.iter().map(|c| c.joints.clone()).collect();
        let mut chains: Vec<Chain> = Vec::new();
        for (i, chain) in leaves.into_iter().enumerate() {
            let folded = joints.iter().enumerate().any(|(k, other)| {
                k != i
                    && other.len() >= chain.joints.len()
                    && other.starts_with(&chain.joints)
                    && (other.len() > chain.joints.len() || k < i)
            });
            if chain.joints.is_empty() || folded {
                continue;
            }
            for other in &chains {
                let shared = other
                    .joints
                    .iter()
                    .zip(&chain.joints)
                    .take_while(|(a, b)| a == b)
                    .count();
                if shared > 0 {
                    return Err(err(UrdfReason::Branching {
                        joint: self.robot.joints[chain.joints[shared - 1]].name.clone(),
                    }));
                }
            }
            chains.push(chain);
        }
        Ok(chains)
    }
}

/// Refuses the joint kinds the hand model does not have.
fn check_kind(joint: &urdf_rs::Joint) -> Result<()> {
    let kind = match joint.joint_type {
        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous | urdf_rs::JointType::Fixed => {
            return Ok(())
        }
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Spherical => "spherical",
    };
    Err(Error::UnsupportedJoint {
        joint: joint.name.clone(),
        kind,
    })
}
