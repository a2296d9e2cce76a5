//! Reads a posture snapshot (JSON) from a file or standard input and prints Phi's twelve axis
//! extremes as one JSON object. Exit codes: 0 for a verdict (bounded, unbounded, infeasible),
//! 2 for malformed or invalid input (one line on stderr), 3 for solver trouble.
//!
//! `cargo run --release --example phi_extremes -- examples/data/paper_sphere.json`
//! (or `< examples/data/paper_sphere.json`; more snapshots in `examples/data/`: bounded,
//! unbounded, infeasible, exact cone).

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    common::phi_extremes_tool(&args).emit()
}
