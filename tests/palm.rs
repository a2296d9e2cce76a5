//! The palm as built: a hand file's palm collisions are contact surfaces like a link's, and the
//! palm plane serves only hands without them.
use forceflow::friction::FrictionModel;
use forceflow::geometry::*;
use forceflow::grasp::GraspState;
use forceflow::kinematics::Hand;
use forceflow::math::*;
use forceflow::urdf::{hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::{Phi, PhiOutcome};
use forceflow::{paper, Error};

fn hand_file(name: &str) -> Hand {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/data/hands")
        .join(name);
    hand_from_urdf_file(path, &UrdfOptions::default()).unwrap().hand
}

/// The Allegro-class hand as its figure holds it (abduction and the thumb's base held).
fn allegro() -> Hand {
    let mut hand = hand_file("allegro_class.urdf");
    for (a, q) in [(0, 0.0), (4, 0.0), (8, 0.0), (12, 1.3), (13, 0.4)] {
        hand = hand.with_held(a, q).unwrap();
    }
    hand
}

fn sphere_at(r: f64, p: [f64; 3]) -> Object {
    Object::try_new(
        Shape::sphere(r).unwrap(),
        Isometry3::translation(p[0], p[1], p[2]),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .unwrap()
}

/// The face of the Allegro-class palm box (`base_link`, 0.0408 m deep centred at x = -0.0093):
/// x = 0.0111 m, 11.1 mm in front of the palm link's origin.
const FACE: f64 = -0.0093 + 0.0408 / 2.0;

#[test]
fn the_palm_geometry_comes_from_the_file_and_the_paper_hand_keeps_its_plane() {
    assert!(paper::hand().palm_solid().is_none());
    assert!(hand_file("paper_hand.urdf").palm_solid().is_none());
    // The Allegro-class palm box, and the BH8-class base with the thumb's fixed knuckle.
    assert_eq!(
        hand_file("allegro_class.urdf")
            .palm_solid()
            .unwrap()
            .parts()
            .len(),
        1
    );
    assert_eq!(hand_file("bh8_class.urdf").palm_solid().unwrap().parts().len(), 2);
}

#[test]
fn a_sphere_inside_the_palm_box_is_outside_u_g_and_one_touching_it_is_a_palm_contact() {
    let hand = allegro();
    let opts = |palm_contact| EnvelopOptions {
        palm_contact,
        tip_contacts: true,
    };
    // The case: the sphere 1.1 mm inside the box (its plane through the origin would
    // have let it through).
    let inside = sphere_at(0.05, [0.06, 0.0, -0.005]);
    assert!((FACE - (0.06 - 0.05) - 0.0011).abs() < 1e-15);
    assert!(matches!(
        envelop(&hand, &inside, &opts(false)),
        Envelopment::Outside(OutsideReason::PenetratesPalm)
    ));
    assert_eq!(OutsideReason::PenetratesPalm.code(), "penetrates_palm");
    // At given angles: the typed error, with the depth.
    let q = vec![vec![0.0; 4], vec![0.0; 4], vec![0.0; 4], vec![1.3, 0.4, 0.0, 0.0]];
    let at = posture_at(&hand, &inside, &q, &ContactOptions::default());
    let Err(Error::PenetratesPalm { depth, .. }) = at else {
        panic!("{at:?}")
    };
    assert!((depth - 0.0011).abs() < 1e-9, "{depth}");
    // Touching the face (within the tolerance): a palm contact on the face, pushing along +x,
    // when palm contacts are on; none when they are off.
    let touching = sphere_at(0.05, [FACE + 0.05, 0.0, -0.005]);
    let Envelopment::Posture(p) = envelop(&hand, &touching, &opts(true)) else {
        panic!("{:?}", envelop(&hand, &touching, &opts(true)))
    };
    assert_eq!(p.palm.len(), 1, "{:?}", p.palm);
    let c = &p.palm[0];
    assert!(
        (c.point - Point3::new(FACE, 0.0, -0.005)).norm() < 1e-9,
        "{:?}",
        c.point
    );
    assert!(
        (c.normal.into_inner() - Vector3::x()).norm() < 1e-9,
        "{:?}",
        c.normal
    );
    let Envelopment::Posture(p) = envelop(&hand, &touching, &opts(false)) else {
        panic!()
    };
    assert!(p.palm.is_empty());
    // The palm contact joins Phi as a column no torque row constrains: the palm can push the
    // sphere along +x without bound.
    let Envelopment::Posture(p) = envelop(&hand, &touching, &opts(true)) else {
        panic!()
    };
    let torques = [
        0.0, 0.2, 0.1, 0.05, 0.0, 0.2, 0.1, 0.05, 0.0, 0.2, 0.1, 0.05, 0.0, 0.0, 0.6, 0.05,
    ];
    let s = GraspState::for_hand(
        &hand,
        p,
        &torques,
        FrictionModel::inscribed(0.5, 8).unwrap(),
        touching.weight(),
        touching.center_of_gravity(),
    )
    .unwrap();
    assert_eq!(s.palm.len(), 1);
    match Phi::new(&s).unwrap().extremes() {
        PhiOutcome::Unbounded(e) => assert!(e.range(forceflow::wrench::Axis::Fx).1.is_none()),
        PhiOutcome::Infeasible => {}
        o => panic!("{o:?}"),
    }
    // Clear of the face by more than the tolerance: no palm contact, no refusal.
    let clear = sphere_at(0.05, [FACE + 0.051, 0.0, -0.005]);
    let Envelopment::Posture(p) = envelop(&hand, &clear, &opts(true)) else {
        panic!()
    };
    assert!(p.palm.is_empty());
    // At given angles the same contact.
    let at = posture_at(
        &hand,
        &touching,
        &q,
        &ContactOptions {
            tolerance: Some(1e-4),
            palm_contact: true,
        },
    );
    match at {
        Ok(p) => {
            assert_eq!(p.palm.len(), 1);
            assert!((p.palm[0].point.x - FACE).abs() < 1e-9);
        }
        // A link of the open hand may itself cut the sphere here: then it says so.
        Err(Error::Penetration { .. }) => {}
        Err(e) => panic!("{e}"),
    }
}

#[test]
fn the_tools_say_penetrates_palm() {
    #[path = "../examples/common/mod.rs"]
    mod tools;
    let file =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/allegro_class.urdf");
    let args: Vec<String> = [
        format!("--hand={}", file.display()),
        "--object=sphere:0.05".into(),
        "--p-g=0.06,0,-0.005".into(),
        "--tip-contacts".into(),
        "--angles=0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_".into(),
        "--torques=0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0,0.6,0.05".into(),
    ]
    .to_vec();
    let out = tools::grasp::grasp(&args);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v["outside"], "penetrates_palm");
}

/// The palm drawn in a diagram: a box's cross-section with the plane, to a sample's size.
#[test]
fn a_palm_box_crosses_the_plane_where_it_is() {
    use forceflow::diagram::{Grid, Plane};
    use forceflow::kinematics::{LinkPart, LinkSolid, Primitive};
    // A box of half extents (0.03, 0.01, 0.05) centred at (0, 0, 0.04), the plane
    // y = 0 (u = x, v = z) over [-0.1, 0.1] x [-0.05, 0.15] at 21 points per axis.
    let solid = LinkSolid::try_new(vec![LinkPart {
        pose: forceflow::math::Isometry3::translation(0.0, 0.0, 0.04),
        primitive: Primitive::Cuboid {
            half_extents: forceflow::math::Vector3::new(0.03, 0.01, 0.05),
        },
    }])
    .unwrap();
    let grid = Grid {
        plane: Plane::xz(0.0),
        u_range: (-0.1, 0.1),
        v_range: (-0.05, 0.15),
        n: 21,
    };
    let rects = grid.section(&solid, 8);
    assert_eq!(rects.len(), 1, "one box, one rectangle: {rects:?}");
    // Samples are 0.01 / 8 apart: every edge within one sample of the box's.
    let h = 0.01 / 8.0;
    let r = rects[0];
    for (got, want) in [(r[0], -0.03), (r[1], 0.03), (r[2], -0.01), (r[3], 0.09)] {
        assert!((got - want).abs() <= h, "{r:?}");
    }
    // A plane that misses the box: nothing to draw.
    let away = Grid {
        plane: Plane::xz(0.02),
        ..grid
    };
    assert!(away.section(&solid, 8).is_empty());
}
