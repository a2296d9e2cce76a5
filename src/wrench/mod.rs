//! The wrench set Phi (Eq. 11-22, Fig. 4): every object wrench a torque command can produce.
//!
//! For a posture with contacts `p_ij` on links, cone generators `V_ij`, the torque command `tau`,
//! the weight `Mg` and the centre of gravity `r_G`:
//!
//! ```text
//! Phi = { u_o = [ sum f_ij + Mg ; sum (p_ij - r_G) x f_ij ] :  tau = J^T V lambda,  lambda >= 0 }
//! ```
//!
//! (Eq. 21-22; with the exact Coulomb cone, `f_ij` ranges over the cone and `tau = J^T f`.)
//! Phi is a convex polyhedron (possibly unbounded, possibly empty). Its support function in a
//! 6-D direction `d` is the LP `h(d) = max d^T u_o` over it.
//!
//! Outcomes are typed ([`SupportOutcome`], [`PhiOutcome`]): bounded values, unbounded with a
//! recession ray of Phi, infeasible (no contact forces inside the cones hold the torque command:
//! the fingers cannot stay in contact), or [`SolverTrouble`], never a number.
//!
//! Two solvers: [`Method::Simplex`], exact per-finger dense simplex (the torque constraints are
//! block-diagonal per finger, Eq. 15, 17, so each extreme is a sum of per-finger extremes), and
//! [`Method::Clarabel`], the whole problem as one LP (or SOCP for the exact cone) solved by
//! clarabel's interior-point method, kept as the reference and for the exact cone.

mod assemble;
mod conic;
mod outcome;
pub(crate) mod simplex;

pub use assemble::{Contact, FingerState, GraspState, PalmContact};
pub use outcome::{Accuracy, Axis, Bound, Extremes, Membership, PhiOutcome, SolverTrouble, SupportOutcome};

use crate::error::Result;
use crate::math::{Real, Wrench};
use assemble::Block;

/// Which solver computes Phi's support function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// The per-finger dense simplex where every contact is polyhedral, clarabel otherwise.
    #[default]
    Auto,
    /// Exact per-finger dense simplex (polyhedral cones only; an exact cone falls back to
    /// clarabel).
    Simplex,
    /// clarabel's interior-point method on the whole problem.
    Clarabel,
}

/// The wrench set Phi of one posture under one torque command, ready for queries.
#[derive(Clone, Debug)]
pub struct Phi {
    blocks: Vec<Block>,
    offset: Wrench,
    polyhedral: bool,
    scratch: assemble::AssembleScratch,
}

/// What every direction of one multi-direction solve needs to know.
pub(crate) enum Global {
    Infeasible,
    Trouble(SolverTrouble),
}

impl Phi {
    /// Validates a grasp state and assembles its Phi.
    ///
    /// # Errors
    /// Any invalid input: see [`GraspState`].
    pub fn new(state: &GraspState) -> Result<Self> {
        let mut phi = Self {
            blocks: Vec::new(),
            offset: Wrench::zeros(),
            polyhedral: true,
            scratch: Default::default(),
        };
        phi.rebuild(state)?;
        Ok(phi)
    }

    /// Re-assembles this Phi for another grasp state, reusing its storage (for loops over many
    /// postures: no allocation once the buffers have grown). On error `self` is left empty.
    ///
    /// # Errors
    /// As [`Phi::new`].
    pub fn rebuild(&mut self, state: &GraspState) -> Result<()> {
        match assemble::assemble_into(state, &mut self.blocks, &mut self.scratch) {
            Ok(offset) => {
                self.offset = offset;
                self.polyhedral = self.blocks.iter().all(|b| b.soc.is_empty());
                Ok(())
            }
            Err(e) => {
                self.blocks.clear();
                self.offset = Wrench::zeros();
                Err(e)
            }
        }
    }

    /// `[Mg; 0]`: the part of every `u_o` that does not depend on the contact forces.
    #[must_use]
    pub fn offset(&self) -> Wrench {
        self.offset
    }

    /// True when every contact has a polyhedral cone (the simplex path applies).
    #[must_use]
    pub fn is_polyhedral(&self) -> bool {
        self.polyhedral
    }

    /// The support function `h(d) = max { d^T u_o : u_o in Phi }`.
    #[must_use]
    pub fn support(&self, d: &Wrench) -> SupportOutcome {
        self.support_with(d, Method::Auto)
    }

    /// [`Phi::support`] with a chosen solver.
    #[must_use]
    pub fn support_with(&self, d: &Wrench, method: Method) -> SupportOutcome {
        match self.solve_dirs(std::slice::from_ref(d), method) {
            Ok(mut v) => v.pop().expect("one direction in, one out"),
            Err(Global::Infeasible) => SupportOutcome::Infeasible,
            Err(Global::Trouble(t)) => SupportOutcome::SolverTrouble(t),
        }
    }

    /// The twelve axis extremes: min and max of `f_x, f_y, f_z, m_x, m_y, m_z` over Phi.
    #[must_use]
    pub fn extremes(&self) -> PhiOutcome {
        self.extremes_with(Method::Auto)
    }

    /// [`Phi::extremes`] with a chosen solver.
    #[must_use]
    pub fn extremes_with(&self, method: Method) -> PhiOutcome {
        let dirs: Vec<Wrench> = (0..12)
            .map(|k| {
                let sign = if k % 2 == 0 { -1.0 } else { 1.0 };
                Wrench::ith(k / 2, sign)
            })
            .collect();
        match self.solve_dirs(&dirs, method) {
            Ok(s) => PhiOutcome::from_supports(&s),
            Err(Global::Infeasible) => PhiOutcome::Infeasible,
            Err(Global::Trouble(t)) => PhiOutcome::SolverTrouble(t),
        }
    }

    /// Whether Phi contains the origin: the torque command can hold the object at rest in this
    /// posture (Fig. 4(a)).
    #[must_use]
    pub fn contains_origin(&self) -> Membership {
        conic::contains_origin(&self.blocks, &self.offset)
    }

    /// The support function in several directions at once (one feasibility solve per finger on
    /// the simplex path).
    pub(crate) fn solve_dirs(
        &self,
        dirs: &[Wrench],
        method: Method,
    ) -> std::result::Result<Vec<SupportOutcome>, Global> {
        let mut out = Vec::with_capacity(dirs.len());
        self.solve_dirs_into(dirs, method, &mut LpScratch::default(), &mut out)?;
        Ok(out)
    }

    /// [`Phi::solve_dirs`] into reused storage (the diagram's hot loop).
    pub(crate) fn solve_dirs_into(
        &self,
        dirs: &[Wrench],
        method: Method,
        ws: &mut LpScratch,
        out: &mut Vec<SupportOutcome>,
    ) -> std::result::Result<(), Global> {
        let simplex = match method {
            Method::Auto | Method::Simplex => self.polyhedral,
            Method::Clarabel => false,
        };
        if simplex {
            self.simplex_dirs(dirs, ws, out)
        } else {
            *out = conic::solve_dirs(&self.blocks, &self.offset, dirs)?;
            Ok(())
        }
    }

    fn simplex_dirs(
        &self,
        dirs: &[Wrench],
        ws: &mut LpScratch,
        out: &mut Vec<SupportOutcome>,
    ) -> std::result::Result<(), Global> {
        // `out` accumulates: Bounded (value, point) per direction until a block is unbounded.
        out.clear();
        out.extend(dirs.iter().map(|d| SupportOutcome::Bounded {
            value: d.dot(&self.offset),
            point: self.offset,
            accuracy: Accuracy::Full,
        }));
        let LpScratch { scratch, fb, c } = ws;
        for b in &self.blocks {
            if !simplex::phase1_into(&b.torque_map, &b.tau, b.cols(), fb, scratch) {
                return Err(Global::Infeasible);
            }
            let n = fb.cols();
            for (d, o) in dirs.iter().zip(out.iter_mut()) {
                if matches!(o, SupportOutcome::Unbounded { .. }) {
                    continue;
                }
                c.clear();
                c.extend(b.wrench.iter().map(|w| -w.dot(d)));
                match fb.solve(c, scratch) {
                    simplex::Solved::Optimal(v) => {
                        if let SupportOutcome::Bounded { value, point, .. } = o {
                            *value -= v;
                            for (j, x) in scratch.basic(n) {
                                *point += b.wrench[j] * x;
                            }
                        }
                    }
                    simplex::Solved::Unbounded(j) => {
                        let ray = scratch.ray(n, j).map(|(i, x)| b.wrench[i] * x).sum();
                        *o = SupportOutcome::Unbounded {
                            ray,
                            accuracy: Accuracy::Full,
                        };
                    }
                }
            }
        }
        Ok(())
    }
}

/// Reusable storage of the simplex path.
#[derive(Clone, Debug, Default)]
pub(crate) struct LpScratch {
    scratch: simplex::Scratch,
    fb: simplex::FeasibleBasis,
    c: Vec<Real>,
}
