//! Theorem 1 (paper 3.4): the sliding test over a set of object orientations.
//!
//! For a direction `e` and the wrench sets `Phi_k` of orientations `k` at one centre of
//! gravity, let `f_e = e^T f_o`, `{f_e^min}^min = min_k min_{Phi_k} f_e` and
//! `{f_e^max}^max = max_k max_{Phi_k} f_e`. (i) If their product is positive, the object is
//! guaranteed to slide toward `sgn({f_e^min}^min) e`; (ii) otherwise its motion along `e` is not
//! determined.
//!
//! **Sign tolerance.** The crate decides (i) with an explicit band: an arrow toward `+e` only
//! when `{f_e^min}^min > tol`, toward `-e` only when `{f_e^max}^max < -tol`, and undetermined
//! inside the band, with `tol = SIGN_REL * scale`. The scale is the largest
//! [`SupportOutcome::Bounded::scale`] behind the two values over the orientations (the sum of
//! the magnitudes of the LP terms they add up), so the test is invariant under a change of
//! units and LP rounding never becomes an arrow.
//!
//! **Accuracy.** A verdict rests only on full-accuracy outcomes, and each value counts with its
//! own error bound ([`SupportOutcome::Bounded::gap`], proven on every solver path, floating-point
//! error included): the band is widened by the largest gap behind the direction's two
//! values, so an arrow's value clears the band by more than its error. A reduced-accuracy
//! outcome at any orientation (clarabel's `AlmostSolved`, `AlmostPrimalInfeasible`,
//! `AlmostDualInfeasible`) or an unproven optimum ([`Accuracy::Unproven`]) makes the
//! direction
//! [`SlidingOutcome::Undetermined`], never an arrow, an empty Phi or an unbounded side.
//!
//! One accumulator, [`Theorem1`], computes this everywhere (the diagrams, the pipes, and
//! [`sliding_test`]), fed one Phi at a time, so an orientation set need not sit in memory.

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::{try_unit, Real, UnitVector3, Vector3, Wrench};
use crate::wrench::{Accuracy, LpWorkspace, Method, Phi, SolverTrouble, SupportOutcome};

/// The relative sign tolerance of Theorem 1 (see the module docs): `1e-9`, above the rounding
/// of both solvers (the simplex's pivots at `1e-11` relative, clarabel's gap at `1e-10`).
pub const SIGN_REL: Real = 1e-9;

/// Which way along a direction: of a guaranteed slide, of an unbounded side of Phi, of a goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sense {
    /// Toward `+e`.
    Positive,
    /// Toward `-e`.
    Negative,
}

impl Sense {
    /// `+1` or `-1`.
    #[must_use]
    pub fn sign(self) -> Real {
        match self {
            Sense::Positive => 1.0,
            Sense::Negative => -1.0,
        }
    }
}

/// Theorem 1's verdict for one direction, with the values it rests on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingVerdict {
    /// `{f_e^min}^min`.
    pub min_min: Real,
    /// `{f_e^max}^max`.
    pub max_max: Real,
    /// The sign tolerance the verdict used: the band `SIGN_REL * scale` plus the largest error
    /// bound of the values behind it (module docs).
    pub tolerance: Real,
    /// `Some(sense)` in case (i): sliding toward `sense` is guaranteed; `None` in case (ii).
    pub slides: Option<Sense>,
}

impl SlidingVerdict {
    /// Theorem 1 on the two values with the sign tolerance `tolerance` (`>= 0`): an arrow toward
    /// `+e` when `min_min > tolerance`, toward `-e` when `max_max < -tolerance`.
    #[must_use]
    pub fn from_values(min_min: Real, max_max: Real, tolerance: Real) -> Self {
        let slides = if min_min > tolerance {
            Some(Sense::Positive)
        } else if max_max < -tolerance {
            Some(Sense::Negative)
        } else {
            None
        };
        Self {
            min_min,
            max_max,
            tolerance,
            slides,
        }
    }

    /// How far the direction's force is from the sign band toward `sense`: `min_min - tol` for
    /// [`Sense::Positive`], `-max_max - tol` for [`Sense::Negative`]; positive exactly when
    /// sliding toward `sense` is guaranteed.
    #[must_use]
    pub fn margin(&self, sense: Sense) -> Real {
        match sense {
            Sense::Positive => self.min_min - self.tolerance,
            Sense::Negative => -self.max_max - self.tolerance,
        }
    }
}

/// The outcome of Theorem 1 for one direction.
#[derive(Clone, Debug, PartialEq)]
pub enum SlidingOutcome {
    /// Every orientation's Phi was non-empty and bounded along `e`.
    Verdict(SlidingVerdict),
    /// The orientation set was empty: there is nothing to test.
    NoOrientations,
    /// Phi of this orientation is empty: the torque command cannot be held there.
    Infeasible {
        /// Index in the orientation set.
        orientation: usize,
    },
    /// Phi of this orientation is unbounded along `e`, toward `side`.
    Unbounded {
        /// Index in the orientation set.
        orientation: usize,
        /// `Positive` when `f_e` is unbounded above, `Negative` when unbounded below.
        side: Sense,
    },
    /// No verdict rests on this orientation's values: a solver answered only at reduced
    /// accuracy, called Phi empty without a proof, or gave a non-finite value.
    Undetermined {
        /// Index in the orientation set.
        orientation: usize,
        /// Why.
        reason: UndeterminedReason,
    },
    /// A solver gave no verdict for this orientation.
    SolverTrouble {
        /// Index in the orientation set.
        orientation: usize,
        /// What went wrong.
        trouble: SolverTrouble,
    },
}

/// Why a direction (a cell, a sample) has no verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UndeterminedReason {
    /// A support value came back at reduced accuracy (clarabel's `AlmostSolved` or
    /// `AlmostDualInfeasible`, or an exact-cone certificate that did not close).
    ReducedAccuracy,
    /// Phi was found empty without a proof: a phase 1 whose residual says so with no Farkas
    /// certificate, or clarabel's `AlmostPrimalInfeasible`.
    UncertifiedInfeasible,
    /// A support value, its scale or its error bound came out non-finite.
    NonFinite,
    /// An optimum's floating-point error could not be bounded (simplex, exact-cone certificate
    /// or clarabel: [`crate::wrench::Accuracy::Unproven`]).
    UnprovenBound,
}

impl UndeterminedReason {
    /// `"reduced_accuracy"`, `"uncertified_infeasible"`, `"non_finite"` or `"unproven_bound"`
    /// (the JSON's `reason` of an undetermined cell).
    #[must_use]
    pub fn code(self) -> &'static str {
        match self {
            UndeterminedReason::ReducedAccuracy => "reduced_accuracy",
            UndeterminedReason::UncertifiedInfeasible => "uncertified_infeasible",
            UndeterminedReason::NonFinite => "non_finite",
            UndeterminedReason::UnprovenBound => "unproven_bound",
        }
    }
}

impl std::fmt::Display for UndeterminedReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.code())
    }
}

impl SlidingOutcome {
    /// The verdict, when there is one.
    #[must_use]
    pub fn verdict(&self) -> Option<&SlidingVerdict> {
        match self {
            SlidingOutcome::Verdict(v) => Some(v),
            _ => None,
        }
    }

    /// The orientation a failure comes from, `None` for a verdict or an empty set.
    #[must_use]
    pub fn orientation(&self) -> Option<usize> {
        match self {
            SlidingOutcome::Infeasible { orientation }
            | SlidingOutcome::Undetermined { orientation, .. }
            | SlidingOutcome::Unbounded { orientation, .. }
            | SlidingOutcome::SolverTrouble { orientation, .. } => Some(*orientation),
            SlidingOutcome::Verdict(_) | SlidingOutcome::NoOrientations => None,
        }
    }
}

/// Theorem 1's accumulator: the min and max of `e^T f_o` over the orientations added so far,
/// for several directions at once, and per direction the first orientation that fails
/// (empty Phi, Phi unbounded along `e`, solver trouble). Later orientations cannot undo a
/// failure.
///
/// # Example
/// ```
/// use forceflow::friction::FrictionModel;
/// use forceflow::grasp::GraspState;
/// use forceflow::math::{Point3, Vector3};
/// use forceflow::sliding::{Sense, Theorem1};
/// use forceflow::wrench::{Method, Phi};
/// // No contacts: Phi = {Mg}, so the object falls along -z.
/// let state = GraspState {
///     actuators: vec![],
///     at_limit: vec![],
///     taut_tendons: vec![],
///     torque_tolerance: vec![],
///     fingers: vec![], palm: vec![], friction: FrictionModel::inscribed(0.2, 8).unwrap(),
///     weight: Vector3::new(0.0, 0.0, -1.0), center_of_gravity: Point3::origin(),
/// };
/// let mut t1 = Theorem1::new(&[Vector3::z_axis()]);
/// t1.add(&Phi::new(&state).unwrap(), Method::Auto);
/// assert_eq!(t1.outcome(0).verdict().unwrap().slides, Some(Sense::Negative));
/// ```
#[derive(Clone, Debug, Default)]
pub struct Theorem1 {
    /// `-e, +e` (force part) per direction.
    dirs: Vec<Wrench>,
    lo: Vec<Real>,
    hi: Vec<Real>,
    scale: Vec<Real>,
    gap: Vec<Real>,
    failure: Vec<Option<SlidingOutcome>>,
    orientations: usize,
    supports: Vec<SupportOutcome>,
    lp: LpWorkspace,
}

impl Theorem1 {
    /// An accumulator for `directions`, with no orientation yet.
    #[must_use]
    pub fn new(directions: &[UnitVector3]) -> Self {
        let mut t = Self::default();
        t.reset(directions.iter().map(|e| e.into_inner()));
        t
    }

    /// Starts over with `directions` (unit vectors), keeping the storage: an accumulator
    /// reused across many grasps allocates nothing once its buffers have grown.
    pub fn reset(&mut self, directions: impl Iterator<Item = Vector3>) {
        self.dirs.clear();
        for e in directions {
            let d = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
            self.dirs.push(-d);
            self.dirs.push(d);
        }
        let n = self.dirs.len() / 2;
        self.lo.clear();
        self.lo.resize(n, Real::INFINITY);
        self.hi.clear();
        self.hi.resize(n, Real::NEG_INFINITY);
        self.scale.clear();
        self.scale.resize(n, 0.0);
        self.gap.clear();
        self.gap.resize(n, 0.0);
        self.failure.clear();
        self.failure.resize(n, None);
        self.orientations = 0;
    }

    /// Number of directions.
    #[must_use]
    pub fn directions(&self) -> usize {
        self.lo.len()
    }

    /// Number of orientations added so far.
    #[must_use]
    pub fn orientations(&self) -> usize {
        self.orientations
    }

    /// Adds the next orientation's Phi.
    pub fn add(&mut self, phi: &Phi, method: Method) {
        let mut supports = std::mem::take(&mut self.supports);
        phi.support_batch(&self.dirs, method, &mut self.lp, &mut supports);
        self.add_supports(&supports);
        self.supports = supports;
    }

    /// [`Theorem1::add`], returning this orientation's support values (in the order
    /// [`Theorem1::add_supports`] takes them) and the accumulator's directions.
    pub(crate) fn add_and_show(&mut self, phi: &Phi, method: Method) -> (&[Wrench], &[SupportOutcome]) {
        self.add(phi, method);
        (&self.dirs, &self.supports)
    }

    /// Adds the next orientation from its support values in the accumulator's directions, in
    /// the order `h(-e_0), h(+e_0), h(-e_1), ...` (what [`Phi::support_batch`] returns for
    /// them).
    ///
    /// # Panics
    /// If `supports` does not hold two values per direction (a programmer error).
    pub fn add_supports(&mut self, supports: &[SupportOutcome]) {
        assert_eq!(
            supports.len(),
            self.dirs.len(),
            "two support values per direction"
        );
        let k = self.orientations;
        self.orientations += 1;
        for (j, pair) in supports.chunks_exact(2).enumerate() {
            for (side, s) in pair.iter().enumerate() {
                let fail = match s {
                    SupportOutcome::AlmostInfeasible => SlidingOutcome::Undetermined {
                        orientation: k,
                        reason: UndeterminedReason::UncertifiedInfeasible,
                    },
                    SupportOutcome::Bounded {
                        accuracy: Accuracy::Unproven,
                        ..
                    }
                    | SupportOutcome::Unbounded {
                        accuracy: Accuracy::Unproven,
                        ..
                    } => SlidingOutcome::Undetermined {
                        orientation: k,
                        reason: UndeterminedReason::UnprovenBound,
                    },
                    _ if !s.is_full_accuracy() && !matches!(s, SupportOutcome::SolverTrouble(_)) => {
                        SlidingOutcome::Undetermined {
                            orientation: k,
                            reason: UndeterminedReason::ReducedAccuracy,
                        }
                    }
                    // A non-finite value, scale or gap is no support value: min/max would
                    // drop a NaN and a verdict would rest on the other orientations alone.
                    SupportOutcome::Bounded {
                        value, scale, gap, ..
                    } if !(value.is_finite() && scale.is_finite() && gap.is_finite() && *gap >= 0.0) => {
                        SlidingOutcome::Undetermined {
                            orientation: k,
                            reason: UndeterminedReason::NonFinite,
                        }
                    }
                    SupportOutcome::Bounded {
                        value, scale, gap, ..
                    } => {
                        if side == 0 {
                            self.lo[j] = self.lo[j].min(-value);
                        } else {
                            self.hi[j] = self.hi[j].max(*value);
                        }
                        self.scale[j] = self.scale[j].max(*scale);
                        self.gap[j] = self.gap[j].max(*gap);
                        continue;
                    }
                    SupportOutcome::Unbounded { .. } => SlidingOutcome::Unbounded {
                        orientation: k,
                        side: if side == 1 {
                            Sense::Positive
                        } else {
                            Sense::Negative
                        },
                    },
                    SupportOutcome::Infeasible => SlidingOutcome::Infeasible { orientation: k },
                    SupportOutcome::SolverTrouble(t) => SlidingOutcome::SolverTrouble {
                        orientation: k,
                        trouble: t.clone(),
                    },
                };
                self.failure[j].get_or_insert(fail);
            }
        }
    }

    /// The first failure over all directions: the one of the earliest orientation, and among
    /// those the first direction's.
    #[must_use]
    pub fn first_failure(&self) -> Option<&SlidingOutcome> {
        self.failure
            .iter()
            .flatten()
            .min_by_key(|f| f.orientation().unwrap_or(usize::MAX))
    }

    /// Theorem 1 for direction `j` over the orientations added so far.
    ///
    /// # Panics
    /// If `j >= self.directions()`.
    #[must_use]
    pub fn outcome(&self, j: usize) -> SlidingOutcome {
        if let Some(f) = &self.failure[j] {
            return f.clone();
        }
        if self.orientations == 0 {
            return SlidingOutcome::NoOrientations;
        }
        SlidingOutcome::Verdict(self.verdict_unchecked(j))
    }

    /// The verdict of direction `j` from the values so far (meaningful only without failure).
    pub(crate) fn verdict_unchecked(&self, j: usize) -> SlidingVerdict {
        SlidingVerdict::from_values(self.lo[j], self.hi[j], SIGN_REL * self.scale[j] + self.gap[j])
    }

    /// Theorem 1 for every direction, in order.
    #[must_use]
    pub fn outcomes(&self) -> Vec<SlidingOutcome> {
        (0..self.directions()).map(|j| self.outcome(j)).collect()
    }
}

/// Theorem 1 for several directions at once over the orientation set `phis` (a
/// [`Theorem1`] accumulator fed each Phi in turn).
///
/// # Example
/// ```
/// use forceflow::friction::FrictionModel;
/// use forceflow::grasp::GraspState;
/// use forceflow::math::{Point3, Vector3};
/// use forceflow::sliding::{sliding_test, Sense};
/// use forceflow::wrench::Phi;
/// // No contacts: Phi = {Mg}, so the object falls along -z.
/// let state = GraspState {
///     actuators: vec![],
///     at_limit: vec![],
///     taut_tendons: vec![],
///     torque_tolerance: vec![],
///     fingers: vec![], palm: vec![], friction: FrictionModel::inscribed(0.2, 8).unwrap(),
///     weight: Vector3::new(0.0, 0.0, -1.0), center_of_gravity: Point3::origin(),
/// };
/// let phi = Phi::new(&state).unwrap();
/// let out = sliding_test(&[phi], &[Vector3::z_axis()], Default::default());
/// assert_eq!(out[0].verdict().unwrap().slides, Some(Sense::Negative));
/// ```
#[must_use]
pub fn sliding_test(phis: &[Phi], directions: &[UnitVector3], method: Method) -> Vec<SlidingOutcome> {
    let mut t = Theorem1::new(directions);
    for phi in phis {
        t.add(phi, method);
    }
    t.outcomes()
}

/// Theorem 1 for one direction `e` (any non-zero vector; normalized).
///
/// # Errors
/// [`Error::ZeroVector`] or [`Error::NonFinite`] for a bad `e`.
pub fn theorem1(phis: &[Phi], e: &Vector3) -> Result<SlidingOutcome> {
    let what = Subject::Named("direction e");
    check_finite(what, e.as_slice())?;
    let e = try_unit(*e).ok_or(Error::ZeroVector { what })?;
    let mut t = Theorem1::new(&[e]);
    for phi in phis {
        t.add(phi, Method::Auto);
    }
    Ok(t.outcome(0))
}
