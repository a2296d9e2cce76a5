//! Radius profiles `rho(s)` of solids of revolution, with the derivatives the analytic surface
//! normal needs (the normal comes from `rho'(s)`, never from facets).

use crate::error::{Error, Result};
use crate::math::Real;
use std::sync::Arc;

/// A user profile: `s -> (rho(s), rho'(s))`.
pub type ProfileFn = Arc<dyn Fn(Real) -> (Real, Real) + Send + Sync>;

/// The radius profile of a solid of revolution over `s in [-half_length, half_length]`.
///
/// Opaque: every profile comes from a constructor that checks its invariants
/// ([`Profile::constant`], [`Profile::tsuzumi`], [`Profile::function`],
/// [`Profile::from_samples`]).
#[derive(Clone, Debug)]
pub struct Profile(pub(crate) Repr);

/// The kinds of profile (crate-internal: the analytic fast paths match on them).
#[derive(Clone)]
pub(crate) enum Repr {
    /// `rho(s) = r`.
    Constant {
        /// The radius.
        r: Real,
    },
    /// The paper's tsuzumi: `rho(s) = r + (R - r) (s / h)^2`.
    Tsuzumi {
        /// Middle radius `r`.
        r: Real,
        /// End radius `R`.
        end_radius: Real,
        /// Half-length `h`.
        h: Real,
        /// `(R - r) / h^2`, the curvature coefficient (kept: every evaluation needs it).
        k: Real,
    },
    /// Any smooth profile, given as a function returning `(rho, rho')`.
    Function(ProfileFn),
    /// Samples `(s_k, rho_k)` (increasing `s`), interpolated by a C1 cubic Hermite spline with
    /// three-point slopes (exact for quadratic profiles), so the normal is continuous.
    Samples {
        /// Axial positions, strictly increasing.
        s: Vec<Real>,
        /// Radii at `s`.
        rho: Vec<Real>,
        /// Hermite slopes at `s` (computed at construction).
        slope: Vec<Real>,
        /// The smallest knot spacing (computed at construction).
        min_step: Real,
        /// Whether the interpolant is concave everywhere (computed at construction).
        concave: bool,
    },
}

impl std::fmt::Debug for Repr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Repr::Constant { r } => write!(f, "Constant({r})"),
            Repr::Tsuzumi { r, end_radius, h, .. } => write!(f, "Tsuzumi(r={r}, R={end_radius}, h={h})"),
            Repr::Function(_) => write!(f, "Function"),
            Repr::Samples { s, .. } => write!(f, "Samples({} points)", s.len()),
        }
    }
}

fn bad(reason: &str) -> Error {
    Error::InvalidShape {
        reason: reason.into(),
    }
}

impl Profile {
    /// `rho(s) = r`.
    ///
    /// # Errors
    /// A radius that is negative or not finite.
    pub fn constant(r: Real) -> Result<Self> {
        if !(r.is_finite() && r >= 0.0) {
            return Err(bad("a constant profile needs a finite radius >= 0"));
        }
        Ok(Self(Repr::Constant { r }))
    }

    /// The paper's tsuzumi: `rho(s) = r + (R - r) (s / h)^2`.
    ///
    /// # Errors
    /// Radii that are negative or not finite, or a half-length `h` that is not positive and
    /// finite.
    pub fn tsuzumi(r: Real, end_radius: Real, h: Real) -> Result<Self> {
        if !(r.is_finite() && r >= 0.0 && end_radius.is_finite() && end_radius >= 0.0) {
            return Err(bad("tsuzumi radii must be finite and >= 0"));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(bad("the tsuzumi half-length must be positive and finite"));
        }
        let k = (end_radius - r) / (h * h);
        Ok(Self(Repr::Tsuzumi { r, end_radius, h, k }))
    }

    /// Any smooth profile, as a function returning `(rho, rho')`. Its values are checked where
    /// a shape samples it ([`crate::geometry::shapes::shape::Shape::revolution`]).
    #[must_use]
    pub fn function(f: ProfileFn) -> Self {
        Self(Repr::Function(f))
    }

    /// A sampled profile.
    ///
    /// # Errors
    /// Fewer than two samples, lengths that differ, non-increasing `s`, a negative or
    /// non-finite radius.
    pub fn from_samples(s: Vec<Real>, rho: Vec<Real>) -> Result<Self> {
        if s.len() < 2 || s.len() != rho.len() {
            return Err(bad(
                "a sampled profile needs at least two (s, rho) pairs of equal count",
            ));
        }
        if !s.iter().chain(&rho).all(|v| v.is_finite()) {
            return Err(bad("profile samples must be finite"));
        }
        if s.windows(2).any(|w| w[1] <= w[0]) {
            return Err(bad("profile s samples must be strictly increasing"));
        }
        if rho.iter().any(|&r| r < 0.0) {
            return Err(bad("profile radii must be non-negative"));
        }
        let n = s.len();
        let d: Vec<Real> = (0..n - 1)
            .map(|k| (rho[k + 1] - rho[k]) / (s[k + 1] - s[k]))
            .collect();
        let mut slope = vec![0.0; n];
        // Three-point slopes (exact for quadratic profiles): centred inside, one-sided at the
        // ends; the cubic Hermite interpolant is C1, so the normal is continuous.
        if n == 2 {
            slope = vec![d[0]; 2];
        } else {
            for k in 1..n - 1 {
                let (h0, h1) = (s[k] - s[k - 1], s[k + 1] - s[k]);
                slope[k] = (h1 * d[k - 1] + h0 * d[k]) / (h0 + h1);
            }
            let end = |h0: Real, h1: Real, d0: Real, d1: Real| ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
            slope[0] = end(s[1] - s[0], s[2] - s[1], d[0], d[1]);
            slope[n - 1] = end(s[n - 1] - s[n - 2], s[n - 2] - s[n - 3], d[n - 2], d[n - 3]);
        }
        let min_step = s.windows(2).map(|w| w[1] - w[0]).fold(Real::INFINITY, Real::min);
        let mut out = Self(Repr::Samples {
            s,
            rho,
            slope,
            min_step,
            concave: false,
        });
        // The interpolant's own second derivative, unwidened: a flat piece is exactly flat.
        let concave = out
            .ranges(-Real::MAX, Real::MAX, false)
            .is_some_and(|r| r[2].1 <= 0.0);
        if let Repr::Samples { concave: c, .. } = &mut out.0 {
            *c = concave;
        }
        Ok(out)
    }

    /// Whether `rho` is concave over the whole axis (`rho'' <= 0`: constant, a tsuzumi whose
    /// ends are no wider than its middle, a sampled profile whose every Hermite piece is): its
    /// solid of revolution is then convex. `false` for a function profile.
    pub(crate) fn concave(&self) -> bool {
        match &self.0 {
            Repr::Constant { .. } => true,
            Repr::Tsuzumi { k, .. } => *k <= 0.0,
            Repr::Function(_) => false,
            Repr::Samples { concave, .. } => *concave,
        }
    }

    /// The first and last knots of a sampled profile (`None` for the other profiles).
    pub(crate) fn knot_span(&self) -> Option<(Real, Real)> {
        match &self.0 {
            Repr::Samples { s, .. } => Some((s[0], s[s.len() - 1])),
            _ => None,
        }
    }

    /// The smallest spacing of a sampled profile's knots (`None` for the other profiles): the
    /// scale of the features its interpolant can have.
    pub(crate) fn knot_spacing(&self) -> Option<Real> {
        match &self.0 {
            Repr::Samples { min_step, .. } => Some(*min_step),
            _ => None,
        }
    }

    /// The largest radius over `[lo, hi]` (`lo <= hi`), in closed form: exact for constant,
    /// tsuzumi and sampled profiles (the Hermite cubic's critical points per piece), up to
    /// rounding; `None` for a function profile, whose values between samples nothing bounds.
    pub(crate) fn max_on(&self, lo: Real, hi: Real) -> Option<Real> {
        self.ranges_on(lo, hi).map(|r| r[0].1)
    }

    /// Ranges of `rho`, `rho'` and `rho''` over `[lo, hi]` (`lo <= hi`), each `(least,
    /// largest)`, in closed form: constant and tsuzumi exactly, a sampled profile per Hermite
    /// piece (its cubic's ends and critical points, its derivative's ends and vertex, its
    /// linear second derivative's ends; at a knot, where `rho''` jumps, both pieces' values);
    /// `None` for a function profile. A sampled profile's ranges are widened by a bound on the
    /// rounding of [`Profile::eval`] at each piece's scale (the critical points found in the
    /// stable form and polished); the proofs of `queries/cover.rs` widen them further.
    pub(crate) fn ranges_on(&self, lo: Real, hi: Real) -> Option<[(Real, Real); 3]> {
        self.ranges(lo, hi, true)
    }

    /// [`Profile::ranges_on`], a sampled profile's pieces widened for rounding or not.
    fn ranges(&self, lo: Real, hi: Real, widen: bool) -> Option<[(Real, Real); 3]> {
        let join = |a: (Real, Real), b: (Real, Real)| (a.0.min(b.0), a.1.max(b.1));
        match &self.0 {
            Repr::Constant { r } => Some([(*r, *r), (0.0, 0.0), (0.0, 0.0)]),
            Repr::Tsuzumi { k, .. } => {
                let (a, b) = (self.eval(lo).0, self.eval(hi).0);
                let mut rho = (a.min(b), a.max(b));
                if lo < 0.0 && hi > 0.0 {
                    rho = join(rho, (self.eval(0.0).0, self.eval(0.0).0));
                }
                let (d0, d1) = (2.0 * k * lo, 2.0 * k * hi);
                Some([rho, (d0.min(d1), d0.max(d1)), (2.0 * k, 2.0 * k)])
            }
            Repr::Function(_) => None,
            Repr::Samples { s: xs, .. } => {
                let n = xs.len();
                let first = match xs.binary_search_by(|x| x.total_cmp(&lo)) {
                    Ok(i) => i.min(n - 2),
                    Err(i) => i.clamp(1, n - 1) - 1,
                };
                let mut out: Option<[(Real, Real); 3]> = None;
                for k in first..n - 1 {
                    // The piece's own stretch of [lo, hi] (the first and last pieces reach
                    // past the knots, where `eval` holds the end values).
                    let a = if k == 0 { lo } else { xs[k].max(lo) };
                    let b = if k == n - 2 { hi } else { xs[k + 1].min(hi) };
                    if a > b {
                        break;
                    }
                    let piece = self.hermite_ranges(k, a, b, widen);
                    out = Some(match out {
                        None => piece,
                        Some(o) => [join(o[0], piece[0]), join(o[1], piece[1]), join(o[2], piece[2])],
                    });
                    if xs[k + 1] >= hi {
                        break;
                    }
                }
                out
            }
        }
    }

    /// [`Profile::ranges_on`] for Hermite piece `k` over `[a, b]`, the piece's parameter
    /// clamped to it (`eval` holds the end values beyond the outer knots), widened for
    /// rounding when `widen`.
    fn hermite_ranges(&self, k: usize, a: Real, b: Real, widen: bool) -> [(Real, Real); 3] {
        let Repr::Samples {
            s: xs, rho, slope, ..
        } = &self.0
        else {
            return [(Real::NAN, Real::NAN); 3];
        };
        let hk = xs[k + 1] - xs[k];
        let (r0, r1, m0, m1) = (rho[k], rho[k + 1], hk * slope[k], hk * slope[k + 1]);
        // v(t) = r0 h00 + m0 h10 + r1 h01 + m1 h11; dv/dt = A t^2 + B t + C.
        let qa = 6.0 * r0 + 3.0 * m0 - 6.0 * r1 + 3.0 * m1;
        let qb = -6.0 * r0 - 4.0 * m0 + 6.0 * r1 - 2.0 * m1;
        let qc = m0;
        let ta = ((a - xs[k]) / hk).clamp(0.0, 1.0);
        let tb = ((b - xs[k]) / hk).clamp(0.0, 1.0);
        let v = |t: Real| self.eval(xs[k] + t * hk).0;
        let dv = |t: Real| (qa * t * t + qb * t + qc) / hk;
        let ddv = |t: Real| (2.0 * qa * t + qb) / (hk * hk);
        let span = |x: Real, y: Real| (x.min(y), x.max(y));
        let (mut rho_r, mut d1) = (span(v(ta), v(tb)), span(dv(ta), dv(tb)));
        let d2 = span(ddv(ta), ddv(tb));
        let inside = |t: Real| t > ta && t < tb;
        let add = |t: Real, r: &mut (Real, Real)| {
            if inside(t) {
                let x = v(t);
                *r = (r.0.min(x), r.1.max(x));
            }
        };
        // The critical points in the stable form (no cancellation between `-qb` and the root
        // of the discriminant: a nearly quadratic piece, `qa` near 0, keeps its root
        // `qc / q`), each polished by one Newton step of `dv`; with `qa = 0` the form gives
        // the linear root. Near a maximum `v` is flat, so what error remains in `t` is
        // squared in the value.
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let q = -0.5 * (qb + qb.signum() * disc.sqrt());
            if q != 0.0 {
                for t in [qc / q, q / qa] {
                    let (d, dd) = (qa * t * t + qb * t + qc, 2.0 * qa * t + qb);
                    let t = if dd != 0.0 && (d / dd).is_finite() {
                        t - d / dd
                    } else {
                        t
                    };
                    add(t, &mut rho_r);
                }
            }
        }
        if qa != 0.0 {
            let vertex = -qb / (2.0 * qa);
            if inside(vertex) {
                let x = dv(vertex);
                d1 = (d1.0.min(x), d1.1.max(x));
            }
        }
        // Rounding: `eval` sums four terms bounded by `|r0| + |r1| + |m0| + |m1|` (the Hermite
        // basis is bounded by 1) in about twenty operations; the derivatives likewise at their
        // scales. Each range is widened by 32 units of rounding at its scale.
        let w = if widen { 32.0 * Real::EPSILON } else { 0.0 };
        let scale = r0.abs() + r1.abs() + m0.abs() + m1.abs();
        let widen = |r: (Real, Real), by: Real| (r.0 - by, r.1 + by);
        [
            widen(rho_r, w * scale),
            widen(d1, w * 6.0 * scale / hk),
            widen(d2, w * 12.0 * scale / (hk * hk)),
        ]
    }

    /// `(rho(s), rho'(s))`.
    #[must_use]
    pub fn eval(&self, s: Real) -> (Real, Real) {
        match &self.0 {
            Repr::Constant { r } => (*r, 0.0),
            Repr::Tsuzumi { r, k, .. } => (r + k * s * s, 2.0 * k * s),
            Repr::Function(f) => f(s),
            Repr::Samples {
                s: xs, rho, slope, ..
            } => {
                let (k, hk, t) = piece(xs, s);
                let (t2, t3) = (t * t, t * t * t);
                let (h00, h10, h01, h11) = (
                    2.0 * t3 - 3.0 * t2 + 1.0,
                    t3 - 2.0 * t2 + t,
                    -2.0 * t3 + 3.0 * t2,
                    t3 - t2,
                );
                let v = h00 * rho[k] + h10 * hk * slope[k] + h01 * rho[k + 1] + h11 * hk * slope[k + 1];
                let (d00, d10, d01, d11) = (
                    6.0 * t2 - 6.0 * t,
                    3.0 * t2 - 4.0 * t + 1.0,
                    -6.0 * t2 + 6.0 * t,
                    3.0 * t2 - 2.0 * t,
                );
                let dv = (d00 * rho[k] + d01 * rho[k + 1]) / hk + d10 * slope[k] + d11 * slope[k + 1];
                (v, dv)
            }
        }
    }
}

/// The Hermite piece of the knots `xs` that holds `s` (the end pieces beyond them): its index,
/// width and the local parameter `t` in `[0, 1]`.
fn piece(xs: &[Real], s: Real) -> (usize, Real, Real) {
    let n = xs.len();
    let k = match xs.binary_search_by(|x| x.total_cmp(&s)) {
        Ok(i) => i.min(n - 2),
        Err(i) => i.clamp(1, n - 1) - 1,
    };
    let hk = xs[k + 1] - xs[k];
    (k, hk, ((s - xs[k]) / hk).clamp(0.0, 1.0))
}

impl Profile {
    /// `rho''(s)` and whether `s` sits on a knot of a sampled profile (where the Hermite
    /// interpolant's second derivative jumps); `None` for a function profile (it gives no
    /// second derivative).
    pub(crate) fn second(&self, s: Real) -> Option<(Real, bool)> {
        match &self.0 {
            Repr::Constant { .. } => Some((0.0, false)),
            Repr::Tsuzumi { k, .. } => Some((2.0 * k, false)),
            Repr::Function(_) => None,
            Repr::Samples {
                s: xs, rho, slope, ..
            } => {
                let (k, hk, t) = piece(xs, s);
                let knot = t <= 1e-9 || t >= 1.0 - 1e-9;
                let v = ((12.0 * t - 6.0) * rho[k]
                    + (6.0 * t - 4.0) * hk * slope[k]
                    + (6.0 - 12.0 * t) * rho[k + 1]
                    + (6.0 * t - 2.0) * hk * slope[k + 1])
                    / (hk * hk);
                Some((v, knot))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_interpolate_and_differentiate() {
        let s: Vec<Real> = (0..=40).map(|k| -0.3 + 0.6 * k as Real / 40.0).collect();
        let tsu = Profile::tsuzumi(0.1, 0.2, 0.3).unwrap();
        let rho = s.iter().map(|&x| tsu.eval(x).0).collect();
        let p = Profile::from_samples(s, rho).unwrap();
        for k in 0..100 {
            let x = -0.29 + 0.58 * k as Real / 99.0;
            let (a, da) = p.eval(x);
            let (b, db) = tsu.eval(x);
            assert!((a - b).abs() < 1e-12, "{x}: {a} vs {b}");
            assert!((da - db).abs() < 1e-9, "{x}: {da} vs {db}");
        }
        assert!(Profile::from_samples(vec![0.0, 0.0], vec![1.0, 1.0]).is_err());
        assert!(Profile::from_samples(vec![0.0, 1.0], vec![1.0, -1.0]).is_err());
        assert!(Profile::from_samples(vec![0.0], vec![1.0]).is_err());
        assert!(Profile::constant(-1.0).is_err());
        assert!(Profile::tsuzumi(0.1, 0.2, 0.0).is_err());
    }

    /// A nearly quadratic piece (CAD data at 12 to 14 digits): the textbook quadratic formula
    /// lost the critical point to cancellation and claimed 0.04622651031063160 m, 1.1e-7 m
    /// below the true maximum.
    #[test]
    fn a_nearly_quadratic_piece_has_its_maximum_enclosed() {
        let p = Profile::from_samples(
            vec![-0.03, -0.01, 0.01, 0.03],
            vec![
                0.029712698323548718,
                0.044391741860701946,
                0.044391741860701946,
                0.029712698323548885,
            ],
        )
        .unwrap();
        let truth = 0.04622662230284609;
        let [rho, _, _] = p.ranges_on(-0.01, 0.01).unwrap();
        assert!(rho.1 >= truth, "{} < {truth}", rho.1);
        assert!(rho.1 <= truth + 1e-15, "{} >> {truth}", rho.1);
    }

    /// Every value, slope and curvature `eval` gives at 4001 points of a random interval lies
    /// in the interval's ranges, on adversarial sampled profiles: nearly quadratic pieces
    /// (12-digit data around a parabola), nearly flat ones, spikes, and radii near the axis.
    #[test]
    fn ranges_enclose_dense_evaluation_on_adversarial_profiles() {
        use proptest::prelude::*;
        let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
            cases: 256,
            ..Default::default()
        });
        let strategy = (3usize..9, 0usize..4, any::<u64>(), 0.0f64..1.0, 0.0f64..1.0);
        runner
            .run(&strategy, |(n, kind, seed, u, v)| {
                let mut next = crate::math::uniform(seed | 1);
                let s: Vec<Real> = (0..n)
                    .map(|k| -0.03 + 0.06 * k as Real / (n - 1) as Real)
                    .collect();
                let rho: Vec<Real> = s
                    .iter()
                    .map(|&x| {
                        let noise = next() - 0.5;
                        match kind {
                            // A parabola rounded to 12 digits.
                            0 => ((0.045 - 17.0 * x * x) * 1e12).round() / 1e12,
                            // Nearly flat, 1e-13 ripples.
                            1 => 0.04 + 1e-13 * noise,
                            // Random radii.
                            2 => 0.05 * next(),
                            // Near the axis.
                            _ => 1e-9 * next() + 1e-12 * noise.abs(),
                        }
                    })
                    .collect();
                let p = Profile::from_samples(s, rho).unwrap();
                let (lo, hi) = {
                    let (a, b) = (-0.035 + 0.07 * u, -0.035 + 0.07 * v);
                    (a.min(b), a.max(b))
                };
                let r = p.ranges_on(lo, hi).unwrap();
                for i in 0..=4000 {
                    let x = lo + (hi - lo) * i as Real / 4000.0;
                    let (v, dv) = p.eval(x);
                    prop_assert!(r[0].0 <= v && v <= r[0].1, "rho({x}) = {v} outside {:?}", r[0]);
                    prop_assert!(
                        r[1].0 <= dv && dv <= r[1].1,
                        "rho'({x}) = {dv} outside {:?}",
                        r[1]
                    );
                }
                Ok(())
            })
            .unwrap();
    }

    /// The closed-form largest radius against a dense scan (never below it, and within
    /// rounding of it), for a tsuzumi, a barrel and a sampled profile with a lip narrower than
    /// its sample spacing.
    #[test]
    fn the_largest_radius_is_a_bound_never_below_a_dense_scan() {
        let lip: Vec<Real> = (0..=12).map(|k| -0.3 + 0.05 * k as Real).collect();
        let rho: Vec<Real> = lip
            .iter()
            .map(|&x| if (x - 0.05).abs() < 1e-9 { 0.2 } else { 0.1 })
            .collect();
        let profiles = [
            Profile::tsuzumi(0.1, 0.2, 0.3).unwrap(),
            Profile::tsuzumi(0.2, 0.1, 0.3).unwrap(),
            Profile::from_samples(lip, rho).unwrap(),
            Profile::constant(0.07).unwrap(),
        ];
        for p in &profiles {
            for (lo, hi) in [
                (-0.3, 0.3),
                (-0.3, -0.1),
                (0.02, 0.08),
                (0.041, 0.043),
                (-0.05, 0.06),
            ] {
                let bound = p.max_on(lo, hi).unwrap();
                let scan = (0..=20_000)
                    .map(|i| p.eval(lo + (hi - lo) * i as Real / 20_000.0).0)
                    .fold(Real::NEG_INFINITY, Real::max);
                assert!(bound >= scan - 1e-15, "{p:?} on [{lo}, {hi}]: {bound} < {scan}");
                assert!(
                    bound <= scan + 1e-6 * (hi - lo),
                    "{p:?} on [{lo}, {hi}]: {bound} >> {scan}"
                );
            }
        }
        assert!(Profile::function(std::sync::Arc::new(|_| (0.1, 0.0)))
            .max_on(0.0, 1.0)
            .is_none());
    }
}
