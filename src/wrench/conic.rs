//! The reference path: the whole Phi problem as one LP (or SOCP, for exact Coulomb cones)
//! solved by clarabel. This and `farkas.rs` (the small separation LPs of emptiness proofs) are
//! the only modules that talk to clarabel.
//!
//! Variables `x`: every block's columns, concatenated. Constraints (`A x + s = b`, `s in K`):
//! the torque equalities (zero cone), `lambda >= 0` (non-negative cone), and for each exact
//! contact `(mu n^T f, t1^T f, t2^T f)` in the second-order cone.

use super::assemble::CoupledBlock;
use super::outcome::{Accuracy, Membership, SolverTrouble, SupportOutcome};
use super::Global;
use crate::friction::tangent_basis;
use crate::math::{Real, Wrench};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// Solver tolerances of the reference path (absolute and relative gap, feasibility).
pub(crate) const CLARABEL_TOL: Real = 1e-10;

/// The tolerances of a solve whose duals are read as derivatives ([`solve_detail`]): at
/// [`CLARABEL_TOL`] an interior point's duals can be off by 1e-5 relative; here 1e-9 or better.
/// A solve that cannot reach them is reduced accuracy, and gives no derivative.
const DETAIL_TOL: Real = 1e-13;

struct Problem {
    n: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<Real>,
    b: Vec<Real>,
    cones: Vec<SupportedConeT<Real>>,
    wrench: Vec<Wrench>,
    /// The unit of the variables: the solver sees `x / x_scale` (the largest right-hand side
    /// of the equilibrated rows is 1).
    x_scale: Real,
    /// The constraint matrix, built once from the triplets (every direction reuses it).
    a: CscMatrix<Real>,
    /// Each equality row's equilibration divisor (its largest entry before scaling; 1 where
    /// the row is empty).
    row_scale: Vec<Real>,
    /// Whether some equality row has no entry.
    empty_rows: bool,
}

/// A clarabel solve, unscaled where it says so.
struct Solution {
    status: SolverStatus,
    /// The variables (unscaled).
    x: Vec<Real>,
    /// The objective `q^T x` (unscaled) and the primal-dual gap.
    obj: Real,
    gap: Real,
    /// The scaled problem's duals and slacks, and the objective's divisor.
    z: Vec<Real>,
    s: Vec<Real>,
    qs: Real,
}

impl Problem {
    fn push(&mut self, r: usize, c: usize, v: Real) {
        if v != 0.0 {
            self.rows.push(r);
            self.cols.push(c);
            self.vals.push(v);
        }
    }

    /// Equalities first (torques, then `sum_j W_kj x_j = -offset_k` for every coordinate `k`
    /// that `pin` holds at zero), equilibrated, then cones.
    fn build(blocks: &[CoupledBlock], pin: Option<(&Wrench, [bool; 6])>) -> Self {
        let n: usize = blocks.iter().map(CoupledBlock::cols).sum();
        let mut p = Problem {
            n,
            rows: Vec::new(),
            cols: Vec::new(),
            vals: Vec::new(),
            b: Vec::new(),
            cones: Vec::new(),
            wrench: blocks.iter().flat_map(|b| b.wrench.iter().copied()).collect(),
            x_scale: 1.0,
            a: CscMatrix::zeros((0, 0)),
            row_scale: Vec::new(),
            empty_rows: false,
        };
        p.equalities(blocks, pin);
        p.equilibrate();
        if !p.b.is_empty() {
            p.cones.push(SupportedConeT::ZeroConeT(p.b.len()));
        }
        p.cone_rows(blocks);
        let (rows, cols, vals) = (
            std::mem::take(&mut p.rows),
            std::mem::take(&mut p.cols),
            std::mem::take(&mut p.vals),
        );
        p.a = CscMatrix::new_from_triplets(p.b.len(), n, rows, cols, vals);
        p
    }

    /// The equality rows: each block's torques, then the pinned wrench coordinates.
    fn equalities(&mut self, blocks: &[CoupledBlock], pin: Option<(&Wrench, [bool; 6])>) {
        let mut off = 0;
        for bl in blocks {
            let m = bl.cols();
            for (i, t) in bl.tau.iter().enumerate() {
                let r = self.b.len();
                for j in 0..m {
                    self.push(r, off + j, bl.torque_map[i * m + j]);
                }
                self.b.push(*t);
            }
            off += m;
        }
        if let Some((offset, pinned)) = pin {
            for k in (0..6).filter(|&k| pinned[k]) {
                let r = self.b.len();
                for j in 0..self.n {
                    let v = self.wrench[j][k];
                    self.push(r, j, v);
                }
                self.b.push(-offset[k]);
            }
        }
    }

    /// Equilibration: each equality row scaled to a largest entry of 1, then the variables to a
    /// largest right-hand side of 1, so that clarabel's tolerances are unit-free (the same
    /// problem in metres and in micrometres). The cone rows (after these) are homogeneous.
    fn equilibrate(&mut self) {
        let eq = self.b.len();
        let mut row_max = vec![0.0 as Real; eq];
        for (&r, &v) in self.rows.iter().zip(&self.vals) {
            row_max[r] = row_max[r].max(v.abs());
        }
        for (&r, v) in self.rows.iter().zip(self.vals.iter_mut()) {
            *v /= row_max[r];
        }
        for (b, m) in self.b.iter_mut().zip(&row_max) {
            if *m > 0.0 && m.is_finite() {
                *b /= m;
            }
        }
        self.empty_rows = row_max.contains(&0.0);
        self.row_scale = row_max
            .iter()
            .map(|&m| if m > 0.0 && m.is_finite() { m } else { 1.0 })
            .collect();
        let bmax = self.b.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
        if bmax > 0.0 && bmax.is_finite() {
            self.x_scale = bmax;
            self.b.iter_mut().for_each(|b| *b /= bmax);
        }
    }

    /// The cone rows: the nonnegative multipliers of every block's linear part, then one
    /// second-order cone per exact Coulomb cone.
    fn cone_rows(&mut self, blocks: &[CoupledBlock]) {
        let mut nonneg = 0;
        let mut off = 0;
        for bl in blocks {
            let lin = bl.soc.first().map_or(bl.cols(), |s| s.0);
            for j in 0..lin {
                let r = self.b.len();
                self.push(r, off + j, -1.0);
                self.b.push(0.0);
                nonneg += 1;
            }
            off += bl.cols();
        }
        if nonneg > 0 {
            self.cones.push(SupportedConeT::NonnegativeConeT(nonneg));
        }
        let mut off = 0;
        for bl in blocks {
            for (first, normal, mu) in &bl.soc {
                let (t1, t2) = tangent_basis(normal);
                for v in [normal.into_inner() * *mu, t1.into_inner(), t2.into_inner()] {
                    let r = self.b.len();
                    for k in 0..3 {
                        self.push(r, off + first + k, -v[k]);
                    }
                    self.b.push(0.0);
                }
                self.cones.push(SupportedConeT::SecondOrderConeT(3));
            }
            off += bl.cols();
        }
    }

    /// Minimizes `q^T x`; returns the status, `x`, the objective and the gap between the
    /// primal and dual objectives.
    fn solve(&self, q: &[Real]) -> Result<(SolverStatus, Vec<Real>, Real, Real), SolverTrouble> {
        self.solve_full(q, CLARABEL_TOL)
            .map(|s| (s.status, s.x, s.obj, s.gap))
    }

    /// [`Problem::solve`] to tolerance `tol`, with the duals and slacks.
    fn solve_full(&self, q: &[Real], tol: Real) -> Result<Solution, SolverTrouble> {
        if self.n == 0 {
            // No variables (no contacts): clarabel cannot factor an empty system. The problem
            // is feasible exactly when every torque is zero, and the objective is 0.
            let status = if self.b.iter().all(|&v| v == 0.0) {
                SolverStatus::Solved
            } else {
                SolverStatus::PrimalInfeasible
            };
            return Ok(Solution {
                status,
                x: Vec::new(),
                obj: 0.0,
                gap: 0.0,
                z: vec![0.0; self.b.len()],
                s: vec![0.0; self.b.len()],
                qs: 1.0,
            });
        }
        // clarabel is not expected to panic on finite data; if it ever does, that is solver
        // trouble for this query, not a crash of the caller.
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.solve_clarabel(q, tol)))
            .unwrap_or_else(|_| Err(SolverTrouble::Setup("clarabel panicked".into())))
    }

    fn solve_clarabel(&self, q: &[Real], tol: Real) -> Result<Solution, SolverTrouble> {
        let pm = CscMatrix::<Real>::zeros((self.n, self.n));
        // The objective scaled to a largest entry of 1 (the constraint rows are equilibrated in
        // `build`): clarabel's absolute tolerances then mean the same at every unit scale.
        let qs = q.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
        let qs = if qs > 0.0 && qs.is_finite() { qs } else { 1.0 };
        let q: Vec<Real> = q.iter().map(|v| v / qs).collect();
        #[allow(unused_mut)]
        let mut settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            max_iter: 200,
            ..DefaultSettings::default()
        };
        #[cfg(test)]
        reduced::apply(&mut settings);
        let mut s = DefaultSolver::new(&pm, &q, &self.a, &self.b, &self.cones, settings)
            .map_err(|e| SolverTrouble::Setup(e.to_string()))?;
        s.solve();
        let sol = &s.solution;
        Ok(Solution {
            status: sol.status,
            x: sol.x.iter().map(|v| v * self.x_scale).collect(),
            obj: sol.obj_val * qs * self.x_scale,
            gap: (sol.obj_val - sol.obj_val_dual).abs() * qs * self.x_scale,
            z: sol.z.clone(),
            s: sol.s.clone(),
            qs,
        })
    }

    /// A proven bound on `|obj - p*|` for a solved direction: each block's optimum enclosed
    /// from clarabel's point and torque duals (`y = -z` in the problem's units,
    /// [`super::exact::enclose_block`]); `None` when a block's proof does not close.
    fn proven_gap(
        &self,
        blocks: &[CoupledBlock],
        d: &Wrench,
        x: &[Real],
        sol: &Solution,
        scratch: &mut super::exact::ExactScratch,
    ) -> Option<Real> {
        use super::verify::{up, U};
        let (mut lo, mut hi, mut mag) = (0.0, 0.0, sol.obj.abs());
        let (mut off, mut row) = (0, 0);
        for b in blocks {
            let (n, m) = (b.cols(), b.tau.len());
            let y: Vec<Real> = (row..row + m)
                .map(|r| {
                    -sol.qs * sol.z.get(r).copied().unwrap_or(0.0)
                        / self.row_scale.get(r).copied().unwrap_or(1.0)
                })
                .collect();
            let enc = super::exact::enclose_block(b, d, &x[off..off + n], &y, scratch)?;
            lo += enc.lower;
            hi += enc.upper;
            mag += enc.lower.abs() + enc.upper.abs();
            off += n;
            row += m;
        }
        let gap = (hi - sol.obj).max(sol.obj - lo).max(0.0);
        let k = 2 * blocks.len() + 2;
        let g = up(gap + up(mag, k) * U * k as Real, 2);
        g.is_finite().then_some(g)
    }

    fn combine(&self, x: &[Real]) -> Wrench {
        self.wrench.iter().zip(x).map(|(w, &xi)| w * xi).sum()
    }

    /// The outcome of one direction's solve, with the solution `x`.
    fn support(&self, offset: &Wrench, d: &Wrench) -> Result<(SupportOutcome, Vec<Real>), Global> {
        let q: Vec<Real> = self.wrench.iter().map(|w| -w.dot(d)).collect();
        let (status, x, obj, gap) = self.solve(&q).map_err(Global::Trouble)?;
        self.outcome_of(offset, d, &q, status, x, obj, gap)
    }

    /// The outcome of a solve of direction `d` (objective `q`), with the solution `x`.
    #[allow(clippy::too_many_arguments)]
    fn outcome_of(
        &self,
        offset: &Wrench,
        d: &Wrench,
        q: &[Real],
        status: SolverStatus,
        x: Vec<Real>,
        obj: Real,
        gap: Real,
    ) -> Result<(SupportOutcome, Vec<Real>), Global> {
        let outcome = match classify(status) {
            Verdict::Solved(accuracy) => SupportOutcome::Bounded {
                value: d.dot(offset) - obj,
                point: offset + self.combine(&x),
                scale: d.dot(offset).abs() + q.iter().zip(&x).map(|(qi, xi)| (qi * xi).abs()).sum::<Real>(),
                gap,
                accuracy,
            },
            Verdict::Unbounded(accuracy) => SupportOutcome::Unbounded {
                ray: self.combine(&x),
                accuracy,
            },
            Verdict::Infeasible(_) => return Err(Global::Trouble(SolverTrouble::Inconsistent)),
            Verdict::Trouble(t) => return Err(Global::Trouble(t)),
        };
        Ok((outcome, x))
    }
}

/// The verdict of one clarabel status. Matched exhaustively: a new status must be classified.
enum Verdict {
    Solved(Accuracy),
    Infeasible(Accuracy),
    Unbounded(Accuracy),
    Trouble(SolverTrouble),
}

fn classify(status: SolverStatus) -> Verdict {
    match status {
        SolverStatus::Solved => Verdict::Solved(Accuracy::Full),
        SolverStatus::AlmostSolved => Verdict::Solved(Accuracy::Reduced),
        SolverStatus::PrimalInfeasible => Verdict::Infeasible(Accuracy::Full),
        SolverStatus::AlmostPrimalInfeasible => Verdict::Infeasible(Accuracy::Reduced),
        SolverStatus::DualInfeasible => Verdict::Unbounded(Accuracy::Full),
        SolverStatus::AlmostDualInfeasible => Verdict::Unbounded(Accuracy::Reduced),
        SolverStatus::MaxIterations => Verdict::Trouble(SolverTrouble::MaxIterations),
        SolverStatus::MaxTime => Verdict::Trouble(SolverTrouble::MaxTime),
        SolverStatus::NumericalError => Verdict::Trouble(SolverTrouble::NumericalError),
        SolverStatus::InsufficientProgress => Verdict::Trouble(SolverTrouble::InsufficientProgress),
        SolverStatus::CallbackTerminated | SolverStatus::Unsolved => Verdict::Trouble(SolverTrouble::NotRun),
    }
}

pub(crate) fn solve_dirs(
    blocks: &[CoupledBlock],
    offset: &Wrench,
    dirs: &[Wrench],
) -> Result<Vec<SupportOutcome>, Global> {
    let p = feasible_problem(blocks)?;
    let mut scratch = super::exact::ExactScratch::default();
    dirs.iter()
        .map(|d| {
            let q: Vec<Real> = p.wrench.iter().map(|w| -w.dot(d)).collect();
            let sol = p.solve_full(&q, CLARABEL_TOL).map_err(Global::Trouble)?;
            let (mut o, x) = p.outcome_of(offset, d, &q, sol.status, sol.x.clone(), sol.obj, sol.gap)?;
            if let SupportOutcome::Bounded {
                gap, accuracy, value, ..
            } = &mut o
            {
                let value = *value;
                if *accuracy == Accuracy::Full {
                    match p.proven_gap(blocks, d, &x, &sol, &mut scratch) {
                        // `value = d . offset - obj` rounds once more.
                        Some(g) => *gap = super::verify::sum_up(g, super::verify::add_error(value)),
                        None => *accuracy = Accuracy::Unproven,
                    }
                }
            }
            Ok(o)
        })
        .collect()
}

/// The support function of the section of Phi where the `pinned` coordinates of `u_o` are zero.
/// `Global::Infeasible` when that section is empty (Phi itself may not be).
pub(crate) fn section_dirs(
    blocks: &[CoupledBlock],
    offset: &Wrench,
    pinned: [bool; 6],
    dirs: &[Wrench],
) -> Result<Vec<SupportOutcome>, Global> {
    let p = feasible_pinned(blocks, Some((offset, pinned)))?;
    dirs.iter()
        .map(|d| p.support(offset, d).map(|(o, _)| o))
        .collect()
}

/// One direction's optimum in detail: the outcome, the solution `x` (every block's columns,
/// concatenated), per block the derivative of `h(d)` with respect to each of its equality
/// rows' right-hand sides (its torque rows), and whether the optimum may be degenerate.
pub(crate) struct ConicDetail {
    pub outcome: SupportOutcome,
    pub x: Vec<Real>,
    pub torque_gradient: Vec<Vec<Real>>,
    pub degenerate: bool,
    /// Per block, per exact Coulomb contact (its order in the block's `soc`): the duals of its
    /// three cone rows `(mu n . f, t1 . f, t2 . f)`, unscaled (`qs z`): `dh / dA = z x^T` there.
    pub cone_duals: Vec<Vec<[Real; 3]>>,
}

/// [`ConicDetail`] of one direction. By the envelope theorem on the SOCP, `dh / d tau_r` is the
/// optimal dual of torque row `r` (clarabel's `z`, unscaled: `qs z_r / m_r` for the objective's
/// divisor `qs` and the row's equilibration divisor `m_r`). The optimum is taken as possibly
/// degenerate (its duals need not be unique) where strict complementarity fails at some cone:
/// a slack and its dual both zero, or a second-order pair not on complementary faces (zero or
/// interior against a boundary point), judged at `1e-9` of the largest slack or dual (the
/// solve stops at [`DETAIL_TOL`]: a complementary pair's smaller member is near that, a
/// non-strict pair's both near its square root), or where a torque row meets no column (its
/// dual is free: any other torque there has no equilibrium).
pub(crate) fn solve_detail(
    blocks: &[CoupledBlock],
    offset: &Wrench,
    d: &Wrench,
) -> Result<ConicDetail, Global> {
    let p = feasible_problem(blocks)?;
    let q: Vec<Real> = p.wrench.iter().map(|w| -w.dot(d)).collect();
    let sol = p.solve_full(&q, DETAIL_TOL).map_err(Global::Trouble)?;
    let (outcome, x) = p.outcome_of(offset, d, &q, sol.status, sol.x.clone(), sol.obj, sol.gap)?;
    let mut torque_gradient = Vec::with_capacity(blocks.len());
    let mut r = 0;
    for b in blocks {
        torque_gradient.push(
            (0..b.tau.len())
                .map(|i| {
                    let row = r + i;
                    sol.qs * sol.z.get(row).copied().unwrap_or(0.0)
                        / p.row_scale.get(row).copied().unwrap_or(1.0)
                })
                .collect(),
        );
        r += b.tau.len();
    }
    // The second-order cones come after the zero and non-negative cones, three rows each, in
    // block and contact order.
    let mut row = p
        .cones
        .iter()
        .map(|c| match c {
            SupportedConeT::ZeroConeT(n) | SupportedConeT::NonnegativeConeT(n) => *n,
            _ => 0,
        })
        .sum::<usize>();
    let mut cone_duals = Vec::with_capacity(blocks.len());
    for b in blocks {
        let mut duals = Vec::with_capacity(b.soc.len());
        for _ in &b.soc {
            let z = |k: usize| sol.qs * sol.z.get(row + k).copied().unwrap_or(0.0);
            duals.push([z(0), z(1), z(2)]);
            row += 3;
        }
        cone_duals.push(duals);
    }
    Ok(ConicDetail {
        outcome,
        x,
        torque_gradient,
        degenerate: !strictly_complementary(&p.cones, &sol.s, &sol.z) || p.empty_rows,
        cone_duals,
    })
}

/// Whether every cone's slack and dual pair is strictly complementary ([`solve_detail`]).
fn strictly_complementary(cones: &[SupportedConeT<Real>], s: &[Real], z: &[Real]) -> bool {
    let top = s.iter().chain(z).fold(0.0, |a: Real, v| a.max(v.abs()));
    let eps = 1e-9 * top.max(Real::MIN_POSITIVE);
    // 0: zero, 1: on the boundary, 2: interior.
    let face = |v: &[Real]| -> u8 {
        let norm = v.iter().map(|x| x * x).sum::<Real>().sqrt();
        if norm <= eps {
            return 0;
        }
        let tail = v[1..].iter().map(|x| x * x).sum::<Real>().sqrt();
        if v[0] - tail > eps {
            2
        } else {
            1
        }
    };
    let mut at = 0;
    for cone in cones {
        match cone {
            SupportedConeT::ZeroConeT(n) => at += n,
            SupportedConeT::NonnegativeConeT(n) => {
                for j in at..at + n {
                    let (zs, zz) = (s[j] <= eps, z[j] <= eps);
                    if zs == zz {
                        return false;
                    }
                }
                at += n;
            }
            SupportedConeT::SecondOrderConeT(n) => {
                let (fs, fz) = (face(&s[at..at + n]), face(&z[at..at + n]));
                if !matches!((fs, fz), (2, 0) | (0, 2) | (1, 1)) {
                    return false;
                }
                at += n;
            }
            _ => return false,
        }
    }
    true
}

/// The problem of `blocks`, once it is known to be feasible.
fn feasible_problem(blocks: &[CoupledBlock]) -> Result<Problem, Global> {
    feasible_pinned(blocks, None)
}

/// The problem of `blocks` with `pin`'s coordinates held at zero, once it is known feasible.
fn feasible_pinned(blocks: &[CoupledBlock], pin: Option<(&Wrench, [bool; 6])>) -> Result<Problem, Global> {
    let p = Problem::build(blocks, pin);
    // Feasibility first, with a zero objective: when the primal is infeasible and an objective
    // is unbounded on its recession cone, both certificates exist and the homogeneous embedding
    // may return either, so an objective's status alone cannot tell infeasible from unbounded.
    match feasible(&p).map_err(Global::Trouble)? {
        (true, _) => Ok(p),
        (false, Accuracy::Full) => Err(Global::Infeasible),
        (false, Accuracy::Reduced | Accuracy::Unproven) => Err(Global::AlmostInfeasible),
    }
}

/// Whether the problem is feasible, and how accurately that was found. A feasible point found
/// at reduced accuracy (`AlmostSolved` on the zero objective) still admits the objectives'
/// solves, whose own accuracy then decides; a reduced infeasibility is never a verdict.
fn feasible(p: &Problem) -> Result<(bool, Accuracy), SolverTrouble> {
    let (status, _, _, _) = p.solve(&vec![0.0; p.n])?;
    match classify(status) {
        Verdict::Solved(a) | Verdict::Unbounded(a) => Ok((true, a)),
        Verdict::Infeasible(a) => Ok((false, a)),
        Verdict::Trouble(t) => Err(t),
    }
}

/// Origin membership: first whether Phi is non-empty, then whether `u_o = 0` is reachable.
/// Either answer at reduced accuracy is [`Membership::Undetermined`].
pub(crate) fn contains_origin(blocks: &[CoupledBlock], offset: &Wrench) -> Membership {
    let run = || -> Result<Membership, SolverTrouble> {
        match feasible(&Problem::build(blocks, None))? {
            (_, Accuracy::Reduced | Accuracy::Unproven) => return Ok(Membership::Undetermined),
            (false, Accuracy::Full) => return Ok(Membership::Infeasible),
            (true, Accuracy::Full) => {}
        }
        Ok(
            match feasible(&Problem::build(blocks, Some((offset, [true; 6]))))? {
                (_, Accuracy::Reduced | Accuracy::Unproven) => Membership::Undetermined,
                (true, Accuracy::Full) => Membership::Inside,
                (false, Accuracy::Full) => Membership::Outside,
            },
        )
    };
    run().unwrap_or_else(Membership::SolverTrouble)
}

/// Tests' control of clarabel's settings on this thread, to force its reduced-accuracy
/// statuses (`AlmostSolved`, `AlmostPrimalInfeasible`) on real problems.
#[cfg(test)]
pub(crate) mod reduced {
    use super::{DefaultSettings, Real};
    use std::cell::Cell;

    /// Which reduced status to force.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub(crate) enum Force {
        /// Stop after a few iterations and accept the iterate at the reduced tolerances:
        /// `AlmostSolved` on a feasible problem.
        AlmostSolved,
        /// Full-accuracy infeasibility unreachable (`tol_infeas_rel = 0`), reduced reachable:
        /// `AlmostPrimalInfeasible` on an infeasible problem.
        AlmostInfeasible,
    }

    thread_local! {
        static FORCE: Cell<Option<Force>> = const { Cell::new(None) };
    }

    /// Runs `f` with every clarabel solve on this thread forced toward `force`.
    pub(crate) fn with<R>(force: Force, f: impl FnOnce() -> R) -> R {
        FORCE.with(|c| c.set(Some(force)));
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
        FORCE.with(|c| c.set(None));
        r.unwrap_or_else(|e| std::panic::resume_unwind(e))
    }

    pub(super) fn apply(s: &mut DefaultSettings<Real>) {
        match FORCE.with(Cell::get) {
            None => {}
            Some(Force::AlmostSolved) => {
                s.max_iter = 3;
                s.reduced_tol_gap_abs = 1e6;
                s.reduced_tol_gap_rel = 1e6;
                s.reduced_tol_feas = 1e6;
                s.reduced_tol_ktratio = 1e6;
            }
            Some(Force::AlmostInfeasible) => {
                s.tol_infeas_rel = 0.0;
                s.tol_infeas_abs = 0.0;
                s.max_iter = 60;
            }
        }
    }
}
