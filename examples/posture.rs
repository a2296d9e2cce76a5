//! Prints the snapshot JSON of the paper hand's enveloping posture, or `{"outside": ...}`.
//!
//! `cargo run --release --example posture -- --object sphere --p-g=0,0,-0.24`
//! (`--object tsuzumi:0.1` for the tsuzumi with middle radius 0.1). Exit code 2 on bad
//! arguments.

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    common::posture(&args).emit()
}
