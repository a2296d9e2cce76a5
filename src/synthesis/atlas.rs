//! Torque atlases: the best candidate pipe's worst margin over a 2-D grid of torque commands.

use super::{MarginWorkspace, PreparedPipe};
use crate::error::Result;
use crate::grasp::Command;
use crate::math::Real;
use crate::wrench::Method;

/// The best point of an atlas.
#[derive(Clone, Debug, PartialEq)]
pub struct AtlasBest {
    /// The command.
    pub torques: Command,
    /// Index of the candidate pipe that attains it.
    pub candidate: usize,
    /// Its worst margin (N).
    pub margin: Real,
}

/// The worst margin of the best candidate pipe over a grid of commands.
#[derive(Clone, Debug, PartialEq)]
pub struct Atlas {
    /// Grid values of the first slice coordinate (N m).
    pub tau1: Vec<Real>,
    /// Grid values of the second slice coordinate (N m).
    pub tau2: Vec<Real>,
    /// `margin[j][i]` at `(tau1[i], tau2[j])`: the largest worst margin over the candidates
    /// whose every sample has a verdict there, `None` when no candidate does.
    pub margin: Vec<Vec<Option<Real>>>,
    /// Per cell, the candidate attaining it.
    pub candidate: Vec<Vec<Option<usize>>>,
    /// The best cell.
    pub best: Option<AtlasBest>,
    /// Pipe-margin evaluations made (pruned ones included).
    pub evaluations: usize,
}

/// The best candidate under `torques` by branch and bound: `first` (a warm guess) goes first,
/// and every candidate stops as soon as one of its samples falls to the best so far or has no
/// verdict (outside U_G, no equilibrium: it cannot be stable). Returns the best
/// `(candidate, margin)` and the evaluations made.
pub(crate) fn best_candidate(
    candidates: &[PreparedPipe],
    torques: &Command,
    method: Method,
    first: Option<usize>,
    ws: &mut MarginWorkspace,
) -> Result<(Option<(usize, Real)>, usize)> {
    let mut best: Option<(usize, Real)> = None;
    let mut evaluations = 0;
    let order = first
        .into_iter()
        .chain((0..candidates.len()).filter(|&c| Some(c) != first));
    for c in order {
        evaluations += 1;
        let floor = best.map_or(Real::NEG_INFINITY, |b| b.1);
        let m = candidates[c].margin(torques, method, Some(floor), ws)?;
        if m.pruned {
            continue;
        }
        if let Some(w) = m.worst() {
            if best.is_none_or(|b| w > b.1) {
                best = Some((c, w));
            }
        }
    }
    Ok((best, evaluations))
}

/// One row of an atlas: per cell the best `(candidate, margin)`, and the evaluations made.
type Row = (Vec<Option<(usize, Real)>>, usize);

/// The torque atlas over `tau1 x tau2`, the command of each cell given by `slice(t1, t2)` (by
/// default the shared command `(t1, t2)` of every finger). Rows run in parallel with the
/// `parallel` feature; each row warms each cell with its left neighbour's best candidate.
///
/// # Errors
/// A command of the wrong shape or with a non-finite torque.
pub fn torque_atlas(
    candidates: &[PreparedPipe],
    tau1: &[Real],
    tau2: &[Real],
    slice: &(dyn Fn(Real, Real) -> Command + Sync),
    method: Method,
) -> Result<Atlas> {
    let row = |t2: Real| -> Result<Row> {
        let mut ws = MarginWorkspace::default();
        let mut warm = None;
        let mut cells = Vec::with_capacity(tau1.len());
        let mut evals = 0;
        for &t1 in tau1 {
            let (b, e) = best_candidate(candidates, &slice(t1, t2), method, warm, &mut ws)?;
            evals += e;
            warm = b.map(|b| b.0).or(warm);
            cells.push(b);
        }
        Ok((cells, evals))
    };
    #[cfg(feature = "parallel")]
    let rows: Vec<_> = {
        use rayon::prelude::*;
        tau2.par_iter().map(|&t2| row(t2)).collect::<Result<_>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let rows: Vec<_> = tau2.iter().map(|&t2| row(t2)).collect::<Result<_>>()?;
    let mut best: Option<AtlasBest> = None;
    for (j, (cells, _)) in rows.iter().enumerate() {
        for (i, c) in cells.iter().enumerate() {
            if let Some((cand, m)) = c {
                if best.as_ref().is_none_or(|b| *m > b.margin) {
                    best = Some(AtlasBest {
                        torques: slice(tau1[i], tau2[j]),
                        candidate: *cand,
                        margin: *m,
                    });
                }
            }
        }
    }
    Ok(Atlas {
        tau1: tau1.to_vec(),
        tau2: tau2.to_vec(),
        margin: rows
            .iter()
            .map(|(r, _)| r.iter().map(|c| c.map(|c| c.1)).collect())
            .collect(),
        candidate: rows
            .iter()
            .map(|(r, _)| r.iter().map(|c| c.map(|c| c.0)).collect())
            .collect(),
        best,
        evaluations: rows.iter().map(|r| r.1).sum(),
    })
}
