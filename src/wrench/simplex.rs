//! A dense two-phase simplex for tiny LPs `min c^T x  s.t.  A x = b, x >= 0`: Dantzig's rule,
//! switching to Bland's rule after a run of degenerate pivots (so it cannot cycle). Phase 1
//! finds one feasible basis; phase 2 starts every objective from it, which is what the twelve
//! extremes of Phi per finger need.
//!
//! Tolerances are relative: a pivot element must exceed `PIVOT_REL * scale` where `scale` is the
//! largest `|A_ij|`; the phase-1 residual counts as zero below `FEAS_REL * |b|_inf` (rows equilibrated first).
//!
//! Bland's rule terminates in exact arithmetic; in floating point an iteration cap guards
//! against pathologies. Reaching it is never reported as an optimum: it is
//! [`SolverTrouble::MaxIterations`](super::SolverTrouble::MaxIterations).

use crate::math::Real;

#[cfg(test)]
thread_local! {
    /// A lower iteration cap for tests that must reach the cap.
    pub(crate) static TEST_CAP: std::cell::Cell<Option<usize>> = const { std::cell::Cell::new(None) };
}

/// The iteration cap of a tableau with `w` columns and `m` rows.
fn iteration_cap(w: usize, m: usize) -> usize {
    let cap = 50 * (w + m) + 100;
    #[cfg(test)]
    let cap = TEST_CAP.with(|c| c.get()).unwrap_or(cap);
    cap
}

/// The simplex stopped at its iteration cap (floating-point trouble, never an optimum).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CapReached;

/// Relative pivot tolerance.
pub(crate) const PIVOT_REL: Real = 1e-11;
/// Relative feasibility tolerance.
pub(crate) const FEAS_REL: Real = 1e-9;
/// Relative optimality tolerance on reduced costs.
const COST_REL: Real = 1e-11;

/// The outcome of one phase-2 solve, dense (tests).
#[cfg(test)]
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LpResult {
    /// Optimal value and an optimal `x`.
    Optimal { value: Real, x: Vec<Real> },
    /// The objective decreases without bound along `x0 + t ray`, `ray >= 0`, `A ray = 0`.
    Unbounded { ray: Vec<Real> },
    /// The iteration cap was reached.
    Cap,
}

/// A feasible basis of `A x = b, x >= 0`, ready for any number of objectives.
#[derive(Clone, Debug, Default)]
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
#[cfg(test)]
pub(crate) fn phase1(a: &[Real], b: &[Real], n: usize) -> Option<FeasibleBasis> {
    let mut fb = FeasibleBasis::default();
    phase1_into(a, b, n, &mut fb, &mut Scratch::default())
        .expect("no cap in these tests")
        .then_some(fb)
}

/// Phase 1 into reused storage: `Ok(true)` and a feasible basis in `fb`, `Ok(false)` when
/// `A x = b, x >= 0` has no solution, `Err` at the iteration cap. `a` is row-major `m x n`.
pub(crate) fn phase1_into(
    a: &[Real],
    b: &[Real],
    n: usize,
    fb: &mut FeasibleBasis,
    s: &mut Scratch,
) -> Result<bool, CapReached> {
    let m = b.len();
    debug_assert_eq!(a.len(), m * n);
    let w = n + m + 1;
    let Some((scale, bnorm)) = equilibrated_tableau(a, b, n, &mut s.t) else {
        return Ok(false);
    };
    let t = &mut s.t;
    let scale = scale.max(Real::MIN_POSITIVE);
    let piv_tol = PIVOT_REL * scale;
    // The residual is in the units of the right-hand side (the rows are unit-free now), so
    // only `|b|` may scale its tolerance: a term in the matrix scale would make it absolute.
    let feas_tol = FEAS_REL * bnorm;
    let basis = &mut s.basis;
    basis.clear();
    basis.extend(n..n + m);
    // Phase-1 cost: sum of artificials; reduced costs r_j = -sum_i t_ij over structurals.
    let cost = &mut s.cost;
    cost.clear();
    cost.resize(w, 0.0);
    for i in 0..m {
        for j in 0..n {
            cost[j] -= t[i * w + j];
        }
        cost[w - 1] -= t[i * w + w - 1];
    }
    // Phase 1 is bounded below by 0; `Unbounded` can only mean that every positive entry of
    // the entering column is below the pivot tolerance, and then the residual below decides.
    let tab = Tableau {
        m,
        w,
        piv_tol,
        cost_tol: COST_REL * scale,
    };
    if tab.run(t, cost, basis, n + m) == Run::Cap {
        return Err(CapReached);
    }
    if -cost[w - 1] > feas_tol {
        return Ok(false);
    }
    feasible_basis_of(t, basis, n, m, piv_tol, fb);
    Ok(true)
}

/// The phase-1 tableau of `A x = b` into `t` (n structural + m artificial columns, plus the
/// right-hand side): each row equilibrated to a largest entry of 1 and signed so its
/// right-hand side is non-negative, the same system in units that no longer matter, so the
/// tolerances (relative to the largest entry) mean the same at every scale (`B^-1 A` and
/// `B^-1 b` do not change). Returns the largest entry and the largest right-hand side, or
/// `None` when a row no column reaches has a non-zero right-hand side (no solution).
fn equilibrated_tableau(a: &[Real], b: &[Real], n: usize, t: &mut Vec<Real>) -> Option<(Real, Real)> {
    let m = b.len();
    let w = n + m + 1;
    t.clear();
    t.resize(m * w, 0.0);
    let (mut scale, mut bnorm): (Real, Real) = (0.0, 0.0);
    let b_max = b.iter().fold(0.0, |s: Real, v| s.max(v.abs()));
    for i in 0..m {
        let row = &a[i * n..(i + 1) * n];
        let r = row.iter().fold(0.0, |s: Real, v| s.max(v.abs()));
        if r == 0.0 {
            // A row no column reaches (a joint beyond every contact): it holds only a zero
            // right-hand side, which it compares with the others' (the only unit it has).
            if b[i].abs() > FEAS_REL * b_max {
                return None;
            }
            t[i * w + n + i] = 1.0;
            continue;
        }
        let eq = if r > 0.0 && r.is_finite() { 1.0 / r } else { 1.0 };
        let sg = if b[i] < 0.0 { -eq } else { eq };
        for (j, v) in row.iter().enumerate() {
            t[i * w + j] = sg * v;
            scale = scale.max(t[i * w + j].abs());
        }
        t[i * w + n + i] = 1.0;
        t[i * w + w - 1] = sg * b[i];
        bnorm = bnorm.max(t[i * w + w - 1].abs());
    }
    Some((scale, bnorm))
}

/// From the optimal phase-1 tableau: artificials driven out of the basis (redundant rows
/// dropped), then the structural rows and their basis into `fb`.
fn feasible_basis_of(
    t: &mut [Real],
    basis: &mut [usize],
    n: usize,
    m: usize,
    piv_tol: Real,
    fb: &mut FeasibleBasis,
) {
    let w = n + m + 1;
    fb.tab.clear();
    fb.basis.clear();
    for i in 0..m {
        if basis[i] >= n {
            let piv = (0..n)
                .filter(|&j| t[i * w + j].abs() > piv_tol)
                .max_by(|&p, &q| t[i * w + p].abs().total_cmp(&t[i * w + q].abs()));
            match piv {
                Some(j) => pivot(t, basis, m, w, i, j),
                None => continue,
            }
        }
    }
    for i in 0..m {
        if basis[i] < n {
            fb.tab.extend_from_slice(&t[i * w..i * w + n]);
            fb.tab.push(t[i * w + w - 1].max(0.0));
            fb.basis.push(basis[i]);
        }
    }
    fb.rows = fb.basis.len();
    fb.n = n;
    fb.piv_tol = piv_tol;
}

/// Reusable working storage for [`FeasibleBasis::solve`] (no allocation per objective).
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    t: Vec<Real>,
    basis: Vec<usize>,
    cost: Vec<Real>,
}

/// The outcome of one phase-2 solve, its solution left in the [`Scratch`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Solved {
    /// Optimal: `x[basis[i]] = value_i` (see [`Scratch::basic`]).
    Optimal(Real),
    /// Unbounded along entering column `j`: `ray = e_j - B^-1 A_j` (see [`Scratch::ray`]).
    Unbounded(usize),
    /// The iteration cap was reached: no verdict.
    Cap,
}

impl Scratch {
    /// The basic variables of the last solve: `(column, value)`.
    pub(crate) fn basic(&self, n: usize) -> impl Iterator<Item = (usize, Real)> + '_ {
        let w = n + 1;
        self.basis
            .iter()
            .enumerate()
            .map(move |(i, &j)| (j, self.t[i * w + n]))
    }

    /// The basic columns and the entering column `j` of the last tableau: `(column, (B^-1
    /// A_j)_i)` per basic row (an unbounded solve's ray is `e_j - B^-1 A_j`).
    pub(crate) fn entering(&self, n: usize, j: usize) -> impl Iterator<Item = (usize, Real)> + '_ {
        let w = n + 1;
        self.basis
            .iter()
            .enumerate()
            .map(move |(i, &b)| (b, self.t[i * w + j]))
    }

    /// The recession ray of an unbounded solve along entering column `j`: `(column, weight)`.
    pub(crate) fn ray(&self, n: usize, j: usize) -> impl Iterator<Item = (usize, Real)> + '_ {
        let w = n + 1;
        std::iter::once((j, 1.0)).chain(
            self.basis
                .iter()
                .enumerate()
                .map(move |(i, &b)| (b, (-self.t[i * w + j]).max(0.0))),
        )
    }
}

impl FeasibleBasis {
    /// Phase 2 from this basis: minimize `c^T x` (reduced costs count as negative below
    /// `-COST_REL * max |c_j|`), working in `s`.
    pub(crate) fn solve(&self, c: &[Real], s: &mut Scratch) -> Solved {
        let (m, n, w) = (self.rows, self.n, self.n + 1);
        s.t.clear();
        s.t.extend_from_slice(&self.tab);
        s.basis.clear();
        s.basis.extend_from_slice(&self.basis);
        s.cost.clear();
        s.cost.extend_from_slice(c);
        s.cost.push(0.0);
        for i in 0..m {
            let cb = c[s.basis[i]];
            if cb != 0.0 {
                for j in 0..w {
                    s.cost[j] -= cb * s.t[i * w + j];
                }
            }
        }
        let c_scale = c.iter().fold(0.0, |a: Real, v| a.max(v.abs()));
        let cost_tol = COST_REL * c_scale.max(Real::MIN_POSITIVE);
        let tab = Tableau {
            m,
            w,
            piv_tol: self.piv_tol,
            cost_tol,
        };
        match tab.run(&mut s.t, &mut s.cost, &mut s.basis, n) {
            Run::Optimal => Solved::Optimal(-s.cost[w - 1]),
            Run::Unbounded(j) => Solved::Unbounded(j),
            Run::Cap => Solved::Cap,
        }
    }

    /// The duals `y` of the last optimal solve in `s` (`y^T A_B = c_B^T` over the optimal basis
    /// `B`): the sensitivity `d value / d b` of the optimum to the right-hand side. `a` is the
    /// original row-major `m x n` matrix of phase 1. With redundant rows the minimum-norm `y`
    /// is returned; every solution gives the same `y^T db` for `db` in the range of `A`.
    pub(crate) fn duals(&self, a: &[Real], m: usize, c: &[Real], s: &Scratch) -> Vec<Real> {
        let n = self.n;
        let r = s.basis.len();
        if m == 0 || r == 0 {
            return vec![0.0; m];
        }
        // A_B^T (r x m) y = c_B.
        let abt = nalgebra::DMatrix::from_fn(r, m, |i, k| a[k * n + s.basis[i]]);
        let cb = nalgebra::DVector::from_fn(r, |i, _| c[s.basis[i]]);
        if r == m {
            if let Some(y) = square_solve(&abt, &cb) {
                return y;
            }
        }
        let svd = abt.svd(true, true);
        let tol = 1e-12 * svd.singular_values.max().max(Real::MIN_POSITIVE);
        svd.solve(&cb, tol)
            .map(|y| y.iter().copied().collect())
            .unwrap_or_else(|_| vec![0.0; m])
    }

    /// [`FeasibleBasis::solve`] with a dense, allocated result.
    #[cfg(test)]
    pub(crate) fn minimize(&self, c: &[Real]) -> LpResult {
        let mut s = Scratch::default();
        match self.solve(c, &mut s) {
            Solved::Optimal(value) => {
                let mut x = vec![0.0; self.n];
                for (j, v) in s.basic(self.n) {
                    x[j] = v;
                }
                LpResult::Optimal { value, x }
            }
            Solved::Unbounded(j) => {
                let mut ray = vec![0.0; self.n];
                for (k, v) in s.ray(self.n, j) {
                    ray[k] = v;
                }
                LpResult::Unbounded { ray }
            }
            Solved::Cap => LpResult::Cap,
        }
    }

    /// The feasible basis: `(column, value)` per kept row.
    pub(crate) fn basic(&self) -> impl Iterator<Item = (usize, Real)> + '_ {
        let w = self.n + 1;
        self.basis
            .iter()
            .enumerate()
            .map(move |(i, &j)| (j, self.tab[i * w + self.n]))
    }

    /// Number of structural columns.
    pub(crate) fn cols(&self) -> usize {
        self.n
    }
}

/// How a run of simplex iterations ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Run {
    /// No reduced cost below `-cost_tol`: optimal.
    Optimal,
    /// Unbounded along entering column `j`.
    Unbounded(usize),
    /// The iteration cap was reached.
    Cap,
}

/// The shape and tolerances of a tableau: `m` rows of width `w` (the last column is the
/// right-hand side).
struct Tableau {
    m: usize,
    w: usize,
    piv_tol: Real,
    cost_tol: Real,
}

impl Tableau {
    /// Simplex iterations over entering columns `0..enter_cols`.
    fn run(&self, t: &mut [Real], cost: &mut [Real], basis: &mut [usize], enter_cols: usize) -> Run {
        let Tableau { m, w, .. } = *self;
        // Dantzig's rule (most negative reduced cost) until a run of degenerate pivots, then
        // Bland's rule (lowest index), which cannot cycle; the cap only guards against
        // floating-point pathologies.
        let mut degenerate = 0;
        let cap = iteration_cap(w, m);
        for it in 0..=cap {
            let bland = degenerate > 2 * m + 4;
            let Some(j) = self.entering(cost, enter_cols, bland) else {
                return Run::Optimal;
            };
            if it == cap {
                break;
            }
            let Some((i, ratio)) = self.leaving(t, basis, j) else {
                return Run::Unbounded(j);
            };
            if ratio <= 0.0 {
                degenerate += 1;
            } else if !bland {
                degenerate = 0;
            }
            pivot(t, basis, m, w, i, j);
            let f = cost[j];
            for k in 0..w {
                cost[k] -= f * t[i * w + k];
            }
        }
        Run::Cap
    }

    /// The entering column: the most negative reduced cost, or with `bland` the lowest index.
    fn entering(&self, cost: &[Real], enter_cols: usize, bland: bool) -> Option<usize> {
        let tol = self.cost_tol;
        if bland {
            (0..enter_cols).find(|&j| cost[j] < -tol)
        } else {
            (0..enter_cols)
                .filter(|&j| cost[j] < -tol)
                .min_by(|&a, &b| cost[a].total_cmp(&cost[b]))
        }
    }

    /// The ratio test for entering column `j`: the leaving row and its ratio (ties to the
    /// lowest basic index), or `None` when the column has no positive pivot (unbounded).
    fn leaving(&self, t: &[Real], basis: &[usize], j: usize) -> Option<(usize, Real)> {
        let w = self.w;
        let mut best: Option<(usize, Real)> = None;
        for i in 0..self.m {
            let aij = t[i * w + j];
            if aij > self.piv_tol {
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
        best
    }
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

/// Rows from which faer's LU replaces nalgebra's in [`square_solve`]: measured on the 2-core
/// machines (docs/dependencies.md, `cargo bench --bench factorization`), nalgebra is faster on
/// the small blocks of uncoupled fingers and faer on the large coupled blocks of tendon hands.
pub(crate) const FAER_MIN_ROWS: usize = 56;

/// Solves a square system by LU with partial pivoting (faer from [`FAER_MIN_ROWS`] rows,
/// nalgebra below), or `None` when the matrix is singular or ill-conditioned (condition number
/// past about `1e10`), for the caller's SVD fallback.
pub(crate) fn square_solve(a: &nalgebra::DMatrix<Real>, b: &nalgebra::DVector<Real>) -> Option<Vec<Real>> {
    let m = a.nrows();
    let y: Vec<Real> = if m >= FAER_MIN_ROWS {
        use faer::linalg::solvers::Solve;
        let fa = faer::MatRef::from_column_major_slice(a.as_slice(), m, m);
        let mut rhs = faer::Mat::<Real>::from_fn(m, 1, |i, _| b[i]);
        fa.partial_piv_lu().solve_in_place(&mut rhs);
        (0..m).map(|i| rhs[(i, 0)]).collect()
    } else {
        a.clone().lu().solve(b)?.iter().copied().collect()
    };
    // Refuse ill-conditioned systems: a backward-stable solve of a singular matrix has a small
    // residual but a huge solution (||A|| ||x|| / ||b|| bounds the condition number from below).
    let x = nalgebra::DVector::from_column_slice(&y);
    let res = (a * &x - b).amax();
    let (na, nx, nb) = (a.amax(), x.amax(), b.amax());
    let ok = y.iter().all(|v| v.is_finite())
        && res <= 1e-10 * (na * nx + nb).max(Real::MIN_POSITIVE)
        && na * nx <= 1e10 * nb.max(Real::MIN_POSITIVE);
    ok.then_some(y)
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
    fn the_iteration_cap_is_trouble_not_an_optimum() {
        // Two objectives with different optimal bases (x = (8/5, 6/5) and the slacks (4, 6)):
        // no single basis is optimal for both, so with no pivot allowed one of them stops at
        // the cap, and neither is reported as an optimum it did not reach.
        let a = [1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0];
        let fb = phase1(&a, &[4.0, 6.0], 4).unwrap();
        let objectives = [[-1.0, -1.0, 0.0, 0.0], [0.0, 0.0, -1.0, -1.0]];
        let optima = [-2.8, -10.0];
        TEST_CAP.with(|c| c.set(Some(0)));
        let capped: Vec<LpResult> = objectives.iter().map(|c| fb.minimize(c)).collect();
        // Phase 1 of a problem that needs pivots also stops at the cap.
        let mut s = Scratch::default();
        let p1 = phase1_into(
            &[1.0, 1.0, 1.0, -1.0],
            &[2.0, 0.5],
            2,
            &mut FeasibleBasis::default(),
            &mut s,
        );
        TEST_CAP.with(|c| c.set(None));
        assert!(capped.contains(&LpResult::Cap), "{capped:?}");
        for (r, v) in capped.iter().zip(optima) {
            if let LpResult::Optimal { value, .. } = r {
                approx::assert_relative_eq!(*value, v, epsilon = 1e-12);
            }
        }
        assert_eq!(p1, Err(CapReached));
        for (c, v) in objectives.iter().zip(optima) {
            match fb.minimize(c) {
                LpResult::Optimal { value, .. } => approx::assert_relative_eq!(value, v, epsilon = 1e-12),
                r => panic!("{r:?}"),
            }
        }
    }

    #[test]
    fn square_solves_agree_with_svd_on_both_sides_of_the_faer_crossover() {
        let mut u = crate::math::uniform(0x2545_f491_4f6c_dd1d);
        let mut next = || u() - 0.5;
        for m in [6, 20, 50, super::FAER_MIN_ROWS - 1, super::FAER_MIN_ROWS, 64] {
            let a = nalgebra::DMatrix::from_fn(m, m, |i, j| next() + if i == j { 2.0 } else { 0.0 });
            let b = nalgebra::DVector::from_fn(m, |_, _| next());
            let y = super::square_solve(&a, &b).expect("a non-singular system");
            let reference = a.clone().svd(true, true).solve(&b, 1e-14).unwrap();
            for (u, v) in y.iter().zip(reference.iter()) {
                approx::assert_relative_eq!(*u, *v, epsilon = 1e-11);
            }
            // A singular system is refused on both paths (the caller falls back to the SVD).
            let mut s = a.clone();
            let row = s.row(0).clone_owned();
            s.set_row(1, &row);
            assert!(super::square_solve(&s, &b).is_none(), "m = {m}");
        }
    }

    #[test]
    fn duals_are_the_sensitivity_of_the_optimum() {
        // min -x0 - x1 s.t. x0 + 2 x1 + s = b0, 3 x0 + x1 + s' = b1: the optimum is
        // -(2 b0 + b1) / 5 while both slacks are non-basic, so d value / d b = (-2/5, -1/5).
        let a = [1.0, 2.0, 1.0, 0.0, 3.0, 1.0, 0.0, 1.0];
        let c = [-1.0, -1.0, 0.0, 0.0];
        let fb = phase1(&a, &[4.0, 6.0], 4).unwrap();
        let mut s = Scratch::default();
        assert!(matches!(fb.solve(&c, &mut s), Solved::Optimal(_)));
        let y = fb.duals(&a, 2, &c, &s);
        approx::assert_relative_eq!(y[0], -0.4, epsilon = 1e-12);
        approx::assert_relative_eq!(y[1], -0.2, epsilon = 1e-12);
        // A finite difference of the optimum agrees.
        let value = |b: [Real; 2]| match phase1(&a, &b, 4).unwrap().minimize(&c) {
            LpResult::Optimal { value, .. } => value,
            r => panic!("{r:?}"),
        };
        let h = 1e-6;
        approx::assert_relative_eq!(
            (value([4.0 + h, 6.0]) - value([4.0, 6.0])) / h,
            -0.4,
            epsilon = 1e-8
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
