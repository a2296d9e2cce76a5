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
    let cases: [(&str, &str, &str); 8] = [
        ("<compiler angle=\"radian\"/>", "<compiler angle=\"radian\"/><include file=\"x.xml\"/>", "x.xml"),
        ("<actuator>", "<tendon><spatial name=\"sp\" range=\"0 1\"/></tendon><actuator>", "sp"),
        ("<actuator>", "<tendon><fixed name=\"tight\" range=\"0.5 0.6\"><joint joint=\"f0_j0\" coef=\"0.1\"/></fixed></tendon><actuator>", "tight"),
        ("<joint name=\"f0_j0\" axis=\"0 1 0\"/>", "<joint name=\"f0_j0\" type=\"slide\" axis=\"0 1 0\"/>", "f0_j0"),
        ("<geom fromto=\"0 0 0 0 0 -0.4\"/>\n        <geom class=\"visual\"/>", "<geom type=\"mesh\" mesh=\"m\"/>", "mesh"),
        ("<motor joint=\"f0_j0\"/>", "<motor joint=\"f0_j0\" gear=\"2\"/>", "gear"),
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
