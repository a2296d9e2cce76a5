//! The logic of the command-line examples, as functions so that tests can drive them exactly as
//! the binaries do (input text in, stdout, stderr and exit code out).

use crate::snapshot::{extremes_report, Snapshot};
use crate::wrench::{Phi, PhiOutcome};

/// What a tool prints and returns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ToolOutput {
    /// Standard output.
    pub stdout: String,
    /// Standard error (one line on failure).
    pub stderr: String,
    /// Exit code: 0 verdict, 2 invalid input, 3 solver trouble.
    pub code: u8,
}

impl ToolOutput {
    pub(crate) fn error(tool: &str, msg: impl std::fmt::Display) -> Self {
        Self {
            stdout: String::new(),
            stderr: format!("{tool}: {}\n", msg.to_string().replace('\n', " ")),
            code: 2,
        }
    }
}

/// `phi_extremes`: a snapshot (JSON text) in, the twelve extremes of its Phi out
/// ([`extremes_report`]).
#[must_use]
pub fn phi_extremes(input: &str) -> ToolOutput {
    let outcome = Snapshot::from_json(input)
        .and_then(|s| s.to_state())
        .and_then(|s| Phi::new(&s))
        .map(|phi| phi.extremes());
    match outcome {
        Ok(o) => ToolOutput {
            stdout: format!("{}\n", extremes_report(&o)),
            stderr: String::new(),
            code: if matches!(o, PhiOutcome::SolverTrouble(_)) {
                3
            } else {
                0
            },
        },
        Err(e) => ToolOutput::error("phi_extremes", e),
    }
}
