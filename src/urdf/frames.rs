//! URDF origins as rigid motions, with quarter turns kept exact.

use crate::error::{Result, UrdfReason};
use crate::math::{Isometry3, Real, Rotation3, Vector3};

/// Rotation from URDF's roll-pitch-yaw (`R = Rz(yaw) Ry(pitch) Rx(roll)`), snapped to a signed
/// permutation when within `1e-12` of one.
fn rotation(rpy: [Real; 3]) -> Rotation3 {
    let r = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
    let m = r.matrix();
    let near_unit = |v: Real| v.abs() <= 1e-12 || (v.abs() - 1.0).abs() <= 1e-12;
    if m.iter().all(|&v| near_unit(v)) {
        let snapped = m.map(|v| if v.abs() <= 1e-12 { 0.0 } else { v.signum() });
        Rotation3::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(snapped))
    } else {
        Rotation3::from_rotation_matrix(&r)
    }
}

/// A URDF `<origin>` as a rigid motion.
///
/// # Errors
/// [`UrdfReason::NonFiniteOrigin`].
pub(super) fn pose(p: &urdf_rs::Pose) -> Result<Isometry3> {
    let (xyz, rpy) = (p.xyz.0, p.rpy.0);
    if !xyz.iter().chain(&rpy).all(|v| v.is_finite()) {
        return Err(UrdfReason::NonFiniteOrigin.into());
    }
    Ok(Isometry3::from_parts(Vector3::from(xyz).into(), rotation(rpy)))
}

/// Rotates a vector by a (snapped) rotation: exact for signed permutations.
pub(super) fn rotate(r: &Rotation3, v: &Vector3) -> Vector3 {
    r.to_rotation_matrix() * v
}

/// Composes two rigid motions, rotating translations by the snapped matrix (exact for the
/// quarter turns and identities of hand files).
pub(super) fn compose(a: &Isometry3, b: &Isometry3) -> Isometry3 {
    let t = a.translation.vector + rotate(&a.rotation, &b.translation.vector);
    let r = if b.rotation == Rotation3::identity() {
        a.rotation
    } else if a.rotation == Rotation3::identity() {
        b.rotation
    } else {
        a.rotation * b.rotation
    };
    Isometry3::from_parts(t.into(), r)
}
