//! Virtual pipes and transition stability (Definitions 1-2).
//!
//! A pipe `S_G` is a cylinder with axis `t` (toward the goal) through `base`, a radius, and a
//! range `[z_ss, z_so]` of the coordinate `z_s` along `t` measured from `base`. Transition
//! stability holds when, at every sampled point:
//!
//! - (i) of every cross-section (disk): `{(t^T f_o)^min}^min > 0` for a goal toward `+t`
//!   (`{(t^T f_o)^max}^max < 0` for a goal toward `-t`);
//! - (ii) of every cross-section's boundary, with `n` the inward normal there:
//!   `{(n^T f_o)^min}^min > 0` (which implies the paper's `{(n^T f_o)^max}^max > 0`);
//!
//! and every sampled point lies in U_G with a feasible Phi for every orientation.

use crate::diagram::{evaluate_unchecked, CellState, FlowAxis, Scene};
use crate::error::{check_finite, Error, Result};
use crate::math::{Point3, Real, UnitVector3, Vector3};
use crate::sliding::SlidingVerdict;
use rayon::prelude::*;

/// Which way along `t` the goal lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Goal {
    /// Toward `+t`.
    Positive,
    /// Toward `-t`.
    Negative,
}

/// A virtual pipe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualPipe {
    /// The point of the axis at `z_s = 0`.
    pub base: Point3,
    /// The axis `t` (toward the goal for [`Goal::Positive`]).
    pub t: UnitVector3,
    /// Radius (m).
    pub radius: Real,
    /// `z_s` range `[z_ss, z_so]` (m from `base` along `t`).
    pub z_range: (Real, Real),
    /// Goal side.
    pub goal: Goal,
}

/// How densely a pipe is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PipeSampling {
    /// Cross-sections along `z_s`, both ends included (>= 1).
    pub sections: usize,
    /// Rings per disk for condition (i), besides the centre; the outermost is the boundary.
    pub rings: usize,
    /// Points on each ring and on the boundary (>= 3).
    pub angles: usize,
}

impl Default for PipeSampling {
    fn default() -> Self {
        Self {
            sections: 9,
            rings: 3,
            angles: 16,
        }
    }
}

/// Where a worst margin occurs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Witness {
    /// The centre of gravity.
    pub p_g: Point3,
    /// The margin there (positive passes).
    pub margin: Real,
}

/// The result of one condition.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConditionReport {
    /// Every sampled point has a positive margin.
    pub pass: bool,
    /// The smallest margin, where it occurs (`None` when nothing could be evaluated).
    pub worst: Option<Witness>,
    /// Points sampled for this condition.
    pub samples: usize,
}

/// A sampled point that is not in U_G or has no equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Excluded {
    /// The centre of gravity.
    pub p_g: Point3,
    /// Its state (outside U_G, no equilibrium, ...).
    pub state: CellState,
}

/// Transition stability of one pipe.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionReport {
    /// The pipe.
    pub pipe: VirtualPipe,
    /// Condition (i).
    pub condition_i: ConditionReport,
    /// Condition (ii).
    pub condition_ii: ConditionReport,
    /// Sampled points outside U_G or without equilibrium (stability fails if any).
    pub excluded: Vec<Excluded>,
    /// Transition stability holds.
    pub stable: bool,
}

fn perpendicular_basis(t: &UnitVector3) -> (Vector3, Vector3) {
    let (a, b) = crate::friction::tangent_basis(t);
    (a.into_inner(), b.into_inner())
}

fn margin_at(
    scene: &Scene,
    p: &Point3,
    dir: &UnitVector3,
    sign: Real,
) -> std::result::Result<Real, CellState> {
    let axis = FlowAxis {
        name: "d".into(),
        dir: *dir,
    };
    match evaluate_unchecked(scene, p, std::slice::from_ref(&axis)) {
        CellState::Flow { axes, .. } => {
            let SlidingVerdict { min_min, max_max, .. } = axes[0].verdict;
            Ok(if sign > 0.0 { min_min } else { -max_max })
        }
        other => Err(other),
    }
}

/// Checks transition stability of `pipe` (Definition 2) on the scene.
///
/// # Errors
/// An invalid scene ([`Scene::validate`]), a non-finite pipe, a negative radius, an inverted
/// range, or sampling below its minimums.
pub fn transition_stability(
    scene: &Scene,
    pipe: &VirtualPipe,
    sampling: &PipeSampling,
) -> Result<TransitionReport> {
    scene.validate()?;
    check_finite(
        || "pipe".into(),
        &[
            pipe.base.x,
            pipe.base.y,
            pipe.base.z,
            pipe.radius,
            pipe.z_range.0,
            pipe.z_range.1,
        ],
    )?;
    if pipe.radius < 0.0 || pipe.z_range.0 > pipe.z_range.1 || sampling.sections == 0 || sampling.angles < 3 {
        return Err(Error::OutOfRange {
            what: "pipe radius / range / sampling".into(),
            value: pipe.radius,
            range: "radius >= 0, z_ss <= z_so, sections >= 1, angles >= 3".into(),
        });
    }
    let (e1, e2) = perpendicular_basis(&pipe.t);
    let t = pipe.t.into_inner();
    let sign = match pipe.goal {
        Goal::Positive => 1.0,
        Goal::Negative => -1.0,
    };
    // Condition (i): disk points; condition (ii): boundary points with their inward normals.
    let mut disk = Vec::new();
    let mut rim = Vec::new();
    for s in 0..sampling.sections {
        let z = if sampling.sections == 1 {
            pipe.z_range.0
        } else {
            pipe.z_range.0 + (pipe.z_range.1 - pipe.z_range.0) * s as Real / (sampling.sections - 1) as Real
        };
        let c = pipe.base + t * z;
        disk.push(c);
        for ring in 1..=sampling.rings {
            let r = pipe.radius * ring as Real / sampling.rings as Real;
            for k in 0..sampling.angles {
                let phi = std::f64::consts::TAU * k as Real / sampling.angles as Real;
                let radial = e1 * phi.cos() + e2 * phi.sin();
                disk.push(c + radial * r);
                if ring == sampling.rings {
                    rim.push((c + radial * r, UnitVector3::new_normalize(-radial)));
                }
            }
        }
        if sampling.rings == 0 || pipe.radius == 0.0 {
            for k in 0..sampling.angles {
                let phi = std::f64::consts::TAU * k as Real / sampling.angles as Real;
                let radial = e1 * phi.cos() + e2 * phi.sin();
                rim.push((c + radial * pipe.radius, UnitVector3::new_normalize(-radial)));
            }
        }
    }
    let goal_dir = pipe.t;
    let res_i: Vec<_> = disk
        .par_iter()
        .map(|p| (*p, margin_at(scene, p, &goal_dir, sign)))
        .collect();
    let res_ii: Vec<_> = rim
        .par_iter()
        .map(|(p, n)| (*p, margin_at(scene, p, n, 1.0)))
        .collect();
    let mut excluded = Vec::new();
    let mut summarize = |res: Vec<(Point3, std::result::Result<Real, CellState>)>| {
        let samples = res.len();
        let mut worst: Option<Witness> = None;
        let mut pass = true;
        for (p, r) in res {
            match r {
                Ok(m) => {
                    pass &= m > 0.0;
                    if worst.is_none_or(|w| m < w.margin) {
                        worst = Some(Witness { p_g: p, margin: m });
                    }
                }
                Err(state) => {
                    pass = false;
                    if !excluded.iter().any(|e: &Excluded| e.p_g == p) {
                        excluded.push(Excluded { p_g: p, state });
                    }
                }
            }
        }
        ConditionReport { pass, worst, samples }
    };
    let condition_i = summarize(res_i);
    let condition_ii = summarize(res_ii);
    let stable = condition_i.pass && condition_ii.pass && excluded.is_empty();
    Ok(TransitionReport {
        pipe: *pipe,
        condition_i,
        condition_ii,
        excluded,
        stable,
    })
}

/// The result of a pipe search.
#[derive(Clone, Debug, PartialEq)]
pub struct PipeSearch {
    /// Every candidate tried, with its report.
    pub tried: Vec<TransitionReport>,
    /// The widest stable pipe, if any.
    pub widest: Option<TransitionReport>,
}

/// The widest stable pipe: every `axis_offsets` position of the axis (offsets from
/// `template.base` in the plane normal to `t`) times every radius in `radii`; the widest
/// stable one wins (ties: the first).
///
/// # Errors
/// As [`transition_stability`].
pub fn widest_pipe(
    scene: &Scene,
    template: &VirtualPipe,
    axis_offsets: &[Vector3],
    radii: &[Real],
    sampling: &PipeSampling,
) -> Result<PipeSearch> {
    let mut tried = Vec::new();
    for off in axis_offsets {
        for &radius in radii {
            let pipe = VirtualPipe {
                base: template.base + off,
                radius,
                ..*template
            };
            tried.push(transition_stability(scene, &pipe, sampling)?);
        }
    }
    let widest = widest_of(&tried);
    Ok(PipeSearch { tried, widest })
}

/// The widest stable report (the first among equals), if any.
fn widest_of(tried: &[TransitionReport]) -> Option<TransitionReport> {
    tried
        .iter()
        .filter(|r| r.stable)
        .fold(None::<&TransitionReport>, |b, r| {
            if b.is_none_or(|b| r.pipe.radius > b.pipe.radius) {
                Some(r)
            } else {
                b
            }
        })
        .cloned()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn report(radius: Real, stable: bool) -> TransitionReport {
        let c = ConditionReport {
            pass: stable,
            worst: None,
            samples: 1,
        };
        TransitionReport {
            pipe: VirtualPipe {
                base: Point3::origin(),
                t: Vector3::z_axis(),
                radius,
                z_range: (0.0, 1.0),
                goal: Goal::Positive,
            },
            condition_i: c,
            condition_ii: c,
            excluded: vec![],
            stable,
        }
    }

    #[test]
    fn widest_picks_the_widest_stable_candidate() {
        let tried = [
            report(0.1, true),
            report(0.3, false),
            report(0.2, true),
            report(0.2, true),
        ];
        assert_eq!(widest_of(&tried).map(|r| r.pipe.radius), Some(0.2));
        assert_eq!(widest_of(&[report(0.1, false)]), None);
        assert_eq!(widest_of(&[]), None);
    }
}
