//! The certificate of one block and direction: the active set from the inner optimum, the
//! dual-vertex and closed-form solves, and the checks that make a primal-dual pair a bound.

use super::kkt::{lu_solve, newton};
use super::scratch::{slide_dirs, ExactScratch, Soc, SocData};
use super::{Part, MAX_NEWTON, MAX_ROUNDS, NEWTON_REL, VERIFY_REL};
use crate::math::{Real, Vector3, Wrench};
use crate::wrench::assemble::{ColumnKind, CoupledBlock};
use crate::wrench::outcome::Accuracy;
use crate::wrench::verify::Enclosure;
use crate::wrench::workspace::LpWorkspace;

/// The certificate for block `b` in direction `d` from the inner optimum in `ws.scratch`, or
/// `None` when it cannot be completed (then clarabel decides).
pub(super) fn certify(b: &CoupledBlock, ib: &CoupledBlock, d: &Wrench, ws: &mut LpWorkspace) -> Option<Part> {
    let m = ws.exact.rows.len();
    let n_inner = ib.cols();
    let lin = b.soc.first().map_or(b.cols(), |s| s.0);
    objective_pieces(b, d, lin, &mut ws.exact);
    if m == 0 {
        // No live rows: with rows, every torque is zero (phase 1 held it), as for the palm.
        return rowless(b, &ws.exact);
    }
    active_set_from_inner(ib, lin, ws.scratch.basic(n_inner), &mut ws.exact);
    // Initial duals: the inner LP's.
    if !inner_duals(ib, ws) {
        let y_all = ws.fb.duals(&ib.torque_map, b.tau.len(), &ws.c, &ws.scratch);
        let s = &mut ws.exact;
        s.y.clear();
        s.y.extend(s.rows.iter().map(|&k| y_all[k]));
    }
    let s = &mut ws.exact;
    initial_states(s, m);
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
    corrected(b, s, m)
}

/// The objective pieces of direction `d`: `q_c = -W_c^T d` per Coulomb contact and
/// `c_j = -w_j . d` per explicit column (the first `lin`).
pub(super) fn objective_pieces(b: &CoupledBlock, d: &Wrench, lin: usize, s: &mut ExactScratch) {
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
}

/// The active set of the inner optimum (its basic columns `basic`): explicit columns with their
/// values, and per Coulomb contact the force its edges sum to and how many edges carry it.
fn active_set_from_inner(
    ib: &CoupledBlock,
    lin: usize,
    basic: impl Iterator<Item = (usize, Real)>,
    s: &mut ExactScratch,
) {
    s.state.clear();
    s.state.resize(s.soc.len(), Soc::Off);
    s.lin.clear();
    s.lin.resize(lin, None);
    s.forces.clear();
    s.forces.resize(s.soc.len(), Vector3::zeros());
    s.edges_at.clear();
    s.edges_at.resize(s.soc.len(), 0);
    for (col, x) in basic {
        match ib.column_kind[col] {
            ColumnKind::Linear(k) | ColumnKind::Reaction(k) => s.lin[k] = Some(s.lin[k].unwrap_or(0.0) + x),
            ColumnKind::Edge(j) => {
                s.forces[j] += ib.wrench[col].fixed_rows::<3>(0) * x;
                s.edges_at[j] += 1;
            }
        }
    }
}

/// Each loaded contact's state: sticking on three edges or more, else sliding at the azimuth
/// the duals price best (the true cone's best direction against them), with the inner
/// optimum's normal force.
fn initial_states(s: &mut ExactScratch, m: usize) {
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
}

/// Newton on the KKT system and active-set corrections, [`MAX_ROUNDS`] times at most.
fn corrected(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Option<Part> {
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
pub(super) fn dual_vertex(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Option<Part> {
    let n_slide = s
        .state
        .iter()
        .filter(|st| matches!(st, Soc::Slide { .. }))
        .count();
    let n_lin = s.lin.iter().flatten().count();
    if n_slide + n_lin != m || s.state.iter().any(|st| matches!(st, Soc::Stick(_))) {
        return None;
    }
    if !dual_newton(s, m) || !vertex_forces(s, m) {
        return None;
    }
    match check(b, s, m) {
        Check::Certified(part) => Some(part),
        Check::Changed => None,
    }
}

/// Newton on the duals `y` of a square active set (as [`dual_vertex`] says); `false`
/// when it fails or does not converge.
fn dual_newton(s: &mut ExactScratch, m: usize) -> bool {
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
            let (r, sc) = lin_reduced_cost(s, j, m);
            s.jac.extend((0..m).map(|k| -s.lin_a[k * lin + j]));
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
                return false;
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
            return false;
        }
        for k in 0..m {
            s.y[k] += s.dz[k];
        }
    }
    converged
}

/// The forces of a square active set at its converged duals: `A [f_hat | columns] x = tau`,
/// each sliding contact at the azimuth its dual gives; `false` when the system is singular.
fn vertex_forces(s: &mut ExactScratch, m: usize) -> bool {
    let lin = s.lin.len();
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
        return false;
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
    true
}

/// The commonest active set in closed form: two live rows and one sliding contact (a planar
/// two-joint finger pushing with one link). `A (n + mu e(phi))` must be parallel to `tau`, a
/// trigonometric equation with two roots; each root gives `beta` and the duals by a 2 x 2
/// solve, and the first that passes the certificate's checks wins.
pub(super) fn one_slide(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Option<Part> {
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
        let (fhat, _, e_perp) = slide_dirs(&sd, cs);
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
pub(super) fn inner_duals(ib: &CoupledBlock, ws: &mut LpWorkspace) -> bool {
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
    if count != m || !lu_solve(&mut s.jac, &mut s.dz, m, &mut s.piv) {
        return false;
    }
    s.y.clear();
    s.y.extend_from_slice(&s.dz);
    true
}

/// A primal point's objective, the magnitude of its terms, its wrench and its torque residual
/// `A x - tau`, accumulated term by term; with the duals, the bound it certifies.
struct Primal {
    primal: Real,
    scale: Real,
    point: Wrench,
    resid: Vec<Real>,
}

impl Primal {
    /// An empty point against `tau` (the residual starts at `-tau`), reusing `resid`.
    fn new(tau: &[Real], mut resid: Vec<Real>) -> Self {
        resid.clear();
        resid.extend(tau.iter().map(|t| -t));
        Self {
            primal: 0.0,
            scale: 0.0,
            point: Wrench::zeros(),
            resid,
        }
    }

    /// Adds an objective term and the magnitude it counts for.
    fn cost(&mut self, c: Real, magnitude: Real) {
        self.primal += c;
        self.scale += magnitude;
    }

    /// The bound with the duals `y`: the value `-primal`, and as its error the proven bound of
    /// `enclosure` (`None`: the proof did not close, the value is [`Accuracy::Unproven`] and
    /// its error the estimate below). The estimate is the duality gap, the residual priced by
    /// `|y|`, and `violation` (the duals' distance from their cones times the force scale).
    /// The residual's storage is handed back.
    fn part(
        self,
        tau: &[Real],
        y: &[Real],
        violation: Real,
        enclosure: Option<Enclosure>,
    ) -> (Part, Vec<Real>) {
        let (gap, accuracy) = match enclosure {
            Some(enc) => (enc.gap_to(self.primal), Accuracy::Full),
            None => {
                let dual: Real = tau.iter().zip(y).map(|(t, y)| t * y).sum();
                let resid_term: Real = self.resid.iter().zip(y).map(|(r, y)| (r * y).abs()).sum();
                (
                    (self.primal - dual).abs() + resid_term + violation,
                    Accuracy::Unproven,
                )
            }
        };
        let part = Part::Bounded {
            value: -self.primal,
            point: self.point,
            scale: self.scale,
            gap,
            accuracy,
        };
        (part, self.resid)
    }
}

/// The proven enclosure of block `b`'s optimum at the point `forces`, `lin` (per Coulomb
/// contact and explicit column) and the duals in `s.y`, or `None`.
pub(super) fn enclosure(
    b: &CoupledBlock,
    s: &mut ExactScratch,
    m: usize,
    point: impl FnOnce(&ExactScratch, &mut Vec<Vector3>, &mut Vec<Real>),
) -> Option<Enclosure> {
    // A row no column reaches holds only when its torque is exactly zero.
    let live = |k: usize| s.rows.binary_search(&k).is_ok();
    if b.tau.iter().enumerate().any(|(k, t)| !live(k) && *t != 0.0) {
        return None;
    }
    let mut e = std::mem::take(&mut s.enc);
    e.f.clear();
    e.x.clear();
    point(s, &mut e.f, &mut e.x);
    let out = super::enclose::enclose(s, m, &mut e);
    s.enc = e;
    out
}

/// The inner LP's optimum (basic columns `basic`) with the duals in `s.y` as a certificate of
/// the SOCP, when those duals are feasible for every true cone.
pub(super) fn inner_certificate(
    b: &CoupledBlock,
    ib: &CoupledBlock,
    s: &mut ExactScratch,
    m: usize,
    basic: impl Iterator<Item = (usize, Real)>,
) -> Option<Part> {
    let lin = s.lin.len();
    let mut viol: Real = 0.0;
    for j in 0..lin {
        let (r, sc) = lin_reduced_cost(s, j, m);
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
    let mut f_scale: Real = 0.0;
    let mut p = Primal::new(&s.tau, Vec::with_capacity(s.tau.len()));
    let (tm, n_inner) = (&ib.torque_map, ib.cols());
    for (col, x) in basic {
        let w = ib.wrench[col];
        let f3 = w.fixed_rows::<3>(0) * x;
        f_scale = f_scale.max(f3.norm());
        let cost = match ib.column_kind[col] {
            ColumnKind::Linear(k) | ColumnKind::Reaction(k) => s.c_lin[k] * x,
            ColumnKind::Edge(j) => s.q[j].dot(&f3),
        };
        p.cost(cost, cost.abs());
        p.point += w * x;
        for (i, &k) in s.rows.iter().enumerate() {
            p.resid[i] += tm[k * n_inner + col] * x;
        }
    }
    let enc = enclosure(b, s, m, |s, f, x| {
        f.extend_from_slice(&s.forces);
        x.extend(s.lin.iter().map(|x| x.unwrap_or(0.0)));
    });
    Some(p.part(&s.tau, &s.y, viol.max(0.0) * f_scale, enc).0)
}

/// The azimuth of the cone surface direction that contact `j` prices best against the current
/// duals (`-sigma_t`), or `None` when `sigma_t` vanishes.
pub(super) fn pricing_azimuth(s: &ExactScratch, j: usize, m: usize) -> Option<(Real, Real)> {
    let sd = &s.soc[j];
    let sg = sigma(s, j, m, &s.y);
    let st = sg - sd.n * sg.dot(&sd.n);
    let n = st.norm();
    (n > 0.0).then(|| (-st.dot(&sd.t1) / n, -st.dot(&sd.t2) / n))
}

/// `(cos, sin)` of the azimuth of `(x, y)` (`(1, 0)` at the origin).
pub(super) fn azimuth(x: Real, y: Real) -> (Real, Real) {
    let r = x.hypot(y);
    if r > 0.0 {
        (x / r, y / r)
    } else {
        (1.0, 0.0)
    }
}

/// Every Coulomb contact that is off while its cone holds a direction of negative reduced cost
/// against the current duals starts sliding there; `false` when none does.
pub(super) fn price_in(s: &mut ExactScratch, m: usize) -> bool {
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

/// A block without torque rows (the palm): each contact alone, in closed form. The optimum is
/// 0 (at no force) when every cone's `q_c` lies in its dual cone, proven with its rounding
/// ([`super::enclose::dual_cone_holds`]); it is unbounded when some `q_c` is outside by more
/// than [`VERIFY_REL`] (the ray `(1 + eta) n + mu e` inside the cone then still descends); in
/// between the value 0 is [`Accuracy::Unproven`].
pub(super) fn rowless(b: &CoupledBlock, s: &ExactScratch) -> Option<Part> {
    // The inner LP was bounded, so every explicit column has a non-negative cost.
    let mut accuracy = Accuracy::Full;
    for (sd, q) in s.soc.iter().zip(&s.q) {
        let qn = q.dot(&sd.n);
        let qt = q - sd.n * qn;
        let tol = VERIFY_REL * q.norm();
        if qn - sd.mu * qt.norm() < -tol {
            let e = -qt / qt.norm();
            let f = sd.n + e * sd.mu;
            let ray: Wrench = (0..3).map(|i| b.wrench[sd.first + i] * f[i]).sum();
            return Some(Part::Unbounded(ray, Accuracy::Full));
        }
        if !super::enclose::dual_cone_holds(q, &sd.n, sd.mu) {
            accuracy = Accuracy::Unproven;
        }
    }
    Some(Part::Bounded {
        value: 0.0,
        point: Wrench::zeros(),
        scale: 0.0,
        gap: 0.0,
        accuracy,
    })
}

/// `sigma_c = q_c - A_c^T y`.
pub(super) fn sigma(s: &ExactScratch, j: usize, m: usize, y: &[Real]) -> Vector3 {
    let mut sg = s.q[j];
    for (a, yk) in s.a[j * m..(j + 1) * m].iter().zip(y) {
        sg -= a * *yk;
    }
    sg
}

/// The reduced cost of explicit column `j` at the dual point `s.y`, and the magnitude of its
/// terms (for relative tests).
pub(super) fn lin_reduced_cost(s: &ExactScratch, j: usize, m: usize) -> (Real, Real) {
    let lin = s.lin.len();
    let mut r = s.c_lin[j];
    let mut sc = s.c_lin[j].abs();
    for k in 0..m {
        let a = s.lin_a[k * lin + j];
        r -= a * s.y[k];
        sc += (a * s.y[k]).abs();
    }
    (r, sc)
}

/// The magnitude of the terms of `sigma_c` (for relative tests).
pub(super) fn sigma_scale(s: &ExactScratch, j: usize, m: usize, y: &[Real]) -> Real {
    s.q[j].norm() + (0..m).map(|k| s.a[j * m + k].norm() * y[k].abs()).sum::<Real>()
}

pub(super) enum Check {
    Certified(Part),
    Changed,
}

/// Checks the Newton point as a certificate; on failure corrects the active set.
pub(super) fn check(b: &CoupledBlock, s: &mut ExactScratch, m: usize) -> Check {
    // The scale of forces for the sign tests.
    let mut f_scale: Real = 0.0;
    for x in s.lin.iter().flatten() {
        f_scale = f_scale.max(x.abs());
    }
    for (j, st) in s.state.iter().enumerate() {
        f_scale = f_scale.max(force(&s.soc[j], st).norm());
    }
    let f_tol = VERIFY_REL * f_scale;
    // Both corrections always run (every change is made before the next Newton).
    let lin_changed = correct_columns(s, m, f_tol);
    if correct_contacts(s, m, f_tol) || lin_changed {
        return Check::Changed;
    }
    Check::Certified(certified(b, s, m, f_scale))
}

/// Explicit columns: a negative one leaves the active set, an inactive one of negative reduced
/// cost enters it; `true` when the set changed.
fn correct_columns(s: &mut ExactScratch, m: usize, f_tol: Real) -> bool {
    let mut changed = false;
    for j in 0..s.lin.len() {
        let (r, sc) = lin_reduced_cost(s, j, m);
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
    changed
}

/// Coulomb contacts: an off contact its cone prices in starts sliding, a sliding one with a
/// negative force stops or turns to the azimuth its dual prices best, a sticking one outside
/// its cone slides; `true` when the set changed.
fn correct_contacts(s: &mut ExactScratch, m: usize, f_tol: Real) -> bool {
    let mut changed = false;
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
                let (_, e, _) = slide_dirs(&sd, cs);
                if beta < -f_tol {
                    s.state[j] = Soc::Off;
                    changed = true;
                } else if sg.dot(&e) > VERIFY_REL * sc {
                    // The dual lies on the wrong side (Newton found the azimuth that prices
                    // worst): restart at the one it prices best.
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
    changed
}

/// The certified bound of an unchanged active set: the forces clamped to the cones, then the
/// primal and dual values with their residuals.
fn certified(b: &CoupledBlock, s: &mut ExactScratch, m: usize, f_scale: Real) -> Part {
    let lin = s.lin.len();
    let mut viol_dual = 0.0;
    let mut p = Primal::new(&s.tau, std::mem::take(&mut s.resid));
    for j in 0..lin {
        if let Some(x) = s.lin[j] {
            let x = x.max(0.0);
            p.cost(s.c_lin[j] * x, (s.c_lin[j] * x).abs());
            p.point += b.wrench[j] * x;
            for (k, r) in p.resid.iter_mut().enumerate() {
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
        p.cost(
            s.q[j].dot(&f),
            (0..3).map(|i| (s.q[j][i] * f[i]).abs()).sum::<Real>(),
        );
        for i in 0..3 {
            p.point += b.wrench[sd.first + i] * f[i];
        }
        for (k, r) in p.resid.iter_mut().enumerate() {
            *r += s.a[j * m + k].dot(&f);
        }
    }
    let enc = enclosure(b, s, m, |s, f, x| {
        f.extend((0..s.soc.len()).map(|j| force(&s.soc[j], &s.state[j])));
        x.extend(s.lin.iter().map(|x| x.map_or(0.0, |v| v.max(0.0))));
    });
    let (part, resid) = p.part(&s.tau, &s.y, viol_dual, enc);
    s.resid = resid;
    part
}

/// The force of a Coulomb contact in the active set (sliding forces clamped to `beta >= 0`).
pub(super) fn force(sd: &SocData, st: &Soc) -> Vector3 {
    match st {
        Soc::Off => Vector3::zeros(),
        Soc::Slide { beta, cs } => slide_dirs(sd, *cs).0 * beta.max(0.0),
        Soc::Stick(f) => *f,
    }
}
