//! Reduced-accuracy solves are never verdicts: clarabel forced to `AlmostSolved` and
//! `AlmostPrimalInfeasible` on real problems (through [`crate::wrench::conic::reduced`], on
//! this thread only) yields no arrow, no "no equilibrium" cell, no pipe margin and no
//! certified flag.

use crate::diagram::{AxisFlow, CellState, CellWorkspace, Certainty, FlowAxis};
use crate::grasp::GraspState;
use crate::math::{Point3, Rotation3, Vector3};
use crate::pipe::{PipeSampling, VirtualPipe};
use crate::sliding::{Sense, SlidingOutcome, Theorem1, UndeterminedReason};
use crate::synthesis::{MarginWorkspace, PreparedPipe};
use crate::wrench::conic::reduced::{with, Force};
use crate::wrench::{Accuracy, Membership, Method, Phi, PhiOutcome};

/// Fig. 12's scene on clarabel, and a `p_G` where its full-accuracy cell has an arrow.
fn fig12_clarabel() -> (crate::diagram::ValidScene, Point3, Vec<FlowAxis>) {
    let f = crate::paper::figure("fig12").expect("fig12");
    let scene = crate::diagram::Scene {
        method: Method::Clarabel,
        ..f.scene()
    }
    .validate()
    .expect("valid");
    (scene, Point3::new(-0.05, -0.1, -0.22), f.axes())
}

fn arrows(state: &CellState) -> usize {
    match state {
        CellState::Flow { axes, .. } => axes.iter().filter(|a| a.verdict.slides.is_some()).count(),
        _ => 0,
    }
}

#[test]
fn almost_solved_gives_an_undetermined_cell_where_full_accuracy_gives_an_arrow() {
    let (scene, p, axes) = fig12_clarabel();
    let full = scene.evaluate(&p, &axes).expect("cell");
    assert!(arrows(&full) > 0, "the reference cell has an arrow: {full:?}");
    let reduced = with(Force::AlmostSolved, || scene.evaluate(&p, &axes).expect("cell"));
    assert_eq!(
        reduced,
        CellState::Undetermined {
            orientation: 0,
            reason: UndeterminedReason::ReducedAccuracy
        }
    );
    assert_eq!(reduced.code(), "undetermined");
}

#[test]
fn almost_solved_supports_are_reduced_and_theorem1_refuses_them() {
    let (scene, p, _) = fig12_clarabel();
    let s = scene.scene();
    let obj = s.object.placed(&p, &Rotation3::identity());
    let crate::geometry::Envelopment::Posture(posture) = crate::geometry::envelop(&s.hand, &obj, &s.envelop)
    else {
        panic!("outside U_G")
    };
    let state =
        GraspState::from_command(posture, &s.hand, &s.torques, s.friction, obj.weight(), p).expect("state");
    let phi = Phi::new(&state).expect("phi");
    let out = with(Force::AlmostSolved, || phi.extremes_with(Method::Clarabel));
    let e = out.extremes().expect("non-empty");
    assert_eq!(e.accuracy, Accuracy::Reduced);
    let mut t = Theorem1::new(&[Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()]);
    with(Force::AlmostSolved, || t.add(&phi, Method::Clarabel));
    for j in 0..3 {
        assert_eq!(
            t.outcome(j),
            SlidingOutcome::Undetermined {
                orientation: 0,
                reason: UndeterminedReason::ReducedAccuracy
            }
        );
    }
    // The same Phi at full accuracy has an arrow along z (the reference cell's verdict).
    let mut t = Theorem1::new(&[Vector3::z_axis()]);
    t.add(&phi, Method::Clarabel);
    assert!(t.outcome(0).verdict().is_some_and(|v| v.slides.is_some()));
}

/// The lever of `tests/wrench.rs` with the torque reversed: no contact force can hold it, so
/// Phi is empty (the full-accuracy reference), and the forced solve only almost says so.
fn empty_lever() -> GraspState {
    use crate::friction::FrictionModel;
    use crate::grasp::{Contact, FingerState};
    use crate::kinematics::Joint;
    let joint = Joint::try_new(Point3::origin(), Vector3::z()).expect("joint");
    GraspState {
        actuators: vec![],
        fingers: vec![FingerState {
            joints: vec![joint],
            torques: vec![-0.5],
            contacts: vec![Contact {
                link: 0,
                point: Point3::new(0.25, 0.0, 0.0),
                normal: Vector3::y_axis(),
                generators: None,
                mu: None,
            }],
        }],
        palm: vec![],
        friction: FrictionModel::inscribed(0.2, 8).expect("friction"),
        weight: Vector3::new(0.0, 0.0, -1.0),
        center_of_gravity: Point3::new(0.25, -0.1, 0.0),
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    }
}

#[test]
fn almost_infeasible_is_never_no_equilibrium() {
    let phi = Phi::new(&empty_lever()).expect("phi");
    assert_eq!(phi.extremes_with(Method::Clarabel), PhiOutcome::Infeasible);
    assert_eq!(
        with(Force::AlmostInfeasible, || phi.extremes_with(Method::Clarabel)),
        PhiOutcome::AlmostInfeasible
    );
    assert_eq!(
        with(Force::AlmostInfeasible, || phi
            .contains_origin_with(Method::Clarabel)),
        Membership::Undetermined
    );
    let mut t = Theorem1::new(&[Vector3::z_axis()]);
    with(Force::AlmostInfeasible, || t.add(&phi, Method::Clarabel));
    assert_eq!(
        t.outcome(0),
        SlidingOutcome::Undetermined {
            orientation: 0,
            reason: UndeterminedReason::UncertifiedInfeasible
        }
    );
    let mut t = Theorem1::new(&[Vector3::z_axis()]);
    t.add(&phi, Method::Clarabel);
    assert_eq!(t.outcome(0), SlidingOutcome::Infeasible { orientation: 0 });
}

#[test]
fn a_pipe_margin_never_rests_on_a_reduced_solve() {
    let (scene, _, _) = fig12_clarabel();
    let pipe = VirtualPipe {
        base: Point3::new(0.0, 0.0, -0.22),
        t: Vector3::x_axis(),
        radius: 0.01,
        z_range: (0.0, 0.02),
        goal: Sense::Negative,
    };
    let sampling = PipeSampling {
        sections: 2,
        rings: 1,
        angles: 3,
    };
    let prepared = PreparedPipe::new(&scene, &pipe, &sampling).expect("pipe");
    let command = scene.scene().torques.clone();
    let mut ws = MarginWorkspace::default();
    let full = prepared
        .margin(&command, Method::Clarabel, None, &mut ws)
        .expect("margin");
    assert_eq!(full.undetermined, 0);
    let m = with(Force::AlmostSolved, || {
        prepared.margin(&command, Method::Clarabel, None, &mut ws)
    })
    .expect("margin");
    let inside = prepared.samples().iter().filter(|s| s.phis.is_ok()).count();
    assert!(inside > 0);
    assert_eq!(m.undetermined, inside);
    assert_eq!(m.worst(), None);
    assert!(!m.stable());
}

#[test]
fn an_undetermined_robust_cell_certifies_no_arrow() {
    let (scene, p, axes) = fig12_clarabel();
    let model = scene.evaluate(&p, &axes).expect("cell");
    let CellState::Flow { axes: flow, .. } = &model else {
        panic!("{model:?}")
    };
    let cert = crate::certify::Certification::paper_tilts();
    let robust = cert.robust_scene(&scene).expect("robust");
    let mut ws = CellWorkspace::default();
    // Full accuracy: the model's arrows are certified here (the reference).
    let full = robust.evaluate_in(&p, &axes, &mut ws).expect("cell");
    let certified = |r: &CellState| crate::certify::certainties(flow, r);
    assert!(certified(&full).contains(&Certainty::Certified), "{full:?}");
    let reduced = with(Force::AlmostSolved, || {
        robust.evaluate_in(&p, &axes, &mut ws).expect("cell")
    });
    assert!(matches!(reduced, CellState::Undetermined { .. }), "{reduced:?}");
    let cs = certified(&reduced);
    let with_arrow = |a: &AxisFlow| a.verdict.slides.is_some();
    for (a, c) in flow.iter().zip(&cs) {
        assert_eq!(
            *c,
            if with_arrow(a) {
                Certainty::ModelOnly
            } else {
                Certainty::NoArrow
            }
        );
    }
}

#[test]
fn undetermined_cells_are_drawn_and_counted_apart() {
    let (scene, p, axes) = fig12_clarabel();
    let f = crate::paper::figure("fig12").expect("fig12");
    let grid = crate::diagram::Grid { n: 2, ..f.grid(2) };
    let full = crate::diagram::force_flow(&scene, &grid, &axes).expect("diagram");
    let mut d = full.clone();
    d.cells[0].state = with(Force::AlmostSolved, || scene.evaluate(&p, &axes).expect("cell"));
    let labels = crate::render::Labels {
        title: "t".into(),
        subtitle: String::new(),
        u_name: "x".into(),
        v_name: "y".into(),
    };
    let svg = crate::render::diagram_svg(&d, &labels);
    assert!(svg.contains("no verdict: reduced accuracy or unproven bound"));
    assert_eq!(
        svg.matches(r##"stroke="#7b3fa0""##).count(),
        2,
        "the cell and its legend mark"
    );
    let plain = crate::render::diagram_svg(&full, &labels);
    assert!(!plain.contains("no verdict: reduced accuracy") && !plain.contains("#7b3fa0"));
    let counts = d.state_counts();
    assert!(counts.contains(&("undetermined", 1)));
    let j = crate::report::diagram_json(&d, "t", "sphere");
    assert_eq!(j["counts"]["undetermined"], 1);
    assert_eq!(j["cells"][0]["state"], "undetermined");
    assert_eq!(j["cells"][0]["reason"], "reduced_accuracy");
    assert!(j["cells"][1].get("reason").is_none());
}
