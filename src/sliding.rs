//! Theorem 1 (paper 3.4): the sliding test over a set of object orientations.
//!
//! For a direction `e` and the wrench sets `Phi_k` of orientations `k` at one centre of
//! gravity, let `f_e = e^T f_o`, `{f_e^min}^min = min_k min_{Phi_k} f_e` and
//! `{f_e^max}^max = max_k max_{Phi_k} f_e`. (i) If their product is positive, the object is
//! guaranteed to slide toward `sgn({f_e^min}^min) e`; (ii) otherwise its motion along `e` is not
//! determined.

use crate::error::{Error, Result};
use crate::math::{Real, UnitVector3, Wrench};
use crate::wrench::Global;
use crate::wrench::{Method, Phi, SolverTrouble, SupportOutcome};

/// Which way along `e`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Sense {
    /// Toward `+e`.
    Positive,
    /// Toward `-e`.
    Negative,
}

/// Theorem 1's verdict for one direction, with the values it rests on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlidingVerdict {
    /// `{f_e^min}^min`.
    pub min_min: Real,
    /// `{f_e^max}^max`.
    pub max_max: Real,
    /// `Some(sense)` in case (i): sliding toward `sense` is guaranteed; `None` in case (ii).
    pub slides: Option<Sense>,
}

impl SlidingVerdict {
    /// Theorem 1 on the two values.
    #[must_use]
    pub fn from_values(min_min: Real, max_max: Real) -> Self {
        let sense = if min_min > 0.0 {
            Sense::Positive
        } else {
            Sense::Negative
        };
        let slides = (min_min * max_max > 0.0).then_some(sense);
        Self {
            min_min,
            max_max,
            slides,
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
    /// Phi of this orientation is unbounded along `e` (`max_side`: toward `+e`, else `-e`).
    Unbounded {
        /// Index in the orientation set.
        orientation: usize,
        /// True when `f_e` is unbounded above, false when unbounded below.
        max_side: bool,
    },
    /// A solver gave no verdict for this orientation.
    SolverTrouble {
        /// Index in the orientation set.
        orientation: usize,
        /// What went wrong.
        trouble: SolverTrouble,
    },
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
}

/// Theorem 1 for several directions at once over the orientation set `phis`.
///
/// # Example
/// ```
/// use forceflow::{sliding_test, GraspState, FrictionModel, Phi, Point3, Sense, UnitVector3, Vector3};
/// // No contacts: Phi = {Mg}, so the object falls along -z.
/// let state = GraspState {
///     fingers: vec![], palm: vec![], friction: FrictionModel::inscribed(0.2, 8).unwrap(),
///     weight: Vector3::new(0.0, 0.0, -1.0), center_of_gravity: Point3::origin(),
/// };
/// let phi = Phi::new(&state).unwrap();
/// let out = sliding_test(&[phi], &[UnitVector3::new_normalize(Vector3::z())], Default::default());
/// assert_eq!(out[0].verdict().unwrap().slides, Some(Sense::Negative));
/// ```
#[must_use]
pub fn sliding_test(phis: &[Phi], directions: &[UnitVector3], method: Method) -> Vec<SlidingOutcome> {
    let dirs: Vec<Wrench> = directions
        .iter()
        .flat_map(|e| {
            let d = Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0);
            [-d, d]
        })
        .collect();
    let mut out: Vec<Option<SlidingOutcome>> = vec![None; directions.len()];
    let mut acc = vec![(Real::INFINITY, Real::NEG_INFINITY); directions.len()];
    if phis.is_empty() {
        return vec![SlidingOutcome::NoOrientations; directions.len()];
    }
    for (k, phi) in phis.iter().enumerate() {
        let supports = match phi.solve_dirs(&dirs, method) {
            Ok(s) => s,
            Err(g) => {
                let o = match g {
                    Global::Infeasible => SlidingOutcome::Infeasible { orientation: k },
                    Global::Trouble(trouble) => SlidingOutcome::SolverTrouble {
                        orientation: k,
                        trouble,
                    },
                };
                for slot in out.iter_mut().filter(|s| s.is_none()) {
                    *slot = Some(o.clone());
                }
                continue;
            }
        };
        for (j, pair) in supports.chunks(2).enumerate() {
            for (side, s) in pair.iter().enumerate() {
                match s {
                    SupportOutcome::Bounded { value, .. } => {
                        if side == 0 {
                            acc[j].0 = acc[j].0.min(-value);
                        } else {
                            acc[j].1 = acc[j].1.max(*value);
                        }
                    }
                    SupportOutcome::Unbounded { .. } => {
                        out[j].get_or_insert(SlidingOutcome::Unbounded {
                            orientation: k,
                            max_side: side == 1,
                        });
                    }
                    SupportOutcome::Infeasible => {
                        out[j].get_or_insert(SlidingOutcome::Infeasible { orientation: k });
                    }
                    SupportOutcome::SolverTrouble(t) => {
                        out[j].get_or_insert(SlidingOutcome::SolverTrouble {
                            orientation: k,
                            trouble: t.clone(),
                        });
                    }
                }
            }
        }
    }
    out.into_iter()
        .zip(acc)
        .map(|(o, (lo, hi))| o.unwrap_or(SlidingOutcome::Verdict(SlidingVerdict::from_values(lo, hi))))
        .collect()
}

/// Theorem 1 for one direction `e` (any non-zero vector; normalized).
///
/// # Errors
/// [`Error::ZeroVector`] or [`Error::NonFinite`] for a bad `e`.
pub fn theorem1(phis: &[Phi], e: &crate::math::Vector3) -> Result<SlidingOutcome> {
    crate::error::check_finite(|| "direction e".into(), e.as_slice())?;
    let e = crate::math::try_unit(*e).ok_or_else(|| Error::ZeroVector {
        what: "direction e".into(),
    })?;
    Ok(sliding_test(phis, &[e], Method::Auto)
        .pop()
        .expect("one direction"))
}
