//! A dense two-phase simplex for tiny LPs `min c^T x  s.t.  A x = b, x >= 0`, with Bland's rule
//! (so it cannot cycle). Phase 1 finds one feasible basis; phase 2 starts every objective from
//! it, which is what the twelve extremes of Phi per finger need.
//!
//! Tolerances are relative: a pivot element must exceed `PIVOT_REL * scale` where `scale` is the
//! largest `|A_ij|`; the phase-1 residual counts as zero below `FEAS_REL * (|b|_inf + scale)`.

use crate::math::Real;

/// Relative pivot tolerance.
pub(crate) const PIVOT_REL: Real = 1e-11;
/// Relative feasibility tolerance.
pub(crate) const FEAS_REL: Real = 1e-9;
/// Relative optimality tolerance on reduced costs.
const COST_REL: Real = 1e-11;

/// The outcome of one phase-2 solve.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LpResult {
    /// Optimal value and an optimal `x`.
    Optimal { value: Real, x: Vec<Real> },
    /// The objective decreases without bound along `x0 + t ray`, `ray >= 0`, `A ray = 0`.
    Unbounded { ray: Vec<Real> },
}

/// A feasible basis of `A x = b, x >= 0`, ready for any number of objectives.
#[derive(Clone, Debug)]
pub(crate) struct FeasibleBasis {
    /// Rows kept (redundant rows dropped), each `n + 1` wide: `[B^-1 A | B^-1 b]`.
    tab: Vec<Real>,
    rows: usize,
    n: usize,
    basis: Vec<usize>,
    piv_tol: Real,
}

/// Phase 1: a feasible basis, or `None` when `A x = b, x >= 0` has no solution.
/// `a` is row-major `m x n`.
pub(crate) fn phase1(a: &[Real], b: &[Real], n: usize) -> Option<FeasibleBasis> {
    let m = b.len();
    debug_assert_eq!(a.len(), m * n);
    let scale = a
        .iter()
        .fold(0.0, |s: Real, v| s.max(v.abs()))
        .max(Real::MIN_POSITIVE);
    let bnorm = b.iter().fold(0.0, |s: Real, v| s.max(v.abs()));
    let piv_tol = PIVOT_REL * scale;
    let feas_tol = FEAS_REL * (bnorm + scale);
    // Tableau over n structural + m artificial columns, plus rhs.
    let w = n + m + 1;
    let mut t = vec![0.0; m * w];
    for i in 0..m {
        let sg = if b[i] < 0.0 { -1.0 } else { 1.0 };
        for j in 0..n {
            t[i * w + j] = sg * a[i * n + j];
        }
        t[i * w + n + i] = 1.0;
        t[i * w + w - 1] = sg * b[i];
    }
    let mut basis: Vec<usize> = (n..n + m).collect();
    // Phase-1 cost: sum of artificials; reduced costs r_j = -sum_i t_ij over structurals.
    let mut cost = vec![0.0; w];
    for i in 0..m {
        for j in 0..n {
            cost[j] -= t[i * w + j];
        }
        cost[w - 1] -= t[i * w + w - 1];
    }
    let cost_tol = COST_REL * scale;
    // Phase 1 is bounded below by 0; an `Err` can only mean that every positive entry of the
    // entering column is below the pivot tolerance, and then the residual below decides.
    let _ = run(&mut t, &mut cost, &mut basis, m, w, n + m, piv_tol, cost_tol);
    if -cost[w - 1] > feas_tol {
        return None;
    }
    // Drive artificials out of the basis, dropping redundant rows.
    let mut keep = Vec::with_capacity(m);
    for i in 0..m {
        if basis[i] >= n {
            let piv = (0..n)
                .filter(|&j| t[i * w + j].abs() > piv_tol)
                .max_by(|&p, &q| t[i * w + p].abs().total_cmp(&t[i * w + q].abs()));
            match piv {
                Some(j) => pivot(&mut t, &mut basis, m, w, i, j),
                None => continue,
            }
        }
        keep.push(i);
    }
    let rows = keep.len();
    let mut tab = vec![0.0; rows * (n + 1)];
    let mut kept_basis = Vec::with_capacity(rows);
    for (r, &i) in keep.iter().enumerate() {
        tab[r * (n + 1)..r * (n + 1) + n].copy_from_slice(&t[i * w..i * w + n]);
        tab[r * (n + 1) + n] = t[i * w + w - 1].max(0.0);
        kept_basis.push(basis[i]);
    }
    Some(FeasibleBasis {
        tab,
        rows,
        n,
        basis: kept_basis,
        piv_tol,
    })
}

impl FeasibleBasis {
    /// Phase 2 from this basis: minimize `c^T x` (reduced costs count as negative below
    /// `-COST_REL * max |c_j|`).
    pub(crate) fn minimize(&self, c: &[Real]) -> LpResult {
        let (m, n, w) = (self.rows, self.n, self.n + 1);
        let mut t = self.tab.clone();
        let mut basis = self.basis.clone();
        let mut cost = vec![0.0; w];
        cost[..n].copy_from_slice(c);
        for i in 0..m {
            let cb = c[basis[i]];
            if cb != 0.0 {
                for j in 0..w {
                    cost[j] -= cb * t[i * w + j];
                }
            }
        }
        let c_scale = c.iter().fold(0.0, |s: Real, v| s.max(v.abs()));
        let cost_tol = COST_REL * c_scale.max(Real::MIN_POSITIVE);
        match run(&mut t, &mut cost, &mut basis, m, w, n, self.piv_tol, cost_tol) {
            Ok(()) => {
                let mut x = vec![0.0; n];
                for i in 0..m {
                    x[basis[i]] = t[i * w + n];
                }
                let value = c.iter().zip(&x).map(|(a, b)| a * b).sum();
                LpResult::Optimal { value, x }
            }
            Err(j) => {
                let mut ray = vec![0.0; n];
                ray[j] = 1.0;
                for i in 0..m {
                    ray[basis[i]] = (-t[i * w + j]).max(0.0);
                }
                LpResult::Unbounded { ray }
            }
        }
    }
}

/// Simplex iterations with Bland's rule over columns `0..enter_cols`. `Err(j)`: unbounded along
/// entering column `j`.
#[allow(clippy::too_many_arguments)]
fn run(
    t: &mut [Real],
    cost: &mut [Real],
    basis: &mut [usize],
    m: usize,
    w: usize,
    enter_cols: usize,
    piv_tol: Real,
    cost_tol: Real,
) -> Result<(), usize> {
    // Bland's rule terminates; the cap only guards against floating-point pathologies.
    let cap = 50 * (w + m) + 100;
    for _ in 0..cap {
        let Some(j) = (0..enter_cols).find(|&j| cost[j] < -cost_tol) else {
            return Ok(());
        };
        let mut best: Option<(usize, Real)> = None;
        for i in 0..m {
            let aij = t[i * w + j];
            if aij > piv_tol {
                let ratio = t[i * w + w - 1] / aij;
                best = match best {
                    None => Some((i, ratio)),
                    Some((bi, br)) => {
                        let tie = (ratio - br).abs() <= 1e-12 * (1.0 + br.abs());
                        if ratio < br && !tie || tie && basis[i] < basis[bi] {
                            Some((i, ratio))
                        } else {
                            Some((bi, br))
                        }
                    }
                };
            }
        }
        let Some((i, _)) = best else {
            return Err(j);
        };
        pivot(t, basis, m, w, i, j);
        let f = cost[j];
        for k in 0..w {
            cost[k] -= f * t[i * w + k];
        }
    }
    Ok(())
}

fn pivot(t: &mut [Real], basis: &mut [usize], m: usize, w: usize, i: usize, j: usize) {
    let p = t[i * w + j];
    for k in 0..w {
        t[i * w + k] /= p;
    }
    for r in 0..m {
        if r != i {
            let f = t[r * w + j];
            if f != 0.0 {
                for k in 0..w {
                    t[r * w + k] -= f * t[i * w + k];
                }
            }
        }
    }
    basis[i] = j;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_lp_known_answer() {
        // min -x0 - x1 s.t. x0 + 2 x1 + s = 4, 3 x0 + x1 + s' = 6 -> x = (8/5, 6/5), value -14/5.
        let a = [1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0];
        let fb = phase1(&a, &[4.0, 6.0], 4).unwrap();
        match fb.minimize(&[-1.0, -1.0, 0.0, 0.0]) {
            LpResult::Optimal { value, .. } => approx::assert_relative_eq!(value, -2.8, epsilon = 1e-12),
            r => panic!("{r:?}"),
        }
    }

    #[test]
    fn infeasible_and_unbounded() {
        // x0 + x1 = -1 with x >= 0: infeasible.
        assert!(phase1(&[1.0, 1.0], &[-1.0], 2).is_none());
        // x0 - x1 = 1: min -x0 unbounded along (1, 1).
        let fb = phase1(&[1.0, -1.0], &[1.0], 2).unwrap();
        assert_eq!(
            fb.minimize(&[-1.0, 0.0]),
            LpResult::Unbounded { ray: vec![1.0, 1.0] }
        );
    }

    #[test]
    fn redundant_rows_are_dropped() {
        let a = [1.0, 1.0, 2.0, 2.0];
        let fb = phase1(&a, &[1.0, 2.0], 2).unwrap();
        match fb.minimize(&[1.0, 3.0]) {
            LpResult::Optimal { value, .. } => approx::assert_relative_eq!(value, 1.0),
            r => panic!("{r:?}"),
        }
    }
}
