//! The shape of Phi: exact projections onto 2-D to 6-D subspaces of wrench space, sections
//! (forces at zero moment, moments at zero force), the admissible external force space
//! `Phi_ext` (Eq. 23: `u_o + u_ext = 0`, so `Phi_ext = -Phi`) and its robustness indices (after
//! Zhang, Nakamura and Yoshimoto, the paper's ref. \[5\]).
//!
//! **Method.** Bretl and Lall's incremental projection: an inner polytope from a few support
//! points, then, facet by facet, the support point of Phi in the facet's outward normal (one LP
//! on the fast path, [`Phi::support_batch`] or [`Phi::section_batch`]). A point beyond the facet
//! by more than the tolerance joins the inner polytope (a beneath-beyond convex hull); a facet
//! whose support lies within the tolerance is a facet of the projection. Every vertex is an LP
//! optimum, so the result is exact to the LP tolerance, stated as [`Polytope::tolerance`]:
//! `rel_tol` (default `1e-9`) times the largest LP scale met. The tolerance is an estimate, not
//! a proven bound: a section optimum whose own error bound does not close
//! ([`crate::wrench::Accuracy::Unproven`], a degenerate section LP, common on symmetric
//! hands) is used as the solver's point, while reduced-accuracy solves are refused.
//!
//! **Limits.** The number of vertices is capped ([`ProjectionOptions::max_vertices`], default
//! 2000), and a query past it returns [`ProjectionOutcome::TooLarge`] instead of running on;
//! 6-D hulls of a few hundred vertices have many thousand facets, so the 6-D volume of
//! `Phi_ext` is exact for moderate grasps and typed "too large" beyond.
//!
//! # Example
//! ```
//! use forceflow::friction::FrictionModel;
//! use forceflow::grasp::{Contact, FingerState, GraspState};
//! use forceflow::kinematics::Joint;
//! use forceflow::math::{Point3, Vector3};
//! use forceflow::polytope::{projection, ProjectionOptions, ProjectionOutcome, Subspace};
//! use forceflow::wrench::{Axis, Phi};
//! // The lever: a joint about z at the origin pressing along +y at (0.25, 0, 0) with 0.5 N m, so
//! // f_y = 2 N exactly and (f_x, f_z) range over the pyramid's 8-gon of radius mu f_y.
//! let state = GraspState {
//!     actuators: vec![],
//!     at_limit: vec![],
//!     taut_tendons: vec![],
//!     torque_tolerance: vec![],
//!     fingers: vec![FingerState {
//!         joints: vec![Joint::new(Point3::origin(), Vector3::z_axis())],
//!         torques: vec![0.5],
//!         contacts: vec![Contact::new(0, Point3::new(0.25, 0.0, 0.0), Vector3::y_axis())],
//!     }],
//!     palm: vec![],
//!     friction: FrictionModel::inscribed(0.2, 8).unwrap(),
//!     weight: Vector3::zeros(),
//!     center_of_gravity: Point3::new(0.25, 0.0, 0.0),
//! };
//! let phi = Phi::new(&state).unwrap();
//! let sub = Subspace::axes(&[Axis::Fx, Axis::Fz]).unwrap();
//! let ProjectionOutcome::Bounded(p) = projection(&phi, &sub, &ProjectionOptions::default()) else {
//!     panic!()
//! };
//! // A regular octagon of circumradius 0.4 N: area 2 sqrt(2) r^2.
//! assert_eq!(p.vertices().len(), 8);
//! approx::assert_relative_eq!(p.measure(), 2.0 * 2f64.sqrt() * 0.16, max_relative = 1e-9);
//! ```

mod finish;
mod hull;
mod refine;

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::{DMatrix, DVector, Real, Wrench};
use crate::wrench::{Axis, LpWorkspace, Method, Phi, Section, SolverTrouble};
use refine::{collect, refine};

/// A linear subspace of wrench space to project onto: `k x 6` rows, `2 <= k <= 6`.
#[derive(Clone, Debug, PartialEq)]
pub struct Subspace {
    rows: DMatrix,
}

impl Subspace {
    /// The coordinates `axes` of `u_o` (2 to 6 distinct axes), in that order.
    ///
    /// # Errors
    /// Fewer than 2 or more than 6 axes, or a repeated axis.
    pub fn axes(axes: &[Axis]) -> Result<Self> {
        let mut seen = [false; 6];
        for a in axes {
            if std::mem::replace(&mut seen[*a as usize], true) {
                return Err(Error::OutOfRange {
                    what: Subject::Named("projection axes"),
                    value: *a as usize as Real,
                    range: "distinct axes",
                });
            }
        }
        Self::matrix(DMatrix::from_fn(axes.len(), 6, |i, j| {
            if axes[i] as usize == j {
                1.0
            } else {
                0.0
            }
        }))
    }

    /// Any `k x 6` matrix of full row rank, `2 <= k <= 6`: the projection `u -> M u`.
    ///
    /// # Errors
    /// A row count outside `2..=6`, a column count other than 6, a non-finite entry, or rank
    /// below `k`.
    pub fn matrix(rows: DMatrix) -> Result<Self> {
        let k = rows.nrows();
        if rows.ncols() != 6 {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("projection matrix columns"),
                expected: 6,
                got: rows.ncols(),
            });
        }
        if !(2..=6).contains(&k) {
            return Err(Error::OutOfRange {
                what: Subject::Named("projection dimension"),
                value: k as Real,
                range: "2 to 6 rows",
            });
        }
        check_finite(Subject::Named("projection matrix"), rows.as_slice())?;
        let sv = rows.clone().svd(false, false).singular_values;
        if sv.min() <= 1e-12 * sv.max().max(Real::MIN_POSITIVE) {
            return Err(Error::OutOfRange {
                what: Subject::Named("projection matrix rank"),
                value: sv.min(),
                range: "full row rank",
            });
        }
        Ok(Self { rows })
    }

    /// The dimension `k`.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.rows.nrows()
    }

    /// The `k x 6` matrix.
    #[must_use]
    pub fn rows(&self) -> &DMatrix {
        &self.rows
    }

    fn lift(&self, c: &DVector) -> Wrench {
        Wrench::from_iterator((0..6).map(|j| (0..self.dim()).map(|i| self.rows[(i, j)] * c[i]).sum()))
    }

    fn project(&self, u: &Wrench) -> DVector {
        DVector::from_fn(self.dim(), |i, _| (0..6).map(|j| self.rows[(i, j)] * u[j]).sum())
    }
}

/// Options of the projections.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionOptions {
    /// The solver of the support queries.
    pub method: Method,
    /// The relative tolerance: a support point counts as beyond a facet when it exceeds its
    /// offset by more than `rel_tol` times the largest LP scale met.
    pub rel_tol: Real,
    /// The vertex budget: past it the outcome is [`ProjectionOutcome::TooLarge`].
    pub max_vertices: usize,
    /// The facet budget of the inner hull (simplicial facets; in 6-D they grow much faster
    /// than the vertices): past it the outcome is [`ProjectionOutcome::TooLarge`].
    pub max_facets: usize,
}

impl Default for ProjectionOptions {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            rel_tol: 1e-9,
            max_vertices: 2000,
            max_facets: 20_000,
        }
    }
}

/// One facet of a projection: its vertices (indices into [`Polytope::vertices`]; in 2-D the
/// two ends of an edge, counter-clockwise; in 3-D a polygon, counter-clockwise seen from
/// outside; in more dimensions a simplex of a triangulated facet), its outward unit normal
/// and offset (`normal . x <= offset` on the polytope).
#[derive(Clone, Debug, PartialEq)]
pub struct Facet {
    /// Vertex indices.
    pub vertices: Vec<usize>,
    /// Outward unit normal.
    pub normal: DVector,
    /// Offset: the polytope lies in `normal . x <= offset`.
    pub offset: Real,
}

/// An exact bounded projection or section.
#[derive(Clone, Debug, PartialEq)]
pub struct Polytope {
    vertices: Vec<DVector>,
    facets: Vec<Facet>,
    measure: Real,
    tolerance: Real,
}

impl Polytope {
    /// The dimension.
    #[must_use]
    pub fn dim(&self) -> usize {
        self.vertices.first().map_or(0, |v| v.len())
    }

    /// The vertices (in 2-D counter-clockwise).
    #[must_use]
    pub fn vertices(&self) -> &[DVector] {
        &self.vertices
    }

    /// The facets.
    #[must_use]
    pub fn facets(&self) -> &[Facet] {
        &self.facets
    }

    /// Area (2-D), volume (3-D) or `k`-D measure.
    #[must_use]
    pub fn measure(&self) -> Real {
        self.measure
    }

    /// The tolerance of the vertices and facets (each vertex is an LP optimum to it).
    #[must_use]
    pub fn tolerance(&self) -> Real {
        self.tolerance
    }

    /// The support function `max { c . x }` over the vertices.
    #[must_use]
    pub fn support(&self, c: &DVector) -> Real {
        self.vertices
            .iter()
            .map(|v| v.dot(c))
            .fold(Real::NEG_INFINITY, Real::max)
    }

    /// Whether `x` satisfies every facet inequality within the tolerance.
    #[must_use]
    pub fn contains(&self, x: &DVector) -> bool {
        self.facets
            .iter()
            .all(|f| f.normal.dot(x) <= f.offset + self.tolerance)
    }

    /// The radius of the largest ball about the origin inside the polytope: the smallest facet
    /// offset, or 0 when the origin is outside.
    #[must_use]
    pub fn ball_radius(&self) -> Real {
        self.facets
            .iter()
            .map(|f| f.offset)
            .fold(Real::INFINITY, Real::min)
            .max(0.0)
    }

    /// The polytope mirrored through the origin (`-P`).
    #[must_use]
    pub fn negated(&self) -> Self {
        Self {
            vertices: self.vertices.iter().map(|v| -v).collect(),
            facets: self
                .facets
                .iter()
                .map(|f| Facet {
                    vertices: f.vertices.clone(),
                    normal: -&f.normal,
                    offset: f.offset,
                })
                .collect(),
            ..self.clone()
        }
    }
}

/// The outcome of a projection or a section.
#[derive(Clone, Debug, PartialEq)]
pub enum ProjectionOutcome {
    /// Bounded and full-dimensional.
    Bounded(Polytope),
    /// Unbounded: the recession directions found (unit vectors of the subspace).
    Unbounded {
        /// Recession directions.
        rays: Vec<DVector>,
    },
    /// Bounded but flat: its support points span only `dimension` dimensions (measure 0).
    Degenerate {
        /// The affine dimension of the support points.
        dimension: usize,
        /// The support points found.
        points: Vec<DVector>,
    },
    /// Phi (or the section) is empty.
    Infeasible,
    /// A solver gave no verdict.
    SolverTrouble(SolverTrouble),
    /// The vertex or facet budget was reached before the projection was complete.
    TooLarge {
        /// Vertices found when the budget ran out.
        vertices: usize,
        /// The budget.
        limit: usize,
    },
}

/// The projection of Phi onto `sub` (module docs: method and limits).
#[must_use]
pub fn projection(phi: &Phi, sub: &Subspace, opts: &ProjectionOptions) -> ProjectionOutcome {
    projection_signed(phi, sub, opts, 1.0)
}

/// The projection of the admissible external force space `Phi_ext = -Phi` (Eq. 23) onto
/// `sub`: the external wrenches the grasp resists without changing its torques.
#[must_use]
pub fn admissible_external(phi: &Phi, sub: &Subspace, opts: &ProjectionOptions) -> ProjectionOutcome {
    projection_signed(phi, sub, opts, -1.0)
}

fn projection_signed(phi: &Phi, sub: &Subspace, opts: &ProjectionOptions, sign: Real) -> ProjectionOutcome {
    let mut ws = LpWorkspace::default();
    let mut out = Vec::new();
    let mut oracle = |cs: &[DVector]| {
        let dirs: Vec<Wrench> = cs.iter().map(|c| sub.lift(c) * sign).collect();
        phi.support_batch(&dirs, opts.method, &mut ws, &mut out);
        collect(&out, |u| sub.project(u) * sign)
    };
    refine(sub.dim(), &mut oracle, opts)
}

/// A section of Phi (forces at zero moment, or moments at zero force), projected onto `axes`:
/// two or three distinct coordinates of its free half (all three for the whole section).
///
/// # Example
/// ```
/// use forceflow::friction::FrictionModel;
/// use forceflow::grasp::{Contact, FingerState, GraspState};
/// use forceflow::kinematics::Joint;
/// use forceflow::math::{Point3, Vector3};
/// use forceflow::polytope::{section, ProjectionOptions, ProjectionOutcome};
/// use forceflow::wrench::{Axis, Phi, Section};
/// // The lever of the module example, moments about its contact point: every wrench of Phi has
/// // zero moment, so the zero-moment section is all of Phi's forces: the same octagon.
/// let state = GraspState {
///     actuators: vec![],
///     at_limit: vec![],
///     taut_tendons: vec![],
///     torque_tolerance: vec![],
///     fingers: vec![FingerState {
///         joints: vec![Joint::new(Point3::origin(), Vector3::z_axis())],
///         torques: vec![0.5],
///         contacts: vec![Contact::new(0, Point3::new(0.25, 0.0, 0.0), Vector3::y_axis())],
///     }],
///     palm: vec![],
///     friction: FrictionModel::inscribed(0.2, 8).unwrap(),
///     weight: Vector3::zeros(),
///     center_of_gravity: Point3::new(0.25, 0.0, 0.0),
/// };
/// let phi = Phi::new(&state).unwrap();
/// let opts = ProjectionOptions::default();
/// let ProjectionOutcome::Bounded(p) = section(&phi, Section::ZeroMoment, &[Axis::Fx, Axis::Fz], &opts).unwrap() else {
///     panic!()
/// };
/// approx::assert_relative_eq!(p.measure(), 2.0 * 2f64.sqrt() * 0.16, max_relative = 1e-9);
/// // No wrench of Phi has zero force (f_y = 2 N always): the zero-force section is empty.
/// let empty = section(&phi, Section::ZeroForce, &[Axis::Mx, Axis::My, Axis::Mz], &opts).unwrap();
/// assert_eq!(empty, ProjectionOutcome::Infeasible);
/// ```
///
/// # Errors
/// Fewer than two or more than three axes, a repeated axis, or an axis the section pins.
pub fn section(
    phi: &Phi,
    which: Section,
    axes: &[Axis],
    opts: &ProjectionOptions,
) -> Result<ProjectionOutcome> {
    let pinned = which.pinned();
    if let Some(a) = axes.iter().find(|a| pinned[**a as usize]) {
        return Err(Error::OutOfRange {
            what: Subject::Named("section axis (pinned at zero by the section)"),
            value: *a as usize as Real,
            range: "an axis of the section's free half",
        });
    }
    if axes.len() > 3 {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("section axes"),
            expected: 3,
            got: axes.len(),
        });
    }
    let sub = Subspace::axes(axes)?;
    let mut ws = LpWorkspace::default();
    let mut out = Vec::new();
    let mut oracle = |cs: &[DVector]| {
        let dirs: Vec<Wrench> = cs.iter().map(|c| sub.lift(c)).collect();
        phi.section_batch(which, &dirs, opts.method, &mut ws, &mut out);
        collect(&out, |u| sub.project(u))
    };
    Ok(refine(sub.dim(), &mut oracle, opts))
}

/// The robustness indices of a grasp (ref. \[5\] after the paper's Eq. 23).
#[derive(Clone, Debug, PartialEq)]
pub struct Robustness {
    /// The largest origin-centred ball of forces in the zero-moment section of `Phi_ext` (N;
    /// 0 when the origin is outside, the transition case).
    pub force_ball: Real,
    /// The largest origin-centred ball of moments in the zero-force section (N m).
    pub moment_ball: Real,
    /// The volume of `Phi_ext`'s projection onto the forces (N^3), `None` when it is not a
    /// bounded full-dimensional polytope.
    pub force_volume: Option<Real>,
    /// The 6-D projection of `Phi_ext` with moments divided by the characteristic length:
    /// its measure (N^6) is the index of ref. \[5\].
    pub volume_6d: ProjectionOutcome,
}

/// The robustness indices of Phi's admissible external force space, with moments scaled by the
/// characteristic length `length` (m) for the 6-D volume.
///
/// # Example
/// ```
/// use forceflow::geometry::{envelop, EnvelopOptions, Envelopment};
/// use forceflow::grasp::GraspState;
/// use forceflow::math::Point3;
/// use forceflow::paper;
/// use forceflow::polytope::{robustness, ProjectionOptions};
/// use forceflow::wrench::Phi;
/// // The paper's sphere low in the hand, where it is guaranteed to slide up (Fig. 5): the
/// // origin lies outside Phi, so no ball of external forces is resisted.
/// let sphere = paper::sphere(Point3::new(0.038, 0.0, -0.298));
/// let Envelopment::Posture(p) = envelop(&paper::hand(), &sphere, &EnvelopOptions::default()) else {
///     panic!()
/// };
/// let state = GraspState::from_posture(p, &paper::torques(), paper::friction(), sphere.weight(), sphere.center_of_gravity());
/// let r = robustness(&Phi::new(&state).unwrap(), 0.2, &ProjectionOptions::default()).unwrap();
/// assert_eq!(r.force_ball, 0.0);
/// assert!(r.force_volume.unwrap() > 0.0);
/// ```
///
/// # Errors
/// A `length` that is not positive and finite.
pub fn robustness(phi: &Phi, length: Real, opts: &ProjectionOptions) -> Result<Robustness> {
    if !(length.is_finite() && length > 0.0) {
        return Err(Error::OutOfRange {
            what: Subject::Named("characteristic length"),
            value: length,
            range: "positive and finite",
        });
    }
    let ball = |which, axes: &[Axis]| match section(phi, which, axes, opts) {
        // Phi_ext = -Phi: the same ball about the origin.
        Ok(ProjectionOutcome::Bounded(p)) => p.ball_radius(),
        _ => 0.0,
    };
    let forces = Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz])?;
    let force_volume = match admissible_external(phi, &forces, opts) {
        ProjectionOutcome::Bounded(p) => Some(p.measure()),
        ProjectionOutcome::Degenerate { .. } => Some(0.0),
        _ => None,
    };
    let scaled = Subspace::matrix(DMatrix::from_fn(6, 6, |i, j| match (i == j, i < 3) {
        (true, true) => 1.0,
        (true, false) => 1.0 / length,
        _ => 0.0,
    }))?;
    Ok(Robustness {
        force_ball: ball(Section::ZeroMoment, &[Axis::Fx, Axis::Fy, Axis::Fz]),
        moment_ball: ball(Section::ZeroForce, &[Axis::Mx, Axis::My, Axis::Mz]),
        force_volume,
        volume_6d: admissible_external(phi, &scaled, opts),
    })
}
