//! Coupled hands in every analysis: the BH8-class hand (8 joints, 4 actuators: a spread shared
//! by two fingers, a flexion per finger whose distal joint mimics the proximal one) in
//! diagrams, cells, pipes, transition reports, certification and synthesis, against clarabel
//! and against the coupled grasp state built by hand.

use forceflow::certify::{arrow_counts, certified_diagram, Certification};
use forceflow::diagram::{force_flow, CellState, FlowAxis, Grid, Plane, Scene, ValidScene};
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::{Command, GraspState};
use forceflow::kinematics::Hand;
use forceflow::math::{Isometry3, Point3, Real, Rotation3, Vector3};
use forceflow::pipe::{transition_stability, PipeSampling, VirtualPipe};
use forceflow::sliding::{sliding_test, Sense};
use forceflow::synthesis::{synthesize, MarginWorkspace, PreparedPipe, SynthesisOptions, TorqueBounds};
use forceflow::urdf::{hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::{Method, Phi};
use forceflow::Error;

const COMMAND: [Real; 4] = [0.0, 0.3, 0.3, 0.3];

fn bh8_file() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/bh8_class.urdf")
}

/// The BH8-class hand with its spread held at 0 (fingers 1 and 2 facing finger 3).
fn bh8() -> Hand {
    let h = hand_from_urdf_file(bh8_file(), &UrdfOptions::default()).unwrap();
    assert!(h.hand.is_coupled());
    h.hand.with_held(0, 0.0).unwrap()
}

fn scene(method: Method) -> ValidScene {
    Scene {
        hand: bh8(),
        torques: Command::Actuators(COMMAND.to_vec()),
        object: Object::try_new(
            Shape::sphere(0.035).unwrap(),
            Isometry3::identity(),
            -Vector3::z(),
        )
        .unwrap(),
        friction: forceflow::paper::friction(),
        orientations: vec![Rotation3::identity()],
        envelop: EnvelopOptions {
            palm_contact: false,
            tip_contacts: true,
        },
        method,
        skip_palm_crossing: false,
        torque_tolerance: None,
    }
    .validate()
    .unwrap()
}

fn grid(n: usize) -> Grid {
    Grid {
        plane: Plane::yz(0.0),
        u_range: (-0.05, 0.05),
        v_range: (0.06, 0.16),
        n,
    }
}

fn axes() -> Vec<FlowAxis> {
    ["y", "z"].iter().filter_map(|a| FlowAxis::world(a)).collect()
}

#[test]
fn the_leaders_drive_their_joints_one_to_one_and_holds_respect_followers() {
    let h = hand_from_urdf_file(bh8_file(), &UrdfOptions::default()).unwrap();
    for a in h.hand.actuators() {
        assert_eq!((a.leader().ratio, a.leader().offset), (1.0, 0.0));
    }
    // The distal limit 0.84 is the image of the proximal 2.44: holding at the leader's upper
    // limit is within it (to rounding); a narrower follower limit refuses the hold.
    assert!(h.hand.clone().with_held(1, 2.44).is_ok());
    let text = std::fs::read_to_string(bh8_file())
        .unwrap()
        .replacen("upper=\"0.84\"", "upper=\"0.5\"", 1);
    let narrow = forceflow::urdf::hand_from_urdf(&text, &UrdfOptions::default()).unwrap();
    assert!(matches!(
        narrow.hand.with_held(1, 2.0),
        Err(Error::OutOfRange {
            what: forceflow::Subject::Joint { finger: 0, joint: 2 },
            ..
        })
    ));
    // A per-joint command of a coupled hand is refused with a reason.
    let bad = Scene {
        torques: Command::Joints(vec![vec![0.1; 3], vec![0.1; 3], vec![0.1; 2]]),
        ..scene(Method::Auto).scene().clone()
    };
    assert!(matches!(bad.validate(), Err(Error::Coupling { .. })));
}

#[test]
fn the_coupled_fast_path_agrees_with_clarabel_cell_for_cell() {
    let (fast, reference) = (scene(Method::Auto), scene(Method::Clarabel));
    let a = force_flow(&fast, &grid(12), &axes()).unwrap();
    let b = force_flow(&reference, &grid(12), &axes()).unwrap();
    let mut flows = 0;
    let mut arrows = 0;
    for (x, y) in a.cells.iter().zip(&b.cells) {
        assert_eq!(x.state.code(), y.state.code(), "{}", x.p_g);
        if let (
            CellState::Flow {
                axes: fa,
                force_min,
                force_max,
            },
            CellState::Flow {
                axes: ra,
                force_min: rmin,
                force_max: rmax,
            },
        ) = (&x.state, &y.state)
        {
            flows += 1;
            for (f, r) in fa.iter().zip(ra) {
                assert_eq!(f.symbol(), r.symbol(), "{} axis {}", x.p_g, f.name);
                arrows += usize::from(f.symbol() != "o");
            }
            for (p, q) in force_min
                .iter()
                .zip(rmin.iter())
                .chain(force_max.iter().zip(rmax.iter()))
            {
                assert!((p - q).abs() <= 1e-6 * (1.0 + q.abs()), "{} {p} vs {q}", x.p_g);
            }
        }
    }
    assert!(flows >= 30 && arrows >= 30, "{flows} flow cells, {arrows} arrows");
}

#[test]
fn a_coupled_cell_is_the_coupled_grasp_state_built_by_hand() {
    let sc = scene(Method::Auto);
    let hand = bh8();
    let mut checked = 0;
    for p_g in [
        Point3::new(0.0, 0.0, 0.11),
        Point3::new(0.0, -0.02, 0.12),
        Point3::new(0.0, 0.02, 0.1),
    ] {
        let cell = sc.evaluate(&p_g, &axes()).unwrap();
        let obj = sc.scene().object.placed(&p_g, &Rotation3::identity());
        let Envelopment::Posture(post) = envelop(&hand, &obj, &sc.scene().envelop) else {
            assert_eq!(cell.code(), "outside");
            continue;
        };
        // By hand: every actuator's drives and torque, then the held spread dropped.
        let mut state = GraspState::from_posture_coupled(
            post,
            &hand.actuators(),
            &COMMAND,
            sc.scene().friction,
            obj.weight(),
            obj.center_of_gravity(),
        );
        state.hold_in_position(&hand).unwrap();
        assert_eq!(state.actuators.len(), 3);
        let phi = Phi::new(&state).unwrap();
        let out = sliding_test(&[phi], &[Vector3::y_axis(), Vector3::z_axis()], Method::Clarabel);
        let CellState::Flow { axes, .. } = &cell else {
            panic!("{p_g}: {cell:?}")
        };
        for (a, o) in axes.iter().zip(&out) {
            let v = o.verdict().unwrap();
            assert_eq!(a.verdict.slides, v.slides, "{p_g} {}", a.name);
            assert!((a.verdict.min_min - v.min_min).abs() < 1e-6 * (1.0 + v.min_min.abs()));
            assert!((a.verdict.max_max - v.max_max).abs() < 1e-6 * (1.0 + v.max_max.abs()));
        }
        checked += 1;
    }
    assert_eq!(checked, 3);
}

fn pipe() -> VirtualPipe {
    VirtualPipe {
        base: Point3::new(0.0, 0.0, 0.0),
        t: -Vector3::z_axis(),
        radius: 0.01,
        z_range: (-0.13, -0.11),
        goal: Sense::Positive,
    }
}

const SAMPLING: PipeSampling = PipeSampling {
    sections: 3,
    rings: 1,
    angles: 8,
};

#[test]
fn transition_reports_and_prepared_pipes_agree_on_a_coupled_hand() {
    let sc = scene(Method::Auto);
    let report = transition_stability(&sc, &pipe(), &SAMPLING).unwrap();
    let worst_i = report.condition_i.worst.expect("condition (i) has verdicts");
    // The witness is one cell's margin.
    let axis = FlowAxis {
        name: "t".into(),
        dir: -Vector3::z_axis(),
    };
    let CellState::Flow { axes, .. } = sc.evaluate(&worst_i.p_g, std::slice::from_ref(&axis)).unwrap() else {
        panic!("the witness has a verdict")
    };
    assert_eq!(axes[0].verdict.margin(Sense::Positive), worst_i.margin);
    // The prepared pipe (one assembly per sample, the command as the LP's right-hand side)
    // gives the report's margins.
    let prepared = PreparedPipe::new(&sc, &pipe(), &SAMPLING).unwrap();
    let m = prepared
        .margin(
            &sc.scene().torques,
            Method::Auto,
            None,
            &mut MarginWorkspace::default(),
        )
        .unwrap();
    let (a, b) = (m.condition_i.unwrap().margin, worst_i.margin);
    assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
    if let (Some(w), Some(r)) = (m.condition_ii, report.condition_ii.worst) {
        assert!((w.margin - r.margin).abs() <= 1e-9 * (1.0 + r.margin.abs()));
    }
    assert_eq!(m.stable(), report.stable);
}

#[test]
fn synthesis_per_actuator_on_a_coupled_hand() {
    let sc = scene(Method::Auto);
    let candidates: Vec<PreparedPipe> = [0.005, 0.01, 0.015]
        .iter()
        .map(|&r| PreparedPipe::new(&sc, &VirtualPipe { radius: r, ..pipe() }, &SAMPLING).unwrap())
        .collect();
    // The spread is held: its bounds are not used.
    let bounds = TorqueBounds::per_actuator(vec![0.0, 0.05, 0.05, 0.05], vec![0.0, 0.6, 0.6, 0.6]).unwrap();
    let opts = SynthesisOptions {
        starts: 8,
        refine: 2,
        iterations: 10,
        ..Default::default()
    };
    let s = synthesize(&candidates, &bounds, &opts).unwrap();
    let best = s.best.expect("some candidate has verdicts");
    let Command::Actuators(t) = &best.torques else {
        panic!("{:?}", best.torques)
    };
    assert_eq!(t.len(), 4);
    assert!(t
        .iter()
        .zip(bounds.lower())
        .zip(bounds.upper())
        .all(|((v, lo), hi)| lo <= v && v <= hi));
    // Its margin is the candidate's under that command, and a fresh scene's transition report
    // at that command gives it too.
    let mut ws = MarginWorkspace::default();
    let again = candidates[best.candidate]
        .margin(&best.torques, Method::Auto, None, &mut ws)
        .unwrap();
    assert_eq!(again.worst(), best.margin.worst());
    let fresh = Scene {
        torques: best.torques.clone(),
        ..sc.scene().clone()
    }
    .validate()
    .unwrap();
    let report = transition_stability(&fresh, candidates[best.candidate].pipe(), &SAMPLING).unwrap();
    let worst = [report.condition_i.worst, report.condition_ii.worst]
        .into_iter()
        .flatten()
        .map(|w| w.margin)
        .fold(Real::INFINITY, Real::min);
    let w = best.margin.worst().unwrap();
    assert!((worst - w).abs() <= 1e-9 * (1.0 + w.abs()), "{worst} vs {w}");
    // No worse than the box's centre, where the search starts.
    let centre = bounds.torques(&[0.0, 0.325, 0.325, 0.325]);
    let at_centre = candidates
        .iter()
        .filter_map(|c| c.margin(&centre, Method::Auto, None, &mut ws).unwrap().worst())
        .fold(Real::NEG_INFINITY, Real::max);
    assert!(w >= at_centre, "{w} < {at_centre}");
}

/// A held actuator is no box dimension: the proof over a box whose held spread spans [-1, 1]
/// is the proof over the box with the spread flat, split for split and corner for corner
/// (`2^3` root corners, not `2^4`).
#[test]
fn a_held_actuator_is_no_dimension_of_the_proof() {
    use forceflow::synthesis::{prove_synthesis, ProofOptions};
    let sc = scene(Method::Auto);
    let candidates = [PreparedPipe::new(&sc, &pipe(), &SAMPLING).unwrap()];
    let opts = ProofOptions {
        max_boxes: 3,
        ..Default::default()
    };
    let flat = TorqueBounds::per_actuator(vec![0.0, 0.05, 0.05, 0.05], vec![0.0, 0.6, 0.6, 0.6]).unwrap();
    let wide = TorqueBounds::per_actuator(vec![-1.0, 0.05, 0.05, 0.05], vec![1.0, 0.6, 0.6, 0.6]).unwrap();
    let a = prove_synthesis(&candidates, &flat, &opts, None).unwrap();
    let b = prove_synthesis(&candidates, &wide, &opts, None).unwrap();
    assert_eq!(a.evaluations, b.evaluations);
    assert!(a.evaluations >= 8 && a.evaluations <= 8 + 4 * a.boxes, "{a:?}");
    assert_eq!(
        (a.upper_bound, a.lower_bound, a.boxes),
        (b.upper_bound, b.lower_bound, b.boxes)
    );
}

#[test]
fn certification_takes_a_coupled_hand() {
    let sc = scene(Method::Auto);
    let d = certified_diagram(&sc, &Certification::paper_tilts(), &grid(6), &axes()).unwrap();
    let (certified, model_only) = arrow_counts(&d);
    assert!(certified + model_only > 0);
}

#[test]
fn a_coupled_gripper_file_gets_a_diagram_that_clarabel_confirms() {
    // tests/data/coupled_gripper.urdf: one actuator driving four joints (the second finger
    // mirrors the first, each distal joint follows its proximal at 0.5, offset -0.1), sensor
    // pads on fixed joints beside the tips.
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/coupled_gripper.urdf");
    let h = hand_from_urdf_file(&file, &UrdfOptions::default()).unwrap();
    let acts = h.hand.actuators();
    assert_eq!(acts.len(), 1);
    let ratios: Vec<(Real, Real)> = acts[0].drives().iter().map(|d| (d.ratio, d.offset)).collect();
    assert_eq!(ratios, [(1.0, 0.0), (0.5, -0.1), (1.0, 0.0), (0.5, -0.1)]);
    // The tips are the tip frames, not the pads.
    assert!((h.hand.fingers()[0].tip() - Point3::new(-0.04, 0.0, 0.09)).norm() < 1e-15);
    let scene = |method| {
        Scene {
            hand: h.hand.clone(),
            torques: Command::Actuators(vec![0.5]),
            object: Object::try_new(Shape::sphere(0.02).unwrap(), Isometry3::identity(), -Vector3::z())
                .unwrap(),
            friction: forceflow::paper::friction(),
            orientations: vec![Rotation3::identity()],
            envelop: EnvelopOptions {
                palm_contact: false,
                tip_contacts: true,
            },
            method,
            skip_palm_crossing: false,
            torque_tolerance: None,
        }
        .validate()
        .unwrap()
    };
    let grid = Grid {
        plane: Plane::xz(0.0),
        u_range: (-0.03, 0.03),
        v_range: (0.02, 0.09),
        n: 8,
    };
    let axes: Vec<FlowAxis> = ["x", "z"].iter().filter_map(|a| FlowAxis::world(a)).collect();
    let a = force_flow(&scene(Method::Auto), &grid, &axes).unwrap();
    let b = force_flow(&scene(Method::Clarabel), &grid, &axes).unwrap();
    let mut arrows = 0;
    for (x, y) in a.cells.iter().zip(&b.cells) {
        assert_eq!(x.state.code(), y.state.code(), "{}", x.p_g);
        if let (CellState::Flow { axes: fa, .. }, CellState::Flow { axes: ra, .. }) = (&x.state, &y.state) {
            for (f, r) in fa.iter().zip(ra) {
                assert_eq!(f.symbol(), r.symbol(), "{} {}", x.p_g, f.name);
                arrows += usize::from(f.symbol() != "o");
            }
        }
    }
    assert!(arrows >= 20, "{arrows}");
}
