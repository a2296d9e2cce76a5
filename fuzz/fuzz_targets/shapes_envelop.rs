//! Shape constructors, the enveloping posture, Phi and Theorem 1 on random shapes and poses.
#![no_main]
use arbitrary::Arbitrary;
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::GraspState;
use forceflow::math::{Isometry3, Point3, Rotation3, Vector3};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
enum Kind {
    Sphere(f64),
    Tsuzumi(f64, f64, f64),
    Cylinder(f64, f64),
    Hull(Vec<[f64; 3]>),
    Mesh(Vec<[f64; 3]>, Vec<[u32; 3]>),
}

#[derive(Arbitrary, Debug)]
struct Input {
    kind: Kind,
    p_g: [f64; 3],
    axis_angle: [f64; 3],
}

fuzz_target!(|input: Input| {
    let shape = match input.kind {
        Kind::Sphere(r) => Shape::sphere(r),
        Kind::Tsuzumi(r, big, h) => Shape::tsuzumi(r, big, h),
        Kind::Cylinder(r, h) => Shape::cylinder(r, h),
        Kind::Hull(p) => Shape::convex_hull(&p.into_iter().take(64).map(Point3::from).collect::<Vec<_>>()),
        Kind::Mesh(v, t) => Shape::mesh(
            &v.into_iter().take(64).map(Point3::from).collect::<Vec<_>>(),
            &t.into_iter().take(128).collect::<Vec<_>>(),
        ),
    };
    let Ok(shape) = shape else { return };
    let rot = Rotation3::from_scaled_axis(Vector3::from(input.axis_angle));
    let Ok(obj) = Object::try_new(shape, Isometry3::from_parts(Point3::from(input.p_g).coords.into(), rot), Vector3::new(0.0, 0.0, -1.0)) else {
        return;
    };
    if let Envelopment::Posture(p) = envelop(&forceflow::paper::hand(), &obj, &EnvelopOptions::default()) {
        let state = GraspState::from_posture(p, &forceflow::paper::torques(), forceflow::paper::friction(), obj.weight(), obj.center_of_gravity());
        if let Ok(phi) = forceflow::wrench::Phi::new(&state) {
            let _ = forceflow::sliding::sliding_test(&[phi], &[Vector3::z_axis()], Default::default());
        }
    }
});
