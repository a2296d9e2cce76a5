//! Object shapes and their distance queries, in the object's local frame. This is the only
//! module that talks to parry's query API.
//!
//! Local frames: a shape's local origin is the object's centre of gravity; solids of revolution
//! (cylinders, tsuzumi, profiles) have their axis along local `y`, `s` measured along it.

use crate::error::{Error, Result};
use crate::geometry::roots::{golden_max, illinois};
use crate::geometry::shapes::profile::Profile;
use crate::math::{from_pv, pv, Point3, Real, UnitVector3, Vector3};
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{ConvexPolyhedron, TriMesh};
use std::sync::Arc;

/// An object shape.
#[derive(Clone, Debug)]
pub struct Shape {
    pub(crate) kind: Kind,
    /// Bounding radius about the local origin, computed once.
    bounding: Real,
    /// The shape as a parry collider for solid links, built on first use.
    collider: Arc<std::sync::OnceLock<Collider>>,
}

/// Segments of the tessellation a solid of revolution gets for solid-link queries: around the
/// axis, and along it. Its chordal error is `rho (1 - cos(pi / AROUND))`, about `7.5e-5 rho`;
/// contact points and normals are then projected onto the true surface.
pub(crate) const REVOLUTION_AROUND: usize = 256;
/// See [`REVOLUTION_AROUND`].
pub(crate) const REVOLUTION_ALONG: usize = 64;

/// An object shape as parry sees it (for solid links).
#[derive(Debug)]
pub(crate) enum Collider {
    Ball(parry3d_f64::shape::Ball),
    Convex(Arc<ConvexPolyhedron>),
    /// A mesh and, when its vertices span a volume, their convex hull (a lower bound of the
    /// distance from outside it).
    Mesh(Arc<TriMesh>, Option<ConvexPolyhedron>),
}

/// Samples of a revolution profile used for coarse searches: `rho` at (at least) `TABLE + 1`
/// evenly spaced `s` over `[-h, h]`; a sampled profile's table has at least two entries per
/// knot interval ([`table_size`]), so no feature of its interpolant falls between entries.
const TABLE: usize = 64;

/// The most table intervals a sampled profile gets (a profile sampled finer is still read at
/// this resolution: 2.4 um on the paper's 0.6 m tsuzumi).
const TABLE_MAX: usize = 1 << 18;

/// Table intervals for `profile` over `[-h, h]`: [`TABLE`], or twice the knots' density.
fn table_size(profile: &Profile, h: Real) -> usize {
    match profile.knot_spacing() {
        Some(d) if d > 0.0 => ((4.0 * h / d).ceil() as usize).clamp(TABLE, TABLE_MAX),
        _ => TABLE,
    }
}

#[derive(Clone, Debug)]
pub(crate) enum Kind {
    Sphere {
        radius: Real,
    },
    Revolution {
        profile: Arc<Profile>,
        half_length: Real,
        table: Arc<[Real]>,
        /// Bounding spheres per slab of the axis (the far-field lower bound of the closing).
        slabs: Option<Arc<crate::geometry::shapes::slabs::Slabs>>,
    },
    /// A convex polyhedron and its vertex graph (the climbing support map).
    Convex(Arc<ConvexPolyhedron>, Arc<crate::geometry::shapes::hull::Graph>),
    Mesh(Arc<TriMesh>),
}

/// The nearest surface point to a query point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Nearest {
    /// The surface point.
    pub point: Point3,
    /// Outward unit normal there (analytic for spheres and solids of revolution).
    pub normal: UnitVector3,
    /// Signed distance from the query point (negative inside).
    pub distance: Real,
}

fn bad(reason: impl Into<String>) -> Error {
    Error::InvalidShape {
        reason: reason.into(),
    }
}

impl Shape {
    /// A sphere.
    ///
    /// # Errors
    /// A radius that is not positive and finite.
    pub fn sphere(radius: Real) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(bad(format!("sphere radius {radius} must be positive and finite")));
        }
        Ok(Self::from_kind(Kind::Sphere { radius }))
    }

    /// A solid of revolution about local `y` with radius profile `rho(s)`, `|s| <= half_length`,
    /// closed by flat end caps.
    ///
    /// # Errors
    /// A half-length that is not positive and finite, a profile that is negative or
    /// non-finite somewhere on 257 evenly spaced samples, or a sampled profile whose knots do
    /// not span `[-half_length, half_length]` (to `1e-12` of it: past its last knot a sampled
    /// profile holds its radius but not its slope, so it would describe another surface).
    pub fn revolution(profile: Profile, half_length: Real) -> Result<Self> {
        if !(half_length.is_finite() && half_length > 0.0) {
            return Err(bad(format!(
                "half-length {half_length} must be positive and finite"
            )));
        }
        if let Some((first, last)) = profile.knot_span() {
            let slack = 1e-12 * half_length;
            if first > -half_length + slack || last < half_length - slack {
                return Err(bad(format!(
                    "the profile's samples span [{first}, {last}], not the solid's [-{half_length}, {half_length}]"
                )));
            }
        }
        for k in 0..=256 {
            let s = -half_length + 2.0 * half_length * k as Real / 256.0;
            let (r, dr) = profile.eval(s);
            if !(r.is_finite() && dr.is_finite() && r >= 0.0) {
                return Err(bad(format!(
                    "profile rho({s}) = {r}, rho' = {dr}: must be finite and >= 0"
                )));
            }
        }
        let n = table_size(&profile, half_length);
        let table: Arc<[Real]> = (0..=n)
            .map(|k| {
                profile
                    .eval(-half_length + 2.0 * half_length * k as Real / n as Real)
                    .0
            })
            .collect();
        let slabs = crate::geometry::shapes::slabs::Slabs::new(&profile, half_length).map(Arc::new);
        Ok(Self::from_kind(Kind::Revolution {
            profile: Arc::new(profile),
            half_length,
            table,
            slabs,
        }))
    }

    /// A cylinder of `radius` about local `y`, `|y| <= half_length`.
    ///
    /// # Errors
    /// As [`Shape::revolution`], and a radius that is not positive.
    pub fn cylinder(radius: Real, half_length: Real) -> Result<Self> {
        if !(radius.is_finite() && radius > 0.0) {
            return Err(bad(format!(
                "cylinder radius {radius} must be positive and finite"
            )));
        }
        Self::revolution(Profile::constant(radius)?, half_length)
    }

    /// The paper's tsuzumi (Fig. 9): `rho(s) = r + (R - r) (s / h)^2` about local `y`.
    ///
    /// # Errors
    /// Non-positive or non-finite `r`, `R` or `h`.
    pub fn tsuzumi(r: Real, end_radius: Real, h: Real) -> Result<Self> {
        if !(r.is_finite() && r > 0.0 && end_radius.is_finite() && end_radius > 0.0) {
            return Err(bad("tsuzumi radii must be positive and finite"));
        }
        Self::revolution(Profile::tsuzumi(r, end_radius, h)?, h)
    }

    /// The convex hull of `points` (the local origin is taken as the centre of gravity).
    ///
    /// # Errors
    /// Non-finite points, or points whose hull has no volume.
    pub fn convex_hull(points: &[Point3]) -> Result<Self> {
        if points.iter().any(|p| !p.coords.norm().is_finite()) {
            return Err(bad(
                "convex hull points must be finite, with a finite distance to the origin",
            ));
        }
        let pts: Vec<PVec> = points.iter().map(pv).collect();
        let hull = ConvexPolyhedron::from_convex_hull(&pts).ok_or_else(|| bad("degenerate convex hull"))?;
        let graph = Arc::new(crate::geometry::shapes::hull::Graph::new(&hull));
        Ok(Self::from_kind(Kind::Convex(Arc::new(hull), graph)))
    }

    /// A closed, consistently oriented triangle mesh (possibly non-convex).
    ///
    /// # Errors
    /// Non-finite vertices (or a vertex whose distance to the origin overflows), out-of-range
    /// indices, or a mesh parry refuses.
    pub fn mesh(vertices: &[Point3], triangles: &[[u32; 3]]) -> Result<Self> {
        // A finite vertex whose length overflows (coordinates past 1e154) would give an
        // infinite bounding radius.
        if vertices.iter().any(|p| !p.coords.norm().is_finite()) {
            return Err(bad(
                "mesh vertices must be finite, with a finite distance to the origin",
            ));
        }
        if triangles.iter().flatten().any(|&i| i as usize >= vertices.len()) {
            return Err(bad("mesh triangle index out of range"));
        }
        let flags = parry3d_f64::shape::TriMeshFlags::ORIENTED
            | parry3d_f64::shape::TriMeshFlags::MERGE_DUPLICATE_VERTICES;
        let mesh = TriMesh::with_flags(vertices.iter().map(pv).collect(), triangles.to_vec(), flags)
            .map_err(|e| bad(format!("mesh: {e:?}")))?;
        Ok(Self::from_kind(Kind::Mesh(Arc::new(mesh))))
    }

    /// The radius of a sphere (centred on the shape's origin), `None` for every other shape.
    #[must_use]
    pub fn sphere_radius(&self) -> Option<Real> {
        match self.kind {
            Kind::Sphere { radius } => Some(radius),
            _ => None,
        }
    }

    /// The principal curvatures and directions (local frame) of the surface at the local point
    /// `p` with outward normal `n`, and whether they vary smoothly there: a sphere's, a solid of
    /// revolution's lateral surface (`1 / (rho w)` about the axis and `-rho'' / w^3` along the
    /// meridian, `w = sqrt(1 + rho'^2)`) and its flat end caps. `None` where the surface has no
    /// curvature to give: a cap's rim, a function profile, hulls and meshes.
    pub(crate) fn principal_curvatures(
        &self,
        p: &Point3,
        n: &Vector3,
    ) -> Option<([Real; 2], [Vector3; 2], bool)> {
        let any_tangents = |n: &Vector3| {
            let (t1, t2) = crate::friction::tangent_basis(&UnitVector3::new_normalize(*n));
            [t1.into_inner(), t2.into_inner()]
        };
        match &self.kind {
            Kind::Sphere { radius } => Some(([1.0 / radius; 2], any_tangents(n), true)),
            Kind::Revolution {
                profile, half_length, ..
            } => {
                let (s, h) = (p.y, *half_length);
                let radial = Vector3::new(p.x, 0.0, p.z);
                let rho_l = radial.norm();
                let tol = 1e-9 * (h + rho_l).max(Real::MIN_POSITIVE);
                if n.y.abs() >= 1.0 - 1e-9 && (s.abs() - h).abs() <= tol {
                    let (rho_end, _) = profile.eval(s.signum() * h);
                    // A flat cap, away from its rim.
                    return (rho_l < rho_end - tol).then(|| ([0.0; 2], any_tangents(n), true));
                }
                if s.abs() > h - tol || rho_l <= tol {
                    return None;
                }
                let e = radial / rho_l;
                let (rho, d1) = profile.eval(s);
                let (d2, knot) = profile.second(s)?;
                let w = (1.0 + d1 * d1).sqrt();
                let expected = (e - Vector3::y() * d1) / w;
                if (expected - n).norm() > 1e-6 || (rho - rho_l).abs() > 1e-6 * (rho + h) {
                    return None;
                }
                let meridian = (e * d1 + Vector3::y()) / w;
                let parallel = Vector3::y().cross(&e);
                Some(([-d2 / (w * w * w), 1.0 / (rho * w)], [meridian, parallel], !knot))
            }
            _ => None,
        }
    }

    /// The distinct planes (outward unit normal, offset `n . x`, local frame) of a hull's faces
    /// or a mesh's triangles that pass within `eps` of the local surface point `p`: one on a
    /// face, two on an edge, three or more at a vertex. `None` for the analytic shapes.
    pub(crate) fn planes_through(&self, p: &Point3, eps: Real) -> Option<Vec<(Vector3, Real)>> {
        let mut out: Vec<(Vector3, Real)> = Vec::new();
        let mut add = |n: Vector3, off: Real| {
            if !out.iter().any(|(m, _)| (m - n).norm() <= 1e-9) {
                out.push((n, off));
            }
        };
        match &self.kind {
            Kind::Convex(c, _) => {
                let (pts, adj) = (c.points(), c.vertices_adj_to_face());
                for f in c.faces() {
                    let n = Vector3::new(f.normal.x, f.normal.y, f.normal.z);
                    let v0 = from_pv(*pts.get(*adj.get(f.first_vertex_or_edge as usize)? as usize)?);
                    let off = n.dot(&v0.coords);
                    if (n.dot(&p.coords) - off).abs() <= eps {
                        add(n, off);
                    }
                }
            }
            Kind::Mesh(m) => {
                let c = pv(p);
                let aabb =
                    parry3d_f64::bounding_volume::Aabb::new(c - PVec::splat(eps), c + PVec::splat(eps));
                for t in m.bvh().intersect_aabb(&aabb) {
                    let tri = m.triangle(t);
                    if tri.distance_to_local_point(c, true) <= eps {
                        if let Some(n) = tri.normal() {
                            let n = Vector3::new(n.x, n.y, n.z);
                            add(n, n.dot(&from_pv(tri.a).coords));
                        }
                    }
                }
            }
            _ => return None,
        }
        Some(out)
    }

    /// True for shapes with an analytic path (sphere, solids of revolution).
    #[must_use]
    pub fn is_analytic(&self) -> bool {
        matches!(self.kind, Kind::Sphere { .. } | Kind::Revolution { .. })
    }

    fn from_kind(kind: Kind) -> Self {
        let bounding = match &kind {
            Kind::Sphere { radius } => *radius,
            Kind::Revolution {
                half_length, table, ..
            } => {
                let rmax = table.iter().copied().fold(0.0, Real::max);
                (rmax * rmax + half_length * half_length).sqrt()
            }
            Kind::Convex(c, _) => c.points().iter().map(|p| p.length()).fold(0.0, Real::max),
            Kind::Mesh(m) => m.vertices().iter().map(|p| p.length()).fold(0.0, Real::max),
        };
        Self {
            kind,
            bounding,
            collider: Arc::default(),
        }
    }

    /// The parry collider (solids of revolution tessellated, see [`REVOLUTION_AROUND`]).
    pub(crate) fn collider(&self) -> &Collider {
        self.collider.get_or_init(|| match &self.kind {
            Kind::Sphere { radius } => Collider::Ball(parry3d_f64::shape::Ball::new(*radius)),
            Kind::Convex(c, _) => Collider::Convex(c.clone()),
            Kind::Mesh(m) => mesh_collider(m.clone()),
            Kind::Revolution {
                profile, half_length, ..
            } => mesh_collider(Arc::new(tessellate(profile, *half_length))),
        })
    }

    /// A bounding radius about the local origin (for scale-aware tolerances; for solids of
    /// revolution from the profile sampled at 65 points).
    #[must_use]
    pub fn bounding_radius(&self) -> Real {
        self.bounding
    }

    /// The largest `v . x` over the solid (its support function) and a point attaining it,
    /// `v` in the local frame.
    #[must_use]
    pub(crate) fn support(&self, v: &Vector3) -> (Real, Point3) {
        let best_of = |pts: &mut dyn Iterator<Item = Point3>| {
            pts.map(|p| (v.dot(&p.coords), p))
                .fold((Real::NEG_INFINITY, Point3::origin()), |b, x| {
                    if x.0 > b.0 {
                        x
                    } else {
                        b
                    }
                })
        };
        match &self.kind {
            Kind::Sphere { radius } => {
                let p = Point3::from(v.normalize() * *radius);
                (radius * v.norm(), p)
            }
            Kind::Revolution {
                profile,
                half_length,
                table,
                ..
            } => {
                let perp = Vector3::new(v.x, 0.0, v.z);
                let e = perp.try_normalize(1e-300).unwrap_or_else(Vector3::x);
                let at = |s: Real| Point3::from(Vector3::y() * s + e * profile.eval(s).0);
                let f = |s: Real| v.dot(&at(s).coords);
                let (lo, hi) = (-half_length, *half_length);
                let n = table.len() - 1;
                let step = (hi - lo) / n as Real;
                let pn = perp.norm();
                let k0 = (0..=n)
                    .map(|k| (k, (lo + step * k as Real) * v.y + table[k] * pn))
                    .fold((0, Real::NEG_INFINITY), |b, x| if x.1 > b.1 { x } else { b })
                    .0;
                let s0 = lo + step * k0 as Real;
                let s = golden_max(&f, (s0 - step).max(lo), (s0 + step).min(hi));
                let s = if f(s) > f(s0) { s } else { s0 };
                (f(s), at(s))
            }
            Kind::Convex(c, _) => best_of(&mut c.points().iter().map(|p| from_pv(*p))),
            Kind::Mesh(m) => best_of(&mut m.vertices().iter().map(|p| from_pv(*p))),
        }
    }

    /// Distance from the segment `[a, b]` (local frame) to a mesh or polyhedron, through parry
    /// (`0` when they intersect); `None` for the analytic shapes.
    pub(crate) fn segment_distance(&self, a: &Point3, b: &Point3) -> Option<Real> {
        let seg = parry3d_f64::shape::Segment::new(pv(a), pv(b));
        let id = parry3d_f64::math::Pose::IDENTITY;
        let d = match &self.kind {
            Kind::Convex(c, _) => parry3d_f64::query::distance(&id, &seg, &id, c.as_ref()),
            Kind::Mesh(m) => parry3d_f64::query::distance(&id, &seg, &id, m.as_ref()),
            Kind::Sphere { .. } | Kind::Revolution { .. } => return None,
        };
        d.ok().map(|d| d.distance)
    }

    /// For a convex polyhedron, the point of the segment `[a, b]` (local frame) nearest to it,
    /// as the segment parameter `t` (the distance along a segment to a convex set has one
    /// minimum); `None` for the other shapes, or when they intersect.
    pub(crate) fn convex_segment_foot(&self, a: &Point3, b: &Point3) -> Option<Real> {
        let Kind::Convex(c, _) = &self.kind else {
            return None;
        };
        let seg = parry3d_f64::shape::Segment::new(pv(a), pv(b));
        let id = parry3d_f64::math::Pose::IDENTITY;
        match parry3d_f64::query::closest_points(&id, &seg, &id, c.as_ref(), Real::MAX) {
            Ok(parry3d_f64::query::ClosestPoints::WithinMargin(p, _)) => {
                let ab = b - a;
                let l2 = ab.norm_squared();
                (l2 > 0.0).then(|| ((from_pv(p) - a).dot(&ab) / l2).clamp(0.0, 1.0))
            }
            _ => None,
        }
    }

    /// The nearest surface point to `q` (local frame).
    pub(crate) fn nearest(&self, q: &Point3) -> Nearest {
        match &self.kind {
            Kind::Sphere { radius } => {
                let d = q.coords.norm();
                let n = if d > 0.0 {
                    UnitVector3::new_unchecked(q.coords / d)
                } else {
                    Vector3::y_axis()
                };
                Nearest {
                    point: Point3::from(n.into_inner() * *radius),
                    normal: n,
                    distance: d - radius,
                }
            }
            Kind::Revolution {
                profile,
                half_length,
                table,
                ..
            } => nearest_revolution(profile, *half_length, table, q),
            Kind::Convex(c, _) => nearest_parry(c.as_ref(), q),
            Kind::Mesh(m) => nearest_parry(m.as_ref(), q),
        }
    }
}

/// A mesh collider with its convex hull.
fn mesh_collider(m: Arc<TriMesh>) -> Collider {
    let hull = ConvexPolyhedron::from_convex_hull(m.vertices());
    Collider::Mesh(m, hull)
}

/// A closed triangle mesh of a solid of revolution about `y` (flat end caps).
fn tessellate(profile: &Profile, h: Real) -> TriMesh {
    let (na, nl) = (REVOLUTION_AROUND, REVOLUTION_ALONG);
    let mut v = Vec::with_capacity(na * (nl + 1) + 2);
    for i in 0..=nl {
        let s = -h + 2.0 * h * i as Real / nl as Real;
        let r = profile.eval(s).0.max(0.0);
        for j in 0..na {
            let t = std::f64::consts::TAU * j as Real / na as Real;
            v.push(PVec::new(r * t.cos(), s, r * t.sin()));
        }
    }
    let (bottom, top) = (v.len() as u32, v.len() as u32 + 1);
    v.push(PVec::new(0.0, -h, 0.0));
    v.push(PVec::new(0.0, h, 0.0));
    let at = |i: usize, j: usize| (i * na + j % na) as u32;
    let mut t = Vec::with_capacity(2 * na * (nl + 1));
    for i in 0..nl {
        for j in 0..na {
            t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    for j in 0..na {
        t.push([bottom, at(0, j), at(0, j + 1)]);
        t.push([top, at(nl, j + 1), at(nl, j)]);
    }
    TriMesh::new(v, t).expect("a tessellated profile is a valid mesh")
}

fn nearest_parry(shape: &dyn PointQuery, q: &Point3) -> Nearest {
    let proj = shape.project_local_point(pv(q), false);
    let point = from_pv(proj.point);
    let d = (q - point).norm();
    let sign = if proj.is_inside { -1.0 } else { 1.0 };
    let normal = UnitVector3::try_new((q - point) * sign, 1e-300).unwrap_or(Vector3::y_axis());
    Nearest {
        point,
        normal,
        distance: sign * d,
    }
}

/// Meridian-plane nearest point of a solid of revolution (axis local y, flat end caps).
fn nearest_revolution(profile: &Profile, h: Real, table: &[Real], q: &Point3) -> Nearest {
    let (s0, radial) = (q.y, Vector3::new(q.x, 0.0, q.z));
    let dist_r = radial.norm();
    let e_r = if dist_r > 0.0 {
        radial / dist_r
    } else {
        Vector3::x()
    };
    let to3 = |rr: Real, s: Real| Point3::from(e_r * rr + Vector3::y() * s);
    let g = |s: Real| {
        let r = profile.eval(s).0;
        -((dist_r - r).powi(2) + (s - s0).powi(2))
    };
    // Lateral curve: the sampled table first (no profile calls), then every sampled local
    // minimum of the distance refined.
    let n = table.len() - 1;
    let s_at = |k: usize| -h + 2.0 * h * k as Real / n as Real;
    let g_at = |k: usize| -((dist_r - table[k]).powi(2) + (s_at(k) - s0).powi(2));
    let mut best: Option<(Real, Point3, UnitVector3)> = None;
    let mut consider = |d2: Real, p: Point3, n: UnitVector3| {
        if best.is_none_or(|b| d2 < b.0) {
            best = Some((d2, p, n));
        }
    };
    for k in 0..=n {
        let gk = g_at(k);
        let left = if k > 0 { g_at(k - 1) } else { Real::NEG_INFINITY };
        let right = if k < n { g_at(k + 1) } else { Real::NEG_INFINITY };
        if gk >= left && gk >= right {
            let (a, b) = (s_at(k.saturating_sub(1)), s_at((k + 1).min(n)));
            // Stationary distance: (rho - D) rho' + (s - s0) = 0, from - to + at a minimum.
            // A root solve on it is exact to rounding (golden section on the distance itself
            // only reaches the square root of the machine precision); at an end of the axial
            // range the minimum may sit on the boundary, where golden section is used.
            let dg = |s: Real| {
                let (r, dr) = profile.eval(s);
                (r - dist_r) * dr + (s - s0)
            };
            let (da, db) = (dg(a), dg(b));
            let mut at = |s: Real| {
                let (r, dr) = profile.eval(s);
                let nrm = UnitVector3::new_normalize(e_r - Vector3::y() * dr);
                consider(-g(s), to3(r, s), nrm);
            };
            if da <= 0.0 && db >= 0.0 {
                let root = illinois(&dg, a, b, da, db, 0.0).root();
                at(root);
                // The root is a stationary point of the distance; at an end of the bracket it
                // may be a maximum (a valley's floor between two bulges) with the minimum
                // inside: golden section on the distance finds that one.
                if root == a || root == b {
                    at(golden_max(&g, a, b));
                }
            } else {
                at(golden_max(&g, a, b));
            }
        }
    }
    // End caps: the disks at s = +-h.
    for sign in [-1.0, 1.0] {
        let s = sign * h;
        let r_cap = profile.eval(s).0;
        let rr = dist_r.clamp(0.0, r_cap);
        let d2 = (dist_r - rr).powi(2) + (s0 - s).powi(2);
        let n = if dist_r <= r_cap {
            UnitVector3::new_unchecked(Vector3::y() * sign)
        } else {
            UnitVector3::try_new(q - to3(rr, s), 1e-300)
                .unwrap_or(UnitVector3::new_unchecked(Vector3::y() * sign))
        };
        consider(d2, to3(rr, s), n);
    }
    let (d2, point, normal) = best.expect("the caps are always candidates");
    let inside = s0.abs() <= h && dist_r <= profile.eval(s0).0;
    Nearest {
        point,
        normal,
        distance: if inside { -d2.sqrt() } else { d2.sqrt() },
    }
}

#[cfg(test)]
impl Shape {
    /// Tests: a solid of revolution's profile, half-length, radius table and slabs (none for a
    /// function profile); panics for any other shape.
    pub(crate) fn revolution_parts(
        &self,
    ) -> (
        &Profile,
        Real,
        &[Real],
        Option<&crate::geometry::shapes::slabs::Slabs>,
    ) {
        let Kind::Revolution {
            profile,
            half_length,
            table,
            slabs,
        } = &self.kind
        else {
            panic!("a solid of revolution")
        };
        (profile, *half_length, table, slabs.as_deref())
    }

    /// Tests: a solid of revolution of half-length `h` whose profile is `base` plus raised
    /// cosine `bumps` (`(centre, half-width, height)`), sampled every `step`.
    pub(crate) fn bumpy(
        h: Real,
        base: impl Fn(Real) -> Real,
        bumps: &[(Real, Real, Real)],
        step: Real,
    ) -> Self {
        let n = (2.0 * h / step).round() as usize;
        let s: Vec<Real> = (0..=n).map(|i| -h + 2.0 * h * i as Real / n as Real).collect();
        let bump = |x: Real| -> Real {
            bumps
                .iter()
                .map(|&(at, half, height)| {
                    let u = (x - at) / half;
                    if u.abs() < 1.0 {
                        0.5 * height * (1.0 + (std::f64::consts::PI * u).cos())
                    } else {
                        0.0
                    }
                })
                .sum()
        };
        let rho = s.iter().map(|&x| base(x) + bump(x)).collect();
        Shape::revolution(Profile::from_samples(s, rho).unwrap(), h).unwrap()
    }
}
