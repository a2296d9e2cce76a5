//! Phi: known answers, brute force, solver agreement and cone nesting.
mod common;
use approx::assert_relative_eq;
use common::*;
use forceflow::friction::*;
use forceflow::grasp::*;
use forceflow::math::*;
use forceflow::wrench::*;
use forceflow::Error;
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
        actuators: vec![],
        fingers: vec![FingerState {
            joints: vec![j0, j1],
            torques: tau.to_vec(),
            contacts: vec![c0, c1],
        }],
        palm: vec![],
        friction: FrictionModel::inscribed(0.1, 8).unwrap(),
        weight: Vector3::new(0.0, 0.0, -1.0),
        center_of_gravity: Point3::new(-0.2, 0.0, -0.3),
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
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
fn opposing_contacts_squeeze_without_moving_phi() {
    // Two frictionless contacts on one link whose torques cancel: the squeeze lambda1 = lambda2
    // grows without bound in the LP, but moves no wrench coordinate, so Phi is one point:
    // f_y = lambda1 - lambda2 = 0.2 / 0.3, m_z = 0.3 f_y, every other coordinate 0.
    let s = GraspState {
        actuators: vec![],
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
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    };
    let phi = Phi::new(&s).unwrap();
    let want = [0.0, 0.2 / 0.3, 0.0, 0.0, 0.0, 0.2];
    for method in [Method::Simplex, Method::Clarabel] {
        let PhiOutcome::Bounded(e) = phi.extremes_with(method) else {
            panic!("{method:?}: Phi is a point, so it is bounded")
        };
        for (k, w) in want.iter().enumerate() {
            let (lo, hi) = e.range(Axis::ALL[k]);
            assert_relative_eq!(lo.unwrap(), *w, max_relative = 1e-7, epsilon = 1e-8);
            assert_relative_eq!(hi.unwrap(), *w, max_relative = 1e-7, epsilon = 1e-8);
        }
    }
}

#[test]
fn a_contact_coefficient_replaces_the_models() {
    // The lever with mu = 0.4 at its contact and 0.2 in the model equals the lever with 0.4.
    let mut own = lever(0.5, 0.2, 8);
    own.fingers[0].contacts[0].mu = Some(0.4);
    let model = lever(0.5, 0.4, 8);
    for method in [Method::Simplex, Method::Clarabel] {
        assert_eq!(
            Phi::new(&own).unwrap().extremes_with(method),
            Phi::new(&model).unwrap().extremes_with(method)
        );
    }
    // The same under the exact cone (clarabel's SOCP reads the contact's mu).
    let exact = |mut s: GraspState| {
        s.friction = s.friction.with_kind(ConeKind::Exact);
        Phi::new(&s).unwrap().extremes()
    };
    let (a, b) = (exact(own.clone()), exact(model));
    let (Some(a), Some(b)) = (a.extremes(), b.extremes()) else {
        panic!()
    };
    for k in 0..6 {
        assert_relative_eq!(
            a.max[k].finite().unwrap(),
            b.max[k].finite().unwrap(),
            epsilon = 1e-8
        );
    }
    // f_z's reach is mu f_n = 0.4 * 2 (closed form, exact cone).
    assert_relative_eq!(a.max[2].finite().unwrap(), -1.0 + 0.8, epsilon = 1e-7);
    own.fingers[0].contacts[0].mu = Some(-0.1);
    assert!(matches!(
        Phi::new(&own),
        Err(Error::OutOfRange {
            what: forceflow::Subject::Contact {
                finger: 0,
                contact: 0
            },
            ..
        })
    ));
}

#[test]
fn support_detail_gives_the_forces_and_the_torque_gradient() {
    // The lever: f_y = tau / a, so h(+f_y) = tau / a and d h / d tau = 1 / a = 4.
    let phi = Phi::new(&lever(0.5, 0.2, 8)).unwrap();
    let d = Wrench::ith(1, 1.0);
    let det = phi.support_detail(&d, Method::Simplex);
    let SupportOutcome::Bounded { value, .. } = det.outcome else {
        panic!()
    };
    assert_relative_eq!(value, 2.0, max_relative = 1e-12);
    assert_relative_eq!(det.torque_gradient.unwrap()[0][0], 4.0, max_relative = 1e-12);
    assert_relative_eq!(det.contact_forces[0][0].y, 2.0, max_relative = 1e-12);
    // On random instances: the forces lie in their cones, hold the torques (J^T f = tau) and add
    // up to the optimal wrench; the gradient matches a finite difference of the command.
    let mut rng = Rng(0x51ed);
    let mut checked = 0;
    let mut checked_duals = 0;
    for _ in 0..40 {
        let s = random_state(&mut rng, 2, 2, 2, ConeKind::Inscribed);
        let mut phi = Phi::new(&s).unwrap();
        for d in dirs() {
            let det = phi.support_detail(&d, Method::Simplex);
            let SupportOutcome::Bounded { value, point, .. } = det.outcome else {
                continue;
            };
            // The reference path's gradient (clarabel's duals) is the simplex's where both
            // optima are nondegenerate (a second method).
            let reference = phi.support_detail(&d, Method::Clarabel);
            if let (Some(a), Some(b), false, false) = (
                &det.torque_gradient,
                &reference.torque_gradient,
                det.degenerate,
                reference.degenerate,
            ) {
                for (x, y) in a.concat().iter().zip(b.concat()) {
                    assert!((x - y).abs() <= 1e-6 * (1.0 + x.abs()), "{x} vs {y}");
                }
                checked_duals += 1;
            }
            let mut u = Wrench::new(s.weight.x, s.weight.y, s.weight.z, 0.0, 0.0, 0.0);
            for (f, forces) in s.fingers.iter().zip(&det.contact_forces) {
                let mut tau = DVector::zeros(f.joints.len());
                for (c, fc) in f.contacts.iter().zip(forces) {
                    let (fn_, ft) = (
                        fc.dot(&c.normal),
                        (fc - c.normal.into_inner() * fc.dot(&c.normal)).norm(),
                    );
                    assert!(
                        ft <= s.friction.mu() * fn_ + 1e-9 * (1.0 + fc.norm()),
                        "inside the cone"
                    );
                    tau += forceflow::kinematics::joint_torques(&f.joints, c.link, &c.point, fc);
                    let m = (c.point - s.center_of_gravity).cross(fc);
                    u += Wrench::new(fc.x, fc.y, fc.z, m.x, m.y, m.z);
                }
                for (t, want) in tau.iter().zip(&f.torques) {
                    assert!((t - want).abs() <= 1e-9 * (1.0 + want.abs()), "J^T f = tau");
                }
            }
            assert!((u - point).norm() <= 1e-9 * (1.0 + point.norm()));
            assert!((d.dot(&u) - value).abs() <= 1e-9 * (1.0 + value.abs()));
            let grad = det.torque_gradient.unwrap();
            let h = 1e-7;
            let torques = s.torques();
            for i in 0..torques.len() {
                for k in 0..torques[i].len() {
                    let mut t = torques.clone();
                    t[i][k] += h;
                    phi.set_torques(&t).unwrap();
                    let plus = phi.support_with(&d, Method::Simplex);
                    t[i][k] -= 2.0 * h;
                    phi.set_torques(&t).unwrap();
                    let minus = phi.support_with(&d, Method::Simplex);
                    phi.set_torques(&torques).unwrap();
                    // Where the optimal basis changes inside +-h the value is not differentiable:
                    // then the gradient is a subgradient, between the one-sided slopes.
                    if let (
                        SupportOutcome::Bounded { value: vp, .. },
                        SupportOutcome::Bounded { value: vm, .. },
                    ) = (plus, minus)
                    {
                        let (right, left) = ((vp - value) / h, (value - vm) / h);
                        let (lo, hi) = (left.min(right), left.max(right));
                        let tol = 1e-5 * (1.0 + grad[i][k].abs());
                        assert!(
                            grad[i][k] >= lo - tol && grad[i][k] <= hi + tol,
                            "{left} {} {right}",
                            grad[i][k]
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 100, "{checked}");
    assert!(checked_duals > 50, "{checked_duals}");
}

#[test]
fn origin_membership_agrees_on_both_paths() {
    let mut rng = Rng(0xfeed);
    let mut seen = std::collections::HashSet::new();
    for _ in 0..80 {
        // Random instances (mostly outside or infeasible), with and without weight.
        let mut s = random_state(&mut rng, 2, 2, 2, ConeKind::Inscribed);
        let phi = Phi::new(&s).unwrap();
        let a = phi.contains_origin_with(Method::Simplex);
        let b = phi.contains_origin_with(Method::Clarabel);
        assert_eq!(a, b, "{s:?}");
        seen.insert(format!("{a:?}"));
        s.weight = Vector3::zeros();
        let phi = Phi::new(&s).unwrap();
        assert_eq!(
            phi.contains_origin_with(Method::Simplex),
            phi.contains_origin_with(Method::Clarabel)
        );
    }
    assert!(
        seen.contains("Outside") && seen.contains("Infeasible"),
        "{seen:?}"
    );
    // The lever balances a weight of (0, -2, 0) at the contact point exactly (both paths).
    let mut s = lever(0.5, 0.2, 8);
    s.weight = Vector3::new(0.0, -2.0, 0.0);
    s.center_of_gravity = Point3::new(0.25, 0.0, 0.0);
    for method in [Method::Simplex, Method::Clarabel] {
        assert_eq!(
            Phi::new(&s).unwrap().contains_origin_with(method),
            Membership::Inside
        );
    }
}

#[test]
fn extremes_keep_min_at_most_max_for_every_cone() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data");
    for file in std::fs::read_dir(dir).unwrap() {
        let path = file.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let text = std::fs::read_to_string(path).unwrap();
        let base = forceflow::snapshot::Snapshot::from_json(&text)
            .unwrap()
            .to_state()
            .unwrap();
        for kind in [ConeKind::Inscribed, ConeKind::Circumscribed, ConeKind::Exact] {
            let s = GraspState {
                friction: base.friction.with_kind(kind),
                ..base.clone()
            };
            for method in [Method::Simplex, Method::Clarabel] {
                if let Some(e) = Phi::new(&s).unwrap().extremes_with(method).extremes() {
                    for k in 0..6 {
                        if let (Some(lo), Some(hi)) = e.range(Axis::ALL[k]) {
                            assert!(lo <= hi, "{kind:?} {method:?}: {lo} > {hi}");
                        }
                    }
                }
            }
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
    // Errors name where they are.
    let mut s = lever(0.5, 0.2, 8);
    s.fingers[0].torques[0] = f64::INFINITY;
    assert!(matches!(
        Phi::new(&s),
        Err(Error::NonFinite {
            what: forceflow::Subject::Torques { finger: 0 }
        })
    ));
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
