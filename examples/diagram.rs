//! A force-flow diagram of any URDF or MJCF hand around an object: prints the diagram JSON of
//! docs/formats.md (the fields of `paper_figures`' diagrams) and writes the SVG when asked.
//!
//! ```text
//! cargo run --release --example diagram -- --hand FILE.urdf [--package NAME=DIR ...]
//!     [--palm LINK] [--palm-normal=X,Y,Z]
//!     --object sphere:R | tsuzumi:r[,R,h] | cylinder:R,H | mesh:FILE
//!     --plane=xy|xz|yz --at=C --range=U0,U1,V0,V1 --n=N --torques=T1,...
//!     [--angles=...with _ entries] [--tip-contacts] [--mu=M] [--edges=L]
//!     [--cone=inscribed|circumscribed|exact] [--weight=X,Y,Z] [--svg=FILE] [--mesh-dir=DIR]
//! ```
//!
//! `--torques` has one entry per actuator (the order `grasp --list` prints); `--angles`
//! entries that are numbers hold those actuators, `_` entries close. Bad input: one line on
//! stderr, exit code 2; a grid whose every cell is outside U_G is a warning on stderr. `--help`
//! prints the usage and an example.

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    common::diagram::diagram(&args).emit()
}
