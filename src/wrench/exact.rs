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
//!    `sigma_c` lies in `K_c*` (dual feasible), so `tau^T y <= min <= q^T f`. The reported
//!    `gap` is `|q^T f - tau^T y|` plus the first-order effect of the final residuals. When a
//!    check fails the active set is corrected (a contact leaves, joins, starts or stops
//!    sliding) and Newton runs again; after [`MAX_ROUNDS`] corrections, or when Newton does not
//!    converge, that block and direction go to clarabel, the reference.

use super::assemble::{ColumnKind, CoupledBlock};
use super::fast::{self, LpWorkspace};
use super::outcome::{Accuracy, SolverTrouble, SupportOutcome};
use super::simplex::{self, Solved};
use super::Global;
use crate::friction::tangent_basis;
use crate::math::{Real, Vector3, Wrench};

#[cfg(test)]
thread_local! {
    /// Blocks and directions sent to clarabel on this thread (tests assert the fast path).
    pub(crate) static FALLBACKS: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// Active-set corrections before a block and direction go to clarabel.
pub const MAX_ROUNDS: usize = 8;
/// Newton iterations per active set.
const MAX_NEWTON: usize = 40;
/// Newton stops when every residual is below `NEWTON_REL` times the magnitude of its terms.
const NEWTON_REL: Real = 1e-13;
/// Residuals accepted after Newton stalls (rounding), relative as in [`NEWTON_REL`].
const ACCEPT_REL: Real = 1e-11;
/// Sign checks of the certificate (primal and dual cone membership), relative to the magnitude
/// of the terms behind each quantity.
const VERIFY_REL: Real = 1e-10;

/// One Coulomb contact's place in the active set.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Soc {
    /// No force.
    Off,
    /// Force `beta (n + mu e(phi))` on the cone's surface; `cs = (cos phi, sin phi)`.
    Slide { beta: Real, cs: (Real, Real) },
    /// Force strictly inside the cone.
    Stick(Vector3),
}

/// One Coulomb contact of a block: torque rows per unit force, wrench columns, cone frame.
#[derive(Clone, Copy, Debug)]
struct SocData {
    first: usize,
    n: Vector3,
    t1: Vector3,
    t2: Vector3,
    mu: Real,
}

/// Reused storage of the exact path.
#[derive(Clone, Debug, Default)]
pub(crate) struct ExactScratch {
    soc: Vec<SocData>,
    /// Per Coulomb contact and row `k`: `a_ck` with torque row `k` = `a_ck . f_c`.
    a: Vec<Vector3>,
    q: Vec<Vector3>,
    c_lin: Vec<Real>,
    state: Vec<Soc>,
    lin: Vec<Option<Real>>,
    y: Vec<Real>,
    z: Vec<Real>,
    z_start: Vec<Real>,
    res: Vec<Real>,
    res_scale: Vec<Real>,
    jac: Vec<Real>,
    dz: Vec<Real>,
    outer: Vec<Real>,
    piv: Vec<usize>,
    forces: Vec<Vector3>,
    edges_at: Vec<usize>,
    /// Per Coulomb contact: `slide_dirs` at its azimuth (sliding contacts).
    trig: Vec<(Vector3, Vector3, Vector3)>,
    /// The block's rows with a non-zero entry (a joint beyond every contact has none: its
    /// torque must be zero, which phase 1 checked), their torques and explicit columns.
    rows: Vec<usize>,
    tau: Vec<Real>,
    lin_a: Vec<Real>,
    y_start: Vec<Real>,
    resid: Vec<Real>,
}

/// The force of a sliding contact per unit `beta`, and its derivative in `phi` over `mu`.
fn slide_dirs(s: &SocData, (c, si): (Real, Real)) -> (Vector3, Vector3, Vector3) {
    let e = s.t1 * c + s.t2 * si;
    let e_perp = s.t2 * c - s.t1 * si;
    (s.n + e * s.mu, e, e_perp)
}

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
        } else {
            add_exact_block(b, ib, dirs, ws, out)?;
        }
    }
    Ok(())
}

/// Block `b` (with Coulomb contacts; `ib` its inner pyramid) added to the outcomes.
fn add_exact_block(
    b: &CoupledBlock,
    ib: &CoupledBlock,
    dirs: &[Wrench],
    ws: &mut LpWorkspace,
    out: &mut [SupportOutcome],
) -> Result<(), Global> {
    load_block(b, &mut ws.exact);
    match fast::feasible_basis_for(ib, &b.tau, ws) {
        Ok(()) => {}
        Err(Global::Infeasible) => {
            if outer_infeasible(b, ib, ws)? {
                return Err(Global::Infeasible);
            }
            // Feasible only between the pyramids: clarabel decides, for every direction.
            return reference_block(b, dirs, out);
        }
        Err(g) => return Err(g),
    }
    let n_inner = ws.fb.cols();
    for (d, o) in dirs.iter().zip(out.iter_mut()) {
        if matches!(o, SupportOutcome::Unbounded { .. }) {
            continue;
        }
        fast::objective(ib, d, &mut ws.c);
        let solved = ws.fb.solve(&ws.c, &mut ws.scratch);
        let part = match solved {
            Solved::Cap => return Err(Global::Trouble(SolverTrouble::MaxIterations)),
            Solved::Unbounded(j) => {
                // The inner pyramid lies in the true cone: its ray is a ray of the SOCP.
                let ray = ws.scratch.ray(n_inner, j).map(|(i, x)| ib.wrench[i] * x).sum();
                Part::Unbounded(ray)
            }
            Solved::Optimal(_) => match certify(b, ib, d, ws) {
                Some(p) => p,
                None => {
                    #[cfg(test)]
                    FALLBACKS.with(|c| c.set(c.get() + 1));
                    reference_part(b, d)?
                }
            },
        };
        match part {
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
                    if acc == Accuracy::Reduced {
                        *accuracy = Accuracy::Reduced;
                    }
                }
            }
            Part::Unbounded(ray) => {
                *o = SupportOutcome::Unbounded {
                    ray,
                    accuracy: Accuracy::Full,
                }
            }
        }
    }
    Ok(())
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
    Unbounded(Wrench),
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
            let edges = ib
                .column_kind
                .iter()
                .filter(|k| **k == ColumnKind::Edge(*j))
                .count();
            let grow = 1.0 / (std::f64::consts::PI / edges.max(3) as Real).cos();
            let w = sd.n + e * (sd.mu * grow);
            let live = s.rows.len();
            for (i, &k) in s.rows.iter().enumerate() {
                s.outer[k * n + col] = s.a[*j * live + i].dot(&w);
            }
        }
    }
    let outer = std::mem::take(&mut s.outer);
    let r = simplex::phase1_into(&outer, &b.tau, n, &mut ws.fb, &mut ws.scratch);
    ws.exact.outer = outer;
    match r {
        Ok(feasible) => Ok(!feasible),
        Err(_) => Err(Global::Trouble(SolverTrouble::MaxIterations)),
    }
}

/// Every direction of block `b` from clarabel (the inner pyramid had no feasible basis).
fn reference_block(b: &CoupledBlock, dirs: &[Wrench], out: &mut [SupportOutcome]) -> Result<(), Global> {
    for (d, o) in dirs.iter().zip(out.iter_mut()) {
        if matches!(o, SupportOutcome::Unbounded { .. }) {
            continue;
        }
        match reference_part(b, d)? {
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
                    if acc == Accuracy::Reduced {
                        *accuracy = Accuracy::Reduced;
                    }
                }
            }
            Part::Unbounded(ray) => {
                *o = SupportOutcome::Unbounded {
                    ray,
                    accuracy: Accuracy::Full,
                }
            }
        }
    }
    Ok(())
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
        Some(SupportOutcome::Unbounded { ray, .. }) => Ok(Part::Unbounded(ray)),
        Some(SupportOutcome::Infeasible) => Err(Global::Trouble(SolverTrouble::Inconsistent)),
        Some(SupportOutcome::SolverTrouble(t)) => Err(Global::Trouble(t)),
        None => Err(Global::Trouble(SolverTrouble::NotRun)),
    }
}

/// The certificate for block `b` in direction `d` from the inner optimum in `ws.scratch`, or
/// `None` when it cannot be completed (then clarabel decides).
fn certify(b: &CoupledBlock, ib: &CoupledBlock, d: &Wrench, ws: &mut LpWorkspace) -> Option<Part> {
    let cols = b.cols();
    let m = ws.exact.rows.len();
    let n_inner = ib.cols();
    let lin = b.soc.first().map_or(cols, |s| s.0);
    let s = &mut ws.exact;
    // Objective pieces: q_c = -W_c^T d, c_j = -w_j . d.
    s.q.clear();
    for sd in &s.soc {
        s.q.push(-Vector3::new(
            b.wrench[sd.first].dot(d),
            b.wrench[sd.first + 1].dot(d),
            b.wrench[sd.first + 2].dot(d),
        ));
    }
    s.c_lin.clear();
    s.c_lin.extend(b.wrench[..lin].iter().map(|w| -w.dot(d)));
    if m == 0 {
        // No live rows: with rows, every torque is zero (phase 1 held it), as for the palm.
        return rowless(b, s, lin);
    }
    // Active set from the inner optimum.
    s.state.clear();
    s.state.resize(s.soc.len(), Soc::Off);
    s.lin.clear();
    s.lin.resize(lin, None);
    s.forces.clear();
    s.forces.resize(s.soc.len(), Vector3::zeros());
    s.edges_at.clear();
    s.edges_at.resize(s.soc.len(), 0);
    for (col, x) in ws.scratch.basic(n_inner) {
        match ib.column_kind[col] {
            ColumnKind::Linear(k) => s.lin[k] = Some(s.lin[k].unwrap_or(0.0) + x),
            ColumnKind::Edge(j) => {
                s.forces[j] += ib.wrench[col].fixed_rows::<3>(0) * x;
                s.edges_at[j] += 1;
            }
        }
    }
    // Initial duals: the inner LP's. A sliding contact starts at the azimuth these duals price
    // best (the true cone's best direction against them), with the inner optimum's normal force.
    if !inner_duals(ib, b.tau.len(), ws) {
        let y_all = ws.fb.duals(&ib.torque_map, b.tau.len(), &ws.c, &ws.scratch);
        let s = &mut ws.exact;
        s.y.clear();
        s.y.extend(s.rows.iter().map(|&k| y_all[k]));
    }
    let s = &mut ws.exact;
    for j in 0..s.soc.len() {
        let f = s.forces[j];
        if s.edges_at[j] == 0 || f.norm() == 0.0 {
            continue;
        }
        let sd = s.soc[j];
        s.state[j] = if s.edges_at[j] >= 3 {
            Soc::Stick(f)
        } else {
            let cs = pricing_azimuth(s, j, m).unwrap_or_else(|| azimuth(f.dot(&sd.t1), f.dot(&sd.t2)));
            Soc::Slide {
                beta: f.dot(&sd.n),
                cs,
            }
        };
    }
    s.y_start.clear();
    s.y_start.extend_from_slice(&s.y);
    // The inner optimum itself is a certificate when its duals are feasible for the true cones
    // (forces at the apex, objectives blind to a contact's free direction): its forces lie in
    // the cones already.
    if let Some(part) = inner_certificate(b, ib, s, m, ws.scratch.basic(n_inner)) {
        return Some(part);
    }
    if let Some(part) = dual_vertex(b, s, m).or_else(|| one_slide(b, s, m)) {
        return Some(part);
    }
    for round in 0..MAX_ROUNDS {
        if !newton(s, m) {
            // Start again from the inner duals, with every contact they price in.
            s.y.copy_from_slice(&s.y_start);
            if round + 1 == MAX_ROUNDS || !price_in(s, m) {
                return None;
            }
            continue;
        }
        match check(b, s, m) {
            Check::Certified(part) => return Some(part),
            Check::Changed => {}
        }
    }
    None
}

/// A square active set (as many active constraints as live rows, none sticking) solved in
/// the dual alone: Newton on `y` for `sigma_n - mu |sigma_t| = 0` at every sliding contact and
/// a zero reduced cost at every active explicit column (each row relative to its terms), then
/// the forces from the `m x m` system `A [f_hat | columns] x = tau`.
fn dual_vertex(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Option<Part> {
    let n_slide = s
        .state
        .iter()
        .filter(|st| matches!(st, Soc::Slide { .. }))
        .count();
    let n_lin = s.lin.iter().flatten().count();
    if n_slide + n_lin != m || s.state.iter().any(|st| matches!(st, Soc::Stick(_))) {
        return None;
    }
    let lin = s.lin.len();
    let mut converged = false;
    for _ in 0..MAX_NEWTON {
        s.jac.clear();
        s.dz.clear();
        let mut err: Real = 0.0;
        for j in 0..lin {
            if s.lin[j].is_none() {
                continue;
            }
            let mut r = s.c_lin[j];
            let mut sc = s.c_lin[j].abs();
            for k in 0..m {
                let a = s.lin_a[k * lin + j];
                r -= a * s.y[k];
                sc += (a * s.y[k]).abs();
                s.jac.push(-a);
            }
            err = err.max(r.abs() / sc.max(Real::MIN_POSITIVE));
            s.dz.push(-r);
        }
        for j in 0..s.soc.len() {
            if !matches!(s.state[j], Soc::Slide { .. }) {
                continue;
            }
            let sd = s.soc[j];
            let sg = sigma(s, j, m, &s.y);
            let sn = sg.dot(&sd.n);
            let st = sg - sd.n * sn;
            let stn = st.norm();
            if stn.is_nan() || stn <= 0.0 {
                return None;
            }
            let fhat = sd.n - st * (sd.mu / stn);
            let g = sn - sd.mu * stn;
            for k in 0..m {
                s.jac.push(-s.a[j * m + k].dot(&fhat));
            }
            err = err.max(g.abs() / sigma_scale(s, j, m, &s.y).max(Real::MIN_POSITIVE));
            s.dz.push(-g);
        }
        if err <= NEWTON_REL {
            converged = true;
            break;
        }
        if !lu_solve(&mut s.jac, &mut s.dz, m, &mut s.piv) {
            return None;
        }
        for k in 0..m {
            s.y[k] += s.dz[k];
        }
    }
    if !converged {
        return None;
    }
    // Forces: A [f_hat | columns] x = tau, columns in the order of the rows above.
    s.jac.clear();
    s.jac.resize(m * m, 0.0);
    let mut col = 0;
    for j in 0..lin {
        if s.lin[j].is_some() {
            for k in 0..m {
                s.jac[k * m + col] = s.lin_a[k * lin + j];
            }
            col += 1;
        }
    }
    for j in 0..s.soc.len() {
        if !matches!(s.state[j], Soc::Slide { .. }) {
            continue;
        }
        let sd = s.soc[j];
        let sg = sigma(s, j, m, &s.y);
        let st = sg - sd.n * sg.dot(&sd.n);
        let e = -st / st.norm();
        let cs = (e.dot(&sd.t1), e.dot(&sd.t2));
        let fhat = slide_dirs(&sd, cs).0;
        for k in 0..m {
            s.jac[k * m + col] = s.a[j * m + k].dot(&fhat);
        }
        s.state[j] = Soc::Slide { beta: 0.0, cs };
        col += 1;
    }
    s.dz.clear();
    s.dz.extend_from_slice(&s.tau);
    if !lu_solve(&mut s.jac, &mut s.dz, m, &mut s.piv) {
        return None;
    }
    let mut col = 0;
    for j in 0..lin {
        if s.lin[j].is_some() {
            s.lin[j] = Some(s.dz[col]);
            col += 1;
        }
    }
    for j in 0..s.soc.len() {
        if let Soc::Slide { cs, .. } = s.state[j] {
            s.state[j] = Soc::Slide { beta: s.dz[col], cs };
            col += 1;
        }
    }
    match check(b, s, m) {
        Check::Certified(part) => Some(part),
        Check::Changed => None,
    }
}

/// The commonest active set in closed form: two live rows and one sliding contact (a planar
/// two-joint finger pushing with one link). `A (n + mu e(phi))` must be parallel to `tau`, a
/// trigonometric equation with two roots; each root gives `beta` and the duals by a 2 x 2
/// solve, and the first that passes the certificate's checks wins.
fn one_slide(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Option<Part> {
    if m != 2 || s.lin.iter().any(Option::is_some) {
        return None;
    }
    let mut active = s.state.iter().enumerate().filter(|(_, st)| **st != Soc::Off);
    let (j, _) = active.next()?;
    if active.next().is_some() || !matches!(s.state[j], Soc::Slide { .. }) {
        return None;
    }
    let sd = s.soc[j];
    let (a0, a1) = (s.a[j * m], s.a[j * m + 1]);
    let (t0, t1) = (s.tau[0], s.tau[1]);
    let map = |v: &Vector3| (a0.dot(v), a1.dot(v));
    let cross = |(x, y): (Real, Real)| x * t1 - y * t0;
    let (p, qv, rv) = (map(&sd.n), map(&(sd.t1 * sd.mu)), map(&(sd.t2 * sd.mu)));
    let (al, bq, br) = (cross(p), cross(qv), cross(rv));
    let rho = bq.hypot(br);
    if rho.is_nan() || rho <= 0.0 || al.abs() > rho {
        return None;
    }
    let psi = br.atan2(bq);
    let w = (-al / rho).clamp(-1.0, 1.0).acos();
    let saved = s.state[j];
    for phi in [psi + w, psi - w] {
        let cs = (phi.cos(), phi.sin());
        let (fhat, e, e_perp) = slide_dirs(&sd, cs);
        let u = map(&fhat);
        let uu = u.0 * u.0 + u.1 * u.1;
        let beta = (u.0 * t0 + u.1 * t1) / uu;
        if !(beta > 0.0 && beta.is_finite()) {
            continue;
        }
        // Duals: sigma . fhat = 0 and sigma . e_perp = 0 with sigma = q - y0 a0 - y1 a1.
        let (m00, m01, r0) = (a0.dot(&fhat), a1.dot(&fhat), s.q[j].dot(&fhat));
        let (m10, m11, r1) = (a0.dot(&e_perp), a1.dot(&e_perp), s.q[j].dot(&e_perp));
        let det = m00 * m11 - m01 * m10;
        let mag = (m00 * m11).abs() + (m01 * m10).abs();
        if det.is_nan() || det.abs() <= 1e-12 * mag {
            continue;
        }
        s.y[0] = (r0 * m11 - m01 * r1) / det;
        s.y[1] = (m00 * r1 - r0 * m10) / det;
        let _ = e;
        s.state[j] = Soc::Slide { beta, cs };
        match check(b, s, m) {
            Check::Certified(part) => return Some(part),
            Check::Changed => {
                s.state.iter_mut().for_each(|st| *st = Soc::Off);
                s.state[j] = saved;
            }
        }
    }
    s.y.copy_from_slice(&s.y_start);
    None
}

/// The duals of the inner optimum on the live rows, `y^T A_B = c_B`, into `ws.exact.y` without
/// allocating: `false` when the basis does not span exactly the live rows (then the simplex's
/// minimum-norm duals are used).
fn inner_duals(ib: &CoupledBlock, m_all: usize, ws: &mut LpWorkspace) -> bool {
    let n_inner = ib.cols();
    let s = &mut ws.exact;
    let m = s.rows.len();
    let mut count = 0;
    s.jac.clear();
    s.jac.resize(m * m, 0.0);
    s.dz.clear();
    for (i, (col, _)) in ws.scratch.basic(n_inner).enumerate() {
        count += 1;
        if i >= m {
            return false;
        }
        for (k, &row) in s.rows.iter().enumerate() {
            s.jac[i * m + k] = ib.torque_map[row * n_inner + col];
        }
        s.dz.push(ws.c[col]);
    }
    let _ = m_all;
    if count != m || !lu_solve(&mut s.jac, &mut s.dz, m, &mut s.piv) {
        return false;
    }
    s.y.clear();
    s.y.extend_from_slice(&s.dz);
    true
}

/// The inner LP's optimum (basic columns `basic`) with the duals in `s.y` as a certificate of
/// the SOCP, when those duals are feasible for every true cone.
fn inner_certificate(
    b: &CoupledBlock,
    ib: &CoupledBlock,
    s: &ExactScratch,
    m: usize,
    basic: impl Iterator<Item = (usize, Real)>,
) -> Option<Part> {
    let lin = s.lin.len();
    let mut viol: Real = 0.0;
    for j in 0..lin {
        let mut r = s.c_lin[j];
        let mut sc = s.c_lin[j].abs();
        for k in 0..m {
            r -= s.lin_a[k * lin + j] * s.y[k];
            sc += (s.lin_a[k * lin + j] * s.y[k]).abs();
        }
        if r < -VERIFY_REL * sc {
            return None;
        }
        viol = viol.max(-r);
    }
    for j in 0..s.soc.len() {
        let sd = &s.soc[j];
        let sg = sigma(s, j, m, &s.y);
        let sn = sg.dot(&sd.n);
        let v = sd.mu * (sg - sd.n * sn).norm() - sn;
        if v > VERIFY_REL * sigma_scale(s, j, m, &s.y) {
            return None;
        }
        viol = viol.max(v);
    }
    let (mut primal, mut scale, mut point, mut f_scale) = (0.0, 0.0, Wrench::zeros(), 0.0 as Real);
    let mut resid = [0.0 as Real; 0].to_vec();
    resid.extend(s.tau.iter().map(|t| -t));
    for (col, x) in basic {
        let c = -ib.wrench[col].dot(&Wrench::zeros()); // placeholder keeps types aligned
        let _ = c;
        let w = ib.wrench[col];
        let f3 = w.fixed_rows::<3>(0) * x;
        f_scale = f_scale.max(f3.norm());
        let cost = match ib.column_kind[col] {
            ColumnKind::Linear(k) => s.c_lin[k] * x,
            ColumnKind::Edge(j) => s.q[j].dot(&f3),
        };
        primal += cost;
        scale += cost.abs();
        point += w * x;
        let tm = &ib.torque_map;
        let n_inner = ib.cols();
        for (i, &k) in s.rows.iter().enumerate() {
            resid[i] += tm[k * n_inner + col] * x;
        }
    }
    let _ = b;
    let dual: Real = s.tau.iter().zip(&s.y).map(|(t, y)| t * y).sum();
    let resid_term: Real = resid.iter().zip(&s.y).map(|(r, y)| (r * y).abs()).sum();
    Some(Part::Bounded {
        value: -primal,
        point,
        scale,
        gap: (primal - dual).abs() + resid_term + viol.max(0.0) * f_scale,
        accuracy: Accuracy::Full,
    })
}

/// The azimuth of the cone surface direction that contact `j` prices best against the current
/// duals (`-sigma_t`), or `None` when `sigma_t` vanishes.
fn pricing_azimuth(s: &ExactScratch, j: usize, m: usize) -> Option<(Real, Real)> {
    let sd = &s.soc[j];
    let sg = sigma(s, j, m, &s.y);
    let st = sg - sd.n * sg.dot(&sd.n);
    let n = st.norm();
    (n > 0.0).then(|| (-st.dot(&sd.t1) / n, -st.dot(&sd.t2) / n))
}

/// `(cos, sin)` of the azimuth of `(x, y)` (`(1, 0)` at the origin).
fn azimuth(x: Real, y: Real) -> (Real, Real) {
    let r = x.hypot(y);
    if r > 0.0 {
        (x / r, y / r)
    } else {
        (1.0, 0.0)
    }
}

/// Every Coulomb contact that is off while its cone holds a direction of negative reduced cost
/// against the current duals starts sliding there; `false` when none does.
fn price_in(s: &mut ExactScratch, m: usize) -> bool {
    let mut changed = false;
    for j in 0..s.soc.len() {
        if s.state[j] != Soc::Off {
            continue;
        }
        let sd = s.soc[j];
        let sg = sigma(s, j, m, &s.y);
        let sn = sg.dot(&sd.n);
        if sn - sd.mu * (sg - sd.n * sn).norm() < -VERIFY_REL * sigma_scale(s, j, m, &s.y) {
            if let Some(cs) = pricing_azimuth(s, j, m) {
                s.state[j] = Soc::Slide { beta: 0.0, cs };
                changed = true;
            }
        }
    }
    changed
}

/// A block without torque rows (the palm): each contact alone, in closed form.
fn rowless(b: &CoupledBlock, s: &ExactScratch, lin: usize) -> Option<Part> {
    let _ = b;
    // The inner LP was bounded, so every explicit column has a non-negative cost; the optimum
    // is 0 unless a Coulomb cone holds a direction of negative cost.
    debug_assert!(s.c_lin.len() == lin);
    for (sd, q) in s.soc.iter().zip(&s.q) {
        let qn = q.dot(&sd.n);
        let qt = q - sd.n * qn;
        let tol = VERIFY_REL * q.norm();
        if qn - sd.mu * qt.norm() < -tol {
            let e = -qt / qt.norm();
            let f = sd.n + e * sd.mu;
            let ray: Wrench = (0..3).map(|i| b.wrench[sd.first + i] * f[i]).sum();
            return Some(Part::Unbounded(ray));
        }
    }
    Some(Part::Bounded {
        value: 0.0,
        point: Wrench::zeros(),
        scale: 0.0,
        gap: 0.0,
        accuracy: Accuracy::Full,
    })
}

/// `sigma_c = q_c - A_c^T y`.
fn sigma(s: &ExactScratch, j: usize, m: usize, y: &[Real]) -> Vector3 {
    let mut sg = s.q[j];
    for (a, yk) in s.a[j * m..(j + 1) * m].iter().zip(y) {
        sg -= a * *yk;
    }
    sg
}

/// The magnitude of the terms of `sigma_c` (for relative tests).
fn sigma_scale(s: &ExactScratch, j: usize, m: usize, y: &[Real]) -> Real {
    s.q[j].norm() + (0..m).map(|k| s.a[j * m + k].norm() * y[k].abs()).sum::<Real>()
}

/// Packs the active set into the Newton unknowns `z = [y | x_active | (beta, phi) | f]`.
fn pack(s: &mut ExactScratch, m: usize) {
    s.z.clear();
    s.z.extend_from_slice(&s.y[..m]);
    s.z.extend(s.lin.iter().flatten());
    for st in &s.state {
        match st {
            Soc::Off => {}
            Soc::Slide { beta, cs } => s.z.extend([*beta, cs.1.atan2(cs.0)]),
            Soc::Stick(f) => s.z.extend(f.iter()),
        }
    }
}

/// Unpacks `z` into the active set.
fn unpack(s: &mut ExactScratch, m: usize, z: &[Real]) {
    s.y[..m].copy_from_slice(&z[..m]);
    let mut i = m;
    for x in s.lin.iter_mut().flatten() {
        *x = z[i];
        i += 1;
    }
    for st in &mut s.state {
        match st {
            Soc::Off => {}
            Soc::Slide { beta, cs } => {
                *beta = z[i];
                *cs = (z[i + 1].cos(), z[i + 1].sin());
                i += 2;
            }
            Soc::Stick(f) => {
                *f = Vector3::new(z[i], z[i + 1], z[i + 2]);
                i += 3;
            }
        }
    }
}

/// The KKT residual at the current active set into `s.res` (with the magnitude of each row's
/// terms in `s.res_scale`); with `jac`, the Jacobian too (row-major, `N x N`).
fn residual(s: &mut ExactScratch, m: usize, jac: bool) {
    let n_z = s.z.len();
    let ExactScratch {
        soc,
        a,
        q,
        c_lin,
        state,
        lin,
        y,
        res,
        res_scale,
        jac: jm,
        tau,
        lin_a,
        trig,
        ..
    } = s;
    trig.clear();
    trig.extend(state.iter().zip(soc.iter()).map(|(st, sd)| match st {
        Soc::Slide { cs, .. } => slide_dirs(sd, *cs),
        _ => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
    }));
    let s_lin_a = &lin_a[..];
    let n_lin = lin.len();
    res.clear();
    res_scale.clear();
    res.extend(tau.iter().map(|t| -t));
    res_scale.extend(tau.iter().map(|t| t.abs()));
    if jac {
        jm.clear();
        jm.resize(n_z * n_z, 0.0);
    }
    // Primal rows: sum_j A_kj x_j + sum_c a_ck . f_c - tau_k.
    let mut col = m;
    for (j, x) in lin.iter().enumerate() {
        if let Some(x) = x {
            for k in 0..m {
                let akj = s_lin_a[k * n_lin + j];
                res[k] += akj * x;
                res_scale[k] += (akj * x).abs();
                if jac {
                    jm[k * n_z + col] = akj;
                }
            }
            col += 1;
        }
    }
    for (j, st) in state.iter().enumerate() {
        let sd = &soc[j];
        match st {
            Soc::Off => {}
            Soc::Slide { beta, .. } => {
                let (fhat, _, e_perp) = trig[j];
                for k in 0..m {
                    let ak = a[j * m + k];
                    res[k] += ak.dot(&fhat) * beta;
                    res_scale[k] += ak.norm() * fhat.norm() * beta.abs();
                    if jac {
                        jm[k * n_z + col] = ak.dot(&fhat);
                        jm[k * n_z + col + 1] = ak.dot(&e_perp) * sd.mu * beta;
                    }
                }
                col += 2;
            }
            Soc::Stick(f) => {
                for k in 0..m {
                    let ak = a[j * m + k];
                    res[k] += ak.dot(f);
                    res_scale[k] += ak.norm() * f.norm();
                    if jac {
                        for i in 0..3 {
                            jm[k * n_z + col + i] = ak[i];
                        }
                    }
                }
                col += 3;
            }
        }
    }
    // Dual rows.
    let mut row = m;
    let mut col = m + lin.iter().flatten().count();
    let _ = col;
    for (j, x) in lin.iter().enumerate() {
        if x.is_some() {
            let mut r = c_lin[j];
            let mut sc = c_lin[j].abs();
            for k in 0..m {
                let akj = s_lin_a[k * n_lin + j];
                r -= akj * y[k];
                sc += (akj * y[k]).abs();
                if jac {
                    jm[row * n_z + k] = -akj;
                }
            }
            res.push(r);
            res_scale.push(sc);
            row += 1;
        }
    }
    col = m + lin.iter().flatten().count();
    for (j, st) in state.iter().enumerate() {
        let sd = &soc[j];
        if *st == Soc::Off {
            continue;
        }
        let mut sg = q[j];
        let mut sc = q[j].norm();
        for k in 0..m {
            sg -= a[j * m + k] * y[k];
            sc += a[j * m + k].norm() * y[k].abs();
        }
        match st {
            Soc::Off => {}
            Soc::Slide { .. } => {
                let (fhat, e, e_perp) = trig[j];
                res.push(sg.dot(&fhat));
                res.push(sg.dot(&e_perp));
                res_scale.push(sc * fhat.norm());
                res_scale.push(sc);
                if jac {
                    for k in 0..m {
                        let ak = a[j * m + k];
                        jm[row * n_z + k] = -ak.dot(&fhat);
                        jm[(row + 1) * n_z + k] = -ak.dot(&e_perp);
                    }
                    jm[row * n_z + col + 1] = sd.mu * sg.dot(&e_perp);
                    jm[(row + 1) * n_z + col + 1] = -sg.dot(&e);
                }
                row += 2;
                col += 2;
            }
            Soc::Stick(_) => {
                for i in 0..3 {
                    res.push(sg[i]);
                    res_scale.push(sc);
                    if jac {
                        for k in 0..m {
                            jm[(row + i) * n_z + k] = -a[j * m + k][i];
                        }
                    }
                }
                row += 3;
                col += 3;
            }
        }
    }
    debug_assert_eq!(res.len(), n_z);
}

/// The largest residual relative to its row's magnitude.
fn rel_residual(s: &ExactScratch) -> Real {
    s.res
        .iter()
        .zip(&s.res_scale)
        .map(|(r, sc)| r.abs() / sc.max(Real::MIN_POSITIVE))
        .fold(0.0, Real::max)
}

/// The merit of a Newton point: the sum of squared relative residuals.
fn merit(s: &ExactScratch) -> Real {
    s.res
        .iter()
        .zip(&s.res_scale)
        .map(|(r, sc)| (r / sc.max(Real::MIN_POSITIVE)).powi(2))
        .sum()
}

/// Newton's method on the KKT system of the current active set, from the current point.
/// `false` when it does not converge (a singular system, no progress).
fn newton(s: &mut ExactScratch, m: usize) -> bool {
    pack(s, m);
    let n_z = s.z.len();
    residual(s, m, true);
    let mut err = rel_residual(s);
    let mut mer = merit(s);
    for _ in 0..MAX_NEWTON {
        if err <= NEWTON_REL {
            return true;
        }
        // Solve J dz = -res with each row equilibrated (partial pivoting is then unit-free).
        s.dz.clear();
        s.dz.extend(s.res.iter().map(|r| -r));
        if !lu_solve(&mut s.jac, &mut s.dz, n_z, &mut s.piv) {
            return err <= ACCEPT_REL;
        }
        s.z_start.clear();
        s.z_start.extend_from_slice(&s.z);
        let mut t = 1.0;
        let mut improved = false;
        for halving in 0..20 {
            s.z.clear();
            s.z.extend(s.z_start.iter().zip(&s.dz).map(|(z, d)| z + t * d));
            let z = std::mem::take(&mut s.z);
            unpack(s, m, &z);
            s.z = z;
            residual(s, m, false);
            let (e, me) = (rel_residual(s), merit(s));
            if me < mer || e <= NEWTON_REL {
                err = e;
                mer = me;
                improved = true;
                break;
            }
            // At the rounding floor a full step cannot improve: accept where we are.
            if halving == 0 && err <= ACCEPT_REL {
                break;
            }
            t *= 0.5;
        }
        if !improved {
            let z = std::mem::take(&mut s.z_start);
            unpack(s, m, &z);
            s.z.clear();
            s.z.extend_from_slice(&z);
            s.z_start = z;
            return err <= ACCEPT_REL;
        }
        residual(s, m, true);
    }
    err <= ACCEPT_REL
}

/// Gaussian elimination with partial pivoting on a row-equilibrated copy: solves `a x = rhs`
/// in place (`rhs` becomes `x`); `false` for a singular matrix.
fn lu_solve(a: &mut [Real], rhs: &mut [Real], n: usize, piv: &mut Vec<usize>) -> bool {
    if n == 1 {
        rhs[0] /= a[0];
        return a[0] != 0.0 && rhs[0].is_finite();
    }
    if n == 2 {
        // Cramer's rule, refused below a relative determinant of 1e-14 (as the pivot test).
        let (p, q, r, t) = (a[0], a[1], a[2], a[3]);
        let det = p * t - q * r;
        let mag = (p * t).abs().max((q * r).abs());
        if det.is_nan() || det.abs() <= 1e-14 * mag {
            return false;
        }
        let (b0, b1) = (rhs[0], rhs[1]);
        rhs[0] = (b0 * t - q * b1) / det;
        rhs[1] = (p * b1 - r * b0) / det;
        return rhs.iter().all(|v| v.is_finite());
    }
    for i in 0..n {
        let r = a[i * n..(i + 1) * n]
            .iter()
            .fold(0.0, |s: Real, v| s.max(v.abs()));
        if !(r > 0.0 && r.is_finite()) {
            return false;
        }
        a[i * n..(i + 1) * n].iter_mut().for_each(|v| *v /= r);
        rhs[i] /= r;
    }
    piv.clear();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .unwrap_or(k);
        if a[p * n + k].abs() < 1e-14 {
            return false;
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            rhs.swap(k, p);
        }
        piv.push(p);
        for i in k + 1..n {
            let f = a[i * n + k] / a[k * n + k];
            if f != 0.0 {
                for j in k..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                rhs[i] -= f * rhs[k];
            }
        }
    }
    for k in (0..n).rev() {
        let mut v = rhs[k];
        for j in k + 1..n {
            v -= a[k * n + j] * rhs[j];
        }
        rhs[k] = v / a[k * n + k];
    }
    rhs.iter().all(|v| v.is_finite())
}

enum Check {
    Certified(Part),
    Changed,
}

/// Checks the Newton point as a certificate; on failure corrects the active set.
fn check(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Check {
    let lin = s.lin.len();
    // The forces, and the scale of forces for the sign tests.
    let mut f_scale: Real = 0.0;
    for x in s.lin.iter().flatten() {
        f_scale = f_scale.max(x.abs());
    }
    for (j, st) in s.state.iter().enumerate() {
        let f = force(&s.soc[j], st);
        f_scale = f_scale.max(f.norm());
    }
    let f_tol = VERIFY_REL * f_scale;
    let mut changed = false;
    for j in 0..lin {
        let mut r = s.c_lin[j];
        let mut sc = s.c_lin[j].abs();
        for k in 0..m {
            let akj = s.lin_a[k * lin + j];
            r -= akj * s.y[k];
            sc += (akj * s.y[k]).abs();
        }
        match s.lin[j] {
            Some(x) if x < -f_tol => {
                s.lin[j] = None;
                changed = true;
            }
            None if r < -VERIFY_REL * sc => {
                s.lin[j] = Some(0.0);
                changed = true;
            }
            _ => {}
        }
    }
    for j in 0..s.soc.len() {
        let sd = s.soc[j];
        let sg = sigma(s, j, m, &s.y);
        let sc = sigma_scale(s, j, m, &s.y);
        let sn = sg.dot(&sd.n);
        let st_vec = sg - sd.n * sn;
        match s.state[j] {
            Soc::Off => {
                if sn - sd.mu * st_vec.norm() < -VERIFY_REL * sc {
                    let e = -st_vec / st_vec.norm().max(Real::MIN_POSITIVE);
                    s.state[j] = Soc::Slide {
                        beta: 0.0,
                        cs: (e.dot(&sd.t1), e.dot(&sd.t2)),
                    };
                    changed = true;
                }
            }
            Soc::Slide { beta, cs } => {
                let (fhat, e, _) = slide_dirs(&sd, cs);
                if beta < -f_tol {
                    s.state[j] = Soc::Off;
                    changed = true;
                } else if sg.dot(&e) > VERIFY_REL * sc {
                    // The dual lies on the wrong side (Newton found the azimuth that prices
                    // worst): restart at the one it prices best.
                    let _ = fhat;
                    let cs = pricing_azimuth(s, j, m).unwrap_or((-cs.0, -cs.1));
                    s.state[j] = Soc::Slide { beta, cs };
                    changed = true;
                }
            }
            Soc::Stick(f) => {
                let fnrm = f.dot(&sd.n);
                let ft = (f - sd.n * fnrm).norm();
                if sd.mu * fnrm - ft < -VERIFY_REL * f.norm() {
                    s.state[j] = Soc::Slide {
                        beta: fnrm.max(0.0),
                        cs: azimuth(f.dot(&sd.t1), f.dot(&sd.t2)),
                    };
                    changed = true;
                }
            }
        }
    }
    if changed {
        return Check::Changed;
    }
    // Certified: clamp to the cones, then the primal and dual values with their residuals.
    let mut primal = 0.0;
    let mut scale = 0.0;
    let mut point = Wrench::zeros();
    let mut viol_dual = 0.0;
    let mut resid = std::mem::take(&mut s.resid);
    resid.clear();
    resid.extend(s.tau.iter().map(|t| -t));
    for j in 0..lin {
        if let Some(x) = s.lin[j] {
            let x = x.max(0.0);
            primal += s.c_lin[j] * x;
            scale += (s.c_lin[j] * x).abs();
            point += b.wrench[j] * x;
            for (k, r) in resid.iter_mut().enumerate() {
                *r += s.lin_a[k * lin + j] * x;
            }
        }
    }
    for j in 0..s.soc.len() {
        let sd = s.soc[j];
        let f = force(&sd, &s.state[j]);
        let sg = sigma(s, j, m, &s.y);
        let sn = sg.dot(&sd.n);
        let v = (sd.mu * (sg - sd.n * sn).norm() - sn).max(0.0);
        viol_dual += v * f_scale;
        primal += s.q[j].dot(&f);
        scale += (0..3).map(|i| (s.q[j][i] * f[i]).abs()).sum::<Real>();
        for i in 0..3 {
            point += b.wrench[sd.first + i] * f[i];
        }
        for (k, r) in resid.iter_mut().enumerate() {
            *r += s.a[j * m + k].dot(&f);
        }
    }
    let dual: Real = s.tau.iter().zip(&s.y).map(|(t, y)| t * y).sum();
    let resid_term: Real = resid.iter().zip(&s.y).map(|(r, y)| (r * y).abs()).sum();
    s.resid = resid;
    let gap = (primal - dual).abs() + resid_term + viol_dual;
    Check::Certified(Part::Bounded {
        value: -primal,
        point,
        scale,
        gap,
        accuracy: Accuracy::Full,
    })
}

/// The force of a Coulomb contact in the active set (sliding forces clamped to `beta >= 0`).
fn force(sd: &SocData, st: &Soc) -> Vector3 {
    match st {
        Soc::Off => Vector3::zeros(),
        Soc::Slide { beta, cs } => slide_dirs(sd, *cs).0 * beta.max(0.0),
        Soc::Stick(f) => *f,
    }
}

#[cfg(test)]
mod tests {
    use super::FALLBACKS;
    use crate::friction::{ConeKind, FrictionModel};
    use crate::geometry::{envelop, EnvelopOptions, Envelopment};
    use crate::grasp::{Contact, FingerState, GraspState, PalmContact};
    use crate::kinematics::Joint;
    use crate::math::{Point3, Real, Vector3};
    use crate::wrench::{Axis, Method, Phi, PhiOutcome};

    /// One link on a z joint at the origin, touching at `(0.25, 0, 0)` with normal `y`: the
    /// torque 0.5 N m needs `f_y = 2` N, and the exact cone gives `|f_t| <= 2 mu` around it.
    fn lever(mu: Real) -> GraspState {
        GraspState {
            actuators: vec![],
            fingers: vec![FingerState {
                joints: vec![Joint::new(Point3::origin(), Vector3::z_axis())],
                torques: vec![0.5],
                contacts: vec![Contact::new(0, Point3::new(0.25, 0.0, 0.0), Vector3::y_axis())],
            }],
            palm: vec![],
            friction: FrictionModel::try_new(mu, 8, ConeKind::Exact).unwrap(),
            weight: Vector3::new(0.0, 0.0, -1.0),
            center_of_gravity: Point3::origin(),
        }
    }

    fn fallbacks() -> usize {
        FALLBACKS.with(std::cell::Cell::get)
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
        assert!(e.gap <= 1e-14, "gap {}", e.gap);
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
            for k in 0..6 {
                for (p, q) in [(&ea.min[k], &eb.min[k]), (&ea.max[k], &eb.max[k])] {
                    let (p, q) = (p.finite().unwrap(), q.finite().unwrap());
                    assert!((p - q).abs() <= 1e-7 * (1.0 + q.abs()), "{k}: {p} vs {q}");
                }
            }
            assert!(ea.gap <= 1e-12, "gap {}", ea.gap);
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
