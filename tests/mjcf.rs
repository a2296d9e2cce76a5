//! Hands from MJCF: the paper hand written in MJCF reads back as its URDF twin, each
//! orientation form places a body alike, and what is not read is refused by name.
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment};
use forceflow::grasp::{Command, GraspState};
use forceflow::mjcf::{hand_from_mjcf, hand_from_mjcf_file};
use forceflow::urdf::{hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::Phi;
use forceflow::{paper, Error};

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/mjcf")
        .join(name)
}

#[test]
fn the_paper_hand_in_mjcf_is_its_urdf_twin() {
    let minus_z = UrdfOptions {
        palm_normal: Some(forceflow::math::Vector3::new(0.0, 0.0, -1.0)),
        ..Default::default()
    };
    let m = hand_from_mjcf_file(data("paper_hand.xml"), &minus_z).unwrap();
    let u = hand_from_urdf_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/paper_hand.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(m.hand.palm_point(), u.hand.palm_point());
    assert_eq!(m.hand.palm_normal(), u.hand.palm_normal());
    assert!(
        m.hand.palm_solid().is_none(),
        "the floor, the object and visual geoms are not the hand"
    );
    assert_eq!(m.fingers, u.fingers);
    assert_eq!(m.actuators, u.actuators);
    for (a, b) in m.hand.fingers().iter().zip(u.hand.fingers()) {
        assert_eq!(a.limits(), b.limits());
        for k in 0..a.links() {
            assert_eq!(a.link_shape(k), b.link_shape(k), "link {k}");
        }
        for (ja, jb) in a.joints().iter().zip(b.joints()) {
            assert!(
                (ja.origin() - jb.origin()).norm() < 1e-15
                    && (ja.axis().into_inner() - jb.axis().into_inner()).norm() < 1e-15
            );
        }
        assert!((a.tip() - b.tip()).norm() < 1e-15);
    }
    // The same closing and the same Phi as the code-built paper hand on the tsuzumi.
    let obj = paper::tsuzumi(0.1, forceflow::math::Point3::new(0.02, 0.04, -0.22)).unwrap();
    let post = |h: &forceflow::kinematics::Hand| match envelop(h, &obj, &EnvelopOptions::default()) {
        Envelopment::Posture(p) => p,
        o => panic!("{o:?}"),
    };
    let (pm, pp) = (post(&m.hand), post(&paper::hand()));
    for (a, b) in pm.angles.concat().iter().zip(pp.angles.concat()) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let state = |h: &forceflow::kinematics::Hand, p| {
        GraspState::from_command(
            p,
            h,
            &Command::Joints(paper::torques()),
            paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
        .unwrap()
    };
    let (em, ep) = (
        Phi::new(&state(&m.hand, pm)).unwrap().extremes(),
        Phi::new(&state(&paper::hand(), pp)).unwrap().extremes(),
    );
    let (forceflow::wrench::PhiOutcome::Bounded(a), forceflow::wrench::PhiOutcome::Bounded(b)) = (em, ep)
    else {
        panic!()
    };
    for k in 0..6 {
        for (x, y) in [
            (a.min[k].finite().unwrap(), b.min[k].finite().unwrap()),
            (a.max[k].finite().unwrap(), b.max[k].finite().unwrap()),
        ] {
            assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "axis {k}: {x} vs {y}");
        }
    }
}

#[test]
fn every_orientation_form_places_a_body_alike() {
    let h = hand_from_mjcf_file(data("orientations.xml"), &UrdfOptions::default()).unwrap();
    assert_eq!(h.hand.fingers().len(), 5);
    for (i, f) in h.hand.fingers().iter().enumerate() {
        let j = &f.joints()[0];
        // Joint axis +y turned +90 degrees about x: +z; the link (local -z) along +y.
        assert!(
            (j.axis().into_inner() - forceflow::math::Vector3::z()).norm() < 1e-12,
            "finger {i}: {:?}",
            j.axis()
        );
        assert!((j.origin().x - 0.1 * (i + 1) as f64).abs() < 1e-15);
        let along = f.tip() - j.origin();
        assert!(
            (along - forceflow::math::Vector3::new(0.0, 0.1, 0.0)).norm() < 1e-12,
            "finger {i}: {along:?}"
        );
        // Degrees, MJCF's default unit.
        let (lo, hi) = f.limits()[0];
        assert!(
            (lo + std::f64::consts::FRAC_PI_4).abs() < 1e-15
                && (hi - std::f64::consts::FRAC_PI_2).abs() < 1e-15
        );
    }
}

#[test]
fn actuators_come_in_the_file_s_order_and_couplings_as_mimics() {
    let text = std::fs::read_to_string(data("paper_hand.xml")).unwrap();
    // The actuators listed distal first, and f2_j1 following f2_j0 at 0.5.
    let reordered = text
        .replace(
            "<motor joint=\"f0_j0\"/>\n    <motor joint=\"f0_j1\"/>",
            "<motor joint=\"f0_j1\"/>\n    <motor joint=\"f0_j0\"/>",
        )
        .replace("<motor joint=\"f2_j1\"/>", "")
        .replace("<actuator>", "<equality><joint joint1=\"f2_j1\" joint2=\"f2_j0\" polycoef=\"0 0.5 0 0 0\"/></equality>\n  <actuator>");
    let h = hand_from_mjcf(&reordered, &UrdfOptions::default()).unwrap();
    let names: Vec<&str> = h.actuators.iter().map(|a| a[0].as_str()).collect();
    assert_eq!(names, ["f0_j1", "f0_j0", "f1_j0", "f1_j1", "f2_j0"]);
    assert_eq!(h.actuators[4], ["f2_j0", "f2_j1"]);
    let d = h.hand.actuators()[4].drives().to_vec();
    assert_eq!((d[1].finger, d[1].joint, d[1].ratio), (2, 1, 0.5));
}

#[test]
fn what_is_not_read_is_refused_by_name() {
    let base = std::fs::read_to_string(data("paper_hand.xml")).unwrap();
    let cases: [(&str, &str, &str); 9] = [
        (
            "<motor joint=\"f0_j0\"/>",
            "<motor tendon=\"t\"/>",
            "no fixed tendon named \"t\"",
        ),
        ("<compiler angle=\"radian\"/>", "<compiler angle=\"radian\"/><include file=\"x.xml\"/>", "x.xml"),
        ("<actuator>", "<tendon><spatial name=\"sp\" range=\"0 1\"/></tendon><actuator>", "sp"),
        ("<actuator>", "<tendon><fixed name=\"tight\" range=\"0.5 0.6\"><joint joint=\"f0_j0\" coef=\"0.1\"/></fixed></tendon><actuator>", "tight"),
        ("<joint name=\"f0_j0\" axis=\"0 1 0\"/>", "<joint name=\"f0_j0\" type=\"slide\" axis=\"0 1 0\"/>", "f0_j0"),
        ("<geom fromto=\"0 0 0 0 0 -0.4\"/>\n        <geom class=\"visual\"/>", "<geom type=\"mesh\" mesh=\"m\"/>", "mesh"),
        ("<motor joint=\"f0_j0\"/>", "<motor joint=\"f0_j0\" gear=\"0\"/>", "gear 0"),
        ("<motor joint=\"f0_j0\"/>", "<motor joint=\"nope\"/>", "nope"),
        ("<actuator>", "<equality><joint joint1=\"f2_j1\" joint2=\"f2_j0\" polycoef=\"0 1 0.3 0 0\"/></equality><actuator>", "not linear"),
    ];
    for (from, to, named) in cases {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from}");
        let e = hand_from_mjcf(&text, &UrdfOptions::default()).unwrap_err();
        assert!(e.to_string().contains(named), "{named}: {e}");
        assert!(
            matches!(e, Error::Mjcf { .. } | Error::UnsupportedJoint { .. }),
            "{e:?}"
        );
    }
    assert!(matches!(
        hand_from_mjcf("<robot/>", &UrdfOptions::default()),
        Err(Error::Mjcf { .. })
    ));
    assert!(matches!(
        hand_from_mjcf("<mujoco", &UrdfOptions::default()),
        Err(Error::Mjcf { .. })
    ));
}

#[path = "../examples/common/mod.rs"]
mod tools;

#[test]
fn the_tools_take_an_mjcf_hand_file() {
    let grasp = |hand: &str, extra: &[&str]| {
        let mut a: Vec<String> = vec![
            format!("--hand={hand}"),
            "--object=tsuzumi:0.1".into(),
            "--p-g=0.02,0.04,-0.22".into(),
            "--torques=0.5,0.1,0.5,0.1,0.5,0.1".into(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        let out = tools::grasp::grasp(&a);
        assert_eq!(out.code, 0, "{}", out.stderr);
        serde_json::from_str::<serde_json::Value>(&out.stdout).unwrap()
    };
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/paper_hand.urdf");
    let u = grasp(&urdf.display().to_string(), &[]);
    let m = grasp(
        &data("paper_hand.xml").display().to_string(),
        &["--palm-normal=0,0,-1"],
    );
    assert_eq!(u["posture"]["actuator_names"], m["posture"]["actuator_names"]);
    let (uf, mf) = (u["fingers"].as_array().unwrap(), m["fingers"].as_array().unwrap());
    assert_eq!(uf.len(), mf.len());
    for (a, b) in uf.iter().zip(mf) {
        assert_eq!(
            a["contacts"].as_array().unwrap().len(),
            b["contacts"].as_array().unwrap().len()
        );
        for (ca, cb) in a["contacts"]
            .as_array()
            .unwrap()
            .iter()
            .zip(b["contacts"].as_array().unwrap())
        {
            for k in 0..3 {
                let (x, y) = (ca["point"][k].as_f64().unwrap(), cb["point"][k].as_f64().unwrap());
                assert!((x - y).abs() < 1e-9, "{x} vs {y}");
            }
        }
    }
}

#[test]
fn included_files_read_as_the_file_they_were_split_from() {
    let whole = hand_from_mjcf_file(data("paper_hand.xml"), &UrdfOptions::default()).unwrap();
    let split = hand_from_mjcf_file(data("included.xml"), &UrdfOptions::default()).unwrap();
    assert_eq!(split.hand, whole.hand);
    assert_eq!(split.fingers, whole.fingers);
    assert_eq!(split.actuators, whole.actuators);
    // From text, includes need a directory: the mesh directory, else a typed refusal.
    let text = std::fs::read_to_string(data("included.xml")).unwrap();
    let e = hand_from_mjcf(&text, &UrdfOptions::default()).unwrap_err();
    assert!(
        matches!(e, Error::Mjcf { .. }) && e.to_string().contains("parts/defaults.xml"),
        "{e}"
    );
    let in_dir = UrdfOptions {
        mesh_dir: Some(data("")),
        ..Default::default()
    };
    assert_eq!(hand_from_mjcf(&text, &in_dir).unwrap().hand, whole.hand);
}

#[test]
fn includes_stay_inside_their_directory_and_end() {
    let dir = std::env::temp_dir().join(format!("forceflow-mjcf-include-{}", std::process::id()));
    let sub = dir.join("hand");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(dir.join("secret.xml"), "<mujoco/>").unwrap();
    std::fs::write(
        sub.join("loop.xml"),
        "<mujoco><include file=\"loop.xml\"/></mujoco>",
    )
    .unwrap();
    std::fs::write(sub.join("a.xml"), "<mujoco><include file=\"b.xml\"/></mujoco>").unwrap();
    std::fs::write(sub.join("b.xml"), "<mujoco><include file=\"a.xml\"/></mujoco>").unwrap();
    let main = |inc: &str| {
        let p = sub.join("main.xml");
        std::fs::write(
            &p,
            format!("<mujoco><include file=\"{inc}\"/><worldbody><body name=\"palm\"/></worldbody></mujoco>"),
        )
        .unwrap();
        hand_from_mjcf_file(&p, &UrdfOptions::default()).unwrap_err()
    };
    for (inc, why) in [
        ("../secret.xml", "leaves the directory"),
        ("/etc/hostname", "leaves the directory"),
        ("loop.xml", "includes itself"),
        ("a.xml", "includes itself"),
        ("missing.xml", "missing.xml"),
    ] {
        let e = main(inc);
        assert!(e.to_string().contains(why), "{inc}: {e}");
    }
    // Allowed when the caller allows the parent: the include then reads (and the hand is
    // empty of fingers, a typed error of its own).
    let p = sub.join("main.xml");
    std::fs::write(
        &p,
        "<mujoco><include file=\"../secret.xml\"/><worldbody><body name=\"palm\"/></worldbody></mujoco>",
    )
    .unwrap();
    let wide = UrdfOptions {
        mesh_dir: Some(dir.clone()),
        ..Default::default()
    };
    let e = hand_from_mjcf_file(&p, &wide).unwrap_err();
    assert!(!e.to_string().contains("leaves the directory"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fixed_tendons_read_as_ranges_ties_and_bands() {
    let minus_z = UrdfOptions {
        palm_normal: Some(forceflow::math::Vector3::new(0.0, 0.0, -1.0)),
        ..Default::default()
    };
    let h = hand_from_mjcf_file(data("tendons.xml"), &minus_z).unwrap();
    // The wrist (above the palm) and its tendon and actuator are not the hand's; the passive
    // a_j1 is an actuator of its own, after the file's.
    let names: Vec<&str> = h.actuators.iter().map(|a| a[0].as_str()).collect();
    assert_eq!(names, ["a_j0", "b_j0", "b_j1", "a_j1"]);
    // Torque ranges: a_j0's forcerange; b_j0's is not force-limited; none for the rest.
    assert_eq!(h.torque_ranges, [Some((-0.5, 0.6)), None, None, None]);
    let f = &h.hand.fingers()[0];
    // "stop": 0.02 q in [-0.01, 0.03].
    assert_eq!(f.limits()[0], (-0.5, 1.5));
    assert_eq!(
        f.limits()[1],
        (-std::f64::consts::FRAC_PI_4, std::f64::consts::PI)
    );
    let t: Vec<&str> = h.hand.tendons().iter().map(|t| t.name()).collect();
    assert_eq!(t, ["tie", "band"], "\"wide\" never binds, \"stop\" is a range");
    let tie = &h.hand.tendons()[0];
    let (fj, lj, ratio, offset) = tie.taut_follower().unwrap();
    // 0.01 q1 - 0.012 q0 = -0.001 (the closing turns q0 up, the tendon goes taut below).
    assert_eq!((fj, lj), (1, 0));
    assert!(
        (ratio - 1.2).abs() < 1e-15 && (offset + 0.1).abs() < 1e-15,
        "{ratio} {offset}"
    );
    assert!(h.hand.tendons()[1].taut_follower().is_none());

    // A closing: a_j1 follows a_j0 on the tie (within its limits), b_j1 stays in its band.
    let obj = forceflow::geometry::Object::try_new(
        forceflow::geometry::Shape::sphere(0.12).unwrap(),
        forceflow::math::Isometry3::translation(0.0, 0.0, -0.45),
        -forceflow::math::Vector3::z(),
    )
    .unwrap();
    let options = EnvelopOptions {
        tip_contacts: true,
        ..Default::default()
    };
    let Envelopment::Posture(p) = envelop(&h.hand, &obj, &options) else {
        panic!("{:?}", envelop(&h.hand, &obj, &options))
    };
    let (qa, qb) = (&p.angles[0], &p.angles[1]);
    let tied = (1.2 * qa[0] - 0.1).clamp(f.limits()[1].0, f.limits()[1].1);
    assert!((qa[1] - tied).abs() < 1e-12, "{qa:?}");
    assert!(qa[1] > f.limits()[1].0, "the tie is taut here: {qa:?}");
    let band = 0.01 * qb[1] - 0.01 * qb[0];
    assert!(band.abs() <= 0.003 + 1e-12, "{qb:?}");
    // The state lists the tie taut at its lower limit, with the file's coefficients.
    let torques = [0.3, 0.3, 0.1, 0.0];
    let s = GraspState::for_hand(
        &h.hand,
        p,
        &torques,
        forceflow::friction::FrictionModel::inscribed(0.5, 8).unwrap(),
        obj.weight(),
        obj.center_of_gravity(),
    )
    .unwrap();
    let taut = &s.taut_tendons;
    assert!(taut.iter().any(|t| t.name == "tie"
        && t.limit == forceflow::grasp::Limit::Lower
        && t.terms == [(1, 0.01), (0, -0.012)]));
}

#[test]
fn a_mesh_geom_sits_where_the_file_places_it() {
    use forceflow::kinematics::{LinkShape, Primitive};
    use forceflow::math::{Isometry3, Point3, Vector3};
    use nalgebra::{Translation3, UnitQuaternion};
    let h = hand_from_mjcf_file(data("mesh_hand.xml"), &UrdfOptions::default()).unwrap();
    let f = &h.hand.fingers()[0];
    let LinkShape::Solid(s) = f.link_shape(0) else {
        panic!("{:?}", f.link_shape(0))
    };
    // One part: the visual mesh dropped out.
    assert_eq!(s.parts().len(), 1);
    let part = &s.parts()[0];
    let verts: Vec<Point3> = match &part.primitive {
        Primitive::TriMesh { vertices, .. } => vertices.clone(),
        Primitive::ConvexHull { points } => points.clone(),
        p => panic!("{p:?}"),
    };
    // The file's vertices, scaled (1.5, 1, 0.8), by the geom's pos and euler (xyz, moving
    // axes) in the body (pos, euler 0.1 about x) in the palm.
    let euler = |a: f64, b: f64, c: f64| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), a)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), b)
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), c)
    };
    let body = Isometry3::from_parts(Translation3::new(0.01, 0.0, 0.04), euler(0.1, 0.0, 0.0));
    let geom = Isometry3::from_parts(Translation3::new(0.002, 0.001, 0.003), euler(0.0, 0.2, 0.3));
    let file = [
        [0.0, -0.01, 0.0],
        [0.015, -0.01, 0.0],
        [0.0, -0.01, 0.045],
        [0.0, 0.01, 0.0],
        [0.015, 0.01, 0.0],
        [0.0, 0.01, 0.045],
    ];
    for v in file {
        let expect = body * geom * Point3::new(1.5 * v[0], v[1], 0.8 * v[2]);
        let nearest = verts
            .iter()
            .map(|p| (part.pose * p - expect).norm())
            .fold(f64::INFINITY, f64::min);
        // Mesh files hold single precision: a 5 cm part to 3e-9 m.
        assert!(nearest < 4.0 * f64::from(f32::EPSILON) * 0.05, "{v:?}: {nearest}");
    }
    // From text, meshes need a directory.
    let text = std::fs::read_to_string(data("mesh_hand.xml")).unwrap();
    let e = hand_from_mjcf(&text, &UrdfOptions::default()).unwrap_err();
    assert!(e.to_string().contains("without a directory"), "{e}");
    // A meshdir that climbs out of the file's directory is refused.
    let climbing = text.replace("meshdir=\"meshes\"", "meshdir=\"../meshes\"");
    let in_dir = UrdfOptions {
        mesh_dir: Some(data("")),
        ..Default::default()
    };
    let e = hand_from_mjcf(&climbing, &in_dir).unwrap_err();
    assert!(e.to_string().contains("leaves the directory"), "{e}");
}

#[test]
fn the_bh8_class_hand_in_mjcf_is_its_urdf_twin() {
    use forceflow::kinematics::LinkShape;
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let m = hand_from_mjcf_file(data("bh8_class.xml"), &UrdfOptions::default()).unwrap();
    let u = hand_from_urdf_file(
        root.join("examples/data/hands/bh8_class.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(m.fingers, u.fingers);
    assert_eq!(m.actuators, u.actuators);
    assert_eq!(m.hand.actuators(), u.hand.actuators());
    // The URDF reader's hand frame is the root link's (the base), the MJCF reader's the palm
    // body's, 0.0252 m above it: the twin is the URDF hand moved down by that.
    let mut u = u;
    u.hand = u
        .hand
        .transformed(&forceflow::math::Isometry3::translation(0.0, 0.0, -0.0252));
    assert!((m.hand.palm_point() - u.hand.palm_point()).norm() < 1e-15);
    assert_eq!(m.hand.palm_normal(), u.hand.palm_normal());
    // Frames agree to rounding (the rpy and the euler angles compose through different paths).
    let near = |a: &forceflow::math::Isometry3, b: &forceflow::math::Isometry3| {
        (a.translation.vector - b.translation.vector).norm() < 1e-15
            && (a.rotation.to_rotation_matrix().matrix() - b.rotation.to_rotation_matrix().matrix()).norm()
                < 1e-15
    };
    let parts = |s: &LinkShape| match s {
        LinkShape::Solid(s) => s.parts().to_vec(),
        o => panic!("{o:?}"),
    };
    for (a, b) in m.hand.fingers().iter().zip(u.hand.fingers()) {
        assert_eq!(a.limits(), b.limits());
        for (ja, jb) in a.joints().iter().zip(b.joints()) {
            assert!(
                (ja.origin() - jb.origin()).norm() < 1e-15,
                "{:?} vs {:?}",
                ja.origin(),
                jb.origin()
            );
            assert!((ja.axis().into_inner() - jb.axis().into_inner()).norm() < 1e-15);
        }
        assert!((a.tip() - b.tip()).norm() < 1e-15);
        for k in 0..a.links() {
            let (pa, pb) = (parts(a.link_shape(k)), parts(b.link_shape(k)));
            assert_eq!(pa.len(), pb.len());
            for (x, y) in pa.iter().zip(&pb) {
                assert_eq!(x.primitive, y.primitive);
                assert!(near(&x.pose, &y.pose), "link {k}: {:?} vs {:?}", x.pose, y.pose);
            }
        }
    }
    // The palm: the base cylinder and the third finger's fixed knuckle, in both.
    let (pa, pb) = (
        m.hand.palm_solid().unwrap().parts(),
        u.hand.palm_solid().unwrap().parts(),
    );
    assert_eq!(pa.len(), 2);
    assert_eq!(pa.len(), pb.len());
    for (x, y) in pa.iter().zip(pb) {
        assert_eq!(x.primitive, y.primitive);
        assert!(near(&x.pose, &y.pose));
    }
    // The README's BH8 command at one grid point: the same closing and the same Phi.
    let obj = forceflow::geometry::Object::try_new(
        forceflow::geometry::Shape::sphere(0.035).unwrap(),
        forceflow::math::Isometry3::translation(0.0, 0.005, 0.11 - 0.0252),
        -forceflow::math::Vector3::z(),
    )
    .unwrap();
    let options = EnvelopOptions {
        tip_contacts: true,
        ..Default::default()
    };
    let close = |h: &forceflow::kinematics::Hand| {
        let h = h.clone().with_held(0, 0.0).unwrap();
        match envelop(&h, &obj, &options) {
            Envelopment::Posture(p) => (h, p),
            o => panic!("{o:?}"),
        }
    };
    let ((hm, pm), (hu, pu)) = (close(&m.hand), close(&u.hand));
    for (a, b) in pm.angles.concat().iter().zip(pu.angles.concat()) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    let state = |h: &forceflow::kinematics::Hand, p| {
        GraspState::for_hand(
            h,
            p,
            &[0.0, 0.3, 0.3, 0.3],
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
        .unwrap()
    };
    let (a, b) = (
        Phi::new(&state(&hm, pm)).unwrap().extremes(),
        Phi::new(&state(&hu, pu)).unwrap().extremes(),
    );
    assert_eq!(
        std::mem::discriminant(&a),
        std::mem::discriminant(&b),
        "{a:?} vs {b:?}"
    );
    assert!(matches!(a, forceflow::wrench::PhiOutcome::Bounded(_)), "{a:?}");
    if let (forceflow::wrench::PhiOutcome::Bounded(a), forceflow::wrench::PhiOutcome::Bounded(b)) = (&a, &b) {
        for k in 0..6 {
            for (x, y) in [
                (a.min[k].finite(), b.min[k].finite()),
                (a.max[k].finite(), b.max[k].finite()),
            ] {
                let (x, y) = (x.unwrap(), y.unwrap());
                assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "axis {k}: {x} vs {y}");
            }
        }
    }
}

#[test]
fn frames_place_what_they_hold() {
    let whole = hand_from_mjcf_file(data("paper_hand.xml"), &UrdfOptions::default()).unwrap();
    let framed = hand_from_mjcf_file(data("frames.xml"), &UrdfOptions::default()).unwrap();
    assert_eq!(framed.fingers, whole.fingers);
    assert_eq!(framed.actuators, whole.actuators);
    for (a, b) in framed.hand.fingers().iter().zip(whole.hand.fingers()) {
        assert_eq!(a.limits(), b.limits());
        for (ja, jb) in a.joints().iter().zip(b.joints()) {
            // Two half turns about z: the identity to rounding.
            assert!(
                (ja.origin() - jb.origin()).norm() < 1e-15,
                "{:?} {:?}",
                ja.origin(),
                jb.origin()
            );
            assert!((ja.axis().into_inner() - jb.axis().into_inner()).norm() < 1e-15);
        }
        assert!((a.tip() - b.tip()).norm() < 1e-15);
    }
    // A joint inside a frame is refused, as MuJoCo refuses it.
    let text = std::fs::read_to_string(data("frames.xml")).unwrap().replace(
        "<joint name=\"f0_j0\" axis=\"0 1 0\"/>",
        "<frame><joint name=\"f0_j0\" axis=\"0 1 0\"/></frame>",
    );
    let e = hand_from_mjcf(&text, &UrdfOptions::default()).unwrap_err();
    assert!(e.to_string().contains("inside a <frame>"), "{e}");
}

/// The file's actuators as MuJoCo transmits them (tests/data/mjcf/actuators.xml): a command is
/// the torque about its group's leader joint, `gain * u` for a MuJoCo force `u`, with the
/// moment arms of the file (gear on a joint, gear times coefficients on a tendon) summed over
/// the group by virtual work.
#[test]
fn actuators_on_gears_followers_and_tendons() {
    let h = hand_from_mjcf_file(data("actuators.xml"), &UrdfOptions::default()).unwrap();
    let leaders: Vec<&str> = h.actuators.iter().map(|a| a[0].as_str()).collect();
    // The motor on the follower a_j2 makes it its group's leader.
    assert_eq!(leaders, ["a_j0", "a_j2", "b_j1", "b_j0"]);
    assert_eq!(h.actuators[1], ["a_j2", "a_j1"]);
    // Moment arms from the file: m_a0 2 on a_j0; m_a2 1 on a_j2; m_b 3 * 0.5 on b_j1 and
    // 3 * 0.25 on b_j2 (b_j2 = b_j1: both at ratio 1); p_b0 -2 on b_j0.
    assert_eq!(h.actuator_gains, [2.0, 1.0, 2.25, -2.0]);
    // forcerange times the gain.
    assert_eq!(
        h.torque_ranges,
        [Some((-2.0, 2.0)), None, Some((-2.25, 4.5)), None]
    );
    // The inverted coupling: a_j2 = 0.1 + 0.5 a_j1, so a_j1 = 2 a_j2 - 0.2.
    let acts = h.hand.actuators();
    let d = acts[1].drives();
    assert_eq!((d[0].joint, d[0].ratio, d[0].offset), (2, 1.0, 0.0));
    assert_eq!((d[1].joint, d[1].ratio, d[1].offset), (1, 2.0, -0.2));
    let q = h.hand.joint_angles(&[0.3, 0.5, 0.2, -0.1]).unwrap();
    assert!((q[0][1] - 0.8).abs() < 1e-15 && q[0][2] == 0.5);
    assert_eq!(q[1], [-0.1, 0.2, 0.2]);
    // The leader's limits are the actuator's; the old leader keeps its own range.
    assert_eq!(h.hand.fingers()[0].limits()[2], (-0.4, 1.2));
}

#[test]
fn actuators_mujoco_transmits_otherwise_are_refused_by_name() {
    let text = std::fs::read_to_string(data("actuators.xml")).unwrap();
    let start = text.find("<actuator>").unwrap();
    let end = text.find("</actuator>").unwrap() + "</actuator>".len();
    let with = |acts: &str| format!("{}<actuator>{acts}</actuator>{}", &text[..start], &text[end..]);
    let cases = [
        (r#"<motor name="bad" tendon="t_x"/>"#, "no fixed tendon"),
        (
            r#"<motor name="bad" joint="a_j1"/><motor name="m2" joint="a_j2"/>"#,
            "both drive",
        ),
        (r#"<motor name="bad" joint="a_j0" gear="0"/>"#, "gear 0"),
        (
            r#"<motor name="bad" site="a_tip"/>"#,
            "one joint or one fixed tendon",
        ),
    ];
    for (acts, said) in cases {
        let e = hand_from_mjcf(&with(acts), &UrdfOptions::default()).unwrap_err();
        assert!(matches!(e, Error::Mjcf { .. }), "{e}");
        let msg = e.to_string();
        assert!(msg.contains(said) && msg.contains("bad"), "{acts}: {msg}");
    }
    // A tendon over two independent joints: refused, naming actuator and tendon.
    let across = text.replace(
        r#"<fixed name="t_b0">"#,
        r#"<fixed name="t_ab"><joint joint="a_j0" coef="1"/><joint joint="b_j0" coef="1"/></fixed><fixed name="t_b0">"#,
    );
    let across = across.replace(r#"tendon="t_b0""#, r#"tendon="t_ab""#);
    let e = hand_from_mjcf(&across, &UrdfOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("p_b0") && msg.contains("t_ab") && msg.contains("independently"),
        "{msg}"
    );
}
