//! Whole force-flow diagrams (geometry included): fig8b and fig12 at N = 40 on the fast path,
//! one thread and all threads; the clarabel path at N = 10 (it takes seconds at N = 40; see the
//! bench_report example for the same-run ratio at N = 40); the coupled BH8-class hand at
//! N = 24 beside fig12 at N = 24.
use criterion::{criterion_group, criterion_main, Criterion};
use forceflow::diagram::{force_flow, Scene};
use forceflow::paper;
use forceflow::wrench::Method;

#[path = "../examples/common/hands.rs"]
#[allow(dead_code)]
mod hands;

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

/// The coupled BH8-class hand (8 joints, 4 actuators, the spread held) around a sphere at
/// 24 x 24, against the uncoupled paper figure fig12 at 24 x 24, one thread each: the time per
/// cell of a coupled diagram.
fn coupled(c: &mut Criterion) {
    let (scene, grid, axes) = hands::bh8_scene(24).expect("the shipped hand");
    let fig = paper::figure("fig12").expect("preset");
    let (paper_scene, paper_grid, paper_axes) = (fig.valid_scene(), fig.grid(24), fig.axes());
    let serial = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let mut g = c.benchmark_group("coupled_diagram");
    g.sample_size(20);
    g.bench_function("bh8_coupled_n24_serial", |b| {
        b.iter(|| serial.install(|| force_flow(&scene, &grid, &axes)))
    });
    g.bench_function("fig12_n24_serial", |b| {
        b.iter(|| serial.install(|| force_flow(&paper_scene, &paper_grid, &paper_axes)))
    });
    g.finish();
}

criterion_group!(benches, bench, coupled);
criterion_main!(benches);
