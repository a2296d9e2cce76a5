//! The exact path's reused storage and the data it holds per Coulomb contact: plain data,
//! shared by the path's steps (`mod.rs`, `certificate.rs`, `kkt.rs`) and owned by the caller's
//! [`crate::wrench::LpWorkspace`].

use crate::math::{Real, Vector3};

/// One Coulomb contact's place in the active set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Soc {
    /// No force.
    Off,
    /// Force `beta (n + mu e(phi))` on the cone's surface; `cs = (cos phi, sin phi)`.
    Slide { beta: Real, cs: (Real, Real) },
    /// Force strictly inside the cone.
    Stick(Vector3),
}

/// One Coulomb contact of a block: torque rows per unit force, wrench columns, cone frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SocData {
    pub(crate) first: usize,
    pub(crate) n: Vector3,
    pub(crate) t1: Vector3,
    pub(crate) t2: Vector3,
    pub(crate) mu: Real,
}

/// Reused storage of the exact path.
#[derive(Clone, Debug, Default)]
pub(crate) struct ExactScratch {
    pub(crate) soc: Vec<SocData>,
    /// Per Coulomb contact and row `k`: `a_ck` with torque row `k` = `a_ck . f_c`.
    pub(crate) a: Vec<Vector3>,
    pub(crate) q: Vec<Vector3>,
    pub(crate) c_lin: Vec<Real>,
    pub(crate) state: Vec<Soc>,
    pub(crate) lin: Vec<Option<Real>>,
    pub(crate) y: Vec<Real>,
    pub(crate) z: Vec<Real>,
    pub(crate) z_start: Vec<Real>,
    pub(crate) res: Vec<Real>,
    pub(crate) res_scale: Vec<Real>,
    pub(crate) jac: Vec<Real>,
    pub(crate) dz: Vec<Real>,
    pub(crate) outer: Vec<Real>,
    pub(crate) piv: Vec<usize>,
    pub(crate) forces: Vec<Vector3>,
    pub(crate) edges_at: Vec<usize>,
    /// Per Coulomb contact: `slide_dirs` at its azimuth (sliding contacts).
    pub(crate) trig: Vec<(Vector3, Vector3, Vector3)>,
    /// The block's rows with a non-zero entry (a joint beyond every contact has none: its
    /// torque must be zero, which phase 1 checked), their torques and explicit columns.
    pub(crate) rows: Vec<usize>,
    pub(crate) tau: Vec<Real>,
    pub(crate) lin_a: Vec<Real>,
    pub(crate) y_start: Vec<Real>,
    pub(crate) resid: Vec<Real>,
    /// The enclosures' storage.
    pub(crate) enc: super::enclose::EncloseScratch,
}

/// The force of a sliding contact per unit `beta`, and its derivative in `phi` over `mu`.
pub(crate) fn slide_dirs(s: &SocData, (c, si): (Real, Real)) -> (Vector3, Vector3, Vector3) {
    let e = s.t1 * c + s.t2 * si;
    let e_perp = s.t2 * c - s.t1 * si;
    (s.n + e * s.mu, e, e_perp)
}
