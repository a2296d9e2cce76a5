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

/// A root of `f` on `[a, b]` with `f(a) f(b) <= 0`, by the Illinois variant of regula falsi
/// (superlinear, and never leaves the bracket), to rounding.
pub(crate) fn illinois(
    f: &dyn Fn(Real) -> Real,
    mut a: Real,
    mut b: Real,
    mut fa: Real,
    mut fb: Real,
) -> Real {
    let mut side = 0;
    for _ in 0..100 {
        if fa == 0.0 {
            return a;
        }
        if fb == 0.0 {
            return b;
        }
        let c = (a * fb - b * fa) / (fb - fa);
        let c = if c > a.min(b) && c < a.max(b) {
            c
        } else {
            0.5 * (a + b)
        };
        let fc = f(c);
        if fc == 0.0 || (b - a).abs() <= 4.0 * Real::EPSILON * (1.0 + c.abs()) {
            return c;
        }
        if fc * fb < 0.0 {
            a = b;
            fa = fb;
            side = 0;
        } else {
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
        b = c;
        fb = fc;
    }
    0.5 * (a + b)
}
