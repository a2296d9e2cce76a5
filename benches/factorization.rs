//! The dense factorization of coupled blocks (the LP duals of the torque rows): nalgebra's LU
//! against faer's at the block sizes real hands produce, to place `FAER_MIN_ROWS`.
//!
//! `cargo bench --bench factorization`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::linalg::solvers::Solve;
use std::hint::black_box;

fn system(m: usize) -> (nalgebra::DMatrix<f64>, nalgebra::DVector<f64>) {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let a = nalgebra::DMatrix::from_fn(m, m, |i, j| next() + if i == j { 2.0 } else { 0.0 });
    let b = nalgebra::DVector::from_fn(m, |_, _| next());
    (a, b)
}

fn lu(c: &mut Criterion) {
    let mut g = c.benchmark_group("block_lu_solve");
    for m in [6usize, 20, 40, 50, 64, 80, 96] {
        let (a, b) = system(m);
        g.bench_with_input(BenchmarkId::new("nalgebra", m), &m, |bench, _| {
            bench.iter(|| black_box(a.clone().lu().solve(&b)));
        });
        g.bench_with_input(BenchmarkId::new("faer", m), &m, |bench, _| {
            bench.iter(|| {
                let fa = faer::MatRef::from_column_major_slice(a.as_slice(), m, m);
                let mut rhs = faer::Mat::<f64>::from_fn(m, 1, |i, _| b[i]);
                fa.partial_piv_lu().solve_in_place(&mut rhs);
                black_box(rhs)
            });
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_millis(700)).warm_up_time(std::time::Duration::from_millis(200));
    targets = lu
}
criterion_main!(benches);
