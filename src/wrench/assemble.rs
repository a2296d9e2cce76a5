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
    /// The equality right-hand side: the commanded actuator torques (the first
    /// `command_rows`, set after the template), then one torque-box row per actuator with a
    /// tolerance (its `delta`).
    pub tau: Vec<Real>,
    /// How many rows of `tau` are actuator rows (the rest are torque-box rows).
    pub command_rows: usize,
    /// The torque boxes: `(row, delta)` per actuator row with a tolerance, in box-row order.
    pub boxes: Vec<(usize, Real)>,
    /// The first of the boxes' `3 * boxes.len()` columns.
    pub box_first: usize,
    /// `J^T V`, row-major `tau.len() x cols`.
    pub torque_map: Vec<Real>,
    /// The object wrench of a unit of each column.
    pub wrench: Vec<Wrench>,
    /// Coulomb contacts: first of their three force columns (x, y, z), inward normal, mu.
    pub soc: Vec<(usize, UnitVector3, Real)>,
    /// The contact (index within the finger, or within the palm) of each column.
    pub contact_of: Vec<usize>,
    /// The finger of each column (the finger count for the palm block).
    pub finger_of: Vec<usize>,
    /// What each column is: an explicit column (its index among the block's linear columns) or
    /// an edge of a contact's pyramid (the index of that contact among the pyramid contacts).
    /// An exact block's inner pyramid maps onto its linear columns and its Coulomb contacts.
    pub column_kind: Vec<ColumnKind>,
}

/// What one LP column of a block is ([`CoupledBlock::column_kind`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ColumnKind {
    /// An explicit generator, or the normal of a frictionless contact: linear column `k`.
    Linear(usize),
    /// An edge of the pyramid of pyramid contact `k` (in contact order).
    Edge(usize),
    /// A column of the torque balance alone (linear column `k`), with no object wrench: a
    /// joint's one-sided limit reaction ([`crate::grasp::RestingJoint`]) or a torque-box
    /// column ([`crate::grasp::GraspState::torque_tolerance`]).
    Reaction(usize),
}

impl ColumnKind {
    /// The linear-column index of an explicit column or a reaction.
    pub(crate) fn linear(self) -> Option<usize> {
        match self {
            ColumnKind::Linear(k) | ColumnKind::Reaction(k) => Some(k),
            ColumnKind::Edge(_) => None,
        }
    }
}

/// The limit-reaction columns of one block: column `c` has the torque-map entries
/// `entries[starts[c]..starts[c + 1]]` as `(row, value)` and belongs to joint `joints[c]`
/// (finger, joint).
///
/// `boxes` lists the block's torque boxes: `(row, delta)` lets row `row`'s torque be anywhere in
/// `tau +- delta`, by `B lambda - nu_plus + nu_minus = tau` and `nu_plus + nu_minus + s =
/// delta` (one more row, three more columns, all `>= 0`).
#[derive(Clone, Debug, Default)]
pub(crate) struct Reactions {
    entries: Vec<(usize, Real)>,
    starts: Vec<usize>,
    joints: Vec<(usize, usize)>,
    boxes: Vec<(usize, Real)>,
}

impl Reactions {
    fn clear(&mut self) {
        self.entries.clear();
        self.starts.clear();
        self.starts.push(0);
        self.joints.clear();
        self.boxes.clear();
    }

    fn len(&self) -> usize {
        self.joints.len()
    }

    fn empty() -> Self {
        let mut r = Self::default();
        r.clear();
        r
    }

    /// Closes a column of the entries pushed since the last one (dropped when it has none: a
    /// joint no row drives is held in position and needs no reaction).
    fn close(&mut self, finger: usize, joint: usize) {
        if self.entries.len() > *self.starts.last().unwrap_or(&0) {
            self.starts.push(self.entries.len());
            self.joints.push((finger, joint));
        }
    }
}

impl CoupledBlock {
    pub(crate) fn cols(&self) -> usize {
        self.wrench.len()
    }

    /// This block without its torque boxes (their rows and columns): the block of one command,
    /// whose right-hand side `tau` the caller sets (`command_rows` entries).
    pub(crate) fn without_boxes(&self) -> CoupledBlock {
        let n = self.cols();
        let m = self.command_rows;
        let dropped = 3 * self.boxes.len();
        let keep = |c: usize| c < self.box_first || c >= self.box_first + dropped;
        let kept: Vec<usize> = (0..n).filter(|&c| keep(c)).collect();
        let mut torque_map = Vec::with_capacity(m * kept.len());
        for r in 0..m {
            torque_map.extend(kept.iter().map(|&c| self.torque_map[r * n + c]));
        }
        let pick = |v: &[usize]| kept.iter().map(|&c| v[c]).collect::<Vec<_>>();
        CoupledBlock {
            tau: self.tau[..m].to_vec(),
            command_rows: m,
            boxes: Vec::new(),
            box_first: 0,
            torque_map,
            wrench: kept.iter().map(|&c| self.wrench[c]).collect(),
            soc: self
                .soc
                .iter()
                .map(|&(first, n, mu)| {
                    (
                        if first >= self.box_first {
                            first - dropped
                        } else {
                            first
                        },
                        n,
                        mu,
                    )
                })
                .collect(),
            contact_of: pick(&self.contact_of),
            finger_of: pick(&self.finger_of),
            column_kind: kept.iter().map(|&c| self.column_kind[c]).collect(),
        }
    }
}

/// The most toleranced torque rows one block may have: a box's every command has an
/// equilibrium when each of its `2^k` corners has one, and each corner is one feasibility solve.
pub const MAX_BOX_ROWS: usize = 12;

fn unit_wrench(f: &Vector3, p: &Point3, r_g: &Point3) -> Wrench {
    let m = (p - r_g).cross(f);
    Wrench::new(f.x, f.y, f.z, m.x, m.y, m.z)
}

/// One contact as the builder sees it: point, inward normal, explicit generators, its own
/// coefficient, its torque-map columns (one per row of its block: for an uncoupled finger the
/// Jacobian columns `a_k x (p - o_k)`, zero beyond its link; none for the palm), and its
/// (finger, index within the finger).
type ContactRef<'c> = (
    &'c Point3,
    &'c UnitVector3,
    &'c Option<Vec<UnitVector3>>,
    Option<Real>,
    &'c [Vector3],
    (usize, usize),
);

/// Fills a block's template from its contacts: polyhedral columns first, then three force
/// columns per exact Coulomb contact. `unit_circle` is `(cos, sin)` of the model's edges.
struct BlockBuilder<'a> {
    model: &'a FrictionModel,
    unit_circle: &'a [(Real, Real)],
    r_g: Point3,
    /// Frictionless contacts (`mu = 0`) become their normal column: set for exact models and
    /// their inner pyramids, whose Coulomb contacts must correspond one to one.
    ray_at_zero_mu: bool,
}

impl BlockBuilder<'_> {
    fn build_into<'c>(
        &self,
        b: &mut CoupledBlock,
        rows: usize,
        contacts: impl Iterator<Item = ContactRef<'c>> + Clone,
        reactions: &Reactions,
    ) {
        let (lin, n_soc) = self.column_counts(contacts.clone());
        let n_box = reactions.boxes.len();
        let cols = lin + reactions.len() + 3 * n_box + 3 * n_soc;
        b.tau.clear();
        b.tau.resize(rows + n_box, 0.0);
        b.command_rows = rows;
        b.boxes.clear();
        b.boxes.extend_from_slice(&reactions.boxes);
        b.torque_map.clear();
        b.torque_map.resize((rows + n_box) * cols, 0.0);
        b.wrench.clear();
        b.soc.clear();
        b.contact_of.clear();
        b.finger_of.clear();
        b.column_kind.clear();
        let n_pyr = self.polyhedral_columns(b, cols, contacts.clone());
        self.reaction_columns(b, cols, reactions);
        if self.exact() {
            self.coulomb_columns(b, cols, contacts, n_pyr);
        }
    }

    fn exact(&self) -> bool {
        self.model.kind() == ConeKind::Exact
    }

    /// A contact without explicit generators is a pyramid (or a Coulomb cone); with `mu = 0`
    /// under `ray_at_zero_mu` it is the single normal column (its exact cone is that ray).
    fn is_ray(&self, g: &Option<Vec<UnitVector3>>, mu: Option<Real>) -> bool {
        g.is_none() && self.ray_at_zero_mu && mu.unwrap_or(self.model.mu()) == 0.0
    }

    /// The polyhedral columns and the Coulomb contacts of `contacts`.
    fn column_counts<'c>(&self, contacts: impl Iterator<Item = ContactRef<'c>> + Clone) -> (usize, usize) {
        let exact = self.exact();
        let lin: usize = contacts
            .clone()
            .map(|(_, _, g, mu, _, _)| match g {
                Some(g) => g.len(),
                None if self.is_ray(g, mu) => 1,
                None if exact => 0,
                None => self.unit_circle.len(),
            })
            .sum();
        let n_soc = if exact {
            contacts
                .filter(|c| c.2.is_none() && !self.is_ray(c.2, c.3))
                .count()
        } else {
            0
        };
        (lin, n_soc)
    }

    /// Appends the column of force `f` at contact `c` (`c`'s torque-map columns hold the row
    /// `k` entry of a force `f` as `jac[k] . f`).
    fn push(&self, b: &mut CoupledBlock, cols: usize, c: &ContactRef<'_>, f: &Vector3, kind: ColumnKind) {
        let (p, _, _, _, jac, (fi, ci)) = *c;
        let col = b.wrench.len();
        for (k, jk) in jac.iter().enumerate() {
            b.torque_map[k * cols + col] = jk.dot(f);
        }
        b.wrench.push(unit_wrench(f, p, &self.r_g));
        b.contact_of.push(ci);
        b.finger_of.push(fi);
        b.column_kind.push(kind);
    }

    /// The explicit generators, frictionless rays and pyramid edges, in contact order; returns
    /// the number of pyramid contacts.
    fn polyhedral_columns<'c>(
        &self,
        b: &mut CoupledBlock,
        cols: usize,
        contacts: impl Iterator<Item = ContactRef<'c>>,
    ) -> usize {
        let exact = self.exact();
        let (mut n_lin, mut n_pyr) = (0, 0);
        for c in contacts {
            let (_, n, g, mu, _, _) = c;
            match g {
                Some(g) => g.iter().for_each(|v| {
                    self.push(b, cols, &c, v, ColumnKind::Linear(n_lin));
                    n_lin += 1;
                }),
                None if self.is_ray(g, mu) => {
                    self.push(b, cols, &c, n, ColumnKind::Linear(n_lin));
                    n_lin += 1;
                }
                None if exact => {}
                None => {
                    let mu = self.model.edge_mu_of(mu.unwrap_or(self.model.mu()));
                    let (t1, t2) = tangent_basis(n);
                    for &(co, si) in self.unit_circle {
                        self.push(
                            b,
                            cols,
                            &c,
                            &edge(n, &t1, &t2, mu, co, si),
                            ColumnKind::Edge(n_pyr),
                        );
                    }
                    n_pyr += 1;
                }
            }
        }
        n_pyr
    }

    /// The limit-reaction columns, after the polyhedral ones (so that an exact block and its
    /// inner pyramid give them the same linear indices).
    fn reaction_columns(&self, b: &mut CoupledBlock, cols: usize, r: &Reactions) {
        let first = b.column_kind.iter().filter(|c| c.linear().is_some()).count();
        for (c, &(finger, joint)) in r.joints.iter().enumerate() {
            let col = b.wrench.len();
            for &(row, v) in &r.entries[r.starts[c]..r.starts[c + 1]] {
                b.torque_map[row * cols + col] += v;
            }
            b.wrench.push(Wrench::zeros());
            b.contact_of.push(joint);
            b.finger_of.push(finger);
            b.column_kind.push(ColumnKind::Reaction(first + c));
        }
        // Torque boxes: per box, nu_plus (-1 in its row), nu_minus (+1) and the slack s, each
        // +1 in the box row, whose right-hand side is delta.
        let mut k = first + r.joints.len();
        let rows = b.command_rows;
        b.box_first = b.wrench.len();
        for (i, &(row, delta)) in r.boxes.iter().enumerate() {
            for v in [-1.0, 1.0, 0.0] {
                let col = b.wrench.len();
                if v != 0.0 {
                    b.torque_map[row * cols + col] = v;
                }
                b.torque_map[(rows + i) * cols + col] = 1.0;
                b.wrench.push(Wrench::zeros());
                b.contact_of.push(row);
                b.finger_of.push(usize::MAX);
                b.column_kind.push(ColumnKind::Reaction(k));
                k += 1;
            }
            b.tau[rows + i] = delta;
        }
    }

    /// Three force columns per exact Coulomb contact, after the polyhedral ones (`n_pyr`
    /// pyramid contacts before them).
    fn coulomb_columns<'c>(
        &self,
        b: &mut CoupledBlock,
        cols: usize,
        contacts: impl Iterator<Item = ContactRef<'c>>,
        mut n_pyr: usize,
    ) {
        for c in contacts {
            let (_, n, g, mu, _, _) = c;
            if g.is_none() && !self.is_ray(g, mu) {
                b.soc.push((b.wrench.len(), *n, mu.unwrap_or(self.model.mu())));
                for k in 0..3 {
                    self.push(b, cols, &c, &Vector3::ith(k, 1.0), ColumnKind::Edge(n_pyr));
                }
                n_pyr += 1;
            }
        }
    }
}

/// Reusable storage of [`assemble_into`].
#[derive(Clone, Debug, Default)]
pub(crate) struct AssembleScratch {
    jac: Vec<Vector3>,
    unit_circle: Vec<(Real, Real)>,
    /// For a coupled state: the (block, row) of each actuator.
    pub actuator_rows: Vec<(usize, usize)>,
    reactions: Reactions,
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
    assemble_model_into(
        state,
        &state.friction,
        state.friction.kind() == ConeKind::Exact,
        blocks,
        scratch,
    )
}

/// [`assemble_into`] under another friction `model` (an exact model's inner pyramid: the same
/// contacts, each Coulomb cone replaced by its inscribed pyramid), with frictionless contacts
/// as single normal columns when `ray_at_zero_mu`.
pub(crate) fn assemble_model_into(
    state: &GraspState,
    model: &FrictionModel,
    ray_at_zero_mu: bool,
    blocks: &mut Vec<CoupledBlock>,
    scratch: &mut AssembleScratch,
) -> Result<Wrench> {
    let AssembleScratch {
        jac,
        unit_circle,
        actuator_rows,
        reactions,
    } = scratch;
    actuator_rows.clear();
    unit_circle.clear();
    unit_circle.extend(crate::friction::unit_circle(model.edges()));
    let builder = BlockBuilder {
        model,
        unit_circle,
        r_g: state.center_of_gravity,
        ray_at_zero_mu,
    };
    if !state.actuators.is_empty() {
        return assemble_coupled(state, &builder, blocks, jac, actuator_rows, reactions);
    }
    let n_blocks = state.fingers.len() + usize::from(!state.palm.is_empty());
    blocks.resize_with(n_blocks, CoupledBlock::default);
    let mut row0 = 0;
    for (fi, (f, block)) in state.fingers.iter().zip(blocks.iter_mut()).enumerate() {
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
            .enumerate()
            .map(|(ci, (c, jac))| (&c.point, &c.normal, &c.generators, c.mu, jac, (fi, ci)));
        // tau_j + r_j = (J^T f)_j: the column of r_j's magnitude holds -sign in row j.
        reactions.clear();
        for r in state.at_limit.iter().filter(|r| r.finger == fi && r.joint < n) {
            reactions.entries.push((r.joint, -r.limit.sign()));
            reactions.close(fi, r.joint);
        }
        // A taut tendon: lambda coef_j in each of its joints' rows.
        for t in state.taut_tendons.iter().filter(|t| t.finger == fi) {
            for &(joint, coef) in t.terms.iter().filter(|(j, _)| *j < n) {
                reactions.entries.push((joint, -t.limit.sign() * coef));
            }
            reactions.close(fi, t.terms[0].0);
        }
        if let Some(tol) = state.torque_tolerance.get(row0..row0 + n) {
            reactions.boxes.extend(
                tol.iter()
                    .enumerate()
                    .filter(|(_, d)| **d > 0.0)
                    .map(|(j, &d)| (j, d)),
            );
        }
        row0 += n;
        builder.build_into(block, n, contacts, reactions);
    }
    finish(state, &builder, blocks)
}

/// The coupled blocks of a state with actuators: fingers joined by an actuator that drives
/// joints of both fall in one block, whose rows are its actuators (in the state's order) and
/// whose columns are its fingers' contacts; the row of actuator `a` holds
/// `sum_{j in a} ratio_j (J_j^T f)`. The palm block comes last, as without coupling.
fn assemble_coupled(
    state: &GraspState,
    builder: &BlockBuilder<'_>,
    blocks: &mut Vec<CoupledBlock>,
    jac: &mut Vec<Vector3>,
    actuator_rows: &mut Vec<(usize, usize)>,
    reactions: &mut Reactions,
) -> Result<Wrench> {
    let nf = state.fingers.len();
    actuator_rows.resize(state.actuators.len(), (0, 0));
    // Union-find over fingers.
    let mut root: Vec<usize> = (0..nf).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for a in &state.actuators {
        let first = a.drives[0].finger;
        for d in &a.drives[1..] {
            let (x, y) = (find(&mut root, first), find(&mut root, d.finger));
            root[x.max(y)] = x.min(y);
        }
    }
    let comp: Vec<usize> = (0..nf).map(|i| find(&mut root, i)).collect();
    let mut roots: Vec<usize> = comp.clone();
    roots.sort_unstable();
    roots.dedup();
    let n_blocks = roots.len() + usize::from(!state.palm.is_empty());
    blocks.resize_with(n_blocks, CoupledBlock::default);
    for (bi, (block, &r)) in blocks.iter_mut().zip(&roots).enumerate() {
        let acts: Vec<_> = state
            .actuators
            .iter()
            .enumerate()
            .filter(|(_, a)| comp[a.drives[0].finger] == r)
            .collect();
        for (row, (ai, _)) in acts.iter().enumerate() {
            actuator_rows[*ai] = (bi, row);
        }
        let block_acts = acts.clone();
        let acts: Vec<_> = acts.into_iter().map(|(_, a)| a).collect();
        let rows = acts.len();
        let members: Vec<usize> = (0..nf).filter(|&i| comp[i] == r).collect();
        jac.clear();
        for &fi in &members {
            let f = &state.fingers[fi];
            for c in &f.contacts {
                for a in &acts {
                    let mut col = Vector3::zeros();
                    for d in a.drives.iter().filter(|d| d.finger == fi && d.joint <= c.link) {
                        let j = &f.joints[d.joint];
                        col += j.axis().cross(&(c.point - j.origin())) * d.ratio;
                    }
                    jac.push(col);
                }
            }
        }
        let refs = members.iter().flat_map(|&fi| {
            state.fingers[fi]
                .contacts
                .iter()
                .enumerate()
                .map(move |(ci, c)| (fi, ci, c))
        });
        let contacts = refs
            .zip(jac.chunks_exact(rows.max(1)))
            .map(|((fi, ci, c), j)| (&c.point, &c.normal, &c.generators, c.mu, &j[..rows], (fi, ci)));
        // By virtual work a joint's reaction enters every row that drives it, at its ratio.
        reactions.clear();
        for rj in state.at_limit.iter().filter(|rj| comp.get(rj.finger) == Some(&r)) {
            for (row, a) in acts.iter().enumerate() {
                for d in a
                    .drives
                    .iter()
                    .filter(|d| (d.finger, d.joint) == (rj.finger, rj.joint))
                {
                    reactions.entries.push((row, -rj.limit.sign() * d.ratio));
                }
            }
            reactions.close(rj.finger, rj.joint);
        }
        // A taut tendon's reaction lambda coef_j on each of its joints, likewise.
        for t in state
            .taut_tendons
            .iter()
            .filter(|t| comp.get(t.finger) == Some(&r))
        {
            for &(joint, coef) in &t.terms {
                for (row, a) in acts.iter().enumerate() {
                    for d in a
                        .drives
                        .iter()
                        .filter(|d| (d.finger, d.joint) == (t.finger, joint))
                    {
                        reactions.entries.push((row, -t.limit.sign() * coef * d.ratio));
                    }
                }
            }
            reactions.close(t.finger, t.terms[0].0);
        }
        for (row, (ai, _)) in block_acts.iter().enumerate() {
            if let Some(&d) = state.torque_tolerance.get(*ai).filter(|d| **d > 0.0) {
                reactions.boxes.push((row, d));
            }
        }
        builder.build_into(block, rows, contacts, reactions);
        for (t, a) in block.tau.iter_mut().zip(&acts) {
            *t = a.torque;
        }
    }
    finish(state, builder, blocks)
}

/// Fills the palm block (the last one, no actuator rows) when the state has palm contacts,
/// refuses overflowing LP data and returns `[Mg; 0]`.
fn finish(state: &GraspState, builder: &BlockBuilder<'_>, blocks: &mut [CoupledBlock]) -> Result<Wrench> {
    if let (false, Some(palm)) = (state.palm.is_empty(), blocks.last_mut()) {
        let nf = state.fingers.len();
        let contacts = state
            .palm
            .iter()
            .enumerate()
            .map(|(ci, c)| (&c.point, &c.normal, &c.generators, c.mu, &[][..], (nf, ci)));
        builder.build_into(palm, 0, contacts, &Reactions::empty());
    }
    if let Some(b) = blocks.iter().find(|b| b.boxes.len() > MAX_BOX_ROWS) {
        return Err(Error::TooLarge {
            what: Subject::Named("toleranced torque rows of one coupled block"),
            size: b.boxes.len() as u64,
            limit: MAX_BOX_ROWS as u64,
        });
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
        if t.len() != b.command_rows {
            return Err(Error::DimensionMismatch {
                what: Subject::Torques { finger: i },
                expected: b.command_rows,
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
        b.tau[..b.command_rows].copy_from_slice(t);
    }
    Ok(())
}
