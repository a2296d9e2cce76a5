//! Solid links on solids of revolution touch the true surface, not its tessellation: a box-link
//! and a ball-link paper hand closed on the concave tsuzumi, each contact and each closing angle
//! checked against a reference written here from the tsuzumi's closed form (its own nearest
//! point on the profile `rho = r + k s^2`, the box's faces, edges and vertices searched by their
//! first-order conditions), independent of the crate's descent.

use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object};
use forceflow::kinematics::{Finger, Hand, LinkPart, LinkShape, LinkSolid, Primitive};
use forceflow::math::{Isometry3, Point3, Real, Vector3};
use forceflow::paper;

/// The tsuzumi of middle radius `r` (end radius `paper::R`, half length
/// `paper::TSUZUMI_HALF_LENGTH`, axis local `y`): signed distance, nearest point and outward
/// normal of a point in its frame.
struct Tsuzumi {
    r: Real,
    k: Real,
    h: Real,
}

impl Tsuzumi {
    fn new(r: Real) -> Self {
        let h = paper::TSUZUMI_HALF_LENGTH;
        Self {
            r,
            k: (paper::R - r) / (h * h),
            h,
        }
    }

    fn rho(&self, s: Real) -> Real {
        self.r + self.k * s * s
    }

    /// `(signed distance, nearest point)`.
    fn nearest(&self, q: &Point3) -> (Real, Point3) {
        let (sd, p, _) = self.nearest_with_normal(q);
        (sd, p)
    }

    /// `(signed distance, nearest point, outward normal there)`: the normal from the profile's
    /// slope on the side, the cap's axis on a cap (well defined however small the distance).
    fn nearest_with_normal(&self, q: &Point3) -> (Real, Point3, Vector3) {
        let d = (q.x * q.x + q.z * q.z).sqrt();
        let e = if d > 0.0 {
            Vector3::new(q.x / d, 0.0, q.z / d)
        } else {
            Vector3::x()
        };
        let at = |rr: Real, s: Real| Point3::from(e * rr + Vector3::y() * s);
        let mut best = (Real::INFINITY, Point3::origin(), Vector3::zeros());
        // The lateral meridian: local minima of the squared distance from a dense scan,
        // refined by bisection on its derivative.
        let dd = |s: Real| -(d - self.rho(s)) * 2.0 * self.k * s + (s - q.y);
        for s in rising_roots(&dd, -self.h, self.h, 600) {
            let dist = ((d - self.rho(s)).powi(2) + (s - q.y).powi(2)).sqrt();
            if dist < best.0 {
                let normal = (e - Vector3::y() * 2.0 * self.k * s).normalize();
                best = (dist, at(self.rho(s), s), normal);
            }
        }
        for s in [-self.h, self.h] {
            let rr = d.min(paper::R);
            let dist = ((d - rr).powi(2) + (q.y - s).powi(2)).sqrt();
            if dist < best.0 {
                let normal = if d <= paper::R {
                    Vector3::y() * s.signum()
                } else {
                    (q - at(rr, s)).normalize()
                };
                best = (dist, at(rr, s), normal);
            }
        }
        let inside = q.y.abs() <= self.h && d <= self.rho(q.y);
        (if inside { -best.0 } else { best.0 }, best.1, best.2)
    }

    /// The gradient of the signed distance (the outward normal at the nearest point).
    fn gradient(&self, q: &Point3) -> Vector3 {
        self.nearest_with_normal(q).2
    }
}

/// The paper hand with each link a solid of one part, placed along its segment: `make(length)`
/// gives the part in a frame whose `z` runs along the link, centred on it.
fn paper_hand_of(make: &dyn Fn(Real) -> Primitive) -> Hand {
    let h = paper::hand();
    let fingers = h
        .fingers()
        .iter()
        .map(|f| {
            let shapes = (0..f.links())
                .map(|k| {
                    let a = f.joints()[k].origin();
                    let b = f.joints().get(k + 1).map_or(f.tip(), |j| j.origin());
                    // z along the link, x along the joint axis (the box's faces square to the
                    // finger's plane).
                    let z = (b - a).normalize();
                    let x = f.joints()[k].axis().into_inner();
                    let y = z.cross(&x);
                    let rot = nalgebra::UnitQuaternion::from_rotation_matrix(
                        &nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]),
                    );
                    LinkShape::Solid(
                        LinkSolid::try_new(vec![LinkPart {
                            pose: Isometry3::from_parts(nalgebra::center(&a, &b).coords.into(), rot),
                            primitive: make((b - a).norm()),
                        }])
                        .unwrap(),
                    )
                })
                .collect();
            Finger::with_shapes(f.joints().to_vec(), f.tip(), shapes, f.limits().to_vec()).unwrap()
        })
        .collect();
    Hand::try_new(fingers, h.palm_point(), h.palm_normal().into_inner()).unwrap()
}

/// Reference touching points of a box (half extents `e`, pose `box_pose` in the object frame)
/// on the tsuzumi: every stationary point of the signed distance on its faces (2-D Newton on
/// the tangential gradient from a grid's local minima), edges (bisection on the derivative
/// along them) and vertices, with its signed distance.
fn box_reference(t: &Tsuzumi, box_pose: &Isometry3, e: Vector3) -> Vec<(Real, Point3)> {
    let mut out = Vec::new();
    let corner = |sx: Real, sy: Real, sz: Real| box_pose * Point3::new(sx * e.x, sy * e.y, sz * e.z);
    for i in 0..8 {
        let v = corner(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        );
        out.push((t.nearest(&v).0, v));
    }
    // Edges: along each axis, at the four combinations of the other two.
    for axis in 0..3 {
        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
        for (su, sw) in [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)] {
            let point = |s: Real| {
                let mut l = Vector3::zeros();
                l[axis] = s * e[axis];
                l[u] = su * e[u];
                l[w] = sw * e[w];
                box_pose * Point3::from(l)
            };
            let dir = box_pose.rotation * Vector3::ith(axis, 1.0);
            out.extend(curve_minima(t, &point, &|_| dir));
        }
    }
    // Faces: normal along each axis, both sides.
    for axis in 0..3 {
        let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [-1.0, 1.0] {
            let point = |a: Real, b: Real| {
                let mut l = Vector3::zeros();
                l[axis] = side * e[axis];
                l[u] = a * e[u];
                l[w] = b * e[w];
                box_pose * Point3::from(l)
            };
            let (du, dw) = (
                box_pose.rotation * Vector3::ith(u, e[u]),
                box_pose.rotation * Vector3::ith(w, e[w]),
            );
            let grid = 40;
            let c = |i: usize| -1.0 + 2.0 * i as Real / grid as Real;
            let f = |a: Real, b: Real| t.nearest(&point(a, b)).0;
            for i in 1..grid {
                for j in 1..grid {
                    let v = f(c(i), c(j));
                    let local_min = [(0i32, 1i32), (0, -1), (1, 0), (-1, 0)]
                        .iter()
                        .all(|&(di, dj)| v <= f(c((i as i32 + di) as usize), c((j as i32 + dj) as usize)));
                    if !local_min {
                        continue;
                    }
                    // Newton on (g . du, g . dw) = 0 with a finite-difference Jacobian.
                    let (mut a, mut b) = (c(i), c(j));
                    let r = |a: Real, b: Real| {
                        let g = t.gradient(&point(a, b));
                        nalgebra::Vector2::new(g.dot(&du), g.dot(&dw))
                    };
                    let mut ok = false;
                    for _ in 0..50 {
                        let r0 = r(a, b);
                        if r0.norm() < 1e-15 {
                            ok = true;
                            break;
                        }
                        let eps = 1e-7;
                        let ja = (r(a + eps, b) - r(a - eps, b)) / (2.0 * eps);
                        let jb = (r(a, b + eps) - r(a, b - eps)) / (2.0 * eps);
                        let jac = nalgebra::Matrix2::from_columns(&[ja, jb]);
                        let Some(step) = jac.lu().solve(&-r0) else { break };
                        a += step.x;
                        b += step.y;
                        if a.abs() > 1.0 || b.abs() > 1.0 {
                            break;
                        }
                        if step.norm() < 1e-15 {
                            ok = true;
                            break;
                        }
                    }
                    if ok && a.abs() <= 1.0 && b.abs() <= 1.0 {
                        let p = point(a, b);
                        out.push((t.nearest(&p).0, p));
                    }
                }
            }
        }
    }
    out
}

#[test]
fn box_links_touch_the_true_tsuzumi() {
    let hand = paper_hand_of(&|len| Primitive::Cuboid {
        half_extents: Vector3::new(0.025, 0.025, 0.5 * len),
    });
    let mut checked = 0;
    for (r, p_g) in [
        (0.1, Point3::new(0.02, 0.04, -0.22)),
        (0.3, Point3::new(0.0, 0.0, -0.34)),
        (0.1, Point3::new(0.0, 0.0, -0.25)),
    ] {
        let obj = paper::tsuzumi(r, p_g).unwrap();
        let t = Tsuzumi::new(r);
        let Envelopment::Posture(post) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
            panic!("inside U_G")
        };
        for (i, f) in hand.fingers().iter().enumerate() {
            for k in 0..f.links() {
                let LinkShape::Solid(s) = f.link_shape(k) else {
                    unreachable!()
                };
                let part = &s.parts()[0];
                let Primitive::Cuboid { half_extents } = part.primitive else {
                    unreachable!()
                };
                let motion = f.link_motion(&post.angles[i], k, post.angles[i][k]);
                let local = obj.pose().inverse() * motion * part.pose;
                let refs = box_reference(&t, &local, half_extents);
                let gap = refs.iter().map(|r| r.0).fold(Real::INFINITY, Real::min);
                let contacts: Vec<_> = post.contacts[i].iter().filter(|c| c.link == k).collect();
                // No link inside the true surface; a link with a contact touches it (the
                // closing angle is the true surface's).
                assert!(gap > -1e-9, "finger {i} link {k}: gap {gap}");
                if contacts.is_empty() {
                    continue;
                }
                assert!(gap < 1e-9, "finger {i} link {k}: gap {gap}");
                for c in contacts {
                    // Each contact is a reference touching point's nearest surface point.
                    let q = obj.pose().inverse() * c.point;
                    let d = refs
                        .iter()
                        .filter(|r| r.0 < 1e-9)
                        .map(|r| (t.nearest(&r.1).1 - q).norm())
                        .fold(Real::INFINITY, Real::min);
                    assert!(
                        d < 1e-9,
                        "finger {i} link {k}: contact {} is {d} m from the reference",
                        c.point
                    );
                    // On the true surface, its normal the surface's.
                    let (sd, p) = t.nearest(&q);
                    assert!(sd.abs() < 1e-12 && (p - q).norm() < 1e-12);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 6, "{checked} contacts checked");
}

#[test]
fn ball_links_touch_the_true_tsuzumi() {
    // Balls at each link's middle: the closed form is the ball centre's own distance to the
    // surface, less the radius.
    let radius = 0.06;
    let hand = paper_hand_of(&|_| Primitive::Ball { radius });
    let t = Tsuzumi::new(0.1);
    let opts = EnvelopOptions {
        palm_contact: false,
        tip_contacts: true,
    };
    let mut checked = 0;
    for z in [-0.2, -0.25, -0.3, -0.35, -0.4] {
        let obj: Object = paper::tsuzumi(0.1, Point3::new(0.0, 0.02, z)).unwrap();
        let Envelopment::Posture(post) = envelop(&hand, &obj, &opts) else {
            continue;
        };
        for (i, f) in hand.fingers().iter().enumerate() {
            for c in &post.contacts[i] {
                let LinkShape::Solid(s) = f.link_shape(c.link) else {
                    unreachable!()
                };
                let motion = f.link_motion(&post.angles[i], c.link, post.angles[i][c.link]);
                let centre = obj.pose().inverse() * (motion * s.parts()[0].pose * Point3::origin());
                let (sd, p) = t.nearest(&centre);
                assert!((sd - radius).abs() < 1e-9, "gap {}", sd - radius);
                let q = obj.pose().inverse() * c.point;
                assert!((p - q).norm() < 1e-9, "{p} vs {q}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 4, "{checked}");
}

#[test]
fn contacts_that_several_parts_make_at_one_point_are_one_contact() {
    // Each link a capsule part, once and then twice over (two collisions at the same place, as
    // a file with a duplicated or overlapping collision has): the same contacts, once each.
    let capsule = |len: Real| Primitive::Capsule {
        radius: paper::LINK_RADIUS,
        half_length: 0.5 * len,
    };
    let once = paper_hand_of(&capsule);
    let twice = {
        let fingers = once
            .fingers()
            .iter()
            .map(|f| {
                let shapes = (0..f.links())
                    .map(|k| match f.link_shape(k) {
                        LinkShape::Solid(s) => {
                            LinkShape::Solid(LinkSolid::try_new([s.parts(), s.parts()].concat()).unwrap())
                        }
                        other => other.clone(),
                    })
                    .collect();
                Finger::with_shapes(f.joints().to_vec(), f.tip(), shapes, f.limits().to_vec()).unwrap()
            })
            .collect();
        Hand::try_new(fingers, once.palm_point(), once.palm_normal().into_inner()).unwrap()
    };
    let mut compared = 0;
    for obj in [
        paper::tsuzumi(0.1, Point3::new(0.02, 0.04, -0.22)).unwrap(),
        paper::sphere(Point3::new(0.0, 0.0, -0.26)),
    ] {
        let (Envelopment::Posture(a), Envelopment::Posture(b)) = (
            envelop(&once, &obj, &EnvelopOptions::default()),
            envelop(&twice, &obj, &EnvelopOptions::default()),
        ) else {
            panic!("inside U_G")
        };
        for (fa, fb) in a.contacts.iter().zip(&b.contacts) {
            assert_eq!(fa.len(), fb.len());
            for (ca, cb) in fa.iter().zip(fb) {
                assert!((ca.point - cb.point).norm() < 1e-12);
                compared += 1;
            }
        }
    }
    assert!(compared >= 6, "{compared}");
}

/// A box of half extents `e` as a closed triangle mesh, each face an `n x n` grid (f64
/// vertices, outward-oriented).
fn box_mesh(e: Vector3, n: usize) -> Primitive {
    let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
    for axis in 0..3 {
        for side in [-1.0, 1.0] {
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            let base = vertices.len() as u32;
            for a in 0..=n {
                for b in 0..=n {
                    let mut p = Vector3::zeros();
                    p[axis] = side * e[axis];
                    p[u] = (2.0 * a as Real / n as Real - 1.0) * e[u];
                    p[w] = (2.0 * b as Real / n as Real - 1.0) * e[w];
                    vertices.push(Point3::from(p));
                }
            }
            let at = |a: usize, b: usize| base + (a * (n + 1) + b) as u32;
            for a in 0..n {
                for b in 0..n {
                    let (p, q, r, s) = (at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1));
                    if side > 0.0 {
                        triangles.extend([[p, q, r], [p, r, s]]);
                    } else {
                        triangles.extend([[p, r, q], [p, s, r]]);
                    }
                }
            }
        }
    }
    Primitive::TriMesh { vertices, triangles }
}

#[test]
fn mesh_links_touch_the_true_tsuzumi_where_their_boxes_do() {
    // The box links of `box_links_touch_the_true_tsuzumi` (checked against the reference
    // there) as triangle meshes of the same boxes: the same closing angles and contacts.
    let half = |len: Real| Vector3::new(0.025, 0.025, 0.5 * len);
    let boxes = paper_hand_of(&|len| Primitive::Cuboid {
        half_extents: half(len),
    });
    let meshes = paper_hand_of(&|len| box_mesh(half(len), 4));
    let mut compared = 0;
    for (r, p_g) in [
        (0.1, Point3::new(0.02, 0.04, -0.22)),
        (0.3, Point3::new(0.0, 0.0, -0.34)),
    ] {
        let obj = paper::tsuzumi(r, p_g).unwrap();
        let (Envelopment::Posture(a), Envelopment::Posture(b)) = (
            envelop(&boxes, &obj, &EnvelopOptions::default()),
            envelop(&meshes, &obj, &EnvelopOptions::default()),
        ) else {
            panic!("inside U_G")
        };
        for (qa, qb) in a.angles.iter().flatten().zip(b.angles.iter().flatten()) {
            assert!((qa - qb).abs() < 1e-9, "{qa} vs {qb}");
        }
        for (fa, fb) in a.contacts.iter().zip(&b.contacts) {
            assert_eq!(fa.len(), fb.len());
            for (ca, cb) in fa.iter().zip(fb) {
                assert!(
                    (ca.point - cb.point).norm() < 1e-9,
                    "{} vs {}",
                    ca.point,
                    cb.point
                );
                compared += 1;
            }
        }
    }
    assert!(compared >= 4, "{compared}");
}

/// The stationary points of the signed distance on a surface patch `p(a, b)` (`a` in
/// `[-1, 1]`; `b` in `[-1, 1]`, periodic when `wrap`): the grid's local minima, refined by
/// Newton on the gradient's components along the patch's tangents (finite differences of the
/// exact gradient), kept where Newton converges inside.
fn patch_minima(
    t: &Tsuzumi,
    p: &dyn Fn(Real, Real) -> Point3,
    tangent: &dyn Fn(Real, Real) -> (Vector3, Vector3),
    wrap: bool,
) -> Vec<(Real, Point3)> {
    let grid = 48;
    let c = |i: i64| -1.0 + 2.0 * i as Real / grid as Real;
    let f = |a: Real, b: Real| t.nearest(&p(a, b)).0;
    let r = |a: Real, b: Real| {
        let g = t.gradient(&p(a, b));
        let (ta, tb) = tangent(a, b);
        nalgebra::Vector2::new(g.dot(&ta), g.dot(&tb))
    };
    let mut out = Vec::new();
    let jmax = if wrap { grid } else { grid - 1 };
    for i in 1..grid {
        for j in (if wrap { 0 } else { 1 })..=jmax {
            let v = f(c(i), c(j));
            let minimum = [(0, 1), (0, -1), (1, 0), (-1, 0)]
                .iter()
                .all(|&(di, dj)| v <= f(c(i + di), c(j + dj)));
            if !minimum {
                continue;
            }
            let (mut a, mut b) = (c(i), c(j));
            let mut ok = false;
            for _ in 0..60 {
                let r0 = r(a, b);
                let eps = 1e-7;
                let ja = (r(a + eps, b) - r(a - eps, b)) / (2.0 * eps);
                let jb = (r(a, b + eps) - r(a, b - eps)) / (2.0 * eps);
                let Some(step) = nalgebra::Matrix2::from_columns(&[ja, jb]).lu().solve(&-r0) else {
                    break;
                };
                a += step.x;
                b += step.y;
                if a.abs() > 1.0 || (!wrap && b.abs() > 1.0) {
                    break;
                }
                if step.norm() < 1e-14 {
                    ok = true;
                    break;
                }
            }
            if ok {
                out.push((f(a, b), p(a, b)));
            }
        }
    }
    out
}

/// The stationary points of the signed distance on a closed curve `p(b)`, `b` in `[-1, 1]`:
/// bisection on its derivative along the curve.
fn curve_minima(
    t: &Tsuzumi,
    p: &dyn Fn(Real) -> Point3,
    tangent: &dyn Fn(Real) -> Vector3,
) -> Vec<(Real, Point3)> {
    let df = |b: Real| t.gradient(&p(b)).dot(&tangent(b));
    rising_roots(&df, -1.0, 1.0, 400)
        .into_iter()
        .map(|b| {
            let q = p(b);
            (t.nearest(&q).0, q)
        })
        .collect()
}

/// The points of `[lo, hi]` where `df` rises through zero (minima of the function it is the
/// derivative of): `n` intervals scanned for `df(a) <= 0 <= df(b)`, each bracket bisected to
/// rounding.
fn rising_roots(df: &dyn Fn(Real) -> Real, lo: Real, hi: Real, n: usize) -> Vec<Real> {
    let at = |i: usize| lo + (hi - lo) * i as Real / n as Real;
    let mut out = Vec::new();
    for i in 0..n {
        let (mut a, mut b) = (at(i), at(i + 1));
        if !(df(a) <= 0.0 && df(b) >= 0.0) {
            continue;
        }
        for _ in 0..200 {
            let m = 0.5 * (a + b);
            if m <= a || m >= b {
                break;
            }
            if df(m) <= 0.0 {
                a = m;
            } else {
                b = m;
            }
        }
        out.push(0.5 * (a + b));
    }
    out
}

#[test]
fn cylinder_links_touch_the_true_tsuzumi() {
    let rho = 0.025;
    let hand = paper_hand_of(&|len| Primitive::Cylinder {
        radius: rho,
        half_length: 0.5 * len,
    });
    let mut checked = 0;
    for (r, p_g) in [
        (0.1, Point3::new(0.02, 0.04, -0.22)),
        (0.3, Point3::new(0.0, 0.0, -0.34)),
    ] {
        let obj = paper::tsuzumi(r, p_g).unwrap();
        let t = Tsuzumi::new(r);
        let Envelopment::Posture(post) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
            panic!("inside U_G")
        };
        for (i, f) in hand.fingers().iter().enumerate() {
            for k in 0..f.links() {
                let contacts: Vec<_> = post.contacts[i].iter().filter(|c| c.link == k).collect();
                let LinkShape::Solid(s) = f.link_shape(k) else {
                    unreachable!()
                };
                let part = &s.parts()[0];
                let Primitive::Cylinder { half_length: h, .. } = part.primitive else {
                    unreachable!()
                };
                let motion = f.link_motion(&post.angles[i], k, post.angles[i][k]);
                let local = obj.pose().inverse() * motion * part.pose;
                let (c, ex, ey, ez) = (
                    local * Point3::origin(),
                    local.rotation * Vector3::x(),
                    local.rotation * Vector3::y(),
                    local.rotation * Vector3::z(),
                );
                let pi = std::f64::consts::PI;
                let ring = |b: Real| ex * (pi * b).cos() + ey * (pi * b).sin();
                let along = |b: Real| (ey * (pi * b).cos() - ex * (pi * b).sin()) * pi;
                let mut refs = patch_minima(
                    &t,
                    &|a, b| c + ez * (a * h) + ring(b) * rho,
                    &|_, b| (ez * h, along(b) * rho),
                    true,
                );
                for side in [-1.0, 1.0] {
                    let end = c + ez * (side * h);
                    refs.extend(curve_minima(&t, &|b| end + ring(b) * rho, &|b| along(b) * rho));
                    refs.extend(patch_minima(
                        &t,
                        &|a, b| end + ring(b) * (rho * 0.5 * (a + 1.0)),
                        &|a, b| (ring(b) * (0.5 * rho), along(b) * (rho * 0.5 * (a + 1.0))),
                        true,
                    ));
                }
                let gap = refs.iter().map(|r| r.0).fold(Real::INFINITY, Real::min);
                assert!(gap > -1e-9, "finger {i} link {k}: gap {gap}");
                if contacts.is_empty() {
                    continue;
                }
                assert!(gap < 1e-9, "finger {i} link {k}: gap {gap}");
                for ct in contacts {
                    let q = obj.pose().inverse() * ct.point;
                    let d = refs
                        .iter()
                        .filter(|r| r.0 < 1e-9)
                        .map(|r| (t.nearest(&r.1).1 - q).norm())
                        .fold(Real::INFINITY, Real::min);
                    assert!(
                        d < 1e-9,
                        "finger {i} link {k}: contact {} is {d} m from the reference",
                        ct.point
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 4, "{checked}");
}
