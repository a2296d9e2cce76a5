//! Assembly of a grasp state into per-block LP data: a torque-independent template (the
//! torque map `J^T V` and the unit wrenches of every column), then the torque command as the
//! right-hand side.

use crate::error::{check_finite, Error, Result, Subject};
use crate::friction::{edge, tangent_basis, ConeKind, FrictionModel};
use crate::grasp::GraspState;
use crate::math::{Point3, Real, UnitVector3, Vector3, Wrench};

/// A coupled block: the contacts whose forces share actuator rows, as LP data. Today each
/// finger is one block (one actuator per joint, no coupling across fingers), and the palm is a
/// block with no actuator rows.
#[derive(Clone, Debug, Default)]
pub(crate) struct CoupledBlock {
    /// Commanded actuator torques (the equality right-hand side), set after the template.
    pub tau: Vec<Real>,
    /// `J^T V`, row-major `tau.len() x cols`.
    pub torque_map: Vec<Real>,
    /// The object wrench of a unit of each column.
    pub wrench: Vec<Wrench>,
    /// Coulomb contacts: first of their three force columns (x, y, z), inward normal, mu.
    pub soc: Vec<(usize, UnitVector3, Real)>,
    /// The contact (index within the finger, or within the palm) of each column.
    pub contact_of: Vec<usize>,
}

impl CoupledBlock {
    pub(crate) fn cols(&self) -> usize {
        self.wrench.len()
    }
}

fn unit_wrench(f: &Vector3, p: &Point3, r_g: &Point3) -> Wrench {
    let m = (p - r_g).cross(f);
    Wrench::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// One contact as the builder sees it: point, inward normal, explicit generators, its own
/// coefficient, and its Jacobian columns `a_k x (p - o_k)` for every joint of its finger (zero
/// beyond its link; none for the palm).
type ContactRef<'c> = (
    &'c Point3,
    &'c UnitVector3,
    &'c Option<Vec<UnitVector3>>,
    Option<Real>,
    &'c [Vector3],
);

/// Fills a block's template from its contacts: polyhedral columns first, then three force
/// columns per exact Coulomb contact. `unit_circle` is `(cos, sin)` of the model's edges.
struct BlockBuilder<'a> {
    model: &'a FrictionModel,
    unit_circle: &'a [(Real, Real)],
    r_g: Point3,
}

impl BlockBuilder<'_> {
    fn build_into<'c>(
        &self,
        b: &mut CoupledBlock,
        rows: usize,
        contacts: impl Iterator<Item = ContactRef<'c>> + Clone,
    ) {
        let exact = self.model.kind() == ConeKind::Exact;
        let lin: usize = contacts
            .clone()
            .map(|(_, _, g, _, _)| match g {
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
        b.tau.resize(rows, 0.0);
        b.torque_map.clear();
        b.torque_map.resize(rows * cols, 0.0);
        b.wrench.clear();
        b.soc.clear();
        b.contact_of.clear();
        let push = |b: &mut CoupledBlock, ci: usize, f: &Vector3, p: &Point3, jac: &[Vector3]| {
            let col = b.wrench.len();
            for (k, jk) in jac.iter().enumerate() {
                b.torque_map[k * cols + col] = jk.dot(f);
            }
            b.wrench.push(unit_wrench(f, p, &self.r_g));
            b.contact_of.push(ci);
        };
        for (ci, (p, n, g, mu, jac)) in contacts.clone().enumerate() {
            match g {
                Some(g) => g.iter().for_each(|v| push(b, ci, v, p, jac)),
                None if exact => {}
                None => {
                    let mu = self.model.edge_mu_of(mu.unwrap_or(self.model.mu()));
                    let (t1, t2) = tangent_basis(n);
                    for &(c, s) in self.unit_circle {
                        push(b, ci, &edge(n, &t1, &t2, mu, c, s), p, jac);
                    }
                }
            }
        }
        if exact {
            for (ci, (p, n, g, mu, jac)) in contacts.enumerate() {
                if g.is_none() {
                    b.soc.push((b.wrench.len(), *n, mu.unwrap_or(self.model.mu())));
                    for k in 0..3 {
                        push(b, ci, &Vector3::ith(k, 1.0), p, jac);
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

/// Builds the torque-independent template of a validated `state`: one block per finger, plus
/// one for the palm if it has contacts, into `blocks` (their vectors are reused; every `tau`
/// is zero until [`set_command`]). Returns `[Mg; 0]`.
///
/// # Errors
/// [`Error::NonFinite`] when finite inputs overflow the LP data (coordinates near `f64::MAX`).
pub(crate) fn assemble_into(
    state: &GraspState,
    blocks: &mut Vec<CoupledBlock>,
    scratch: &mut AssembleScratch,
) -> Result<Wrench> {
    let AssembleScratch { jac, unit_circle } = scratch;
    unit_circle.clear();
    unit_circle.extend(crate::friction::unit_circle(state.friction.edges()));
    let builder = BlockBuilder {
        model: &state.friction,
        unit_circle,
        r_g: state.center_of_gravity,
    };
    let n_blocks = state.fingers.len() + usize::from(!state.palm.is_empty());
    blocks.resize_with(n_blocks, CoupledBlock::default);
    for (f, block) in state.fingers.iter().zip(blocks.iter_mut()) {
        let n = f.joints.len();
        // Jacobian columns a_k x (p - o_k), k <= link (Eq. 1), zero beyond: one buffer per finger.
        jac.clear();
        jac.extend(f.contacts.iter().flat_map(|c| {
            f.joints.iter().enumerate().map(move |(k, j)| {
                if k <= c.link {
                    j.axis().cross(&(c.point - j.origin()))
                } else {
                    Vector3::zeros()
                }
            })
        }));
        let contacts = f
            .contacts
            .iter()
            .zip(jac.chunks_exact(n))
            .map(|(c, jac)| (&c.point, &c.normal, &c.generators, c.mu, jac));
        builder.build_into(block, n, contacts);
    }
    if !state.palm.is_empty() {
        let contacts = state
            .palm
            .iter()
            .map(|c| (&c.point, &c.normal, &c.generators, c.mu, &[][..]));
        builder.build_into(&mut blocks[n_blocks - 1], 0, contacts);
    }
    // Finite inputs can still overflow (coordinates near f64::MAX): refuse such LP data.
    let finite = blocks.iter().all(|b| {
        b.torque_map.iter().all(|v| v.is_finite()) && b.wrench.iter().all(|w| w.iter().all(|v| v.is_finite()))
    });
    if !finite {
        return Err(Error::NonFinite {
            what: Subject::Named("LP data (inputs too large)"),
        });
    }
    let w = state.weight;
    Ok(Wrench::new(w.x, w.y, w.z, 0.0, 0.0, 0.0))
}

/// Checks a torque command against the finger blocks: one finite torque per row.
///
/// # Errors
/// [`Error::DimensionMismatch`] or [`Error::NonFinite`] naming the finger.
pub(crate) fn check_command<'t>(
    blocks: &[CoupledBlock],
    fingers: usize,
    torques: impl ExactSizeIterator<Item = &'t [Real]>,
) -> Result<()> {
    if torques.len() != fingers {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("torque command (fingers)"),
            expected: fingers,
            got: torques.len(),
        });
    }
    for (i, (b, t)) in blocks.iter().zip(torques).enumerate() {
        if t.len() != b.tau.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Torques { finger: i },
                expected: b.tau.len(),
                got: t.len(),
            });
        }
        check_finite(Subject::Torques { finger: i }, t)?;
    }
    Ok(())
}

/// Sets the torque command of every finger block (`torques[i]` for finger `i`; the palm block
/// has no rows).
///
/// # Errors
/// As [`check_command`]; on error nothing changes.
pub(crate) fn set_command<'t>(
    blocks: &mut [CoupledBlock],
    fingers: usize,
    torques: impl ExactSizeIterator<Item = &'t [Real]> + Clone,
) -> Result<()> {
    check_command(blocks, fingers, torques.clone())?;
    for (b, t) in blocks.iter_mut().zip(torques) {
        b.tau.copy_from_slice(t);
    }
    Ok(())
}
