//! Force-flow diagrams (Definition 3): Theorem 1 at every point of a plane grid of centres of
//! gravity `p_G`.
//!
//! Each cell is one of: `Flow` (every orientation has an enveloping posture and a non-empty,
//! bounded Phi; per chosen axis the Theorem 1 verdict with `{f^min}^min` and `{f^max}^max`),
//! `NoEquilibrium` (Phi is empty for some orientation: the torque command cannot be held in
//! that posture), `Outside` (no enveloping posture for some orientation: `p_G` is outside
//! U_G), or, rarely, `Unbounded` / `SolverTrouble`. Every cell is one [`Theorem1`]
//! accumulation over the orientation set. A scene is validated once ([`ValidScene`]); cells
//! are independent and, with the `parallel` feature, evaluated on the caller's rayon pool (run
//! inside `pool.install` to choose it); the result is identical to a serial run.
//!
//! [`Theorem1`]: crate::sliding::Theorem1

use crate::error::{check_finite, Error, Result, Subject};
use crate::friction::FrictionModel;
use crate::geometry::{EnvelopOptions, Object, OutsideReason};
use crate::grasp::{Command, TorqueTolerance};
use crate::kinematics::Hand;
use crate::math::{Point3, Real, Rotation3, UnitVector3, Vector3};
use crate::sliding::{Sense, SlidingVerdict};
use crate::wrench::{Method, SolverTrouble};

mod cell;
mod robustness;
pub use cell::CellWorkspace;
pub use robustness::{torque_robustness, RobustnessOptions};

/// A plane: a point and two orthonormal in-plane axes. Fields are private: every plane comes
/// from [`Plane::try_new`] or a preset ([`Plane::xy`], [`Plane::xz`], [`Plane::yz`]), so its
/// axes are orthonormal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    origin: Point3,
    u: UnitVector3,
    v: UnitVector3,
}

impl Plane {
    /// The point at in-plane coordinates (0, 0).
    #[must_use]
    pub fn origin(&self) -> Point3 {
        self.origin
    }

    /// First in-plane axis.
    #[must_use]
    pub fn u(&self) -> UnitVector3 {
        self.u
    }

    /// Second in-plane axis.
    #[must_use]
    pub fn v(&self) -> UnitVector3 {
        self.v
    }

    /// A plane from a point and two in-plane axes (any lengths; must be orthogonal).
    ///
    /// # Errors
    /// Zero, non-finite or non-orthogonal axes.
    pub fn try_new(origin: Point3, u: Vector3, v: Vector3) -> Result<Self> {
        check_finite(Subject::Named("plane origin"), origin.coords.as_slice())?;
        let unit = |w: Vector3, what: &'static str| {
            check_finite(Subject::Named(what), w.as_slice())?;
            crate::math::try_unit(w).ok_or(Error::ZeroVector {
                what: Subject::Named(what),
            })
        };
        let (u, v) = (unit(u, "plane axis u")?, unit(v, "plane axis v")?);
        if u.dot(&v).abs() > 1e-9 {
            return Err(Error::OutOfRange {
                what: Subject::Named("plane axes u . v"),
                value: u.dot(&v),
                range: "0 (orthogonal axes)",
            });
        }
        Ok(Self { origin, u, v })
    }

    /// The plane `z = z` with axes x, y (the top views of the paper).
    #[must_use]
    pub fn xy(z: Real) -> Self {
        Self {
            origin: Point3::new(0.0, 0.0, z),
            u: Vector3::x_axis(),
            v: Vector3::y_axis(),
        }
    }

    /// The plane `y = y` with axes x, z (the side view of the paper).
    #[must_use]
    pub fn xz(y: Real) -> Self {
        Self {
            origin: Point3::new(0.0, y, 0.0),
            u: Vector3::x_axis(),
            v: Vector3::z_axis(),
        }
    }

    /// The plane `x = x` with axes y, z.
    #[must_use]
    pub fn yz(x: Real) -> Self {
        Self {
            origin: Point3::new(x, 0.0, 0.0),
            u: Vector3::y_axis(),
            v: Vector3::z_axis(),
        }
    }

    /// The world plane named `xy`, `xz` or `yz` at `offset` along its normal, with its axes'
    /// names: the two in-plane ones (u, v), then the normal's.
    ///
    /// ```
    /// use forceflow::diagram::Plane;
    /// use forceflow::math::Point3;
    /// let (plane, names) = Plane::named("xz", 0.1).unwrap();
    /// assert_eq!(names, ["x", "z", "y"]);
    /// assert_eq!(plane.at(0.2, -0.3), Point3::new(0.2, 0.1, -0.3));
    /// assert!(Plane::named("zx", 0.0).is_none());
    /// ```
    #[must_use]
    pub fn named(name: &str, offset: Real) -> Option<(Self, [&'static str; 3])> {
        match name {
            "xy" => Some((Self::xy(offset), ["x", "y", "z"])),
            "xz" => Some((Self::xz(offset), ["x", "z", "y"])),
            "yz" => Some((Self::yz(offset), ["y", "z", "x"])),
            _ => None,
        }
    }

    /// The world point at in-plane coordinates `(a, b)`.
    #[must_use]
    pub fn at(&self, a: Real, b: Real) -> Point3 {
        self.origin + self.u.into_inner() * a + self.v.into_inner() * b
    }
}

/// An `n x n` grid on a plane: points `lo + (hi - lo) i / (n - 1)` per axis, both ends included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The plane.
    pub plane: Plane,
    /// Range of the first in-plane coordinate.
    pub u_range: (Real, Real),
    /// Range of the second in-plane coordinate.
    pub v_range: (Real, Real),
    /// Points per axis (>= 2).
    pub n: usize,
}

impl Grid {
    /// In-plane coordinates of grid index `k` on a range.
    pub(crate) fn coord(range: (Real, Real), k: usize, n: usize) -> Real {
        range.0 + (range.1 - range.0) * k as Real / (n - 1) as Real
    }

    /// The in-plane coordinates `(u, v)` of cell `(i, j)`.
    #[must_use]
    pub fn coords(&self, i: usize, j: usize) -> (Real, Real) {
        (
            Self::coord(self.u_range, i, self.n),
            Self::coord(self.v_range, j, self.n),
        )
    }

    /// The world point of cell `(i, j)` (`i` along `u`, `j` along `v`).
    #[must_use]
    pub fn point(&self, i: usize, j: usize) -> Point3 {
        let (u, v) = self.coords(i, j);
        self.plane.at(u, v)
    }

    /// Where `solid` (a palm's collision geometry: [`crate::kinematics::Hand::palm_solid`])
    /// crosses the plane, for a picture ([`crate::render::diagram_svg_with_palm`]): rectangles
    /// `[u0, u1, v0, v1]` over the grid's range widened by half a cell on each side (the plotted
    /// frame), from `per_cell` samples per cell pitch along each axis, each sample inside when
    /// its centre is ([`crate::kinematics::LinkSolid::contains`]). A drawing, accurate to a
    /// sample's size, not a bound.
    #[must_use]
    pub fn section(&self, solid: &crate::kinematics::LinkSolid, per_cell: usize) -> Vec<[Real; 4]> {
        let (n, per) = (self.n.max(2), per_cell.clamp(1, 64));
        let widen = |r: (Real, Real)| {
            let half = 0.5 * (r.1 - r.0) / (n - 1) as Real;
            (r.0 - half, r.1 + half)
        };
        let (u, v) = (widen(self.u_range), widen(self.v_range));
        let m = n * per;
        let (hu, hv) = ((u.1 - u.0) / m as Real, (v.1 - v.0) / m as Real);
        let mut out = Vec::new();
        for j in 0..m {
            let vc = v.0 + (j as Real + 0.5) * hv;
            let mut start = None;
            for i in 0..=m {
                let inside = i < m && solid.contains(&self.plane.at(u.0 + (i as Real + 0.5) * hu, vc));
                match (inside, start) {
                    (true, None) => start = Some(i),
                    (false, Some(a)) => {
                        let (u0, u1) = (u.0 + a as Real * hu, u.0 + i as Real * hu);
                        let (v0, v1) = (vc - 0.5 * hv, vc + 0.5 * hv);
                        // A run under the same run of the row below grows it.
                        match out
                            .iter_mut()
                            .rev()
                            .find(|r: &&mut [Real; 4]| r[0] == u0 && r[1] == u1)
                        {
                            Some(r) if (r[3] - v0).abs() <= 1e-9 * hv => r[3] = v1,
                            _ => out.push([u0, u1, v0, v1]),
                        }
                        start = None;
                    }
                    _ => {}
                }
            }
        }
        out
    }
}

/// A named direction in which Theorem 1 is tested.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowAxis {
    /// The name used in reports (`"x"`, `"y"`, ...).
    pub name: String,
    /// The direction.
    pub dir: UnitVector3,
}

impl FlowAxis {
    /// The world axes x, y, z by name.
    #[must_use]
    pub fn world(name: &str) -> Option<Self> {
        let dir = match name {
            "x" => Vector3::x_axis(),
            "y" => Vector3::y_axis(),
            "z" => Vector3::z_axis(),
            _ => return None,
        };
        Some(Self {
            name: name.into(),
            dir,
        })
    }
}

/// Everything a force-flow analysis needs: the hand and its torque command, the object, the
/// friction model and the orientation set.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The hand.
    pub hand: Hand,
    /// The torque command: per joint, or per actuator (a coupled hand takes one torque per
    /// actuator; [`Command::for_hand`]).
    pub torques: Command,
    /// The object (its pose is replaced by each `p_G` and orientation).
    pub object: Object,
    /// The friction model.
    pub friction: FrictionModel,
    /// Object orientations (Theorem 1 takes min and max over them); must not be empty.
    pub orientations: Vec<Rotation3>,
    /// Envelopment options (palm contacts).
    pub envelop: EnvelopOptions,
    /// The solver.
    pub method: Method,
    /// Orientations in which the object would cross the palm (its plane, or its geometry:
    /// `reaches_palm`, `penetrates_palm`) at a `p_G` are impossible there (the palm stops the
    /// object before it turns that far): with this set they are skipped,
    /// and a cell is outside U_G for that reason only when every orientation crosses. Off (the
    /// paper's figures), one crossing orientation puts the cell outside U_G. Every other
    /// failure (cannot reach, joint limit, penetration, no equilibrium) decides either way.
    pub skip_palm_crossing: bool,
    /// How far the applied torques may stray from the command: with it every verdict holds
    /// for every command in the box `tau +- delta` (Phi over the box is one polytope, the
    /// torques bounded variables of the same LP); `None` for the exact command.
    pub torque_tolerance: Option<TorqueTolerance>,
}

/// One axis of a flow cell.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisFlow {
    /// Axis name.
    pub name: String,
    /// Theorem 1 on that axis.
    pub verdict: SlidingVerdict,
    /// Whether the verdict also holds for the exact Coulomb cone at every orientation of a
    /// certification set ([`crate::certify`]); `None` until certified.
    pub certainty: Option<Certainty>,
}

/// How far a Theorem 1 verdict holds ([`crate::certify`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Certainty {
    /// The arrow holds for the exact Coulomb cone and every orientation of the set.
    Certified,
    /// The arrow holds for the scene's friction model and orientations only.
    ModelOnly,
    /// No arrow: Theorem 1 case (ii), nothing to certify.
    NoArrow,
}

impl AxisFlow {
    /// `"+"`, `"-"` or `"o"`.
    #[must_use]
    pub fn symbol(&self) -> &'static str {
        match self.verdict.slides {
            Some(Sense::Positive) => "+",
            Some(Sense::Negative) => "-",
            None => "o",
        }
    }
}

/// The state of one `p_G`.
#[derive(Clone, Debug, PartialEq)]
pub enum CellState {
    /// Theorem 1 applies.
    Flow {
        /// Verdict per chosen axis.
        axes: Vec<AxisFlow>,
        /// `{f^min}^min` of the world force components x, y, z.
        force_min: Vector3,
        /// `{f^max}^max` of the world force components x, y, z.
        force_max: Vector3,
    },
    /// Phi is empty for this orientation: no equilibrium can hold the torque command.
    NoEquilibrium {
        /// Orientation index.
        orientation: usize,
    },
    /// No enveloping posture for this orientation.
    Outside {
        /// Orientation index.
        orientation: usize,
        /// Why.
        reason: OutsideReason,
    },
    /// Phi is unbounded along a tested direction (palm contacts can do this).
    Unbounded {
        /// Orientation index.
        orientation: usize,
    },
    /// A solver answered for this orientation only at reduced accuracy: the cell has no
    /// verdict ([`crate::sliding::SlidingOutcome::Undetermined`]).
    Undetermined {
        /// Orientation index.
        orientation: usize,
        /// Why.
        reason: crate::sliding::UndeterminedReason,
    },
    /// A solver gave no verdict.
    SolverTrouble {
        /// Orientation index.
        orientation: usize,
        /// What went wrong.
        trouble: SolverTrouble,
    },
}

impl CellState {
    /// Every [`CellState::code`], in the order of the variants.
    pub const CODES: [&'static str; 6] = [
        "flow",
        "no_equilibrium",
        "outside",
        "unbounded",
        "undetermined",
        "solver_trouble",
    ];

    /// `"flow"`, `"no_equilibrium"`, `"outside"`, `"unbounded"`, `"undetermined"`,
    /// `"solver_trouble"`.
    #[must_use]
    pub fn code(&self) -> &'static str {
        match self {
            CellState::Flow { .. } => "flow",
            CellState::NoEquilibrium { .. } => "no_equilibrium",
            CellState::Outside { .. } => "outside",
            CellState::Unbounded { .. } => "unbounded",
            CellState::Undetermined { .. } => "undetermined",
            CellState::SolverTrouble { .. } => "solver_trouble",
        }
    }

    /// The verdict symbol of axis `name`, for flow cells.
    #[must_use]
    pub fn symbol(&self, name: &str) -> Option<&'static str> {
        match self {
            CellState::Flow { axes, .. } => axes.iter().find(|a| a.name == name).map(AxisFlow::symbol),
            _ => None,
        }
    }
}

/// One cell of a diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Index along `u`.
    pub i: usize,
    /// Index along `v`.
    pub j: usize,
    /// The centre of gravity.
    pub p_g: Point3,
    /// What Theorem 1 says there.
    pub state: CellState,
}

/// A force-flow diagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagram {
    /// The grid.
    pub grid: Grid,
    /// The tested axes, in order.
    pub axes: Vec<FlowAxis>,
    /// Cells, `j` major then `i` (row by row along `v`).
    pub cells: Vec<Cell>,
    /// In a certified diagram ([`crate::certify::certified_diagram`]), the number of
    /// orientations its arrows were checked at under the exact Coulomb cone; `None` otherwise.
    pub certified_orientations: Option<usize>,
    /// Per cell, the relative torque error its verdict survives ([`torque_robustness`]);
    /// empty until computed. The JSON writes it as `torque_robustness`, the SVG as the
    /// arrows' weight.
    pub robustness: Vec<Option<Real>>,
}

impl Diagram {
    /// The number of cells in each state, for every code of [`CellState::CODES`] (zeros
    /// included): the summary of a diagram, reduced-accuracy cells counted as `"undetermined"`.
    #[must_use]
    pub fn state_counts(&self) -> Vec<(&'static str, usize)> {
        CellState::CODES
            .iter()
            .map(|&code| (code, self.cells.iter().filter(|c| c.state.code() == code).count()))
            .collect()
    }
}

/// A scene checked once ([`Scene::validate`]): what diagrams, pipes and cell evaluations take,
/// so that no cell repeats the checks.
#[derive(Clone, Debug)]
pub struct ValidScene(Scene);

impl Scene {
    /// Checks the scene: a non-empty orientation set of finite rotations and a finite command
    /// that fits the hand ([`Command::for_hand`], which also puts it in the hand's form).
    ///
    /// # Errors
    /// [`Error::DimensionMismatch`] or [`Error::NonFinite`], naming the orientation or finger;
    /// [`Error::Coupling`] for a per-joint command of a coupled hand.
    pub fn validate(mut self) -> Result<ValidScene> {
        if self.orientations.is_empty() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("orientation set"),
                expected: 1,
                got: 0,
            });
        }
        for (index, r) in self.orientations.iter().enumerate() {
            check_finite(Subject::Orientation { index }, r.coords.as_slice())?;
        }
        self.torques = self.torques.for_hand(&self.hand)?;
        if let Some(t) = &self.torque_tolerance {
            t.check(self.hand.actuators().len())?;
        }
        Ok(ValidScene(self))
    }
}

impl ValidScene {
    /// The scene.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.0
    }

    /// Theorem 1 at one `p_G` over the scene's orientations, for `axes` (Definition 3's cell).
    ///
    /// # Errors
    /// A non-finite `p_G`.
    pub fn evaluate(&self, p_g: &Point3, axes: &[FlowAxis]) -> Result<CellState> {
        self.evaluate_in(p_g, axes, &mut CellWorkspace::default())
    }

    /// [`ValidScene::evaluate`] with storage the caller owns and reuses (no allocation per call
    /// once it has grown, besides the returned verdicts).
    ///
    /// # Errors
    /// A non-finite `p_G`.
    pub fn evaluate_in(&self, p_g: &Point3, axes: &[FlowAxis], ws: &mut CellWorkspace) -> Result<CellState> {
        check_finite(Subject::Named("p_G"), p_g.coords.as_slice())?;
        cell::evaluate_in(&self.0, p_g, axes, ws)
    }
}

/// Computes a force-flow diagram. With the `parallel` feature, cells are spread over the
/// current rayon pool (the caller's, inside `pool.install`); the result is the same as a serial
/// run, cell for cell.
///
/// # Errors
/// A grid with fewer than 2 points per axis, non-finite ranges, or more cells than
/// [`crate::limits::MAX_GRID_CELLS`].
pub fn force_flow(scene: &ValidScene, grid: &Grid, axes: &[FlowAxis]) -> Result<Diagram> {
    if grid.n < 2 {
        return Err(Error::OutOfRange {
            what: Subject::Named("grid n"),
            value: grid.n as Real,
            range: ">= 2",
        });
    }
    check_finite(
        Subject::Named("grid ranges"),
        &[grid.u_range.0, grid.u_range.1, grid.v_range.0, grid.v_range.1],
    )?;
    crate::error::check_size(
        Subject::Named("grid cells (n * n)"),
        (grid.n as u64).saturating_mul(grid.n as u64),
        crate::limits::MAX_GRID_CELLS as u64,
    )?;
    let n = grid.n;
    let one = |ws: &mut CellWorkspace, k: usize| -> Result<Cell> {
        let (i, j) = (k % n, k / n);
        let p_g = grid.point(i, j);
        Ok(Cell {
            i,
            j,
            p_g,
            state: cell::evaluate_in(&scene.0, &p_g, axes, ws)?,
        })
    };
    #[cfg(feature = "parallel")]
    let cells = {
        use rayon::prelude::*;
        (0..n * n)
            .into_par_iter()
            .map_init(CellWorkspace::default, one)
            .collect::<Result<Vec<_>>>()?
    };
    #[cfg(not(feature = "parallel"))]
    let cells = {
        let mut ws = CellWorkspace::default();
        (0..n * n).map(|k| one(&mut ws, k)).collect::<Result<Vec<_>>>()?
    };
    Ok(Diagram {
        grid: *grid,
        axes: axes.to_vec(),
        cells,
        certified_orientations: None,
        robustness: Vec::new(),
    })
}
