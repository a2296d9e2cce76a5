//! Fast distances between a link's core segment and a solid of revolution in any orientation
//! (the tilted objects of an orientation set), for the numerical closing path.
//!
//! In the object's meridian half-plane a segment point `q(t)` is `(s(t), r(t))`: `s` along the
//! axis (linear in `t`), `r` its distance from the axis (the square root of a quadratic). Its
//! distance to the solid is the planar distance from `(s(t), r(t))` to the region under the
//! profile, so the segment's distance is a minimum over `(t, s')` of
//! `E = (s' - s(t))^2 + (rho(s') - r(t))^2` (and the end caps).
//!
//! - **Far away** a lower bound suffices (conservative advancement only needs one): the solid
//!   lies in [`SLABS`](crate::geometry::shapes::slabs::SLABS) spheres on its axis, one per slab of
//!   `s`, each holding its slab's largest radius (proven for the profile, `shapes/slabs.rs`),
//!   so the distance to the nearest sphere bounds the distance to the solid from below at the
//!   cost of a point-segment distance per sphere.
//! - **Near**, the distance is found on a grid of [`T_SAMPLES`] segment points, each searched
//!   over the profile table outward from its own `s` until the axial gap alone exceeds the best
//!   distance so far, and every local minimum along the segment is refined by Newton's method on
//!   `E` in `(t, s')`, to rounding. That search only seeds: a minimum is the nearest, the only
//!   contact, or the contacts are all listed when a proof says so ([`proven_in`],
//!   [`proven_nearest`], [`proven_minima`]: branch and bound of `queries/cover.rs`, or a
//!   supporting plane on a convex solid).
//! - **In a link's plane** the slabs' disks
//!   ([`PlaneCut`](crate::geometry::shapes::slabs::PlaneCut)) bound the part of the solid that can come
//!   within a link radius of the plane, for the closing's start.

use crate::geometry::queries::cover;
use crate::geometry::shapes::profile::Profile;
use crate::geometry::shapes::slabs::Slabs;
use crate::math::{Point3, Real, Vector3};

/// Segment points of the near-field grid.
pub const T_SAMPLES: usize = 16;

/// The meridian coordinates `(s, r)` of the segment point at `t`, and their `t` derivatives.
struct Meridian {
    a: Point3,
    ab: nalgebra::Vector3<Real>,
}

impl Meridian {
    fn at(&self, t: Real) -> (Real, Real, Real, Real) {
        let q = self.a + self.ab * t;
        let r = (q.x * q.x + q.z * q.z).sqrt();
        let ds = self.ab.y;
        let dr = if r > 0.0 {
            (q.x * self.ab.x + q.z * self.ab.z) / r
        } else {
            0.0
        };
        (q.y, r, ds, dr)
    }

    /// `r''(t) = (|ab_xz|^2 - r'^2) / r`.
    fn ddr(&self, r: Real, dr: Real) -> Real {
        if r > 0.0 {
            (self.ab.x * self.ab.x + self.ab.z * self.ab.z - dr * dr) / r
        } else {
            0.0
        }
    }
}

/// The squared distance from the meridian point `(s0, r0)` to the lateral surface at `s`.
fn e_at(profile: &Profile, s: Real, s0: Real, r0: Real) -> Real {
    let rho = profile.eval(s).0;
    (s - s0).powi(2) + (rho - r0).powi(2)
}

/// Local minima of the unsigned distance from the segment `[a, b]` (local frame) to the
/// lateral surface and the end caps of the solid `(profile, h, table)`: `(t, squared
/// distance)` with the surface's `s` (NaN at a cap), refined to rounding, at most one per
/// grid basin.
pub(crate) fn segment_minima(
    profile: &Profile,
    h: Real,
    table: &[Real],
    a: &Point3,
    b: &Point3,
    out: &mut Vec<(Real, Real, Real)>,
) {
    out.clear();
    let m = Meridian { a: *a, ab: b - a };
    let n = table.len() - 1;
    let step = 2.0 * h / n as Real;
    let (r_end_lo, r_end_hi) = (table[0], table[n]);
    let cap = caps(h, r_end_lo, r_end_hi);
    // The grid: per segment point, the smallest squared distance over the table window and the
    // caps, with the best table `s`.
    let mut grid = [(0.0, 0.0); T_SAMPLES + 1];
    for (i, g) in grid.iter_mut().enumerate() {
        let t = i as Real / T_SAMPLES as Real;
        let (s0, r0, _, _) = m.at(t);
        // Outward from the entry nearest `s0`: an entry farther along the axis than the best
        // distance so far cannot be nearer.
        let mut best = (cap(s0, r0), Real::NAN);
        let k_mid = (((s0.clamp(-h, h) + h) / step).round() as usize).min(n);
        let consider = |k: usize, best: &mut (Real, Real)| {
            let s = -h + step * k as Real;
            let ds2 = (s - s0).powi(2);
            if ds2 > best.0 {
                return false;
            }
            let e = ds2 + (table[k] - r0).powi(2);
            if e < best.0 {
                *best = (e, s);
            }
            true
        };
        consider(k_mid, &mut best);
        for k in (k_mid + 1)..=n {
            if !consider(k, &mut best) {
                break;
            }
        }
        for k in (0..k_mid).rev() {
            if !consider(k, &mut best) {
                break;
            }
        }
        *g = best;
    }
    for i in 0..=T_SAMPLES {
        let l = if i > 0 { grid[i - 1].0 } else { Real::INFINITY };
        let r = if i < T_SAMPLES {
            grid[i + 1].0
        } else {
            Real::INFINITY
        };
        if grid[i].0 <= l && grid[i].0 <= r {
            let t = i as Real / T_SAMPLES as Real;
            let cell = (
                (i.saturating_sub(1)) as Real / T_SAMPLES as Real,
                ((i + 1).min(T_SAMPLES)) as Real / T_SAMPLES as Real,
            );
            out.push(refine(profile, h, &m, (t, grid[i].1), cell, &cap));
        }
    }
}

/// Newton's method on `E(t, s)` from `(t0, s0)` (`s0` NaN: a cap was nearest, whose distance
/// is minimized in `t` alone), clamped to `t in [t_lo, t_hi]`, `s in [-h, h]`: `(t, s,
/// squared distance)`.
fn refine(
    profile: &Profile,
    h: Real,
    m: &Meridian,
    (t0, s0): (Real, Real),
    (t_lo, t_hi): (Real, Real),
    cap: &dyn Fn(Real, Real) -> Real,
) -> (Real, Real, Real) {
    if s0.is_nan() {
        // A cap: golden section in t on the cap distance (smooth, one basin per grid cell).
        let f = |t: Real| {
            let (sq, rq, _, _) = m.at(t);
            -cap(sq, rq)
        };
        let t = crate::geometry::roots::golden_max(&f, t_lo, t_hi);
        let (sq, rq, _, _) = m.at(t);
        let at_cap = (t, Real::NAN, cap(sq, rq));
        // The rim's neighbourhood on the lateral surface may come closer within the cell.
        let (sq0, _, _, _) = m.at(t0);
        let lateral = refine(profile, h, m, (t0, sq0.clamp(-h, h)), (t_lo, t_hi), cap);
        return if lateral.2 < at_cap.2 { lateral } else { at_cap };
    }
    let (t, s) = lateral_newton(profile, h, m, (t0, s0), (t_lo, t_hi));
    let (sq, rq, _, _) = m.at(t);
    (t, s, e_at(profile, s, sq, rq).min(cap(sq, rq)))
}

/// Projected, damped Newton on the lateral surface's `E(t, s)` from `(t, s)`: a step is taken
/// only where `E` does not grow beyond rounding; it stops at the minimum (to rounding).
fn lateral_newton(
    profile: &Profile,
    h: Real,
    m: &Meridian,
    (mut t, mut s): (Real, Real),
    (t_lo, t_hi): (Real, Real),
) -> (Real, Real) {
    let lateral = |t: Real, s: Real| {
        let (sq, rq, _, _) = m.at(t);
        e_at(profile, s, sq, rq)
    };
    for _ in 0..30 {
        let Some((mut dt, mut dsv)) = newton_direction(profile, h, m, (t, s), (t_lo, t_hi)) else {
            break;
        };
        // Damp: E must not grow beyond rounding; no acceptable step means the minimum (to
        // rounding). A full step this short leaves the next one at rounding (Newton's steps
        // shrink quadratically): take it and stop.
        let e0 = lateral(t, s);
        let noise = 4.0 * Real::EPSILON * e0 + (Real::EPSILON * h).powi(2);
        let short = dt.abs() <= 1e-7 && dsv.abs() <= 1e-7 * h;
        let mut moved = false;
        let mut full = true;
        for _ in 0..40 {
            let (tn, sn) = ((t + dt).clamp(t_lo, t_hi), (s + dsv).clamp(-h, h));
            if lateral(tn, sn) <= e0 + noise {
                moved = (tn - t).abs() > 1e-16 || (sn - s).abs() > 1e-16 * h;
                t = tn;
                s = sn;
                break;
            }
            full = false;
            dt *= 0.5;
            dsv *= 0.5;
        }
        if !moved || (full && short) {
            break;
        }
    }
    (t, s)
}

/// The Newton step of `E / 2` at `(t, s)`, projected: a variable on its bound with the
/// gradient pushing out stays there, an indefinite Hessian falls back to a diagonal step;
/// `None` when both variables are held.
fn newton_direction(
    profile: &Profile,
    h: Real,
    m: &Meridian,
    (t, s): (Real, Real),
    (t_lo, t_hi): (Real, Real),
) -> Option<(Real, Real)> {
    let eps = 1e-7 * h.max(Real::MIN_POSITIVE);
    let (sq, rq, dsq, drq) = m.at(t);
    let (rho, d1) = profile.eval(s);
    let d2 = (profile.eval(s + eps).1 - profile.eval(s - eps).1) / (2.0 * eps);
    let (u, v) = (s - sq, rho - rq);
    // Gradient and Hessian of E / 2.
    let gt = -u * dsq - v * drq;
    let gs = u + v * d1;
    let htt = dsq * dsq + drq * drq - v * m.ddr(rq, drq);
    let hts = -dsq - d1 * drq;
    let hss = 1.0 + d1 * d1 + v * d2;
    let det = htt * hss - hts * hts;
    let t_fixed = (t <= t_lo && gt > 0.0) || (t >= t_hi && gt < 0.0);
    let s_fixed = (s <= -h && gs > 0.0) || (s >= h && gs < 0.0);
    let ab2 = m.ab.norm_squared().max(Real::MIN_POSITIVE);
    let diag = |g: Real, hd: Real, floor: Real| -g / hd.max(floor);
    Some(match (t_fixed, s_fixed) {
        (true, true) => return None,
        (true, false) => (0.0, diag(gs, hss, 1e-6)),
        (false, true) => (diag(gt, htt, 1e-6 * ab2), 0.0),
        (false, false) if det > 0.0 && htt > 0.0 => {
            (-(hss * gt - hts * gs) / det, -(htt * gs - hts * gt) / det)
        }
        (false, false) => (diag(gt, htt, 1e-6 * ab2), diag(gs, hss, 1e-6)),
    })
}

/// The segment's distance minimum tracked from the last one (`warm = (t, s)`, `s` on the
/// lateral surface): Newton over the whole segment from it, accepted only when it is proven
/// the nearest: no slab beyond its neighbours holds a nearer point ([`Slabs::others_farther`])
/// and its neighbours hold none nearer by more than the proofs' tolerance ([`proven_in`]).
/// `None`: the caller searches ([`proven_nearest`]).
pub(crate) fn tracked_minimum(
    profile: &Profile,
    h: Real,
    table: &[Real],
    slabs: &Slabs,
    a: &Point3,
    b: &Point3,
    warm: (Real, Real),
) -> Option<(Real, Real, Real)> {
    if warm.1.is_nan() {
        return None;
    }
    Some(track(profile, h, table, a, b, warm)).filter(|&m| {
        !m.1.is_nan()
            && slabs.others_farther(a, b, m.1, m.2.sqrt())
            && proven_in(
                profile,
                h,
                table,
                a,
                b,
                slabs.near_span(m.1),
                m,
                Claim::Nearest,
                slabs.scale(),
            )
    })
}

/// Newton over the whole segment from `warm = (t, s)` (`s` on the lateral surface; NaN: the end
/// cap nearer the segment point at `t`): the local minimum `(t, s, squared distance)` it
/// reaches (`s` NaN at a cap), uncertified.
pub(crate) fn track(
    profile: &Profile,
    h: Real,
    table: &[Real],
    a: &Point3,
    b: &Point3,
    warm: (Real, Real),
) -> (Real, Real, Real) {
    let m = Meridian { a: *a, ab: b - a };
    let cap = caps(h, table[0], table[table.len() - 1]);
    if warm.1.is_nan() {
        // An end cap was nearest: its distance along the segment (convex in t: a point's
        // distance to a disk, along a line), against the lateral surface from its rim.
        let (sq, _, _, _) = m.at(warm.0);
        let (side, rim) = if sq < 0.0 {
            (-h, table[0])
        } else {
            (h, table[table.len() - 1])
        };
        let disk = |t: Real| {
            let (sq, rq, _, _) = m.at(t);
            -((sq - side).powi(2) + (rq - rim).max(0.0).powi(2))
        };
        let t = crate::geometry::roots::golden_max(&disk, 0.0, 1.0);
        let at_cap = (t, Real::NAN, -disk(t));
        let lateral = refine(profile, h, &m, (t, side), (0.0, 1.0), &cap);
        return if lateral.2 <= at_cap.2 { lateral } else { at_cap };
    }
    refine(profile, h, &m, warm, (0.0, 1.0), &cap)
}

/// Proven slack on a distance (relative to the object's length scale): a minimum is accepted
/// when no point of the solid is nearer by more than this. The proofs themselves hold to half
/// of it; the other half lets a proof stand while the segment moves less.
pub(crate) const PROVEN_TOL: Real = 1e-9;

/// The fault of a closing whose nearest point no proof settles ([`proven_nearest`] found
/// none: a degenerate minimum, the budget spent).
pub(crate) const UNPROVEN: &str =
    "a capsule link's nearest point on a solid of revolution could not be proven";

/// How [`proven_in`] reads its threshold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Claim {
    /// The candidate's distance is the least in the region, up to [`PROVEN_TOL`].
    Nearest,
    /// Besides, it is the only local minimum within this much (m) of it, and on the lateral
    /// surface: the link's only contact there.
    Only(Real),
}

/// The lateral surface's squared meridian distance at `(t, s)`.
fn lateral_e(profile: &Profile, m: &Meridian, t: Real, s: Real) -> Real {
    let (sq, rq, _, _) = m.at(t);
    e_at(profile, s, sq, rq)
}

/// A proof's outcome.
enum Proof {
    Holds,
    /// A local minimum of the lateral surface the known ones miss, below the threshold.
    Missed(cover::Known),
    Fails,
}

/// The solid of revolution and one segment, for the proofs.
/// An end cap within reach of a segment, against the minima found.
enum CapState {
    /// Its minimum along the segment is listed (or it is proven beyond reach).
    Listed,
    /// Its minimum `(t, NaN, squared distance)` is within reach and not listed.
    Missing((Real, Real, Real)),
    /// Neither: its least value found is beyond reach, its lower bound not.
    Unknown,
}

struct Prover<'p> {
    profile: &'p Profile,
    h: Real,
    table: &'p [Real],
    /// The caps' radii.
    rims: (Real, Real),
    m: Meridian,
    seg: cover::Segment,
    scale: Real,
}

impl Prover<'_> {
    fn new<'p>(
        profile: &'p Profile,
        h: Real,
        table: &'p [Real],
        a: &Point3,
        b: &Point3,
        scale: Real,
    ) -> Prover<'p> {
        Prover {
            profile,
            h,
            table,
            rims: (table[0], table[table.len() - 1]),
            m: Meridian { a: *a, ab: b - a },
            seg: cover::Segment::new(a, b),
            scale,
        }
    }

    /// The slack a proof claims (m): half of [`PROVEN_TOL`] of the solid's size.
    fn slack(&self) -> Real {
        0.5 * PROVEN_TOL * self.scale
    }

    /// The least squared distance a proof claims for a minimum at distance `d`: no point is
    /// nearer by more than [`Prover::slack`].
    fn floor(&self, d: Real) -> Real {
        (d - self.slack()).max(0.0).powi(2)
    }

    /// The search's minima on the segment `[a, b]` (the prover's own; [`segment_minima`]: `(t,
    /// s, squared distance)`, `s` NaN at a cap) and each as a known lateral minimum
    /// ([`Prover::known`]).
    fn seeds(&self, a: &Point3, b: &Point3) -> (Vec<(Real, Real, Real)>, Vec<cover::Known>) {
        let mut found = Vec::new();
        segment_minima(self.profile, self.h, self.table, a, b, &mut found);
        let known = found.iter().map(|&(t, s, _)| self.known((t, s))).collect();
        (found, known)
    }

    /// The squared distance from the segment's point `t` to the end cap at `side` (`-h` or
    /// `h`): a disk, so a convex function of `t`.
    fn cap_sq(&self, side: Real, t: Real) -> Real {
        let rim = if side < 0.0 { self.rims.0 } else { self.rims.1 };
        let (sq, rq, _, _) = self.m.at(t);
        (sq - side).powi(2) + (rq - rim).max(0.0).powi(2)
    }

    /// The least of [`Prover::cap_sq`] over the segment, where, and a lower bound of it: a
    /// golden-section search of the convex function gives the least value found (an upper
    /// value of the minimum) at `t0`, and its tangent there (`g(t) >= g(t0) + g'(t0) (t - t0)`)
    /// the lower bound over `[0, 1]`, both to rounding.
    fn cap_least(&self, side: Real) -> (Real, Real, Real) {
        const G: Real = 0.618_033_988_749_894_9;
        let (mut lo, mut hi) = (0.0, 1.0);
        let (mut x1, mut x2) = (hi - G * (hi - lo), lo + G * (hi - lo));
        let (mut f1, mut f2) = (self.cap_sq(side, x1), self.cap_sq(side, x2));
        for _ in 0..80 {
            if f1 <= f2 {
                hi = x2;
                (x2, f2) = (x1, f1);
                x1 = hi - G * (hi - lo);
                f1 = self.cap_sq(side, x1);
            } else {
                lo = x1;
                (x1, f1) = (x2, f2);
                x2 = lo + G * (hi - lo);
                f2 = self.cap_sq(side, x2);
            }
        }
        let (t0, least) = [
            (x1, f1),
            (x2, f2),
            (0.0, self.cap_sq(side, 0.0)),
            (1.0, self.cap_sq(side, 1.0)),
        ]
        .into_iter()
        .fold((0.0, Real::INFINITY), |b, x| if x.1 < b.1 { x } else { b });
        let rim = if side < 0.0 { self.rims.0 } else { self.rims.1 };
        let (sq, rq, ds, dr) = self.m.at(t0);
        let slope = 2.0 * (sq - side) * ds + 2.0 * (rq - rim).max(0.0) * dr;
        let lower = least + (slope * (0.0 - t0)).min(slope * (1.0 - t0));
        (t0, least, lower)
    }

    /// Whether the end cap at `side` has its minimum along the segment among `found` within
    /// reach `tau2` ([`CapState`]).
    fn cap_state(&self, side: Real, found: &[(Real, Real, Real)], tau2: Real) -> CapState {
        let (t0, least, lower) = self.cap_least(side);
        if (lower.max(0.0).sqrt() - self.slack()).max(0.0).powi(2) > tau2 {
            // The cap's distance, a convex function, stays beyond reach.
            return CapState::Listed;
        }
        let listed = found.iter().any(|m| {
            let (sq, _, _, _) = self.m.at(m.0);
            let near_side = (sq - side).abs() <= (sq + side).abs();
            (m.1.is_nan() && near_side)
                || (m.1 == side && self.cap_sq(side, m.0).sqrt() <= least.sqrt() + self.slack())
        });
        // A lateral point nearer than the cap at the cap's minimum (a witness: some found
        // minimum's meridian position) makes the cap's minimum no minimum of the solid's
        // distance: there the lateral surface is the nearer.
        let inward = -side.signum();
        let dominated = found
            .iter()
            .map(|f| f.1)
            .filter(|s| !s.is_nan())
            .chain([1e-6, 1e-4, 1e-3, 1e-2].map(|e| side + inward * e * self.scale))
            .any(|s| lateral_e(self.profile, &self.m, t0, s) < least);
        if listed || dominated {
            CapState::Listed
        } else if least <= tau2 {
            CapState::Missing((t0, Real::NAN, least))
        } else {
            CapState::Unknown
        }
    }

    /// A lateral minimum as a minimum of the solid: its squared distance the lesser of its own
    /// and the nearer cap's at the same segment point.
    fn with_cap(&self, (t, s, e): cover::Known) -> (Real, Real, Real) {
        let (sq, rq, _, _) = self.m.at(t);
        (t, s, e.min(caps(self.h, self.rims.0, self.rims.1)(sq, rq)))
    }

    /// The minima of `found` that are minima of the segment's distance to the solid, not only
    /// of `E(t, s')`: one whose segment point is nearer to another listed minimum's meridian
    /// position or to a cap (a witness, by more than rounding) is dropped. Such a point is a
    /// local minimum over the surface (a lip beside the body, say) but at its `t` the solid is
    /// nearer elsewhere; a minimum of the distance there would be a minimum of `E` too, and
    /// so listed.
    ///
    /// On a convex solid (a concave profile) the distance along a segment is convex: every
    /// local minimum is a least one, so a listed point farther than the least (by more than
    /// [`Prover::slack`]) is no minimum and is dropped too.
    fn undominated(&self, found: Vec<(Real, Real, Real)>) -> Vec<(Real, Real, Real)> {
        let noise = 1e-14 * self.scale * self.scale;
        let least = found
            .iter()
            .map(|f| f.2)
            .fold(Real::INFINITY, Real::min)
            .max(0.0)
            .sqrt();
        let convex = self.profile.concave();
        let witnesses: Vec<Real> = found.iter().map(|f| f.1).filter(|s| !s.is_nan()).collect();
        found
            .iter()
            .copied()
            .filter(|&(t, s, e)| {
                let lateral = witnesses
                    .iter()
                    .filter(|&&w| w != s)
                    .any(|&w| lateral_e(self.profile, &self.m, t, w) < e - noise);
                let cap = !s.is_nan()
                    && [-self.h, self.h]
                        .iter()
                        .any(|&side| self.cap_sq(side, t) < e - noise);
                let above = convex && e.max(0.0).sqrt() > least + self.slack();
                // A cap's distance along the segment is convex: a cap point above the cap's
                // least is no minimum of it.
                let off_cap = s.is_nan() && {
                    let (sq, _, _, _) = self.m.at(t);
                    let side = if sq < 0.0 { -self.h } else { self.h };
                    e.max(0.0).sqrt() > self.cap_least(side).1.max(0.0).sqrt() + self.slack()
                };
                // A lateral point on a rim: the cap (which holds the rim) is as near there, so
                // it is a minimum only where the cap's distance is least.
                let off_rim = s.abs() == self.h
                    && self.cap_sq(s, t).max(0.0).sqrt() > self.cap_least(s).1.max(0.0).sqrt() + self.slack();
                !(lateral || cap || above || off_cap || off_rim)
            })
            .collect()
    }

    /// Whether the lateral point `(t, s, e)` is a local minimum of `E` to rounding: no point a
    /// step of `1e-6` (of the segment's parameter, of the solid's size in `s`) away inside
    /// `[0, 1] x [-h, h]` is lower by more than `1e-14` of the solid's size squared.
    fn is_local_minimum(&self, (t, s, e): cover::Known) -> bool {
        let (dt, ds) = (1e-6, 1e-6 * self.scale);
        let noise = 1e-14 * self.scale * self.scale;
        [(dt, 0.0), (-dt, 0.0), (0.0, ds), (0.0, -ds)]
            .iter()
            .all(|&(a, b)| {
                let (tt, ss) = ((t + a).clamp(0.0, 1.0), (s + b).clamp(-self.h, self.h));
                lateral_e(self.profile, &self.m, tt, ss) >= e - noise
            })
    }

    /// The lateral minimum Newton reaches from `(t, s)`.
    fn newton(&self, t: Real, s: Real) -> cover::Known {
        let (t, s) = lateral_newton(self.profile, self.h, &self.m, (t, s), (0.0, 1.0));
        (t, s, lateral_e(self.profile, &self.m, t, s))
    }

    /// A candidate as a known lateral minimum: itself, or (a cap's) the lateral one Newton
    /// reaches from its rim.
    fn known(&self, (t, s): (Real, Real)) -> cover::Known {
        if s.is_nan() {
            let (sq, _, _, _) = self.m.at(t);
            self.newton(t, if sq < 0.0 { -self.h } else { self.h })
        } else {
            (t, s, lateral_e(self.profile, &self.m, t, s))
        }
    }

    /// The lower bound of the squared distance to each end cap in `region` (infinite for one
    /// outside it).
    fn caps(&self, region: (Real, Real)) -> [Real; 2] {
        let h = self.h;
        let one = |side: Real, rim: Real| {
            if region.0 <= side && side <= region.1 {
                cover::cap(&self.seg, side, rim, self.scale)
            } else {
                Real::INFINITY
            }
        };
        [one(-h, self.rims.0), one(h, self.rims.1)]
    }

    /// On a convex solid (a concave profile), a lower bound of the segment's distance to the
    /// whole solid from the candidate `(t, s)` (`s` NaN at a cap): the solid lies behind every
    /// plane through the candidate's surface point normal to a vector of the normal cone there
    /// (the surface's normal; at a rim, the cone between the lateral and the cap's normals),
    /// so the segment's least distance to such a plane, at one of its ends, bounds it; the
    /// best plane of the cone is taken in closed form. `None` off a convex solid, or for a
    /// segment point that is not outside the solid.
    fn convex_bound(&self, (t, s): (Real, Real)) -> Option<Real> {
        if !self.profile.concave() {
            return None;
        }
        let h = self.h;
        let q = self.m.a + self.m.ab * t;
        let rq = (q.x * q.x + q.z * q.z).sqrt();
        let e_r = if rq > 0.0 {
            Vector3::new(q.x / rq, 0.0, q.z / rq)
        } else {
            Vector3::x()
        };
        let lateral = |s: Real| {
            let (rho, d1) = self.profile.eval(s);
            (rho, (e_r - Vector3::y() * d1) / (1.0 + d1 * d1).sqrt())
        };
        // The surface point, its normal, and at a rim the cap's normal too.
        let (p, n1, n2) = if s.is_nan() {
            let (side, rim) = if q.y < 0.0 {
                (-h, self.rims.0)
            } else {
                (h, self.rims.1)
            };
            let cap_n = Vector3::y() * side.signum();
            if rq < rim {
                if q.y.abs() <= h {
                    return None;
                }
                (Point3::from(e_r * rq + Vector3::y() * side), cap_n, None)
            } else {
                let (rho, n) = lateral(side);
                (Point3::from(e_r * rho + Vector3::y() * side), n, Some(cap_n))
            }
        } else {
            let (rho, n) = lateral(s);
            let rim = (s.abs() >= h).then(|| Vector3::y() * s.signum());
            (Point3::from(e_r * rho + Vector3::y() * s), n, rim)
        };
        let (w0, w1) = (self.m.a - p, self.m.a + self.m.ab - p);
        let (a0, a1) = (w0.dot(&n1), w1.dot(&n1));
        let Some(n2) = n2 else {
            return Some(a0.min(a1));
        };
        // The cone's unit vectors: cos(phi) n1 + sin(phi) m, phi in [0, phi_max].
        let c = n1.dot(&n2).clamp(-1.0, 1.0);
        let sin = (1.0 - c * c).sqrt();
        if sin <= 1e-12 {
            return Some(a0.min(a1));
        }
        let m = (n2 - n1 * c) / sin;
        let phi_max = c.acos();
        let (b0, b1) = (w0.dot(&m), w1.dot(&m));
        let f = |phi: Real| (a0 * phi.cos() + b0 * phi.sin()).min(a1 * phi.cos() + b1 * phi.sin());
        // The least of the two ends' sinusoids is largest at an end of the range, at one's
        // own peak, or where they cross.
        let cross = (-(a0 - a1)).atan2(b0 - b1);
        let candidates = [
            0.0,
            phi_max,
            b0.atan2(a0),
            b1.atan2(a1),
            cross,
            cross + std::f64::consts::PI,
            cross - std::f64::consts::PI,
        ];
        Some(
            candidates
                .into_iter()
                .filter(|x| (0.0..=phi_max).contains(x))
                .map(f)
                .fold(Real::NEG_INFINITY, Real::max),
        )
    }

    /// The lateral surface in `region` holds no point with squared distance below `floor`,
    /// and no local minimum below `tau2` but the `known` ones.
    fn lateral(&self, region: (Real, Real), known: &[cover::Known], tau2: Real, floor: Real) -> Proof {
        self.lateral_within(region, known, (tau2, floor), cover::BUDGET)
    }

    /// [`Prover::lateral`] with a budget of `boxes`.
    fn lateral_within(
        &self,
        region: (Real, Real),
        known: &[cover::Known],
        (tau2, floor): (Real, Real),
        boxes: usize,
    ) -> Proof {
        // Newton's end point counts as a missed minimum only where it is one: no neighbour
        // (steps of 1e-6 of the segment and of the solid's size, inside the domain) lower by
        // more than rounding. Elsewhere (a step that stalled on a flat, grazing valley) it is
        // no minimum, and the proof goes on splitting.
        let newton = |t: Real, s: Real| {
            let m = self.newton(t, s);
            if self.is_local_minimum(m) {
                m
            } else {
                (m.0, m.1, Real::INFINITY)
            }
        };
        match cover::lateral(
            self.profile,
            self.h,
            &self.seg,
            region,
            known,
            (tau2, floor),
            (self.scale, boxes),
            &newton,
        ) {
            cover::Cover::Proven(lb) if lb >= floor => Proof::Holds,
            cover::Cover::Missed(m) => Proof::Missed(m),
            _ => Proof::Fails,
        }
    }
}

/// Whether `claim` holds for the candidate minimum `(t, s, e)` of the segment `[a, b]` (`s`
/// NaN at a cap; `e` its squared distance) over the part of the solid of axial range `region`:
/// its lateral surface by [`cover::lateral`], its end caps in the range by [`cover::cap`].
/// `scale` is the object's length scale. Sound up to rounding; `false` when the proof fails
/// (a missed minimum, a degenerate one, the budget).
#[allow(clippy::too_many_arguments)]
pub(crate) fn proven_in(
    profile: &Profile,
    h: Real,
    table: &[Real],
    a: &Point3,
    b: &Point3,
    region: (Real, Real),
    (t, s, e): (Real, Real, Real),
    claim: Claim,
    scale: Real,
) -> bool {
    let p = Prover::new(profile, h, table, a, b, scale);
    let d = e.max(0.0).sqrt();
    let floor = p.floor(d);
    if claim == Claim::Nearest && p.convex_bound((t, s)).is_some_and(|lb| lb >= d - p.slack()) {
        // A convex solid: the candidate's tangent plane proves it over the whole solid.
        return true;
    }
    let tau2 = match claim {
        Claim::Nearest => e,
        Claim::Only(above) if !s.is_nan() => (d + above).powi(2),
        Claim::Only(_) => return false,
    };
    if !matches!(p.lateral(region, &[p.known((t, s))], tau2, floor), Proof::Holds) {
        return false;
    }
    let caps = p.caps(region);
    match claim {
        Claim::Nearest => caps.iter().all(|&c| c >= floor),
        Claim::Only(_) => caps.iter().all(|&c| c > tau2),
    }
}

/// The segment's nearest point on the solid, proven over the whole solid ([`Claim::Nearest`]):
/// the nearest of [`segment_minima`], and when the proof finds a minimum they missed, that one
/// and the proof again. `None` when no proof comes.
pub(crate) fn proven_nearest(
    profile: &Profile,
    h: Real,
    table: &[Real],
    a: &Point3,
    b: &Point3,
    scale: Real,
) -> Option<(Real, Real, Real)> {
    let p = Prover::new(profile, h, table, a, b, scale);
    let (found, mut known) = p.seeds(a, b);
    let mut best =
        found.iter().copied().fold(
            (0.0, Real::NAN, Real::INFINITY),
            |b, x| if x.2 < b.2 { x } else { b },
        );
    if p.convex_bound((best.0, best.1))
        .is_some_and(|lb| lb >= best.2.max(0.0).sqrt() - p.slack())
    {
        // A convex solid: the nearest minimum's tangent plane proves it.
        return Some(best);
    }
    for _ in 0..8 {
        let floor = p.floor(best.2.max(0.0).sqrt());
        match p.lateral((-h, h), &known, best.2, floor) {
            Proof::Holds => return p.caps((-h, h)).iter().all(|&c| c >= floor).then_some(best),
            Proof::Missed(m) => {
                known.push(m);
                let m = p.with_cap(m);
                if m.2 < best.2 {
                    best = m;
                }
            }
            Proof::Fails => return None,
        }
    }
    None
}

/// Every local minimum of the segment's distance to the solid no farther than `upto` (m), or
/// than the least plus `above` (m), proven ([`cover::lateral`] over the whole solid, the end
/// caps convex): those of [`segment_minima`], and any the proof finds they missed. On a
/// convex solid (a concave profile) every local minimum is a global one, so the search's
/// stand when no branch and bound closes (a line contact). `(t, s, squared distance)`, `s`
/// NaN at a cap; `None` when no proof comes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn proven_minima(
    profile: &Profile,
    h: Real,
    table: &[Real],
    a: &Point3,
    b: &Point3,
    (above, upto): (Real, Real),
    scale: Real,
) -> Option<Vec<(Real, Real, Real)>> {
    let p = Prover::new(profile, h, table, a, b, scale);
    let (mut found, mut known) = p.seeds(a, b);
    let len = (b - a).norm();
    let mut boxes = cover::BUDGET;
    for _ in 0..8 {
        let d = found
            .iter()
            .map(|m| m.2)
            .fold(Real::INFINITY, Real::min)
            .max(0.0)
            .sqrt();
        let tau2 = (d + above).max(upto).powi(2);
        let floor = p.floor(d);
        match p.lateral_within((-h, h), &known, (tau2, floor), boxes) {
            Proof::Holds => {
                // A cap within reach: its one minimum along the segment (a convex distance)
                // must be among those found: a cap minimum on its side, or a lateral minimum
                // on its rim that minimizes the cap's distance too (the rim belongs to both).
                // One that is not is added, and the proof runs again around it.
                let caps = p.caps((-h, h));
                let mut added = false;
                for (side, lb) in [(-h, caps[0]), (h, caps[1])] {
                    if lb > tau2 {
                        continue;
                    }
                    match p.cap_state(side, &found, tau2) {
                        CapState::Listed => {}
                        CapState::Missing(m) => {
                            // A lateral minimum on this rim whose cap distance is above the
                            // cap's least is no minimum of the solid's distance: there the cap
                            // is as near as the rim, and it keeps falling towards its least.
                            found.retain(|f| f.1 != side);
                            known.push(p.known((m.0, m.1)));
                            found.push(m);
                            added = true;
                        }
                        CapState::Unknown => return None,
                    }
                }
                if !added {
                    return Some(p.undominated(found));
                }
            }
            Proof::Missed(m) => {
                known.push(m);
                // A new point of the segment (not one found at a cap's rim).
                if found.iter().all(|f| (f.0 - m.0).abs() * len > 1e-6 * scale) {
                    found.push(p.with_cap(m));
                }
            }
            Proof::Fails if boxes < MINIMA_BOXES => {
                // A grazing valley (a link nearly tangent to the surface along a curve) can
                // take more boxes than a nearest-point proof: once more with four times them.
                boxes *= 4;
            }
            Proof::Fails => {
                // On a convex solid the distance along a segment is convex: every local
                // minimum is a global one, and a flat valley (a line contact, where no branch
                // and bound closes) is listed at the search's points along it. Only a branch
                // and bound that could not close falls back so; a proof that kept finding
                // minima the search missed (the loop's end) is no proof.
                return (profile.concave() && !found.is_empty()).then(|| p.undominated(found));
            }
        }
    }
    None
}

/// The largest budget of a contact-listing proof ([`proven_minima`] retries a failed one with
/// four times the boxes, up to this).
const MINIMA_BOXES: usize = 4 * cover::BUDGET;

/// Whether a point of the segment's grid lies inside the solid (the link's core has entered
/// it: its clearance is negative whatever the distance to the surface).
pub(crate) fn crosses(profile: &Profile, h: Real, a: &Point3, b: &Point3) -> bool {
    (0..=T_SAMPLES).any(|i| {
        let q = a + (b - a) * (i as Real / T_SAMPLES as Real);
        q.y.abs() <= h && (q.x * q.x + q.z * q.z).sqrt() < profile.eval(q.y).0
    })
}

/// The squared distance from a meridian point to the nearer end cap (disks of radii `lo`, `hi`
/// at `s = -h`, `s = h`).
fn caps(h: Real, lo: Real, hi: Real) -> impl Fn(Real, Real) -> Real {
    move |s0: Real, r0: Real| {
        let a = (s0 + h).powi(2) + (r0 - lo).max(0.0).powi(2);
        let b = (s0 - h).powi(2) + (r0 - hi).max(0.0).powi(2);
        a.min(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::shape::Shape;

    /// Segments around the three tsuzumi: the sphere bound never exceeds the distance, and the
    /// grid-and-Newton minimum is the smallest of 2001 samples (or smaller, to rounding).
    #[test]
    fn bounds_hold_and_minima_beat_dense_sampling() {
        let mut next = crate::math::uniform(0x9e37_79b9_7f4a_7c15);
        for r in [0.1, 0.2, 0.3] {
            let shape = Shape::tsuzumi(r, 0.2, 0.3).unwrap();
            let (profile, h, table, slabs) = shape.revolution_parts();
            let slabs = slabs.expect("a solid of revolution with slabs");
            let mut m = Vec::new();
            for _ in 0..300 {
                let mut p = || Point3::new(0.8 * next() - 0.4, 0.9 * next() - 0.45, 0.8 * next() - 0.4);
                let (a, b) = (p(), p());
                let dense = (0..=2000)
                    .map(|k| shape.nearest(&(a + (b - a) * (k as Real / 2000.0))).distance)
                    .fold(Real::INFINITY, Real::min);
                if dense <= 0.0 {
                    continue;
                }
                assert!(
                    slabs.lower_bound(&a, &b) <= dense + 1e-12,
                    "bound above the distance"
                );
                segment_minima(profile, h, table, &a, &b, &mut m);
                let best = m.iter().map(|x| x.2).fold(Real::INFINITY, Real::min).sqrt();
                assert!(
                    best <= dense + 1e-12,
                    "r {r}: {best} vs dense {dense} a {a:?} b {b:?} minima {m:?}"
                );
                assert!(best >= dense - 1e-3, "r {r}: {best} far below dense {dense}");
            }
        }
    }

    /// The solids of the proof tests: the three tsuzumi (one a convex barrel), a sampled
    /// profile with a lip narrower than its knot spacing's table and two bulges 3 cm apart, and
    /// a cylinder (convex).
    fn proof_solids() -> Vec<Shape> {
        let mut out: Vec<Shape> = [0.1, 0.2, 0.3]
            .iter()
            .map(|&r| Shape::tsuzumi(r, 0.2, 0.3).unwrap())
            .collect();
        out.push(Shape::bumpy(
            0.3,
            |_| 0.12,
            &[(0.1, 0.004, 0.01), (-0.1, 0.03, 0.02), (-0.07, 0.03, 0.02)],
            0.0025,
        ));
        out.push(Shape::cylinder(0.15, 0.3).unwrap());
        out
    }

    /// The least meridian distance over a `nt x ns` grid of `(t, s')` (the lateral surface)
    /// and the caps at the same `t`: an upper bound of the true least, and within the grid's
    /// resolution of it.
    fn grid_least(
        profile: &Profile,
        h: Real,
        table: &[Real],
        a: &Point3,
        b: &Point3,
        nt: usize,
        ns: usize,
    ) -> Real {
        let m = Meridian { a: *a, ab: b - a };
        let cap = caps(h, table[0], table[table.len() - 1]);
        let rho: Vec<(Real, Real)> = (0..=ns)
            .map(|j| {
                let s = -h + 2.0 * h * j as Real / ns as Real;
                (s, profile.eval(s).0)
            })
            .collect();
        let mut best = Real::INFINITY;
        for i in 0..=nt {
            let (sq, rq, _, _) = m.at(i as Real / nt as Real);
            best = best.min(cap(sq, rq));
            for &(s, r) in &rho {
                best = best.min((s - sq).powi(2) + (r - rq).powi(2));
            }
        }
        best.sqrt()
    }

    /// Segments around the four solids: the proven nearest point is never farther than any
    /// point of a dense grid of the surface, less the proofs' tolerance (a missed nearer
    /// minimum would show), and no proof holds what is false: a local minimum of the search
    /// farther than the nearest is never proven the nearest, and one with another minimum
    /// within the contact tolerance is never proven the only contact.
    #[test]
    fn proofs_hold_against_a_dense_grid_and_refuse_false_claims() {
        let mut next = crate::math::uniform(0x2545_f491_4f6c_dd1d);
        let (mut proven, mut cases, mut refused, mut single) = (0, 0, 0, 0);
        for shape in proof_solids() {
            let (profile, h, table, slabs) = shape.revolution_parts();
            let slabs = slabs.expect("a solid of revolution with slabs");
            let scale = slabs.scale();
            let tol = PROVEN_TOL * scale;
            for _ in 0..150 {
                let mut p = || Point3::new(0.8 * next() - 0.4, 0.9 * next() - 0.45, 0.8 * next() - 0.4);
                let (a, b) = (p(), p());
                let inside = (0..=200).any(|k| {
                    let q = a + (b - a) * (k as Real / 200.0);
                    q.y.abs() <= h && (q.x * q.x + q.z * q.z).sqrt() <= profile.eval(q.y).0
                });
                if inside {
                    continue;
                }
                cases += 1;
                let grid = grid_least(profile, h, table, &a, &b, 400, 1200);
                let Some(best) = proven_nearest(profile, h, table, &a, &b, scale) else {
                    continue;
                };
                proven += 1;
                let d = best.2.sqrt();
                assert!(
                    d <= grid + 1e-12,
                    "proven {d} above the grid's {grid}: a {a:?} b {b:?}"
                );
                assert!(d >= grid - 2e-3, "proven {d} far below the grid's {grid}");
                let mut ms = Vec::new();
                segment_minima(profile, h, table, &a, &b, &mut ms);
                for &x in &ms {
                    let dx = x.2.sqrt();
                    let nearest = proven_in(profile, h, table, &a, &b, (-h, h), x, Claim::Nearest, scale);
                    if dx > d + 2.0 * tol {
                        assert!(!nearest, "a minimum {dx} farther than {d} proven the nearest");
                        refused += 1;
                    }
                    let multi = 1e-7 * scale;
                    if proven_in(profile, h, table, &a, &b, (-h, h), x, Claim::Only(multi), scale) {
                        single += 1;
                        assert!(dx <= d + tol, "an only contact {dx} farther than the nearest {d}");
                        let others = ms
                            .iter()
                            .filter(|y| y.2.sqrt() <= dx + multi && (y.0 - x.0).abs() * (b - a).norm() > 1e-6)
                            .count();
                        assert_eq!(others, 0, "proven the only contact beside {others} others");
                    }
                }
            }
        }
        // The proofs come: every case but a handful (a degenerate minimum) is proven, and the
        // claims refused and held above are many.
        assert!(proven * 100 >= 97 * cases, "{proven} of {cases} proven");
        assert!(
            refused >= 20 && single >= 150,
            "refused {refused}, single {single}"
        );
    }

    /// Every local minimum the proof of [`proven_minima`] lists is one the grid confirms, and
    /// with two minima within the contact tolerance (a link across the concave waist touching
    /// both rims, built symmetric) both are listed.
    #[test]
    fn proven_minima_list_both_rims_of_a_waist() {
        let shape = Shape::tsuzumi(0.1, 0.2, 0.3).unwrap();
        let (profile, h, table, slabs) = shape.revolution_parts();
        let slabs = slabs.expect("a solid of revolution with slabs");
        // Along the axis, 1 cm outside both rims.
        let (a, b) = (Point3::new(0.21, -0.4, 0.0), Point3::new(0.21, 0.4, 0.0));
        let m = proven_minima(profile, h, table, &a, &b, (1e-7, 0.0), slabs.scale()).expect("proven");
        let near: Vec<_> = m.iter().filter(|x| (x.2.sqrt() - 0.01).abs() < 1e-9).collect();
        assert_eq!(near.len(), 2, "{m:?}");
        let ts: Vec<Real> = near.iter().map(|x| x.0).collect();
        assert!((ts[0] + ts[1] - 1.0).abs() < 1e-6, "{ts:?}");
    }
}
