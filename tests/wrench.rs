//! Phi: known answers, brute force, solver agreement and cone nesting.
mod common;
use approx::assert_relative_eq;
use common::*;
use forceflow::diagram::*;
use forceflow::friction::*;
use forceflow::geometry::*;
use forceflow::grasp::*;
use forceflow::kinematics::*;
use forceflow::math::*;
use forceflow::pipe::*;
use forceflow::sliding::*;
use forceflow::snapshot::*;
use forceflow::wrench::*;
use forceflow::{paper, render, report, Error};
use proptest::prelude::*;

fn lever(tau: f64, mu: f64, edges: usize) -> GraspState {
    let friction = FrictionModel::inscribed(mu, edges).unwrap();
    lever_state(
        tau,
        friction,
        Vector3::new(0.0, 0.0, -1.0),
        Point3::new(0.25, -0.1, 0.0),
    )
}

#[test]
fn lever_closed_form() {
    let (tau, mu, a) = (0.5, 0.2, 0.25);
    for edges in [4, 6, 8, 9] {
        let phi = Phi::new(&lever(tau, mu, edges)).unwrap();
        for method in [Method::Simplex, Method::Clarabel] {
            let PhiOutcome::Bounded(e) = phi.extremes_with(method) else {
                panic!()
            };
            // Normal force fixed by the torque: f_y = tau / a exactly.
            let (lo, hi) = e.range(Axis::Fy);
            assert_relative_eq!(lo.unwrap(), tau / a, max_relative = 1e-8);
            assert_relative_eq!(hi.unwrap(), tau / a, max_relative = 1e-8);
            // Tangent basis for n = +y: t1 = +z, t2 = +x; edge l at angle 2 pi l / L.
            let th = |l: usize| 2.0 * std::f64::consts::PI * l as f64 / edges as f64;
            let zmax = (0..edges).map(|l| th(l).cos()).fold(f64::MIN, f64::max);
            let xmax = (0..edges).map(|l| th(l).sin()).fold(f64::MIN, f64::max);
            let (_, fz) = e.range(Axis::Fz);
            let (_, fx) = e.range(Axis::Fx);
            assert_relative_eq!(fz.unwrap(), -1.0 + mu * tau / a * zmax, max_relative = 1e-7);
            assert_relative_eq!(
                fx.unwrap(),
                mu * tau / a * xmax,
                max_relative = 1e-7,
                epsilon = 1e-9
            );
            // m_z about r_G = p - (0, 0.1, 0)... r = (0, 0.1, 0): m_z = r_x f_y - r_y f_x = -0.1 f_x.
            let (mz_lo, _) = e.range(Axis::Mz);
            assert_relative_eq!(
                mz_lo.unwrap(),
                -0.1 * mu * tau / a * xmax,
                max_relative = 1e-7,
                epsilon = 1e-9
            );
        }
    }
}

#[test]
fn lever_opposite_torque_is_infeasible() {
    let phi = Phi::new(&lever(-0.5, 0.2, 8)).unwrap();
    assert_eq!(phi.extremes_with(Method::Simplex), PhiOutcome::Infeasible);
    assert_eq!(phi.extremes_with(Method::Clarabel), PhiOutcome::Infeasible);
    assert_eq!(phi.contains_origin(), Membership::Infeasible);
}

/// Two-link finger, one frictionless contact per link: Phi is a single point.
fn two_link(tau: [f64; 2]) -> (GraspState, Option<[f64; 2]>) {
    let j0 = joint([0.0; 3], [0.0, 1.0, 0.0]);
    let j1 = joint([0.0, 0.0, -0.4], [0.0, 1.0, 0.0]);
    let c0 = Contact {
        generators: Some(vec![unit(-1.0, 0.0, 0.0)]),
        ..contact(0, [0.0, 0.0, -0.2], [-1.0, 0.0, 0.0])
    };
    let c1 = Contact {
        generators: Some(vec![unit(-1.0, 0.0, 1.0)]),
        ..contact(1, [-0.1, 0.0, -0.5], [-1.0, 0.0, 1.0])
    };
    // Torques by hand: about +y, tau = a . ((p - o) x f).
    let t = |o: [f64; 3], p: [f64; 3], f: Vector3| (Point3::from(p) - Point3::from(o)).cross(&f).y;
    let g0 = Vector3::new(-1.0, 0.0, 0.0);
    let g1 = Vector3::new(-1.0, 0.0, 1.0).normalize();
    let c11 = t([0.0; 3], [0.0, 0.0, -0.2], g0);
    let c12 = t([0.0; 3], [-0.1, 0.0, -0.5], g1);
    let c22 = t([0.0, 0.0, -0.4], [-0.1, 0.0, -0.5], g1);
    let l1 = tau[1] / c22;
    let l0 = (tau[0] - c12 * l1) / c11;
    let state = GraspState {
        fingers: vec![FingerState {
            joints: vec![j0, j1],
            torques: tau.to_vec(),
            contacts: vec![c0, c1],
        }],
        palm: vec![],
        friction: FrictionModel::inscribed(0.1, 8).unwrap(),
        weight: Vector3::new(0.0, 0.0, -1.0),
        center_of_gravity: Point3::new(-0.2, 0.0, -0.3),
    };
    (state, (l0 >= 0.0 && l1 >= 0.0).then_some([l0, l1]))
}

#[test]
fn two_link_single_point() {
    let (state, lam) = two_link([0.5, 0.1]);
    let [l0, l1] = lam.unwrap();
    let g1 = Vector3::new(-1.0, 0.0, 1.0).normalize();
    let f = Vector3::new(-l0, 0.0, 0.0) + g1 * l1 + Vector3::new(0.0, 0.0, -1.0);
    let phi = Phi::new(&state).unwrap();
    for method in [Method::Simplex, Method::Clarabel] {
        let PhiOutcome::Bounded(e) = phi.extremes_with(method) else {
            panic!()
        };
        for k in 0..3 {
            let (lo, hi) = e.range(Axis::ALL[k]);
            assert_relative_eq!(lo.unwrap(), f[k], epsilon = 1e-7);
            assert_relative_eq!(hi.unwrap(), f[k], epsilon = 1e-7);
        }
    }
    assert_eq!(phi.contains_origin(), Membership::Outside);
    // Infeasible: a torque on joint 1 that link 2's contact cannot produce.
    let (state, lam) = two_link([0.5, -0.1]);
    assert!(lam.is_none());
    let phi = Phi::new(&state).unwrap();
    assert_eq!(phi.extremes_with(Method::Simplex), PhiOutcome::Infeasible);
    assert_eq!(phi.extremes_with(Method::Clarabel), PhiOutcome::Infeasible);
}

#[test]
fn palm_contact_makes_phi_unbounded_along_its_normal() {
    let mut s = lever(0.5, 0.2, 8);
    s.palm.push(PalmContact {
        point: Point3::new(0.25, -0.1, 0.1),
        normal: unit(0.0, 0.0, -1.0),
        generators: None,
        mu: None,
    });
    let phi = Phi::new(&s).unwrap();
    for method in [Method::Simplex, Method::Clarabel] {
        let PhiOutcome::Unbounded(e) = phi.extremes_with(method) else {
            panic!("{method:?}")
        };
        let Bound::Infinite { ray } = e.min[Axis::Fz as usize] else {
            panic!()
        };
        assert!(ray[2] < 0.0);
        assert!(e.max[Axis::Fz as usize].finite().is_some());
    }
}

#[test]
fn unbounded_by_opposing_contacts() {
    // Two contacts on one link whose torques cancel: the squeeze is unbounded.
    let s = GraspState {
        fingers: vec![FingerState {
            joints: vec![joint([0.0; 3], [0.0, 0.0, 1.0])],
            torques: vec![0.2],
            contacts: vec![
                contact(0, [0.3, 0.0, 0.0], [0.0, 1.0, 0.0]),
                contact(0, [0.3, 0.0, 0.0], [0.0, -1.0, 0.0]),
            ],
        }],
        palm: vec![],
        friction: FrictionModel::inscribed(0.0, 4).unwrap(),
        weight: Vector3::zeros(),
        center_of_gravity: Point3::origin(),
    };
    let phi = Phi::new(&s).unwrap();
    for method in [Method::Simplex, Method::Clarabel] {
        match phi.extremes_with(method) {
            PhiOutcome::Unbounded(e) => {
                // f_y = lambda1 - lambda2 = 0.2 / 0.3 exactly: the squeeze cancels in f_y.
                let (lo, hi) = e.range(Axis::Fy);
                assert_relative_eq!(lo.unwrap(), 0.2 / 0.3, max_relative = 1e-7);
                assert_relative_eq!(hi.unwrap(), 0.2 / 0.3, max_relative = 1e-7);
            }
            // A pure squeeze changes no coordinate: Phi is a point, so bounded is right too.
            PhiOutcome::Bounded(e) => {
                assert_relative_eq!(e.range(Axis::Fy).0.unwrap(), 0.2 / 0.3, max_relative = 1e-7)
            }
            o => panic!("{o:?}"),
        }
    }
}

#[test]
fn invalid_inputs_are_errors() {
    let mut s = lever(0.5, 0.2, 8);
    s.fingers[0].contacts[0].link = 3;
    assert!(matches!(Phi::new(&s), Err(Error::LinkOutOfRange { link: 3, .. })));
    let mut s = lever(0.5, 0.2, 8);
    s.fingers[0].torques.push(1.0);
    assert!(matches!(
        Phi::new(&s),
        Err(Error::DimensionMismatch {
            expected: 1,
            got: 2,
            ..
        })
    ));
    let mut s = lever(0.5, 0.2, 8);
    s.weight.x = f64::NAN;
    assert!(matches!(Phi::new(&s), Err(Error::NonFinite { .. })));
    let mut s = lever(0.5, 0.2, 8);
    s.fingers[0].contacts[0].generators = Some(vec![]);
    assert!(matches!(Phi::new(&s), Err(Error::EmptyGenerators { .. })));
}

fn dirs() -> Vec<Wrench> {
    (0..12)
        .map(|k| Wrench::ith(k / 2, if k % 2 == 0 { -1.0 } else { 1.0 }))
        .collect()
}

fn check_against_brute(state: &GraspState) {
    let phi = Phi::new(state).unwrap();
    for d in dirs() {
        let brute = brute_support(state, &d);
        for method in [Method::Simplex, Method::Clarabel] {
            let got = phi.support_with(&d, method);
            match (brute, &got) {
                (None, SupportOutcome::Infeasible) => {}
                (Some(None), SupportOutcome::Unbounded { ray, .. }) => assert!(ray.dot(&d) > 0.0),
                (Some(Some(v)), SupportOutcome::Bounded { value, point, .. }) => {
                    assert_relative_eq!(*value, v, max_relative = 1e-6, epsilon = 1e-7);
                    assert_relative_eq!(point.dot(&d), v, max_relative = 1e-6, epsilon = 1e-7);
                }
                (b, g) => panic!("{method:?}: brute {b:?} vs {g:?}"),
            }
        }
    }
}

#[test]
fn brute_force_agrees_on_random_instances() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let (mut feas, mut infeas) = (0, 0);
    for _ in 0..60 {
        let s = random_state(&mut rng, 2, 2, 2, ConeKind::Inscribed);
        check_against_brute(&s);
        match Phi::new(&s).unwrap().extremes() {
            PhiOutcome::Infeasible => infeas += 1,
            _ => feas += 1,
        }
    }
    // The generator must exercise both outcomes.
    assert!(feas > 5 && infeas > 5, "feasible {feas}, infeasible {infeas}");
}

fn nested(a: &Option<Real>, b: &Option<Real>, is_max: bool) -> bool {
    match (a, b) {
        (Some(x), Some(y)) => {
            let tol = 1e-6 * (1.0 + x.abs().max(y.abs()));
            if is_max {
                *x <= y + tol
            } else {
                *x >= y - tol
            }
        }
        (Some(_), None) => true,
        (None, Some(_)) => false,
        (None, None) => true,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]
    #[test]
    fn inscribed_within_exact_within_circumscribed(seed in 1u64..u64::MAX) {
        let mut rng = Rng(seed);
        let ins = random_state(&mut rng, 2, 2, 2, ConeKind::Inscribed);
        let ext = GraspState { friction: ins.friction.with_kind(ConeKind::Exact), ..ins.clone() };
        let cir = GraspState { friction: ins.friction.with_kind(ConeKind::Circumscribed), ..ins.clone() };
        let outs: Vec<PhiOutcome> = [&ins, &ext, &cir].iter().map(|s| Phi::new(s).unwrap().extremes()).collect();
        // Feasibility is monotone in the cone.
        let feasible: Vec<bool> = outs.iter().map(|o| o.extremes().is_some()).collect();
        prop_assert!(!feasible[0] || feasible[1]);
        prop_assert!(!feasible[1] || feasible[2]);
        for w in [0usize, 1] {
            if let (Some(a), Some(b)) = (outs[w].extremes(), outs[w + 1].extremes()) {
                for k in 0..6 {
                    prop_assert!(nested(&a.max[k].finite(), &b.max[k].finite(), true), "max {k}: {a:?} {b:?}");
                    prop_assert!(nested(&a.min[k].finite(), &b.min[k].finite(), false), "min {k}: {a:?} {b:?}");
                }
            }
        }
    }

    #[test]
    fn simplex_agrees_with_clarabel(seed in 1u64..u64::MAX, fingers in 1usize..4, joints in 1usize..4, contacts in 0usize..4) {
        let mut rng = Rng(seed);
        let s = random_state(&mut rng, fingers, joints, contacts, ConeKind::Inscribed);
        let phi = Phi::new(&s).unwrap();
        let a = phi.extremes_with(Method::Simplex);
        let b = phi.extremes_with(Method::Clarabel);
        match (&a, &b) {
            (PhiOutcome::Infeasible, PhiOutcome::Infeasible) => {}
            (PhiOutcome::Bounded(x) | PhiOutcome::Unbounded(x), PhiOutcome::Bounded(y) | PhiOutcome::Unbounded(y)) => {
                for k in 0..6 {
                    for (p, q) in [(x.min[k].finite(), y.min[k].finite()), (x.max[k].finite(), y.max[k].finite())] {
                        match (p, q) {
                            (Some(p), Some(q)) => prop_assert!((p - q).abs() <= 1e-6 * (1.0 + p.abs().max(q.abs())), "{p} vs {q}"),
                            (None, None) => {}
                            _ => prop_assert!(false, "finiteness differs: {a:?} vs {b:?}"),
                        }
                    }
                }
            }
            _ => prop_assert!(false, "status differs: {a:?} vs {b:?}"),
        }
    }
}

#[test]
fn origin_membership_inside_when_the_weight_is_balanced() {
    // The lever holds f_y = tau / a = 2 exactly, f_x and f_z within +-mu * 2 (0 included),
    // and moments vanish about the contact point: a weight of (0, -2, 0) is balanced.
    let mut s = lever(0.5, 0.2, 8);
    s.weight = Vector3::new(0.0, -2.0, 0.0);
    s.center_of_gravity = Point3::new(0.25, 0.0, 0.0);
    assert_eq!(Phi::new(&s).unwrap().contains_origin(), Membership::Inside);
    s.weight = Vector3::new(0.0, -2.1, 0.0);
    assert_eq!(Phi::new(&s).unwrap().contains_origin(), Membership::Outside);
}
