//! Analytic cross-sections: where a planar finger's plane cuts the object grown by the link
//! radius in a circle (spheres; solids of revolution whose axis is normal to the plane), the
//! circle, and where a tangency touches the object, in closed form.

use crate::geometry::roots::illinois;
use crate::geometry::shapes::profile::{Profile, Repr};
use crate::geometry::shapes::shape::{Kind, Shape};
use crate::math::{Point3, Real, UnitVector3, Vector3};

/// Where the object is touched when a capsule touches its grown cross-section circle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Foot {
    /// A sphere: the nearest point toward the capsule core.
    Sphere,
    /// A solid of revolution's lateral surface at axial `s`.
    Lateral(Real),
    /// A solid of revolution's end rim at axial `s = +-h`.
    Rim(Real),
}

/// The cross-section of the object grown by `rc` in the plane through `o` with unit normal
/// `a` (local frame), when it is a circle with one tangency per radius.
pub(crate) enum Section {
    /// A circle (local frame): every capsule tangency is a circle tangency in the plane, and
    /// touches the object at `foot`.
    Circle {
        center: Point3,
        radius: Real,
        foot: Foot,
    },
    /// The plane misses the grown object.
    Miss,
    /// No analytic section here (mesh, tilted axis, several touching places).
    General,
}

/// See [`Section`].
pub(crate) fn section(shape: &Shape, o: &Point3, a: &Vector3, rc: Real) -> Section {
    match &shape.kind {
        Kind::Sphere { radius } => {
            let hgt = o.coords.dot(a);
            let rr = radius + rc;
            if hgt.abs() >= rr {
                Section::Miss
            } else {
                Section::Circle {
                    center: Point3::from(a * hgt),
                    radius: (rr * rr - hgt * hgt).sqrt(),
                    foot: Foot::Sphere,
                }
            }
        }
        Kind::Revolution {
            profile, half_length, ..
        } => {
            if a.y.abs() < 1.0 - 1e-12 {
                return Section::General;
            }
            let s0 = o.y;
            match offset_radius(profile, *half_length, s0, rc) {
                Some(Some((radius, foot))) => Section::Circle {
                    center: Point3::new(0.0, s0, 0.0),
                    radius,
                    foot,
                },
                Some(None) => Section::Miss,
                None => Section::General,
            }
        }
        Kind::Convex(..) | Kind::Mesh(_) => Section::General,
    }
}

impl Shape {
    /// The touching point and outward normal (local frame) for a capsule core point `q`
    /// (local) that touches at `foot`: closed forms, no search.
    pub(crate) fn touch(&self, q: &Point3, foot: Foot) -> (Point3, UnitVector3) {
        let (profile, _) = match &self.kind {
            Kind::Revolution {
                profile, half_length, ..
            } => (profile, half_length),
            _ => {
                let n = self.nearest(q);
                return (n.point, n.normal);
            }
        };
        let radial = Vector3::new(q.x, 0.0, q.z);
        let e_r = radial.try_normalize(0.0).unwrap_or_else(Vector3::x);
        match foot {
            Foot::Lateral(s) => {
                let (r, dr) = profile.eval(s);
                (
                    Point3::from(e_r * r + Vector3::y() * s),
                    UnitVector3::new_normalize(e_r - Vector3::y() * dr),
                )
            }
            Foot::Rim(s) => {
                let p = Point3::from(e_r * profile.eval(s).0 + Vector3::y() * s);
                (
                    p,
                    UnitVector3::try_new(q - p, 0.0).unwrap_or(UnitVector3::new_normalize(e_r)),
                )
            }
            Foot::Sphere => {
                let n = self.nearest(q);
                (n.point, n.normal)
            }
        }
    }
}

/// The six largest `(radius, foot)` candidates of [`offset_radius`] (only the largest, and
/// those tied with it, decide).
#[derive(Default)]
struct Candidates {
    items: [(Real, Option<Foot>); 6],
    len: usize,
}

impl Candidates {
    fn push(&mut self, (r, f): (Real, Foot)) {
        if self.len < self.items.len() {
            self.items[self.len] = (r, Some(f));
            self.len += 1;
        } else if let Some(low) = (0..self.len).min_by(|&i, &j| self.items[i].0.total_cmp(&self.items[j].0)) {
            // Full (a finely sampled profile folds often): the smallest gives way.
            if r > self.items[low].0 {
                self.items[low] = (r, Some(f));
            }
        }
    }

    fn iter(&self) -> impl Iterator<Item = (Real, Foot)> + '_ {
        self.items[..self.len]
            .iter()
            .filter_map(|&(r, f)| f.map(|f| (r, f)))
    }
}

/// Radius `D*` of the grown solid's cross-section at axial `s0` and where it touches:
/// `Some(Some(..))` when one foot point gives it, `Some(None)` when the plane misses, `None`
/// when several feet tie (left to the general path, which finds them all).
fn offset_radius(profile: &Profile, h: Real, s0: Real, rc: Real) -> Option<Option<(Real, Foot)>> {
    if s0.abs() >= h + rc {
        return Some(None);
    }
    // Offset curve: s + rc n_s(s) = s0 with n = (1, -rho') / sqrt(1 + rho'^2), bracketed in
    // [s0 - rc, s0 + rc]: f(s0 - rc) <= 0 <= f(s0 + rc). Sample for sign changes (several roots
    // where the grown surface folds), then solve each.
    let f = |s: Real| {
        let (_, dr) = profile.eval(s);
        s - rc * dr / (1.0 + dr * dr).sqrt() - s0
    };
    let (lo, hi) = (s0 - rc, s0 + rc);
    // At most M lateral roots and two rims: a fixed buffer, no allocation.
    let mut cands = Candidates::default();
    let lateral = |s: Real, cands: &mut Candidates| {
        if s.abs() <= h {
            let (r, dr) = profile.eval(s);
            cands.push((r + rc / (1.0 + dr * dr).sqrt(), Foot::Lateral(s)));
        }
    };
    match &profile.0 {
        // rho' = 0: the foot is at s0 itself.
        Repr::Constant { .. } => lateral(s0, &mut cands),
        // f'(s) = 1 - 2 k rc / (1 + (2 k s)^2)^(3/2) >= 1 - 2 |k| rc > 0: one root.
        Repr::Tsuzumi { k, .. } if 2.0 * k.abs() * rc < 1.0 => {
            lateral(illinois(&f, lo, hi, f(lo), f(hi), 0.0).root(), &mut cands);
        }
        _ => {
            // Several roots where the grown surface folds: sample for sign changes, then
            // solve each; a sampled profile at least twice per knot interval (a lip between
            // four windows would hide two roots in one).
            let m = profile
                .knot_spacing()
                .map_or(4, |d| ((2.0 * (hi - lo) / d).ceil() as usize).clamp(4, 1 << 16));
            let mut fa = f(lo);
            for k in 0..m {
                let (a, b) = (
                    lo + (hi - lo) * k as Real / m as Real,
                    lo + (hi - lo) * (k + 1) as Real / m as Real,
                );
                let fb = f(b);
                // Windows are half-open: a root exactly at `b` belongs to the next window (or to
                // this one, for the last).
                if fa * fb <= 0.0 && !(fb == 0.0 && k + 1 < m) {
                    lateral(illinois(&f, a, b, fa, fb, 0.0).root(), &mut cands);
                }
                fa = fb;
            }
        }
    }
    // The rims at s = +-h (whose grown section also covers a plane just beyond an end face).
    for end in [-h, h] {
        let ds = s0 - end;
        if ds.abs() < rc {
            cands.push((profile.eval(end).0 + (rc * rc - ds * ds).sqrt(), Foot::Rim(end)));
        }
    }
    let best = cands.iter().fold(None::<(Real, Foot)>, |b, c| {
        if b.is_none_or(|b| c.0 > b.0) {
            Some(c)
        } else {
            b
        }
    });
    let Some(best) = best else {
        return Some(None);
    };
    // Two candidates (nearly) tied: the link touches in two places; the general path finds both.
    let ties = cands.iter().filter(|c| c.0 >= best.0 - 1e-7 * (h + rc)).count();
    if ties > 1 {
        return None;
    }
    Some(Some(best))
}
