//! The storage every solve on the fast paths reuses: the simplex's and the exact cone's.

use super::exact::scratch::ExactScratch;
use super::simplex::{FeasibleBasis, Scratch};
use crate::math::Real;

/// Storage of the simplex path that a caller owns and reuses across queries (no allocation once
/// it has grown). One per thread: it is plain data, so a planner keeps one per worker.
#[derive(Clone, Debug, Default)]
pub struct LpWorkspace {
    pub(crate) scratch: Scratch,
    pub(crate) fb: FeasibleBasis,
    pub(crate) c: Vec<Real>,
    pub(crate) dense: Vec<Real>,
    pub(crate) rhs: Vec<Real>,
    pub(crate) exact: ExactScratch,
    pub(crate) verify: super::verify::Scratch,
}
