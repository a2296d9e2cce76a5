//! The wrench set Phi (Eq. 11-22, Fig. 4): every object wrench a torque command can produce.
//!
//! For a posture with contacts `p_ij` on links, cone generators `V_ij`, the torque command `tau`,
//! the weight `Mg` and the centre of gravity `r_G`:
//!
//! ```text
//! Phi = { u_o = [ sum f_ij + Mg ; sum (p_ij - r_G) x f_ij ] :  tau = J^T V lambda,  lambda >= 0 }
//! ```
//!
//! (Eq. 21-22; with the exact Coulomb cone, `f_ij` ranges over the cone and `tau = J^T f`.)
//! Phi is a convex polyhedron (possibly unbounded, possibly empty). Its support function in a
//! 6-D direction `d` is the LP `h(d) = max d^T u_o` over it.
//!
//! Assembly is torque-independent: a [`Phi`] holds the template (`J^T V` and the unit wrench of
//! every column) and the command as the LP's right-hand side, so [`Phi::set_torques`] changes
//! the command without re-assembling, and the fast path's duals give `d h / d tau`
//! ([`Phi::support_detail`]).
//!
//! Outcomes are typed ([`SupportOutcome`], [`PhiOutcome`]): bounded values, unbounded with a
//! recession ray of Phi, infeasible (no contact forces inside the cones hold the torque command:
//! the fingers cannot stay in contact), or [`SolverTrouble`], never a number.
//!
//! Two solvers: [`Method::Simplex`], exact per-finger dense simplex (the torque constraints are
//! block-diagonal per finger, Eq. 15, 17, so each extreme is a sum of per-finger extremes), with
//! exact Coulomb cones completed to a primal-dual certificate of each block's SOCP (the inner
//! pyramid's optimum, then Newton on its active set; [`SupportOutcome::Bounded::gap`] is a proven
//! bound there too, from an enclosure of each block's optimum, and on polyhedral blocks from each
//! optimum's final basis), and [`Method::Clarabel`], the whole problem as one LP (or SOCP for the
//! exact cone) solved by clarabel's interior-point method, kept as the reference (and where a
//! certificate cannot be completed), its values proven by the same enclosure from its point and
//! duals.

mod assemble;
pub(crate) mod conic;
mod detail;
mod exact;
mod farkas;
mod fast;
mod outcome;
pub(crate) mod simplex;
mod verify;
mod workspace;

pub use detail::SupportDetail;
pub use outcome::{Accuracy, Axis, Bound, Extremes, Membership, PhiOutcome, SolverTrouble, SupportOutcome};
pub use workspace::LpWorkspace;

use crate::error::Result;
use crate::grasp::{Command, GraspState};
use crate::math::{Real, Wrench};
use assemble::CoupledBlock;

/// Which solver computes Phi's support function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// The per-finger dense simplex where every contact is polyhedral; with exact Coulomb cones
    /// the exact fast path (the inscribed pyramid's optimum completed to a primal-dual
    /// certificate of the SOCP, block by block; clarabel where that fails).
    #[default]
    Auto,
    /// The same as [`Method::Auto`] for support values and extremes. Origin membership,
    /// sections and the contact forces behind a value ([`Phi::support_detail`]) of an
    /// exact-cone Phi go to clarabel.
    Simplex,
    /// clarabel's interior-point method on the whole problem.
    Clarabel,
}

/// The wrench set Phi of one posture under one torque command, ready for queries.
#[derive(Clone, Debug)]
pub struct Phi {
    blocks: Vec<CoupledBlock>,
    fingers: usize,
    /// Coupled: the (block, row) of each actuator; empty for one actuator per joint.
    actuator_rows: Vec<(usize, usize)>,
    offset: Wrench,
    polyhedral: bool,
    scratch: assemble::AssembleScratch,
    /// For exact cones: each block with its Coulomb cones replaced by inscribed pyramids (the
    /// start of the exact fast path); empty when every cone is polyhedral.
    inner: Vec<CoupledBlock>,
    /// With torque boxes: each block without its box rows and columns (the block of one
    /// command, whose corners [`Phi::box_holds`] checks), and its inner pyramid; empty blocks
    /// where a block has no box, and no entries without boxes.
    unboxed: Vec<(CoupledBlock, Option<CoupledBlock>)>,
}

/// Checks a per-actuator command: `n` finite torques.
fn check_actuators(torques: &[Real], n: usize) -> Result<()> {
    if torques.len() != n {
        return Err(crate::Error::DimensionMismatch {
            what: crate::Subject::Named("actuator torques"),
            expected: n,
            got: torques.len(),
        });
    }
    crate::error::check_finite(crate::Subject::Named("actuator torques"), torques)
}

/// What every direction of one multi-direction solve needs to know.
pub(crate) enum Global {
    /// Infeasible at full accuracy.
    Infeasible,
    /// Infeasible only at reduced accuracy (clarabel's `AlmostPrimalInfeasible`).
    AlmostInfeasible,
    Trouble(SolverTrouble),
}

impl Global {
    /// The outcome every direction of the failed solve gets.
    pub(crate) fn outcome(self) -> SupportOutcome {
        match self {
            Global::Infeasible => SupportOutcome::Infeasible,
            Global::AlmostInfeasible => SupportOutcome::AlmostInfeasible,
            Global::Trouble(t) => SupportOutcome::SolverTrouble(t),
        }
    }
}

impl Phi {
    /// Validates a grasp state ([`GraspState::validate`]) and assembles its Phi under the
    /// state's torque command.
    ///
    /// # Errors
    /// Any invalid input: see [`GraspState::validate`].
    pub fn new(state: &GraspState) -> Result<Self> {
        let mut phi = Self {
            blocks: Vec::new(),
            fingers: 0,
            actuator_rows: Vec::new(),
            offset: Wrench::zeros(),
            polyhedral: true,
            scratch: Default::default(),
            inner: Vec::new(),
            unboxed: Vec::new(),
        };
        phi.rebuild(state)?;
        Ok(phi)
    }

    /// Re-assembles this Phi for another grasp state, reusing its storage (for loops over many
    /// postures: no allocation once the buffers have grown). On error `self` is left empty.
    ///
    /// # Errors
    /// As [`Phi::new`].
    pub fn rebuild(&mut self, state: &GraspState) -> Result<()> {
        state.validate().and_then(|()| self.rebuild_validated(state))
    }

    /// [`Phi::rebuild`] for a state whose invariants hold by construction (a posture of a
    /// validated scene): the scene's checks are not repeated per cell. Overflowing LP data is
    /// still refused.
    pub(crate) fn rebuild_validated(&mut self, state: &GraspState) -> Result<()> {
        let built = assemble::assemble_into(state, &mut self.blocks, &mut self.scratch).and_then(|offset| {
            if state.actuators.is_empty() {
                let torques = state.fingers.iter().map(|f| f.torques.as_slice());
                assemble::set_command(&mut self.blocks, state.fingers.len(), torques)?;
            }
            Ok(offset)
        });
        let built = built.and_then(|offset| {
            if self.blocks.iter().all(|b| b.soc.is_empty()) {
                self.inner.clear();
            } else {
                let f = state.friction;
                let model = crate::friction::FrictionModel::try_new(
                    f.mu(),
                    f.edges(),
                    crate::friction::ConeKind::Inscribed,
                )?;
                let mut scratch = std::mem::take(&mut self.scratch);
                let r = assemble::assemble_model_into(state, &model, true, &mut self.inner, &mut scratch);
                self.scratch = scratch;
                r?;
            }
            Ok(offset)
        });
        match built {
            Ok(offset) => {
                self.offset = offset;
                self.fingers = state.fingers.len();
                self.actuator_rows.clone_from(&self.scratch.actuator_rows);
                self.polyhedral = self.blocks.iter().all(|b| b.soc.is_empty());
                self.unboxed.clear();
                if self.blocks.iter().any(|b| !b.boxes.is_empty()) {
                    let inner = self.inner.len() == self.blocks.len();
                    for (k, b) in self.blocks.iter().enumerate() {
                        let plain = if b.boxes.is_empty() {
                            CoupledBlock::default()
                        } else {
                            b.without_boxes()
                        };
                        let ib = (inner && !b.boxes.is_empty()).then(|| self.inner[k].without_boxes());
                        self.unboxed.push((plain, ib));
                    }
                }
                Ok(())
            }
            Err(e) => {
                self.blocks.clear();
                self.fingers = 0;
                self.actuator_rows.clear();
                self.inner.clear();
                self.unboxed.clear();
                self.offset = Wrench::zeros();
                Err(e)
            }
        }
    }

    /// Replaces the torque command (`torques[i]`: one torque per joint of finger `i`) without
    /// re-assembling: the posture, cones and weight stay.
    ///
    /// # Errors
    /// [`crate::Error::DimensionMismatch`] or [`crate::Error::NonFinite`] naming the finger; on
    /// error the command is unchanged.
    pub fn set_torques(&mut self, torques: &[Vec<Real>]) -> Result<()> {
        self.uncoupled()?;
        assemble::set_command(&mut self.blocks, self.fingers, torques.iter().map(Vec::as_slice))
    }

    fn uncoupled(&self) -> Result<()> {
        if self.actuator_rows.is_empty() {
            Ok(())
        } else {
            Err(crate::Error::Coupling {
                reason: "this Phi is coupled: its command is one torque per actuator".into(),
            })
        }
    }

    /// Whether the state had actuators (a coupled hand): the command is then one torque per
    /// actuator ([`Phi::set_actuator_torques`]).
    #[must_use]
    pub fn is_coupled(&self) -> bool {
        !self.actuator_rows.is_empty()
    }

    /// Replaces the command of a coupled Phi: one torque per actuator, in the state's order.
    ///
    /// # Errors
    /// [`crate::Error::Coupling`] for an uncoupled Phi, [`crate::Error::DimensionMismatch`] or
    /// [`crate::Error::NonFinite`]; on error the command is unchanged.
    pub fn set_actuator_torques(&mut self, torques: &[Real]) -> Result<()> {
        if self.actuator_rows.is_empty() {
            return Err(crate::Error::Coupling {
                reason: "this Phi has one actuator per joint: use set_torques".into(),
            });
        }
        check_actuators(torques, self.actuator_rows.len())?;
        for (&(b, r), &t) in self.actuator_rows.iter().zip(torques) {
            self.blocks[b].tau[r] = t;
        }
        Ok(())
    }

    /// The command of a coupled Phi, one torque per actuator (empty when uncoupled).
    #[must_use]
    pub fn actuator_torques(&self) -> Vec<Real> {
        self.actuator_rows
            .iter()
            .map(|&(b, r)| self.blocks[b].tau[r])
            .collect()
    }

    /// The torque command, finger by finger (empty lists for a coupled Phi: see
    /// [`Phi::actuator_torques`]).
    #[must_use]
    pub fn torques(&self) -> Vec<Vec<Real>> {
        if self.is_coupled() {
            return vec![Vec::new(); self.fingers];
        }
        self.blocks[..self.fingers]
            .iter()
            .map(|b| b.tau[..b.command_rows].to_vec())
            .collect()
    }

    /// `[Mg; 0]`: the part of every `u_o` that does not depend on the contact forces.
    #[must_use]
    pub fn offset(&self) -> Wrench {
        self.offset
    }

    /// Whether some torque row has a tolerance ([`GraspState::torque_tolerance`]): Phi is then
    /// the wrench set of every command in the box around the command.
    #[must_use]
    pub fn has_torque_box(&self) -> bool {
        self.blocks.iter().any(|b| b.tau.len() > b.command_rows)
    }

    /// True when every contact has a polyhedral cone (the simplex path applies).
    #[must_use]
    pub fn is_polyhedral(&self) -> bool {
        self.polyhedral
    }

    /// The support function `h(d) = max { d^T u_o : u_o in Phi }`.
    #[must_use]
    pub fn support(&self, d: &Wrench) -> SupportOutcome {
        self.support_with(d, Method::Auto)
    }

    /// [`Phi::support`] with a chosen solver.
    #[must_use]
    pub fn support_with(&self, d: &Wrench, method: Method) -> SupportOutcome {
        let mut out = Vec::with_capacity(1);
        self.support_batch(
            std::slice::from_ref(d),
            method,
            &mut LpWorkspace::default(),
            &mut out,
        );
        out.pop()
            .unwrap_or(SupportOutcome::SolverTrouble(SolverTrouble::NotRun))
    }

    /// The support function in many directions at once, into `out` (one outcome per direction,
    /// in order), with storage the caller owns: one feasibility solve per finger on the simplex
    /// path, and no allocation once `ws` and `out` have grown. When Phi is empty every outcome
    /// is [`SupportOutcome::Infeasible`]; when a solver fails, every outcome is its trouble.
    pub fn support_batch(
        &self,
        dirs: &[Wrench],
        method: Method,
        ws: &mut LpWorkspace,
        out: &mut Vec<SupportOutcome>,
    ) {
        if let Err(g) = self.solve_dirs_into(dirs, method, ws, out) {
            fill_failure(g, dirs.len(), out);
        }
    }

    /// [`Phi::support_batch`] under another torque command without changing this Phi: Phi is
    /// torque-independent until the LP's right-hand side, so one assembled posture serves every
    /// command (torque synthesis). A per-joint command fits a Phi with one actuator per joint;
    /// a per-actuator command fits either (for one actuator per joint, the joints finger by
    /// finger). Polyhedral cones use the simplex path; otherwise a copy with the command goes
    /// to clarabel.
    ///
    /// # Errors
    /// A command of the wrong shape or with a non-finite torque; a per-joint command of a
    /// coupled Phi.
    pub fn support_batch_under(
        &self,
        command: &Command,
        dirs: &[Wrench],
        method: Method,
        ws: &mut LpWorkspace,
        out: &mut Vec<SupportOutcome>,
    ) -> Result<()> {
        // A per-joint command is the blocks' right-hand sides as they are (no copy: the
        // synthesis hot loop); any other is built per block.
        let built;
        let taus: &[Vec<Real>] = match command {
            // Torque-box rows follow the command rows: only without them is the command the
            // blocks' whole right-hand side.
            Command::Joints(t) if !self.has_torque_box() => {
                self.uncoupled()?;
                assemble::check_command(&self.blocks, self.fingers, t.iter().map(Vec::as_slice))?;
                t
            }
            Command::Joints(_) | Command::Actuators(_) => {
                built = self.block_command(command)?;
                &built
            }
        };
        if self.uses_simplex(method) {
            let solved = self
                .box_holds(Some(taus), method, ws)
                .and_then(|()| fast::solve_dirs_for(&self.blocks, &self.offset, dirs, Some(taus), ws, out));
            if let Err(g) = solved {
                fill_failure(g, dirs.len(), out);
            }
        } else {
            let mut phi = self.clone();
            for (b, t) in phi.blocks.iter_mut().zip(taus) {
                b.tau.clone_from(t);
            }
            phi.support_batch(dirs, method, ws, out);
        }
        Ok(())
    }

    /// Replaces the torque command without re-assembling ([`Phi::support_batch_under`] says
    /// which forms fit).
    ///
    /// # Errors
    /// As [`Phi::support_batch_under`]; on error the command is unchanged.
    pub fn set_command(&mut self, command: &Command) -> Result<()> {
        let taus = self.block_command(command)?;
        for (b, t) in self.blocks.iter_mut().zip(taus) {
            b.tau = t;
        }
        Ok(())
    }

    /// The right-hand side of every block under `command`, checked.
    fn block_command(&self, command: &Command) -> Result<Vec<Vec<Real>>> {
        let mut taus: Vec<Vec<Real>> = self.blocks.iter().map(|b| b.tau.clone()).collect();
        match command {
            Command::Joints(t) => {
                self.uncoupled()?;
                assemble::check_command(&self.blocks, self.fingers, t.iter().map(Vec::as_slice))?;
                for (slot, t) in taus.iter_mut().zip(t) {
                    slot[..t.len()].copy_from_slice(t);
                }
            }
            Command::Actuators(t) if self.is_coupled() => {
                check_actuators(t, self.actuator_rows.len())?;
                for (&(b, r), &v) in self.actuator_rows.iter().zip(t) {
                    taus[b][r] = v;
                }
            }
            Command::Actuators(t) => {
                let rows = self.blocks[..self.fingers].iter().map(|b| b.command_rows);
                check_actuators(t, rows.sum())?;
                let mut at = 0;
                for (slot, b) in taus[..self.fingers].iter_mut().zip(&self.blocks) {
                    let k = b.command_rows;
                    slot[..k].copy_from_slice(&t[at..at + k]);
                    at += k;
                }
            }
        }
        Ok(taus)
    }

    /// The twelve axis extremes: min and max of `f_x, f_y, f_z, m_x, m_y, m_z` over Phi.
    #[must_use]
    pub fn extremes(&self) -> PhiOutcome {
        self.extremes_with(Method::Auto)
    }

    /// [`Phi::extremes`] with a chosen solver.
    #[must_use]
    pub fn extremes_with(&self, method: Method) -> PhiOutcome {
        let mut out = Vec::with_capacity(12);
        match self.solve_dirs_into(&axis_directions(), method, &mut LpWorkspace::default(), &mut out) {
            Ok(()) => PhiOutcome::from_supports(&out),
            Err(Global::Infeasible) => PhiOutcome::Infeasible,
            Err(Global::AlmostInfeasible) => PhiOutcome::AlmostInfeasible,
            Err(Global::Trouble(t)) => PhiOutcome::SolverTrouble(t),
        }
    }

    /// Whether Phi contains the origin: the torque command can hold the object at rest in this
    /// posture (Fig. 4(a)). On the simplex path (polyhedral cones) one dense LP over all fingers
    /// with the six rows `u_o = 0`, [`Membership::Outside`] (and an empty Phi) only with a
    /// Farkas certificate checked in floating point, else [`Membership::Undetermined`];
    /// clarabel otherwise.
    #[must_use]
    pub fn contains_origin(&self) -> Membership {
        self.contains_origin_with(Method::Auto)
    }

    /// [`Phi::contains_origin`] with a chosen solver.
    #[must_use]
    pub fn contains_origin_with(&self, method: Method) -> Membership {
        if self.uses_simplex(method) {
            return fast::contains_origin(&self.blocks, &self.offset);
        }
        // Exact cones: an empty Phi only with a certificate, block by block (the inscribed
        // pyramid holds the command, or the circumscribed one is empty with a checked Farkas
        // certificate); then clarabel places the origin.
        if method != Method::Clarabel && self.inner.len() == self.blocks.len() {
            let mut ws = LpWorkspace::default();
            for (b, ib) in self.blocks.iter().zip(&self.inner) {
                if b.soc.is_empty() {
                    match fast::feasible_basis(b, &mut ws) {
                        Ok(()) => {}
                        Err(Global::Infeasible) => return Membership::Infeasible,
                        Err(Global::AlmostInfeasible) => return Membership::Undetermined,
                        Err(Global::Trouble(t)) => return Membership::SolverTrouble(t),
                    }
                    continue;
                }
                match exact::block_holds(b, ib, &mut ws) {
                    Ok(true) => {}
                    Ok(false) => return Membership::Infeasible,
                    Err(Global::AlmostInfeasible | Global::Infeasible) => return Membership::Undetermined,
                    Err(Global::Trouble(t)) => return Membership::SolverTrouble(t),
                }
            }
            // Every block holds its command: clarabel's "empty" is no verdict.
            return match conic::contains_origin(&self.blocks, &self.offset) {
                Membership::Infeasible => Membership::Undetermined,
                m => m,
            };
        }
        conic::contains_origin(&self.blocks, &self.offset)
    }

    /// The support function of a section of Phi (the wrenches of Phi whose `section`
    /// coordinates are zero) in many directions, into `out`, like [`Phi::support_batch`]. The
    /// section couples the fingers, so the simplex path solves one dense LP over all of them
    /// (the torque rows plus three rows `sum w lambda = -[Mg; 0]` on the pinned coordinates).
    /// When the section is empty every outcome is [`SupportOutcome::Infeasible`] (on the simplex
    /// path only with a Farkas certificate checked in floating point; a phase 1 that finds it
    /// empty without one gives [`SupportOutcome::AlmostInfeasible`]).
    pub fn section_batch(
        &self,
        section: Section,
        dirs: &[Wrench],
        method: Method,
        ws: &mut LpWorkspace,
        out: &mut Vec<SupportOutcome>,
    ) {
        let pinned = section.pinned();
        let solved = if self.uses_simplex(method) {
            fast::section_dirs(&self.blocks, &self.offset, pinned, dirs, ws, out)
        } else {
            conic::section_dirs(&self.blocks, &self.offset, pinned, dirs).map(|o| *out = o)
        };
        if let Err(g) = solved {
            fill_failure(g, dirs.len(), out);
        }
    }

    fn uses_simplex(&self, method: Method) -> bool {
        match method {
            Method::Auto | Method::Simplex => self.polyhedral,
            Method::Clarabel => false,
        }
    }

    /// The support function in several directions into reused storage (the diagram's hot loop).
    pub(crate) fn solve_dirs_into(
        &self,
        dirs: &[Wrench],
        method: Method,
        ws: &mut LpWorkspace,
        out: &mut Vec<SupportOutcome>,
    ) -> std::result::Result<(), Global> {
        self.box_holds(None, method, ws)?;
        if self.uses_simplex(method) {
            fast::solve_dirs(&self.blocks, &self.offset, dirs, ws, out)
        } else if method != Method::Clarabel && self.inner.len() == self.blocks.len() {
            exact::solve_dirs(&self.blocks, &self.inner, &self.offset, dirs, ws, out)
        } else {
            *out = conic::solve_dirs(&self.blocks, &self.offset, dirs)?;
            Ok(())
        }
    }

    /// With torque boxes: whether every command in every block's box has an equilibrium, by
    /// checking the box's corners (the commands a block can hold form a convex cone, so the
    /// corners suffice). A corner without one makes the whole Phi [`Global::Infeasible`] (a
    /// verdict over the box must hold at every command in it); a corner the solvers cannot
    /// decide is its failure. `taus` replaces the blocks' command rows (as
    /// [`Phi::support_batch_under`] gives them).
    fn box_holds(
        &self,
        taus: Option<&[Vec<Real>]>,
        method: Method,
        ws: &mut LpWorkspace,
    ) -> std::result::Result<(), Global> {
        for (bi, b) in self
            .blocks
            .iter()
            .enumerate()
            .filter(|(_, b)| !b.boxes.is_empty())
        {
            let m = b.command_rows;
            let tau = taus.and_then(|t| t.get(bi)).map_or(&b.tau[..m], |t| &t[..m]);
            // The block of one command (no box rows or columns), so that "no equilibrium" at
            // a corner rests on the same certified phase 1 as without a box.
            let Some((plain, inner)) = self.unboxed.get(bi) else {
                return Err(Global::Trouble(SolverTrouble::Inconsistent));
            };
            let mut rhs = tau.to_vec();
            for corner in 0u32..1 << b.boxes.len() {
                rhs.copy_from_slice(tau);
                for (k, &(row, delta)) in b.boxes.iter().enumerate() {
                    rhs[row] += if corner >> k & 1 == 1 { delta } else { -delta };
                }
                if self.uses_simplex(method) {
                    fast::feasible_basis_for(plain, &rhs, ws)?;
                    continue;
                }
                if method != Method::Clarabel {
                    if let Some(ib) = inner {
                        // The inscribed pyramids hold the corner: so do the true cones.
                        if fast::phase1_raw(ib, &rhs, ws)? {
                            continue;
                        }
                    }
                }
                let mut one = plain.clone();
                one.tau.copy_from_slice(&rhs);
                conic::solve_dirs(std::slice::from_ref(&one), &Wrench::zeros(), &[Wrench::zeros()])?;
            }
        }
        Ok(())
    }
}

/// Every outcome of a batch set to the failure `g`.
fn fill_failure(g: Global, n: usize, out: &mut Vec<SupportOutcome>) {
    out.clear();
    out.resize(n, g.outcome());
}

/// A section of Phi through the origin of one half of wrench space.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Section {
    /// The wrenches of Phi with zero moment: a set of forces.
    ZeroMoment,
    /// The wrenches of Phi with zero force: a set of moments.
    ZeroForce,
}

impl Section {
    /// The coordinates of `u_o` the section holds at zero.
    #[must_use]
    pub fn pinned(self) -> [bool; 6] {
        match self {
            Section::ZeroMoment => [false, false, false, true, true, true],
            Section::ZeroForce => [true, true, true, false, false, false],
        }
    }
}

/// The twelve directions `-e_0, +e_0, -e_1, ...` of the axis extremes.
fn axis_directions() -> [Wrench; 12] {
    std::array::from_fn(|k| Wrench::ith(k / 2, if k % 2 == 0 { -1.0 } else { 1.0 }))
}

/// The tolerance under which two extremes of one coordinate count as equal when a solver
/// returns `min > max` (an interior-point method's rounding): `EXTREME_REL` times the larger
/// magnitude behind them; a larger crossing is [`SolverTrouble::Inconsistent`].
pub const EXTREME_REL: Real = 1e-9;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::FrictionModel;
    use crate::grasp::{Contact, FingerState};
    use crate::kinematics::Joint;
    use crate::math::{Point3, Vector3};

    /// One link on a z joint at the origin, touching at `(0.25, 0, 0)` with normal `y`: the
    /// torque 0.5 N m needs `f_y = 2` N.
    pub(super) fn lever_with(friction: FrictionModel) -> GraspState {
        GraspState {
            actuators: vec![],
            fingers: vec![FingerState {
                joints: vec![Joint::new(Point3::origin(), Vector3::z_axis())],
                torques: vec![0.5],
                contacts: vec![Contact::new(0, Point3::new(0.25, 0.0, 0.0), Vector3::y_axis())],
            }],
            palm: vec![],
            friction,
            weight: Vector3::new(0.0, 0.0, -1.0),
            center_of_gravity: Point3::origin(),
            at_limit: Vec::new(),
            taut_tendons: vec![],
            torque_tolerance: Vec::new(),
        }
    }

    fn lever() -> GraspState {
        lever_with(FrictionModel::inscribed(0.2, 8).unwrap())
    }

    #[test]
    fn the_simplex_cap_reaches_the_fast_path_as_trouble() {
        let phi = Phi::new(&lever()).unwrap();
        assert!(matches!(
            phi.extremes_with(Method::Simplex),
            PhiOutcome::Bounded(_)
        ));
        simplex::TEST_CAP.with(|c| c.set(Some(0)));
        let capped = phi.extremes_with(Method::Simplex);
        let support = phi.support_with(&Wrench::ith(1, 1.0), Method::Simplex);
        let member = phi.contains_origin_with(Method::Simplex);
        simplex::TEST_CAP.with(|c| c.set(None));
        assert_eq!(capped, PhiOutcome::SolverTrouble(SolverTrouble::MaxIterations));
        assert_eq!(
            support,
            SupportOutcome::SolverTrouble(SolverTrouble::MaxIterations)
        );
        assert_eq!(member, Membership::SolverTrouble(SolverTrouble::MaxIterations));
    }

    #[test]
    fn set_torques_equals_a_fresh_assembly() {
        let mut phi = Phi::new(&lever()).unwrap();
        phi.set_torques(&[vec![0.8]]).unwrap();
        let mut s = lever();
        s.fingers[0].torques = vec![0.8];
        assert_eq!(phi.extremes(), Phi::new(&s).unwrap().extremes());
        assert_eq!(phi.torques(), vec![vec![0.8]]);
        assert!(phi.set_torques(&[vec![0.8, 0.1]]).is_err());
        assert!(phi.set_torques(&[vec![Real::NAN]]).is_err());
        assert_eq!(
            phi.torques(),
            vec![vec![0.8]],
            "a refused command changes nothing"
        );
    }
}
