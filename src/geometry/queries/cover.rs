//! Proofs about a segment's distance minima on a solid of revolution: that the minima a search
//! found are all there are below a threshold, by branch and bound on interval bounds.
//!
//! In the meridian half-plane a segment point is `(s(t), r(t))` and the squared distance to the
//! lateral surface at `s'` is `E(t, s') = u^2 + v^2`, `u = s' - s(t)`, `v = rho(s') - r(t)`
//! (`queries/revolution.rs`). Over a box `T x S` of `(t, s')`, interval ranges of `s, r, r',
//! r''` ([`Segment`]: `s` is linear, `r` the square root of a convex quadratic, `r'` increasing,
//! `r'' = c / r^3`) and of `rho, rho', rho''` ([`Profile::ranges_on`], closed form) settle the
//! box in one of these ways:
//!
//! - **discharged**: the lower bound `gap(u)^2 + gap(v)^2` of `E` (`gap` the distance of the
//!   range from 0), or the mean-value form `E(c) + grad E(box) . (x - c)` about the centre
//!   (tight along a valley of `E`), exceeds the threshold;
//! - **monotone**: a component of the gradient of `E / 2`, `(-u s' - v r', u + v rho')` (`s'`
//!   here the segment's axial rate), keeps its sign. Towards a face inside the domain the box
//!   holds no local minimum (a point of it below the threshold would fall, along that
//!   coordinate, into a box that holds one); towards one of the domain's true faces (`t = 0,
//!   1`; `s' = -h, h`) its least lies on that face, which replaces it (a box of zero width);
//! - **in a zone** ([`Zone`]): about each known minimum `k`, the largest box (halved from a
//!   quarter of the region) on which `E` lies above a paraboloid through `k` with `k`'s
//!   gradient: the ranges of the Hessian of `E / 2`, `[[s'^2 + r'^2 - v r'', -s' - rho' r'],
//!   [., 1 + rho'^2 + v rho'']]`, positive definite (its least eigenvalue bounded below), or,
//!   for a `k` on a true face that `E` falls towards all over the box, convex along that face.
//!   `k` is the zone's only local minimum and the paraboloid bounds `E` on it.
//!
//! A box none of these settles is split in its wider side; from one that stays unsettled a
//! few levels down, Newton's method looks for a minimum the search missed, which the caller
//! adds before proving again. The end caps are disks: their squared distance along a segment is
//! convex, so tangents at the ends of a bracket of its minimum bound it from below ([`cap`]).
//!
//! The ranges are computed in floating point and widened by [`ROUND`] relative to their
//! magnitudes; the proofs hold up to that rounding.

use crate::geometry::shapes::profile::Profile;
use crate::math::{Point3, Real, Vector3};

/// Relative widening of every computed range (rounding).
const ROUND: Real = 1e-12;

/// Boxes a proof may examine before it gives up (a caller may retry one that did with a
/// larger budget: [`lateral`]'s `boxes`).
pub(crate) const BUDGET: usize = 1500;

#[cfg(test)]
thread_local! {
    /// Tests: a smaller budget on this thread (0: every proof that must branch fails).
    pub(crate) static BUDGET_CAP: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
}

/// The budget `boxes` (in tests, as capped on this thread).
fn budget(boxes: usize) -> usize {
    #[cfg(test)]
    if let Some(b) = BUDGET_CAP.with(std::cell::Cell::get) {
        return b.min(boxes);
    }
    boxes
}

/// Depth from which an unsettled box is searched for a missed minimum.
const SEARCH_DEPTH: u32 = 5;

/// An interval `[lo, hi]`.
#[derive(Clone, Copy, Debug)]
struct Iv {
    lo: Real,
    hi: Real,
}

impl Iv {
    fn new(a: Real, b: Real) -> Self {
        Self {
            lo: a.min(b),
            hi: a.max(b),
        }
    }

    fn point(x: Real) -> Self {
        Self { lo: x, hi: x }
    }

    /// Widened by [`ROUND`] of its magnitude plus `scale`.
    fn widen(self, scale: Real) -> Self {
        let w = ROUND * (self.lo.abs().max(self.hi.abs()) + scale);
        Self {
            lo: self.lo - w,
            hi: self.hi + w,
        }
    }

    fn add(self, o: Self) -> Self {
        Self {
            lo: self.lo + o.lo,
            hi: self.hi + o.hi,
        }
    }

    fn sub(self, o: Self) -> Self {
        Self {
            lo: self.lo - o.hi,
            hi: self.hi - o.lo,
        }
    }

    fn mul(self, o: Self) -> Self {
        let p = [self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi];
        // 0 * inf is NaN: an unbounded factor times a zero one.
        if p.iter().any(|x| x.is_nan()) {
            return Self {
                lo: Real::NEG_INFINITY,
                hi: Real::INFINITY,
            };
        }
        Self {
            lo: p.iter().copied().fold(Real::INFINITY, Real::min),
            hi: p.iter().copied().fold(Real::NEG_INFINITY, Real::max),
        }
    }

    fn sq(self) -> Self {
        let (a, b) = (self.lo * self.lo, self.hi * self.hi);
        if self.lo <= 0.0 && self.hi >= 0.0 {
            Self {
                lo: 0.0,
                hi: a.max(b),
            }
        } else {
            Self::new(a, b)
        }
    }

    /// The distance of the interval from 0.
    fn gap(self) -> Real {
        (self.lo.max(0.0)).max(-self.hi)
    }
}

/// The meridian coordinates of the segment `a + t (b - a)` about the local `y` axis.
pub(crate) struct Segment {
    a: Point3,
    ab: Vector3,
    /// `r(t)^2 = qa t^2 + 2 qb t + qc`.
    q: (Real, Real, Real),
    /// `r r'' = c / r^2`: `c` is the squared cross product of `a` and `ab` in the `xz` plane.
    c: Real,
}

/// The ranges of the segment's meridian quantities over `[t0, t1]`.
struct Along {
    s: Iv,
    r: Iv,
    dr: Iv,
    ddr: Iv,
}

impl Segment {
    pub(crate) fn new(a: &Point3, b: &Point3) -> Self {
        let ab = b - a;
        let (bx, bz) = (ab.x, ab.z);
        let cross = a.x * bz - a.z * bx;
        Self {
            a: *a,
            ab,
            q: (bx * bx + bz * bz, a.x * bx + a.z * bz, a.x * a.x + a.z * a.z),
            c: cross * cross,
        }
    }

    /// `(s, r, s', r')` at `t`.
    fn at(&self, t: Real) -> (Real, Real, Real, Real) {
        let (qa, qb, qc) = self.q;
        let r = (qa * t * t + 2.0 * qb * t + qc).max(0.0).sqrt();
        let dr = if r > 0.0 { (qa * t + qb) / r } else { 0.0 };
        (self.a.y + self.ab.y * t, r, self.ab.y, dr)
    }

    fn along(&self, t0: Real, t1: Real, scale: Real) -> Along {
        let (qa, qb, qc) = self.q;
        let r2 = |t: Real| (qa * t * t + 2.0 * qb * t + qc).max(0.0);
        let (ra, rb) = (r2(t0).sqrt(), r2(t1).sqrt());
        let tv = if qa > 0.0 { (-qb / qa).clamp(t0, t1) } else { t0 };
        let r_lo = if tv > t0 && tv < t1 {
            r2(tv).sqrt()
        } else {
            ra.min(rb)
        };
        let r = Iv::new(r_lo, ra.max(rb)).widen(scale);
        let ab_r = qa.sqrt();
        // r' = (qa t + qb) / r increases (r'' >= 0); across the axis it runs from -|ab_r| to
        // |ab_r|, and r'' has no bound.
        let (dr, ddr) = if r.lo > 0.0 {
            let (r3_lo, r3_hi) = (r.lo * r.lo * r.lo, r.hi * r.hi * r.hi);
            (
                Iv::new((qa * t0 + qb) / ra, (qa * t1 + qb) / rb).widen(ab_r),
                Iv::new(self.c / r3_hi, self.c / r3_lo).widen(ab_r * ab_r / scale),
            )
        } else {
            (
                Iv::new(-ab_r, ab_r),
                Iv {
                    lo: 0.0,
                    hi: Real::INFINITY,
                },
            )
        };
        let s = Iv::new(self.a.y + self.ab.y * t0, self.a.y + self.ab.y * t1).widen(scale);
        Along { s, r, dr, ddr }
    }
}

/// A minimum known to the proof: `(t, s')` on the lateral surface and its `E`.
pub(crate) type Known = (Real, Real, Real);

/// The outcome of [`lateral`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Cover {
    /// Every point of the region is either in a convex box about a known minimum, the only
    /// local minimum there, or has `E` above the threshold; `E` is at least this everywhere in
    /// the region (the least of the known minima's convex bounds, or the threshold).
    Proven(Real),
    /// A local minimum of `E` below the threshold the known ones do not include (from Newton in
    /// an unsettled box): `(t, s', E)`.
    Missed(Known),
    /// The budget ran out (a degenerate minimum: a flat valley, a singular Hessian).
    Unsettled,
}

/// The proof over the lateral surface: `E` on `t in [0, 1]`, `s' in region` (within `[-h,
/// h]`), the `known` minima, the threshold `tau2` and the `floor` (squared distances: no
/// point below the floor, no local minimum below the threshold but the known ones). `newton`
/// finds a local minimum from a point (the caller's refinement). `scale` is the object's
/// length scale (for the rounding widening); `boxes` the budget ([`BUDGET`] by default).
#[allow(clippy::too_many_arguments)]
pub(crate) fn lateral(
    profile: &Profile,
    h: Real,
    seg: &Segment,
    region: (Real, Real),
    known: &[Known],
    (tau2, floor): (Real, Real),
    (scale, boxes): (Real, usize),
    newton: &dyn Fn(Real, Real) -> Known,
) -> Cover {
    let ctx = Ctx {
        profile,
        h,
        seg,
        scale,
        tau2,
        floor,
        boxes,
    };
    let Some((t, s)) = ctx.domain(region) else {
        return Cover::Proven(tau2);
    };
    let zones: Vec<Zone> = known.iter().filter_map(|k| ctx.zone(k, t, s)).collect();
    // The first zone is settled as a whole, the rest of the region around it.
    let (least, stack) = match zones.first() {
        Some(z) => (ctx.paraboloid(&z.k, z.lam, z.t, z.s).min(tau2), around(z, t, s)),
        None => (tau2, vec![(t, s, 0)]),
    };
    ctx.branch(known, &zones, stack, least, newton)
}

/// A box of `(t, s')` to settle, with its depth in the branching.
type Cell = ((Real, Real), (Real, Real), u32);

/// The boxes of `t x s` around the zone `z` (up to four).
fn around(z: &Zone, t: (Real, Real), s: (Real, Real)) -> Vec<Cell> {
    let parts = [
        ((t.0, z.t.0), s),
        ((z.t.1, t.1), s),
        (z.t, (s.0, z.s.0)),
        (z.t, (z.s.1, s.1)),
    ];
    let mut out = Vec::with_capacity(32);
    for (t, s) in parts {
        if t.0 < t.1 && s.0 < s.1 {
            out.push((t, s, 1));
        }
    }
    out
}

/// The face `t x s` of the domain (zero width in one coordinate) onto the stack at `depth`,
/// cut at the zones' edges: the part of the face in a zone is then settled by the zone.
fn push_face(stack: &mut Vec<Cell>, zones: &[Zone], t: (Real, Real), s: (Real, Real), depth: u32) {
    let on_t = t.0 == t.1;
    let (free, face) = if on_t { (s, t.0) } else { (t, s.0) };
    let mut cuts: Vec<Real> = Vec::new();
    for z in zones {
        let ((fixed, other), (lo, hi)) = if on_t {
            ((z.t, z.s), free)
        } else {
            ((z.s, z.t), free)
        };
        if face >= fixed.0 && face <= fixed.1 {
            cuts.extend([other.0, other.1].into_iter().filter(|&c| c > lo && c < hi));
        }
    }
    cuts.sort_by(Real::total_cmp);
    cuts.dedup();
    let mut lo = free.0;
    for hi in cuts.into_iter().chain([free.1]) {
        let piece = (lo, hi);
        stack.push(if on_t {
            (t, piece, depth)
        } else {
            (piece, s, depth)
        });
        lo = hi;
    }
}

/// A box's fate.
enum Settled {
    /// Discharged, monotone, in a zone or on a face's paraboloid: `E` on it is at least this
    /// (the threshold for the first two).
    Yes(Real),
    /// Its least lies on this face of the domain (a box of zero width in one coordinate).
    Face((Real, Real), (Real, Real)),
    No,
}

/// Halvings of a zone's box before a proof goes on without one.
const ZONE_HALVINGS: usize = 16;

/// Splits of one box before a proof gives up (a box `2^-MAX_DEPTH` of the region).
const MAX_DEPTH: u32 = 120;

/// A neighbourhood of a known minimum `k`: the box `t x s` holding it, on which `E` lies above
/// a paraboloid through `k` with `k`'s gradient ([`Ctx::zone_kind`]). Per coordinate the
/// paraboloid's curvature, or `None` where `k` sits on a face of the domain that `E` falls
/// towards all over the box (`E` is then at least its value on that face).
struct Zone {
    k: Known,
    t: (Real, Real),
    s: (Real, Real),
    lam: Curvature,
}

/// The curvatures of a zone's paraboloid in `t` and `s'` (see [`Zone`]).
type Curvature = (Option<Real>, Option<Real>);

/// What every box of one proof shares.
struct Ctx<'p> {
    profile: &'p Profile,
    h: Real,
    seg: &'p Segment,
    scale: Real,
    tau2: Real,
    floor: Real,
    boxes: usize,
}

/// The ranges over one box of `u = s' - s(t)`, `v = rho(s') - r(t)` and the derivatives.
struct BoxRanges {
    u: Iv,
    v: Iv,
    d1: Iv,
    d2: Iv,
    m: Along,
}

impl Ctx<'_> {
    /// The region's box of `(t, s')`: `s'` within `[-h, h]`, `t` where the segment is axially
    /// within the threshold's distance of it (the other points are farther); `None` if empty.
    fn domain(&self, region: (Real, Real)) -> Option<((Real, Real), (Real, Real))> {
        let tau = self.tau2.max(0.0).sqrt();
        let (s_lo, s_hi) = (region.0.max(-self.h), region.1.min(self.h));
        if s_lo > s_hi {
            return None;
        }
        let (sa, ds) = (self.seg.a.y, self.seg.ab.y);
        let (t0, t1) = if ds != 0.0 {
            let (u, v) = ((s_lo - tau - sa) / ds, (s_hi + tau - sa) / ds);
            (u.min(v).max(0.0), u.max(v).min(1.0))
        } else if sa >= s_lo - tau && sa <= s_hi + tau {
            (0.0, 1.0)
        } else {
            return None;
        };
        (t0 <= t1).then_some(((t0, t1), (s_lo, s_hi)))
    }

    /// Branch and bound from `stack`, `least` the bound so far: [`lateral`]'s outcome.
    fn branch(
        &self,
        known: &[Known],
        zones: &[Zone],
        mut stack: Vec<Cell>,
        mut least: Real,
        newton: &dyn Fn(Real, Real) -> Known,
    ) -> Cover {
        let len = self.seg.ab.norm().max(Real::MIN_POSITIVE);
        let scale = self.scale;
        let mut seen = 0;
        while let Some((t, s, depth)) = stack.pop() {
            seen += 1;
            if seen > budget(self.boxes) || depth > MAX_DEPTH {
                return Cover::Unsettled;
            }
            match self.settle(known, t, s, zones) {
                Settled::Yes(bound) => {
                    least = least.min(bound);
                    continue;
                }
                Settled::Face(t, s) => {
                    push_face(&mut stack, zones, t, s, depth + 1);
                    continue;
                }
                Settled::No => {}
            }
            if depth > 0 && depth % SEARCH_DEPTH == 0 {
                let m = newton(0.5 * (t.0 + t.1), 0.5 * (s.0 + s.1));
                let new = known
                    .iter()
                    .all(|k| (k.0 - m.0).abs() * len > 1e-6 * scale || (k.1 - m.1).abs() > 1e-6 * scale);
                if new && m.2 < self.tau2 && m.2.is_finite() {
                    return Cover::Missed(m);
                }
            }
            // Split the wider side (t in length units).
            if (t.1 - t.0) * len >= s.1 - s.0 {
                let tm = 0.5 * (t.0 + t.1);
                stack.push(((t.0, tm), s, depth + 1));
                stack.push(((tm, t.1), s, depth + 1));
            } else {
                let sm = 0.5 * (s.0 + s.1);
                stack.push((t, (s.0, sm), depth + 1));
                stack.push((t, (sm, s.1), depth + 1));
            }
        }
        Cover::Proven(least)
    }

    fn ranges(&self, t: (Real, Real), s: (Real, Real)) -> Option<BoxRanges> {
        let [rho, d1, d2] = self.profile.ranges_on(s.0, s.1)?;
        let scale = self.scale;
        let (rho, d1, d2) = (
            Iv::new(rho.0, rho.1).widen(scale),
            Iv::new(d1.0, d1.1).widen(1.0),
            Iv::new(d2.0, d2.1).widen(1.0 / scale),
        );
        let m = self.seg.along(t.0, t.1, scale);
        Some(BoxRanges {
            u: Iv::new(s.0, s.1).sub(m.s),
            v: rho.sub(m.r),
            d1,
            d2,
            m,
        })
    }

    /// The ranges of the Hessian of `E / 2` over the box: `(htt, hts, hss)`.
    fn hessian(&self, b: &BoxRanges) -> (Iv, Iv, Iv) {
        let dsq = Iv::point(self.seg.ab.y);
        let htt = dsq.sq().add(b.m.dr.sq()).sub(b.v.mul(b.m.ddr));
        let hts = dsq.add(b.d1.mul(b.m.dr));
        let hss = Iv::point(1.0).add(b.d1.sq()).add(b.v.mul(b.d2));
        (htt, hts, hss)
    }

    /// The ranges of the gradient of `E / 2` over the box: `(gt, gs)`.
    fn gradient(&self, b: &BoxRanges) -> (Iv, Iv) {
        let gt = b.u.mul(Iv::point(self.seg.ab.y)).add(b.v.mul(b.m.dr));
        (
            Iv {
                lo: -gt.hi,
                hi: -gt.lo,
            },
            b.u.add(b.v.mul(b.d1)),
        )
    }

    /// A lower bound of the least eigenvalue of the Hessian of `E` over the box, when positive.
    fn curvature(&self, b: &BoxRanges) -> Option<Real> {
        let (htt, hts, hss) = self.hessian(b);
        let off = hts.lo.abs().max(hts.hi.abs());
        // At least the least eigenvalue of the matrix of the diagonal's lower ends and the
        // largest off-diagonal (what the box adds to the diagonal is positive semidefinite).
        let (a, c) = (htt.lo, hss.lo);
        let lam = 2.0 * (0.5 * (a + c) - (0.25 * (a - c) * (a - c) + off * off).sqrt());
        (a > 0.0 && c > 0.0 && lam > 0.0).then_some(lam)
    }

    /// Whether the box `t x s` holding `k` is a zone of it, and its paraboloid's curvatures:
    /// `E` convex on the box (both the least eigenvalue), or `k` on a face of the domain
    /// (`t = 0, 1`; `s' = -h, h`) that `E` falls towards all over the box, with `E` convex
    /// along that face (the other coordinate's curvature; none at a corner).
    fn zone_kind(&self, k: &Known, t: (Real, Real), s: (Real, Real)) -> Option<Curvature> {
        let b = self.ranges(t, s)?;
        if let Some(lam) = self.curvature(&b) {
            return Some((Some(lam), Some(lam)));
        }
        let (gt, gs) = self.gradient(&b);
        let h = self.h;
        let on = |g: Iv, x: Real, lo: Real, hi: Real, dom: (Real, Real)| {
            (x == dom.0 && lo == dom.0 && g.lo > 0.0) || (x == dom.1 && hi == dom.1 && g.hi < 0.0)
        };
        let (t_face, s_face) = (on(gt, k.0, t.0, t.1, (0.0, 1.0)), on(gs, k.1, s.0, s.1, (-h, h)));
        let (htt, _, hss) = self.hessian(&b);
        match (t_face, s_face) {
            (true, true) => Some((None, None)),
            (true, false) if hss.lo > 0.0 => Some((None, Some(2.0 * hss.lo))),
            (false, true) if htt.lo > 0.0 => Some((Some(2.0 * htt.lo), None)),
            _ => None,
        }
    }

    /// The largest box about `k` within `t x s` (halving from the whole) on which `E` is
    /// convex.
    fn zone(&self, k: &Known, t: (Real, Real), s: (Real, Real)) -> Option<Zone> {
        if !(k.0 >= t.0 && k.0 <= t.1 && k.1 >= s.0 && k.1 <= s.1) {
            return None;
        }
        // From a quarter of the region either side (a larger zone seldom holds, a smaller one
        // leaves more to branch on: measured), halving.
        let (mut wt, mut ws) = (0.25 * (t.1 - t.0), 0.25 * (s.1 - s.0));
        for _ in 0..ZONE_HALVINGS {
            let zt = ((k.0 - wt).max(t.0), (k.0 + wt).min(t.1));
            let zs = ((k.1 - ws).max(s.0), (k.1 + ws).min(s.1));
            if let Some(lam) = self.zone_kind(k, zt, zs) {
                return Some(Zone {
                    k: *k,
                    t: zt,
                    s: zs,
                    lam,
                });
            }
            wt *= 0.5;
            ws *= 0.5;
        }
        None
    }

    /// The fate of the box `t x s` (module docs): settled with the least of `E` over it (the
    /// threshold for a discharged or monotone box, a paraboloid's bound in a convex one), or
    /// reduced to the face of the domain that `E` falls towards, or not settled.
    fn settle(&self, known: &[Known], t: (Real, Real), s: (Real, Real), zones: &[Zone]) -> Settled {
        if t.0 == t.1 && s.0 == s.1 {
            // A corner of the domain: its value.
            let (sq, rq, _, _) = self.seg.at(t.0);
            let e = (s.0 - sq).powi(2) + (self.profile.eval(s.0).0 - rq).powi(2);
            return Settled::Yes(e - ROUND * (e + self.scale * self.scale));
        }
        // In a zone: E lies above the paraboloid through the known minimum with its gradient
        // there and curvature `lam`; its least over the box, one coordinate at a time, bounds
        // E on it.
        let within = |z: &&Zone| t.0 >= z.t.0 && t.1 <= z.t.1 && s.0 >= z.s.0 && s.1 <= z.s.1;
        if let Some(z) = zones.iter().find(within) {
            let bound = self.paraboloid(&z.k, z.lam, t, s);
            if bound >= self.floor.min(self.tau2) {
                return Settled::Yes(bound);
            }
        }
        let Some(b) = self.ranges(t, s) else {
            return Settled::No;
        };
        if b.u.gap().powi(2) + b.v.gap().powi(2) > self.tau2 {
            return Settled::Yes(self.tau2);
        }
        let (gt, gs) = self.gradient(&b);
        if let Some(fate) = self.monotone((gt, gs), t, s) {
            return fate;
        }
        // The mean-value form about the centre: E(c) + grad E(box) . (x - c) (tight along a
        // valley of E, where the ranges of u and v are not).
        let (tc, sc) = (0.5 * (t.0 + t.1), 0.5 * (s.0 + s.1));
        let (sq, rq, _, _) = self.seg.at(tc);
        let ec = (sc - sq).powi(2) + (self.profile.eval(sc).0 - rq).powi(2);
        let lin = gt
            .mul(Iv::new(t.0 - tc, t.1 - tc))
            .add(gs.mul(Iv::new(s.0 - sc, s.1 - sc)));
        let centred = ec + 2.0 * lin.lo - ROUND * (ec + self.scale * self.scale);
        if centred > self.tau2 {
            return Settled::Yes(self.tau2);
        }
        if t.0 == t.1 || s.0 == s.1 {
            if let Some(bound) = self.on_face(known, &b, t, s) {
                return Settled::Yes(bound);
            }
        }
        Settled::No
    }

    /// The fate of a box whose gradient `(gt, gs)` keeps a sign in one coordinate: no local
    /// minimum towards a face inside the domain; towards one of its true faces, the box's
    /// least is on that face. `None` when neither component keeps its sign.
    fn monotone(&self, (gt, gs): (Iv, Iv), t: (Real, Real), s: (Real, Real)) -> Option<Settled> {
        let h = self.h;
        for (g, lo, hi, dom, is_t) in [(gt, t.0, t.1, (0.0, 1.0), true), (gs, s.0, s.1, (-h, h), false)] {
            let face = if g.lo > 0.0 {
                lo
            } else if g.hi < 0.0 {
                hi
            } else {
                continue;
            };
            if face != dom.0 && face != dom.1 {
                return Some(Settled::Yes(self.tau2));
            }
            if lo < hi {
                return Some(if is_t {
                    Settled::Face((face, face), s)
                } else {
                    Settled::Face(t, (face, face))
                });
            }
        }
        None
    }

    /// On a face of the domain (a box of zero width in one coordinate) holding a known
    /// minimum, on which `E` is convex in the other coordinate: the paraboloid's bound there,
    /// when it clears the floor.
    fn on_face(&self, known: &[Known], b: &BoxRanges, t: (Real, Real), s: (Real, Real)) -> Option<Real> {
        let (htt, _, hss) = self.hessian(b);
        let curv = if t.0 == t.1 { hss.lo } else { htt.lo };
        if curv.is_nan() || curv <= 0.0 {
            return None;
        }
        let on = |k: &&Known| k.0 >= t.0 && k.0 <= t.1 && k.1 >= s.0 && k.1 <= s.1;
        known
            .iter()
            .filter(on)
            .map(|k| self.paraboloid(k, (Some(2.0 * curv), Some(2.0 * curv)), t, s))
            .reduce(Real::max)
            .filter(|&bound| bound >= self.floor.min(self.tau2))
    }

    /// The least over the box of the paraboloid through the known minimum `k` with its
    /// gradient there and curvatures `lam` (module docs; a coordinate without one adds
    /// nothing: `E` is at least its value on `k`'s face), less rounding.
    fn paraboloid(&self, k: &Known, lam: Curvature, t: (Real, Real), s: (Real, Real)) -> Real {
        let (sq, rq, dsq0, drq) = self.seg.at(k.0);
        let (rho0, d10) = self.profile.eval(k.1);
        let (u0, v0) = (k.1 - sq, rho0 - rq);
        let g = (2.0 * (-u0 * dsq0 - v0 * drq), 2.0 * (u0 + v0 * d10));
        let least = |g: Real, lam: Option<Real>, lo: Real, hi: Real| match lam {
            Some(lam) => {
                let x = (-g / lam).clamp(lo, hi);
                g * x + 0.5 * lam * x * x
            }
            None => 0.0,
        };
        let bound = k.2 + least(g.0, lam.0, t.0 - k.0, t.1 - k.0) + least(g.1, lam.1, s.0 - k.1, s.1 - k.1);
        bound - ROUND * (bound.abs() + self.scale * self.scale)
    }
}

/// A lower bound of the squared distance from the segment to the end cap at `s = side` (a disk
/// of radius `rim`): convex along the segment, bounded below by its tangents at the ends of a
/// bracket of its minimum (the derivative's sign bisected 24 times).
pub(crate) fn cap(seg: &Segment, side: Real, rim: Real, scale: Real) -> Real {
    let f = |t: Real| {
        let (sq, rq, dsq, drq) = seg.at(t);
        let out = (rq - rim).max(0.0);
        (
            (sq - side).powi(2) + out * out,
            2.0 * ((sq - side) * dsq + out * drq),
        )
    };
    let (f0, g0) = f(0.0);
    if g0 >= 0.0 {
        return f0 - ROUND * (f0 + scale * scale);
    }
    let (f1, g1) = f(1.0);
    if g1 <= 0.0 {
        return f1 - ROUND * (f1 + scale * scale);
    }
    // Bisection on the derivative's sign narrows the bracket of the minimum.
    let (mut a, mut b) = ((0.0, f0, g0), (1.0, f1, g1));
    for _ in 0..24 {
        let tm = 0.5 * (a.0 + b.0);
        let (fm, gm) = f(tm);
        if gm <= 0.0 {
            a = (tm, fm, gm);
        } else {
            b = (tm, fm, gm);
        }
    }
    // Where the tangents meet (the lower one beyond the bracket is the function itself).
    let (ta, fa, ga) = a;
    let (tb, fb, gb) = b;
    let bound = if gb > ga {
        let x = ((fa - ga * ta) - (fb - gb * tb)) / (gb - ga);
        fa + ga * (x.clamp(ta, tb) - ta)
    } else {
        fa.min(fb)
    };
    bound.min(fa).min(fb) - ROUND * (fa + scale * scale)
}
