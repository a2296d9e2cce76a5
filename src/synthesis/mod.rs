//! Torque commands that make the transition stable: the margin of a virtual pipe as a function
//! of the torque command, the best command within actuator bounds, and torque atlases.
//!
//! A [`PreparedPipe`] closes the hand at every sample of a pipe once (the posture does not depend
//! on the command) and keeps each sample's Phi; the margin under a command is then one LP per
//! sample and orientation on the fast path ([`Phi::support_batch_under`]). The margin of a
//! sample is Theorem 1's [`SlidingVerdict::margin`] toward the goal (condition (i)) or toward the
//! inward normal (condition (ii)); the pipe's worst margin is the smallest over its samples, and
//! a sample without equilibrium, or outside U_G, makes the pipe unstable whatever its margins.
//!
//! Search ([`synthesize`]): multi-start over the bounds' box (seeded, deterministic), each start
//! taking the best candidate pipe by branch and bound (a candidate is abandoned as soon as one of
//! its samples falls below the best margin so far), then a local ascent from the best starts
//! that uses the LP duals as subgradients: the margin's active sample gives
//! `d margin / d tau = -d h(d) / d tau` ([`crate::wrench::SupportDetail::torque_gradient`]),
//! projected on the box, with a backtracking step ([`PreparedPipe::margin_gradient`] gives that
//! derivative with its flags). docs/method.md reports the measurement behind
//! this choice. The search's answers hold at the commands it tried.
//!
//! Proof ([`prove_synthesis`]): branch and bound over boxes of commands with an upper bound that
//! holds for every command of a box (a margin value is convex in the command, so its maximum
//! over a box is at a corner), closing to a tolerance; "no command in the box makes a pipe
//! stable" is claimed only from a negative proven bound.
//!
//! [`SlidingVerdict::margin`]: crate::sliding::SlidingVerdict::margin

mod atlas;
mod gradient;
mod proof;
mod search;

pub use atlas::{torque_atlas, Atlas, AtlasBest};
pub use gradient::{MarginGradient, NoMarginGradient};
pub use proof::{prove_synthesis, ProofOptions, ProvenSynthesis};
pub use search::{
    synthesize, synthesize_pipe, PipeSearchOptions, Synthesis, SynthesisBest, SynthesisOptions, TorqueBounds,
};

use crate::diagram::ValidScene;
use crate::error::Result;
use crate::geometry::{envelop, OutsideReason};
use crate::grasp::{Command, GraspState};
use crate::math::{Point3, Real, UnitVector3, Wrench};
use crate::pipe::{PipeSampling, VirtualPipe, Witness};
use crate::sliding::{Sense, Theorem1};
use crate::wrench::{LpWorkspace, Method, Phi, SupportOutcome};

/// Which condition of Definition 2 a sample tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Condition {
    /// (i): along the pipe's axis toward the goal, at a disk point.
    I,
    /// (ii): toward the inward normal, at a boundary point.
    II,
}

/// One sample of a prepared pipe: where, which direction and sense, and its Phi per orientation
/// (empty when the sample lies outside U_G).
#[derive(Clone, Debug)]
pub struct PreparedSample {
    /// The centre of gravity.
    pub p_g: Point3,
    /// The tested direction.
    pub dir: UnitVector3,
    /// The sense that passes.
    pub sense: Sense,
    /// The condition.
    pub condition: Condition,
    /// Phi of each orientation (torque-independent templates), or why the sample has none.
    pub phis: std::result::Result<Vec<Phi>, Exclusion>,
}

/// Why a sample has no Phi, whatever the command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Exclusion {
    /// No enveloping posture: the sample lies outside U_G.
    Outside(OutsideReason),
}

/// A pipe whose samples are closed once, ready for margins under any command.
#[derive(Clone, Debug)]
pub struct PreparedPipe {
    pipe: VirtualPipe,
    samples: Vec<PreparedSample>,
    /// Per actuator of the hand: whether it is held in position (its torque is free, and its
    /// entry of an actuator command is not used). Empty when none is.
    held: Vec<bool>,
}

/// The margin of a pipe under one command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipeMargin {
    /// The worst margin of condition (i) over the samples with a verdict, and where.
    pub condition_i: Option<Witness>,
    /// The worst margin of condition (ii).
    pub condition_ii: Option<Witness>,
    /// Samples whose Phi is empty under this command (no equilibrium).
    pub no_equilibrium: usize,
    /// Samples outside U_G (for every command).
    pub outside: usize,
    /// Samples where a solver answered only at reduced accuracy (no verdict rests on them).
    pub undetermined: usize,
    /// Samples where Phi is unbounded along the tested direction or a solver gave no verdict.
    pub other: usize,
    /// The evaluation stopped early, below the floor it was given: the margins are upper bounds.
    pub pruned: bool,
}

impl PipeMargin {
    /// The worst margin of both conditions when every sample has a verdict, else `None` (the
    /// pipe is unstable for another reason).
    #[must_use]
    pub fn worst(&self) -> Option<Real> {
        if self.no_equilibrium + self.outside + self.undetermined + self.other > 0 {
            return None;
        }
        match (self.condition_i, self.condition_ii) {
            (Some(a), Some(b)) => Some(a.margin.min(b.margin)),
            (Some(a), None) | (None, Some(a)) => Some(a.margin),
            (None, None) => None,
        }
    }

    /// Transition stability (Definition 2): every sample passes.
    #[must_use]
    pub fn stable(&self) -> bool {
        !self.pruned && self.worst().is_some_and(|m| m > 0.0)
    }
}

impl PreparedPipe {
    /// Closes the hand at every sample of `pipe` (sampled by `sampling`, as
    /// [`crate::pipe::transition_stability`] does) for every orientation of the scene.
    ///
    /// # Errors
    /// As [`crate::pipe::transition_stability`]: a bad pipe or sampling.
    pub fn new(scene: &ValidScene, pipe: &VirtualPipe, sampling: &PipeSampling) -> Result<Self> {
        crate::pipe::check_pipe(pipe)?;
        sampling.validate()?;
        let s = sampling.samples(pipe);
        let disk = s.disk.iter().map(|p| (*p, pipe.t, pipe.goal, Condition::I));
        let rim = s
            .rim
            .iter()
            .map(|(p, n)| (*p, *n, Sense::Positive, Condition::II));
        let samples = disk
            .chain(rim)
            .map(|(p_g, dir, sense, condition)| {
                Ok(PreparedSample {
                    p_g,
                    dir,
                    sense,
                    condition,
                    phis: phis_at(scene, &p_g)?,
                })
            })
            .collect::<Result<_>>()?;
        let hand = &scene.scene().hand;
        let held = if hand.has_held() {
            hand.actuators().iter().map(|a| hand.is_held(a)).collect()
        } else {
            Vec::new()
        };
        let mut p = Self {
            pipe: *pipe,
            samples,
            held,
        };
        p.order_worst_first(&scene.scene().torques)?;
        Ok(p)
    }

    /// A command in the form this pipe's Phis take: as given without held actuators; with
    /// them, one torque per actuator that is not held (a per-joint command read in actuator
    /// order, finger by finger).
    fn phi_command<'c>(&self, command: &'c Command) -> std::borrow::Cow<'c, Command> {
        if self.held.is_empty() {
            return std::borrow::Cow::Borrowed(command);
        }
        let flat = command.flat();
        let free = flat
            .iter()
            .zip(self.held.iter().chain(std::iter::repeat(&false)))
            .filter(|(_, &h)| !h)
            .map(|(&t, _)| t)
            .collect();
        std::borrow::Cow::Owned(Command::Actuators(free))
    }

    /// Orders the samples by their margin under `torques`, outside U_G and without equilibrium
    /// first, then the smallest margins: a branch-and-bound evaluation meets its cut early.
    /// (The order changes no result: margins are minima over all samples.)
    fn order_worst_first(&mut self, command: &Command) -> Result<()> {
        let command = self.phi_command(command).into_owned();
        let mut ws = MarginWorkspace::default();
        let mut keyed = Vec::with_capacity(self.samples.len());
        for s in self.samples.drain(..) {
            let key = match &s.phis {
                Err(_) => Real::NEG_INFINITY,
                Ok(phis) => match sample_margin(&s, phis, &command, Method::Auto, &mut ws)? {
                    SampleMargin::Value(v) => v,
                    SampleMargin::NoEquilibrium | SampleMargin::Undetermined | SampleMargin::Other => {
                        Real::MIN
                    }
                },
            };
            keyed.push((key, s));
        }
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        self.samples = keyed.into_iter().map(|(_, s)| s).collect();
        Ok(())
    }

    /// A prepared pipe from samples the caller built (for grasps not closed by a scene; no
    /// actuator is held), checked as [`PreparedPipe::new`] builds them: a valid pipe, at least
    /// one sample, finite sample points, the same number of orientations at every sample in
    /// U_G (at least one), and one command form for every Phi (the same coupling, the same
    /// torque count per finger, or per actuator), so that one command fits all samples.
    ///
    /// # Errors
    /// [`crate::Error::OutOfRange`], [`crate::Error::NonFinite`] or
    /// [`crate::Error::DimensionMismatch`] naming what breaks the invariant.
    pub fn from_samples(pipe: VirtualPipe, samples: Vec<PreparedSample>) -> Result<Self> {
        use crate::error::{check_finite, Error, Subject};
        crate::pipe::check_pipe(&pipe)?;
        if samples.is_empty() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("prepared pipe samples"),
                expected: 1,
                got: 0,
            });
        }
        // (orientations, torque rows per finger, or one entry per actuator of a coupled Phi).
        let mut form: Option<(usize, Vec<usize>)> = None;
        for s in &samples {
            check_finite(Subject::Named("prepared sample p_G"), s.p_g.coords.as_slice())?;
            let Ok(phis) = &s.phis else { continue };
            let (n, first) =
                form.get_or_insert_with(|| (phis.len(), phis.first().map(command_shape).unwrap_or_default()));
            if phis.len() != *n || phis.is_empty() {
                return Err(Error::DimensionMismatch {
                    what: Subject::Named(
                        "orientations of a prepared sample (at least one, the same at every sample)",
                    ),
                    expected: (*n).max(1),
                    got: phis.len(),
                });
            }
            for phi in phis {
                let shape = command_shape(phi);
                if shape != *first {
                    let k = (0..shape.len().max(first.len()))
                        .find(|&k| shape.get(k) != first.get(k))
                        .unwrap_or(0);
                    return Err(Error::DimensionMismatch {
                        what: Subject::Named(
                            "torque rows of a prepared sample's Phi (per finger, or per actuator)",
                        ),
                        expected: first.get(k).copied().unwrap_or(0),
                        got: shape.get(k).copied().unwrap_or(0),
                    });
                }
            }
        }
        Ok(Self {
            pipe,
            samples,
            held: Vec::new(),
        })
    }

    /// The pipe.
    #[must_use]
    pub fn pipe(&self) -> &VirtualPipe {
        &self.pipe
    }

    /// The samples.
    #[must_use]
    pub fn samples(&self) -> &[PreparedSample] {
        &self.samples
    }

    /// The margin under `command` (the scene's form: per joint or per actuator; the entries of
    /// held actuators are not used). With `floor`, the
    /// evaluation stops (`pruned`) as soon as a margin falls to it or a sample is outside U_G
    /// or without equilibrium: the pipe cannot beat the floor then.
    ///
    /// # Errors
    /// A command of the wrong shape or with a non-finite torque.
    pub fn margin(
        &self,
        command: &Command,
        method: Method,
        floor: Option<Real>,
        ws: &mut MarginWorkspace,
    ) -> Result<PipeMargin> {
        self.margin_and_values(command, method, floor, ws, None)
    }

    /// [`PreparedPipe::margin`], and with `values` every sample's per-orientation values
    /// ([`sample_margin_and_values`]) pushed onto it, sample by sample, for the samples in U_G.
    pub(crate) fn margin_and_values(
        &self,
        command: &Command,
        method: Method,
        floor: Option<Real>,
        ws: &mut MarginWorkspace,
        mut values: Option<&mut Vec<Real>>,
    ) -> Result<PipeMargin> {
        let command = self.phi_command(command);
        let mut m = PipeMargin {
            condition_i: None,
            condition_ii: None,
            no_equilibrium: 0,
            outside: 0,
            undetermined: 0,
            other: 0,
            pruned: false,
        };
        for s in &self.samples {
            let Ok(phis) = &s.phis else {
                m.outside += 1;
                if floor.is_some() {
                    m.pruned = true;
                    return Ok(m);
                }
                continue;
            };
            let v = match sample_margin_and_values(s, phis, &command, method, ws, values.as_deref_mut())? {
                SampleMargin::Value(v) => v,
                other => {
                    match other {
                        SampleMargin::NoEquilibrium => m.no_equilibrium += 1,
                        SampleMargin::Undetermined => m.undetermined += 1,
                        _ => m.other += 1,
                    }
                    if floor.is_some() {
                        m.pruned = true;
                        return Ok(m);
                    }
                    continue;
                }
            };
            let slot = match s.condition {
                Condition::I => &mut m.condition_i,
                Condition::II => &mut m.condition_ii,
            };
            if slot.is_none_or(|w| v < w.margin) {
                *slot = Some(Witness {
                    p_g: s.p_g,
                    margin: v,
                });
            }
            if floor.is_some_and(|f| v <= f) {
                m.pruned = true;
                return Ok(m);
            }
        }
        Ok(m)
    }

    /// The sample with the smallest margin under `command` and its margin (the active one).
    fn active(
        &self,
        command: &Command,
        method: Method,
        ws: &mut MarginWorkspace,
    ) -> Result<Option<(usize, Real)>> {
        let command = self.phi_command(command);
        let mut best: Option<(usize, Real)> = None;
        for (i, s) in self.samples.iter().enumerate() {
            let Ok(phis) = &s.phis else { continue };
            if let SampleMargin::Value(v) = sample_margin(s, phis, &command, method, ws)? {
                if best.is_none_or(|b| v < b.1) {
                    best = Some((i, v));
                }
            }
        }
        Ok(best)
    }
}

/// The command form a Phi takes: torque rows per finger, or `[0, actuators]` when coupled (so
/// that a coupled and an uncoupled Phi never agree).
fn command_shape(phi: &Phi) -> Vec<usize> {
    if phi.is_coupled() {
        vec![0, phi.actuator_torques().len()]
    } else {
        phi.torques().iter().map(Vec::len).collect()
    }
}

/// Phi of every orientation at `p_g`, or why there is none.
///
/// # Errors
/// A posture the scene's hand does not match when holding actuators (a validated scene's
/// postures always match: this is never a silent exclusion), a closing that failed, or LP
/// data that overflow ([`crate::Error::NonFinite`]).
fn phis_at(scene: &ValidScene, p_g: &Point3) -> Result<std::result::Result<Vec<Phi>, Exclusion>> {
    let sc = scene.scene();
    if let Some(crate::grasp::TorqueTolerance::Relative(r)) = sc.torque_tolerance {
        // Each candidate command would have its own box: the Phis here keep one.
        return Err(crate::Error::OutOfRange {
            what: crate::Subject::Named("relative torque tolerance in a torque synthesis"),
            value: r,
            range: "an absolute tolerance (TorqueTolerance::Absolute) for a synthesis",
        });
    }
    let mut phis = Vec::with_capacity(sc.orientations.len());
    for rot in &sc.orientations {
        let obj = sc.object.placed(p_g, rot);
        let post = match envelop(&sc.hand, &obj, &sc.envelop).into_result()? {
            Ok(post) => post,
            Err(r) => return Ok(Err(Exclusion::Outside(r))),
        };
        let mut state = GraspState::from_command(
            post,
            &sc.hand,
            &sc.torques,
            sc.friction,
            obj.weight(),
            obj.center_of_gravity(),
        )?;
        if let Some(tol) = &sc.torque_tolerance {
            state.set_torque_tolerance(&sc.hand, tol)?;
        }
        // A validated scene gives valid states; LP data that overflow (coordinates near
        // `f64::MAX`) are an error, never an exclusion the proofs would read as "unstable".
        phis.push(Phi::new(&state)?);
    }
    Ok(Ok(phis))
}

/// Storage of margin evaluations that a caller owns (one per thread).
#[derive(Clone, Debug, Default)]
pub struct MarginWorkspace {
    theorem: Theorem1,
    lp: LpWorkspace,
    out: Vec<SupportOutcome>,
}

pub(crate) enum SampleMargin {
    Value(Real),
    NoEquilibrium,
    Undetermined,
    Other,
}

fn sample_margin(
    s: &PreparedSample,
    phis: &[Phi],
    command: &Command,
    method: Method,
    ws: &mut MarginWorkspace,
) -> Result<SampleMargin> {
    sample_margin_and_values(s, phis, command, method, ws, None)
}

/// [`sample_margin`], and with `values` the sample's value per orientation pushed onto it, an
/// upper bound on the value the margin is taken from, before the sign band: `-h_k(d)` with
/// `d = -sense e` plus its error bound (`SIGN_REL * scale + gap`); `+inf` where Phi is empty
/// (`h = -inf`) and where no full-accuracy value exists (nothing is known there); `-inf` where
/// Phi is unbounded along `d`. Each is a convex function of the command ([`proof`]).
pub(crate) fn sample_margin_and_values(
    s: &PreparedSample,
    phis: &[Phi],
    command: &Command,
    method: Method,
    ws: &mut MarginWorkspace,
    mut values: Option<&mut Vec<Real>>,
) -> Result<SampleMargin> {
    let e = s.dir.into_inner();
    ws.theorem.reset(std::iter::once(e));
    let d = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
    let dirs = [-d, d];
    // The support behind the margin: h(-e) toward +e (min_min = -h(-e)), h(+e) toward -e.
    let side = match s.sense {
        Sense::Positive => 0,
        Sense::Negative => 1,
    };
    for phi in phis {
        phi.support_batch_under(command, &dirs, method, &mut ws.lp, &mut ws.out)?;
        ws.theorem.add_supports(&ws.out);
        if let Some(v) = values.as_deref_mut() {
            v.push(match &ws.out[side] {
                SupportOutcome::Bounded {
                    value,
                    scale,
                    gap,
                    accuracy: crate::wrench::Accuracy::Full,
                    ..
                } => {
                    // A NaN upper value is unknown: `+inf`, as where no value exists.
                    let upper = -value + crate::sliding::SIGN_REL * scale + gap;
                    if upper.is_nan() {
                        Real::INFINITY
                    } else {
                        upper
                    }
                }
                SupportOutcome::Unbounded {
                    accuracy: crate::wrench::Accuracy::Full,
                    ..
                } => Real::NEG_INFINITY,
                _ => Real::INFINITY,
            });
        }
    }
    Ok(match ws.theorem.outcome(0) {
        crate::sliding::SlidingOutcome::Verdict(v) => SampleMargin::Value(v.margin(s.sense)),
        crate::sliding::SlidingOutcome::Infeasible { .. } => SampleMargin::NoEquilibrium,
        crate::sliding::SlidingOutcome::Undetermined { .. } => SampleMargin::Undetermined,
        _ => SampleMargin::Other,
    })
}
