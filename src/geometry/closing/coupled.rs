//! The closing rule of a coupled hand, and of any hand with the tip option: actuators close
//! one at a time, each as one joint ([`close_coupled`]).

use crate::geometry::closing::{closing_angle, link_contacts, LinkCtx, ANGLE_TOL, LENGTH_TOL};
use crate::geometry::fault::Checked;
use crate::geometry::object::Object;
use crate::geometry::queries::ctx::Ctx;
use crate::geometry::shapes::shape::Collider;
use crate::geometry::stop::OutsideReason;
use crate::geometry::stop::Stop;
use crate::kinematics::{Actuator, Drive, Finger, Hand, LinkShape};
use crate::math::{Isometry3, Point3, Real};

/// What the coupled closing's clearance keeps between evaluations of one actuator: the angles,
/// each finger's link motions (and whether they are this evaluation's), each moved link's last
/// clearance with its angle, and the evaluation order.
struct Scratch {
    /// Against a ball: its centre in each link's own frame.
    centre: Vec<Vec<Point3>>,
    q: Vec<Vec<Real>>,
    motions: Vec<Vec<Isometry3>>,
    fresh: Vec<bool>,
    last: Vec<Option<(Real, Real)>>,
    order: Vec<(Real, usize)>,
}

/// The hand and object of one coupled closing, and each link's reach.
struct Hold<'a> {
    fingers: &'a [Finger],
    obj: &'a Object,
    /// Each link's reach, once (a solid's comes from its parts' bounding spheres).
    reach: Vec<Vec<Real>>,
    r_obj: Real,
    /// Joints a tendon ties to another (finger, joint, limits): set on their tie's line, within
    /// their limits (the tendon slack beyond them).
    clamped: Vec<Tied>,
}

/// A joint a tendon ties to another in closings: (finger, joint, its limits).
type Tied = (usize, usize, (Real, Real));

impl Hold<'_> {
    /// The length scale of link `k` of finger `i`'s tolerances.
    fn link_scale(&self, i: usize, k: usize) -> Real {
        self.r_obj + self.fingers[i].link_length(k)
    }

    /// Signed clearance of link `k` of finger `i` at the angles `q` (of a solid's overlap only
    /// its sign unless `depth`).
    fn clear_of(&self, q: &[Vec<Real>], i: usize, k: usize, depth: bool) -> Checked<Real> {
        let f = &self.fingers[i];
        match f.link_shape(k) {
            LinkShape::Capsule { radius } => {
                Ctx::new(self.obj, *radius).clearance(&f.link_pose(&q[i], k, q[i][k]).1)
            }
            LinkShape::Solid(s) if depth => crate::geometry::queries::solid::clearance(
                s,
                &f.link_motion(&q[i], k, q[i][k]),
                self.obj,
                self.link_scale(i, k),
            ),
            LinkShape::Solid(s) => crate::geometry::queries::solid::clearance_sign(
                s,
                &f.link_motion(&q[i], k, q[i][k]),
                self.obj,
                self.link_scale(i, k),
            ),
            LinkShape::None => Ok(Real::INFINITY),
        }
    }
}

/// One actuator while it closes: the links it moves and how fast, and what its clearance
/// evaluations reuse.
struct Actuation<'a> {
    hold: &'a Hold<'a>,
    drives: &'a [Drive],
    /// The links this actuator moves that count: (finger, link).
    moved: Vec<(usize, usize)>,
    /// A bound on how fast any point of a moved link moves per unit actuator angle.
    speed: Real,
    moved_scale: Vec<Real>,
    /// Each moved link's weight: its clearance times it is `speed` times its time to contact.
    weight: Vec<Real>,
    /// Per finger, its first driven joint (the joints before it do not move).
    first: Vec<usize>,
    /// Per finger, the product of the motions before its first driven joint.
    prefix: Vec<Isometry3>,
    /// Against a ball every link's clearance is its exact signed distance (module docs of
    /// [`Actuation::clearance`]).
    lipschitz: bool,
    /// A ball's radius.
    ball: Option<Real>,
    /// A ball's centre in each finger's frame before its first driven joint.
    centre_base: Vec<Point3>,
}

/// The links `drives` move that count: those of its joints, and with `tip` every link distal to
/// them.
fn moved_links(fingers: &[Finger], drives: &[Drive], tip: bool) -> Vec<(usize, usize)> {
    let mut moved: Vec<(usize, usize)> = Vec::new();
    for d in drives {
        let end = if tip {
            fingers[d.finger].links()
        } else {
            d.joint + 1
        };
        for k in d.joint..end {
            if !moved.contains(&(d.finger, k)) {
                moved.push((d.finger, k));
            }
        }
    }
    moved
}

impl<'a> Actuation<'a> {
    fn new(hold: &'a Hold<'a>, drives: &'a [Drive], angles: &[Vec<Real>], tip: bool) -> Self {
        let fingers = hold.fingers;
        let reach = &hold.reach;
        let moved = moved_links(fingers, drives, tip);
        let speed: Real = drives
            .iter()
            .map(|d: &Drive| d.ratio.abs() * reach[d.finger][d.joint..].iter().sum::<Real>())
            .sum::<Real>()
            .max(Real::MIN_POSITIVE);
        let moved_scale: Vec<Real> = moved.iter().map(|&(i, k)| hold.link_scale(i, k)).collect();
        // Each moved link's own speed bound (the drives of its finger up to it), and the weight
        // that turns its clearance into `speed` times its time to contact: the closing's
        // clearance is the smallest weighted one, so that a conservative step of that over
        // `speed` is each link's own, and its sign (the touch) is the links' smallest's.
        let weight: Vec<Real> = moved
            .iter()
            .map(|&(i, k)| {
                let own: Real = drives
                    .iter()
                    .filter(|d| d.finger == i && d.joint <= k)
                    .map(|d| d.ratio.abs() * reach[i][d.joint..=k].iter().sum::<Real>())
                    .sum();
                speed / own.clamp(Real::MIN_POSITIVE, speed)
            })
            .collect();
        let first: Vec<usize> = (0..fingers.len())
            .map(|i| {
                drives
                    .iter()
                    .filter(|d| d.finger == i)
                    .map(|d| d.joint)
                    .min()
                    .unwrap_or(0)
            })
            .collect();
        let prefix: Vec<Isometry3> = fingers
            .iter()
            .zip(angles)
            .zip(&first)
            .map(|((f, q), &j0)| f.chain_prefix(q, j0))
            .collect();
        let ball = match hold.obj.shape.collider() {
            Collider::Ball(b) => Some(b.radius),
            _ => None,
        };
        let c_world = Point3::from(hold.obj.pose.translation.vector);
        let centre_base = prefix
            .iter()
            .map(|t| t.inverse_transform_point(&c_world))
            .collect();
        Self {
            hold,
            drives,
            moved,
            speed,
            moved_scale,
            weight,
            first,
            prefix,
            lipschitz: ball.is_some(),
            ball,
            centre_base,
        }
    }

    /// The evaluations' storage at the angles before this actuator closes. (Against a ball the
    /// motions are needed only when a centre lies inside a mesh part: then they are built
    /// whole.)
    fn scratch(&self, angles: &[Vec<Real>]) -> Scratch {
        let fingers = self.hold.fingers;
        let motions = fingers
            .iter()
            .zip(angles)
            .map(|(f, q)| {
                let mut m = Vec::new();
                if self.ball.is_none() {
                    f.link_motions_into(q, &mut m);
                }
                m
            })
            .collect();
        Scratch {
            centre: fingers
                .iter()
                .map(|f| vec![Point3::origin(); f.links()])
                .collect(),
            q: angles.to_vec(),
            motions,
            fresh: vec![false; fingers.len()],
            last: vec![None; self.moved.len()],
            order: Vec::with_capacity(self.moved.len()),
        }
    }

    /// Sets the driven joints of `q` for actuator angle `th`.
    fn set(&self, q: &mut [Vec<Real>], th: Real) {
        for d in self.drives {
            let v = d.ratio * th + d.offset;
            q[d.finger][d.joint] = match self
                .hold
                .clamped
                .iter()
                .find(|c| (c.0, c.1) == (d.finger, d.joint))
            {
                Some(&(_, _, (lo, hi))) => v.clamp(lo, hi),
                None => v,
            };
        }
    }

    /// The smallest clearance of the moved links at actuator angle `th` (`weighted`: each
    /// times its link's weight). Against a ball no link point moves faster than `speed` per
    /// unit angle, so a link whose last clearance, less that speed times the angle since,
    /// still exceeds the smallest found cannot be the smallest, and is not evaluated (the
    /// minimum is the same, bit for bit).
    fn clearance(&self, sc: &mut Scratch, th: Real, depth: bool, weighted: bool) -> Checked<Real> {
        let w = |m: usize| if weighted { self.weight[m] } else { 1.0 };
        self.set(&mut sc.q, th);
        sc.fresh.fill(false);
        sc.order.clear();
        for (m, last) in sc.last.iter().enumerate() {
            let lb = match last {
                Some((t0, c0)) if self.lipschitz => {
                    (c0 - self.speed / self.weight[m] * (th - t0).abs()) * w(m)
                }
                _ => Real::NEG_INFINITY,
            };
            sc.order.push((lb, m));
        }
        sc.order.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut best = Real::INFINITY;
        for o in 0..sc.order.len() {
            let (lb, m) = sc.order[o];
            if lb > best {
                break;
            }
            // Against a ball the same angle gives the same clearance in either mode.
            let known = sc.last[m]
                .filter(|&(t0, _)| self.lipschitz && t0 == th)
                .map(|(_, c0)| c0);
            let c = match known {
                Some(c0) => c0,
                None => self.link_clearance(sc, m, depth)?,
            };
            sc.last[m] = Some((th, c));
            best = best.min(c * w(m));
        }
        Ok(best)
    }

    /// Moved link `m`'s clearance at the scratch's angles.
    fn link_clearance(&self, sc: &mut Scratch, m: usize, depth: bool) -> Checked<Real> {
        let fingers = self.hold.fingers;
        let (i, k) = self.moved[m];
        match fingers[i].link_shape(k) {
            LinkShape::Solid(s) if self.ball.is_some() => {
                self.ball_centres(sc, i);
                let radius = self.ball.unwrap_or(0.0);
                match crate::geometry::queries::solid::ball_clearance(s, &sc.centre[i][k], radius) {
                    Some(c) => crate::geometry::fault::check(c, "a solid link's clearance is NaN"),
                    None => {
                        fingers[i].link_motions_into(&sc.q[i], &mut sc.motions[i]);
                        crate::geometry::queries::solid::clearance(
                            s,
                            &sc.motions[i][k],
                            self.hold.obj,
                            self.moved_scale[m],
                        )
                    }
                }
            }
            LinkShape::Solid(s) => {
                if !sc.fresh[i] {
                    fingers[i].link_motions_from(&sc.q[i], self.first[i], self.prefix[i], &mut sc.motions[i]);
                    sc.fresh[i] = true;
                }
                let motion = &sc.motions[i][k];
                if depth {
                    crate::geometry::queries::solid::clearance(s, motion, self.hold.obj, self.moved_scale[m])
                } else {
                    crate::geometry::queries::solid::clearance_sign(
                        s,
                        motion,
                        self.hold.obj,
                        self.moved_scale[m],
                    )
                }
            }
            _ => self.hold.clear_of(&sc.q, i, k, depth),
        }
    }

    /// Against a ball: its centre turned back into each link's frame of finger `i`, joint by
    /// joint from the finger's first driven one (the ones before are fixed), once per angle.
    fn ball_centres(&self, sc: &mut Scratch, i: usize) {
        if sc.fresh[i] {
            return;
        }
        let f = &self.hold.fingers[i];
        let mut p = self.centre_base[i];
        for (j, (joint, &qj)) in f.joints().iter().zip(&sc.q[i]).enumerate().skip(self.first[i]) {
            p = joint.turn_point(&p, -qj);
            sc.centre[i][j] = p;
        }
        sc.fresh[i] = true;
    }

    /// The smallest floor of the closing's steps: the moved capsules' radii (a thousandth of a
    /// solid link's reach), at least `tol`.
    fn floor(&self, tol: Real) -> Real {
        self.moved
            .iter()
            .map(|&(i, k)| match self.hold.fingers[i].link_shape(k) {
                LinkShape::Capsule { radius } => *radius,
                LinkShape::Solid(_) | LinkShape::None => 1e-3 * self.hold.reach[i][k],
            })
            .fold(Real::INFINITY, Real::min)
            .max(tol)
    }
}

/// The next actuator to close: the first in the hand's order not yet closed whose every joint
/// before its joints (in their fingers) has closed.
fn next_actuator(acts: &[Actuator], done: &[bool], closed: &[Vec<bool>]) -> Option<usize> {
    let ready = |a: &Actuator| {
        a.drives().iter().all(|d| {
            (0..d.joint).all(|j| {
                closed[d.finger][j] || a.drives().iter().any(|e| e.finger == d.finger && e.joint == j)
            })
        })
    };
    (0..acts.len()).find(|&a| !done[a] && ready(&acts[a]))
}

/// Closes actuator `a` from the posture `angles` (its own joints still at their lower limits),
/// setting its joints; the link context of its leader for the caller's checks.
fn close_actuator<'h>(
    hold: &'h Hold<'h>,
    a: &'h Actuator,
    angles: &mut [Vec<Real>],
    tip: bool,
    range: (Real, Real),
) -> Result<(LinkCtx<'h>, Vec<(usize, usize)>), Stop> {
    let lead = a.leader();
    let lf = &hold.fingers[lead.finger];
    let (lo, hi) = range;
    let act = Actuation::new(hold, a.drives(), angles, tip);
    let scratch = std::cell::RefCell::new(act.scratch(angles));
    let scale = act.moved_scale.iter().copied().fold(0.0, Real::max);
    let link = LinkCtx {
        finger: lf,
        index: lead.finger,
        k: lead.joint,
        limits: (lo, hi),
        len: act.speed,
        scale,
        tip,
    };
    let tol = LENGTH_TOL * scale;
    if act.clearance(&mut scratch.borrow_mut(), lo, true, false)? < -tol {
        return Err(link.penetrates());
    }
    let clear = |th: Real| act.clearance(&mut scratch.borrow_mut(), th, false, true);
    let theta = if lo == hi {
        lo
    } else {
        closing_angle(&link, &clear, act.floor(tol))?
    };
    act.set(angles, theta);
    Ok((link, act.moved))
}

/// Every joint `drives` set within its limits, or the first that is not.
fn check_limits(fingers: &[Finger], drives: &[Drive], angles: &[Vec<Real>]) -> Result<(), OutsideReason> {
    for d in drives {
        let (dlo, dhi) = fingers[d.finger].limits()[d.joint];
        let q = angles[d.finger][d.joint];
        if q < dlo - ANGLE_TOL || q > dhi + ANGLE_TOL {
            return Err(OutsideReason::JointLimit {
                finger: d.finger,
                joint: d.joint,
            });
        }
    }
    Ok(())
}

/// The range actuator `a` closes over: its leader's limits, narrowed, for an actuator driving
/// one joint directly, by every tendon over that joint whose other joints have closed (the
/// joint's angles that keep the tendon within its range, given theirs). A closing of a
/// follower-free tendon's later joint thus starts where the tendon allows and stops, at the
/// latest, where it goes taut.
fn band_range(
    hand: &Hand,
    a: &Actuator,
    angles: &[Vec<Real>],
    closed: &[Vec<bool>],
) -> Result<(Real, Real), Stop> {
    let lead = a.leader();
    let (mut lo, mut hi) = hand.fingers()[lead.finger].limits()[lead.joint];
    if a.drives() != [Drive::direct(lead.finger, lead.joint)] || lo == hi {
        return Ok((lo, hi));
    }
    for t in hand.tendons().iter().filter(|t| t.finger() == lead.finger) {
        let Some(me) = t.terms().iter().find(|u| u.joint == lead.joint) else {
            continue;
        };
        let others = t.terms().iter().filter(|u| u.joint != lead.joint);
        if !others.clone().all(|u| closed[lead.finger][u.joint]) {
            continue;
        }
        let rest: Real = others.map(|u| u.coef * angles[lead.finger][u.joint]).sum();
        let (tlo, thi) = t.range();
        let (x, y) = ((tlo - rest) / me.coef, (thi - rest) / me.coef);
        lo = lo.max(x.min(y));
        hi = hi.min(x.max(y));
    }
    if lo > hi {
        return Err(Stop::Outside(OutsideReason::JointLimit {
            finger: lead.finger,
            joint: lead.joint,
        }));
    }
    Ok((lo, hi))
}

/// The actuators a closing turns: the hand's, with each tendon follower's own (passive)
/// actuator folded into the actuator of the joint its tendon ties it to, on the tie's line
/// ([`crate::kinematics::Tendon::taut_follower`]); and the tied joints with their limits.
fn closing_actuators(hand: &Hand) -> (Vec<Actuator>, Vec<Tied>) {
    let mut acts = hand.actuators();
    let mut clamped = Vec::new();
    for t in hand.tendons() {
        let Some((fj, lj, ratio, offset)) = t.taut_follower() else {
            continue;
        };
        let f = t.finger();
        let Some(own) = acts.iter().position(|a| a.drives() == [Drive::direct(f, fj)]) else {
            continue;
        };
        let Some(lead) = acts
            .iter()
            .position(|a| a.drives().iter().any(|d| (d.finger, d.joint) == (f, lj)))
        else {
            continue;
        };
        let dl = *acts[lead]
            .drives()
            .iter()
            .find(|d| (d.finger, d.joint) == (f, lj))
            .expect("found above");
        let mut drives = acts[lead].drives().to_vec();
        drives.push(Drive {
            finger: f,
            joint: fj,
            ratio: ratio * dl.ratio,
            offset: ratio * dl.offset + offset,
        });
        // Ratios and offsets within MAX_RATIO (a tie past it stays the passive actuator).
        let Ok(a) = Actuator::try_new(drives) else {
            continue;
        };
        acts[lead] = a;
        acts.remove(own);
        clamped.push((f, fj, hand.fingers()[f].limits()[fj]));
    }
    // A tendon between two driven neighbours: the later joint rides on the tendon's line
    // while the earlier one closes (clamped to its limits: the tendon slack there), then
    // closes on its own within the band ([`band_range`]).
    for t in hand
        .tendons()
        .iter()
        .filter(|t| t.follower().is_none() && t.terms().len() == 2)
    {
        let f = t.finger();
        let late = usize::from(t.terms()[1].joint > t.terms()[0].joint);
        let (lj, ej) = (t.terms()[late].joint, t.terms()[1 - late].joint);
        if lj != ej + 1 || clamped.iter().any(|c| (c.0, c.1) == (f, lj)) {
            continue;
        }
        let Some((_, _, ratio, offset)) = t.tie(late) else {
            continue;
        };
        let direct = |j: usize| acts.iter().position(|a| a.drives() == [Drive::direct(f, j)]);
        let (Some(early), Some(_)) = (direct(ej), direct(lj)) else {
            continue;
        };
        let Ok(a) = Actuator::try_new(vec![
            Drive::direct(f, ej),
            Drive {
                finger: f,
                joint: lj,
                ratio,
                offset,
            },
        ]) else {
            continue;
        };
        acts[early] = a;
        clamped.push((f, lj, hand.fingers()[f].limits()[lj]));
    }
    (acts, clamped)
}

/// The closing rule of a coupled hand, and of any hand with the tip option: actuators close
/// one at a time, each as one joint. An actuator may close once every joint before its joints
/// (in their fingers) has closed; the first such actuator in the hand's order goes next. It
/// turns from its leader's lower limit, its joints following (`q_j = ratio_j q + offset_j`),
/// until a link it moves touches, and then stops (the coupling is rigid). Without the tip
/// option the links it moves are those of its own joints (the paper's rule: links beyond are
/// not considered) and one of them must touch; with it, every link distal to its joints counts
/// (a real finger closes until any part of it, often the tip, touches), touches at link ends
/// count, and a link that touches nothing stays free. A held actuator (its leader's limits
/// coincide) is placed, not closed. Contacts are collected at the final posture, on every link
/// within [`crate::geometry::closing::MULTI_CONTACT_TOL`] of touching; the joints are set afterwards
/// ([`crate::geometry::closing::poses_of`]).
pub(crate) fn close_coupled(
    hand: &Hand,
    obj: &Object,
    tip: bool,
    posture: &mut crate::grasp::Posture,
) -> Result<(), Stop> {
    let fingers = hand.fingers();
    if !hand.is_rigid() {
        return Err(Stop::Outside(OutsideReason::NoClosingRule));
    }
    let (acts, clamped) = closing_actuators(hand);
    let hold = Hold {
        fingers,
        obj,
        reach: fingers
            .iter()
            .map(|f| (0..f.links()).map(|k| f.link_reach(k)).collect())
            .collect(),
        r_obj: obj.shape.bounding_radius(),
        clamped,
    };
    let link_clear = |q: &[Vec<Real>], i: usize, k: usize| hold.clear_of(q, i, k, true);
    let mut angles: Vec<Vec<Real>> = fingers
        .iter()
        .map(|f| f.limits().iter().map(|l| l.0).collect())
        .collect();
    let mut closed: Vec<Vec<bool>> = fingers.iter().map(|f| vec![false; f.links()]).collect();
    let mut done = vec![false; acts.len()];
    for _ in 0..acts.len() {
        let ai = next_actuator(&acts, &done, &closed).ok_or(OutsideReason::NoClosingRule)?;
        done[ai] = true;
        let a = &acts[ai];
        let range = band_range(hand, a, &angles, &closed)?;
        let (link, moved) = close_actuator(&hold, a, &mut angles, tip, range)?;
        check_limits(fingers, a.drives(), &angles)?;
        for d in a.drives() {
            closed[d.finger][d.joint] = true;
        }
        // The paper's rule: a link of the actuator's own joints touches, not at its end.
        if !tip && link.limits.0 != link.limits.1 {
            let touching = link_contacts(fingers, &angles, obj, &moved, false, &link_clear, &hold.reach)?;
            if touching.iter().all(Vec::is_empty) {
                return Err(link.cannot_reach());
            }
        }
    }
    let all: Vec<(usize, usize)> = fingers
        .iter()
        .enumerate()
        .flat_map(|(i, f)| (0..f.links()).map(move |k| (i, k)))
        .collect();
    let contacts = link_contacts(fingers, &angles, obj, &all, tip, &link_clear, &hold.reach)?;
    posture.angles = angles;
    posture.contacts = contacts;
    Ok(())
}
