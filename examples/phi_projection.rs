//! Reads a posture snapshot (JSON) from a file or standard input and prints the exact projection of its Phi onto two
//! or three wrench coordinates as one JSON object (docs/formats.md):
//!
//! `cargo run --release --example phi_projection -- --axes fx,fz < examples/data/paper_sphere.json`
//!
//! Axis names `fx fy fz mx my mz`; `--section` gives the zero-moment section (force axes) or
//! the zero-force section (moment axes) instead; `--svg FILE` also writes the picture. Exit
//! codes: 0 for a verdict, 2 for bad input (one line on stderr), 3 for solver trouble or a
//! projection past its vertex budget.

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    common::phi_projection_tool(&args).emit()
}
