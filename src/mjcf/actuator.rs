//! `<actuator>`: what each of the file's actuators drives, as one of the hand's actuators.
//!
//! MuJoCo applies an actuator's force `u` to its joints through moment arms: `gear * u` on a
//! joint actuator's joint, `gear * coef_j * u` on each joint of a fixed tendon. The hand's
//! actuators are coupled groups (a leader and the joints that follow it by `<equality>`), and
//! a group's command is the torque about its leader joint's coordinate. By virtual work, an
//! actuator whose moment arms all fall inside one group is that group's actuator, with
//! command `gain * u`:
//! - on a joint: `gain = gear`; an actuator on a follower makes the follower the group's
//!   leader (the coupling inverted, `q_leader = (q_follower - c0) / c1`), so its command is the
//!   torque about its own joint;
//! - on a fixed tendon over joints of one group: `gain = gear * sum_j coef_j * dq_j/dq_leader`.
//!
//! Refused, naming the actuator: a tendon over joints of two groups (one command whose moment
//! arms move independent joints is not a group's torque), two actuators on one group (their
//! forces would add into one command), a gain of zero, a transmission other than a joint or a
//! fixed tendon. An actuator over joints all outside the hand (a wrist's) is not the hand's.

use super::{bad, El, Model};
use crate::error::Result;
use crate::math::Real;
use std::collections::{HashMap, HashSet};

/// What a file actuator drives.
pub(super) enum Target {
    Joint(String),
    Tendon(String),
}

/// One `<actuator>` child as the file gives it.
pub(super) struct FileActuator {
    what: String,
    target: Target,
    gear: Real,
    range: Option<(Real, Real)>,
}

/// Reads one actuator element.
pub(super) fn read(el: &El<'_, '_>, autolimits: bool) -> Result<FileActuator> {
    let target = match (
        el.get("joint").or_else(|| el.get("jointinparent")),
        el.get("tendon"),
    ) {
        (Some(j), None) => Target::Joint(j),
        (None, Some(t)) => Target::Tendon(t),
        _ => {
            return Err(bad(format!(
                "{}: only actuators on one joint or one fixed tendon are read",
                el.what()
            )))
        }
    };
    let gear = el
        .numbers("gear")?
        .and_then(|g| g.first().copied())
        .unwrap_or(1.0);
    if !gear.is_finite() || gear == 0.0 {
        return Err(bad(format!(
            "{}: gear {gear} (a finite, non-zero gear is read)",
            el.what()
        )));
    }
    // The force range: `forcerange` when force-limited (MuJoCo's "auto": when a range is
    // given and autolimits holds).
    let range = el.fixed::<2>("forcerange")?;
    let limited = match el.get("forcelimited").as_deref() {
        Some("true") => true,
        Some("false") => false,
        _ => autolimits && range.is_some(),
    };
    Ok(FileActuator {
        what: el.what(),
        target,
        gear,
        range: range.filter(|r| limited && r[0] <= r[1]).map(|r| (r[0], r[1])),
    })
}

impl Model {
    /// A joint's group leader and `(dq/dq_leader, q - ratio * q_leader)` through chains of
    /// couplings.
    fn coupling(&self, joint: &str) -> Result<(String, Real, Real)> {
        let (mut at, mut ratio, mut offset) = (joint.to_string(), 1.0, 0.0);
        for _ in 0..=self.mimic.len() {
            match self.mimic.get(&at) {
                None => return Ok((at, ratio, offset)),
                // q = ratio * q_at + offset, q_at = m * q_next + o.
                Some((next, m, o)) => {
                    offset += ratio * o;
                    ratio *= m;
                    at = next.clone();
                }
            }
        }
        Err(bad(format!(
            "joint {joint:?}: its <equality> couplings form a cycle"
        )))
    }

    /// Resolves the file's actuators on the palm `palm`'s hand ([module docs](self)): each one
    /// becomes a group leader's name in `self.actuators` with its gain in `self.gains` and its
    /// torque range (`gain * forcerange`) in `self.torque_ranges`; couplings are re-rooted at
    /// an actuated follower.
    pub(super) fn resolve_actuators(&mut self, palm: &str) -> Result<()> {
        let hand: HashSet<String> = match self.bodies.iter().position(|b| b.name == palm) {
            Some(p) => self.hand_joints(p).into_iter().map(|(j, _)| j).collect(),
            None => HashSet::new(),
        };
        let mut taken: HashMap<String, String> = HashMap::new();
        let mut reroot: Vec<(String, String)> = Vec::new();
        let (mut names, mut gains, mut ranges) = (Vec::new(), Vec::new(), Vec::new());
        for a in std::mem::take(&mut self.file_actuators) {
            let (leader, coordinate, gain) = match &a.target {
                Target::Joint(j) => {
                    // One on a joint of the file outside the hand is not the hand's; an
                    // unknown joint is refused when the actuators are ordered.
                    if !hand.contains(j) {
                        if !self.all_joints.contains(j) {
                            names.push(j.clone());
                            gains.push(a.gear);
                            ranges.push(None);
                        }
                        continue;
                    }
                    let (leader, m, _) = self.coupling(j)?;
                    if m == 0.0 {
                        return Err(bad(format!(
                            "{}: joint {j:?} is held by its coupling (ratio 0)",
                            a.what
                        )));
                    }
                    if &leader != j {
                        reroot.push((leader.clone(), j.clone()));
                    }
                    (leader, j.clone(), a.gear)
                }
                Target::Tendon(t) => {
                    let terms = self
                        .tendon_terms
                        .get(t)
                        .ok_or_else(|| bad(format!("{}: no fixed tendon named {t:?}", a.what)))?;
                    let inside = terms.iter().filter(|(j, _)| hand.contains(j)).count();
                    if inside == 0 {
                        continue;
                    }
                    if inside < terms.len() {
                        return Err(bad(format!(
                            "{}: tendon {t:?} drives joints of the hand and joints outside it",
                            a.what
                        )));
                    }
                    let mut group: Option<String> = None;
                    let mut sum = 0.0;
                    for (j, c) in terms {
                        let (leader, m, _) = self.coupling(j)?;
                        if group.as_ref().is_some_and(|g| g != &leader) {
                            return Err(bad(format!(
                                "{}: tendon {t:?} drives joints that move independently ({j:?} is not coupled to {:?}); one command over independent joints is not read",
                                a.what, terms[0].0
                            )));
                        }
                        group = Some(leader);
                        sum += c * m;
                    }
                    let leader = group.expect("a tendon inside the hand has joints");
                    let gain = a.gear * sum;
                    if gain == 0.0 || !gain.is_finite() {
                        return Err(bad(format!(
                            "{}: tendon {t:?} moves its joints' group by {sum} per unit length (gain {gain})",
                            a.what
                        )));
                    }
                    (leader.clone(), leader, gain)
                }
            };
            if let Some(other) = taken.insert(leader.clone(), a.what.clone()) {
                return Err(bad(format!(
                    "{} and {other} both drive the coupled group of joint {leader:?} (their forces would add into one command)",
                    a.what
                )));
            }
            names.push(coordinate);
            gains.push(gain);
            ranges.push(a.range.map(|(lo, hi)| {
                let (x, y) = (gain * lo, gain * hi);
                (x.min(y), x.max(y))
            }));
        }
        for (leader, follower) in reroot {
            self.reroot(&leader, &follower)?;
        }
        self.actuators = names;
        self.gains = gains;
        self.torque_ranges = ranges;
        Ok(())
    }

    /// Makes `follower` the leader of `leader`'s group: every joint of the group follows it.
    fn reroot(&mut self, leader: &str, follower: &str) -> Result<()> {
        let (_, mf, of) = self.coupling(follower)?;
        let mut group: Vec<String> = vec![leader.to_string()];
        for j in self.mimic.keys() {
            if self.coupling(j)?.0 == leader {
                group.push(j.clone());
            }
        }
        let mut out = Vec::with_capacity(group.len());
        for j in group.iter().filter(|j| j.as_str() != follower) {
            // q_j = m q_L + o and q_L = (q_F - of) / mf.
            let (_, m, o) = self.coupling(j)?;
            out.push((j.clone(), (follower.to_string(), m / mf, o - m * of / mf)));
        }
        self.mimic.remove(follower);
        self.mimic.extend(out);
        Ok(())
    }
}
