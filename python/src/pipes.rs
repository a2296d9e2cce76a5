//! Virtual pipes (Definition 2): transition-stability reports and torque synthesis with its
//! proof.

use crate::analysis::{friction, scene};
use crate::errors::{guard, invalid, to_py};
use crate::model::{PyHand, PyObject_};
use forceflow::diagram::{Scene, ValidScene};
use forceflow::math::{Point3, Real, Vector3};
use forceflow::pipe::{transition_stability, PipeSampling, VirtualPipe};
use forceflow::sliding::Sense;
use forceflow::synthesis::{
    prove_synthesis, synthesize as search, Condition, NoMarginGradient, PreparedPipe, ProofOptions,
    SynthesisOptions, TorqueBounds,
};
use forceflow::wrench::Method;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A pipe from a dict `{"base": (x, y, z), "axis": (x, y, z), "radius": r, "z_range": (a, b),
/// "goal": +1 | -1}` (`axis` default `+z`, `goal` default `+1`).
fn pipe_of(d: &Bound<'_, PyAny>) -> PyResult<VirtualPipe> {
    let d = d
        .cast::<PyDict>()
        .map_err(|_| invalid("a pipe is a dict with base, radius, z_range (axis, goal optional)"))?;
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?
            .ok_or_else(|| invalid(format!("pipe: missing {k:?}")))
    };
    let bad = |k: &str| invalid(format!("pipe: bad {k:?}"));
    let base: [Real; 3] = get("base")?.extract().map_err(|_| bad("base"))?;
    let axis: [Real; 3] = match d.get_item("axis")? {
        Some(a) => a.extract().map_err(|_| bad("axis"))?,
        None => [0.0, 0.0, 1.0],
    };
    let radius: Real = get("radius")?.extract().map_err(|_| bad("radius"))?;
    let z_range: (Real, Real) = get("z_range")?.extract().map_err(|_| bad("z_range"))?;
    let goal = match d.get_item("goal")? {
        None => Sense::Positive,
        Some(g) => match g.extract::<i64>().map_err(|_| bad("goal"))? {
            1 => Sense::Positive,
            -1 => Sense::Negative,
            _ => return Err(bad("goal (+1 or -1)")),
        },
    };
    let axis = Vector3::from(axis);
    if !(axis.iter().all(|x| x.is_finite()) && axis.norm() > 0.0) {
        return Err(invalid("pipe: the axis must be finite and non-zero"));
    }
    Ok(VirtualPipe {
        base: Point3::from(base),
        t: forceflow::math::UnitVector3::new_normalize(axis),
        radius,
        z_range,
        goal,
    })
}

fn sampling(sections: usize, rings: usize, angles: usize) -> PyResult<PipeSampling> {
    let s = PipeSampling {
        sections,
        rings,
        angles,
    };
    s.validate().map_err(to_py)?;
    Ok(s)
}

/// Transition stability of one pipe under `torques` (one per actuator): the report of
/// `docs/formats.md` (`stable`, `condition_i`, `condition_ii` with worst margins, ...) as
/// JSON text. With `gradients`, also `worst_margin_gradient`: the pipe's worst margin over both
/// conditions with its derivative with respect to the torques
/// ([`PreparedPipe::margin_gradient`]), or `null` with `worst_margin_gradient_reason`.
#[pyfunction]
#[pyo3(signature = (hand, obj, pipe, torques, mu=None, edges=8, cone="inscribed", sections=9, rings=3, angles=16, tip_contacts=false, gradients=false))]
#[allow(clippy::too_many_arguments)]
pub fn transition_report_json(
    py: Python<'_>,
    hand: &PyHand,
    obj: &PyObject_,
    pipe: &Bound<'_, PyAny>,
    torques: &Bound<'_, PyAny>,
    mu: Option<Real>,
    edges: usize,
    cone: &str,
    sections: usize,
    rings: usize,
    angles: usize,
    tip_contacts: bool,
    gradients: bool,
) -> PyResult<String> {
    guard(|| {
        let torques = crate::analysis::vec_of(torques, "torques")?;
        let sc = scene(hand, obj, torques, friction(mu, edges, cone)?, tip_contacts)?;
        let (p, s) = (pipe_of(pipe)?, sampling(sections, rings, angles)?);
        let r = py.detach(|| transition_stability(&sc, &p, &s)).map_err(to_py)?;
        let mut out = forceflow::report::transition_json(&r);
        if gradients {
            let g = py
                .detach(|| PreparedPipe::new(&sc, &p, &s)?.margin_gradient(&sc.scene().torques))
                .map_err(to_py)?;
            let (value, reason) = match g {
                Ok(g) => (
                    serde_json::json!({
                        "margin": g.margin,
                        "torques": g.torques,
                        "differentiable": g.differentiable,
                        "at": [g.p_g.x, g.p_g.y, g.p_g.z],
                        "condition": match g.condition {
                            Condition::I => "i",
                            Condition::II => "ii",
                        },
                    }),
                    serde_json::Value::Null,
                ),
                Err(NoMarginGradient::NoWorst(m)) => (
                    serde_json::Value::Null,
                    format!(
                        "no worst margin: {} samples outside U_G, {} without equilibrium, {} at reduced accuracy, {} unbounded or without a verdict",
                        m.outside, m.no_equilibrium, m.undetermined, m.other
                    )
                    .into(),
                ),
                Err(NoMarginGradient::Sample { sample, why }) => (
                    serde_json::Value::Null,
                    format!("sample {sample} has no derivative: {why:?}").into(),
                ),
            };
            out["worst_margin_gradient"] = value;
            out["worst_margin_gradient_reason"] = reason;
        }
        Ok(out.to_string())
    })
}

/// The torque command in the box `[lower, upper]` (one bound per actuator; with `shared`, per
/// joint of a finger, every finger the same) with the largest worst margin over the candidate
/// `pipes`: a multistart search, then (with `prove`) branch and bound to a proven upper bound
/// within `tolerance` N. The `synthesis_*.json` report as JSON text.
#[pyfunction]
#[pyo3(signature = (hand, obj, pipes, lower, upper, shared=false, mu=None, edges=8, cone="inscribed", sections=9, rings=3, angles=16, tip_contacts=false, prove=true, tolerance=1e-3, max_boxes=200000, seed=1))]
#[allow(clippy::too_many_arguments)]
pub fn synthesize_json(
    py: Python<'_>,
    hand: &PyHand,
    obj: &PyObject_,
    pipes: Vec<Bound<'_, PyAny>>,
    lower: Vec<Real>,
    upper: Vec<Real>,
    shared: bool,
    mu: Option<Real>,
    edges: usize,
    cone: &str,
    sections: usize,
    rings: usize,
    angles: usize,
    tip_contacts: bool,
    prove: bool,
    tolerance: Real,
    max_boxes: usize,
    seed: u64,
) -> PyResult<String> {
    guard(|| {
        if pipes.is_empty() {
            return Err(invalid("synthesize: at least one candidate pipe"));
        }
        let fingers = hand.hand().fingers().len();
        let bounds = if shared {
            TorqueBounds::shared(lower.clone(), upper.clone(), fingers)
        } else {
            TorqueBounds::per_actuator(lower.clone(), upper.clone())
        }
        .map_err(to_py)?;
        let mid: Vec<Real> = lower.iter().zip(&upper).map(|(a, b)| 0.5 * (a + b)).collect();
        let command = bounds.torques(&mid).for_hand(hand.hand()).map_err(to_py)?;
        let sc = scene(
            hand,
            obj,
            command.flat(),
            friction(mu, edges, cone)?,
            tip_contacts,
        )?;
        let s = sampling(sections, rings, angles)?;
        let pipes: Vec<VirtualPipe> = pipes.iter().map(pipe_of).collect::<PyResult<_>>()?;
        let opts = ProofOptions {
            tolerance,
            max_boxes,
            method: Method::Auto,
        };
        let (label, prove) = (obj.spec.clone(), prove.then_some(opts));
        let out = py.detach(|| run_synthesis(&label, &sc, &s, &pipes, &bounds, seed, prove));
        out.map_err(to_py)
    })
}

/// The search, the proof (when `prove` has its options) and the best pair's report from
/// scratch, as the synthesis JSON with `pipe`, the best candidate's index.
fn run_synthesis(
    label: &str,
    sc: &ValidScene,
    s: &PipeSampling,
    pipes: &[VirtualPipe],
    bounds: &TorqueBounds,
    seed: u64,
    prove: Option<ProofOptions>,
) -> forceflow::Result<String> {
    let candidates = pipes
        .iter()
        .map(|p| PreparedPipe::new(sc, p, s))
        .collect::<forceflow::Result<Vec<_>>>()?;
    let syn = search(
        &candidates,
        bounds,
        &SynthesisOptions {
            seed,
            ..Default::default()
        },
    )?;
    let proof = match prove {
        Some(opts) => Some(prove_synthesis(&candidates, bounds, &opts, syn.best.as_ref())?),
        None => None,
    };
    let best = proof.as_ref().map_or(syn.best.as_ref(), |p| p.best.as_ref());
    let report = match best {
        Some(b) => Some(transition_stability(
            &Scene {
                torques: b.torques.clone(),
                ..sc.scene().clone()
            }
            .validate()?,
            candidates[b.candidate].pipe(),
            s,
        )?),
        None => None,
    };
    let mut v = forceflow::report::synthesis_json(label, bounds, &syn, proof.as_ref(), report.as_ref());
    v["pipe"] = best.map_or(serde_json::Value::Null, |b| serde_json::json!(b.candidate));
    Ok(v.to_string())
}
