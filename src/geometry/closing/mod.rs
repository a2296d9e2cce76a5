//! The closing rule (Assumption 6): joint 1 turns in its closing direction from its lower limit
//! until link 1 touches the object, then joint 2 until link 2 touches, and so on. While a joint
//! closes, the links beyond it are not considered (they are placed afterwards, in turn).
//!
//! Two paths: for a planar finger (parallel joint axes, links in one plane) whose plane cuts the
//! object grown by the link radius in a circle (spheres always; solids of revolution whose axis
//! is normal to the finger plane), each closing angle is a circle tangency in closed form. Every
//! other case advances the joint angle conservatively (by the clearance over the link length, at
//! least half a link radius at the tip), then refines the first touch to `ANGLE_TOL`.

pub(crate) mod coupled;
pub(crate) mod probe;
pub(crate) mod sweep;

use super::closing::probe::{Prober, Start};
use super::closing::sweep::{newton_closing, Sweep};
use super::fault::Checked;
use super::object::Object;
use super::queries::ctx::{general_only, Ctx};
use super::roots::try_illinois;
use super::shapes::section::{section, Foot, Section};
use super::stop::OutsideReason;
use super::stop::Stop;
use crate::grasp::Contact;
use crate::kinematics::{Finger, LinkShape, LinkSolid, Segment};
use crate::math::{Point3, Real, UnitVector3, Vector3};
use std::f64::consts::TAU;

/// Angle tolerance of the numerical closing path (radians).
pub(crate) const ANGLE_TOL: Real = 1e-12;

/// Relative length tolerance: penetration, touching and multiple-contact decisions use
/// `LENGTH_TOL * scale`, `scale` being the object's bounding radius plus the link length.
pub const LENGTH_TOL: Real = 1e-9;

/// Relative tolerance under which two local minima of the link-object distance both count as
/// touching (a straight link across a concave waist touches twice).
pub const MULTI_CONTACT_TOL: Real = 1e-7;

/// A finger closed onto the object.
#[derive(Default)]
pub(crate) struct Closed {
    pub angles: Vec<Real>,
    pub joints: Vec<crate::kinematics::Joint>,
    pub contacts: Vec<Contact>,
}

/// Link `k` of finger `index` while it closes: what every closing path needs to know.
pub(crate) struct LinkCtx<'a> {
    pub(crate) finger: &'a Finger,
    pub(crate) index: usize,
    pub(crate) k: usize,
    /// Joint `k`'s limits.
    pub(crate) limits: (Real, Real),
    /// The link's length.
    pub(crate) len: Real,
    /// Length scale of the tolerances: the object's bounding radius plus the link length.
    pub(crate) scale: Real,
    /// Whether a touch at the link's end (its tip cap, a box's end face) counts.
    pub(crate) tip: bool,
}

impl LinkCtx<'_> {
    pub(crate) fn cannot_reach(&self) -> Stop {
        Stop::Outside(OutsideReason::CannotReach {
            finger: self.index,
            link: self.k,
        })
    }

    pub(crate) fn penetrates(&self) -> Stop {
        Stop::Outside(OutsideReason::Penetrates {
            finger: self.index,
            link: self.k,
        })
    }

    fn joint_limit(&self) -> Stop {
        Stop::Outside(OutsideReason::JointLimit {
            finger: self.index,
            joint: self.k,
        })
    }

    /// The link's segment with joint `k` at `theta` (earlier joints at `angles`).
    fn segment(&self, angles: &[Real], theta: Real) -> Segment {
        self.finger.link_pose(angles, self.k, theta).1
    }

    /// Whether segment parameter `t` lies at the link's distal end.
    fn at_end(&self, t: Real) -> bool {
        !self.tip && t >= 1.0 - 1e-9
    }
}

/// Closes every link of `finger` in turn, into `out` (its vectors are reused).
pub(crate) fn close_into(
    finger: &Finger,
    index: usize,
    obj: &Object,
    tip: bool,
    out: &mut Closed,
) -> Result<(), Stop> {
    let Closed {
        angles,
        joints,
        contacts,
    } = out;
    angles.clear();
    angles.extend(finger.limits().iter().map(|l| l.0));
    contacts.clear();
    joints.clear();
    let planar = planar_frame(finger);
    for k in 0..finger.links() {
        let len = finger.link_length(k);
        let link = LinkCtx {
            finger,
            index,
            k,
            limits: finger.limits()[k],
            len: finger.link_reach(k),
            scale: obj.shape.bounding_radius() + len,
            tip,
        };
        if link.limits.0 == link.limits.1 {
            // A held joint: placed at its one angle; its link touches only if it happens to.
            let th = link.limits.0;
            contacts.extend(held_contacts(&link, angles, th, obj)?);
            angles[k] = th;
            joints.push(finger.link_pose(angles, k, th).0);
            continue;
        }
        let rc = match finger.link_shape(k) {
            LinkShape::Capsule { radius } => *radius,
            LinkShape::None => return Err(link.cannot_reach()),
            LinkShape::Solid(solid) => {
                let (theta, cs) = scan_solid(&link, angles, solid, obj)?;
                contacts.extend(cs);
                angles[k] = theta;
                joints.push(finger.link_pose(angles, k, theta).0);
                continue;
            }
        };
        let ctx = Ctx::new(obj, rc);
        // The closed-form path needs a planar finger and a circular grown section.
        let section_here = planar.as_ref().map(|(o, a)| {
            let local_a = obj.pose.rotation.inverse() * a;
            ((o, a), section(&obj.shape, &ctx.to_local(o), &local_a, ctx.rc))
        });
        let theta = match section_here {
            Some((_, Section::Miss)) => return Err(link.cannot_reach()),
            Some(((o, a), Section::Circle { center, radius, foot })) => {
                let plane = FingerPlane { o: *o, a: *a };
                let circle = Circle {
                    center: obj.pose * center,
                    radius,
                    foot,
                };
                let (theta, c) = tangency(&link, angles, &plane, &circle, &ctx)?;
                contacts.push(c);
                theta
            }
            None | Some((_, Section::General)) => {
                let (theta, cs) = match swept(&link, angles, &ctx) {
                    Some(r) => r?,
                    None => scan(&link, angles, &ctx)?,
                };
                contacts.extend(cs);
                theta
            }
        };
        angles[k] = theta;
        joints.push(finger.link_pose(angles, k, theta).0);
    }
    Ok(())
}

/// `(point, normal)` of the finger's plane when it is planar.
fn planar_frame(f: &Finger) -> Option<(Point3, Vector3)> {
    let j0 = f.joints()[0];
    let a = j0.axis().into_inner();
    let scale = 1.0 + f.tip().coords.norm();
    let in_plane = |p: &Point3| ((p - j0.origin()).dot(&a)).abs() <= 1e-12 * scale;
    let parallel = f.joints().iter().all(|j| j.axis().cross(&a).norm() <= 1e-12);
    (parallel && f.joints().iter().all(|j| in_plane(&j.origin())) && in_plane(&f.tip()))
        .then_some((j0.origin(), a))
}

/// A planar finger's plane: a point and its unit normal (the joints' common axis).
struct FingerPlane {
    o: Point3,
    a: Vector3,
}

/// A grown cross-section circle (world) and where a tangency touches the object.
struct Circle {
    center: Point3,
    radius: Real,
    foot: Foot,
}

/// Closed-form circle tangency of the link in the finger plane.
fn tangency(
    link: &LinkCtx<'_>,
    angles: &[Real],
    plane: &FingerPlane,
    circle: &Circle,
    ctx: &Ctx<'_>,
) -> Result<(Real, Contact), Stop> {
    let (center, rho) = (&circle.center, circle.radius);
    let (o, a) = (&plane.o, &plane.a);
    let (lo, hi) = link.limits;
    let tol = LENGTH_TOL * link.scale;
    let e1 = a
        .cross(&if a.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        })
        .normalize();
    let e2 = a.cross(&e1);
    let to2 = |p: &Point3| ((p - o).dot(&e1), (p - o).dot(&e2));
    let (joint, seg0) = link.finger.link_pose(angles, link.k, 0.0);
    let sign = joint.axis().dot(a).signum();
    let (px, py) = to2(&seg0.a);
    let (bx, by) = to2(&seg0.b);
    let len = ((bx - px).powi(2) + (by - py).powi(2)).sqrt();
    let gamma0 = (by - py).atan2(bx - px);
    let (cx, cy) = to2(center);
    let (dx, dy) = (cx - px, cy - py);
    let dist = (dx * dx + dy * dy).sqrt();
    if dist <= rho + tol {
        return Err(link.penetrates());
    }
    let foot = (dist * dist - rho * rho).sqrt();
    if foot > len {
        return Err(link.cannot_reach());
    }
    // Penetration at the open limit: distance from the centre to the segment at `lo`.
    let g_lo = gamma0 + sign * lo;
    let (ux, uy) = (g_lo.cos(), g_lo.sin());
    let t = (dx * ux + dy * uy).clamp(0.0, len);
    let (qx, qy) = (px + t * ux - cx, py + t * uy - cy);
    if (qx * qx + qy * qy).sqrt() < rho - tol {
        return Err(link.penetrates());
    }
    let beta = dy.atan2(dx);
    let delta = (rho / dist).asin();
    let mut wrap = (sign * (beta - gamma0) - delta - lo).rem_euclid(TAU);
    if wrap > TAU - 1e-12 {
        wrap = 0.0;
    }
    let theta = lo + wrap;
    if theta > hi {
        return Err(link.joint_limit());
    }
    let g = gamma0 + sign * theta;
    let q = o + e1 * (px + foot * g.cos()) + e2 * (py + foot * g.sin());
    Ok((theta, ctx.touch_at(link.k, &q, circle.foot)))
}

/// Numerical closing: advance conservatively to the first touch, refine it, then collect every
/// touching local minimum.
fn scan(link: &LinkCtx<'_>, angles: &[Real], ctx: &Ctx<'_>) -> Result<(Real, Vec<Contact>), Stop> {
    let tol = LENGTH_TOL * link.scale;
    let lo = link.limits.0;
    let clear = |th: Real| ctx.clearance(&link.segment(angles, th));
    if clear(lo)? < -tol {
        return Err(link.penetrates());
    }
    let theta = closing_angle(link, &clear, ctx.rc.max(tol))?;
    touching_contacts(link, &link.segment(angles, theta), ctx).map(|cs| (theta, cs))
}

/// The derivative-driven closing of a capsule link ([`newton_closing`] on a
/// [`Prober`]); `None` for the shapes without a probe (and for the
/// general path's tests).
fn swept(link: &LinkCtx<'_>, angles: &[Real], ctx: &Ctx<'_>) -> Option<Result<(Real, Vec<Contact>), Stop>> {
    if general_only() {
        return None;
    }
    // The sweep in the object's frame: the probes work there.
    let (joint, zero) = link.finger.link_pose(angles, link.k, 0.0);
    let to_local = ctx.obj.pose.inverse();
    let local = Segment {
        a: to_local * zero.a,
        b: to_local * zero.b,
    };
    let sweep = Sweep::new(&joint.transformed(&to_local), &local);
    let mut prober = Prober::new(ctx, &sweep)?;
    Some(swept_with(link, angles, &mut prober, ctx))
}

fn swept_with(
    link: &LinkCtx<'_>,
    angles: &[Real],
    prober: &mut Prober<'_>,
    ctx: &Ctx<'_>,
) -> Result<(Real, Vec<Contact>), Stop> {
    let tol = LENGTH_TOL * link.scale;
    let (lo, hi) = link.limits;
    let start = match prober.start(lo) {
        Start::Never => return Err(link.cannot_reach()),
        Start::At(th) => th,
        Start::Unknown => {
            if prober.probe(lo)?.c < -tol {
                return Err(link.penetrates());
            }
            lo
        }
    };
    let theta = newton_closing(lo, start, link.len, ctx.rc.max(tol), ANGLE_TOL, &mut |th| {
        prober.probe(th)
    })?
    .ok_or_else(|| link.cannot_reach())?;
    if theta > hi {
        return Err(link.joint_limit());
    }
    match prober.contact(link.k, theta, MULTI_CONTACT_TOL * link.scale)? {
        Some((t, _)) if link.at_end(t) => Err(link.cannot_reach()),
        Some((_, c)) => Ok((theta, vec![c])),
        None => touching_contacts(link, &link.segment(angles, theta), ctx).map(|cs| (theta, cs)),
    }
}

/// The closing angle from the open limit: the first touch by [`first_touch`], refined in its
/// bracket (`clear(a) > 0 >= clear(b)`) to `ANGLE_TOL` on the touching side; outside U_G when a
/// whole turn touches nothing or the touch lies past the upper limit.
pub(crate) fn closing_angle(
    link: &LinkCtx<'_>,
    clear: &dyn Fn(Real) -> Checked<Real>,
    floor: Real,
) -> Result<Real, Stop> {
    let (lo, hi) = link.limits;
    let (a, b, ca, cb) = first_touch(link, clear, floor)?.ok_or_else(|| link.cannot_reach())?;
    let theta = if b > lo {
        try_illinois(clear, a, b, ca, cb, ANGLE_TOL)?.b
    } else {
        b
    };
    if theta > hi {
        return Err(link.joint_limit());
    }
    Ok(theta)
}

/// Conservative advancement from the open limit: a bracket `(a, b)` with the link clear at `a`
/// and touching at `b`, with the clearances there, or `None` when a whole turn touches nothing. No point of the link is
/// farther than `len` from the joint axis, so turning by `c / len` cannot close a clearance `c`;
/// the floor (the tip moves at most half of `floor`, a link radius) keeps the capsules of
/// consecutive steps overlapping, so nothing is stepped over, and makes the scan overshoot into
/// contact, which the refinement then undoes.
fn first_touch(
    link: &LinkCtx<'_>,
    clear: &dyn Fn(Real) -> Checked<Real>,
    floor: Real,
) -> Checked<Option<(Real, Real, Real, Real)>> {
    let lo = link.limits.0;
    let min_step = (0.5 * floor / link.len).min(0.05);
    let end = lo + TAU;
    let (mut prev, mut th) = (lo, lo);
    // The clearance at `prev` (at the start, the one at `lo` itself: a touch there is `b = lo`).
    let mut c_prev = Real::NAN;
    while th < end {
        let c = clear(th)?;
        if c <= 0.0 {
            let c_prev = if prev == th { c } else { c_prev };
            return Ok(Some((prev, th, c_prev, c)));
        }
        c_prev = c;
        prev = th;
        th = (th + (c / link.len).clamp(min_step, 0.25)).min(end);
        // No progress (an angle so large that the step rounds away): stop rather than spin.
        if prev == end || th <= prev {
            break;
        }
    }
    Ok(None)
}

/// Every local minimum of the link-object distance within [`MULTI_CONTACT_TOL`] of the
/// smallest, as contacts; the tip (or the joint end) touching first means the link's side cannot
/// reach.
fn touching_contacts(link: &LinkCtx<'_>, seg: &Segment, ctx: &Ctx<'_>) -> Result<Vec<Contact>, Stop> {
    let minima = ctx.minima(seg, (MULTI_CONTACT_TOL * link.scale, 0.0))?;
    let dmin = minima.iter().map(|m| m.1).fold(Real::INFINITY, Real::min);
    let touching: Vec<Real> = minima
        .iter()
        .filter(|m| m.1 <= dmin + MULTI_CONTACT_TOL * link.scale)
        .map(|m| m.0)
        .collect();
    if touching.iter().all(|&t| link.at_end(t)) {
        return Err(link.cannot_reach());
    }
    Ok(touching
        .into_iter()
        .filter(|&t| !link.at_end(t))
        .map(|t| ctx.contact_at(link.k, &(seg.a + (seg.b - seg.a) * t)))
        .collect())
}

/// Numerical closing of a solid link: conservative advancement on parry's signed clearance,
/// the first touch refined to `ANGLE_TOL`, then every contact within [`MULTI_CONTACT_TOL`].
fn scan_solid(
    link: &LinkCtx<'_>,
    angles: &[Real],
    solid: &LinkSolid,
    obj: &Object,
) -> Result<(Real, Vec<Contact>), Stop> {
    let tol = LENGTH_TOL * link.scale;
    let lo = link.limits.0;
    let motion = |th: Real| link.finger.link_motion(angles, link.k, th);
    if super::queries::solid::clearance(solid, &motion(lo), obj, link.scale)? < -tol {
        return Err(link.penetrates());
    }
    // Root finding needs the gap, and of an overlap only its sign.
    let clear = |th: Real| super::queries::solid::clearance_sign(solid, &motion(th), obj, link.scale);
    let theta = closing_angle(link, &clear, (1e-3 * link.len).max(tol))?;
    solid_contacts(link, angles, theta, solid, obj).map(|cs| (theta, cs))
}

/// The contacts of a solid link at `theta` within [`MULTI_CONTACT_TOL`] of its smallest gap;
/// contacts at the link's end (past its distal joint or tip) only with the tip option.
fn solid_contacts(
    link: &LinkCtx<'_>,
    angles: &[Real],
    theta: Real,
    solid: &LinkSolid,
    obj: &Object,
) -> Result<Vec<Contact>, Stop> {
    let tol = LENGTH_TOL * link.scale;
    let motion = link.finger.link_motion(angles, link.k, theta);
    let seg = link.segment(angles, theta);
    let hits = super::queries::solid::hits(
        solid,
        &motion,
        obj,
        MULTI_CONTACT_TOL * link.scale + tol,
        1e-6 * link.scale,
        link.scale,
    )?;
    let dmin = hits.iter().map(|h| h.gap).fold(Real::INFINITY, Real::min);
    let touching: Vec<_> = hits
        .into_iter()
        .filter(|h| h.gap <= dmin + MULTI_CONTACT_TOL * link.scale)
        .collect();
    let t_of = |h: &super::queries::solid::Hit| super::queries::solid::along(&seg.a, &seg.b, &h.link_point);
    if touching.iter().all(|h| link.at_end(t_of(h))) {
        return Err(link.cannot_reach());
    }
    Ok(touching
        .iter()
        .filter(|h| !link.at_end(t_of(h)))
        .map(|h| Contact::new(link.k, h.point, h.normal))
        .collect())
}

/// The contacts of a held link (a joint whose limits coincide) at its angle: none when it is
/// clear of the object, its touching contacts when within the tolerance; deeper is
/// penetration.
fn held_contacts(link: &LinkCtx<'_>, angles: &[Real], th: Real, obj: &Object) -> Result<Vec<Contact>, Stop> {
    let tol = LENGTH_TOL * link.scale;
    let (c, cs) = match link.finger.link_shape(link.k) {
        LinkShape::None => return Ok(Vec::new()),
        LinkShape::Capsule { radius } => {
            let ctx = Ctx::new(obj, *radius);
            let seg = link.segment(angles, th);
            (ctx.clearance(&seg)?, touching_contacts(link, &seg, &ctx))
        }
        LinkShape::Solid(s) => {
            let motion = link.finger.link_motion(angles, link.k, th);
            (
                super::queries::solid::clearance(s, &motion, obj, link.scale)?,
                solid_contacts(link, angles, th, s, obj),
            )
        }
    };
    if c < -tol {
        return Err(link.penetrates());
    }
    Ok(if c <= tol { cs? } else { Vec::new() })
}

/// The object's signed clearance above the palm plane and its point nearest the palm.
///
/// # Errors
/// A NaN clearance.
pub(crate) fn palm_clearance(
    obj: &Object,
    palm_point: &Point3,
    palm_normal: &UnitVector3,
) -> Checked<(Real, Point3)> {
    // Nearest the palm = farthest along -normal.
    let v_local = obj.pose.rotation.inverse() * (-palm_normal.into_inner());
    let (reach, p_local) = obj.shape.support(&v_local);
    let centre_height = (obj.pose.translation.vector - palm_point.coords).dot(palm_normal);
    let gap = super::fault::check(
        centre_height - reach,
        "the object's clearance above the palm is NaN",
    )?;
    Ok((gap, obj.pose * p_local))
}

/// The joints of every finger at the posture's angles (the last step of a coupled closing).
///
/// # Errors
/// A finger whose pose fails at its angles (never a posture with a finger's joints missing).
pub(crate) fn poses_of(
    hand: &crate::kinematics::Hand,
    posture: &mut crate::grasp::Posture,
) -> crate::Result<()> {
    posture.joints = hand
        .fingers()
        .iter()
        .zip(&posture.angles)
        .map(|(f, q)| f.pose(q).map(|p| p.joints))
        .collect::<crate::Result<_>>()?;
    Ok(())
}

/// Signed clearance of link `k` of finger `i` at the angles `q`: `(q, i, k)`.
pub(crate) type LinkClear<'a> = dyn Fn(&[Vec<Real>], usize, usize) -> Checked<Real> + 'a;

/// Contacts per finger of the links `which` at `angles`: every link within
/// [`MULTI_CONTACT_TOL`] of touching, its contacts as the closing rule finds them (end touches
/// only with `tip`); a link deeper in the object than [`LENGTH_TOL`] penetrates.
pub(crate) fn link_contacts(
    fingers: &[Finger],
    angles: &[Vec<Real>],
    obj: &Object,
    which: &[(usize, usize)],
    tip: bool,
    link_clear: &LinkClear<'_>,
    reach: &[Vec<Real>],
) -> Result<Vec<Vec<Contact>>, Stop> {
    let mut out: Vec<Vec<Contact>> = vec![Vec::new(); fingers.len()];
    for &(i, k) in which {
        let f = &fingers[i];
        let scale = obj.shape.bounding_radius() + f.link_length(k);
        let c = link_clear(angles, i, k)?;
        let lc = LinkCtx {
            finger: f,
            index: i,
            k,
            limits: f.limits()[k],
            len: reach[i][k],
            scale,
            tip,
        };
        if c < -LENGTH_TOL * scale - ANGLE_TOL * lc.len {
            return Err(lc.penetrates());
        }
        if c > MULTI_CONTACT_TOL * scale {
            continue;
        }
        let q = &angles[i];
        let cs = match f.link_shape(k) {
            LinkShape::Capsule { radius } => {
                touching_contacts(&lc, &lc.segment(q, q[k]), &Ctx::new(obj, *radius))
            }
            LinkShape::Solid(s) => solid_contacts(&lc, q, q[k], s, obj),
            LinkShape::None => continue,
        };
        out[i].extend(cs?);
    }
    Ok(out)
}
