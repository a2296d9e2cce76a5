//! Torque derivatives of Theorem 1's values against central finite differences of the values.
mod common;
use common::*;
use forceflow::friction::ConeKind;
use forceflow::math::*;
use forceflow::sensitivity::torque_gradients;
use forceflow::wrench::*;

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
fn a_tie_between_orientations_is_flagged_and_exact_cones_are_refused() {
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
    assert!(torque_gradients(&[Phi::new(&exact).unwrap()], &e).is_err());
    assert!(torque_gradients(&[], &e).is_err());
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
    // mu = 0 and exact cones are refused.
    let exact = forceflow::grasp::GraspState {
        friction: s.friction.with_kind(ConeKind::Exact),
        ..s.clone()
    };
    let pe = Phi::new(&exact).unwrap();
    assert!(friction_gradients(
        std::slice::from_ref(&exact),
        std::slice::from_ref(&pe),
        &Vector3::x_axis()
    )
    .is_err());
}
