//! Torque derivatives of Theorem 1's values against central finite differences of the values.
mod common;
use common::*;
use forceflow::friction::ConeKind;
use forceflow::math::*;
use forceflow::sensitivity::torque_gradients;
use forceflow::wrench::*;

/// The full-accuracy value of an exact-cone Phi on its certificate path (Newton to 1e-13).
fn exact_value(phi: &Phi, d: &Wrench) -> Option<f64> {
    match phi.support_with(d, Method::Auto) {
        SupportOutcome::Bounded {
            value,
            accuracy: Accuracy::Full,
            ..
        } => Some(value),
        _ => None,
    }
}

fn value(phi: &Phi, d: &Wrench) -> Option<f64> {
    match phi.support_with(d, Method::Simplex) {
        SupportOutcome::Bounded { value, .. } => Some(value),
        _ => None,
    }
}

#[test]
fn torque_gradients_match_central_differences_where_they_are_differentiable() {
    let mut rng = Rng(0x6a4d_11e5);
    let (mut checked, mut flagged) = (0, 0);
    for _ in 0..400 {
        let fingers = 1 + (rng.next() * 2.0) as usize;
        let s = random_state(&mut rng, fingers, 2, 2, ConeKind::Inscribed);
        let e = UnitVector3::new_normalize(rng.vec(1.0));
        let phi = Phi::new(&s).unwrap();
        let Ok(Ok(g)) = torque_gradients(std::slice::from_ref(&phi), &e) else {
            continue;
        };
        if !(g.min_min.differentiable && g.max_max.differentiable) {
            flagged += 1;
            continue;
        }
        let e6 = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
        let tau: Vec<Vec<f64>> = s.fingers.iter().map(|f| f.torques.clone()).collect();
        let flat: Vec<f64> = tau.concat();
        let mut ok = true;
        for (j, tj) in flat.iter().enumerate() {
            let h = 1e-7 * (1.0 + tj.abs());
            let at = |dt: f64| {
                let mut t = tau.clone();
                let (fi, k) = (j / 2, j % 2);
                t[fi][k] += dt;
                let mut p = phi.clone();
                p.set_torques(&t).unwrap();
                (value(&p, &(-e6)).map(|v| -v), value(&p, &e6))
            };
            let (lo_p, hi_p) = at(h);
            let (lo_m, hi_m) = at(-h);
            let (Some(a), Some(b), Some(c), Some(d)) = (lo_p, lo_m, hi_p, hi_m) else {
                ok = false;
                break;
            };
            let fd_min = (a - b) / (2.0 * h);
            let fd_max = (c - d) / (2.0 * h);
            let tol = |g: f64| 1e-5 * (1.0 + g.abs());
            assert!(
                (fd_min - g.min_min.torques[j]).abs() <= tol(fd_min),
                "min, row {j}: {fd_min} vs {}",
                g.min_min.torques[j]
            );
            assert!(
                (fd_max - g.max_max.torques[j]).abs() <= tol(fd_max),
                "max, row {j}: {fd_max} vs {}",
                g.max_max.torques[j]
            );
        }
        checked += usize::from(ok);
        // The values are Theorem 1's.
        let t = forceflow::sliding::theorem1(std::slice::from_ref(&phi), &e.into_inner()).unwrap();
        if let Some(v) = t.verdict() {
            assert!((v.min_min - g.min_min.value).abs() <= 1e-12 * (1.0 + v.min_min.abs()));
            assert!((v.max_max - g.max_max.value).abs() <= 1e-12 * (1.0 + v.max_max.abs()));
        }
    }
    eprintln!("{checked} checked, {flagged} flagged");
    assert!(checked >= 50, "{checked} checked, {flagged} flagged");
}

#[test]
fn a_tie_between_orientations_is_flagged() {
    let mut rng = Rng(7);
    let s = loop {
        let s = random_state(&mut rng, 1, 2, 2, ConeKind::Inscribed);
        if matches!(Phi::new(&s).unwrap().extremes(), PhiOutcome::Bounded(_)) {
            break s;
        }
    };
    let phi = Phi::new(&s).unwrap();
    let e = Vector3::x_axis();
    let two = [phi.clone(), phi.clone()];
    let Ok(Ok(g)) = torque_gradients(&two, &e) else {
        panic!()
    };
    assert!(!g.min_min.differentiable && !g.max_max.differentiable);
    // Still one element of the generalized gradient: the single orientation's.
    let Ok(Ok(one)) = torque_gradients(std::slice::from_ref(&phi), &e) else {
        panic!()
    };
    assert_eq!(g.min_min.torques, one.min_min.torques);
    let exact = forceflow::grasp::GraspState {
        friction: s.friction.with_kind(ConeKind::Exact),
        ..s.clone()
    };
    // Exact cones: torque and friction derivatives from the SOCP's duals (tested below; the
    // pose and angle derivatives in `geometry_gradients_match_central_differences_with_exact_cones`).
    let exact_phi = Phi::new(&exact).unwrap();
    let o = forceflow::sensitivity::optima(std::slice::from_ref(&exact_phi), &e).unwrap();
    if let Ok(o) = o {
        assert!(o.torques().is_ok());
        assert!(o.friction(std::slice::from_ref(&exact)).is_ok());
    }
    assert!(torque_gradients(&[], &e).is_err());
}

/// Exact Coulomb cones: the torque derivatives (the SOCP's optimal duals, from the certificate
/// path's KKT solution) against central differences of the exact-cone values (the certificate
/// path, Newton to 1e-13), steps 1e-5 (1 + |tau|) and half that with one Richardson step, to
/// 1e-6 relative plus 1e-9.
#[test]
fn exact_cone_torque_gradients_match_central_differences() {
    let mut rng = Rng(0x51c0_e4ac);
    let (mut checked, mut flagged) = (0, 0);
    for _ in 0..300 {
        let fingers = 1 + (rng.next() * 2.0) as usize;
        let s = random_state(&mut rng, fingers, 2, 2, ConeKind::Exact);
        let e = UnitVector3::new_normalize(rng.vec(1.0));
        let phi = Phi::new(&s).unwrap();
        let Ok(Ok(g)) = torque_gradients(std::slice::from_ref(&phi), &e) else {
            continue;
        };
        if !(g.min_min.differentiable && g.max_max.differentiable) {
            flagged += 1;
            continue;
        }
        let e6 = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
        // The value agrees with the certificate path's.
        let (Some(lo0), Some(hi0)) = (exact_value(&phi, &(-e6)), exact_value(&phi, &e6)) else {
            continue;
        };
        assert!(
            (-lo0 - g.min_min.value).abs() <= 1e-8 * (1.0 + lo0.abs()),
            "{lo0} vs {g:?}"
        );
        assert!(
            (hi0 - g.max_max.value).abs() <= 1e-8 * (1.0 + hi0.abs()),
            "{hi0} vs {g:?}"
        );
        let tau: Vec<Vec<f64>> = s.fingers.iter().map(|f| f.torques.clone()).collect();
        let flat: Vec<f64> = tau.concat();
        let mut ok = true;
        for (j, tj) in flat.iter().enumerate() {
            let h = 1e-5 * (1.0 + tj.abs());
            let at = |dt: f64| {
                let mut t = tau.clone();
                t[j / 2][j % 2] += dt;
                let mut p = phi.clone();
                p.set_torques(&t).unwrap();
                (exact_value(&p, &(-e6)).map(|v| -v), exact_value(&p, &e6))
            };
            // Central differences at h and h / 2 and one Richardson step (error O(h^4)): an
            // exact-cone value can curve sharply (a sliding contact's azimuth turns with the
            // command), where a plain central difference at 1e-5 is off by 1e-7.
            let (p1, m1, p2, m2) = (at(h), at(-h), at(h / 2.0), at(-h / 2.0));
            let ((Some(a), Some(c)), (Some(b), Some(d)), (Some(a2), Some(c2)), (Some(b2), Some(d2))) =
                (p1, m1, p2, m2)
            else {
                ok = false;
                break;
            };
            let rich = |d1: f64, d2: f64| (4.0 * d2 - d1) / 3.0;
            let (fd_min, fd_max) = (
                rich((a - b) / (2.0 * h), (a2 - b2) / h),
                rich((c - d) / (2.0 * h), (c2 - d2) / h),
            );
            let tol = |x: f64, y: f64| (x - y).abs() <= 1e-6 * x.abs().max(y.abs()) + 1e-9;
            assert!(
                tol(fd_min, g.min_min.torques[j]),
                "min, row {j}: {fd_min} vs {}",
                g.min_min.torques[j]
            );
            assert!(
                tol(fd_max, g.max_max.torques[j]),
                "max, row {j}: {fd_max} vs {}",
                g.max_max.torques[j]
            );
        }
        checked += usize::from(ok);
    }
    eprintln!("exact: {checked} checked, {flagged} flagged");
    assert!(checked >= 30, "{checked} checked, {flagged} flagged");
}

#[test]
fn a_degenerate_optimum_is_flagged() {
    // A joint beyond every contact with zero torque: its row meets no column, so any other
    // torque there has no equilibrium; the value is not differentiable in it.
    let model = forceflow::friction::FrictionModel::inscribed(0.3, 8).unwrap();
    let mut s = lever_state(0.5, model, Vector3::new(0.0, 0.0, -1.0), Point3::origin());
    s.fingers[0].joints.push(joint([0.3, 0.0, 0.0], [0.0, 0.0, 1.0]));
    s.fingers[0].torques = vec![0.5, 0.0];
    let phi = Phi::new(&s).unwrap();
    let Ok(Ok(g)) = torque_gradients(std::slice::from_ref(&phi), &Vector3::y_axis()) else {
        panic!()
    };
    assert!(!g.min_min.differentiable && !g.max_max.differentiable, "{g:?}");
    // f_y = tau_0 / 0.25: its derivative in tau_0 is 4 all the same.
    assert!(
        (g.min_min.torques[0] - 4.0).abs() < 1e-9 && (g.max_max.torques[0] - 4.0).abs() < 1e-9,
        "{g:?}"
    );
    // The same with an exact cone (the SOCP's duals): flagged, and 4 as well.
    s.friction = s.friction.with_kind(ConeKind::Exact);
    let phi = Phi::new(&s).unwrap();
    let Ok(Ok(g)) = torque_gradients(std::slice::from_ref(&phi), &Vector3::y_axis()) else {
        panic!()
    };
    assert!(!g.min_min.differentiable && !g.max_max.differentiable, "{g:?}");
    assert!(
        (g.min_min.torques[0] - 4.0).abs() < 1e-8 && (g.max_max.torques[0] - 4.0).abs() < 1e-8,
        "{g:?}"
    );
}

#[test]
fn friction_gradients_match_central_differences_where_they_are_differentiable() {
    use forceflow::friction::FrictionModel;
    use forceflow::sensitivity::friction_gradients;
    let mut rng = Rng(0x3f1c_0a77);
    let (mut checked, mut flagged) = (0, 0);
    for round in 0..400 {
        let kind = if round % 2 == 0 {
            ConeKind::Inscribed
        } else {
            ConeKind::Circumscribed
        };
        let fingers = 1 + (rng.next() * 2.0) as usize;
        let s = random_state(&mut rng, fingers, 2, 2, kind);
        let e = UnitVector3::new_normalize(rng.vec(1.0));
        let phi = Phi::new(&s).unwrap();
        let Ok(Ok((lo, hi))) = friction_gradients(std::slice::from_ref(&s), std::slice::from_ref(&phi), &e)
        else {
            continue;
        };
        if !(lo.differentiable && hi.differentiable) {
            flagged += 1;
            continue;
        }
        let e6 = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
        let mu = s.friction.mu();
        let h = 1e-7 * (1.0 + mu);
        let at = |dm: f64| {
            let mut t = s.clone();
            t.friction = FrictionModel::try_new(mu + dm, s.friction.edges(), kind).unwrap();
            let p = Phi::new(&t).unwrap();
            (value(&p, &(-e6)).map(|v| -v), value(&p, &e6))
        };
        let ((Some(a), Some(c)), (Some(b), Some(d))) = (at(h), at(-h)) else {
            continue;
        };
        let (fd_min, fd_max) = ((a - b) / (2.0 * h), (c - d) / (2.0 * h));
        let tol = |g: f64| 1e-5 * (1.0 + g.abs());
        assert!(
            (fd_min - lo.mu).abs() <= tol(fd_min),
            "{kind:?} min: {fd_min} vs {}",
            lo.mu
        );
        assert!(
            (fd_max - hi.mu).abs() <= tol(fd_max),
            "{kind:?} max: {fd_max} vs {}",
            hi.mu
        );
        assert!((lo.value - a).abs() <= 1e-3 * (1.0 + a.abs()));
        checked += 1;
    }
    eprintln!("{checked} checked, {flagged} flagged");
    assert!(checked >= 50, "{checked} checked, {flagged} flagged");
}

#[test]
fn a_lever_s_friction_derivative_in_closed_form() {
    // The lever presses along +y with f_y = tau / 0.25; its tangential force spans +-mu f_y
    // along x (four edges: the full mu), so f_x^max = mu tau / 0.25: d/dmu = tau / 0.25.
    use forceflow::friction::FrictionModel;
    use forceflow::sensitivity::friction_gradients;
    let s = lever_state(
        0.5,
        FrictionModel::inscribed(0.3, 4).unwrap(),
        Vector3::zeros(),
        Point3::new(0.0, -0.1, 0.0),
    );
    let phi = Phi::new(&s).unwrap();
    let (lo, hi) = friction_gradients(
        std::slice::from_ref(&s),
        std::slice::from_ref(&phi),
        &Vector3::x_axis(),
    )
    .unwrap()
    .unwrap();
    assert!(
        (hi.value - 0.3 * 2.0).abs() < 1e-9 && (hi.mu - 2.0).abs() < 1e-9,
        "{hi:?}"
    );
    assert!(
        (lo.value + 0.3 * 2.0).abs() < 1e-9 && (lo.mu + 2.0).abs() < 1e-9,
        "{lo:?}"
    );
    // The exact cone reaches +-mu f_y along x as well: the same closed form, from the SOCP's
    // cone-row duals.
    let exact = forceflow::grasp::GraspState {
        friction: s.friction.with_kind(ConeKind::Exact),
        ..s.clone()
    };
    let pe = Phi::new(&exact).unwrap();
    let (lo, hi) = friction_gradients(
        std::slice::from_ref(&exact),
        std::slice::from_ref(&pe),
        &Vector3::x_axis(),
    )
    .unwrap()
    .unwrap();
    assert!(
        (hi.value - 0.6).abs() < 1e-8 && (hi.mu - 2.0).abs() < 1e-7,
        "{hi:?}"
    );
    assert!(
        (lo.value + 0.6).abs() < 1e-8 && (lo.mu + 2.0).abs() < 1e-7,
        "{lo:?}"
    );
}

/// The paper hand around its sphere at given angles: pose and joint-angle derivatives of
/// Theorem 1's values against central differences of `posture_at` + Phi (the contacts recomputed
/// at each displaced pose and angle), where they are flagged differentiable.
#[test]
fn geometry_gradients_match_central_differences_on_the_paper_sphere() {
    let hand = forceflow::paper::hand();
    let checked = check_geometry(&hand, &|p, obj| {
        forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
    });
    assert!(checked >= 12, "checked {checked}");
}

/// The paper hand around its sphere at given angles with exact Coulomb cones: the pose and
/// angle derivatives from the SOCP's optimal forces and duals against central differences of
/// the exact-cone values (the certificate path, Newton to `1e-13`).
#[test]
fn geometry_gradients_match_central_differences_with_exact_cones() {
    let hand = forceflow::paper::hand();
    let model =
        forceflow::friction::FrictionModel::try_new(forceflow::paper::friction().mu(), 8, ConeKind::Exact)
            .unwrap();
    let checked = check_geometry(&hand, &|p, obj| {
        forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            model,
            obj.weight(),
            obj.center_of_gravity(),
        )
    });
    assert!(checked >= 12, "checked {checked}");
}

/// The same on a coupled paper hand: finger 0's joints driven by one actuator (ratio 0.8),
/// the torque rows per actuator.
#[test]
fn geometry_gradients_match_central_differences_on_a_coupled_hand() {
    use forceflow::kinematics::{Actuator, Drive};
    let mut acts = vec![Actuator::try_new(vec![
        Drive::direct(0, 0),
        Drive {
            ratio: 0.8,
            ..Drive::direct(0, 1)
        },
    ])
    .unwrap()];
    for f in 1..3 {
        for j in 0..2 {
            acts.push(Actuator::try_new(vec![Drive::direct(f, j)]).unwrap());
        }
    }
    let hand = forceflow::paper::hand().with_actuators(acts.clone()).unwrap();
    let t = forceflow::paper::torques();
    let command = [t[0][0] + 0.8 * t[0][1], t[1][0], t[1][1], t[2][0], t[2][1]];
    let checked = check_geometry(&hand, &|p, obj| {
        forceflow::grasp::GraspState::from_posture_coupled(
            p,
            &acts,
            &command,
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
    });
    assert!(checked >= 6, "checked {checked}");
}

/// Checks the pose and angle derivatives against central differences on spheres placed about
/// the paper's workspace; returns how many (posture, axis) pairs were checked.
fn check_geometry(
    hand: &forceflow::kinematics::Hand,
    state_of: &dyn Fn(
        forceflow::grasp::Posture,
        &forceflow::geometry::Object,
    ) -> forceflow::grasp::GraspState,
) -> usize {
    check_geometry_on(hand, &paper_sphere(), &SPHERE_AT, state_of)
}

/// The paper's sphere at the origin.
fn paper_sphere() -> forceflow::geometry::Object {
    use forceflow::geometry::{Object, Shape};
    Object::try_new(
        Shape::sphere(forceflow::paper::R).unwrap(),
        Isometry3::identity(),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .unwrap()
}

/// Sphere centres about the paper's workspace.
const SPHERE_AT: [[f64; 3]; 6] = [
    [0.02, 0.04, -0.22],
    [0.0, 0.0, -0.25],
    [0.05, -0.03, -0.28],
    [-0.04, 0.02, -0.3],
    [0.03, 0.05, -0.26],
    [-0.02, -0.05, -0.24],
];

/// The medians over `steps` of the central differences of `f`'s two values.
fn median_fd(steps: &[f64], f: &dyn Fn(f64) -> (f64, f64)) -> (f64, f64) {
    let (mut lo, mut hi) = (Vec::new(), Vec::new());
    for &h in steps {
        let (a, b) = (f(h), f(-h));
        lo.push((a.0 - b.0) / (2.0 * h));
        hi.push((a.1 - b.1) / (2.0 * h));
    }
    lo.sort_by(f64::total_cmp);
    hi.sort_by(f64::total_cmp);
    (lo[lo.len() / 2], hi[hi.len() / 2])
}

/// Tsuzumi and cylinder placements about Fig. 12's plane.
const SOLID_AT: [[f64; 3]; 6] = [
    [0.02, 0.04, -0.22],
    [0.0, 0.0, -0.24],
    [0.04, -0.06, -0.22],
    [-0.03, 0.08, -0.23],
    [0.05, 0.02, -0.21],
    [-0.05, -0.03, -0.22],
];

/// [`check_geometry`] on `shape` (placed at each of `at`, its orientation kept).
fn check_geometry_on(
    hand: &forceflow::kinematics::Hand,
    shape: &forceflow::geometry::Object,
    at: &[[f64; 3]],
    state_of: &dyn Fn(
        forceflow::grasp::Posture,
        &forceflow::geometry::Object,
    ) -> forceflow::grasp::GraspState,
) -> usize {
    use forceflow::geometry::{envelop, EnvelopOptions, Envelopment};
    let r0: Rotation3 = shape.pose().rotation;
    let cases: Vec<_> = at
        .iter()
        .filter_map(|&p_g| {
            let obj = shape.placed(&Point3::from(p_g), &r0);
            match envelop(hand, &obj, &EnvelopOptions::default()) {
                Envelopment::Posture(post) => Some((obj, post.angles)),
                _ => None,
            }
        })
        .collect();
    check_geometry_at(hand, &cases, state_of)
}

/// [`check_geometry_on`] at given (object, angles) cases: the contacts are `posture_at`'s
/// (default tolerance, palm contacts on).
fn check_geometry_at(
    hand: &forceflow::kinematics::Hand,
    cases: &[(forceflow::geometry::Object, Vec<Vec<f64>>)],
    state_of: &dyn Fn(
        forceflow::grasp::Posture,
        &forceflow::geometry::Object,
    ) -> forceflow::grasp::GraspState,
) -> usize {
    let opts = forceflow::geometry::ContactOptions {
        tolerance: None,
        palm_contact: true,
    };
    check_geometry_with(hand, cases, state_of, &opts)
}

/// [`check_geometry_at`] with the contacts within `opts`.
fn check_geometry_with(
    hand: &forceflow::kinematics::Hand,
    cases: &[(forceflow::geometry::Object, Vec<Vec<f64>>)],
    state_of: &dyn Fn(
        forceflow::grasp::Posture,
        &forceflow::geometry::Object,
    ) -> forceflow::grasp::GraspState,
    opts: &forceflow::geometry::ContactOptions,
) -> usize {
    use forceflow::geometry::{posture_at, Object};
    use forceflow::sensitivity::geometry_gradients;
    let Some(shape) = cases.first().map(|c| &c.0) else {
        return 0;
    };
    // The values are computed to about 1e-13 N on the sphere's closed form and 1e-11 N on a
    // solid of revolution (its contacts' minima found numerically): the step and the absolute
    // floor follow (a central difference resolves about noise / h).
    // The values are computed to about 1e-13 N on the sphere's closed form; on a solid of
    // revolution the contacts' minima are found numerically and a value can jump by 1e-10 N, so
    // there the derivative is the median of central differences at five steps, and agreement
    // is what those resolve (1e-5 relative plus 1e-6 absolute; the sphere's: 1e-6 and 1e-9).
    // Solid links' contacts come from parry's queries, a value to about 1e-15 N (so the median
    // of three steps, 2e-6 to 8e-6: their truncation error and noise stay below 1e-9 N).
    let solid = hand.palm_solid().is_some()
        || hand.fingers().iter().any(|f| {
            (0..f.links()).any(|k| matches!(f.link_shape(k), forceflow::kinematics::LinkShape::Solid(_)))
        });
    // Exact cones: the values come from Newton on the SOCP's active set (to about 1e-12 N), so
    // the median of three steps as for solid links.
    let exact = {
        let (obj, q) = &cases[0];
        state_of(posture_at(hand, obj, q, opts).unwrap(), obj)
            .friction
            .kind()
            == ConeKind::Exact
    };
    let (steps, rel, floor): (&[f64], f64, f64) = if shape.shape().sphere_radius().is_some() {
        if solid || exact {
            (&[2e-6, 4e-6, 8e-6], 1e-6, 1e-9)
        } else {
            (&[1e-6], 1e-6, 1e-9)
        }
    } else if !shape.shape().is_analytic() {
        // Hulls and meshes: flat faces, straight edges; the contacts' points along the links
        // are numerical minima (the median of three steps).
        (&[2e-6, 4e-6, 8e-6], 1e-6, 1e-9)
    } else {
        (&[1e-4, 3e-5, 1e-5, 3e-6, 1e-6], 1e-5, 1e-6)
    };
    // The median over `steps` of the central differences of `f`'s two values.
    let fd = |f: &dyn Fn(f64) -> (Option<f64>, Option<f64>)| {
        median_fd(steps, &|h| {
            let v = f(h);
            (v.0.unwrap(), v.1.unwrap())
        })
    };
    let state_at = |obj: &Object, q: &[Vec<f64>]| state_of(posture_at(hand, obj, q, opts).unwrap(), obj);
    let values = |obj: &Object, q: &[Vec<f64>], e6: &Wrench| {
        let phi = Phi::new(&state_at(obj, q)).unwrap();
        (value(&phi, &(-*e6)).map(|v| -v), value(&phi, e6))
    };
    let mut checked = 0;
    for (obj, q) in cases {
        let (obj, q) = (obj.clone(), q.clone());
        let r0: Rotation3 = obj.pose().rotation;
        let p_g: [f64; 3] = obj.pose().translation.vector.into();
        let state = state_at(&obj, &q);
        let phi = Phi::new(&state).unwrap();
        for e in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let e = UnitVector3::new_normalize(e);
            let e6 = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
            let Ok(Ok((lo, hi))) = geometry_gradients(
                hand,
                &obj,
                &q,
                opts,
                std::slice::from_ref(&state),
                std::slice::from_ref(&phi),
                &e,
            ) else {
                continue;
            };
            if !(lo.differentiable && hi.differentiable) {
                continue;
            }
            // Relative to the entry, plus the floor, plus 1e-9 of the gradient's largest entry:
            // the contacts behind both sides are found to about that (a numerical minimum's
            // place along a link moves the values' references by as much).
            let gmax = lo
                .pose
                .iter()
                .chain(&hi.pose)
                .chain(lo.angles.iter().flatten())
                .chain(hi.angles.iter().flatten())
                .fold(0.0, |m: f64, v| m.max(v.abs()));
            let tol = |a: f64, b: f64| (a - b).abs() <= rel * a.abs().max(b.abs()) + floor + 1e-9 * gmax;
            // Position and rotation (about the object's origin, hand-frame axes).
            for m in 0..6 {
                let moved = |s: f64| {
                    let mut v = Vector3::zeros();
                    v[m % 3] = s;
                    if m < 3 {
                        obj.placed(&Point3::from(Vector3::from(p_g) + v), &r0)
                    } else {
                        obj.placed(&Point3::from(p_g), &(Rotation3::new(v) * r0))
                    }
                };
                let (fd_lo, fd_hi) = fd(&|h| values(&moved(h), &q, &e6));
                assert!(
                    tol(fd_lo, lo.pose[m]),
                    "{p_g:?} e {e:?} pose {m}: min {fd_lo} vs {}",
                    lo.pose[m]
                );
                assert!(
                    tol(fd_hi, hi.pose[m]),
                    "{p_g:?} e {e:?} pose {m}: max {fd_hi} vs {}",
                    hi.pose[m]
                );
            }
            // Each joint angle.
            for i in 0..q.len() {
                for j in 0..q[i].len() {
                    let turned = |s: f64| {
                        let mut r = q.clone();
                        r[i][j] += s;
                        r
                    };
                    let (fd_lo, fd_hi) = fd(&|h| values(&obj, &turned(h), &e6));
                    assert!(
                        tol(fd_lo, lo.angles[i][j]),
                        "{p_g:?} e {e:?} q{i}{j}: min {fd_lo} vs {}",
                        lo.angles[i][j]
                    );
                    assert!(
                        tol(fd_hi, hi.angles[i][j]),
                        "{p_g:?} e {e:?} q{i}{j}: max {fd_hi} vs {}",
                        hi.angles[i][j]
                    );
                }
            }
            checked += 1;
        }
    }
    checked
}

/// Solids of revolution at given angles: the paper's tsuzumi (its waist curves the other way)
/// and a cylinder, rotations included (they move the contacts now).
#[test]
fn geometry_gradients_match_central_differences_on_solids_of_revolution() {
    let hand = forceflow::paper::hand();
    let state_of = |p, obj: &forceflow::geometry::Object| {
        forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
    };
    let tsuzumi = forceflow::paper::tsuzumi(0.1, Point3::origin()).unwrap();
    let checked = check_geometry_on(&hand, &tsuzumi, &SOLID_AT, &state_of);
    assert!(checked >= 6, "tsuzumi: checked {checked}");
    let cylinder = forceflow::geometry::Object::try_new(
        forceflow::geometry::Shape::cylinder(0.12, 0.25).unwrap(),
        *tsuzumi.pose(),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .unwrap();
    let checked = check_geometry_on(&hand, &cylinder, &SOLID_AT, &state_of);
    assert!(checked >= 3, "cylinder: checked {checked}");
}

/// The tsuzumi with exact Coulomb cones: the same derivatives from the SOCP's optimal forces
/// and duals.
#[test]
fn geometry_gradients_match_central_differences_on_the_tsuzumi_with_exact_cones() {
    let hand = forceflow::paper::hand();
    let model =
        forceflow::friction::FrictionModel::try_new(forceflow::paper::friction().mu(), 8, ConeKind::Exact)
            .unwrap();
    let state_of = |p, obj: &forceflow::geometry::Object| {
        forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            model,
            obj.weight(),
            obj.center_of_gravity(),
        )
    };
    let tsuzumi = forceflow::paper::tsuzumi(0.1, Point3::origin()).unwrap();
    let checked = check_geometry_on(&hand, &tsuzumi, &SOLID_AT, &state_of);
    assert!(checked >= 6, "tsuzumi: checked {checked}");
}

/// A polyhedral sphere of radius 0.2 (a 14 x 9 latitude-longitude grid, the poles included):
/// its vertices, and its triangles (coplanar pairs on every quad).
fn uv_sphere() -> (Vec<Point3>, Vec<[u32; 3]>) {
    let (na, nl) = (14u32, 9u32);
    let mut v = vec![Point3::new(0.0, 0.0, -0.2)];
    for i in 1..nl {
        let th = std::f64::consts::PI * f64::from(i) / f64::from(nl);
        for j in 0..na {
            let ph = std::f64::consts::TAU * (f64::from(j) + 0.3) / f64::from(na);
            v.push(Point3::new(
                0.2 * th.sin() * ph.cos(),
                0.2 * th.sin() * ph.sin(),
                -0.2 * th.cos(),
            ));
        }
    }
    v.push(Point3::new(0.0, 0.0, 0.2));
    let top = v.len() as u32 - 1;
    let at = |i: u32, j: u32| 1 + (i - 1) * na + j % na;
    let mut t = Vec::new();
    for j in 0..na {
        t.push([0, at(1, j + 1), at(1, j)]);
        t.push([top, at(nl - 1, j), at(nl - 1, j + 1)]);
        for i in 1..nl - 1 {
            t.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
            t.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
        }
    }
    (v, t)
}

/// Hulls and meshes on the capsule hand at given angles: contacts on edges and vertices (a
/// polyhedral sphere under the paper's rule) and on faces (a tilted box under fingertips, the
/// tip rule), the distance's second-order terms by feature, against the median of central
/// differences at three steps (2e-6 to 8e-6), to 1e-6 relative plus 1e-9.
#[test]
fn geometry_gradients_match_central_differences_on_hulls_and_meshes() {
    use forceflow::geometry::{Object, Shape};
    let hand = forceflow::paper::hand();
    let state_of = |p, obj: &Object| {
        forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
    };
    let (v, t) = uv_sphere();
    for (name, shape) in [
        ("hull", Shape::convex_hull(&v).unwrap()),
        ("mesh", Shape::mesh(&v, &t).unwrap()),
    ] {
        let obj = Object::try_new(shape, Isometry3::identity(), Vector3::new(0.0, 0.0, -1.0)).unwrap();
        let checked = check_geometry_on(&hand, &obj, &SPHERE_AT, &state_of);
        assert!(checked >= 6, "{name}: checked {checked}");
    }
    // Face contacts: a box's faces under fingertips (the tip rule's closings).
    use forceflow::geometry::{envelop, EnvelopOptions, Envelopment};
    let corners: Vec<Point3> = (0..8)
        .map(|k| {
            Point3::new(
                if k & 1 == 0 { -0.16 } else { 0.16 },
                if k & 2 == 0 { -0.13 } else { 0.13 },
                if k & 4 == 0 { -0.15 } else { 0.15 },
            )
        })
        .collect();
    let cube = Object::try_new(
        Shape::convex_hull(&corners).unwrap(),
        Isometry3::identity(),
        Vector3::new(0.0, 0.0, -1.0),
    )
    .unwrap();
    let opts = EnvelopOptions {
        palm_contact: false,
        tip_contacts: true,
    };
    let mut cases = Vec::new();
    for z in [-0.2, -0.22, -0.25, -0.28] {
        for x in [-0.03, 0.0, 0.03] {
            let obj = cube.placed(
                &Point3::new(x, 0.01, z),
                &Rotation3::from_euler_angles(0.1, 0.2, 0.3),
            );
            if let Envelopment::Posture(p) = envelop(&hand, &obj, &opts) {
                cases.push((obj, p.angles));
            }
        }
    }
    let checked = check_geometry_at(&hand, &cases, &state_of);
    assert!(checked >= 3, "cube: {} cases, checked {checked}", cases.len());
}

/// Through the closing: the object's pose derivative with the angles following it by the
/// paper's rule, against central differences of `envelop` + Phi.
#[test]
fn closing_gradients_match_central_differences_through_envelop() {
    let (checked, share) = check_closing(
        &forceflow::paper::hand(),
        &paper_sphere(),
        &SPHERE_AT,
        &[1e-6],
        1e-6,
        1e-9,
    );
    assert!(checked >= 12, "checked {checked}");
    assert!(share > 0.1, "the angles' share is {share} N/m");
    // The tsuzumi: its closings are numerical to 1e-12 rad, its values move by up to 1e-10 N,
    // so the median of five steps and agreement to what they resolve (as at given angles).
    let tsuzumi = forceflow::paper::tsuzumi(0.1, Point3::origin()).unwrap();
    let (checked, _) = check_closing(
        &forceflow::paper::hand(),
        &tsuzumi,
        &SOLID_AT,
        &[1e-4, 3e-5, 1e-5, 3e-6, 1e-6],
        1e-5,
        1e-6,
    );
    assert!(checked >= 6, "tsuzumi: checked {checked}");
    // Held joints stay through the closing (dq = 0): finger 0's first joint held a little
    // open (its link clear) or a little closed than the free closing at SPHERE_AT[0].
    use forceflow::geometry::{envelop, EnvelopOptions, Envelopment};
    let free = forceflow::paper::hand();
    let at0 = paper_sphere().placed(&Point3::from(SPHERE_AT[0]), &Rotation3::identity());
    let Envelopment::Posture(p) = envelop(&free, &at0, &EnvelopOptions::default()) else {
        panic!("enveloped")
    };
    let mut total = 0;
    for dq in [-0.05, -0.02] {
        let held = free.clone().with_held(0, p.angles[0][0] + dq).unwrap();
        let (checked, _) = check_closing(&held, &paper_sphere(), &SPHERE_AT, &[1e-6], 1e-6, 1e-9);
        total += checked;
    }
    assert!(total >= 6, "held: checked {total}");
}

/// Checks the closing's pose derivatives of `shape` placed at each of `at` (orientation kept)
/// against the median over `steps` of central differences of `envelop` + Phi, to `rel`
/// relative plus `floor`; returns the pairs checked and the largest share of the angles.
fn check_closing(
    hand: &forceflow::kinematics::Hand,
    shape: &forceflow::geometry::Object,
    at: &[[f64; 3]],
    steps: &[f64],
    rel: f64,
    floor: f64,
) -> (usize, f64) {
    use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object};
    use forceflow::grasp::GraspState;
    use forceflow::paper;
    use forceflow::sensitivity::closing_gradients;
    let sphere = shape.clone();
    let r0: Rotation3 = shape.pose().rotation;
    // The hand's statics: a held joint's torque is free.
    let closed = |obj: &Object| match envelop(hand, obj, &EnvelopOptions::default()) {
        Envelopment::Posture(p) => {
            let q = p.angles.clone();
            let s = GraspState::from_command(
                p,
                hand,
                &forceflow::grasp::Command::Joints(paper::torques()),
                paper::friction(),
                obj.weight(),
                obj.center_of_gravity(),
            )
            .unwrap();
            Some((q, s))
        }
        _ => None,
    };
    let (mut checked, mut share) = (0, 0.0_f64);
    for &p_g in at {
        let obj = sphere.placed(&Point3::from(p_g), &r0);
        let Some((q, state)) = closed(&obj) else { continue };
        let phi = Phi::new(&state).unwrap();
        for e in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let e = UnitVector3::new_normalize(e);
            let e6 = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
            let Ok((lo, hi)) = closing_gradients(
                hand,
                &obj,
                &q,
                std::slice::from_ref(&state),
                std::slice::from_ref(&phi),
                &e,
            )
            .unwrap() else {
                continue;
            };
            if !(lo.differentiable && hi.differentiable) {
                continue;
            }
            // The angles' share: the closing derivative is not the one at given angles.
            let (glo, _) = forceflow::sensitivity::geometry_gradients(
                hand,
                &obj,
                &q,
                &forceflow::geometry::ContactOptions::default(),
                std::slice::from_ref(&state),
                std::slice::from_ref(&phi),
                &e,
            )
            .unwrap()
            .unwrap();
            share = share.max(
                (0..3)
                    .map(|m| (glo.pose[m] - lo.pose[m]).abs())
                    .fold(0.0, f64::max),
            );
            for m in 0..3 {
                let at = |s: f64| {
                    let mut v = Vector3::from(p_g);
                    v[m] += s;
                    let (_, st) = closed(&sphere.placed(&Point3::from(v), &r0)).unwrap();
                    let phi = Phi::new(&st).unwrap();
                    (-value(&phi, &(-e6)).unwrap(), value(&phi, &e6).unwrap())
                };
                let (fd_lo, fd_hi) = median_fd(steps, &at);
                let tol = |x: f64, y: f64| (x - y).abs() <= rel * x.abs().max(y.abs()) + floor;
                assert!(
                    tol(fd_lo, lo.pose[m]),
                    "{p_g:?} {e:?} {m}: min {fd_lo} vs {}",
                    lo.pose[m]
                );
                assert!(
                    tol(fd_hi, hi.pose[m]),
                    "{p_g:?} {e:?} {m}: max {fd_hi} vs {}",
                    hi.pose[m]
                );
            }
            checked += 1;
        }
    }
    (checked, share)
}

/// The paper hand with solid links, from its URDF with the capsules replaced: box links (face
/// contacts, sliding in two directions); the distal links a box with a ball protruding from it
/// (the ball's centre fixed on the link) or a capsule part off the link's segment (a solid's
/// capsule part); with or without a palm box whose face is the palm plane.
fn solid_paper_hand(distal: &str, palm_box: bool) -> forceflow::kinematics::Hand {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands/paper_hand.urdf");
    let mut text = std::fs::read_to_string(path).unwrap();
    text = text.replace(
        r#"<geometry><capsule radius="0.025" length="0.4"/></geometry>"#,
        r#"<geometry><box size="0.05 0.05 0.4"/></geometry>"#,
    );
    let distal = match distal {
        "box" => r#"<geometry><box size="0.05 0.05 0.3"/></geometry>"#,
        "ball" => {
            r#"<geometry><box size="0.05 0.05 0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 -0.15"/>
      <geometry><sphere radius="0.04"/></geometry>"#
        }
        _ => {
            r#"<geometry><box size="0.03 0.03 0.3"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.004 0 -0.15"/>
      <geometry><capsule radius="0.025" length="0.3"/></geometry>"#
        }
    };
    text = text.replace(
        r#"<geometry><capsule radius="0.025" length="0.3"/></geometry>"#,
        distal,
    );
    if palm_box {
        text = text.replace(
            r#"<link name="palm"/>"#,
            r#"<link name="palm"><collision><origin xyz="0 0 -0.01"/><geometry><box size="0.8 0.8 0.02"/></geometry></collision></link>"#,
        );
    }
    forceflow::urdf::hand_from_urdf(&text, &forceflow::urdf::UrdfOptions::default())
        .unwrap()
        .hand
}

/// Solid links (boxes, a ball part, a capsule part) against the paper's sphere: the pose and
/// angle derivatives at given angles against central differences, as on the capsule hand (to
/// 1e-6 relative plus 1e-9 N). The placements at `z = -0.2` touch the palm plane (made
/// frictionless: a palm contact's force is unbounded along its cone, so the values along the
/// axes are bounded only where the palm cannot push along them). With a palm box whose face is
/// the palm plane, the palm contacts' derivatives are the palm plane's closed form (the
/// frictionless palm's values along `x` and `y` are bounded only while its normal is exactly
/// normal to them, which central differences through parry's queries do not keep).
#[test]
fn geometry_gradients_match_central_differences_on_solid_links_and_palm() {
    use forceflow::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment};
    use forceflow::sensitivity::geometry_gradients;
    let opts = EnvelopOptions {
        palm_contact: true,
        tip_contacts: false,
    };
    let state_of = |p, obj: &forceflow::geometry::Object| {
        let mut s = forceflow::grasp::GraspState::from_posture(
            p,
            &forceflow::paper::torques(),
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        );
        for pc in &mut s.palm {
            pc.mu = Some(0.0);
        }
        s
    };
    let cases_of = |hand: &forceflow::kinematics::Hand| {
        let mut cases = Vec::new();
        for z in [-0.2, -0.22, -0.25] {
            for x in [-0.04, 0.0, 0.04] {
                let obj = paper_sphere().placed(&Point3::new(x, 0.02, z), &Rotation3::identity());
                if let Envelopment::Posture(p) = envelop(hand, &obj, &opts) {
                    let palm = p.palm.len();
                    cases.push((obj, p.angles, palm));
                }
            }
        }
        cases
    };
    for (distal, palm_box) in [
        ("box", false),
        ("ball", false),
        ("capsule", false),
        ("capsule", true),
    ] {
        let hand = solid_paper_hand(distal, palm_box);
        assert_eq!(hand.palm_solid().is_some(), palm_box);
        assert!(matches!(
            hand.fingers()[0].link_shape(1),
            forceflow::kinematics::LinkShape::Solid(_)
        ));
        let all = cases_of(&hand);
        assert!(
            all.len() >= 9 && all.iter().filter(|c| c.2 > 0).count() >= 3,
            "{distal}"
        );
        let cases: Vec<_> = all
            .into_iter()
            .filter(|c| !palm_box || c.2 == 0)
            .map(|(o, q, _)| (o, q))
            .collect();
        let checked = check_geometry_at(&hand, &cases, &state_of);
        assert!(checked >= 12, "{distal} {palm_box}: checked {checked}");
    }
    // The palm box against the palm plane at the same contacts.
    let (planar, boxed) = (solid_paper_hand("box", false), solid_paper_hand("box", true));
    let copts = ContactOptions {
        tolerance: None,
        palm_contact: true,
    };
    let mut compared = 0;
    for (obj, q, palm) in cases_of(&planar) {
        if palm == 0 {
            continue;
        }
        let mut grads = Vec::new();
        for hand in [&planar, &boxed] {
            let state = state_of(posture_at(hand, &obj, &q, &copts).unwrap(), &obj);
            assert_eq!(state.palm.len(), 1);
            let phi = Phi::new(&state).unwrap();
            let e = UnitVector3::new_normalize(Vector3::x());
            grads.push(
                geometry_gradients(hand, &obj, &q, &copts, &[state], &[phi], &e)
                    .unwrap()
                    .unwrap(),
            );
        }
        for (a, b) in [(&grads[0].0, &grads[1].0), (&grads[0].1, &grads[1].1)] {
            assert!(a.differentiable && b.differentiable);
            let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) + 1e-12;
            assert!(close(a.value, b.value), "{a:?} vs {b:?}");
            for m in 0..6 {
                assert!(close(a.pose[m], b.pose[m]), "pose {m}: {a:?} vs {b:?}");
            }
            for (ra, rb) in a.angles.iter().zip(&b.angles) {
                for (x, y) in ra.iter().zip(rb) {
                    assert!(close(*x, *y), "{a:?} vs {b:?}");
                }
            }
        }
        compared += 1;
    }
    assert!(compared >= 3, "compared {compared}");
    // Through the closing on box links (its angles found numerically: the median of three
    // steps, as at given angles).
    let (checked, share) = check_closing(
        &planar,
        &paper_sphere(),
        &SPHERE_AT,
        &[2e-6, 4e-6, 8e-6],
        1e-6,
        1e-9,
    );
    assert!(
        checked >= 9 && share > 0.1,
        "closing: checked {checked}, share {share}"
    );
}

/// A contact about to appear or vanish is flagged: a finger opened off the sphere has a gap
/// `g` (closed form: the centre's distance to its link's segment less both radii); with the
/// contact tolerance at `g` the contact set is about to change (margin 0, flagged), at `2 g`
/// it is `g` away (not flagged for it).
#[test]
fn a_contact_about_to_appear_or_vanish_is_flagged() {
    use forceflow::geometry::{
        contact_margin, envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment,
    };
    use forceflow::sensitivity::geometry_gradients;
    let hand = forceflow::paper::hand();
    let obj = paper_sphere().placed(&Point3::from(SPHERE_AT[0]), &Rotation3::identity());
    let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
        panic!("enveloped")
    };
    let mut q = p.angles.clone();
    q[0][1] -= 0.01;
    let seg = hand.fingers()[0].pose(&q[0]).unwrap().links[1];
    let c = Point3::from(SPHERE_AT[0]);
    let t = ((c - seg.a).dot(&(seg.b - seg.a)) / (seg.b - seg.a).norm_squared()).clamp(0.0, 1.0);
    let g = (c - (seg.a + (seg.b - seg.a) * t)).norm() - forceflow::paper::R - 0.025;
    assert!(g > 1e-4 && g < 0.01, "{g}");
    let wide = ContactOptions {
        tolerance: Some(0.01),
        palm_contact: false,
    };
    let m = contact_margin(&hand, &obj, &q, &wide).unwrap();
    assert!((m - (0.01 - g)).abs() < 1e-12, "{m} vs {}", 0.01 - g);
    let e = UnitVector3::new_normalize(Vector3::z());
    let grad = |tol: f64| {
        let opts = ContactOptions {
            tolerance: Some(tol),
            palm_contact: false,
        };
        let state = forceflow::grasp::GraspState::from_posture(
            posture_at(&hand, &obj, &q, &opts).unwrap(),
            &forceflow::paper::torques(),
            forceflow::paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        );
        let phi = Phi::new(&state).unwrap();
        geometry_gradients(&hand, &obj, &q, &opts, &[state], &[phi], &e)
            .unwrap()
            .unwrap()
    };
    let (at_edge, _) = grad(g);
    assert_eq!(at_edge.contact_margin, Some(0.0));
    assert!(!at_edge.differentiable);
    let (clear, _) = grad(2.0 * g);
    let m = clear.contact_margin.unwrap();
    assert!((m - g).abs() < 1e-12 * g.max(1.0), "{m} vs {g}");
}

/// Theorem 1's values with their optima from one batch are the values and the optima computed
/// apart, bit for bit (pyramids and exact cones).
#[test]
fn theorem1_and_optima_from_one_batch_are_the_separate_ones() {
    let mut rng = Rng(0x0b7c_44e1);
    let dirs = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
    let mut compared = 0;
    for i in 0..60 {
        let kind = if i % 3 == 0 {
            ConeKind::Exact
        } else {
            ConeKind::Inscribed
        };
        let s = random_state(&mut rng, 2, 2, 2, kind);
        let phi = Phi::new(&s).unwrap();
        let mut together = forceflow::sliding::Theorem1::new(&dirs);
        let both = forceflow::sensitivity::theorem1_and_optima(&mut together, &phi, &dirs);
        let mut apart = forceflow::sliding::Theorem1::new(&dirs);
        apart.add(&phi, Method::Auto);
        let optima = forceflow::sensitivity::optima_along(std::slice::from_ref(&phi), &dirs).unwrap();
        for k in 0..3 {
            assert_eq!(together.outcome(k), apart.outcome(k));
        }
        for (a, b) in both.iter().zip(&optima) {
            match (a, b) {
                (Ok(a), Ok(b)) => {
                    assert_eq!(a.torques().unwrap(), b.torques().unwrap());
                    compared += 1;
                }
                (Err(a), Err(b)) => assert_eq!(a, b),
                other => panic!("{other:?}"),
            }
        }
    }
    assert!(compared >= 30, "{compared}");
}

/// Exact Coulomb cones: the friction derivative from the SOCP's duals (each cone row
/// `mu n . f` moving with mu) against central differences of the certificate path's values in
/// the model's mu (steps 1e-5 (1 + mu)), to 1e-6 relative plus 1e-9.
#[test]
fn exact_cone_friction_gradients_match_central_differences() {
    use forceflow::friction::FrictionModel;
    use forceflow::sensitivity::friction_gradients;
    let mut rng = Rng(0x77e1_5c0d);
    let (mut checked, mut flagged) = (0, 0);
    for _ in 0..300 {
        let fingers = 1 + (rng.next() * 2.0) as usize;
        let s = random_state(&mut rng, fingers, 2, 2, ConeKind::Exact);
        let e = UnitVector3::new_normalize(rng.vec(1.0));
        let phi = Phi::new(&s).unwrap();
        let Ok(Ok((lo, hi))) = friction_gradients(std::slice::from_ref(&s), std::slice::from_ref(&phi), &e)
        else {
            continue;
        };
        if !(lo.differentiable && hi.differentiable) {
            flagged += 1;
            continue;
        }
        let e6 = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
        let mu = s.friction.mu();
        let at = |dm: f64| {
            let mut t = s.clone();
            t.friction = FrictionModel::try_new(mu + dm, s.friction.edges(), ConeKind::Exact).unwrap();
            let p = Phi::new(&t).unwrap();
            (exact_value(&p, &(-e6)).map(|v| -v), exact_value(&p, &e6))
        };
        let steps = [1e-6 * (1.0 + mu), 2e-6 * (1.0 + mu), 4e-6 * (1.0 + mu)];
        if steps
            .iter()
            .any(|&h| [at(h), at(-h)].iter().any(|v| v.0.is_none() || v.1.is_none()))
        {
            continue;
        }
        let (fd_min, fd_max) = median_fd(&steps, &|h| {
            let v = at(h);
            (v.0.unwrap(), v.1.unwrap())
        });
        let tol = |x: f64, y: f64| (x - y).abs() <= 1e-6 * x.abs().max(y.abs()) + 1e-9;
        assert!(tol(fd_min, lo.mu), "min: {fd_min} vs {}", lo.mu);
        assert!(tol(fd_max, hi.mu), "max: {fd_max} vs {}", hi.mu);
        checked += 1;
    }
    eprintln!("exact mu: {checked} checked, {flagged} flagged");
    assert!(checked >= 30, "{checked} checked, {flagged} flagged");
}
