//! The best torque command within actuator bounds: seeded multi-start with branch and bound
//! over the candidate pipes, then a local ascent on the LP duals.

use super::atlas::best_candidate;
use super::{MarginWorkspace, PipeMargin, PreparedPipe};
use crate::error::{check_finite, Error, Result, Subject};
use crate::grasp::Command;
use crate::math::Real;
use crate::wrench::Method;

/// Actuator bounds: a box per finger and joint, or one box for a command shared by all fingers.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueBounds {
    lo: Vec<Real>,
    hi: Vec<Real>,
    form: Form,
}

/// How a [`TorqueBounds`]' free variables make a command.
#[derive(Clone, Debug, PartialEq)]
enum Form {
    /// One command per joint shared by every finger: `joints` per finger, `fingers` of them.
    Shared { fingers: usize },
    /// One variable per joint, finger by finger (joints per finger).
    PerFinger(Vec<usize>),
    /// One variable per actuator.
    PerActuator,
}

impl TorqueBounds {
    /// One command `(tau_1 .. tau_n)` shared by `fingers` fingers, each `tau_k` in
    /// `[lo[k], hi[k]]`.
    ///
    /// # Errors
    /// Lengths that differ, non-finite bounds, or `lo > hi`.
    pub fn shared(lo: Vec<Real>, hi: Vec<Real>, fingers: usize) -> Result<Self> {
        Self::check(&lo, &hi)?;
        Ok(Self {
            lo,
            hi,
            form: Form::Shared { fingers },
        })
    }

    /// A box per finger and joint (`lo[i][k] <= tau[i][k] <= hi[i][k]`).
    ///
    /// # Errors
    /// Shapes that differ, non-finite bounds, or `lo > hi`.
    pub fn per_finger(lo: Vec<Vec<Real>>, hi: Vec<Vec<Real>>) -> Result<Self> {
        if lo.len() != hi.len() || lo.iter().zip(&hi).any(|(a, b)| a.len() != b.len()) {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("torque bounds"),
                expected: lo.iter().map(Vec::len).sum(),
                got: hi.iter().map(Vec::len).sum(),
            });
        }
        let joints = lo.iter().map(Vec::len).collect();
        let (lo, hi): (Vec<Real>, Vec<Real>) = (lo.concat(), hi.concat());
        Self::check(&lo, &hi)?;
        Ok(Self {
            lo,
            hi,
            form: Form::PerFinger(joints),
        })
    }

    /// A box per actuator (`lo[a] <= tau[a] <= hi[a]`, in the hand's actuator order): the
    /// command of a coupled hand ([`Command::Actuators`]). A held actuator's entry is not
    /// used (its torque is free).
    ///
    /// # Errors
    /// Lengths that differ, non-finite bounds, or `lo > hi`.
    pub fn per_actuator(lo: Vec<Real>, hi: Vec<Real>) -> Result<Self> {
        Self::check(&lo, &hi)?;
        Ok(Self {
            lo,
            hi,
            form: Form::PerActuator,
        })
    }

    fn check(lo: &[Real], hi: &[Real]) -> Result<()> {
        if lo.len() != hi.len() || lo.is_empty() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("torque bounds"),
                expected: lo.len(),
                got: hi.len(),
            });
        }
        check_finite(Subject::Named("torque bounds"), lo)?;
        check_finite(Subject::Named("torque bounds"), hi)?;
        if let Some((a, _)) = lo.iter().zip(hi).find(|(a, b)| a > b) {
            return Err(Error::OutOfRange {
                what: Subject::Named("torque bounds"),
                value: *a,
                range: "lo <= hi",
            });
        }
        Ok(())
    }

    /// The number of free variables.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.lo.len()
    }

    /// The lower corner of the box (free variables).
    #[must_use]
    pub fn lower(&self) -> &[Real] {
        &self.lo
    }

    /// The upper corner of the box (free variables).
    #[must_use]
    pub fn upper(&self) -> &[Real] {
        &self.hi
    }

    /// The command of the free variables `x`.
    #[must_use]
    pub fn torques(&self, x: &[Real]) -> Command {
        match &self.form {
            Form::Shared { fingers } => Command::Joints(vec![x.to_vec(); *fingers]),
            Form::PerFinger(joints) => {
                let mut out = Vec::with_capacity(joints.len());
                let mut at = 0;
                for &n in joints {
                    out.push(x[at..at + n].to_vec());
                    at += n;
                }
                Command::Joints(out)
            }
            Form::PerActuator => Command::Actuators(x.to_vec()),
        }
    }

    /// The free variables of `command` (the inverse of [`TorqueBounds::torques`]), or `None`
    /// when it is not of this form (another shape, or a shared command that differs between
    /// fingers).
    pub(crate) fn checked_free_of(&self, command: &Command) -> Option<Vec<Real>> {
        match (&self.form, command) {
            (Form::Shared { fingers }, Command::Joints(t)) => {
                let first = t.first()?;
                (t.len() == *fingers && first.len() == self.dim() && t.iter().all(|f| f == first))
                    .then(|| first.clone())
            }
            (Form::PerFinger(joints), Command::Joints(t)) => (t.len() == joints.len()
                && t.iter().zip(joints).all(|(f, &n)| f.len() == n))
            .then(|| t.concat()),
            (Form::PerActuator, Command::Actuators(x)) => (x.len() == self.dim()).then(|| x.clone()),
            _ => None,
        }
    }

    /// A gradient in actuator order (per joint finger by finger without coupling) folded onto
    /// the free variables (summed over fingers when shared).
    fn fold(&self, g: &[Real]) -> Vec<Real> {
        match &self.form {
            Form::Shared { .. } => {
                let n = self.dim();
                (0..n).map(|k| g.iter().skip(k).step_by(n).sum()).collect()
            }
            Form::PerFinger(_) | Form::PerActuator => g.to_vec(),
        }
    }

    /// The free variables of a command (its first finger's when shared).
    fn free_of(&self, torques: &Command) -> Vec<Real> {
        match (&self.form, torques) {
            (Form::Shared { .. }, Command::Joints(t)) => t.first().cloned().unwrap_or_default(),
            (Form::Shared { .. }, Command::Actuators(t)) => t.iter().copied().take(self.dim()).collect(),
            _ => torques.flat(),
        }
    }

    fn clamp(&self, x: &mut [Real]) {
        for ((v, lo), hi) in x.iter_mut().zip(&self.lo).zip(&self.hi) {
            *v = v.clamp(*lo, *hi);
        }
    }
}

/// Options of [`synthesize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SynthesisOptions {
    /// The seed of the starts (the search is deterministic given it).
    pub seed: u64,
    /// Random starts in the box (besides its centre).
    pub starts: usize,
    /// Starts refined by the local ascent (the best ones).
    pub refine: usize,
    /// Steps of each local ascent.
    pub iterations: usize,
    /// The solver.
    pub method: Method,
}

impl Default for SynthesisOptions {
    fn default() -> Self {
        Self {
            seed: 1,
            starts: 48,
            refine: 4,
            iterations: 40,
            method: Method::Auto,
        }
    }
}

/// The best command found.
#[derive(Clone, Debug, PartialEq)]
pub struct SynthesisBest {
    /// The command.
    pub torques: Command,
    /// The candidate pipe (index) that attains it.
    pub candidate: usize,
    /// Its margin report.
    pub margin: PipeMargin,
}

/// The result of a search.
#[derive(Clone, Debug, PartialEq)]
pub struct Synthesis {
    /// A stable (pipe, command) pair was found: its worst margin is positive and every sample
    /// has a verdict.
    pub stable: bool,
    /// The best pair found (`None` when no candidate had a verdict at every sample anywhere).
    pub best: Option<SynthesisBest>,
    /// Pipe-margin evaluations made.
    pub evaluations: usize,
    /// Wall-clock time of the search.
    pub elapsed: std::time::Duration,
}

/// Searches the bounds' box and the candidate pipes for the command with the largest worst
/// margin (module docs of [`crate::synthesis`]).
///
/// # Errors
/// Bounds whose command does not fit the candidates' hand.
pub fn synthesize(
    candidates: &[PreparedPipe],
    bounds: &TorqueBounds,
    opts: &SynthesisOptions,
) -> Result<Synthesis> {
    let t0 = std::time::Instant::now();
    let mut ws = MarginWorkspace::default();
    let mut evaluations = 0;
    let mut rng = crate::math::Xorshift::new(opts.seed.max(1).wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let centre: Vec<Real> = bounds
        .lo
        .iter()
        .zip(&bounds.hi)
        .map(|(a, b)| 0.5 * (a + b))
        .collect();
    let mut starts = vec![centre];
    for _ in 0..opts.starts {
        starts.push(
            bounds
                .lo
                .iter()
                .zip(&bounds.hi)
                .map(|(a, b)| a + (b - a) * rng.unit())
                .collect(),
        );
    }
    let mut scored: Vec<(Real, usize, Vec<Real>)> = Vec::new();
    let mut warm = None;
    for x in starts {
        let (b, e) = best_candidate(candidates, &bounds.torques(&x), opts.method, warm, &mut ws)?;
        evaluations += e;
        if let Some((c, m)) = b {
            warm = Some(c);
            scored.push((m, c, x));
        }
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut best: Option<(Real, usize, Vec<Real>)> = scored.first().cloned();
    for (m, c, x) in scored.into_iter().take(opts.refine) {
        let (m, x, e) = ascend(&candidates[c], bounds, x, m, opts, &mut ws)?;
        evaluations += e;
        if best.as_ref().is_none_or(|b| m > b.0) {
            best = Some((m, c, x));
        }
    }
    let best = match best {
        Some((_, c, x)) => {
            // The best candidate at the final command (the ascent kept its candidate fixed).
            let torques = bounds.torques(&x);
            let (b, e) = best_candidate(candidates, &torques, opts.method, Some(c), &mut ws)?;
            evaluations += e + 1;
            let cand = b.map_or(c, |b| b.0);
            let margin = candidates[cand].margin(&torques, opts.method, None, &mut ws)?;
            Some(SynthesisBest {
                torques,
                candidate: cand,
                margin,
            })
        }
        None => None,
    };
    Ok(Synthesis {
        stable: best.as_ref().is_some_and(|b| b.margin.stable()),
        best,
        evaluations,
        elapsed: t0.elapsed(),
    })
}

/// Projected subgradient ascent on one candidate's worst margin from `x` (margin `m`): the LP
/// duals of the active sample give the step direction; a step that does not improve is halved.
fn ascend(
    pipe: &PreparedPipe,
    bounds: &TorqueBounds,
    mut x: Vec<Real>,
    mut m: Real,
    opts: &SynthesisOptions,
    ws: &mut MarginWorkspace,
) -> Result<(Real, Vec<Real>, usize)> {
    let span = bounds
        .lo
        .iter()
        .zip(&bounds.hi)
        .map(|(a, b)| b - a)
        .fold(0.0, Real::max);
    let mut step = 0.1 * span;
    let mut evaluations = 0;
    for _ in 0..opts.iterations {
        if step < 1e-4 * span {
            break;
        }
        let torques = bounds.torques(&x);
        let Some((active, _)) = pipe.active(&torques, opts.method, ws)? else {
            break;
        };
        evaluations += 1;
        let Some(g) = pipe.gradient(active, &torques)? else {
            break;
        };
        let g = bounds.fold(&g);
        let norm = g.iter().map(|v| v * v).sum::<Real>().sqrt();
        if norm == 0.0 || !norm.is_finite() {
            break;
        }
        let mut y: Vec<Real> = x.iter().zip(&g).map(|(a, d)| a + step * d / norm).collect();
        bounds.clamp(&mut y);
        let trial = pipe.margin(&bounds.torques(&y), opts.method, None, ws)?;
        evaluations += 1;
        match trial.worst() {
            Some(v) if v > m => {
                m = v;
                x = y;
                step *= 1.5;
            }
            _ => step *= 0.5,
        }
    }
    Ok((m, x, evaluations))
}

/// Options of the pipe search of [`synthesize_pipe`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PipeSearchOptions {
    /// The first step of the axis position and of the radius (m).
    pub step: Real,
    /// The smallest step (m): the search stops below it.
    pub min_step: Real,
    /// The most pipes prepared.
    pub max_pipes: usize,
    /// The narrowest pipe tried (m): a pipe of radius 0 is a line, not a region the object
    /// stays in.
    pub min_radius: Real,
}

impl Default for PipeSearchOptions {
    fn default() -> Self {
        Self {
            step: 0.01,
            min_step: 0.001,
            max_pipes: 60,
            min_radius: 0.01,
        }
    }
}

/// Searches the pipe together with the command: [`synthesize`] over the candidates, then a
/// pattern search on the best pipe's axis position (the two directions normal to its axis) and
/// radius, each trial pipe prepared afresh and its command refined by the dual ascent. A move is
/// kept when it raises the worst margin; the step halves when no move does. Returns the search
/// (its `candidate` indexes the returned pipes: the candidates, then the trial pipes kept) and
/// those pipes.
///
/// # Errors
/// As [`synthesize`], or a trial pipe that cannot be sampled.
pub fn synthesize_pipe(
    scene: &crate::diagram::ValidScene,
    sampling: &crate::pipe::PipeSampling,
    mut candidates: Vec<PreparedPipe>,
    bounds: &TorqueBounds,
    opts: &SynthesisOptions,
    search: &PipeSearchOptions,
) -> Result<(Synthesis, Vec<PreparedPipe>)> {
    let t0 = std::time::Instant::now();
    let first = synthesize(&candidates, bounds, opts)?;
    let Some(best) = first.best.clone() else {
        return Ok((first, candidates));
    };
    let mut evaluations = first.evaluations;
    let mut ws = MarginWorkspace::default();
    let mut cand = best.candidate;
    let mut x_free: Vec<Real> = bounds.free_of(&best.torques);
    let mut m = best.margin.worst().unwrap_or(Real::NEG_INFINITY);
    let mut step = search.step;
    let mut prepared = 0;
    let (e1, e2) = {
        let (a, b) = crate::friction::tangent_basis(&candidates[cand].pipe().t);
        (a.into_inner(), b.into_inner())
    };
    while step >= search.min_step && prepared < search.max_pipes {
        let base = *candidates[cand].pipe();
        let moves = [
            (e1 * step, 0.0),
            (-e1 * step, 0.0),
            (e2 * step, 0.0),
            (-e2 * step, 0.0),
            (crate::math::Vector3::zeros(), step),
            (crate::math::Vector3::zeros(), -step),
        ];
        let mut improved = false;
        for (off, dr) in moves {
            if prepared >= search.max_pipes || base.radius + dr < search.min_radius {
                continue;
            }
            let pipe = crate::pipe::VirtualPipe {
                base: base.base + off,
                radius: base.radius + dr,
                ..base
            };
            let trial = PreparedPipe::new(scene, &pipe, sampling)?;
            prepared += 1;
            let start = trial.margin(&bounds.torques(&x_free), opts.method, None, &mut ws)?;
            evaluations += 1;
            let Some(v0) = start.worst() else { continue };
            let (v, y, e) = ascend(&trial, bounds, x_free.clone(), v0, opts, &mut ws)?;
            evaluations += e;
            if v > m {
                candidates.push(trial);
                (cand, m, x_free, improved) = (candidates.len() - 1, v, y, true);
                break;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    let torques = bounds.torques(&x_free);
    let margin = candidates[cand].margin(&torques, opts.method, None, &mut ws)?;
    evaluations += 1;
    Ok((
        Synthesis {
            stable: margin.stable(),
            best: Some(SynthesisBest {
                torques,
                candidate: cand,
                margin,
            }),
            evaluations,
            elapsed: t0.elapsed(),
        },
        candidates,
    ))
}
