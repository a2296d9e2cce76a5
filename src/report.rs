//! JSON reports of diagrams and transition-stability searches (the formats of
//! `docs/formats.md`).

use crate::diagram::{CellState, Certainty, Diagram};
use crate::math::{Point3, Real, Vector3};
use crate::pipe::{ConditionReport, PipeSearch, TransitionReport};
use serde_json::{json, Value};

fn p3(p: &Point3) -> Value {
    json!([p.x, p.y, p.z])
}

fn v3(v: &Vector3) -> Value {
    json!([v.x, v.y, v.z])
}

/// A diagram as `{"figure", "object", "axes", "n", "cells": [...]}`; each cell has `p_g` and
/// `state`, flow cells `flow` (axis name to `"+"`, `"-"`, `"o"`), `force_min` and `force_max`
/// (`{f^min}^min`, `{f^max}^max` of the world force components), outside cells `reason`.
/// Flow cells of a certified diagram ([`crate::certify::certified_diagram`]) also have
/// `certified` (axis name to `true` when that axis's arrow holds for the exact Coulomb cone at
/// every orientation of the set, `false` otherwise, an `"o"` axis included). `counts` holds
/// the number of cells per state ([`Diagram::state_counts`]); a certified diagram also has
/// `certified_orientations`. With [`Diagram::robustness`] computed, flow cells also have
/// `torque_robustness`: the relative torque error their verdict survives
/// ([`crate::diagram::torque_robustness`]).
#[must_use]
pub fn diagram_json(d: &Diagram, figure: &str, object: &str) -> Value {
    let cells: Vec<Value> = d
        .cells
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let mut o = json!({ "p_g": p3(&c.p_g), "state": c.state.code() });
            if let Some(Some(r)) = d.robustness.get(k) {
                o["torque_robustness"] = json!(r);
            }
            match &c.state {
                CellState::Flow {
                    axes,
                    force_min,
                    force_max,
                } => {
                    let flow: serde_json::Map<String, Value> =
                        axes.iter().map(|a| (a.name.clone(), json!(a.symbol()))).collect();
                    o["flow"] = Value::Object(flow);
                    if axes.iter().all(|a| a.certainty.is_some()) && !axes.is_empty() {
                        let certified: serde_json::Map<String, Value> = axes
                            .iter()
                            .map(|a| (a.name.clone(), json!(a.certainty == Some(Certainty::Certified))))
                            .collect();
                        o["certified"] = Value::Object(certified);
                    }
                    o["force_min"] = v3(force_min);
                    o["force_max"] = v3(force_max);
                }
                CellState::Outside { reason, .. } => o["reason"] = json!(reason.to_string()),
                CellState::SolverTrouble { trouble, .. } => o["detail"] = json!(trouble.to_string()),
                CellState::Undetermined { reason, .. } => o["reason"] = json!(reason.code()),
                CellState::NoEquilibrium { .. } | CellState::Unbounded { .. } => {}
            }
            o
        })
        .collect();
    let counts: serde_json::Map<String, Value> = d
        .state_counts()
        .into_iter()
        .map(|(k, n)| (k.to_string(), json!(n)))
        .collect();
    let mut v = json!({
        "figure": figure,
        "object": object,
        "axes": d.axes.iter().map(|a| a.name.clone()).collect::<Vec<_>>(),
        "n": d.grid.n,
        "counts": counts,
        "cells": cells,
    });
    if let Some(n) = d.certified_orientations {
        v["certified_orientations"] = json!(n);
    }
    v
}

fn condition_json(c: &ConditionReport) -> Value {
    json!({
        "pass": c.pass,
        "samples": c.samples,
        "worst_margin": c.worst.map(|w| w.margin),
        "worst_at": c.worst.map(|w| p3(&w.p_g)),
    })
}

/// One transition-stability report (with `certified` once certified).
#[must_use]
pub fn transition_json(r: &TransitionReport) -> Value {
    let mut v = json!({
        "base": p3(&r.pipe.base),
        "axis": v3(&r.pipe.t),
        "radius": r.pipe.radius,
        "z_range": [r.pipe.z_range.0, r.pipe.z_range.1],
        "stable": r.stable,
        "condition_i": condition_json(&r.condition_i),
        "condition_ii": condition_json(&r.condition_ii),
        "excluded": r.excluded.len(),
        "first_excluded": r.excluded.first().map(|e| json!({"p_g": p3(&e.p_g), "state": e.state.code()})),
    });
    if let Some(c) = r.certified {
        v["certified"] = json!(c);
    }
    v
}

/// A certified pipe search ([`crate::certify::certified_search`]): the model search as in
/// [`search_json`] (each candidate's `certified` set), the certification (`"cone": "exact"`,
/// the number of orientations, whether palm-crossing ones are skipped), the widest pipe
/// stable on the model and under the certification (`widest_certified`, its report under the
/// certification; `null` when none), and the number of such pipes (`certified_stable`).
#[must_use]
pub fn certified_search_json(
    object: &str,
    s: &crate::certify::CertifiedSearch,
    cert: &crate::certify::Certification,
) -> Value {
    let mut v = search_json(object, &s.model);
    v["certification"] = json!({
        "cone": "exact",
        "orientations": cert.orientations().len(),
        "skip_palm_crossing": cert.skip_palm_crossing(),
    });
    v["widest_certified"] = json!(s.certified.widest.as_ref().map(transition_json));
    v["certified_stable"] = json!(s.certified.tried.iter().filter(|r| r.stable).count());
    v
}

/// A pipe search: the widest stable pipe (or `null`) and every candidate.
#[must_use]
pub fn search_json(object: &str, s: &PipeSearch) -> Value {
    json!({
        "object": object,
        "widest_stable": s.widest.as_ref().map(transition_json),
        "candidates": s.tried.iter().map(transition_json).collect::<Vec<_>>(),
    })
}

fn dv(v: &crate::math::DVector) -> Value {
    json!(v.iter().copied().collect::<Vec<_>>())
}

/// A projection or section as printed by the `phi_projection` example (docs/formats.md):
/// `{"status", "vertices", "facets" (3-D), "rays" (unbounded), "area" | "volume",
/// "ball_radius", "tolerance"}`. `status` is `"bounded"` (with `"degenerate": true` when the set
/// is flat: its support points as vertices and measure 0), `"unbounded"`, `"infeasible"`,
/// `"too_large"` or `"solver_trouble"`.
#[must_use]
pub fn projection_json(o: &crate::polytope::ProjectionOutcome, dim: usize) -> Value {
    use crate::polytope::ProjectionOutcome;
    let measure = if dim == 2 { "area" } else { "volume" };
    match o {
        ProjectionOutcome::Bounded(p) => {
            let mut v = json!({
                "status": "bounded",
                "vertices": p.vertices().iter().map(dv).collect::<Vec<_>>(),
                measure: p.measure(),
                "ball_radius": p.ball_radius(),
                "tolerance": p.tolerance(),
            });
            if dim >= 3 {
                v["facets"] = json!(p.facets().iter().map(|f| f.vertices.clone()).collect::<Vec<_>>());
            }
            v
        }
        ProjectionOutcome::Degenerate { dimension, points } => json!({
            "status": "bounded",
            "degenerate": true,
            "dimension": dimension,
            "vertices": points.iter().map(dv).collect::<Vec<_>>(),
            measure: 0.0,
            "ball_radius": 0.0,
        }),
        ProjectionOutcome::Unbounded { rays } => json!({
            "status": "unbounded",
            "rays": rays.iter().map(dv).collect::<Vec<_>>(),
            measure: null,
            "ball_radius": null,
        }),
        ProjectionOutcome::Infeasible => json!({"status": "infeasible"}),
        ProjectionOutcome::TooLarge { vertices, limit } => {
            json!({"status": "too_large", "vertices": vertices, "limit": limit})
        }
        ProjectionOutcome::SolverTrouble(t) => json!({"status": "solver_trouble", "detail": t.to_string()}),
    }
}

fn pipe_json(p: &crate::pipe::VirtualPipe) -> Value {
    json!({
        "base": p3(&p.base),
        "axis": v3(&p.t),
        "radius": p.radius,
        "z_range": [p.z_range.0, p.z_range.1],
    })
}

/// A torque atlas (docs/formats.md): `{"object", "tau1", "tau2", "margin" (rows along tau2,
/// each along tau1; null where no candidate could be evaluated), "best": {"torques", "pipe",
/// "margin"}, "evaluations", "sampled": true}`: the margins hold at the grid's commands only
/// (no bound between them; [`crate::synthesis::prove_synthesis`] bounds a whole box).
#[must_use]
pub fn atlas_json(
    object: &str,
    a: &crate::synthesis::Atlas,
    candidates: &[crate::synthesis::PreparedPipe],
) -> Value {
    json!({
        "object": object,
        "tau1": a.tau1,
        "tau2": a.tau2,
        "margin": a.margin,
        "best": a.best.as_ref().map(|b| json!({
            "torques": b.torques,
            "pipe": candidates.get(b.candidate).map(|c| pipe_json(c.pipe())),
            "margin": b.margin,
        })),
        "evaluations": a.evaluations,
        "sampled": true,
    })
}

/// A torque synthesis (docs/formats.md): `{"object", "bounds", "stable", "best": {"torques",
/// "margin", "report"}, "evaluations", "time_ms"}`; `report` is the best pair's transition
/// report recomputed from scratch, as in `transition_*.json`. With a proof
/// ([`crate::synthesis::prove_synthesis`]), `best` and `stable` are the proof's (the better of
/// the search's and the branch and bound's), beside `"upper_bound"` (proven over the box and the
/// candidates, `null` for `-inf`: no candidate can be stable), `"proven"` (the gap closed to the
/// tolerance) and `"proof": {"lower_bound", "gap", "tolerance", "boxes", "evaluations",
/// "time_ms", "candidates", "none_stable"}`.
#[must_use]
pub fn synthesis_json(
    object: &str,
    bounds: &crate::synthesis::TorqueBounds,
    s: &crate::synthesis::Synthesis,
    proof: Option<&crate::synthesis::ProvenSynthesis>,
    report: Option<&TransitionReport>,
) -> Value {
    let best = proof.map_or(s.best.as_ref(), |p| p.best.as_ref());
    let finite = |v: Real| if v.is_finite() { json!(v) } else { Value::Null };
    let mut v = json!({
        "object": object,
        "bounds": {"lower": bounds.lower(), "upper": bounds.upper()},
        "stable": best.is_some_and(|b| b.margin.stable()),
        "best": best.map(|b| json!({
            "torques": b.torques,
            "margin": b.margin.worst(),
            "margin_i": b.margin.condition_i.map(|w| w.margin),
            "margin_ii": b.margin.condition_ii.map(|w| w.margin),
            "no_equilibrium": b.margin.no_equilibrium,
            "outside": b.margin.outside,
            "undetermined": b.margin.undetermined,
            "report": report.map(transition_json),
        })),
        "evaluations": s.evaluations,
        "time_ms": s.elapsed.as_secs_f64() * 1e3,
    });
    if let Some(p) = proof {
        v["upper_bound"] = finite(p.upper_bound);
        v["proven"] = json!(p.proven);
        v["proof"] = json!({
            "lower_bound": finite(p.lower_bound),
            "gap": finite(p.gap()),
            "tolerance": p.tolerance,
            "boxes": p.boxes,
            "evaluations": p.evaluations,
            "time_ms": p.elapsed.as_secs_f64() * 1e3,
            "candidates": p.candidate_upper.len(),
            "none_stable": p.none_stable(),
        });
    }
    v
}
