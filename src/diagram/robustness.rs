//! How close a verdict is: per flow cell, the largest relative torque error under which its
//! verdict still holds, so a planner can sort grasps by robustness.
//!
//! A relative box `tau +- r |tau|` ([`TorqueTolerance::Relative`]) grows with `r`, so Phi over
//! it grows (the boxes are nested) and the commands it must hold are more: a verdict that holds
//! at `r` holds at every smaller `r`. Bisection on `r` then brackets where the verdict is lost
//! (an axis' guaranteed sense goes, or the cell leaves the flow states, most often to
//! `no_equilibrium` once a corner of the box cannot be held), each step one evaluation of the
//! cell with the scene's closing, cones and solver.

use super::cell::{self, CellWorkspace};
use super::{CellState, Diagram, FlowAxis, ValidScene};
use crate::error::{check_finite, Error, Result, Subject};
use crate::grasp::TorqueTolerance;
use crate::math::{Point3, Real};
use crate::sliding::Sense;

/// The bisection of [`torque_robustness`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobustnessOptions {
    /// The largest relative error tried (`1.0`: 100 % of each torque); a verdict that holds
    /// there is reported as `max`.
    pub max: Real,
    /// Bisection steps: the bracket is `max / 2^steps` wide.
    pub steps: usize,
}

impl Default for RobustnessOptions {
    /// Up to 100 % in 10 steps (a bracket of 0.1 %).
    fn default() -> Self {
        Self { max: 1.0, steps: 10 }
    }
}

/// Per cell of `d` (the diagram of `scene`'s exact command, [`super::force_flow`]), in cell
/// order: for a flow cell, the largest relative torque error `r` found (to `max / 2^steps`) at
/// which its verdict still holds for every command in `tau +- r |tau|`; `None` for the other
/// cells. The verdict is lost just above it (or holds up to `max`, reported as `max`).
///
/// # Errors
/// A non-finite or non-positive `max`, more than 52 steps, or an evaluation's error.
pub fn torque_robustness(
    scene: &ValidScene,
    d: &Diagram,
    opts: &RobustnessOptions,
) -> Result<Vec<Option<Real>>> {
    check_finite(Subject::Named("robustness max"), &[opts.max])?;
    if opts.max <= 0.0 || opts.steps > 52 {
        return Err(Error::OutOfRange {
            what: Subject::Named("robustness options"),
            value: opts.max,
            range: "max > 0 and at most 52 steps",
        });
    }
    let one = |(sc, ws): &mut (super::Scene, CellWorkspace), k: usize| -> Result<Option<Real>> {
        let c = &d.cells[k];
        let CellState::Flow { axes, .. } = &c.state else {
            return Ok(None);
        };
        let senses: Vec<Option<Sense>> = axes.iter().map(|a| a.verdict.slides).collect();
        robust_to(sc, &c.p_g, &d.axes, &senses, opts, ws).map(Some)
    };
    let init = || (scene.scene().clone(), CellWorkspace::default());
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..d.cells.len()).into_par_iter().map_init(init, one).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut state = init();
        (0..d.cells.len()).map(|k| one(&mut state, k)).collect()
    }
}

/// The bisection at one cell whose exact-command verdict is `senses` (per axis of `axes`).
fn robust_to(
    sc: &mut super::Scene,
    p_g: &Point3,
    axes: &[FlowAxis],
    senses: &[Option<Sense>],
    opts: &RobustnessOptions,
    ws: &mut CellWorkspace,
) -> Result<Real> {
    let mut holds = |r: Real| -> Result<bool> {
        sc.torque_tolerance = Some(TorqueTolerance::Relative(r));
        Ok(match cell::evaluate_in(sc, p_g, axes, ws)? {
            CellState::Flow { axes, .. } => axes.iter().map(|a| a.verdict.slides).eq(senses.iter().copied()),
            _ => false,
        })
    };
    if holds(opts.max)? {
        return Ok(opts.max);
    }
    let (mut lo, mut hi) = (0.0, opts.max);
    for _ in 0..opts.steps {
        let mid = 0.5 * (lo + hi);
        if holds(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(lo)
}
