//! Derivatives of Theorem 1's numbers with respect to the torque command, so that an
//! optimization-based planner can use the sliding guarantee as an objective.
//!
//! `{f_e^min}^min = min_k min_{Phi_k} e^T f` and `{f_e^max}^max` are optimal values of LPs whose
//! right-hand side is the command. At a nondegenerate optimum the envelope theorem gives their
//! derivatives from the optimal duals of the torque rows (`d h / d tau = -y`,
//! [`Phi::support_detail`]), at the orientation that attains the min (or max). Where that is not
//! a derivative it is flagged, never passed off as one: a tie between orientations within
//! Theorem 1's sign band ([`crate::sliding::SIGN_REL`] of the values' scale), or a degenerate
//! optimal basis (its duals need not be unique), give `differentiable: false` with one element
//! of the generalized gradient (the chosen orientation's, from its optimal basis), which a
//! subgradient method can still use.
//!
//! The friction coefficient ([`friction_gradients`]): the edges of a pyramid contact that follows
//! the model's `mu` are `e_k = (n + mu' t_k) / sqrt(1 + mu'^2)`, so the envelope theorem gives
//! `d h / d mu = sum_c [d . W(df_c) - (d h / d tau) . J_c^T df_c]` with, for the contact's
//! optimal force `f_c = f_n n + f_t`, `df_c = (d mu'/d mu) (f_t / mu' - mu' f_n n) / (1 + mu'^2)`
//! (the rate at which its edges turn, weighted by its optimal edge forces), `W` the contact's
//! wrench map and `J_c^T` its torque map. Contacts with their own coefficient or generators do
//! not depend on the model's `mu`.
//!
//! The object pose and the joint angles at given angles ([`geometry_gradients`], module
//! [`geometry`]): the same optimum, with the contacts sliding on both surfaces.
//!
//! Today: the torque command on the simplex path (polyhedral cones) and from the SOCP's duals
//! (exact cones: clarabel to `1e-13`, strict complementarity checked for the flag), the
//! friction coefficient (pyramids; exact cones from the cone rows' duals), limit reactions and
//! torque boxes included; pose and
//! angles, at given angles and through the paper's closing, for spheres, solids of revolution,
//! hulls and meshes against capsule links, and spheres against solid links (boxes, balls,
//! capsules) and the palm's solid, with pyramids and exact cones (a Coulomb cone turns with its
//! normal at fixed local coordinates, as a pyramid's edges do at fixed weights: the same
//! formula, from the SOCP's optimal forces and duals). Not yet: rims, other objects on solid
//! links, the tip rule and coupled closings. A pipe's worst margin:
//! [`crate::synthesis::PreparedPipe::margin_gradient`].

pub mod geometry;

pub use geometry::{closing_gradients, geometry_gradients, ClosingGradient, GeometryGradient, GeometryPlan};

use crate::error::{Error, Result, Subject};
use crate::grasp::GraspState;
use crate::math::{Real, UnitVector3, Vector3, Wrench};
use crate::sliding::SIGN_REL;
use crate::wrench::{Method, Phi, SupportOutcome};

/// One of Theorem 1's values with its derivative with respect to the torque command.
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueGradient {
    /// The value (N): `{f_e^min}^min` or `{f_e^max}^max`.
    pub value: Real,
    /// `d value / d tau`, one entry per torque row in the Phis' command form: per joint,
    /// finger by finger, or per actuator of a coupled Phi (a held actuator has no row).
    pub torques: Vec<Real>,
    /// Whether `torques` is the derivative: `false` at a tie between orientations or a
    /// degenerate optimum, where it is one element of the generalized gradient.
    pub differentiable: bool,
}

/// Theorem 1's two values along one direction, with their torque derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct SlidingGradients {
    /// `{f_e^min}^min` and its derivative.
    pub min_min: TorqueGradient,
    /// `{f_e^max}^max` and its derivative.
    pub max_max: TorqueGradient,
}

/// Why a direction has no values to differentiate.
#[derive(Clone, Debug, PartialEq)]
pub enum NoGradient {
    /// Some orientation's support along `+e` or `-e` is not a full-accuracy bounded value
    /// (Phi empty or unbounded there, or no verdict): its outcome.
    Support {
        /// The orientation.
        orientation: usize,
        /// Its outcome.
        outcome: SupportOutcome,
    },
}

/// The optima behind Theorem 1's two values along one direction, orientation by orientation:
/// the simplex path's support along `-e` and `+e` with its contact forces and torque duals.
/// Every derivative here reads them, so computing them once ([`optima`]) serves all
/// ([`Optima::torques`], [`Optima::friction`], [`Optima::geometry`], [`Optima::closing`]).
#[derive(Clone, Debug)]
pub struct Optima {
    e6: Wrench,
    /// Whether some Phi has exact Coulomb cones (their optima come from the SOCP, and the
    /// friction derivative reads the cone rows' duals).
    exact: bool,
    /// Per orientation: the optimum along `-e` (for `f^min`) and along `+e` (for `f^max`).
    at: Vec<[Bounded; 2]>,
}

/// The optima of every orientation's Phi along `-e` and `+e` ([`Optima`]), or why a direction
/// has none to differentiate.
///
/// # Errors
/// No Phis.
pub fn optima(phis: &[Phi], e: &UnitVector3) -> Result<std::result::Result<Optima, NoGradient>> {
    let mut all = optima_along(phis, std::slice::from_ref(e))?;
    Ok(all.pop().unwrap_or(Err(NoGradient::Support {
        orientation: 0,
        outcome: SupportOutcome::SolverTrouble(crate::wrench::SolverTrouble::NotRun),
    })))
}

/// [`optima`] along each of `dirs`, one phase 1 per Phi block serving them all
/// ([`Phi::support_details`]).
///
/// # Errors
/// As [`optima`].
pub fn optima_along(
    phis: &[Phi],
    dirs: &[UnitVector3],
) -> Result<Vec<std::result::Result<Optima, NoGradient>>> {
    if phis.is_empty() {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("orientation set"),
            expected: 1,
            got: 0,
        });
    }
    let e6s: Vec<Wrench> = dirs
        .iter()
        .map(|e| Wrench::new(e.x, e.y, e.z, 0.0, 0.0, 0.0))
        .collect();
    let both: Vec<Wrench> = e6s.iter().flat_map(|e| [-e, *e]).collect();
    let per_phi: Vec<Vec<crate::wrench::SupportDetail>> = phis
        .iter()
        .map(|p| p.support_details(&both, Method::Simplex))
        .collect();
    Ok(assemble(phis, &e6s, per_phi))
}

/// Theorem 1's values of one Phi along `dirs` into `theorem` (reset to them) and their
/// [`optima_along`], from one support batch on the simplex path (the values' own solves name
/// which optima to re-solve): the values with gradients at the cost of the optima alone. An
/// exact-cone Phi's values and optima are solved apart (its optima are the SOCP's).
pub fn theorem1_and_optima(
    theorem: &mut crate::sliding::Theorem1,
    phi: &Phi,
    dirs: &[UnitVector3],
) -> Vec<std::result::Result<Optima, NoGradient>> {
    theorem.reset(dirs.iter().map(|e| e.into_inner()));
    let (both, outcomes) = theorem.add_and_show(phi, Method::Auto);
    // The accumulator's directions are `-e, +e` of every axis.
    let e6s: Vec<Wrench> = both.iter().skip(1).step_by(2).copied().collect();
    let details = if phi.is_polyhedral() {
        phi.simplex_details(both, outcomes.to_vec())
    } else {
        phi.support_details(both, Method::Simplex)
    };
    assemble(std::slice::from_ref(phi), &e6s, vec![details])
}

/// The optima per direction from each Phi's details along `-e, +e` of every direction.
fn assemble(
    phis: &[Phi],
    e6s: &[Wrench],
    per_phi: Vec<Vec<crate::wrench::SupportDetail>>,
) -> Vec<std::result::Result<Optima, NoGradient>> {
    let mut per_phi: Vec<std::vec::IntoIter<crate::wrench::SupportDetail>> =
        per_phi.into_iter().map(Vec::into_iter).collect();
    let mut out = Vec::with_capacity(e6s.len());
    for &e6 in e6s {
        let mut at = Vec::with_capacity(phis.len());
        let mut why = None;
        for (k, details) in per_phi.iter_mut().enumerate() {
            let (lo, hi) = (details.next(), details.next());
            if why.is_some() {
                continue;
            }
            match (lo.map(|d| bounded(d, k)), hi.map(|d| bounded(d, k))) {
                (Some(Ok(lo)), Some(Ok(hi))) => at.push([lo, hi]),
                (Some(Err(w)), _) | (_, Some(Err(w))) => why = Some(w),
                _ => {
                    why = Some(NoGradient::Support {
                        orientation: k,
                        outcome: SupportOutcome::SolverTrouble(crate::wrench::SolverTrouble::NotRun),
                    })
                }
            }
        }
        out.push(match why {
            Some(w) => Err(w),
            None => Ok(Optima {
                e6,
                exact: phis.iter().any(|p| !p.is_polyhedral()),
                at,
            }),
        });
    }
    out
}

impl Optima {
    /// The number of orientations.
    #[must_use]
    pub fn len(&self) -> usize {
        self.at.len()
    }

    /// Whether there are none (never, for an [`Optima`] from [`optima`]).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// The two values with their torque derivatives ([`torque_gradients`]).
    ///
    /// # Errors
    /// Phis with different command forms (torque rows) across the orientation set.
    pub fn torques(&self) -> Result<SlidingGradients> {
        // Per orientation: (value, scale, gradient, degenerate) of f^min and of f^max.
        let mut lows = Vec::with_capacity(self.at.len());
        let mut highs = Vec::with_capacity(self.at.len());
        for pair in &self.at {
            for ((sign, out), (value, scale, d, g)) in
                [(-1.0, &mut lows), (1.0, &mut highs)].into_iter().zip(pair)
            {
                // f^min = -h(-e), f^max = h(e): the value and its gradient carry the same sign.
                let grad: Vec<Real> = g.concat().into_iter().map(|v| sign * v).collect();
                out.push((sign * value, *scale, grad, d.degenerate));
            }
        }
        let n = lows[0].2.len();
        if lows.iter().chain(&highs).any(|l| l.2.len() != n) {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("torque rows across the orientation set"),
                expected: n,
                got: lows
                    .iter()
                    .chain(&highs)
                    .map(|l| l.2.len())
                    .find(|&m| m != n)
                    .unwrap_or(n),
            });
        }
        Ok(SlidingGradients {
            min_min: pick(&lows, |a, b| a < b),
            max_max: pick(&highs, |a, b| a > b),
        })
    }
}

/// `{f_e^min}^min` and `{f_e^max}^max` over the orientations `phis` along the force direction
/// `e`, with their derivatives with respect to the torque command (the module docs).
///
/// # Errors
/// No Phis, or Phis with different command forms.
pub fn torque_gradients(
    phis: &[Phi],
    e: &UnitVector3,
) -> Result<std::result::Result<SlidingGradients, NoGradient>> {
    match optima(phis, e)? {
        Ok(o) => o.torques().map(Ok),
        Err(why) => Ok(Err(why)),
    }
}

/// The derivatives `f` reads from the optima of `phis` along `e`, `states[k]` the grasp state of
/// orientation `k`'s Phi: what the per-derivative functions share.
fn with_optima<T>(
    states: &[GraspState],
    phis: &[Phi],
    e: &UnitVector3,
    f: impl FnOnce(&Optima) -> Result<T>,
) -> Result<std::result::Result<T, NoGradient>> {
    if phis.is_empty() || states.len() != phis.len() {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("grasp states, one per Phi"),
            expected: phis.len().max(1),
            got: states.len(),
        });
    }
    match optima(phis, e)? {
        Ok(o) => f(&o).map(Ok),
        Err(why) => Ok(Err(why)),
    }
}

impl Optima {
    /// Refuses `states` that are not one per orientation.
    fn one_state_each(&self, states: &[GraspState]) -> Result<()> {
        if states.len() == self.at.len() {
            return Ok(());
        }
        Err(Error::DimensionMismatch {
            what: Subject::Named("grasp states, one per Phi"),
            expected: self.at.len(),
            got: states.len(),
        })
    }
}

/// A bounded support on the simplex path: its value and scale, the detail and its torque
/// gradient (taken out of the detail).
pub(crate) type Bounded = (Real, Real, crate::wrench::SupportDetail, Vec<Vec<Real>>);

/// Orientation `k`'s support detail on the simplex path as a [`Bounded`], or why there is none
/// to differentiate.
pub(crate) fn bounded(
    mut detail: crate::wrench::SupportDetail,
    k: usize,
) -> std::result::Result<Bounded, NoGradient> {
    let why = |outcome| NoGradient::Support {
        orientation: k,
        outcome,
    };
    // A reduced-accuracy optimum is no value to differentiate.
    let SupportOutcome::Bounded {
        value,
        scale,
        accuracy: crate::wrench::Accuracy::Full,
        ..
    } = detail.outcome
    else {
        return Err(why(detail.outcome));
    };
    let forces_finite = detail
        .contact_forces
        .iter()
        .flatten()
        .chain(&detail.palm_forces)
        .all(|f| f.iter().all(|v| v.is_finite()));
    match detail.torque_gradient.take() {
        // A non-finite dual or optimal force is no derivative: the solver's trouble.
        Some(g) if g.iter().flatten().all(|v| v.is_finite()) && forces_finite => {
            Ok((value, scale, detail, g))
        }
        Some(_) => Err(why(SupportOutcome::SolverTrouble(
            crate::wrench::SolverTrouble::NumericalError,
        ))),
        None => Err(why(detail.outcome)),
    }
}

/// The orientation that attains the extreme (`better(a, b)`: `a` beats `b`), flagged where
/// another comes within the sign band of it or its optimum is degenerate.
pub(crate) fn pick(
    values: &[(Real, Real, Vec<Real>, bool)],
    better: impl Fn(Real, Real) -> bool,
) -> TorqueGradient {
    let mut best = 0;
    for (k, v) in values.iter().enumerate() {
        if better(v.0, values[best].0) {
            best = k;
        }
    }
    let scale = values.iter().map(|v| v.1).fold(0.0, Real::max);
    let band = SIGN_REL * scale.max(Real::MIN_POSITIVE);
    let tie = values
        .iter()
        .enumerate()
        .any(|(k, v)| k != best && (v.0 - values[best].0).abs() <= band);
    let (value, _, torques, degenerate) = values[best].clone();
    TorqueGradient {
        value,
        torques,
        differentiable: !tie && !degenerate,
    }
}

/// One of Theorem 1's values with its derivative with respect to the friction coefficient.
#[derive(Clone, Debug, PartialEq)]
pub struct FrictionGradient {
    /// The value (N): `{f_e^min}^min` or `{f_e^max}^max`.
    pub value: Real,
    /// `d value / d mu` (N per unit of `mu`).
    pub mu: Real,
    /// Whether `mu` is the derivative (`false` at a tie between orientations or a degenerate
    /// optimum: one element of the generalized gradient).
    pub differentiable: bool,
}

/// `{f_e^min}^min` and `{f_e^max}^max` over the orientations (`states[k]` and its Phi
/// `phis[k]`) along `e`, with their derivatives with respect to the friction model's `mu`
/// (module docs).
///
/// # Errors
/// No Phis, `states` and `phis` of different lengths, an exact-cone model or Phi, or `mu = 0`
/// (the pyramid's edges meet at the normal there: no derivative from the edges).
pub fn friction_gradients(
    states: &[GraspState],
    phis: &[Phi],
    e: &UnitVector3,
) -> Result<std::result::Result<(FrictionGradient, FrictionGradient), NoGradient>> {
    with_optima(states, phis, e, |o| o.friction(states))
}

impl Optima {
    /// The two values with their friction derivatives ([`friction_gradients`]), `states[k]`
    /// the grasp state of orientation `k`'s Phi.
    ///
    /// # Errors
    /// `states` not one per orientation, or `mu = 0` (the pyramid's edges meet at the normal
    /// there: no derivative from the edges).
    pub fn friction(&self, states: &[GraspState]) -> Result<(FrictionGradient, FrictionGradient)> {
        self.one_state_each(states)?;
        let mut lows = Vec::with_capacity(self.at.len());
        let mut highs = Vec::with_capacity(self.at.len());
        for (state, pair) in states.iter().zip(&self.at) {
            let model = &state.friction;
            let m = model.edge_mu();
            if m.is_nan() || m <= 0.0 {
                return Err(Error::OutOfRange {
                    what: Subject::Named("friction coefficient"),
                    value: model.mu(),
                    range: "> 0 for a friction derivative",
                });
            }
            let dm = m / model.mu();
            for ((sign, out), (value, scale, d, g)) in
                [(-1.0, &mut lows), (1.0, &mut highs)].into_iter().zip(pair)
            {
                if self.exact {
                    // The SOCP's cone rows `mu n . f` move with the model's mu at the contacts
                    // that follow it (a contact's own mu does not move).
                    // d(mu n . f) / d mu = n . f at the optimal force.
                    let dh: Real = d
                        .cone_duals
                        .iter()
                        .filter_map(|&(fi, ci, _, z)| {
                            let (c_mu, n, f) = match state.fingers.get(fi) {
                                Some(fs) => {
                                    let c = fs.contacts.get(ci)?;
                                    (c.mu, c.normal, d.contact_forces.get(fi)?.get(ci)?)
                                }
                                None => {
                                    let c = state.palm.get(ci)?;
                                    (c.mu, c.normal, d.palm_forces.get(ci)?)
                                }
                            };
                            c_mu.is_none().then(|| z[0] * n.dot(f))
                        })
                        .sum();
                    out.push((sign * value, *scale, vec![sign * dh], d.degenerate));
                    continue;
                }
                let d6 = self.e6 * sign;
                // The rate of a contact's optimal force as its edges turn.
                let turn = |f: &Vector3, n: &Vector3| {
                    let fn_ = f.dot(n);
                    let ft = f - n * fn_;
                    (ft / m - n * (m * fn_)) * (dm / (1.0 + m * m))
                };
                let wrench_rate = |p: &crate::math::Point3, df: &Vector3| {
                    let r = p - state.center_of_gravity;
                    d6.fixed_rows::<3>(0).dot(df) + d6.fixed_rows::<3>(3).dot(&r.cross(df))
                };
                let mut dh = 0.0;
                for (fi, (f, forces)) in state.fingers.iter().zip(&d.contact_forces).enumerate() {
                    for (c, force) in f.contacts.iter().zip(forces) {
                        if c.mu.is_some() || c.generators.is_some() {
                            continue;
                        }
                        let df = turn(force, &c.normal.into_inner());
                        dh += wrench_rate(&c.point, &df);
                        // The torque rows: (J^T df)_j = (a_j x (p - o_j)) . df for j <= link.
                        let arm = |j: usize| {
                            let jt = &f.joints[j];
                            jt.axis().cross(&(c.point - jt.origin())).dot(&df)
                        };
                        if state.actuators.is_empty() {
                            for j in 0..=c.link.min(f.joints.len().saturating_sub(1)) {
                                let gj =
                                    g.get(fi).and_then(|r| r.get(j)).ok_or(Error::DimensionMismatch {
                                        what: Subject::Named(
                                            "torque-row derivatives of the contact's joints",
                                        ),
                                        expected: j + 1,
                                        got: g.get(fi).map_or(0, Vec::len),
                                    })?;
                                dh -= gj * arm(j);
                            }
                        } else {
                            for (a, ga) in state.actuators.iter().zip(&g[0]) {
                                for dr in a.drives.iter().filter(|dr| dr.finger == fi && dr.joint <= c.link) {
                                    dh -= ga * dr.ratio * arm(dr.joint);
                                }
                            }
                        }
                    }
                }
                for (c, force) in state.palm.iter().zip(&d.palm_forces) {
                    if c.mu.is_none() && c.generators.is_none() {
                        dh += wrench_rate(&c.point, &turn(force, &c.normal.into_inner()));
                    }
                }
                out.push((sign * value, *scale, vec![sign * dh], d.degenerate));
            }
        }
        let as_mu = |t: TorqueGradient| FrictionGradient {
            value: t.value,
            mu: t.torques[0],
            differentiable: t.differentiable,
        };
        Ok((
            as_mu(pick(&lows, |a, b| a < b)),
            as_mu(pick(&highs, |a, b| a > b)),
        ))
    }
}
