//! Timing table of force-flow diagrams, fast path (per-finger simplex) against the reference
//! path (clarabel), geometry included, measured in one run:
//!
//! `cargo run --release --example bench_report [-- --json] [--n N] [--reps R]`
//!
//! With `--chain` it prints only `{"chain_us": T}`: one grasp of the paper hand at given angles
//! (posture, Phi, Theorem 1 along x, y, z), the reference of the Python package's speed rows.
//!
//! For fig8b and fig12 at N = 40 it prints cells, the total time on the fast path (best of R
//! runs, one thread), on the clarabel path (one run, one thread), their ratio, the time per cell,
//! and the fast path on all threads. It then times torque synthesis on the concave tsuzumi: one
//! pipe evaluation with the paper sampling (485 samples) on one thread, from scratch and
//! prepared, and the 41 x 41 torque atlas on all threads (candidates prepared), and fig12 under
//! the exact Coulomb cone and certified over the 9 tilts of the robust figures (one thread,
//! best of R). With `--json` the last line is one JSON object for fig12 on one thread with those
//! timings too (`pipe_ms`, `pipe_prepared_ms`, `atlas_s`, `exact_ms`, `robust_ms`), and the
//! coupled BH8-class figure against fig12, both at 24 x 24 on one thread, timed alternately
//! (`coupled_bh8_ms`, `fig12_n24_ms`), and against fig8b the same way (`fig8b_n24_ms`), and
//! fig12 under a 5 % torque box (`box_ms`, target within 1.5 x of `fast_ms`).

mod common;

use forceflow::diagram::{force_flow, Scene, ValidScene};
use forceflow::math::{Point3, Vector3};
use forceflow::paper;
use forceflow::pipe::{transition_stability, VirtualPipe};
use forceflow::sliding::Sense;
use forceflow::synthesis::{torque_atlas, MarginWorkspace};
use forceflow::wrench::Method;
use std::time::Instant;

/// Torque synthesis on the concave tsuzumi (fig12 scene): one pipe with the paper sampling (485
/// samples) on one thread, from scratch and prepared, the 41 x 41 atlas on all threads, and the
/// proof over the box to 1e-3 N (branch and bound alone, no incumbent): `(pipe_ms, margin_ms,
/// atlas_s, proof_s, proof_gap)`.
fn time_synthesis(one: &rayon::ThreadPool, reps: usize) -> (f64, f64, f64, f64, f64) {
    let scene = paper::figure("fig12").expect("preset").valid_scene();
    let template = VirtualPipe {
        base: Point3::origin(),
        t: Vector3::z_axis(),
        radius: 0.0,
        z_range: (-0.23, -0.21),
        goal: Sense::Positive,
    };
    let pipe = VirtualPipe {
        base: Point3::new(0.04, 0.0, 0.0),
        radius: 0.09,
        ..template
    };
    let best = |f: &dyn Fn() -> f64| (0..reps).map(|_| f()).fold(f64::INFINITY, f64::min);
    let scratch = best(&|| {
        let t = Instant::now();
        one.install(|| transition_stability(&scene, &pipe, &common::PAPER_PIPE_SAMPLING))
            .expect("valid pipe");
        t.elapsed().as_secs_f64() * 1e3
    });
    let prepared = forceflow::synthesis::PreparedPipe::new(&scene, &pipe, &common::PAPER_PIPE_SAMPLING)
        .expect("valid pipe");
    let torques = paper::torques().into();
    let margin = best(&|| {
        let t = Instant::now();
        prepared
            .margin(&torques, Method::Auto, None, &mut MarginWorkspace::default())
            .expect("valid command");
        t.elapsed().as_secs_f64() * 1e3
    });
    let t = Instant::now();
    let candidates = common::paper_candidates(&scene, &template).expect("preset candidates");
    let (tau1, tau2) = common::paper_atlas_grid();
    let slice = |a: f64, b: f64| forceflow::grasp::Command::Joints(vec![vec![a, b]; 3]);
    torque_atlas(&candidates, &tau1, &tau2, &slice, Method::Auto).expect("valid atlas");
    let atlas_s = t.elapsed().as_secs_f64();
    let bounds = forceflow::synthesis::TorqueBounds::shared(vec![0.05, 0.0], vec![1.5, 0.6], 3).expect("box");
    let t = Instant::now();
    let proof = forceflow::synthesis::prove_synthesis(&candidates, &bounds, &Default::default(), None)
        .expect("valid proof");
    (scratch, margin, atlas_s, t.elapsed().as_secs_f64(), proof.gap())
}

fn time_diagram(scene: &ValidScene, fig: &paper::Figure, n: usize) -> (f64, usize) {
    let t = Instant::now();
    let d = force_flow(scene, &fig.grid(n), &fig.axes()).expect("valid preset");
    (t.elapsed().as_secs_f64() * 1e3, d.cells.len())
}

/// The coupled BH8-class figure's diagram (`common::hands::bh8_scene`) and fig12's, both at
/// 24 x 24 on one thread, timed alternately (best of `reps` each): `(bh8_ms, fig12_ms)`.
fn time_coupled(one: &rayon::ThreadPool, reps: usize, figure: &str) -> (f64, f64) {
    let (bh8_scene, grid, axes) = common::hands::bh8_scene(24).expect("the shipped hand");
    let fig = paper::figure(figure).expect("preset");
    let scene = fig.valid_scene();
    let (mut bh8, mut paper_ms) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..reps {
        let t = Instant::now();
        one.install(|| force_flow(&bh8_scene, &grid, &axes))
            .expect("valid scene");
        bh8 = bh8.min(t.elapsed().as_secs_f64() * 1e3);
        paper_ms = paper_ms.min(one.install(|| time_diagram(&scene, &fig, 24).0));
    }
    (bh8, paper_ms)
}

/// One grasp of the paper hand at given angles, as `score_grasps` and the Python package's
/// single calls do it: `posture_at`, the grasp state of one torque per actuator, Phi and
/// Theorem 1 along x, y, z. Best of `reps` runs of `iters` grasps, one thread: us per grasp.
fn time_chain(iters: usize, reps: usize) -> f64 {
    time_chain_with(iters, reps, false)
}

/// [`time_chain`], with every derivative of Theorem 1's values along x, y, z (torques, mu, pose
/// and angles at the given angles) when `gradients`: us per grasp.
fn time_chain_with(iters: usize, reps: usize, gradients: bool) -> f64 {
    use forceflow::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment};
    use forceflow::grasp::GraspState;
    use forceflow::sliding::Theorem1;
    use forceflow::wrench::Phi;
    let hand = paper::hand();
    let obj = paper::sphere(Point3::new(0.02, 0.04, -0.25));
    let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
        panic!("the paper sphere is enveloped")
    };
    let torques: Vec<f64> = paper::torques().concat();
    let dirs = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()];
    let one = || {
        let posture = posture_at(&hand, &obj, &p.angles, &ContactOptions::default()).expect("the posture");
        let state = GraspState::for_hand(
            &hand,
            posture,
            &torques,
            paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
        .expect("a valid state");
        let phi = Phi::new(&state).expect("a valid Phi");
        let mut t = Theorem1::new(&dirs);
        // With gradients, the values and their optima from one batch, as score_grasps does.
        let all = if gradients {
            forceflow::sensitivity::theorem1_and_optima(&mut t, &phi, &dirs)
        } else {
            t.add(&phi, Method::Auto);
            Vec::new()
        };
        let mut sink = t.outcome(2).verdict().map_or(0.0, |v| v.min_min);
        if gradients {
            let states = std::slice::from_ref(&state);
            // The contacts' kinematics once for the three axes, as score_grasps does.
            let plan = forceflow::sensitivity::GeometryPlan::new(
                &hand,
                &obj,
                &p.angles,
                &ContactOptions::default(),
                states,
            )
            .expect("a plan");
            for o in all {
                let Ok(o) = o else {
                    continue;
                };
                sink += o.torques().map_or(0.0, |g| g.min_min.torques[0]);
                sink += o.friction(states).map_or(0.0, |g| g.0.mu);
                sink += o.geometry_planned(&plan, states).map_or(0.0, |g| g.0.pose[0]);
            }
        }
        sink
    };
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            let mut sink = 0.0;
            for _ in 0..iters {
                sink += one();
            }
            std::hint::black_box(sink);
            t.elapsed().as_secs_f64() * 1e6 / iters as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(h) = common::help(&args, common::usage::BENCH_REPORT) {
        let _ = h.emit();
        return;
    }
    let args = match common::cli::check_flags_of(&args, &["--n", "--reps"], &["--json", "--chain"]) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("bench_report: {e} (see --help)");
            std::process::exit(2);
        }
    };
    if args.iter().any(|a| a == "--chain") {
        // The Python package's speed reference (python/bench_python.py): JSON on one line.
        println!("{{\"chain_us\": {:.3}}}", time_chain(20_000, 5));
        return;
    }
    let json = args.iter().any(|a| a == "--json");
    // A count that does not parse is refused, never replaced by the default.
    let get = |name: &str, default: usize| match common::flag(&args, name) {
        None => default,
        Some(v) => v.parse().unwrap_or_else(|_| {
            eprintln!("bench_report: {name} {v:?} is not a count (see --help)");
            std::process::exit(2);
        }),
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
    // Fig. 12 under the exact Coulomb cone (nominal orientation), and certified: the model
    // diagram plus the exact cone over the 9 tilts of the robust figures, both on one thread.
    let fig = paper::figure("fig12").expect("preset");
    let exact = Scene {
        friction: fig
            .scene()
            .friction
            .with_kind(forceflow::friction::ConeKind::Exact),
        ..fig.scene()
    }
    .validate()
    .expect("valid preset");
    let exact_ms = (0..reps)
        .map(|_| one.install(|| time_diagram(&exact, &fig, n).0))
        .fold(f64::INFINITY, f64::min);
    // Fig. 12 under a 5 % torque box (every command within 5 % of each torque), one thread.
    let boxed = Scene {
        torque_tolerance: Some(forceflow::grasp::TorqueTolerance::Relative(0.05)),
        ..fig.scene()
    }
    .validate()
    .expect("valid preset");
    let box_ms = (0..reps)
        .map(|_| one.install(|| time_diagram(&boxed, &fig, n).0))
        .fold(f64::INFINITY, f64::min);
    println!(
        "fig12 under a 5 % torque box (1 thread): {box_ms:.2} ms ({:.2} x the exact command; target 1.5 x)",
        box_ms / last.map_or(f64::NAN, |l| l.2)
    );
    let cert = forceflow::certify::Certification::paper_tilts();
    let robust_ms = (0..reps)
        .map(|_| {
            one.install(|| {
                let t = Instant::now();
                forceflow::certify::certified_diagram(&fig.valid_scene(), &cert, &fig.grid(n), &fig.axes())
                    .expect("valid preset");
                t.elapsed().as_secs_f64() * 1e3
            })
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "fig12 exact Coulomb cone (1 thread): {exact_ms:.2} ms ({:.2} x the inscribed pyramid); fig12_robust (certified over 9 tilts, 1 thread): {robust_ms:.2} ms",
        exact_ms / last.map_or(f64::NAN, |l| l.2)
    );
    let (pipe_ms, margin_ms, atlas_s, proof_s, proof_gap) = time_synthesis(&one, reps);
    println!(
        "pipe (485 samples, 1 thread): {pipe_ms:.2} ms from scratch, {margin_ms:.2} ms prepared; 41 x 41 torque atlas ({threads} threads, candidates prepared): {atlas_s:.2} s; proven synthesis to 1e-3 N ({threads} threads, no incumbent): {proof_s:.2} s, gap {proof_gap:.1e} N"
    );
    let (value_us, gradients_us) = (
        time_chain_with(5000, reps, false),
        time_chain_with(5000, reps, true),
    );
    println!(
        "one grasp at given angles (posture_at, Phi, Theorem 1 along x, y, z; 1 thread): {value_us:.1} us; with every derivative (torques, mu, pose, angles): {gradients_us:.1} us, {:.2} x (target 3 x)",
        gradients_us / value_us
    );
    let (bh8_ms, fig12_24_ms) = time_coupled(&one, reps.max(5), "fig12");
    let (bh8_ms_b, fig8b_24_ms) = time_coupled(&one, reps.max(5), "fig8b");
    println!(
        "coupled BH8-class 24 x 24 (1 thread): {bh8_ms:.2} ms, fig12 24 x 24: {fig12_24_ms:.2} ms, per cell {:.2} x; {bh8_ms_b:.2} ms against fig8b 24 x 24: {fig8b_24_ms:.2} ms, {:.2} x",
        bh8_ms / fig12_24_ms,
        bh8_ms_b / fig8b_24_ms
    );
    if json {
        if let Some((name, cells, fast_ms, reference_ms)) = last {
            println!(
                "{}",
                serde_json::json!({"figure": name, "n": n, "cells": cells, "threads": 1, "fast_ms": fast_ms, "reference_ms": reference_ms,
                    "pipe_ms": pipe_ms, "pipe_prepared_ms": margin_ms, "atlas_s": atlas_s, "proof_s": proof_s, "proof_gap": proof_gap,
                    "exact_ms": exact_ms, "robust_ms": robust_ms, "box_ms": box_ms, "grasp_us": value_us, "grasp_gradients_us": gradients_us, "coupled_bh8_ms": bh8_ms, "fig12_n24_ms": fig12_24_ms, "fig8b_n24_ms": fig8b_24_ms})
            );
        }
    }
}
