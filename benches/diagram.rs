//! Whole force-flow diagrams (geometry included): fig8b and fig12 at N = 40 on the fast path,
//! one thread and all threads; the clarabel path at N = 10 (it takes seconds at N = 40; see the
//! bench_report example for the same-run ratio at N = 40).
use criterion::{criterion_group, criterion_main, Criterion};
use forceflow::diagram::{force_flow, Scene};
use forceflow::paper;
use forceflow::wrench::Method;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("diagram");
    g.sample_size(20);
    for name in ["fig8b", "fig12"] {
        let fig = paper::figure(name).expect("preset");
        let (scene, grid, axes) = (fig.valid_scene(), fig.grid(40), fig.axes());
        let serial = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("a one-thread pool");
        g.bench_function(format!("{name}_n40_fast_serial"), |b| {
            b.iter(|| serial.install(|| force_flow(&scene, &grid, &axes)))
        });
        g.bench_function(format!("{name}_n40_fast_parallel"), |b| {
            b.iter(|| force_flow(&scene, &grid, &axes))
        });
        let reference = Scene {
            method: Method::Clarabel,
            ..fig.scene()
        }
        .validate()
        .expect("valid preset");
        let small = fig.grid(10);
        g.bench_function(format!("{name}_n10_clarabel_serial"), |b| {
            b.iter(|| serial.install(|| force_flow(&reference, &small, &axes)))
        });
        g.bench_function(format!("{name}_n10_fast_serial"), |b| {
            b.iter(|| serial.install(|| force_flow(&scene, &small, &axes)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
