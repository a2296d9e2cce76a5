//! Real hands: URDF loading, link solids, coupling, postures at given angles, checked against
//! the code-built paper hand, closed forms and the clarabel path.

use forceflow::diagram::{force_flow, FlowAxis, Scene};
use forceflow::friction::FrictionModel;
use forceflow::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::{ActuatorCommand, Contact, FingerState, GraspState};
use forceflow::kinematics::{Drive, Finger, Hand, Joint, LinkPart, LinkShape, LinkSolid, Primitive};
use forceflow::math::{Isometry3, Point3, Real, Rotation3, UnitVector3, Vector3};
use forceflow::urdf::{hand_from_urdf, hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::{Method, Phi, PhiOutcome};
use forceflow::{paper, Error};
use proptest::prelude::*;

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/data/hands")
        .join(name)
}

fn load(name: &str) -> forceflow::urdf::NamedHand {
    hand_from_urdf_file(data(name), &UrdfOptions::default()).unwrap()
}

#[test]
fn urdf_paper_hand_is_the_code_built_hand_cell_for_cell() {
    let h = load("paper_hand.urdf");
    assert_eq!(h.hand, paper::hand());
    assert!(!h.hand.is_coupled());
    assert_eq!(h.fingers[1].joints, ["f1_j0", "f1_j1"]);
    // The five figures, cell for cell (coarser grid than the paper's, same cells checked).
    for fig in paper::FIGURES {
        let reference = fig.valid_scene();
        let scene = Scene {
            hand: h.hand.clone(),
            ..fig.scene()
        }
        .validate()
        .unwrap();
        let grid = fig.grid(12);
        let axes = fig.axes();
        let a = force_flow(&reference, &grid, &axes).unwrap();
        let b = force_flow(&scene, &grid, &axes).unwrap();
        assert_eq!(a, b, "{}", fig.name);
    }
}

#[test]
fn shipped_hands_have_the_published_structure() {
    let a = load("allegro_class.urdf");
    assert_eq!(a.hand.fingers().len(), 4);
    assert_eq!(a.hand.fingers().iter().map(Finger::links).sum::<usize>(), 16);
    assert!(!a.hand.is_coupled());
    // Box links and a sphere fingertip folded into the distal link.
    match a.hand.fingers()[0].link_shape(3) {
        LinkShape::Solid(s) => {
            assert_eq!(s.parts().len(), 2);
            assert!(matches!(s.parts()[1].primitive, Primitive::Ball { radius } if radius == 0.012));
        }
        s => panic!("{s:?}"),
    }
    // The index fingertip at zero angles: base + 0.0164 + 0.054 + 0.0384 + 0.0267 along the
    // finger's axis (tilted by -0.0873 rad about x).
    let tip = a.hand.fingers()[0].tip();
    let len: Real = 0.0164 + 0.054 + 0.0384 + 0.0267;
    let t: Real = -0.08726646255;
    let expected = Point3::new(0.0, 0.0435 - len * t.sin(), -0.001542 + len * t.cos());
    assert!((tip - expected).norm() < 1e-12, "{tip} vs {expected}");
    // The palm plane faces +x at the palm box's front face.
    assert!((a.hand.palm_normal().into_inner() - Vector3::x()).norm() < 1e-15);
    assert!((a.hand.palm_point().x - 0.0111).abs() < 1e-15);

    let b = load("bh8_class.urdf");
    assert_eq!(
        b.hand.fingers().iter().map(Finger::links).collect::<Vec<_>>(),
        [3, 3, 2]
    );
    assert_eq!(
        b.actuators,
        [
            vec!["j11", "j21"],
            vec!["j12", "j13"],
            vec!["j22", "j23"],
            vec!["j32", "j33"]
        ]
    );
    let acts = b.hand.actuators();
    assert!((acts[1].drives()[1].ratio - 0.84 / 2.44).abs() < 1e-15);
    assert!(b.hand.is_coupled() && b.hand.is_rigid());
    // The spread turns fingers 0 and 1 (BH8 fingers 1 and 2) about parallel axes 0.05 m apart.
    let (j0, j1) = (b.hand.fingers()[0].joints()[0], b.hand.fingers()[1].joints()[0]);
    assert!((j0.origin() - j1.origin()).norm() - 0.05 < 1e-12);
    assert!(j0.axis().dot(&j1.axis()) < -1.0 + 1e-12);
}

/// A planar two-joint finger along -z from the origin, joint axes +y, and a contact on link 1.
fn lever(ratio: Real) -> (GraspState, Point3, UnitVector3) {
    let j0 = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    let j1 = Joint::try_new(Point3::new(0.0, 0.0, -0.3), Vector3::y()).unwrap();
    let p = Point3::new(0.0, 0.0, -0.5);
    let n = UnitVector3::new_normalize(Vector3::new(-1.0, 0.0, 0.2));
    let mut c = Contact::new(1, p, n);
    // Frictionless: the force is along the normal only.
    c.generators = Some(vec![n]);
    let state = GraspState {
        fingers: vec![FingerState {
            joints: vec![j0, j1],
            torques: vec![],
            contacts: vec![c],
        }],
        palm: vec![],
        friction: FrictionModel::inscribed(0.3, 8).unwrap(),
        weight: Vector3::zeros(),
        center_of_gravity: Point3::new(-0.1, 0.0, -0.5),
        actuators: vec![ActuatorCommand {
            drives: vec![
                Drive::direct(0, 0),
                Drive {
                    finger: 0,
                    joint: 1,
                    ratio,
                    offset: 0.2,
                },
            ],
            torque: 0.4,
        }],
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    };
    (state, p, n)
}

#[test]
fn mimic_coupling_matches_the_lever_closed_form() {
    for ratio in [0.0, 0.5, 1.0, 2.0] {
        let (state, p, n) = lever(ratio);
        // Virtual work: tau = lambda (a0 x (p - o0) + m a1 x (p - o1)) . n.
        let a = Vector3::y();
        let lever_arm = a.cross(&(p - Point3::origin())).dot(&n)
            + ratio * a.cross(&(p - Point3::new(0.0, 0.0, -0.3))).dot(&n);
        let lambda = 0.4 / lever_arm;
        assert!(lambda > 0.0);
        let f = n.into_inner() * lambda;
        let phi = Phi::new(&state).unwrap();
        assert!(phi.is_coupled());
        for method in [Method::Simplex, Method::Clarabel] {
            let PhiOutcome::Bounded(e) = phi.extremes_with(method) else {
                panic!("{method:?}: {:?}", phi.extremes_with(method))
            };
            for k in 0..3 {
                let (lo, hi) = (e.min[k].finite().unwrap(), e.max[k].finite().unwrap());
                assert!(
                    (lo - f[k]).abs() < 1e-7 && (hi - f[k]).abs() < 1e-7,
                    "{method:?} axis {k}: [{lo}, {hi}] vs {}",
                    f[k]
                );
            }
        }
        // The command is per actuator.
        let mut phi = phi;
        assert!(matches!(
            phi.set_torques(&[vec![0.1, 0.1]]),
            Err(Error::Coupling { .. })
        ));
        phi.set_actuator_torques(&[0.8]).unwrap();
        let PhiOutcome::Bounded(e) = phi.extremes() else {
            panic!()
        };
        assert!((e.max[0].finite().unwrap() - 2.0 * f.x).abs() < 1e-9);
    }
}

#[test]
fn a_transmission_matches_the_equivalent_uncoupled_command() {
    // Tendon-style rows: tau_a0 = tau_j0 + tau_j1, tau_a1 = tau_j1 (a joint in two rows). It
    // is the uncoupled finger under tau_j1 = tau_a1, tau_j0 = tau_a0 - tau_a1.
    let s = forceflow::snapshot::Snapshot::from_json(
        &std::fs::read_to_string(
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/paper_sphere.json"),
        )
        .unwrap(),
    )
    .unwrap();
    let plain = s.to_state().unwrap();
    let (ta0, ta1) = (0.7, 0.15);
    let mut coupled = plain.clone();
    for f in &mut coupled.fingers {
        f.torques.clear();
    }
    for i in 0..plain.fingers.len() {
        coupled.actuators.push(ActuatorCommand {
            drives: vec![Drive::direct(i, 0), Drive::direct(i, 1)],
            torque: ta0,
        });
        coupled.actuators.push(ActuatorCommand {
            drives: vec![Drive::direct(i, 1)],
            torque: ta1,
        });
    }
    let mut uncoupled = plain.clone();
    for f in &mut uncoupled.fingers {
        f.torques = vec![ta0 - ta1, ta1];
    }
    let (a, b) = (
        Phi::new(&coupled).unwrap().extremes(),
        Phi::new(&uncoupled).unwrap().extremes(),
    );
    let (PhiOutcome::Bounded(a), PhiOutcome::Bounded(b)) = (a, b) else {
        panic!()
    };
    for k in 0..6 {
        assert!(
            (a.min[k].finite().unwrap() - b.min[k].finite().unwrap()).abs() < 1e-9
                && (a.max[k].finite().unwrap() - b.max[k].finite().unwrap()).abs() < 1e-9
        );
    }
    // The same rows as mimic actuators of a snapshot (multipliers), through JSON.
    let snap = forceflow::snapshot::Snapshot::from_state(&coupled);
    let back = forceflow::snapshot::Snapshot::from_json(&snap.to_json())
        .unwrap()
        .to_state()
        .unwrap();
    assert_eq!(back, coupled);
}

/// The BH8-class hand, spread held at 0.3 rad, closed by the tip rule around a sphere.
/// The BH8-class hand, its spread held at 0.3 rad, closed by the tip rule onto a 4 cm sphere at
/// `p_g`: the hand, the object and the posture.
fn bh8_posture(p_g: Point3) -> (Hand, Object, forceflow::grasp::Posture) {
    let h = load("bh8_class.urdf");
    let hand = h.hand.with_held(0, 0.3).unwrap();
    let obj = Object::try_new(
        Shape::sphere(0.04).unwrap(),
        Isometry3::translation(p_g.x, p_g.y, p_g.z),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .unwrap();
    let opts = EnvelopOptions {
        tip_contacts: true,
        ..Default::default()
    };
    let Envelopment::Posture(p) = envelop(&hand, &obj, &opts) else {
        panic!()
    };
    // The distal joints follow their proximal ones at the published ratio.
    assert!((p.angles[0][2] - 0.84 / 2.44 * p.angles[0][1]).abs() < 1e-12);
    assert!((p.angles[0][0] - 0.3).abs() < 1e-15 && (p.angles[1][0] - 0.3).abs() < 1e-15);
    (hand, obj, p)
}

fn bh8_state(p_g: Point3, torques: &[Real], cone: FrictionModel) -> GraspState {
    let (hand, obj, p) = bh8_posture(p_g);
    GraspState::from_posture_coupled(
        p,
        &hand.actuators(),
        torques,
        cone,
        obj.weight(),
        obj.center_of_gravity(),
    )
}

#[test]
fn bh8_cross_finger_coupling_fast_path_agrees_with_clarabel() {
    let mut bounded = 0;
    for model in [
        FrictionModel::inscribed(0.8, 8).unwrap(),
        FrictionModel::try_new(0.6, 6, forceflow::friction::ConeKind::Circumscribed).unwrap(),
    ] {
        for (p, t) in [
            ([0.0, 0.0, 0.1], [0.0, 0.4, 0.4, 0.4]),
            ([0.0, 0.01, 0.1], [-0.02, 0.3, 0.3, 0.3]),
            ([0.0, 0.0, 0.12], [-0.02, 0.3, 0.3, 0.3]),
            ([0.0, 0.01, 0.1], [0.0, 0.4, 0.4, 0.4]),
            ([0.0, 0.0, 0.12], [0.01, 0.2, 0.2, 0.4]),
        ] {
            let state = bh8_state(Point3::from(p), &t, model);
            let phi = Phi::new(&state).unwrap();
            let (a, b) = (
                phi.extremes_with(Method::Simplex),
                phi.extremes_with(Method::Clarabel),
            );
            match (&a, &b) {
                (PhiOutcome::Bounded(x), PhiOutcome::Bounded(y)) => {
                    bounded += 1;
                    for k in 0..6 {
                        for (u, v) in [
                            (x.min[k].finite().unwrap(), y.min[k].finite().unwrap()),
                            (x.max[k].finite().unwrap(), y.max[k].finite().unwrap()),
                        ] {
                            assert!((u - v).abs() <= 1e-7 * (1.0 + v.abs()), "axis {k}: {u} vs {v}");
                        }
                    }
                }
                _ => assert_eq!(
                    std::mem::discriminant(&a),
                    std::mem::discriminant(&b),
                    "{a:?} vs {b:?}"
                ),
            }
        }
    }
    assert!(bounded >= 4, "{bounded}");
}

fn capsule_finger(shape: LinkShape) -> Hand {
    let j = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    let f = Finger::with_shapes(
        vec![j],
        Point3::new(0.0, 0.0, -0.4),
        vec![shape],
        vec![(-1.0, 3.0)],
    )
    .unwrap();
    Hand::try_new(vec![f], Point3::origin(), -Vector3::z()).unwrap()
}

#[test]
fn parry_contacts_match_the_analytic_capsule_sphere_contact() {
    let r = 0.025;
    let solid = LinkSolid::try_new(vec![LinkPart {
        pose: Isometry3::translation(0.0, 0.0, -0.2),
        primitive: Primitive::Capsule {
            radius: r,
            half_length: 0.2,
        },
    }])
    .unwrap();
    let analytic = capsule_finger(LinkShape::Capsule { radius: r });
    let parry = capsule_finger(LinkShape::Solid(solid));
    for (x, z, q) in [(0.1, -0.25, 0.0), (0.08, -0.3, 0.1), (-0.12, -0.2, -0.3)] {
        // Sphere radius so that the capsule touches it (gap 0) at angle q.
        let seg_dir = Vector3::new(-(q as Real).sin(), 0.0, -(q as Real).cos());
        let c = Point3::new(x, 0.0, z);
        let t = c.coords.dot(&seg_dir).clamp(0.0, 0.4);
        let radius = (c.coords - seg_dir * t).norm() - r;
        let obj = Object::try_new(
            Shape::sphere(radius).unwrap(),
            Isometry3::translation(x, 0.0, z),
            Vector3::zeros(),
        )
        .unwrap();
        let opts = ContactOptions {
            tolerance: Some(1e-6),
            palm_contact: false,
        };
        let a = posture_at(&analytic, &obj, &[vec![q]], &opts).unwrap();
        let b = posture_at(&parry, &obj, &[vec![q]], &opts).unwrap();
        assert_eq!(a.contacts[0].len(), 1);
        assert_eq!(b.contacts[0].len(), 1);
        let (ca, cb) = (&a.contacts[0][0], &b.contacts[0][0]);
        assert!(
            (ca.point - cb.point).norm() < 1e-9,
            "{} vs {}",
            ca.point,
            cb.point
        );
        assert!(
            (ca.normal.into_inner() - cb.normal.into_inner()).norm() < 1e-12,
            "{:?} vs {:?}",
            ca.normal,
            cb.normal
        );
        // And the closed form: the sphere point toward the segment foot.
        let foot = Point3::from(seg_dir * t);
        let expected = c + (foot - c).normalize() * radius;
        assert!((ca.point - expected).norm() < 1e-9);
        // The closing rule through parry's clearance lands on the same tangency as the
        // analytic path, from the open limit.
        let opts = EnvelopOptions::default();
        if let (Envelopment::Posture(pa), Envelopment::Posture(pb)) =
            (envelop(&analytic, &obj, &opts), envelop(&parry, &obj, &opts))
        {
            assert!(
                (pa.angles[0][0] - pb.angles[0][0]).abs() < 1e-9,
                "{} vs {}",
                pa.angles[0][0],
                pb.angles[0][0]
            );
            assert!((pa.contacts[0][0].point - pb.contacts[0][0].point).norm() < 1e-9);
        }
    }
}

#[test]
fn postures_at_angles_count_every_pair_within_the_tolerance_and_refuse_penetration() {
    let hand = capsule_finger(LinkShape::Capsule { radius: 0.02 });
    let obj = Object::try_new(
        Shape::sphere(0.1).unwrap(),
        Isometry3::translation(0.13, 0.0, -0.2),
        Vector3::zeros(),
    )
    .unwrap();
    // Gap 0.13 - 0.1 - 0.02 = 0.01 m at q = 0.
    let at = |tol: Real| {
        posture_at(
            &hand,
            &obj,
            &[vec![0.0]],
            &ContactOptions {
                tolerance: Some(tol),
                palm_contact: false,
            },
        )
    };
    assert_eq!(at(0.005).unwrap().contacts[0].len(), 0);
    assert_eq!(at(0.011).unwrap().contacts[0].len(), 1);
    let deep = Object::try_new(
        Shape::sphere(0.1).unwrap(),
        Isometry3::translation(0.1, 0.0, -0.2),
        Vector3::zeros(),
    )
    .unwrap();
    match posture_at(&hand, &deep, &[vec![0.0]], &ContactOptions::default()) {
        Err(Error::Penetration {
            finger: 0,
            link: 0,
            depth,
            ..
        }) => assert!((depth - 0.02).abs() < 1e-9),
        r => panic!("{r:?}"),
    }
}

#[test]
fn a_mimic_group_closes_as_one_joint() {
    // Two coupled joints (q1 = 0.5 q0), capsule links: the group turns until link 0 or link 1
    // touches, and stops. Check against a brute-force sweep of the same coupling.
    let j0 = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    let j1 = Joint::try_new(Point3::new(0.0, 0.0, -0.2), Vector3::y()).unwrap();
    let f = Finger::try_new(
        vec![j0, j1],
        Point3::new(0.0, 0.0, -0.35),
        0.01,
        vec![(-0.5, 2.0), (-1.0, 2.0)],
    )
    .unwrap();
    let act = forceflow::kinematics::Actuator::try_new(vec![
        Drive::direct(0, 0),
        Drive {
            finger: 0,
            joint: 1,
            ratio: 0.5,
            offset: 0.0,
        },
    ])
    .unwrap();
    let hand = Hand::try_new(vec![f.clone()], Point3::new(0.0, 0.0, 0.5), -Vector3::z())
        .unwrap()
        .with_actuators(vec![act])
        .unwrap();
    assert!(hand.is_coupled());
    let obj = Object::try_new(
        Shape::sphere(0.05).unwrap(),
        Isometry3::translation(-0.2, 0.0, -0.25),
        Vector3::zeros(),
    )
    .unwrap();
    let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
        panic!("{:?}", envelop(&hand, &obj, &EnvelopOptions::default()))
    };
    let th = p.angles[0][0];
    assert!((p.angles[0][1] - 0.5 * th).abs() < 1e-15);
    // Brute force: the first angle from the open limit where either capsule meets the sphere.
    let gap = |q: Real| {
        let pose = f.pose(&[q, 0.5 * q]).unwrap();
        pose.links
            .iter()
            .map(|s| {
                let c = Point3::new(-0.2, 0.0, -0.25);
                let ab = s.b - s.a;
                let t = ((c - s.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                (c - (s.a + ab * t)).norm() - 0.06
            })
            .fold(Real::INFINITY, Real::min)
    };
    let mut q = -0.5;
    while gap(q) > 0.0 {
        q += 1e-6;
    }
    assert!((th - q).abs() < 2e-6, "{th} vs {q}");
    assert!(!p.contacts[0].is_empty());
}

#[test]
fn bad_urdf_gives_typed_errors() {
    let opts = UrdfOptions::default();
    let robot = |joints: &str| {
        format!(r#"<robot name="r"><link name="palm"/><link name="a"/><link name="b"/>{joints}</robot>"#)
    };
    let joint = |name: &str, kind: &str, parent: &str, child: &str| {
        format!(
            r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#
        )
    };
    let prismatic = robot(&(joint("j0", "revolute", "palm", "a") + &joint("slide", "prismatic", "a", "b")));
    assert!(
        matches!(hand_from_urdf(&prismatic, &opts), Err(Error::UnsupportedJoint { joint, kind: "prismatic" }) if joint == "slide")
    );
    let floating = robot(&joint("fly", "floating", "palm", "a"));
    assert!(matches!(
        hand_from_urdf(&floating, &opts),
        Err(Error::UnsupportedJoint { kind: "floating", .. })
    ));
    assert!(matches!(
        hand_from_urdf("<robot name=\"r\"><link name=", &opts),
        Err(Error::Urdf { .. })
    ));
    assert!(matches!(
        hand_from_urdf("not xml at all", &opts),
        Err(Error::Urdf { .. })
    ));
    let xacro = r#"<robot xmlns:xacro="http://ros.org/wiki/xacro" name="r"><xacro:macro name="m"/></robot>"#;
    match hand_from_urdf(xacro, &opts) {
        Err(Error::Urdf {
            reason: forceflow::UrdfReason::Xacro { element, line: 1 },
        }) => assert_eq!(element, "xacro:macro"),
        r => panic!("{r:?}"),
    }
    let missing_link = robot(&joint("j0", "revolute", "palm", "nowhere"));
    assert!(matches!(
        hand_from_urdf(&missing_link, &opts),
        Err(Error::Urdf { .. })
    ));
    // Meshes: missing, outside the directory, unknown format, no directory.
    let dir = tempdir();
    std::fs::write(dir.join("part.ply"), "x").unwrap();
    std::fs::write(dir.join("part.dae"), "x").unwrap();
    let with_mesh = |file: &str| {
        robot(&(joint("j0", "revolute", "palm", "a") + &joint("j1", "fixed", "a", "b").replace("<axis", "<origin xyz=\"0 0 -0.1\"/><axis"))).replace(
            r#"<link name="a"/>"#,
            &format!(r#"<link name="a"><collision><geometry><mesh filename="{file}"/></geometry></collision></link>"#),
        )
    };
    let in_dir = UrdfOptions {
        mesh_dir: Some(dir.clone()),
        ..Default::default()
    };
    let reason = |r: forceflow::Result<forceflow::urdf::NamedHand>| match r {
        Err(Error::Mesh { reason, .. }) => reason,
        r => panic!("{r:?}"),
    };
    assert_eq!(
        reason(hand_from_urdf(&with_mesh("missing.stl"), &in_dir)),
        "file not found"
    );
    assert!(reason(hand_from_urdf(&with_mesh("../secret.stl"), &in_dir)).contains("leaves"));
    assert!(reason(hand_from_urdf(&with_mesh("/etc/passwd.stl"), &in_dir)).contains("leaves"));
    assert!(reason(hand_from_urdf(&with_mesh("package://pkg/part.ply"), &in_dir)).contains("format"));
    // A COLLADA file is read, and a malformed one says so.
    assert!(matches!(
        hand_from_urdf(&with_mesh("package://pkg/part.dae"), &in_dir),
        Err(Error::InvalidShape { reason }) if reason.contains("Collada")
    ));
    assert!(reason(hand_from_urdf(&with_mesh("part.stl"), &opts)).contains("directory"));
    // A symbolic link out of the directory is refused, allowed on request.
    let outside = tempdir();
    write_cube_stl(&outside.join("cube.stl"));
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(outside.join("cube.stl"), dir.join("link.stl")).unwrap();
        assert!(reason(hand_from_urdf(&with_mesh("link.stl"), &in_dir)).contains("link"));
        let allow = UrdfOptions {
            allow_outside_paths: true,
            ..in_dir.clone()
        };
        let r = hand_from_urdf(&with_mesh("link.stl"), &allow);
        assert!(r.is_ok(), "{r:?}");
    }
    // A mesh inside the directory, with a scale, is read.
    write_cube_stl(&dir.join("cube.stl"));
    let scaled = with_mesh("package://anything/cube.stl")
        .replace("cube.stl\"/>", "cube.stl\" scale=\"0.5 0.5 0.5\"/>");
    let h = hand_from_urdf(&scaled, &in_dir).unwrap();
    match h.hand.fingers()[0].link_shape(0) {
        LinkShape::Solid(s) => match &s.parts()[0].primitive {
            Primitive::TriMesh { vertices, .. } => assert!(vertices.iter().all(|v| v.coords.amax() <= 0.5)),
            p => panic!("{p:?}"),
        },
        s => panic!("{s:?}"),
    }
    // Deep nesting is refused before the XML parser recurses into it; quoted '>' and comments
    // do not count.
    let deep = format!(
        r#"<robot name="r"><link name="a">{}{}</link></robot>"#,
        "<x>".repeat(100_000),
        "</x>".repeat(100_000)
    );
    assert!(matches!(
        hand_from_urdf(&deep, &opts),
        Err(Error::TooLarge { .. })
    ));
    let shallow = format!(
        r#"<robot name="r"><!-- <a><a><a> --><link name="a" x="<<<>>>"/>{}</robot>"#,
        "<y/>".repeat(1000)
    );
    assert!(matches!(hand_from_urdf(&shallow, &opts), Err(Error::Urdf { .. })));
    // Too large text is refused before parsing.
    let big = " ".repeat(forceflow::limits::MAX_URDF_BYTES as usize + 1);
    assert!(matches!(hand_from_urdf(&big, &opts), Err(Error::TooLarge { .. })));
}

fn tempdir() -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "forceflow-hands-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A unit cube (side 1, centred) as ASCII STL.
fn write_cube_stl(path: &std::path::Path) {
    let v = |i: usize| {
        [
            (i & 1) as f64 - 0.5,
            ((i >> 1) & 1) as f64 - 0.5,
            ((i >> 2) & 1) as f64 - 0.5,
        ]
    };
    let faces = [
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    let mut s = String::from("solid cube\n");
    for f in faces {
        s.push_str(" facet normal 0 0 0\n  outer loop\n");
        for i in f {
            let p = v(i);
            s.push_str(&format!("   vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        s.push_str("  endloop\n endfacet\n");
    }
    s.push_str("endsolid cube\n");
    std::fs::write(path, s).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Mutated URDF text (bytes replaced, cut, duplicated) never panics: a hand or a typed error.
    #[test]
    fn mutated_urdf_never_panics(seed in any::<u64>(), cuts in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6)) {
        let base = std::fs::read_to_string(data(if seed % 3 == 0 { "bh8_class.urdf" } else if seed % 3 == 1 { "allegro_class.urdf" } else { "paper_hand.urdf" })).unwrap();
        let mut bytes = base.into_bytes();
        for (at, b) in cuts {
            let i = at % bytes.len().max(1);
            match b % 3 {
                0 => bytes[i] = b" <>/=\"0-.e9x"[usize::from(b) % 12],
                1 => bytes.truncate(i.max(1)),
                _ => {
                    let piece = bytes[i..(i + 40).min(bytes.len())].to_vec();
                    bytes.splice(i..i, piece);
                }
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        let _ = hand_from_urdf(&text, &UrdfOptions::default());
    }
}

#[test]
fn coupled_hands_are_refused_by_diagrams_with_a_typed_error() {
    let b = load("bh8_class.urdf");
    let scene = Scene {
        hand: b.hand.clone(),
        torques: vec![vec![0.1; 3], vec![0.1; 3], vec![0.1; 2]].into(),
        object: paper::sphere(Point3::new(0.0, 0.0, 0.1)),
        friction: paper::friction(),
        orientations: vec![Rotation3::identity()],
        envelop: EnvelopOptions::default(),
        method: Method::Auto,
        skip_palm_crossing: false,
        torque_tolerance: None,
    };
    assert!(matches!(scene.validate(), Err(Error::Coupling { .. })));
    let _ = FlowAxis::world("x");
}

#[path = "../examples/common/mod.rs"]
mod tools;

fn grasp(args: &str) -> tools::ToolOutput {
    let args: Vec<String> = args
        .split_whitespace()
        .map(|a| a.replace("$H", &data("").to_string_lossy()))
        .collect();
    tools::grasp::grasp(&args)
}

#[test]
fn grasp_tool_on_the_three_shipped_hands() {
    // The paper hand from URDF prints exactly what the posture tool prints.
    let a = grasp("--hand $H/paper_hand.urdf --object tsuzumi:0.1 --p-g=0.02,0.04,-0.22 --torques=0.5,0.1,0.5,0.1,0.5,0.1");
    let b = tools::posture(&[
        "--object".into(),
        "tsuzumi:0.1".into(),
        "--p-g=0.02,0.04,-0.22".into(),
    ]);
    assert_eq!(a.code, 0, "{}", a.stderr);
    let mut a_json: serde_json::Value = serde_json::from_str(&a.stdout).unwrap();
    let posture = a_json
        .as_object_mut()
        .unwrap()
        .remove("posture")
        .expect("the posture block");
    assert_eq!(
        a_json,
        serde_json::from_str::<serde_json::Value>(&b.stdout).unwrap()
    );
    // The posture block is the closing's: its angles rebuild the same snapshot at given angles.
    let angles: Vec<String> = posture["actuator_angles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| format!("{:?}", v.as_f64().unwrap()))
        .collect();
    assert_eq!(posture["actuator_names"][0], "f0_j0");
    assert_eq!(posture["by_name"]["f2_j1"], posture["actuator_angles"][5]);
    let again = grasp(&format!(
        "--hand $H/paper_hand.urdf --object tsuzumi:0.1 --p-g=0.02,0.04,-0.22 --torques=0.5,0.1,0.5,0.1,0.5,0.1 --angles={}",
        angles.join(",")
    ));
    assert_eq!(again.code, 0, "{}", again.stderr);
    let again: serde_json::Value = serde_json::from_str(&again.stdout).unwrap();
    assert_eq!(again["posture"], posture);
    assert_eq!(again["fingers"].as_array().unwrap().len(), 3);
    for (f, g) in again["fingers"]
        .as_array()
        .unwrap()
        .iter()
        .zip(a_json["fingers"].as_array().unwrap())
    {
        assert_eq!(
            f["contacts"].as_array().unwrap().len(),
            g["contacts"].as_array().unwrap().len()
        );
    }
    // Outside U_G is a verdict, not an error.
    let out = grasp(
        "--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.1 --torques=0.5,0.1,0.5,0.1,0.5,0.1",
    );
    assert_eq!(
        (out.code, out.stdout.trim()),
        (0, r#"{"outside":"reaches_palm"}"#)
    );

    // The Allegro-class hand: closing with held abduction, and the README's joint angles.
    let t = "--torques=0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0,0.6,0.05";
    let closed = grasp(&format!("--hand $H/allegro_class.urdf --object sphere:0.05 --p-g=0.075,0,-0.01 --angles=0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_ --tip-contacts --mu=0.5 {t}"));
    assert_eq!(closed.code, 0, "{}", closed.stderr);
    let snap: serde_json::Value = serde_json::from_str(&closed.stdout).unwrap();
    // Held joints have no torque row: the command is per actuator, 11 of 16 left.
    assert_eq!(snap["actuators"].as_array().unwrap().len(), 11);
    let phi = tools::phi_extremes(&closed.stdout);
    assert_eq!(phi.code, 0, "{}", phi.stderr);
    assert!(phi.stdout.contains("\"bounded\""), "{}", phi.stdout);
    let at = grasp(&format!("--hand $H/allegro_class.urdf --object sphere:0.05 --p-g=0.075,0,-0.01 --angles=0,1.265,-0.174,1.366,0,1.070,0.042,1.063,0,1.265,-0.174,1.366,1.3,0.4,0.336,0.091 --tolerance=0.001 {t}"));
    assert_eq!(at.code, 0, "{}", at.stderr);
    let snap: serde_json::Value = serde_json::from_str(&at.stdout).unwrap();
    let counts: Vec<usize> = snap["fingers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["contacts"].as_array().unwrap().len())
        .collect();
    assert_eq!(counts, [3, 3, 3, 2]);

    // The BH8-class hand: its listing, and a coupled snapshot that phi_extremes reads.
    let list = grasp("--hand $H/bh8_class.urdf --list");
    let l: serde_json::Value = serde_json::from_str(&list.stdout).unwrap();
    assert_eq!(l["actuators"].as_array().unwrap().len(), 4);
    assert_eq!(l["actuators"][0]["joints"], serde_json::json!([[0, 0], [1, 0]]));
    assert_eq!(l["coupled"], true);
    let bh = grasp("--hand $H/bh8_class.urdf --object sphere:0.04 --p-g=0,0,0.1 --angles=0.3,_,_,_ --tip-contacts --mu=0.8 --torques=0,0.4,0.4,0.4");
    assert_eq!(bh.code, 0, "{}", bh.stderr);
    let s: serde_json::Value = serde_json::from_str(&bh.stdout).unwrap();
    // The spread is held: three flexion actuators, each driving its finger's last two joints.
    assert_eq!(s["actuators"].as_array().unwrap().len(), 3);
    assert_eq!(s["actuators"][0]["joints"], serde_json::json!([[0, 1], [0, 2]]));
    assert!(tools::phi_extremes(&bh.stdout).stdout.contains("\"bounded\""));
    // Given angles on the coupled hand: per actuator, the mimic joints follow.
    let q = grasp("--hand $H/bh8_class.urdf --object sphere:0.02 --p-g=0,0,0.3 --angles=0.3,0.5,0.5,0.5 --torques=0,0.4,0.4,0.4");
    assert_eq!(q.code, 0, "{}", q.stderr);
}

#[test]
fn grasp_resolves_packages_through_its_package_map() {
    // A one-finger hand whose second link is a mesh of package `left`, the URDF in a third
    // directory: without a map `package://left/` is stripped and the mesh is looked for beside
    // the URDF (missing there); with `--package left=DIR` it is read from DIR.
    let (urdf_dir, left) = (tempdir(), tempdir());
    write_cube_stl(&left.join("cube.stl"));
    let text = r#"<robot name="r"><link name="palm"/><link name="a"/>
        <link name="b"><collision><origin xyz="0 0 -0.05"/><geometry><mesh filename="package://left/cube.stl" scale="0.02 0.02 0.02"/></geometry></collision></link>
        <joint name="j0" type="revolute"><parent link="palm"/><child link="a"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 -0.1"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#;
    let file = urdf_dir.join("hand.urdf");
    std::fs::write(&file, text).unwrap();
    let list = |extra: &[String]| {
        let mut args = vec![format!("--hand={}", file.display()), "--list".to_string()];
        args.extend_from_slice(extra);
        tools::grasp::grasp(&args)
    };
    let without = list(&[]);
    assert_eq!(without.code, 2);
    assert!(without.stderr.contains("cube.stl"), "{}", without.stderr);
    let with = list(&["--package".into(), format!("left={}", left.display())]);
    assert_eq!(with.code, 0, "{}", with.stderr);
    let l: serde_json::Value = serde_json::from_str(&with.stdout).unwrap();
    assert_eq!(l["fingers"][0]["joints"], serde_json::json!(["j0", "j1"]));
    // Two packages, once each; an unknown package; a malformed or repeated entry.
    let other = tempdir();
    let two = list(&[
        format!("--package=left={}", left.display()),
        format!("--package=right={}", other.display()),
    ]);
    assert_eq!(two.code, 0, "{}", two.stderr);
    let unknown = list(&[format!("--package=right={}", other.display())]);
    assert!(
        unknown.code == 2 && unknown.stderr.contains("package map"),
        "{}",
        unknown.stderr
    );
    for bad in [
        vec!["--package=left".to_string()],
        vec![
            format!("--package=left={}", left.display()),
            format!("--package=left={}", other.display()),
        ],
    ] {
        let out = list(&bad);
        assert!(
            out.code == 2 && out.stderr.contains("--package"),
            "{bad:?}: {}",
            out.stderr
        );
    }
}

#[test]
fn held_actuators_at_given_angles_give_the_closings_verdict() {
    // The Allegro-class hand closed with its abduction and thumb base held (exact cone,
    // mu = 0.8, tip rule), then placed at the closing's own angles: without --hold the held
    // joints' zero torques are hard rows and Phi is empty; holding the same five actuators (by
    // index and by name) gives back the closing's snapshot and its Phi, extreme for extreme.
    let t = "--torques=0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0,0.6,0.05";
    let base = format!(
        "--hand $H/allegro_class.urdf --object sphere:0.05 --p-g=0.0758,0,-0.007 --mu=0.8 --cone=exact {t}"
    );
    let closed = grasp(&format!(
        "{base} --angles=0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_ --tip-contacts"
    ));
    assert_eq!(closed.code, 0, "{}", closed.stderr);
    let snap: serde_json::Value = serde_json::from_str(&closed.stdout).unwrap();
    let angles: Vec<String> = snap["posture"]["actuator_angles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| format!("{:?}", v.as_f64().unwrap()))
        .collect();
    let given = format!("{base} --angles={}", angles.join(","));
    let free = grasp(&given);
    assert_eq!(free.code, 0, "{}", free.stderr);
    assert_eq!(
        tools::phi_extremes(&free.stdout).stdout.trim(),
        r#"{"status":"infeasible"}"#
    );
    for hold in ["0,4,8,12,13", "joint_0,joint_4,joint_8,joint_12,joint_13"] {
        let held = grasp(&format!("{given} --hold={hold}"));
        assert_eq!(held.code, 0, "{}", held.stderr);
        let h: serde_json::Value = serde_json::from_str(&held.stdout).unwrap();
        assert_eq!(h["actuators"], snap["actuators"], "--hold={hold}");
        assert_eq!(h["fingers"], snap["fingers"], "--hold={hold}");
        let (a, b) = (
            tools::phi_extremes(&held.stdout),
            tools::phi_extremes(&closed.stdout),
        );
        assert!(a.stdout.contains("\"bounded\""), "{}", a.stdout);
        assert_eq!(a.stdout, b.stdout);
    }
    // --hold without given angles, an unknown name, an index past the actuators, a repeat.
    for bad in [
        format!("{base} --hold=0"),
        format!("{given} --hold=nope"),
        format!("{given} --hold=16"),
        format!("{given} --hold=0,0"),
    ] {
        let out = grasp(&bad);
        assert_eq!(out.code, 2, "{bad}: {}", out.stdout);
        assert!(out.stderr.contains("--hold"), "{}", out.stderr);
    }
}

#[test]
fn grasp_tool_refuses_bad_input_with_one_line_and_exit_2() {
    let t6 = "--torques=0.5,0.1,0.5,0.1,0.5,0.1";
    for bad in [
        format!("--object sphere:0.2 --p-g=0,0,-0.3 {t6}"),
        format!("--hand $H/missing.urdf --object sphere:0.2 --p-g=0,0,-0.3 {t6}"),
        format!("--hand $H/paper_hand.urdf --object cube:1 --p-g=0,0,-0.3 {t6}"),
        format!("--hand $H/paper_hand.urdf --object sphere:-1 --p-g=0,0,-0.3 {t6}"),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0 {t6}"),
        "--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.3 --torques=0.5".to_string(),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.3 {t6} --cone=round"),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.3 {t6} --edges=2"),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.3 {t6} --angles=0,0"),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0.1,0,-0.3 {t6} --angles=0,0,0,0,0,0"),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.3 {t6} --frobnicate"),
        format!("--hand $H/paper_hand.urdf --palm nowhere --object sphere:0.2 --p-g=0,0,-0.3 {t6}"),
        format!("--hand $H/paper_hand.urdf --object mesh:nothing.ply --p-g=0,0,-0.3 {t6}"),
        format!("--hand $H/paper_hand.urdf --object sphere:0.2 --p-g=0,0,-0.3 {t6} --tolerance=-1 --angles=0,0,0,0,0,0"),
    ] {
        let out = grasp(&bad);
        assert_eq!(out.code, 2, "{bad}: {out:?}");
        assert!(out.stdout.is_empty());
        assert_eq!(out.stderr.lines().count(), 1, "{bad}: {}", out.stderr);
        assert!(out.stderr.starts_with("grasp: "));
    }
}

#[test]
fn a_urdf_file_past_the_limit_is_refused_before_it_is_read() {
    let dir = tempdir();
    let path = dir.join("huge.urdf");
    // A sparse file: its size is past the limit, and nothing of it is written or read.
    std::fs::File::create(&path)
        .unwrap()
        .set_len(forceflow::limits::MAX_URDF_BYTES + 1)
        .unwrap();
    assert!(matches!(
        hand_from_urdf_file(&path, &UrdfOptions::default()),
        Err(Error::TooLarge { .. })
    ));
    // A mesh past its limit, named by a URDF, likewise.
    std::fs::File::create(dir.join("huge.stl"))
        .unwrap()
        .set_len(forceflow::limits::MAX_MESH_BYTES + 1)
        .unwrap();
    let text = r#"<robot name="r"><link name="palm"/><link name="a"><collision><geometry><mesh filename="huge.stl"/></geometry></collision></link><link name="b"/>
        <joint name="j0" type="revolute"><parent link="palm"/><child link="a"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        <joint name="t" type="fixed"><parent link="a"/><child link="b"/><origin xyz="0 0 0.1"/></joint></robot>"#;
    let opts = UrdfOptions {
        mesh_dir: Some(dir),
        ..Default::default()
    };
    assert!(matches!(hand_from_urdf(text, &opts), Err(Error::TooLarge { .. })));
}

#[test]
fn a_transmission_matrix_equals_the_equivalent_mimic_hand() {
    // The BH8-class hand's mimic actuators (spread across fingers 0 and 1, distal joints at
    // 0.84 / 2.44 of the proximal), and the same coupling written as a transmission matrix
    // (4 actuators x 8 joints): the same actuators, the same Phi on both solvers.
    let model = FrictionModel::inscribed(0.8, 8).unwrap();
    let mimic = bh8_state(Point3::new(0.0, 0.0, 0.1), &[0.0, 0.4, 0.4, 0.4], model);
    let joints = [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2), (2, 0), (2, 1)];
    let m = 0.84 / 2.44;
    #[rustfmt::skip]
    let t = forceflow::math::DMatrix::from_row_slice(4, 8, &[
        1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 1.0, m, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 1.0, m, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, m,
    ]);
    let mut matrix = mimic.clone();
    matrix.actuators = ActuatorCommand::from_matrix(&t, &joints, &[0.0, 0.4, 0.4, 0.4]).unwrap();
    assert_eq!(matrix.actuators, mimic.actuators);
    for method in [Method::Simplex, Method::Clarabel] {
        assert_eq!(
            Phi::new(&matrix).unwrap().extremes_with(method),
            Phi::new(&mimic).unwrap().extremes_with(method)
        );
    }
    // The spread held in position is the matrix without its row.
    let held = load("bh8_class.urdf").hand.with_held(0, 0.3).unwrap();
    let mut hold = mimic.clone();
    hold.hold_in_position(&held).unwrap();
    // A 2 x 3 matrix for 3 actuators and 2 joints is reported as rows x columns.
    let wrong = forceflow::math::DMatrix::from_element(2, 3, 1.0);
    let e = ActuatorCommand::from_matrix(&wrong, &[(0, 0), (0, 1)], &[0.1, 0.2, 0.3]).unwrap_err();
    assert!(matches!(
        e,
        forceflow::Error::ShapeMismatch {
            expected: (3, 2),
            got: (2, 3),
            ..
        }
    ));
    assert!(e.to_string().contains("expected 3 x 2, got 2 x 3"), "{e}");
    // A state of another hand is refused, and left as it was.
    let mut other = mimic.clone();
    other.fingers.pop();
    let before = other.clone();
    assert!(matches!(
        other.hold_in_position(&held),
        Err(forceflow::Error::DimensionMismatch {
            expected: 3,
            got: 2,
            ..
        })
    ));
    assert_eq!(other, before);
    let mut short = mimic.clone();
    short.fingers[1].joints.pop();
    assert!(short.hold_in_position(&held).is_err());
    let rows = t.clone().remove_row(0);
    let mut matrix3 = mimic.clone();
    matrix3.actuators = ActuatorCommand::from_matrix(&rows, &joints, &[0.4, 0.4, 0.4]).unwrap();
    assert_eq!(matrix3.actuators, hold.actuators);
    // Freeing the spread row can only enlarge Phi: every extreme moves outward or stays.
    let (PhiOutcome::Bounded(a), PhiOutcome::Bounded(b)) = (
        Phi::new(&mimic).unwrap().extremes(),
        Phi::new(&matrix3).unwrap().extremes(),
    ) else {
        panic!("both bounded")
    };
    for k in 0..6 {
        assert!(b.min[k].finite().unwrap() <= a.min[k].finite().unwrap() + 1e-9);
        assert!(b.max[k].finite().unwrap() >= a.max[k].finite().unwrap() - 1e-9);
    }
    assert!(matches!(
        ActuatorCommand::from_matrix(&forceflow::math::DMatrix::zeros(1, 8), &joints, &[0.1]),
        Err(Error::Coupling { .. })
    ));
    assert!(matches!(
        ActuatorCommand::from_matrix(&t, &joints[..4], &[0.1; 4]),
        Err(Error::ShapeMismatch { .. })
    ));
}

#[test]
fn a_long_chain_at_the_link_limit_is_read_without_overflowing_the_stack() {
    // MAX_URDF_LINKS links in one chain (fixed joints, then a revolute one): deep, but bounded.
    let n = forceflow::limits::MAX_URDF_LINKS;
    let mut t = String::from(r#"<robot name="r"><link name="palm"/>"#);
    for k in 1..n {
        t += &format!(r#"<link name="l{k}"/>"#);
        let parent = if k == 1 {
            "palm".to_string()
        } else {
            format!("l{}", k - 1)
        };
        let kind = if k == n - 2 { "revolute" } else { "fixed" };
        t += &format!(
            r#"<joint name="j{k}" type="{kind}"><parent link="{parent}"/><child link="l{k}"/><origin xyz="0 0 0.001"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>"#
        );
    }
    t += "</robot>";
    let h = std::thread::Builder::new()
        .stack_size(1 << 20)
        .spawn(move || hand_from_urdf(&t, &UrdfOptions::default()).map(|h| h.hand.fingers().len()))
        .unwrap()
        .join()
        .unwrap();
    assert_eq!(h.unwrap(), 1);
}

#[test]
fn coupling_ratios_past_the_bound_are_refused() {
    use forceflow::kinematics::{Actuator, MAX_RATIO};
    let d = |ratio, offset| Drive {
        finger: 0,
        joint: 1,
        ratio,
        offset,
    };
    assert!(Actuator::try_new(vec![Drive::direct(0, 0), d(MAX_RATIO, 0.0)]).is_ok());
    assert!(matches!(
        Actuator::try_new(vec![Drive::direct(0, 0), d(1e300, 0.0)]),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        Actuator::try_new(vec![Drive::direct(0, 0), d(1.0, -2e3)]),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        Actuator::try_new(vec![Drive::direct(0, 0), d(Real::NAN, 0.0)]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        Actuator::try_new(vec![Drive::direct(0, 0), Drive::direct(0, 0)]),
        Err(Error::Coupling { .. })
    ));
    assert!(matches!(Actuator::try_new(vec![]), Err(Error::Coupling { .. })));
    // Through URDF: a mimic multiplier of 1e300 is a typed error, not a crawl.
    let text = std::fs::read_to_string(data("bh8_class.urdf"))
        .unwrap()
        .replace("multiplier=\"1\"", "multiplier=\"1e300\"");
    assert!(matches!(
        hand_from_urdf(&text, &UrdfOptions::default()),
        Err(Error::OutOfRange { .. })
    ));
}

#[test]
fn joint_limits_past_the_bound_are_refused() {
    let j = Joint::try_new(Point3::origin(), Vector3::y()).unwrap();
    let tip = Point3::new(0.0, 0.0, -0.1);
    assert!(Finger::try_new(vec![j], tip, 0.01, vec![(-1e3, 1e3)]).is_ok());
    assert!(matches!(
        Finger::try_new(vec![j], tip, 0.01, vec![(-1e15, 0.0)]),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        Finger::try_new(vec![j], tip, 0.01, vec![(0.0, Real::INFINITY)]),
        Err(Error::OutOfRange { .. })
    ));
}

/// The paper hand with its capsules as parry solids (the general closing path).
fn paper_hand_as_solids() -> Hand {
    let h = paper::hand();
    let fingers = h
        .fingers()
        .iter()
        .map(|f| {
            let shapes = (0..f.links())
                .map(|k| {
                    let a = f.joints()[k].origin();
                    let b = f.joints().get(k + 1).map_or(f.tip(), |j| j.origin());
                    let mid = nalgebra::center(&a, &b);
                    // Capsules run along local z: turn z onto the segment.
                    let rot = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &(b - a))
                        .unwrap_or_else(|| {
                            nalgebra::UnitQuaternion::from_axis_angle(
                                &Vector3::x_axis(),
                                std::f64::consts::PI,
                            )
                        });
                    LinkShape::Solid(
                        LinkSolid::try_new(vec![LinkPart {
                            pose: Isometry3::from_parts(mid.coords.into(), rot),
                            primitive: Primitive::Capsule {
                                radius: paper::LINK_RADIUS,
                                half_length: 0.5 * (b - a).norm(),
                            },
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

#[test]
fn solid_links_close_like_the_analytic_capsules_on_convex_and_concave_objects() {
    // The general path (parry's clearance; solids of revolution tessellated, the mesh's hull as a
    // lower bound far from it) against the analytic closed forms of the paper hand.
    let solid = paper_hand_as_solids();
    let mut compared = 0;
    for (obj, tol) in [
        (paper::sphere(Point3::new(0.0, 0.0, -0.26)), 1e-9),
        (paper::sphere(Point3::new(0.03, -0.02, -0.24)), 1e-9),
        // The concave tsuzumi: its tessellation (256 x 64, chordal error 7.5e-5 rho) only seeds
        // the solid links' search; the true surface decides.
        (paper::tsuzumi(0.1, Point3::new(0.02, 0.04, -0.22)).unwrap(), 1e-9),
        (paper::tsuzumi(0.3, Point3::new(0.0, 0.0, -0.34)).unwrap(), 1e-9),
    ] {
        let opts = EnvelopOptions::default();
        let (Envelopment::Posture(a), Envelopment::Posture(b)) =
            (envelop(&paper::hand(), &obj, &opts), envelop(&solid, &obj, &opts))
        else {
            panic!("inside U_G on both paths")
        };
        for (qa, qb) in a.angles.iter().flatten().zip(b.angles.iter().flatten()) {
            assert!((qa - qb).abs() < tol, "{qa} vs {qb}");
        }
        // The same contacts, one per touching link, at the same points and normals.
        for (fa, fb) in a.contacts.iter().zip(&b.contacts) {
            assert_eq!(fa.len(), fb.len());
            for (ca, cb) in fa.iter().zip(fb) {
                assert_eq!(ca.link, cb.link);
                assert!(
                    (ca.point - cb.point).norm() < 1e-9,
                    "{} vs {}",
                    ca.point,
                    cb.point
                );
                assert!((ca.normal.into_inner() - cb.normal.into_inner()).norm() < 1e-8);
            }
        }
        compared += 1;
    }
    assert_eq!(compared, 4);
}

#[test]
fn grasp_tool_resolves_meshes_against_mesh_dir() {
    // The URDF in one directory, its package's mesh in another.
    let (urdf_dir, pkg) = (tempdir(), tempdir());
    std::fs::create_dir_all(pkg.join("meshes")).unwrap();
    write_cube_stl(&pkg.join("meshes/cube.stl"));
    let text = r#"<robot name="r"><link name="palm"/><link name="a"><collision><origin xyz="0 0 -0.05"/><geometry><mesh filename="package://pkg/meshes/cube.stl" scale="0.02 0.02 0.1"/></geometry></collision></link><link name="tip"/>
        <joint name="j0" type="revolute"><parent link="palm"/><child link="a"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint>
        <joint name="t" type="fixed"><parent link="a"/><child link="tip"/><origin xyz="0 0 -0.1"/></joint></robot>"#;
    let file = urdf_dir.join("hand.urdf");
    std::fs::write(&file, text).unwrap();
    let args = |extra: &[String]| {
        let mut a = vec![
            "--hand".to_string(),
            file.to_string_lossy().into_owned(),
            "--list".to_string(),
        ];
        a.extend_from_slice(extra);
        a
    };
    // Beside the URDF there is no mesh: a typed error, exit 2.
    let out = tools::grasp::grasp(&args(&[]));
    assert_eq!(out.code, 2, "{out:?}");
    assert!(out.stderr.contains("file not found"), "{}", out.stderr);
    let out = tools::grasp::grasp(&args(&[format!("--mesh-dir={}", pkg.to_string_lossy())]));
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("\"j0\""));
}

/// The per-actuator entry points a planner (and the Python package) calls:
/// `Hand::actuator_angles` inverts `Hand::joint_angles` (mimic ratios included), and
/// `GraspState::for_hand` builds the state the explicit constructors build, holding the held
/// actuators; wrong counts are errors.
#[test]
fn per_actuator_angles_and_states_match_the_explicit_forms() {
    let h = load("bh8_class.urdf");
    let q = [0.1, 0.7, -0.2, 1.1];
    let joints = h.hand.joint_angles(&q).unwrap();
    // The mimic followers: 0.84 / 2.44 of their leaders.
    assert!((joints[0][2] - 0.84 / 2.44 * 0.7).abs() < 1e-15);
    let back = h.hand.actuator_angles(&joints).unwrap();
    for (a, b) in back.iter().zip(q) {
        assert!((a - b).abs() < 1e-15, "{back:?}");
    }
    assert!(matches!(
        h.hand.actuator_angles(&joints[..2]),
        Err(Error::DimensionMismatch { .. })
    ));
    let paper_q: Vec<Real> = (0..6).map(|k| 0.1 * k as Real).collect();
    let paper_joints = paper::hand().joint_angles(&paper_q).unwrap();
    assert_eq!(paper_joints[1], vec![0.2, 0.30000000000000004]);
    assert_eq!(paper::hand().actuator_angles(&paper_joints).unwrap(), paper_q);

    let cone = FrictionModel::inscribed(0.3, 8).unwrap();
    let p_g = Point3::new(0.0, 0.005, 0.115);
    let torques = [0.0, 0.3, 0.25, 0.35];
    let (held, obj, p) = bh8_posture(p_g);
    let mut explicit = bh8_state(p_g, &torques, cone);
    explicit.hold_in_position(&held).unwrap();
    let mine = GraspState::for_hand(
        &held,
        p.clone(),
        &torques,
        cone,
        obj.weight(),
        obj.center_of_gravity(),
    )
    .unwrap();
    assert_eq!(mine, explicit);
    // The held spread has no torque row: 3 actuators remain.
    assert_eq!(mine.actuators.len(), 3);
    assert!(matches!(
        GraspState::for_hand(
            &held,
            p,
            &torques[..3],
            cone,
            obj.weight(),
            obj.center_of_gravity()
        ),
        Err(Error::DimensionMismatch {
            expected: 4,
            got: 3,
            ..
        })
    ));
    // The paper hand: the per-joint form, finger by finger.
    let sphere = paper::sphere(Point3::new(0.02, 0.04, -0.25));
    let Envelopment::Posture(pp) = envelop(&paper::hand(), &sphere, &EnvelopOptions::default()) else {
        panic!("the paper sphere is enveloped")
    };
    let flat: Vec<Real> = paper::torques().concat();
    let a = GraspState::for_hand(
        &paper::hand(),
        pp.clone(),
        &flat,
        paper::friction(),
        sphere.weight(),
        sphere.center_of_gravity(),
    )
    .unwrap();
    let b = GraspState::from_posture(
        pp,
        &paper::torques(),
        paper::friction(),
        sphere.weight(),
        sphere.center_of_gravity(),
    );
    assert_eq!(a, b);
}

/// At given angles an object through the palm plane is `Error::CrossesPalm` with its depth
/// (the palm at z = 0 facing -z: a 5 cm sphere centred 2 cm below reaches 3 cm past it).
#[test]
fn an_object_through_the_palm_at_given_angles_is_crosses_palm() {
    let hand = paper::hand();
    let obj = Object::try_new(
        Shape::sphere(0.05).unwrap(),
        Isometry3::translation(0.0, 0.0, -0.02),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .unwrap();
    let q = hand.joint_angles(&[0.0; 6]).unwrap();
    match posture_at(&hand, &obj, &q, &ContactOptions::default()) {
        Err(Error::CrossesPalm { depth, tolerance }) => {
            assert!((depth - 0.03).abs() < 1e-12, "{depth}");
            assert!((tolerance - 5e-5).abs() < 1e-15, "{tolerance}");
        }
        other => panic!("{other:?}"),
    }
}

/// A link across a tsuzumi's rim at given angles (a tilted pose a planner gave): the rim
/// contact (s = -h, rho = R, where the lateral surface meets the end cap) is listed, not
/// dropped because the cap's minimum was not found on the cap's side. Finger 2's link 0
/// overlaps the rim by about 2 um, within the default tolerance (0.36 mm).
#[test]
fn a_link_on_a_tilted_tsuzumi_rim_keeps_its_contact() {
    let h = load("paper_hand.urdf");
    let pose = Isometry3::from_parts(
        Vector3::new(0.06208931067718054, 0.11354405539987614, -0.29091537865636635).into(),
        Rotation3::from_euler_angles(0.5742797060183138, 1.005547625327995, -0.224394839123207),
    );
    let shape = Shape::tsuzumi(0.05, paper::R, paper::TSUZUMI_HALF_LENGTH).unwrap();
    let obj = Object::try_new(shape, pose, -Vector3::z()).unwrap();
    let q = [
        0.34513277716146323,
        0.19765630396165787,
        0.44232226615190456,
        0.9033590648563398,
        -0.14495280847784706,
        0.9963899170600522,
    ];
    let angles = h.hand.joint_angles(&q).unwrap();
    let post = posture_at(&h.hand, &obj, &angles, &ContactOptions::default()).unwrap();
    let rim: Vec<_> = post.contacts[2]
        .iter()
        .map(|c| {
            let local = pose.inverse_transform_point(&c.point);
            (c.link, local.y, local.x.hypot(local.z))
        })
        .collect();
    assert!(
        rim.iter().any(|&(link, s, rho)| link == 0
            && (s + paper::TSUZUMI_HALF_LENGTH).abs() < 1e-9
            && (rho - paper::R).abs() < 1e-9),
        "{rim:?}"
    );
    // Every contact of the finger lies on the solid's surface (the rim circle here).
    for &(_, s, rho) in &rim {
        assert!(
            (s + paper::TSUZUMI_HALF_LENGTH).abs() < 1e-9 && (rho - paper::R).abs() < 1e-9,
            "{rim:?}"
        );
    }
}

/// The example of a tool's `--help`, as arguments (the tool's name dropped, lines joined).
fn help_example(usage: &str) -> Vec<String> {
    let ex = usage.split("example:").nth(1).expect("an example");
    ex.replace("\\\n", " ")
        .split_whitespace()
        .skip(1)
        .map(str::to_string)
        .collect()
}

#[test]
fn every_tool_answers_help_and_its_example_runs() {
    let help = ["--help".to_string()];
    let outs = [
        tools::grasp::grasp(&help),
        tools::diagram::diagram(&help),
        tools::posture(&help),
        tools::paper_figures(&help),
        tools::phi_extremes_tool(&help),
        tools::phi_projection_tool(&help),
    ];
    for (o, u) in outs.iter().zip([
        tools::usage::GRASP,
        tools::usage::DIAGRAM,
        tools::usage::POSTURE,
        tools::usage::PAPER_FIGURES,
        tools::usage::PHI_EXTREMES,
        tools::usage::PHI_PROJECTION,
    ]) {
        assert_eq!(
            (o.code, o.stdout.trim_end(), o.stderr.as_str()),
            (0, u.trim_end(), "")
        );
        assert!(u.contains("usage:") && u.contains("example:"), "{u}");
    }
    for u in [tools::usage::STRESS, tools::usage::BENCH_REPORT] {
        assert!(u.contains("usage:") && u.contains("example:"), "{u}");
    }
    // Each example does what it says: a posture, a diagram with flow cells, Phi's extremes.
    let g = tools::grasp::grasp(&help_example(tools::usage::GRASP));
    assert_eq!(g.code, 0, "{}", g.stderr);
    assert!(g.stdout.contains("\"fingers\""));
    let p = tools::posture(&help_example(tools::usage::POSTURE));
    assert_eq!(p.code, 0, "{}", p.stderr);
    let mut d_args = help_example(tools::usage::DIAGRAM);
    d_args.retain(|a| !a.starts_with("--svg"));
    // One line by default; the document with --json, or in --out's file.
    let line = tools::diagram::diagram(&d_args);
    assert_eq!((line.code, line.stderr.as_str()), (0, ""));
    assert_eq!(line.stdout.lines().count(), 1, "{}", line.stdout);
    let d = tools::diagram::diagram(&[d_args.clone(), vec!["--json".into()]].concat());
    assert_eq!((d.code, d.stderr.as_str()), (0, ""));
    let dj: serde_json::Value = serde_json::from_str(&d.stdout).unwrap();
    assert!(dj["counts"]["flow"].as_u64().unwrap() > 0, "{}", dj["counts"]);
    let flow = dj["counts"]["flow"].as_u64().unwrap();
    assert!(
        line.stdout.starts_with("diagram: 400 cells: ") && line.stdout.contains(&format!("flow {flow}")),
        "{}",
        line.stdout
    );
    let file = std::env::temp_dir().join(format!("forceflow-out-{}.json", std::process::id()));
    let o = tools::diagram::diagram(&[d_args.clone(), vec![format!("--out={}", file.display())]].concat());
    assert_eq!((o.code, &o.stdout), (0, &line.stdout));
    let written: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let _ = std::fs::remove_file(&file);
    assert_eq!(written, dj);
    // One object grammar: posture takes sphere:R and tsuzumi:r,R,h like grasp and diagram (a
    // bare sphere is the paper's, R = 0.2 m; tsuzumi:r has the paper's R and h).
    let at = "--p-g=0.02,0.04,-0.22".to_string();
    let post = |o: &str| tools::posture(&["--object".to_string(), o.to_string(), at.clone()]);
    assert_eq!(post("sphere").stdout, post("sphere:0.2").stdout);
    assert_eq!(post("tsuzumi:0.1").stdout, post("tsuzumi:0.1,0.2,0.3").stdout);
    assert_ne!(post("tsuzumi:0.1").stdout, post("tsuzumi:0.1,0.2,0.25").stdout);
    assert_eq!(post("cylinder:0.1").code, 2);
    let bogus = tools::posture(&["--bogus".to_string()]);
    assert!(
        bogus.code == 2 && bogus.stderr.contains("unknown argument"),
        "{}",
        bogus.stderr
    );
    // A snapshot file as the argument is the same as on standard input.
    let file = "examples/data/paper_sphere.json";
    let text = std::fs::read_to_string(file).unwrap();
    let e = tools::phi_extremes_tool(&help_example(tools::usage::PHI_EXTREMES));
    assert_eq!((e.code, &e.stdout), (0, &tools::phi_extremes(&text).stdout));
    let axes = ["--axes".to_string(), "fx,fz".to_string()];
    let pr = tools::phi_projection_tool(&help_example(tools::usage::PHI_PROJECTION));
    assert_eq!(
        (pr.code, &pr.stdout),
        (0, &tools::phi_projection(&axes, &text).stdout)
    );
    let missing = tools::phi_extremes_tool(&["no/such.json".to_string()]);
    assert!(
        missing.code == 2 && missing.stderr.contains("no/such.json"),
        "{}",
        missing.stderr
    );
    let two = tools::phi_extremes_tool(&[file.to_string(), file.to_string()]);
    assert_eq!(two.code, 2);
    // A reversed --range is refused; a grid wholly outside U_G says so on stderr.
    let mut reversed = d_args.clone();
    for a in &mut reversed {
        if a.starts_with("--range=") {
            *a = "--range=0.12,-0.12,-0.12,0.12".into();
        }
    }
    let r = tools::diagram::diagram(&reversed);
    assert!(r.code == 2 && r.stderr.contains("U0 < U1"), "{}", r.stderr);
    let mut flipped = d_args.clone();
    flipped.push("--palm-normal=0,0,-1".into());
    let f = tools::diagram::diagram(&flipped);
    assert_eq!(f.code, 0, "{}", f.stderr);
    assert!(
        f.stderr.contains("every cell is outside U_G (reaches_palm)") && f.stderr.contains("--palm-normal"),
        "{}",
        f.stderr
    );
}

/// The tools' command lines (lexopt, examples/common/cli.rs): both value forms, a value that
/// starts with `-`, `--` before a positional argument, and the shared refusals, each one line.
#[test]
fn the_tools_parse_their_command_lines_one_way() {
    use tools::cli::{parse, Spec};
    let spec = Spec {
        valued: &["--p-g", "--package"],
        switches: &["--list"],
        repeatable: &["--package"],
        positional: 1,
    };
    let s = |v: &[&str]| v.iter().map(|a| a.to_string()).collect::<Vec<_>>();
    let a = parse(
        &s(&[
            "--p-g",
            "-0.1,0,0",
            "--list",
            "--package=a=/x",
            "--package",
            "b=/y",
            "snap.json",
        ]),
        &spec,
    )
    .unwrap();
    assert_eq!(
        a.args,
        ["--p-g=-0.1,0,0", "--list", "--package=a=/x", "--package=b=/y"]
    );
    assert_eq!(a.positional, ["snap.json"]);
    let b = parse(&s(&["--p-g=-0.1,0,0", "--", "--list"]), &spec).unwrap();
    assert_eq!((b.args, b.positional), (s(&["--p-g=-0.1,0,0"]), s(&["--list"])));
    for (args, said) in [
        (&["--p-g=1", "--p-g=2"][..], "--p-g is given twice"),
        (&["--list=yes"][..], "--list takes no value"),
        (&["--p-g"][..], "--p-g needs a value"),
        (&["--bogus=1"][..], "unknown argument \"--bogus=1\""),
        (&["-x"][..], "unknown argument \"-x\""),
        (&["a", "b"][..], "unknown argument \"b\""),
    ] {
        assert_eq!(parse(&s(args), &spec).err().as_deref(), Some(said), "{args:?}");
    }
    // Through a tool: grasp refuses a switch with a value before it reads any file.
    let g = tools::grasp::grasp(&s(&["--list=1", "--hand", "/nonexistent.urdf"]));
    assert_eq!((g.code, g.stderr.trim_end()), (2, "grasp: --list takes no value"));
}
