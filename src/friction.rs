//! Friction cones (Eq. 7-10, Fig. 3): the inscribed and circumscribed L-edge pyramids, the exact
//! Coulomb cone, and explicit generators per contact.
//!
//! **Tangent basis.** For an inward normal `n`, `t1 = normalize(e x n)` where `e` is the world
//! axis least aligned with `n` (smallest `|n_i|`, the lowest index on ties), and
//! `t2 = n x t1`. Edge `l` (0-based) of an L-edge pyramid points along
//! `n + mu' (cos(2 pi l / L) t1 + sin(2 pi l / L) t2)`, normalized, with `mu' = mu` for the
//! inscribed pyramid (edges on the Coulomb cone) and `mu' = mu / cos(pi / L)` for the
//! circumscribed one (faces tangent to it).

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::{Real, UnitVector3, Vector3};

/// Which cone models Coulomb friction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde-serialize", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde-serialize", serde(rename_all = "lowercase"))]
pub enum ConeKind {
    /// L-edge pyramid with its edges on the Coulomb cone (the paper's; inside the true cone).
    Inscribed,
    /// L-edge pyramid with its faces tangent to the Coulomb cone (contains the true cone).
    Circumscribed,
    /// The exact Coulomb cone `|f_t| <= mu f_n` (solved as an SOCP).
    Exact,
}

impl ConeKind {
    /// The cone of a name as the tools and the snapshot format write it: `inscribed`,
    /// `circumscribed` or `exact`.
    ///
    /// ```
    /// use forceflow::friction::ConeKind;
    /// assert_eq!(ConeKind::from_name("exact"), Some(ConeKind::Exact));
    /// assert_eq!(ConeKind::from_name("Inscribed"), None);
    /// ```
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "inscribed" => Some(ConeKind::Inscribed),
            "circumscribed" => Some(ConeKind::Circumscribed),
            "exact" => Some(ConeKind::Exact),
            _ => None,
        }
    }
}

/// A friction model: coefficient, cone kind and, for pyramids, the number of edges `L`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrictionModel {
    mu: Real,
    edges: usize,
    kind: ConeKind,
}

impl FrictionModel {
    /// A validated friction model. `edges` is ignored (but still checked) for
    /// [`ConeKind::Exact`].
    ///
    /// # Errors
    /// `mu` negative or non-finite, `edges < 3`, or `edges` past
    /// [`limits::MAX_EDGES`](crate::limits::MAX_EDGES).
    pub fn try_new(mu: Real, edges: usize, kind: ConeKind) -> Result<Self> {
        crate::error::check_size(
            Subject::Named("pyramid edges"),
            edges as u64,
            crate::limits::MAX_EDGES as u64,
        )?;
        check_finite(Subject::Named("friction coefficient mu"), &[mu])?;
        if mu < 0.0 {
            return Err(Error::NegativeFriction { mu });
        }
        if edges < 3 {
            return Err(Error::TooFewEdges { edges });
        }
        Ok(Self { mu, edges, kind })
    }

    /// The paper's model: inscribed pyramid.
    ///
    /// # Errors
    /// As [`FrictionModel::try_new`].
    pub fn inscribed(mu: Real, edges: usize) -> Result<Self> {
        Self::try_new(mu, edges, ConeKind::Inscribed)
    }

    /// Friction coefficient.
    #[must_use]
    pub fn mu(&self) -> Real {
        self.mu
    }

    /// Number of pyramid edges `L`.
    #[must_use]
    pub fn edges(&self) -> usize {
        self.edges
    }

    /// The cone kind.
    #[must_use]
    pub fn kind(&self) -> ConeKind {
        self.kind
    }

    /// The same coefficient and edge count with another cone kind.
    #[must_use]
    pub fn with_kind(self, kind: ConeKind) -> Self {
        Self { kind, ..self }
    }

    /// The unit edges `V_ij` of the pyramid at a contact with inward normal `normal` (Eq. 7-9),
    /// or `None` for the exact Coulomb cone, which has no edges.
    #[must_use]
    pub fn generators(&self, normal: &UnitVector3) -> Option<Vec<UnitVector3>> {
        match self.kind {
            ConeKind::Inscribed | ConeKind::Circumscribed => {
                Some(pyramid(normal, self.edge_mu(), self.edges))
            }
            ConeKind::Exact => None,
        }
    }

    /// The tangential reach `mu'` of the pyramid's edges: `mu` inscribed, `mu / cos(pi / L)`
    /// circumscribed (and `mu` for the exact cone).
    #[must_use]
    pub fn edge_mu(&self) -> Real {
        self.edge_mu_of(self.mu)
    }

    /// [`FrictionModel::edge_mu`] for a contact with its own coefficient `mu`.
    #[must_use]
    pub fn edge_mu_of(&self, mu: Real) -> Real {
        match self.kind {
            ConeKind::Circumscribed => mu / (std::f64::consts::PI / self.edges as Real).cos(),
            ConeKind::Inscribed | ConeKind::Exact => mu,
        }
    }
}

/// The deterministic tangent basis `(t1, t2)` of the module docs.
#[must_use]
pub(crate) fn tangent_basis(n: &UnitVector3) -> (UnitVector3, UnitVector3) {
    let a = n.abs();
    let idx = if a.x <= a.y && a.x <= a.z {
        0
    } else if a.y <= a.z {
        1
    } else {
        2
    };
    let e = Vector3::ith(idx, 1.0);
    let t1 = UnitVector3::new_normalize(e.cross(n));
    let t2 = UnitVector3::new_normalize(n.cross(&t1));
    (t1, t2)
}

/// Unit edges of the L-edge pyramid of half-opening `atan(mu_edge)` about `n`.
#[must_use]
pub(crate) fn pyramid(n: &UnitVector3, mu_edge: Real, edges: usize) -> Vec<UnitVector3> {
    let (t1, t2) = tangent_basis(n);
    unit_circle(edges)
        .map(|(c, s)| UnitVector3::new_unchecked(edge(n, &t1, &t2, mu_edge, c, s)))
        .collect()
}

/// `(cos, sin)` of the edge angles `2 pi l / L`, `l = 0..L`.
pub(crate) fn unit_circle(edges: usize) -> impl Iterator<Item = (Real, Real)> {
    (0..edges).map(move |l| {
        let th = 2.0 * std::f64::consts::PI * l as Real / edges as Real;
        (th.cos(), th.sin())
    })
}

/// The unit edge `normalize(n + mu' (c t1 + s t2))`.
pub(crate) fn edge(
    n: &UnitVector3,
    t1: &UnitVector3,
    t2: &UnitVector3,
    mu_edge: Real,
    c: Real,
    s: Real,
) -> Vector3 {
    (n.into_inner() + (t1.into_inner() * c + t2.into_inner() * s) * mu_edge).normalize()
}

/// Worst-direction loss of the inscribed pyramid: `1 - cos(pi / L)`, the fraction of the
/// Coulomb cone's tangential capacity lost in the direction between two edges.
#[must_use]
pub fn inscribed_worst_loss(edges: usize) -> Real {
    1.0 - (std::f64::consts::PI / edges as Real).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        let n = UnitVector3::new_normalize(Vector3::new(-0.6, 0.0, 0.8));
        let (t1, t2) = tangent_basis(&n);
        approx::assert_abs_diff_eq!(t1.dot(&n), 0.0, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(t2.dot(&n), 0.0, epsilon = 1e-15);
        approx::assert_abs_diff_eq!(t1.cross(&t2).dot(&n), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn bad_models_are_errors() {
        assert!(matches!(
            FrictionModel::inscribed(-0.1, 8),
            Err(Error::NegativeFriction { .. })
        ));
        assert!(matches!(
            FrictionModel::inscribed(0.1, 2),
            Err(Error::TooFewEdges { edges: 2 })
        ));
        assert!(FrictionModel::inscribed(Real::NAN, 8).is_err());
    }
}
