//! The failure channel forced: a query that fails in the closing, a diagram cell, a pipe and
//! `posture_at` is a failure naming its place, never an answer.

use crate::diagram::CellState;
use crate::geometry::envelop::{envelop, EnvelopOptions, Envelopment};
use crate::geometry::fault::INJECT;
use crate::math::Point3;

/// Runs `f` with every noted value whose description holds `what` forced to NaN.
fn injected<R>(what: &'static str, f: impl FnOnce() -> R) -> R {
    INJECT.with(|i| i.set(Some(what)));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    INJECT.with(|i| i.set(None));
    r.unwrap_or_else(|e| std::panic::resume_unwind(e))
}

/// A tilted tsuzumi (off the planar closed form, on the capsule clearance's path) that the
/// paper hand envelops: its centre, tilt and object.
fn tilted_tsuzumi() -> (Point3, crate::math::Rotation3, crate::geometry::object::Object) {
    let p = Point3::new(0.0, 0.0, -0.22);
    let tilt = crate::math::Rotation3::from_axis_angle(&crate::math::Vector3::x_axis(), 0.05);
    let obj = crate::paper::tsuzumi(0.1, p).expect("tsuzumi").placed(&p, &tilt);
    assert!(matches!(
        envelop(&crate::paper::hand(), &obj, &EnvelopOptions::default()),
        Envelopment::Posture(_)
    ));
    (p, tilt, obj)
}

#[test]
fn a_nan_clearance_is_a_failure_naming_where_never_outside_or_a_posture() {
    let (p, tilt, obj) = tilted_tsuzumi();
    let opts = EnvelopOptions::default();
    let got = injected("link's clearance", || envelop(&crate::paper::hand(), &obj, &opts));
    let Envelopment::Failed { place } = got else {
        panic!("a NaN clearance must fail: {got:?}")
    };
    assert!(
        place.starts_with("closing finger 0: a capsule link's clearance"),
        "{place}"
    );
    // The fault does not outlive its closing.
    assert!(matches!(
        envelop(&crate::paper::hand(), &obj, &opts),
        Envelopment::Posture(_)
    ));
    // A diagram cell and a prepared pipe give the error, not an "outside" cell or sample.
    let fig = crate::paper::figure("fig12").expect("fig12");
    let scene = crate::diagram::Scene {
        orientations: vec![tilt],
        ..fig.scene()
    }
    .validate()
    .expect("scene");
    let axes = fig.axes();
    assert!(matches!(scene.evaluate(&p, &axes), Ok(CellState::Flow { .. })));
    let e = injected("link's clearance", || scene.evaluate(&p, &axes)).unwrap_err();
    assert!(matches!(e, crate::Error::NumericalFailure { .. }), "{e}");
    assert!(e.to_string().contains("closing finger 0"), "{e}");
    let pipe = crate::pipe::VirtualPipe {
        base: p,
        t: crate::math::Vector3::z_axis(),
        radius: 0.005,
        z_range: (0.0, 0.001),
        goal: crate::sliding::Sense::Positive,
    };
    let sampling = crate::pipe::PipeSampling {
        sections: 1,
        rings: 1,
        angles: 3,
    };
    let e = injected("link's clearance", || {
        crate::synthesis::PreparedPipe::new(&scene, &pipe, &sampling)
    })
    .unwrap_err();
    assert!(matches!(e, crate::Error::NumericalFailure { .. }), "{e}");
}

#[test]
fn a_nan_solid_link_or_palm_clearance_fails_the_coupled_closing() {
    // Solid links in the coupled closing (the BH8-class hand, its box links).
    let hand = crate::urdf::hand_from_urdf_file(
        concat!(env!("CARGO_MANIFEST_DIR"), "/examples/data/hands/bh8_class.urdf"),
        &crate::urdf::UrdfOptions::default(),
    )
    .expect("the shipped hand")
    .hand
    .with_held(0, 0.0)
    .expect("the spread held");
    let ball = crate::geometry::object::Object::try_new(
        crate::geometry::shapes::shape::Shape::sphere(0.035).expect("ball"),
        crate::math::Isometry3::translation(0.0, 0.0, 0.11),
        -crate::math::Vector3::z(),
    )
    .expect("object");
    let tip = EnvelopOptions {
        palm_contact: false,
        tip_contacts: true,
    };
    let plain = envelop(&hand, &ball, &tip);
    assert!(matches!(plain, Envelopment::Posture(_)), "{plain:?}");
    // The palm's geometry (the file's base and fixed knuckle) is queried first, as a solid.
    let Envelopment::Failed { place } = injected("link's clearance", || envelop(&hand, &ball, &tip)) else {
        panic!("a NaN palm clearance must fail")
    };
    assert_eq!(place, "palm check: a solid link's clearance is NaN");
    // With the palm plane instead: the coupled closing's solid links, and the plane's check.
    let hand = hand.with_palm_plane();
    let Envelopment::Failed { place } = injected("link's clearance", || envelop(&hand, &ball, &tip)) else {
        panic!("a NaN clearance must fail")
    };
    assert_eq!(place, "coupled closing: a solid link's clearance is NaN");
    let Envelopment::Failed { place } = injected("palm", || envelop(&hand, &ball, &tip)) else {
        panic!("a NaN palm clearance must fail")
    };
    assert_eq!(place, "palm check: the object's clearance above the palm is NaN");
}

/// A proof that does not come (its budget spent) fails the closing, naming it: the
/// search's unproven answer is never returned.
#[test]
fn an_unproven_nearest_point_is_a_failure_never_an_answer() {
    let (_, _, obj) = tilted_tsuzumi();
    let opts = EnvelopOptions::default();
    let cap = &crate::geometry::queries::cover::BUDGET_CAP;
    cap.with(|c| c.set(Some(0)));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        envelop(&crate::paper::hand(), &obj, &opts)
    }));
    cap.with(|c| c.set(None));
    let got = r.unwrap_or_else(|e| std::panic::resume_unwind(e));
    let Envelopment::Failed { place } = got else {
        panic!("an unproven nearest point must fail: {got:?}")
    };
    assert!(place.contains("could not be proven"), "{place}");
}
/// At given angles a NaN gap minimum or an unproven nearest point is the typed error
/// naming the finger and link, never a link left out of the contact list.
#[test]
fn a_failed_gap_at_given_angles_is_an_error_never_a_dropped_contact() {
    use crate::geometry::at_angles::{posture_at, ContactOptions};
    let (_, _, obj) = tilted_tsuzumi();
    let hand = crate::paper::hand();
    let Envelopment::Posture(closed) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
        panic!("the tilted tsuzumi is enveloped")
    };
    let opts = ContactOptions::default();
    let plain = posture_at(&hand, &obj, &closed.angles, &opts).expect("contacts");
    assert!(plain.contacts.iter().any(|c| !c.is_empty()));
    let e = injected("distance minimum", || {
        posture_at(&hand, &obj, &closed.angles, &opts)
    })
    .unwrap_err();
    assert!(matches!(e, crate::Error::NumericalFailure { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("finger 0 link 0") && msg.contains("gap minima"),
        "{msg}"
    );
    let cap = &crate::geometry::queries::cover::BUDGET_CAP;
    cap.with(|c| c.set(Some(0)));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        posture_at(&hand, &obj, &closed.angles, &opts)
    }));
    cap.with(|c| c.set(None));
    let e = r.unwrap_or_else(|e| std::panic::resume_unwind(e)).unwrap_err();
    assert!(matches!(e, crate::Error::NumericalFailure { .. }), "{e}");
    assert!(e.to_string().contains("could not be proven"), "{e}");
}
