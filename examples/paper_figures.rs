//! The paper's figures: `cargo run --release --example paper_figures -- OUT_DIR [--n N]`
//! writes fig8a, fig8b, fig10, fig11, fig12 as `OUT_DIR/<fig>.svg` and `OUT_DIR/<fig>.json`
//! (N = 40 by default), and the transition-stability searches `transition_sphere.json` and
//! `transition_tsuzumi.json`. Exit code 2 on bad arguments or unwritable files.

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    common::paper_figures(&args).emit()
}
