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
//! and every sampled point lies in U_G with a feasible Phi for every orientation. "> 0" is
//! Theorem 1's test with its sign tolerance ([`crate::sliding::SIGN_REL`]): the margins reported
//! are the values minus that tolerance.

use crate::diagram::{CellState, CellWorkspace, FlowAxis, ValidScene};
use crate::error::{check_finite, Error, Result, Subject};
use crate::math::{Point3, Real, UnitVector3, Vector3};
use crate::sliding::Sense;

/// A virtual pipe.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualPipe {
    /// The point of the axis at `z_s = 0`.
    pub base: Point3,
    /// The axis `t` (toward the goal for a goal on [`Sense::Positive`]).
    pub t: UnitVector3,
    /// Radius (m).
    pub radius: Real,
    /// `z_s` range `[z_ss, z_so]` (m from `base` along `t`).
    pub z_range: (Real, Real),
    /// Which way along `t` the goal lies.
    pub goal: Sense,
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

/// The sample points of a pipe: disk points for condition (i), boundary points with their
/// inward normals for condition (ii).
#[derive(Clone, Debug, PartialEq)]
pub struct PipeSamples {
    /// Points of the cross-sections (centre and rings).
    pub disk: Vec<Point3>,
    /// Points of the cross-sections' boundaries, each with its inward normal.
    pub rim: Vec<(Point3, UnitVector3)>,
}

impl PipeSampling {
    /// Checks the minimums (`sections >= 1`, `angles >= 3`) and the sample budget
    /// ([`crate::limits::MAX_PIPE_SAMPLES`]).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] naming the field, or [`Error::TooLarge`].
    pub fn validate(&self) -> Result<()> {
        if self.sections == 0 {
            return Err(Error::OutOfRange {
                what: Subject::Named("pipe sampling sections"),
                value: 0.0,
                range: ">= 1",
            });
        }
        if self.angles < 3 {
            return Err(Error::OutOfRange {
                what: Subject::Named("pipe sampling angles"),
                value: self.angles as Real,
                range: ">= 3",
            });
        }
        // sections * (1 + (rings + 1) * angles) samples, counted without overflow.
        let per = (self.rings as u64)
            .saturating_add(1)
            .saturating_mul(self.angles as u64)
            .saturating_add(1);
        crate::error::check_size(
            Subject::Named("pipe samples"),
            per.saturating_mul(self.sections as u64),
            crate::limits::MAX_PIPE_SAMPLES as u64,
        )
    }

    /// The sample points of `pipe`: per cross-section (evenly spaced over `z_range`), its centre
    /// and `rings` rings of `angles` points for condition (i), and the boundary ring with its
    /// inward normals for condition (ii).
    #[must_use]
    pub fn samples(&self, pipe: &VirtualPipe) -> PipeSamples {
        let (a, b) = crate::friction::tangent_basis(&pipe.t);
        let (e1, e2) = (a.into_inner(), b.into_inner());
        let t = pipe.t.into_inner();
        let radial = |k: usize| {
            let phi = std::f64::consts::TAU * k as Real / self.angles as Real;
            e1 * phi.cos() + e2 * phi.sin()
        };
        let mut out = PipeSamples {
            disk: Vec::new(),
            rim: Vec::new(),
        };
        for s in 0..self.sections {
            let z = if self.sections == 1 {
                pipe.z_range.0
            } else {
                pipe.z_range.0 + (pipe.z_range.1 - pipe.z_range.0) * s as Real / (self.sections - 1) as Real
            };
            let c = pipe.base + t * z;
            out.disk.push(c);
            for ring in 1..=self.rings {
                let r = pipe.radius * ring as Real / self.rings as Real;
                out.disk.extend((0..self.angles).map(|k| c + radial(k) * r));
            }
            // The boundary is the outermost ring (the same rounding as the disk's points).
            let r = if self.rings == 0 {
                pipe.radius
            } else {
                pipe.radius * self.rings as Real / self.rings as Real
            };
            out.rim.extend((0..self.angles).map(|k| {
                let d = radial(k);
                (c + d * r, UnitVector3::new_normalize(-d))
            }));
        }
        out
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
    /// Whether the pipe is also stable under a certification (the exact Coulomb cone over an
    /// orientation set, [`crate::certify::certified_search`]); `None` until certified.
    pub certified: Option<bool>,
}

/// The margin of Theorem 1 toward `sense` along `dir` at `p` ([`SlidingVerdict::margin`]:
/// positive when sliding that way is guaranteed), or the cell state when there is no verdict.
///
/// [`SlidingVerdict::margin`]: crate::sliding::SlidingVerdict::margin
fn margin_at(
    scene: &ValidScene,
    p: &Point3,
    dir: &UnitVector3,
    sense: Sense,
    ws: &mut CellWorkspace,
) -> std::result::Result<Real, CellState> {
    let axis = FlowAxis {
        name: "d".into(),
        dir: *dir,
    };
    match scene.evaluate_in(p, std::slice::from_ref(&axis), ws) {
        Ok(CellState::Flow { axes, .. }) => Ok(axes[0].verdict.margin(sense)),
        Ok(other) => Err(other),
        Err(e) => Err(CellState::SolverTrouble {
            orientation: 0,
            trouble: crate::wrench::SolverTrouble::Setup(e.to_string()),
        }),
    }
}

/// Margins at many points, each with its own direction and sense (in parallel with the
/// `parallel` feature).
fn margins(
    scene: &ValidScene,
    points: &[(Point3, UnitVector3, Sense)],
) -> Vec<(Point3, std::result::Result<Real, CellState>)> {
    let one = |ws: &mut CellWorkspace, (p, d, s): &(Point3, UnitVector3, Sense)| {
        (*p, margin_at(scene, p, d, *s, ws))
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        // Chunks of at least 16 points: one workspace per chunk, not per point.
        points
            .par_iter()
            .with_min_len(16)
            .map_init(CellWorkspace::default, one)
            .collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut ws = CellWorkspace::default();
        points.iter().map(|x| one(&mut ws, x)).collect()
    }
}

/// One condition's report from its margins; points without a verdict go to `excluded` (once).
fn summarize(
    res: Vec<(Point3, std::result::Result<Real, CellState>)>,
    excluded: &mut Vec<Excluded>,
) -> ConditionReport {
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
                if !excluded.iter().any(|e| e.p_g == p) {
                    excluded.push(Excluded { p_g: p, state });
                }
            }
        }
    }
    ConditionReport { pass, worst, samples }
}

/// Checks that `pipe` is finite with a non-negative radius and an ordered range.
pub(crate) fn check_pipe(pipe: &VirtualPipe) -> Result<()> {
    let p = &pipe.base;
    check_finite(
        Subject::Named("pipe"),
        &[p.x, p.y, p.z, pipe.radius, pipe.z_range.0, pipe.z_range.1],
    )?;
    if pipe.radius < 0.0 {
        return Err(Error::OutOfRange {
            what: Subject::Named("pipe radius"),
            value: pipe.radius,
            range: ">= 0",
        });
    }
    if pipe.z_range.0 > pipe.z_range.1 {
        return Err(Error::OutOfRange {
            what: Subject::Named("pipe z_range start"),
            value: pipe.z_range.0,
            range: "<= the end of the range",
        });
    }
    Ok(())
}

/// Checks transition stability of `pipe` (Definition 2) on the scene: condition (i) at the
/// disk samples (margin toward the goal along `t`), condition (ii) at the boundary samples
/// (margin toward the inward normal); margins use Theorem 1's sign tolerance.
///
/// # Errors
/// A non-finite pipe, a negative radius, an inverted range, or sampling below its minimums.
pub fn transition_stability(
    scene: &ValidScene,
    pipe: &VirtualPipe,
    sampling: &PipeSampling,
) -> Result<TransitionReport> {
    check_pipe(pipe)?;
    sampling.validate()?;
    let samples = sampling.samples(pipe);
    let disk: Vec<_> = samples.disk.iter().map(|p| (*p, pipe.t, pipe.goal)).collect();
    let rim: Vec<_> = samples
        .rim
        .iter()
        .map(|(p, n)| (*p, *n, Sense::Positive))
        .collect();
    let mut excluded = Vec::new();
    let condition_i = summarize(margins(scene, &disk), &mut excluded);
    let condition_ii = summarize(margins(scene, &rim), &mut excluded);
    let stable = condition_i.pass && condition_ii.pass && excluded.is_empty();
    Ok(TransitionReport {
        pipe: *pipe,
        condition_i,
        condition_ii,
        excluded,
        stable,
        certified: None,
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
    scene: &ValidScene,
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
pub(crate) fn widest_of(tried: &[TransitionReport]) -> Option<TransitionReport> {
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
                goal: Sense::Positive,
            },
            condition_i: c,
            condition_ii: c,
            excluded: vec![],
            stable,
            certified: None,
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
