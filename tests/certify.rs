//! Certified verdicts: arrows of the model that also hold for the exact Coulomb cone over an
//! orientation set, checked against a cell-by-cell recomputation.
use forceflow::certify::*;
use forceflow::diagram::*;
use forceflow::friction::ConeKind;
use forceflow::math::*;
use forceflow::paper;

/// The certified diagram against a direct recomputation: the robust scene evaluated at every
/// model arrow, the sense compared axis by axis.
#[test]
fn certified_arrows_are_the_model_arrows_that_hold_under_the_exact_cone_and_the_tilts() {
    let cert = Certification::paper_tilts();
    assert_eq!(cert.orientations().len(), 9);
    for name in ["fig8b", "fig12"] {
        let fig = paper::figure(name).unwrap();
        let (grid, axes) = (fig.grid(12), fig.axes());
        let model = fig.valid_scene();
        let d = certified_diagram(&model, &cert, &grid, &axes).unwrap();
        let plain = force_flow(&model, &grid, &axes).unwrap();
        let robust = cert.robust_scene(&model).unwrap();
        assert_eq!(robust.scene().friction.kind(), ConeKind::Exact);
        let (mut yes, mut no) = (0, 0);
        for (c, p) in d.cells.iter().zip(&plain.cells) {
            assert_eq!(c.state.code(), p.state.code(), "cells are the model's");
            let CellState::Flow { axes: flows, .. } = &c.state else {
                continue;
            };
            let r = robust.evaluate(&c.p_g, &axes).unwrap();
            for a in flows {
                assert_eq!(
                    c.state.symbol(&a.name),
                    p.state.symbol(&a.name),
                    "verdicts are the model's"
                );
                let expect = match a.verdict.slides {
                    None => Certainty::NoArrow,
                    Some(_) if r.symbol(&a.name) == c.state.symbol(&a.name) => Certainty::Certified,
                    Some(_) => Certainty::ModelOnly,
                };
                assert_eq!(a.certainty, Some(expect), "{name} {} at {:?}", a.name, c.p_g);
                match expect {
                    Certainty::Certified => yes += 1,
                    Certainty::ModelOnly => no += 1,
                    Certainty::NoArrow => {}
                }
            }
        }
        assert_eq!(arrow_counts(&d), (yes, no));
        assert!(yes > 0, "{name}: some arrows certified");
        // The JSON carries one flag per shown axis on every flow cell.
        let j = forceflow::report::diagram_json(&d, name, "x");
        for cell in j["cells"].as_array().unwrap() {
            if cell["state"] == "flow" {
                for a in &axes {
                    assert!(cell["certified"][&a.name].is_boolean(), "{cell}");
                }
            } else {
                assert!(cell.get("certified").is_none());
            }
        }
        // And the SVG has both arrow styles' legend entries.
        let labels = forceflow::render::Labels {
            title: name.into(),
            subtitle: String::new(),
            u_name: "x".into(),
            v_name: "y".into(),
        };
        let svg = forceflow::render::diagram_svg(&d, &labels);
        assert!(
            svg.contains("certified: exact Coulomb cone at these 9 orientations")
                && svg.contains("model only")
        );
        assert_eq!(d.certified_orientations, Some(9));
        assert_eq!(j["certified_orientations"], 9);
    }
}

/// The exact-cone extremes of world axis `k` at `p` over the certification's orientations,
/// from clarabel on a Phi assembled here (not through the diagram's cell evaluation):
/// `Some((min over orientations of min, max of max))`, or `None` when an orientation has no
/// bounded Phi. Palm-crossing orientations are skipped, as the certification does.
fn clarabel_range(scene: &Scene, cert: &Certification, p: Point3, k: usize) -> Option<(f64, f64)> {
    use forceflow::geometry::{envelop, Envelopment, OutsideReason};
    use forceflow::grasp::GraspState;
    use forceflow::wrench::{Axis, Method, Phi, PhiOutcome};
    let friction = forceflow::friction::FrictionModel::try_new(
        scene.friction.mu(),
        scene.friction.edges(),
        ConeKind::Exact,
    )
    .unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for rot in cert.orientations() {
        let obj = scene.object.placed(&p, rot);
        let posture = match envelop(&scene.hand, &obj, &scene.envelop) {
            Envelopment::Posture(q) => q,
            Envelopment::Outside(OutsideReason::ReachesPalm) => continue,
            Envelopment::Outside(_) | Envelopment::Failed { .. } => return None,
        };
        let state = GraspState::from_command(posture, &scene.hand, &scene.torques, friction, obj.weight(), p)
            .unwrap();
        let PhiOutcome::Bounded(e) = Phi::new(&state).unwrap().extremes_with(Method::Clarabel) else {
            return None;
        };
        let (a, b) = e.range([Axis::Fx, Axis::Fy, Axis::Fz][k]);
        lo = lo.min(a?);
        hi = hi.max(b?);
    }
    Some((lo, hi))
}

/// Every certified arrow of a coarse fig. 12 and fig. 8(b), and every model-only one, against
/// clarabel per orientation ([`clarabel_range`]): a certified `+` has a positive minimum at
/// every orientation, a certified `-` a negative maximum; a model-only arrow fails at one.
/// Clarabel's own accuracy (1e-10 relative, scaled here by the forces, about 1 N) is the band.
#[test]
fn certified_arrows_hold_under_clarabel_at_every_orientation() {
    let cert = Certification::paper_tilts();
    let band = 1e-7;
    // Coarse grids of both figures, and fig. 12's rows y = +-0.081 m, where the tilts undo the
    // model's y arrows (the orange band of docs/fig12_robust.svg).
    let fig12 = paper::figure("fig12").unwrap();
    let band_rows = Grid {
        u_range: (-0.0333, -0.0026),
        v_range: (-0.0808, 0.0808),
        n: 4,
        ..fig12.grid(4)
    };
    let grids = [
        ("fig8b", paper::figure("fig8b").unwrap().grid(5)),
        ("fig12", fig12.grid(5)),
        ("fig12", band_rows),
    ];
    let (mut certified, mut model_only) = (0, 0);
    for (name, grid) in grids {
        let fig = paper::figure(name).unwrap();
        let axes = fig.axes();
        let model = fig.valid_scene();
        let d = certified_diagram(&model, &cert, &grid, &axes).unwrap();
        for c in &d.cells {
            let CellState::Flow { axes: flows, .. } = &c.state else {
                continue;
            };
            for a in flows {
                let (Some(sense), Some(cy)) = (a.verdict.slides, a.certainty) else {
                    continue;
                };
                let k = ["x", "y", "z"].iter().position(|n| *n == a.name).unwrap();
                let range = clarabel_range(model.scene(), &cert, c.p_g, k);
                let holds = |(lo, hi): (f64, f64), strict: f64| match sense {
                    forceflow::sliding::Sense::Positive => lo > strict,
                    forceflow::sliding::Sense::Negative => hi < -strict,
                };
                match cy {
                    Certainty::Certified => {
                        let r = range.unwrap_or_else(|| panic!("{name} {} at {:?}", a.name, c.p_g));
                        assert!(holds(r, band), "{name} {} at {:?}: {r:?}", a.name, c.p_g);
                        certified += 1;
                    }
                    Certainty::ModelOnly => {
                        if let Some(r) = range {
                            assert!(!holds(r, -band), "{name} {} at {:?}: {r:?}", a.name, c.p_g);
                        }
                        model_only += 1;
                    }
                    Certainty::NoArrow => {}
                }
            }
        }
    }
    assert!(
        certified > 20 && model_only > 0,
        "{certified} certified, {model_only} model only"
    );
}

/// Fig. 12's plane is 0.02 m under the tsuzumi's top: a 5 degree roll about x lifts an end
/// cap through the palm everywhere on it. Skipped (the palm stops the roll), the certification
/// rests on the other orientations; counted, no cell keeps an arrow.
#[test]
fn palm_crossing_tilts_are_skipped_or_decide() {
    let fig = paper::figure("fig12").unwrap();
    let (grid, axes) = (fig.grid(6), fig.axes());
    let model = fig.valid_scene();
    let skip = Certification::paper_tilts();
    let strict = Certification::try_new(skip.orientations().to_vec(), false).unwrap();
    let a = certified_diagram(&model, &skip, &grid, &axes).unwrap();
    let b = certified_diagram(&model, &strict, &grid, &axes).unwrap();
    assert!(arrow_counts(&a).0 > 0);
    assert_eq!(arrow_counts(&b).0, 0);
    let r = strict.robust_scene(&model).unwrap();
    let tilted = Rotation3::from_axis_angle(&Vector3::x_axis(), 5f64.to_radians());
    let one = Scene {
        orientations: vec![tilted],
        ..r.scene().clone()
    }
    .validate()
    .unwrap();
    assert!(matches!(
        one.evaluate(&grid.point(2, 2), &axes).unwrap(),
        CellState::Outside {
            reason: forceflow::geometry::OutsideReason::ReachesPalm,
            ..
        }
    ));
}

#[test]
fn bad_certifications_are_typed_errors() {
    assert!(Certification::try_new(vec![], true).is_err());
    assert!(Certification::tilts(&[f64::NAN], &[0.0]).is_err());
    let bad = Rotation3::new_unchecked(nalgebra::Quaternion::new(f64::INFINITY, 0.0, 0.0, 0.0));
    assert!(Certification::try_new(vec![bad], false).is_err());
}
