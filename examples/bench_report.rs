//! Timing table of force-flow diagrams, fast path (per-finger simplex) against the reference
//! path (clarabel), geometry included, measured in one run:
//!
//! `cargo run --release --example bench_report [-- --json] [--n N] [--reps R]`
//!
//! For fig8b and fig12 at N = 40 it prints cells, the total time on the fast path (best of R
//! runs, one thread), on the clarabel path (one run, one thread), their ratio, the time per cell,
//! and the fast path on all threads. With `--json` the last line is one JSON object for fig12 on
//! one thread.

use forceflow::diagram::{force_flow, Scene, ValidScene};
use forceflow::paper;
use forceflow::wrench::Method;
use std::time::Instant;

fn time_diagram(scene: &ValidScene, fig: &paper::Figure, n: usize) -> (f64, usize) {
    let t = Instant::now();
    let d = force_flow(scene, &fig.grid(n), &fig.axes()).expect("valid preset");
    (t.elapsed().as_secs_f64() * 1e3, d.cells.len())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let json = args.iter().any(|a| a == "--json");
    let get = |name: &str, default: usize| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .and_then(|v| v.parse().ok())
            .unwrap_or(default)
    };
    let (n, reps) = (get("--n", 40), get("--reps", 5).max(1));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let threads = rayon::current_num_threads();
    println!(
        "{:<7} {:>6} {:>12} {:>14} {:>8} {:>12} {:>16}",
        "figure",
        "cells",
        "fast_ms(1t)",
        "clarabel_ms(1t)",
        "ratio",
        "us/cell",
        format!("fast_ms({threads}t)")
    );
    let mut last = None;
    for name in ["fig8b", "fig12"] {
        let fig = paper::figure(name).expect("preset");
        let fast = fig.valid_scene();
        let reference = Scene {
            method: Method::Clarabel,
            ..fig.scene()
        }
        .validate()
        .expect("valid preset");
        let (mut t_fast, mut cells) = (f64::INFINITY, 0);
        for _ in 0..reps {
            let (t, c) = one.install(|| time_diagram(&fast, &fig, n));
            t_fast = t_fast.min(t);
            cells = c;
        }
        let (t_ref, _) = one.install(|| time_diagram(&reference, &fig, n));
        let t_par = (0..reps)
            .map(|_| time_diagram(&fast, &fig, n).0)
            .fold(f64::INFINITY, f64::min);
        println!(
            "{:<7} {:>6} {:>12.2} {:>14.1} {:>8.0} {:>12.2} {:>16.2}",
            name,
            cells,
            t_fast,
            t_ref,
            t_ref / t_fast,
            1e3 * t_fast / cells as f64,
            t_par
        );
        last = Some((name, cells, t_fast, t_ref));
    }
    if json {
        if let Some((name, cells, fast_ms, reference_ms)) = last {
            println!(
                "{}",
                serde_json::json!({"figure": name, "n": n, "cells": cells, "threads": 1, "fast_ms": fast_ms, "reference_ms": reference_ms})
            );
        }
    }
}
