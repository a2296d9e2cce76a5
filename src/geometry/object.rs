//! The object: a shape at a pose with its weight, and the tilt grids that turn it.

use super::shapes::shape::Shape;
use crate::error::{check_finite, Result, Subject};
use crate::math::{Isometry3, Point3, Real, Rotation3, UnitVector3, Vector3};

/// An object: a shape placed at a pose (its local origin is the centre of gravity `p_G`), and
/// its weight force `Mg`.
///
/// Fields are private: every object comes from [`Object::try_new`], so its pose and weight are
/// finite.
#[derive(Clone, Debug)]
pub struct Object {
    pub(in crate::geometry) shape: Shape,
    pub(in crate::geometry) pose: Isometry3,
    pub(in crate::geometry) weight: Vector3,
}

impl Object {
    /// A validated object.
    ///
    /// # Errors
    /// A non-finite pose or weight.
    pub fn try_new(shape: Shape, pose: Isometry3, weight: Vector3) -> Result<Self> {
        check_finite(
            Subject::Named("object position"),
            pose.translation.vector.as_slice(),
        )?;
        check_finite(
            Subject::Named("object orientation"),
            pose.rotation.coords.as_slice(),
        )?;
        check_finite(Subject::Weight, weight.as_slice())?;
        Ok(Self { shape, pose, weight })
    }

    /// The shape, in its local frame.
    #[must_use]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// Local frame to world: translation `p_G`, rotation the object's orientation.
    #[must_use]
    pub fn pose(&self) -> &Isometry3 {
        &self.pose
    }

    /// The weight force `Mg` (N), applied at `p_G`.
    #[must_use]
    pub fn weight(&self) -> Vector3 {
        self.weight
    }

    /// The centre of gravity `p_G`.
    #[must_use]
    pub fn center_of_gravity(&self) -> Point3 {
        Point3::from(self.pose.translation.vector)
    }

    /// The same object moved to `p_g` with `orientation` (both finite: the caller's scene was
    /// validated).
    #[must_use]
    pub fn placed(&self, p_g: &Point3, orientation: &Rotation3) -> Self {
        Self {
            shape: self.shape.clone(),
            pose: Isometry3::from_parts(p_g.coords.into(), *orientation),
            weight: self.weight,
        }
    }
}

/// A tilt grid: every product `R(axes[0], t0) * R(axes[1], t1) * ...` over `angles` per axis.
/// With one axis, one rotation per angle. Include `0.0` in `angles` to keep the nominal pose.
#[must_use]
pub fn tilt_grid(axes: &[UnitVector3], angles: &[Real]) -> Vec<Rotation3> {
    let mut out = vec![Rotation3::identity()];
    for a in axes {
        out = out
            .iter()
            .flat_map(|r| angles.iter().map(move |t| r * Rotation3::from_axis_angle(a, *t)))
            .collect();
    }
    out
}
