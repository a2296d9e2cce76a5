//! Clearance probes for the derivative-driven closing ([`crate::geometry::closing::sweep::newton_closing`]) of a
//! capsule link on the objects of an orientation set:
//!
//! - a solid of revolution in any orientation: the meridian distance minimum tracked from the
//!   previous angle (certified by the slabs beyond its neighbours, else the grid search), the
//!   first touch of its slabs' disks in the link's plane as the start;
//! - a convex polyhedron: GJK on the climbing support map, warm-started, the first touch of its
//!   bounding sphere as the start.
//!
//! Each probe gives the clearance and its angle derivative: the envelope theorem makes it the
//! unit vector from the object's nearest point to the link's, dotted with that link point's
//! velocity. At the closing angle the probe's minimum is the contact, when it is certified to
//! be the only one within [`MULTI_CONTACT_TOL`](crate::geometry::MULTI_CONTACT_TOL).

use crate::geometry::closing::sweep::{Probe, Sweep, Turn};
use crate::geometry::fault::{check, Checked, Fault};
use crate::geometry::queries::ctx::Ctx;
use crate::geometry::queries::revolution::{
    crosses, proven_in, proven_nearest, track, Claim, PROVEN_TOL, UNPROVEN,
};
use crate::geometry::shapes::hull::{segment_closest, Climber};
use crate::geometry::shapes::profile::Profile;
use crate::geometry::shapes::section::Foot;
use crate::geometry::shapes::shape::Kind;
use crate::geometry::shapes::slabs::{Slabs, SLABS};
use crate::grasp::Contact;
use crate::math::{Point3, Real, UnitVector3, Vector3};
use std::f64::consts::SQRT_2;

/// Angle margin (rad) kept before a bound's first touch, against rounding there.
const START_MARGIN: Real = 1e-12;

/// The far-slab certificate is computed up to twice the distance plus this much of the
/// half-length (the slack its reuse spends).
const CERT_SLACK: Real = 0.05;

/// The largest angle step (rad) over which a minimum's motion is extrapolated.
const TREND_SPAN: Real = 0.1;

/// Where a closing starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Start {
    /// At the open limit, which may touch (a non-planar link, or a bound touched there).
    Unknown,
    /// At this angle past the open limit: every angle before it is clear.
    At(Real),
    /// Nowhere: no bound holding the object is touched within a turn.
    Never,
}

/// The minimum a probe found at one angle (local frame).
#[derive(Clone, Copy, Debug)]
struct Minimum {
    theta: Real,
    /// Segment parameter of the link's nearest core point.
    t: Real,
    /// That core point, and the object's nearest point (local).
    q: Point3,
    p: Point3,
    /// The lateral surface's axial coordinate at `p` (NaN: an end cap, or a polyhedron).
    s: Real,
    /// The segment (local).
    a: Point3,
    b: Point3,
}

/// A probe of one link's closing onto one object.
pub(crate) struct Prober<'a> {
    ctx: &'a Ctx<'a>,
    sweep: &'a Sweep,
    kind: ProbeKind<'a>,
    /// The last minimum on the touching side.
    touching: Option<Minimum>,
}

/// The probe of a solid of revolution: its profile and slabs, and what it tracks across the
/// angles of one closing.
struct RevolutionProbe<'a> {
    profile: &'a Profile,
    h: Real,
    table: &'a [Real],
    slabs: &'a Slabs,
    /// The tracked minimum `(t, s)`, or the start's guess.
    warm: Option<(Real, Real)>,
    /// The angle of `warm` (NaN: the start's guess).
    warm_at: Real,
    /// The motion `d(t, s) / dtheta` between two earlier minima: the next guess is
    /// extrapolated along it.
    trend: Option<(Real, Real)>,
    /// The last far-slab certificate: its angle, near slabs and gap.
    cert: Option<(Real, (i64, i64), Real)>,
    /// The last near-region proof: its angle, near slabs and distance.
    near_proof: Option<(Real, (i64, i64), Real)>,
    /// Whether an exact probe has run (before it: the spheres' lower bound, the full
    /// inside test).
    near: bool,
}

enum ProbeKind<'a> {
    Revolution(RevolutionProbe<'a>),
    Convex { climber: Climber<'a>, radius: Real },
}

impl RevolutionProbe<'_> {
    /// Whether the tracked minimum `m = (t, s, e)` (`s` NaN at a cap) of the segment `[a, b]`
    /// at `theta` is proven the segment's nearest point, up to the proofs' tolerance: the far
    /// slabs by [`Slabs::far_gap`], the near ones by [`proven_in`]. Both last proofs stand
    /// while their slack exceeds the segment's motion since (`reach` bounds its ends' speed).
    /// A touching minimum (within the link radius `rc`) needs none: such a point exists.
    fn certified(
        &mut self,
        theta: Real,
        a: &Point3,
        b: &Point3,
        m: (Real, Real, Real),
        reach: Real,
        rc: Real,
    ) -> bool {
        let (t, s_own, e) = m;
        let h = self.h;
        // A cap minimum is certified as one at the cap's end of the axis.
        let s = if s_own.is_nan() {
            (a.y + (b.y - a.y) * t).signum() * h
        } else {
            s_own
        };
        let (d, key) = (e.sqrt(), self.slabs.near(s));
        if d <= rc {
            // Touching: a point of the link's core this near the surface is an answer
            // without a proof (the clearance is at most this, and no more is claimed).
            return true;
        }
        let far = match self.cert {
            Some((th, k, gap)) if k == key && gap - SQRT_2 * reach * (theta - th).abs() > d => true,
            _ => {
                let gap = self.slabs.far_gap(a, b, s, 2.0 * d + CERT_SLACK * h);
                self.cert = Some((theta, key, gap));
                gap > d
            }
        };
        if !far {
            return false;
        }
        // The last near proof stands while this distance is within its slack of the proven
        // one (no point nearer than `d0 - tol / 2` then, none nearer than `d0 - tol / 2 -
        // moved` now: the points move at most that far).
        let scale = self.slabs.scale();
        let tol = PROVEN_TOL * scale;
        if let Some((th, k, d0)) = self.near_proof {
            let moved = SQRT_2 * reach * (theta - th).abs();
            if k == key && d - d0 + moved <= 0.5 * tol {
                return true;
            }
        }
        let region = self.slabs.near_span(s);
        let proven = proven_in(
            self.profile,
            h,
            self.table,
            a,
            b,
            region,
            m,
            Claim::Nearest,
            scale,
        );
        self.near_proof = proven.then_some((theta, key, d));
        proven
    }

    /// The link core's nearest point to the solid at `theta` (segment `a b`): `(t, q, p, s)`
    /// with `q` on the core at parameter `t`, `p` on the surface at axial `s` (NaN on a cap),
    /// or [`Near::Known`] with a clearance that needs no nearest point (a lower bound far
    /// away, `-rc` when the core has entered the solid). `reach` bounds the segment's ends'
    /// speed.
    ///
    /// # Errors
    /// [`UNPROVEN`]: neither the tracked minimum nor a search is proven the nearest.
    fn nearest(&mut self, theta: Real, a: &Point3, b: &Point3, rc: Real, reach: Real) -> Checked<Near> {
        let (a, b) = (*a, *b);
        let h = self.h;
        if !self.near {
            let lb = self.slabs.lower_bound(&a, &b) - rc;
            if lb > 0.0 {
                return Ok(Near::Known(lb));
            }
            if crosses(self.profile, h, &a, &b) {
                return Ok(Near::Known(-rc));
            }
            self.near = true;
        }
        let step = theta - self.warm_at;
        let guess = self.warm.map(|(t, s)| match self.trend {
            Some((dt, ds)) if step.abs() <= TREND_SPAN => {
                ((t + dt * step).clamp(0.0, 1.0), (s + ds * step).clamp(-h, h))
            }
            _ => (t, s),
        });
        // The tracked minimum, proven the nearest (far slabs and near region).
        let tracked = guess
            .map(|w| track(self.profile, h, self.table, &a, &b, w))
            .filter(|&m| self.certified(theta, &a, &b, m, reach, rc));
        let (t, s, _) = match tracked {
            Some(m) => m,
            // No proof: the closing ends as a fault naming it, never as an answer.
            None => proven_nearest(self.profile, h, self.table, &a, &b, self.slabs.scale())
                .ok_or(Fault(UNPROVEN))?,
        };
        match self.warm {
            // Minima this close in angle differ by little more than their rounding.
            Some((t0, s0)) if !s0.is_nan() && !s.is_nan() && step.abs() >= 1e-7 => {
                self.trend = (step.abs() <= TREND_SPAN).then(|| ((t - t0) / step, (s - s0) / step));
            }
            Some(_) if step.abs() >= 1e-7 => self.trend = None,
            _ => {}
        }
        self.warm = Some((t, s));
        self.warm_at = theta;
        let q = a + (b - a) * t;
        let rq = (q.x * q.x + q.z * q.z).sqrt();
        // The core's nearest point inside the solid: the core has entered it.
        if q.y.abs() <= h && rq < self.profile.eval(q.y).0 {
            return Ok(Near::Known(-rc));
        }
        let e_r = if rq > 0.0 {
            Vector3::new(q.x / rq, 0.0, q.z / rq)
        } else {
            Vector3::x()
        };
        let lateral = (!s.is_nan()).then(|| Point3::from(e_r * self.profile.eval(s).0 + Vector3::y() * s));
        let cap = cap_point(h, self.table[0], self.table[self.table.len() - 1], &q, &e_r, rq);
        match lateral {
            Some(p) if (q - p).norm_squared() <= (q - cap).norm_squared() => Ok(Near::At(t, q, p, s)),
            _ => Ok(Near::At(t, q, cap, Real::NAN)),
        }
    }
}

/// What [`RevolutionProbe::nearest`] found.
enum Near {
    /// `(t, q, p, s)`: the core's point `q` at parameter `t`, the surface's `p` at axial `s`
    /// (NaN on a cap).
    At(Real, Point3, Point3, Real),
    /// A clearance that needs no nearest point.
    Known(Real),
}

impl<'a> Prober<'a> {
    /// The probe of the link `sweep` (in the object's frame) on `ctx`'s object; `None` for the
    /// shapes without one.
    pub(crate) fn new(ctx: &'a Ctx<'a>, sweep: &'a Sweep) -> Option<Self> {
        let kind = match &ctx.obj.shape.kind {
            Kind::Revolution {
                profile,
                half_length,
                table,
                slabs: Some(slabs),
            } => ProbeKind::Revolution(RevolutionProbe {
                profile,
                h: *half_length,
                table,
                slabs,
                warm: None,
                warm_at: Real::NAN,
                trend: None,
                cert: None,
                near_proof: None,
                near: false,
            }),
            Kind::Convex(poly, graph) => ProbeKind::Convex {
                climber: Climber::new(poly, graph),
                radius: ctx.obj.shape.bounding_radius(),
            },
            // A function profile's slab bounds are estimates: the general path.
            Kind::Sphere { .. } | Kind::Mesh(_) | Kind::Revolution { .. } => return None,
        };
        Some(Self {
            ctx,
            sweep,
            kind,
            touching: None,
        })
    }

    /// Where the closing may start: the first angle from `lo` at which the link meets bounds
    /// of the object (planar links): the disks of a solid of revolution's slabs in the link's
    /// plane ([`crate::geometry::shapes::slabs::PlaneCut`]), a polyhedron's bounding sphere. Every angle
    /// before it is clear.
    pub(crate) fn start(&mut self, lo: Real) -> Start {
        let Some(frame) = self.sweep.planar_at(lo) else {
            return Start::Unknown;
        };
        let rc = self.ctx.rc;
        let first = match &mut self.kind {
            ProbeKind::Revolution(RevolutionProbe {
                slabs, warm, near, ..
            }) => {
                // The slabs' disks in the link's plane in the order they are touched, then their
                // parts' disks: a slab touched no earlier than the best part so far holds no
                // earlier part. (No allocation: this runs once per link of every posture.)
                let cut = slabs.plane_cut(&frame.pivot(), &frame.axis(), rc);
                let mut order = [(Real::INFINITY, 0); SLABS];
                let mut n = 0;
                for k in cut.candidates() {
                    if let Some(x) = cut.slab(k).and_then(|(c, r, _)| frame.turn(&c, r)) {
                        order[n] = (x.key, k);
                        n += 1;
                    }
                }
                order[..n].sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
                let mut best: Option<(Turn, Real)> = None;
                for &(key, k) in &order[..n] {
                    if best.is_some_and(|b| b.0.key <= key) {
                        break;
                    }
                    for (c, r, s) in cut.parts(k) {
                        if let Some(x) = frame.turn(&c, r) {
                            if best.is_none_or(|b| x.key < b.0.key) {
                                best = Some((x, s));
                            }
                        }
                    }
                }
                let first = best.map(|(x, s)| (x.angle(), x.t, s));
                if let Some((d, t, s)) = first {
                    *warm = Some((t, s));
                    // Past the open limit the capsule is clear of every disk, so its core is
                    // outside the solid: the exact probe needs no inside test there.
                    *near = d > 0.0;
                }
                first.map(|b| b.0)
            }
            ProbeKind::Convex { radius, .. } => {
                frame.turn(&Point3::origin(), *radius + rc).map(|x| x.angle())
            }
        };
        match first {
            None => Start::Never,
            Some(d) if d > 0.0 => Start::At(lo + (d - START_MARGIN).max(0.0)),
            Some(_) => Start::Unknown,
        }
    }

    /// The clearance at joint angle `theta` and its derivative (a NaN derivative means
    /// "unknown").
    ///
    /// # Errors
    /// A NaN clearance, or a nearest point that no proof settles.
    pub(crate) fn probe(&mut self, theta: Real) -> Checked<Probe> {
        let p = self.probe_unchecked(theta)?;
        check(p.c, "a capsule link's clearance (tilted probe) is NaN")?;
        Ok(p)
    }

    fn probe_unchecked(&mut self, theta: Real) -> Checked<Probe> {
        let rc = self.ctx.rc;
        let seg = self.sweep.at(theta);
        let (a, b) = (seg.a, seg.b);
        let unknown = |c: Real| Probe { c, dc: Real::NAN };
        let reach = self.sweep.reach();
        let m = match &mut self.kind {
            ProbeKind::Revolution(r) => match r.nearest(theta, &a, &b, rc, reach)? {
                Near::At(t, q, p, s) => (t, q, p, s),
                Near::Known(c) => return Ok(unknown(c)),
            },
            ProbeKind::Convex { climber, .. } => {
                let Some((q, p)) = segment_closest(climber, &a, &b) else {
                    return Ok(unknown(-rc));
                };
                let ab = b - a;
                let l2 = ab.norm_squared();
                let t = if l2 > 0.0 {
                    ((q - a).dot(&ab) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (t, q, p, Real::NAN)
            }
        };
        let (t, q, p, s) = m;
        let d = (q - p).norm();
        let c = d - rc;
        let dc = if d > 0.0 {
            let v = self.sweep.velocity(theta, t);
            (q - p).dot(&v) / d
        } else {
            Real::NAN
        };
        if c <= 0.0 {
            self.touching = Some(Minimum {
                theta,
                t,
                q,
                p,
                s,
                a,
                b,
            });
        }
        Ok(Probe { c, dc })
    }

    /// The contact at the closing angle `theta` (on the touching side) and its segment
    /// parameter, when it is certified to be the link's only one within `multi` (m) of its
    /// distance: `None` asks for the full search.
    ///
    /// # Errors
    /// The probe's fault at `theta`.
    pub(crate) fn contact(
        &mut self,
        link: usize,
        theta: Real,
        multi: Real,
    ) -> Checked<Option<(Real, Contact)>> {
        if self.touching.is_none_or(|m| m.theta != theta) {
            self.probe(theta)?;
        }
        let Some(m) = self.touching.filter(|m| m.theta == theta) else {
            return Ok(None);
        };
        let d = (m.q - m.p).norm();
        if d.is_nan() || d <= 0.0 {
            return Ok(None);
        }
        let single = match &self.kind {
            ProbeKind::Revolution(RevolutionProbe {
                profile,
                h,
                table,
                slabs,
                ..
            }) => {
                !m.s.is_nan()
                    && slabs.others_farther(&m.a, &m.b, m.s, d + multi)
                    && proven_in(
                        profile,
                        *h,
                        table,
                        &m.a,
                        &m.b,
                        slabs.near_span(m.s),
                        (m.t, m.s, d * d),
                        Claim::Only(multi),
                        slabs.scale(),
                    )
            }
            // The distance along a segment to a convex set has one minimum.
            ProbeKind::Convex { .. } => true,
        };
        if !single {
            return Ok(None);
        }
        let q = self.ctx.obj.pose * m.q;
        let contact = match &self.kind {
            ProbeKind::Revolution(_) => self.ctx.touch_at(link, &q, Foot::Lateral(m.s)),
            ProbeKind::Convex { .. } => {
                self.ctx
                    .world_contact(link, m.p, UnitVector3::new_unchecked((m.q - m.p) / d))
            }
        };
        Ok(Some((m.t, contact)))
    }
}

/// The nearest point to `q` (local, `rq` from the axis along `e_r`) of the two end caps: disks
/// of radii `lo`, `hi` at `s = -h`, `s = h`.
fn cap_point(h: Real, lo: Real, hi: Real, q: &Point3, e_r: &Vector3, rq: Real) -> Point3 {
    let at = |s: Real, r: Real| Point3::from(e_r * rq.min(r) + Vector3::y() * s);
    let (pl, ph) = (at(-h, lo), at(h, hi));
    if (q - pl).norm_squared() <= (q - ph).norm_squared() {
        pl
    } else {
        ph
    }
}
