//! What lies behind one support value: the contact forces that attain it and, on the fast
//! path, the duals of the torque rows (`d h / d tau`).

use super::fast::{self, LpWorkspace};
use super::outcome::{SolverTrouble, SupportOutcome};
use super::simplex::Solved;
use super::{Method, Phi};
use crate::math::{Real, Vector3, Wrench};

/// The support value in one direction with the contact forces behind it.
#[derive(Clone, Debug, PartialEq)]
pub struct SupportDetail {
    /// The support value, as [`Phi::support_with`] gives it.
    pub outcome: SupportOutcome,
    /// For a bounded outcome: the force each contact applies to the object at the optimum,
    /// per finger, in the order of the grasp state's contacts (empty otherwise).
    pub contact_forces: Vec<Vec<Vector3>>,
    /// For a bounded outcome: the force of each palm contact at the optimum.
    pub palm_forces: Vec<Vector3>,
    /// For a bounded outcome on the simplex path: `d h / d tau`, per finger one value per joint
    /// (the LP duals of the torque rows; a subgradient where the optimal basis is degenerate);
    /// for a coupled Phi one list, one value per actuator. On the clarabel path (exact cones)
    /// the SOCP's duals.
    pub torque_gradient: Option<Vec<Vec<Real>>>,
    /// Whether some block's optimal basis is degenerate (a basic value at zero, or a torque row
    /// its phase 1 dropped: one no column reaches, or a dependent one): its duals, and
    /// so `torque_gradient`, may not be unique (one element of the generalized gradient).
    pub degenerate: bool,
    /// For a bounded outcome on the exact-cone (SOCP) path: per exact Coulomb contact, as
    /// `(finger, contact, mu, z)` (the finger count for a palm contact), its coefficient and
    /// the optimal duals `z` of its cone rows `(mu n . f, t1 . f, t2 . f)` (the tangent basis of
    /// [`crate::friction`]): `d h` is `z . d(rows)` as the rows move with `mu`, `n` and the
    /// basis at the optimal force. Empty on the simplex path.
    pub cone_duals: Vec<(usize, usize, Real, [Real; 3])>,
}

impl Phi {
    /// The support value in direction `d` with the contact forces that attain it and, on the
    /// simplex path, its gradient with respect to the torque command.
    #[must_use]
    pub fn support_detail(&self, d: &Wrench, method: Method) -> SupportDetail {
        self.support_details(std::slice::from_ref(d), method)
            .pop()
            .unwrap_or_else(|| empty(SupportOutcome::SolverTrouble(SolverTrouble::NotRun)))
    }

    /// [`Phi::support_detail`] in many directions at once: on the simplex path one phase 1 per
    /// block serves every direction (as [`Phi::support_batch`] does), one detail per direction
    /// in order.
    #[must_use]
    pub fn support_details(&self, dirs: &[Wrench], method: Method) -> Vec<SupportDetail> {
        if !self.uses_simplex(method) {
            // Exact cones: each block's optimum from its certificate (Newton on the KKT
            // system, every value proven), else clarabel's SOCP for that direction.
            let certificate = method != Method::Clarabel && self.inner.len() == self.blocks.len();
            let mut ws = LpWorkspace::default();
            return dirs
                .iter()
                .map(|d| {
                    certificate
                        .then(|| self.certificate_detail(d, &mut ws))
                        .flatten()
                        .unwrap_or_else(|| self.clarabel_detail(d))
                })
                .collect();
        }
        let mut outcomes = Vec::with_capacity(dirs.len());
        self.support_batch(dirs, method, &mut LpWorkspace::default(), &mut outcomes);
        self.simplex_details(dirs, outcomes)
    }

    /// The detail of direction `d` from clarabel's SOCP (exact cones): its optimal forces,
    /// torque duals and cone-row duals.
    fn clarabel_detail(&self, d: &Wrench) -> SupportDetail {
        match super::conic::solve_detail(&self.blocks, &self.offset, d) {
            Ok(det) => {
                let columns: Vec<&[Real]> = split(&self.blocks, &det.x);
                let (contact_forces, palm_forces) = self.forces(&columns);
                // The command rows' derivatives (torque-box rows, after them, are not the
                // command), per finger or per actuator as on the simplex path.
                let g: Vec<Vec<Real>> = det
                    .torque_gradient
                    .into_iter()
                    .zip(&self.blocks)
                    .map(|(g, b)| g.into_iter().take(b.command_rows).collect())
                    .collect();
                let mut cone_duals = Vec::new();
                for (b, duals) in self.blocks.iter().zip(&det.cone_duals) {
                    for ((first, _, mu), &z) in b.soc.iter().zip(duals) {
                        let (fi, ci) = (b.finger_of[*first].min(self.fingers), b.contact_of[*first]);
                        cone_duals.push((fi, ci, *mu, z));
                    }
                }
                SupportDetail {
                    outcome: det.outcome,
                    contact_forces,
                    palm_forces,
                    torque_gradient: Some(self.command_form(g)),
                    degenerate: det.degenerate,
                    cone_duals,
                }
            }
            Err(g) => empty(g.outcome()),
        }
    }

    /// The detail of direction `d` on the exact cone's certificate path: the value as
    /// [`Phi::support_with`] gives it, each Coulomb block's certified optimum and each
    /// polyhedral block's simplex optimum; `None` when a block's certificate does not complete
    /// (then clarabel). The cone-row duals are clarabel's convention: `z = (sigma . n / mu,
    /// sigma . t1, sigma . t2)` for the cone dual `sigma = q - A^T y` of rows `(mu n . f, t1 . f,
    /// t2 . f)`.
    fn certificate_detail(&self, d: &Wrench, ws: &mut LpWorkspace) -> Option<SupportDetail> {
        let outcome = self.support_with(d, Method::Auto);
        if !matches!(
            outcome,
            SupportOutcome::Bounded {
                accuracy: super::Accuracy::Full,
                ..
            }
        ) {
            return Some(empty(outcome));
        }
        let mut values: Vec<Vec<Real>> = Vec::with_capacity(self.blocks.len());
        let mut gradient: Vec<Vec<Real>> = Vec::with_capacity(self.blocks.len());
        let mut cone_duals = Vec::new();
        let mut degenerate = false;
        for (b, ib) in self.blocks.iter().zip(&self.inner) {
            let (x, y) = if b.soc.is_empty() {
                fast::feasible_basis(b, ws).ok()?;
                let (x, y, deg) = simplex_optimum(b, d, ws)?;
                degenerate |= deg;
                (x, y)
            } else {
                let opt = super::exact::block_optimum(b, ib, d, ws).ok()??;
                degenerate |= opt.degenerate;
                for ((first, normal, mu), sg) in b.soc.iter().zip(&opt.sigma) {
                    let (t1, t2) = crate::friction::tangent_basis(normal);
                    let z0 = if *mu > 0.0 { sg.dot(normal) / mu } else { 0.0 };
                    let (fi, ci) = (b.finger_of[*first].min(self.fingers), b.contact_of[*first]);
                    cone_duals.push((fi, ci, *mu, [z0, sg.dot(&t1), sg.dot(&t2)]));
                }
                (opt.x, opt.y)
            };
            values.push(x);
            // The block minimizes c^T x = -(d^T W x): d h / d tau = -y (command rows only).
            gradient.push(y.into_iter().take(b.command_rows).map(|v| -v).collect());
        }
        let columns: Vec<&[Real]> = values.iter().map(Vec::as_slice).collect();
        let (contact_forces, palm_forces) = self.forces(&columns);
        Some(SupportDetail {
            outcome,
            contact_forces,
            palm_forces,
            torque_gradient: Some(self.command_form(gradient)),
            degenerate,
            cone_duals,
        })
    }

    /// [`Phi::support_details`] on the simplex path from the outcomes its
    /// [`Phi::support_batch`] gave for `dirs` (a caller that has them: Theorem 1's values and
    /// their optima from one batch).
    pub(crate) fn simplex_details(
        &self,
        dirs: &[Wrench],
        outcomes: Vec<SupportOutcome>,
    ) -> Vec<SupportDetail> {
        // A fresh workspace for the re-solve, as each value's own solve starts from one.
        let mut ws = LpWorkspace::default();
        // Re-solve block by block, keeping each direction's optimum columns and duals.
        let k = dirs.len();
        let mut values: Vec<Vec<Vec<Real>>> = vec![Vec::with_capacity(self.blocks.len()); k];
        let mut gradient: Vec<Vec<Vec<Real>>> = vec![Vec::with_capacity(self.fingers); k];
        let mut degenerate = vec![false; k];
        let mut failed = vec![false; k];
        let wanted: Vec<bool> = outcomes
            .iter()
            .map(|o| matches!(o, SupportOutcome::Bounded { .. }))
            .collect();
        for b in &self.blocks {
            if fast::feasible_basis(b, &mut ws).is_err() {
                failed.iter_mut().for_each(|f| *f = true);
                break;
            }
            for (i, d) in dirs.iter().enumerate() {
                if !wanted[i] || failed[i] {
                    continue;
                }
                let Some((x, y, deg)) = simplex_optimum(b, d, &mut ws) else {
                    failed[i] = true;
                    continue;
                };
                degenerate[i] |= deg;
                values[i].push(x);
                // The block minimizes c^T x = -(d^T W x): d h / d tau = -y.
                // The command rows' duals (torque-box rows, after them, are not the command).
                gradient[i].push(y.into_iter().take(b.command_rows).map(|v| -v).collect::<Vec<_>>());
            }
        }
        outcomes
            .into_iter()
            .enumerate()
            .map(|(i, outcome)| {
                if !wanted[i] {
                    return empty(outcome);
                }
                if failed[i] {
                    return empty(SupportOutcome::SolverTrouble(SolverTrouble::Inconsistent));
                }
                let g = self.command_form(std::mem::take(&mut gradient[i]));
                let columns: Vec<&[Real]> = values[i].iter().map(Vec::as_slice).collect();
                let (contact_forces, palm_forces) = self.forces(&columns);
                SupportDetail {
                    outcome,
                    contact_forces,
                    palm_forces,
                    torque_gradient: Some(g),
                    degenerate: degenerate[i],
                    cone_duals: Vec::new(),
                }
            })
            .collect()
    }

    /// Per-block command-row derivatives in the command's form: per finger, or one list per
    /// actuator for a coupled Phi.
    fn command_form(&self, mut g: Vec<Vec<Real>>) -> Vec<Vec<Real>> {
        if self.is_coupled() {
            let per_actuator = self
                .actuator_rows
                .iter()
                .map(|&(b, r)| g.get(b).and_then(|row| row.get(r)).copied().unwrap_or(0.0))
                .collect();
            vec![per_actuator]
        } else {
            g.truncate(self.fingers);
            g
        }
    }

    /// Per-contact forces from per-block column values.
    fn forces(&self, columns: &[&[Real]]) -> (Vec<Vec<Vector3>>, Vec<Vector3>) {
        let mut per_finger: Vec<Vec<Vector3>> = vec![Vec::new(); self.fingers + 1];
        for (b, x) in self.blocks.iter().zip(columns) {
            let columns = b.wrench.iter().zip(&b.contact_of).zip(&b.finger_of).zip(x.iter());
            for ((((w, &ci), &fi), &xj), kind) in columns.zip(&b.column_kind) {
                if matches!(kind, super::assemble::ColumnKind::Reaction(_)) {
                    continue;
                }
                let f = &mut per_finger[fi.min(self.fingers)];
                if f.len() <= ci {
                    f.resize(ci + 1, Vector3::zeros());
                }
                f[ci] += w.fixed_rows::<3>(0) * xj;
            }
        }
        let palm = per_finger.pop().unwrap_or_default();
        (per_finger, palm)
    }
}

/// Polyhedral block `b`'s optimum in direction `d` from the phase-1 basis in `ws`: its column
/// values, the torque rows' duals `y` (`c - A^T y >= 0`), and whether the basis is degenerate
/// (a basic value at zero, or a row the phase 1 dropped: one no column reaches, or a dependent
/// one), where the duals need not be unique. `None` when the phase 2 finds no optimum.
fn simplex_optimum(
    b: &super::assemble::CoupledBlock,
    d: &Wrench,
    ws: &mut LpWorkspace,
) -> Option<(Vec<Real>, Vec<Real>, bool)> {
    fast::objective(b, d, &mut ws.c);
    if !matches!(ws.fb.solve(&ws.c, &mut ws.scratch), Solved::Optimal(_)) {
        return None;
    }
    let mut x = vec![0.0; b.cols()];
    let mut top: Real = 0.0;
    for (j, v) in ws.scratch.basic(b.cols()) {
        x[j] = v;
        top = top.max(v.abs());
    }
    let degenerate = ws
        .scratch
        .basic(b.cols())
        .any(|(_, v)| v.abs() <= 1e-12 * (1.0 + top))
        || ws.scratch.basic(b.cols()).count() < b.tau.len();
    let y = ws.fb.duals(&b.torque_map, b.tau.len(), &ws.c, &ws.scratch);
    Some((x, y, degenerate))
}

/// The concatenated column values `x` split per block.
fn split<'a>(blocks: &[super::assemble::CoupledBlock], x: &'a [Real]) -> Vec<&'a [Real]> {
    let mut out = Vec::with_capacity(blocks.len());
    let mut off = 0;
    for b in blocks {
        let end = (off + b.cols()).min(x.len());
        out.push(&x[off.min(end)..end]);
        off += b.cols();
    }
    out
}

/// A detail with only its outcome (no optimum to show).
fn empty(outcome: SupportOutcome) -> SupportDetail {
    SupportDetail {
        outcome,
        contact_forces: vec![],
        palm_forces: vec![],
        torque_gradient: None,
        degenerate: false,
        cone_duals: Vec::new(),
    }
}
