//! A URDF hand around an object: prints the posture snapshot JSON (with `"actuators"` when the
//! hand is coupled), or `{"outside": "<reason>"}`.
//!
//! ```text
//! cargo run --release --example grasp -- --hand FILE.urdf [--package NAME=DIR ...]
//!     [--palm LINK] [--palm-normal=X,Y,Z] [--mesh-dir=DIR]
//!     --object sphere:R | tsuzumi:r[,R,h] | cylinder:R,H | mesh:FILE
//!     --p-g=X,Y,Z [--rpy=R,P,Y] [--angles=Q1,... | --joint-state=FILE.json [--hold=A,...]]
//!     --torques=T1,... [--mu=M] [--edges=L] [--cone=inscribed|circumscribed|exact]
//!     [--weight=X,Y,Z] [--tip-contacts] [--tolerance=D] [--list]
//! ```
//!
//! `--help` prints this usage and an example.
//!
//! `--angles` and `--torques` follow the actuator order that `--list` prints; `--joint-state`
//! gives the angles by name (`{"name": angle}`). Bad input: one line on stderr, exit code 2.

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    common::grasp::grasp(&args).emit()
}
