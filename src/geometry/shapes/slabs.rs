//! Bounds of a solid of revolution for the fast paths ([`Slabs`]): per slab of its axis a
//! bounding sphere and the largest radius (each quarter of a slab too), proven for the profile
//! at hand ([`Slabs::new`]; none for a function profile), and their disks in a link's plane
//! ([`PlaneCut`]). The queries of `queries/revolution.rs` and the closing's probes rest on
//! them as lower bounds.

use super::profile::Profile;
use crate::math::{Point3, Real, Vector3};

/// Slabs (and bounding spheres) per solid of revolution.
pub const SLABS: usize = 32;
/// Relative margin on a slab's sampled largest radius (the profile between samples).
const SLAB_MARGIN: Real = 1e-3;

/// The bounding spheres of a solid of revolution about local `y`, per slab of its axis.
#[derive(Clone, Debug)]
pub(crate) struct Slabs {
    /// Per slab: `(centre s, radius)`.
    spheres: Vec<(Real, Real)>,
    /// Per slab: its largest radius (with the same margin).
    radii: Vec<Real>,
    /// Per part of each slab ([`SUB`] per slab, in order): its largest radius, bounded the
    /// same way.
    sub_radii: Vec<Real>,
    /// The largest of `radii`.
    r_max: Real,
    /// A sampled profile's slabs: the near proof takes [`NEAR_SAMPLED`] slabs, and the far
    /// certificate the rest of [`NEAR`] quarter by quarter.
    sampled: bool,
    /// The half-length.
    h: Real,
}

/// Slabs on either side of a tracked minimum's own that the far-slab certificate leaves to
/// the near proof (`queries/revolution.rs`, branch and bound), for the closed-form profiles
/// (constant and tsuzumi: one smooth quadratic piece).
const NEAR: Real = 4.0;

/// [`NEAR`] for a sampled profile, whose interpolant may hold a second minimum a few slabs
/// away (two bulges 3 cm apart): one slab either side.
const NEAR_SAMPLED: Real = 1.0;

/// Parts per slab of [`PlaneCut::parts`] (each a quarter of the slab).
const SUB: usize = 4;

impl Slabs {
    /// The spheres of `profile` over `[-h, h]`, each slab's (and quarter slab's) largest
    /// radius in closed form ([`Profile::max_on`]: constant, tsuzumi and sampled profiles).
    /// `None` for a function profile, whose values between samples nothing bounds: its solid
    /// takes the general path.
    pub(crate) fn new(profile: &Profile, h: Real) -> Option<Self> {
        let ds = 2.0 * h / SLABS as Real;
        let sub_ds = ds / SUB as Real;
        // The largest radius over `[a, b]`, with the margin.
        let bound = |a: Real, b: Real| profile.max_on(a, b).map(|r| r + SLAB_MARGIN * r);
        let mut radii = Vec::with_capacity(SLABS);
        let mut sub_radii = Vec::with_capacity(SLABS * SUB);
        let mut spheres = Vec::with_capacity(SLABS);
        for k in 0..SLABS {
            let lo = -h + ds * k as Real;
            for j in 0..SUB {
                let a = lo + sub_ds * j as Real;
                sub_radii.push(bound(a, a + sub_ds)?);
            }
            let rmax = bound(lo, lo + ds)?;
            radii.push(rmax);
            spheres.push((lo + 0.5 * ds, (rmax * rmax + 0.25 * ds * ds).sqrt()));
        }
        let r_max = radii.iter().copied().fold(0.0, Real::max);
        Some(Self {
            spheres,
            radii,
            sub_radii,
            r_max,
            h,
            sampled: profile.knot_spacing().is_some(),
        })
    }

    /// A slab's width along the axis.
    fn width(&self) -> Real {
        2.0 * self.h / SLABS as Real
    }

    /// The slabs within [`NEAR`] (or [`NEAR_SAMPLED`]) slab widths of `s` along the axis (their mid-planes): an index
    /// range, empty for a NaN `s`. The near proof of a tracked minimum at `s` covers these.
    pub(crate) fn near(&self, s: Real) -> (i64, i64) {
        if s.is_nan() {
            return (1, 0);
        }
        let x = (s + self.h) / self.width() - 0.5;
        let near = if self.sampled { NEAR_SAMPLED } else { NEAR };
        ((x - near).ceil() as i64, (x + near).floor() as i64)
    }

    /// The axial range of the slabs [`Slabs::near`] `s` (within `[-h, h]`): the part of the
    /// solid the far-slab bounds leave to the tracked minimum's own proof.
    pub(crate) fn near_span(&self, s: Real) -> (Real, Real) {
        let (k0, k1) = self.near(s);
        let w = self.width();
        let h = self.h;
        ((-h + w * k0 as Real).max(-h), (-h + w * (k1 + 1) as Real).min(h))
    }

    /// The solid's length scale: the larger of its half-length and largest radius.
    pub(crate) fn scale(&self) -> Real {
        self.h.max(self.r_max)
    }

    /// A lower bound of the distance from the segment `[a, b]` to the part of the solid in the
    /// slabs not [`Slabs::near`] `s`, capped at `up_to` (the bound is only needed up to it):
    /// per slab the meridian distance to its rectangle `[s_k, s_k+1] x [0, rho_max]`. Points of
    /// the segment axially farther than `up_to` from the slab are farther than `up_to`; the
    /// others are bounded by the segment's smallest axial gap and their own smallest distance
    /// from the axis (the square root of a quadratic, minimized in closed form). A lower bound
    /// of a 1-Lipschitz distance, so it stays one, less the motion, as the segment moves.
    pub(crate) fn far_gap(&self, a: &Point3, b: &Point3, s: Real, up_to: Real) -> Real {
        let ds = self.width();
        let (s_lo, s_hi) = (a.y.min(b.y), a.y.max(b.y));
        // r(t)^2 = qa t^2 + 2 qb t + qc: the segment's squared distance from the axis.
        let (ax, az, bx, bz) = (a.x, a.z, b.x - a.x, b.z - a.z);
        let (qa, qb, qc) = (bx * bx + bz * bz, ax * bx + az * bz, ax * ax + az * az);
        let r_min = |t0: Real, t1: Real| {
            let t = if qa > 0.0 { (-qb / qa).clamp(t0, t1) } else { t0 };
            (qa * t * t + 2.0 * qb * t + qc).max(0.0).sqrt()
        };
        let (ya, dy) = (a.y, b.y - a.y);
        // The bound for the axial range `[k_lo, k_hi]` of largest radius `rmax`.
        let piece = |k_lo: Real, k_hi: Real, rmax: Real| {
            let gs = (k_lo - s_hi).max(s_lo - k_hi).max(0.0);
            if gs >= up_to {
                return gs;
            }
            // The segment's parameters axially within `up_to` of the range.
            let (w_lo, w_hi) = (k_lo - up_to, k_hi + up_to);
            let (t0, t1) = if dy.abs() > 0.0 {
                let (u, v) = ((w_lo - ya) / dy, (w_hi - ya) / dy);
                (u.min(v).max(0.0), u.max(v).min(1.0))
            } else {
                (0.0, 1.0)
            };
            if t0 > t1 {
                up_to
            } else {
                let gr = (r_min(t0, t1) - rmax).max(0.0);
                (gs * gs + gr * gr).sqrt().min(up_to)
            }
        };
        let (k0, k1) = self.near(s);
        let part = ds / SUB as Real;
        let mut best = Real::INFINITY;
        for (k, (&(mid, _), &rmax)) in self.spheres.iter().zip(&self.radii).enumerate() {
            let k_lo = mid - 0.5 * ds;
            if !(k0..=k1).contains(&(k as i64)) {
                best = best.min(piece(k_lo, k_lo + ds, rmax));
            } else if self.sampled {
                // A sampled profile's near slabs part by part: the near proof is left only
                // the parts within one part of its own `s` (a lip a centimetre away is
                // another minimum it must not hide).
                for j in 0..SUB {
                    let lo = k_lo + part * j as Real;
                    if (s - (lo + 0.5 * part)).abs() > 1.5 * part {
                        best = best.min(piece(lo, lo + part, self.sub_radii[k * SUB + j]));
                    }
                }
            }
        }
        best
    }

    /// Whether no slab beyond those [`Slabs::near`] `s` can hold a point nearer to the segment
    /// `[a, b]` than `d` ([`Slabs::far_gap`] up to twice `d`).
    pub(crate) fn others_farther(&self, a: &Point3, b: &Point3, s: Real, d: Real) -> bool {
        self.far_gap(a, b, s, 2.0 * d) > d
    }

    /// The solid cut by the plane through `pivot` normal to `w` (unit) for capsules of radius
    /// `rc` whose core lies in that plane: see [`PlaneCut`]. The plane must be finite.
    pub(crate) fn plane_cut(&self, pivot: &Point3, w: &Vector3, rc: Real) -> PlaneCut<'_> {
        let wy = w.y;
        PlaneCut {
            slabs: self,
            w: *w,
            wy,
            zp: w.dot(&pivot.coords),
            sin: (1.0 - wy * wy).max(0.0).sqrt(),
            rc,
            ds: self.width(),
        }
    }

    /// A lower bound of the distance from the segment `[a, b]` (local frame) to the solid.
    pub(crate) fn lower_bound(&self, a: &Point3, b: &Point3) -> Real {
        let ab = b - a;
        let l2 = ab.norm_squared();
        self.spheres
            .iter()
            .map(|&(s, r)| {
                let c = Point3::new(0.0, s, 0.0);
                let t = if l2 > 0.0 {
                    ((c - a).dot(&ab) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a + ab * t - c).norm() - r
            })
            .fold(Real::INFINITY, Real::min)
    }
}

/// Disks in a plane, one per slab (or part of a slab, [`SUB`] per slab) that can come within
/// `rc` of it: `(centre, radius, s)`, the centre in the plane and `s` the axial coordinate of
/// the part there. A capsule of radius `rc` whose core lies in the plane touches the solid only
/// where its core comes within `radius` of a centre. A slab's disk holds its parts' disks.
///
/// The points of a part are `s y + rho e` (`e` normal to the axis `y`, `rho <= rho_max`). Such a
/// point lies `z = w_y s - w . pivot + rho (w . e)` off the plane, `|w . e| <= sin` (the angle
/// between the axis and `w`), so only the `s` with `|w_y s - w . pivot| <= rc + rho_max sin` can
/// touch, and no point is nearer the plane than `dz`, that distance's least over them less
/// `rho_max sin`. Its projection onto the plane lies within `rho_max` of the projected axis
/// point, which moves by `sin` per unit of `s`: within `rho_max + sin |S| / 2` of the projection
/// at the middle of that range `S`. A core point in the plane within `rc` of the point is within
/// `sqrt(rc^2 - dz^2)` of its projection (Pythagoras about the plane), so within the sum of the
/// two of the centre.
pub(crate) struct PlaneCut<'s> {
    slabs: &'s Slabs,
    w: Vector3,
    wy: Real,
    zp: Real,
    sin: Real,
    rc: Real,
    ds: Real,
}

impl PlaneCut<'_> {
    /// The disk of the axial range `[lo, hi]` of largest radius `rho`.
    fn disk(&self, lo: Real, hi: Real, rho: Real) -> Option<(Point3, Real, Real)> {
        let (wy, zp, sin, rc) = (self.wy, self.zp, self.sin, self.rc);
        let reach = rc + rho * sin;
        let (s0, s1) = if wy != 0.0 {
            let (u, v) = ((zp - reach) / wy, (zp + reach) / wy);
            (lo.max(u.min(v)), hi.min(u.max(v)))
        } else if zp.abs() <= reach {
            (lo, hi)
        } else {
            return None;
        };
        if s0.is_nan() || s1.is_nan() || s0 > s1 {
            return None;
        }
        let (f0, f1) = (wy * s0 - zp, wy * s1 - zp);
        let z_min = if f0 * f1 <= 0.0 {
            0.0
        } else {
            f0.abs().min(f1.abs())
        };
        let dz = (z_min - rho * sin).max(0.0);
        if dz >= rc {
            return None;
        }
        let sm = 0.5 * (s0 + s1);
        let centre = Point3::new(0.0, sm, 0.0) - self.w * (wy * sm - zp);
        let radius = rho + 0.5 * (s1 - s0) * sin + (rc * rc - dz * dz).sqrt();
        Some((centre, radius, sm))
    }

    /// The slabs that may have a disk (the others lie farther than `rc` from the plane): those
    /// whose axial range meets the band's, widened by a slab either side against rounding.
    pub(crate) fn candidates(&self) -> std::ops::Range<usize> {
        let reach = self.rc + self.slabs.r_max * self.sin;
        let (u, v) = ((self.zp - reach) / self.wy, (self.zp + reach) / self.wy);
        let (lo, hi) = (u.min(v), u.max(v));
        if !(lo.is_finite() && hi.is_finite() && self.ds > 0.0) {
            return 0..SLABS;
        }
        // In floating point: an index this far out would overflow an integer.
        let k = |s: Real| ((s + self.slabs.h) / self.ds).floor();
        let (a, b) = (k(lo) - 1.0, k(hi) + 1.0);
        let n = SLABS as Real;
        if !(b >= 0.0 && a < n) {
            return 0..0;
        }
        a.max(0.0) as usize..(b + 1.0).min(n) as usize
    }

    /// The disk of slab `k`.
    pub(crate) fn slab(&self, k: usize) -> Option<(Point3, Real, Real)> {
        let mid = self.slabs.spheres[k].0;
        self.disk(mid - 0.5 * self.ds, mid + 0.5 * self.ds, self.slabs.radii[k])
    }

    /// The disks of slab `k`'s parts.
    pub(crate) fn parts(&self, k: usize) -> impl Iterator<Item = (Point3, Real, Real)> + '_ {
        let lo = self.slabs.spheres[k].0 - 0.5 * self.ds;
        let part = self.ds / SUB as Real;
        (0..SUB).filter_map(move |j| {
            let rho = self.slabs.sub_radii[k * SUB + j];
            self.disk(lo + part * j as Real, lo + part * (j + 1) as Real, rho)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::shape::Shape;

    /// The plane cut holds every in-plane core point within `rc` of the solid: random planes
    /// (normal, oblique and along the axis), capsule radii and points of the solid (its surface
    /// half the time), each offset in the plane as far as `rc` allows, lie in a part's disk and
    /// in its slab's; the parts' disks lie in their slab's (the start's pruning), and slabs
    /// outside the candidates have no disk.
    #[test]
    fn plane_disks_hold_the_solid_near_the_plane() {
        let mut next = crate::math::uniform(0x6a09_e667_f3bc_c908);
        let mut held = 0;
        for r in [0.1, 0.2, 0.3] {
            let shape = Shape::tsuzumi(r, 0.2, 0.3).unwrap();
            let (profile, h, _, slabs) = shape.revolution_parts();
            let slabs = slabs.expect("a solid of revolution with slabs");
            for i in 0..60 {
                let tilt = match i % 4 {
                    0 => 0.1 * next(),
                    1 => 1.5 * next(),
                    2 => std::f64::consts::FRAC_PI_2,
                    _ => 0.0,
                };
                let az = std::f64::consts::TAU * next();
                let w = Vector3::new(tilt.sin() * az.cos(), tilt.cos(), tilt.sin() * az.sin());
                let pivot = Point3::new(0.6 * next() - 0.3, 0.6 * next() - 0.3, 0.6 * next() - 0.3);
                let rc = 0.005 + 0.04 * next();
                let cut = slabs.plane_cut(&pivot, &w, rc);
                let cands = cut.candidates();
                for k in 0..SLABS {
                    let Some((cs, rs, _)) = cut.slab(k) else {
                        continue;
                    };
                    assert!(cands.contains(&k), "slab {k} has a disk outside {cands:?}");
                    for (cp, rp, _) in cut.parts(k) {
                        assert!((cp - cs).norm() + rp <= rs + 1e-12, "a part outside its slab");
                    }
                }
                for _ in 0..400 {
                    let sv = (2.0 * next() - 1.0) * h;
                    let rho = profile.eval(sv).0 * if next() < 0.5 { 1.0 } else { next().sqrt() };
                    let phi = std::f64::consts::TAU * next();
                    let y = Point3::new(rho * phi.cos(), sv, rho * phi.sin());
                    let z = w.dot(&(y - pivot));
                    if z.abs() >= rc {
                        continue;
                    }
                    // An in-plane direction, and the farthest core point within rc of y.
                    let u = w
                        .cross(&Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5))
                        .normalize();
                    let x = y - w * z + u * (rc * rc - z * z).sqrt();
                    let k = (((sv + h) / (2.0 * h / SLABS as Real)).floor() as usize).min(SLABS - 1);
                    let (cs, rs, _) = cut.slab(k).expect("the slab holding y has a disk");
                    assert!(
                        (x - cs).norm() <= rs + 1e-12,
                        "slab {k}: {} > {rs}",
                        (x - cs).norm()
                    );
                    assert!(
                        cut.parts(k).any(|(c, r, _)| (x - c).norm() <= r + 1e-12),
                        "no part of slab {k} holds the point"
                    );
                    held += 1;
                }
            }
        }
        assert!(held > 5000, "{held} points");
    }
}
