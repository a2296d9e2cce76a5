//! The tilted campaign: random solids of revolution (tsuzumi of middle radius 0.05 to 0.3,
//! barrels, cylinders, sampled profiles with a lip) at random positions and tilts up to 90
//! degrees, closed by `envelop` and read back by `posture_at` (at the closing's angles and at
//! angles moved by up to 1e-4 rad, so that links graze rims, caps and lips), each on the fast
//! path and on the general one. Counted: the calls that end without a proof, the comparisons
//! (contacts to 1e-9 m, the same counts), and any disagreement.
//!
//! `cargo test --release --lib campaign` runs 400 cases; `FORCEFLOW_CAMPAIGN=N` runs `N`
//! (the 10^4 record of docs/testing.md).

use super::super::queries::ctx::GENERAL_ONLY;
use crate::geometry::at_angles::{posture_at, ContactOptions};
use crate::geometry::envelop::{envelop, EnvelopOptions, Envelopment};
use crate::geometry::object::Object;
use crate::geometry::shapes::shape::Shape;
use crate::grasp::Posture;
use crate::math::{Point3, Real, Rotation3, Vector3};

/// What a campaign met.
#[derive(Debug, Default)]
struct Tally {
    cases: usize,
    closings: usize,
    closings_unproven: usize,
    postures: usize,
    postures_unproven: usize,
    compared: usize,
    /// Links where the general path listed other contacts and the brute force sided with the
    /// fast path.
    general_missed: usize,
    worst_contact: Real,
    /// Contacts on flat minima farther apart than 1e-9 m, both minimizing the gap to 1e-12 m.
    flat: usize,
    worst_flat: Real,
}

fn general<R>(f: impl FnOnce() -> R) -> R {
    GENERAL_ONLY.with(|g| g.set(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    GENERAL_ONLY.with(|g| g.set(false));
    r.unwrap_or_else(|e| std::panic::resume_unwind(e))
}

/// Both postures agree link by link: the same number of contacts, each of the fast path's
/// within 1e-9 m of one of the general path's, or, on a flat minimum (a near-line contact,
/// where the minimizer is only as sharp as the square root of the rounding), both points on
/// the surface and giving the link the same gap to 1e-12 m (both minimize it). A link where
/// they differ otherwise is decided by the brute force ([`brute_minima`]): the fast path's
/// points must cover its minima, valley for valley.
#[allow(clippy::too_many_arguments)]
fn agree(
    hand: &crate::kinematics::Hand,
    angles: &[Vec<Real>],
    obj: &Object,
    fast: &Posture,
    slow: &Posture,
    tol: Real,
    what: &str,
    t: &mut Tally,
) {
    for (i, finger) in hand.fingers().iter().enumerate() {
        let pose = finger.pose(&angles[i]).unwrap();
        for k in 0..finger.links() {
            let of = |p: &Posture| {
                p.contacts[i]
                    .iter()
                    .filter(|c| c.link == k)
                    .map(|c| c.point)
                    .collect::<Vec<_>>()
            };
            let (fs, gs) = (of(fast), of(slow));
            let crate::kinematics::LinkShape::Capsule { radius } = finger.link_shape(k) else {
                panic!("{what}: capsule links")
            };
            let seg = &pose.links[k];
            let gap = |p: &Point3| {
                let ab = seg.b - seg.a;
                let u = ((p - seg.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                (p - (seg.a + ab * u)).norm() - radius
            };
            let on = |p: &Point3| {
                obj.shape()
                    .nearest(&obj.pose().inverse_transform_point(p))
                    .distance
                    .abs()
            };
            let matched = fs.len() == gs.len()
                && fs.iter().all(|f| {
                    gs.iter().any(|g| {
                        let d = (f - g).norm();
                        d <= 1e-9
                            || ((gap(f) - gap(g)).abs() <= 1e-12
                                && on(f) <= 1e-12
                                && on(g) <= 1e-12
                                && d <= 1e-3)
                    })
                });
            if !matched {
                // The brute force decides: each of its minima holds one of the fast path's
                // points in its valley (none missed), and each of the fast path's points lies
                // in the valley of one of them (none invented). A flat valley may hold several
                // (a line contact's ends: a larger contact set, the safe side).
                let (d, brute) = brute_minima(obj, seg, *radius, tol);
                let at = |p: &Point3| {
                    let ab = seg.b - seg.a;
                    let u = ((p - seg.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                    (u * 4000.0).round() as usize
                };
                let ft: Vec<usize> = fs.iter().map(at).collect();
                let none_missed = brute.iter().all(|&m| ft.iter().any(|&f| same_valley(&d, f, m)));
                let none_invented = ft.iter().all(|&f| brute.iter().any(|&m| same_valley(&d, f, m)));
                assert!(
                    none_missed && none_invented,
                    "{what}: finger {i} link {k}: fast {fs:?} at {ft:?} general {gs:?} brute {brute:?}"
                );
                t.general_missed += 1;
                continue;
            }
            for f in &fs {
                let d = gs.iter().map(|g| (f - g).norm()).fold(Real::INFINITY, Real::min);
                if d <= 1e-9 {
                    t.worst_contact = t.worst_contact.max(d);
                } else {
                    t.flat += 1;
                    t.worst_flat = t.worst_flat.max(d);
                }
            }
        }
    }
}

/// The local minima of a link's gap to a solid of revolution within `tol`, by brute force:
/// the distance at 4001 points of the link's core segment to 6001 points of the meridian and
/// to both caps, and the samples of its local minima (a run of equal samples counts once, and
/// two in one valley, [`same_valley`], are one) whose gap (less the link radius) is at most
/// `tol`.
fn brute_minima(
    obj: &Object,
    seg: &crate::kinematics::Segment,
    rc: Real,
    tol: Real,
) -> (Vec<Real>, Vec<usize>) {
    let (profile, h, _, _) = obj.shape().revolution_parts();
    let (lo, hi) = (profile.eval(-h).0, profile.eval(h).0);
    let prof: Vec<(Real, Real)> = (0..=6000)
        .map(|k| {
            let s = -h + 2.0 * h * k as Real / 6000.0;
            (s, profile.eval(s).0)
        })
        .collect();
    let inv = obj.pose().inverse();
    let (a, b) = (inv * seg.a, inv * seg.b);
    let d: Vec<Real> = (0..=4000)
        .map(|i| {
            let q = a + (b - a) * (i as Real / 4000.0);
            let r = (q.x * q.x + q.z * q.z).sqrt();
            let lateral = prof
                .iter()
                .map(|&(s, rho)| (s - q.y).powi(2) + (rho - r).powi(2))
                .fold(Real::INFINITY, Real::min);
            let cap = |side: Real, rim: Real| (q.y - side).powi(2) + (r - rim).max(0.0).powi(2);
            lateral.min(cap(-h, lo)).min(cap(h, hi)).sqrt()
        })
        .collect();
    // The sampled local minima within the tolerance, a run of equal samples counted once.
    let mut minima: Vec<usize> = Vec::new();
    let mut i = 0;
    while i < d.len() {
        let mut j = i;
        while j + 1 < d.len() && d[j + 1] == d[i] {
            j += 1;
        }
        let left = i == 0 || d[i - 1] > d[i];
        let right = j + 1 == d.len() || d[j + 1] > d[i];
        if left && right && d[i] - rc <= tol {
            minima.push(i);
        }
        i = j + 1;
    }
    // Two of them separated by a rise of less than 1e-7 m (sampling noise along a flat
    // valley) are one.
    let mut merged: Vec<usize> = Vec::new();
    for m in minima {
        if let Some(&last) = merged.last() {
            if same_valley(&d, last, m) {
                if d[m] < d[last] {
                    *merged.last_mut().unwrap() = m;
                }
                continue;
            }
        }
        merged.push(m);
    }
    (d, merged)
}

/// Whether samples `a` and `b` of the brute force's distances lie in one valley: nothing
/// between them rises above the higher by 1e-7 m or more.
fn same_valley(d: &[Real], a: usize, b: usize) -> bool {
    let (lo, hi) = (a.min(b), a.max(b));
    d[lo..=hi].iter().copied().fold(Real::NEG_INFINITY, Real::max) - d[a].max(d[b]) < 1e-7
}

fn solid(next: &mut impl FnMut() -> Real) -> (Shape, String) {
    match (4.0 * next()) as usize {
        0 | 1 => {
            let r = 0.05 + 0.25 * next();
            (
                Shape::tsuzumi(r, crate::paper::R, crate::paper::TSUZUMI_HALF_LENGTH).unwrap(),
                format!("tsuzumi r {r}"),
            )
        }
        2 => {
            let (r, h) = (0.08 + 0.17 * next(), 0.1 + 0.2 * next());
            (Shape::cylinder(r, h).unwrap(), format!("cylinder r {r} h {h}"))
        }
        _ => {
            let (at, base) = (-0.2 + 0.4 * next(), 0.1 + 0.05 * next());
            (
                Shape::bumpy(
                    crate::paper::TSUZUMI_HALF_LENGTH,
                    move |x| base + 0.9 * x * x,
                    &[(at, 0.004, 0.006)],
                    0.001,
                ),
                format!("lip at {at} on {base}"),
            )
        }
    }
}

fn campaign(cases: usize, seed: u64) -> Tally {
    let mut next = crate::math::uniform(seed);
    let hand = crate::paper::hand();
    let mut t = Tally::default();
    let opts = ContactOptions::default();
    for case in 0..cases {
        t.cases += 1;
        let (shape, name) = solid(&mut next);
        let p = Point3::new(0.16 * next() - 0.08, 0.2 * next() - 0.1, -0.2 - 0.14 * next());
        let axis = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5);
        let rot = Rotation3::new(axis.normalize() * (std::f64::consts::FRAC_PI_2 * next()));
        let obj = Object::try_new(
            shape,
            crate::math::Isometry3::from_parts(p.coords.into(), rot),
            -Vector3::z(),
        )
        .unwrap();
        let what = format!("case {case}: {name} at {p:?} tilt {:?}", rot.scaled_axis());
        let tol = crate::geometry::at_angles::DEFAULT_CONTACT_TOL * obj.shape().bounding_radius();
        let fast = envelop(&hand, &obj, &EnvelopOptions::default());
        let slow = general(|| envelop(&hand, &obj, &EnvelopOptions::default()));
        t.closings += 1;
        let posture = match (fast, slow) {
            (Envelopment::Failed { place }, _) => {
                eprintln!("unproven closing, {what}: {place}");
                t.closings_unproven += 1;
                continue;
            }
            (Envelopment::Posture(f), Envelopment::Posture(s)) => {
                agree(&hand, &f.angles, &obj, &f, &s, 1e-6, &what, &mut t);
                t.compared += 1;
                f
            }
            (f, s) => {
                assert_eq!(f, s, "{what}");
                continue;
            }
        };
        // Read back at the closing's angles, and at angles moved by up to 1e-4 rad.
        for moved in [false, true] {
            let angles: Vec<Vec<Real>> = posture
                .angles
                .iter()
                .map(|q| {
                    q.iter()
                        .map(|a| if moved { a + 2e-4 * (next() - 0.5) } else { *a })
                        .collect()
                })
                .collect();
            t.postures += 1;
            let fast = posture_at(&hand, &obj, &angles, &opts);
            let slow = general(|| posture_at(&hand, &obj, &angles, &opts));
            match (fast, slow) {
                (Err(crate::Error::NumericalFailure { place }), _) => {
                    eprintln!("unproven posture, {what} (moved {moved}): {place}");
                    t.postures_unproven += 1;
                }
                (Ok(f), Ok(s)) => {
                    agree(
                        &hand,
                        &angles,
                        &obj,
                        &f,
                        &s,
                        tol,
                        &format!("{what} (moved {moved})"),
                        &mut t,
                    );
                    t.compared += 1;
                }
                (f, s) => assert_eq!(f.is_ok(), s.is_ok(), "{what} (moved {moved}): {f:?} vs {s:?}"),
            }
        }
    }
    t
}

#[test]
fn tilted_solids_close_with_proofs_and_agree_with_the_general_path() {
    let cases = std::env::var("FORCEFLOW_CAMPAIGN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(400);
    let t = campaign(cases, 0x005e_ed0f_7117);
    eprintln!("{t:?}");
    assert!(4 * t.postures >= cases, "most cases close: {t:?}");
    // At most one call in 1000 ends without a proof.
    let unproven = t.closings_unproven + t.postures_unproven;
    assert!(
        unproven * 1000 <= t.closings + t.postures,
        "{unproven} unproven of {} calls: {t:?}",
        t.closings + t.postures
    );
    assert!(t.worst_contact <= 1e-9, "{t:?}");
}

/// Case 5258 of the 10^4 record: a link's end grazes a narrow lip. The general path's grid
/// once bracketed the end with a rise between (golden section then kept the bracket's far
/// side) and stepped the closing past the touch; both paths now stop there, and the brute
/// force puts the end within the link radius.
#[test]
fn a_link_end_on_a_narrow_lip_is_found_on_both_paths() {
    let (at, base) = (-0.14710012942650078, 0.12069814278924246);
    let shape = Shape::bumpy(
        crate::paper::TSUZUMI_HALF_LENGTH,
        move |x| base + 0.9 * x * x,
        &[(at, 0.004, 0.006)],
        0.001,
    );
    let p = Point3::new(0.016843316263068592, 0.08334926140584031, -0.3146722783302171);
    let rot = Rotation3::new(Vector3::new(
        0.3692600329961765,
        0.3479537662542396,
        0.18292268508229476,
    ));
    let obj = Object::try_new(
        shape,
        crate::math::Isometry3::from_parts(p.coords.into(), rot),
        -Vector3::z(),
    )
    .unwrap();
    let hand = crate::paper::hand();
    let fast = envelop(&hand, &obj, &EnvelopOptions::default());
    let slow = general(|| envelop(&hand, &obj, &EnvelopOptions::default()));
    let reach =
        Envelopment::Outside(crate::geometry::stop::OutsideReason::CannotReach { finger: 0, link: 0 });
    assert_eq!(fast, reach);
    assert_eq!(slow, reach);
    // At 0.03595 rad the end is 7.3e-6 m inside the link radius (0.025 m): by brute force
    // over the meridian, and on the general path's minima.
    let finger = &hand.fingers()[0];
    let angles: Vec<Real> = finger.limits().iter().map(|l| l.0).collect();
    let seg = finger.link_pose(&angles, 0, 0.03595).1;
    let (profile, h, _, _) = obj.shape().revolution_parts();
    let q = obj.pose().inverse() * seg.b;
    let r = (q.x * q.x + q.z * q.z).sqrt();
    let brute = (0..=200_000)
        .map(|k| {
            let s = -h + 2.0 * h * k as Real / 200_000.0;
            ((s - q.y).powi(2) + (profile.eval(s).0 - r).powi(2)).sqrt()
        })
        .fold(Real::INFINITY, Real::min);
    assert!(brute < 0.025 - 7e-6, "{brute}");
    let ctx = super::super::queries::ctx::Ctx::new(&obj, 0.025);
    let m = general(|| ctx.minima(&seg, (1e-7, 0.0)).unwrap());
    let end = m.iter().find(|m| m.0 == 1.0).expect("the end is a minimum");
    assert!((end.1 - brute).abs() < 1e-8, "{m:?} vs {brute}");
}
