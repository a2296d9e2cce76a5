//! The fast path (per-finger simplex) against the reference path (clarabel): random and
//! degenerate instances, and whole paper diagrams cell for cell.
mod common;
use common::*;
use forceflow::diagram::*;
use forceflow::friction::*;
use forceflow::grasp::*;
use forceflow::kinematics::*;
use forceflow::math::*;
use forceflow::paper;
use forceflow::wrench::*;
use proptest::prelude::*;

/// Relative agreement of two outcomes: same status, values to `1e-7 (1 + |v|)`.
fn agree(a: &PhiOutcome, b: &PhiOutcome) -> std::result::Result<(), String> {
    agree_to(a, b, 1e-7)
}

/// Same status, finite values to `tol (1 + |v|)`, infinite sides matching.
fn agree_to(a: &PhiOutcome, b: &PhiOutcome, tol: f64) -> std::result::Result<(), String> {
    match (a, b) {
        (PhiOutcome::Infeasible, PhiOutcome::Infeasible) => Ok(()),
        (PhiOutcome::Bounded(x), PhiOutcome::Bounded(y))
        | (PhiOutcome::Unbounded(x), PhiOutcome::Unbounded(y)) => {
            for k in 0..6 {
                for (p, q) in [
                    (x.min[k].finite(), y.min[k].finite()),
                    (x.max[k].finite(), y.max[k].finite()),
                ] {
                    match (p, q) {
                        (Some(p), Some(q)) if (p - q).abs() <= tol * (1.0 + p.abs().max(q.abs())) => {}
                        (None, None) => {}
                        _ => return Err(format!("axis {k}: {p:?} vs {q:?}")),
                    }
                }
            }
            Ok(())
        }
        _ => Err(format!("status differs: {a:?} vs {b:?}")),
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Degeneracy {
    None,
    /// Two identical contacts (ties between bases).
    DuplicateContacts,
    /// Explicit generator lists with repeated generators.
    DuplicateGenerators,
    /// A contact at the finger's first joint on link 0: a zero torque column.
    ContactAtJoint,
    /// Torques produced by a single generator: on the boundary of the feasible cone.
    EdgeOfFeasibility,
}

fn degenerate(rng: &mut common::Rng, kind: Degeneracy) -> GraspState {
    let mut s = random_state(rng, 2, 2, 2, ConeKind::Inscribed);
    match kind {
        Degeneracy::None => {}
        Degeneracy::DuplicateContacts => {
            for f in &mut s.fingers {
                if let Some(c) = f.contacts.first().cloned() {
                    f.contacts.push(c);
                }
            }
        }
        Degeneracy::DuplicateGenerators => {
            for f in &mut s.fingers {
                for c in &mut f.contacts {
                    let Some(g) = s.friction.generators(&c.normal) else {
                        unreachable!()
                    };
                    let mut g2 = g.clone();
                    g2.extend(g.iter().take(3).copied());
                    c.generators = Some(g2);
                }
            }
        }
        Degeneracy::ContactAtJoint => {
            let f = &mut s.fingers[0];
            let o = f.joints[0].origin();
            f.contacts.push(Contact {
                link: 0,
                point: o,
                normal: UnitVector3::new_normalize(rng.vec(1.0)),
                generators: None,
                mu: None,
            });
        }
        Degeneracy::EdgeOfFeasibility => {
            for f in &mut s.fingers {
                if let Some(c) = f.contacts.first() {
                    let g = edges_of(
                        &FrictionModel::inscribed(s.friction.mu(), s.friction.edges()).unwrap(),
                        &c.normal,
                    )[0];
                    f.torques = joint_torques(&f.joints, c.link, &c.point, &(g.into_inner() * 0.7))
                        .as_slice()
                        .to_vec();
                }
            }
        }
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]
    #[test]
    fn fast_and_reference_agree(seed in 1u64..u64::MAX, kind in 0usize..5, fingers in 1usize..4, joints in 1usize..4, contacts in 0usize..4) {
        let mut rng = Rng(seed);
        let kinds = [Degeneracy::None, Degeneracy::DuplicateContacts, Degeneracy::DuplicateGenerators, Degeneracy::ContactAtJoint, Degeneracy::EdgeOfFeasibility];
        let s = if kinds[kind] as usize == 0 { random_state(&mut rng, fingers, joints, contacts, ConeKind::Inscribed) } else { degenerate(&mut rng, kinds[kind]) };
        let phi = Phi::new(&s).unwrap();
        let (a, b) = (phi.extremes_with(Method::Simplex), phi.extremes_with(Method::Clarabel));
        if let (Some(_), PhiOutcome::SolverTrouble(_)) = (a.extremes(), &b) {
            // At the edge of feasibility clarabel may give no verdict (insufficient progress):
            // the simplex's feasible point is checked independently instead (forces in the
            // pyramids holding the command).
            prop_assert!(holds_command(&s).is_ok(), "{:?}: {}", kinds[kind], holds_command(&s).unwrap_err());
            return Ok(());
        }
        prop_assert!(agree(&a, &b).is_ok(), "{:?}: {}", kinds[kind], agree(&a, &b).unwrap_err());
    }
}

#[test]
fn edge_of_feasibility_is_feasible_on_both_paths() {
    let mut rng = Rng(42);
    for _ in 0..30 {
        let s = degenerate(&mut rng, Degeneracy::EdgeOfFeasibility);
        let phi = Phi::new(&s).unwrap();
        assert!(phi.extremes_with(Method::Simplex).extremes().is_some());
        assert!(phi.extremes_with(Method::Clarabel).extremes().is_some());
    }
}

#[test]
fn paper_diagrams_are_identical_on_both_paths() {
    for fig in paper::FIGURES {
        let fast = fig.valid_scene();
        let reference = Scene {
            method: Method::Clarabel,
            ..fig.scene()
        }
        .validate()
        .unwrap();
        let (g, axes) = (fig.grid(40), fig.axes());
        let a = force_flow(&fast, &g, &axes).unwrap();
        let b = force_flow(&reference, &g, &axes).unwrap();
        let mut flow = 0;
        for (x, y) in a.cells.iter().zip(&b.cells) {
            assert_eq!(x.state.code(), y.state.code(), "{} at {:?}", fig.name, x.p_g);
            for ax in &axes {
                assert_eq!(
                    x.state.symbol(&ax.name),
                    y.state.symbol(&ax.name),
                    "{} {} at {:?}",
                    fig.name,
                    ax.name,
                    x.p_g
                );
            }
            if let (
                CellState::Flow {
                    force_min: p,
                    force_max: q,
                    ..
                },
                CellState::Flow {
                    force_min: r,
                    force_max: s,
                    ..
                },
            ) = (&x.state, &y.state)
            {
                assert!((p - r).amax() < 1e-6 && (q - s).amax() < 1e-6);
                flow += 1;
            }
        }
        assert!(flow > 700, "{}: {flow} flow cells", fig.name);
    }
}

/// The largest finite extreme's magnitude (the scale of relative tolerances).
fn magnitude(e: &Extremes) -> f64 {
    e.min
        .iter()
        .chain(&e.max)
        .filter_map(Bound::finite)
        .fold(0.0, |m: f64, v| m.max(v.abs()))
}

/// Relative agreement of the exact-cone fast path and clarabel's SOCP: same status, values
/// to `1e-6 (1 + |v|)`, and the fast path's proven gap below `1e-8 (1 + |v|)` (the enclosure's
/// interior margin reaches `1e-9` of the forces on ill-conditioned blocks, `enclose.rs`;
/// `gap_rel` overrides it), and where both values are proven the two enclosures meet.
fn agree_exact(a: &PhiOutcome, b: &PhiOutcome, gap_rel: f64) -> std::result::Result<(), String> {
    if let (Some(ea), Some(eb)) = (a.extremes(), b.extremes()) {
        if ea.accuracy == Accuracy::Full && eb.accuracy == Accuracy::Full {
            for (p, q) in ea.min.iter().zip(&eb.min).chain(ea.max.iter().zip(&eb.max)) {
                if let (Some(p), Some(q)) = (p.finite(), q.finite()) {
                    if (p - q).abs() > ea.gap + eb.gap {
                        return Err(format!(
                            "{p} vs {q}: enclosures of widths {} and {} apart",
                            ea.gap, eb.gap
                        ));
                    }
                }
            }
        }
    }
    if let Some(e) = a.extremes() {
        let mag = magnitude(e);
        if e.gap > gap_rel * (1.0 + mag) {
            return Err(format!("gap {} at magnitude {mag}", e.gap));
        }
    }
    agree_to(a, b, 1e-6)
}

/// `exact` between the inscribed and circumscribed pyramids' extremes: feasible when the inner
/// is, infeasible when the outer is; each minimum between the outer's and the inner's (to
/// `1e-9 (1 + |v|)`), each maximum between the inner's and the outer's, an infinite side where
/// the inner's is and a finite one where the outer's is.
fn sandwiched(inner: &PhiOutcome, exact: &PhiOutcome, outer: &PhiOutcome) -> std::result::Result<(), String> {
    match (inner.extremes(), exact.extremes(), outer.extremes()) {
        (_, None, None) if matches!(exact, PhiOutcome::Infeasible) => Ok(()),
        (None, Some(e), Some(o)) => sides(e, e, o),
        (Some(i), Some(e), Some(o)) => sides(i, e, o),
        _ => Err(format!("status: {inner:?} / {exact:?} / {outer:?}")),
    }
}

/// The extreme-by-extreme sandwich of [`sandwiched`] (`i` may be `e` itself when the inner
/// pyramid is infeasible).
fn sides(i: &Extremes, e: &Extremes, o: &Extremes) -> std::result::Result<(), String> {
    let tol = |v: f64| 1e-9 * (1.0 + v.abs());
    for k in 0..6 {
        // Minima: outer <= exact <= inner.
        match (o.min[k].finite(), e.min[k].finite(), i.min[k].finite()) {
            (_, None, _) if o.min[k].finite().is_none() => {}
            (Some(lo), Some(v), Some(hi)) if lo - tol(lo) <= v && v <= hi + tol(hi) => {}
            (None, Some(v), Some(hi)) if v <= hi + tol(hi) => {}
            other => return Err(format!("min {k}: {other:?}")),
        }
        // Maxima: inner <= exact <= outer.
        match (i.max[k].finite(), e.max[k].finite(), o.max[k].finite()) {
            (_, None, None) => {}
            (Some(lo), Some(v), Some(hi)) if lo - tol(lo) <= v && v <= hi + tol(hi) => {}
            (Some(lo), Some(v), None) if lo - tol(lo) <= v => {}
            other => return Err(format!("max {k}: {other:?}")),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn exact_fast_path_and_clarabel_agree(seed in 1u64..u64::MAX, kind in 0usize..5, fingers in 1usize..4, joints in 1usize..4, contacts in 0usize..4) {
        let mut rng = Rng(seed);
        let kinds = [Degeneracy::None, Degeneracy::DuplicateContacts, Degeneracy::DuplicateGenerators, Degeneracy::ContactAtJoint, Degeneracy::EdgeOfFeasibility];
        let mut s = if kinds[kind] as usize == 0 { random_state(&mut rng, fingers, joints, contacts, ConeKind::Exact) } else { degenerate(&mut rng, kinds[kind]) };
        s.friction = s.friction.with_kind(ConeKind::Exact);
        let phi = Phi::new(&s).unwrap();
        let (a, b) = (phi.extremes_with(Method::Auto), phi.extremes_with(Method::Clarabel));
        if let PhiOutcome::SolverTrouble(_) = &b {
            // clarabel gave no verdict: the pyramids judge instead. The inscribed one lies in
            // the true cones and the circumscribed one contains them, so the exact Phi lies
            // between their Phis, extreme by extreme.
            let inner = Phi::new(&GraspState { friction: s.friction.with_kind(ConeKind::Inscribed), ..s.clone() }).unwrap().extremes();
            let outer = Phi::new(&GraspState { friction: s.friction.with_kind(ConeKind::Circumscribed), ..s.clone() }).unwrap().extremes();
            prop_assert!(sandwiched(&inner, &a, &outer).is_ok(), "{:?}: {}", kinds[kind], sandwiched(&inner, &a, &outer).unwrap_err());
            return Ok(());
        }
        if let (Some(_), PhiOutcome::Infeasible) = (a.extremes(), &b) {
            // At the edge of feasibility clarabel may call empty what the fast path holds: the
            // inscribed pyramid's feasible point (its forces lie in the true cones) decides.
            prop_assert!(holds_command(&s).is_ok(), "{:?}: {}", kinds[kind], holds_command(&s).unwrap_err());
            return Ok(());
        }
        // Degenerate blocks (duplicates, the edge of feasibility) may go to clarabel, whose
        // proven gap is its interior point's distance to the optimum (about its tolerance
        // times the duals, which grow there): within 1e-5 of the values. The fast path's own
        // certificates stay within 1e-8.
        let gap_rel = if kinds[kind] == Degeneracy::None { 1e-8 } else { 1e-5 };
        prop_assert!(agree_exact(&a, &b, gap_rel).is_ok(), "{:?}: {}", kinds[kind], agree_exact(&a, &b, gap_rel).unwrap_err());
    }
}

/// An independent feasibility certificate of an exact-cone state: the inscribed pyramid's
/// contact forces at a point of its Phi hold the torque command (`J^T f = tau` to `1e-9` of the
/// torques) and lie in the Coulomb cones (to `1e-9` of their normal force).
fn holds_command(s: &GraspState) -> std::result::Result<(), String> {
    let inner = GraspState {
        friction: s.friction.with_kind(ConeKind::Inscribed),
        ..s.clone()
    };
    let detail = Phi::new(&inner)
        .unwrap()
        .support_detail(&Wrench::zeros(), Method::Simplex);
    if !matches!(detail.outcome, SupportOutcome::Bounded { .. }) {
        return Err(format!("inscribed pyramid: {:?}", detail.outcome));
    }
    for (f, forces) in s.fingers.iter().zip(&detail.contact_forces) {
        let mut tau = DVector::zeros(f.joints.len());
        for (c, force) in f.contacts.iter().zip(forces) {
            tau += joint_torques(&f.joints, c.link, &c.point, force);
            let fn_ = force.dot(&c.normal);
            let ft = (force - c.normal.into_inner() * fn_).norm();
            let mu = c.mu.unwrap_or(s.friction.mu());
            if ft > mu * fn_ + 1e-9 * force.norm() {
                return Err(format!("force {force:?} outside the cone (mu {mu})"));
            }
        }
        let scale = f.torques.iter().fold(0.0, |m: f64, t| m.max(t.abs()));
        for (t, want) in tau.iter().zip(&f.torques) {
            if (t - want).abs() > 1e-9 * scale.max(f64::MIN_POSITIVE) {
                return Err(format!("torque {t} against {want}"));
            }
        }
    }
    Ok(())
}

/// The shipped exact-cone snapshot in micrometres (lengths times 1e-6, torques with them):
/// both paths give the metre-scale extremes times 1e-6, the fast path to 1e-9 relative and
/// clarabel (its rows, variables and objective equilibrated) to 1e-6.
#[test]
fn the_exact_snapshot_in_micrometres_scales_on_both_paths() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/data/exact_cone.json"
    ))
    .unwrap();
    let s = forceflow::snapshot::Snapshot::from_json(&text)
        .unwrap()
        .to_state()
        .unwrap();
    assert_eq!(s.friction.kind(), ConeKind::Exact);
    for (method, tol) in [(Method::Auto, 1e-9), (Method::Clarabel, 1e-6)] {
        let a = Phi::new(&s).unwrap().extremes_with(method);
        let b = Phi::new(&scaled(&s, 1.0, 1e-6)).unwrap().extremes_with(method);
        let (Some(ea), Some(eb)) = (a.extremes(), b.extremes()) else {
            panic!("{a:?}")
        };
        let mag = magnitude(ea);
        for k in 0..6 {
            // Forces keep their unit; moments scale with the lengths.
            let unit = if k < 3 { 1.0 } else { 1e-6 };
            let m = if k < 3 { mag } else { mag * 1e-6 };
            for (p, q) in [(&ea.min[k], &eb.min[k]), (&ea.max[k], &eb.max[k])] {
                match (p.finite(), q.finite()) {
                    (Some(p), Some(q)) => assert!(
                        (q - unit * p).abs() <= tol * m,
                        "{method:?} axis {k}: {q} vs {}",
                        unit * p
                    ),
                    (None, None) => {}
                    other => panic!("{method:?} axis {k}: {other:?}"),
                }
            }
        }
    }
}
