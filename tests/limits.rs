//! Joint limits in the statics: a joint resting on a limit takes a one-sided reaction from its
//! stop (`tau_j + r_j = (J^T f)_j`), checked against closed forms and across solvers.
mod common;
use common::*;
use forceflow::friction::*;
use forceflow::geometry::*;
use forceflow::grasp::*;
use forceflow::math::*;
use forceflow::urdf::{hand_from_urdf_file, UrdfOptions};
use forceflow::wrench::*;

const A: f64 = 0.25;

/// The lever of `common::lever_state` (a joint about +z, its link pressing along +y at 0.25 m)
/// resting on `limit`, under friction `model`, weight (0, 0, -1) at (0, -0.1, 0).
fn lever_at(tau: f64, model: FrictionModel, limit: Option<Limit>) -> GraspState {
    let mut s = lever_state(
        tau,
        model,
        Vector3::new(0.0, 0.0, -1.0),
        Point3::new(0.0, -0.1, 0.0),
    );
    s.at_limit = limit
        .map(|limit| RestingJoint {
            finger: 0,
            joint: 0,
            limit,
        })
        .into_iter()
        .collect();
    s
}

fn models() -> Vec<(FrictionModel, f64)> {
    // (model, the largest tangential force per unit normal force along +x or +z)
    let mu: f64 = 0.3;
    vec![
        // Four edges along +-z, +-x: the full mu.
        (FrictionModel::inscribed(mu, 4).unwrap(), mu),
        (FrictionModel::try_new(mu, 8, ConeKind::Exact).unwrap(), mu),
    ]
}

fn range(e: &Extremes, axis: Axis) -> (Option<f64>, Option<f64>) {
    e.range(axis)
}

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() <= 1e-7 * (1.0 + b.abs()))
}

#[test]
fn a_lever_against_its_stop_matches_the_closed_form() {
    // Balance: tau + r = A f_y, f_y >= 0 (the link pushes along +y), |f_t| <= mu f_y.
    for (model, mu) in models() {
        for method in [Method::Simplex, Method::Clarabel] {
            let solve = |tau: f64, limit: Option<Limit>| {
                Phi::new(&lever_at(tau, model, limit))
                    .unwrap()
                    .extremes_with(method)
            };
            // No stop: f_y = tau / A exactly (the paper's model).
            let PhiOutcome::Bounded(e) = solve(0.5, None) else {
                panic!()
            };
            let (lo, hi) = range(&e, Axis::Fy);
            assert!(close(lo, 0.5 / A) && close(hi, 0.5 / A), "{lo:?} {hi:?}");
            // At the upper limit the stop can only hold the lever back (r <= 0): f_y in
            // [0, tau / A], and the tangential force within mu of it.
            let PhiOutcome::Bounded(e) = solve(0.5, Some(Limit::Upper)) else {
                panic!("{model:?} {method:?}")
            };
            let (lo, hi) = range(&e, Axis::Fy);
            assert!(close(lo, 0.0) && close(hi, 0.5 / A), "upper: {lo:?} {hi:?}");
            let (zlo, zhi) = range(&e, Axis::Fz);
            assert!(
                close(zlo, -1.0 - mu * 0.5 / A) && close(zhi, -1.0 + mu * 0.5 / A),
                "{zlo:?} {zhi:?}"
            );
            // m_z about r_G = (0, -0.1, 0) of f at (0.25, 0, 0): 0.25 f_y - 0.1 f_x >= 0.
            let (mlo, mhi) = range(&e, Axis::Mz);
            assert!(close(mlo, 0.0), "{mlo:?}");
            assert!(close(mhi, (0.25 + 0.1 * mu) * 0.5 / A), "{mhi:?}");
            // At the lower limit the stop holds the lever against the object (r >= 0): f_y in
            // [tau / A, inf), unbounded along +y.
            let PhiOutcome::Unbounded(e) = solve(0.5, Some(Limit::Lower)) else {
                panic!()
            };
            let (lo, hi) = range(&e, Axis::Fy);
            assert!(close(lo, 0.5 / A) && hi.is_none(), "lower: {lo:?} {hi:?}");
            // A torque into the lower stop (tau < 0) is held by the stop alone: f_y in [0, inf);
            // without the stop it has no equilibrium.
            let PhiOutcome::Unbounded(e) = solve(-0.5, Some(Limit::Lower)) else {
                panic!()
            };
            assert!(close(range(&e, Axis::Fy).0, 0.0));
            assert_eq!(solve(-0.5, None), PhiOutcome::Infeasible);
            // A torque away from the upper stop cannot be held there either.
            assert_eq!(solve(-0.5, Some(Limit::Upper)), PhiOutcome::Infeasible);
        }
    }
}

#[test]
fn a_joint_beyond_every_contact_is_held_only_by_its_stop() {
    // Two joints; the contact is on link 0, so joint 1's torque meets only its stop.
    let model = FrictionModel::inscribed(0.3, 8).unwrap();
    let mut s = lever_state(0.5, model, Vector3::new(0.0, 0.0, -1.0), Point3::origin());
    s.fingers[0].joints.push(joint([0.3, 0.0, 0.0], [0.0, 0.0, 1.0]));
    for (tau1, limit, feasible) in [
        (0.1, None, false),
        (0.1, Some(Limit::Upper), true),
        (0.1, Some(Limit::Lower), false),
        (-0.1, Some(Limit::Lower), true),
        (0.0, None, true),
    ] {
        s.fingers[0].torques = vec![0.5, tau1];
        s.at_limit = limit
            .map(|limit| RestingJoint {
                finger: 0,
                joint: 1,
                limit,
            })
            .into_iter()
            .collect();
        for method in [Method::Simplex, Method::Clarabel] {
            let e = Phi::new(&s).unwrap().extremes_with(method);
            assert_eq!(
                e != PhiOutcome::Infeasible,
                feasible,
                "{tau1} {limit:?} {method:?}: {e:?}"
            );
            if let PhiOutcome::Bounded(e) = e {
                // Joint 0 alone sets f_y, as without joint 1.
                let (lo, hi) = range(&e, Axis::Fy);
                assert!(close(lo, 0.5 / A) && close(hi, 0.5 / A), "{lo:?} {hi:?}");
            }
        }
    }
}

/// Two identical levers (fingers 0 and 1) driven by one actuator at ratios 1 and `k`: by virtual
/// work `A f_0 + k A f_1 = tau`; joint 1 (the follower) may rest on `limit`.
fn coupled_levers(k: f64, limit: Option<Limit>) -> GraspState {
    let model = FrictionModel::inscribed(0.3, 8).unwrap();
    let one = lever_state(0.0, model, Vector3::zeros(), Point3::origin());
    let mut s = one.clone();
    s.fingers.push(s.fingers[0].clone());
    for f in &mut s.fingers {
        f.torques.clear();
    }
    s.actuators = vec![ActuatorCommand {
        drives: vec![
            forceflow::kinematics::Drive::direct(0, 0),
            forceflow::kinematics::Drive {
                finger: 1,
                joint: 0,
                ratio: k,
                offset: 0.0,
            },
        ],
        torque: 0.5,
    }];
    s.at_limit = limit
        .map(|limit| RestingJoint {
            finger: 1,
            joint: 0,
            limit,
        })
        .into_iter()
        .collect();
    s
}

#[test]
fn a_follower_at_its_limit_stops_its_actuator_by_virtual_work() {
    let (k, tau) = (2.0, 0.5);
    for method in [Method::Simplex, Method::Clarabel] {
        let fy = |limit| match Phi::new(&coupled_levers(k, limit)).unwrap().extremes_with(method) {
            PhiOutcome::Bounded(e) => range(&e, Axis::Fy),
            PhiOutcome::Unbounded(e) => range(&e, Axis::Fy),
            o => panic!("{o:?}"),
        };
        // No stop: f_0 + f_1 over A f_0 + k A f_1 = tau: from tau / (k A) (all on the follower)
        // to tau / A (all on the leader).
        let (lo, hi) = fy(None);
        assert!(close(lo, tau / (k * A)) && close(hi, tau / A), "{lo:?} {hi:?}");
        // Follower on its upper stop (r_1 <= 0): A f_0 + k (A f_1 - r_1) = tau, so
        // A f_0 + k A f_1 <= tau: from 0 to tau / A.
        let (lo, hi) = fy(Some(Limit::Upper));
        assert!(close(lo, 0.0) && close(hi, tau / A), "{lo:?} {hi:?}");
        // On its lower stop: A f_0 + k A f_1 >= tau, f_1 unbounded; the least total is still
        // tau / (k A).
        let (lo, hi) = fy(Some(Limit::Lower));
        assert!(close(lo, tau / (k * A)) && hi.is_none(), "{lo:?} {hi:?}");
    }
}

fn allegro() -> forceflow::kinematics::Hand {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/allegro_class.urdf");
    let mut hand = hand_from_urdf_file(path, &UrdfOptions::default()).unwrap().hand;
    for (a, q) in [(0, 0.0), (4, 0.0), (8, 0.0), (12, 1.3), (13, 0.4)] {
        hand = hand.with_held(a, q).unwrap();
    }
    hand
}

/// The Allegro-class hand with each finger's two distal joints on one actuator (the distal
/// joint following at 0.8), held as in its figure: a coupled hand whose leaders rest on limits.
fn coupled_allegro() -> forceflow::kinematics::Hand {
    use forceflow::kinematics::{Actuator, Drive};
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/allegro_class.urdf");
    let hand = hand_from_urdf_file(path, &UrdfOptions::default()).unwrap().hand;
    let mut acts = Vec::new();
    for f in 0..4 {
        acts.push(Actuator::try_new(vec![Drive::direct(f, 0)]).unwrap());
        acts.push(Actuator::try_new(vec![Drive::direct(f, 1)]).unwrap());
        let follower = Drive {
            finger: f,
            joint: 3,
            ratio: 0.8,
            offset: 0.0,
        };
        acts.push(Actuator::try_new(vec![Drive::direct(f, 2), follower]).unwrap());
    }
    let mut hand = hand.with_actuators(acts).unwrap();
    for (a, q) in [(0, 0.0), (3, 0.0), (6, 0.0), (9, 1.3), (10, 0.4)] {
        hand = hand.with_held(a, q).unwrap();
    }
    hand
}

/// Tip-rule postures of `hand` around a sphere of radius `r` over a grid of `centres`, as grasp
/// states under `torques` (one per actuator) with reactions on: every state with a joint on a
/// limit.
fn resting_states(
    hand: &forceflow::kinematics::Hand,
    r: f64,
    centres: impl Iterator<Item = Point3>,
    torques: &[f64],
    model: FrictionModel,
) -> Vec<GraspState> {
    let opts = EnvelopOptions {
        tip_contacts: true,
        ..Default::default()
    };
    let mut out = Vec::new();
    for c in centres {
        let obj = Object::try_new(
            Shape::sphere(r).unwrap(),
            Isometry3::translation(c.x, c.y, c.z),
            Vector3::new(0.0, 0.0, -1.0),
        )
        .unwrap();
        let Envelopment::Posture(p) = envelop(hand, &obj, &opts) else {
            continue;
        };
        let s = GraspState::for_hand(hand, p, torques, model, obj.weight(), obj.center_of_gravity()).unwrap();
        if !s.at_limit.is_empty() {
            out.push(s);
        }
    }
    out
}

/// The fast path and clarabel give the same extremes (or the same outcome kind) on every state;
/// returns how many were bounded and how many unbounded (their finite sides compared).
fn assert_methods_agree(states: &[GraspState]) -> (usize, usize) {
    let (mut bounded, mut unbounded) = (0, 0);
    for s in states {
        let phi = Phi::new(s).unwrap();
        let (a, b) = (
            phi.extremes_with(Method::Simplex),
            phi.extremes_with(Method::Clarabel),
        );
        match (&a, &b) {
            (PhiOutcome::Bounded(x), PhiOutcome::Bounded(y))
            | (PhiOutcome::Unbounded(x), PhiOutcome::Unbounded(y)) => {
                bounded += usize::from(matches!(a, PhiOutcome::Bounded(_)));
                unbounded += usize::from(matches!(a, PhiOutcome::Unbounded(_)));
                for k in 0..6 {
                    for (u, v) in [
                        (x.min[k].finite(), y.min[k].finite()),
                        (x.max[k].finite(), y.max[k].finite()),
                    ] {
                        match (u, v) {
                            (Some(u), Some(v)) => {
                                assert!((u - v).abs() <= 1e-6 * (1.0 + v.abs()), "axis {k}: {u} vs {v}")
                            }
                            (None, None) => {}
                            _ => panic!("axis {k}: {u:?} vs {v:?}"),
                        }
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
    (bounded, unbounded)
}

#[test]
fn fast_path_and_clarabel_agree_with_reactions_on_an_uncoupled_and_a_coupled_hand() {
    // The Allegro-class hand (one actuator per joint) in its figure's plane.
    let hand = allegro();
    let torques = [
        0.0, 0.2, 0.1, 0.05, 0.0, 0.2, 0.1, 0.05, 0.0, 0.2, 0.1, 0.05, 0.0, 0.0, 0.6, 0.05,
    ];
    let centres = (0..7).flat_map(|i| {
        (0..7).map(move |j| Point3::new(0.0612 + 0.0064 * i as f64, 0.0, -0.04 + 0.01 * j as f64))
    });
    let model = FrictionModel::inscribed(0.5, 8).unwrap();
    let states = resting_states(&hand, 0.05, centres, &torques, model);
    assert!(states.len() >= 10, "{} Allegro states on a limit", states.len());
    let (bounded, unbounded) = assert_methods_agree(&states);
    assert!(bounded >= 5, "{bounded} bounded, {unbounded} unbounded");
    // With the exact Coulomb cone: the exact fast path (inner pyramid, then its certificate)
    // against clarabel's SOCP.
    let exact: Vec<GraspState> = states
        .iter()
        .map(|s| GraspState {
            friction: s.friction.with_kind(ConeKind::Exact),
            ..s.clone()
        })
        .collect();
    let (bounded, _) = assert_methods_agree(&exact);
    assert!(bounded >= 5, "{bounded} exact bounded");
    // The same postures with reactions off are the paper's model: no joint listed, and a Phi
    // that is never larger.
    let off = hand.clone().with_limit_reactions(false);
    let mut smaller = 0;
    for s in &states {
        let mut plain = s.clone();
        plain.at_limit.clear();
        let (with, without) = (
            Phi::new(s).unwrap().extremes(),
            Phi::new(&plain).unwrap().extremes(),
        );
        if let (
            PhiOutcome::Bounded(w) | PhiOutcome::Unbounded(w),
            PhiOutcome::Bounded(p) | PhiOutcome::Unbounded(p),
        ) = (&with, &without)
        {
            for k in 0..6 {
                if let (Some(a), Some(b)) = (w.min[k].finite(), p.min[k].finite()) {
                    assert!(a <= b + 1e-7 * (1.0 + b.abs()), "min {k}: {a} > {b}");
                    smaller += usize::from(a < b - 1e-6);
                }
                if let (Some(a), Some(b)) = (w.max[k].finite(), p.max[k].finite()) {
                    assert!(a >= b - 1e-7 * (1.0 + b.abs()), "max {k}: {a} < {b}");
                }
            }
        }
    }
    assert!(smaller > 0, "the reactions enlarge some Phi");
    assert!(!off.limit_reactions());

    // The coupled variant: the reactions enter the actuator rows.
    let hand = coupled_allegro();
    assert!(hand.is_coupled());
    let centres = (0..7).flat_map(|i| {
        (0..7).map(move |j| Point3::new(0.0612 + 0.0064 * i as f64, 0.0, -0.04 + 0.01 * j as f64))
    });
    let torques = [0.0, 0.3, 0.01, 0.0, 0.3, 0.01, 0.0, 0.3, 0.01, 0.0, 0.0, 0.3];
    let states = resting_states(&hand, 0.05, centres, &torques, model);
    assert!(states.len() >= 10, "{} coupled states on a limit", states.len());
    assert!(states.iter().all(|s| !s.actuators.is_empty()));
    let (bounded, unbounded) = assert_methods_agree(&states);
    assert!(bounded >= 10, "{bounded} bounded, {unbounded} unbounded");
    // Most of them have no equilibrium without the stops: the link on its lower stop must
    // pass on more torque than its actuator gives.
    let rescued = states
        .iter()
        .filter(|s| {
            let mut plain = (*s).clone();
            plain.at_limit.clear();
            Phi::new(&plain).unwrap().extremes() == PhiOutcome::Infeasible
        })
        .count();
    assert!(rescued >= 10, "{rescued}");
}

#[test]
fn closings_find_the_joints_on_their_limits_and_the_option_turns_them_off() {
    let hand = allegro();
    let obj = Object::try_new(
        Shape::sphere(0.05).unwrap(),
        Isometry3::translation(0.0758, 0.0, -0.01),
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
    let torques = [
        0.0, 0.2, 0.1, 0.05, 0.0, 0.2, 0.1, 0.05, 0.0, 0.2, 0.1, 0.05, 0.0, 0.0, 0.6, 0.05,
    ];
    let model = FrictionModel::inscribed(0.5, 8).unwrap();
    let s = GraspState::for_hand(
        &hand,
        p.clone(),
        &torques,
        model,
        obj.weight(),
        obj.center_of_gravity(),
    )
    .unwrap();
    // Every listed joint sits on that limit (closings leave it exactly there), none is held,
    // and every joint the list leaves out is clear of its limits.
    let tol = forceflow::kinematics::LIMIT_TOLERANCE;
    for (i, f) in hand.fingers().iter().enumerate() {
        for (k, &(lo, hi)) in f.limits().iter().enumerate() {
            let q = p.angles[i][k];
            let listed = s.at_limit.iter().find(|r| (r.finger, r.joint) == (i, k));
            match listed {
                Some(r) => {
                    assert!(lo < hi, "a held joint is not listed");
                    let at = if r.limit == Limit::Lower { lo } else { hi };
                    assert!((q - at).abs() <= tol, "finger {i} joint {k}: {q} vs {at}");
                }
                None => assert!(
                    lo == hi || (q > lo + tol && q < hi - tol),
                    "finger {i} joint {k} at {q} in [{lo}, {hi}]"
                ),
            }
        }
    }
    assert!(!s.at_limit.is_empty());
    let off = hand.with_limit_reactions(false);
    let s0 = GraspState::for_hand(&off, p, &torques, model, obj.weight(), obj.center_of_gravity()).unwrap();
    assert!(s0.at_limit.is_empty());
}

#[test]
fn a_snapshot_carries_the_joints_on_a_limit() {
    let model = FrictionModel::inscribed(0.3, 8).unwrap();
    let s = lever_at(0.5, model, Some(Limit::Upper));
    let snap = forceflow::snapshot::Snapshot::from_state(&s);
    let json = snap.to_json();
    assert!(
        json.contains("\"at_limit\"") && json.contains("\"upper\""),
        "{json}"
    );
    let back = forceflow::snapshot::Snapshot::from_json(&json)
        .unwrap()
        .to_state()
        .unwrap();
    assert_eq!(back.at_limit, s.at_limit);
    // Validation names a joint that is not there, and a joint listed twice.
    let mut bad = s.clone();
    bad.at_limit[0].joint = 3;
    assert!(matches!(Phi::new(&bad), Err(forceflow::Error::OutOfRange { .. })));
    let mut twice = s.clone();
    twice.at_limit.push(RestingJoint {
        limit: Limit::Lower,
        ..s.at_limit[0]
    });
    assert!(matches!(
        Phi::new(&twice),
        Err(forceflow::Error::OutOfRange { .. })
    ));
}

#[test]
fn the_projection_of_a_lever_on_its_upper_stop_is_the_closed_form_triangle() {
    use forceflow::polytope::{projection, ProjectionOptions, ProjectionOutcome, Subspace};
    // f_y in [0, tau / A] = [0, 2] and |f_x| <= mu f_y (the four-edge pyramid's x edges):
    // the triangle (0, 0), (-0.6, 2), (0.6, 2) in (f_x, f_y), of area 1.2.
    let s = lever_at(0.5, FrictionModel::inscribed(0.3, 4).unwrap(), Some(Limit::Upper));
    let phi = Phi::new(&s).unwrap();
    let sub = Subspace::axes(&[Axis::Fx, Axis::Fy]).unwrap();
    let ProjectionOutcome::Bounded(p) = projection(&phi, &sub, &ProjectionOptions::default()) else {
        panic!()
    };
    assert_eq!(p.vertices().len(), 3);
    approx::assert_relative_eq!(p.measure(), 1.2, max_relative = 1e-9);
    // Without the stop: the segment f_y = 2, |f_x| <= 0.6 (one dimension).
    let plain = Phi::new(&lever_at(0.5, FrictionModel::inscribed(0.3, 4).unwrap(), None)).unwrap();
    let out = projection(&plain, &sub, &ProjectionOptions::default());
    let ProjectionOutcome::Degenerate { dimension: 1, points } = out else {
        panic!("{out:?}")
    };
    assert!(points.iter().all(|p| (p[1] - 2.0).abs() < 1e-9), "{points:?}");
}
