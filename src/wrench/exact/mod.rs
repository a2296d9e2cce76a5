//! The exact-cone fast path: Phi's support function with Coulomb cones `|f_t| <= mu f_n`, block
//! by block, at the speed of the polyhedral path.
//!
//! Per block and direction `d` the problem is the small SOCP
//!
//! ```text
//! min  q^T f   s.t.  A f = tau,  f_c in K_c        (q = -W^T d: the block's part of -h(d))
//! max  tau^T y s.t.  sigma_c = q_c - A_c^T y in K_c* = { sigma_n >= mu |sigma_t| }
//! ```
//!
//! 1. The inner pyramid (each Coulomb cone replaced by its inscribed `L`-edge pyramid, inside
//!    the cone) is solved by the dense simplex. An unbounded inner LP is an unbounded SOCP
//!    (its ray lies in the true cones). An infeasible inner LP is checked against the
//!    circumscribed pyramid (outside the cone): infeasible there too means the SOCP is.
//! 2. The inner optimum names the active contacts and, per contact, whether its force lies on
//!    the cone's surface (sliding, at an azimuth `phi`) or inside it (sticking). For that active
//!    set the KKT conditions are a square system: `A f = tau`; per sliding contact
//!    `sigma . (n + mu e(phi)) = 0` and `sigma . e_perp(phi) = 0` (the dual on the dual cone's
//!    surface, opposite the force); per sticking contact `sigma = 0`; per active explicit column
//!    a zero reduced cost. Newton's method solves it from the inner optimum, with each row
//!    equilibrated, so no unit enters.
//! 3. The solution is a certificate: the forces lie in the cones (primal feasible) and every
//!    `sigma_c` lies in `K_c*` (dual feasible), so `tau^T y <= min <= q^T f`. Both sides are
//!    then proven in floating point (`enclose.rs`: a point moved inside the cones and corrected
//!    to an exactly feasible one, a dual point moved into the dual cones), and the reported
//!    `gap` bounds the value's distance to the block's optimum; a proof that does not close
//!    makes the value [`Accuracy::Unproven`] (no verdict). When a
//!    check fails the active set is corrected (a contact leaves, joins, starts or stops
//!    sliding) and Newton runs again; after [`MAX_ROUNDS`] corrections, or when Newton does not
//!    converge, that block and direction go to clarabel, the reference.

mod certificate;
mod enclose;
mod kkt;
pub(crate) mod scratch;

use super::assemble::{ColumnKind, CoupledBlock};
use super::fast;
use super::outcome::{Accuracy, SolverTrouble, SupportOutcome};
use super::simplex::{self, Solved};
use super::workspace::LpWorkspace;
use super::Global;
use crate::friction::tangent_basis;
use crate::math::{Real, Vector3, Wrench};
pub(crate) use scratch::ExactScratch;
use scratch::SocData;

#[cfg(test)]
thread_local! {
    /// Blocks and directions sent to clarabel on this thread (tests assert the fast path).
    pub(crate) static FALLBACKS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Active-set corrections before a block and direction go to clarabel.
pub(crate) const MAX_ROUNDS: usize = 8;
/// Newton iterations per active set.
const MAX_NEWTON: usize = 40;
/// Newton stops when every residual is below `NEWTON_REL` times the magnitude of its terms.
const NEWTON_REL: Real = 1e-13;
/// Residuals accepted after Newton stalls (rounding), relative as in [`NEWTON_REL`].
const ACCEPT_REL: Real = 1e-11;
/// Sign checks of the certificate (primal and dual cone membership), relative to the magnitude
/// of the terms behind each quantity.
const VERIFY_REL: Real = 1e-10;

/// The support function of an exact-cone Phi in `dirs`, into `out`: polyhedral blocks as on the
/// simplex path, Coulomb blocks by the certificate above (`inner[i]` is block `i`'s inner
/// pyramid).
pub(crate) fn solve_dirs(
    blocks: &[CoupledBlock],
    inner: &[CoupledBlock],
    offset: &Wrench,
    dirs: &[Wrench],
    ws: &mut LpWorkspace,
    out: &mut Vec<SupportOutcome>,
) -> Result<(), Global> {
    fast::start(offset, dirs, out);
    for (b, ib) in blocks.iter().zip(inner) {
        if b.soc.is_empty() {
            fast::add_block(b, &b.tau, dirs, ws, out)?;
        } else if !add_exact_block(b, ib, dirs, ws, out)? {
            // A block feasible only between its pyramids: the whole problem goes to clarabel,
            // so that this edge of feasibility is decided once, as on the reference path.
            *out = super::conic::solve_dirs(blocks, offset, dirs)?;
            return Ok(());
        }
    }
    Ok(())
}

/// Block `b` (with Coulomb contacts; `ib` its inner pyramid) added to the outcomes; `false`
/// when the block is feasible only between its inscribed and circumscribed pyramids (nothing
/// added: clarabel must decide).
fn add_exact_block(
    b: &CoupledBlock,
    ib: &CoupledBlock,
    dirs: &[Wrench],
    ws: &mut LpWorkspace,
    out: &mut [SupportOutcome],
) -> Result<bool, Global> {
    load_block(b, &mut ws.exact);
    // The inner pyramid's phase 1 uncertified: its "infeasible" only sends the block to the
    // outer pyramid, whose own is certified.
    if !fast::phase1_raw(ib, &b.tau, ws)? {
        if outer_infeasible(b, ib, ws)? {
            return Err(Global::Infeasible);
        }
        return Ok(false);
    }
    let n_inner = ws.fb.cols();
    for (d, o) in dirs.iter().zip(out.iter_mut()) {
        if matches!(
            o,
            SupportOutcome::Unbounded {
                accuracy: Accuracy::Full,
                ..
            }
        ) {
            continue;
        }
        fast::objective(ib, d, &mut ws.c);
        let solved = ws.fb.solve(&ws.c, &mut ws.scratch);
        let part = match solved {
            Solved::Cap => return Err(Global::Trouble(SolverTrouble::MaxIterations)),
            Solved::Unbounded(j) => {
                // The inner pyramid lies in the true cone: its ray is a ray of the SOCP, proven
                // with its rounding (`enclose.rs`), else unproven.
                let ray = ws.scratch.ray(n_inner, j).map(|(i, x)| ib.wrench[i] * x).sum();
                let accuracy = if ray_proven(b, ib, d, j, ws) {
                    Accuracy::Full
                } else {
                    Accuracy::Unproven
                };
                Part::Unbounded(ray, accuracy)
            }
            Solved::Optimal(_) => match certificate::certify(b, ib, d, ws) {
                Some(p) => p,
                None => {
                    #[cfg(test)]
                    FALLBACKS.with(|c| c.set(c.get() + 1));
                    reference_part(b, d)?
                }
            },
        };
        part.add_to(o);
    }
    Ok(true)
}

impl Part {
    /// Adds this share to the accumulated outcome `o` (bounded so far): values, points, scales
    /// and gaps add, the lower accuracy wins, and an unbounded share makes `o` unbounded.
    fn add_to(self, o: &mut SupportOutcome) {
        match self {
            Part::Bounded {
                value,
                point,
                scale,
                gap,
                accuracy: acc,
            } => {
                if let SupportOutcome::Bounded {
                    value: v,
                    point: pt,
                    scale: sc,
                    gap: g,
                    accuracy,
                } = o
                {
                    *v += value;
                    *pt += point;
                    *sc += scale;
                    *g += gap;
                    *accuracy = accuracy.min(acc);
                }
            }
            // One unbounded share makes the sum unbounded whatever the others' accuracy: a
            // full-accuracy ray already found stands.
            Part::Unbounded(ray, accuracy) => {
                if !matches!(
                    o,
                    SupportOutcome::Unbounded {
                        accuracy: Accuracy::Full,
                        ..
                    }
                ) {
                    *o = SupportOutcome::Unbounded { ray, accuracy };
                }
            }
        }
    }
}

/// One block's share of a support value.
enum Part {
    Bounded {
        value: Real,
        point: Wrench,
        scale: Real,
        gap: Real,
        accuracy: Accuracy,
    },
    Unbounded(Wrench, Accuracy),
}

/// The block's Coulomb contacts and live torque rows into the scratch.
fn load_block(b: &CoupledBlock, s: &mut ExactScratch) {
    let (m, cols) = (b.tau.len(), b.cols());
    let lin = b.soc.first().map_or(cols, |x| x.0);
    s.rows.clear();
    s.rows
        .extend((0..m).filter(|&k| b.torque_map[k * cols..(k + 1) * cols].iter().any(|v| *v != 0.0)));
    s.tau.clear();
    s.tau.extend(s.rows.iter().map(|&k| b.tau[k]));
    s.lin_a.clear();
    for &k in &s.rows {
        s.lin_a.extend_from_slice(&b.torque_map[k * cols..k * cols + lin]);
    }
    s.soc.clear();
    s.a.clear();
    for &(first, normal, mu) in &b.soc {
        let (t1, t2) = tangent_basis(&normal);
        s.soc.push(SocData {
            first,
            n: normal.into_inner(),
            t1: t1.into_inner(),
            t2: t2.into_inner(),
            mu,
        });
        for &k in &s.rows {
            let r = &b.torque_map[k * cols + first..k * cols + first + 3];
            s.a.push(Vector3::new(r[0], r[1], r[2]));
        }
    }
}

/// Whether the circumscribed pyramid (containing every Coulomb cone) is infeasible too: then
/// no force in the true cones holds the command.
fn outer_infeasible(b: &CoupledBlock, ib: &CoupledBlock, ws: &mut LpWorkspace) -> Result<bool, Global> {
    let n = ib.cols();
    let s = &mut ws.exact;
    s.outer.clear();
    s.outer.extend_from_slice(&ib.torque_map);
    // Every pyramid of the block has the model's `L` edges: count the first one's.
    let edges = ib
        .column_kind
        .iter()
        .filter(|k| **k == ColumnKind::Edge(0))
        .count();
    let grow = 1.0 / (std::f64::consts::PI / edges.max(3) as Real).cos();
    for (col, kind) in ib.column_kind.iter().enumerate() {
        if let ColumnKind::Edge(j) = kind {
            let sd = &s.soc[*j];
            let v = ib.wrench[col].fixed_rows::<3>(0).into_owned();
            let vn = v.dot(&sd.n);
            // v = (n + mu e) / |n + mu e|: the outer edge reaches mu / cos(pi / L).
            let e = if sd.mu > 0.0 {
                (v / vn - sd.n) / sd.mu
            } else {
                Vector3::zeros()
            };
            let w = sd.n + e * (sd.mu * grow);
            let live = s.rows.len();
            for (i, &k) in s.rows.iter().enumerate() {
                s.outer[k * n + col] = s.a[*j * live + i].dot(&w);
            }
        }
    }
    let outer = std::mem::take(&mut s.outer);
    let r = simplex::phase1_into(&outer, &b.tau, n, &mut ws.fb, &mut ws.scratch);
    // The outer pyramid holds the Coulomb cone: its certified emptiness proves the block's.
    let r = match r {
        Ok(true) => Ok(false),
        Ok(false) if super::farkas::certified_infeasible(&outer, &b.tau) => Ok(true),
        Ok(false) => Err(Global::AlmostInfeasible),
        Err(_) => Err(Global::Trouble(SolverTrouble::MaxIterations)),
    };
    ws.exact.outer = outer;
    r
}

/// Whether block `b` (inner pyramid `ib`) can hold its command: `Ok(true)` when the inner
/// pyramid's phase 1 finds forces (they lie in the true cones), `Ok(false)` when the
/// circumscribed pyramid is empty with a Farkas certificate checked in floating point (no force
/// in the true cones holds it), [`Global::AlmostInfeasible`] in between (no verdict).
pub(crate) fn block_holds(b: &CoupledBlock, ib: &CoupledBlock, ws: &mut LpWorkspace) -> Result<bool, Global> {
    load_block(b, &mut ws.exact);
    if fast::phase1_raw(ib, &b.tau, ws)? {
        return Ok(true);
    }
    if outer_infeasible(b, ib, ws)? {
        Ok(false)
    } else {
        Err(Global::AlmostInfeasible)
    }
}

/// The band of [`block_optimum`]'s degeneracy tests, relative to each test's scale: an optimum
/// whose complementary pair is this close to a non-strict one has a kink within a small step.
const DEGENERATE_REL: Real = 1e-7;

/// One block's optimum on the certificate path: its column values (a Coulomb contact's three
/// world force components at its columns), the duals `y` of its torque rows (`q - A^T y` in the
/// dual cones; zero on a row no column reaches), and whether the optimum is degenerate.
pub(crate) struct BlockOptimum {
    pub(crate) x: Vec<Real>,
    pub(crate) y: Vec<Real>,
    /// Per Coulomb contact, its cone's dual `sigma_c = q_c - A_c^T y`.
    pub(crate) sigma: Vec<Vector3>,
    pub(crate) degenerate: bool,
}

/// Block `b`'s optimum in direction `d` from its certificate (`ib` its inner pyramid), when
/// the certificate completes with a proven bound; `None` otherwise (unbounded, infeasible, or
/// no certificate: the caller asks clarabel). Degenerate: a row no column reaches, an unloaded
/// contact whose dual lies on its cone's surface, a loaded sliding one whose dual is at the
/// apex, or an explicit column at zero with a zero reduced cost (each within
/// [`DEGENERATE_REL`] of its scale): there the duals need not be unique, or a kink is near.
pub(crate) fn block_optimum(
    b: &CoupledBlock,
    ib: &CoupledBlock,
    d: &Wrench,
    ws: &mut LpWorkspace,
) -> Result<Option<BlockOptimum>, Global> {
    load_block(b, &mut ws.exact);
    if !fast::phase1_raw(ib, &b.tau, ws)? {
        return Ok(None);
    }
    fast::objective(ib, d, &mut ws.c);
    if !matches!(ws.fb.solve(&ws.c, &mut ws.scratch), Solved::Optimal(_)) {
        return Ok(None);
    }
    let proven = matches!(
        certificate::certify(b, ib, d, ws),
        Some(Part::Bounded {
            accuracy: Accuracy::Full,
            ..
        })
    );
    if !proven {
        return Ok(None);
    }
    let s = &ws.exact;
    let (cols, rows) = (b.cols(), b.tau.len());
    let lin = b.soc.first().map_or(cols, |c| c.0);
    let mut x = vec![0.0; cols];
    let mut y = vec![0.0; rows];
    let m = s.rows.len();
    if m > 0 {
        // The certified point, as the enclosure received it.
        x[..lin].copy_from_slice(&s.enc.x);
        for ((first, _, _), f) in b.soc.iter().zip(&s.enc.f) {
            x[*first..*first + 3].copy_from_slice(f.as_slice());
        }
        for (i, &k) in s.rows.iter().enumerate() {
            y[k] = s.y[i];
        }
    }
    let fmax = x.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
    let tight = |v: Real, scale: Real| v <= DEGENERATE_REL * scale;
    let mut degenerate = m < rows;
    for (j, xj) in x[..lin].iter().enumerate() {
        let (r, sc) = certificate::lin_reduced_cost(s, j, m);
        degenerate |= tight(xj.abs(), fmax) && tight(r.abs(), sc);
    }
    let mut sigma = Vec::with_capacity(s.soc.len());
    for (c, sd) in s.soc.iter().enumerate() {
        let f = Vector3::new(x[sd.first], x[sd.first + 1], x[sd.first + 2]);
        let sg = certificate::sigma(s, c, m, &s.y);
        sigma.push(sg);
        let sc = certificate::sigma_scale(s, c, m, &s.y);
        let nu = sg.dot(&sd.n);
        let margin = nu - sd.mu * (sg - sd.n * nu).norm();
        let fnn = f.dot(&sd.n);
        let surface = sd.mu * fnn - (f - sd.n * fnn).norm();
        let off = tight(f.norm(), fmax);
        degenerate |=
            (off && tight(margin, sc)) || (!off && tight(surface, f.norm()) && tight(sg.norm(), sc));
    }
    Ok(Some(BlockOptimum {
        x,
        y,
        sigma,
        degenerate,
    }))
}

/// Whether the inner LP's ray (entering column `j`, in `ws.scratch`) is proven a ray of block
/// `b`'s SOCP in direction `d`.
fn ray_proven(b: &CoupledBlock, ib: &CoupledBlock, d: &Wrench, j: usize, ws: &mut LpWorkspace) -> bool {
    let s = &mut ws.exact;
    let lin = b.soc.first().map_or(b.cols(), |c| c.0);
    certificate::objective_pieces(b, d, lin, s);
    let m = s.rows.len();
    let mut e = std::mem::take(&mut s.enc);
    e.f.clear();
    e.f.resize(s.soc.len(), Vector3::zeros());
    e.x.clear();
    e.x.resize(lin, 0.0);
    for (col, x) in ws.scratch.ray(ib.cols(), j) {
        match ib.column_kind[col] {
            ColumnKind::Linear(k) | ColumnKind::Reaction(k) => e.x[k] += x,
            ColumnKind::Edge(c) => e.f[c] += ib.wrench[col].fixed_rows::<3>(0) * x,
        }
    }
    let out = enclose::ray_holds(s, m, &mut e);
    s.enc = e;
    out
}

/// A proven enclosure of block `b`'s share `min q^T x` (`q = -W^T d`) from an approximate
/// optimum: its columns' values `x` (a Coulomb contact's three world force components at its
/// columns) and the duals `y` of its torque rows (`q - A^T y` in the dual cones), as clarabel
/// returns them; `None` when the proof does not close (`enclose.rs`).
pub(crate) fn enclose_block(
    b: &CoupledBlock,
    d: &Wrench,
    x: &[Real],
    y: &[Real],
    s: &mut ExactScratch,
) -> Option<super::verify::Enclosure> {
    if x.len() != b.cols() || y.len() != b.tau.len() {
        return None;
    }
    load_block(b, s);
    let lin = b.soc.first().map_or(b.cols(), |c| c.0);
    certificate::objective_pieces(b, d, lin, s);
    let m = s.rows.len();
    if m == 0 {
        // No torque rows: the optimum is 0 (no force) exactly when every torque is zero and
        // every cost is proven non-negative on its cone.
        let holds = b.tau.iter().all(|t| *t == 0.0)
            && s.c_lin.iter().all(|c| *c >= 0.0)
            && s.soc
                .iter()
                .zip(&s.q)
                .all(|(sd, q)| enclose::dual_cone_holds(q, &sd.n, sd.mu));
        return holds.then_some(super::verify::Enclosure {
            lower: 0.0,
            upper: 0.0,
        });
    }
    s.y.clear();
    s.y.extend(s.rows.iter().map(|&k| y[k]));
    certificate::enclosure(b, s, m, |_, f, xs| {
        f.extend(
            b.soc
                .iter()
                .map(|(first, _, _)| Vector3::new(x[*first], x[first + 1], x[first + 2])),
        );
        xs.extend_from_slice(&x[..lin]);
    })
}

/// Block `b`'s share in direction `d` from clarabel, the reference.
fn reference_part(b: &CoupledBlock, d: &Wrench) -> Result<Part, Global> {
    let r = super::conic::solve_dirs(std::slice::from_ref(b), &Wrench::zeros(), std::slice::from_ref(d))?;
    match r.into_iter().next() {
        Some(SupportOutcome::Bounded {
            value,
            point,
            scale,
            gap,
            accuracy,
        }) => Ok(Part::Bounded {
            value,
            point,
            scale,
            gap,
            accuracy,
        }),
        Some(SupportOutcome::Unbounded { ray, accuracy }) => Ok(Part::Unbounded(ray, accuracy)),
        Some(SupportOutcome::Infeasible) => Err(Global::Trouble(SolverTrouble::Inconsistent)),
        Some(SupportOutcome::AlmostInfeasible) => Err(Global::AlmostInfeasible),
        Some(SupportOutcome::SolverTrouble(t)) => Err(Global::Trouble(t)),
        None => Err(Global::Trouble(SolverTrouble::NotRun)),
    }
}

#[cfg(test)]
mod tests {
    use super::FALLBACKS;
    use crate::friction::{ConeKind, FrictionModel};
    use crate::geometry::{envelop, EnvelopOptions, Envelopment};
    use crate::grasp::{GraspState, PalmContact};
    use crate::math::{Point3, Real, Vector3};
    use crate::wrench::{Axis, Method, Phi, PhiOutcome};

    /// The wrench tests' lever with the exact cone: `|f_t| <= 2 mu` around `f_y = 2` N.
    fn lever(mu: Real) -> GraspState {
        crate::wrench::tests::lever_with(FrictionModel::try_new(mu, 8, ConeKind::Exact).unwrap())
    }

    fn fallbacks() -> usize {
        FALLBACKS.with(std::cell::Cell::get)
    }

    /// Membership with exact cones: the lever holds its command (Phi non-empty; the origin is
    /// outside, the weight acts), and with the torque reversed the contact would have to pull:
    /// Phi is empty, proven by the circumscribed pyramid's checked Farkas certificate, as
    /// clarabel says too.
    #[test]
    fn exact_cone_membership_rests_on_certificates() {
        use crate::wrench::Membership;
        let s = lever(0.3);
        let phi = Phi::new(&s).unwrap();
        assert_eq!(phi.contains_origin(), phi.contains_origin_with(Method::Clarabel));
        assert_ne!(phi.contains_origin(), Membership::Infeasible);
        let mut pull = s.clone();
        pull.fingers[0].torques[0] = -0.5;
        let phi = Phi::new(&pull).unwrap();
        assert_eq!(phi.contains_origin(), Membership::Infeasible);
        assert_eq!(phi.contains_origin_with(Method::Clarabel), Membership::Infeasible);
    }

    #[test]
    fn the_lever_meets_its_closed_form_on_the_certificate_path() {
        let mu = 0.3;
        let before = fallbacks();
        let PhiOutcome::Bounded(e) = Phi::new(&lever(mu)).unwrap().extremes() else {
            panic!("bounded")
        };
        assert_eq!(fallbacks(), before, "no block went to clarabel");
        let close = |a: Option<Real>, b: Real| (a.unwrap() - b).abs() <= 1e-12;
        assert!(close(e.range(Axis::Fx).0, -2.0 * mu) && close(e.range(Axis::Fx).1, 2.0 * mu));
        assert!(close(e.range(Axis::Fy).0, 2.0) && close(e.range(Axis::Fy).1, 2.0));
        assert!(close(e.range(Axis::Fz).0, -2.0 * mu - 1.0) && close(e.range(Axis::Fz).1, 2.0 * mu - 1.0));
        // m = (0.25, 0, 0) x f: m_y = -0.25 f_z, m_z = 0.25 f_y.
        assert!(close(e.range(Axis::My).1, 0.25 * 2.0 * mu));
        assert!(close(e.range(Axis::Mz).0, 0.5));
        // Every value proven (`enclose.rs`): the gap bounds each extreme's distance to the
        // closed forms above, and the sliding contacts' interior margin (1e-13 relative) keeps
        // it a few 1e-14 N.
        assert_eq!(e.accuracy, crate::wrench::Accuracy::Full);
        assert!(e.gap <= 1e-13, "gap {}", e.gap);
        for (got, want) in [
            (e.range(Axis::Fx).1, 2.0 * mu),
            (e.range(Axis::Fz).0, -2.0 * mu - 1.0),
        ] {
            assert!(
                (got.unwrap() - want).abs() <= e.gap + 4.0 * Real::EPSILON,
                "{got:?} vs {want}"
            );
        }
    }

    #[test]
    fn paper_postures_are_certified_and_agree_with_clarabel() {
        let fig = crate::paper::figure("fig12").unwrap();
        let hand = crate::paper::hand();
        let model = FrictionModel::try_new(crate::paper::friction().mu(), 8, ConeKind::Exact).unwrap();
        let before = fallbacks();
        let mut bounded = 0;
        for (x, y) in [(0.0, 0.0), (0.03, 0.0), (-0.05, 0.04), (0.08, -0.1), (0.02, 0.12)] {
            let p_g = Point3::new(x, y, -0.22);
            let Envelopment::Posture(p) = envelop(&hand, &fig.object(p_g), &EnvelopOptions::default()) else {
                continue;
            };
            let state =
                GraspState::from_posture(p, &crate::paper::torques(), model, crate::paper::weight(), p_g);
            let phi = Phi::new(&state).unwrap();
            let (a, b) = (phi.extremes(), phi.extremes_with(Method::Clarabel));
            let (Some(ea), Some(eb)) = (a.extremes(), b.extremes()) else {
                assert_eq!(a, b);
                continue;
            };
            bounded += 1;
            // Both paths prove their values (clarabel's from its own point and duals): the two
            // enclosures must meet.
            assert_eq!(
                eb.accuracy,
                crate::wrench::Accuracy::Full,
                "clarabel's values proven"
            );
            for k in 0..6 {
                for (p, q) in [(&ea.min[k], &eb.min[k]), (&ea.max[k], &eb.max[k])] {
                    let (p, q) = (p.finite().unwrap(), q.finite().unwrap());
                    assert!(
                        (p - q).abs() <= ea.gap + eb.gap,
                        "{k}: {p} vs {q}, gaps {} {}",
                        ea.gap,
                        eb.gap
                    );
                    assert!((p - q).abs() <= 1e-7 * (1.0 + q.abs()), "{k}: {p} vs {q}");
                }
            }
            assert_eq!(ea.accuracy, crate::wrench::Accuracy::Full, "every value proven");
            assert!(ea.gap <= 1e-11, "gap {}", ea.gap);
        }
        assert!(bounded >= 4, "{bounded} bounded postures");
        assert_eq!(fallbacks(), before, "every block certified on the fast path");
    }

    #[test]
    fn frictionless_and_palm_contacts_take_the_exact_cone_exactly() {
        // mu = 0: the cone is the normal ray, a single column: f_x and f_z are pinned at 0.
        let PhiOutcome::Bounded(e) = Phi::new(&lever(0.0)).unwrap().extremes() else {
            panic!("bounded")
        };
        assert_eq!(e.range(Axis::Fx), (Some(0.0), Some(0.0)));
        // A palm contact pushing along +z: its cone is unbounded along its own directions.
        let mut s = lever(0.3);
        s.palm.push(PalmContact {
            point: Point3::new(0.0, 0.0, 0.1),
            normal: Vector3::z_axis(),
            generators: None,
            mu: None,
        });
        let phi = Phi::new(&s).unwrap();
        let (a, b) = (phi.extremes(), phi.extremes_with(Method::Clarabel));
        let (PhiOutcome::Unbounded(ea), PhiOutcome::Unbounded(eb)) = (&a, &b) else {
            panic!("{a:?} / {b:?}")
        };
        for k in 0..6 {
            assert_eq!(
                ea.min[k].finite().is_some(),
                eb.min[k].finite().is_some(),
                "min {k}"
            );
            assert_eq!(
                ea.max[k].finite().is_some(),
                eb.max[k].finite().is_some(),
                "max {k}"
            );
        }
        // f_z is bounded below (the palm only pushes): by the lever's -2 mu and the weight.
        assert!((ea.range(Axis::Fz).0.unwrap() - (-0.6 - 1.0)).abs() <= 1e-12);
    }
}
