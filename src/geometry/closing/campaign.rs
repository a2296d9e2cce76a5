//! The tilted campaign: random solids of revolution (tsuzumi of middle radius 0.05 to 0.3,
//! barrels, cylinders, sampled profiles with a lip) at random positions and tilts up to 90
//! degrees, closed by `envelop` and read back by `posture_at` (at the closing's angles and at
//! angles moved by up to 1e-4 rad, so that links graze rims, caps and lips), each on the fast
//! path and on the general one. Counted: the calls that end without a proof, the comparisons
//! (contacts to 1e-9 m, the same counts), and any disagreement.
//!
//! `cargo test --release --lib campaign` runs 400 cases; `FORCEFLOW_CAMPAIGN=N` runs `N`
//! (the 10^4 record of docs/testing.md).

use super::super::ctx::GENERAL_ONLY;
use crate::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment, Object, Shape};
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
    /// Links where the general path listed a different number of contacts and the brute force
    /// sided with the fast path.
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

/// Both postures have the same contact counts per finger and their contacts agree: to 1e-9 m,
/// or, on a flat minimum (a near-line contact, where the minimizer is only as sharp as the
/// square root of the rounding), both points are on the surface and give the link the same gap
/// to 1e-12 m (both minimize it). Returns the largest difference and counts the flat ones.
fn agree(
    hand: &crate::kinematics::Hand,
    angles: &[Vec<Real>],
    obj: &Object,
    fast: &Posture,
    slow: &Posture,
    what: &str,
    t: &mut Tally,
) {
    let counts = |p: &Posture| p.contacts.iter().map(Vec::len).collect::<Vec<_>>();
    assert_eq!(counts(fast), counts(slow), "{what}");
    for (i, (fs, gs)) in fast.contacts.iter().zip(&slow.contacts).enumerate() {
        let finger = &hand.fingers()[i];
        let pose = finger.pose(&angles[i]).unwrap();
        for (f, g) in fs.iter().zip(gs) {
            let d = (f.point - g.point).norm();
            if d <= 1e-9 {
                t.worst_contact = t.worst_contact.max(d);
                continue;
            }
            let seg = &pose.links[f.link];
            let crate::kinematics::LinkShape::Capsule { radius } = finger.link_shape(f.link) else {
                panic!("{what}: capsule links")
            };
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
            assert!(
                f.link == g.link
                    && (gap(&f.point) - gap(&g.point)).abs() <= 1e-12
                    && on(&f.point) <= 1e-12
                    && on(&g.point) <= 1e-12,
                "{what}: finger {i}: contacts {d:e} m apart, gaps {:e} and {:e}",
                gap(&f.point),
                gap(&g.point)
            );
            t.flat += 1;
            t.worst_flat = t.worst_flat.max(d);
        }
    }
}

/// The local minima of a link's gap to a solid of revolution within `tol`, by brute force:
/// the squared distance at 4001 points of the link's core segment to 6001 points of the
/// meridian and to both caps, its local minima (a run of equal samples counts once) whose gap
/// (less the link radius) is at most `tol`.
fn brute_minima(obj: &Object, seg: &crate::kinematics::Segment, rc: Real, tol: Real) -> usize {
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
    let mut n = 0;
    let mut i = 0;
    while i < d.len() {
        let mut j = i;
        while j + 1 < d.len() && d[j + 1] == d[i] {
            j += 1;
        }
        let left = i == 0 || d[i - 1] > d[i];
        let right = j + 1 == d.len() || d[j + 1] > d[i];
        if left && right && d[i] - rc <= tol {
            n += 1;
        }
        i = j + 1;
    }
    n
}

/// Where the fast and the general posture differ in a link's contact count, the brute force
/// decides: the fast path's count must be the brute force's (the general path, which samples,
/// may miss a second minimum close to the first). Returns how many links it decided.
fn adjudicate(
    hand: &crate::kinematics::Hand,
    obj: &Object,
    angles: &[Vec<Real>],
    fast: &Posture,
    slow: &Posture,
    tol: Real,
    what: &str,
) -> usize {
    let mut decided = 0;
    for (i, f) in hand.fingers().iter().enumerate() {
        let pose = f.pose(&angles[i]).unwrap();
        for k in 0..f.links() {
            let count = |p: &Posture| p.contacts[i].iter().filter(|c| c.link == k).count();
            if count(fast) == count(slow) {
                continue;
            }
            let crate::kinematics::LinkShape::Capsule { radius } = f.link_shape(k) else {
                panic!("{what}: the paper hand's links are capsules")
            };
            let brute = brute_minima(obj, &pose.links[k], *radius, tol);
            if count(fast) != brute {
                let seg = &pose.links[k];
                for c in fast.contacts[i].iter().filter(|c| c.link == k) {
                    let ab = seg.b - seg.a;
                    let t = ((c.point - seg.a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                    let foot = seg.a + ab * t;
                    let local = obj.pose().inverse_transform_point(&c.point);
                    eprintln!(
                        "contact t {t} gap {} local s {} rho {} nearest-dist {}",
                        (c.point - foot).norm() - radius,
                        local.y,
                        local.x.hypot(local.z),
                        obj.shape().nearest(&local).distance
                    );
                }
                let (profile, h, _, _) = obj.shape().revolution_parts();
                let inv = obj.pose().inverse();
                for j in 0..=40 {
                    let tt = 0.0 + j as Real / 40.0;
                    let q = inv * (seg.a + (seg.b - seg.a) * tt);
                    let r = q.x.hypot(q.z);
                    let lat = (0..=6000)
                        .map(|m| {
                            let sv = -h + 2.0 * h * m as Real / 6000.0;
                            (sv - q.y).powi(2) + (profile.eval(sv).0 - r).powi(2)
                        })
                        .fold(Real::INFINITY, Real::min)
                        .sqrt();
                    eprintln!("t {tt:.3} q {q:?} lat {}", lat - radius);
                }
            }
            assert_eq!(
                count(fast),
                brute,
                "{what}: finger {i} link {k}: fast {} general {} brute {brute}",
                count(fast),
                count(slow)
            );
            decided += 1;
        }
    }
    decided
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
                agree(&hand, &f.angles, &obj, &f, &s, &what, &mut t);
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
                    let counts = |p: &Posture| p.contacts.iter().map(Vec::len).collect::<Vec<_>>();
                    if counts(&f) == counts(&s) {
                        agree(
                            &hand,
                            &angles,
                            &obj,
                            &f,
                            &s,
                            &format!("{what} (moved {moved})"),
                            &mut t,
                        );
                    } else {
                        let tol = crate::geometry::DEFAULT_CONTACT_TOL * obj.shape().bounding_radius();
                        t.general_missed += adjudicate(&hand, &obj, &angles, &f, &s, tol, &what);
                    }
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
