//! Contact geometry: closed forms, analytic surfaces, meshes, outside reasons, rigid motions.
mod common;
#[path = "../examples/common/mod.rs"]
mod tools;
use common::{grasp_state, uv_sphere};
use forceflow::geometry::*;
use forceflow::grasp::*;
use forceflow::kinematics::*;
use forceflow::math::*;
use forceflow::wrench::*;
use forceflow::{paper, Error};
use proptest::prelude::*;

const RC: f64 = paper::LINK_RADIUS;

fn posture(obj: &Object) -> Posture {
    match envelop(&paper::hand(), obj, &EnvelopOptions::default()) {
        Envelopment::Posture(p) => p,
        Envelopment::Outside(r) => panic!("outside: {r}"),
        Envelopment::Failed { place } => panic!("failed: {place}"),
    }
}

/// The sphere case by hand: in each finger's plane, both links are tangent to the circle of
/// radius sqrt((R + rc)^2 - h^2) about the sphere centre's projection.
fn sphere_closed_form(p_g: Point3) -> Vec<([f64; 2], [Point3; 2])> {
    paper::FINGERS
        .iter()
        .map(|(b, w)| {
            let (b, w) = (Point3::from(*b), Vector3::from(*w));
            let h = (p_g.y - b.y).abs();
            let rho = ((paper::R + RC).powi(2) - h * h).sqrt();
            let down = -Vector3::z();
            // Angle from "down" toward w of the centre seen from a joint, minus the tangent angle.
            let first_touch = |j: Point3| {
                let d = p_g - j;
                let (cx, cz) = (d.dot(&w), d.dot(&down));
                cx.atan2(cz) - (rho / (cx * cx + cz * cz).sqrt()).asin()
            };
            let dir = |th: f64| w * th.sin() + down * th.cos();
            let t1 = first_touch(b);
            let j2 = b + dir(t1) * paper::LINK1;
            let t12 = first_touch(j2);
            let contact = |j: Point3, th: f64| {
                let c = Point3::new(p_g.x, b.y, p_g.z);
                let foot = j + dir(th) * (dir(th).dot(&(c - j)));
                p_g + (foot - p_g).normalize() * paper::R
            };
            ([t1, t12 - t1], [contact(b, t1), contact(j2, t12)])
        })
        .collect()
}

#[test]
fn sphere_matches_the_closed_form() {
    for p in [
        [0.0, 0.0, -0.24],
        [0.04, 0.03, -0.3],
        [-0.05, -0.06, -0.22],
        [0.08, 0.0, -0.26],
    ] {
        let p_g = Point3::from(p);
        let post = posture(&paper::sphere(p_g));
        for (i, (angles, contacts)) in sphere_closed_form(p_g).iter().enumerate() {
            for k in 0..2 {
                assert!(
                    (post.angles[i][k] - angles[k]).abs() < 1e-9,
                    "{p:?} finger {i} joint {k}: {} vs {}",
                    post.angles[i][k],
                    angles[k]
                );
                let c = &post.contacts[i][k];
                assert_eq!(c.link, k);
                assert!((c.point - contacts[k]).norm() < 1e-9);
                // Inward normal: from the contact toward the centre.
                assert!((c.normal.into_inner() - (p_g - c.point).normalize()).norm() < 1e-9);
            }
        }
    }
}

#[test]
fn sphere_posture_touches_by_parry_distance() {
    use parry3d_f64::math::{Pose, Vector as V};
    use parry3d_f64::shape::{Ball, Capsule};
    let p_g = Point3::new(0.03, -0.02, -0.27);
    let hand = paper::hand();
    let post = posture(&paper::sphere(p_g));
    let ball = Ball::new(paper::R);
    let at = Pose::from_translation(V::new(p_g.x, p_g.y, p_g.z));
    for (f, q) in hand.fingers().iter().zip(&post.angles) {
        for k in 0..2 {
            let capsule_at = |q: &[f64]| {
                let s = f.pose(q).unwrap().links[k];
                Capsule::new(V::new(s.a.x, s.a.y, s.a.z), V::new(s.b.x, s.b.y, s.b.z), RC)
            };
            let d = |q: &[f64]| {
                parry3d_f64::query::distance(&Pose::IDENTITY, &capsule_at(q), &at, &ball)
                    .unwrap()
                    .distance
            };
            assert!(d(q) < 1e-9, "touching: {}", d(q));
            let mut open = q.clone();
            open[k] -= 1e-3;
            assert!(d(&open) > 1e-6, "slightly opened it must be apart");
        }
    }
}

#[test]
fn tsuzumi_contacts_lie_on_the_analytic_surface() {
    for (r, p) in [
        (0.1, [0.02, 0.05, -0.22]),
        (0.3, [0.0, -0.08, -0.34]),
        (0.2, [0.05, 0.1, -0.26]),
        (0.1, [0.0, -0.15, -0.22]),
    ] {
        let p_g = Point3::from(p);
        let obj = paper::tsuzumi(r, p_g).unwrap();
        let post = posture(&obj);
        let hand = paper::hand();
        let k = (paper::R - r) / (paper::TSUZUMI_HALF_LENGTH).powi(2);
        for (i, cs) in post.contacts.iter().enumerate() {
            for c in cs {
                let l = c.point - p_g; // nominal orientation: axis along y
                let (rad, s) = ((l.x * l.x + l.z * l.z).sqrt(), l.y);
                assert!((rad - (r + k * s * s)).abs() < 1e-9, "on the surface");
                let e_r = Vector3::new(l.x, 0.0, l.z) / rad;
                let outward = (e_r - Vector3::y() * (2.0 * k * s)).normalize();
                assert!(
                    (c.normal.into_inner() + outward).norm() < 1e-9,
                    "analytic inward normal"
                );
                // The link's core lies rc away along the outward normal.
                let seg = hand.fingers()[i].pose(&post.angles[i]).unwrap().links[c.link];
                let q = c.point + outward * RC;
                let t = (q - seg.a).dot(&(seg.b - seg.a)) / (seg.b - seg.a).norm_squared();
                assert!((0.0..=1.0).contains(&t));
                assert!(
                    (seg.a + (seg.b - seg.a) * t - q).norm() < 1e-7,
                    "core at rc along the normal"
                );
            }
        }
    }
}

#[test]
fn fine_mesh_reproduces_the_sphere() {
    let p_g = Point3::new(0.02, 0.01, -0.25);
    let exact = posture(&paper::sphere(p_g));
    let n = 96;
    // Facets lie inside the sphere by at most the chord sag; vertices are exact.
    let sag = paper::R * (1.0 - (std::f64::consts::PI / n as f64).cos());
    let mesh = Object::try_new(
        uv_sphere(paper::R, n),
        *paper::sphere(p_g).pose(),
        paper::weight(),
    )
    .unwrap();
    let approx = posture(&mesh);
    for i in 0..3 {
        for k in 0..2 {
            let d = (approx.angles[i][k] - exact.angles[i][k]).abs();
            // A sag of the surface moves the tangency by about sag / (distance to the joint).
            assert!(
                d < 4.0 * sag / 0.15,
                "finger {i} joint {k}: {d} rad for sag {sag}"
            );
            let c = (approx.contacts[i][k].point - exact.contacts[i][k].point).norm();
            assert!(c < 0.01, "contact moved {c}");
        }
    }
}

fn single_finger(lo: f64, hi: f64) -> Hand {
    let j1 = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    let j2 = Joint::try_new(Point3::new(0.0, 0.0, -0.4), Vector3::y()).unwrap();
    let f = Finger::try_new(vec![j1, j2], Point3::new(0.0, 0.0, -0.7), RC, vec![(lo, hi); 2]).unwrap();
    Hand::try_new(vec![f], Point3::new(0.0, 0.0, 0.1), -Vector3::z()).unwrap()
}

fn outside(hand: &Hand, obj: &Object) -> OutsideReason {
    match envelop(hand, obj, &EnvelopOptions::default()) {
        Envelopment::Outside(r) => r,
        Envelopment::Posture(p) => panic!("expected outside, got {:?}", p.angles),
        Envelopment::Failed { place } => panic!("failed: {place}"),
    }
}

#[test]
fn every_outside_reason_is_reached() {
    let hand = paper::hand();
    assert_eq!(
        outside(&hand, &paper::sphere(Point3::new(0.0, 0.0, -0.15))),
        OutsideReason::ReachesPalm
    );
    assert!(matches!(
        outside(&hand, &paper::sphere(Point3::new(0.0, 0.0, -1.5))),
        OutsideReason::CannotReach { .. }
    ));
    // Positive angles swing the link from -z toward -x (right-hand rule about +y).
    let sphere_at = |p: [f64; 3]| {
        Object::try_new(
            Shape::sphere(0.1).unwrap(),
            Isometry3::translation(p[0], p[1], p[2]),
            paper::weight(),
        )
        .unwrap()
    };
    // Touching needs about 24 degrees; the joint stops at 15.
    let r = outside(
        &single_finger(-0.5, 15f64.to_radians()),
        &sphere_at([-0.25, 0.0, -0.25]),
    );
    assert_eq!(r, OutsideReason::JointLimit { finger: 0, joint: 0 });
    // The open limit already overlaps the object.
    let r = outside(&single_finger(0.0, 3.0), &sphere_at([-0.05, 0.0, -0.25]));
    assert_eq!(r, OutsideReason::Penetrates { finger: 0, link: 0 });
    // Link 1 is tangent near its tip region but link 2 would touch beyond its end... a far object
    // behind link 1's reach: the tangent foot lies beyond link 1's length.
    let r = outside(&single_finger(-0.5, 3.0), &sphere_at([-0.2, 0.0, -0.6]));
    assert_eq!(r, OutsideReason::CannotReach { finger: 0, link: 0 });
}

#[test]
fn palm_contact_is_added_when_touching() {
    let p_g = Point3::new(0.0, 0.0, -paper::R);
    match envelop(
        &paper::hand(),
        &paper::sphere(p_g),
        &EnvelopOptions {
            palm_contact: true,
            ..Default::default()
        },
    ) {
        Envelopment::Posture(p) => {
            assert_eq!(p.palm.len(), 1);
            assert!((p.palm[0].point - Point3::origin()).norm() < 1e-12);
            assert!((p.palm[0].normal.into_inner() - (-Vector3::z())).norm() < 1e-12);
        }
        Envelopment::Outside(r) => panic!("{r}"),
        Envelopment::Failed { place } => panic!("{place}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn rigid_motion_moves_the_posture_with_it(ax in -1.0..1.0f64, ay in -1.0..1.0f64, az in -1.0..1.0f64,
                                               tx in -1.0..1.0f64, x in -0.06..0.06f64, y in -0.08..0.08f64, tsu in any::<bool>()) {
        let p_g = Point3::new(x, y, -0.25);
        let obj = if tsu { paper::tsuzumi(0.1, p_g).unwrap() } else { paper::sphere(p_g) };
        let iso = Isometry3::new(Vector3::new(tx, 0.3 * tx, -tx), Vector3::new(ax, ay, az) * 1.5);
        let moved = Object::try_new(obj.shape().clone(), iso * obj.pose(), obj.weight()).unwrap();
        let a = envelop(&paper::hand(), &obj, &EnvelopOptions::default());
        let b = envelop(&paper::hand().transformed(&iso), &moved, &EnvelopOptions::default());
        match (a, b) {
            (Envelopment::Posture(a), Envelopment::Posture(b)) => {
                for i in 0..3 {
                    for k in 0..2 {
                        prop_assert!((a.angles[i][k] - b.angles[i][k]).abs() < 1e-9);
                    }
                    for (ca, cb) in a.contacts[i].iter().zip(&b.contacts[i]) {
                        prop_assert!((iso * ca.point - cb.point).norm() < 1e-9);
                        prop_assert!((iso.rotation * ca.normal.into_inner() - cb.normal.into_inner()).norm() < 1e-9);
                    }
                }
            }
            (Envelopment::Outside(a), Envelopment::Outside(b)) => prop_assert_eq!(a, b),
            (a, b) => prop_assert!(false, "{a:?} vs {b:?}"),
        }
    }
}

#[test]
fn snapshot_of_a_posture_gives_the_same_phi() {
    let obj = paper::tsuzumi(0.1, Point3::new(0.03, 0.04, -0.22)).unwrap();
    let state = grasp_state(&posture(&obj), &paper::torques(), paper::friction(), &obj);
    let direct = Phi::new(&state).unwrap().extremes();
    let out = tools::posture(&[
        "--object".into(),
        "tsuzumi:0.1".into(),
        "--p-g=0.03,0.04,-0.22".into(),
    ]);
    assert_eq!(out.code, 0);
    let via = tools::phi_extremes(&out.stdout);
    let v: serde_json::Value = serde_json::from_str(&via.stdout).unwrap();
    let e = direct.extremes().unwrap();
    for k in 0..3 {
        assert!((v["force_min"][k].as_f64().unwrap() - e.min[k].finite().unwrap()).abs() < 1e-9);
        assert!((v["force_max"][k].as_f64().unwrap() - e.max[k].finite().unwrap()).abs() < 1e-9);
        assert!((v["moment_min"][k].as_f64().unwrap() - e.min[k + 3].finite().unwrap()).abs() < 1e-9);
    }
    let out = tools::posture(&["--object".into(), "sphere".into(), "--p-g=0,0,-0.1".into()]);
    assert_eq!(out.stdout.trim(), r#"{"outside":"reaches_palm"}"#);
    assert_eq!(
        tools::posture(&["--object".into(), "cube".into(), "--p-g=0,0,-0.3".into()]).code,
        2
    );
}

#[test]
fn straight_link_across_a_concave_waist_touches_twice() {
    // A link pivoting down onto a concave tsuzumi lying along x, its pivot on the line tangent
    // to both rims (z = -0.1 + rc): it reaches horizontal touching both rims at once.
    let j = Joint::try_new(Point3::new(-0.6, 0.0, -0.1 + RC), Vector3::y()).unwrap();
    let f = Finger::try_new(vec![j], Point3::new(-0.6, 0.0, 1.1 + RC), RC, vec![(0.0, 3.0)]).unwrap();
    let hand = Hand::try_new(vec![f], Point3::new(0.0, 0.0, 5.0), -Vector3::z()).unwrap();
    let pose = Isometry3::from_parts(
        Vector3::new(0.0, 0.0, -0.3).into(),
        Rotation3::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_2),
    );
    let obj = Object::try_new(Shape::tsuzumi(0.1, 0.2, 0.3).unwrap(), pose, paper::weight()).unwrap();
    let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
        panic!()
    };
    assert!(
        (p.angles[0][0] - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{}",
        p.angles[0][0]
    );
    let mut xs: Vec<f64> = p.contacts[0].iter().map(|c| c.point.x).collect();
    xs.sort_by(f64::total_cmp);
    assert_eq!(xs.len(), 2, "{:?}", p.contacts[0]);
    assert!((xs[0] + 0.3).abs() < 1e-6 && (xs[1] - 0.3).abs() < 1e-6, "{xs:?}");
    for c in &p.contacts[0] {
        assert!((c.point.z + 0.1).abs() < 1e-6);
        assert!((c.normal.into_inner() + Vector3::z()).norm() < 1e-6);
    }
}

#[test]
fn tilted_tsuzumi_numerical_path_agrees_with_the_analytic_one() {
    // A tilt of 1e-5 rad takes the scan-and-bisect path; it must land next to the analytic one.
    let p_g = Point3::new(0.02, 0.03, -0.22);
    let nominal = paper::tsuzumi(0.1, p_g).unwrap();
    let tilted = nominal.placed(&p_g, &Rotation3::from_axis_angle(&Vector3::x_axis(), 1e-5));
    let (a, b) = (posture(&nominal), posture(&tilted));
    for i in 0..3 {
        for k in 0..2 {
            assert!(
                (a.angles[i][k] - b.angles[i][k]).abs() < 1e-4,
                "{} vs {}",
                a.angles[i][k],
                b.angles[i][k]
            );
            assert!((a.contacts[i][k].point - b.contacts[i][k].point).norm() < 1e-4);
        }
    }
}

#[test]
fn meshes_load_from_obj_and_stl() {
    let dir = std::env::temp_dir().join(format!("forceflow-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A regular tetrahedron, centred at the origin.
    let v = [
        [1.0, 1.0, 1.0],
        [1.0, -1.0, -1.0],
        [-1.0, 1.0, -1.0],
        [-1.0, -1.0, 1.0],
    ];
    let t = [[0u32, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];
    let mut obj = String::new();
    for p in &v {
        obj += &format!("v {} {} {}\n", p[0] * 0.1, p[1] * 0.1, p[2] * 0.1);
    }
    for f in &t {
        obj += &format!("f {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    std::fs::write(dir.join("t.obj"), obj).unwrap();
    let mut stl = String::from("solid t\n");
    for f in &t {
        stl += "facet normal 0 0 0\nouter loop\n";
        for &i in f {
            let p = v[i as usize];
            stl += &format!("vertex {} {} {}\n", p[0] * 0.1, p[1] * 0.1, p[2] * 0.1);
        }
        stl += "endloop\nendfacet\n";
    }
    stl += "endsolid t\n";
    std::fs::write(dir.join("t.stl"), stl).unwrap();
    for shape in [
        Shape::from_obj(dir.join("t.obj")).unwrap(),
        Shape::from_stl(dir.join("t.stl")).unwrap(),
    ] {
        assert!((shape.bounding_radius() - 0.1 * 3f64.sqrt()).abs() < 1e-6);
    }
    assert!(matches!(
        Shape::from_stl(dir.join("missing.stl")),
        Err(Error::Mesh {
            reason: "file not found",
            ..
        })
    ));
    std::fs::remove_dir_all(&dir).ok();
}

/// A sampled profile must span its solid: past its last knot it would hold its radius but
/// not its slope (normals tilted, ranges of another function).
#[test]
fn a_sampled_profile_shorter_than_its_solid_is_refused() {
    let s = vec![-0.3, -0.1, 0.1, 0.2];
    let rho = vec![0.2, 0.1, 0.1, 0.15];
    let p = Profile::from_samples(s.clone(), rho.clone()).unwrap();
    assert!(matches!(
        Shape::revolution(p.clone(), 0.3),
        Err(forceflow::Error::InvalidShape { .. })
    ));
    assert!(Shape::revolution(p.clone(), 0.2).is_ok());
    let mut wide = s;
    wide[3] = 0.3 + 1e-15;
    assert!(Shape::revolution(Profile::from_samples(wide, rho).unwrap(), 0.3).is_ok());
}

#[test]
fn function_and_sampled_profiles_match_the_closed_form_tsuzumi() {
    let (r, big, h) = (0.1, paper::R, paper::TSUZUMI_HALF_LENGTH);
    let k = (big - r) / (h * h);
    let function = Profile::function(std::sync::Arc::new(move |s: f64| (r + k * s * s, 2.0 * k * s)));
    let s: Vec<f64> = (0..=30).map(|i| -h + 2.0 * h * i as f64 / 30.0).collect();
    let rho = s.iter().map(|x| r + k * x * x).collect();
    let sampled = Profile::from_samples(s, rho).unwrap();
    let p_g = Point3::new(0.03, -0.05, -0.22);
    let reference = posture(&paper::tsuzumi(r, p_g).unwrap());
    for profile in [function, sampled] {
        let obj = Object::try_new(
            Shape::revolution(profile, h).unwrap(),
            *paper::sphere(p_g).pose(),
            paper::weight(),
        )
        .unwrap();
        let p = posture(&obj);
        for i in 0..3 {
            for j in 0..2 {
                assert!((p.angles[i][j] - reference.angles[i][j]).abs() < 1e-9);
                assert!((p.contacts[i][j].point - reference.contacts[i][j].point).norm() < 1e-9);
                assert!(
                    (p.contacts[i][j].normal.into_inner() - reference.contacts[i][j].normal.into_inner())
                        .norm()
                        < 1e-9
                );
            }
        }
    }
}

#[test]
fn convex_hull_of_sphere_points_approximates_the_sphere() {
    let p_g = Point3::new(-0.02, 0.02, -0.27);
    let exact = posture(&paper::sphere(p_g));
    let n = 48;
    let mut pts = vec![Point3::new(0.0, 0.0, paper::R), Point3::new(0.0, 0.0, -paper::R)];
    for i in 1..n {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..2 * n {
            let ph = std::f64::consts::PI * j as f64 / n as f64;
            pts.push(Point3::new(
                paper::R * th.sin() * ph.cos(),
                paper::R * th.sin() * ph.sin(),
                paper::R * th.cos(),
            ));
        }
    }
    let sag = paper::R * (1.0 - (std::f64::consts::PI / n as f64).cos());
    let hull = Object::try_new(
        Shape::convex_hull(&pts).unwrap(),
        *paper::sphere(p_g).pose(),
        paper::weight(),
    )
    .unwrap();
    let approx = posture(&hull);
    for i in 0..3 {
        for k in 0..2 {
            assert!((approx.angles[i][k] - exact.angles[i][k]).abs() < 4.0 * sag / 0.15);
        }
    }
    assert!(
        Shape::convex_hull(&[Point3::origin(), Point3::new(1.0, 0.0, 0.0)]).is_err(),
        "no volume"
    );
    assert!(Shape::sphere(-1.0).is_err() && Shape::cylinder(0.1, f64::NAN).is_err());
}

#[test]
fn tilt_grids_compose_rotations() {
    let angles = [-0.1, 0.0, 0.1];
    let grid = tilt_grid(&[Vector3::x_axis(), Vector3::y_axis()], &angles);
    assert_eq!(grid.len(), 9);
    assert!(
        grid.iter().any(|r| r.angle() < 1e-15),
        "the nominal pose is included"
    );
    let expected = Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1)
        * Rotation3::from_axis_angle(&Vector3::y_axis(), -0.1);
    assert!(grid.iter().any(|r| r.angle_to(&expected) < 1e-12));
    assert_eq!(tilt_grid(&[], &angles).len(), 1);
}

#[test]
fn a_link_landing_flat_on_a_lying_cylinder_touches_along_a_line() {
    // The link pivots down onto a cylinder lying along x (a tilted solid of revolution: the
    // meridian path): it lands flat on the cylinder's top line. No branch and bound closes on
    // a line of minima; the solid is convex, so every local minimum is a global one and the
    // posture stands, its contacts on that line.
    let j = Joint::try_new(Point3::new(-0.6, 0.0, -0.1 + RC), Vector3::y()).unwrap();
    let f = Finger::try_new(vec![j], Point3::new(-0.6, 0.0, 1.1 + RC), RC, vec![(0.0, 3.0)]).unwrap();
    let hand = Hand::try_new(vec![f], Point3::new(0.0, 0.0, 5.0), -Vector3::z()).unwrap();
    let pose = Isometry3::from_parts(
        Vector3::new(0.0, 0.0, -0.2).into(),
        Rotation3::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_2),
    );
    let obj = Object::try_new(Shape::cylinder(0.1, 0.3).unwrap(), pose, paper::weight()).unwrap();
    let got = envelop(&hand, &obj, &EnvelopOptions::default());
    let Envelopment::Posture(p) = got else {
        panic!("{got:?}")
    };
    assert!(
        (p.angles[0][0] - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{}",
        p.angles[0][0]
    );
    assert!(p.contacts[0].len() >= 2, "{:?}", p.contacts[0]);
    for c in &p.contacts[0] {
        assert!(
            (c.point.z + 0.1).abs() < 1e-9 && c.point.x.abs() <= 0.3 + 1e-9,
            "{c:?}"
        );
        assert!((c.normal.into_inner() + Vector3::z()).norm() < 1e-9, "{c:?}");
    }
}
