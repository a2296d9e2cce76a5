//! Theorem 1: verdicts on known cases and invariance under rigid motions.
mod common;
use approx::assert_relative_eq;
use common::*;
use forceflow::friction::*;
use forceflow::grasp::*;
use forceflow::math::*;
use forceflow::sliding::*;
use forceflow::wrench::*;
use forceflow::Error;
use proptest::prelude::*;

fn lever(tau: f64, weight: Vector3) -> GraspState {
    lever_state(
        tau,
        FrictionModel::inscribed(0.2, 8).unwrap(),
        weight,
        Point3::new(0.25, 0.1, 0.0),
    )
}

fn axis(k: usize) -> UnitVector3 {
    UnitVector3::new_normalize(Vector3::ith(k, 1.0))
}

#[test]
fn lever_verdicts() {
    // f_y = tau / a = 2 (pushed to +y); f_z = -w + [-0.4, 0.4]: slides down for w = 1, undetermined
    // for w = 0.3; f_x in [-0.4, 0.4]: undetermined.
    let phi = Phi::new(&lever(0.5, Vector3::new(0.0, 0.0, -1.0))).unwrap();
    let out = sliding_test(
        std::slice::from_ref(&phi),
        &[axis(0), axis(1), axis(2)],
        Method::Auto,
    );
    let v: Vec<_> = out.iter().map(|o| *o.verdict().unwrap()).collect();
    assert_eq!(v[0].slides, None);
    assert_eq!(v[1].slides, Some(Sense::Positive));
    assert_relative_eq!(v[1].min_min, 2.0, max_relative = 1e-9);
    assert_eq!(v[2].slides, Some(Sense::Negative));
    assert_relative_eq!(v[2].max_max, -1.0 + 0.4, max_relative = 1e-9);
    let light = Phi::new(&lever(0.5, Vector3::new(0.0, 0.0, -0.3))).unwrap();
    let out = theorem1(std::slice::from_ref(&light), &Vector3::z()).unwrap();
    assert_eq!(out.verdict().unwrap().slides, None);
    // Over both orientations (weights) the min of mins and max of maxes are taken.
    let both = theorem1(&[phi, light], &Vector3::z()).unwrap();
    let v = both.verdict().unwrap();
    assert_relative_eq!(v.min_min, -1.4, max_relative = 1e-9);
    assert_relative_eq!(v.max_max, 0.1, max_relative = 1e-9);
    assert_eq!(v.slides, None);
}

#[test]
fn two_finger_pinch_slides_toward_the_stronger_finger() {
    // Two one-joint fingers squeeze a block along x; the stronger one wins: f_x > 0 always.
    let finger = |x: f64, tau: f64, n: f64| FingerState {
        joints: vec![joint([x, 0.0, 0.3], [0.0, -n, 0.0])],
        torques: vec![tau],
        contacts: vec![contact(0, [x * 0.2, 0.0, 0.0], [n, 0.0, 0.0])],
    };
    let s = GraspState {
        actuators: vec![],
        fingers: vec![finger(-0.3, 0.6, 1.0), finger(0.3, 0.3, -1.0)],
        palm: vec![],
        friction: FrictionModel::inscribed(0.1, 8).unwrap(),
        weight: Vector3::zeros(),
        center_of_gravity: Point3::origin(),
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    };
    let phi = Phi::new(&s).unwrap();
    let out = theorem1(&[phi], &Vector3::x()).unwrap();
    let v = out.verdict().unwrap();
    assert_eq!(v.slides, Some(Sense::Positive), "{v:?}");
    // Each finger's torque is 0.3 f_n + 0.24 f_z (arms: 0.3 vertical, 0.24 horizontal from its
    // joint), with f_z = +-mu f_n at the pyramid's extreme edges (edge 0 and edge L/2 lie in the
    // x-z plane). So finger 1 presses with f_n in [0.6 / (0.3 + 0.24 mu), 0.6 / (0.3 - 0.24 mu)],
    // finger 2 with f_n in [0.3 / (0.3 + 0.24 mu), 0.3 / (0.3 - 0.24 mu)] (without friction:
    // exactly 2 N and 1 N), and f_x = f_n1 - f_n2.
    let (lo, hi) = (0.3 + 0.24 * 0.1, 0.3 - 0.24 * 0.1);
    assert_relative_eq!(v.min_min, 0.6 / lo - 0.3 / hi, max_relative = 1e-9);
    assert_relative_eq!(v.max_max, 0.6 / hi - 0.3 / lo, max_relative = 1e-9);
    // Frictionless: a single point, f_x = 2 - 1.
    let frictionless = GraspState {
        friction: FrictionModel::inscribed(0.0, 8).unwrap(),
        ..s
    };
    let v0 = *theorem1(&[Phi::new(&frictionless).unwrap()], &Vector3::x())
        .unwrap()
        .verdict()
        .unwrap();
    assert_relative_eq!(v0.min_min, 1.0, max_relative = 1e-9);
    assert_relative_eq!(v0.max_max, 1.0, max_relative = 1e-9);
}

#[test]
fn empty_set_and_infeasible_are_reported() {
    assert_eq!(
        theorem1(&[], &Vector3::z()).unwrap(),
        SlidingOutcome::NoOrientations
    );
    let ok = Phi::new(&lever(0.5, Vector3::new(0.0, 0.0, -1.0))).unwrap();
    let bad = Phi::new(&lever(-0.5, Vector3::new(0.0, 0.0, -1.0))).unwrap();
    assert_eq!(
        theorem1(&[ok, bad], &Vector3::z()).unwrap(),
        SlidingOutcome::Infeasible { orientation: 1 }
    );
    assert!(matches!(
        theorem1(&[], &Vector3::zeros()),
        Err(Error::ZeroVector { .. })
    ));
}

#[test]
fn unbounded_is_reported() {
    let mut s = lever(0.5, Vector3::new(0.0, 0.0, -1.0));
    s.palm.push(PalmContact {
        point: Point3::new(0.25, 0.1, 0.1),
        normal: unit(0.0, 0.0, -1.0),
        generators: None,
        mu: None,
    });
    let out = theorem1(&[Phi::new(&s).unwrap()], &Vector3::z()).unwrap();
    assert_eq!(
        out,
        SlidingOutcome::Unbounded {
            orientation: 0,
            side: Sense::Negative
        }
    );
}

fn moved(s: &GraspState, iso: &Isometry3) -> GraspState {
    GraspState {
        actuators: vec![],
        fingers: s
            .fingers
            .iter()
            .map(|f| FingerState {
                joints: f.joints.iter().map(|j| j.transformed(iso)).collect(),
                torques: f.torques.clone(),
                contacts: f
                    .contacts
                    .iter()
                    .map(|c| {
                        // The scene moves rigidly, cones included: the default tangent basis is
                        // world-fixed, so carry the original pyramid's edges along explicitly.
                        let Some(g) = s.friction.generators(&c.normal) else {
                            unreachable!()
                        };
                        let generators = Some(g.iter().map(|g| iso.rotation * *g).collect());
                        Contact {
                            link: c.link,
                            point: iso * c.point,
                            normal: iso.rotation * c.normal,
                            generators,
                            mu: None,
                        }
                    })
                    .collect(),
            })
            .collect(),
        palm: vec![],
        friction: s.friction,
        weight: iso.rotation * s.weight,
        center_of_gravity: iso * s.center_of_gravity,
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn rigid_motion_leaves_verdicts_unchanged(seed in 1u64..u64::MAX, ax in -1.0..1.0f64, ay in -1.0..1.0f64,
                                               az in -1.0..1.0f64, t in -1.0..1.0f64) {
        let mut rng = Rng(seed);
        let states: Vec<GraspState> = (0..2).map(|_| random_state(&mut rng, 2, 2, 2, ConeKind::Inscribed)).collect();
        let iso = Isometry3::new(Vector3::new(t, -t, 0.5 * t), Vector3::new(ax, ay, az) * 2.0);
        let e: Vec<UnitVector3> = (0..3).map(|k| UnitVector3::new_normalize(Vector3::ith(k, 1.0) + Vector3::new(0.1, 0.2, 0.3))).collect();
        let e_moved: Vec<UnitVector3> = e.iter().map(|e| iso.rotation * *e).collect();
        let phis: Vec<Phi> = states.iter().map(|s| Phi::new(s).unwrap()).collect();
        let phis_moved: Vec<Phi> = states.iter().map(|s| Phi::new(&moved(s, &iso)).unwrap()).collect();
        let a = sliding_test(&phis, &e, Method::Auto);
        let b = sliding_test(&phis_moved, &e_moved, Method::Auto);
        for (x, y) in a.iter().zip(&b) {
            match (x, y) {
                (SlidingOutcome::Verdict(x), SlidingOutcome::Verdict(y)) => {
                    prop_assert_eq!(x.slides, y.slides);
                    prop_assert!((x.min_min - y.min_min).abs() < 1e-7 * (1.0 + x.min_min.abs()));
                    prop_assert!((x.max_max - y.max_max).abs() < 1e-7 * (1.0 + x.max_max.abs()));
                }
                _ => prop_assert_eq!(x, y),
            }
        }
    }
}

fn bounded(value: f64, scale: f64) -> SupportOutcome {
    SupportOutcome::Bounded {
        value,
        point: Wrench::zeros(),
        scale,
        gap: 0.0,
        accuracy: Accuracy::Full,
    }
}

#[test]
fn lp_noise_is_not_an_arrow_and_the_band_scales() {
    // f_e in [1e-13, 2e-13]: noise next to terms of 10 N is undetermined...
    let mut t = Theorem1::new(&[axis(0)]);
    t.add_supports(&[bounded(-1e-13, 10.0), bounded(2e-13, 10.0)]);
    let v = *t.outcome(0).verdict().unwrap();
    assert_eq!(v.slides, None);
    assert_eq!(v.tolerance, SIGN_REL * 10.0);
    // ... while the same values, with terms of 1e-6 N, are a real micro-newton-scale force.
    let mut t = Theorem1::new(&[axis(0)]);
    t.add_supports(&[bounded(-1e-13, 1e-6), bounded(2e-13, 1e-6)]);
    assert_eq!(t.outcome(0).verdict().unwrap().slides, Some(Sense::Positive));
    // The band is symmetric: an arrow toward -e only below -tol.
    assert_eq!(
        SlidingVerdict::from_values(-3.0, -1.0, 0.5).slides,
        Some(Sense::Negative)
    );
    assert_eq!(SlidingVerdict::from_values(-3.0, -0.4, 0.5).slides, None);
    assert_eq!(SlidingVerdict::from_values(0.4, 3.0, 0.5).slides, None);
    // The product test underflowed here: 1e-200 * 1e-200 = 0; the band does not.
    assert_eq!(
        SlidingVerdict::from_values(1e-200, 2e-200, 1e-210).slides,
        Some(Sense::Positive)
    );
}

/// A NaN (or infinite) support value, scale or gap is no verdict: `min`/`max` would drop it and
/// leave the verdict to the other orientation (here it would say "slides along +e").
#[test]
fn a_non_finite_support_value_is_undetermined_never_dropped() {
    for bad in [
        bounded(f64::NAN, 1.0),
        bounded(f64::INFINITY, 1.0),
        bounded(1.0, f64::NAN),
        SupportOutcome::Bounded {
            value: 1.0,
            point: Wrench::zeros(),
            scale: 1.0,
            gap: f64::NAN,
            accuracy: Accuracy::Full,
        },
    ] {
        let mut t = Theorem1::new(&[axis(0)]);
        t.add_supports(&[bounded(-1.0, 1.0), bounded(2.0, 1.0)]);
        assert_eq!(t.outcome(0).verdict().unwrap().slides, Some(Sense::Positive));
        t.add_supports(&[bounded(-1.0, 1.0), bad.clone()]);
        assert_eq!(
            t.outcome(0),
            SlidingOutcome::Undetermined {
                orientation: 1,
                reason: UndeterminedReason::NonFinite
            },
            "{bad:?}"
        );
    }
}

/// A simplex optimum whose error bound did not close (a value or a ray) is no verdict either:
/// the direction is undetermined with its own reason, whatever the other orientations say.
#[test]
fn an_unproven_support_value_is_undetermined() {
    for bad in [
        SupportOutcome::Bounded {
            value: 1.0,
            point: Wrench::zeros(),
            scale: 1.0,
            gap: 0.0,
            accuracy: Accuracy::Unproven,
        },
        SupportOutcome::Unbounded {
            ray: Wrench::ith(0, 1.0),
            accuracy: Accuracy::Unproven,
        },
    ] {
        let mut t = Theorem1::new(&[axis(0)]);
        t.add_supports(&[bounded(-1.0, 1.0), bounded(2.0, 1.0)]);
        t.add_supports(&[bounded(-1.0, 1.0), bad.clone()]);
        let o = t.outcome(0);
        assert_eq!(
            o,
            SlidingOutcome::Undetermined {
                orientation: 1,
                reason: UndeterminedReason::UnprovenBound
            },
            "{bad:?}"
        );
        assert!(o.verdict().is_none());
    }
    assert_eq!(UndeterminedReason::UnprovenBound.code(), "unproven_bound");
}

#[test]
fn the_first_failing_orientation_decides_each_direction() {
    // Orientation 0 is unbounded along -z only; orientation 1 is infeasible.
    let mut t = Theorem1::new(&[axis(0), axis(2)]);
    let unbounded = SupportOutcome::Unbounded {
        ray: Wrench::ith(2, -1.0),
        accuracy: Accuracy::Full,
    };
    t.add_supports(&[bounded(1.0, 1.0), bounded(2.0, 1.0), unbounded, bounded(0.0, 1.0)]);
    assert_eq!(
        t.first_failure(),
        Some(&SlidingOutcome::Unbounded {
            orientation: 0,
            side: Sense::Negative
        })
    );
    assert!(t.outcome(0).verdict().is_some());
    t.add_supports(&[
        SupportOutcome::Infeasible,
        SupportOutcome::Infeasible,
        SupportOutcome::Infeasible,
        SupportOutcome::Infeasible,
    ]);
    assert_eq!(t.outcome(0), SlidingOutcome::Infeasible { orientation: 1 });
    assert_eq!(
        t.outcome(1),
        SlidingOutcome::Unbounded {
            orientation: 0,
            side: Sense::Negative
        }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    /// Every cone kind on its default path (the simplex for pyramids, the exact fast path for
    /// Coulomb cones): forces times `k`, lengths times `l`, from 1e-6 to 1e6 each.
    #[test]
    fn verdicts_are_invariant_under_units(seed in 1u64..u64::MAX, k_exp in -6i32..=6, l_exp in -6i32..=6, kind in 0usize..3) {
        let (k, l) = (10f64.powi(k_exp), 10f64.powi(l_exp));
        let mut rng = Rng(seed);
        let kind = [ConeKind::Inscribed, ConeKind::Circumscribed, ConeKind::Exact][kind];
        let s = random_state(&mut rng, 2, 2, 2, kind);
        let e: Vec<UnitVector3> = (0..3).map(axis).collect();
        let a = sliding_test(&[Phi::new(&s).unwrap()], &e, Method::Auto);
        let b = sliding_test(&[Phi::new(&scaled(&s, k, l)).unwrap()], &e, Method::Auto);
        for (x, y) in a.iter().zip(&b) {
            match (x, y) {
                (SlidingOutcome::Verdict(x), SlidingOutcome::Verdict(y)) => {
                    prop_assert_eq!(x.slides, y.slides);
                    for (p, q) in [(x.min_min, y.min_min), (x.max_max, y.max_max)] {
                        prop_assert!((q - k * p).abs() <= 1e-9 * k * (x.tolerance / 1e-9 + p.abs()), "{:?}: {} vs {} (k = {})", kind, q, k * p, k);
                    }
                }
                (x, y) => prop_assert_eq!(std::mem::discriminant(x), std::mem::discriminant(y), "{:?} vs {:?}", x, y),
            }
        }
    }
}

#[test]
fn solver_trouble_is_reported_not_a_verdict() {
    let mut t = Theorem1::new(&[axis(1)]);
    t.add_supports(&[bounded(-1.0, 1.0), bounded(2.0, 1.0)]);
    t.add_supports(&[
        SupportOutcome::SolverTrouble(SolverTrouble::MaxIterations),
        bounded(2.0, 1.0),
    ]);
    assert_eq!(
        t.outcome(0),
        SlidingOutcome::SolverTrouble {
            orientation: 1,
            trouble: SolverTrouble::MaxIterations
        }
    );
    assert_eq!(
        Theorem1::new(&[axis(1)]).outcome(0),
        SlidingOutcome::NoOrientations
    );
}

/// A reused accumulator (`Theorem1::reset`) gives what a fresh one gives, grasp after grasp
/// with other directions in between.
#[test]
fn a_reset_accumulator_equals_a_fresh_one() {
    use forceflow::geometry::{envelop, EnvelopOptions, Envelopment};
    use forceflow::sliding::Theorem1;
    use forceflow::wrench::{Method, Phi};
    let dirs = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
    let mut reused = Theorem1::new(&[Vector3::z_axis()]);
    let mut seen = 0;
    for (x, y) in [(0.0, 0.0), (0.03, -0.02), (-0.05, 0.06), (0.08, 0.1)] {
        let obj = forceflow::paper::sphere(forceflow::math::Point3::new(x, y, -0.25));
        let Envelopment::Posture(p) = envelop(&forceflow::paper::hand(), &obj, &EnvelopOptions::default())
        else {
            continue;
        };
        let state = forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        );
        let phi = Phi::new(&state).unwrap();
        let mut fresh = Theorem1::new(&dirs);
        fresh.add(&phi, Method::Auto);
        reused.reset(dirs.iter().map(|e| e.into_inner()));
        reused.add(&phi, Method::Auto);
        assert_eq!(reused.outcomes(), fresh.outcomes());
        assert_eq!(reused.orientations(), 1);
        seen += 1;
    }
    assert!(seen >= 2, "{seen} postures");
}
