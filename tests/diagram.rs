//! Force-flow diagrams: the paper's findings on the N = 40 figures, formats, parallel runs,
//! and transition stability.
//!
//! Two kinds of figure tests: `paper_statement_*` check what the paper says of each figure
//! (band-free: which way the arrows point); `regression_pin_*` pin the bands and shares read off
//! the N = 40 figures as they are, so a change of a figure shows.
mod common;
#[path = "../examples/common/mod.rs"]
mod tools;
use common::grasp_state;
use forceflow::diagram::*;
use forceflow::friction::*;
use forceflow::geometry::*;
use forceflow::kinematics::*;
use forceflow::math::*;
use forceflow::pipe::*;
use forceflow::sliding::*;
use forceflow::wrench::*;
use forceflow::{paper, render, report, Error};
use std::collections::HashMap;

fn figure(name: &str) -> (paper::Figure, Diagram) {
    let fig = paper::figure(name).unwrap();
    let d = force_flow(&fig.valid_scene(), &fig.grid(40), &fig.axes()).unwrap();
    (fig, d)
}

/// Shares of "+", "-", "o" for `axis` among flow cells whose p_G satisfies `keep`.
fn shares(d: &Diagram, axis: &str, keep: impl Fn(&Point3) -> bool) -> (f64, f64, f64, usize) {
    let mut c: HashMap<&str, usize> = HashMap::new();
    let mut n = 0;
    for cell in d.cells.iter().filter(|c| keep(&c.p_g)) {
        if let Some(s) = cell.state.symbol(axis) {
            *c.entry(s).or_default() += 1;
            n += 1;
        }
    }
    let f = |s| *c.get(s).unwrap_or(&0) as f64 / n.max(1) as f64;
    (f("+"), f("-"), f("o"), n)
}

#[test]
fn regression_pin_fig8a_lifts_below_z_0_29_and_converges_near_x_0_04() {
    let (_, d) = figure("fig8a");
    let (up, down, _, n) = shares(&d, "z", |p| p.z < -0.29);
    assert!(
        n > 100 && up >= 0.95 && down == 0.0,
        "lower part: + {up}, - {down} of {n}"
    );
    let (up, _, circ, n) = shares(&d, "z", |p| p.z > -0.245);
    assert!(
        n > 200 && circ >= 0.85 && up == 0.0,
        "upper part: o {circ}, + {up} of {n}"
    );
    let (plus, _, _, n) = shares(&d, "x", |p| p.x < 0.02);
    assert!(n > 200 && plus >= 0.95, "left of the line: + {plus}");
    let (_, minus, _, n) = shares(&d, "x", |p| p.x > 0.06);
    assert!(n > 50 && minus >= 0.95, "right of the line: - {minus}");
    let xs: Vec<f64> = d
        .cells
        .iter()
        .filter(|c| c.state.symbol("x") == Some("o"))
        .map(|c| c.p_g.x)
        .collect();
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    assert!(
        (0.03..=0.05).contains(&mean),
        "x flow converges near x = 0.04: {mean}"
    );
}

/// In each half-plane beyond the band |y| <= band: the share of `away` (y > 0 "+", y < 0 "-")
/// or `toward` verdicts.
fn beyond_band(d: &Diagram, band: f64) -> [(f64, f64, f64, usize); 2] {
    [shares(d, "y", |p| p.y > band), shares(d, "y", |p| p.y < -band)]
}

#[test]
fn regression_pin_fig8b_band_0_04() {
    let (_, d) = figure("fig8b");
    let [(p_up, m_up, _, n_up), (p_lo, m_lo, _, n_lo)] = beyond_band(&d, 0.04);
    assert!(
        n_up > 300 && p_up >= 0.95 && m_up == 0.0,
        "y > band: + {p_up}, - {m_up}"
    );
    assert!(
        n_lo > 300 && m_lo >= 0.95 && p_lo == 0.0,
        "y < -band: - {m_lo}, + {p_lo}"
    );
    let (_, _, circ, n) = shares(&d, "y", |p| p.y.abs() < 0.025);
    assert!(n > 300 && circ >= 0.95, "inside the band: o {circ}");
}

#[test]
fn regression_pin_fig10_band_0_11() {
    let (_, d) = figure("fig10");
    let [(p_up, m_up, _, n_up), (p_lo, m_lo, _, n_lo)] = beyond_band(&d, 0.11);
    assert!(n_up > 80 && p_up >= 0.95 && m_up == 0.0, "y > band: + {p_up}");
    assert!(n_lo > 80 && m_lo >= 0.95 && p_lo == 0.0, "y < -band: - {m_lo}");
    let (_, _, circ, _) = shares(&d, "y", |p| p.y.abs() < 0.07);
    assert!(circ >= 0.95);
}

#[test]
fn paper_statement_4_cylinder_is_critical() {
    let (_, d) = figure("fig11");
    let (_, _, circ, n) = shares(&d, "y", |_| true);
    assert!(n >= 1500 && circ == 1.0, "o share {circ} of {n}");
}

#[test]
fn regression_pin_fig12_band_0_085() {
    let (_, d) = figure("fig12");
    let [(p_up, m_up, _, n_up), (p_lo, m_lo, _, n_lo)] = beyond_band(&d, 0.085);
    assert!(
        n_up > 200 && m_up >= 0.95 && p_up == 0.0,
        "y > band: - {m_up}, + {p_up}"
    );
    assert!(
        n_lo > 200 && p_lo >= 0.95 && m_lo == 0.0,
        "y < -band: + {p_lo}, - {m_lo}"
    );
}

/// Counts of y arrows pointing toward `y = 0` and away from it, over flow cells.
fn y_arrows(d: &Diagram) -> (usize, usize) {
    let (mut toward, mut away) = (0, 0);
    for c in &d.cells {
        match (c.state.symbol("y"), c.p_g.y > 0.0) {
            (Some("+"), false) | (Some("-"), true) => toward += 1,
            (Some("+"), true) | (Some("-"), false) => away += 1,
            _ => {}
        }
    }
    (toward, away)
}

#[test]
fn paper_statement_2_and_3_convex_objects_are_pushed_away_from_y0() {
    // "the object placed with a bit shift from x axis receives a force, such that it may always
    // push the object away from the axis" (sphere, Fig. 8(b)); the same for the convex tsuzumi.
    for name in ["fig8b", "fig10"] {
        let (toward, away) = y_arrows(&figure(name).1);
        assert!(away > 100 && toward == 0, "{name}: {away} away, {toward} toward");
    }
}

#[test]
fn paper_statement_5_concave_tsuzumi_always_moves_toward_y0() {
    // "the object whose center of gravity is placed in an arbitrary point always moves toward
    // y = 0" (Fig. 12).
    let (toward, away) = y_arrows(&figure("fig12").1);
    assert!(toward > 100 && away == 0, "{toward} toward, {away} away");
}

#[test]
fn parallel_equals_serial_and_formats_parse() {
    let fig = paper::figure("fig12").unwrap();
    let (scene, grid, axes) = (fig.valid_scene(), fig.grid(12), fig.axes());
    let serial = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let a = serial.install(|| force_flow(&scene, &grid, &axes)).unwrap();
    let b = force_flow(&scene, &grid, &axes).unwrap();
    assert_eq!(a, b);
    let json = report::diagram_json(&a, fig.name, &fig.object_name());
    let v: serde_json::Value = serde_json::from_str(&json.to_string()).unwrap();
    assert_eq!(v["figure"], "fig12");
    assert_eq!(v["axes"], serde_json::json!(["x", "y"]));
    let cells = v["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 144);
    for (c, cell) in cells.iter().zip(&a.cells) {
        let p = c["p_g"].as_array().unwrap();
        assert!((p[2].as_f64().unwrap() + 0.22).abs() < 1e-12);
        match c["state"].as_str().unwrap() {
            "flow" => {
                assert!(["+", "-", "o"].contains(&c["flow"]["x"].as_str().unwrap()));
                assert_eq!(c["flow"]["y"].as_str(), cell.state.symbol("y"));
                // The force extremes against an independent solve: clarabel on a fresh posture.
                let (lo, hi) = (
                    c["force_min"].as_array().unwrap(),
                    c["force_max"].as_array().unwrap(),
                );
                let sc = scene.scene();
                let obj = sc.object.placed(&cell.p_g, &Rotation3::identity());
                let Envelopment::Posture(post) = envelop(&sc.hand, &obj, &EnvelopOptions::default()) else {
                    panic!("a flow cell has a posture")
                };
                let phi = Phi::new(&grasp_state(
                    &post,
                    sc.torques.joints().unwrap(),
                    sc.friction,
                    &obj,
                ))
                .unwrap();
                let PhiOutcome::Bounded(e) = phi.extremes_with(Method::Clarabel) else {
                    panic!("a flow cell is bounded")
                };
                for k in 0..3 {
                    assert!((lo[k].as_f64().unwrap() - e.min[k].finite().unwrap()).abs() < 1e-7);
                    assert!((hi[k].as_f64().unwrap() - e.max[k].finite().unwrap()).abs() < 1e-7);
                }
            }
            "outside" => assert!(c["reason"].is_string()),
            "no_equilibrium" => assert!(c.get("flow").is_none()),
            s => panic!("unexpected state {s}"),
        }
    }
    let labels = render::Labels {
        title: "t <&>".into(),
        subtitle: "s".into(),
        u_name: "x".into(),
        v_name: "y".into(),
    };
    let svg = render::diagram_svg(&a, &labels);
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    // One mark per cell, of the cell's kind, plus one of each kind in the legend.
    let count = |f: &dyn Fn(&roxmltree::Node) -> bool| doc.descendants().filter(|n| f(n)).count();
    let arrows = count(&|n| n.tag_name().name() == "line" && n.attribute("marker-end").is_some());
    let circles = count(&|n| n.tag_name().name() == "circle" && n.attribute("fill") == Some("none"));
    let crosses = count(&|n| n.tag_name().name() == "path" && n.attribute("stroke") == Some("#c0392b"));
    let flow = |c: &&Cell| matches!(c.state, CellState::Flow { .. });
    let determined = |c: &&Cell| {
        ["x", "y"]
            .iter()
            .any(|ax| matches!(c.state.symbol(ax), Some("+") | Some("-")))
    };
    let want_arrows = a.cells.iter().filter(flow).filter(determined).count();
    let want_circles = a.cells.iter().filter(flow).count() - want_arrows;
    let want_crosses = a
        .cells
        .iter()
        .filter(|c| c.state.code() == "no_equilibrium")
        .count();
    assert_eq!(
        (arrows, circles, crosses),
        (want_arrows + 1, want_circles + 1, want_crosses + 1)
    );
}

#[test]
fn grid_points_include_both_ends() {
    let g = Grid {
        plane: Plane::xy(-0.2),
        u_range: (-0.1, 0.1),
        v_range: (0.0, 0.3),
        n: 4,
    };
    assert!((g.point(0, 0) - Point3::new(-0.1, 0.0, -0.2)).norm() < 1e-15);
    assert!((g.point(3, 3) - Point3::new(0.1, 0.3, -0.2)).norm() < 1e-15);
    assert!((g.point(1, 2) - Point3::new(-0.1 + 0.2 / 3.0, 0.2, -0.2)).norm() < 1e-15);
    let scene = paper::figure("fig8b").unwrap().scene();
    assert!(matches!(
        Scene {
            orientations: vec![],
            ..scene.clone()
        }
        .validate(),
        Err(Error::DimensionMismatch {
            expected: 1,
            got: 0,
            ..
        })
    ));
    assert!(force_flow(&scene.validate().unwrap(), &Grid { n: 1, ..g }, &[]).is_err());
}

fn fingerless() -> ValidScene {
    Scene {
        hand: Hand::try_new(vec![], Point3::origin(), -Vector3::z()).unwrap(),
        torques: forceflow::grasp::Command::Joints(vec![]),
        object: paper::sphere(Point3::new(0.0, 0.0, -1.0)),
        friction: paper::friction(),
        orientations: vec![Rotation3::identity()],
        envelop: EnvelopOptions::default(),
        method: Method::Auto,
        skip_palm_crossing: false,
        torque_tolerance: None,
    }
    .validate()
    .unwrap()
}

#[test]
fn pipe_closed_form_without_fingers() {
    // Phi = {Mg} = {(0, 0, -1)}: falling along -z passes (i) with margin 1 less the sign
    // tolerance (SIGN_REL times |t . Mg| = 1); the inward normals are horizontal, so (ii) has
    // margin exactly 0 (its scale is 0) and fails.
    let pipe = VirtualPipe {
        base: Point3::new(0.0, 0.0, -1.0),
        t: -Vector3::z_axis(),
        radius: 0.05,
        z_range: (0.0, 0.1),
        goal: Sense::Positive,
    };
    let r = transition_stability(&fingerless(), &pipe, &PipeSampling::default()).unwrap();
    assert!(r.condition_i.pass);
    // The closed form less the proven rounding bound of `t . Mg` (a few ulps).
    let m = r.condition_i.worst.unwrap().margin;
    assert!((1.0 - SIGN_REL - 1e-15..=1.0 - SIGN_REL).contains(&m), "{m}");
    assert!(!r.condition_ii.pass && r.condition_ii.worst.unwrap().margin.abs() < 1e-12);
    assert_eq!(r.condition_i.samples, 9 * (1 + 3 * 16));
    assert_eq!(r.condition_ii.samples, 9 * 16);
    assert!(!r.stable && r.excluded.is_empty());
    // The mirrored goal fails (i) with margin -1.
    let r = transition_stability(
        &fingerless(),
        &VirtualPipe {
            goal: Sense::Negative,
            ..pipe
        },
        &PipeSampling::default(),
    )
    .unwrap();
    assert!(!r.condition_i.pass);
    let m = r.condition_i.worst.unwrap().margin;
    assert!((-1.0 - SIGN_REL - 1e-15..=-1.0 - SIGN_REL).contains(&m), "{m}");
    assert!(transition_stability(
        &fingerless(),
        &VirtualPipe { radius: -1.0, ..pipe },
        &PipeSampling::default()
    )
    .is_err());
}

#[test]
fn pipe_margins_match_a_direct_phi_computation() {
    let fig = paper::figure("fig12").unwrap();
    let scene = fig.valid_scene();
    let pipe = VirtualPipe {
        base: Point3::new(0.02, 0.0, 0.0),
        t: Vector3::z_axis(),
        radius: 0.05,
        z_range: (-0.24, -0.22),
        goal: Sense::Positive,
    };
    let r = transition_stability(
        &scene,
        &pipe,
        &PipeSampling {
            sections: 3,
            rings: 2,
            angles: 12,
        },
    )
    .unwrap();
    let direct = |p: &Point3, d: Vector3| {
        let sc = scene.scene();
        let obj = sc.object.placed(p, &Rotation3::identity());
        let Envelopment::Posture(post) = envelop(&sc.hand, &obj, &EnvelopOptions::default()) else {
            panic!()
        };
        let phi = Phi::new(&grasp_state(
            &post,
            sc.torques.joints().unwrap(),
            sc.friction,
            &obj,
        ))
        .unwrap();
        // min over Phi of d . f = -h(-d).
        match phi.support_with(&-Wrench::new(d.x, d.y, d.z, 0.0, 0.0, 0.0), Method::Clarabel) {
            SupportOutcome::Bounded { value, .. } => -value,
            o => panic!("{o:?}"),
        }
    };
    let w = r.condition_i.worst.unwrap();
    assert!((w.margin - direct(&w.p_g, Vector3::z())).abs() < 1e-6);
    let w = r.condition_ii.worst.unwrap();
    let radial = Vector3::new(w.p_g.x - 0.02, w.p_g.y, 0.0);
    assert!((radial.norm() - 0.05).abs() < 1e-12, "witness on the boundary");
    assert!((w.margin - direct(&w.p_g, -radial.normalize())).abs() < 1e-6);
}

#[test]
fn sphere_has_no_stable_pipe() {
    let scene = paper::figure("fig8b").unwrap().valid_scene();
    let (offsets, radii) = tools::paper_pipe_candidates();
    let template = VirtualPipe {
        base: Point3::origin(),
        t: Vector3::z_axis(),
        radius: 0.0,
        z_range: (-0.30, -0.26),
        goal: Sense::Positive,
    };
    let s = widest_pipe(
        &scene,
        &template,
        &offsets[..3],
        &radii[..4],
        &PipeSampling {
            sections: 3,
            rings: 2,
            angles: 12,
        },
    )
    .unwrap();
    assert!(s.widest.is_none());
    // Condition (ii) fails by a wide margin wherever it can be evaluated: the sphere is pushed
    // away from the x axis.
    for r in &s.tried {
        assert!(
            !r.condition_ii.pass && r.condition_ii.worst.unwrap().margin < -1.0,
            "{:?}",
            r.condition_ii
        );
    }
}

#[test]
fn paper_figures_tool_writes_every_file() {
    let dir = std::env::temp_dir().join(format!("forceflow-figs-{}", std::process::id()));
    let out = tools::paper_figures(&[dir.to_string_lossy().into_owned(), "--n".into(), "5".into()]);
    assert_eq!(out.code, 0, "{}", out.stderr);
    for f in ["fig8a", "fig8b", "fig10", "fig11", "fig12"] {
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{f}.json"))).unwrap()).unwrap();
        assert_eq!(j["cells"].as_array().unwrap().len(), 25);
        roxmltree::Document::parse(&std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap()).unwrap();
    }
    // The certified figures: every flow cell carries a flag per shown axis, and a certified
    // arrow is a model arrow of the same sense (the plain figure's).
    for f in ["fig8b", "fig12"] {
        let read = |n: &str| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(dir.join(n)).unwrap()).unwrap()
        };
        let (r, m) = (read(&format!("{f}_robust.json")), read(&format!("{f}.json")));
        let (rc, mc) = (r["cells"].as_array().unwrap(), m["cells"].as_array().unwrap());
        assert_eq!(rc.len(), 25);
        for (a, b) in rc.iter().zip(mc) {
            assert_eq!(a["state"], b["state"]);
            assert_eq!(a["flow"], b["flow"]);
            if a["state"] == "flow" {
                for (axis, flag) in a["certified"].as_object().unwrap() {
                    if flag == true {
                        assert_ne!(a["flow"][axis], "o", "{f}: a certified axis has an arrow");
                    }
                }
            }
        }
        let svg = std::fs::read_to_string(dir.join(format!("{f}_robust.svg"))).unwrap();
        roxmltree::Document::parse(&svg).unwrap();
        assert!(svg.contains("model only"));
    }
    assert!(out.stdout.contains("fig12_robust:") && out.stdout.contains("arrows certified"));
    for f in ["transition_sphere.json", "transition_tsuzumi.json"] {
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(f)).unwrap()).unwrap();
        assert_eq!(j["candidates"].as_array().unwrap().len(), 84);
        assert_eq!(j["certification"]["orientations"], 9);
        assert_eq!(j["certification"]["cone"], "exact");
        for c in j["candidates"].as_array().unwrap() {
            // Certified stability implies the model's.
            assert!(c["certified"].is_boolean());
            assert!(c["certified"] == false || c["stable"] == true);
        }
    }
    // Fig. 4 holds the origin, Fig. 5 does not; both are bounded polygons, and the sphere of
    // Fig. 5 is guaranteed to slide up: its polygon lies above f_z = 0.
    for (f, inside) in [("fig4", true), ("fig5", false)] {
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(format!("{f}.json"))).unwrap()).unwrap();
        assert_eq!(j["contains_origin"], inside, "{f}");
        assert_eq!(j["projection"]["status"], "bounded");
        let fz_min = j["projection"]["vertices"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v[1].as_f64().unwrap())
            .fold(f64::INFINITY, f64::min);
        assert_eq!(fz_min > 0.0, !inside, "{f}: f_z min {fz_min}");
        assert_eq!(j["projection"]["ball_radius"].as_f64().unwrap() > 0.0, inside);
        roxmltree::Document::parse(&std::fs::read_to_string(dir.join(format!("{f}.svg"))).unwrap()).unwrap();
    }
    roxmltree::Document::parse(&std::fs::read_to_string(dir.join("fig4_forces_3d.svg")).unwrap()).unwrap();
    // The torque atlases (41 x 41 whatever --n) and the syntheses.
    let read = |f: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join(f)).unwrap()).unwrap()
    };
    for (obj, stable) in [("sphere", false), ("tsuzumi", true)] {
        let a = read(&format!("torque_atlas_{obj}.json"));
        assert_eq!(a["margin"].as_array().unwrap().len(), 41);
        assert_eq!(a["tau1"].as_array().unwrap().len(), 41);
        roxmltree::Document::parse(
            &std::fs::read_to_string(dir.join(format!("torque_atlas_{obj}.svg"))).unwrap(),
        )
        .unwrap();
        let s = read(&format!("synthesis_{obj}.json"));
        assert_eq!(s["stable"], stable, "{obj}");
        assert_eq!(
            s["best"]["report"]["stable"], stable,
            "{obj}: the recomputed report agrees"
        );
        assert!(s["evaluations"].as_u64().unwrap() > 0);
    }
    assert!(out
        .stdout
        .contains("tsuzumi r=0.1: a stable (pipe, command) pair exists"));
    assert!(out
        .stdout
        .contains("sphere: a stable (pipe, command) pair does not exist"));
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(tools::paper_figures(&[]).code, 2);
}

#[test]
fn orientation_sets_take_the_min_of_mins_and_max_of_maxes() {
    let fig = paper::figure("fig12").unwrap();
    let p = Point3::new(0.02, 0.1, -0.22);
    let tilts = tilt_grid(&[Vector3::x_axis()], &[-0.02, 0.0, 0.02]);
    let axes = fig.axes();
    let one = |r: Rotation3| {
        let scene = Scene {
            orientations: vec![r],
            ..fig.scene()
        };
        match scene.validate().unwrap().evaluate(&p, &axes).unwrap() {
            CellState::Flow { axes, .. } => axes,
            s => panic!("{s:?}"),
        }
    };
    let singles: Vec<_> = tilts.iter().map(|r| one(*r)).collect();
    let CellState::Flow { axes: all, .. } = Scene {
        orientations: tilts.clone(),
        ..fig.scene()
    }
    .validate()
    .unwrap()
    .evaluate(&p, &axes)
    .unwrap() else {
        panic!()
    };
    for (k, a) in all.iter().enumerate() {
        let lo = singles
            .iter()
            .map(|s| s[k].verdict.min_min)
            .fold(f64::INFINITY, f64::min);
        let hi = singles
            .iter()
            .map(|s| s[k].verdict.max_max)
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(a.verdict.min_min, lo);
        assert_eq!(a.verdict.max_max, hi);
        // A guarantee over the set is a guarantee for every member, the same way.
        if let Some(sense) = a.verdict.slides {
            assert!(singles.iter().all(|s| s[k].verdict.slides == Some(sense)));
        }
    }
    // The y verdict over the tilts here is determined and toward y = 0 (the paper's Fig. 12).
    assert_eq!(all[1].verdict.slides, Some(Sense::Negative));
}

#[test]
fn invalid_scenes_are_errors() {
    let fig = paper::figure("fig8b").unwrap();
    let axes = fig.axes();
    let bad = |torques: Vec<Vec<f64>>| {
        Scene {
            torques: torques.into(),
            ..fig.scene()
        }
        .validate()
    };
    assert!(matches!(
        bad(vec![vec![0.5, 0.1]; 2]),
        Err(Error::DimensionMismatch {
            expected: 3,
            got: 2,
            ..
        })
    ));
    assert!(matches!(
        bad(vec![vec![0.5]; 3]),
        Err(Error::DimensionMismatch {
            what: forceflow::Subject::Torques { finger: 0 },
            expected: 2,
            got: 1
        })
    ));
    assert!(matches!(
        bad(vec![vec![f64::NAN, 0.1]; 3]),
        Err(Error::NonFinite {
            what: forceflow::Subject::Torques { finger: 0 }
        })
    ));
    assert!(fig
        .valid_scene()
        .evaluate(&Point3::new(f64::NAN, 0.0, 0.0), &axes)
        .is_err());
    let pipe = VirtualPipe {
        base: Point3::origin(),
        t: Vector3::z_axis(),
        radius: 0.02,
        z_range: (-0.3, -0.26),
        goal: Sense::Positive,
    };
    let scene = fig.valid_scene();
    for bad in [
        VirtualPipe { radius: -0.1, ..pipe },
        VirtualPipe {
            z_range: (-0.2, -0.3),
            ..pipe
        },
        VirtualPipe {
            base: Point3::new(f64::NAN, 0.0, 0.0),
            ..pipe
        },
    ] {
        assert!(transition_stability(&scene, &bad, &PipeSampling::default()).is_err());
    }
    let few = PipeSampling {
        angles: 2,
        ..PipeSampling::default()
    };
    assert!(transition_stability(&scene, &pipe, &few).is_err());
}

#[test]
fn guarantees_nest_with_the_cone_models() {
    // Phi(inscribed) within Phi(exact) within Phi(circumscribed): an arrow under a larger cone
    // is an arrow, the same way, under every smaller one; never the reverse direction.
    let fig = paper::figure("fig8b").unwrap();
    let axes = fig.axes();
    let run = |kind| {
        let scene = Scene {
            friction: paper::friction().with_kind(kind),
            ..fig.scene()
        };
        force_flow(&scene.validate().unwrap(), &fig.grid(20), &axes).unwrap()
    };
    let (ins, ext, cir) = (
        run(ConeKind::Inscribed),
        run(ConeKind::Exact),
        run(ConeKind::Circumscribed),
    );
    let mut arrows = [0; 3];
    for ((a, b), c) in ins.cells.iter().zip(&ext.cells).zip(&cir.cells) {
        for ax in &axes {
            let s: Vec<Option<&str>> = [a, b, c].iter().map(|x| x.state.symbol(&ax.name)).collect();
            for (k, v) in s.iter().enumerate() {
                if matches!(v, Some("+") | Some("-")) {
                    arrows[k] += 1;
                }
            }
            if let (Some(big), Some(small)) = (s[2], s[1]) {
                assert!(
                    big == "o" || big == small,
                    "circumscribed {big} vs exact {small} at {:?}",
                    a.p_g
                );
            }
            if let (Some(big), Some(small)) = (s[1], s[0]) {
                assert!(
                    big == "o" || big == small,
                    "exact {big} vs inscribed {small} at {:?}",
                    a.p_g
                );
            }
        }
    }
    assert!(
        arrows[0] >= arrows[1] && arrows[1] >= arrows[2] && arrows[2] > 100,
        "{arrows:?}"
    );
}
