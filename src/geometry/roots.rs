//! One-dimensional root finding and maximization used by the geometry.

use crate::math::Real;

/// Golden-section maximization of `f` on `[a, b]`.
pub(crate) fn golden_max(f: &dyn Fn(Real) -> Real, mut a: Real, mut b: Real) -> Real {
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..80 {
        if (b - a).abs() <= 1e-15 * (1.0 + a.abs()) {
            break;
        }
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// The final bracket of [`illinois`]: `f(a)` has the sign of the initial `f(a)` (or is zero),
/// `f(b)` that of the initial `f(b)` (or is zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bracket {
    pub a: Real,
    pub fa: Real,
    pub b: Real,
    pub fb: Real,
}

impl Bracket {
    /// The end with the smaller `|f|`: the root to the bracket's width.
    pub(crate) fn root(&self) -> Real {
        if self.fa.abs() <= self.fb.abs() {
            self.a
        } else {
            self.b
        }
    }
}

/// A root of `f` on `[a, b]` with `f(a) f(b) <= 0`, by the Illinois variant of regula falsi
/// (superlinear, and never leaves the bracket), safeguarded: when two steps have not halved the
/// bracket, the next step bisects, so the bracket always shrinks. Stops at an exact zero, when
/// the bracket is narrower than `tol` (or than rounding), or after 200 steps; returns the
/// bracket.
#[inline]
pub(crate) fn illinois(f: &dyn Fn(Real) -> Real, a: Real, b: Real, fa: Real, fb: Real, tol: Real) -> Bracket {
    match try_illinois(&|x| Ok::<Real, std::convert::Infallible>(f(x)), a, b, fa, fb, tol) {
        Ok(br) => br,
        Err(e) => match e {},
    }
}

/// [`illinois`] on a fallible `f`: the first error of `f` ends the search as that error.
///
/// # Errors
/// The first error `f` returns.
#[inline]
pub(crate) fn try_illinois<E>(
    f: &dyn Fn(Real) -> Result<Real, E>,
    mut a: Real,
    mut b: Real,
    mut fa: Real,
    mut fb: Real,
    tol: Real,
) -> Result<Bracket, E> {
    // > 0: `a` kept that many times in a row; < 0: `b`.
    let mut kept: i32 = 0;
    let mut widths = [Real::INFINITY; 2];
    for _ in 0..200 {
        if fa == 0.0 {
            return Ok(Bracket { a, fa, b: a, fb: fa });
        }
        if fb == 0.0 {
            return Ok(Bracket { a: b, fa: fb, b, fb });
        }
        let width = (b - a).abs();
        if width <= tol || width <= 4.0 * Real::EPSILON * (1.0 + a.abs().max(b.abs())) {
            break;
        }
        let stalled = width > 0.5 * widths[0];
        widths = [widths[1], width];
        let secant = (a * fb - b * fa) / (fb - fa);
        let m = if !stalled && secant > a.min(b) && secant < a.max(b) {
            secant
        } else {
            0.5 * (a + b)
        };
        if stalled {
            widths = [Real::INFINITY; 2];
        }
        let fm = f(m)?;
        if fm == 0.0 || (fm > 0.0) == (fb > 0.0) {
            b = m;
            fb = fm;
            kept = kept.max(0) + 1;
            if kept >= 2 {
                fa *= 0.5;
            }
        } else {
            a = m;
            fa = fm;
            kept = kept.min(0) - 1;
            if kept <= -2 {
                fb *= 0.5;
            }
        }
    }
    Ok(Bracket { a, fa, b, fb })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_keeps_the_bracket_and_reaches_the_root() {
        let f = |x: Real| x * x * x - 2.0;
        let br = illinois(&f, 0.0, 2.0, f(0.0), f(2.0), 0.0);
        assert!(br.fa <= 0.0 && br.fb >= 0.0);
        assert!((br.root() - 2f64.cbrt()).abs() < 1e-15);
        // A tolerance stops early with the bracket still around the root.
        let br = illinois(&f, 0.0, 2.0, f(0.0), f(2.0), 1e-6);
        assert!(br.a <= 2f64.cbrt() && 2f64.cbrt() <= br.b && br.b - br.a <= 1e-6);
    }
}
