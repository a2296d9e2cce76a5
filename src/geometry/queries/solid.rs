//! Solid links against any object, through parry: signed clearance and the contacts within a
//! distance. Convex objects give one contact per link part (parry's GJK/EPA); meshes (and the
//! tessellated solids of revolution) give one per touching triangle, merged where they
//! coincide, so a link across a concave region touches at several places.

use crate::geometry::fault::{check, Checked, UNSUPPORTED};
use crate::geometry::object::Object;
use crate::geometry::shapes::shape::{Collider, Kind};
use crate::kinematics::LinkSolid;
use crate::math::{from_pv, parry_pose, Isometry3, Point3, Real, UnitVector3, Vector3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::Pose;
use parry3d_f64::query;
use parry3d_f64::shape::SharedShape;

/// Contacts of one link closer than `MERGE` times its reach are one contact (the smaller gap
/// stays): a face touching a mesh across many triangles gives one contact, two separate touches
/// of a concave object give two.
pub(crate) const MERGE: Real = 0.25;

/// A contact between a solid link and the object (world frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Hit {
    /// The point on the object's surface.
    pub point: Point3,
    /// The point on the link's surface.
    pub link_point: Point3,
    /// The inward normal (into the object).
    pub normal: UnitVector3,
    /// Signed gap (negative: penetration).
    pub gap: Real,
}

/// The pose of each part in the object's local frame, for a link at `motion`.
fn local_frames<'s>(
    solid: &'s LinkSolid,
    motion: &'s Isometry3,
    obj: &'s Object,
) -> impl Iterator<Item = (Isometry3, &'s parry3d_f64::shape::SharedShape)> + 's {
    let inv = obj.pose.inverse();
    solid.shapes().map(move |(frame, _, s)| (inv * motion * frame, s))
}

/// Signed clearance between the link and the object: the smallest gap over the link's parts
/// (negative: penetration depth). Against a mesh, a part clear of the mesh's bounding sphere or
/// of its convex hull contributes that gap, a lower bound of its own that is positive exactly
/// where it is (so every sign, and every touch the closing rule finds, is the same; on a convex
/// mesh outside it the value is the distance itself).
///
/// Against a solid of revolution the gap within [`crate::geometry::queries::refine::SEED_WINDOW`] times `scale`
/// of touching is the true surface's ([`crate::geometry::queries::refine::true_clearance`]), not the
/// tessellation's.
///
/// # Errors
/// A NaN clearance, or a parry query that refuses the pair of shapes (never "clear").
pub(crate) fn clearance(solid: &LinkSolid, motion: &Isometry3, obj: &Object, scale: Real) -> Checked<Real> {
    let c = clearance_with(solid, motion, obj, true)?;
    on_true_surface(solid, motion, obj, scale, c)
}

/// The tessellation's clearance `c` of a solid of revolution made the true surface's near it.
/// Every solid-link clearance passes here, and a NaN is a fault.
fn on_true_surface(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    scale: Real,
    c: Real,
) -> Checked<Real> {
    let c = if matches!(obj.shape.kind, Kind::Revolution { .. }) {
        crate::geometry::queries::refine::true_clearance(solid, motion, obj, scale, c)?
    } else {
        c
    };
    check(c, "a solid link's clearance is NaN")
}

/// [`clearance`] for root finding: the gap where the link is clear, and for an overlap only its
/// sign (`-MIN_POSITIVE`), which spares the penetration-depth query (tens of microseconds on a
/// mesh against the distance query's one).
///
/// # Errors
/// As [`clearance`].
pub(crate) fn clearance_sign(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    scale: Real,
) -> Checked<Real> {
    let c = clearance_with(solid, motion, obj, false)?;
    on_true_surface(solid, motion, obj, scale, c)
}

/// The link's signed clearance to a ball of `radius` whose centre is `centre` in the link's
/// own (zero-angle) frame: the centre's signed distance to each part less the radius (the
/// closings' inner loop against a ball, which moves the centre instead of the link). `None`
/// when the centre lies inside a mesh part (an open mesh has no inside to project from: the
/// general clearance decides).
pub(crate) fn ball_clearance(solid: &LinkSolid, centre: &Point3, radius: Real) -> Option<Real> {
    let mut best = Real::INFINITY;
    for (frame, _, s) in solid.shapes() {
        best = best.min(centre_distance(s, &frame.inverse_transform_point(centre))? - radius);
    }
    Some(best)
}

/// The signed distance of a point `c` (in the part's frame) to a part, from its projection:
/// negative inside a solid part; `None` inside a mesh part (an open mesh has no inside to
/// project from).
fn centre_distance(s: &SharedShape, c: &Point3) -> Option<Real> {
    let c = crate::math::pv(c);
    if s.as_trimesh().is_some() {
        let proj = s.project_local_point(c, true);
        (!proj.is_inside).then(|| (c - proj.point).length())
    } else {
        let proj = s.project_local_point(c, false);
        let d = (c - proj.point).length();
        Some(if proj.is_inside { -d } else { d })
    }
}

fn clearance_with(solid: &LinkSolid, motion: &Isometry3, obj: &Object, depth: bool) -> Checked<Real> {
    let mut best = Real::INFINITY;
    // A ball's centre in the link's frame, once.
    let ball_centre = motion.inverse_transform_point(&Point3::from(obj.pose.translation.vector));
    for (frame, _, s) in solid.shapes() {
        // Against a ball, the signed distance of its centre to the part less its radius, from
        // the centre's projection on the part (exact, overlaps included: the root finding gets
        // a depth, not only a sign). For a mesh part a centre inside it goes on to the queries
        // below.
        if let Collider::Ball(b) = obj.shape.collider() {
            if let Some(d) = centre_distance(s, &frame.inverse_transform_point(&ball_centre)) {
                best = best.min(d - b.radius);
                continue;
            }
        }
        let pp = parry_pose(&(obj.pose.inverse() * motion * frame));
        let c = match mesh_lower_bound(&pp, s, obj) {
            Some(lb) => lb,
            None => part_clearance(&pp, s, obj, depth)?,
        };
        best = best.min(check(c, "a solid link's clearance is NaN")?);
    }
    Ok(best)
}

/// Far from a mesh, a lower bound of a part's distance with the right sign (all conservative
/// advancement needs): parry's best-first search over the mesh's BVH prunes poorly there
/// (100 us against 1 us near the surface). The bounding spheres' gap, else outside the mesh's
/// convex hull the (convex, fast) distance to the hull, equal to the mesh's where it is
/// convex. `None` near the mesh (inside its hull: a concavity, or touching), and for other
/// objects.
fn mesh_lower_bound(pp: &Pose, s: &SharedShape, obj: &Object) -> Option<Real> {
    let Collider::Mesh(_, hull) = obj.shape.collider() else {
        return None;
    };
    let bs = s.compute_bounding_sphere(pp);
    let c = Vector3::new(bs.center.x, bs.center.y, bs.center.z);
    let lb = c.norm() - bs.radius - obj.shape.bounding_radius();
    if lb > 0.0 {
        return Some(lb);
    }
    let d = query::distance(pp, s.as_ref(), &Pose::IDENTITY, hull.as_ref()?).ok()?;
    (d.distance > 0.0).then_some(d.distance)
}

/// A part's signed clearance by parry's queries. Separated: parry's distance (best-first over
/// a mesh's BVH). Touching or overlapping: the penetration depth from a contact query without
/// prediction margin (only the sign, `-MIN_POSITIVE`, unless `depth`). Against a mesh an
/// intersection test goes first: it stops at the first triangle it finds, where the distance
/// query, whose bounds are all zero when the shapes overlap, visits many.
fn part_clearance(pp: &Pose, s: &SharedShape, obj: &Object, depth: bool) -> Checked<Real> {
    let id = Pose::IDENTITY;
    let g: &dyn parry3d_f64::shape::Shape = match obj.shape.collider() {
        Collider::Ball(b) => b,
        Collider::Convex(c) => c.as_ref(),
        Collider::Mesh(m, _) => m.as_ref(),
    };
    let mesh = matches!(obj.shape.collider(), Collider::Mesh(..));
    let overlaps = mesh
        && query::intersection_test(pp, s.as_ref(), &id, g)
            .map_err(|_| UNSUPPORTED)?
            .intersecting;
    let d = if overlaps {
        0.0
    } else {
        query::distance(pp, s.as_ref(), &id, g)
            .map_err(|_| UNSUPPORTED)?
            .distance
    };
    Ok(match d {
        // Clear of a mesh's surface, the part may still lie wholly inside it: penetration.
        d if d > 0.0 && mesh && inside(pp, s.as_ref(), obj) => -d,
        d if d > 0.0 => d,
        _ if !depth => -Real::MIN_POSITIVE,
        // Touching or overlapping: the depth of the contact, which exists (no contact at all
        // would contradict the distance just computed: the touch itself, gap zero).
        _ => match query::contact(pp, s.as_ref(), &id, g, 0.0).map_err(|_| UNSUPPORTED)? {
            Some(c) => c.dist.min(0.0),
            None => 0.0,
        },
    })
}

/// The contact of a mesh part (at `local` in the ball's frame) with a ball of `radius` at the
/// origin, as parry's contact query reports it (`point1` on the part, `point2` on the ball,
/// `normal1` from the part toward the ball, `dist` the signed gap), when the gap is at most
/// `within`: the ball's centre projected on the part. A centre inside a closed part (by its
/// pseudo-normals) goes to parry's contact query.
fn ball_mesh_contact(
    local: &Isometry3,
    part: &dyn parry3d_f64::shape::Shape,
    radius: Real,
    within: Real,
) -> Option<query::Contact> {
    let centre = local.inverse() * Point3::origin();
    let proj = part.project_local_point(crate::math::pv(&centre), true);
    let on_part = from_pv(proj.point);
    let d = (centre - on_part).norm();
    if proj.is_inside || d <= 0.0 {
        let pp = parry_pose(local);
        let ball = parry3d_f64::shape::Ball::new(radius);
        return query::contact(&pp, part, &Pose::IDENTITY, &ball, within)
            .ok()
            .flatten();
    }
    let gap = d - radius;
    if gap > within {
        return None;
    }
    // In the ball's frame: from the part's point toward the centre.
    let (p1, c) = (local * on_part, Point3::origin());
    let n = (c - p1) / d;
    let to = |v: Vector3| parry3d_f64::math::Vector::new(v.x, v.y, v.z);
    Some(query::Contact::new(
        to(p1.coords),
        to((c - n * radius).coords),
        to(n),
        to(-n),
        gap,
    ))
}

/// Whether a part (at `pp` in the object's frame) clear of the object's surface lies inside it:
/// one point of the part (its projection of its bounding sphere's centre) tested against the
/// object's signed distance (pseudo-normals for meshes, analytic for solids of revolution).
fn inside(pp: &Pose, part: &dyn parry3d_f64::shape::Shape, obj: &Object) -> bool {
    let c = part.compute_local_bounding_sphere().center;
    let on_part = part.project_local_point(c, true).point;
    obj.shape.nearest(&from_pv(pp * on_part)).distance < 0.0
}

/// Every contact of the link with a gap at most `within`, in the world frame, as local minima:
/// two contacts closer than `merge` on the object count as one (the smaller gap stays). Against
/// a solid of revolution the contacts are the true surface's ([`crate::geometry::queries::refine::true_hits`],
/// seeded by its tessellation at length `scale`).
pub(crate) fn hits(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    within: Real,
    merge: Real,
    scale: Real,
) -> Checked<Vec<Hit>> {
    let hits = if matches!(obj.shape.kind, Kind::Revolution { .. }) {
        crate::geometry::queries::refine::true_hits(solid, motion, obj, scale, merge)?
            .into_iter()
            .filter(|h| h.gap <= within)
            .map(|h| Hit {
                point: obj.pose * h.point,
                link_point: obj.pose * h.link_point,
                normal: obj.pose.rotation * -h.normal,
                gap: h.gap,
            })
            .collect()
    } else {
        parry_hits(solid, motion, obj, within, merge)?
    };
    for h in &hits {
        check(h.gap, "a solid link's contact gap is NaN")?;
    }
    Ok(hits)
}

/// [`hits`] through parry's contact queries (on a solid of revolution, its tessellation).
fn parry_hits(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    within: Real,
    merge: Real,
) -> Checked<Vec<Hit>> {
    let id = Pose::IDENTITY;
    let mut out: Vec<Hit> = Vec::new();
    let push = |out: &mut Vec<Hit>, c: query::Contact| {
        let (p2, p1) = (from_pv(c.point2), from_pv(c.point1));
        // point1 and normal1 come out in the object's local frame (shape 2's frame is the
        // identity there).
        // The analytic shapes' own nearest point and normal (exact for the sphere; for a solid
        // of revolution, the tessellation's contact projected back onto the true surface).
        let (point, normal) = match &obj.shape.kind {
            Kind::Revolution { .. } | Kind::Sphere { .. } => {
                let n = obj.shape.nearest(&p2);
                (n.point, -n.normal.into_inner())
            }
            _ => (p2, Vector3::new(c.normal1.x, c.normal1.y, c.normal1.z)),
        };
        let Some(normal) = UnitVector3::try_new(obj.pose.rotation * normal, 1e-300) else {
            return;
        };
        let hit = Hit {
            point: obj.pose * point,
            link_point: obj.pose * p1,
            normal,
            gap: c.dist,
        };
        out.push(hit);
    };
    for (local, s) in local_frames(solid, motion, obj) {
        let pp = parry_pose(&local);
        match obj.shape.collider() {
            // A mesh part against a ball: the ball's centre projected on the part (best-first
            // over its BVH), where parry's contact query visits every triangle within the
            // ball's box, all of a small link's.
            Collider::Ball(b) if s.as_trimesh().is_some() => {
                if let Some(c) = ball_mesh_contact(&local, s.as_ref(), b.radius, within) {
                    push(&mut out, c);
                }
            }
            Collider::Ball(b) => {
                if let Some(c) = query::contact(&pp, s.as_ref(), &id, b, within).map_err(|_| UNSUPPORTED)? {
                    push(&mut out, c);
                }
            }
            Collider::Convex(cv) => {
                if let Some(c) =
                    query::contact(&pp, s.as_ref(), &id, cv.as_ref(), within).map_err(|_| UNSUPPORTED)?
                {
                    push(&mut out, c);
                }
            }
            Collider::Mesh(m, ..) => {
                let aabb = s.compute_aabb(&pp).loosened(within.max(0.0));
                for t in m.bvh().intersect_aabb(&aabb) {
                    let tri = m.triangle(t);
                    if let Some(c) =
                        query::contact(&pp, s.as_ref(), &id, &tri, within).map_err(|_| UNSUPPORTED)?
                    {
                        push(&mut out, c);
                    }
                }
            }
        }
    }
    // Keep the local minima: the smallest gap first, then every hit farther than `merge` from
    // all kept ones (a mesh face touched by many triangles gives one contact per region).
    out.sort_by(|a, b| a.gap.total_cmp(&b.gap));
    let mut kept: Vec<Hit> = Vec::with_capacity(out.len().min(8));
    for h in out {
        if kept.iter().all(|k| (k.point - h.point).norm() > merge) {
            kept.push(h);
        }
    }
    Ok(kept)
}

/// The parameter of `p` along the segment `a -> b` (0 at `a`, 1 at `b`).
pub(crate) fn along(a: &Point3, b: &Point3, p: &Point3) -> Real {
    let ab = b - a;
    (p - a).dot(&ab) / ab.norm_squared()
}
