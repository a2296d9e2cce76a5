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
//!   lies in [`SLABS`] spheres on its axis, one per slab of `s`, each holding its slab's
//!   largest sampled radius (with a margin), so the distance to the nearest sphere bounds the
//!   distance to the solid from below at the cost of a point-segment distance per sphere.
//! - **Near**, the distance is found on a grid of [`T_SAMPLES`] segment points, each searched
//!   over the profile table outward from its own `s` until the axial gap alone exceeds the best
//!   distance so far, and every local minimum along the segment is refined by Newton's method on
//!   `E` in `(t, s')`, to rounding.
//! - **In a link's plane** ([`PlaneCut`]) each slab, and each quarter of a slab, bounds the
//!   part of the solid that can come within a link radius of the plane by a disk there, for
//!   the closing's start.

use super::profile::Profile;
use crate::math::{Point3, Real, Vector3};

/// Slabs (and bounding spheres) per solid of revolution.
pub const SLABS: usize = 32;
/// Samples of the profile per slab for its largest radius.
const SLAB_SAMPLES: usize = 16;
/// Relative margin on a slab's sampled largest radius (the profile between samples).
const SLAB_MARGIN: Real = 1e-3;
/// Segment points of the near-field grid.
pub const T_SAMPLES: usize = 16;

/// The bounding spheres of a solid of revolution about local `y`, per slab of its axis.
#[derive(Clone, Debug)]
pub(crate) struct Slabs {
    /// Per slab: `(centre s, radius)`.
    spheres: Vec<(Real, Real)>,
    /// Per slab: its largest radius (with the same margin).
    radii: Vec<Real>,
    /// Per part of each slab ([`SUB`] per slab, in order): its largest radius, bounded the
    /// same way over its own samples.
    sub_radii: Vec<Real>,
    /// The largest of `radii`.
    r_max: Real,
    /// Every radius is a proven bound (the profile's closed-form largest radius,
    /// [`Profile::max_on`]). A function profile's radii are sampled estimates: its solid then
    /// takes the general path ([`Slabs::proven`]).
    proven: bool,
    /// The half-length.
    h: Real,
}

/// Slabs on either side of a tracked minimum's own that it covers itself (the far-slab
/// certificate bounds the rest).
const NEAR: Real = 4.0;

/// Parts per slab of [`PlaneCut::parts`] (each over a quarter of the slab's samples).
const SUB: usize = 4;

impl Slabs {
    /// The spheres of `profile` over `[-h, h]`.
    pub(crate) fn new(profile: &Profile, h: Real) -> Self {
        let ds = 2.0 * h / SLABS as Real;
        let mut radii = Vec::with_capacity(SLABS);
        let mut sub_radii = Vec::with_capacity(SLABS * SUB);
        let spheres = (0..SLABS)
            .map(|k| {
                let lo = -h + ds * k as Real;
                let samples: Vec<(Real, Real)> = (0..=SLAB_SAMPLES)
                    .map(|i| profile.eval(lo + ds * i as Real / SLAB_SAMPLES as Real))
                    .collect();
                let slope = samples.iter().map(|x| x.1.abs()).fold(0.0, Real::max);
                // The largest radius over `[a, b]`: in closed form where the profile has one
                // (constant, tsuzumi, sampled); for a function profile an estimate from its
                // samples there plus the largest sampled slope times the sample gap, which
                // nothing proves (a lip between samples): such slabs are not `proven`, and
                // the fast path does not use them (docs/method.md).
                let bound = |a: Real, b: Real, part: &[(Real, Real)]| {
                    let rmax = profile.max_on(a, b).unwrap_or_else(|| {
                        part.iter().map(|x| x.0).fold(0.0, Real::max) + slope * ds / SLAB_SAMPLES as Real
                    });
                    rmax + SLAB_MARGIN * rmax
                };
                let per = SLAB_SAMPLES / SUB;
                let sub_ds = ds / SUB as Real;
                sub_radii.extend((0..SUB).map(|j| {
                    let a = lo + sub_ds * j as Real;
                    bound(a, a + sub_ds, &samples[j * per..=(j + 1) * per])
                }));
                let rmax = bound(lo, lo + ds, &samples);
                radii.push(rmax);
                (lo + 0.5 * ds, (rmax * rmax + 0.25 * ds * ds).sqrt())
            })
            .collect::<Vec<(Real, Real)>>();
        let r_max = radii.iter().copied().fold(0.0, Real::max);
        Self {
            spheres,
            radii,
            sub_radii,
            r_max,
            h,
            proven: profile.max_on(-h, h).is_some(),
        }
    }

    /// Whether the bounds are proven for the profile: the fast path's lower bounds (the
    /// spheres, the far-slab gap, the plane disks) rest on them, so the closing and the
    /// clearance use that path only then, and the general one otherwise.
    pub(crate) fn proven(&self) -> bool {
        self.proven
    }

    /// A slab's width along the axis.
    fn width(&self) -> Real {
        2.0 * self.h / SLABS as Real
    }

    /// The slabs within [`NEAR`] slab widths of `s` along the axis (their mid-planes): an index
    /// range, empty for a NaN `s`. A tracked minimum at `s` covers these itself.
    pub(crate) fn near(&self, s: Real) -> (i64, i64) {
        if s.is_nan() {
            return (1, 0);
        }
        let x = (s + self.h) / self.width() - 0.5;
        ((x - NEAR).ceil() as i64, (x + NEAR).floor() as i64)
    }

    /// A lower bound of the distance from the segment `[a, b]` to the part of the solid in the
    /// slabs not [`Slabs::near`] `s`, capped at `up_to` (the bound is only needed up to it):
    /// per slab the meridian distance to its rectangle `[s_k, s_k+1] x [0, rho_max]`. Points of
    /// the segment axially farther than `up_to` from the slab are farther than `up_to`; the
    /// others are bounded by the segment's smallest axial gap and their own smallest distance
    /// from the axis (the square root of a quadratic, minimized in closed form). A lower bound
    /// of a 1-Lipschitz distance, so it stays one, less the motion, as the segment moves.
    pub(crate) fn far_gap(&self, a: &Point3, b: &Point3, s: Real, up_to: Real) -> Real {
        let ds = self.width();
        let (s_lo, s_hi) = (a.y.min(b.y), a.y.max(b.y));
        // r(t)^2 = qa t^2 + 2 qb t + qc: the segment's squared distance from the axis.
        let (ax, az, bx, bz) = (a.x, a.z, b.x - a.x, b.z - a.z);
        let (qa, qb, qc) = (bx * bx + bz * bz, ax * bx + az * bz, ax * ax + az * az);
        let r_min = |t0: Real, t1: Real| {
            let t = if qa > 0.0 { (-qb / qa).clamp(t0, t1) } else { t0 };
            (qa * t * t + 2.0 * qb * t + qc).max(0.0).sqrt()
        };
        let (ya, dy) = (a.y, b.y - a.y);
        let (k0, k1) = self.near(s);
        let mut best = Real::INFINITY;
        for (k, (&(mid, _), &rmax)) in self.spheres.iter().zip(&self.radii).enumerate() {
            if (k0..=k1).contains(&(k as i64)) {
                continue;
            }
            let (k_lo, k_hi) = (mid - 0.5 * ds, mid + 0.5 * ds);
            let gs = (k_lo - s_hi).max(s_lo - k_hi).max(0.0);
            if gs >= up_to {
                best = best.min(gs);
                continue;
            }
            // The segment's parameters axially within `up_to` of the slab.
            let (w_lo, w_hi) = (k_lo - up_to, k_hi + up_to);
            let (t0, t1) = if dy.abs() > 0.0 {
                let (u, v) = ((w_lo - ya) / dy, (w_hi - ya) / dy);
                (u.min(v).max(0.0), u.max(v).min(1.0))
            } else {
                (0.0, 1.0)
            };
            let lb = if t0 > t1 {
                up_to
            } else {
                let gr = (r_min(t0, t1) - rmax).max(0.0);
                (gs * gs + gr * gr).sqrt().min(up_to)
            };
            best = best.min(lb);
        }
        best
    }

    /// Whether no slab beyond those [`Slabs::near`] `s` can hold a point nearer to the segment
    /// `[a, b]` than `d` ([`Slabs::far_gap`] up to twice `d`).
    pub(crate) fn others_farther(&self, a: &Point3, b: &Point3, s: Real, d: Real) -> bool {
        self.far_gap(a, b, s, 2.0 * d) > d
    }

    /// The solid cut by the plane through `pivot` normal to `w` (unit) for capsules of radius
    /// `rc` whose core lies in that plane: see [`PlaneCut`]. The plane must be finite.
    pub(crate) fn plane_cut(&self, pivot: &Point3, w: &Vector3, rc: Real) -> PlaneCut<'_> {
        let wy = w.y;
        PlaneCut {
            slabs: self,
            w: *w,
            wy,
            zp: w.dot(&pivot.coords),
            sin: (1.0 - wy * wy).max(0.0).sqrt(),
            rc,
            ds: self.width(),
        }
    }

    /// A lower bound of the distance from the segment `[a, b]` (local frame) to the solid.
    pub(crate) fn lower_bound(&self, a: &Point3, b: &Point3) -> Real {
        let ab = b - a;
        let l2 = ab.norm_squared();
        self.spheres
            .iter()
            .map(|&(s, r)| {
                let c = Point3::new(0.0, s, 0.0);
                let t = if l2 > 0.0 {
                    ((c - a).dot(&ab) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a + ab * t - c).norm() - r
            })
            .fold(Real::INFINITY, Real::min)
    }
}

/// Disks in a plane, one per slab (or part of a slab, [`SUB`] per slab) that can come within
/// `rc` of it: `(centre, radius, s)`, the centre in the plane and `s` the axial coordinate of
/// the part there. A capsule of radius `rc` whose core lies in the plane touches the solid only
/// where its core comes within `radius` of a centre. A slab's disk holds its parts' disks.
///
/// The points of a part are `s y + rho e` (`e` normal to the axis `y`, `rho <= rho_max`). Such a
/// point lies `z = w_y s - w . pivot + rho (w . e)` off the plane, `|w . e| <= sin` (the angle
/// between the axis and `w`), so only the `s` with `|w_y s - w . pivot| <= rc + rho_max sin` can
/// touch, and no point is nearer the plane than `dz`, that distance's least over them less
/// `rho_max sin`. Its projection onto the plane lies within `rho_max` of the projected axis
/// point, which moves by `sin` per unit of `s`: within `rho_max + sin |S| / 2` of the projection
/// at the middle of that range `S`. A core point in the plane within `rc` of the point is within
/// `sqrt(rc^2 - dz^2)` of its projection (Pythagoras about the plane), so within the sum of the
/// two of the centre.
pub(crate) struct PlaneCut<'s> {
    slabs: &'s Slabs,
    w: Vector3,
    wy: Real,
    zp: Real,
    sin: Real,
    rc: Real,
    ds: Real,
}

impl PlaneCut<'_> {
    /// The disk of the axial range `[lo, hi]` of largest radius `rho`.
    fn disk(&self, lo: Real, hi: Real, rho: Real) -> Option<(Point3, Real, Real)> {
        let (wy, zp, sin, rc) = (self.wy, self.zp, self.sin, self.rc);
        let reach = rc + rho * sin;
        let (s0, s1) = if wy != 0.0 {
            let (u, v) = ((zp - reach) / wy, (zp + reach) / wy);
            (lo.max(u.min(v)), hi.min(u.max(v)))
        } else if zp.abs() <= reach {
            (lo, hi)
        } else {
            return None;
        };
        if s0.is_nan() || s1.is_nan() || s0 > s1 {
            return None;
        }
        let (f0, f1) = (wy * s0 - zp, wy * s1 - zp);
        let z_min = if f0 * f1 <= 0.0 {
            0.0
        } else {
            f0.abs().min(f1.abs())
        };
        let dz = (z_min - rho * sin).max(0.0);
        if dz >= rc {
            return None;
        }
        let sm = 0.5 * (s0 + s1);
        let centre = Point3::new(0.0, sm, 0.0) - self.w * (wy * sm - zp);
        let radius = rho + 0.5 * (s1 - s0) * sin + (rc * rc - dz * dz).sqrt();
        Some((centre, radius, sm))
    }

    /// The slabs that may have a disk (the others lie farther than `rc` from the plane): those
    /// whose axial range meets the band's, widened by a slab either side against rounding.
    pub(crate) fn candidates(&self) -> std::ops::Range<usize> {
        let reach = self.rc + self.slabs.r_max * self.sin;
        let (u, v) = ((self.zp - reach) / self.wy, (self.zp + reach) / self.wy);
        let (lo, hi) = (u.min(v), u.max(v));
        if !(lo.is_finite() && hi.is_finite() && self.ds > 0.0) {
            return 0..SLABS;
        }
        // In floating point: an index this far out would overflow an integer.
        let k = |s: Real| ((s + self.slabs.h) / self.ds).floor();
        let (a, b) = (k(lo) - 1.0, k(hi) + 1.0);
        let n = SLABS as Real;
        if !(b >= 0.0 && a < n) {
            return 0..0;
        }
        a.max(0.0) as usize..(b + 1.0).min(n) as usize
    }

    /// The disk of slab `k`.
    pub(crate) fn slab(&self, k: usize) -> Option<(Point3, Real, Real)> {
        let mid = self.slabs.spheres[k].0;
        self.disk(mid - 0.5 * self.ds, mid + 0.5 * self.ds, self.slabs.radii[k])
    }

    /// The disks of slab `k`'s parts.
    pub(crate) fn parts(&self, k: usize) -> impl Iterator<Item = (Point3, Real, Real)> + '_ {
        let lo = self.slabs.spheres[k].0 - 0.5 * self.ds;
        let part = self.ds / SUB as Real;
        (0..SUB).filter_map(move |j| {
            let rho = self.slabs.sub_radii[k * SUB + j];
            self.disk(lo + part * j as Real, lo + part * (j + 1) as Real, rho)
        })
    }
}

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

/// The nearest of [`segment_minima`]: `(t, s, squared distance)` (`s` NaN at a cap).
pub(crate) fn nearest_minimum(
    profile: &Profile,
    h: Real,
    table: &[Real],
    a: &Point3,
    b: &Point3,
) -> (Real, Real, Real) {
    let mut m = Vec::new();
    segment_minima(profile, h, table, a, b, &mut m);
    m.into_iter().fold(
        (0.0, Real::NAN, Real::INFINITY),
        |b, x| if x.2 < b.2 { x } else { b },
    )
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
        let t = super::roots::golden_max(&f, t_lo, t_hi);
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
/// lateral surface): Newton over the whole segment from it, accepted only when no slab beyond
/// its neighbours can hold a nearer point ([`Slabs::others_farther`]). `None`: search the grid.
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
    Some(track(profile, h, table, a, b, warm))
        .filter(|&(_, s, e)| !s.is_nan() && slabs.others_farther(a, b, s, e.sqrt()))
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
        let t = super::roots::golden_max(&disk, 0.0, 1.0);
        let at_cap = (t, Real::NAN, -disk(t));
        let lateral = refine(profile, h, &m, (t, side), (0.0, 1.0), &cap);
        return if lateral.2 <= at_cap.2 { lateral } else { at_cap };
    }
    refine(profile, h, &m, warm, (0.0, 1.0), &cap)
}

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
    use crate::geometry::Shape;

    /// The plane cut holds every in-plane core point within `rc` of the solid: random planes
    /// (normal, oblique and along the axis), capsule radii and points of the solid (its surface
    /// half the time), each offset in the plane as far as `rc` allows, lie in a part's disk and
    /// in its slab's; the parts' disks lie in their slab's (the start's pruning), and slabs
    /// outside the candidates have no disk.
    #[test]
    fn plane_disks_hold_the_solid_near_the_plane() {
        let mut next = crate::math::uniform(0x6a09_e667_f3bc_c908);
        let mut held = 0;
        for r in [0.1, 0.2, 0.3] {
            let shape = Shape::tsuzumi(r, 0.2, 0.3).unwrap();
            let super::super::shape::Kind::Revolution {
                profile,
                half_length: h,
                slabs,
                ..
            } = &shape.kind
            else {
                panic!("a solid of revolution")
            };
            for i in 0..60 {
                let tilt = match i % 4 {
                    0 => 0.1 * next(),
                    1 => 1.5 * next(),
                    2 => std::f64::consts::FRAC_PI_2,
                    _ => 0.0,
                };
                let az = std::f64::consts::TAU * next();
                let w = Vector3::new(tilt.sin() * az.cos(), tilt.cos(), tilt.sin() * az.sin());
                let pivot = Point3::new(0.6 * next() - 0.3, 0.6 * next() - 0.3, 0.6 * next() - 0.3);
                let rc = 0.005 + 0.04 * next();
                let cut = slabs.plane_cut(&pivot, &w, rc);
                let cands = cut.candidates();
                for k in 0..SLABS {
                    let Some((cs, rs, _)) = cut.slab(k) else {
                        continue;
                    };
                    assert!(cands.contains(&k), "slab {k} has a disk outside {cands:?}");
                    for (cp, rp, _) in cut.parts(k) {
                        assert!((cp - cs).norm() + rp <= rs + 1e-12, "a part outside its slab");
                    }
                }
                for _ in 0..400 {
                    let sv = (2.0 * next() - 1.0) * h;
                    let rho = profile.eval(sv).0 * if next() < 0.5 { 1.0 } else { next().sqrt() };
                    let phi = std::f64::consts::TAU * next();
                    let y = Point3::new(rho * phi.cos(), sv, rho * phi.sin());
                    let z = w.dot(&(y - pivot));
                    if z.abs() >= rc {
                        continue;
                    }
                    // An in-plane direction, and the farthest core point within rc of y.
                    let u = w
                        .cross(&Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5))
                        .normalize();
                    let x = y - w * z + u * (rc * rc - z * z).sqrt();
                    let k = (((sv + h) / (2.0 * h / SLABS as Real)).floor() as usize).min(SLABS - 1);
                    let (cs, rs, _) = cut.slab(k).expect("the slab holding y has a disk");
                    assert!(
                        (x - cs).norm() <= rs + 1e-12,
                        "slab {k}: {} > {rs}",
                        (x - cs).norm()
                    );
                    assert!(
                        cut.parts(k).any(|(c, r, _)| (x - c).norm() <= r + 1e-12),
                        "no part of slab {k} holds the point"
                    );
                    held += 1;
                }
            }
        }
        assert!(held > 5000, "{held} points");
    }

    /// Segments around the three tsuzumi: the sphere bound never exceeds the distance, and the
    /// grid-and-Newton minimum is the smallest of 2001 samples (or smaller, to rounding).
    #[test]
    fn bounds_hold_and_minima_beat_dense_sampling() {
        let mut next = crate::math::uniform(0x9e37_79b9_7f4a_7c15);
        for r in [0.1, 0.2, 0.3] {
            let shape = Shape::tsuzumi(r, 0.2, 0.3).unwrap();
            let super::super::shape::Kind::Revolution {
                profile,
                half_length,
                table,
                slabs,
            } = &shape.kind
            else {
                panic!("a solid of revolution")
            };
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
                segment_minima(profile, *half_length, table, &a, &b, &mut m);
                let best = m.iter().map(|x| x.2).fold(Real::INFINITY, Real::min).sqrt();
                assert!(
                    best <= dense + 1e-12,
                    "r {r}: {best} vs dense {dense} a {a:?} b {b:?} minima {m:?}"
                );
                assert!(best >= dense - 1e-3, "r {r}: {best} far below dense {dense}");
            }
        }
    }
}
