//! Reads a posture snapshot (JSON) on stdin and prints the exact projection of its Phi onto two
//! or three wrench coordinates as one JSON object (docs/formats.md):
//!
//! `cargo run --release --example phi_projection -- --axes fx,fz < examples/data/paper_sphere.json`
//!
//! Axis names `fx fy fz mx my mz`; `--section` gives the zero-moment section (force axes) or
//! the zero-force section (moment axes) instead; `--svg FILE` also writes the picture. Exit
//! codes: 0 for a verdict, 2 for bad input (one line on stderr), 3 for solver trouble or a
//! projection past its vertex budget.

mod common;

use std::io::Read;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut text = String::new();
    let out = match std::io::stdin()
        .take(forceflow::limits::MAX_SNAPSHOT_BYTES as u64 + 1)
        .read_to_string(&mut text)
    {
        Ok(_) => common::phi_projection(&args, &text),
        Err(e) => common::ToolOutput::error("phi_projection", format!("cannot read stdin: {e}")),
    };
    out.emit()
}
