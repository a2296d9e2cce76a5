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

/// `posture`: `--object sphere|tsuzumi:R --p-g=X,Y,Z` in, the snapshot JSON of the paper hand's
/// enveloping posture out (fingers in the preset's order, the preset's torques and friction),
/// or `{"outside": "<reason>"}` when there is none.
#[must_use]
pub fn posture(args: &[String]) -> ToolOutput {
    match posture_inner(args) {
        Ok(s) => ToolOutput {
            stdout: s,
            stderr: String::new(),
            code: 0,
        },
        Err(e) => ToolOutput::error("posture", e),
    }
}

/// The value of `--name=V` or `--name V`.
pub(crate) fn flag<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    let eq = format!("{name}=");
    args.iter().enumerate().find_map(|(i, a)| {
        if let Some(v) = a.strip_prefix(&eq) {
            Some(v)
        } else if a == name {
            args.get(i + 1).map(String::as_str)
        } else {
            None
        }
    })
}

/// Parses `X,Y,Z`.
pub(crate) fn parse_point(s: &str) -> Result<crate::math::Point3, String> {
    let v: Vec<crate::math::Real> = s
        .split(',')
        .map(|x| x.trim().parse::<crate::math::Real>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("bad point {s:?}: {e}"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(crate::math::Point3::new(x, y, z)),
        _ => Err(format!("bad point {s:?}: need three finite numbers X,Y,Z")),
    }
}

/// Parses `sphere` or `tsuzumi:R` into a paper object at `p_g`.
pub(crate) fn parse_object(s: &str, p_g: crate::math::Point3) -> Result<crate::geometry::Object, String> {
    use crate::paper;
    if s == "sphere" {
        return Ok(paper::sphere(p_g));
    }
    let r = s
        .strip_prefix("tsuzumi:")
        .ok_or_else(|| format!("unknown object {s:?}: use sphere or tsuzumi:R"))?
        .parse::<crate::math::Real>()
        .map_err(|e| format!("bad tsuzumi radius in {s:?}: {e}"))?;
    paper::tsuzumi(r, p_g).map_err(|e| e.to_string())
}

fn posture_inner(args: &[String]) -> Result<String, String> {
    use crate::geometry::{envelop, EnvelopOptions, Envelopment};
    use crate::paper;
    let p_g = parse_point(flag(args, "--p-g").ok_or("missing --p-g=X,Y,Z")?)?;
    let obj = parse_object(
        flag(args, "--object").ok_or("missing --object sphere|tsuzumi:R")?,
        p_g,
    )?;
    Ok(match envelop(&paper::hand(), &obj, &EnvelopOptions::default()) {
        Envelopment::Posture(p) => {
            let state = p.grasp_state(&paper::torques(), paper::friction(), &obj);
            format!("{}\n", Snapshot::from_state(&state).to_json())
        }
        Envelopment::Outside(r) => format!("{}\n", serde_json::json!({ "outside": r.to_string() })),
    })
}
