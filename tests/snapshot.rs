//! Snapshots: round trips, the phi_extremes tool, and no input reaching a panic.
mod common;
use common::*;
#[path = "../examples/common/mod.rs"]
mod tools;
use forceflow::friction::*;
use forceflow::math::*;
use forceflow::sliding::*;
use forceflow::snapshot::*;
use forceflow::wrench::*;
use proptest::prelude::*;
use tools::phi_extremes;

const ISSUE_EXAMPLE: &str = include_str!("../examples/data/issue_example.json");

#[test]
fn round_trip_preserves_phi() {
    let mut rng = Rng(7);
    for _ in 0..20 {
        let s = random_state(&mut rng, 3, 2, 2, ConeKind::Inscribed);
        let back = Snapshot::from_json(&Snapshot::from_state(&s).to_json())
            .unwrap()
            .to_state()
            .unwrap();
        // Normals and axes are re-normalized on the way back, so compare to rounding.
        let (a, b) = (
            Phi::new(&s).unwrap().extremes(),
            Phi::new(&back).unwrap().extremes(),
        );
        match (a.extremes(), b.extremes()) {
            (Some(x), Some(y)) => {
                for k in 0..6 {
                    for (p, q) in [
                        (x.min[k].finite(), y.min[k].finite()),
                        (x.max[k].finite(), y.max[k].finite()),
                    ] {
                        match (p, q) {
                            (Some(p), Some(q)) => {
                                assert!((p - q).abs() <= 1e-12 * (1.0 + p.abs()), "{p} {q}")
                            }
                            (p, q) => assert_eq!(p, q),
                        }
                    }
                }
            }
            _ => assert_eq!(a, b),
        }
    }
}

#[test]
fn tool_prints_the_documented_object() {
    let out = phi_extremes(ISSUE_EXAMPLE);
    assert_eq!(out.code, 0, "{}", out.stderr);
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v["status"], "bounded");
    // The same numbers as the API, independently recomputed by the clarabel path.
    let state = Snapshot::from_json(ISSUE_EXAMPLE).unwrap().to_state().unwrap();
    let PhiOutcome::Bounded(e) = Phi::new(&state).unwrap().extremes_with(Method::Clarabel) else {
        panic!()
    };
    for k in 0..3 {
        let lo = v["force_min"][k].as_f64().unwrap();
        let hi = v["moment_max"][k].as_f64().unwrap();
        assert!((lo - e.min[k].finite().unwrap()).abs() < 1e-7);
        assert!((hi - e.max[k + 3].finite().unwrap()).abs() < 1e-7);
    }
}

#[test]
fn tool_reports_unbounded_with_null_and_infeasible_without_arrays() {
    let mut snap = Snapshot::from_json(ISSUE_EXAMPLE).unwrap();
    snap.palm_contacts.push(SnapshotContact {
        link: 0,
        point: [0.0, 0.0, -0.05],
        normal: [0.0, 0.0, -1.0],
        generators: None,
        mu: None,
    });
    let out = phi_extremes(&snap.to_json());
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v["status"], "unbounded");
    assert!(v["force_min"][2].is_null());
    assert!(v["force_max"][2].is_number());
    let mut snap = Snapshot::from_json(ISSUE_EXAMPLE).unwrap();
    snap.fingers[0].torques = vec![-0.5, -0.1];
    let out = phi_extremes(&snap.to_json());
    let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    assert_eq!(v, serde_json::json!({"status": "infeasible"}));
}

#[test]
fn tool_rejects_bad_input_with_exit_2() {
    for bad in [
        "",
        "{",
        "[]",
        r#"{"gravity": [0,0], "center_of_gravity": [0,0,0], "friction": {"mu": 0.1, "model": "inscribed"}, "fingers": []}"#,
        r#"{"gravity": [0,0,-1], "center_of_gravity": [0,0,0], "friction": {"mu": -0.1, "model": "inscribed"}, "fingers": []}"#,
        r#"{"gravity": [0,0,-1], "center_of_gravity": [0,0,0], "friction": {"mu": 0.1, "model": "magic"}, "fingers": []}"#,
        r#"{"gravity": [0,0,-1], "center_of_gravity": [0,0,0], "friction": {"mu": 0.1, "model": "exact"},
            "fingers": [{"joints": [{"origin": [0,0,0], "axis": [0,0,0]}], "torques": [1]}]}"#,
        r#"{"gravity": [0,0,-1], "center_of_gravity": [0,0,0], "friction": {"mu": 0.1, "model": "exact"},
            "fingers": [{"joints": [{"origin": [0,0,0], "axis": [0,1,0]}], "torques": [1, 2]}]}"#,
        r#"{"gravity": [0,0,-1], "center_of_gravity": [0,0,1e999], "friction": {"mu": 0.1, "model": "exact"}, "fingers": []}"#,
    ] {
        let out = phi_extremes(bad);
        assert_eq!(out.code, 2, "{bad}: {out:?}");
        assert!(out.stdout.is_empty());
        assert_eq!(out.stderr.lines().count(), 1, "{:?}", out.stderr);
    }
}

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.0..1.0f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e-300),
        1 => any::<f64>(),
    ]
}

fn v3() -> impl Strategy<Value = [f64; 3]> {
    [wild(), wild(), wild()]
}

fn snapshot() -> impl Strategy<Value = Snapshot> {
    let contact = || {
        (
            0usize..4,
            v3(),
            v3(),
            prop::option::of(prop::collection::vec(v3(), 0..4)),
            prop::option::of(wild()),
        )
            .prop_map(|(link, point, normal, generators, mu)| SnapshotContact {
                link,
                point,
                normal,
                generators,
                mu,
            })
    };
    let finger = (
        prop::collection::vec(
            (v3(), v3()).prop_map(|(origin, axis)| SnapshotJoint { origin, axis }),
            0..4,
        ),
        prop::collection::vec(wild(), 0..4),
        prop::collection::vec(contact(), 0..4),
    )
        .prop_map(|(joints, torques, contacts)| SnapshotFinger {
            joints,
            torques,
            contacts,
        });
    let model = prop_oneof![
        Just(ConeKind::Inscribed),
        Just(ConeKind::Circumscribed),
        Just(ConeKind::Exact)
    ];
    (
        v3(),
        v3(),
        wild(),
        0usize..10,
        model,
        prop::collection::vec(finger, 0..4),
        prop::collection::vec(contact(), 0..2),
    )
        .prop_map(
            |(gravity, center_of_gravity, mu, edges, model, fingers, palm_contacts)| Snapshot {
                actuators: vec![],
                at_limit: vec![],
                taut_tendons: vec![],
                torque_tolerance: vec![],
                gravity,
                center_of_gravity,
                friction: SnapshotFriction { mu, edges, model },
                fingers,
                palm_contacts,
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn arbitrary_snapshots_never_panic(snap in snapshot()) {
        // Through the API: an Error or an outcome, every time.
        if let Ok(state) = snap.to_state() {
            if let Ok(phi) = Phi::new(&state) {
                let _ = phi.extremes_with(Method::Simplex);
                let _ = phi.extremes_with(Method::Clarabel);
                let _ = phi.contains_origin();
                let _ = theorem1(&[phi], &Vector3::z());
            }
        }
        // Through the tool: exit 0 with JSON, 2 with one stderr line, or 3 for solver trouble.
        let out = phi_extremes(&snap.to_json());
        match out.code {
            0 | 3 => prop_assert!(serde_json::from_str::<serde_json::Value>(&out.stdout).is_ok()),
            2 => prop_assert_eq!(out.stderr.lines().count(), 1),
            c => prop_assert!(false, "exit code {}", c),
        }
    }

    #[test]
    fn arbitrary_text_never_panics(text in ".{0,200}") {
        let out = phi_extremes(&text);
        prop_assert!(out.code == 2 || out.code == 0);
    }
}

#[test]
fn shipped_snapshots_evaluate_as_documented() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data");
    for (file, status) in [
        ("issue_example.json", "bounded"),
        ("exact_cone.json", "bounded"),
        ("infeasible.json", "infeasible"),
        ("palm_unbounded.json", "unbounded"),
        ("paper_sphere.json", "bounded"),
        ("paper_tsuzumi.json", "bounded"),
    ] {
        let text = std::fs::read_to_string(dir.join(file)).unwrap();
        let out = phi_extremes(&text);
        assert_eq!(out.code, 0, "{file}: {}", out.stderr);
        let v: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
        assert_eq!(v["status"], status, "{file}");
        // The reference path reaches the same status.
        let phi = Phi::new(&Snapshot::from_json(&text).unwrap().to_state().unwrap()).unwrap();
        let reference = extremes_report(&phi.extremes_with(Method::Clarabel));
        assert_eq!(reference["status"], status, "{file}");
    }
}

/// The extremes report carries the accuracy and the gap, and extremes reached only at reduced
/// accuracy are undetermined, their values given.
#[test]
fn the_extremes_report_carries_accuracy_and_gap() {
    use forceflow::wrench::{Accuracy, Bound, Extremes, PhiOutcome};
    let e = |accuracy| Extremes {
        min: [Bound::Finite(-1.0); 6],
        max: [Bound::Finite(2.0); 6],
        accuracy,
        gap: 1e-9,
    };
    let full = extremes_report(&PhiOutcome::Bounded(e(Accuracy::Full)));
    assert_eq!(full["status"], "bounded");
    assert_eq!(full["accuracy"], "full");
    assert_eq!(full["gap"], 1e-9);
    assert!(full.get("detail").is_none());
    let reduced = extremes_report(&PhiOutcome::Unbounded(e(Accuracy::Reduced)));
    assert_eq!(reduced["status"], "undetermined");
    assert_eq!(reduced["accuracy"], "reduced");
    assert_eq!(reduced["detail"], "unbounded at reduced accuracy");
    assert_eq!(reduced["force_max"], serde_json::json!([2.0, 2.0, 2.0]));
}
