//! One snapshot's twelve extremes: the per-finger simplex against clarabel.
use criterion::{criterion_group, criterion_main, Criterion};
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object};
use forceflow::math::Point3;
use forceflow::paper;
use forceflow::wrench::{Method, Phi};
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;
use common::{grasp_state, uv_sphere};

fn phi_of(obj: &Object) -> Phi {
    let Envelopment::Posture(p) = envelop(&paper::hand(), obj, &EnvelopOptions::default()) else {
        panic!("the benchmark point lies in U_G")
    };
    Phi::new(&grasp_state(&p, &paper::torques(), paper::friction(), obj)).expect("valid posture")
}

fn bench(c: &mut Criterion) {
    let phi = phi_of(&paper::tsuzumi(0.1, Point3::new(0.02, 0.04, -0.22)).expect("preset"));
    let mut g = c.benchmark_group("extremes_fig12_cell");
    g.bench_function("simplex", |b| {
        b.iter(|| black_box(&phi).extremes_with(Method::Simplex))
    });
    g.sample_size(20);
    g.bench_function("clarabel", |b| {
        b.iter(|| black_box(&phi).extremes_with(Method::Clarabel))
    });
    g.finish();
    let hand = paper::hand();
    let sphere = paper::sphere(Point3::new(0.02, 0.03, -0.26));
    let tsuzumi = paper::tsuzumi(0.1, Point3::new(0.02, 0.04, -0.22)).expect("preset");
    c.bench_function("envelop_sphere", |b| {
        b.iter(|| envelop(&hand, black_box(&sphere), &EnvelopOptions::default()))
    });
    c.bench_function("envelop_tsuzumi", |b| {
        b.iter(|| envelop(&hand, black_box(&tsuzumi), &EnvelopOptions::default()))
    });
    // A mesh: the sphere as a 64 x 32 UV mesh, through parry (scan-and-bisect path).
    let mesh =
        Object::try_new(uv_sphere(paper::R, 32), *sphere.pose(), paper::weight()).expect("mesh object");
    let mut g = c.benchmark_group("envelop_mesh");
    g.sample_size(10);
    g.bench_function("uv_sphere_4k_triangles", |b| {
        b.iter(|| envelop(&hand, black_box(&mesh), &EnvelopOptions::default()))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
