//! Postures of the paper hand (capsule links, the closing rule) on objects an orientation set
//! produces: the concave tsuzumi tilted out of the analytic case (the meridian fast path) and
//! untilted (closed form), the robust figures' orientation set, and a convex mesh of about 4k
//! triangles. First it prints the spread over 162 single tilted postures.
//!
//! `cargo bench --bench postures`
use criterion::{criterion_group, criterion_main, Criterion};
use forceflow::certify::Certification;
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::math::{Isometry3, Point3, Rotation3, Vector3};
use forceflow::paper;
use std::hint::black_box;
use std::time::Instant;

/// A convex ellipsoid hull of `n x 2n` points (about `4 n^2` triangles).
fn ellipsoid(n: usize) -> Shape {
    let mut pts = Vec::new();
    for i in 1..n {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..2 * n {
            let ph = std::f64::consts::PI * j as f64 / n as f64;
            pts.push(Point3::new(
                0.2 * th.sin() * ph.cos(),
                0.26 * th.cos(),
                0.2 * th.sin() * ph.sin(),
            ));
        }
    }
    pts.push(Point3::new(0.0, 0.26, 0.0));
    pts.push(Point3::new(0.0, -0.26, 0.0));
    Shape::convex_hull(&pts).expect("a convex hull")
}

/// The spread over single postures: the six tilts `R_y(b) R_x(a)`, `a = +-5`, `b` in `{-5, 0,
/// 5}` degrees, of the tsuzumi at 27 centres (162 postures), each timed alone (best of three
/// runs of 200 repetitions), printed as mean, median, 90th percentile and slowest.
fn spread() {
    let hand = paper::hand();
    let opts = EnvelopOptions::default();
    let tilts = Certification::tilts(&[-5.0, 5.0], &[-5.0, 0.0, 5.0]).expect("finite tilts");
    let mut times = Vec::new();
    for x in [-0.03, 0.02, 0.05] {
        for y in [-0.02, 0.01, 0.04] {
            for z in [-0.3, -0.26, -0.24] {
                let p = Point3::new(x, y, z);
                let tsuzumi = paper::tsuzumi(0.1, p).expect("preset");
                for r in tilts.orientations() {
                    let obj = tsuzumi.placed(&p, r);
                    assert!(matches!(envelop(&hand, &obj, &opts), Envelopment::Posture(_)));
                    let us = (0..3)
                        .map(|_| {
                            let t = Instant::now();
                            for _ in 0..200 {
                                black_box(envelop(&hand, black_box(&obj), &opts));
                            }
                            t.elapsed().as_secs_f64() * 1e6 / 200.0
                        })
                        .fold(f64::INFINITY, f64::min);
                    times.push(us);
                }
            }
        }
    }
    times.sort_by(f64::total_cmp);
    let n = times.len();
    let mean = times.iter().sum::<f64>() / n as f64;
    println!(
        "posture spread, tilted tsuzumi, {n} postures: mean {mean:.1} us, median {:.1} us, 90th percentile {:.1} us, slowest {:.1} us, {} over 20 us",
        times[n / 2],
        times[n * 9 / 10],
        times[n - 1],
        times.iter().filter(|&&t| t > 20.0).count()
    );
}

fn bench(c: &mut Criterion) {
    spread();
    let hand = paper::hand();
    let opts = EnvelopOptions::default();
    let p_g = Point3::new(0.02, 0.01, -0.26);
    let tsuzumi = paper::tsuzumi(0.1, p_g).expect("preset");
    let tilted = tsuzumi.placed(
        &p_g,
        &Rotation3::from_axis_angle(&Vector3::x_axis(), 2f64.to_radians()),
    );
    assert!(matches!(envelop(&hand, &tilted, &opts), Envelopment::Posture(_)));
    c.bench_function("posture: tsuzumi tilted 2 deg (meridian path)", |b| {
        b.iter(|| black_box(envelop(&hand, black_box(&tilted), &opts)))
    });
    // The orientation set of the robust figures (R_y(b) R_x(a), a and b in {-5, 0, 5} degrees,
    // the untilted one left out: closed form) at three centres: one posture per iteration, in
    // turn, so the time is the mean per posture.
    let mut set = Vec::new();
    for p in [
        p_g,
        Point3::new(-0.03, 0.04, -0.3),
        Point3::new(0.05, -0.02, -0.24),
    ] {
        for r in Certification::paper_tilts().orientations() {
            if *r != Rotation3::identity() {
                set.push(tsuzumi.placed(&p, r));
            }
        }
    }
    let mut next = 0;
    c.bench_function("posture: tsuzumi, the robust tilts (mean of 24)", |b| {
        b.iter(|| {
            next = (next + 1) % set.len();
            black_box(envelop(&hand, black_box(&set[next]), &opts))
        })
    });
    c.bench_function("posture: tsuzumi untilted (closed form)", |b| {
        b.iter(|| black_box(envelop(&hand, black_box(&tsuzumi), &opts)))
    });
    let shape = ellipsoid(32);
    let mesh =
        Object::try_new(shape, Isometry3::translation(0.0, 0.0, -0.25), paper::weight()).expect("finite");
    assert!(matches!(envelop(&hand, &mesh, &opts), Envelopment::Posture(_)));
    c.bench_function("posture: convex mesh, about 4k triangles", |b| {
        b.iter(|| black_box(envelop(&hand, black_box(&mesh), &opts)))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
