//! One cell of a diagram: Theorem 1 at one `p_G` over the orientation set, one
//! [`Theorem1`] accumulation fed one posture's Phi at a time.

use super::{AxisFlow, CellState, FlowAxis, Scene};
use crate::geometry::envelop::{envelop_into, EnvelopScratch};
use crate::geometry::OutsideReason;
use crate::grasp::{GraspState, Posture};
use crate::math::{Point3, Rotation3, Vector3};
use crate::sliding::{SlidingOutcome, Theorem1};
use crate::wrench::{Phi, SolverTrouble};

/// Storage of cell evaluations that a caller owns and reuses ([`super::ValidScene::evaluate_in`]):
/// the posture, the grasp state, Phi and the Theorem 1 accumulator, so that a diagram's hot loop
/// does not allocate once the buffers have grown (only the returned cell's verdicts are new).
#[derive(Default)]
pub struct CellWorkspace {
    /// Directions of the accumulator: world x, y, z (the force extremes), then each tested
    /// axis that is not one of them; `slots[a]` is axis `a`'s direction index.
    slots: Vec<usize>,
    extra: Vec<Vector3>,
    posture: Posture,
    envelop: EnvelopScratch,
    state: Option<GraspState>,
    phi: Option<Phi>,
    theorem: Theorem1,
}

impl std::fmt::Debug for CellWorkspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CellWorkspace").finish_non_exhaustive()
    }
}

/// Evaluates Theorem 1 at one `p_G` over the (validated) scene's orientations, for `axes`.
///
/// # Errors
/// A posture the hand's held actuators cannot be applied to ([`GraspState::from_command`]).
pub(crate) fn evaluate_in(
    scene: &Scene,
    p_g: &Point3,
    axes: &[FlowAxis],
    ws: &mut CellWorkspace,
) -> crate::Result<CellState> {
    ws.set_directions(axes);
    let mut crossing = None;
    for (o, rot) in scene.orientations.iter().enumerate() {
        if let Err(reason) = ws.posture_at(scene, p_g, rot)? {
            if scene.skip_palm_crossing
                && matches!(reason, OutsideReason::ReachesPalm | OutsideReason::PenetratesPalm)
            {
                crossing.get_or_insert((o, reason));
                continue;
            }
            return Ok(CellState::Outside {
                orientation: o,
                reason,
            });
        }
        let phi = match phi_of_state(ws.state.as_ref(), &mut ws.phi) {
            Ok(phi) => phi,
            Err(trouble) => {
                return Ok(CellState::SolverTrouble {
                    orientation: o,
                    trouble,
                })
            }
        };
        ws.theorem.add(phi, scene.method);
        // A failure at this orientation decides the cell: later orientations cannot undo it.
        if let Some(f) = ws.theorem.first_failure() {
            return Ok(failure_state(f));
        }
    }
    Ok(match crossing {
        Some((o, reason)) if ws.theorem.orientations() == 0 => CellState::Outside {
            orientation: o,
            reason,
        },
        _ => ws.flow_state(axes),
    })
}

impl CellWorkspace {
    fn set_directions(&mut self, axes: &[FlowAxis]) {
        self.slots.clear();
        self.extra.clear();
        for a in axes {
            let d = a.dir.into_inner();
            let slot = match (0..3).find(|&k| (d - Vector3::ith(k, 1.0)).norm() < 1e-15) {
                Some(k) => k,
                None => {
                    self.extra.push(d);
                    2 + self.extra.len()
                }
            };
            self.slots.push(slot);
        }
        let world = (0..3).map(|k| Vector3::ith(k, 1.0));
        self.theorem.reset(world.chain(self.extra.iter().copied()));
    }

    /// Closes the hand on the object at `p_g` with `rot` and joins the command to the posture
    /// (the inner error: outside U_G).
    fn posture_at(
        &mut self,
        scene: &Scene,
        p_g: &Point3,
        rot: &Rotation3,
    ) -> crate::Result<Result<(), OutsideReason>> {
        let obj = scene.object.placed(p_g, rot);
        if let Err(reason) = envelop_into(
            &scene.hand,
            &obj,
            &scene.envelop,
            &mut self.posture,
            &mut self.envelop,
        ) {
            return Ok(Err(reason.outside()?));
        }
        let state = self.state.get_or_insert_with(|| {
            GraspState::from_posture(Posture::default(), &[], scene.friction, obj.weight(), *p_g)
        });
        state.swap_in_command(
            &mut self.posture,
            &scene.hand,
            &scene.torques,
            scene.friction,
            obj.weight(),
            obj.center_of_gravity(),
        )?;
        if let Some(tol) = &scene.torque_tolerance {
            state.set_torque_tolerance(&scene.hand, tol)?;
        }
        Ok(Ok(()))
    }

    fn flow_state(&self, axes: &[FlowAxis]) -> CellState {
        let v = |j: usize| self.theorem.verdict_unchecked(j);
        let (x, y, z) = (v(0), v(1), v(2));
        CellState::Flow {
            axes: axes
                .iter()
                .zip(&self.slots)
                .map(|(a, &s)| AxisFlow {
                    name: a.name.clone(),
                    verdict: v(s),
                    certainty: None,
                })
                .collect(),
            force_min: Vector3::new(x.min_min, y.min_min, z.min_min),
            force_max: Vector3::new(x.max_max, y.max_max, z.max_max),
        }
    }
}

/// Phi of the current grasp state, re-assembled into the reused storage.
fn phi_of_state<'p>(state: Option<&GraspState>, phi: &'p mut Option<Phi>) -> Result<&'p Phi, SolverTrouble> {
    let Some(state) = state else {
        return Err(SolverTrouble::NotRun);
    };
    // A validated scene yields valid postures (finite, one torque per joint, contacts on existing
    // links): its checks are not repeated here; only overflowing coordinates remain.
    let rebuilt = match phi {
        Some(p) => p.rebuild_validated(state),
        None => Phi::new(state).map(|p| *phi = Some(p)),
    };
    rebuilt.map_err(|e| SolverTrouble::Setup(e.to_string()))?;
    phi.as_ref().ok_or(SolverTrouble::NotRun)
}

/// The cell state of a Theorem 1 failure.
fn failure_state(f: &SlidingOutcome) -> CellState {
    match f {
        SlidingOutcome::Infeasible { orientation } => CellState::NoEquilibrium {
            orientation: *orientation,
        },
        SlidingOutcome::Unbounded { orientation, .. } => CellState::Unbounded {
            orientation: *orientation,
        },
        SlidingOutcome::Undetermined { orientation, reason } => CellState::Undetermined {
            orientation: *orientation,
            reason: *reason,
        },
        SlidingOutcome::SolverTrouble { orientation, trouble } => CellState::SolverTrouble {
            orientation: *orientation,
            trouble: trouble.clone(),
        },
        SlidingOutcome::Verdict(_) | SlidingOutcome::NoOrientations => CellState::SolverTrouble {
            orientation: 0,
            trouble: SolverTrouble::Inconsistent,
        },
    }
}
