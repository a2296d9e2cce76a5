//! Actuators from `<mimic>`: each joint in its leader's actuator, chains of mimics composed.

use super::tree::Tree;
use crate::error::{Result, UrdfReason};
use crate::kinematics::{Actuator, Drive};
use crate::math::Real;
use std::collections::HashMap;

/// A joint's place in the hand: (finger, joint index within it).
pub(super) type Place = (usize, usize);

impl Tree<'_> {
    /// The leader a joint follows through chains of mimics, with the composed multiplier and
    /// offset (`q = ratio q_leader + offset`).
    fn leader_of(&self, mut j: usize, by_name: &HashMap<&str, usize>) -> Result<(usize, Real, Real)> {
        let (mut m, mut c) = (1.0, 0.0);
        for _ in 0..=self.robot.joints.len() {
            let Some(mimic) = &self.robot.joints[j].mimic else {
                return Ok((j, m, c));
            };
            let name = &self.robot.joints[j].name;
            let leader = *by_name
                .get(mimic.joint.as_str())
                .ok_or_else(|| UrdfReason::MimicLeader {
                    joint: name.clone(),
                    leader: mimic.joint.clone(),
                })?;
            let (mj, cj) = (mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0));
            if !(mj.is_finite() && cj.is_finite()) {
                return Err(UrdfReason::MimicNotFinite { joint: name.clone() }.into());
            }
            // q = m q_j + c and q_j = mj q_leader + cj: q = (m mj) q_leader + (c + m cj).
            c += m * cj;
            m *= mj;
            j = leader;
        }
        Err(UrdfReason::MimicCycle.into())
    }

    /// The actuators (leader first, ordered by their leader's place) and their joints' names.
    /// A leader drives its own joint with multiplier 1 and offset 0 by construction.
    pub(super) fn actuators(
        &self,
        place_of: &HashMap<usize, Place>,
    ) -> Result<(Vec<Actuator>, Vec<Vec<String>>)> {
        let by_name: HashMap<&str, usize> = self
            .robot
            .joints
            .iter()
            .enumerate()
            .map(|(j, jt)| (jt.name.as_str(), j))
            .collect();
        let mut order: Vec<(Place, usize)> = place_of.iter().map(|(&j, &p)| (p, j)).collect();
        order.sort_unstable();
        let mut groups: Vec<(usize, Vec<Drive>, Vec<String>)> = Vec::new();
        for &((finger, joint), j) in &order {
            let (leader, ratio, offset) = self.leader_of(j, &by_name)?;
            if !place_of.contains_key(&leader) {
                return Err(UrdfReason::MimicLeader {
                    joint: self.robot.joints[j].name.clone(),
                    leader: self.robot.joints[leader].name.clone(),
                }
                .into());
            }
            let drive = Drive {
                finger,
                joint,
                ratio,
                offset,
            };
            let name = self.robot.joints[j].name.clone();
            match groups.iter_mut().find(|g| g.0 == leader) {
                Some(g) if leader == j => {
                    g.1.insert(0, drive);
                    g.2.insert(0, name);
                }
                Some(g) => {
                    g.1.push(drive);
                    g.2.push(name);
                }
                None => groups.push((leader, vec![drive], vec![name])),
            }
        }
        groups.sort_by_key(|g| place_of[&g.0]);
        let mut acts = Vec::with_capacity(groups.len());
        let mut names = Vec::with_capacity(groups.len());
        for (_, drives, n) in groups {
            acts.push(Actuator::try_new(drives)?);
            names.push(n);
        }
        Ok((acts, names))
    }
}
