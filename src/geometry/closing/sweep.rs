//! A capsule link turning about its joint while it closes, in closed form: its core segment at
//! any joint angle (Rodrigues' formula about the joint's axis), the velocity of its points, and,
//! for a planar link (its proximal end on the axis, the segment normal to it), the first angle
//! at which it comes within a distance of a point (a sphere, or a disk in its plane).
//!
//! The derivative-driven closing of the numerical path builds on these: a first-touch angle
//! against spheres or disks holding the object is a lower bound of the object's own (nothing is
//! stepped over by jumping to it), and the clearance's angle derivative (the envelope theorem: the
//! distance's gradient at its minimizing pair of points, dotted with the link point's velocity)
//! drives Newton's method on the closing angle.

use crate::geometry::fault::Checked;
use crate::kinematics::{Joint, Segment};
use crate::math::{Point3, Real, Vector3};
use std::f64::consts::TAU;

/// Relative tolerance of the planar test (the proximal end on the axis, the segment normal to
/// it), on the link length.
const PLANAR_TOL: Real = 1e-12;

/// One end of the link: its position relative to the joint origin split about the axis.
#[derive(Clone, Copy, Debug)]
struct End {
    /// The component along the axis.
    along: Vector3,
    /// The component normal to the axis at angle 0.
    normal: Vector3,
    /// `axis x normal`: where `normal` turns to at a quarter turn.
    turned: Vector3,
}

impl End {
    fn new(o: &Point3, w: &Vector3, p: &Point3) -> Self {
        let d = p - o;
        let along = w * d.dot(w);
        let normal = d - along;
        Self {
            along,
            normal,
            turned: w.cross(&normal),
        }
    }

    fn at(&self, o: &Point3, (sin, cos): (Real, Real)) -> Point3 {
        o + self.along + self.normal * cos + self.turned * sin
    }

    fn velocity(&self, (sin, cos): (Real, Real)) -> Vector3 {
        self.turned * cos - self.normal * sin
    }
}

/// A planar sweep at one angle: the proximal end `a` on the axis `w`, the link along `e1`,
/// turning toward `e2 = w x e1`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Planar {
    a: Point3,
    w: Vector3,
    e1: Vector3,
    e2: Vector3,
    len: Real,
}

impl Planar {
    /// The proximal end (on the axis): the pivot.
    pub(crate) fn pivot(&self) -> Point3 {
        self.a
    }

    /// The joint axis, normal to the plane the link turns in.
    pub(crate) fn axis(&self) -> Vector3 {
        self.w
    }

    /// The first turn `delta in [0, 2 pi)` after which the segment comes within `r` of `c`
    /// (none when it already is), kept as a direction (compared without trigonometry), with the
    /// segment parameter of its point nearest `c` then; `None` when it never does.
    pub(crate) fn turn(&self, c: &Point3, r: Real) -> Option<Turn> {
        let d = c - self.a;
        let z = d.dot(&self.w);
        let r2 = r * r - z * z;
        if r2 <= 0.0 {
            return None;
        }
        let (x, y) = (d.dot(&self.e1), d.dot(&self.e2));
        let rho2 = x * x + y * y;
        if rho2 <= r2 {
            return Some(Turn::NONE);
        }
        let foot = (rho2 - r2).sqrt();
        // The touching directions lie within `half` of the centre's: `rho (cos, sin)` of it,
        // and the segment parameter at the first touch.
        let (ch, sh, t) = if foot <= self.len {
            (foot, r2.sqrt(), foot / self.len)
        } else {
            let rho = rho2.sqrt();
            let k = (rho2 + self.len * self.len - r2) / (2.0 * rho * self.len);
            if k > 1.0 {
                return None;
            }
            let k = k.max(-1.0);
            (k * rho, (1.0 - k * k).sqrt() * rho, 1.0)
        };
        if x >= ch {
            return Some(Turn {
                t: (x / self.len).clamp(0.0, 1.0),
                ..Turn::NONE
            });
        }
        // The centre's direction turned back by `half`.
        Some(Turn::new(x * ch + y * sh, y * ch - x * sh, t))
    }
}

/// A turn about the axis, as the direction `(x, y)` it reaches from `e1`, ordered by a
/// pseudo-angle (monotone in the angle over `[0, 2 pi)`), and the segment parameter of the
/// touching point.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Turn {
    /// The pseudo-angle in `[0, 4)`.
    pub key: Real,
    x: Real,
    y: Real,
    /// The segment parameter of the touching point.
    pub t: Real,
}

impl Turn {
    /// No turn: touching already.
    const NONE: Turn = Turn {
        key: 0.0,
        x: 1.0,
        y: 0.0,
        t: 0.0,
    };

    fn new(x: Real, y: Real, t: Real) -> Self {
        let key = if y >= 0.0 {
            if x >= 0.0 {
                y / (x + y)
            } else {
                1.0 - x / (y - x)
            }
        } else if x < 0.0 {
            2.0 - y / (-x - y)
        } else {
            3.0 + x / (x - y)
        };
        Self { key, x, y, t }
    }

    /// The angle in `[0, 2 pi)`.
    pub(crate) fn angle(&self) -> Real {
        if self.key == 0.0 {
            return 0.0;
        }
        let a = self.y.atan2(self.x);
        if a < 0.0 {
            a + TAU
        } else {
            a
        }
    }
}

/// A link's core segment as a function of its joint angle (the earlier joints held).
#[derive(Clone, Debug)]
pub(crate) struct Sweep {
    o: Point3,
    w: Vector3,
    a: End,
    b: End,
    len: Real,
    planar: bool,
}

impl Sweep {
    /// The sweep of the segment `zero` (the link at joint angle 0) about `joint`.
    pub(crate) fn new(joint: &Joint, zero: &Segment) -> Self {
        let (o, w) = (joint.origin(), joint.axis().into_inner());
        let (a, b) = (End::new(&o, &w, &zero.a), End::new(&o, &w, &zero.b));
        let len = (zero.b - zero.a).norm();
        let tol = PLANAR_TOL * len.max(Real::MIN_POSITIVE);
        let planar = a.normal.norm() <= tol && (zero.b - zero.a).dot(&w).abs() <= tol;
        Self {
            o,
            w,
            a,
            b,
            len,
            planar,
        }
    }

    /// The segment at joint angle `theta`.
    pub(crate) fn at(&self, theta: Real) -> Segment {
        let sc = theta.sin_cos();
        Segment {
            a: self.a.at(&self.o, sc),
            b: self.b.at(&self.o, sc),
        }
    }

    /// The velocity (per radian of the joint) of the segment point at parameter `t`.
    pub(crate) fn velocity(&self, theta: Real, t: Real) -> Vector3 {
        let sc = theta.sin_cos();
        let (va, vb) = (self.a.velocity(sc), self.b.velocity(sc));
        va + (vb - va) * t
    }

    /// The planar frame of the sweep at `theta` (`None` when it is not planar, or not finite).
    pub(crate) fn planar_at(&self, theta: Real) -> Option<Planar> {
        if !self.planar || self.len.is_nan() || self.len <= 0.0 {
            return None;
        }
        let seg = self.at(theta);
        let e1 = (seg.b - seg.a) / self.len;
        let finite = seg
            .a
            .coords
            .iter()
            .chain(self.w.iter())
            .chain(e1.iter())
            .all(|x| x.is_finite());
        finite.then(|| Planar {
            a: seg.a,
            w: self.w,
            e1,
            e2: self.w.cross(&e1),
            len: self.len,
        })
    }

    /// The largest distance of a link point from the axis (the fastest point's speed).
    pub(crate) fn reach(&self) -> Real {
        self.a.normal.norm().max(self.b.normal.norm())
    }
}

/// A Newton step (rad) below which the closing probes both sides of its estimate.
const STRADDLE: Real = 1e-8;

/// The clearance of a link at one joint angle, and its derivative in the angle (NaN when
/// unknown: a lower bound, a core inside the object).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Probe {
    /// Signed clearance (m).
    pub c: Real,
    /// `dc / dtheta` (m per rad).
    pub dc: Real,
}

/// The closing angle by safeguarded Newton steps on the probed clearance: the first touch from
/// `lo` (every angle in `[lo, start)` known clear), on the touching side of a bracket at most
/// `tol` wide; `None` when a whole turn from `lo` touches nothing.
///
/// Approaching, a step is never longer than conservative advancement's (the clearance over
/// `len`, the largest distance of a link point from the axis, and at least half of `floor` at
/// the tip, so consecutive capsules overlap and nothing is stepped over), and Newton's when that
/// is shorter. In the bracket, Newton's step from the clear end when it lands inside, else the
/// secant, else bisection when two steps have not halved the bracket.
pub(crate) fn newton_closing(
    lo: Real,
    start: Real,
    len: Real,
    floor: Real,
    tol: Real,
    probe: &mut ProbeFn<'_>,
) -> Checked<Option<Real>> {
    let min_step = (0.5 * floor / len).min(0.05);
    let end = lo + TAU;
    let (mut a, mut pa) = (start, probe(start)?);
    if pa.c <= 0.0 && start > lo {
        // The bound did not hold (rounding at a grazing bound): approach from the open limit.
        (a, pa) = (lo, probe(lo)?);
    }
    if pa.c <= 0.0 {
        return Ok(Some(a));
    }
    let Some((a, pa, b, pb)) = approach(a, pa, len, min_step, tol, end, probe)? else {
        return Ok(None);
    };
    tighten(a, pa, b, pb, tol, probe).map(Some)
}

/// A probe of the clearance at a joint angle, or the fault that stops the closing.
pub(crate) type ProbeFn<'a> = dyn FnMut(Real) -> Checked<Probe> + 'a;

/// From a clear angle `a`, steps toward the first touch (module docs of [`newton_closing`]):
/// the bracket `(a, pa, b, pb)` with `a` clear and `b` touching, or `None` when nothing is
/// touched up to `end` (or the clearance cannot be followed).
fn approach(
    mut a: Real,
    mut pa: Probe,
    len: Real,
    min_step: Real,
    tol: Real,
    end: Real,
    probe: &mut ProbeFn<'_>,
) -> Checked<Option<(Real, Probe, Real, Probe)>> {
    let mut steps = 0;
    let (b, pb) = loop {
        let bound = (pa.c / len).clamp(min_step, 0.25);
        // Newton's steps while they converge; past that, conservative advancement's alone
        // (which crosses a turn in a bounded number of steps).
        steps += 1;
        let newton = if pa.dc < 0.0 && steps <= 64 {
            -pa.c / pa.dc
        } else {
            Real::INFINITY
        };
        let th = (a + newton.min(bound).max(0.5 * tol)).min(end);
        // No progress (an angle so large that the step rounds away): stop rather than spin.
        if th <= a {
            return Ok(None);
        }
        // A probe's clearance is never NaN: it is checked, a fault otherwise.
        let p = probe(th)?;
        if p.c <= 0.0 {
            break (th, p);
        }
        if th >= end {
            return Ok(None);
        }
        (a, pa) = (th, p);
    };
    Ok(Some((a, pa, b, pb)))
}

/// Narrows the bracket `[a, b]` (`a` clear, `b` touching) to `tol` on the touching side: Newton
/// from the end nearer the root, a straddle of Newton's estimate when it is that close, else
/// the secant, else bisection when two steps have not halved the bracket.
fn tighten(
    mut a: Real,
    mut pa: Probe,
    mut b: Real,
    mut pb: Probe,
    tol: Real,
    probe: &mut ProbeFn<'_>,
) -> Checked<Real> {
    let mut widths = [Real::INFINITY; 2];
    let mut straddled = false;
    // Bisection every other step at worst halves the bracket: 400 steps reach any tolerance.
    for _ in 0..400 {
        if b - a <= tol {
            break;
        }
        let width = b - a;
        let stalled = width > 0.5 * widths[0];
        widths = if stalled {
            [Real::INFINITY; 2]
        } else {
            [widths[1], width]
        };
        if pb.c == 0.0 {
            // A root to rounding.
            break;
        }
        let inside = |x: Real| x > a && x < b;
        // Newton from the end nearer the root (both ends have a derivative once the probes are
        // exact and the core is outside the object), else the other, else the secant.
        let (na, nb) = (a - pa.c / pa.dc, b - pb.c / pb.dc);
        let (near, from) = if pa.c.abs() <= pb.c.abs() {
            (na, a)
        } else {
            (nb, b)
        };
        // A straddle that did not close the bracket is not repeated while it stalls.
        if !(stalled && straddled) && (near - from).abs() <= STRADDLE {
            straddled = true;
            // Newton's estimate is good to far below the tolerance here (its error is
            // quadratic in the step): probe both sides of it, kept inside the bracket.
            for y in [near - 0.25 * tol, near + 0.25 * tol] {
                if b - a <= tol {
                    break;
                }
                let y = y.clamp(a + 0.25 * tol, b - 0.25 * tol);
                let p = probe(y)?;
                if p.c <= 0.0 {
                    (b, pb) = (y, p);
                } else {
                    (a, pa) = (y, p);
                }
            }
            continue;
        }
        straddled = false;
        let newton = [na, nb].into_iter().find(|x| inside(*x));
        let secant = a - pa.c * (b - a) / (pb.c - pa.c);
        let x = match newton {
            Some(x) if !stalled => x,
            _ if !stalled && inside(secant) => secant,
            _ => 0.5 * (a + b),
        };
        let p = probe(x)?;
        if p.c <= 0.0 {
            (b, pb) = (x, p);
        } else {
            (a, pa) = (x, p);
        }
    }
    Ok(b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::UnitVector3;

    fn joint() -> Joint {
        Joint::new(
            Point3::new(0.1, -0.2, 0.3),
            UnitVector3::new_normalize(Vector3::new(0.3, 1.0, -0.2)),
        )
    }

    /// The closed form against the joint's own rotation, and the velocity against a central
    /// difference.
    #[test]
    fn segment_and_velocity_match_the_joint_rotation() {
        let j = joint();
        let zero = Segment {
            a: Point3::new(0.2, 0.1, 0.0),
            b: Point3::new(-0.3, 0.4, 0.5),
        };
        let sw = Sweep::new(&j, &zero);
        assert!(sw.planar_at(0.0).is_none());
        for th in [-1.0, -0.2, 0.0, 0.7, 2.5] {
            let m = j.rotation(th);
            let s = sw.at(th);
            assert!((s.a - m * zero.a).norm() < 1e-15);
            assert!((s.b - m * zero.b).norm() < 1e-15);
            let h = 1e-6;
            let (p, q) = (sw.at(th + h), sw.at(th - h));
            let t = 0.3;
            let fd = ((p.a + (p.b - p.a) * t) - (q.a + (q.b - q.a) * t)) / (2.0 * h);
            assert!((sw.velocity(th, t) - fd).norm() < 1e-9);
        }
    }

    /// The first root of a clearance with a second, nearer part that Newton's step from the
    /// first would jump over (slopes within the bound `len`), found to the tolerance on the
    /// touching side; a smooth one to its closed form; nothing within a turn.
    #[test]
    fn newton_closing_finds_the_first_root_to_the_tolerance() {
        let piecewise = |th: Real| {
            let (f1, d1) = (0.3 - 0.1 * th, -0.1);
            let (f2, d2) = (0.3 * (th - 1.5).abs() - 0.01, 0.3 * (th - 1.5).signum());
            if f1 <= f2 {
                Probe { c: f1, dc: d1 }
            } else {
                Probe { c: f2, dc: d2 }
            }
        };
        let mut calls = 0;
        let got = newton_closing(0.0, 0.0, 0.4, 0.01, 1e-12, &mut |th| {
            calls += 1;
            Ok(piecewise(th))
        })
        .unwrap()
        .unwrap();
        let root = 1.5 - 0.01 / 0.3;
        assert!(got >= root && got - root <= 1e-12, "{got} vs {root}");
        assert!(calls < 60, "{calls} probes");
        // Smooth: c = 0.05 - 0.1 sin(th), first root asin(0.5) from -0.5.
        let smooth = |th: Real| Probe {
            c: 0.05 - 0.1 * th.sin(),
            dc: -0.1 * th.cos(),
        };
        let got = newton_closing(-0.5, -0.5, 0.4, 0.01, 1e-12, &mut |th| Ok(smooth(th)))
            .unwrap()
            .unwrap();
        let root = 0.5f64.asin();
        assert!(got >= root && got - root <= 1e-12, "{got} vs {root}");
        // From a start past the open limit, without derivatives (the secant and bisection).
        let got = newton_closing(-0.5, 0.2, 0.4, 0.01, 1e-12, &mut |th| {
            Ok(Probe {
                c: smooth(th).c,
                dc: Real::NAN,
            })
        })
        .unwrap()
        .unwrap();
        assert!(got >= root && got - root <= 1e-12, "{got} vs {root}");
        assert_eq!(
            newton_closing(0.0, 0.0, 0.4, 0.01, 1e-12, &mut |_| Ok(Probe {
                c: 0.01,
                dc: 0.0
            })),
            Ok(None)
        );
        // A probe's fault ends the closing as that fault, not as "nothing touched".
        let fault = crate::geometry::fault::Fault("probe");
        assert_eq!(
            newton_closing(0.0, 0.0, 0.4, 0.01, 1e-12, &mut |th| if th > 0.1 {
                Err(fault)
            } else {
                Ok(Probe { c: 0.3, dc: -0.1 })
            }),
            Err(fault)
        );
    }

    /// The planar sphere touch against dense sampling of the segment's distance to the centre.
    #[test]
    fn sphere_touch_is_the_first_sampled_touch() {
        let j = joint();
        let w = j.axis().into_inner();
        let e = w.cross(&Vector3::x()).normalize();
        let zero = Segment {
            a: j.origin(),
            b: j.origin() + e * 0.4,
        };
        let sw = Sweep::new(&j, &zero);
        assert!(sw.planar_at(0.0).is_some());
        let dist = |s: &Segment, c: &Point3| {
            let ab = s.b - s.a;
            let t = ((c - s.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            (s.a + ab * t - c).norm()
        };
        let mut next = crate::math::uniform(0x2545_f491_4f6c_dd1d);
        let mut hits = 0;
        for _ in 0..200 {
            let along = w * (0.2 * (next() - 0.5));
            let c = j.origin() + e * (next() - 0.5) + w.cross(&e) * (next() - 0.5) + along;
            let r = 0.02 + 0.2 * next();
            let th0 = 2.0 * next() - 1.0;
            let got = sw
                .planar_at(th0)
                .and_then(|p| p.turn(&c, r))
                .map(|x| (x.angle(), x.t));
            // The first sampled touching angle over a turn, 1e-4 rad apart.
            let n = 60_000;
            let first = (0..n)
                .map(|i| TAU * i as Real / n as Real)
                .find(|&d| dist(&sw.at(th0 + d), &c) <= r);
            match (got, first) {
                (Some((d, t)), Some(f)) => {
                    hits += 1;
                    assert!(d <= f + 1e-12, "touch {d} after the sampled {f}");
                    assert!(f - d <= TAU / n as Real + 1e-9, "touch {d} long before {f}");
                    let s = sw.at(th0 + d);
                    let p = s.a + (s.b - s.a) * t;
                    assert!((p - c).norm() <= r + 1e-9, "the touching point is not within r");
                }
                (None, None) => {}
                (g, f) => panic!("closed form {g:?} against sampled {f:?}"),
            }
        }
        assert!(hits > 40);
    }
}
