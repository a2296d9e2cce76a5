//! Solid link parts against solids of revolution on the true surface: the tessellation that
//! parry queries only seeds the search; the reported gap, contact point and normal come from
//! the object's analytic signed distance.
//!
//! For a part `P` (any parry shape: box, cylinder, ball, capsule, hull, mesh) the true gap is
//! `min over x in P of sd(x)`, `sd` the object's signed distance (`Shape::nearest`: analytic
//! for solids of revolution, its gradient the outward normal at the nearest point). It is found
//! by projected gradient descent on `P` from the tessellation's closest point: `x <- proj_P(x -
//! t n(x))`, with Barzilai-Borwein steps and backtracking, until a step moves less than
//! [`STEP_TOL`] times the scale. At the minimum the object's normal at the nearest point lies
//! in the part's normal cone there (a face, edge or vertex of the part touches), which is the
//! contact condition itself.

use crate::geometry::fault::Checked;
use crate::geometry::fault::UNSUPPORTED;
use crate::geometry::object::Object;
use crate::geometry::shapes::shape::{Collider, Shape};
use crate::kinematics::LinkSolid;
use crate::math::{from_pv, parry_pose, pv, Isometry3, Point3, Real, UnitVector3, Vector3};
use parry3d_f64::bounding_volume::BoundingVolume;
use parry3d_f64::math::Pose;
use parry3d_f64::query;

/// A descent step shorter than this times the scale ends it.
const STEP_TOL: Real = 1e-13;
/// Descent steps at most (a typical contact takes 10 to 40).
const MAX_STEPS: usize = 400;
/// How far from the tessellation's gap a region may be and still be refined: this times the
/// scale, beyond any chordal error of the tessellation (`7.5e-5` times the radius around, and
/// the profile's sag along).
pub(crate) const SEED_WINDOW: Real = 2e-3;

/// A contact of a link part with the object's true surface, in the object's frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TrueHit {
    /// The part's point nearest the object (deepest inside it when they overlap).
    pub link_point: Point3,
    /// The object's surface point nearest it.
    pub point: Point3,
    /// The object's outward normal there.
    pub normal: UnitVector3,
    /// The signed gap (negative: penetration).
    pub gap: Real,
}

/// The part's point nearest `x` (`x` itself inside the part), both in the object's frame.
fn project(part: &dyn parry3d_f64::shape::Shape, local: &Isometry3, x: &Point3) -> Point3 {
    let y = local.inverse_transform_point(x);
    local * from_pv(part.project_local_point(pv(&y), true).point)
}

/// The true gap of one part (at `local` in the object's frame) against `shape`, descending
/// from `seed` (a point of the part, or near it), at length `scale`.
pub(crate) fn descend(
    part: &dyn parry3d_f64::shape::Shape,
    local: &Isometry3,
    shape: &Shape,
    seed: &Point3,
    scale: Real,
) -> Option<TrueHit> {
    if let Some(b) = part.as_ball() {
        return Some(round(shape, &(local * Point3::origin()), b.radius));
    }
    if let Some(c) = part.as_capsule() {
        let (a, b) = (local * from_pv(c.segment.a), local * from_pv(c.segment.b));
        return core_minimum(shape, &a, &b, scale).map(|p| round(shape, &p, c.radius));
    }
    let tol = STEP_TOL * scale;
    let mut x = project(part, local, seed);
    let mut n = shape.nearest(&x);
    let mut t = 0.25 * shape.bounding_radius().max(tol);
    let mut prev: Option<(Point3, Vector3)> = None;
    // Stationarity is measured with a fixed step: the projected step of length `t_ref` along
    // the gradient shrinks to nothing only at a constrained minimum (a face, edge or vertex
    // whose normal cone holds the object's normal), whatever the backtracking did.
    let t_ref = 0.25 * shape.bounding_radius().max(tol);
    for _ in 0..MAX_STEPS {
        if !(n.distance.is_finite() && x.coords.iter().all(|v| v.is_finite())) {
            return None;
        }
        let g = n.normal.into_inner();
        let y_ref = project(part, local, &(x - g * t_ref));
        if (y_ref - x).norm() <= tol {
            break;
        }
        // The fixed step is a candidate too: on an edge or a curved face it lands on the
        // constrained minimum's neighbourhood in one projection where short steps zigzag.
        let n_ref = shape.nearest(&y_ref);
        // Barzilai-Borwein: the last step over the change of the gradient along it.
        if let Some((px, pg)) = prev {
            let (s, y) = (x - px, g - pg);
            let sy = s.dot(&y);
            if sy > 0.0 {
                t = (s.norm_squared() / sy).clamp(tol, shape.bounding_radius());
            }
        }
        // Backtrack until the gap falls (Armijo on the projected step).
        let mut accepted = None;
        for _ in 0..60 {
            let y = project(part, local, &(x - g * t));
            let step = y - x;
            let ny = shape.nearest(&y);
            if ny.distance <= n.distance - 1e-4 * step.norm_squared() / t || step.norm() <= tol {
                accepted = Some((y, ny, step.norm()));
                break;
            }
            t *= 0.5;
        }
        let long = n_ref.distance <= n.distance - 1e-4 * (y_ref - x).norm_squared() / t_ref;
        let (y, ny) = match accepted {
            Some((y, ny, _)) if !long || ny.distance <= n_ref.distance => (y, ny),
            _ if long => (y_ref, n_ref),
            _ => break,
        };
        prev = Some((x, g));
        x = y;
        n = ny;
    }
    Some(TrueHit {
        link_point: x,
        point: n.point,
        normal: n.normal,
        gap: n.distance,
    })
}

/// The contact of a ball of `radius` centred at `c` (object frame): the centre's own nearest
/// surface point, the gap its distance less the radius (exact).
fn round(shape: &Shape, c: &Point3, radius: Real) -> TrueHit {
    let n = shape.nearest(c);
    TrueHit {
        link_point: c - n.normal.into_inner() * radius,
        point: n.point,
        normal: n.normal,
        gap: n.distance - radius,
    }
}

/// The point of the segment `a -> b` whose signed distance to the object is smallest: the
/// root of its derivative along the segment (the object's normal there dotted with the
/// segment's direction), bracketed by 32 samples and refined by the Illinois method (exact to
/// rounding, where a search on the distance itself would reach only its square root), or an
/// end.
fn core_minimum(shape: &Shape, a: &Point3, b: &Point3, scale: Real) -> Option<Point3> {
    let e = b - a;
    if e.norm() <= STEP_TOL * scale {
        return Some(*a);
    }
    let at = |t: Real| a + e * t;
    let sd = |t: Real| shape.nearest(&at(t)).distance;
    let slope = |t: Real| shape.nearest(&at(t)).normal.dot(&e);
    let n = 32;
    let mut best = if sd(0.0) <= sd(1.0) { 0.0 } else { 1.0 };
    let mut best_sd = sd(best);
    let mut prev = (0.0, slope(0.0));
    for i in 1..=n {
        let t = i as Real / n as Real;
        let st = slope(t);
        if prev.1 < 0.0 && st >= 0.0 {
            let root = crate::geometry::roots::illinois(&slope, prev.0, t, prev.1, st, 0.0).root();
            let v = sd(root);
            if v < best_sd {
                (best, best_sd) = (root, v);
            }
        }
        prev = (t, st);
    }
    best_sd.is_finite().then(|| at(best))
}

/// Seeds of the true contacts of a link at `motion`: the tessellation's triangle contacts within
/// `window` of its gap, one per region (hits closer than `merge` go together), as points of
/// the part (object frame), with the part's index.
fn seeds(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    window: Real,
    merge: Real,
) -> Checked<Vec<(usize, Isometry3, Point3)>> {
    let Collider::Mesh(mesh, _) = obj.shape.collider() else {
        return Ok(Vec::new());
    };
    let inv = obj.pose.inverse();
    let id = Pose::IDENTITY;
    let mut found: Vec<(Real, usize, Isometry3, Point3)> = Vec::new();
    for (k, (frame, _, s)) in solid.shapes().enumerate() {
        let local = inv * motion * frame;
        let pp = parry_pose(&local);
        // The closest pair first (one seed even when no triangle is within the window).
        if let Some(c) =
            query::contact(&pp, s.as_ref(), &id, mesh.as_ref(), window).map_err(|_| UNSUPPORTED)?
        {
            found.push((c.dist, k, local, from_pv(c.point1)));
        }
        let aabb = s.compute_aabb(&pp).loosened(window.max(0.0));
        for tri in mesh.bvh().intersect_aabb(&aabb) {
            let tri = mesh.triangle(tri);
            if let Some(c) = query::contact(&pp, s.as_ref(), &id, &tri, window).map_err(|_| UNSUPPORTED)? {
                found.push((c.dist, k, local, from_pv(c.point1)));
            }
        }
    }
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut kept: Vec<(usize, Isometry3, Point3)> = Vec::new();
    for (_, k, local, p) in found {
        if kept.iter().all(|(j, _, q)| *j != k || (q - p).norm() > merge) {
            kept.push((k, local, p));
        }
    }
    Ok(kept)
}

/// The true contacts of a link with a solid of revolution (`obj`'s shape) at `motion`, in the
/// object's frame: every region the tessellation puts within [`SEED_WINDOW`] times `scale` of
/// touching, descended on the true surface; minima that land within `merge` of each other on
/// the object are one (the smaller gap stays). Empty when no part comes that near.
pub(crate) fn true_hits(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    scale: Real,
    merge: Real,
) -> Checked<Vec<TrueHit>> {
    let window = SEED_WINDOW * scale;
    let coarse = 0.05 * scale;
    let parts: Vec<_> = solid.shapes().map(|(_, _, s)| s.clone()).collect();
    let mut hits: Vec<TrueHit> = seeds(solid, motion, obj, window, coarse)?
        .into_iter()
        .filter_map(|(k, local, p)| descend(parts[k].as_ref(), &local, &obj.shape, &p, scale))
        .collect();
    hits.sort_by(|a, b| a.gap.total_cmp(&b.gap));
    let mut kept: Vec<TrueHit> = Vec::with_capacity(hits.len());
    for h in hits {
        if kept.iter().all(|k| (k.point - h.point).norm() > merge) {
            kept.push(h);
        }
    }
    Ok(kept)
}

/// The link's true gap to a solid of revolution where the tessellation puts it within the
/// window ([`true_hits`]' smallest), else the tessellation's own clearance `far` (a gap larger
/// than the window, whose sign is the true one).
pub(crate) fn true_clearance(
    solid: &LinkSolid,
    motion: &Isometry3,
    obj: &Object,
    scale: Real,
    far: Real,
) -> Checked<Real> {
    if far > SEED_WINDOW * scale {
        return Ok(far);
    }
    Ok(true_hits(solid, motion, obj, scale, Real::INFINITY)?
        .first()
        .map_or(far, |h| h.gap))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::shape::Shape;

    #[test]
    fn a_box_face_on_a_sphere_descends_to_the_closed_form() {
        // A unit sphere (as a solid of revolution: constant radius would be a cylinder; the
        // sphere's own path is exact, so use it as the object whose nearest point is known)
        // and a box whose face lies 0.1 below the sphere, tilted so that the contact is inside
        // the face: the gap and the points are the closed form.
        let sphere = Shape::sphere(1.0).unwrap();
        let cuboid = parry3d_f64::shape::Cuboid::new(pv(&Point3::new(0.5, 0.5, 0.05)));
        let rot = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 0.2);
        // The box's top face has normal rot * z; its centre sits at distance 1.1 + 0.05 from
        // the origin along -(rot * z), offset along the face by 0.1.
        let nz = rot * Vector3::z();
        let along = rot * Vector3::x();
        let c = Point3::from(-nz * 1.15 + along * 0.1);
        let local = Isometry3::from_parts(c.coords.into(), rot);
        let hit = descend(&cuboid, &local, &sphere, &(c + along * 0.3), 1.0).unwrap();
        assert!((hit.gap - 0.1).abs() < 1e-13, "{}", hit.gap);
        assert!((hit.point - Point3::from(-nz)).norm() < 1e-12, "{}", hit.point);
        assert!((hit.link_point - Point3::from(-nz * 1.1)).norm() < 1e-12);
    }
}
