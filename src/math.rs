//! Scalar and linear-algebra aliases used throughout the crate (one place, as in parry).

/// The scalar type: every length is in metres, every force in newtons, every torque in N m.
pub type Real = f64;
/// A point in 3-D space (metres).
pub type Point3 = nalgebra::Point3<Real>;
/// A free vector in 3-D space.
pub type Vector3 = nalgebra::Vector3<Real>;
/// A unit vector: normals and joint axes use it so that a non-unit axis cannot be built.
pub type UnitVector3 = nalgebra::Unit<Vector3>;
/// A rotation in 3-D space.
pub type Rotation3 = nalgebra::UnitQuaternion<Real>;
/// A rigid motion (rotation followed by translation).
pub type Isometry3 = nalgebra::Isometry3<Real>;
/// A 6-D object wrench `u_o = [f_o; m_o]` (Eq. 22): force first, then moment.
pub type Wrench = nalgebra::Vector6<Real>;
/// A dynamically sized column vector (joint torques, LP variables).
pub type DVector = nalgebra::DVector<Real>;
/// A dynamically sized matrix (Jacobians, torque maps).
pub type DMatrix = nalgebra::DMatrix<Real>;

/// True when every component of `v` is finite.
pub(crate) fn all_finite(v: &[Real]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Normalizes `v`, or returns `None` for a zero, tiny or non-finite vector.
pub(crate) fn try_unit(v: Vector3) -> Option<UnitVector3> {
    if !all_finite(v.as_slice()) {
        return None;
    }
    // Scale first so that huge components cannot overflow the norm to infinity.
    let m = v.amax();
    if m < Real::MIN_POSITIVE.sqrt() {
        return None;
    }
    nalgebra::Unit::try_new(v / m, Real::EPSILON)
}

/// A point as parry's vector type.
pub(crate) fn pv(p: &Point3) -> parry3d_f64::math::Vector {
    parry3d_f64::math::Vector::new(p.x, p.y, p.z)
}

/// A parry vector as a point.
pub(crate) fn from_pv(v: parry3d_f64::math::Vector) -> Point3 {
    Point3::new(v.x, v.y, v.z)
}

/// A rigid motion as parry's pose type.
pub(crate) fn parry_pose(iso: &Isometry3) -> parry3d_f64::math::Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    parry3d_f64::math::Pose::from_parts(
        parry3d_f64::math::Vector::new(t.x, t.y, t.z),
        parry3d_f64::math::Rot3::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

/// A reproducible xorshift stream of uniform numbers in `[0, 1)` (the synthesis's starts, the
/// tests' random instances).
#[derive(Clone, Debug)]
pub(crate) struct Xorshift(u64);

impl Xorshift {
    /// The stream of `state` (non-zero: a zero state stays zero).
    pub(crate) fn new(state: u64) -> Self {
        Self(state)
    }

    /// The next number in `[0, 1)`.
    pub(crate) fn unit(&mut self) -> Real {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as Real / (1u64 << 53) as Real
    }
}

/// Tests: [`Xorshift`] from `seed` as a closure.
#[cfg(test)]
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> Real {
    let mut x = Xorshift::new(seed);
    move || x.unit()
}
