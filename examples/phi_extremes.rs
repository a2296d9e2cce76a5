//! Reads a posture snapshot (JSON) on stdin and prints Phi's twelve axis extremes as one JSON
//! object. Exit codes: 0 for a verdict (bounded, unbounded, infeasible), 2 for malformed or
//! invalid input (one line on stderr), 3 for solver trouble.
//!
//! `cargo run --release --example phi_extremes < examples/data/paper_sphere.json`
//! (more snapshots in `examples/data/`: bounded, unbounded, infeasible, exact cone).

mod common;

use std::io::Read;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut text = String::new();
    let out = match std::io::stdin()
        .take(forceflow::limits::MAX_SNAPSHOT_BYTES as u64 + 1)
        .read_to_string(&mut text)
    {
        Ok(_) => common::phi_extremes(&text),
        Err(e) => common::ToolOutput {
            stdout: String::new(),
            stderr: format!("phi_extremes: cannot read stdin: {e}\n"),
            code: 2,
        },
    };
    out.emit()
}
