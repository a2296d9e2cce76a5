//! The meridian fast path against the general closing on tilted solids of revolution, case
//! by case.

use super::super::queries::ctx::GENERAL_ONLY;
use crate::geometry::envelop::{envelop, EnvelopOptions, Envelopment};
use crate::geometry::object::Object;
use crate::math::{Point3, Rotation3, Vector3};

/// The largest contact and angle differences so far between the fast paths and the general
/// one, and the postures compared.
#[derive(Default)]
struct Worst {
    contact: f64,
    angle: f64,
    compared: usize,
}

impl Worst {
    /// Closes the paper hand on `obj` on both paths: the same outcome, and for a posture
    /// the same contact counts, with the differences recorded.
    fn compare(&mut self, obj: &Object, what: &str) {
        let hand = crate::paper::hand();
        let fast = envelop(&hand, obj, &EnvelopOptions::default());
        GENERAL_ONLY.with(|g| g.set(true));
        let general = envelop(&hand, obj, &EnvelopOptions::default());
        GENERAL_ONLY.with(|g| g.set(false));
        match (&fast, &general) {
            (Envelopment::Posture(p), Envelopment::Posture(q)) => {
                self.compared += 1;
                for (cf, cg) in p.contacts.iter().flatten().zip(q.contacts.iter().flatten()) {
                    self.contact = self.contact.max((cf.point - cg.point).norm());
                }
                for (af, ag) in p.angles.iter().flatten().zip(q.angles.iter().flatten()) {
                    self.angle = self.angle.max((af - ag).abs());
                }
                assert_eq!(
                    p.contacts.iter().map(Vec::len).collect::<Vec<_>>(),
                    q.contacts.iter().map(Vec::len).collect::<Vec<_>>(),
                    "{what}"
                );
            }
            (f, g) => assert_eq!(f, g, "{what}"),
        }
    }
}

impl Worst {
    /// Both paths agree to `contact` (m) and `angle` (rad).
    fn assert_within(&self, contact: f64, angle: f64) {
        assert!(
            self.contact <= contact,
            "worst contact difference {:e} m",
            self.contact
        );
        assert!(self.angle <= angle, "worst angle difference {:e} rad", self.angle);
    }
}

/// `R_y(b) R_x(a)`, in degrees.
fn tilt(a: f64, b: f64) -> Rotation3 {
    Rotation3::from_axis_angle(&Vector3::y_axis(), b.to_radians())
        * Rotation3::from_axis_angle(&Vector3::x_axis(), a.to_radians())
}

/// Tilted tsuzumi of every kind: the fast meridian path against the general one.
#[test]
fn tilted_revolution_postures_equal_the_general_path() {
    let mut worst = Worst::default();
    for r in [0.1, 0.2, 0.3] {
        for (a, b) in [
            (2.0f64, 0.0f64),
            (-3.0, 4.0),
            (5.0, -5.0),
            (0.0, 0.0),
            (1.0, 30.0),
            (10.0, 0.0),
            (-20.0, 15.0),
            (45.0, 0.0),
            (90.0, 10.0),
        ] {
            let rot = tilt(a, b);
            for (x, y, z) in [
                (0.0, 0.0, -0.26),
                (0.03, 0.05, -0.3),
                (-0.05, -0.08, -0.28),
                (0.06, -0.02, -0.34),
                (-0.02, 0.1, -0.24),
            ] {
                let obj = crate::paper::tsuzumi(r, Point3::origin())
                    .unwrap()
                    .placed(&Point3::new(x, y, z), &rot);
                worst.compare(&obj, &format!("r {r} tilt ({a}, {b}) at ({x}, {y}, {z})"));
            }
        }
    }
    assert!(worst.compared >= 40);
    // Measured: contacts to 1.5e-12 m, closing angles to 1.3e-11 rad. Each path closes to
    // 1e-12 rad, but at a grazing touch (the clearance's angle derivative near zero) the
    // root is only as sharp as the clearance's rounding over that derivative, and the two
    // paths round differently.
    worst.assert_within(1e-9, 5e-11);
}

/// Brute force: the smallest distance from a world segment to the solid, over 1500 points
/// of the segment and 6001 of the profile (each point's meridian distance).
fn brute_gap(
    shape: &crate::geometry::shapes::shape::Shape,
    pose: &crate::math::Isometry3,
    seg: &crate::kinematics::Segment,
) -> f64 {
    let (profile, h, _, _) = shape.revolution_parts();
    let prof: Vec<(f64, f64)> = (0..=6000)
        .map(|k| {
            let s = -h + 2.0 * h * k as f64 / 6000.0;
            (s, profile.eval(s).0)
        })
        .collect();
    let inv = pose.inverse();
    let (a, b) = (inv * seg.a, inv * seg.b);
    let mut best = f64::INFINITY;
    for i in 0..=1500 {
        let q = a + (b - a) * (i as f64 / 1500.0);
        let r = (q.x * q.x + q.z * q.z).sqrt();
        for &(s, rho) in &prof {
            best = best.min((s - q.y).powi(2) + (rho - r).powi(2));
        }
    }
    best.sqrt()
}

/// Sampled profiles built to defeat sampling: a lip 4 mm wide (narrower than the default
/// 9.4 mm radius table), and two bulges 3 cm apart (within four slabs, 7.5 cm), in six
/// orientations: the fast path against the general one (contacts to 1e-9 m, the same
/// counts), and no link of the fast posture inside the solid by brute force (beyond the
/// brute force's own 1e-6 m resolution).
#[test]
fn lips_and_close_minima_equal_the_general_path() {
    let lip = crate::geometry::shapes::shape::Shape::bumpy(
        crate::paper::TSUZUMI_HALF_LENGTH,
        |x| 0.12 + 0.9 * x * x,
        &[(0.06, 0.002, 0.006)],
        0.0005,
    );
    let twin = crate::geometry::shapes::shape::Shape::bumpy(
        crate::paper::TSUZUMI_HALF_LENGTH,
        |_| 0.13,
        &[(-0.015, 0.012, 0.012), (0.015, 0.012, 0.012)],
        0.001,
    );
    let hand = crate::paper::hand();
    let mut worst = Worst::default();
    let mut deepest: f64 = 0.0;
    for (name, shape) in [("lip", &lip), ("twin", &twin)] {
        for (a, b) in [
            (0.0f64, 0.0f64),
            (3.0, -4.0),
            (10.0, 5.0),
            (-20.0, 15.0),
            (45.0, 0.0),
            (90.0, 10.0),
        ] {
            // (0, 0.004, -0.26): off the twin's mirror plane, where the middle finger would
            // touch both bulges at one core point (each path reports one of the two).
            for (x, y, z) in [
                (0.03, 0.05, -0.3),
                (-0.02, 0.06, -0.26),
                (0.0, 0.004, -0.26),
                (0.05, -0.04, -0.28),
            ] {
                let pose = crate::math::Isometry3::from_parts(Vector3::new(x, y, z).into(), tilt(a, b));
                let obj = Object::try_new(shape.clone(), pose, Vector3::new(0.0, 0.0, -1.0)).unwrap();
                worst.compare(&obj, &format!("{name} tilt ({a}, {b}) at ({x}, {y}, {z})"));
                if let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) {
                    for (f, q) in hand.fingers().iter().zip(&p.angles) {
                        for seg in &f.pose(q).unwrap().links {
                            deepest = deepest.max(crate::paper::LINK_RADIUS - brute_gap(shape, &pose, seg));
                        }
                    }
                }
            }
        }
    }
    assert!(worst.compared >= 12, "{} postures", worst.compared);
    assert!(deepest < 1e-6, "a link {deepest:e} m inside the solid");
    worst.assert_within(1e-9, 5e-11);
}

/// A function profile's slab radii are estimates, so its solid takes the general path
/// (neither the meridian clearance nor the probe); tilted, it closes to the postures of the
/// closed-form tsuzumi it equals, which take the fast path.
#[test]
fn a_function_profile_takes_the_general_path() {
    use crate::geometry::shapes::profile::Profile;
    use crate::geometry::shapes::shape::Kind;
    use crate::geometry::shapes::shape::Shape;
    let (r, big, h) = (0.1, crate::paper::R, crate::paper::TSUZUMI_HALF_LENGTH);
    let k = (big - r) / (h * h);
    let function = Shape::revolution(
        Profile::function(std::sync::Arc::new(move |s: f64| (r + k * s * s, 2.0 * k * s))),
        h,
    )
    .unwrap();
    let closed = Shape::tsuzumi(r, big, h).unwrap();
    for (shape, proven) in [(&function, false), (&closed, true)] {
        let Kind::Revolution { slabs, .. } = &shape.kind else {
            panic!("a solid of revolution")
        };
        assert_eq!(slabs.is_some(), proven);
    }
    let mut compared = 0;
    for (a, b) in [(3.0f64, -4.0f64), (10.0, 5.0), (-20.0, 15.0)] {
        for (x, y, z) in [(0.03, 0.05, -0.3), (-0.02, 0.1, -0.24), (0.0, 0.0, -0.26)] {
            let pose = crate::math::Isometry3::from_parts(Vector3::new(x, y, z).into(), tilt(a, b));
            let hand = crate::paper::hand();
            let close = |s: &Shape| {
                let obj = Object::try_new(s.clone(), pose, Vector3::new(0.0, 0.0, -1.0)).unwrap();
                envelop(&hand, &obj, &EnvelopOptions::default())
            };
            match (close(&function), close(&closed)) {
                (Envelopment::Posture(p), Envelopment::Posture(q)) => {
                    compared += 1;
                    for (cf, cg) in p.contacts.iter().flatten().zip(q.contacts.iter().flatten()) {
                        assert!(
                            (cf.point - cg.point).norm() < 1e-9,
                            "tilt ({a}, {b}) at ({x}, {y}, {z})"
                        );
                    }
                    assert_eq!(
                        p.contacts.iter().map(Vec::len).collect::<Vec<_>>(),
                        q.contacts.iter().map(Vec::len).collect::<Vec<_>>()
                    );
                }
                (f, g) => assert_eq!(f, g),
            }
        }
    }
    assert!(compared >= 4, "{compared} postures");
}

/// A convex polyhedron (an ellipsoid hull of about 2k triangles) in three orientations: the
/// Newton closing on the climbing hull against the general path's sampled minima.
#[test]
fn convex_postures_equal_the_general_path() {
    let pts = crate::geometry::shapes::hull::ellipsoid_points(22, [0.2, 0.26, 0.2]);
    let shape = crate::geometry::shapes::shape::Shape::convex_hull(&pts).unwrap();
    let mut worst = Worst::default();
    for (a, b) in [(0.0f64, 0.0f64), (5.0, -5.0), (-20.0, 35.0)] {
        let rot = tilt(a, b);
        for (x, y, z) in [
            (0.0, 0.0, -0.25),
            (0.03, 0.05, -0.28),
            (-0.04, -0.06, -0.3),
            (0.05, 0.0, -0.22),
        ] {
            let pose = crate::math::Isometry3::from_parts(Vector3::new(x, y, z).into(), rot);
            let obj = Object::try_new(shape.clone(), pose, Vector3::new(0.0, 0.0, -1.0)).unwrap();
            worst.compare(&obj, &format!("convex tilt ({a}, {b}) at ({x}, {y}, {z})"));
        }
    }
    assert!(worst.compared >= 9);
    // Measured: contacts to 6e-14 m, angles to 1.3e-12 rad.
    worst.assert_within(1e-9, 1e-11);
}
