//! Link collision geometry: the paper's capsules around the link segment, and solids made of
//! primitives and meshes (what real hands and their URDF files describe).

use crate::error::{check_finite, Error, Result, Subject};
use crate::math::{parry_pose, pv, Isometry3, Point3, Real, Vector3};
use parry3d_f64::shape::SharedShape;
use std::sync::Arc;

/// One collision primitive of a link, in its own frame (`LinkPart::pose` places it).
///
/// Cylinders and capsules run along their local `z` axis, centred on the origin (the URDF
/// convention); boxes are centred on the origin.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Primitive {
    /// A box with these half extents (m).
    Cuboid {
        /// Half extents along local x, y, z (m).
        half_extents: Vector3,
    },
    /// A cylinder along local `z`.
    Cylinder {
        /// Radius (m).
        radius: Real,
        /// Half of its length (m).
        half_length: Real,
    },
    /// A capsule along local `z`: the segment `|z| <= half_length` grown by `radius`.
    Capsule {
        /// Radius (m).
        radius: Real,
        /// Half of its core segment's length (m).
        half_length: Real,
    },
    /// A ball.
    Ball {
        /// Radius (m).
        radius: Real,
    },
    /// The convex hull of these points.
    ConvexHull {
        /// Points in the part's frame (m).
        points: Vec<Point3>,
    },
    /// A triangle mesh (its contacts are found triangle by triangle).
    TriMesh {
        /// Vertices in the part's frame (m).
        vertices: Vec<Point3>,
        /// Triangles as vertex indices.
        triangles: Vec<[u32; 3]>,
    },
}

/// A primitive placed in the hand frame at zero joint angles.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkPart {
    /// Where the primitive sits, in the hand frame with every joint at zero.
    pub pose: Isometry3,
    /// The primitive.
    pub primitive: Primitive,
}

/// A link solid: one or more primitives (URDF allows several `<collision>` elements per link),
/// described in the hand frame at zero joint angles. At joint angles `q` the solid moves with
/// its link, like the link's segment.
///
/// Built only by [`LinkSolid::try_new`], which validates every primitive and builds its parry
/// shape once.
#[derive(Clone, Debug)]
pub struct LinkSolid {
    parts: Vec<LinkPart>,
    shapes: Arc<[SharedShape]>,
}

impl PartialEq for LinkSolid {
    fn eq(&self, other: &Self) -> bool {
        self.parts == other.parts
    }
}

fn bad(reason: String) -> Error {
    Error::InvalidShape { reason }
}

fn positive(what: &str, v: Real) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(bad(format!("link {what} {v} must be positive and finite")))
    }
}

impl Primitive {
    pub(crate) fn build(&self) -> Result<SharedShape> {
        Ok(match self {
            Primitive::Cuboid { half_extents: h } => {
                for v in h.iter() {
                    positive("box half extent", *v)?;
                }
                SharedShape::cuboid(h.x, h.y, h.z)
            }
            Primitive::Cylinder { radius, half_length } => {
                positive("cylinder radius", *radius)?;
                positive("cylinder half length", *half_length)?;
                SharedShape::cylinder(*half_length, *radius)
            }
            Primitive::Capsule { radius, half_length } => {
                positive("capsule radius", *radius)?;
                if !(half_length.is_finite() && *half_length >= 0.0) {
                    return Err(bad(format!(
                        "link capsule half length {half_length} must be >= 0"
                    )));
                }
                SharedShape::capsule_z(*half_length, *radius)
            }
            Primitive::Ball { radius } => {
                positive("ball radius", *radius)?;
                SharedShape::ball(*radius)
            }
            Primitive::ConvexHull { points } => {
                for p in points {
                    check_finite(Subject::Named("link hull point"), p.coords.as_slice())?;
                }
                let pts: Vec<_> = points.iter().map(pv).collect();
                SharedShape::convex_hull(&pts).ok_or_else(|| bad("link convex hull is degenerate".into()))?
            }
            Primitive::TriMesh { vertices, triangles } => {
                for p in vertices {
                    check_finite(Subject::Named("link mesh vertex"), p.coords.as_slice())?;
                }
                if triangles.is_empty() {
                    return Err(bad("link mesh has no triangles".into()));
                }
                if triangles.iter().flatten().any(|&i| i as usize >= vertices.len()) {
                    return Err(bad("link mesh index out of range".into()));
                }
                SharedShape::trimesh(vertices.iter().map(pv).collect(), triangles.clone())
                    .map_err(|e| bad(format!("link mesh: {e}")))?
            }
        })
    }
}

/// Parry's cylinders run along local `y`; ours (URDF's) along `z`.
pub(crate) fn part_frame(part: &LinkPart) -> Isometry3 {
    match part.primitive {
        Primitive::Cylinder { .. } => {
            part.pose
                * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
        }
        _ => part.pose,
    }
}

impl LinkSolid {
    /// A solid from its parts.
    ///
    /// # Errors
    /// No parts, a non-finite pose, or an invalid primitive ([`Error::InvalidShape`]).
    pub fn try_new(parts: Vec<LinkPart>) -> Result<Self> {
        Self::with_built(parts, &[])
    }

    /// [`LinkSolid::try_new`] with some parts' parry shapes already built (`built[k]` for part
    /// `k`, when `Some`): a mesh that several links share is built once. The caller vouches
    /// that each built shape is its part's primitive.
    pub(crate) fn with_built(parts: Vec<LinkPart>, built: &[Option<SharedShape>]) -> Result<Self> {
        if parts.is_empty() {
            return Err(bad("a link solid needs at least one part".into()));
        }
        let shapes = parts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                check_finite(
                    Subject::Named("link part position"),
                    p.pose.translation.vector.as_slice(),
                )?;
                check_finite(
                    Subject::Named("link part orientation"),
                    p.pose.rotation.coords.as_slice(),
                )?;
                match built.get(k) {
                    Some(Some(shape)) => Ok(shape.clone()),
                    _ => p.primitive.build(),
                }
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            parts,
            shapes: shapes.into(),
        })
    }

    /// The parts, in the hand frame at zero angles.
    #[must_use]
    pub fn parts(&self) -> &[LinkPart] {
        &self.parts
    }

    /// Whether `p` (hand frame, zero angles) lies inside the solid: inside one of its parts, a
    /// mesh part as parry's point query decides it (meaningful for a closed mesh).
    #[must_use]
    pub fn contains(&self, p: &Point3) -> bool {
        self.shapes()
            .any(|(frame, _, s)| s.contains_point(&parry_pose(&frame), pv(p)))
    }

    /// Each part's parry shape with its frame at zero angles (cylinders turned to parry's axis).
    pub(crate) fn shapes(&self) -> impl Iterator<Item = (Isometry3, &LinkPart, &SharedShape)> {
        self.parts
            .iter()
            .zip(self.shapes.iter())
            .map(|(p, s)| (part_frame(p), p, s))
    }

    /// The largest distance from `o` of any point of the solid (from parry's bounding spheres).
    pub(crate) fn reach_from(&self, o: &Point3) -> Real {
        self.shapes()
            .map(|(frame, _, s)| {
                let bs = s.compute_bounding_sphere(&parry_pose(&frame));
                let c = Point3::new(bs.center.x, bs.center.y, bs.center.z);
                (c - o).norm() + bs.radius
            })
            .fold(0.0, Real::max)
    }

    /// The same solid after a rigid motion of the hand.
    #[must_use]
    pub fn transformed(&self, iso: &Isometry3) -> Self {
        Self {
            parts: self
                .parts
                .iter()
                .map(|p| LinkPart {
                    pose: iso * p.pose,
                    primitive: p.primitive.clone(),
                })
                .collect(),
            shapes: self.shapes.clone(),
        }
    }
}

/// The collision shape of a link.
///
/// Capsules around the link's segment take the analytic contact paths (the paper's hand);
/// solids take parry's contact queries.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum LinkShape {
    /// The capsule of `radius` around the link's segment.
    Capsule {
        /// Capsule radius (m).
        radius: Real,
    },
    /// A solid of primitives and meshes, in the hand frame at zero angles.
    Solid(LinkSolid),
    /// No collision geometry (a URDF link without `<collision>`): the link never touches.
    None,
}
