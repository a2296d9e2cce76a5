//! Proven torque synthesis: branch and bound over boxes of commands, with an upper bound on the
//! best worst margin that holds for every command in the box, not only the sampled ones.
//!
//! **The bound.** At one sample `s` of a pipe and one orientation `k`, the margin is taken from
//! `v_sk(tau) = -h_k(d)` with `d = -sense e`, where `h_k(d) = d^T Mg + max { d^T W lambda :
//! B lambda = tau, lambda >= 0 }` is the value of a linear program (or an SOCP under the exact
//! cone) whose right-hand side is the command. The optimal value of a maximization is a concave
//! function of its right-hand side (`-inf` where the program is infeasible), so `v_sk` is convex
//! in `tau` (`+inf` where Phi is empty), and so is its composition with the linear map from the
//! box's free variables to the command (a shared command, per-actuator torques). A convex
//! function's maximum over a box is attained at a corner. The pipe's worst margin is
//! `M(tau) = min_sk v_sk(tau) - tol(tau) <= min_sk v_sk(tau)` (`tol >= 0` is the sign band), so
//! over a box `Q`
//!
//! ```text
//! max_{tau in Q} M(tau) <= min_sk max_{corners c of Q} v_sk(c).
//! ```
//!
//! Each corner value is taken with its own error bound added (`SIGN_REL * scale + gap`: the LP's
//! rounding at its scale, the certificate's or clarabel's duality gap), and a value without full
//! accuracy counts as `+inf`, so the bound holds for the computed numbers too. A pipe with a
//! sample outside U_G (for every command) has `M = -inf` on every box.
//!
//! **The search.** Every candidate pipe starts with the whole box. The open box with the largest
//! bound is split in two across its widest side; each corner is evaluated once (cached on a
//! dyadic grid) and gives both the bound's values and a command whose worst margin is a lower
//! bound on the optimum. The search stops when the largest open bound is within the tolerance of
//! the best margin found ([`ProvenSynthesis::proven`]), or at the box budget, reporting the gap
//! reached. "No command in the box makes any candidate stable" is proven exactly when
//! [`ProvenSynthesis::upper_bound`] is below zero.
//!
//! **Empty Phi.** A (sample, orientation) whose Phi is empty at every corner of a box is tried
//! for a Farkas certificate ([`Phi::hull_infeasible`]): when it holds, no command of the box has
//! an equilibrium there and the box is closed. A box that the boundary of a sample's equilibrium
//! region crosses (some corners with an empty Phi, some without) gets no finite bound from that
//! sample; if every sample's bound stays infinite this way down to the finest boxes, the result
//! says so: [`ProvenSynthesis::proven`] is false and the upper bound is `+inf`.
//!
//! [`Phi::hull_infeasible`]: crate::wrench::Phi::hull_infeasible

use super::{MarginWorkspace, PipeMargin, PreparedPipe, SynthesisBest, TorqueBounds};
use crate::error::{check_finite, check_size, Error, Result, Subject};
use crate::math::Real;
use crate::wrench::Method;
use std::collections::{BinaryHeap, HashMap};

/// How many (sample, orientation) pairs empty at every corner of a box are tried for a proof
/// that the box holds no equilibrium for them.
const FARKAS_TRIES: usize = 3;

/// The finest subdivision: a box side is the box's range over `2^MAX_LEVEL` at the smallest.
const MAX_LEVEL: u32 = 40;

/// Options of [`prove_synthesis`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProofOptions {
    /// The gap between the proven upper bound and the best margin found at which the search
    /// stops (N; default `1e-3`).
    pub tolerance: Real,
    /// The largest number of boxes split before the search stops unproven (default 200 000).
    pub max_boxes: usize,
    /// The solver.
    pub method: Method,
}

impl Default for ProofOptions {
    fn default() -> Self {
        Self {
            tolerance: 1e-3,
            max_boxes: 200_000,
            method: Method::Auto,
        }
    }
}

/// The result of [`prove_synthesis`].
#[derive(Clone, Debug, PartialEq)]
pub struct ProvenSynthesis {
    /// The best (pipe, command) pair found (the incumbent's, when none of the evaluated corners
    /// beat it); `None` when no candidate had a margin at any command evaluated.
    pub best: Option<SynthesisBest>,
    /// The best worst margin found (`-inf` without one).
    pub lower_bound: Real,
    /// A proven upper bound on the best worst margin of any candidate at any command of the box
    /// (`-inf` when every candidate has a sample outside U_G).
    pub upper_bound: Real,
    /// The gap closed: `upper_bound - lower_bound <= tolerance`, or both infinite below.
    pub proven: bool,
    /// The tolerance asked for ([`ProofOptions::tolerance`]).
    pub tolerance: Real,
    /// Per candidate, its proven upper bound over the box.
    pub candidate_upper: Vec<Real>,
    /// Boxes split.
    pub boxes: usize,
    /// Corner evaluations (one pipe margin each).
    pub evaluations: usize,
    /// Wall-clock time.
    pub elapsed: std::time::Duration,
}

impl ProvenSynthesis {
    /// True when it is proven that no command in the box makes any candidate pipe stable (at
    /// its samples): the upper bound is below zero.
    #[must_use]
    pub fn none_stable(&self) -> bool {
        self.upper_bound < 0.0
    }

    /// `upper_bound - lower_bound` (`0` when both are `-inf`).
    #[must_use]
    pub fn gap(&self) -> Real {
        if self.upper_bound == Real::NEG_INFINITY {
            0.0
        } else {
            self.upper_bound - self.lower_bound
        }
    }
}

/// One corner of a candidate's boxes: the upper values of every (sample, orientation).
struct Corner {
    values: Vec<Real>,
}

/// An open box of one candidate: integer corners on the dyadic grid (`0 ..= 2^MAX_LEVEL` per
/// free variable) and its bound.
struct Node {
    bound: Real,
    candidate: usize,
    lo: Vec<u64>,
    hi: Vec<u64>,
}

impl PartialEq for Node {
    fn eq(&self, other: &Self) -> bool {
        self.bound.total_cmp(&other.bound).is_eq()
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Node {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.bound.total_cmp(&other.bound)
    }
}

/// The evaluation state of the search: per candidate its corner cache.
struct Search<'a> {
    candidates: &'a [PreparedPipe],
    bounds: &'a TorqueBounds,
    method: Method,
    corners: Vec<HashMap<Vec<u64>, Corner>>,
    /// Per candidate, the (sample, orientation) of each corner value.
    pairs: Vec<Vec<(usize, usize)>>,
    ws: MarginWorkspace,
    evaluations: usize,
    best: Option<(Real, usize, Vec<u64>)>,
    /// Per free variable, whether any candidate's Phi reads it (a held actuator's is not read:
    /// it is no dimension of the boxes).
    active: Vec<bool>,
}

impl<'a> Search<'a> {
    fn new(candidates: &'a [PreparedPipe], bounds: &'a TorqueBounds, method: Method) -> Self {
        Self {
            candidates,
            bounds,
            method,
            corners: (0..candidates.len()).map(|_| HashMap::new()).collect(),
            pairs: candidates
                .iter()
                .map(|p| {
                    p.samples
                        .iter()
                        .enumerate()
                        .filter_map(|(s, x)| x.phis.as_ref().ok().map(|ph| (s, ph.len())))
                        .flat_map(|(s, n)| (0..n).map(move |k| (s, k)))
                        .collect()
                })
                .collect(),
            ws: MarginWorkspace::default(),
            evaluations: 0,
            best: None,
            active: active_variables(candidates, bounds),
        }
    }
}

/// Per free variable of `bounds`, whether some candidate's Phi command changes with it: the
/// command's entries are a selection of the variables, so one change from the lower to the
/// upper bound (or to `lower + 1` on a flat side) tells.
fn active_variables(candidates: &[PreparedPipe], bounds: &TorqueBounds) -> Vec<bool> {
    let lo = bounds.lower();
    let base = bounds.torques(lo);
    (0..bounds.dim())
        .map(|k| {
            let mut x = lo.to_vec();
            x[k] = if bounds.upper()[k] > lo[k] {
                bounds.upper()[k]
            } else {
                lo[k] + 1.0
            };
            let moved = bounds.torques(&x);
            candidates
                .iter()
                .any(|c| c.phi_command(&base) != c.phi_command(&moved))
        })
        .collect()
}

impl Search<'_> {
    /// The free variables at integer corner `at`.
    fn point(&self, at: &[u64]) -> Vec<Real> {
        let full = (1u64 << MAX_LEVEL) as Real;
        at.iter()
            .zip(self.bounds.lower().iter().zip(self.bounds.upper()))
            .map(|(&i, (lo, hi))| {
                if i == 1 << MAX_LEVEL {
                    *hi
                } else {
                    lo + (hi - lo) * (i as Real / full)
                }
            })
            .collect()
    }

    /// Candidate `c` at corner `at`: its (sample, orientation) values and its worst margin.
    fn evaluate(&self, c: usize, at: &[u64], ws: &mut MarginWorkspace) -> Result<(Vec<Real>, Option<Real>)> {
        let command = self.bounds.torques(&self.point(at));
        let mut values = Vec::new();
        let m: PipeMargin =
            self.candidates[c].margin_and_values(&command, self.method, None, ws, Some(&mut values))?;
        Ok((values, m.worst()))
    }

    /// Records an evaluated corner (in the order given: the best margin's ties go to the
    /// first, whatever the thread count).
    fn record(&mut self, c: usize, at: Vec<u64>, (values, worst): (Vec<Real>, Option<Real>)) {
        self.evaluations += 1;
        if let Some(w) = worst {
            if self.best.as_ref().is_none_or(|b| w > b.0) {
                self.best = Some((w, c, at.clone()));
            }
        }
        self.corners[c].insert(at, Corner { values });
    }

    /// Evaluates the corners `todo` (candidate, corner) not cached yet, in parallel with the
    /// `parallel` feature, and records them in order.
    fn prefetch(&mut self, todo: Vec<(usize, Vec<u64>)>) -> Result<()> {
        let mut missing: Vec<(usize, Vec<u64>)> = Vec::with_capacity(todo.len());
        for (c, at) in todo {
            if !self.corners[c].contains_key(&at) && !missing.contains(&(c, at.clone())) {
                missing.push((c, at));
            }
        }
        #[cfg(feature = "parallel")]
        let done: Vec<Result<(Vec<Real>, Option<Real>)>> = {
            use rayon::prelude::*;
            let this = &*self;
            missing
                .par_iter()
                .map_init(MarginWorkspace::default, |ws, (c, at)| this.evaluate(*c, at, ws))
                .collect()
        };
        #[cfg(not(feature = "parallel"))]
        let done: Vec<Result<(Vec<Real>, Option<Real>)>> = {
            let mut ws = std::mem::take(&mut self.ws);
            let d = missing
                .iter()
                .map(|(c, at)| self.evaluate(*c, at, &mut ws))
                .collect();
            self.ws = ws;
            d
        };
        for ((c, at), r) in missing.into_iter().zip(done) {
            self.record(c, at, r?);
        }
        Ok(())
    }

    /// The bound of candidate `c` on the box `[lo, hi]`: the minimum over (sample, orientation)
    /// of the maximum over the box's corners (module docs).
    fn bound(&mut self, c: usize, lo: &[u64], hi: &[u64]) -> Result<Real> {
        let corners = corners_of(lo, hi);
        self.prefetch(corners.iter().map(|at| (c, at.clone())).collect())?;
        let cache = &self.corners[c];
        let first = &cache[&corners[0]].values;
        let mut bound = Real::INFINITY;
        let mut empty_everywhere = Vec::new();
        for j in 0..first.len() {
            // A NaN value is unknown: it makes the maximum `+inf` (never dropped by `max`).
            let top = corners
                .iter()
                .map(|at| cache[at].values[j])
                .fold(Real::NEG_INFINITY, |m, v| {
                    if v.is_nan() {
                        Real::INFINITY
                    } else {
                        m.max(v)
                    }
                });
            bound = bound.min(top);
            if corners.iter().all(|at| cache[at].values[j] == Real::INFINITY) {
                empty_everywhere.push(j);
            }
        }
        // A pair whose Phi is empty at every corner may be empty on the whole box: then no
        // command there has an equilibrium at that sample, and the box holds no stable command.
        if bound > Real::NEG_INFINITY {
            let commands: Vec<_> = corners
                .iter()
                .map(|at| {
                    self.candidates[c]
                        .phi_command(&self.bounds.torques(&self.point(at)))
                        .into_owned()
                })
                .collect();
            for &j in empty_everywhere.iter().take(FARKAS_TRIES) {
                let (s, k) = self.pairs[c][j];
                let Ok(phis) = &self.candidates[c].samples[s].phis else {
                    continue;
                };
                if phis[k].hull_infeasible(&commands)? {
                    return Ok(Real::NEG_INFINITY);
                }
            }
        }
        Ok(bound)
    }
}

/// The open boxes, and what the closed ones leave of the upper bound.
struct Frontier {
    heap: BinaryHeap<Node>,
    /// The largest bound of a box closed because it could not beat the best margin (or could
    /// not be split further): the final upper bound is at least it.
    closed: Real,
    /// The largest open bound when the search stopped.
    open_top: Real,
    boxes: usize,
}

impl Search<'_> {
    /// The upper integer corner of the root box: the full grid on active variables, the lower
    /// bound (a flat side) on the others.
    fn root_hi(&self) -> Vec<u64> {
        self.active
            .iter()
            .map(|&a| if a { 1u64 << MAX_LEVEL } else { 0 })
            .collect()
    }

    /// The best margin found so far, the incumbent's included.
    fn lower(&self, seed: Real) -> Real {
        self.best.as_ref().map_or(seed, |b| b.0.max(seed))
    }

    /// Every candidate's whole box, bounded (a candidate with a sample outside U_G has no box:
    /// its margin is `-inf` at every command), and the candidates' root bounds.
    fn roots(&mut self) -> Result<(Frontier, Vec<Real>)> {
        let n = self.bounds.dim();
        let mut frontier = Frontier {
            heap: BinaryHeap::new(),
            closed: Real::NEG_INFINITY,
            open_top: Real::NEG_INFINITY,
            boxes: 0,
        };
        let mut upper = vec![Real::NEG_INFINITY; self.candidates.len()];
        let inside: Vec<bool> = self
            .candidates
            .iter()
            .map(|p| p.samples.iter().all(|s| s.phis.is_ok()))
            .collect();
        // Every root corner at once (in parallel), then each candidate's bound from the cache.
        let (lo, hi) = (vec![0; n], self.root_hi());
        let roots = corners_of(&lo, &hi);
        self.prefetch(
            (0..self.candidates.len())
                .filter(|&c| inside[c])
                .flat_map(|c| roots.iter().map(move |at| (c, at.clone())))
                .collect(),
        )?;
        for (c, u) in upper.iter_mut().enumerate() {
            if !inside[c] {
                continue;
            }
            let (lo, hi) = (vec![0; n], self.root_hi());
            let bound = self.bound(c, &lo, &hi)?;
            *u = bound;
            frontier.heap.push(Node {
                bound,
                candidate: c,
                lo,
                hi,
            });
        }
        Ok((frontier, upper))
    }

    /// Splits the open box with the largest bound until it is within the tolerance of the best
    /// margin (then every open box is) or the budget is spent.
    fn branch(&mut self, f: &mut Frontier, opts: &ProofOptions, seed: Real) -> Result<()> {
        while let Some(node) = f.heap.pop() {
            if node.bound <= self.lower(seed) + opts.tolerance || f.boxes >= opts.max_boxes {
                f.open_top = node.bound;
                return Ok(());
            }
            let Some(k) = widest(&node, self.bounds) else {
                f.closed = f.closed.max(node.bound);
                continue;
            };
            f.boxes += 1;
            let mid = (node.lo[k] + node.hi[k]) / 2;
            for (lo, hi) in [
                (node.lo.clone(), with(&node.hi, k, mid)),
                (with(&node.lo, k, mid), node.hi.clone()),
            ] {
                let bound = self.bound(node.candidate, &lo, &hi)?.min(node.bound);
                if bound <= self.lower(seed) {
                    f.closed = f.closed.max(bound);
                    continue;
                }
                f.heap.push(Node {
                    bound,
                    candidate: node.candidate,
                    lo,
                    hi,
                });
            }
        }
        Ok(())
    }

    /// The better of the best corner and the (re-evaluated) incumbent, its margin recomputed at
    /// its command.
    fn final_best(&mut self, incumbent: Option<&SynthesisBest>) -> Result<Option<SynthesisBest>> {
        let beats = |w: Real| incumbent.and_then(|b| b.margin.worst()).is_none_or(|m| w > m);
        match self.best.clone() {
            Some((w, c, at)) if beats(w) => {
                let torques = self.bounds.torques(&self.point(&at));
                let margin = self.candidates[c].margin(&torques, self.method, None, &mut self.ws)?;
                Ok(Some(SynthesisBest {
                    torques,
                    candidate: c,
                    margin,
                }))
            }
            _ => Ok(incumbent.cloned()),
        }
    }
}

/// The incumbent re-evaluated: its candidate index in range, its command of the bounds' form
/// and inside their box, and its margin recomputed at that command (the given margin is not
/// used: a lower bound rests only on what this search computed).
///
/// # Errors
/// [`Error::OutOfRange`] for an index past the candidates or a command outside the box,
/// [`Error::DimensionMismatch`] for a command not of the bounds' form, and the margin's errors.
fn checked_incumbent(search: &mut Search<'_>, incumbent: &SynthesisBest) -> Result<SynthesisBest> {
    if incumbent.candidate >= search.candidates.len() {
        return Err(Error::OutOfRange {
            what: Subject::Named("incumbent candidate index"),
            value: incumbent.candidate as Real,
            range: "< the number of candidate pipes",
        });
    }
    let x = search
        .bounds
        .checked_free_of(&incumbent.torques)
        .ok_or(Error::DimensionMismatch {
            what: Subject::Named("incumbent command (the torque bounds' form)"),
            expected: search.bounds.dim(),
            got: incumbent.torques.flat().len(),
        })?;
    check_finite(Subject::Named("incumbent command"), &x)?;
    let (lo, hi) = (search.bounds.lower(), search.bounds.upper());
    if let Some(k) = (0..x.len()).find(|&k| search.active[k] && !(lo[k] <= x[k] && x[k] <= hi[k])) {
        return Err(Error::OutOfRange {
            what: Subject::Named("incumbent command (outside the torque bounds)"),
            value: x[k],
            range: "within the torque bounds",
        });
    }
    let margin = search.candidates[incumbent.candidate].margin(
        &incumbent.torques,
        search.method,
        None,
        &mut search.ws,
    )?;
    Ok(SynthesisBest {
        torques: incumbent.torques.clone(),
        candidate: incumbent.candidate,
        margin,
    })
}

/// Checks the options: a finite, non-negative tolerance and a budget of at least one box.
fn check_options(opts: &ProofOptions) -> Result<()> {
    check_finite(Subject::Named("proof tolerance"), &[opts.tolerance])?;
    if opts.tolerance < 0.0 || opts.max_boxes == 0 {
        return Err(Error::OutOfRange {
            what: Subject::Named("proof options"),
            value: if opts.tolerance < 0.0 { opts.tolerance } else { 0.0 },
            range: "tolerance >= 0, max_boxes >= 1",
        });
    }
    Ok(())
}

/// Branch and bound over the box of `bounds` for the command and candidate pipe with the
/// largest worst margin, with a proven upper bound (module docs). `incumbent` (for example the
/// result of [`super::synthesize`]) seeds the best margin found, so boxes that cannot beat it
/// are closed early; it is checked and its margin recomputed at its command (the margin it
/// carries is not trusted).
///
/// The boxes' dimensions are the free variables that some candidate reads (a held
/// actuator's is none), at most [`crate::error::limits::MAX_PROOF_DIM`] of them: a box has
/// `2^n` corners.
///
/// # Errors
/// A non-finite or negative tolerance, a zero box budget, bounds whose command does not fit
/// the candidates' hand, more than `MAX_PROOF_DIM` active variables ([`Error::TooLarge`]), an
/// incumbent whose index is past the candidates or whose command is not in the box.
pub fn prove_synthesis(
    candidates: &[PreparedPipe],
    bounds: &TorqueBounds,
    opts: &ProofOptions,
    incumbent: Option<&SynthesisBest>,
) -> Result<ProvenSynthesis> {
    let t0 = std::time::Instant::now();
    check_options(opts)?;
    let mut search = Search::new(candidates, bounds, opts.method);
    let active = search.active.iter().filter(|&&a| a).count();
    check_size(
        Subject::Named("active torque variables of a synthesis proof"),
        active as u64,
        crate::error::limits::MAX_PROOF_DIM as u64,
    )?;
    let incumbent = incumbent.map(|b| checked_incumbent(&mut search, b)).transpose()?;
    let incumbent = incumbent.as_ref();
    let seed = incumbent
        .and_then(|b| b.margin.worst())
        .unwrap_or(Real::NEG_INFINITY);
    let (mut frontier, mut candidate_upper) = search.roots()?;
    search.branch(&mut frontier, opts, seed)?;
    let lb = search.lower(seed);
    let upper = frontier.open_top.max(frontier.closed).max(lb);
    // Each candidate's root bound, tightened to the global one (both hold for it).
    for u in &mut candidate_upper {
        *u = u.min(upper);
    }
    let best = search.final_best(incumbent)?;
    Ok(ProvenSynthesis {
        best,
        lower_bound: lb,
        upper_bound: upper,
        proven: upper - lb <= opts.tolerance || upper == Real::NEG_INFINITY,
        tolerance: opts.tolerance,
        candidate_upper,
        boxes: frontier.boxes,
        evaluations: search.evaluations,
        elapsed: t0.elapsed(),
    })
}

/// The `2^m` corners of the box `[lo, hi]` with `m` sides of positive width (at most
/// `MAX_PROOF_DIM`, checked before the search), in mask order over those sides.
fn corners_of(lo: &[u64], hi: &[u64]) -> Vec<Vec<u64>> {
    let wide: Vec<usize> = (0..lo.len()).filter(|&k| hi[k] > lo[k]).collect();
    debug_assert!(wide.len() <= crate::error::limits::MAX_PROOF_DIM);
    (0..1usize << wide.len())
        .map(|mask| {
            let mut at = lo.to_vec();
            for (bit, &k) in wide.iter().enumerate() {
                if mask >> bit & 1 == 1 {
                    at[k] = hi[k];
                }
            }
            at
        })
        .collect()
}

/// `v` with entry `k` set to `x`.
fn with(v: &[u64], k: usize, x: u64) -> Vec<u64> {
    let mut w = v.to_vec();
    w[k] = x;
    w
}

/// The side to split: the widest in torque units among those that can still be halved.
fn widest(node: &Node, bounds: &TorqueBounds) -> Option<usize> {
    let full = (1u64 << MAX_LEVEL) as Real;
    (0..node.lo.len())
        .filter(|&k| node.hi[k] - node.lo[k] >= 2)
        .max_by(|&a, &b| {
            let w = |k: usize| {
                (bounds.upper()[k] - bounds.lower()[k]) * ((node.hi[k] - node.lo[k]) as Real / full)
            };
            w(a).total_cmp(&w(b))
        })
}
