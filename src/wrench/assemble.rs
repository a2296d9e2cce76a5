//! The input of Phi (a posture with a torque command) and its assembly into per-finger blocks.

use crate::error::{check_finite, Error, Result};
use crate::friction::{Cone, FrictionModel};
use crate::kinematics::{contact_jacobian, Joint};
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
#[derive(Clone, Debug)]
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

    pub(crate) fn combine(&self, x: &[Real]) -> Wrench {
        self.wrench.iter().zip(x).map(|(w, &xi)| w * xi).sum()
    }
}

fn unit_wrench(f: &Vector3, p: &Point3, r_g: &Point3) -> Wrench {
    let m = (p - r_g).cross(f);
    Wrench::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// A force column (one generator, or one axis of a Coulomb contact's force).
struct Column {
    wrench: Wrench,
    torque: Vec<Real>,
}

fn columns_of(
    joints: &[Joint],
    link: Option<usize>,
    point: &Point3,
    cone: &Cone,
    r_g: &Point3,
    lin: &mut Vec<Column>,
    soc: &mut Vec<(Vec<Column>, UnitVector3, Real)>,
) {
    let jt = link.map(|l| contact_jacobian(joints, l, point).transpose());
    let column = |f: &Vector3| Column {
        wrench: unit_wrench(f, point, r_g),
        torque: jt
            .as_ref()
            .map_or_else(Vec::new, |jt| (jt * f).as_slice().to_vec()),
    };
    match cone {
        Cone::Polyhedral(gens) => lin.extend(gens.iter().map(|g| column(g))),
        Cone::Coulomb { normal, mu } => soc.push((
            (0..3).map(|k| column(&Vector3::ith(k, 1.0))).collect(),
            *normal,
            *mu,
        )),
    }
}

fn block_from(
    rows: usize,
    tau: Vec<Real>,
    lin: Vec<Column>,
    soc: Vec<(Vec<Column>, UnitVector3, Real)>,
) -> Block {
    let mut all: Vec<Column> = lin;
    let mut soc_idx = Vec::with_capacity(soc.len());
    for (cols, n, mu) in soc {
        soc_idx.push((all.len(), n, mu));
        all.extend(cols);
    }
    let mut torque_map = vec![0.0; rows * all.len()];
    for (j, c) in all.iter().enumerate() {
        for (i, t) in c.torque.iter().enumerate() {
            torque_map[i * all.len() + j] = *t;
        }
    }
    Block {
        tau,
        torque_map,
        wrench: all.into_iter().map(|c| c.wrench).collect(),
        soc: soc_idx,
    }
}

fn contact_cone(
    model: &FrictionModel,
    normal: &UnitVector3,
    gens: &Option<Vec<UnitVector3>>,
    what: &dyn Fn() -> String,
) -> Result<Cone> {
    match gens {
        Some(g) if g.is_empty() => Err(Error::EmptyGenerators { what: what() }),
        Some(g) => {
            for v in g {
                check_finite(what, v.as_slice())?;
            }
            Ok(Cone::Polyhedral(g.clone()))
        }
        None => {
            check_finite(what, normal.as_slice())?;
            Ok(model.cone(normal))
        }
    }
}

/// Validates `state` and builds one block per finger, plus one for the palm if it has contacts.
pub(crate) fn assemble(state: &GraspState) -> Result<(Vec<Block>, Wrench)> {
    check_finite(|| "weight".into(), state.weight.as_slice())?;
    let r_g = state.center_of_gravity;
    check_finite(|| "center of gravity".into(), r_g.coords.as_slice())?;
    let mut blocks = Vec::with_capacity(state.fingers.len() + 1);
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
        let (mut lin, mut soc) = (Vec::new(), Vec::new());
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
            let cone = contact_cone(&state.friction, &c.normal, &c.generators, &what)?;
            columns_of(&f.joints, Some(c.link), &c.point, &cone, &r_g, &mut lin, &mut soc);
        }
        blocks.push(block_from(n, f.torques.clone(), lin, soc));
    }
    if !state.palm.is_empty() {
        let (mut lin, mut soc) = (Vec::new(), Vec::new());
        for (c_idx, c) in state.palm.iter().enumerate() {
            let what = || format!("palm contact {c_idx}");
            check_finite(what, c.point.coords.as_slice())?;
            let cone = contact_cone(&state.friction, &c.normal, &c.generators, &what)?;
            columns_of(&[], None, &c.point, &cone, &r_g, &mut lin, &mut soc);
        }
        blocks.push(block_from(0, Vec::new(), lin, soc));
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
    Ok((blocks, Wrench::new(w.x, w.y, w.z, 0.0, 0.0, 0.0)))
}
