//! JSON reports of diagrams and transition-stability searches (the formats of
//! `docs/formats.md`).

use crate::diagram::{CellState, Diagram};
use crate::math::{Point3, Vector3};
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
#[must_use]
pub fn diagram_json(d: &Diagram, figure: &str, object: &str) -> Value {
    let cells: Vec<Value> = d
        .cells
        .iter()
        .map(|c| {
            let mut o = json!({ "p_g": p3(&c.p_g), "state": c.state.code() });
            match &c.state {
                CellState::Flow {
                    axes,
                    force_min,
                    force_max,
                } => {
                    let flow: serde_json::Map<String, Value> =
                        axes.iter().map(|a| (a.name.clone(), json!(a.symbol()))).collect();
                    o["flow"] = Value::Object(flow);
                    o["force_min"] = v3(force_min);
                    o["force_max"] = v3(force_max);
                }
                CellState::Outside { reason, .. } => o["reason"] = json!(reason.to_string()),
                CellState::SolverTrouble { trouble, .. } => o["detail"] = json!(trouble.to_string()),
                CellState::NoEquilibrium { .. } | CellState::Unbounded { .. } => {}
            }
            o
        })
        .collect();
    json!({
        "figure": figure,
        "object": object,
        "axes": d.axes.iter().map(|a| a.name.clone()).collect::<Vec<_>>(),
        "n": d.grid.n,
        "cells": cells,
    })
}

fn condition_json(c: &ConditionReport) -> Value {
    json!({
        "pass": c.pass,
        "samples": c.samples,
        "worst_margin": c.worst.map(|w| w.margin),
        "worst_at": c.worst.map(|w| p3(&w.p_g)),
    })
}

/// One transition-stability report.
#[must_use]
pub fn transition_json(r: &TransitionReport) -> Value {
    json!({
        "base": p3(&r.pipe.base),
        "axis": v3(&r.pipe.t),
        "radius": r.pipe.radius,
        "z_range": [r.pipe.z_range.0, r.pipe.z_range.1],
        "stable": r.stable,
        "condition_i": condition_json(&r.condition_i),
        "condition_ii": condition_json(&r.condition_ii),
        "excluded": r.excluded.len(),
        "first_excluded": r.excluded.first().map(|e| json!({"p_g": p3(&e.p_g), "state": e.state.code()})),
    })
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
