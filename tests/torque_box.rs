//! Torque error: Phi over a box of commands `tau +- delta` (the torques as bounded variables of
//! the same LP), against closed forms and against dense grids of commands in the box.
mod common;
use common::*;
use forceflow::friction::*;
use forceflow::geometry::*;
use forceflow::grasp::*;
use forceflow::math::*;
use forceflow::paper;
use forceflow::wrench::*;

const A: f64 = 0.25;

fn close(a: Option<f64>, b: f64) -> bool {
    a.is_some_and(|a| (a - b).abs() <= 1e-7 * (1.0 + b.abs()))
}

fn extremes(phi: &Phi, method: Method) -> Extremes {
    match phi.extremes_with(method) {
        PhiOutcome::Bounded(e) | PhiOutcome::Unbounded(e) => e,
        o => panic!("{o:?}"),
    }
}

#[test]
fn a_lever_under_a_torque_box_matches_the_closed_form() {
    // tau = 0.5 +- 0.1 on the lever: f_y = tau / A over [1.6, 2.4].
    for model in [
        FrictionModel::inscribed(0.3, 4).unwrap(),
        FrictionModel::try_new(0.3, 8, ConeKind::Exact).unwrap(),
    ] {
        let mut s = lever_state(0.5, model, Vector3::new(0.0, 0.0, -1.0), Point3::origin());
        s.torque_tolerance = vec![0.1];
        let phi = Phi::new(&s).unwrap();
        assert!(phi.has_torque_box());
        for method in [Method::Simplex, Method::Clarabel] {
            let e = extremes(&phi, method);
            let (lo, hi) = e.range(Axis::Fy);
            assert!(
                close(lo, 0.4 / A) && close(hi, 0.6 / A),
                "{model:?} {method:?}: {lo:?} {hi:?}"
            );
            // |f_z| <= mu f_y: the widest at the top of the box.
            let (zlo, zhi) = e.range(Axis::Fz);
            assert!(
                close(zlo, -1.0 - 0.3 * 0.6 / A) && close(zhi, -1.0 + 0.3 * 0.6 / A),
                "{zlo:?} {zhi:?}"
            );
        }
        // The command can change without re-assembly; the box moves with it.
        let mut phi = phi;
        phi.set_torques(&[vec![0.3]]).unwrap();
        assert_eq!(phi.torques(), vec![vec![0.3]]);
        let (lo, hi) = extremes(&phi, Method::Simplex).range(Axis::Fy);
        assert!(close(lo, 0.2 / A) && close(hi, 0.4 / A), "{lo:?} {hi:?}");
        // A box reaching below zero torque: at its lower corner the lever cannot hold the
        // command, so no verdict over the box may stand (Phi is empty for it) ...
        let mut wide = s.clone();
        wide.torque_tolerance = vec![0.8];
        assert_eq!(Phi::new(&wide).unwrap().extremes(), PhiOutcome::Infeasible);
        // ... unless the lever rests on its lower stop, which holds a negative command:
        // f_y over [0, inf).
        wide.at_limit = vec![RestingJoint {
            finger: 0,
            joint: 0,
            limit: Limit::Lower,
        }];
        let PhiOutcome::Unbounded(e) = Phi::new(&wide).unwrap().extremes() else {
            panic!()
        };
        let (lo, hi) = e.range(Axis::Fy);
        assert!(close(lo, 0.0) && hi.is_none(), "{lo:?} {hi:?}");
    }
}

#[test]
fn a_box_on_a_coupled_actuator_is_its_row_s_range() {
    // Two levers on one actuator at ratios 1 and 2 (A f_0 + 2 A f_1 = tau), tau = 0.5 +- 0.1:
    // f_0 + f_1 from (0.4) / (2 A) to 0.6 / A.
    let model = FrictionModel::inscribed(0.3, 8).unwrap();
    let mut s = lever_state(0.0, model, Vector3::zeros(), Point3::origin());
    s.fingers.push(s.fingers[0].clone());
    for f in &mut s.fingers {
        f.torques.clear();
    }
    s.actuators = vec![ActuatorCommand {
        drives: vec![
            forceflow::kinematics::Drive::direct(0, 0),
            forceflow::kinematics::Drive {
                finger: 1,
                joint: 0,
                ratio: 2.0,
                offset: 0.0,
            },
        ],
        torque: 0.5,
    }];
    s.torque_tolerance = vec![0.1];
    let phi = Phi::new(&s).unwrap();
    for method in [Method::Simplex, Method::Clarabel] {
        let (lo, hi) = extremes(&phi, method).range(Axis::Fy);
        assert!(
            close(lo, 0.4 / (2.0 * A)) && close(hi, 0.6 / A),
            "{method:?}: {lo:?} {hi:?}"
        );
    }
    assert_eq!(phi.actuator_torques(), vec![0.5]);
    // A tolerance list of the wrong length or a negative entry is refused.
    let mut bad = s.clone();
    bad.torque_tolerance = vec![0.1, 0.1];
    assert!(matches!(
        Phi::new(&bad),
        Err(forceflow::Error::DimensionMismatch { .. })
    ));
    bad.torque_tolerance = vec![-0.1];
    assert!(matches!(Phi::new(&bad), Err(forceflow::Error::OutOfRange { .. })));
}

/// Fig. 12 postures (the paper hand on the concave tsuzumi r = 0.1 in the plane z = -0.22).
fn fig12_states() -> Vec<GraspState> {
    let hand = paper::hand();
    let mut out = Vec::new();
    for (x, y) in [(0.02, 0.04), (0.0, 0.0), (-0.03, 0.08), (0.05, -0.06)] {
        let obj = paper::tsuzumi(0.1, Point3::new(x, y, -0.22)).unwrap();
        let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
            continue;
        };
        let s = GraspState::from_command(
            p,
            &hand,
            &Command::Joints(paper::torques()),
            paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
        .unwrap();
        out.push(s);
    }
    out
}

/// The smallest `{f^min}` and largest `{f^max}` per axis over a grid of `k` commands per
/// actuator across the box (every actuator's range split in `k - 1` steps).
fn grid_extremes(s: &GraspState, delta: &[f64], k: usize) -> ([f64; 6], [f64; 6]) {
    let tau0: Vec<f64> = s.fingers.iter().flat_map(|f| f.torques.clone()).collect();
    let n = tau0.len();
    let mut phi = Phi::new(s).unwrap();
    let (mut lo, mut hi) = ([f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
    for idx in 0..k.pow(n as u32) {
        let mut rest = idx;
        let mut t = tau0.clone();
        for (j, tj) in t.iter_mut().enumerate() {
            let step = rest % k;
            rest /= k;
            *tj += delta[j] * (2.0 * step as f64 / (k - 1) as f64 - 1.0);
        }
        phi.set_torques(&[t[0..2].to_vec(), t[2..4].to_vec(), t[4..6].to_vec()])
            .unwrap();
        if let PhiOutcome::Bounded(e) = phi.extremes() {
            for a in 0..6 {
                lo[a] = lo[a].min(e.min[a].finite().unwrap());
                hi[a] = hi[a].max(e.max[a].finite().unwrap());
            }
        }
    }
    (lo, hi)
}

#[test]
fn the_box_bounds_every_command_of_a_grid_and_meets_it_as_the_grid_is_refined() {
    let states = fig12_states();
    assert!(states.len() >= 3, "{} postures", states.len());
    let mut checked = 0;
    for s in &states {
        let delta: Vec<f64> = s
            .fingers
            .iter()
            .flat_map(|f| f.torques.iter().map(|t| 0.05 * t.abs()))
            .collect();
        let mut boxed = s.clone();
        boxed.torque_tolerance = delta.clone();
        let e = match Phi::new(&boxed).unwrap().extremes() {
            PhiOutcome::Bounded(e) => e,
            o => panic!("{o:?}"),
        };
        let mut gaps = Vec::new();
        for k in [2, 3, 5] {
            let (lo, hi) = grid_extremes(s, &delta, k);
            let mut gap: f64 = 0.0;
            for a in 0..6 {
                let (bl, bh) = (e.min[a].finite().unwrap(), e.max[a].finite().unwrap());
                let tol = 1e-9 * (1.0 + bl.abs().max(bh.abs()));
                // Never above (below) any command's value: the box holds every command.
                assert!(
                    bl <= lo[a] + tol,
                    "axis {a}: box min {bl} above the grid's {}",
                    lo[a]
                );
                assert!(
                    bh >= hi[a] - tol,
                    "axis {a}: box max {bh} below the grid's {}",
                    hi[a]
                );
                gap = gap.max(lo[a] - bl).max(bh - hi[a]);
            }
            gaps.push(gap);
        }
        // Refining the grid closes in on the box (finer grids contain the coarser ones' points
        // for k = 3 over 2 and 5 over 3), and at 5 per actuator the rest is small against the
        // box's own spread of f^min (the optimum may sit inside the box).
        assert!(
            gaps[1] <= gaps[0] + 1e-12 && gaps[2] <= gaps[1] + 1e-12,
            "{gaps:?}"
        );
        let spread = (0..6)
            .map(|a| e.max[a].finite().unwrap() - e.min[a].finite().unwrap())
            .fold(0.0, f64::max);
        assert!(gaps[2] <= 1e-6 * (1.0 + spread), "{gaps:?} against {spread}");
        checked += 1;
    }
    assert!(checked >= 3);
}

/// The per-axis `(min, max)` over a `k x k` grid of commands across a two-joint finger's box.
fn grid2(s: &GraspState, delta: &[f64], k: usize) -> Option<([f64; 6], [f64; 6])> {
    let tau0 = s.fingers[0].torques.clone();
    let mut phi = Phi::new(s).unwrap();
    let (mut lo, mut hi) = ([f64::INFINITY; 6], [f64::NEG_INFINITY; 6]);
    for i in 0..k {
        for j in 0..k {
            let at = |m: usize| 2.0 * m as f64 / (k - 1) as f64 - 1.0;
            let t = vec![tau0[0] + delta[0] * at(i), tau0[1] + delta[1] * at(j)];
            phi.set_torques(&[t]).unwrap();
            match phi.extremes() {
                PhiOutcome::Bounded(e) => {
                    for a in 0..6 {
                        lo[a] = lo[a].min(e.min[a].finite()?);
                        hi[a] = hi[a].max(e.max[a].finite()?);
                    }
                }
                PhiOutcome::Infeasible => {}
                _ => return None,
            }
        }
    }
    Some((lo, hi))
}

#[test]
fn optima_inside_the_box_are_met_as_the_grid_is_refined() {
    // Random two-joint fingers: where an extreme over the box sits inside it, the corners miss
    // it and finer grids close in; the box is never beaten by any grid command.
    let mut rng = Rng(0x5eed_7031);
    let (mut interior, mut coarse, mut fine) = (0, 0.0, 0.0);
    let (mut held, mut dropped) = (0, 0);
    for _ in 0..300 {
        let s = random_state(&mut rng, 1, 2, 2, ConeKind::Inscribed);
        let delta: Vec<f64> = s.fingers[0]
            .torques
            .iter()
            .map(|t| 0.3 * t.abs() + 0.02)
            .collect();
        let mut boxed = s.clone();
        boxed.torque_tolerance = delta.clone();
        // The box holds (Phi not reported empty) exactly when every command of a fine grid in
        // it has an equilibrium (the corners decide).
        let all_feasible = {
            let mut phi = Phi::new(&s).unwrap();
            let tau0 = s.fingers[0].torques.clone();
            (0..9 * 9).all(|ij| {
                let at = |m: usize| m as f64 / 4.0 - 1.0;
                let t = vec![tau0[0] + delta[0] * at(ij / 9), tau0[1] + delta[1] * at(ij % 9)];
                phi.set_torques(&[t]).unwrap();
                phi.extremes() != PhiOutcome::Infeasible
            })
        };
        let boxed_outcome = Phi::new(&boxed).unwrap().extremes();
        assert_eq!(
            boxed_outcome != PhiOutcome::Infeasible,
            all_feasible,
            "{boxed_outcome:?}"
        );
        held += usize::from(all_feasible);
        dropped += usize::from(!all_feasible);
        let PhiOutcome::Bounded(e) = boxed_outcome else {
            continue;
        };
        let mut gaps = Vec::new();
        for k in [2, 5, 17] {
            let Some((lo, hi)) = grid2(&s, &delta, k) else {
                break;
            };
            let mut gap: f64 = 0.0;
            for a in 0..6 {
                if !lo[a].is_finite() {
                    continue;
                }
                let (bl, bh) = (e.min[a].finite().unwrap(), e.max[a].finite().unwrap());
                let tol = 1e-8 * (1.0 + bl.abs().max(bh.abs()));
                assert!(
                    bl <= lo[a] + tol && bh >= hi[a] - tol,
                    "axis {a}: [{bl}, {bh}] vs [{}, {}]",
                    lo[a],
                    hi[a]
                );
                gap = gap.max(lo[a] - bl).max(bh - hi[a]);
            }
            gaps.push(gap);
        }
        if gaps.len() == 3 {
            assert!(gaps[1] <= gaps[0] + 1e-9 && gaps[2] <= gaps[1] + 1e-9, "{gaps:?}");
            if gaps[0] > 1e-6 {
                interior += 1;
                coarse += gaps[0];
                fine += gaps[2];
            }
        }
    }
    eprintln!("{interior} interior optima: corner gap {coarse}, 17 x 17 gap {fine}");
    assert!(interior >= 5, "{interior}");
    assert!(held >= 20 && dropped >= 20, "{held} boxes held, {dropped} not");
    assert!(fine <= 0.2 * coarse, "{fine} against {coarse}");
}

/// Theorem 1's guaranteed senses along `axes` at one posture under one command (`None` per
/// axis for "o"), or `None` without equilibrium.
fn senses_at(
    state: &GraspState,
    torques: &[f64],
    axes: &[forceflow::diagram::FlowAxis],
) -> Option<Vec<Option<forceflow::sliding::Sense>>> {
    let mut s = state.clone();
    for (i, f) in s.fingers.iter_mut().enumerate() {
        f.torques = torques[2 * i..2 * i + 2].to_vec();
    }
    let phi = Phi::new(&s).unwrap();
    let mut t = forceflow::sliding::Theorem1::default();
    t.reset(axes.iter().map(|a| a.dir.into_inner()));
    t.add(&phi, Method::Auto);
    t.outcomes()
        .iter()
        .map(|o| o.verdict().map(|v| v.slides))
        .collect()
}

#[test]
fn a_cell_s_robustness_brackets_where_a_corner_command_undoes_its_verdict() {
    use forceflow::diagram::{force_flow, torque_robustness, CellState, RobustnessOptions};
    // Fig. 12's scene on a coarse grid; on the paper hand the box extremes sit at corners of
    // the box (the grid test above), so each corner command is an independent check.
    let fig = paper::figure("fig12").unwrap();
    let scene = fig.valid_scene();
    let axes = fig.axes();
    let mut d = force_flow(&scene, &fig.grid(7), &axes).unwrap();
    let opts = RobustnessOptions { max: 1.0, steps: 10 };
    d.robustness = torque_robustness(&scene, &d, &opts).unwrap();
    let h = opts.max / 1024.0;
    let hand = paper::hand();
    let mut checked = 0;
    for (c, r) in d.cells.iter().zip(&d.robustness) {
        let CellState::Flow { axes: flow, .. } = &c.state else {
            assert!(r.is_none());
            continue;
        };
        let r = r.expect("a flow cell has a robustness");
        assert!((0.0..=1.0).contains(&r));
        let nominal: Vec<_> = flow.iter().map(|a| a.verdict.slides).collect();
        let obj = paper::tsuzumi(0.1, c.p_g).unwrap();
        let Envelopment::Posture(p) = envelop(&hand, &obj, &EnvelopOptions::default()) else {
            panic!()
        };
        let state = GraspState::from_command(
            p,
            &hand,
            &Command::Joints(paper::torques()),
            paper::friction(),
            obj.weight(),
            obj.center_of_gravity(),
        )
        .unwrap();
        let tau0: Vec<f64> = paper::torques().concat();
        let corners = |r: f64| {
            let tau0 = tau0.clone();
            (0..64u32).map(move |k| {
                tau0.iter()
                    .enumerate()
                    .map(|(j, t)| {
                        t + if k >> j & 1 == 1 {
                            r * t.abs()
                        } else {
                            -r * t.abs()
                        }
                    })
                    .collect::<Vec<f64>>()
            })
        };
        // A corner keeps the verdict when it has an equilibrium and every guaranteed sense of
        // the cell (an "o" axis claims nothing).
        let keeps = |t: &[f64]| {
            senses_at(&state, t, &axes)
                .is_some_and(|s| nominal.iter().zip(&s).all(|(n, s)| n.is_none() || n == s))
        };
        // Every corner of the box at r keeps it ...
        for t in corners(r) {
            assert!(
                keeps(&t),
                "cell {:?} at r = {r}: {:?}",
                c.p_g,
                senses_at(&state, &t, &axes)
            );
        }
        // ... and just above it some corner loses it.
        if r + h < opts.max {
            assert!(
                corners(r + h).any(|t| !keeps(&t)),
                "cell {:?}: no corner undoes the verdict at {}",
                c.p_g,
                r + h
            );
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked}");
}

#[path = "../examples/common/mod.rs"]
mod tools;

#[test]
fn the_diagram_tool_takes_a_torque_box_and_robustness_on_the_three_shipped_hands() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/hands");
    let cases = [
        (
            "paper_hand",
            "--object=tsuzumi:0.1 --plane=xy --at=-0.22 --range=-0.12,0.12,-0.12,0.12 --n=8 --torques=0.5,0.1,0.5,0.1,0.5,0.1",
        ),
        (
            "allegro_class",
            "--object=sphere:0.05 --plane=xz --at=0 --range=0.0612,0.1,-0.04,0.02 --n=8 --tip-contacts --angles=0,_,_,_,0,_,_,_,0,_,_,_,1.3,0.4,_,_ --torques=0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0.2,0.1,0.05,0,0,0.6,0.05 --mu=0.5",
        ),
        (
            "bh8_class",
            "--object=sphere:0.035 --plane=yz --at=0 --range=-0.05,0.05,0.06,0.16 --n=8 --tip-contacts --angles=0,_,_,_ --torques=0,0.3,0.3,0.3",
        ),
    ];
    for (hand, rest) in cases {
        let run = |extra: &str| {
            let mut args = vec![format!("--hand={}", dir.join(format!("{hand}.urdf")).display())];
            args.extend(rest.split_whitespace().map(str::to_string));
            args.extend(extra.split_whitespace().map(str::to_string));
            args.push("--json".into());
            let out = tools::diagram::diagram(&args);
            assert_eq!(out.code, 0, "{hand} {extra}: {}", out.stderr);
            serde_json::from_str::<serde_json::Value>(&out.stdout).unwrap()
        };
        let exact = run("");
        let boxed = run("--torque-tolerance=5%");
        let robust = run("--robustness");
        let (e, b, r) = (
            exact["cells"].as_array().unwrap(),
            boxed["cells"].as_array().unwrap(),
            robust["cells"].as_array().unwrap(),
        );
        let mut flow = 0;
        for ((e, b), r) in e.iter().zip(b).zip(r) {
            assert_eq!(e["state"], r["state"], "{hand}");
            if e["state"] == "flow" {
                flow += 1;
                let rob = r["torque_robustness"].as_f64().unwrap();
                // A verdict that survives more than 5 % survives the 5 % box, as it stands.
                if rob > 0.05 {
                    assert_eq!(b["state"], "flow", "{hand}: {e} vs {b}");
                    assert_eq!(b["flow"], e["flow"], "{hand}");
                }
            } else {
                assert!(r.get("torque_robustness").is_none());
            }
            // A box never makes a verdict stronger: a guaranteed sense under the box is the
            // exact command's too.
            if let (Some(bf), Some(ef)) = (b["flow"].as_object(), e["flow"].as_object()) {
                for (axis, s) in bf {
                    if s != "o" {
                        assert_eq!(&ef[axis], s, "{hand} axis {axis}");
                    }
                }
            }
        }
        assert!(flow > 0, "{hand}");
    }
    // The two are exclusive, and a bad tolerance is one line with exit 2.
    let args: Vec<String> = ["--torque-tolerance=5%", "--robustness"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut all = vec![format!("--hand={}", dir.join("paper_hand.urdf").display())];
    all.extend(cases[0].1.split_whitespace().map(str::to_string));
    all.extend(args);
    assert_eq!(tools::diagram::diagram(&all).code, 2);
    all.truncate(all.len() - 2);
    all.push("--torque-tolerance=-5%".into());
    let out = tools::diagram::diagram(&all);
    assert_eq!(out.code, 2, "{}", out.stderr);
    assert!(out.stderr.contains("--torque-tolerance"), "{}", out.stderr);
}
