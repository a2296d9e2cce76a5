//! Real hands: URDF loading, link solids, coupling, postures at given angles.

use forceflow::urdf::{hand_from_urdf, hand_from_urdf_file, UrdfOptions};

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands").join(name)
}

#[test]
fn urdf_paper_hand_is_the_code_built_hand() {
    let h = hand_from_urdf_file(data("paper_hand.urdf"), &UrdfOptions::default()).unwrap();
    assert_eq!(h.hand, forceflow::paper::hand());
    assert!(!h.hand.is_coupled());
    assert_eq!(h.fingers[1].joints, ["f1_j0", "f1_j1"]);
    let _ = hand_from_urdf;
}

#[test]
fn shipped_hands_load() {
    let a = hand_from_urdf_file(data("allegro_class.urdf"), &UrdfOptions::default()).unwrap();
    assert_eq!(a.hand.fingers().len(), 4);
    assert_eq!(a.hand.fingers().iter().map(|f| f.links()).sum::<usize>(), 16);
    assert!(!a.hand.is_coupled());
    let b = hand_from_urdf_file(data("bh8_class.urdf"), &UrdfOptions::default()).unwrap();
    assert_eq!(b.hand.fingers().iter().map(|f| f.links()).collect::<Vec<_>>(), [3, 3, 2]);
    assert_eq!(b.actuators, [vec!["j11", "j21"], vec!["j12", "j13"], vec!["j22", "j23"], vec!["j32", "j33"]]);
    let acts = b.hand.actuators();
    assert!((acts[1].drives()[1].ratio - 0.84 / 2.44).abs() < 1e-15);
    println!("{:#?}", b.hand.fingers()[0].joints());
    println!("{:#?}", b.hand.palm_point());
}
