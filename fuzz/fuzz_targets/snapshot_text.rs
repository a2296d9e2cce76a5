//! Snapshot text into the JSON parser, Phi's extremes and the `phi_extremes` tool.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "../../examples/common/mod.rs"]
#[allow(dead_code, unused_imports)]
mod tools;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = forceflow::snapshot::Snapshot::from_json(&text).and_then(|s| s.to_state()) {
        if let Ok(phi) = forceflow::wrench::Phi::new(&s) {
            let _ = phi.extremes();
        }
    }
    let out = tools::phi_extremes(&text);
    assert!(matches!(out.code, 0 | 2 | 3));
});
