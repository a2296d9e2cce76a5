//! The closing context of a capsule link against one object ([`Ctx`]): contacts at core points,
//! the distance's minima along a segment, and the link's clearance. The closing rules
//! (`closing.rs`) and the tilted fast path's probes (`probe.rs`) both query it.

use crate::geometry::fault::{check, Checked, Fault};
use crate::geometry::object::Object;
use crate::geometry::shapes::section::Foot;
use crate::grasp::Contact;
use crate::kinematics::Segment;
use crate::math::{Point3, Real, UnitVector3};

#[cfg(test)]
thread_local! {
    /// Tests: the general path for solids of revolution too (the reference of the fast one).
    pub(crate) static GENERAL_ONLY: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

#[cfg(test)]
pub(crate) fn general_only() -> bool {
    GENERAL_ONLY.with(std::cell::Cell::get)
}

#[cfg(not(test))]
pub(crate) fn general_only() -> bool {
    false
}

/// What every capsule-link query against one object needs: the object, the link radius, and
/// the last distance minimum found on a solid of revolution (the warm start of the next).
pub(crate) struct Ctx<'a> {
    pub obj: &'a Object,
    pub rc: Real,
    /// The last distance minimum `(t, s)` on a solid of revolution, tracked across the angles
    /// of one link's closing.
    warm: std::cell::Cell<Option<(Real, Real)>>,
}

impl<'a> Ctx<'a> {
    pub(crate) fn new(obj: &'a Object, rc: Real) -> Self {
        Self {
            obj,
            rc,
            warm: std::cell::Cell::new(None),
        }
    }
}

impl Ctx<'_> {
    pub(crate) fn to_local(&self, p: &Point3) -> Point3 {
        self.obj.pose.inverse_transform_point(p)
    }

    /// Contact at the point `q` on the link's core (world): the nearest object point and the
    /// inward normal (minus the object's outward normal).
    pub(crate) fn contact_at(&self, link: usize, q: &Point3) -> Contact {
        let n = self.obj.shape.nearest(&self.to_local(q));
        self.world_contact(link, n.point, n.normal)
    }

    /// As [`Ctx::contact_at`], in closed form at a known foot point.
    pub(crate) fn touch_at(&self, link: usize, q: &Point3, foot: Foot) -> Contact {
        let (p, n) = self.obj.shape.touch(&self.to_local(q), foot);
        self.world_contact(link, p, n)
    }

    /// A contact from a local surface point and its outward normal.
    pub(crate) fn world_contact(&self, link: usize, p: Point3, n: UnitVector3) -> Contact {
        Contact::new(
            link,
            self.obj.pose * p,
            UnitVector3::new_unchecked(-(self.obj.pose.rotation * n.into_inner())),
        )
    }

    /// Signed distance from the point on the segment at parameter `t` to the object's surface.
    fn dist_at(&self, seg: &Segment, t: Real) -> Real {
        let p = seg.a + (seg.b - seg.a) * t;
        self.obj.shape.nearest(&self.to_local(&p)).distance
    }

    /// A solid of revolution's profile, half-length, radius table and slabs, when its meridian
    /// fast path applies: its slabs' bounds are proven ([`crate::geometry::shapes::slabs::Slabs::new`];
    /// not for a function profile), and not in the tests' general-only mode.
    fn revolution(
        &self,
    ) -> Option<(
        &crate::geometry::shapes::profile::Profile,
        Real,
        &[Real],
        &crate::geometry::shapes::slabs::Slabs,
    )> {
        match (general_only(), &self.obj.shape.kind) {
            (
                false,
                crate::geometry::shapes::shape::Kind::Revolution {
                    profile,
                    half_length,
                    table,
                    slabs: Some(slabs),
                },
            ) => Some((profile, *half_length, table, slabs)),
            _ => None,
        }
    }

    /// Local minima of the distance along the segment: `(t, distance)`, refined. On a solid
    /// of revolution's fast path, every minimum no farther than `upto` or than the least plus
    /// `above` (m) is proven to be among them.
    ///
    /// # Errors
    /// [`UNPROVEN_MINIMA`] when no proof settles the minima of a solid of revolution, and a
    /// NaN distance: never a list that may miss a minimum.
    pub(crate) fn minima(&self, seg: &Segment, (above, upto): (Real, Real)) -> Checked<Vec<(Real, Real)>> {
        let m = self.minima_unchecked(seg, (above, upto))?;
        for &(t, d) in &m {
            check(t, "a capsule link's distance minimum is NaN")?;
            check(d, "a capsule link's distance minimum is NaN")?;
        }
        Ok(m)
    }

    fn minima_unchecked(&self, seg: &Segment, (above, upto): (Real, Real)) -> Checked<Vec<(Real, Real)>> {
        if let Some((profile, h, table, slabs)) = self.revolution() {
            // The meridian search of `revolution` (grid and Newton, every minimum within the
            // contact tolerance proven found), each minimum's signed distance then from the
            // point query, as on the general path.
            let (a, b) = (self.to_local(&seg.a), self.to_local(&seg.b));
            let m = crate::geometry::queries::revolution::proven_minima(
                profile,
                h,
                table,
                &a,
                &b,
                (above, upto),
                slabs.scale(),
            )
            // No proof: a fault naming it, never a list that may miss a contact.
            .ok_or(Fault(UNPROVEN_MINIMA))?;
            return Ok(m.into_iter().map(|(t, _, _)| (t, self.dist_at(seg, t))).collect());
        }
        if let Some(t) = (!general_only())
            .then(|| {
                self.obj
                    .shape
                    .convex_segment_foot(&self.to_local(&seg.a), &self.to_local(&seg.b))
            })
            .flatten()
        {
            // A convex polyhedron: one minimum, where parry's closest points put it.
            return Ok(vec![(t, self.dist_at(seg, t))]);
        }
        if let crate::geometry::shapes::shape::Kind::Sphere { .. } = self.obj.shape.kind {
            // One minimum, in closed form: the foot of the centre on the segment.
            let c = Point3::from(self.obj.pose.translation.vector);
            let ab = seg.b - seg.a;
            let t = ((c - seg.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            return Ok(vec![(t, self.dist_at(seg, t))]);
        }
        const K: usize = 32;
        let ds: Vec<Real> = (0..=K)
            .map(|k| self.dist_at(seg, k as Real / K as Real))
            .collect();
        let mut out = Vec::new();
        for k in 0..=K {
            let l = if k > 0 { ds[k - 1] } else { Real::INFINITY };
            let r = if k < K { ds[k + 1] } else { Real::INFINITY };
            if ds[k] <= l && ds[k] <= r {
                let (a, b) = (
                    (k.saturating_sub(1)) as Real / K as Real,
                    ((k + 1).min(K)) as Real / K as Real,
                );
                let t = crate::geometry::roots::golden_max(&|t| -self.dist_at(seg, t), a, b);
                let t = self.polish(seg, t, a, b);
                let d = self.dist_at(seg, t);
                // Golden section assumes one minimum in the bracket; where it ends above the
                // grid point itself (a narrow feature at the segment's end), the grid point
                // is the nearer one.
                let grid = k as Real / K as Real;
                out.push(if ds[k] < d { (grid, ds[k]) } else { (t, d) });
            }
        }
        Ok(out)
    }

    /// A minimum of the distance along the segment polished past golden section's precision
    /// (about the square root of the rounding in `t`): secant steps on the derivative
    /// `dD/dt = n . (b - a)` (`n` the outward normal at the nearest point), kept in `[lo, hi]`
    /// and only where the distance does not grow beyond rounding.
    fn polish(&self, seg: &Segment, t: Real, lo: Real, hi: Real) -> Real {
        let ab = seg.b - seg.a;
        let slope = |t: Real| {
            let n = self.obj.shape.nearest(&self.to_local(&(seg.a + ab * t)));
            (self.obj.pose.rotation * n.normal.into_inner()).dot(&ab)
        };
        let (mut t0, mut t1) = (t, (t + 1e-7).min(hi));
        if t1 == t0 {
            t1 = (t - 1e-7).max(lo);
        }
        let (mut g0, mut g1) = (slope(t0), slope(t1));
        for _ in 0..8 {
            if g1 == g0 {
                break;
            }
            let t2 = (t1 - g1 * (t1 - t0) / (g1 - g0)).clamp(lo, hi);
            (t0, g0) = (t1, g1);
            t1 = t2;
            g1 = slope(t1);
            if (t1 - t0).abs() <= 1e-15 {
                break;
            }
        }
        // Flat at the minimum: equal distances to rounding count as no growth.
        let (d1, d) = (self.dist_at(seg, t1), self.dist_at(seg, t));
        if d1 <= d + 1e-14 * (d.abs() + ab.norm()) {
            t1
        } else {
            t
        }
    }

    /// The link's signed clearance: the segment's distance to the object less the link radius.
    ///
    /// # Errors
    /// A NaN clearance, or a nearest point on a solid of revolution that no proof settles.
    pub(crate) fn clearance(&self, seg: &Segment) -> Checked<Real> {
        check(
            self.clearance_unchecked(seg)?,
            "a capsule link's clearance is NaN",
        )
    }

    fn clearance_unchecked(&self, seg: &Segment) -> Checked<Real> {
        let (a, b) = (self.to_local(&seg.a), self.to_local(&seg.b));
        if let Some(d) = self.obj.shape.segment_distance(&a, &b) {
            return Ok(d - self.rc);
        }
        if let Some((profile, h, table, slabs)) = self.revolution() {
            // Far away the spheres' lower bound (all conservative advancement needs); a sign
            // change, and so the refined touch, only ever comes from the exact branch.
            let lb = slabs.lower_bound(&a, &b) - self.rc;
            if lb > 0.0 {
                return Ok(lb);
            }
            if crate::geometry::queries::revolution::crosses(profile, h, &a, &b) {
                return Ok(-self.rc);
            }
            if let Some(w) = self.warm.get() {
                if let Some((t, s, e)) =
                    crate::geometry::queries::revolution::tracked_minimum(profile, h, table, slabs, &a, &b, w)
                {
                    self.warm.set(Some((t, s)));
                    return Ok(e.sqrt() - self.rc);
                }
            }
            // No proof: a fault naming it, never an answer.
            let best = crate::geometry::queries::revolution::proven_nearest(
                profile,
                h,
                table,
                &a,
                &b,
                slabs.scale(),
            )
            .ok_or(Fault(crate::geometry::queries::revolution::UNPROVEN))?;
            self.warm.set(Some((best.0, best.1)));
            return Ok(best.2.sqrt() - self.rc);
        }
        let m = self.minima(seg, (0.0, 0.0))?;
        let least = m.iter().map(|m| m.1).reduce(Real::min);
        // A segment always has a nearest point: no minimum found is a fault, never "clear".
        Ok(least.ok_or(Fault("a capsule link's distance has no minimum"))? - self.rc)
    }
}

/// The fault of a segment whose distance minima on a solid of revolution no proof settles.
pub(crate) const UNPROVEN_MINIMA: &str =
    "a capsule link's distance minima on a solid of revolution could not be proven complete";
