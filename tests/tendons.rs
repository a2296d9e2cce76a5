//! Fixed tendons in the statics: a tendon at a limit of its range supplies a one-sided
//! reaction `lambda * coef` on its joints (`tau_j + lambda coef_j = (J^T f)_j`), checked
//! against closed forms, across solvers, and against the rigid coupling it is not.
mod common;
use common::*;
use forceflow::friction::*;
use forceflow::grasp::*;
use forceflow::math::*;
use forceflow::wrench::*;

// The tendon 0.01 q1 - 0.012 q0 of tests/data/mjcf/tendons.xml's "tie".
const C0: f64 = -0.012;
const C1: f64 = 0.01;

/// Two joints about +z at (0, 0, 0) and (0.2, 0, 0), the link along +x; one contact on the
/// distal link at (0.3, 0, 0) with inward normal `n`; the proximal joint commanded `tau`, the
/// distal one passive (0), the tendon over both at `limit` (or slack).
fn tied(tau: f64, n: [f64; 3], model: FrictionModel, limit: Option<Limit>) -> GraspState {
    GraspState {
        actuators: vec![],
        fingers: vec![FingerState {
            joints: vec![
                joint([0.0; 3], [0.0, 0.0, 1.0]),
                joint([0.2, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ],
            torques: vec![tau, 0.0],
            contacts: vec![contact(1, [0.3, 0.0, 0.0], n)],
        }],
        palm: vec![],
        friction: model,
        weight: Vector3::zeros(),
        center_of_gravity: Point3::new(0.3, -0.1, 0.0),
        at_limit: vec![],
        taut_tendons: limit
            .map(|limit| TautTendon {
                name: "tie".into(),
                finger: 0,
                terms: vec![(1, C1), (0, C0)],
                limit,
            })
            .into_iter()
            .collect(),
        torque_tolerance: vec![],
    }
}

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() <= 1e-7 * (1.0 + b.abs()))
}

#[test]
fn a_taut_tendon_matches_the_closed_form() {
    // Moment arms of a force along +y at (0.3, 0, 0): m0 = 0.3, m1 = 0.1 (m). Taut at its
    // lower limit (lambda >= 0): lambda C1 = f_y m1 and tau + lambda C0 = f_y m0, so
    // f_y = tau / (m0 - C0 m1 / C1) = tau / 0.42, with lambda = 10 f_y >= 0.
    let tau = 0.21;
    let fy = tau / (0.3 - C0 * 0.1 / C1);
    for method in [Method::Simplex, Method::Clarabel] {
        let frictionless = FrictionModel::inscribed(0.0, 4).unwrap();
        let PhiOutcome::Bounded(e) = Phi::new(&tied(tau, [0.0, 1.0, 0.0], frictionless, Some(Limit::Lower)))
            .unwrap()
            .extremes_with(method)
        else {
            panic!("{method:?}")
        };
        let (lo, hi) = e.range(Axis::Fy);
        assert!(
            close(lo, fy) && close(hi, fy),
            "{method:?}: {lo:?} {hi:?} vs {fy}"
        );
        // m_z about r_G = (0.3, -0.1, 0): (p - r_G) x f = (0, 0.1, 0) x (0, f_y, 0) = 0.
        let (mlo, mhi) = e.range(Axis::Mz);
        assert!(close(mlo, 0.0) && close(mhi, 0.0), "{mlo:?} {mhi:?}");
    }
    // With friction mu along +-x: f_x = t, |t| <= mu f_y; f_x moves both moment arms by
    // nothing (the point lies on the x axis), so f_y stays tau / 0.42 and f_x spans +-mu f_y.
    let mu = 0.3;
    for model in [
        FrictionModel::inscribed(mu, 4).unwrap(),
        FrictionModel::try_new(mu, 8, ConeKind::Exact).unwrap(),
    ] {
        for method in [Method::Simplex, Method::Clarabel] {
            let PhiOutcome::Bounded(e) = Phi::new(&tied(tau, [0.0, 1.0, 0.0], model, Some(Limit::Lower)))
                .unwrap()
                .extremes_with(method)
            else {
                panic!()
            };
            let (lo, hi) = e.range(Axis::Fy);
            assert!(close(lo, fy) && close(hi, fy), "{lo:?} {hi:?}");
            let (xlo, xhi) = e.range(Axis::Fx);
            assert!(
                close(xlo, -mu * fy) && close(xhi, mu * fy),
                "{model:?} {method:?}: {xlo:?} {xhi:?}"
            );
        }
    }
}

#[test]
fn the_reaction_is_one_sided_and_absent_when_slack() {
    let frictionless = FrictionModel::inscribed(0.0, 4).unwrap();
    let phi = |limit| {
        Phi::new(&tied(0.21, [0.0, 1.0, 0.0], frictionless, limit))
            .unwrap()
            .extremes()
    };
    // At the upper limit the tendon can only pull the other way (lambda <= 0), but holding the
    // pressed distal link needs lambda = 10 f_y > 0: no equilibrium, where a rigid coupling
    // (lambda of either sign) would have one.
    assert!(
        matches!(phi(Some(Limit::Upper)), PhiOutcome::Infeasible),
        "{:?}",
        phi(Some(Limit::Upper))
    );
    // Slack, the passive distal joint holds nothing: f_y m1 = 0, so f_y = 0 and tau = 0.
    assert!(matches!(phi(None), PhiOutcome::Infeasible));
    // The same equilibrium as a mimic coupling q1 = 1.2 q0 + c (the rigid line of the taut
    // tendon) when lambda has the sign the limit allows: f_y (m0 + 1.2 m1) = tau.
    let rigid = GraspState {
        actuators: vec![ActuatorCommand {
            drives: vec![
                forceflow::kinematics::Drive::direct(0, 0),
                forceflow::kinematics::Drive {
                    finger: 0,
                    joint: 1,
                    ratio: -C0 / C1,
                    offset: 0.0,
                },
            ],
            torque: 0.21,
        }],
        ..tied(0.0, [0.0, 1.0, 0.0], frictionless, None)
    };
    let mut rigid = rigid;
    rigid.fingers[0].torques.clear();
    let (PhiOutcome::Bounded(a), PhiOutcome::Bounded(b)) =
        (Phi::new(&rigid).unwrap().extremes(), phi(Some(Limit::Lower)))
    else {
        panic!()
    };
    assert!(close(a.range(Axis::Fy).0, b.range(Axis::Fy).0.unwrap()));
}
