//! The `phi_projection` command line: arbitrary arguments and standard input.
#![no_main]
use libfuzzer_sys::fuzz_target;

#[path = "../../examples/common/mod.rs"]
#[allow(dead_code, unused_imports)]
mod tools;

fuzz_target!(|input: (Vec<String>, String)| {
    let (args, text) = input;
    // No writing files from the fuzzer: drop --svg.
    let args: Vec<String> = args.into_iter().take(6).filter(|a| !a.starts_with("--svg")).collect();
    let out = tools::phi_projection(&args, &text);
    assert!(matches!(out.code, 0 | 2 | 3));
});
