//! Real hands: a posture from joint angles plus Phi's twelve extremes. The Allegro-class hand
//! (16 joints, box links, sphere fingertips) on a 4k-triangle mesh and on an analytic sphere,
//! and the paper hand's capsule links on its sphere; the same hand with 30k-triangle STL links:
//! its load, and a posture + Phi + Theorem 1 on three axes; a 24-joint capsule hand written in
//! MJCF and in URDF: each load, and the same posture + Phi on both.
//!
//! `cargo bench --bench hands`
use criterion::{criterion_group, criterion_main, Criterion};
use forceflow::friction::FrictionModel;
use forceflow::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::GraspState;
use forceflow::kinematics::Hand;
use forceflow::math::{Isometry3, Point3, Real, Vector3};
use forceflow::paper;
use forceflow::urdf::{hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::Phi;
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

/// The README's Allegro posture: joint angles (rad) around a 5 cm sphere at (0.075, 0, -0.01).
const ANGLES: [[Real; 4]; 4] = [
    [0.0, 1.265, -0.174, 1.366],
    [0.0, 1.070, 0.042, 1.063],
    [0.0, 1.265, -0.174, 1.366],
    [1.3, 0.4, 0.336, 0.091],
];

fn allegro() -> Hand {
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/data/hands/allegro_class.urdf"
    );
    let mut hand = hand_from_urdf_file(file, &UrdfOptions::default())
        .expect("shipped hand")
        .hand;
    for (a, q) in [(0, 0.0), (4, 0.0), (8, 0.0), (12, 1.3), (13, 0.4)] {
        hand = hand.with_held(a, q).expect("a held angle within limits");
    }
    hand
}

/// Posture at the angles plus the twelve extremes, into a reused Phi (a planner's loop).
fn posture_and_extremes(
    phi: &mut Phi,
    hand: &Hand,
    obj: &Object,
    angles: &[Vec<Real>],
    torques: &[Vec<Real>],
    friction: FrictionModel,
) -> bool {
    let opts = ContactOptions {
        tolerance: Some(1e-3),
        palm_contact: false,
    };
    let posture = posture_at(hand, obj, angles, &opts).expect("no penetration");
    let mut state =
        GraspState::from_posture(posture, torques, friction, obj.weight(), obj.center_of_gravity());
    state.hold_in_position(hand).expect("the hand's own posture");
    phi.rebuild(&state).expect("a valid state");
    matches!(phi.extremes(), forceflow::wrench::PhiOutcome::Bounded(_))
}

fn bench(c: &mut Criterion) {
    let hand = allegro();
    let angles: Vec<Vec<Real>> = ANGLES.iter().map(|a| a.to_vec()).collect();
    let torques: Vec<Vec<Real>> = vec![
        vec![0.0, 0.2, 0.1, 0.05],
        vec![0.0, 0.2, 0.1, 0.05],
        vec![0.0, 0.2, 0.1, 0.05],
        vec![0.0, 0.0, 0.6, 0.05],
    ];
    let friction = FrictionModel::inscribed(0.5, 8).expect("valid");
    let pose = Isometry3::translation(0.075, 0.0, -0.01);
    let sphere = Object::try_new(
        Shape::sphere(0.05).expect("valid"),
        pose,
        Vector3::new(0.0, 0.0, -1.0),
    )
    .expect("valid");
    let mesh =
        Object::try_new(common::uv_sphere(0.05, 32), pose, Vector3::new(0.0, 0.0, -1.0)).expect("valid");
    let mut g = c.benchmark_group("hand_posture_extremes");
    // Any valid Phi to start from: each iteration rebuilds it for its own posture.
    let start = || {
        let p = posture_at(&hand, &sphere, &angles, &ContactOptions::default()).expect("no penetration");
        Phi::new(&GraspState::from_posture(
            p,
            &torques,
            friction,
            sphere.weight(),
            sphere.center_of_gravity(),
        ))
        .expect("valid")
    };
    let mut phi = start();
    g.bench_function("allegro_box_links_sphere", |b| {
        b.iter(|| posture_and_extremes(&mut phi, black_box(&hand), &sphere, &angles, &torques, friction))
    });
    g.bench_function("allegro_box_links_mesh_4k", |b| {
        b.iter(|| posture_and_extremes(&mut phi, black_box(&hand), &mesh, &angles, &torques, friction))
    });
    // The paper hand (capsule links) at its own closing angles around its sphere.
    let p_sphere = paper::sphere(Point3::new(0.0, 0.0, -0.26));
    let Envelopment::Posture(p) = envelop(&paper::hand(), &p_sphere, &EnvelopOptions::default()) else {
        panic!("inside U_G")
    };
    g.bench_function("paper_capsule_links_sphere", |b| {
        b.iter(|| {
            posture_and_extremes(
                &mut phi,
                black_box(&paper::hand()),
                &p_sphere,
                &p.angles,
                &paper::torques(),
                paper::friction(),
            )
        })
    });
    g.finish();
}

/// The Allegro-class hand with 30k-triangle STL links (generated: every box link as a binary
/// STL mesh of 30 000 triangles): its load, and one posture + Phi + Theorem 1 on three axes.
fn stl_hand(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("forceflow-bench-stl-{}", std::process::id()));
    let file = common::allegro_stl_hand(&dir, 50);
    let mut g = c.benchmark_group("stl_hand_30k");
    g.sample_size(10);
    g.bench_function("load", |b| {
        b.iter(|| hand_from_urdf_file(black_box(&file), &UrdfOptions::default()).expect("generated hand"))
    });
    let mut hand = hand_from_urdf_file(&file, &UrdfOptions::default())
        .expect("generated hand")
        .hand;
    for (a, q) in [(0, 0.0), (4, 0.0), (8, 0.0), (12, 1.3), (13, 0.4)] {
        hand = hand.with_held(a, q).expect("a held angle within limits");
    }
    let angles: Vec<Vec<Real>> = ANGLES.iter().map(|a| a.to_vec()).collect();
    let torques: Vec<Vec<Real>> = vec![vec![0.0, 0.2, 0.1, 0.05]; 3]
        .into_iter()
        .chain([vec![0.0, 0.0, 0.6, 0.05]])
        .collect();
    let friction = FrictionModel::inscribed(0.5, 8).expect("valid");
    let sphere = Object::try_new(
        Shape::sphere(0.05).expect("valid"),
        Isometry3::translation(0.075, 0.0, -0.01),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .expect("valid");
    let opts = ContactOptions {
        tolerance: Some(1e-3),
        palm_contact: false,
    };
    let axes = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
    let first = posture_at(&hand, &sphere, &angles, &opts).expect("no penetration");
    let mut phi = Phi::new(&GraspState::from_posture(
        first,
        &torques,
        friction,
        sphere.weight(),
        sphere.center_of_gravity(),
    ))
    .expect("valid");
    g.sample_size(50);
    g.bench_function("posture_phi_theorem1", |b| {
        b.iter(|| {
            let posture = posture_at(black_box(&hand), &sphere, &angles, &opts).expect("no penetration");
            let mut state = GraspState::from_posture(
                posture,
                &torques,
                friction,
                sphere.weight(),
                sphere.center_of_gravity(),
            );
            state.hold_in_position(&hand).expect("the hand's own posture");
            phi.rebuild(&state).expect("a valid state");
            forceflow::sliding::sliding_test(
                std::slice::from_ref(&phi),
                &axes,
                forceflow::wrench::Method::Auto,
            )
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

/// A hand of six fingers of four hinges about +y (links 0.04 m, `fromto` capsules of 0.008 m)
/// around the palm, in MJCF (classes) and as its URDF twin.
fn capsule_hand_24() -> (String, String) {
    let mut mjcf = String::from(
        "<mujoco><compiler angle=\"radian\"/><default><joint axis=\"0 1 0\" range=\"-0.5 1.6\"/>\
         <geom type=\"capsule\" size=\"0.008\"/></default><worldbody><body name=\"palm\">\n",
    );
    let mut urdf = String::from("<robot name=\"h24\"><link name=\"palm\"/>\n");
    let mut actuators = String::from("<actuator>");
    for i in 0..6 {
        let a = i as Real * std::f64::consts::PI / 3.0;
        let (x, y) = (0.05 * a.cos(), 0.05 * a.sin());
        let mut parent = "palm".to_string();
        for k in 0..4 {
            let name = format!("f{i}_l{k}");
            let (pos, yaw) = if k == 0 {
                (format!("{x} {y} 0"), a)
            } else {
                ("0 0 0.04".to_string(), 0.0)
            };
            mjcf.push_str(&format!(
                "<body name=\"{name}\" pos=\"{pos}\" euler=\"0 0 {yaw}\"><joint name=\"f{i}_j{k}\"/><geom fromto=\"0 0 0 0 0 0.04\"/>"
            ));
            urdf.push_str(&format!(
                "<link name=\"{name}\"><collision><origin xyz=\"0 0 0.02\"/><geometry><capsule radius=\"0.008\" length=\"0.04\"/></geometry></collision></link>\
                 <joint name=\"f{i}_j{k}\" type=\"revolute\"><parent link=\"{parent}\"/><child link=\"{name}\"/>\
                 <origin xyz=\"{pos}\" rpy=\"0 0 {yaw}\"/><axis xyz=\"0 1 0\"/><limit lower=\"-0.5\" upper=\"1.6\" effort=\"1\" velocity=\"1\"/></joint>\n"
            ));
            actuators.push_str(&format!("<motor joint=\"f{i}_j{k}\"/>"));
            parent = name;
        }
        mjcf.push_str(&format!("<site name=\"f{i}_tip\" pos=\"0 0 0.04\"/>"));
        mjcf.push_str(&"</body>".repeat(4));
        urdf.push_str(&format!(
            "<link name=\"f{i}_tip\"/><joint name=\"f{i}_tipj\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"f{i}_tip\"/><origin xyz=\"0 0 0.04\"/></joint>\n"
        ));
    }
    mjcf.push_str("</body></worldbody>");
    mjcf.push_str(&actuators);
    mjcf.push_str("</actuator></mujoco>\n");
    urdf.push_str("</robot>\n");
    (mjcf, urdf)
}

/// The 24-joint capsule hand: loading it from MJCF and from URDF, and one posture + Phi of
/// each (the same hand: the same time).
fn mjcf_hand(c: &mut Criterion) {
    let (mjcf, urdf) = capsule_hand_24();
    let options = UrdfOptions::default();
    let mut g = c.benchmark_group("capsule_hand_24");
    g.bench_function("load_mjcf", |b| {
        b.iter(|| forceflow::mjcf::hand_from_mjcf(black_box(&mjcf), &options).expect("generated hand"))
    });
    g.bench_function("load_urdf", |b| {
        b.iter(|| forceflow::urdf::hand_from_urdf(black_box(&urdf), &options).expect("generated hand"))
    });
    let hm = forceflow::mjcf::hand_from_mjcf(&mjcf, &options)
        .expect("generated hand")
        .hand;
    let hu = forceflow::urdf::hand_from_urdf(&urdf, &options)
        .expect("generated hand")
        .hand;
    assert_eq!(hm.fingers().len(), 6);
    // Each finger curled by 0.2 rad per joint: its links come within 0.0226 m of the sphere's centre.
    let angles: Vec<Vec<Real>> = vec![vec![-0.2; 4]; 6];
    let torques: Vec<Vec<Real>> = vec![vec![0.2, 0.1, 0.05, 0.02]; 6];
    let friction = FrictionModel::inscribed(0.5, 8).expect("valid");
    let sphere = Object::try_new(
        Shape::sphere(0.022_634_7).expect("valid"),
        Isometry3::translation(0.0, 0.0, 0.06),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .expect("valid");
    let mut phi = Phi::new(&GraspState::from_posture(
        posture_at(&hm, &sphere, &angles, &ContactOptions::default()).expect("a posture"),
        &torques,
        friction,
        sphere.weight(),
        sphere.center_of_gravity(),
    ))
    .expect("valid");
    for (name, hand) in [("posture_phi_mjcf", &hm), ("posture_phi_urdf", &hu)] {
        g.bench_function(name, |b| {
            b.iter(|| posture_and_extremes(&mut phi, black_box(hand), &sphere, &angles, &torques, friction))
        });
    }
    g.finish();
}

criterion_group!(benches, bench, stl_hand, mjcf_hand);
criterion_main!(benches);
