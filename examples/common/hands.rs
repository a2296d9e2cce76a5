//! The real-hand figure: the Allegro-class hand around a sphere, as a force-flow diagram.

use forceflow::diagram::{force_flow, Diagram, FlowAxis, Grid, Plane, Scene};
use forceflow::geometry::{EnvelopOptions, Object, Shape};
use forceflow::math::{Isometry3, Point3, Real, Rotation3, Vector3};
use forceflow::render;
use forceflow::urdf::{hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::Method;

/// The directory of the shipped hands.
pub fn hands_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands")
}

/// The shipped Allegro-class hand file.
pub fn allegro_path() -> std::path::PathBuf {
    hands_dir().join("allegro_class.urdf")
}

/// Sphere radius of the Allegro figure (m).
pub const ALLEGRO_SPHERE: Real = 0.05;
/// Actuator angles held in the Allegro figure (position-held: their torque is free): the three
/// abduction joints at 0 and the thumb's two base joints (1.3 rad, 0.4 rad); every flexion
/// joint closes.
pub const ALLEGRO_HELD: [(usize, Real); 5] = [(0, 0.0), (4, 0.0), (8, 0.0), (12, 1.3), (13, 0.4)];
/// The Allegro figure's torque command, finger by finger (N m): flexion (0.2, 0.1, 0.05) on
/// each finger, (0.6, 0.05) on the thumb; the held joints' entries are not used.
pub const ALLEGRO_TORQUES: [[Real; 4]; 4] = [
    [0.0, 0.2, 0.1, 0.05],
    [0.0, 0.2, 0.1, 0.05],
    [0.0, 0.2, 0.1, 0.05],
    [0.0, 0.0, 0.6, 0.05],
];
/// Friction of the Allegro figure: `mu = 0.5` (rubber fingertips), inscribed, `L = 8`.
pub const ALLEGRO_MU: Real = 0.5;

/// The Allegro figure: the scene (tip rule), its grid in the plane `y = 0` in front of the palm,
/// and the axes shown (`x` toward and away from the palm, `z` along the fingers).
pub fn allegro_figure(n: usize) -> Result<(Diagram, render::Labels), String> {
    let mut hand = hand_from_urdf_file(allegro_path(), &UrdfOptions::default())
        .map_err(|e| e.to_string())?
        .hand;
    for (a, q) in ALLEGRO_HELD {
        hand = hand.with_held(a, q).map_err(|e| e.to_string())?;
    }
    let object = Object::try_new(
        Shape::sphere(ALLEGRO_SPHERE).map_err(|e| e.to_string())?,
        Isometry3::translation(0.07, 0.0, 0.05),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .map_err(|e| e.to_string())?;
    let scene = Scene {
        hand,
        torques: ALLEGRO_TORQUES
            .iter()
            .map(|t| t.to_vec())
            .collect::<Vec<_>>()
            .into(),
        object,
        friction: forceflow::friction::FrictionModel::inscribed(ALLEGRO_MU, 8).map_err(|e| e.to_string())?,
        orientations: vec![Rotation3::identity()],
        envelop: EnvelopOptions {
            palm_contact: false,
            tip_contacts: true,
        },
        method: Method::Auto,
        skip_palm_crossing: false,
        torque_tolerance: None,
    }
    .validate()
    .map_err(|e| e.to_string())?;
    let grid = Grid {
        plane: Plane::xz(0.0),
        u_range: (0.0112 + ALLEGRO_SPHERE, 0.05 + ALLEGRO_SPHERE),
        v_range: (-0.04, 0.02),
        n,
    };
    let axes: Vec<FlowAxis> = ["x", "z"].iter().filter_map(|a| FlowAxis::world(a)).collect();
    let d = force_flow(&scene, &grid, &axes).map_err(|e| e.to_string())?;
    let labels = render::Labels {
        title: format!("Force-flow diagram: Allegro-class hand, sphere R = {ALLEGRO_SPHERE} m"),
        subtitle: format!(
            "y = 0 m, N = {n}, tip rule, tau = (0.2, 0.1, 0.05), thumb (0.6, 0.05) N m, mu = {ALLEGRO_MU}"
        ),
        u_name: "x".into(),
        v_name: "z".into(),
    };
    Ok((d, labels))
}

/// Where the Allegro figure's object sits at a grid point (for the README's words).
pub fn allegro_point(d: &Diagram, i: usize, j: usize) -> Point3 {
    d.grid.point(i, j)
}

/// The `diagram` tool's arguments of the BH8-class figure: the coupled hand (spread held at 0,
/// fingers 1 and 2 facing finger 3) around a 3.5 cm sphere, in the plane `x = 0` across the
/// fingers, tip rule, 0.3 N m on each flexion actuator.
pub fn bh8_args(n: usize) -> Vec<String> {
    let hand = hands_dir().join("bh8_class.urdf");
    [
        format!("--hand={}", hand.display()),
        "--object=sphere:0.035".into(),
        "--plane=yz".into(),
        "--at=0".into(),
        "--range=-0.05,0.05,0.06,0.16".into(),
        format!("--n={n}"),
        "--tip-contacts".into(),
        "--angles=0,_,_,_".into(),
        "--torques=0,0.3,0.3,0.3".into(),
    ]
    .to_vec()
}

/// The scene, grid and axes of the BH8-class figure (what the diagram tool builds from
/// [`bh8_args`]), for timing the diagram alone.
pub fn bh8_scene(n: usize) -> Result<(forceflow::diagram::ValidScene, Grid, Vec<FlowAxis>), String> {
    let hand = hand_from_urdf_file(hands_dir().join("bh8_class.urdf"), &UrdfOptions::default())
        .map_err(|e| e.to_string())?
        .hand
        .with_held(0, 0.0)
        .map_err(|e| e.to_string())?;
    let scene = Scene {
        hand,
        torques: forceflow::grasp::Command::Actuators(vec![0.0, 0.3, 0.3, 0.3]),
        object: Object::try_new(
            Shape::sphere(0.035).map_err(|e| e.to_string())?,
            Isometry3::identity(),
            -Vector3::z(),
        )
        .map_err(|e| e.to_string())?,
        friction: forceflow::friction::FrictionModel::inscribed((std::f64::consts::PI / 18.0).tan(), 8)
            .map_err(|e| e.to_string())?,
        orientations: vec![Rotation3::identity()],
        envelop: EnvelopOptions {
            palm_contact: false,
            tip_contacts: true,
        },
        method: Method::Auto,
        skip_palm_crossing: false,
        torque_tolerance: None,
    }
    .validate()
    .map_err(|e| e.to_string())?;
    let grid = Grid {
        plane: Plane::yz(0.0),
        u_range: (-0.05, 0.05),
        v_range: (0.06, 0.16),
        n,
    };
    let axes = ["y", "z"].iter().filter_map(|a| FlowAxis::world(a)).collect();
    Ok((scene, grid, axes))
}
