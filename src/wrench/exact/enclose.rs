//! Proven enclosures of one block's SOCP optimum (exact Coulomb cones), floating-point error
//! included, from the certificate's forces and duals.
//!
//! The problem is the block's `p* = min q^T f  s.t.  A f = tau,  f_c in K_c,  x_j >= 0` as the
//! fast path assembles it in floating point, with each cone taken at its stored unit normal `n`
//! as exact data: `K_c = { f : |f - (f.n) n| <= mu f.n }`.
//!
//! - **Upper bound** (a point proven feasible). Each sliding contact's force is moved inside its
//!   cone by a relative margin `eta` (`beta ((1 + eta) n + mu e)`), and the point is refined in
//!   floating point along directions that keep the margin: the three force components of a
//!   sticking contact, `g = (1 + eta) n + mu e` and `h = mu (n x e)` of a sliding one, the
//!   active explicit columns. Of those, `m` columns (complete pivoting) form a square `B`,
//!   its entries bounded with their rounding; with `R ~ B^-1` and `alpha = ||I - R B||_inf <
//!   1/2` (proven), the exact correction `delta = B^-1 r` of the residual `r = tau - A f`
//!   (bounded with its rounding) lies within `eps_i = z_i + (|I - R B| 1)_i ||z|| / (1 - alpha)`
//!   (`z = |R| |r|`). The corrected point is feasible when every explicit column stays
//!   non-negative and every contact's margin `psi(f_c) = mu f_c.n - |f_c - (f_c.n) n|`
//!   (bounded below with its rounding) exceeds `(mu |n| + 1) |delta_c|` (`psi`'s Lipschitz
//!   constant: the projection `I - n n^T` has norm 1). Then `p* <= q^T (f + delta)`, rounded up.
//!   The margin costs about `eta` of the value; `eta` grows from `1e-13` to `1e-9` until the
//!   correction fits inside it.
//! - **Lower bound** (a dual point proven feasible). For `y` with every `sigma_c = q_c - A_c^T y`
//!   in the dual cone and every reduced cost `c_j - a_j^T y >= 0`, weak duality gives
//!   `p* >= tau^T y`: for `f in K_c`, `sigma . f >= (f.n) (sigma.n (1 - |n.n - 1|) - mu |sigma -
//!   (sigma.n) n|)`, so that bracket `>= 0` (proven with its rounding) is the dual-cone test at
//!   the stored normal. A certificate's `sigma` sits on its cone's surface (sliding contacts)
//!   or at its apex (sticking ones) up to rounding, so `y` moves to `y - t u` with `B^T u = w`
//!   (`w` = `n` on a sticking contact's components, `1` on `g` and on explicit columns, `0`
//!   on `h`): every tight `sigma_c` then moves into its cone by about `t`, and `t` grows until
//!   every test passes, within `1e-9` of the objective's scale (the move repairs rounding, not
//!   a point that is not optimal).
//!
//! A proof that does not close (a degenerate optimum, an ill-conditioned active set, fewer
//! independent directions than rows) is `None`: the caller's value is then unproven.

// Every test is written `!(x >= bound)` so that a NaN fails it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::certificate::{lin_reduced_cost, sigma};
use super::scratch::ExactScratch;
use crate::math::{Real, Vector3};
use crate::wrench::verify::{dot_err, gauss_jordan, up, Enclosure, ETA, U};

/// Interior margins tried for sliding contacts, relative to their force.
const ETAS: [Real; 3] = [1e-13, 1e-11, 1e-9];
/// A force below this fraction of the block's largest is taken as zero (an unloaded contact).
const OFF_REL: Real = 1e-12;
/// A contact whose cone margin is below this fraction of its force is sliding.
const SURFACE_REL: Real = 1e-9;
/// The largest dual move, relative to the objective's scale.
const MOVE_REL: Real = 1e-9;
/// Refinement steps of the point in floating point before its residual is bounded.
const REFINE: usize = 2;

/// One contact's place in the point.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Off,
    /// On the cone's surface at the unit tangent `e` with normal force `beta`.
    Slide {
        e: Vector3,
        beta: Real,
    },
    Stick,
}

/// One direction of the correction.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Unknown {
    /// World component `axis` of a sticking contact's force.
    Comp(usize, usize),
    /// Along `g` of a sliding contact.
    G(usize),
    /// Along `h` of a sliding contact.
    H(usize),
    /// An explicit column.
    Lin(usize),
}

/// Reused storage of the enclosures.
#[derive(Clone, Debug, Default)]
pub(crate) struct EncloseScratch {
    /// The point: forces per contact and explicit column values (set by the caller).
    pub(crate) f: Vec<Vector3>,
    pub(crate) x: Vec<Real>,
    kinds: Vec<Kind>,
    pf: Vec<Vector3>,
    px: Vec<Real>,
    g: Vec<Vector3>,
    h: Vec<Vector3>,
    unknowns: Vec<Unknown>,
    /// Per unknown, its column (`m` entries) and the bounds on their rounding.
    cols: Vec<Real>,
    errs: Vec<Real>,
    chosen: Vec<usize>,
    work: Vec<Real>,
    bm: Vec<Real>,
    inv: Vec<Real>,
    e_rows: Vec<Real>,
    rho: Vec<Real>,
    eps: Vec<Real>,
    r: Vec<Real>,
    y: Vec<Real>,
    u: Vec<Real>,
    /// Per contact, a bound on the correction's norm.
    dc: Vec<Real>,
    row_used: Vec<bool>,
    col_used: Vec<bool>,
    /// Whether the point is a ray (`A r = 0`: the torques read as zero).
    ray: bool,
    /// The tight tests' rows and targets of the least-squares move.
    mrows: Vec<Real>,
    mw: Vec<Real>,
}

/// A proven enclosure of the block's `p*` at the point in `e.f`, `e.x` and the duals `s.y`
/// (over the `m` live rows), or `None` when the proof does not close.
pub(super) fn enclose(s: &ExactScratch, m: usize, e: &mut EncloseScratch) -> Option<Enclosure> {
    if !point_fits(s, m, e)
        || s.y.len() != m
        || s.tau.len() != m
        || !s.tau.iter().chain(&s.y).all(|v| v.is_finite())
    {
        return None;
    }
    e.ray = false;
    classify(s, e);
    let mut upper = None;
    for eta in ETAS {
        upper = primal_upper(s, m, eta, e);
        if upper.is_some() {
            break;
        }
    }
    let upper = upper?;
    let lower = dual_lower(s, m, e)?;
    (lower.is_finite() && upper.is_finite() && lower <= upper).then_some(Enclosure { lower, upper })
}

/// Whether the point in `e` has one force per Coulomb contact and one value per explicit
/// column, the block has live rows, and the point, costs, torque rows and cones are finite
/// (mu non-negative).
fn point_fits(s: &ExactScratch, m: usize, e: &EncloseScratch) -> bool {
    let finite = |v: &Vector3| v.iter().all(|x| x.is_finite());
    m > 0
        && e.f.len() == s.soc.len()
        && e.x.len() == s.c_lin.len()
        && s.c_lin.iter().chain(&s.lin_a).chain(&e.x).all(|v| v.is_finite())
        && e.f.iter().chain(&s.q).chain(&s.a).all(finite)
        && s.soc
            .iter()
            .all(|sd| sd.mu.is_finite() && sd.mu >= 0.0 && finite(&sd.n))
}

/// Whether the ray in `e.f`, `e.x` (per Coulomb contact and explicit column) is proven: an exact
/// `r` near it, moved inside the cones and corrected as the upper bound's point is (with the
/// torques zero), has `A r = 0`, lies in the cones and has `q^T r < 0` (proven), so `min q^T f`
/// is unbounded below once the block is feasible.
pub(super) fn ray_holds(s: &ExactScratch, m: usize, e: &mut EncloseScratch) -> bool {
    if !point_fits(s, m, e) {
        return false;
    }
    e.ray = true;
    classify(s, e);
    let proven = ETAS
        .iter()
        .any(|&eta| primal_upper(s, m, eta, e).is_some_and(|hi| hi < 0.0));
    e.ray = false;
    proven
}

/// Each contact off, sliding or sticking, and the explicit columns' values (tiny ones zero).
fn classify(s: &ExactScratch, e: &mut EncloseScratch) {
    let fmax =
        e.f.iter()
            .map(|f| f.norm())
            .chain(e.x.iter().map(|x| x.abs()))
            .fold(0.0, Real::max);
    let off = OFF_REL * fmax;
    e.kinds.clear();
    for (f, sd) in e.f.iter().zip(&s.soc) {
        let fnorm = f.norm();
        let fn_ = f.dot(&sd.n);
        let ft = f - sd.n * fn_;
        let kind = if fnorm <= off {
            Kind::Off
        } else if sd.mu * fn_ - ft.norm() <= SURFACE_REL * fnorm {
            let tn = ft.norm();
            let t = if tn > 0.0 { ft / tn } else { tangent_of(&sd.n) };
            Kind::Slide { e: t, beta: fn_ }
        } else {
            Kind::Stick
        };
        e.kinds.push(kind);
    }
    for x in &mut e.x {
        if *x <= off {
            *x = 0.0;
        }
    }
}

/// A unit vector orthogonal to `n` (the tangent of a contact pushing along its normal).
fn tangent_of(n: &Vector3) -> Vector3 {
    let a = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let t = n.cross(&a);
    t / t.norm()
}

/// A proven upper bound of `p*` with the sliding contacts `eta` inside their cones.
fn primal_upper(s: &ExactScratch, m: usize, eta: Real, e: &mut EncloseScratch) -> Option<Real> {
    let (nc, lin) = (s.soc.len(), s.c_lin.len());
    e.pf.clear();
    e.g.clear();
    e.h.clear();
    for c in 0..nc {
        let sd = &s.soc[c];
        let (g, h, f) = match e.kinds[c] {
            Kind::Off => (Vector3::zeros(), Vector3::zeros(), Vector3::zeros()),
            Kind::Stick => (Vector3::zeros(), Vector3::zeros(), e.f[c]),
            Kind::Slide { e: t, beta } => {
                let g = sd.n * (1.0 + eta) + t * sd.mu;
                (g, sd.n.cross(&t) * sd.mu, g * beta.max(0.0))
            }
        };
        e.g.push(g);
        e.h.push(h);
        e.pf.push(f);
    }
    e.px.clone_from(&e.x);
    // The correction's directions and their columns.
    e.unknowns.clear();
    e.cols.clear();
    e.errs.clear();
    for j in 0..lin {
        if e.px[j] > 0.0 {
            e.unknowns.push(Unknown::Lin(j));
            e.cols.extend((0..m).map(|k| s.lin_a[k * lin + j]));
            e.errs.extend((0..m).map(|_| 0.0));
        }
    }
    for c in 0..nc {
        match e.kinds[c] {
            Kind::Off => {}
            Kind::Stick => {
                for axis in 0..3 {
                    e.unknowns.push(Unknown::Comp(c, axis));
                    e.cols.extend((0..m).map(|k| s.a[c * m + k][axis]));
                    e.errs.extend((0..m).map(|_| 0.0));
                }
            }
            Kind::Slide { .. } => {
                for (unknown, v) in [(Unknown::G(c), e.g[c]), (Unknown::H(c), e.h[c])] {
                    e.unknowns.push(unknown);
                    for k in 0..m {
                        let (d, err) = dot_err(s.a[c * m + k].iter().copied().zip(v.iter().copied()));
                        e.cols.push(d);
                        e.errs.push(err);
                    }
                }
            }
        }
    }
    choose_columns(m, e)?;
    // B (row-major m x m), R ~ B^-1 and the proven ||I - R B|| row sums (B's own rounding in).
    e.bm.clear();
    e.bm.resize(m * m, 0.0);
    for (i, &col) in e.chosen.iter().enumerate() {
        for k in 0..m {
            e.bm[k * m + i] = e.cols[col * m + k];
        }
    }
    gauss_jordan(&e.bm, m, &mut e.work, &mut e.inv).ok()?;
    e.e_rows.clear();
    for i in 0..m {
        let mut sum = 0.0;
        for j in 0..m {
            let (sij, err) = dot_err((0..m).map(|k| (e.inv[i * m + k], e.bm[k * m + j])));
            let d = if i == j { 1.0 - sij } else { -sij };
            let col = e.chosen[j];
            let re: Real = (0..m).map(|k| e.inv[i * m + k].abs() * e.errs[col * m + k]).sum();
            sum += d.abs() + err + up(d.abs(), 1) * U + up(re, m);
        }
        e.e_rows.push(up(sum, 2 * m));
    }
    let alpha = e.e_rows.iter().fold(0.0, |a: Real, v| a.max(*v));
    if !(alpha < 0.5) {
        return None;
    }
    // Refinement in floating point along the chosen directions.
    for _ in 0..REFINE {
        residual(s, m, e);
        for i in 0..m {
            let z: Real = (0..m).map(|k| e.inv[i * m + k] * e.r[k]).sum();
            match e.unknowns[e.chosen[i]] {
                Unknown::Lin(j) => e.px[j] += z,
                Unknown::Comp(c, axis) => e.pf[c][axis] += z,
                Unknown::G(c) => e.pf[c] += e.g[c] * z,
                Unknown::H(c) => e.pf[c] += e.h[c] * z,
            }
        }
    }
    // The residual with its rounding, and the exact correction's bounds.
    let rho_max = residual(s, m, e);
    if !rho_max.is_finite() {
        return None;
    }
    e.eps.clear();
    for i in 0..m {
        let z: Real = (0..m).map(|k| e.inv[i * m + k].abs() * e.rho[k]).sum();
        e.eps.push(up(z, m));
    }
    let zmax = e.eps.iter().fold(0.0, |a: Real, v| a.max(*v));
    let big = up(zmax / ((1.0 - alpha) * (1.0 - 2.0 * U)), 1);
    for i in 0..m {
        e.eps[i] = up(e.eps[i] + e.e_rows[i] * big, 2);
    }
    // Feasibility of the corrected point, and the cost of the correction.
    e.dc.clear();
    e.dc.resize(nc, 0.0);
    let dc = &mut e.dc;
    let mut corr = 0.0;
    for (i, &col) in e.chosen.iter().enumerate() {
        let ei = e.eps[i];
        match e.unknowns[col] {
            Unknown::Lin(j) => {
                if !(e.px[j] >= ei) {
                    return None;
                }
                corr += s.c_lin[j].abs() * ei;
            }
            Unknown::Comp(c, axis) => {
                dc[c] += ei;
                corr += s.q[c][axis].abs() * ei;
            }
            Unknown::G(c) | Unknown::H(c) => {
                let v = if matches!(e.unknowns[col], Unknown::G(_)) {
                    e.g[c]
                } else {
                    e.h[c]
                };
                let vn = up(v.norm(), 4);
                dc[c] += up(vn * ei, 1);
                corr += up(up(s.q[c].norm(), 4) * vn, 1) * ei;
            }
        }
    }
    for j in 0..lin {
        if !(e.px[j] >= 0.0) {
            return None;
        }
    }
    for (c, dc) in dc.iter().enumerate() {
        if e.kinds[c] == Kind::Off {
            continue;
        }
        let sd = &s.soc[c];
        let lip = up(sd.mu * up(sd.n.norm(), 4) + 1.0, 2);
        let need = up(lip * up(*dc, 3 * m), 1);
        if !(cone_margin(&e.pf[c], &sd.n, sd.mu) > need) {
            return None;
        }
    }
    let terms = (0..nc)
        .flat_map(|c| (0..3).map(move |i| (c, i)))
        .map(|(c, i)| (s.q[c][i], e.pf[c][i]))
        .chain((0..lin).map(|j| (s.c_lin[j], e.px[j])));
    let (cost, err) = dot_err(terms);
    let corr = up(corr, 4 * m + 4);
    Some(cost + up(err + corr, 2) + up(cost.abs(), 1) * U * 2.0)
}

/// `e.r = tau - A p` in floating point and `e.rho`, proven bounds on the exact residual's
/// magnitude; returns `max rho`.
fn residual(s: &ExactScratch, m: usize, e: &mut EncloseScratch) -> Real {
    let (nc, lin) = (s.soc.len(), s.c_lin.len());
    e.r.clear();
    e.rho.clear();
    let mut rmax: Real = 0.0;
    for k in 0..m {
        let terms = (0..nc)
            .flat_map(|c| (0..3).map(move |i| (c, i)))
            .map(|(c, i)| (s.a[c * m + k][i], e.pf[c][i]))
            .chain((0..lin).map(|j| (s.lin_a[k * lin + j], e.px[j])));
        let (sum, err) = dot_err(terms);
        let d = if e.ray { -sum } else { s.tau[k] - sum };
        let rho = up(d.abs() + err + up(d.abs(), 1) * U, 2);
        e.r.push(d);
        e.rho.push(rho);
        rmax = if rho.is_nan() {
            Real::INFINITY
        } else {
            rmax.max(rho)
        };
    }
    rmax
}

/// `m` of the unknowns whose columns are independent, by complete pivoting on their matrix,
/// into `e.chosen`; `None` when fewer than `m` are.
fn choose_columns(m: usize, e: &mut EncloseScratch) -> Option<()> {
    let k = e.unknowns.len();
    if k < m {
        return None;
    }
    // Work copy, column-major (k columns of m).
    e.work.clear();
    e.work.extend_from_slice(&e.cols);
    let w = &mut e.work;
    let scale = w.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let fmax =
        e.pf.iter()
            .map(|f| f.norm())
            .chain(e.px.iter().map(|x| x.abs()))
            .fold(0.0, Real::max);
    let big = 1e-6 * fmax;
    let (row_used, col_used) = (&mut e.row_used, &mut e.col_used);
    row_used.clear();
    row_used.resize(m, false);
    col_used.clear();
    col_used.resize(k, false);
    e.chosen.clear();
    for _ in 0..m {
        // The largest pivot, preferring the directions that carry force (not a sliding
        // contact's `h`, nor a value near zero, as an interior point's inactive columns are)
        // when theirs is within 1e-3 of it: the correction then moves the large values, and
        // the dual move of `dual_lower` pushes the loaded contacts into their cones.
        let (mut best, mut best_f) = ((0.0, 0, 0), (0.0, 0, 0));
        for col in 0..k {
            if col_used[col] {
                continue;
            }
            let carries = match e.unknowns[col] {
                Unknown::H(_) => false,
                Unknown::Lin(j) => e.px[j] >= big,
                Unknown::Comp(c, _) | Unknown::G(c) => e.pf[c].norm() >= big,
            };
            for (row, used) in row_used.iter().enumerate() {
                let v = w[col * m + row].abs();
                if !used && v > best.0 {
                    best = (v, col, row);
                }
                if !used && carries && v > best_f.0 {
                    best_f = (v, col, row);
                }
            }
        }
        if best_f.0 >= 1e-3 * best.0 {
            best = best_f;
        }
        let (piv, pc, pr) = best;
        if !(piv > 1e-13 * scale) {
            return None;
        }
        col_used[pc] = true;
        row_used[pr] = true;
        e.chosen.push(pc);
        let pv = w[pc * m + pr];
        for col in 0..k {
            if col_used[col] {
                continue;
            }
            let f = w[col * m + pr] / pv;
            if f != 0.0 {
                for row in 0..m {
                    let v = w[pc * m + row];
                    w[col * m + row] -= f * v;
                }
            }
        }
    }
    Some(())
}

/// A proven lower bound of `mu f.n - |f - (f.n) n|` (exact arithmetic on the stored data).
fn cone_margin(f: &Vector3, n: &Vector3, mu: Real) -> Real {
    let (fn_, e1) = dot_err(f.iter().copied().zip(n.iter().copied()));
    let p = f - n * fn_;
    let mut e2: Real = 0.0;
    for i in 0..3 {
        let ei = n[i].abs() * e1 + 2.0 * U * (f[i].abs() + (fn_ * n[i]).abs()) * (1.0 + 2.0 * U) + ETA;
        e2 += ei * ei;
    }
    let pn = up(p.norm(), 6) + up(e2.sqrt(), 6);
    let lo = mu * (fn_ - e1) - pn;
    lo - up(4.0 * U * (mu * fn_.abs() + pn), 2) - 4.0 * ETA
}

/// A proven lower bound of `sigma.n (1 - |n.n - 1|) - mu |sigma - (sigma.n) n|` for the exact
/// `sigma` within `es` (componentwise) of the computed `sg`.
fn dual_margin(sg: &Vector3, es: &Vector3, n: &Vector3, mu: Real) -> Real {
    if *sg == Vector3::zeros() && *es == Vector3::zeros() {
        // Exactly the apex: in every dual cone.
        return 0.0;
    }
    let (nu, e_dot) = dot_err(sg.iter().copied().zip(n.iter().copied()));
    let e_nu = up(
        e_dot + es.iter().zip(n.iter()).map(|(a, b)| a * b.abs()).sum::<Real>(),
        4,
    );
    let (nn, nn_err) = dot_err(n.iter().copied().zip(n.iter().copied()));
    let eps_n = up((nn - 1.0).abs() + nn_err + U, 2);
    let p = sg - n * nu;
    let mut e2: Real = 0.0;
    for i in 0..3 {
        let ei =
            es[i] + n[i].abs() * e_nu + 2.0 * U * (sg[i].abs() + (nu * n[i]).abs()) * (1.0 + 2.0 * U) + ETA;
        e2 += ei * ei;
    }
    let pn = up(p.norm(), 6) + up(e2.sqrt(), 6);
    let lo = (nu - e_nu) - eps_n * (nu.abs() + e_nu) - mu * pn;
    lo - up(4.0 * U * (nu.abs() + mu * pn), 2) - 4.0 * ETA
}

/// Whether `q` (exact data) is proven to lie in the dual cone of `K = { f : |f - (f.n) n| <=
/// mu f.n }`, so that `q . f >= 0` on the whole cone.
pub(super) fn dual_cone_holds(q: &Vector3, n: &Vector3, mu: Real) -> bool {
    dual_margin(q, &Vector3::zeros(), n, mu) >= 0.0
}

/// The largest shortfall of the dual tests at `e.y` (`<= 0`: every test proven).
fn dual_shortfall(s: &ExactScratch, m: usize, e: &EncloseScratch) -> Real {
    let lin = s.c_lin.len();
    let mut need: Real = Real::NEG_INFINITY;
    for j in 0..lin {
        let (dot, err) = dot_err((0..m).map(|k| (s.lin_a[k * lin + j], e.y[k])));
        let r = s.c_lin[j] - dot;
        let lo = r - up(err + up(r.abs(), 1) * U, 2);
        need = if lo.is_nan() {
            Real::INFINITY
        } else {
            need.max(-lo)
        };
    }
    for (c, sd) in s.soc.iter().enumerate() {
        let mut sg = s.q[c];
        let mut es = Vector3::zeros();
        for i in 0..3 {
            let (dot, err) = dot_err((0..m).map(|k| (s.a[c * m + k][i], e.y[k])));
            sg[i] = s.q[c][i] - dot;
            es[i] = up(err + up(sg[i].abs(), 1) * U, 2);
        }
        let lo = dual_margin(&sg, &es, &sd.n, sd.mu);
        need = if lo.is_nan() {
            Real::INFINITY
        } else {
            need.max(-lo)
        };
    }
    need
}

/// A proven lower bound of `p*`: the duals `s.y`, moved as the module says when a dual test
/// does not pass, and `tau^T y` rounded down.
fn dual_lower(s: &ExactScratch, m: usize, e: &mut EncloseScratch) -> Option<Real> {
    e.y.clone_from(&s.y);
    let need = dual_shortfall(s, m, e);
    if !need.is_finite() {
        return None;
    }
    if need > 0.0 {
        let scale =
            s.q.iter()
                .map(|q| q.norm())
                .chain(s.c_lin.iter().map(|c| c.abs()))
                .fold(0.0, Real::max);
        // An absolute floor far below any force for the underflow allowances of a zero
        // objective (a direction the block's forces do not reach).
        let limit = MOVE_REL * scale + 1e-290;
        if need > limit {
            return None;
        }
        // u = R^T w over the chosen directions (the last factorization of the primal side);
        // failing that, the least-squares u that pushes every tight test at once.
        basis_move(s, m, e);
        let moved =
            try_move(s, m, e, need, limit) || (tight_move(s, m, e, limit) && try_move(s, m, e, need, limit));
        if !moved {
            return None;
        }
    }
    let (ty, err) = dot_err(s.tau.iter().copied().zip(e.y.iter().copied()));
    Some(ty - up(err + up(ty.abs(), 1) * U * 2.0, 2))
}

/// `e.u = R^T w`: `B^T u = w` on the chosen directions (`w` = 1 on `g` and explicit columns,
/// 0 on `h`, `n` on a sticking contact's components).
fn basis_move(s: &ExactScratch, m: usize, e: &mut EncloseScratch) {
    e.u.clear();
    for i in 0..m {
        let ui: Real = (0..m)
            .map(|k| {
                let w = match e.unknowns[e.chosen[k]] {
                    Unknown::Lin(_) | Unknown::G(_) => 1.0,
                    Unknown::H(_) => 0.0,
                    Unknown::Comp(c, axis) => s.soc[c].n[axis],
                };
                e.inv[k * m + i] * w
            })
            .sum();
        e.u.push(ui);
    }
}

/// `e.u` in the least-squares sense from the tests that are tight at `s.y` (within `tight`):
/// a tight explicit column's reduced cost grows by 1 per unit move, a tight cone's margin by 1
/// along its gradient, and a dual at its cone's apex moves along the normal (`A_c^T u = n`);
/// `false` when none is tight or the system is singular.
fn tight_move(s: &ExactScratch, m: usize, e: &mut EncloseScratch, tight: Real) -> bool {
    let lin = s.c_lin.len();
    e.mrows.clear();
    e.mw.clear();
    for j in 0..lin {
        if lin_reduced_cost(s, j, m).0 <= tight {
            e.mrows.extend((0..m).map(|k| s.lin_a[k * lin + j]));
            e.mw.push(1.0);
        }
    }
    for (c, sd) in s.soc.iter().enumerate() {
        let sg = sigma(s, c, m, &s.y);
        let nu = sg.dot(&sd.n);
        let p = sg - sd.n * nu;
        if sg.norm() <= tight {
            for axis in 0..3 {
                e.mrows.extend((0..m).map(|k| s.a[c * m + k][axis]));
                e.mw.push(sd.n[axis]);
            }
        } else if nu - sd.mu * p.norm() <= tight {
            let grad = if p.norm() > 0.0 {
                sd.n - p * (sd.mu / p.norm())
            } else {
                sd.n
            };
            e.mrows.extend((0..m).map(|k| s.a[c * m + k].dot(&grad)));
            e.mw.push(1.0);
        }
    }
    let rows = e.mw.len();
    if rows == 0 {
        return false;
    }
    // Normal equations, with a ridge far below the data for fewer tight tests than rows.
    e.bm.clear();
    e.bm.resize(m * m, 0.0);
    e.r.clear();
    e.r.resize(m, 0.0);
    for q in 0..rows {
        let row = &e.mrows[q * m..(q + 1) * m];
        for i in 0..m {
            e.r[i] += row[i] * e.mw[q];
            for j in 0..m {
                e.bm[i * m + j] += row[i] * row[j];
            }
        }
    }
    let trace: Real = (0..m).map(|i| e.bm[i * m + i]).sum();
    for i in 0..m {
        e.bm[i * m + i] += 1e-12 * trace / m as Real;
    }
    if gauss_jordan(&e.bm, m, &mut e.work, &mut e.inv).is_err() {
        return false;
    }
    e.u.clear();
    for i in 0..m {
        e.u.push((0..m).map(|k| e.inv[i * m + k] * e.r[k]).sum());
    }
    true
}

/// Tries `e.y = s.y - t e.u` for growing `t` (from past the shortfall `need`, up to `16
/// limit`) until every dual test passes.
fn try_move(s: &ExactScratch, m: usize, e: &mut EncloseScratch, need: Real, limit: Real) -> bool {
    let umax = e.u.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
    let ymax = s.y.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
    if !(umax > 0.0 && umax.is_finite()) {
        return false;
    }
    let mut t = (4.0 * need).max(4.0 * U * ymax / umax);
    while t <= 16.0 * limit {
        for k in 0..m {
            e.y[k] = s.y[k] - t * e.u[k];
        }
        if dual_shortfall(s, m, e) <= 0.0 {
            return true;
        }
        t *= 4.0;
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wrench::exact::scratch::SocData;

    /// One contact with normal `+z`, `mu = 0.5`, on a single torque row `a . f` with
    /// `a = (1, 0, 2)`: the row reads `f_x + 2 f_z = 1`. With cost `q = (-1, 0, 0)` (push `x`
    /// as far as the cone allows) the optimum slides at `f_x = mu f_z`: `f_z = 1 / 2.5`,
    /// `p* = -0.2` exactly.
    fn lever(q: Vector3) -> ExactScratch {
        let mut s = ExactScratch::default();
        s.soc.push(SocData {
            first: 0,
            n: Vector3::z(),
            t1: Vector3::x(),
            t2: Vector3::y(),
            mu: 0.5,
        });
        s.a.push(Vector3::new(1.0, 0.0, 2.0));
        s.q.push(q);
        s.tau.push(1.0);
        s
    }

    #[test]
    fn a_sliding_optimum_is_enclosed_tightly() {
        let mut s = lever(Vector3::new(-1.0, 0.0, 0.0));
        // Dual: sigma = q - y a on the dual cone's surface opposite the force (n + mu x):
        // sigma . (n + mu e) = 0  =>  -0.5 - y (1 * 0.5 + 2) = 0  =>  y = -0.2.
        s.y.push(-0.2);
        let mut e = EncloseScratch::default();
        e.f.push(Vector3::new(0.2, 0.0, 0.4));
        let enc = enclose(&s, 1, &mut e).expect("proven");
        assert!(enc.lower <= -0.2 && -0.2 <= enc.upper, "{enc:?}");
        assert!(enc.upper - enc.lower < 1e-12, "{enc:?}");
    }

    #[test]
    fn a_suboptimal_pair_gives_a_loose_enclosure_and_an_infeasible_dual_none() {
        let mut s = lever(Vector3::new(-1.0, 0.0, 0.0));
        // The pure normal push f = (0, 0, 0.5) is feasible (cost 0) and y = -0.25 is dual
        // feasible (sigma = (-0.75, 0, 0.5) inside the dual cone): a true, loose enclosure.
        s.y.push(-0.25);
        let mut e = EncloseScratch::default();
        e.f.push(Vector3::new(0.0, 0.0, 0.5));
        let enc = enclose(&s, 1, &mut e).expect("a valid enclosure");
        assert!(
            enc.lower <= -0.25 && enc.upper >= 0.0 && enc.lower <= -0.2 && -0.2 <= enc.upper,
            "{enc:?}"
        );
        // y = 0.1 puts sigma = (-1.1, 0, -0.2) far outside the dual cone: no bound.
        s.y[0] = 0.1;
        e.f[0] = Vector3::new(0.2, 0.0, 0.4);
        assert!(enclose(&s, 1, &mut e).is_none());
    }

    #[test]
    fn a_sticking_optimum_with_the_duals_at_the_apex_is_enclosed() {
        // Cost q = -a / 2 (y = -1/2 exactly makes sigma = 0): every feasible point is optimal,
        // p* = tau y = -0.5; the force (0.1, 0, 0.45) sticks strictly inside the cone.
        let mut s = lever(Vector3::new(-0.5, 0.0, -1.0));
        s.y.push(-0.5);
        let mut e = EncloseScratch::default();
        e.f.push(Vector3::new(0.1, 0.0, 0.45));
        let enc = enclose(&s, 1, &mut e).expect("proven");
        assert!(enc.lower <= -0.5 && -0.5 <= enc.upper, "{enc:?}");
        assert!(enc.upper - enc.lower < 1e-14, "{enc:?}");
    }

    #[test]
    fn a_non_finite_input_is_not_proven() {
        let mut s = lever(Vector3::new(-1.0, 0.0, 0.0));
        s.y.push(Real::NAN);
        let mut e = EncloseScratch::default();
        e.f.push(Vector3::new(0.2, 0.0, 0.4));
        assert!(enclose(&s, 1, &mut e).is_none());
    }

    /// Random one-row problems against a dense scan of the cone's surface (the optimum of a
    /// bounded one-contact problem lies on it): `f(phi) = tau (n + mu e(phi)) / a.(n + mu
    /// e(phi))`, minimised over 20 000 azimuths and refined by golden section; the duals from
    /// the KKT condition `sigma . g = 0`. Every enclosure holds the scan's value, and is tight.
    #[test]
    fn random_one_contact_problems_are_enclosed_around_a_dense_scan() {
        let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as Real / (1u64 << 53) as Real * 2.0 - 1.0
        };
        let mut proven = 0;
        for _ in 0..300 {
            let n = Vector3::new(rnd(), rnd(), rnd()).normalize();
            let (t1, t2) = {
                let t1 = tangent_of(&n);
                (t1, n.cross(&t1))
            };
            let mu = 0.1 + 0.8 * (rnd() + 1.0) / 2.0;
            // a = n + a small tangential part: a.(n + mu e) > 0 at every azimuth.
            let a = n * (1.0 + 0.5 * rnd().abs()) + (t1 * rnd() + t2 * rnd()) * (0.5 / mu.max(1.0)) * 0.9;
            let q = Vector3::new(rnd(), rnd(), rnd());
            let tau = 0.5 + rnd().abs();
            let g = |phi: Real| n + (t1 * phi.cos() + t2 * phi.sin()) * mu;
            let cost = |phi: Real| q.dot(&g(phi)) * tau / a.dot(&g(phi));
            let k = 20_000;
            let best = (0..k)
                .map(|i| i as Real / k as Real * std::f64::consts::TAU)
                .min_by(|x, y| cost(*x).total_cmp(&cost(*y)))
                .unwrap();
            let (mut lo, mut hi) = (best - 1e-3, best + 1e-3);
            let r = (5f64.sqrt() - 1.0) / 2.0;
            for _ in 0..80 {
                let (x1, x2) = (hi - r * (hi - lo), lo + r * (hi - lo));
                if cost(x1) < cost(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            let phi = (lo + hi) / 2.0;
            let want = cost(phi);
            let mut s = ExactScratch::default();
            s.soc.push(SocData {
                first: 0,
                n,
                t1,
                t2,
                mu,
            });
            s.a.push(a);
            s.q.push(q);
            s.tau.push(tau);
            s.y.push(q.dot(&g(phi)) / a.dot(&g(phi)));
            let mut e = EncloseScratch::default();
            e.f.push(g(phi) * (tau / a.dot(&g(phi))));
            if let Some(enc) = enclose(&s, 1, &mut e) {
                proven += 1;
                let scale = q.norm() * e.f[0].norm();
                assert!(
                    enc.lower <= want + 1e-13 * scale && want - 1e-13 * scale <= enc.upper,
                    "{enc:?} vs {want}"
                );
                assert!(enc.upper - enc.lower <= 1e-10 * scale, "{enc:?}");
            }
        }
        assert!(proven >= 290, "{proven} of 300 proven");
    }

    /// One row `f_x = 0` on a contact with normal `+z`, `mu = 0.5`: the rays are `(0, f_y, f_z)`
    /// with `|f_y| <= 0.5 f_z`. A descending one is proven, on the cone's axis and on its
    /// surface; an ascending one, or a tie, is not.
    #[test]
    fn rays_are_proven_when_they_descend_inside_the_cones() {
        let ray = |q: Vector3, r: Vector3| {
            let mut s = lever(q);
            s.a[0] = Vector3::new(1.0, 0.0, 0.0);
            s.tau[0] = 0.0;
            let mut e = EncloseScratch::default();
            e.f.push(r);
            ray_holds(&s, 1, &mut e)
        };
        assert!(ray(Vector3::new(0.0, 0.0, -1.0), Vector3::new(0.0, 0.0, 1.0)));
        assert!(ray(Vector3::new(0.0, -1.0, 0.4), Vector3::new(0.0, 0.5, 1.0)));
        assert!(!ray(Vector3::new(0.0, 0.0, 1.0), Vector3::new(0.0, 0.0, 1.0)));
        // A force outside the cone is taken back to its surface: (0, 0.6, 1) stands for
        // (0, 0.5, 1), a descending ray for q = (0, -1, 0.4), none for q = (0, -1, 0.6).
        assert!(ray(Vector3::new(0.0, -1.0, 0.4), Vector3::new(0.0, 0.6, 1.0)));
        assert!(!ray(Vector3::new(0.0, -1.0, 0.6), Vector3::new(0.0, 0.6, 1.0)));
        // A tie: q . r = 0 exactly is no descent.
        assert!(!ray(Vector3::new(0.0, -1.0, 0.5), Vector3::new(0.0, 0.5, 1.0)));
    }
}
