//! The shape of Phi: projections against brute-force vertex enumeration and the LP, sections
//! against the LP with equality rows, Phi_ext = -Phi, volumes against Monte Carlo and closed
//! forms, the pictures and the phi_projection tool.
mod common;
#[path = "../examples/common/mod.rs"]
mod tools;
use common::*;
use forceflow::friction::*;
use forceflow::grasp::*;
use forceflow::math::*;
use forceflow::polytope::*;
use forceflow::snapshot::Snapshot;
use forceflow::wrench::*;
use nalgebra::DMatrix as M;

fn data(name: &str) -> String {
    std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/data")
            .join(name),
    )
    .unwrap()
}

fn state_of(name: &str) -> GraspState {
    Snapshot::from_json(&data(name)).unwrap().to_state().unwrap()
}

fn bounded(o: ProjectionOutcome) -> Polytope {
    match o {
        ProjectionOutcome::Bounded(p) => p,
        o => panic!("not bounded: {o:?}"),
    }
}

/// The vertices of `{lambda >= 0 : B lambda = tau}` by enumerating bases (None if unbounded
/// directions exist is not checked here: callers use bounded instances).
fn finger_vertices(b: &M<f64>, tau: &[f64]) -> Vec<DVector> {
    let (_, cols) = b.shape();
    let rank = b.clone().svd(false, false).rank(1e-10);
    let tau_v = DVector::from_column_slice(tau);
    let mut out = Vec::new();
    if rank == 0 {
        if tau.iter().all(|t| t.abs() < 1e-12) {
            out.push(DVector::zeros(cols));
        }
        return out;
    }
    for s in subsets(cols, rank) {
        let bs = b.select_columns(&s);
        let Ok(x) = bs.clone().svd(true, true).solve(&tau_v, 1e-12) else {
            continue;
        };
        if (&bs * &x - &tau_v).amax() > 1e-9 * (1.0 + tau_v.amax()) || x.iter().any(|&v| v < -1e-9) {
            continue;
        }
        let mut lam = DVector::zeros(cols);
        for (&j, &xj) in s.iter().zip(x.iter()) {
            lam[j] = xj;
        }
        out.push(lam);
    }
    out
}

/// Every point `Mg + sum_i W_i lambda_i` over the fingers' vertex combinations: Phi's vertices
/// are among them.
fn brute_points(state: &GraspState) -> Vec<Wrench> {
    let w = state.weight;
    let mut pts = vec![Wrench::new(w.x, w.y, w.z, 0.0, 0.0, 0.0)];
    for i in 0..state.fingers.len() {
        let (b, tau, ws) = finger_lp(state, i);
        let verts: Vec<Wrench> = finger_vertices(&b, &tau)
            .iter()
            .map(|l| ws.iter().zip(l.iter()).map(|(wc, x)| wc * *x).sum())
            .collect();
        pts = pts
            .iter()
            .flat_map(|p| verts.iter().map(move |v| p + v))
            .collect();
    }
    pts
}

/// Andrew's monotone chain: the convex hull, counter-clockwise, without collinear points.
fn monotone_chain(mut p: Vec<[f64; 2]>, tol: f64) -> Vec<[f64; 2]> {
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    let cross = |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in iter {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= tol {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
}

fn shoelace(p: &[[f64; 2]]) -> f64 {
    (0..p.len())
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % p.len()]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        / 2.0
}

#[test]
fn vertices_match_brute_force_enumeration() {
    let mut rng = Rng(0x2d7);
    let sub = Subspace::axes(&[Axis::Fx, Axis::Fz]).unwrap();
    let mut checked = 0;
    for _ in 0..60 {
        let s = random_state(&mut rng, 2, 2, 2, ConeKind::Inscribed);
        let phi = Phi::new(&s).unwrap();
        let ProjectionOutcome::Bounded(p) = projection(&phi, &sub, &ProjectionOptions::default()) else {
            continue;
        };
        let pts: Vec<[f64; 2]> = brute_points(&s).iter().map(|u| [u[0], u[2]]).collect();
        let scale = pts.iter().map(|q| q[0].abs().max(q[1].abs())).fold(1.0, f64::max);
        let hull = monotone_chain(pts, 1e-12 * scale * scale);
        assert_eq!(p.vertices().len(), hull.len(), "{:?} vs {hull:?}", p.vertices());
        for h in &hull {
            assert!(
                p.vertices()
                    .iter()
                    .any(|v| (v[0] - h[0]).abs().max((v[1] - h[1]).abs()) < 1e-7 * scale),
                "brute vertex {h:?} missing"
            );
        }
        assert!((p.measure() - shoelace(&hull)).abs() < 1e-7 * scale * scale);
        // The vertices come counter-clockwise.
        let mine: Vec<[f64; 2]> = p.vertices().iter().map(|v| [v[0], v[1]]).collect();
        assert!(shoelace(&mine) > 0.0);
        checked += 1;
    }
    assert!(checked >= 10, "{checked} bounded instances");
}

fn random_unit(rng: &mut Rng, k: usize) -> DVector {
    loop {
        let v = DVector::from_fn(k, |_, _| 2.0 * rng.next() - 1.0);
        if v.norm() > 0.1 && v.norm() <= 1.0 {
            return v.normalize();
        }
    }
}

#[test]
fn support_matches_the_lp_in_1000_directions() {
    let mut rng = Rng(0x5eed);
    for (file, axes) in [
        ("paper_sphere.json", vec![Axis::Fx, Axis::Fy, Axis::Fz]),
        ("paper_tsuzumi.json", vec![Axis::Mx, Axis::My, Axis::Mz]),
        ("paper_tsuzumi.json", vec![Axis::Fx, Axis::Mz]),
    ] {
        let phi = Phi::new(&state_of(file)).unwrap();
        let sub = Subspace::axes(&axes).unwrap();
        let p = bounded(projection(&phi, &sub, &ProjectionOptions::default()));
        for _ in 0..1000 {
            let c = random_unit(&mut rng, axes.len());
            let mut d = Wrench::zeros();
            for (i, a) in axes.iter().enumerate() {
                d[*a as usize] = c[i];
            }
            let SupportOutcome::Bounded { value, scale, .. } = phi.support(&d) else {
                panic!()
            };
            let got = p.support(&c);
            // Inner approximation: never above the LP, and within the stated tolerance of it.
            assert!(got <= value + 1e-12 * scale, "{got} > {value}");
            assert!(
                value - got <= p.tolerance() + 1e-9 * scale,
                "{file}: {got} vs {value} (tol {})",
                p.tolerance()
            );
        }
        assert!(p.tolerance() <= 1e-8, "relative tolerance: {}", p.tolerance());
    }
}

/// The zero-moment section of Phi in all three force coordinates.
fn force_section(phi: &Phi) -> ProjectionOutcome {
    section(
        phi,
        Section::ZeroMoment,
        &[Axis::Fx, Axis::Fy, Axis::Fz],
        &ProjectionOptions::default(),
    )
    .unwrap()
}

/// The paper sphere posture with its weight replaced so that the fingers balance it at the
/// centroid of the zero-moment section: Phi then contains the origin.
fn held_sphere() -> GraspState {
    let s = state_of("paper_sphere.json");
    let phi = Phi::new(&s).unwrap();
    let sec = bounded(force_section(&phi));
    let centre = sec.vertices().iter().fold(DVector::zeros(3), |a, v| a + v) / sec.vertices().len() as f64;
    GraspState {
        weight: s.weight - Vector3::new(centre[0], centre[1], centre[2]),
        ..s
    }
}

#[test]
fn sections_match_the_lp_with_equality_rows() {
    let mut rng = Rng(0xabc);
    let phi = Phi::new(&state_of("paper_sphere.json")).unwrap();
    let held = Phi::new(&held_sphere()).unwrap();
    let mut ws = LpWorkspace::default();
    let mut out = Vec::new();
    // Under its own weight the sphere has no wrench of zero force: both solvers say so.
    assert_eq!(
        section(
            &phi,
            Section::ZeroForce,
            &[Axis::Mx, Axis::My, Axis::Mz],
            &ProjectionOptions::default()
        )
        .unwrap(),
        ProjectionOutcome::Infeasible
    );
    phi.section_batch(
        Section::ZeroForce,
        &[Wrench::ith(3, 1.0)],
        Method::Clarabel,
        &mut ws,
        &mut out,
    );
    assert_eq!(out[0], SupportOutcome::Infeasible);
    for (phi, which, axes) in [
        (&phi, Section::ZeroMoment, [Axis::Fx, Axis::Fy, Axis::Fz]),
        (&held, Section::ZeroForce, [Axis::Mx, Axis::My, Axis::Mz]),
    ] {
        let p = bounded(section(phi, which, &axes, &ProjectionOptions::default()).unwrap());
        for _ in 0..200 {
            let c = random_unit(&mut rng, 3);
            let mut d = Wrench::zeros();
            for (i, a) in axes.iter().enumerate() {
                d[*a as usize] = c[i];
            }
            // The reference: clarabel on the whole LP with the section's equality rows.
            phi.section_batch(which, &[d], Method::Clarabel, &mut ws, &mut out);
            let SupportOutcome::Bounded { value, point, .. } = &out[0] else {
                panic!("{:?}", out[0])
            };
            for (k, pinned) in which.pinned().iter().enumerate() {
                if *pinned {
                    assert!(point[k].abs() < 1e-7, "the section holds coordinate {k} at zero");
                }
            }
            assert!(
                (p.support(&c) - value).abs() < 1e-6 * (1.0 + value.abs()),
                "{which:?}"
            );
        }
    }
    // The section lies inside the projection (a section is a subset).
    let forces = Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz]).unwrap();
    let proj = bounded(projection(&phi, &forces, &ProjectionOptions::default()));
    let sec = bounded(force_section(&phi));
    assert!(sec.vertices().iter().all(|v| proj.contains(v)));
    assert!(sec.measure() < proj.measure());
    // A pinned axis is refused.
    assert!(section(
        &phi,
        Section::ZeroMoment,
        &[Axis::Fx, Axis::Mz],
        &ProjectionOptions::default()
    )
    .is_err());
}

#[test]
fn phi_ext_is_minus_phi() {
    let phi = Phi::new(&state_of("paper_tsuzumi.json")).unwrap();
    let sub = Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz]).unwrap();
    let opts = ProjectionOptions::default();
    let a = bounded(admissible_external(&phi, &sub, &opts));
    let b = bounded(projection(&phi, &sub, &opts)).negated();
    assert_eq!(a.vertices().len(), b.vertices().len());
    for v in a.vertices() {
        assert!(b.vertices().iter().any(|w| (v - w).amax() < 1e-9));
    }
    assert!((a.measure() - b.measure()).abs() < 1e-9 * a.measure());
}

#[test]
fn force_volume_matches_monte_carlo() {
    // x is in the force projection exactly when the grasp with weight Mg - x has a wrench of
    // zero force: a membership test by the LP, independent of the hull.
    let s = state_of("paper_sphere.json");
    let phi = Phi::new(&s).unwrap();
    let sub = Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz]).unwrap();
    let p = bounded(projection(&phi, &sub, &ProjectionOptions::default()));
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in p.vertices() {
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
    }
    let box_volume: f64 = (0..3).map(|k| hi[k] - lo[k]).product();
    let mut rng = Rng(0x77);
    let (n, mut inside, mut agree) = (3000, 0, 0);
    let mut ws = LpWorkspace::default();
    let mut out = Vec::new();
    for _ in 0..n {
        let x = Vector3::from_fn(|k, _| lo[k] + (hi[k] - lo[k]) * rng.next());
        let shifted = GraspState {
            weight: s.weight - x,
            ..s.clone()
        };
        Phi::new(&shifted).unwrap().section_batch(
            Section::ZeroForce,
            &[Wrench::ith(3, 1.0)],
            Method::Simplex,
            &mut ws,
            &mut out,
        );
        let member = !matches!(out[0], SupportOutcome::Infeasible);
        inside += usize::from(member);
        agree += usize::from(member == p.contains(&DVector::from_column_slice(x.as_slice())));
    }
    let frac = inside as f64 / n as f64;
    let sigma = box_volume * (frac * (1.0 - frac) / n as f64).sqrt();
    assert!(
        (frac * box_volume - p.measure()).abs() < 4.0 * sigma,
        "MC {} vs {}",
        frac * box_volume,
        p.measure()
    );
    // The hull's own membership agrees with the LP's almost everywhere (only within the
    // tolerance of the boundary may they differ).
    assert!(agree as f64 >= 0.999 * n as f64, "{agree} of {n}");
}

/// A one-joint finger with four frictionless generators on its link (flipped where needed so
/// that each holds a positive torque).
fn tetra_finger(rng: &mut Rng, origin: [f64; 3], axis: [f64; 3]) -> FingerState {
    let j = joint(origin, axis);
    let contacts = (0..4)
        .map(|_| {
            let p = Point3::new(
                0.3 * rng.next() - 0.15,
                0.3 * rng.next() - 0.15,
                0.3 * rng.next() - 0.15,
            );
            let mut g = Vector3::new(
                2.0 * rng.next() - 1.0,
                2.0 * rng.next() - 1.0,
                2.0 * rng.next() - 1.0,
            );
            if j.axis().dot(&(p - j.origin()).cross(&g)) < 0.0 {
                g = -g;
            }
            let mut c = Contact::new(0, p, UnitVector3::new_normalize(g));
            c.generators = Some(vec![UnitVector3::new_normalize(g)]);
            c
        })
        .collect();
    FingerState {
        joints: vec![j],
        torques: vec![0.5],
        contacts,
    }
}

#[test]
fn six_d_volume_of_two_tetrahedra_is_their_determinant() {
    // A one-joint finger's {lambda >= 0 : a . lambda = tau} is a simplex with vertices
    // tau / a_j e_j, so each finger's Phi is a tetrahedron of wrenches (flat in 6-D: a finger
    // holds a fixed moment about its joint axis). Two fingers with different axes add up to
    // T1 + T2, the image of the product of two 3-simplices under [A B] (their edge vectors):
    // its volume is |det [A B]| / (3! 3!).
    let mut rng = Rng(0x6d);
    let s = GraspState {
        actuators: vec![],
        fingers: vec![
            tetra_finger(&mut rng, [0.3, 0.0, 0.0], [0.0, 0.0, 1.0]),
            tetra_finger(&mut rng, [0.0, 0.3, 0.2], [1.0, 0.0, 0.0]),
        ],
        palm: vec![],
        friction: FrictionModel::inscribed(0.0, 4).unwrap(),
        weight: Vector3::new(0.0, 0.0, -1.0),
        center_of_gravity: Point3::new(0.05, 0.0, 0.0),
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    };
    let length = 0.2;
    let scaled = |u: &Wrench| DVector::from_fn(6, |i, _| if i < 3 { u[i] } else { u[i] / length });
    let mut cols = Vec::new();
    for i in 0..2 {
        let (b, tau, ws) = finger_lp(&s, i);
        let v: Vec<DVector> = (0..4).map(|k| scaled(&(ws[k] * (tau[0] / b[(0, k)])))).collect();
        cols.extend((1..4).map(|k| &v[k] - &v[0]));
    }
    let want = M::from_columns(&cols).determinant().abs() / 36.0;
    let phi = Phi::new(&s).unwrap();
    let r = robustness(&phi, length, &ProjectionOptions::default()).unwrap();
    let ProjectionOutcome::Bounded(p6) = &r.volume_6d else {
        panic!("{:?}", r.volume_6d)
    };
    assert_eq!(p6.vertices().len(), 16, "the 4 x 4 sums are the vertices");
    assert!(
        (p6.measure() - want).abs() < 1e-9 * want,
        "{} vs {want}",
        p6.measure()
    );
    // One finger alone is flat in 6-D: reported as such, with its dimension.
    let one = GraspState {
        fingers: vec![s.fingers[0].clone()],
        ..s.clone()
    };
    let sub6 = Subspace::matrix(M::identity(6, 6)).unwrap();
    assert!(matches!(
        projection(&Phi::new(&one).unwrap(), &sub6, &ProjectionOptions::default()),
        ProjectionOutcome::Degenerate { dimension: 3, .. }
    ));
    // A budget below the vertex count is a typed outcome, not a hang.
    let tight = ProjectionOptions {
        max_vertices: 8,
        ..ProjectionOptions::default()
    };
    assert!(matches!(
        projection(&phi, &sub6, &tight),
        ProjectionOutcome::TooLarge { limit: 8, .. }
    ));
    assert!(robustness(&phi, 0.0, &ProjectionOptions::default()).is_err());
}

#[test]
fn robustness_balls_of_a_grasp_that_holds() {
    let phi = Phi::new(&held_sphere()).unwrap();
    assert_eq!(phi.contains_origin(), Membership::Inside);
    let r = robustness(&phi, 0.2, &ProjectionOptions::default()).unwrap();
    // The force ball is the smallest facet offset of the zero-moment section; independently,
    // the section's support in any direction bounds it from above, and in some direction comes
    // within the tolerance of it.
    assert!(r.force_ball > 0.0 && r.moment_ball > 0.0);
    let sec = bounded(force_section(&phi));
    let mut rng = Rng(3);
    let mut closest = f64::INFINITY;
    for _ in 0..2000 {
        let c = random_unit(&mut rng, 3);
        let h = sec.support(&c);
        assert!(r.force_ball <= h + 1e-9);
        closest = closest.min(h);
    }
    assert!(
        closest - r.force_ball < 0.05 * r.force_ball,
        "{closest} vs {}",
        r.force_ball
    );
    assert!(r.force_volume.unwrap() > 0.0);
    // Three fingers of 16 generators each: the 6-D hull is past the default budget, reported so.
    assert!(matches!(
        r.volume_6d,
        ProjectionOutcome::TooLarge { .. } | ProjectionOutcome::Bounded(_)
    ));
}

#[test]
fn pictures_are_well_formed_svg() {
    let phi = Phi::new(&state_of("paper_sphere.json")).unwrap();
    let opts = ProjectionOptions::default();
    let p2 = bounded(projection(
        &phi,
        &Subspace::axes(&[Axis::Fx, Axis::Fz]).unwrap(),
        &opts,
    ));
    let p3 = bounded(projection(
        &phi,
        &Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz]).unwrap(),
        &opts,
    ));
    let labels = forceflow::render::ProjectionLabels {
        title: "t <&>".into(),
        subtitle: "s".into(),
        axes: vec!["f_x".into(), "f_z".into(), "f_y".into()],
        unit: "N".into(),
    };
    let svg2 = forceflow::render::projection_svg(&p2, &DVector::from_vec(vec![0.0, -1.0]), &labels);
    let doc = roxmltree::Document::parse(&svg2).expect("well-formed SVG");
    let polys: Vec<_> = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polygon")
        .collect();
    assert_eq!(polys.len(), 1);
    assert_eq!(
        polys[0].attribute("points").unwrap().split(' ').count(),
        p2.vertices().len()
    );
    let svg3 = forceflow::render::projection_svg_3d(&p3, &labels);
    let doc = roxmltree::Document::parse(&svg3).expect("well-formed SVG");
    // Every facet of Phi and of Phi_ext is drawn.
    let polys = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polygon")
        .count();
    assert_eq!(polys, 2 * p3.facets().len());
}

#[test]
fn facets_are_counter_clockwise_from_outside() {
    let phi = Phi::new(&state_of("paper_tsuzumi.json")).unwrap();
    let p = bounded(projection(
        &phi,
        &Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz]).unwrap(),
        &ProjectionOptions::default(),
    ));
    let v = |i: usize| Vector3::new(p.vertices()[i][0], p.vertices()[i][1], p.vertices()[i][2]);
    for f in p.facets() {
        let n = Vector3::new(f.normal[0], f.normal[1], f.normal[2]);
        // Newell's normal of the polygon, in its vertex order, points outward.
        let newell: Vector3 = (0..f.vertices.len())
            .map(|k| v(f.vertices[k]).cross(&v(f.vertices[(k + 1) % f.vertices.len()])))
            .sum();
        assert!(newell.dot(&n) > 0.0);
        for &i in &f.vertices {
            assert!(
                (n.dot(&v(i)) - f.offset).abs() <= 1e-7,
                "vertex on its facet's plane"
            );
        }
    }
    // Euler's formula for a convex polyhedron.
    let edges: usize = p.facets().iter().map(|f| f.vertices.len()).sum::<usize>() / 2;
    assert_eq!(p.vertices().len() + p.facets().len(), edges + 2);
}

#[test]
fn phi_projection_tool_on_the_shipped_snapshots() {
    let run = |args: &[&str], file: &str| {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        let out = tools::phi_projection(&args, &data(file));
        (
            out.code,
            serde_json::from_str::<serde_json::Value>(&out.stdout).ok(),
            out.stderr,
        )
    };
    for (file, status) in [
        ("paper_sphere.json", "bounded"),
        ("paper_tsuzumi.json", "bounded"),
        ("issue_example.json", "bounded"),
        ("infeasible.json", "infeasible"),
        ("palm_unbounded.json", "unbounded"),
    ] {
        let (code, v, err) = run(&["--axes", "fx,fz"], file);
        assert_eq!(code, 0, "{file}: {err}");
        let v = v.unwrap();
        assert_eq!(v["status"], status, "{file}");
        if status == "bounded" {
            assert!(v["area"].as_f64().unwrap() > 0.0);
            assert!(v["ball_radius"].is_number());
        }
        if status == "unbounded" {
            assert!(!v["rays"].as_array().unwrap().is_empty());
        }
        let (code, v, _) = run(&["--axes=fx,fy,fz"], file);
        assert_eq!(code, 0);
        let v = v.unwrap();
        assert_eq!(v["status"], status);
        if status == "bounded" {
            assert!(v["volume"].as_f64().unwrap() > 0.0 && v["facets"].is_array());
        }
    }
    let (code, v, _) = run(&["--axes", "fx,fy,fz", "--section"], "paper_sphere.json");
    assert_eq!(code, 0);
    assert_eq!(v.unwrap()["status"], "bounded");
    let svg = std::env::temp_dir().join(format!("forceflow-proj-{}.svg", std::process::id()));
    let (code, _, err) = run(
        &["--axes", "fx,fz", "--svg", svg.to_str().unwrap()],
        "paper_sphere.json",
    );
    assert_eq!(code, 0, "{err}");
    roxmltree::Document::parse(&std::fs::read_to_string(&svg).unwrap()).unwrap();
    std::fs::remove_file(&svg).ok();
    // Bad input: exit 2 and one line on stderr.
    for args in [
        vec!["--axes", "fx"],
        vec!["--axes", "fx,fq"],
        vec!["--axes", "fx,fx"],
        vec![],
        vec!["--axes", "fx,fz", "--bogus"],
        vec!["--axes", "fx,mz", "--section"],
    ] {
        let (code, _, err) = run(&args, "paper_sphere.json");
        assert_eq!(code, 2, "{args:?}");
        assert_eq!(err.lines().count(), 1);
    }
    let out = tools::phi_projection(&["--axes".into(), "fx,fz".into()], "{not json");
    assert_eq!((out.code, out.stderr.lines().count()), (2, 1));
}
