//! Derivatives of Theorem 1's values with respect to the object pose and the joint angles at
//! given angles ([`crate::geometry::posture_at`]): the links stay (or turn about one joint),
//! the contacts slide on both surfaces.
//!
//! The envelope theorem at the optimum of `h(d) = max d . u` over Phi: with each contact's
//! optimal force `f_c` and the torque rows' gradient `g = d h / d tau`, a first-order change
//! of the contact geometry changes `h` by
//!
//! `dh = sum_c [ d_f . df_c + d_m . ((p_c - p_G) x df_c + (dp_c - dp_G) x f_c) - sum_j g_j dT_cj ]`
//!
//! where `T_cj = a_j . ((p_c - o_j) x f_c)` is the torque row's entry (joints `j` up to the
//! contact's link; for a coupled hand, summed over each actuator's drives by their ratios) and
//! `df_c` is the turn of the contact's cone: the pyramid's edges are built on the normal and the
//! tangent basis `t1 = e x n / |e x n|`, `t2 = n x t1` ([`crate::friction`]), so at fixed edge
//! weights `df_c = (f_c . n) dn + (f_c . t1) dt1 + (f_c . t2) dt2`.
//!
//! The contact geometry: the capsule's segment point `q` whose nearest surface point is the
//! contact, the distance function's Hessian `H` and the nearest-point map's derivative there
//! from the surface's principal curvatures ([`crate::geometry::Shape`]'s sphere and solids of
//! revolution); `q` moves with its link and slides along the segment so that `u . N` stays 0
//! (docs/method.md, "Derivatives for optimizing planners"). On the palm plane a sphere's
//! contact moves with its centre.
//!
//! Flagged (`differentiable: false`, one element of the generalized gradient): the flags of
//! [`super::torque_gradients`] (a tie between orientations, a degenerate optimum), a nearest
//! point within `1e-9` of the segment's length from its end (the contact leaves the side for
//! the cap), and a finger contact's normal where the tangent basis switches its reference axis
//! (two of `|n|`'s components within `1e-9`; the palm plane's normal does not move).
//!
//! Today: spheres and solids of revolution against capsule links (the paper's hand and every
//! capsule hand), a sphere on the palm plane, both cone pyramids, coupled hands, limit
//! reactions and torque boxes (their columns do not move). Hulls, meshes, rims, function
//! profiles, solid links and palm geometry are refused ([`Error::OutOfRange`] naming what), as
//! are exact cones.

use super::{pick, with_optima, NoGradient, Optima, TorqueGradient};
use crate::error::{Error, Result, Subject};
use crate::geometry::Object;
use crate::grasp::GraspState;
use crate::kinematics::{Hand, LinkShape};
use crate::math::{Point3, Real, UnitVector3, Vector3, Wrench};
type Matrix3 = nalgebra::Matrix3<Real>;
use crate::wrench::Phi;

/// One of Theorem 1's values with its derivatives with respect to the object pose and the
/// joint angles (module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct GeometryGradient {
    /// The value (N): `{f_e^min}^min` or `{f_e^max}^max`.
    pub value: Real,
    /// `d value / d (x, y, z)` (N/m) of the object's position, then `d value / d delta` (N/rad)
    /// of a rotation vector `delta` at the current pose, `R = exp([delta]_x) R0`: a turn about
    /// the hand-frame axes through the object's origin.
    pub pose: [Real; 6],
    /// `d value / d q_ij` (N/rad), per finger per joint, every other angle held. For a coupled
    /// hand, an actuator's angle derivative is `sum_j ratio_j` of its joints'.
    pub angles: Vec<Vec<Real>>,
    /// Whether these are derivatives (module docs: where they are not, one element of the
    /// generalized gradient).
    pub differentiable: bool,
}

/// How far from a segment's end, or from a tie of the normal's components, a point or normal
/// must be to be differentiable.
const EDGE_EPS: Real = 1e-9;

/// How far (relative to the object's bounding radius) a state's contact may be from lying on
/// the normal line of its link's segment point to be taken as that link's contact here.
const MATCH_REL: Real = 1e-6;

/// A first-order motion: of the object (`t + w x (x - origin)`), or of some links, a rigid
/// velocity field (`omega`, `origin`: `v(x) = omega x (x - origin)`) from joint `first` of
/// finger `finger` on.
struct Motion {
    object: Option<(Vector3, Vector3)>,
    links: Option<(usize, usize, Vector3, Point3)>,
}

impl Motion {
    /// The velocity of point `x` on link `link` of finger `finger` (zero off the moving links).
    fn v(&self, finger: usize, link: usize, x: &Point3) -> Vector3 {
        match self.links {
            Some((f, first, w, o)) if f == finger && link >= first => w.cross(&(x - o)),
            _ => Vector3::zeros(),
        }
    }

    /// The angular velocity of link `link` of finger `finger`.
    fn w_link(&self, finger: usize, link: usize) -> Vector3 {
        match self.links {
            Some((f, first, w, _)) if f == finger && link >= first => w,
            _ => Vector3::zeros(),
        }
    }

    /// The velocity of the object's point `x` (its origin at `origin`).
    fn vo(&self, x: &Point3, origin: &Point3) -> Vector3 {
        self.object
            .map_or_else(Vector3::zeros, |(t, w)| t + w.cross(&(x - origin)))
    }

    /// The object's angular velocity.
    fn wo(&self) -> Vector3 {
        self.object.map_or_else(Vector3::zeros, |(_, w)| w)
    }
}

/// One contact's geometry: the link's segment point `q` whose nearest surface point is the
/// contact, and the surface's second-order terms there.
struct Touch {
    /// The segment point.
    q: Point3,
    /// Unit axis of the segment.
    u: Vector3,
    /// Whether `q` is inside the segment (else at an end).
    inside: bool,
    /// The object's outward normal at the contact.
    n_out: Vector3,
    /// `d n_out / d q` (the distance function's Hessian at `q`).
    h: Matrix3,
    /// `d p / d q` (the nearest-point map's derivative at `q`).
    dpi: Matrix3,
    /// `u . h u`: how the distance curves along the segment.
    uhu: Real,
}

/// `{f_e^min}^min` and `{f_e^max}^max` over the orientations (`states[k]`, `phis[k]`) of the
/// object `object` held by `hand` at `angles`, with their derivatives with respect to the
/// object pose and the joint angles (module docs).
///
/// # Errors
/// No Phis, `states` and `phis` of different lengths, an exact-cone Phi,
/// [`Error::OutOfRange`] for what is not differentiated yet (a hull or mesh, a contact on a rim
/// or on a link that is not a capsule, a function profile, a palm-geometry hand, a palm contact
/// of another shape than a sphere, explicit generators), and [`Error::DimensionMismatch`] when
/// a state's contact does not lie on the normal line of its link's segment point at these
/// angles (within `1e-6` of the object's bounding radius).
pub fn geometry_gradients(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    states: &[GraspState],
    phis: &[Phi],
    e: &UnitVector3,
) -> Result<std::result::Result<(GeometryGradient, GeometryGradient), NoGradient>> {
    supported(hand, object)?;
    with_optima(states, phis, e, |o| o.geometry(hand, object, angles, states))
}

impl Optima {
    /// The two values with their pose and angle derivatives at given angles
    /// ([`geometry_gradients`]), `states[k]` the grasp state of orientation `k`'s Phi.
    ///
    /// # Errors
    /// As [`geometry_gradients`].
    pub fn geometry(
        &self,
        hand: &Hand,
        object: &Object,
        angles: &[Vec<Real>],
        states: &[GraspState],
    ) -> Result<(GeometryGradient, GeometryGradient)> {
        self.one_state_each(states)?;
        supported(hand, object)?;
        let scale = object.shape().bounding_radius();
        let fingers = hand.fingers();
        if angles.len() != fingers.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("joint angles (fingers)"),
                expected: fingers.len(),
                got: angles.len(),
            });
        }
        let poses = fingers
            .iter()
            .zip(angles)
            .map(|(f, q)| f.pose(q))
            .collect::<Result<Vec<_>>>()?;
        let origin = Point3::from(object.pose().translation.vector);
        // The parameters: the six of the pose, then every joint, finger by finger.
        let mut motions: Vec<Motion> = Vec::new();
        for m in 0..6 {
            motions.push(Motion {
                object: Some(unit_pose(m)),
                links: None,
            });
        }
        for (i, p) in poses.iter().enumerate() {
            for (j, jt) in p.joints.iter().enumerate() {
                motions.push(Motion {
                    object: None,
                    links: Some((i, j, jt.axis().into_inner(), jt.origin())),
                });
            }
        }
        let mut lows = Vec::with_capacity(self.at.len());
        let mut highs = Vec::with_capacity(self.at.len());
        for (state, pair) in states.iter().zip(&self.at) {
            // Each contact's closed form, checked against the state's.
            let mut touches: Vec<Vec<Touch>> = Vec::with_capacity(state.fingers.len());
            let mut smooth = true;
            if state.fingers.len() != fingers.len() {
                return Err(Error::DimensionMismatch {
                    what: Subject::Named("grasp state fingers"),
                    expected: fingers.len(),
                    got: state.fingers.len(),
                });
            }
            for (i, fs) in state.fingers.iter().enumerate() {
                let mut row = Vec::with_capacity(fs.contacts.len());
                for ct in &fs.contacts {
                    if ct.generators.is_some() {
                        return Err(refuse("contacts with explicit generators"));
                    }
                    if !matches!(fingers[i].link_shape(ct.link), LinkShape::Capsule { .. }) {
                        return Err(refuse("contacts on links other than capsules"));
                    }
                    let seg = poses[i].links.get(ct.link).ok_or(Error::DimensionMismatch {
                        what: Subject::Named("contact link"),
                        expected: poses[i].links.len(),
                        got: ct.link + 1,
                    })?;
                    let (tc, ok) = touch(object, seg, ct, scale)
                        .ok_or_else(|| refuse("contacts where the surface gives no curvature (a rim, a hull or mesh, a function profile, a focal point)"))??;
                    smooth &= ok;
                    row.push(tc);
                }
                touches.push(row);
            }
            for pc in &state.palm {
                if pc.generators.is_some() {
                    return Err(refuse("palm contacts with explicit generators"));
                }
                // The palm plane's normal does not move: its basis cannot switch. Its contact
                // point moves with the sphere's centre; other shapes roll on it.
                if object.shape().sphere_radius().is_none() {
                    return Err(refuse("palm contacts of objects other than spheres"));
                }
            }
            let p_g = state.center_of_gravity;
            for ((sign, out), (value, scale, d, g)) in
                [(-1.0, &mut lows), (1.0, &mut highs)].into_iter().zip(pair)
            {
                let d6 = self.e6 * sign;
                let grad: Vec<Real> = motions
                    .iter()
                    .map(|motion| {
                        // p_G moves with the object; a joint's motion leaves it.
                        let dp_g = motion.vo(&p_g, &origin);
                        let centre = object.pose() * Point3::origin();
                        let palm = motion.vo(&centre, &origin);
                        sign * rate(state, d, g, &d6, &touches, motion, dp_g, palm, &origin)
                    })
                    .collect();
                out.push((sign * value, *scale, grad, d.degenerate || !smooth));
            }
        }
        let shaped = |t: TorqueGradient| {
            let mut pose = [0.0; 6];
            pose.copy_from_slice(&t.torques[..6]);
            let mut at = 6;
            let angles = poses
                .iter()
                .map(|p| {
                    let row = t.torques[at..at + p.joints.len()].to_vec();
                    at += p.joints.len();
                    row
                })
                .collect();
            GeometryGradient {
                value: t.value,
                pose,
                angles,
                differentiable: t.differentiable,
            }
        };
        Ok((
            shaped(pick(&lows, |a, b| a < b)),
            shaped(pick(&highs, |a, b| a > b)),
        ))
    }
}

/// What [`geometry_gradients`] refuses: the reason as an [`Error::OutOfRange`] naming `what`.
fn refuse(what: &'static str) -> Error {
    Error::OutOfRange {
        what: Subject::Named(what),
        value: 0.0,
        range: "spheres and solids of revolution against capsule links (and a sphere on the palm plane): sensitivity::geometry",
    }
}

/// Refuses an object or hand the closed forms do not cover, before any solve.
fn supported(hand: &Hand, object: &Object) -> Result<()> {
    if !object.shape().is_analytic() {
        return Err(refuse("object shape for geometry gradients"));
    }
    if hand.palm_solid().is_some() {
        return Err(refuse("palm geometry for geometry gradients"));
    }
    Ok(())
}

/// The unit translation and rotation of pose parameter `m` (`0..3` position, `3..6` rotation).
fn unit_pose(m: usize) -> (Vector3, Vector3) {
    let mut t = Vector3::zeros();
    let mut w = Vector3::zeros();
    if m < 3 {
        t[m] = 1.0;
    } else {
        w[m - 3] = 1.0;
    }
    (t, w)
}

/// Whether the tangent basis' reference axis is about to switch at `n` (two of its components'
/// magnitudes tie for the least).
fn basis_tie(n: &UnitVector3) -> bool {
    let mut a = [n.x.abs(), n.y.abs(), n.z.abs()];
    a.sort_by(Real::total_cmp);
    a[1] - a[0] <= EDGE_EPS
}

/// The tangent basis of [`crate::friction`] at `n` and its rate under `dn`.
fn basis_rate(n: &Vector3, dn: &Vector3) -> (Vector3, Vector3, Vector3, Vector3) {
    let a = n.abs();
    let idx = if a.x <= a.y && a.x <= a.z {
        0
    } else if a.y <= a.z {
        1
    } else {
        2
    };
    let ex = Vector3::ith(idx, 1.0);
    let raw = ex.cross(n);
    let len = raw.norm();
    let t1 = raw / len;
    let draw = ex.cross(dn);
    let dt1 = (draw - t1 * t1.dot(&draw)) / len;
    let t2 = n.cross(&t1);
    let dt2 = dn.cross(&t1) + n.cross(&dt1);
    (t1, dt1, t2, dt2)
}

/// Contact `ct` of a capsule link's segment `seg` on `object` as a [`Touch`], with whether it
/// is smooth there (not within `EDGE_EPS` of the segment's end, not a line contact, no basis
/// switch); `None` where the surface gives no curvature; an error when the contact does not lie
/// on the normal line of a segment point (not this link's contact at these angles).
fn touch(
    object: &Object,
    seg: &crate::kinematics::Segment,
    ct: &crate::grasp::Contact,
    scale: Real,
) -> Option<Result<(Touch, bool)>> {
    let n_out = -ct.normal.into_inner();
    let p = ct.point;
    let rot = object.pose().rotation;
    let local = object.pose().inverse_transform_point(&p);
    let (kappa, dirs, mut smooth) = object
        .shape()
        .principal_curvatures(&local, &(rot.inverse() * n_out))?;
    let ab = seg.b - seg.a;
    let len2 = ab.norm_squared();
    let along = if len2 > 0.0 {
        (p - seg.a).dot(&ab) / len2
    } else {
        0.0
    };
    let t = along.clamp(0.0, 1.0);
    let inside = len2 > 0.0 && along > 0.0 && along < 1.0;
    smooth &= !(len2 > 0.0 && (along.abs() <= EDGE_EPS || (along - 1.0).abs() <= EDGE_EPS));
    smooth &= !basis_tie(&ct.normal);
    let q = seg.a + ab * t;
    let dist = (q - p).dot(&n_out);
    if ((q - p) - n_out * dist).norm() > MATCH_REL * scale {
        return Some(Err(Error::DimensionMismatch {
            what: Subject::Named("contacts of the grasp state on their links' normal lines at these angles"),
            expected: 0,
            got: 1,
        }));
    }
    let (mut h, mut dpi) = (Matrix3::zeros(), Matrix3::zeros());
    for (k, e) in kappa.iter().zip(&dirs) {
        let denom = 1.0 + dist * k;
        if denom.is_nan() || denom <= 1e-9 {
            return None;
        }
        let e = rot * e;
        h += e * e.transpose() * (k / denom);
        dpi += e * e.transpose() * (1.0 / denom);
    }
    let u = if len2 > 0.0 {
        ab / len2.sqrt()
    } else {
        Vector3::zeros()
    };
    let uhu = u.dot(&(h * u));
    // A segment lying along a straight line of the surface (a generatrix, a flat cap): a line
    // contact, whose point along the segment is not determined.
    let kmax = kappa.iter().fold(0.0, |m: Real, k| m.max(k.abs()));
    if inside && uhu.abs() <= 1e-9 * (kmax + 1.0 / scale) {
        smooth = false;
    }
    Some(Ok((
        Touch {
            q,
            u,
            inside,
            n_out,
            h,
            dpi,
            uhu: if smooth || uhu.abs() > 1e-9 * (kmax + 1.0 / scale) {
                uhu
            } else {
                0.0
            },
        },
        smooth,
    )))
}

/// `dh` under one motion (module docs).
#[allow(clippy::too_many_arguments)]
fn rate(
    state: &GraspState,
    d: &crate::wrench::SupportDetail,
    g: &[Vec<Real>],
    d6: &Wrench,
    touches: &[Vec<Touch>],
    motion: &Motion,
    dp_g: Vector3,
    palm: Vector3,
    origin: &Point3,
) -> Real {
    let df_dir = d6.fixed_rows::<3>(0).into_owned();
    let dm_dir = d6.fixed_rows::<3>(3).into_owned();
    let p_g = state.center_of_gravity;
    let wo = motion.wo();
    // The cone's turn at fixed edge weights.
    let turn = |f: &Vector3, n: &Vector3, dn: &Vector3| {
        let (t1, dt1, t2, dt2) = basis_rate(n, dn);
        dn * f.dot(n) + dt1 * f.dot(&t1) + dt2 * f.dot(&t2)
    };
    let mut dh = 0.0;
    for (fi, ((fs, forces), row)) in state
        .fingers
        .iter()
        .zip(&d.contact_forces)
        .zip(touches)
        .enumerate()
    {
        for ((ct, f), tc) in fs.contacts.iter().zip(forces).zip(row) {
            let n = ct.normal.into_inner();
            // The segment point's motion relative to the object, at fixed segment parameter,
            // then along the segment as the nearest point slides (u . n_out stays 0).
            let fixed = motion.v(fi, ct.link, &tc.q) - motion.vo(&tc.q, origin);
            let dq = if tc.inside && tc.uhu != 0.0 {
                let du = motion.w_link(fi, ct.link).cross(&tc.u);
                let dn_fixed = wo.cross(&tc.n_out) + tc.h * fixed;
                fixed - tc.u * ((du.dot(&tc.n_out) + tc.u.dot(&dn_fixed)) / tc.uhu)
            } else {
                fixed
            };
            let dn = -(wo.cross(&tc.n_out) + tc.h * dq);
            let dp = motion.vo(&ct.point, origin) + tc.dpi * dq;
            let df = turn(f, &n, &dn);
            let r = ct.point - p_g;
            dh += df_dir.dot(&df) + dm_dir.dot(&(r.cross(&df) + (dp - dp_g).cross(f)));
            // The torque rows: T_j = a_j . ((p - o_j) x f) for the joints up to the link.
            let row_rate = |j: usize| {
                let jt = &fs.joints[j];
                let (o, a) = (jt.origin(), jt.axis().into_inner());
                let (do_, da) = match motion.links {
                    Some((mf, first, w, wo)) if mf == fi && j > first => (w.cross(&(o - wo)), w.cross(&a)),
                    _ => (Vector3::zeros(), Vector3::zeros()),
                };
                da.dot(&(ct.point - o).cross(f))
                    + a.dot(&(dp - do_).cross(f))
                    + a.dot(&(ct.point - o).cross(&df))
            };
            if state.actuators.is_empty() {
                for j in 0..=ct.link.min(fs.joints.len().saturating_sub(1)) {
                    dh -= g.get(fi).and_then(|r| r.get(j)).copied().unwrap_or(0.0) * row_rate(j);
                }
            } else {
                for (a, ga) in state.actuators.iter().zip(&g[0]) {
                    for dr in a
                        .drives
                        .iter()
                        .filter(|dr| dr.finger == fi && dr.joint <= ct.link)
                    {
                        dh -= ga * dr.ratio * row_rate(dr.joint);
                    }
                }
            }
        }
    }
    for f in &d.palm_forces {
        // The palm plane stays: dn = 0; the sphere's lowest point moves with its centre.
        dh += dm_dir.dot(&(palm - dp_g).cross(f));
    }
    dh
}

/// One of Theorem 1's values with its derivative with respect to the object pose through the
/// closing: the joint angles follow the object by the closing rule.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosingGradient {
    /// The value (N): `{f_e^min}^min` or `{f_e^max}^max`.
    pub value: Real,
    /// `d value / d (x, y, z)` (N/m) of the object's position, then `d value / d delta` (N/rad)
    /// of a rotation vector at the current pose (as [`GeometryGradient::pose`]), the angles
    /// closing onto the moved object.
    pub pose: [Real; 6],
    /// Whether these are derivatives ([`geometry_gradients`]' flags, and a closing whose
    /// touching conditions are singular or whose angles sit on a limit).
    pub differentiable: bool,
}

/// `{f_e^min}^min` and `{f_e^max}^max` with their derivatives with respect to the object pose
/// through the paper's closing rule ([`crate::geometry::envelop`] without tip contacts): each
/// link `k` touches the object, `D_k = dist(q_k, S) - r_k = 0` with `q_k` its segment's point
/// nearest the surface, so by implicit differentiation `A dq = b` finger by finger, with
/// `A_km = n_k . (a_m x (q_k - o_m))` (lower triangular: link `k` moves with joints `0..=k`)
/// and `b_k = n_k . (t + w x (q_k - origin))` for the object's motion `(t, w)`. The total derivative is the partial at given angles plus
/// the angles' share, `d h / d q . dq / dc`. `angles` are the closing's (its posture's).
///
/// # Errors
/// As [`geometry_gradients`], and [`Error::OutOfRange`] for a coupled hand or held
/// actuators (their closing is not differentiated yet) and for a finger whose links do not
/// each touch once (not a posture of the paper's rule).
pub fn closing_gradients(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    states: &[GraspState],
    phis: &[Phi],
    e: &UnitVector3,
) -> Result<std::result::Result<(ClosingGradient, ClosingGradient), NoGradient>> {
    with_optima(states, phis, e, |o| o.closing(hand, object, angles, states))
}

impl Optima {
    /// The two values with their pose derivatives through the closing
    /// ([`closing_gradients`]).
    ///
    /// # Errors
    /// As [`closing_gradients`].
    pub fn closing(
        &self,
        hand: &Hand,
        object: &Object,
        angles: &[Vec<Real>],
        states: &[GraspState],
    ) -> Result<(ClosingGradient, ClosingGradient)> {
        let refuse = |what: &'static str| Error::OutOfRange {
            what: Subject::Named(what),
            value: 0.0,
            range: "an uncoupled hand closed by the paper's rule, each link touching once",
        };
        if hand.is_coupled() || hand.actuators().iter().any(|a| hand.is_held(a)) {
            return Err(refuse("coupled or held actuators in a closing derivative"));
        }
        let partial = self.geometry(hand, object, angles, states)?;
        let origin = Point3::from(object.pose().translation.vector);
        // d q / d pose per finger, joint by joint (6 columns), from the first state's contacts.
        let mut dq_dc: Vec<Vec<[Real; 6]>> = Vec::with_capacity(hand.fingers().len());
        let mut smooth = true;
        for (i, (f, q)) in hand.fingers().iter().zip(angles).enumerate() {
            let pose = f.pose(q)?;
            let n = f.links();
            let contacts = &states[0].fingers[i].contacts;
            if contacts.len() != n || (0..n).any(|k| contacts.iter().filter(|ct| ct.link == k).count() != 1) {
                return Err(refuse("fingers whose links do not each touch once"));
            }
            for (k, &qk) in q.iter().enumerate() {
                let (lo, hi) = f.limits()[k];
                smooth &= (qk - lo).abs() > EDGE_EPS && (hi - qk).abs() > EDGE_EPS;
            }
            // Rows k: A_km = n_k . (a_m x (q_k - o_m)) and the object's share
            // n_k . (t + w x (q_k - origin)) = [n_k, (q_k - origin) x n_k] . (t, w).
            let mut a = vec![vec![0.0; n]; n];
            let mut rhs: Vec<[Real; 6]> = Vec::with_capacity(n);
            let scale = object.shape().bounding_radius();
            for (k, (seg, ak)) in pose.links.iter().zip(a.iter_mut()).enumerate() {
                let ct = contacts.iter().find(|ct| ct.link == k).expect("counted once");
                let (tc, ok) = touch(object, seg, ct, scale)
                    .ok_or_else(|| refuse("contacts where the surface gives no curvature"))??;
                smooth &= ok;
                let nk = ct.normal.into_inner();
                for (m, row) in ak.iter_mut().enumerate().take(k + 1) {
                    let jt = &pose.joints[m];
                    *row = nk.dot(&jt.axis().cross(&(tc.q - jt.origin())));
                }
                let arm = (tc.q - origin).cross(&nk);
                rhs.push([nk.x, nk.y, nk.z, arm.x, arm.y, arm.z]);
            }
            // Forward substitution, all six columns at once.
            let mut rows: Vec<[Real; 6]> = Vec::with_capacity(n);
            for k in 0..n {
                let top = (0..=k).map(|m| a[k][m].abs()).fold(0.0, Real::max);
                if a[k][k] == 0.0 || !a[k][k].is_finite() {
                    return Err(Error::NumericalFailure {
                        place: format!(
                            "the closing derivative: finger {i} link {k}'s own joint does not move its touching point along the normal"
                        ),
                    });
                }
                if a[k][k].abs() <= 1e-9 * top.max(Real::MIN_POSITIVE) {
                    smooth = false;
                }
                let mut r = rhs[k];
                for (m, done) in rows.iter().enumerate() {
                    for (x, y) in r.iter_mut().zip(done) {
                        *x -= y * a[k][m];
                    }
                }
                rows.push(r.map(|x| x / a[k][k]));
            }
            dq_dc.push(rows);
        }
        let total = |g: &GeometryGradient| {
            let mut pose = g.pose;
            for (m, out) in pose.iter_mut().enumerate() {
                for (gi, rows) in g.angles.iter().zip(&dq_dc) {
                    for (gq, r) in gi.iter().zip(rows) {
                        *out += gq * r[m];
                    }
                }
            }
            ClosingGradient {
                value: g.value,
                pose,
                differentiable: g.differentiable && smooth && pose.iter().all(|v| v.is_finite()),
            }
        };
        Ok((total(&partial.0), total(&partial.1)))
    }
}
