//! Typed outcomes of Phi queries.

use crate::math::{Real, Wrench};

/// How accurately a solver verdict was reached (clarabel's `Almost*` statuses give the same
/// verdict at reduced accuracy).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Accuracy {
    /// To the solver's full tolerance.
    Full,
    /// Reduced accuracy (clarabel `AlmostSolved`, `AlmostPrimalInfeasible`, `AlmostDualInfeasible`).
    Reduced,
    /// An optimum (or a simplex ray) whose floating-point error could not be bounded: a
    /// simplex basis, or an exact-cone or clarabel optimum, degenerate or ill-conditioned in a
    /// way the proofs of `src/wrench/verify.rs` and `src/wrench/exact/enclose.rs` do not close.
    /// The value is the solver's, but nothing rests on it.
    Unproven,
}

impl Accuracy {
    /// The lower of two accuracies (`Full` above `Reduced` above `Unproven`).
    #[must_use]
    pub fn min(self, other: Accuracy) -> Accuracy {
        match (self, other) {
            (Accuracy::Unproven, _) | (_, Accuracy::Unproven) => Accuracy::Unproven,
            (Accuracy::Reduced, _) | (_, Accuracy::Reduced) => Accuracy::Reduced,
            _ => Accuracy::Full,
        }
    }

    /// `"full"`, `"reduced"` or `"unproven"` (the JSON's `accuracy`).
    #[must_use]
    pub fn code(self) -> &'static str {
        match self {
            Accuracy::Full => "full",
            Accuracy::Reduced => "reduced",
            Accuracy::Unproven => "unproven",
        }
    }
}

/// Why a solver gave no verdict. Never a number: the caller decides what to do.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum SolverTrouble {
    /// Iteration limit reached.
    MaxIterations,
    /// Time limit reached.
    MaxTime,
    /// Numerical error in the solver.
    NumericalError,
    /// The solver stopped making progress.
    InsufficientProgress,
    /// Terminated by a callback, or never ran.
    NotRun,
    /// The solver refused the problem data.
    Setup(String),
    /// The solver reached only reduced accuracy (clarabel's `Almost*` statuses) where a
    /// full-accuracy answer is required.
    ReducedAccuracy,
    /// The solver contradicted itself: a problem called feasible, then infeasible under an
    /// objective, or a minimum above the maximum of the same coordinate beyond rounding.
    Inconsistent,
}

impl std::fmt::Display for SolverTrouble {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Setup(s) => write!(f, "solver setup failed: {s}"),
            other => write!(f, "{other:?}"),
        }
    }
}

/// The support function of Phi in one direction `d`.
#[derive(Clone, Debug, PartialEq)]
pub enum SupportOutcome {
    /// `h(d) = value`, attained at `point` in Phi.
    Bounded {
        /// `max d^T u_o`.
        value: Real,
        /// A wrench of Phi attaining it.
        point: Wrench,
        /// The magnitude of the terms whose sum is `value`: `|d^T Mg|` plus the sum over the
        /// LP's columns of `|lambda_c d^T w_c|`. Rounding in `value` is relative to it, so
        /// sign decisions on `value` use tolerances relative to it.
        scale: Real,
        /// A bound on `|value - h(d)|`. On the simplex path it is proven, floating-point error
        /// included (each block's optimum enclosed from its final basis, `src/wrench/verify.rs`;
        /// a block whose proof does not close makes the outcome [`Accuracy::Unproven`]). On the
        /// exact-cone certificate it is proven too (each block's SOCP optimum enclosed between
        /// a point proven feasible and a dual point proven feasible, `src/wrench/exact/enclose.rs`;
        /// same rule for a proof that does not close). On clarabel (the reference, and the
        /// exact path's fallback) it is proven by the same enclosure from clarabel's point and
        /// torque duals; only a section's value (pinned coordinates, for the polytope) keeps
        /// an estimate there, the gap between its primal and dual objectives.
        gap: Real,
        /// Solver accuracy.
        accuracy: Accuracy,
    },
    /// `h(d) = +inf`: Phi contains `u + t ray` for all `t >= 0`, with `d^T ray > 0`.
    Unbounded {
        /// A recession direction of Phi.
        ray: Wrench,
        /// Solver accuracy.
        accuracy: Accuracy,
    },
    /// Phi is empty: no contact forces in the cones hold the torque command (at full accuracy).
    Infeasible,
    /// Clarabel called Phi (or the queried section) empty only at reduced accuracy
    /// (`AlmostPrimalInfeasible`). Not a verdict: Phi may be non-empty, and nothing that
    /// rests on this outcome is decided ([`crate::sliding::SlidingOutcome::Undetermined`]).
    AlmostInfeasible,
    /// The solver gave no verdict.
    SolverTrouble(SolverTrouble),
}

impl SupportOutcome {
    /// True when a decision may rest on this outcome: a full-accuracy optimum, ray or
    /// infeasibility. A reduced-accuracy outcome and solver trouble are not.
    #[must_use]
    pub fn is_full_accuracy(&self) -> bool {
        match self {
            SupportOutcome::Bounded { accuracy, .. } | SupportOutcome::Unbounded { accuracy, .. } => {
                *accuracy == Accuracy::Full
            }
            SupportOutcome::Infeasible => true,
            SupportOutcome::AlmostInfeasible | SupportOutcome::SolverTrouble(_) => false,
        }
    }
}

/// A coordinate of `u_o = [f_x, f_y, f_z, m_x, m_y, m_z]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Force along x.
    Fx = 0,
    /// Force along y.
    Fy,
    /// Force along z.
    Fz,
    /// Moment about x.
    Mx,
    /// Moment about y.
    My,
    /// Moment about z.
    Mz,
}

impl Axis {
    /// All six, in wrench order.
    pub const ALL: [Axis; 6] = [Axis::Fx, Axis::Fy, Axis::Fz, Axis::Mx, Axis::My, Axis::Mz];

    /// The axis of a name as the tools write it: `fx fy fz mx my mz`.
    ///
    /// ```
    /// use forceflow::wrench::Axis;
    /// assert_eq!(Axis::from_name("mz"), Some(Axis::Mz));
    /// assert_eq!(Axis::from_name("fy").map(|a| a as usize), Some(1));
    /// assert_eq!(Axis::from_name("f_x"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        let k = ["fx", "fy", "fz", "mx", "my", "mz"]
            .iter()
            .position(|n| *n == name)?;
        Some(Self::ALL[k])
    }
}

/// One side of an axis range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// A finite extreme.
    Finite(Real),
    /// Infinite (`-inf` for a min, `+inf` for a max), along a recession ray of Phi.
    Infinite {
        /// The recession direction of Phi that makes it infinite.
        ray: Wrench,
    },
}

impl Bound {
    /// The finite value, if any.
    #[must_use]
    pub fn finite(&self) -> Option<Real> {
        match self {
            Bound::Finite(v) => Some(*v),
            Bound::Infinite { .. } => None,
        }
    }
}

/// The twelve axis extremes of a non-empty Phi.
#[derive(Clone, Debug, PartialEq)]
pub struct Extremes {
    /// `min` of each coordinate, in wrench order.
    pub min: [Bound; 6],
    /// `max` of each coordinate, in wrench order.
    pub max: [Bound; 6],
    /// The lowest accuracy among the twelve solves.
    pub accuracy: Accuracy,
    /// The largest [`SupportOutcome::Bounded::gap`] among the finite extremes: a proven bound of
    /// each finite extreme's error on every path (the simplex, the exact-cone certificate and
    /// clarabel).
    pub gap: Real,
}

impl Extremes {
    /// `(min, max)` of one coordinate, `None` for an infinite side.
    #[must_use]
    pub fn range(&self, axis: Axis) -> (Option<Real>, Option<Real>) {
        (self.min[axis as usize].finite(), self.max[axis as usize].finite())
    }

    /// True when all twelve are finite.
    #[must_use]
    pub fn is_bounded(&self) -> bool {
        self.min.iter().chain(&self.max).all(|b| b.finite().is_some())
    }
}

/// The twelve axis extremes of Phi.
#[derive(Clone, Debug, PartialEq)]
pub enum PhiOutcome {
    /// Phi is non-empty and bounded in all twelve.
    Bounded(Extremes),
    /// Phi is non-empty and at least one extreme is infinite.
    Unbounded(Extremes),
    /// Phi is empty: the torque command cannot be held in this posture.
    Infeasible,
    /// Clarabel called Phi empty only at reduced accuracy ([`SupportOutcome::AlmostInfeasible`]):
    /// not a verdict.
    AlmostInfeasible,
    /// A solver gave no verdict.
    SolverTrouble(SolverTrouble),
}

impl PhiOutcome {
    /// From the twelve supports in the order (-e0, +e0, -e1, +e1, ...). A solver's `min > max`
    /// within [`super::EXTREME_REL`] of the magnitudes behind them collapses to their mean, so
    /// that `min <= max` always holds; a larger crossing is [`SolverTrouble::Inconsistent`].
    pub(crate) fn from_supports(s: &[SupportOutcome]) -> Self {
        let mut min = [Bound::Finite(0.0); 6];
        let mut max = [Bound::Finite(0.0); 6];
        let mut scale = [0.0; 12];
        let mut accuracy = Accuracy::Full;
        let mut max_gap: Real = 0.0;
        for (k, o) in s.iter().enumerate() {
            let (b, acc) = match o {
                SupportOutcome::Bounded {
                    value,
                    accuracy,
                    scale: sc,
                    gap,
                    ..
                } => {
                    scale[k] = *sc;
                    max_gap = max_gap.max(*gap);
                    (Bound::Finite(if k % 2 == 0 { -value } else { *value }), *accuracy)
                }
                SupportOutcome::Unbounded { ray, accuracy } => (Bound::Infinite { ray: *ray }, *accuracy),
                SupportOutcome::Infeasible => return PhiOutcome::Infeasible,
                SupportOutcome::AlmostInfeasible => return PhiOutcome::AlmostInfeasible,
                SupportOutcome::SolverTrouble(t) => return PhiOutcome::SolverTrouble(t.clone()),
            };
            accuracy = accuracy.min(acc);
            if k % 2 == 0 {
                min[k / 2] = b;
            } else {
                max[k / 2] = b;
            }
        }
        for k in 0..6 {
            if let (Bound::Finite(lo), Bound::Finite(hi)) = (min[k], max[k]) {
                if lo > hi {
                    let tol =
                        super::EXTREME_REL * scale[2 * k].max(scale[2 * k + 1]).max(lo.abs()).max(hi.abs());
                    if lo - hi > tol {
                        return PhiOutcome::SolverTrouble(SolverTrouble::Inconsistent);
                    }
                    let mid = 0.5 * (lo + hi);
                    (min[k], max[k]) = (Bound::Finite(mid), Bound::Finite(mid));
                }
            }
        }
        let e = Extremes {
            min,
            max,
            accuracy,
            gap: max_gap,
        };
        if e.is_bounded() {
            PhiOutcome::Bounded(e)
        } else {
            PhiOutcome::Unbounded(e)
        }
    }

    /// The extremes, when Phi is non-empty.
    #[must_use]
    pub fn extremes(&self) -> Option<&Extremes> {
        match self {
            PhiOutcome::Bounded(e) | PhiOutcome::Unbounded(e) => Some(e),
            PhiOutcome::Infeasible | PhiOutcome::AlmostInfeasible | PhiOutcome::SolverTrouble(_) => None,
        }
    }
}

/// Whether the origin lies in Phi (the object can stay at rest).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Membership {
    /// Some admissible contact forces give `u_o = 0`.
    Inside,
    /// Phi is non-empty but excludes the origin: the object must move.
    Outside,
    /// Phi is empty.
    Infeasible,
    /// Clarabel reached either answer only at reduced accuracy (`AlmostSolved` or
    /// `AlmostPrimalInfeasible` on a feasibility problem): not a verdict.
    Undetermined,
    /// A solver gave no verdict.
    SolverTrouble(SolverTrouble),
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bounded(value: Real) -> SupportOutcome {
        SupportOutcome::Bounded {
            value,
            point: Wrench::zeros(),
            scale: 1.0,
            gap: 0.0,
            accuracy: Accuracy::Full,
        }
    }

    /// Twelve supports where coordinate 0 has `min = lo`, `max = hi`, the others `[0, 1]`.
    fn supports(lo: Real, hi: Real) -> Vec<SupportOutcome> {
        (0..12)
            .map(|k| match k {
                0 => bounded(-lo),
                1 => bounded(hi),
                k if k % 2 == 0 => bounded(0.0),
                _ => bounded(1.0),
            })
            .collect()
    }

    #[test]
    fn a_rounding_crossing_collapses_and_a_real_one_is_trouble() {
        let PhiOutcome::Bounded(e) = PhiOutcome::from_supports(&supports(0.5 + 1e-27, 0.5)) else {
            panic!()
        };
        let (lo, hi) = e.range(Axis::Fx);
        assert!(lo.unwrap() <= hi.unwrap());
        assert!((lo.unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(
            PhiOutcome::from_supports(&supports(0.5 + 1e-3, 0.5)),
            PhiOutcome::SolverTrouble(SolverTrouble::Inconsistent)
        );
        let PhiOutcome::Bounded(e) = PhiOutcome::from_supports(&supports(0.25, 0.5)) else {
            panic!()
        };
        assert_eq!(e.range(Axis::Fx), (Some(0.25), Some(0.5)));
    }
}
