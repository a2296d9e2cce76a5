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
//! the cap), a finger contact's normal where the tangent basis switches its reference axis
//! (two of `|n|`'s components within `1e-9`; the palm plane's normal does not move), and a
//! contact about to appear or vanish: a link's gap within `1e-9` of the object's size from the
//! contact tolerance ([`crate::geometry::contact_margin`], reported as
//! [`GeometryGradient::contact_margin`] so that a planner can bound its step).
//!
//! Solid links against a sphere: the link's point is the touching part's nearest point to the
//! centre, sliding on a box face in two directions, along a box edge or a capsule part's core in
//! one, fixed at a box vertex or a ball part's centre; the palm's solid is a link that never
//! moves. Flagged besides: a box point within `1e-9` of its part's size from another feature,
//! a contact two parts predict.
//!
//! Hulls and meshes against capsule links: by the feature the contact lies on (the faces' or
//! triangles' planes through it): flat on a face, the distance to a line on a convex edge, to a
//! point at a vertex; flagged on the boundary of the feature's normal cone.
//!
//! Today: spheres, solids of revolution, hulls and meshes against capsule links (the paper's
//! hand and every capsule hand), spheres against solid links of boxes, balls and capsules and
//! against the palm's solid, a sphere on the palm plane, both cone pyramids and the exact cone,
//! coupled hands, limit reactions and torque boxes (their columns do not move). Rims, concave
//! mesh edges, function profiles, other objects on solid links and other solid parts are refused
//! ([`Error::OutOfRange`] naming what).
//!
//! The exact cone: `K(n) = R(n) K_0` with `R = [t1 t2 n]`; at fixed local coordinates
//! `phi = R^T f_c` the force turns as `df_c = dR phi`, the same `df_c` as a pyramid's at fixed
//! edge weights, so the envelope theorem on the SOCP (the cone fixed, the parameter in the
//! objective and the torque rows) gives the same `dh`, read from its optimal forces and torque
//! duals. The cone is symmetric about `n`, so the tangent basis' choice changes `df_c` only by a
//! turn about `n`, which the cone's optimal dual `sigma_c = q_c - A_c^T y` does not see
//! (`sigma_c . (n x f_c) = 0` at the optimum: zero for a sticking or unloaded contact, and
//! orthogonal to the azimuth's normal `e_perp` for a sliding one).

use super::{pick, with_optima, NoGradient, Optima, TorqueGradient};
use crate::error::{Error, Result, Subject};
use crate::geometry::{ContactOptions, Object};
use crate::grasp::GraspState;
use crate::kinematics::{Hand, LinkShape};
use crate::math::{Isometry3, Point3, Real, UnitVector3, Vector3, Wrench};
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
    /// How far (m, in gap) the contact set is from changing ([`crate::geometry::contact_margin`]):
    /// the derivatives hold while the object and links move the gaps by less than this; within
    /// `1e-9` of the object's size of it a contact is about to appear or vanish, and the value
    /// is flagged. `None` for the given-angles part of a closing's derivative.
    pub contact_margin: Option<Real>,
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

/// One contact's geometry: the link's point `q` whose nearest surface point is the contact (on
/// a capsule's segment, a solid part's face, edge or vertex, a ball part's centre), the
/// directions on the link along which `q` slides as the contact moves, and the surface's
/// second-order terms there.
struct Touch {
    /// The link's point.
    q: Point3,
    /// Unit directions on the link along which `q` slides (`k` of them: 1 inside a capsule's
    /// segment or along a box edge, 2 on a box face, 0 at a segment end, a vertex or a ball).
    slides: [Vector3; 2],
    /// How many of `slides` are in use.
    k: usize,
    /// `(U^T h U)^-1` over the slides in use (how the distance curves along them).
    minv: nalgebra::Matrix2<Real>,
    /// The object's outward normal at the contact.
    n_out: Vector3,
    /// `d n_out / d q` (the distance function's Hessian at `q`).
    h: Matrix3,
    /// `d p / d q` (the nearest-point map's derivative at `q`).
    dpi: Matrix3,
}

impl Touch {
    /// The touch at `q` sliding along `dirs` (at most two), with whether the slide is
    /// determined: a slide along which the distance does not curve (a line or flat contact)
    /// is dropped and flagged. `kmax` is the surface's largest curvature magnitude.
    fn new(
        q: Point3,
        dirs: &[Vector3],
        n_out: Vector3,
        (h, dpi): (Matrix3, Matrix3),
        kmax: Real,
        scale: Real,
    ) -> (Self, bool) {
        let mut t = Touch {
            q,
            slides: [Vector3::zeros(); 2],
            k: 0,
            minv: nalgebra::Matrix2::zeros(),
            n_out,
            h,
            dpi,
        };
        let k = dirs.len().min(2);
        if k == 0 {
            return (t, true);
        }
        let mut m = nalgebra::Matrix2::identity();
        for a in 0..k {
            t.slides[a] = dirs[a];
            for b in 0..k {
                m[(a, b)] = dirs[a].dot(&(h * dirs[b]));
            }
        }
        let curv = 1e-9 * (kmax + 1.0 / scale);
        let det = if k == 1 { m[(0, 0)] } else { m.determinant() };
        // A slide along a straight line or flat of the surface (a generatrix, a flat cap): a
        // line or area contact, whose point is not determined.
        if det.abs() <= curv.powi(k as i32) || !det.is_finite() {
            return (t, false);
        }
        t.k = k;
        t.minv = if k == 1 {
            nalgebra::Matrix2::new(1.0 / m[(0, 0)], 0.0, 0.0, 1.0)
        } else {
            match m.try_inverse() {
                Some(inv) => inv,
                // Not invertible after all: the slide is not determined (flagged, no slide).
                None => return (t, false),
            }
        };
        (t, true)
    }
}

/// `{f_e^min}^min` and `{f_e^max}^max` over the orientations (`states[k]`, `phis[k]`) of the
/// object `object` held by `hand` at `angles`, with their derivatives with respect to the
/// object pose and the joint angles (module docs).
///
/// # Errors
/// No Phis, `states` and `phis` of different lengths,
/// [`Error::OutOfRange`] for what is not differentiated yet (a hull or mesh, a contact on a rim,
/// a function profile, a solid link against another object than a sphere or with a touching
/// part other than a box, a ball or a capsule, a palm contact of another shape than a sphere,
/// explicit generators), and [`Error::DimensionMismatch`] when
/// a state's contact does not lie on the normal line of its link's segment point at these
/// angles (within `1e-6` of the object's bounding radius).
pub fn geometry_gradients(
    hand: &Hand,
    object: &Object,
    angles: &[Vec<Real>],
    contacts: &ContactOptions,
    states: &[GraspState],
    phis: &[Phi],
    e: &UnitVector3,
) -> Result<std::result::Result<(GeometryGradient, GeometryGradient), NoGradient>> {
    with_optima(states, phis, e, |o| {
        o.geometry(hand, object, angles, contacts, states)
    })
}

/// The contact kinematics of grasp states under every pose and angle parameter: what the
/// derivatives of every direction's values share ([`Optima::geometry_planned`]), computed once.
/// Built from the hand, the object, the angles and the states of the orientation set (one per
/// orientation, their contacts `posture_at`'s under the contact options).
#[derive(Clone, Debug)]
pub struct GeometryPlan {
    /// Joints per finger (the angle derivatives' shape).
    joints: Vec<usize>,
    /// The contact margin (`None` through a closing).
    margin: Option<Real>,
    /// No contact about to appear or vanish.
    steady: bool,
    /// Per state: whether its contacts are smooth, and each parameter's kinematics.
    states: Vec<(bool, Vec<MotionKin>)>,
}

/// One contact's first-order change under one motion, independent of its force: the normal's
/// and the tangent basis' turn and the point's motion.
#[derive(Clone, Copy, Debug)]
struct Kin {
    dn: Vector3,
    dp: Vector3,
    t1: Vector3,
    dt1: Vector3,
    t2: Vector3,
    dt2: Vector3,
}

impl Kin {
    /// The cone's turn at fixed edge weights for the optimal force `f` at normal `n`.
    fn df(&self, f: &Vector3, n: &Vector3) -> Vector3 {
        self.dn * f.dot(n) + self.dt1 * f.dot(&self.t1) + self.dt2 * f.dot(&self.t2)
    }
}

/// Every contact's [`Kin`] under one motion (`None` where neither its link nor the object
/// moves: it contributes nothing), with the motion of `p_G` and of the sphere's lowest point on
/// the palm plane, and the moving links (for the torque rows).
#[derive(Clone, Debug)]
struct MotionKin {
    contacts: Vec<Vec<Option<Kin>>>,
    palm: Vec<Kin>,
    dp_g: Vector3,
    palm_v: Vector3,
    links: Option<(usize, usize, Vector3, Point3)>,
}

impl GeometryPlan {
    /// The plan of `states` (one per orientation) of `object` held by `hand` at `angles`, their
    /// contacts [`crate::geometry::posture_at`]'s under `contacts`.
    ///
    /// # Errors
    /// As [`geometry_gradients`].
    pub fn new(
        hand: &Hand,
        object: &Object,
        angles: &[Vec<Real>],
        contacts: &ContactOptions,
        states: &[GraspState],
    ) -> Result<Self> {
        let margin = crate::geometry::contact_margin(hand, object, angles, contacts)?;
        Self::build(hand, object, angles, states, Some(margin))
    }

    /// [`GeometryPlan::new`] with the contact margin known (`None`: contacts of a closing, all at
    /// gap zero, whose set the closing itself keeps).
    fn build(
        hand: &Hand,
        object: &Object,
        angles: &[Vec<Real>],
        states: &[GraspState],
        margin: Option<Real>,
    ) -> Result<Self> {
        let scale = object.shape().bounding_radius();
        // A contact about to appear or vanish: a gap within `EDGE_EPS` of the object's size
        // from the contact tolerance.
        let steady = margin.is_none_or(|m| m > EDGE_EPS * scale);
        let fingers = hand.fingers();
        crate::geometry::at_angles::check_fingers(hand, angles)?;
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
        let mut planned = Vec::with_capacity(states.len());
        for state in states {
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
                    let (tc, ok) = link_touch(&fingers[i], &angles[i], &poses[i], ct, object, scale)?;
                    smooth &= ok;
                    row.push(tc);
                }
                touches.push(row);
            }
            let mut palm_touches = Vec::with_capacity(state.palm.len());
            for pc in &state.palm {
                if pc.generators.is_some() {
                    return Err(refuse("palm contacts with explicit generators"));
                }
                // The palm plane's normal does not move: its basis cannot switch. Its contact
                // point moves with the sphere's centre; other shapes roll on it.
                if object.shape().sphere_radius().is_none() {
                    return Err(refuse("palm contacts of objects other than spheres"));
                }
                // The palm's own solid: a link that never moves.
                if let Some(palm) = hand.palm_solid() {
                    let (tc, ok) = solid_touch(
                        (palm, &Isometry3::identity(), true),
                        &pc.point,
                        &pc.normal,
                        object,
                        scale,
                    )?;
                    smooth &= ok;
                    palm_touches.push(tc);
                }
            }
            let p_g = state.center_of_gravity;
            let centre = object.pose() * Point3::origin();
            let kins = motions
                .iter()
                .map(|motion| MotionKin {
                    contacts: state
                        .fingers
                        .iter()
                        .zip(&touches)
                        .enumerate()
                        .map(|(fi, (fs, row))| {
                            fs.contacts
                                .iter()
                                .zip(row)
                                .map(|(ct, tc)| {
                                    let moves = motion.object.is_some()
                                        || motion
                                            .links
                                            .is_some_and(|(f, first, ..)| f == fi && ct.link >= first);
                                    moves.then(|| {
                                        let (v, w) =
                                            (motion.v(fi, ct.link, &tc.q), motion.w_link(fi, ct.link));
                                        contact_motion(
                                            tc,
                                            (&ct.point, &ct.normal.into_inner()),
                                            (v, w),
                                            motion,
                                            &origin,
                                        )
                                    })
                                })
                                .collect()
                        })
                        .collect(),
                    palm: state
                        .palm
                        .iter()
                        .zip(&palm_touches)
                        .map(|(pc, tc)| {
                            contact_motion(
                                tc,
                                (&pc.point, &pc.normal.into_inner()),
                                (Vector3::zeros(), Vector3::zeros()),
                                motion,
                                &origin,
                            )
                        })
                        .collect(),
                    // p_G moves with the object; a joint's motion leaves it.
                    dp_g: motion.vo(&p_g, &origin),
                    palm_v: motion.vo(&centre, &origin),
                    links: motion.links,
                })
                .collect();
            planned.push((smooth, kins));
        }
        Ok(Self {
            joints: poses.iter().map(|p| p.joints.len()).collect(),
            margin,
            steady,
            states: planned,
        })
    }
}

impl Optima {
    /// The two values with their pose and angle derivatives at given angles
    /// ([`geometry_gradients`]), `states[k]` the grasp state of orientation `k`'s Phi, its
    /// contacts [`crate::geometry::posture_at`]'s under `contacts`. For several directions of
    /// the same states, [`GeometryPlan`] and [`Optima::geometry_planned`] share the contact
    /// kinematics.
    ///
    /// # Errors
    /// As [`geometry_gradients`].
    pub fn geometry(
        &self,
        hand: &Hand,
        object: &Object,
        angles: &[Vec<Real>],
        contacts: &ContactOptions,
        states: &[GraspState],
    ) -> Result<(GeometryGradient, GeometryGradient)> {
        self.one_state_each(states)?;
        let plan = GeometryPlan::new(hand, object, angles, contacts, states)?;
        self.geometry_planned(&plan, states)
    }

    /// [`Optima::geometry`] from a plan of the same states.
    ///
    /// # Errors
    /// States that are not one per orientation or not the plan's.
    pub fn geometry_planned(
        &self,
        plan: &GeometryPlan,
        states: &[GraspState],
    ) -> Result<(GeometryGradient, GeometryGradient)> {
        self.one_state_each(states)?;
        if plan.states.len() != states.len() {
            return Err(Error::DimensionMismatch {
                what: Subject::Named("grasp states of the geometry plan"),
                expected: plan.states.len(),
                got: states.len(),
            });
        }
        let mut lows = Vec::with_capacity(self.at.len());
        let mut highs = Vec::with_capacity(self.at.len());
        for ((state, pair), (smooth, kins)) in states.iter().zip(&self.at).zip(&plan.states) {
            for ((sign, out), (value, scale, d, g)) in
                [(-1.0, &mut lows), (1.0, &mut highs)].into_iter().zip(pair)
            {
                let d6 = self.e6 * sign;
                let grad = kins
                    .iter()
                    .map(|kin| rate(state, d, g, &d6, kin).map(|v| sign * v))
                    .collect::<Result<Vec<Real>>>()?;
                // A non-finite rate is a failure, never a flagged number.
                if !grad.iter().all(|v| v.is_finite()) {
                    return Err(Error::NumericalFailure {
                        place: "the pose and angle derivatives: a rate is not finite".into(),
                    });
                }
                out.push((sign * value, *scale, grad, d.degenerate || !smooth));
            }
        }
        let shaped = |t: TorqueGradient| {
            let mut pose = [0.0; 6];
            pose.copy_from_slice(&t.torques[..6]);
            let mut at = 6;
            let angles = plan
                .joints
                .iter()
                .map(|&n| {
                    let row = t.torques[at..at + n].to_vec();
                    at += n;
                    row
                })
                .collect();
            GeometryGradient {
                value: t.value,
                pose,
                angles,
                differentiable: t.differentiable && plan.steady,
                contact_margin: plan.margin,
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

/// Contact `ct` on link `ct.link` of `finger` (at `angles`, placed as `pose`) as a [`Touch`],
/// with whether it is smooth there.
///
/// # Errors
/// A contact on a link without geometry or beyond the finger, what [`touch`] and
/// [`solid_touch`] refuse, or a contact that is not this link's at these angles.
fn link_touch(
    finger: &crate::kinematics::Finger,
    angles: &[Real],
    pose: &crate::kinematics::FingerPose,
    ct: &crate::grasp::Contact,
    object: &Object,
    scale: Real,
) -> Result<(Touch, bool)> {
    let beyond = || Error::DimensionMismatch {
        what: Subject::Named("contact link"),
        expected: pose.links.len(),
        got: ct.link + 1,
    };
    if ct.link >= pose.links.len() || ct.link >= angles.len() {
        return Err(beyond());
    }
    match finger.link_shape(ct.link) {
        LinkShape::Capsule { .. } => touch(object, &pose.links[ct.link], ct, scale).ok_or_else(|| {
            refuse("contacts where the surface gives no curvature (a rim, a hull or mesh, a function profile, a focal point)")
        })?,
        LinkShape::Solid(solid) => {
            let motion = finger.link_motion(angles, ct.link, angles[ct.link]);
            solid_touch((solid, &motion, false), &ct.point, &ct.normal, object, scale)
        }
        LinkShape::None => Err(refuse("contacts on links without collision geometry")),
    }
}

/// The distance function's Hessian `h` and the nearest-point map's derivative `dpi` at the
/// point at distance `dist` along the outward normal `n_out` from the contact `p`, with
/// whether the surface is smooth at `p` and its largest curvature magnitude; `None` where the
/// surface gives no curvature (or the point is on a focal point).
fn second_order(
    object: &Object,
    p: &Point3,
    n_out: &Vector3,
    dist: Real,
) -> Option<((Matrix3, Matrix3), bool, Real)> {
    let rot = object.pose().rotation;
    let local = object.pose().inverse_transform_point(p);
    if !object.shape().is_analytic() {
        let ((h, dpi), smooth, kmax) =
            polyhedral_second_order(object, &local, &(rot.inverse() * n_out), dist)?;
        let r = rot.to_rotation_matrix().into_inner();
        return Some(((r * h * r.transpose(), r * dpi * r.transpose()), smooth, kmax));
    }
    let (kappa, dirs, smooth) = object
        .shape()
        .principal_curvatures(&local, &(rot.inverse() * n_out))?;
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
    let kmax = kappa.iter().fold(0.0, |m: Real, k| m.max(k.abs()));
    Some(((h, dpi), smooth, kmax))
}

/// [`second_order`] on a hull or a mesh (local frame), by the feature the contact `p` lies on
/// ([`crate::geometry::Shape`]'s planes through it, within `EDGE_EPS` of the object's size):
/// on a face the distance is flat (`H = 0`, the nearest point moves in the face: `I - n n^T`);
/// on a convex edge along `u` it is the distance to the edge's line (`H = (I - u u^T - N N^T) /
/// dist`, the point moves along the edge: `u u^T`); at a vertex the distance to the vertex
/// (`H = (I - N N^T) / dist`, the point stays). Not smooth: a normal on the boundary of its
/// feature's normal cone (an edge or vertex contact whose normal is a face's, a vertex contact
/// whose normal is normal to one of its edges), about to change feature. `None` for a concave
/// edge or vertex, a normal its feature cannot have, or a point at the surface (`dist` near 0).
fn polyhedral_second_order(
    object: &Object,
    p: &Point3,
    n: &Vector3,
    dist: Real,
) -> Option<((Matrix3, Matrix3), bool, Real)> {
    let scale = object.shape().bounding_radius();
    let planes = object.shape().planes_through(p, EDGE_EPS * scale)?;
    let id = Matrix3::identity();
    let nn = n * n.transpose();
    let on_face = |m: &Vector3| (m - n).norm() <= 1e-9;
    match planes.len() {
        0 => None,
        1 => {
            let m = planes[0].0;
            // The nearest point of a point above the face: its normal is the face's.
            (m.dot(n) >= 1.0 - 1e-9).then(|| ((Matrix3::zeros(), id - m * m.transpose()), true, 0.0))
        }
        k => {
            if dist <= EDGE_EPS * scale {
                return None;
            }
            // The normal lies in the feature's normal cone: a nonnegative combination of its
            // faces' normals (a convex edge or vertex); on its boundary it is about to change.
            if planes.iter().any(|(m, _)| m.dot(n) < -1e-9) {
                return None;
            }
            let boundary = planes.iter().any(|(m, _)| on_face(m));
            if k == 2 {
                let u = planes[0].0.cross(&planes[1].0);
                let u = u.try_normalize(1e-12)?;
                if u.dot(n).abs() > 1e-6 {
                    return None;
                }
                let uu = u * u.transpose();
                Some((((id - uu - nn) / dist, uu), !boundary, 1.0 / dist))
            } else {
                // At a vertex: the normal may not be normal to an edge there (it would slide).
                let mut on_edge = false;
                for i in 0..k {
                    for j in i + 1..k {
                        if let Some(u) = planes[i].0.cross(&planes[j].0).try_normalize(1e-12) {
                            on_edge |= u.dot(n).abs() <= 1e-9;
                        }
                    }
                }
                Some((
                    ((id - nn) / dist, Matrix3::zeros()),
                    !boundary && !on_edge,
                    1.0 / dist,
                ))
            }
        }
    }
}

/// The error for a state's contact that is not on the normal line of its link's point.
fn off_normal_line() -> Error {
    Error::DimensionMismatch {
        what: Subject::Named("contacts of the grasp state on their links' normal lines at these angles"),
        expected: 0,
        got: 1,
    }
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
    let ab = seg.b - seg.a;
    let len2 = ab.norm_squared();
    let along = if len2 > 0.0 {
        (p - seg.a).dot(&ab) / len2
    } else {
        0.0
    };
    let t = along.clamp(0.0, 1.0);
    let inside = len2 > 0.0 && along > 0.0 && along < 1.0;
    let mut smooth = !(len2 > 0.0 && (along.abs() <= EDGE_EPS || (along - 1.0).abs() <= EDGE_EPS));
    smooth &= !basis_tie(&ct.normal);
    let q = seg.a + ab * t;
    let dist = (q - p).dot(&n_out);
    if ((q - p) - n_out * dist).norm() > MATCH_REL * scale {
        return Some(Err(off_normal_line()));
    }
    let (second, surface_smooth, kmax) = second_order(object, &p, &n_out, dist)?;
    let dirs = if inside {
        vec![ab / len2.sqrt()]
    } else {
        Vec::new()
    };
    let (tc, determined) = Touch::new(q, &dirs, n_out, second, kmax, scale);
    Some(Ok((tc, smooth && surface_smooth && determined)))
}

/// A contact at `point` with inward normal `normal` on a solid link (`solid` placed by
/// `motion`) against a sphere, as a [`Touch`]: the link's point `q` is the nearest point of the
/// touching part to the sphere's centre (a box's face, edge or vertex, sliding on a face in two
/// directions and along an edge in one; a ball part's centre; a capsule part's segment point).
/// `motion_free`: the solid never moves (the palm's). Flagged: a box point within `EDGE_EPS` of
/// its part's size from another feature, a contact two parts predict, a tangent-basis switch
/// (except on a face of a solid that never moves, whose normal stays).
///
/// # Errors
/// [`Error::OutOfRange`] for an object other than a sphere or a touching part other than a
/// box, a ball or a capsule; the off-normal-line error when no part predicts this contact.
fn solid_touch(
    (solid, motion, motion_free): (&crate::kinematics::LinkSolid, &Isometry3, bool),
    point: &Point3,
    normal: &UnitVector3,
    object: &Object,
    scale: Real,
) -> Result<(Touch, bool)> {
    use crate::kinematics::Primitive;
    let Some(radius) = object.shape().sphere_radius() else {
        return Err(refuse("contacts on solid links with objects other than spheres"));
    };
    let c = object.pose() * Point3::origin();
    let n_out = -normal.into_inner();
    let mut found: Option<(Touch, bool)> = None;
    let mut matches = 0;
    let mut unsupported = false;
    for part in solid.parts() {
        let frame = motion * part.pose;
        let cl = frame.inverse_transform_point(&c);
        // The part's nearest point to the centre (local), its slide axes and whether it is
        // clear of another feature.
        let (ql, axes, clear): (Point3, Vec<Vector3>, bool) = match &part.primitive {
            Primitive::Cuboid { half_extents: he } => {
                let size = he.max();
                let mut q = cl;
                let mut axes = Vec::new();
                let mut clear = true;
                for i in 0..3 {
                    q[i] = cl[i].clamp(-he[i], he[i]);
                    if cl[i].abs() < he[i] {
                        axes.push(Vector3::ith(i, 1.0));
                    }
                    clear &= (cl[i].abs() - he[i]).abs() > EDGE_EPS * size;
                }
                if axes.len() == 3 {
                    continue; // the centre inside the box: no contact of this kind
                }
                (q, axes, clear)
            }
            Primitive::Ball { .. } => (Point3::origin(), Vec::new(), true),
            Primitive::Capsule { half_length, .. } => {
                let z = cl.z.clamp(-half_length, *half_length);
                let inside = cl.z.abs() < *half_length;
                let clear = (cl.z.abs() - half_length).abs() > EDGE_EPS * half_length.max(Real::MIN_POSITIVE);
                (
                    Point3::new(0.0, 0.0, z),
                    if inside { vec![Vector3::z()] } else { Vec::new() },
                    clear,
                )
            }
            _ => {
                unsupported = true;
                continue;
            }
        };
        let q = frame * ql;
        let toward = q - c;
        let Some(dir) = UnitVector3::try_new(toward, 1e-300) else {
            continue;
        };
        let predicted = c + dir.into_inner() * radius;
        if (predicted - point).norm() > MATCH_REL * scale || (dir.into_inner() - n_out).norm() > MATCH_REL {
            continue;
        }
        matches += 1;
        if found.is_some() {
            continue;
        }
        let dist = toward.norm() - radius;
        let (second, surface_smooth, kmax) = second_order(object, point, &n_out, dist)
            .ok_or_else(|| refuse("contacts where the surface gives no curvature"))?;
        let dirs: Vec<Vector3> = axes.iter().map(|a| frame.rotation * a).collect();
        let (tc, determined) = Touch::new(q, &dirs, n_out, second, kmax, scale);
        // A face of a solid that does not move (the palm's) keeps its normal: no basis switch.
        let still = motion_free && tc.k == 2;
        found = Some((
            tc,
            clear && surface_smooth && determined && (still || !basis_tie(normal)),
        ));
    }
    match found {
        Some((tc, ok)) => Ok((tc, ok && matches == 1)),
        None if unsupported => Err(refuse(
            "contacts on solid-link parts other than boxes, balls and capsules",
        )),
        None => Err(off_normal_line()),
    }
}

/// `dh` under one motion (module docs), from its contact kinematics.
///
/// # Errors
/// A detail whose contacts are not the state's (a different posture).
fn rate(
    state: &GraspState,
    d: &crate::wrench::SupportDetail,
    g: &[Vec<Real>],
    d6: &Wrench,
    kin: &MotionKin,
) -> Result<Real> {
    let df_dir = d6.fixed_rows::<3>(0).into_owned();
    let dm_dir = d6.fixed_rows::<3>(3).into_owned();
    let p_g = state.center_of_gravity;
    let dp_g = kin.dp_g;
    let mut dh = 0.0;
    if d.contact_forces.len() != state.fingers.len() || kin.contacts.len() != state.fingers.len() {
        return Err(Error::DimensionMismatch {
            what: Subject::Named("optimal contact forces per finger"),
            expected: state.fingers.len(),
            got: d.contact_forces.len(),
        });
    }
    for (fi, ((fs, forces), row)) in state
        .fingers
        .iter()
        .zip(&d.contact_forces)
        .zip(&kin.contacts)
        .enumerate()
    {
        for ((ct, f), k) in fs.contacts.iter().zip(forces).zip(row) {
            // Neither the link nor the object moves: nothing changes (the torque rows' joints
            // up to the link stay too).
            let Some(k) = k else { continue };
            let n = ct.normal.into_inner();
            let (df, dp) = (k.df(f, &n), k.dp);
            let r = ct.point - p_g;
            dh += df_dir.dot(&df) + dm_dir.dot(&(r.cross(&df) + (dp - dp_g).cross(f)));
            // The torque rows: T_j = a_j . ((p - o_j) x f) for the joints up to the link.
            let row_rate = |j: usize| {
                let jt = &fs.joints[j];
                let (o, a) = (jt.origin(), jt.axis().into_inner());
                let (do_, da) = match kin.links {
                    Some((mf, first, w, wo)) if mf == fi && j > first => (w.cross(&(o - wo)), w.cross(&a)),
                    _ => (Vector3::zeros(), Vector3::zeros()),
                };
                da.dot(&(ct.point - o).cross(f))
                    + a.dot(&(dp - do_).cross(f))
                    + a.dot(&(ct.point - o).cross(&df))
            };
            if state.actuators.is_empty() {
                for j in 0..=ct.link.min(fs.joints.len().saturating_sub(1)) {
                    let gj = g.get(fi).and_then(|r| r.get(j)).ok_or(Error::DimensionMismatch {
                        what: Subject::Named("torque-row derivatives of the contact's joints"),
                        expected: j + 1,
                        got: g.get(fi).map_or(0, Vec::len),
                    })?;
                    dh -= gj * row_rate(j);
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
    for (k, (pc, f)) in state.palm.iter().zip(&d.palm_forces).enumerate() {
        match kin.palm.get(k) {
            // The palm's solid: a link that never moves.
            Some(pk) => {
                let df = pk.df(f, &pc.normal.into_inner());
                let r = pc.point - p_g;
                dh += df_dir.dot(&df) + dm_dir.dot(&(r.cross(&df) + (pk.dp - dp_g).cross(f)));
            }
            // The palm plane stays: dn = 0; the sphere's lowest point moves with its centre.
            None => dh += dm_dir.dot(&(kin.palm_v - dp_g).cross(f)),
        }
    }
    Ok(dh)
}

/// A contact's first-order change under a motion, independent of its force ([`Kin`]): its
/// normal's turn, its tangent basis' and its point's motion `dp`, for the link's velocity `v`
/// at its point `q` and angular velocity `w` (the object's motion is `motion`'s, through `vo`).
fn contact_motion(
    tc: &Touch,
    (point, n): (&Point3, &Vector3),
    (v, w): (Vector3, Vector3),
    motion: &Motion,
    origin: &Point3,
) -> Kin {
    let wo = motion.wo();
    // The link point's motion relative to the object at fixed place on the link, then along
    // its slides as the nearest point moves (each slide direction stays normal to n_out).
    let fixed = v - motion.vo(&tc.q, origin);
    let mut dq = fixed;
    if tc.k > 0 {
        let dn_fixed = wo.cross(&tc.n_out) + tc.h * fixed;
        let mut r = nalgebra::Vector2::zeros();
        for (a, u) in tc.slides.iter().enumerate().take(tc.k) {
            r[a] = w.cross(u).dot(&tc.n_out) + u.dot(&dn_fixed);
        }
        let step = -(tc.minv * r);
        for (a, u) in tc.slides.iter().enumerate().take(tc.k) {
            dq += u * step[a];
        }
    }
    let dn = -(wo.cross(&tc.n_out) + tc.h * dq);
    let dp = motion.vo(point, origin) + tc.dpi * dq;
    // The cone's turn at fixed edge weights.
    let (t1, dt1, t2, dt2) = basis_rate(n, &dn);
    Kin {
        dn,
        dp,
        t1,
        dt1,
        t2,
        dt2,
    }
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
/// and `b_k = n_k . (t + w x (q_k - origin))` for the object's motion `(t, w)`; a held joint
/// (its limits coincide, [`Hand::with_held`]) stays, `dq_k = 0`, its link touching or not. The
/// total derivative is the partial at given angles plus the angles' share,
/// `d h / d q . dq / dc`. `angles` are the closing's (its posture's).
///
/// # Errors
/// As [`geometry_gradients`], and [`Error::OutOfRange`] for a coupled hand (its closing is not
/// differentiated yet) and for a finger whose free links do not each touch once (not a posture
/// of the paper's rule).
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
        if hand.is_coupled() {
            return Err(refuse("coupled actuators in a closing derivative"));
        }
        let partial =
            self.geometry_planned(&GeometryPlan::build(hand, object, angles, states, None)?, states)?;
        let origin = Point3::from(object.pose().translation.vector);
        // d q / d pose per finger, joint by joint (6 columns), from the first state's contacts.
        let mut dq_dc: Vec<Vec<[Real; 6]>> = Vec::with_capacity(hand.fingers().len());
        let mut smooth = true;
        for (i, (f, q)) in hand.fingers().iter().zip(angles).enumerate() {
            let pose = f.pose(q)?;
            let n = f.links();
            let contacts = &states[0].fingers[i].contacts;
            // A held joint (its limits coincide) stays: its link touches only if it happens to.
            let held = |k: usize| f.limits().get(k).is_some_and(|l| l.0 == l.1);
            let count = |k: usize| contacts.iter().filter(|ct| ct.link == k).count();
            if (0..n).any(|k| if held(k) { count(k) > 1 } else { count(k) != 1 })
                || contacts.iter().any(|ct| ct.link >= n)
            {
                return Err(refuse("fingers whose free links do not each touch once"));
            }
            for (k, &qk) in q.iter().enumerate() {
                let (lo, hi) = f.limits()[k];
                smooth &= held(k) || ((qk - lo).abs() > EDGE_EPS && (hi - qk).abs() > EDGE_EPS);
            }
            // Rows k: A_km = n_k . (a_m x (q_k - o_m)) and the object's share
            // n_k . (t + w x (q_k - origin)) = [n_k, (q_k - origin) x n_k] . (t, w).
            let mut a = vec![vec![0.0; n]; n];
            let mut rhs: Vec<[Real; 6]> = Vec::with_capacity(n);
            let scale = object.shape().bounding_radius();
            for (k, ak) in a.iter_mut().enumerate() {
                if held(k) {
                    // d q_k = 0.
                    ak[k] = 1.0;
                    rhs.push([0.0; 6]);
                    continue;
                }
                let ct = contacts.iter().find(|ct| ct.link == k).expect("counted once");
                let (tc, ok) = link_touch(f, q, &pose, ct, object, scale)?;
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
            // A non-finite derivative is a failure, never a flagged number.
            if !pose.iter().all(|v| v.is_finite()) {
                return Err(Error::NumericalFailure {
                    place: "the closing derivative: a pose derivative is not finite".into(),
                });
            }
            Ok(ClosingGradient {
                value: g.value,
                pose,
                differentiable: g.differentiable && smooth,
            })
        };
        Ok((total(&partial.0)?, total(&partial.1)?))
    }
}
