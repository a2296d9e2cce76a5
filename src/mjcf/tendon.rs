//! `<tendon><fixed>`: limited fixed tendons, read as MuJoCo reads them (a length
//! `L = sum_j coef_j q_j` held within `range` by a one-sided constraint at each limit, nothing
//! inside it), in the cheapest exact form:
//! - a tendon over one joint is that joint's range, `q in [lo, hi] / coef`, intersected with
//!   the joint's own;
//! - a tendon whose length cannot leave its range within its joints' ranges constrains
//!   nothing and is dropped;
//! - any other is a [`crate::kinematics::Tendon`] of the hand: one-sided reactions at its
//!   limits in the statics, and, when exactly one of its two joints has no actuator, that joint
//!   follows the other in closings, the tendon taut.
//!
//! Unlimited tendons constrain nothing (and carry no actuator here). A tendon over joints all
//! outside the hand (a wrist's) is not the hand's. Refused, naming the element: a spatial
//! tendon, a tendon over joints both in and out of the hand, one whose range leaves a joint no
//! angle.

use super::{bad, El, Model};
use crate::error::Result;
use crate::kinematics::{Tendon, TendonTerm};
use crate::math::Real;
use crate::urdf::NamedHand;

/// A limited fixed tendon as the file gives it.
pub(super) struct Fixed {
    name: String,
    terms: Vec<(String, Real)>,
    range: (Real, Real),
}

/// Reads the tendons of one `<tendon>` section: the limited ones into `out`, every fixed
/// tendon's joints and coefficients into `all` by name (what an actuator on it drives).
pub(super) fn read(
    section: roxmltree::Node<'_, '_>,
    d: &super::Defaults,
    out: &mut Vec<Fixed>,
    all: &mut std::collections::HashMap<String, Vec<(String, Real)>>,
) -> Result<()> {
    for t in section.children().filter(|c| c.is_element()) {
        let tag = t.tag_name().name();
        let class = t.attribute("class").unwrap_or("main").to_string();
        // Tendon defaults sit under <default><tendon>, for either kind.
        let get = |n: &str| {
            t.attribute(n)
                .map(str::to_string)
                .or_else(|| d.get(&class, "tendon", n))
        };
        let el = El {
            node: t,
            class: class.clone(),
            defaults: d,
        };
        let name = t
            .attribute("name")
            .map_or_else(|| format!("tendon{}", out.len()), str::to_string);
        if tag != "fixed" {
            return Err(bad(format!("{}: a {tag} tendon is not read", el.what())));
        }
        let range = el.fixed::<2>("range")?.or(match get("range") {
            Some(v) => {
                let r: Vec<Real> = v.split_whitespace().filter_map(|x| x.parse().ok()).collect();
                (r.len() == 2).then(|| [r[0], r[1]])
            }
            None => None,
        });
        let limited = match get("limited").as_deref() {
            Some("true") => true,
            Some("false") => false,
            // autolimits (MuJoCo's default): limited when a range is given.
            _ => range.is_some(),
        };
        let mut terms = Vec::new();
        for j in t.children().filter(|c| c.has_tag_name("joint")) {
            let jel = El {
                node: j,
                class: class.clone(),
                defaults: d,
            };
            let Some(joint) = j.attribute("joint") else {
                return Err(bad(format!("{}: a tendon joint without a joint name", el.what())));
            };
            let coef = jel.fixed::<1>("coef")?.map_or(1.0, |c| c[0]);
            if !coef.is_finite() {
                return Err(bad(format!("{}: coefficient {coef}", el.what())));
            }
            if coef != 0.0 {
                terms.push((joint.to_string(), coef));
            }
        }
        all.insert(name.clone(), terms.clone());
        let Some([lo, hi]) = range.filter(|_| limited) else {
            continue;
        };
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad(format!("{}: range {lo} {hi}", el.what())));
        }
        if terms.is_empty() {
            continue;
        }
        out.push(Fixed {
            name,
            terms,
            range: (lo, hi),
        });
    }
    Ok(())
}

/// A tendon kept for the hand: its name, joints by name and range.
pub(super) struct Band {
    name: String,
    terms: Vec<(String, Real)>,
    range: (Real, Real),
}

impl Model {
    /// The hand's joints (the palm's subtree below the palm) by name, with their body index.
    pub(super) fn hand_joints(&self, palm: usize) -> Vec<(String, usize)> {
        let mut out = Vec::new();
        let mut stack: Vec<usize> = self.bodies[palm].children.clone();
        while let Some(k) = stack.pop() {
            if let Some(j) = &self.bodies[k].joint {
                out.push((j.name.clone(), k));
            }
            stack.extend(self.bodies[k].children.iter().copied());
        }
        out
    }

    /// Applies the tendons of the palm `palm`'s hand: one-joint tendons narrow their joint's
    /// range; the tendons that can bind are returned ([module docs](self)).
    pub(super) fn apply_tendons(&mut self, palm: &str) -> Result<Vec<Band>> {
        let Some(p) = self.bodies.iter().position(|b| b.name == palm) else {
            return Ok(Vec::new());
        };
        let joints = self.hand_joints(p);
        let body_of = |n: &str| joints.iter().find(|(j, _)| j == n).map(|&(_, k)| k);
        let mut kept = Vec::new();
        let tendons = std::mem::take(&mut self.tendons);
        // One-joint tendons first: they narrow the ranges the others are judged on.
        for single in [true, false] {
            for t in tendons.iter().filter(|t| (t.terms.len() == 1) == single) {
                let inside = t.terms.iter().filter(|(j, _)| body_of(j).is_some()).count();
                if inside == 0 {
                    continue;
                }
                if inside < t.terms.len() {
                    return Err(bad(format!(
                        "tendon {:?} ties joints of the hand to joints outside it",
                        t.name
                    )));
                }
                if single {
                    let (jn, c) = &t.terms[0];
                    let k = body_of(jn).expect("counted inside");
                    let (a, b) = (t.range.0 / c, t.range.1 / c);
                    let (tlo, thi) = (a.min(b), a.max(b));
                    let joint = self.bodies[k].joint.as_mut().expect("a hand joint");
                    let (lo, hi) = joint.range.unwrap_or((tlo, thi));
                    let (lo, hi) = (lo.max(tlo), hi.min(thi));
                    if lo > hi {
                        return Err(bad(format!(
                            "tendon {:?} leaves joint {jn:?} no angle within its range",
                            t.name
                        )));
                    }
                    joint.range = Some((lo, hi));
                    continue;
                }
                // The length's range over the joints' ranges (an unlimited joint: unbounded).
                let (mut lmin, mut lmax) = (0.0, 0.0);
                for (jn, c) in &t.terms {
                    let k = body_of(jn).expect("counted inside");
                    let r = self.bodies[k].joint.as_ref().and_then(|j| j.range);
                    let (lo, hi) = r.unwrap_or((Real::NEG_INFINITY, Real::INFINITY));
                    lmin += (c * lo).min(c * hi);
                    lmax += (c * lo).max(c * hi);
                }
                if lmin >= t.range.0 && lmax <= t.range.1 {
                    continue;
                }
                kept.push(Band {
                    name: t.name.clone(),
                    terms: t.terms.clone(),
                    range: t.range,
                });
            }
        }
        Ok(kept)
    }
}

/// Attaches the kept tendons to the hand read: joint names to (finger, joint), and a follower
/// where exactly one of two joints has no actuator in the file.
pub(super) fn attach(m: &Model, bands: Vec<Band>, h: &mut NamedHand) -> Result<()> {
    if bands.is_empty() {
        return Ok(());
    }
    let index = |n: &str| {
        h.fingers
            .iter()
            .enumerate()
            .find_map(|(i, f)| f.joints.iter().position(|j| j == n).map(|k| (i, k)))
    };
    let mut out = Vec::with_capacity(bands.len());
    for b in bands {
        let mut terms = Vec::with_capacity(b.terms.len());
        for (jn, coef) in &b.terms {
            let (finger, joint) = index(jn).ok_or_else(|| {
                bad(format!(
                    "tendon {:?}: joint {jn:?} is not a moving joint of the hand",
                    b.name
                ))
            })?;
            terms.push(TendonTerm {
                finger,
                joint,
                coef: *coef,
            });
        }
        let undriven: Vec<usize> = (0..b.terms.len())
            .filter(|&k| !m.actuators.contains(&b.terms[k].0) && !m.mimic.contains_key(&b.terms[k].0))
            .collect();
        let follower = (b.terms.len() == 2 && undriven.len() == 1).then(|| undriven[0]);
        out.push(Tendon::try_new(b.name, terms, b.range, follower)?);
    }
    h.hand = h.hand.clone().with_tendons(out)?;
    Ok(())
}
