//! The hand files planners have (tests/data): xacro outputs, sensor frames, palms facing `-z`,
//! COLLADA meshes, capsules written as cylinder + spheres, joint states by name, and the
//! loader's limits on untrusted files.

use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Shape};
use forceflow::grasp::GraspState;
use forceflow::kinematics::{LinkShape, Primitive};
use forceflow::math::{Point3, Real, Vector3};
use forceflow::urdf::{hand_from_urdf, hand_from_urdf_file, NamedHand, UrdfOptions};
use forceflow::wrench::{Phi, PhiOutcome};
use forceflow::{paper, Error, UrdfReason};

fn test_data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn load_with(name: &str, options: &UrdfOptions) -> NamedHand {
    hand_from_urdf_file(test_data(name), options).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn tempdir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("forceflow-hand-files-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn urdf_reason(r: forceflow::Result<NamedHand>) -> UrdfReason {
    match r {
        Err(Error::Urdf { reason }) => reason,
        r => panic!("{r:?}"),
    }
}

#[test]
fn a_xacro_output_with_commented_macros_is_the_paper_hand() {
    let h = load_with("xacro_output.urdf", &UrdfOptions::default());
    assert_eq!(h.hand, paper::hand());
    // What xacro would still expand is refused with its element and line.
    let text = std::fs::read_to_string(test_data("xacro_output.urdf")).unwrap();
    let line = text
        .lines()
        .position(|l| l.contains("<link name=\"f0_proximal\">"))
        .unwrap() as u32
        + 1;
    let call = text.replacen(
        "  <link name=\"f0_proximal\">",
        "  <xacro:finger prefix=\"f3\"/>\n  <link name=\"f0_proximal\">",
        1,
    );
    assert_eq!(
        urdf_reason(hand_from_urdf(&call, &UrdfOptions::default())),
        UrdfReason::Xacro {
            element: "xacro:finger".into(),
            line
        }
    );
    // The wiki URI (a common declaration) is xacro too: the macro call is refused, never
    // read as a hand with a finger missing.
    let ns = text
        .lines()
        .find_map(|l| l.split("xmlns:xacro=\"").nth(1))
        .and_then(|r| r.split('"').next())
        .unwrap()
        .to_string();
    let wiki = call.replacen(&ns, "http://wiki.ros.org/xacro", 1);
    assert!(wiki.contains("xmlns:xacro=\"http://wiki.ros.org/xacro\""));
    assert_eq!(
        urdf_reason(hand_from_urdf(&wiki, &UrdfOptions::default())),
        UrdfReason::Xacro {
            element: "xacro:finger".into(),
            line
        }
    );
    let sub = text.replacen("length=\"0.4\"", "length=\"${proximal_length}\"", 1);
    assert!(matches!(
        urdf_reason(hand_from_urdf(&sub, &UrdfOptions::default())),
        UrdfReason::XacroSubstitution { element, attribute, .. } if element == "capsule" && attribute == "length"
    ));
}

#[test]
fn sensor_frames_fold_into_the_link_they_hang_from() {
    let h = load_with("sensor_frames.urdf", &UrdfOptions::default());
    let paper = paper::hand();
    let names: Vec<&[String]> = h.fingers.iter().map(|f| f.joints.as_slice()).collect();
    assert_eq!(
        names,
        [["f0_j0", "f0_j1"], ["f1_j0", "f1_j1"], ["f2_j0", "f2_j1"]]
    );
    // An IMU frame without geometry changes nothing; the palm camera neither.
    assert_eq!(h.hand.fingers()[0], paper.fingers()[0]);
    assert_eq!(h.hand.fingers()[1], paper.fingers()[1]);
    // The tactile pad's box joins finger 2's distal link; the tip frame is still the tip,
    // though another frame hangs beside it.
    let f2 = &h.hand.fingers()[2];
    assert_eq!(f2.tip(), paper.fingers()[2].tip());
    assert_eq!(f2.link_shape(0), paper.fingers()[2].link_shape(0));
    match f2.link_shape(1) {
        LinkShape::Solid(s) => {
            let kinds: Vec<_> = s
                .parts()
                .iter()
                .map(|p| std::mem::discriminant(&p.primitive))
                .collect();
            assert_eq!(kinds.len(), 2);
            assert!(
                matches!(s.parts()[0].primitive, Primitive::Capsule { radius, half_length } if radius == 0.025 && half_length == 0.15)
            );
            assert!(matches!(s.parts()[1].primitive, Primitive::Cuboid { .. }));
            // The pad's centre, on the link's axis halfway down (hand frame, zero angles).
            let c = s.parts()[1].pose.translation.vector;
            assert!((c - Vector3::new(-0.2, -0.12, -0.55)).norm() < 1e-15, "{c}");
        }
        s => panic!("{s:?}"),
    }
    // Movable joints on two branches below one movable joint are still refused, naming it.
    let text = std::fs::read_to_string(test_data("sensor_frames.urdf")).unwrap();
    let branched = text.replacen(
        "<joint name=\"f1_imu_mount\" type=\"fixed\">",
        "<joint name=\"f1_imu_mount\" type=\"revolute\"><axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"1\" effort=\"1\" velocity=\"1\"/>",
        1,
    );
    assert_eq!(
        urdf_reason(hand_from_urdf(&branched, &UrdfOptions::default())),
        UrdfReason::Branching {
            joint: "f1_j0".into()
        }
    );
}

#[test]
fn a_palm_facing_minus_z_takes_its_normal() {
    let sphere = paper::sphere(Point3::new(0.0, 0.0, -0.26));
    let plain = load_with("paper_hand_minus_z.urdf", &UrdfOptions::default());
    assert_eq!(plain.hand.palm_normal().into_inner(), Vector3::z());
    // Facing away from the object, the palm is crossed by it: no posture.
    assert!(matches!(
        envelop(&plain.hand, &sphere, &EnvelopOptions::default()),
        Envelopment::Outside(_)
    ));
    let facing = UrdfOptions {
        palm_normal: Some(-Vector3::z()),
        ..Default::default()
    };
    let h = load_with("paper_hand_minus_z.urdf", &facing);
    assert_eq!(h.hand, paper::hand());
    assert!(matches!(
        envelop(&h.hand, &sphere, &EnvelopOptions::default()),
        Envelopment::Posture(_)
    ));
}

/// Phi's twelve extremes of the paper sphere at `p_g` in `hand`'s posture.
fn extremes(hand: &forceflow::kinematics::Hand, p_g: Point3) -> [Real; 12] {
    let sphere = paper::sphere(p_g);
    let Envelopment::Posture(p) = envelop(hand, &sphere, &EnvelopOptions::default()) else {
        panic!("no posture at {p_g}")
    };
    let state = GraspState::from_posture(
        p,
        &paper::torques(),
        paper::friction(),
        sphere.weight(),
        sphere.center_of_gravity(),
    );
    let PhiOutcome::Bounded(e) = Phi::new(&state).unwrap().extremes() else {
        panic!("unbounded")
    };
    let mut out = [0.0; 12];
    for (k, a) in forceflow::wrench::Axis::ALL.iter().enumerate() {
        let (lo, hi) = e.range(*a);
        out[2 * k] = lo.unwrap();
        out[2 * k + 1] = hi.unwrap();
    }
    out
}

#[test]
fn capsules_written_as_cylinder_and_spheres_are_the_capsule_preset() {
    let h = load_with("paper_hand_cylinders.urdf", &UrdfOptions::default());
    for f in h.hand.fingers() {
        for k in 0..f.links() {
            assert_eq!(f.link_shape(k), &LinkShape::Capsule { radius: 0.025 });
        }
    }
    assert_eq!(h.hand, paper::hand());
    for p_g in [Point3::new(0.0, 0.0, -0.26), Point3::new(0.03, -0.02, -0.24)] {
        let (a, b) = (extremes(&h.hand, p_g), extremes(&paper::hand(), p_g));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-6 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
    // Spheres off the caps, or of another radius, leave a solid of three parts.
    let text = std::fs::read_to_string(test_data("paper_hand_cylinders.urdf")).unwrap();
    for (from, to) in [
        ("<origin xyz=\"0 0 -0.4\"/>", "<origin xyz=\"0 0 -0.39\"/>"),
        ("<sphere radius=\"0.025\"/>", "<sphere radius=\"0.03\"/>"),
    ] {
        let off = text.replacen(from, to, 1);
        let h = hand_from_urdf(&off, &UrdfOptions::default()).unwrap();
        match h.hand.fingers()[0].link_shape(0) {
            LinkShape::Solid(s) => assert_eq!(s.parts().len(), 3),
            s => panic!("{s:?}"),
        }
    }
}

/// The vertices of the single mesh link of a one-finger hand, in the hand frame.
fn mesh_vertices(h: &NamedHand) -> Vec<Point3> {
    match h.hand.fingers()[0].link_shape(0) {
        LinkShape::Solid(s) => match &s.parts()[0].primitive {
            Primitive::TriMesh { vertices, .. } => vertices.iter().map(|v| s.parts()[0].pose * v).collect(),
            p => panic!("{p:?}"),
        },
        s => panic!("{s:?}"),
    }
}

/// A mesh directory that is the empty path (what `Path::parent` gives for a bare file name
/// such as `hand.urdf`) is the current directory: integration tests run at the crate's root.
#[test]
fn an_empty_mesh_directory_is_the_current_one() {
    let text = std::fs::read_to_string(test_data("collada_hand.urdf")).unwrap();
    let here = text.replace("package://test_hands/meshes/", "tests/data/meshes/");
    assert_ne!(here, text);
    let opts = UrdfOptions {
        mesh_dir: Some(std::path::PathBuf::new()),
        ..Default::default()
    };
    let h = hand_from_urdf(&here, &opts).unwrap();
    assert_eq!(
        h.hand,
        load_with("collada_hand.urdf", &UrdfOptions::default()).hand
    );
}

#[test]
fn collada_meshes_honour_their_unit_and_ignore_their_up_axis() {
    let dae = mesh_vertices(&load_with("collada_hand.urdf", &UrdfOptions::default()));
    let stl = mesh_vertices(&load_with("collada_hand_stl.urdf", &UrdfOptions::default()));
    assert_eq!(dae.len(), 8);
    assert_eq!(stl.len(), 8);
    // Millimetres times the unit are the STL's metres (to f32 rounding), the node's 20 mm
    // translation applied, and no Y_UP turn: 10 x 20 x 40 mm along x, y, z.
    for a in &dae {
        let d = stl.iter().map(|b| (a - b).norm()).fold(Real::INFINITY, Real::min);
        assert!(d < 1e-8, "{a}: {d}");
    }
    let extent = |k: usize| {
        let (lo, hi) = dae
            .iter()
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        hi - lo
    };
    for (k, want) in [0.01, 0.02, 0.04].into_iter().enumerate() {
        assert!((extent(k) - want).abs() < 1e-8, "axis {k}: {}", extent(k));
    }
    let z_min = dae.iter().map(|p| p.z).fold(Real::INFINITY, Real::min);
    assert!((z_min - 0.01).abs() < 1e-8, "{z_min}");
    // The same file as a shape.
    let shape = Shape::from_mesh_file(test_data("meshes/box_mm_y_up.dae")).unwrap();
    let s2 = Shape::from_mesh_file(test_data("meshes/box_m.stl")).unwrap();
    assert!((shape.bounding_radius() - s2.bounding_radius()).abs() < 1e-8);
}

#[test]
fn untrusted_mesh_files_are_refused_within_their_limits() {
    let dir = tempdir("limits");
    let urdf = |mesh: &str, uses: usize| {
        let collisions =
            format!(r#"<collision><geometry><mesh filename="{mesh}"/></geometry></collision>"#).repeat(uses);
        format!(
            r#"<robot name="r"><link name="palm"/><link name="a">{collisions}</link><joint name="j" type="revolute"><parent link="palm"/><child link="a"/><axis xyz="0 1 0"/><limit lower="0" upper="1" effort="1" velocity="1"/></joint></robot>"#
        )
    };
    let opts = UrdfOptions {
        mesh_dir: Some(dir.clone()),
        ..Default::default()
    };
    // A FIFO is refused at once (opened without blocking), and so is a directory.
    #[cfg(unix)]
    {
        let made = std::process::Command::new("mkfifo")
            .arg(dir.join("pipe.stl"))
            .status()
            .unwrap();
        assert!(made.success());
        match hand_from_urdf(&urdf("pipe.stl", 1), &opts) {
            Err(Error::Mesh { reason, .. }) => assert_eq!(reason, "not a regular file"),
            r => panic!("{r:?}"),
        }
        match hand_from_urdf_file(dir.join("pipe.stl"), &opts) {
            Err(Error::Io(e)) => assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput),
            r => panic!("{r:?}"),
        }
    }
    std::fs::create_dir_all(dir.join("dir.stl")).unwrap();
    assert!(matches!(
        hand_from_urdf(&urdf("dir.stl", 1), &opts),
        Err(Error::Mesh {
            reason: "not a regular file",
            ..
        })
    ));
    // One file named many times: every use counts against the triangle budget (it is read
    // once). 2^17 triangles named 65 times is past 8 Mi triangles; 64 times is not.
    let n = 1usize << 17;
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(n as u32).to_le_bytes());
    for i in 0..n {
        let x = i as f32 * 1e-6;
        for v in [
            [0.0, 0.0, 0.0],
            [x, 1e-3, 0.0],
            [x, 0.0, 1e-3],
            [0.0f32, 0.0, 0.0],
        ] {
            for c in v {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0, 0]);
    }
    std::fs::write(dir.join("big.stl"), &bytes).unwrap();
    let limit = forceflow::limits::MAX_URDF_MESH_TRIANGLES;
    assert_eq!(limit, 64 * n as u64);
    match hand_from_urdf(&urdf("big.stl", 65), &opts) {
        Err(Error::TooLarge { size, limit: l, .. }) => assert_eq!((size, l), (65 * n as u64, limit)),
        r => panic!("{:?}", r.map(|_| ())),
    }
}

#[test]
fn joint_states_and_torques_by_name() {
    let h = hand_from_urdf_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/bh8_class.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(h.actuator_names(), ["j11", "j12", "j22", "j32"]);
    let ratio = 0.3442622950819672;
    let state = [("j11", 0.3), ("j12", 1.2), ("j22", 1.0), ("j32", 0.8)];
    let q = h.actuator_angles(state).unwrap();
    assert_eq!(q, [0.3, 1.2, 1.0, 0.8]);
    // A follower that agrees with its leader may be given, within 1e-9 rad.
    let with_follower: std::collections::HashMap<String, Real> = state
        .iter()
        .map(|&(n, v)| (n.to_string(), v))
        .chain([("j13".to_string(), 1.2 * ratio + 5e-10), ("j21".to_string(), 0.3)])
        .collect();
    assert_eq!(h.actuator_angles(&with_follower).unwrap(), q);
    assert_eq!(
        h.joint_angles(&with_follower).unwrap(),
        h.hand.joint_angles(&q).unwrap()
    );
    let reason = |r: forceflow::Result<Vec<Real>>| match r {
        Err(Error::Urdf { reason }) => reason,
        r => panic!("{r:?}"),
    };
    let mut bad = with_follower.clone();
    bad.insert("j13".into(), 1.2 * ratio + 2e-9);
    assert!(
        matches!(reason(h.actuator_angles(&bad)), UrdfReason::FollowerDisagrees { joint, leader, .. } if joint == "j13" && leader == "j12")
    );
    assert_eq!(
        reason(h.actuator_angles(state.iter().copied().chain([("wrist", 0.0)]))),
        UrdfReason::UnknownJoint {
            joint: "wrist".into()
        }
    );
    assert_eq!(
        reason(h.actuator_angles(state[1..].iter().copied())),
        UrdfReason::MissingJoint { joint: "j11".into() }
    );
    assert_eq!(
        reason(h.actuator_angles(state.iter().copied().chain([("j12", 1.2)]))),
        UrdfReason::RepeatedJoint { joint: "j12".into() }
    );
    assert!(matches!(
        h.actuator_angles([("j11", Real::NAN)]),
        Err(Error::NonFinite { .. })
    ));
    // Torques by the actuator's (leader's) name; a follower's name is refused.
    let t = h
        .actuator_command([("j32", 0.4), ("j12", 0.2), ("j22", 0.3), ("j11", 0.0)])
        .unwrap();
    assert_eq!(t, [0.0, 0.2, 0.3, 0.4]);
    assert_eq!(
        reason(h.actuator_command([
            ("j11", 0.0),
            ("j12", 0.2),
            ("j22", 0.3),
            ("j32", 0.4),
            ("j23", 0.1)
        ])),
        UrdfReason::FollowerTorque {
            joint: "j23".into(),
            leader: "j22".into()
        }
    );
    assert_eq!(
        reason(h.actuator_command([("j11", 0.0)])),
        UrdfReason::MissingJoint { joint: "j12".into() }
    );
}

/// A closed cube mesh of side `a`, centred at the origin, outward-oriented.
fn cube_mesh(a: Real) -> Shape {
    let v: Vec<Point3> = (0..8)
        .map(|i| {
            Point3::new(
                ((i & 1) as Real - 0.5) * a,
                (((i >> 1) & 1) as Real - 0.5) * a,
                (((i >> 2) & 1) as Real - 0.5) * a,
            )
        })
        .collect();
    let t = [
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
    Shape::mesh(&v, &t).unwrap()
}

#[test]
fn a_link_wholly_inside_a_closed_mesh_penetrates_like_a_capsule_link() {
    use forceflow::geometry::{posture_at, ContactOptions, Object};
    let box_hand = load_with("collada_hand_stl.urdf", &UrdfOptions::default()).hand;
    // The box link spans z in [0.01, 0.05] at zero angle; a 0.4 m cube around it holds it.
    let inside = Object::try_new(
        cube_mesh(0.4),
        forceflow::math::Isometry3::translation(0.0, 0.0, 0.03),
        -Vector3::z(),
    )
    .unwrap();
    let opts = ContactOptions {
        tolerance: Some(1e-4),
        palm_contact: false,
    };
    match posture_at(&box_hand, &inside, &[vec![0.0]], &opts) {
        Err(Error::Penetration {
            finger: 0,
            link: 0,
            depth,
            ..
        }) => assert!(depth > 0.1, "{depth}"),
        r => panic!("{r:?}"),
    }
    // Clear of the cube, no contact and no error.
    let away = Object::try_new(
        cube_mesh(0.01),
        forceflow::math::Isometry3::translation(0.0, 0.0, 0.2),
        -Vector3::z(),
    )
    .unwrap();
    let p = posture_at(&box_hand, &away, &[vec![0.0]], &opts).unwrap();
    assert!(p.contacts[0].is_empty());
    // The same cube around a capsule link of the paper hand: penetration too.
    let paper = paper::hand();
    let around = Object::try_new(
        cube_mesh(0.3),
        forceflow::math::Isometry3::translation(0.2, 0.0, -0.2),
        -Vector3::z(),
    )
    .unwrap();
    assert!(matches!(
        posture_at(
            &paper,
            &around,
            &[vec![0.0, 0.0], vec![0.0, 0.0], vec![0.0, 0.0]],
            &ContactOptions {
                tolerance: Some(1e-4),
                palm_contact: false
            }
        ),
        Err(Error::Penetration {
            finger: 0,
            link: 0,
            ..
        })
    ));
}

#[path = "common/mod.rs"]
mod common;

#[test]
fn stl_links_touch_where_their_boxes_do() {
    use forceflow::geometry::{posture_at, ContactOptions, Object};
    let dir = tempdir("stl-hand");
    let file = common::allegro_stl_hand(&dir, 10);
    let meshes = hand_from_urdf_file(&file, &UrdfOptions::default()).unwrap().hand;
    let boxes = hand_from_urdf_file(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/allegro_class.urdf"),
        &UrdfOptions::default(),
    )
    .unwrap()
    .hand;
    let sphere = Object::try_new(
        Shape::sphere(0.05).unwrap(),
        forceflow::math::Isometry3::translation(0.075, 0.0, -0.01),
        -Vector3::z(),
    )
    .unwrap();
    let angles = vec![
        vec![0.0, 1.265, -0.174, 1.366],
        vec![0.0, 1.070, 0.042, 1.063],
        vec![0.0, 1.265, -0.174, 1.366],
        vec![1.3, 0.4, 0.336, 0.091],
    ];
    let opts = ContactOptions {
        tolerance: Some(1e-3),
        palm_contact: false,
    };
    let (a, b) = (
        posture_at(&meshes, &sphere, &angles, &opts).unwrap(),
        posture_at(&boxes, &sphere, &angles, &opts).unwrap(),
    );
    let count: usize = b.contacts.iter().map(Vec::len).sum();
    assert!(count >= 4, "{count}");
    for (fa, fb) in a.contacts.iter().zip(&b.contacts) {
        assert_eq!(fa.len(), fb.len());
        for (ca, cb) in fa.iter().zip(fb) {
            assert_eq!(ca.link, cb.link);
            // The mesh's vertices are the box's in f32.
            assert!(
                (ca.point - cb.point).norm() < 1e-7,
                "{} vs {}",
                ca.point,
                cb.point
            );
        }
    }
}

#[path = "../examples/common/mod.rs"]
mod tools;

/// The diagram tool's arguments, asking for the JSON document on standard output.
fn args(list: &[String]) -> Vec<String> {
    let mut a = list.to_vec();
    a.push("--json".into());
    a
}

#[test]
fn the_diagram_tool_draws_the_shipped_hands_as_the_figures() {
    let hands = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands");
    // The paper hand from its file, on fig12's grid: fig12's cells.
    let fig = paper::figure("fig12").unwrap();
    let grid = fig.grid(8);
    let (u, v) = (grid.u_range, grid.v_range);
    let out = tools::diagram::diagram(&args(&[
        format!("--hand={}", hands.join("paper_hand.urdf").display()),
        "--object=tsuzumi:0.1".into(),
        "--plane=xy".into(),
        format!("--at={}", grid.plane.origin().z),
        format!("--range={},{},{},{}", u.0, u.1, v.0, v.1),
        "--n=8".into(),
        "--torques=0.5,0.1,0.5,0.1,0.5,0.1".into(),
    ]));
    assert_eq!(out.code, 0, "{}", out.stderr);
    let json: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let d = forceflow::diagram::force_flow(&fig.valid_scene(), &grid, &fig.axes()).unwrap();
    let want = forceflow::report::diagram_json(&d, "paper_hand", "tsuzumi:0.1");
    assert_eq!(json, want);
    // The Allegro-class hand: the README's figure, cell for cell.
    let (d, _) = tools::hands::allegro_figure(6).unwrap();
    let held = "0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_";
    let torques: Vec<String> = tools::hands::ALLEGRO_TORQUES
        .iter()
        .flatten()
        .map(|t| t.to_string())
        .collect();
    let out = tools::diagram::diagram(&args(&[
        format!("--hand={}", hands.join("allegro_class.urdf").display()),
        format!("--object=sphere:{}", tools::hands::ALLEGRO_SPHERE),
        "--plane=xz".into(),
        "--at=0".into(),
        format!(
            "--range={},{},{},{}",
            d.grid.u_range.0, d.grid.u_range.1, d.grid.v_range.0, d.grid.v_range.1
        ),
        "--n=6".into(),
        "--tip-contacts".into(),
        format!("--mu={}", tools::hands::ALLEGRO_MU),
        format!("--angles={held}"),
        format!("--torques={}", torques.join(",")),
    ]));
    assert_eq!(out.code, 0, "{}", out.stderr);
    let json: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let want = forceflow::report::diagram_json(
        &d,
        "allegro_class",
        &format!("sphere:{}", tools::hands::ALLEGRO_SPHERE),
    );
    assert_eq!(json["cells"], want["cells"]);
    // The coupled BH8-class hand: a diagram with flow cells, and its SVG.
    let svg = tempdir("diagram-tool").join("bh8.svg");
    let mut a = tools::hands::bh8_args(8);
    a.push(format!("--svg={}", svg.display()));
    a.push("--json".into());
    let out = tools::diagram::diagram(&a);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let json: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    let counts = tools::diagram::counts(&json);
    assert_eq!(counts.values().sum::<usize>(), 64);
    assert!(counts.get("flow").copied().unwrap_or(0) >= 10, "{counts:?}");
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    // Bad input: one line on stderr, exit code 2.
    for bad in [
        vec!["--plane=xy".to_string()],
        [tools::hands::bh8_args(8), vec!["--plane=xw".into()]].concat(),
        [tools::hands::bh8_args(8), vec!["--torques=1,2".into()]].concat(),
        [tools::hands::bh8_args(8), vec!["--n=1".into()]].concat(),
        [tools::hands::bh8_args(8), vec!["--bogus".into()]].concat(),
    ] {
        let out = tools::diagram::diagram(&bad);
        assert_eq!(out.code, 2, "{bad:?}: {out:?}");
        assert_eq!(out.stderr.lines().count(), 1, "{}", out.stderr);
    }
}

#[test]
fn grasp_takes_the_palm_side_and_a_joint_state() {
    let minus_z = test_data("paper_hand_minus_z.urdf");
    let base = |extra: &[&str]| {
        let mut a = vec![
            format!("--hand={}", minus_z.display()),
            "--object=sphere:0.2".to_string(),
            "--p-g=0,0,-0.26".to_string(),
            "--torques=0.5,0.1,0.5,0.1,0.5,0.1".to_string(),
        ];
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    // Facing +z the object is behind the palm; with --palm-normal=0,0,-1 it is the paper's
    // posture, the posture tool's snapshot.
    let out = tools::grasp::grasp(&base(&[]));
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert!(out.stdout.contains("outside"), "{}", out.stdout);
    let out = tools::grasp::grasp(&base(&["--palm-normal=0,0,-1"]));
    assert_eq!(out.code, 0, "{}", out.stderr);
    let posture = tools::posture(&["--object".into(), "sphere".into(), "--p-g=0,0,-0.26".into()]);
    let (a, b): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&out.stdout).unwrap(),
        serde_json::from_str(&posture.stdout).unwrap(),
    );
    assert_eq!(a["fingers"], b["fingers"]);
    // A joint state by name is the same posture as the angles in actuator order.
    let dir = tempdir("joint-state");
    let state = dir.join("state.json");
    std::fs::write(
        &state,
        r#"{"f0_j0": 0.9, "f0_j1": 0.6, "f1_j0": 0.8, "f1_j1": 0.5, "f2_j0": 0.8, "f2_j1": 0.5}"#,
    )
    .unwrap();
    let by_name = tools::grasp::grasp(&base(&[
        "--palm-normal=0,0,-1",
        &format!("--joint-state={}", state.display()),
        "--tolerance=0.5",
    ]));
    let by_order = tools::grasp::grasp(&base(&[
        "--palm-normal=0,0,-1",
        "--angles=0.9,0.6,0.8,0.5,0.8,0.5",
        "--tolerance=0.5",
    ]));
    assert_eq!(by_name.code, 0, "{}", by_name.stderr);
    assert_eq!(by_name.stdout, by_order.stdout);
    std::fs::write(&state, r#"{"f0_j0": 0.9}"#).unwrap();
    let out = tools::grasp::grasp(&base(&[
        "--palm-normal=0,0,-1",
        &format!("--joint-state={}", state.display()),
    ]));
    assert_eq!(out.code, 2);
    assert!(out.stderr.contains("missing"), "{}", out.stderr);
}
