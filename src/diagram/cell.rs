//! One cell of a diagram: Theorem 1 at one `p_G` over the orientation set, with per-thread
//! storage so that a diagram's hot loop does not allocate.

use super::{AxisFlow, CellState, FlowAxis, Scene};
use crate::error::{check_finite, Result};
use crate::geometry::{envelop_state_into, EnvelopScratch};
use crate::math::{Point3, Real, Vector3, Wrench};
use crate::sliding::SlidingVerdict;
use crate::wrench::{Global, GraspState, LpScratch, Phi, SolverTrouble, SupportOutcome};

/// Evaluates Theorem 1 at one `p_G` over the scene's orientations, for `axes`.
///
/// # Errors
/// An invalid scene ([`Scene::validate`]) or a non-finite `p_G`.
pub fn evaluate(scene: &Scene, p_g: &Point3, axes: &[FlowAxis]) -> Result<CellState> {
    scene.validate()?;
    check_finite(|| "p_G".into(), p_g.coords.as_slice())?;
    Ok(evaluate_unchecked(scene, p_g, axes))
}

/// [`evaluate`] on a validated scene.
pub(crate) fn evaluate_unchecked(scene: &Scene, p_g: &Point3, axes: &[FlowAxis]) -> CellState {
    WORKSPACE.with(|ws| match ws.try_borrow_mut() {
        Ok(mut ws) => evaluate_in(scene, p_g, axes, &mut ws),
        // Re-entered on this thread (not done by the crate): use fresh storage.
        Err(_) => evaluate_in(scene, p_g, axes, &mut Workspace::default()),
    })
}

/// Per-thread storage of the cell evaluation, so that a diagram's hot loop does not allocate
/// once the buffers have grown (only the returned cell's verdicts are new).
#[derive(Default)]
struct Workspace {
    dirs: Vec<Wrench>,
    slots: Vec<usize>,
    lo: Vec<Real>,
    hi: Vec<Real>,
    state: Option<GraspState>,
    envelop: EnvelopScratch,
    phi: Option<Phi>,
    lp: LpScratch,
    out: Vec<SupportOutcome>,
}

thread_local! {
    static WORKSPACE: std::cell::RefCell<Workspace> = std::cell::RefCell::new(Workspace::default());
}

fn evaluate_in(scene: &Scene, p_g: &Point3, axes: &[FlowAxis], ws: &mut Workspace) -> CellState {
    // Directions: +-x, +-y, +-z (for the force extremes), then +-each axis not among them.
    let Workspace {
        dirs,
        slots,
        lo,
        hi,
        state,
        envelop,
        phi,
        lp,
        out,
    } = ws;
    dirs.clear();
    dirs.extend((0..6).map(|k| Wrench::ith(k / 2, if k % 2 == 0 { -1.0 } else { 1.0 })));
    slots.clear();
    for a in axes {
        let slot = match (0..3).find(|&k| (a.dir.into_inner() - Vector3::ith(k, 1.0)).norm() < 1e-15) {
            Some(k) => 2 * k,
            None => {
                let d = Wrench::new(a.dir.x, a.dir.y, a.dir.z, 0.0, 0.0, 0.0);
                dirs.push(-d);
                dirs.push(d);
                dirs.len() - 2
            }
        };
        slots.push(slot);
    }
    lo.clear();
    lo.resize(dirs.len() / 2, Real::INFINITY);
    hi.clear();
    hi.resize(dirs.len() / 2, Real::NEG_INFINITY);
    let state = state.get_or_insert_with(|| GraspState {
        fingers: vec![],
        palm: vec![],
        friction: scene.friction,
        weight: Vector3::zeros(),
        center_of_gravity: Point3::origin(),
    });
    for (o, rot) in scene.orientations.iter().enumerate() {
        let obj = scene.object.placed(p_g, rot);
        if let Err(reason) = envelop_state_into(
            &scene.hand,
            &obj,
            &scene.envelop,
            &scene.torques,
            scene.friction,
            state,
            envelop,
        ) {
            return CellState::Outside {
                orientation: o,
                reason,
            };
        }
        let rebuilt = match phi {
            Some(p) => p.rebuild(state),
            None => Phi::new(state).map(|p| *phi = Some(p)),
        };
        let phi = match (rebuilt, phi.as_ref()) {
            (Ok(()), Some(p)) => p,
            // A validated scene yields valid postures; only overflowing coordinates remain.
            (Err(e), _) => {
                return CellState::SolverTrouble {
                    orientation: o,
                    trouble: SolverTrouble::Setup(e.to_string()),
                }
            }
            (Ok(()), None) => {
                return CellState::SolverTrouble {
                    orientation: o,
                    trouble: SolverTrouble::NotRun,
                }
            }
        };
        match phi.solve_dirs_into(dirs, scene.method, lp, out) {
            Err(Global::Infeasible) => return CellState::NoEquilibrium { orientation: o },
            Err(Global::Trouble(trouble)) => {
                return CellState::SolverTrouble {
                    orientation: o,
                    trouble,
                }
            }
            Ok(()) => {
                for (k, s) in out.iter().enumerate() {
                    match s {
                        SupportOutcome::Bounded { value, .. } if k % 2 == 0 => {
                            lo[k / 2] = lo[k / 2].min(-value)
                        }
                        SupportOutcome::Bounded { value, .. } => hi[k / 2] = hi[k / 2].max(*value),
                        SupportOutcome::Unbounded { .. } => return CellState::Unbounded { orientation: o },
                        SupportOutcome::Infeasible => return CellState::NoEquilibrium { orientation: o },
                        SupportOutcome::SolverTrouble(t) => {
                            return CellState::SolverTrouble {
                                orientation: o,
                                trouble: t.clone(),
                            }
                        }
                    }
                }
            }
        }
    }
    CellState::Flow {
        axes: axes
            .iter()
            .zip(slots.iter())
            .map(|(a, &s)| AxisFlow {
                name: a.name.clone(),
                verdict: SlidingVerdict::from_values(lo[s / 2], hi[s / 2]),
            })
            .collect(),
        force_min: Vector3::new(lo[0], lo[1], lo[2]),
        force_max: Vector3::new(hi[0], hi[1], hi[2]),
    }
}
