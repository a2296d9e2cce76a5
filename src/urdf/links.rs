//! A finger from its chain: joints and limits, the fingertip, and each link's shape (the
//! paper's analytic capsule where the file describes one, else a link solid).

use super::frames::rotate;
use super::tree::{Chain, LinkParts, Part, Tree};
use crate::error::{Result, UrdfReason};
use crate::kinematics::{Finger, Joint, LinkPart, LinkShape, LinkSolid, Primitive};
use crate::math::{Isometry3, Point3, Real, Vector3};
use std::collections::HashMap;

/// The relative tolerance of "the same point" when a file's parts are matched (sphere centres
/// on a cylinder's caps, a capsule's ends on the joints): `1e-9` times the size of the
/// coordinates involved (plus one metre).
const SAME_POINT: Real = 1e-9;

fn same_point(a: &Point3, b: &Point3) -> bool {
    (a - b).norm() <= SAME_POINT * (1.0 + a.coords.norm() + b.coords.norm())
}

impl Tree<'_> {
    /// The finger of `chain`, its links carrying `links`.
    pub(super) fn finger(&self, chain: &Chain, links: &HashMap<usize, LinkParts>) -> Result<Finger> {
        let n = chain.joints.len();
        let mut joints = Vec::with_capacity(n);
        let mut limits = Vec::with_capacity(n);
        for (&j, frame) in chain.joints.iter().zip(&chain.frames) {
            let joint = &self.robot.joints[j];
            let axis = rotate(&frame.rotation, &Vector3::from(joint.axis.xyz.0));
            joints.push(
                Joint::try_new(frame * Point3::origin(), axis).map_err(|_| UrdfReason::BadAxis {
                    joint: joint.name.clone(),
                })?,
            );
            limits.push(limits_of(joint)?);
        }
        let empty = LinkParts::default();
        let parts: Vec<Vec<Part>> = chain
            .joints
            .iter()
            .map(|j| capsules_of(&links.get(j).unwrap_or(&empty).parts))
            .collect();
        let last = links.get(&chain.joints[n - 1]).unwrap_or(&empty);
        let tip = self.tip(
            chain,
            &joints[n - 1],
            &chain.frames[n - 1],
            &parts[n - 1],
            &last.leaves,
        )?;
        let ends: Vec<Point3> = (0..n)
            .map(|k| joints.get(k + 1).map_or(tip, Joint::origin))
            .collect();
        let shapes = (0..n)
            .map(|k| shape_of(&parts[k], &joints[k].origin(), &ends[k]))
            .collect::<Result<Vec<_>>>()?;
        Finger::with_shapes(joints, tip, shapes, limits)
    }

    /// The fingertip: a fixed leaf frame on the last link (one whose name holds `tip` when
    /// there are several, else the last in the file), else the far end of its capsule, else
    /// the far point of its geometry.
    fn tip(
        &self,
        chain: &Chain,
        joint: &Joint,
        frame: &Isometry3,
        last: &[Part],
        leaves: &[(String, Point3)],
    ) -> Result<Point3> {
        let named = leaves
            .iter()
            .rev()
            .find(|(name, _)| name.to_ascii_lowercase().contains("tip"));
        if let Some((_, t)) = named.or(leaves.last()) {
            return Ok(*t);
        }
        let o = joint.origin();
        if let [Part {
            at,
            primitive: Primitive::Capsule { half_length, .. },
            ..
        }] = last
        {
            let (a, b) = capsule_ends(at, *half_length);
            return Ok(if (a - o).norm() > (b - o).norm() { a } else { b });
        }
        if last.is_empty() {
            return Err(UrdfReason::NoTip {
                leaf: self.robot.links[chain.leaf].name.clone(),
            }
            .into());
        }
        let solid = solid_parts(last)?;
        let reach = solid.reach_from(&o);
        let dir = last
            .iter()
            .map(|p| p.at.translation.vector - o.coords)
            .sum::<Vector3>();
        Ok(o + dir
            .try_normalize(1e-300)
            .unwrap_or_else(|| rotate(&frame.rotation, &Vector3::z()))
            * reach)
    }
}

/// A revolute joint's limits (absent or infinite ones read as `[-pi, pi]`), a continuous
/// joint's `[-pi, pi]`.
fn limits_of(joint: &urdf_rs::Joint) -> Result<(Real, Real)> {
    let pi = std::f64::consts::PI;
    if joint.joint_type == urdf_rs::JointType::Continuous {
        return Ok((-pi, pi));
    }
    let (lo, hi) = (joint.limit.lower, joint.limit.upper);
    let (lo, hi) = (
        if lo.is_finite() { lo } else { -pi },
        if hi.is_finite() { hi } else { pi },
    );
    if lo > hi {
        return Err(UrdfReason::BadLimits {
            joint: joint.name.clone(),
            lower: lo,
            upper: hi,
        }
        .into());
    }
    Ok((lo, hi))
}

/// The link's shape: the paper's capsule link when its one part is a capsule whose core runs
/// from its joint to `end` (the next joint or the fingertip), else a solid of its parts.
fn shape_of(parts: &[Part], start: &Point3, end: &Point3) -> Result<LinkShape> {
    match parts {
        [] => Ok(LinkShape::None),
        [Part {
            at,
            primitive: Primitive::Capsule { radius, half_length },
            ..
        }] => {
            let (a, b) = capsule_ends(at, *half_length);
            if (same_point(&a, start) && same_point(&b, end))
                || (same_point(&b, start) && same_point(&a, end))
            {
                Ok(LinkShape::Capsule { radius: *radius })
            } else {
                Ok(LinkShape::Solid(solid_parts(parts)?))
            }
        }
        _ => Ok(LinkShape::Solid(solid_parts(parts)?)),
    }
}

/// The parts with every cylinder whose two cap centres carry balls of its radius (URDF's way
/// of writing a capsule) replaced by that capsule, in the cylinder's place.
fn capsules_of(parts: &[Part]) -> Vec<Part> {
    // First the matches: each cylinder takes the first free ball on each of its caps.
    let mut taken = vec![false; parts.len()];
    let mut capsule = vec![false; parts.len()];
    for (i, part) in parts.iter().enumerate() {
        let Primitive::Cylinder { radius, half_length } = &part.primitive else {
            continue;
        };
        let (a, b) = capsule_ends(&part.at, *half_length);
        let ball_at = |c: &Point3, taken: &[bool]| {
            parts.iter().enumerate().position(|(k, q)| {
                !taken[k]
                    && matches!(q.primitive, Primitive::Ball { radius: r } if (r - radius).abs() <= SAME_POINT * radius.abs())
                    && same_point(&Point3::from(q.at.translation.vector), c)
            })
        };
        let Some(ka) = ball_at(&a, &taken) else {
            continue;
        };
        taken[ka] = true;
        match ball_at(&b, &taken) {
            Some(kb) => {
                taken[kb] = true;
                capsule[i] = true;
            }
            None => taken[ka] = false,
        }
    }
    // Then the parts in their order, the capsules in their cylinders' places.
    parts
        .iter()
        .enumerate()
        .filter(|&(k, _)| !taken[k])
        .map(|(k, p)| match p.primitive {
            Primitive::Cylinder { radius, half_length } if capsule[k] => Part {
                at: p.at,
                primitive: Primitive::Capsule { radius, half_length },
                built: None,
            },
            _ => p.clone(),
        })
        .collect()
}

fn capsule_ends(at: &Isometry3, half_length: Real) -> (Point3, Point3) {
    let z = rotate(&at.rotation, &Vector3::z()) * half_length;
    let c = Point3::from(at.translation.vector);
    (c - z, c + z)
}

/// The palm's geometry from the palm body's collisions (a cylinder with balls on its caps read
/// as the capsule it describes, as on a link); `None` without any.
pub(super) fn palm_solid(parts: &[Part]) -> Result<Option<LinkSolid>> {
    if parts.is_empty() {
        return Ok(None);
    }
    solid_parts(&capsules_of(parts)).map(Some)
}

fn solid_parts(parts: &[Part]) -> Result<LinkSolid> {
    let built: Vec<_> = parts.iter().map(|p| p.built.clone()).collect();
    LinkSolid::with_built(
        parts
            .iter()
            .map(|p| LinkPart {
                pose: p.at,
                primitive: p.primitive.clone(),
            })
            .collect(),
        &built,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(at: Isometry3, primitive: Primitive) -> Part {
        Part {
            at,
            primitive,
            built: None,
        }
    }

    fn kinds(parts: &[Part]) -> Vec<(Isometry3, Primitive)> {
        parts.iter().map(|p| (p.at, p.primitive.clone())).collect()
    }

    #[test]
    fn a_cylinder_with_balls_on_its_caps_is_a_capsule_in_any_order() {
        let at = Isometry3::translation(0.0, 0.0, 0.05);
        let cylinder = Primitive::Cylinder {
            radius: 0.01,
            half_length: 0.05,
        };
        let cyl = part(at, cylinder);
        let ball =
            |z: Real, r: Real| part(Isometry3::translation(0.0, 0.0, z), Primitive::Ball { radius: r });
        let capsule = vec![(
            at,
            Primitive::Capsule {
                radius: 0.01,
                half_length: 0.05,
            },
        )];
        for parts in [
            vec![cyl.clone(), ball(0.0, 0.01), ball(0.1, 0.01)],
            vec![ball(0.1, 0.01), cyl.clone(), ball(0.0, 0.01)],
            vec![ball(0.0, 0.01), ball(0.1, 0.01), cyl.clone()],
        ] {
            assert_eq!(kinds(&capsules_of(&parts)), capsule);
        }
        // A ball of another radius, or off the cap, leaves the parts as they are.
        for parts in [
            vec![cyl.clone(), ball(0.0, 0.012), ball(0.1, 0.01)],
            vec![cyl.clone(), ball(0.0, 0.01), ball(0.09, 0.01)],
            vec![cyl.clone(), ball(0.0, 0.01)],
        ] {
            assert_eq!(kinds(&capsules_of(&parts)), kinds(&parts));
        }
        // A third ball stays beside the capsule.
        let extra = ball(0.2, 0.02);
        let parts = vec![extra.clone(), cyl, ball(0.0, 0.01), ball(0.1, 0.01)];
        assert_eq!(
            kinds(&capsules_of(&parts)),
            vec![(extra.at, extra.primitive), capsule[0].clone()]
        );
    }
}
