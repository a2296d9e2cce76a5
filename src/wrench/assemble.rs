//! The input of Phi (a posture with a torque command) and its assembly into per-finger blocks.

use crate::error::{check_finite, Error, Result};
use crate::friction::{edge, tangent_basis, ConeKind, FrictionModel};
use crate::kinematics::Joint;
use crate::math::{Point3, Real, UnitVector3, Vector3, Wrench};

/// A contact between a finger link and the object.
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The link that touches (link `k` is moved by joints `0..=k`).
    pub link: usize,
    /// The contact point (world).
    pub point: Point3,
    /// The inward normal: the direction in which the link pushes the object.
    pub normal: UnitVector3,
    /// Explicit cone generators replacing the friction model's cone at this contact.
    pub generators: Option<Vec<UnitVector3>>,
}

/// A contact between the palm and the object: no joint torque constrains its force.
#[derive(Clone, Debug, PartialEq)]
pub struct PalmContact {
    /// The contact point (world).
    pub point: Point3,
    /// The inward normal (palm pushing the object).
    pub normal: UnitVector3,
    /// Explicit cone generators replacing the friction model's cone.
    pub generators: Option<Vec<UnitVector3>>,
}

/// One finger of a posture: its joints at the posture's angles (world), its torque command and
/// its contacts.
#[derive(Clone, Debug, PartialEq)]
pub struct FingerState {
    /// World joints at the posture, proximal first.
    pub joints: Vec<Joint>,
    /// Commanded joint torques (N m, positive = about the joint axis), one per joint.
    pub torques: Vec<Real>,
    /// Contacts on this finger's links.
    pub contacts: Vec<Contact>,
}

/// A posture with a torque command: everything Phi depends on.
///
/// Valid when every value is finite, every finger has joints, `torques` has one entry per joint,
/// and every contact names an existing link; unit types already exclude zero normals.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspState {
    /// The fingers.
    pub fingers: Vec<FingerState>,
    /// Palm contacts (none in the paper's lifting phase).
    pub palm: Vec<PalmContact>,
    /// The friction model of every contact without explicit generators.
    pub friction: FrictionModel,
    /// The object's weight force `Mg` (N).
    pub weight: Vector3,
    /// The centre of gravity `r_G`: moments are taken about it.
    pub center_of_gravity: Point3,
}

/// One finger (or the palm: zero torque rows) as LP data.
#[derive(Clone, Debug, Default)]
pub(crate) struct Block {
    /// Commanded torques (the equality right-hand side).
    pub tau: Vec<Real>,
    /// `J^T V`, row-major `tau.len() x cols`.
    pub torque_map: Vec<Real>,
    /// The object wrench of a unit of each column.
    pub wrench: Vec<Wrench>,
    /// Coulomb contacts: first of their three force columns (x, y, z), inward normal, mu.
    pub soc: Vec<(usize, UnitVector3, Real)>,
}

impl Block {
    pub(crate) fn cols(&self) -> usize {
        self.wrench.len()
    }
}

fn unit_wrench(f: &Vector3, p: &Point3, r_g: &Point3) -> Wrench {
    let m = (p - r_g).cross(f);
    Wrench::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// Validates a contact's cone data: `Some(gens)` for explicit generators, `None` for the model.
fn check_cone(
    normal: &UnitVector3,
    gens: &Option<Vec<UnitVector3>>,
    what: &dyn Fn() -> String,
) -> Result<()> {
    check_finite(what, normal.as_slice())?;
    match gens {
        Some(g) if g.is_empty() => Err(Error::EmptyGenerators { what: what() }),
        Some(g) => g.iter().try_for_each(|v| check_finite(what, v.as_slice())),
        None => Ok(()),
    }
}

/// Fills a block from its contacts: polyhedral columns first, then three force columns per
/// exact Coulomb contact. `jac` maps a contact to its Jacobian columns `a_k x (p - o_k)` for
/// `k <= link` (empty for the palm); `unit_circle` is `(cos, sin)` of the model's edges.
struct BlockBuilder<'a> {
    model: &'a FrictionModel,
    unit_circle: &'a [(Real, Real)],
    r_g: Point3,
}

impl BlockBuilder<'_> {
    fn build_into<'c>(
        &self,
        b: &mut Block,
        rows: usize,
        tau: &[Real],
        contacts: impl Iterator<
                Item = (
                    &'c Point3,
                    &'c UnitVector3,
                    &'c Option<Vec<UnitVector3>>,
                    &'c [Vector3],
                ),
            > + Clone,
    ) {
        let exact = self.model.kind() == ConeKind::Exact;
        let lin: usize = contacts
            .clone()
            .map(|(_, _, g, _)| match g {
                Some(g) => g.len(),
                None if exact => 0,
                None => self.unit_circle.len(),
            })
            .sum();
        let n_soc = if exact {
            contacts.clone().filter(|c| c.2.is_none()).count()
        } else {
            0
        };
        let cols = lin + 3 * n_soc;
        b.tau.clear();
        b.tau.extend_from_slice(tau);
        b.torque_map.clear();
        b.torque_map.resize(rows * cols, 0.0);
        b.wrench.clear();
        b.soc.clear();
        let push = |b: &mut Block, col: usize, f: &Vector3, p: &Point3, jac: &[Vector3]| {
            for (k, jk) in jac.iter().enumerate() {
                b.torque_map[k * cols + col] = jk.dot(f);
            }
            b.wrench.push(unit_wrench(f, p, &self.r_g));
        };
        let mut col = 0;
        for (p, n, g, jac) in contacts.clone() {
            match g {
                Some(g) => {
                    for v in g {
                        push(b, col, v, p, jac);
                        col += 1;
                    }
                }
                None if exact => {}
                None => {
                    let mu = self.model.edge_mu();
                    let (t1, t2) = tangent_basis(n);
                    for &(c, s) in self.unit_circle {
                        push(b, col, &edge(n, &t1, &t2, mu, c, s), p, jac);
                        col += 1;
                    }
                }
            }
        }
        if exact {
            for (p, n, g, jac) in contacts {
                if g.is_none() {
                    b.soc.push((col, *n, self.model.mu()));
                    for k in 0..3 {
                        push(b, col, &Vector3::ith(k, 1.0), p, jac);
                        col += 1;
                    }
                }
            }
        }
    }
}

/// Reusable storage of [`assemble_into`].
#[derive(Clone, Debug, Default)]
pub(crate) struct AssembleScratch {
    jac: Vec<Vector3>,
    unit_circle: Vec<(Real, Real)>,
}

/// Validates `state` and builds one block per finger, plus one for the palm if it has contacts,
/// into `blocks` (their vectors are reused). Returns `[Mg; 0]`.
pub(crate) fn assemble_into(
    state: &GraspState,
    blocks: &mut Vec<Block>,
    scratch: &mut AssembleScratch,
) -> Result<Wrench> {
    check_finite(|| "weight".into(), state.weight.as_slice())?;
    let r_g = state.center_of_gravity;
    check_finite(|| "center of gravity".into(), r_g.coords.as_slice())?;
    let edges = state.friction.edges();
    let AssembleScratch { jac, unit_circle } = scratch;
    unit_circle.clear();
    unit_circle.extend(crate::friction::unit_circle(edges));
    let builder = BlockBuilder {
        model: &state.friction,
        unit_circle,
        r_g,
    };
    let n_blocks = state.fingers.len() + usize::from(!state.palm.is_empty());
    blocks.resize_with(n_blocks, Block::default);
    for (i, f) in state.fingers.iter().enumerate() {
        let n = f.joints.len();
        if n == 0 {
            return Err(Error::NoJoints { finger: i });
        }
        if f.torques.len() != n {
            return Err(Error::DimensionMismatch {
                what: format!("finger {i} torques"),
                expected: n,
                got: f.torques.len(),
            });
        }
        check_finite(|| format!("finger {i} torques"), &f.torques)?;
        for (k, j) in f.joints.iter().enumerate() {
            check_finite(|| format!("finger {i} joint {k}"), j.origin.coords.as_slice())?;
            check_finite(|| format!("finger {i} joint {k} axis"), j.axis.as_slice())?;
        }
        for (c_idx, c) in f.contacts.iter().enumerate() {
            if c.link >= n {
                return Err(Error::LinkOutOfRange {
                    finger: i,
                    link: c.link,
                    links: n,
                });
            }
            let what = || format!("finger {i} contact {c_idx}");
            check_finite(what, c.point.coords.as_slice())?;
            check_cone(&c.normal, &c.generators, &what)?;
        }
        // Jacobian columns a_k x (p - o_k), k <= link (Eq. 1), zero beyond: one buffer per finger.
        jac.clear();
        jac.extend(f.contacts.iter().flat_map(|c| {
            f.joints.iter().enumerate().map(move |(k, j)| {
                if k <= c.link {
                    j.axis.cross(&(c.point - j.origin))
                } else {
                    Vector3::zeros()
                }
            })
        }));
        let contacts = f
            .contacts
            .iter()
            .zip(jac.chunks_exact(n))
            .map(|(c, jac)| (&c.point, &c.normal, &c.generators, jac));
        builder.build_into(&mut blocks[i], n, &f.torques, contacts);
    }
    if !state.palm.is_empty() {
        for (c_idx, c) in state.palm.iter().enumerate() {
            let what = || format!("palm contact {c_idx}");
            check_finite(what, c.point.coords.as_slice())?;
            check_cone(&c.normal, &c.generators, &what)?;
        }
        let contacts = state
            .palm
            .iter()
            .map(|c| (&c.point, &c.normal, &c.generators, &[][..]));
        builder.build_into(&mut blocks[n_blocks - 1], 0, &[], contacts);
    }
    // Finite inputs can still overflow (coordinates near f64::MAX): refuse such LP data.
    for (i, b) in blocks.iter().enumerate() {
        let finite = b.torque_map.iter().all(|v| v.is_finite())
            && b.wrench.iter().all(|w| w.iter().all(|v| v.is_finite()));
        if !finite {
            return Err(Error::NonFinite {
                what: format!("LP data of block {i} (inputs too large)"),
            });
        }
    }
    let w = state.weight;
    Ok(Wrench::new(w.x, w.y, w.z, 0.0, 0.0, 0.0))
}
