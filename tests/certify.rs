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
        assert!(svg.contains("certified (exact cone") && svg.contains("model only"));
    }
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
