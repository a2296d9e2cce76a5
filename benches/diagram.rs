//! Whole force-flow diagrams (geometry included): fig8b and fig12 at N = 40 on the fast path,
//! one thread and all threads; the clarabel path at N = 10 (it takes seconds at N = 40; see the
//! bench_report example for the same-run ratio at N = 40).
use criterion::{criterion_group, criterion_main, Criterion};
use forceflow::{force_flow, paper, Method, Scene};

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("diagram");
    g.sample_size(20);
    for name in ["fig8b", "fig12"] {
        let fig = paper::figure(name).expect("preset");
        let (scene, grid, axes) = (fig.scene(), fig.grid(40), fig.axes());
        g.bench_function(format!("{name}_n40_fast_serial"), |b| {
            b.iter(|| force_flow(&scene, &grid, &axes, false))
        });
        g.bench_function(format!("{name}_n40_fast_parallel"), |b| {
            b.iter(|| force_flow(&scene, &grid, &axes, true))
        });
        let reference = Scene {
            method: Method::Clarabel,
            ..fig.scene()
        };
        let small = fig.grid(10);
        g.bench_function(format!("{name}_n10_clarabel_serial"), |b| {
            b.iter(|| force_flow(&reference, &small, &axes, false))
        });
        g.bench_function(format!("{name}_n10_fast_serial"), |b| {
            b.iter(|| force_flow(&scene, &small, &axes, false))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
