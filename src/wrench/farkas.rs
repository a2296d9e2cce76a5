//! Proofs that Phi is empty for every command of a convex set: a separating hyperplane per
//! finger block (a Farkas certificate), found by small LPs and checked in floating point.
//!
//! A block's torque rows read `T lambda = tau` with `lambda >= 0` on polyhedral cones, so the
//! commands it can hold form the cone spanned by the columns `T_j`. A `y` with `T_j^T y <= 0`
//! for every column and `tau_c^T y > 0` at every corner `tau_c` of a set separates the set's
//! convex hull from that cone (Farkas' lemma): no command in the hull has a non-negative
//! solution, so Phi is empty there. Rows are first scaled by powers of two (exact), then three
//! small LPs over `y` in `[-1, 1]^m` look for one: the strict one (`max t` with
//! `T_j^T y + t |T_j| <= 0` and `-tau_c^T y + t |tau_c| <= 0`: an interior `y` on a pointed
//! cone), and for a cone that holds a line (a contact on the first link turning its joint both
//! ways) the plain one (`T_j^T y <= 0`, `max t`) and from its `t*` the margins one (each column
//! its own margin `s_j` in `[0, 1]`, `max sum s_j`, `t >= t* / 2`), which moves `y` off every
//! column it can clear.
//!
//! A solution counts only when, recomputed from `y` (its entries below `1e-9`, then `1e-7`,
//! `1e-5`, `1e-3` of the largest snapped to zero, each try checked on its own, so a line's
//! columns get exact zero products), every column's product is proven non-positive in floating
//! point (its value plus twice the dot product's error bound at most zero) and every corner's is
//! at least half of `t |tau_c|` after its error bound, with `t` above [`MIN_SEPARATION`]: rounding
//! in the LP cannot make a false proof. Blocks with exact Coulomb cones are not separated here
//! (their cone is not spanned by the columns): the answer is then "not proven".

use super::{Phi, SolverTrouble};
use crate::error::Result;
use crate::grasp::Command;
use crate::math::Real;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// The smallest normalized separation accepted as a proof.
const MIN_SEPARATION: Real = 1e-9;

impl Phi {
    /// True when it is proven that Phi is empty for every command in the convex hull of
    /// `corners` (commands in the forms of [`Phi::support_batch_under`]): some finger block is
    /// separated from every corner by a hyperplane through the origin (module docs). False
    /// when no such proof was found, which proves nothing.
    ///
    /// # Errors
    /// A corner of the wrong shape or with a non-finite torque.
    pub fn hull_infeasible(&self, corners: &[Command]) -> Result<bool> {
        let taus: Vec<Vec<Vec<Real>>> = corners
            .iter()
            .map(|c| self.block_command(c))
            .collect::<Result<_>>()?;
        for (b, block) in self.blocks.iter().enumerate() {
            if block.tau.is_empty() || !block.soc.is_empty() {
                continue;
            }
            let at: Vec<&[Real]> = taus.iter().map(|t| t[b].as_slice()).collect();
            if separated(&block.torque_map, block.tau.len(), &at) == Ok(true) {
                return Ok(true);
            }
        }
        Ok(false)
    }
}

/// Whether `T lambda = tau, lambda >= 0` (`map` row-major with `tau.len()` rows) is proven to
/// have no solution: a separating hyperplane found and checked in floating point (module
/// docs). A phase 1 that says "infeasible" is a verdict only with it.
pub(crate) fn certified_infeasible(map: &[Real], tau: &[Real]) -> bool {
    separated(map, tau.len(), &[tau]) == Ok(true)
}

/// Whether the cone of the columns of `map` (`m` rows, row-major) is separated from every
/// point of `at` (module docs): a `y` with `T_j^T y <= 0` for every column, proven in floating
/// point, and `p^T y >= t |p|` with `t > MIN_SEPARATION` at every point `p`.
///
/// The columns need not be strictly separated: a block's cone often holds a line (a contact on
/// the first link whose generators turn its joint both ways), and such a column's product is
/// zero. The LP's `y` is snapped (entries below `SNAPS` of its largest become exact zeros, so a
/// column in the rows of zeros has an exact zero product), and each product then counts only
/// where its floating-point value plus twice the standard dot-product error bound
/// (`gamma_m sum |T_ij y_i|`, `gamma_m = m u / (1 - m u)`) is at most zero: the exact product
/// is then non-positive.
fn separated(map: &[Real], m: usize, at: &[&[Real]]) -> std::result::Result<bool, SolverTrouble> {
    // Rows equilibrated by powers of two (exact: the scaled system has the same solutions, and
    // the check below runs on exactly its numbers), so a change of units leaves the LP alike.
    let cols = map.len().checked_div(m).unwrap_or(0);
    let scale: Vec<Real> = (0..m)
        .map(|i| {
            let big = map[i * cols..(i + 1) * cols]
                .iter()
                .chain(at.iter().map(|p| &p[i]))
                .fold(0.0, |a: Real, v| a.max(v.abs()));
            let row = map[i * cols..(i + 1) * cols]
                .iter()
                .chain(at.iter().map(|p| &p[i]));
            if big > 0.0 && big.is_finite() {
                // 2^-e with 2^e <= big < 2^(e+1), kept inside the normal range; a row where
                // some entry would fall below it (inexact) is left unscaled.
                let e = big.log2().floor().clamp(-1000.0, 1000.0) as i32;
                let s = 2f64.powi(-e);
                let exact = row
                    .into_iter()
                    .all(|v| *v == 0.0 || (v * s).abs() >= Real::MIN_POSITIVE);
                if exact {
                    s
                } else {
                    1.0
                }
            } else {
                1.0
            }
        })
        .collect();
    let map: Vec<Real> = (0..m * cols).map(|k| map[k] * scale[k / cols.max(1)]).collect();
    let points: Vec<Vec<Real>> = at
        .iter()
        .map(|p| p.iter().zip(&scale).map(|(v, s)| v * s).collect())
        .collect();
    let at: Vec<&[Real]> = points.iter().map(Vec::as_slice).collect();
    Ok(separated_by(&map, m, &at, true)? || separated_by(&map, m, &at, false)?)
}

/// The tries of [`separated`] after row scaling: the strict LP (every column cleared by the
/// point's margin `t`: robust on pointed cones), then, for a cone that holds a line, the plain
/// LP (`T_j^T y <= 0`, the largest `t`) and, from its `t*`, the margins LP (each column its own
/// margin `s_j` in `[0, 1]`, `T_j^T y + s_j |T_j| <= 0`, the sum of the margins maximized with
/// `t >= t* / 2`), which pushes `y` off every column it can clear; a line's columns keep
/// `s_j = 0` and an exact zero product once `y` is snapped. Each `y` is checked on its own.
fn separated_by(
    map: &[Real],
    m: usize,
    at: &[&[Real]],
    strict: bool,
) -> std::result::Result<bool, SolverTrouble> {
    if strict {
        return Ok(lp(map, m, at, Lp::Strict)?.is_some_and(|x| proven(map, m, at, &x)));
    }
    let Some(x) = lp(map, m, at, Lp::Plain)? else {
        return Ok(false);
    };
    if proven(map, m, at, &x) {
        return Ok(true);
    }
    Ok(lp(map, m, at, Lp::Margins(0.5 * x[m]))?.is_some_and(|x| proven(map, m, at, &x)))
}

/// Which separation LP [`lp`] solves.
#[derive(Clone, Copy)]
enum Lp {
    /// `max t`, `T_j^T y + t |T_j| <= 0`.
    Strict,
    /// `max t`, `T_j^T y <= 0`.
    Plain,
    /// `max sum s_j`, `T_j^T y + s_j |T_j| <= 0`, `0 <= s_j <= 1`, `t >= floor`.
    Margins(Real),
}

/// The LP of `kind` over `x = (y, t, s)` (`-1 <= y <= 1`, `t <= 1`, every point `p` with
/// `p^T y >= t |p|`): its solution, `None` unless clarabel solved it with `t` above
/// [`MIN_SEPARATION`].
fn lp(
    map: &[Real],
    m: usize,
    at: &[&[Real]],
    kind: Lp,
) -> std::result::Result<Option<Vec<Real>>, SolverTrouble> {
    let cols = map.len().checked_div(m).unwrap_or(0);
    let column = |j: usize| (0..m).map(move |i| map[i * cols + j]);
    let norm = |v: &mut dyn Iterator<Item = Real>| v.map(|x| x * x).sum::<Real>().sqrt();
    let margins = matches!(kind, Lp::Margins(_));
    let nv = if margins { m + 1 + cols } else { m + 1 };
    // Rows of `A x + slack = b, slack >= 0`.
    let mut rows: Vec<(Vec<Real>, Real)> = Vec::new();
    for j in 0..cols {
        let mut r: Vec<Real> = column(j).collect();
        r.resize(nv, 0.0);
        match kind {
            Lp::Strict => r[m] = norm(&mut column(j)),
            Lp::Plain => {}
            Lp::Margins(_) => r[m + 1 + j] = norm(&mut column(j)),
        }
        rows.push((r, 0.0));
    }
    for p in at {
        let mut r: Vec<Real> = p.iter().map(|v| -v).collect();
        r.resize(nv, 0.0);
        r[m] = norm(&mut p.iter().copied());
        rows.push((r, 0.0));
    }
    let mut bound = |k: usize, sign: Real, b: Real| {
        let mut r = vec![0.0; nv];
        r[k] = sign;
        rows.push((r, b));
    };
    for i in 0..m {
        bound(i, 1.0, 1.0);
        bound(i, -1.0, 1.0);
    }
    bound(m, 1.0, 1.0);
    if let Lp::Margins(floor) = kind {
        bound(m, -1.0, -floor);
        for k in m + 1..nv {
            bound(k, 1.0, 1.0);
            bound(k, -1.0, 0.0);
        }
    }
    let (mut ri, mut ci, mut vi) = (Vec::new(), Vec::new(), Vec::new());
    for c in 0..nv {
        for (k, (r, _)) in rows.iter().enumerate() {
            if r[c] != 0.0 {
                ri.push(k);
                ci.push(c);
                vi.push(r[c]);
            }
        }
    }
    let a = CscMatrix::new_from_triplets(rows.len(), nv, ri, ci, vi);
    let b: Vec<Real> = rows.iter().map(|r| r.1).collect();
    let mut q = vec![0.0; nv];
    if margins {
        q[m + 1..].iter_mut().for_each(|v| *v = -1.0);
    } else {
        q[m] = -1.0;
    }
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 100,
        ..DefaultSettings::default()
    };
    let pm = CscMatrix::<Real>::zeros((nv, nv));
    let cones = [SupportedConeT::NonnegativeConeT(rows.len())];
    let mut s = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings)
        .map_err(|e| SolverTrouble::Setup(e.to_string()))?;
    s.solve();
    if !matches!(
        s.solution.status,
        SolverStatus::Solved | SolverStatus::AlmostSolved
    ) {
        return Ok(None);
    }
    let x = s.solution.x.clone();
    Ok((x[m].is_finite() && x[m] > MIN_SEPARATION).then_some(x))
}

/// Whether `y = x[..m]` (snapped at growing thresholds: an interior point's `y` is off a
/// line's orthogonal complement by its own tolerance) proves the separation: every column's
/// product non-positive after the dot product's error bound, every point's at least half of
/// `t |p|` (`t = x[m]`) after it.
fn proven(map: &[Real], m: usize, at: &[&[Real]], x: &[Real]) -> bool {
    const SNAPS: [Real; 4] = [1e-9, 1e-7, 1e-5, 1e-3];
    let cols = map.len().checked_div(m).unwrap_or(0);
    let column = |j: usize| (0..m).map(move |i| map[i * cols + j]);
    let norm = |v: &mut dyn Iterator<Item = Real>| v.map(|x| x * x).sum::<Real>().sqrt();
    let t = x[m];
    let big = x[..m].iter().fold(0.0, |a: Real, v| a.max(v.abs()));
    if !(big.is_finite() && big > 0.0) {
        return false;
    }
    let u = Real::EPSILON / 2.0;
    let gamma = (m as Real * u) / (1.0 - m as Real * u);
    SNAPS.iter().any(|&snap| {
        let y: Vec<Real> = x[..m]
            .iter()
            .map(|&v| if v.abs() <= snap * big { 0.0 } else { v })
            .collect();
        // (floating-point product, its error bound)
        let dot = |v: &mut dyn Iterator<Item = Real>| {
            v.zip(&y).fold((0.0, 0.0), |(d, e): (Real, Real), (a, b)| {
                (d + a * b, e + (a * b).abs())
            })
        };
        let cone_ok = (0..cols).all(|j| {
            let (d, e) = dot(&mut column(j));
            d + 2.0 * gamma * e <= 0.0
        });
        cone_ok
            && at.iter().all(|p| {
                let (d, e) = dot(&mut p.iter().copied());
                d - 2.0 * gamma * e >= 0.5 * t * norm(&mut p.iter().copied())
            })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wedge_is_separated_from_a_box_outside_it_and_not_from_one_across_it() {
        // The cone of (1, 0) and (1, 1): 0 <= tau_2 <= tau_1.
        let map = [1.0, 1.0, 0.0, 1.0];
        let outside: [&[Real]; 4] = [&[0.1, 0.5], &[0.3, 0.5], &[0.1, 0.9], &[0.3, 0.9]];
        assert_eq!(separated(&map, 2, &outside), Ok(true));
        let across: [&[Real]; 4] = [&[0.4, 0.5], &[0.6, 0.5], &[0.4, 0.9], &[0.6, 0.9]];
        assert_eq!(separated(&map, 2, &across), Ok(false));
        // A box touching the cone's edge is not separated either (tau = (0.5, 0.5) holds).
        let touching: [&[Real]; 4] = [&[0.3, 0.5], &[0.5, 0.5], &[0.3, 0.9], &[0.5, 0.9]];
        assert_eq!(separated(&map, 2, &touching), Ok(false));
    }

    #[test]
    fn a_command_is_certified_outside_a_wedge_only_beyond_rounding() {
        // The same wedge, 0 <= tau_2 <= tau_1: (0.2, 0.5) lies outside it by 0.21 m along the
        // edge's normal, (0.5, 0.5) on its edge, (0.5, 0.5 + 1e-13) outside only by rounding.
        let map = [1.0, 1.0, 0.0, 1.0];
        assert!(certified_infeasible(
            &[1.0, -1.0, 0.0, 0.0, 0.0, 1.0],
            &[0.0, -1.0]
        ));
        assert!(certified_infeasible(&map, &[0.2, 0.5]));
        assert!(certified_infeasible(&map, &[-1.0, 0.0]));
        assert!(!certified_infeasible(&map, &[0.7, 0.5]));
        assert!(!certified_infeasible(&map, &[0.5, 0.5]));
        assert!(!certified_infeasible(&map, &[0.5, 0.5 + 1e-13]));
    }
}
