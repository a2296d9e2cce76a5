//! Proven enclosures of a simplex optimum, floating-point error included.
//!
//! For `p* = min c^T x  s.t.  A x = b, x >= 0` and a final basis `B` (square, over the rows of
//! `A` that are not zero) with the computed basic values `x~`:
//!
//! - **Upper bound** (a point that is exactly feasible). With `R ~ B^-1` and
//!   `alpha = ||I - R B||_inf < 1/2` (bounded with its rounding), the exact basic solution
//!   `x* = B^-1 b` lies within `eps_i = z_i + (|I - R B| 1)_i ||z||_inf / (1 - alpha)` of `x~`,
//!   `z = |R| |b - B x~|` (the residual bounded with its rounding). When every `x~_i >= eps_i`,
//!   `x*` is feasible and `p* <= c_B^T x* <= c_B^T x~ + |c_B|^T eps`.
//! - **Lower bound** (a dual point that is exactly feasible). With `y = R^T c_B`, moved to
//!   `y - t R^T 1` when a reduced cost `s_j = c_j - A_j^T y` is not provably non-negative
//!   (the basic columns' are zero up to rounding), every `s_j` is checked `>= 0` with its
//!   rounding bound; then weak duality gives `p* >= b^T y` exactly.
//!
//! Every floating-point sum of `k` terms is bounded by Higham's `gamma_k = k u / (1 - k u)`
//! times the sum of the terms' magnitudes, plus an underflow allowance per operation; the
//! bounds themselves are computed in floating point and then enlarged by one more `gamma`. A
//! proof that does not close (a degenerate basic value inside its error, a reduced cost that
//! the move cannot make non-negative, an ill-conditioned basis, redundant rows) is an
//! [`Unproven`], never a number.

use crate::math::Real;

/// The unit roundoff of `f64`.
pub(crate) const U: Real = Real::EPSILON / 2.0;
/// An underflow allowance per floating-point operation (far above the subnormal spacing).
pub(crate) const ETA: Real = Real::MIN_POSITIVE;

/// The largest reduced-cost shortfall the dual move repairs, relative to `max |c_j|`.
const MOVE_REL: Real = 1e-9;

/// Higham's `gamma_k = k u / (1 - k u)`, enlarged for the rounding of its own evaluation.
const fn gamma_of(k: usize) -> Real {
    let ku = (k as Real + 2.0) * U;
    ku / (1.0 - ku)
}

/// `gamma_of(k)` for the small `k` of the hot loops, computed at compile time.
const GAMMAS: [Real; 32] = {
    let mut g = [0.0; 32];
    let mut k = 0;
    while k < 32 {
        g[k] = gamma_of(k);
        k += 1;
    }
    g
};

#[inline]
fn gamma(k: usize) -> Real {
    if k < GAMMAS.len() {
        GAMMAS[k]
    } else {
        gamma_of(k)
    }
}

/// An upper bound of a sum of `k` non-negative terms computed in floating point as `s`.
pub(crate) fn up(s: Real, k: usize) -> Real {
    s * (1.0 + gamma(k + 1)) + (k as Real + 1.0) * ETA
}

/// `sum a_i b_i` and a bound on its rounding error.
pub(crate) fn dot_err<'a>(terms: impl Iterator<Item = (Real, Real)> + 'a) -> (Real, Real) {
    let (mut s, mut mag, mut k) = (0.0, 0.0, 0usize);
    for (a, b) in terms {
        s += a * b;
        mag += (a * b).abs();
        k += 1;
    }
    (s, up(mag, k) * gamma(k + 1) + 2.0 * (k as Real + 1.0) * ETA)
}

/// Why a proof of the optimum did not close.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Unproven {
    /// The basis does not cover the non-zero rows one to one (redundant rows were dropped), or
    /// a zero row has a non-zero right-hand side.
    Rows,
    /// The basis is singular or too ill-conditioned to bound `B^-1` (`||I - R B|| >= 1/2`).
    Conditioning,
    /// A basic value is within its own error of zero: the basic solution may be infeasible.
    Primal,
    /// A reduced cost is within its error of zero and the dual move cannot make it positive.
    Dual,
    /// A non-finite number in the data or the solution.
    NonFinite,
}

/// A proven enclosure `lower <= p* <= upper` of the optimum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Enclosure {
    /// A proven lower bound of `p*`.
    pub(crate) lower: Real,
    /// A proven upper bound of `p*`.
    pub(crate) upper: Real,
}

impl Enclosure {
    /// A proven bound on `|value - p*|`.
    pub(crate) fn gap_to(&self, value: Real) -> Real {
        let g = (self.upper - value).max(value - self.lower).max(0.0);
        up(g, 1)
    }
}

/// Reusable storage of the proofs (no allocation once grown).
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    /// The rows of the basis.
    rows: Vec<usize>,
    /// The rows, `B`, `R` and the bounds below are of one proven factorization.
    valid: bool,
    prev_rows: Vec<usize>,
    /// `B`, row-major `r x r`.
    bm: Vec<Real>,
    /// `R ~ B^-1`, row-major `r x r`.
    inv: Vec<Real>,
    /// Gauss-Jordan work space, `r x 2r`.
    work: Vec<Real>,
    /// `(|I - R B| 1)_i`, proven upper bounds.
    e_rows: Vec<Real>,
    /// `||I - R B||_inf`, proven, below 1/2.
    alpha: Real,
    /// Solution error bounds, and their intermediate residual terms.
    eps: Vec<Real>,
    rho: Vec<Real>,
    /// The kept columns and values of a degenerate basis.
    kc: Vec<usize>,
    kx: Vec<Real>,
    /// Dual points and move directions.
    y: Vec<Real>,
    y0: Vec<Real>,
    u: Vec<Real>,
    rc: Vec<(Real, Real)>,
    /// Callers' copies of a basis: columns and values.
    pub(crate) cols: Vec<usize>,
    pub(crate) x: Vec<Real>,
    /// A right-hand side (rays).
    rhs: Vec<Real>,
}

impl Scratch {
    /// Factors the basis of the columns `cols` over the rows they reach (with `all_rows`, over
    /// every row that any column reaches). A row outside holds only zeros in those columns: it
    /// must have a zero right-hand side, and any point on `cols` satisfies it exactly.
    fn factor(
        &mut self,
        a: &[Real],
        b: &[Real],
        n: usize,
        cols: &[usize],
        all_rows: bool,
    ) -> Result<(), Unproven> {
        let m = b.len();
        self.rows.clear();
        for i in 0..m {
            let row = &a[i * n..(i + 1) * n];
            let reached = if all_rows {
                row.iter().any(|v| *v != 0.0)
            } else {
                cols.iter().any(|&j| row[j] != 0.0)
            };
            if reached {
                self.rows.push(i);
            } else if b[i] != 0.0 {
                return Err(Unproven::Rows);
            }
        }
        if self.rows.len() > cols.len() {
            if all_rows {
                // A dual point may be zero on any rows (weak duality holds for every y): keep
                // the rows that partial pivoting on `A[rows, cols]` picks.
                self.pick_pivot_rows(a, n, cols);
            } else {
                // A primal point must satisfy every row: drop only rows that are exact
                // multiples of a kept one on `cols`, right-hand side included.
                self.drop_multiple_rows(a, b, n, cols);
            }
        }
        let r = self.rows.len();
        if cols.len() != r {
            return Err(Unproven::Rows);
        }
        // The last factorization serves when it is of the same matrix (compared entry by
        // entry: directions of one block often share their optimal basis).
        let same = self.valid
            && self.bm.len() == r * r
            && self.prev_rows == self.rows
            && self.rows.iter().enumerate().all(|(k, &i)| {
                cols.iter()
                    .enumerate()
                    .all(|(q, &j)| self.bm[k * r + q] == a[i * n + j])
            });
        if same {
            return Ok(());
        }
        self.valid = false;
        self.bm.clear();
        for &i in &self.rows {
            self.bm.extend(cols.iter().map(|&j| a[i * n + j]));
        }
        self.prev_rows.clone_from(&self.rows);
        self.invert()?;
        // |I - R B| row sums, each entry bounded with its rounding.
        self.e_rows.clear();
        let (inv, bm) = (&self.inv, &self.bm);
        for i in 0..r {
            let mut sum = 0.0;
            for j in 0..r {
                let (s, err) = dot_err((0..r).map(|k| (inv[i * r + k], bm[k * r + j])));
                let d = if i == j { 1.0 - s } else { -s };
                // fl(delta - s) rounds once more.
                sum += d.abs() + err + up(d.abs(), 1) * U;
            }
            self.e_rows.push(up(sum, r));
        }
        self.alpha = self.e_rows.iter().fold(0.0, |m: Real, v| m.max(*v));
        if self.alpha < 0.5 {
            self.valid = true;
            Ok(())
        } else {
            Err(Unproven::Conditioning)
        }
    }

    /// Keeps the rows of `self.rows` that partial pivoting on `A[rows, cols]` chooses (as many
    /// as `cols`, fewer when the columns are dependent).
    fn pick_pivot_rows(&mut self, a: &[Real], n: usize, cols: &[usize]) {
        let (mr, r) = (self.rows.len(), cols.len());
        self.work.clear();
        for &i in &self.rows {
            self.work.extend(cols.iter().map(|&j| a[i * n + j]));
        }
        let mut order: Vec<usize> = (0..mr).collect();
        let mut kept = 0;
        for k in 0..r {
            let Some(p) = (kept..mr).max_by(|&p, &q| {
                self.work[order[p] * r + k]
                    .abs()
                    .total_cmp(&self.work[order[q] * r + k].abs())
            }) else {
                break;
            };
            let piv = self.work[order[p] * r + k];
            if piv == 0.0 || !piv.is_finite() {
                continue;
            }
            order.swap(kept, p);
            for q in kept + 1..mr {
                let f = self.work[order[q] * r + k] / piv;
                for col in k..r {
                    let v = self.work[order[kept] * r + col];
                    self.work[order[q] * r + col] -= f * v;
                }
            }
            kept += 1;
        }
        let mut chosen: Vec<usize> = order[..kept].iter().map(|&q| self.rows[q]).collect();
        chosen.sort_unstable();
        self.rows = chosen;
    }

    /// Drops from `self.rows` each row that is an exact multiple `alpha` of an earlier kept row
    /// on `cols` and in `b` (checked with fused multiply-adds: `alpha a_kj - a_ij` exactly 0).
    fn drop_multiple_rows(&mut self, a: &[Real], b: &[Real], n: usize, cols: &[usize]) {
        let mut kept: Vec<usize> = Vec::with_capacity(self.rows.len());
        for &i in &self.rows {
            let multiple = kept.iter().any(|&k| {
                let Some(&j0) = cols.iter().find(|&&j| a[k * n + j] != 0.0) else {
                    return false;
                };
                let alpha = a[i * n + j0] / a[k * n + j0];
                alpha.is_finite()
                    && cols
                        .iter()
                        .all(|&j| alpha.mul_add(a[k * n + j], -a[i * n + j]) == 0.0)
                    && alpha.mul_add(b[k], -b[i]) == 0.0
            });
            if !multiple {
                kept.push(i);
            }
        }
        self.rows = kept;
    }

    /// `R ~ B^-1` by Gauss-Jordan elimination with partial pivoting (its accuracy is checked by
    /// `alpha`, not assumed).
    fn invert(&mut self) -> Result<(), Unproven> {
        let r = self.rows.len();
        gauss_jordan(&self.bm, r, &mut self.work, &mut self.inv)
    }

    /// Proven bounds `eps_i >= |x*_i - x_i|` for the exact solution `x*` of `B x* = rhs`
    /// (the factored basis), into `self.eps`.
    fn solution_error(&mut self, rhs: &[Real], x: &[Real]) {
        let r = self.rows.len();
        // rho_i >= |rhs_i - (B x)_i|.
        self.rho.clear();
        for i in 0..r {
            let (s, err) = dot_err((0..r).map(|k| (self.bm[i * r + k], x[k])));
            let d = rhs[self.rows[i]] - s;
            self.rho.push(up(d.abs() + err + up(d.abs(), 1) * U, 2));
        }
        // z = |R| rho, rounded up, into eps first.
        self.eps.clear();
        for i in 0..r {
            let z: Real = (0..r).map(|k| self.inv[i * r + k].abs() * self.rho[k]).sum();
            self.eps.push(up(z, r));
        }
        let zmax = self.eps.iter().fold(0.0, |m: Real, v| m.max(*v));
        // ||x* - x||_inf <= ||z|| / (1 - alpha): (1 - alpha) rounded down, the quotient up.
        let big = up(zmax / ((1.0 - self.alpha) * (1.0 - 2.0 * U)), 1);
        for i in 0..r {
            self.eps[i] = up(self.eps[i] + self.e_rows[i] * big, 2);
        }
    }

    /// The bound of [`primal_upper`] on one set of columns.
    fn primal_on(
        &mut self,
        a: &[Real],
        b: &[Real],
        n: usize,
        c: &[Real],
        cols: &[usize],
        x: &[Real],
    ) -> Result<Real, Unproven> {
        self.factor(a, b, n, cols, false)?;
        self.solution_error(b, x);
        if !x.iter().zip(&self.eps).all(|(v, e)| *v >= *e) {
            return Err(Unproven::Primal);
        }
        let r = cols.len();
        let (cx, cx_err) = dot_err((0..r).map(|k| (c[cols[k]], x[k])));
        let ce = up((0..r).map(|k| c[cols[k]].abs() * self.eps[k]).sum(), r);
        Ok(cx + up(cx_err + ce, 2) + up(cx.abs(), 1) * U * 2.0)
    }

    /// A proven upper bound of `c^T x*` for an exactly feasible `x*` near the basic solution of
    /// `cols` (computed values `x`): the basis itself, or when a basic value is within its
    /// error of zero, the columns with larger values alone over the rows they reach (a
    /// degenerate value that is zero by structure, such as a contact that no torque of a later
    /// joint reaches, is then no column at all).
    fn primal_upper(
        &mut self,
        a: &[Real],
        b: &[Real],
        n: usize,
        c: &[Real],
        cols: &[usize],
        x: &[Real],
    ) -> Result<Real, Unproven> {
        match self.primal_on(a, b, n, c, cols, x) {
            Err(Unproven::Primal | Unproven::Rows | Unproven::Conditioning) => {
                // The values within their error of zero (all non-positive ones when the basis
                // itself gives no error bound) are dropped.
                let bounded = self.factor(a, b, n, cols, false).is_ok();
                if bounded {
                    self.solution_error(b, x);
                }
                let (mut kc, mut kx) = (std::mem::take(&mut self.kc), std::mem::take(&mut self.kx));
                kc.clear();
                kx.clear();
                for k in 0..cols.len() {
                    if x[k] > if bounded { self.eps[k] } else { 0.0 } {
                        kc.push(cols[k]);
                        kx.push(x[k]);
                    }
                }
                let out = if kc.len() == cols.len() {
                    Err(Unproven::Primal)
                } else {
                    self.primal_on(a, b, n, c, &kc, &kx).map_err(|e| {
                        if e == Unproven::NonFinite {
                            e
                        } else {
                            Unproven::Primal
                        }
                    })
                };
                self.kc = kc;
                self.kx = kx;
                out
            }
            other => other,
        }
    }

    /// The reduced costs `s_j = c_j - A_j^T y` (y over the factored rows) with their rounding
    /// bounds, into `self.rc`; returns the largest shortfall `max_j (err_j - s_j)^+`.
    fn reduced(&mut self, a: &[Real], n: usize, c: &[Real]) -> Real {
        let r = self.rows.len();
        self.rc.clear();
        let mut need: Real = 0.0;
        // dot_err and up with their constants hoisted out of the loop (the same bounds).
        let (g_up, g_dot, g1, g2) = (1.0 + gamma(r + 1), gamma(r + 1), 1.0 + gamma(2), 1.0 + gamma(3));
        let eta_dot = (r as Real + 1.0) * ETA * g_dot + 2.0 * (r as Real + 1.0) * ETA;
        for j in 0..n {
            let (mut dot, mut mag, mut exact) = (0.0, 0.0, true);
            for i in 0..r {
                let (aij, yi) = (a[self.rows[i] * n + j], self.y[i]);
                dot += aij * yi;
                mag += (aij * yi).abs();
                exact &= aij == 0.0 || yi == 0.0;
            }
            // Products with a zero factor are exactly zero: then s_j = c_j exactly.
            let sj = c[j] - dot;
            let err = if exact {
                0.0
            } else {
                let err_dot = mag * g_up * g_dot + eta_dot;
                let inner = err_dot + (sj.abs() * g1 + 2.0 * ETA) * U;
                inner * g2 + 3.0 * ETA
            };
            // A NaN (from a non-finite entry of `a`) is a shortfall no move repairs: `max`
            // would drop it.
            let short = err - sj;
            need = if short.is_nan() {
                Real::INFINITY
            } else {
                need.max(short)
            };
            self.rc.push((sj, err));
        }
        need
    }

    /// Tries the dual move `y = y0 - t u` for growing `t` until every reduced cost is proven
    /// non-negative.
    fn try_move(&mut self, a: &[Real], n: usize, c: &[Real], need: Real, limit: Real) -> bool {
        let umax = self.u.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
        if !(umax > 0.0 && umax.is_finite()) {
            return false;
        }
        // `u` is scaled so that the tight reduced costs grow by about `t` (`A_B^T R^T 1 = 1`
        // on the basic columns): the limit and the shortfall are in reduced-cost units. The
        // first step already moves y past its last digits.
        let ymax = self.y0.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
        let mut t = (4.0 * need).max(4.0 * U * ymax / umax);
        while t <= limit {
            for i in 0..self.y.len() {
                self.y[i] = self.y0[i] - t * self.u[i];
            }
            if self.reduced(a, n, c) <= 0.0 {
                return true;
            }
            t *= 4.0;
        }
        false
    }
}

/// `inv ~ bm^-1` (`bm` row-major `r x r`) by Gauss-Jordan elimination with partial pivoting,
/// `work` its `r x 2r` space. Its accuracy is not assumed: callers bound `||I - inv bm||`.
pub(crate) fn gauss_jordan(
    bm: &[Real],
    r: usize,
    work: &mut Vec<Real>,
    inv: &mut Vec<Real>,
) -> Result<(), Unproven> {
    let w = 2 * r;
    work.clear();
    work.resize(r * w, 0.0);
    for i in 0..r {
        work[i * w..i * w + r].copy_from_slice(&bm[i * r..(i + 1) * r]);
        work[i * w + r + i] = 1.0;
    }
    let t = work;
    for k in 0..r {
        let p = (k..r)
            .max_by(|&p, &q| t[p * w + k].abs().total_cmp(&t[q * w + k].abs()))
            .unwrap_or(k);
        let piv = t[p * w + k];
        if !(piv.abs() > 0.0 && piv.is_finite()) {
            return Err(Unproven::Conditioning);
        }
        if p != k {
            for col in 0..w {
                t.swap(p * w + col, k * w + col);
            }
        }
        for col in 0..w {
            t[k * w + col] /= piv;
        }
        for i in 0..r {
            let f = t[i * w + k];
            if i != k && f != 0.0 {
                for col in 0..w {
                    t[i * w + col] -= f * t[k * w + col];
                }
            }
        }
    }
    inv.clear();
    for i in 0..r {
        inv.extend_from_slice(&t[i * w + r..(i + 1) * w]);
    }
    if inv.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Unproven::Conditioning)
    }
}

/// The exact sign of `c - sum a_i y_i` (floating-point data, exact real arithmetic): every
/// product split exactly into two doubles by a fused multiply-add, the terms summed into a
/// non-overlapping expansion with Knuth's two-sum (Shewchuk), whose largest component has the
/// sign of the sum. Products that overflow or underflow give `-1` (no sign proven).
fn exact_sign(terms: impl Iterator<Item = (Real, Real)>, c: Real) -> i32 {
    fn two_sum(a: Real, b: Real) -> (Real, Real) {
        let s = a + b;
        let bb = s - a;
        (s, (a - (s - bb)) + (b - bb))
    }
    let mut e: Vec<Real> = vec![c];
    let grow = |x: Real, e: &mut Vec<Real>| {
        let mut q = x;
        for v in e.iter_mut() {
            let (s, err) = two_sum(q, *v);
            *v = err;
            q = s;
        }
        e.push(q);
    };
    for (a, y) in terms {
        let p = -(a * y);
        let lo = (-a).mul_add(y, -p);
        if !p.is_finite() || (p != 0.0 && p.abs() < 1e-290) || (a != 0.0 && y != 0.0 && p == 0.0) {
            return -1;
        }
        grow(p, &mut e);
        grow(lo, &mut e);
    }
    // The components are non-overlapping and increasing in magnitude: the last non-zero one
    // has the sign of the exact sum.
    match e.iter().rev().find(|v| **v != 0.0) {
        Some(v) if *v > 0.0 => 1,
        Some(_) => -1,
        None => 0,
    }
}

/// Proves that `A x = b, x >= 0` has a solution on the basis `cols` (computed values `x`,
/// ordered as `cols`), as [`Scratch::primal_upper`] does.
pub(crate) fn prove_feasible(
    a: &[Real],
    b: &[Real],
    n: usize,
    cols: &[usize],
    x: &[Real],
    s: &mut Scratch,
) -> Result<(), Unproven> {
    if x.iter().chain(a).chain(b).any(|v| !v.is_finite()) {
        return Err(Unproven::NonFinite);
    }
    let zero = vec![0.0; n];
    s.primal_upper(a, b, n, &zero, cols, x).map(|_| ())
}

/// Proves that column `j` with the basis `cols` (and `w ~ B^-1 A_j`, ordered as `cols`) is a
/// ray of descent: some `r = e_j + v`, `v >= 0` on `cols`, has `A r = 0` exactly and
/// `c^T r < 0`, so `min c^T x` is unbounded below once the problem is feasible.
pub(crate) fn prove_ray(
    a: &[Real],
    n: usize,
    c: &[Real],
    cols: &[usize],
    j: usize,
    w: &[Real],
    s: &mut Scratch,
) -> Result<(), Unproven> {
    let m = a.len() / n.max(1);
    let mut rhs = std::mem::take(&mut s.rhs);
    rhs.clear();
    rhs.extend((0..m).map(|i| -a[i * n + j]));
    let v: Vec<Real> = w.iter().map(|x| -x).collect();
    let out = if v.iter().chain(c).chain(a).any(|x| !x.is_finite()) {
        Err(Unproven::NonFinite)
    } else {
        // c^T v <= upper for the exact v, so c^T r <= c_j + upper, rounded up.
        s.primal_upper(a, &rhs, n, c, cols, &v).and_then(|upper| {
            let descent = c[j] + upper;
            if descent + up(descent.abs(), 1) * U * 2.0 < 0.0 {
                Ok(())
            } else {
                Err(Unproven::Dual)
            }
        })
    };
    s.rhs = rhs;
    out
}

/// A proven bound on the rounding error of `sum a_i b_i` computed in floating point.
pub(crate) fn dot_error(a: &[Real], b: &[Real]) -> Real {
    dot_err(a.iter().copied().zip(b.iter().copied())).1
}

/// `a + b` for non-negative error bounds, rounded up (the sum of bounds is a bound).
pub(crate) fn sum_up(a: Real, b: Real) -> Real {
    up(a + b, 2)
}

/// A proven bound on the rounding of one floating-point addition whose result is `x`.
pub(crate) fn add_error(x: Real) -> Real {
    up(x.abs(), 1) * U
}

/// A proven enclosure of `min c^T x  s.t.  A x = b, x >= 0` from the optimal basis `cols`
/// (computed basic values `x`, ordered as `cols`).
pub(crate) fn enclose(
    a: &[Real],
    b: &[Real],
    n: usize,
    c: &[Real],
    cols: &[usize],
    x: &[Real],
    s: &mut Scratch,
) -> Result<Enclosure, Unproven> {
    // A non-finite entry of `a` reaches a reduced cost or the factorization, and fails there.
    if !(x.iter().all(|v| v.is_finite())
        && c.iter().all(|v| v.is_finite())
        && b.iter().all(|v| v.is_finite()))
    {
        return Err(Unproven::NonFinite);
    }
    // Lower bound first (its factorization then serves the primal side in the common case),
    // then the upper bound: an exactly feasible point, and its cost.
    let lower = dual_lower(a, b, n, c, cols, s)?;
    let upper = s.primal_upper(a, b, n, c, cols, x)?;
    if lower.is_finite() && upper.is_finite() {
        Ok(Enclosure { lower, upper })
    } else {
        Err(Unproven::NonFinite)
    }
}

/// A proven lower bound of the optimum: a dual point y (over every row a column reaches; zero
/// on the zero rows) with every reduced cost proven non-negative, and `b^T y` rounded down.
fn dual_lower(
    a: &[Real],
    b: &[Real],
    n: usize,
    c: &[Real],
    cols: &[usize],
    s: &mut Scratch,
) -> Result<Real, Unproven> {
    s.factor(a, b, n, cols, true)?;
    let r = s.rows.len();
    s.y.clear();
    for i in 0..r {
        let yi: Real = (0..r).map(|k| s.inv[k * r + i] * c[cols[k]]).sum();
        s.y.push(yi);
    }
    // The basic reduced costs are zero up to rounding, so the move below is almost always
    // needed: first try it at once with a step past the rounding of y and of the reduced
    // costs (one pass over the columns), then from the measured shortfall.
    let c_max = c.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    s.u.clear();
    for i in 0..r {
        let ui: Real = (0..r).map(|k| s.inv[k * r + i]).sum();
        s.u.push(ui);
    }
    let (ymax, umax) = (
        s.y.iter().fold(0.0, |m: Real, v| m.max(v.abs())),
        s.u.iter().fold(0.0, |m: Real, v| m.max(v.abs())),
    );
    let a_max = a.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    s.y0.clone_from(&s.y);
    if umax > 0.0 && umax.is_finite() {
        let t = (8.0 * (r as Real + 2.0) * U * (c_max + a_max * ymax)).max(4.0 * U * ymax / umax);
        for i in 0..r {
            s.y[i] = s.y0[i] - t * s.u[i];
        }
        if t <= MOVE_REL * c_max && s.reduced(a, n, c) <= 0.0 {
            return Ok(dual_value(b, s));
        }
        s.y.clone_from(&s.y0);
    }
    let need = s.reduced(a, n, c);
    if !need.is_finite() {
        return Err(Unproven::NonFinite);
    }
    // The move repairs rounding, not a basis that is not optimal: a shortfall past
    // `MOVE_REL * max |c_j|` is refused (its bound would be sound but loose).
    if need > MOVE_REL * c_max {
        return Err(Unproven::Dual);
    }
    if need > 0.0 {
        // Move y to y - t u with A_j^T u > 0 on the columns whose reduced cost is about zero
        // (the basic ones, and ties): u = R^T 1 (every basic reduced cost grows by t), else
        // the sum of those columns, each scaled to a largest entry of 1 (a tie's columns lie
        // in a pointed cone when the block is bounded). The step grows until it registers in
        // y's last digits, within the repair's limit.
        let limit = 16.0 * MOVE_REL * c_max;
        s.y0.clone_from(&s.y);
        s.u.clear();
        for i in 0..r {
            let ui: Real = (0..r).map(|k| s.inv[k * r + i]).sum();
            s.u.push(ui);
        }
        let mut moved = s.try_move(a, n, c, need, limit);
        if !moved {
            // The tight set, from the reduced costs at y0.
            s.y.clone_from(&s.y0);
            s.reduced(a, n, c);
            s.u.clear();
            s.u.resize(r, 0.0);
            for j in 0..n {
                let (sj, err) = s.rc[j];
                if sj - err > MOVE_REL * c_max {
                    continue;
                }
                let norm = (0..r).fold(0.0, |m: Real, k| m.max(a[s.rows[k] * n + j].abs()));
                if norm > 0.0 {
                    for i in 0..r {
                        s.u[i] += a[s.rows[i] * n + j] / norm;
                    }
                }
            }
            // Scaled so that the smallest growth among the tight columns is 1 (none may shrink).
            let mut grow = Real::INFINITY;
            for j in 0..n {
                let (sj, err) = s.rc[j];
                if sj - err <= MOVE_REL * c_max {
                    let g: Real = (0..r).map(|i| a[s.rows[i] * n + j] * s.u[i]).sum();
                    grow = grow.min(g);
                }
            }
            if grow > 0.0 && grow.is_finite() {
                for v in &mut s.u {
                    *v /= grow;
                }
                moved = s.try_move(a, n, c, need, limit);
            }
        }
        if !moved {
            // Last: the exact signs of the reduced costs at y0 itself (ties that the data make
            // exactly zero, such as a zero-cost ray, can be proven only there).
            s.y.clone_from(&s.y0);
            let rows = &s.rows;
            let exact = (0..n).all(|j| exact_sign((0..r).map(|i| (a[rows[i] * n + j], s.y0[i])), c[j]) >= 0);
            if !exact {
                return Err(Unproven::Dual);
            }
        }
    }
    Ok(dual_value(b, s))
}

/// `b^T y` for the proven dual point in `s.y`, rounded down (weak duality: `p* >= b^T y`).
fn dual_value(b: &[Real], s: &Scratch) -> Real {
    let r = s.rows.len();
    let (by, by_err) = dot_err((0..r).map(|i| (b[s.rows[i]], s.y[i])));
    by - up(by_err + up(by.abs(), 1) * U * 2.0, 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// min x0 + 2 x1 + 3 x2  s.t.  x0 + x1 + x2 = 1, x1 - x2 = 0.25: optimum at x0 = 0.75,
    /// x1 = 0.25, value 1.25 exactly.
    #[test]
    fn a_known_optimum_is_enclosed_tightly() {
        let a = [1.0, 1.0, 1.0, 0.0, 1.0, -1.0];
        let b = [1.0, 0.25];
        let c = [1.0, 2.0, 3.0];
        let e = enclose(&a, &b, 3, &c, &[0, 1], &[0.75, 0.25], &mut Scratch::default()).unwrap();
        assert!(e.lower <= 1.25 && 1.25 <= e.upper, "{e:?}");
        assert!(e.upper - e.lower < 1e-13, "{e:?}");
        // A wrong basis value is not optimal-feasible: a negative basic value is refused.
        assert_eq!(
            enclose(&a, &b, 3, &c, &[0, 1], &[1.25, -0.25], &mut Scratch::default()).unwrap_err(),
            Unproven::Primal
        );
    }

    /// A non-optimal basis: its reduced cost is clearly negative, and no dual move fixes it.
    #[test]
    fn a_non_optimal_basis_is_not_proven() {
        let a = [1.0, 1.0];
        let b = [1.0];
        let c = [2.0, 1.0];
        assert_eq!(
            enclose(&a, &b, 2, &c, &[0], &[1.0], &mut Scratch::default()).unwrap_err(),
            Unproven::Dual
        );
        let e = enclose(&a, &b, 2, &c, &[1], &[1.0], &mut Scratch::default()).unwrap();
        assert!(e.lower <= 1.0 && 1.0 <= e.upper);
    }

    /// A zero-cost ray that rounding hides: `min x0 - x1` with `3 x0 - 3 x1 = 1` is 1/3 on the
    /// whole ray, but `y = fl(1/3)` leaves the tie's reduced cost `-1 + 3 fl(1/3)` below zero
    /// in exact arithmetic, and no move of `y` raises both columns: not proven, never a number.
    /// With `2 x0 - 2 x1 = 1` (`y = 1/2` exact) the tie is exactly zero and proven.
    #[test]
    fn a_tie_rounding_hides_is_unproven_and_an_exact_one_is_proven() {
        let e = enclose(
            &[3.0, -3.0],
            &[1.0],
            2,
            &[1.0, -1.0],
            &[0],
            &[1.0 / 3.0],
            &mut Scratch::default(),
        );
        assert_eq!(e.unwrap_err(), Unproven::Dual);
        let e = enclose(
            &[2.0, -2.0],
            &[1.0],
            2,
            &[1.0, -1.0],
            &[0],
            &[0.5],
            &mut Scratch::default(),
        )
        .unwrap();
        assert!(
            e.lower <= 0.5 && 0.5 <= e.upper && e.upper - e.lower < 1e-15,
            "{e:?}"
        );
    }

    /// Perturbed data: the enclosure holds the exact rational optimum of a random LP, found by
    /// enumerating every basis in exact-ish arithmetic (here: the 2 x 2 bases of a 2 x 5 LP,
    /// solved by Cramer's rule in f64 and compared with a generous allowance only for that
    /// reference's own rounding).
    #[test]
    fn random_lps_are_enclosed_with_their_brute_force_optimum() {
        let mut seed: u64 = 7;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as Real / (1u64 << 53) as Real) * 2.0 - 1.0
        };
        let mut proven = 0;
        for _ in 0..400 {
            let n = 5;
            let a: Vec<Real> = (0..2 * n).map(|_| rnd()).collect();
            let b = [rnd().abs() + 0.1, rnd()];
            let c: Vec<Real> = (0..n).map(|_| rnd()).collect();
            // Brute force over bases.
            let mut best: Option<(Real, [usize; 2], [Real; 2])> = None;
            for p in 0..n {
                for q in p + 1..n {
                    let det = a[p] * a[n + q] - a[q] * a[n + p];
                    if det.abs() < 1e-3 {
                        continue;
                    }
                    let xp = (b[0] * a[n + q] - a[q] * b[1]) / det;
                    let xq = (a[p] * b[1] - b[0] * a[n + p]) / det;
                    if xp < 0.0 || xq < 0.0 {
                        continue;
                    }
                    let v = c[p] * xp + c[q] * xq;
                    if best.is_none_or(|(bv, _, _)| v < bv) {
                        best = Some((v, [p, q], [xp, xq]));
                    }
                }
            }
            let Some((v, cols, x)) = best else { continue };
            if let Ok(e) = enclose(&a, &b, n, &c, &cols, &x, &mut Scratch::default()) {
                proven += 1;
                let slack = 1e-12 * (1.0 + v.abs());
                assert!(e.lower - slack <= v && v <= e.upper + slack, "{e:?} vs {v}");
                assert!(e.upper - e.lower < 1e-9 * (1.0 + v.abs()), "{e:?}");
            }
        }
        assert!(proven > 100, "only {proven} proven");
    }

    /// `x <= num / den` exactly (`den > 0`), for the magnitudes of these tests.
    fn le_rational(x: Real, num: i128, den: i128) -> bool {
        assert!(den > 0 && x.is_finite());
        if x == 0.0 {
            return num >= 0;
        }
        let bits = x.to_bits();
        let neg = bits >> 63 == 1;
        let exp = ((bits >> 52) & 0x7ff) as i64;
        let frac = (bits & ((1u64 << 52) - 1)) as i128;
        let (mant, e) = if exp == 0 {
            (frac, -1074)
        } else {
            (frac | (1i128 << 52), exp - 1075)
        };
        let mant = if neg { -mant } else { mant };
        if e >= 0 {
            assert!(e < 40, "value too large for the exact comparison");
            (mant << e) * den <= num
        } else if -e <= 80 {
            mant * den <= num << (-e)
        } else {
            // |x| < 2^-27, far below any non-zero num / den of these tests (|den| < 2^20).
            assert!(den < 1 << 20);
            if num != 0 {
                num > 0
            } else {
                neg
            }
        }
    }

    fn det(m: &[i128], r: usize) -> i128 {
        match r {
            1 => m[0],
            2 => m[0] * m[3] - m[1] * m[2],
            3 => {
                m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6])
                    + m[2] * (m[3] * m[7] - m[4] * m[6])
            }
            _ => unreachable!(),
        }
    }

    /// The exact optimum `num / den` of `min c^T x, A x = b, x >= 0` (integer data, full row
    /// rank) by enumerating every basis in exact integer arithmetic (Cramer's rule): a basis
    /// that is primal and dual feasible. `None` when none is (infeasible or unbounded).
    fn exact_optimum(a: &[i128], b: &[i128], c: &[i128], m: usize, n: usize) -> Option<(i128, i128)> {
        let mut pick = vec![0usize; m];
        fn next(p: &mut [usize], n: usize) -> bool {
            let m = p.len();
            for i in (0..m).rev() {
                if p[i] < n - m + i {
                    p[i] += 1;
                    for k in i + 1..m {
                        p[k] = p[k - 1] + 1;
                    }
                    return true;
                }
            }
            false
        }
        for (i, v) in pick.iter_mut().enumerate() {
            *v = i;
        }
        loop {
            let bm: Vec<i128> = (0..m * m).map(|k| a[(k / m) * n + pick[k % m]]).collect();
            let d = det(&bm, m);
            if d != 0 {
                // x_k = D_k / d, D_k with column k replaced by b.
                let dk: Vec<i128> = (0..m)
                    .map(|k| {
                        let mut t = bm.clone();
                        for i in 0..m {
                            t[i * m + k] = b[i];
                        }
                        det(&t, m)
                    })
                    .collect();
                let primal = dk.iter().all(|v| v * d.signum() >= 0);
                // y_i = E_i / d from B^T y = c_B; s_j d = c_j d - sum_i A_ij E_i.
                let bt: Vec<i128> = (0..m * m).map(|k| bm[(k % m) * m + k / m]).collect();
                let e: Vec<i128> = (0..m)
                    .map(|i| {
                        let mut t = bt.clone();
                        for r in 0..m {
                            t[r * m + i] = c[pick[r]];
                        }
                        det(&t, m)
                    })
                    .collect();
                let dual = (0..n).all(|j| {
                    let sd = c[j] * d - (0..m).map(|i| a[i * n + j] * e[i]).sum::<i128>();
                    sd * d.signum() >= 0
                });
                if primal && dual {
                    let num: i128 = (0..m).map(|k| c[pick[k]] * dk[k]).sum();
                    return Some(if d < 0 { (-num, -d) } else { (num, d) });
                }
            }
            if !next(&mut pick, n) {
                return None;
            }
        }
    }

    /// Small-integer LPs (many zeros, ties and degenerate bases) solved by the simplex in
    /// floating point: every enclosure holds the exact rational optimum, compared exactly, and
    /// almost every optimum is proven (the rest are degenerate in ways only exact arithmetic
    /// decides: a basic value that may be zero or slightly negative with more rows than kept
    /// columns, a tie that no dual move resolves).
    #[test]
    fn enclosures_hold_the_exact_rational_optimum() {
        use crate::wrench::simplex::{phase1, Scratch as LpScratch, Solved};
        let mut seed: u64 = 11;
        let mut rnd = move |k: i128| -> i128 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 33) as i128).rem_euclid(2 * k + 1) - k
        };
        let (mut solved, mut proven) = (0, 0);
        for trial in 0..8000 {
            let m = 1 + trial % 3;
            let n = m + 2 + trial % 4;
            // About a third of the entries zero, as contacts that miss a joint make them.
            let a: Vec<i128> = (0..m * n).map(|_| if rnd(2) == 0 { 0 } else { rnd(6) }).collect();
            let b: Vec<i128> = (0..m)
                .map(|_| if rnd(3) == 0 { 0 } else { rnd(5).abs() })
                .collect();
            let c: Vec<i128> = (0..n).map(|_| rnd(4)).collect();
            let Some((num, den)) = exact_optimum(&a, &b, &c, m, n) else {
                continue;
            };
            let af: Vec<Real> = a.iter().map(|v| *v as Real).collect();
            let bf: Vec<Real> = b.iter().map(|v| *v as Real).collect();
            let cf: Vec<Real> = c.iter().map(|v| *v as Real).collect();
            let Some(fb) = phase1(&af, &bf, n) else { continue };
            let mut ls = LpScratch::default();
            let Solved::Optimal(v) = fb.solve(&cf, &mut ls) else {
                continue;
            };
            solved += 1;
            let (cols, x): (Vec<usize>, Vec<Real>) = ls.basic(n).unzip();
            if let Ok(e) = enclose(&af, &bf, n, &cf, &cols, &x, &mut Scratch::default()) {
                proven += 1;
                assert!(
                    le_rational(e.lower, num, den),
                    "lower {} above {num}/{den}",
                    e.lower
                );
                // upper >= num / den  <=>  -upper <= -num / den.
                assert!(
                    le_rational(-e.upper, -num, den),
                    "upper {} below {num}/{den}",
                    e.upper
                );
                let g = e.gap_to(v);
                assert!(
                    le_rational(v - g, num, den) && le_rational(-(v + g), -num, den),
                    "gap {g} of {v} misses {num}/{den}"
                );
                // Tight next to Theorem 1's band (SIGN_REL = 1e-9 of the scale): the dual move
                // can cost up to about 1e-12 of the value on ties.
                assert!(e.upper - e.lower <= 1e-10 * (1.0 + v.abs()), "{e:?}");
            }
        }
        assert!(solved > 1500, "only {solved} solved");
        assert!(proven * 100 >= solved * 97, "only {proven} of {solved} proven");
    }
}
