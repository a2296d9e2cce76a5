//! Finger kinematics: Jacobians against finite differences and against direct statics.
mod common;
use approx::assert_relative_eq;
use forceflow::kinematics::*;
use forceflow::math::*;
use forceflow::Error;
use proptest::prelude::*;

fn vec3() -> impl Strategy<Value = Vector3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

fn chain() -> impl Strategy<Value = (Finger, Vec<f64>, usize, f64)> {
    (1usize..5).prop_flat_map(|n| {
        (
            prop::collection::vec((vec3(), vec3()), n),
            vec3(),
            prop::collection::vec(-3.0..3.0f64, n),
            0..n,
            0.0..1.0f64,
        )
            .prop_filter_map("degenerate chain", |(js, tip, q, link, s)| {
                let mut o = Point3::origin();
                let mut joints = Vec::new();
                for (step, axis) in js {
                    joints.push(Joint::try_new(o, axis).ok()?);
                    o += step * 0.3 + Vector3::new(0.0, 0.0, -0.05);
                }
                let n = joints.len();
                let f = Finger::try_new(joints, o + tip * 0.3, 0.02, vec![(-4.0, 4.0); n]).ok()?;
                Some((f, q, link, s))
            })
    })
}

fn point_on(f: &Finger, q: &[f64], link: usize, s: f64) -> Point3 {
    let seg = f.pose(q).unwrap().links[link];
    seg.a + (seg.b - seg.a) * s
}

proptest! {
    #[test]
    fn jacobian_matches_finite_differences((f, q, link, s) in chain()) {
        let pose = f.pose(&q).unwrap();
        let p = point_on(&f, &q, link, s);
        let jac = contact_jacobian(&pose.joints, link, &p);
        let h = 1e-6;
        for k in 0..q.len() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fd = (point_on(&f, &qp, link, s) - point_on(&f, &qm, link, s)) / (2.0 * h);
            for r in 0..3 {
                prop_assert!((jac[(r, k)] - fd[r]).abs() < 1e-6, "col {k}: {} vs {}", jac[(r, k)], fd[r]);
            }
        }
    }

    #[test]
    fn jt_f_is_the_moment_about_each_axis((f, q, link, s) in chain(), force in vec3(), shift in -2.0..2.0f64) {
        let pose = f.pose(&q).unwrap();
        let p = point_on(&f, &q, link, s);
        let tau = joint_torques(&pose.joints, link, &p, &force);
        for (k, j) in pose.joints.iter().enumerate() {
            // The moment about the axis line, taken about another point on it, as a determinant.
            let o = j.origin() + j.axis().into_inner() * shift;
            let direct = if k <= link {
                nalgebra::Matrix3::from_columns(&[j.axis().into_inner(), p - o, force]).determinant()
            } else {
                0.0
            };
            prop_assert!((tau[k] - direct).abs() < 1e-12 * (1.0 + direct.abs()), "joint {k}: {} vs {direct}", tau[k]);
        }
    }
}

#[test]
fn planar_two_link_forward_kinematics() {
    // Joints about +y; link 1 down 0.4, link 2 down 0.3. Angles (pi/2, pi/2): link 1 along -x
    // from the base (right-hand rule about +y takes -z to -x), link 2 then along +z.
    let j0 = Joint::try_new(Point3::new(0.2, 0.0, 0.0), Vector3::y()).unwrap();
    let j1 = Joint::try_new(Point3::new(0.2, 0.0, -0.4), Vector3::y()).unwrap();
    let f = Finger::try_new(
        vec![j0, j1],
        Point3::new(0.2, 0.0, -0.7),
        0.025,
        vec![(-1.0, 3.2); 2],
    )
    .unwrap();
    let pose = f.pose(&[std::f64::consts::FRAC_PI_2; 2]).unwrap();
    assert_relative_eq!(pose.links[0].b, Point3::new(-0.2, 0.0, 0.0), epsilon = 1e-12);
    assert_relative_eq!(pose.links[1].b, Point3::new(-0.2, 0.0, 0.3), epsilon = 1e-12);
    assert_relative_eq!(
        pose.joints[1].origin(),
        Point3::new(-0.2, 0.0, 0.0),
        epsilon = 1e-12
    );
}

/// Two joints at one point (a universal joint, the Shadow hand's knuckle): a zero-length link
/// between them, and the finger's pose and Jacobian in closed form.
#[test]
fn universal_joints_are_an_ordinary_finger() {
    let l = 0.05;
    let j0 = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    let j1 = Joint::try_new(Point3::origin(), Vector3::x()).unwrap();
    let f = Finger::try_new(vec![j0, j1], Point3::new(0.0, 0.0, l), 0.01, vec![(-1.0, 1.0); 2]).unwrap();
    assert_eq!(f.link_length(0), 0.0);
    let (a, b) = (0.3_f64, -0.7_f64);
    let pose = f.pose(&[a, b]).unwrap();
    // tip = R_y(a) R_x(b) (0, 0, l).
    let expect = Point3::new(l * a.sin() * b.cos(), -l * b.sin(), l * a.cos() * b.cos());
    assert_relative_eq!(pose.links[1].b, expect, epsilon = 1e-15);
    assert_relative_eq!(pose.links[0].a, pose.links[0].b, epsilon = 1e-15);
    // The Jacobian at the tip against central differences of the closed form.
    let jac = forceflow::kinematics::contact_jacobian(&pose.joints, 1, &pose.links[1].b);
    let tip = |a: f64, b: f64| Vector3::new(l * a.sin() * b.cos(), -l * b.sin(), l * a.cos() * b.cos());
    let h = 1e-6;
    let da = (tip(a + h, b) - tip(a - h, b)) / (2.0 * h);
    let db = (tip(a, b + h) - tip(a, b - h)) / (2.0 * h);
    for r in 0..3 {
        assert_relative_eq!(jac[(r, 0)], da[r], epsilon = 1e-9);
        assert_relative_eq!(jac[(r, 1)], db[r], epsilon = 1e-9);
    }
}

#[test]
fn bad_fingers_are_errors() {
    let j = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    assert!(matches!(
        Joint::try_new(Point3::origin(), Vector3::zeros()),
        Err(Error::ZeroVector { .. })
    ));
    assert!(matches!(
        Finger::try_new(vec![], Point3::origin(), 0.1, vec![]),
        Err(Error::NoJoints { .. })
    ));
    assert!(Finger::try_new(vec![j], Point3::new(0.0, 0.0, -1.0), -0.1, vec![(0.0, 1.0)]).is_err());
    let f = Finger::try_new(vec![j], Point3::new(0.0, 0.0, -1.0), 0.1, vec![(0.0, 1.0)]).unwrap();
    assert!(matches!(
        f.pose(&[0.0, 1.0]),
        Err(Error::DimensionMismatch { .. })
    ));
    assert!(matches!(f.pose(&[f64::NAN]), Err(Error::NonFinite { .. })));
}
