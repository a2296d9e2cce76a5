//! The `grasp` command line: arbitrary arguments around the shipped hands.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "../../examples/common/mod.rs"]
#[allow(dead_code, unused_imports)]
mod tools;

const HANDS: [&str; 3] = ["paper_hand.urdf", "allegro_class.urdf", "bh8_class.urdf"];

fuzz_target!(|input: (u8, Vec<String>)| {
    let (hand, args) = input;
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/data/hands/");
    let mut argv = vec!["--hand".to_string(), format!("{dir}{}", HANDS[usize::from(hand) % 3])];
    // Objects from files would read arbitrary paths: keep mesh objects out.
    argv.extend(args.into_iter().take(12).filter(|a| !a.contains("mesh:") && !a.starts_with("--hand")));
    let out = tools::grasp::grasp(&argv);
    assert!(matches!(out.code, 0 | 2));
    if out.code == 2 {
        assert_eq!(out.stderr.lines().count(), 1);
    }
});
