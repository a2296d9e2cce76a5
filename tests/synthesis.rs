//! Torque synthesis: margins against a closed-form lever, the atlas against the transition
//! reports, the synthesized command's report recomputed from scratch, the pictures and formats.
mod common;
#[path = "../examples/common/mod.rs"]
mod tools;
use common::*;
use forceflow::diagram::*;
use forceflow::friction::*;
use forceflow::grasp::{Command, FingerState, GraspState};
use forceflow::math::*;
use forceflow::paper;
use forceflow::pipe::*;
use forceflow::sliding::*;
use forceflow::synthesis::*;
use forceflow::wrench::*;

#[test]
fn margin_of_a_lever_in_closed_form() {
    // The lever holds f_y = tau / a exactly (a = 0.25 m): condition (i) along +y has margin
    // tau / a less the sign tolerance SIGN_REL * tau / a (the LP's one term); a negative torque
    // has no equilibrium.
    let phi = Phi::new(&lever(Vector3::zeros())).unwrap();
    let sample = PreparedSample {
        p_g: Point3::new(0.25, 0.0, 0.0),
        dir: Vector3::y_axis(),
        sense: Sense::Positive,
        condition: Condition::I,
        phis: Ok(vec![phi]),
    };
    let pipe = VirtualPipe {
        base: Point3::origin(),
        t: Vector3::y_axis(),
        radius: 0.0,
        z_range: (0.0, 0.0),
        goal: Sense::Positive,
    };
    let prepared = PreparedPipe::from_samples(pipe, vec![sample.clone()]).unwrap();
    // The checked path: no samples, a bad pipe, or samples with different orientation counts
    // or torque rows are refused.
    assert!(PreparedPipe::from_samples(pipe, vec![]).is_err());
    let bad_pipe = VirtualPipe { radius: -1.0, ..pipe };
    assert!(PreparedPipe::from_samples(bad_pipe, vec![sample.clone()]).is_err());
    let mut two = sample.clone();
    if let Ok(phis) = &mut two.phis {
        phis.push(phis[0].clone());
    }
    assert!(PreparedPipe::from_samples(pipe, vec![sample.clone(), two]).is_err());
    let mut none = sample.clone();
    none.phis = Ok(vec![]);
    assert!(PreparedPipe::from_samples(pipe, vec![none]).is_err());
    let two_joint = Phi::new(&GraspState {
        fingers: vec![FingerState {
            joints: vec![
                joint([0.0; 3], [0.0, 0.0, 1.0]),
                joint([0.25, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ],
            torques: vec![0.5, 0.0],
            contacts: vec![contact(0, [0.25, 0.0, 0.0], [0.0, 1.0, 0.0])],
        }],
        ..lever(Vector3::zeros())
    })
    .unwrap();
    let other = PreparedSample {
        phis: Ok(vec![two_joint]),
        ..sample.clone()
    };
    assert!(PreparedPipe::from_samples(pipe, vec![sample, other]).is_err());
    let mut ws = MarginWorkspace::default();
    for tau in [0.1, 0.5, 2.0] {
        let m = prepared
            .margin(&vec![vec![tau]].into(), Method::Simplex, None, &mut ws)
            .unwrap();
        let want = tau / 0.25 * (1.0 - SIGN_REL);
        assert!(
            (m.worst().unwrap() - want).abs() < 1e-12 * want,
            "{tau}: {:?}",
            m.worst()
        );
        assert!(m.stable());
    }
    let m = prepared
        .margin(&vec![vec![-0.5]].into(), Method::Simplex, None, &mut ws)
        .unwrap();
    assert_eq!((m.no_equilibrium, m.worst(), m.stable()), (1, None, false));
    assert!(prepared
        .margin(&vec![vec![0.5, 0.1]].into(), Method::Simplex, None, &mut ws)
        .is_err());
    // The bounded search finds the upper bound of the box (the margin grows with tau).
    let bounds = TorqueBounds::per_finger(vec![vec![0.1]], vec![vec![1.0]]).unwrap();
    let s = synthesize(
        std::slice::from_ref(&prepared),
        &bounds,
        &SynthesisOptions::default(),
    )
    .unwrap();
    let best = s.best.unwrap();
    assert!(
        s.stable && (best.torques.flat()[0] - 1.0).abs() < 1e-3,
        "{:?}",
        best.torques
    );
}

/// The lever of `tests/common` at torque 0.5 N m, mu = 0.2 on 8 edges, centre of gravity at
/// its contact, under `weight`.
fn lever(weight: Vector3) -> GraspState {
    lever_state(
        0.5,
        FrictionModel::inscribed(0.2, 8).unwrap(),
        weight,
        Point3::new(0.25, 0.0, 0.0),
    )
}

fn small_candidates(scene: &ValidScene, z: (f64, f64)) -> Vec<PreparedPipe> {
    let mut out = Vec::new();
    for x0 in [0.02, 0.04] {
        for radius in [0.03, 0.09] {
            let pipe = VirtualPipe {
                base: Point3::new(x0, 0.0, 0.0),
                t: Vector3::z_axis(),
                radius,
                z_range: z,
                goal: Sense::Positive,
            };
            out.push(PreparedPipe::new(scene, &pipe, &SAMPLING).unwrap());
        }
    }
    out
}

const SAMPLING: PipeSampling = PipeSampling {
    sections: 3,
    rings: 2,
    angles: 12,
};

#[test]
fn the_atlas_cell_at_the_paper_command_equals_the_transition_reports() {
    let scene = paper::figure("fig12").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.23, -0.21));
    let slice = |a: f64, b: f64| Command::Joints(vec![vec![a, b]; 3]);
    let atlas = torque_atlas(&candidates, &[0.3, 0.5], &[0.1, 0.2], &slice, Method::Auto).unwrap();
    // Today's reports at the reconstructed command (0.5, 0.1): the best worst margin over the
    // candidates whose every sample is in U_G with an equilibrium.
    let mut want: Option<f64> = None;
    for c in &candidates {
        let r = transition_stability(&scene, c.pipe(), &SAMPLING).unwrap();
        if r.excluded.is_empty() {
            let m = r
                .condition_i
                .worst
                .unwrap()
                .margin
                .min(r.condition_ii.worst.unwrap().margin);
            want = Some(want.map_or(m, |w: f64| w.max(m)));
        }
    }
    assert_eq!(atlas.margin[0][1], want);
    // Every cell against a direct (non-pruned) evaluation of every candidate.
    let mut ws = MarginWorkspace::default();
    for (j, &t2) in atlas.tau2.iter().enumerate() {
        for (i, &t1) in atlas.tau1.iter().enumerate() {
            let direct = candidates
                .iter()
                .filter_map(|c| {
                    c.margin(&slice(t1, t2), Method::Auto, None, &mut ws)
                        .unwrap()
                        .worst()
                })
                .fold(None, |b: Option<f64>, m| Some(b.map_or(m, |b| b.max(m))));
            assert_eq!(atlas.margin[j][i], direct, "({t1}, {t2})");
        }
    }
}

#[test]
fn the_synthesized_command_reproduces_from_scratch() {
    let scene = paper::figure("fig12").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.23, -0.21));
    let bounds = TorqueBounds::shared(vec![0.05, 0.0], vec![1.5, 0.6], 3).unwrap();
    let opts = SynthesisOptions {
        starts: 12,
        ..SynthesisOptions::default()
    };
    let a = synthesize(&candidates, &bounds, &opts).unwrap();
    let b = synthesize(&candidates, &bounds, &opts).unwrap();
    assert_eq!(a.best, b.best, "deterministic given the seed");
    let best = a.best.unwrap();
    let fresh = Scene {
        torques: best.torques.clone(),
        ..scene.scene().clone()
    }
    .validate()
    .unwrap();
    let r = transition_stability(&fresh, candidates[best.candidate].pipe(), &SAMPLING).unwrap();
    assert_eq!(
        r.condition_i.worst.map(|w| w.margin),
        best.margin.condition_i.map(|w| w.margin)
    );
    assert_eq!(
        r.condition_ii.worst.map(|w| w.margin),
        best.margin.condition_ii.map(|w| w.margin)
    );
    assert_eq!(r.stable, a.stable);
    // The search does at least as well as every start of a grid over the box.
    let mut ws = MarginWorkspace::default();
    let found = best.margin.worst().unwrap();
    for t1 in [0.05, 0.5, 1.0, 1.5] {
        for t2 in [0.0, 0.2, 0.4, 0.6] {
            for c in &candidates {
                if let Some(m) = c
                    .margin(&bounds.torques(&[t1, t2]), Method::Auto, None, &mut ws)
                    .unwrap()
                    .worst()
                {
                    assert!(
                        m <= found + 1e-9,
                        "grid point ({t1}, {t2}) beats the search: {m} > {found}"
                    );
                }
            }
        }
    }
    assert!(TorqueBounds::shared(vec![1.0, 0.0], vec![0.5, 0.6], 3).is_err());
    assert!(TorqueBounds::shared(vec![f64::NAN, 0.0], vec![0.5, 0.6], 3).is_err());
}

#[test]
fn atlas_picture_and_formats() {
    let scene = paper::figure("fig12").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.23, -0.21));
    let tau1: Vec<f64> = (0..6).map(|k| 0.3 + 0.24 * k as f64).collect();
    let tau2: Vec<f64> = (0..5).map(|k| 0.05 * k as f64).collect();
    let slice = |a: f64, b: f64| Command::Joints(vec![vec![a, b]; 3]);
    let atlas = torque_atlas(&candidates, &tau1, &tau2, &slice, Method::Auto).unwrap();
    let labels = forceflow::render::AtlasLabels {
        title: "t".into(),
        subtitle: "s".into(),
        axes: ["tau_1".into(), "tau_2".into()],
    };
    let svg = forceflow::render::atlas_svg(&atlas, &labels);
    let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
    let cells = doc
        .descendants()
        .filter(|n| {
            n.tag_name().name() == "rect"
                && n.attribute("width")
                    .and_then(|w| w.parse::<f64>().ok())
                    .is_some_and(|w| w > 20.0)
        })
        .count();
    assert!(cells >= 30, "one cell per grid point: {cells}");
    let v = forceflow::report::atlas_json("tsuzumi r=0.1", &atlas, &candidates);
    assert_eq!(v["margin"].as_array().unwrap().len(), 5, "rows along tau2");
    assert_eq!(v["margin"][0].as_array().unwrap().len(), 6, "each along tau1");
    if let Some(b) = &atlas.best {
        assert_eq!(v["best"]["margin"].as_f64().unwrap(), b.margin);
        assert_eq!(v["best"]["torques"].as_array().unwrap().len(), 3);
        assert!(v["best"]["pipe"]["radius"].is_number());
    }
}

#[test]
fn the_pipe_search_improves_on_the_candidates_and_reproduces() {
    let scene = paper::figure("fig8b").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.30, -0.26));
    let bounds = TorqueBounds::shared(vec![0.05, 0.0], vec![1.5, 0.6], 3).unwrap();
    let opts = SynthesisOptions {
        starts: 12,
        ..SynthesisOptions::default()
    };
    let plain = synthesize(&candidates, &bounds, &opts).unwrap();
    let search = PipeSearchOptions {
        max_pipes: 12,
        ..PipeSearchOptions::default()
    };
    let (s, pipes) = synthesize_pipe(&scene, &SAMPLING, candidates, &bounds, &opts, &search).unwrap();
    let (a, b) = (plain.best.unwrap(), s.best.unwrap());
    assert!(b.margin.worst().unwrap() >= a.margin.worst().unwrap());
    let pipe = pipes[b.candidate].pipe();
    assert!(pipe.radius >= search.min_radius);
    // The best pair, recomputed from scratch.
    let fresh = Scene {
        torques: b.torques.clone(),
        ..scene.scene().clone()
    }
    .validate()
    .unwrap();
    let r = transition_stability(&fresh, pipe, &SAMPLING).unwrap();
    let worst = r
        .condition_i
        .worst
        .unwrap()
        .margin
        .min(r.condition_ii.worst.unwrap().margin);
    assert_eq!(Some(worst), b.margin.worst());
    assert_eq!(r.stable, s.stable);
}

/// The lever with two samples: condition (i) along `+y` (margin `tau / a`) and along `-z` under
/// a unit weight (margin `1 - mu tau / a`: the pyramid's top edge lifts `mu f_n`). The worst
/// margin `min(tau / a, 1 - mu tau / a)` peaks at `tau* = a / (1 + mu)`, `M* = 1 / (1 + mu)`;
/// a negative torque has no equilibrium.
fn two_sided_lever() -> PreparedPipe {
    let p = Point3::new(0.25, 0.0, 0.0);
    let phi = Phi::new(&lever(Vector3::new(0.0, 0.0, -1.0))).unwrap();
    let sample = |dir: UnitVector3| PreparedSample {
        p_g: p,
        dir,
        sense: Sense::Positive,
        condition: Condition::I,
        phis: Ok(vec![phi.clone()]),
    };
    let pipe = VirtualPipe {
        base: Point3::origin(),
        t: Vector3::y_axis(),
        radius: 0.0,
        z_range: (0.0, 0.0),
        goal: Sense::Positive,
    };
    PreparedPipe::from_samples(pipe, vec![sample(Vector3::y_axis()), sample(-Vector3::z_axis())]).unwrap()
}

#[test]
fn the_proof_finds_the_lever_optimum_in_closed_form_and_closes_the_gap() {
    let (a, mu) = (0.25, 0.2);
    let (tau_star, m_star) = (a / (1.0 + mu), 1.0 / (1.0 + mu));
    let lever = [two_sided_lever()];
    let bounds = TorqueBounds::per_finger(vec![vec![0.0]], vec![vec![1.0]]).unwrap();
    let mut last_boxes = 0;
    for tolerance in [1e-1, 1e-2, 1e-3, 1e-4, 1e-6] {
        let opts = ProofOptions {
            tolerance,
            ..Default::default()
        };
        let p = prove_synthesis(&lever, &bounds, &opts, None).unwrap();
        assert!(p.proven, "{tolerance}: {p:?}");
        assert!(p.gap() <= tolerance, "{tolerance}: gap {}", p.gap());
        // The bound is a bound: never below the optimum (less the LP's sign band, 1e-9 N here).
        assert!(
            p.upper_bound >= m_star - 1e-8,
            "{tolerance}: {} < {m_star}",
            p.upper_bound
        );
        assert!(p.lower_bound <= m_star && p.lower_bound >= m_star - tolerance - 1e-8);
        assert!(
            p.boxes >= last_boxes,
            "a finer tolerance splits at least as many boxes"
        );
        last_boxes = p.boxes;
        let best = p.best.unwrap();
        assert_eq!(best.margin.worst(), Some(p.lower_bound));
        if tolerance <= 1e-4 {
            // Near the peak the margin falls with slope 1 / a or mu / a (the smaller): a command
            // within the tolerance of the peak value is within tolerance * a / mu of tau*.
            let t = best.torques.flat()[0];
            assert!(
                (t - tau_star).abs() <= tolerance * a / mu + 1e-9,
                "{t} vs {tau_star}"
            );
        }
    }
    // A box without equilibrium anywhere (tau < 0): a Farkas certificate proves that nothing
    // in it is stable, with no margin.
    let negative = TorqueBounds::per_finger(vec![vec![-1.0]], vec![vec![-0.1]]).unwrap();
    let p = prove_synthesis(&lever, &negative, &ProofOptions::default(), None).unwrap();
    assert!(p.proven && p.none_stable() && p.best.is_none(), "{p:?}");
    assert_eq!(p.upper_bound, f64::NEG_INFINITY);
    assert_eq!((p.boxes, p.evaluations), (0, 2), "closed at the root");
    // A box the equilibrium region's boundary crosses (tau = 0 at a third of it): the boxes
    // around the boundary keep an infinite bound down to the finest level, so the result is
    // not proven, though the optimum is found.
    let across = TorqueBounds::per_finger(vec![vec![-0.5]], vec![vec![1.0]]).unwrap();
    let p = prove_synthesis(&lever, &across, &ProofOptions::default(), None).unwrap();
    assert!(!p.proven && p.upper_bound == f64::INFINITY, "{p:?}");
    assert!((p.lower_bound - m_star).abs() < 1e-3);
    // A budget too small to close: unproven, the gap reached reported.
    let tight = ProofOptions {
        tolerance: 1e-9,
        max_boxes: 2,
        ..Default::default()
    };
    let per_actuator = TorqueBounds::per_actuator(vec![0.0], vec![1.0]).unwrap();
    let p = prove_synthesis(&lever, &per_actuator, &tight, None).unwrap();
    assert!(
        !p.proven && p.gap() > 1e-9 && p.gap().is_finite() && p.boxes == 2,
        "{p:?}"
    );
    assert!(p.upper_bound >= m_star - 1e-8);
    // Bad options are typed errors.
    for bad in [f64::NAN, -1.0] {
        let o = ProofOptions {
            tolerance: bad,
            ..Default::default()
        };
        assert!(prove_synthesis(&lever, &bounds, &o, None).is_err());
    }
}

/// The incumbent is checked and re-evaluated: a fabricated one (margin 42, candidate 7 of one)
/// is refused, a command outside the box is refused, and a real command with a fabricated
/// margin gets its own margin back, the bound still above the closed-form optimum.
#[test]
fn a_fabricated_incumbent_is_refused_or_re_evaluated() {
    let m_star = 1.0 / 1.2;
    let lever = [two_sided_lever()];
    let bounds = TorqueBounds::per_finger(vec![vec![0.0]], vec![vec![1.0]]).unwrap();
    let opts = ProofOptions::default();
    let fake = |candidate: usize, tau: f64| SynthesisBest {
        torques: Command::Joints(vec![vec![tau]]),
        candidate,
        margin: PipeMargin {
            condition_i: Some(Witness {
                p_g: Point3::origin(),
                margin: 42.0,
            }),
            condition_ii: None,
            no_equilibrium: 0,
            outside: 0,
            undetermined: 0,
            other: 0,
            pruned: false,
        },
    };
    let e = prove_synthesis(&lever, &bounds, &opts, Some(&fake(7, 0.5))).unwrap_err();
    assert!(matches!(e, forceflow::Error::OutOfRange { .. }), "{e}");
    let e = prove_synthesis(&lever, &bounds, &opts, Some(&fake(0, 1.5))).unwrap_err();
    assert!(matches!(e, forceflow::Error::OutOfRange { .. }), "{e}");
    let e = prove_synthesis(&lever, &bounds, &opts, Some(&fake(0, f64::NAN))).unwrap_err();
    assert!(matches!(e, forceflow::Error::NonFinite { .. }), "{e}");
    let wrong_form = SynthesisBest {
        torques: Command::Joints(vec![vec![0.5, 0.5]]),
        ..fake(0, 0.5)
    };
    let e = prove_synthesis(&lever, &bounds, &opts, Some(&wrong_form)).unwrap_err();
    assert!(matches!(e, forceflow::Error::DimensionMismatch { .. }), "{e}");
    // A real command (tau = 0.5: margin min(0.5 / 0.25, 1 - 0.2 * 0.5 / 0.25) = 0.6).
    let p = prove_synthesis(&lever, &bounds, &opts, Some(&fake(0, 0.5))).unwrap();
    assert!(p.proven && p.boxes > 0, "{p:?}");
    assert!(p.lower_bound <= m_star && p.upper_bound >= m_star - 1e-8, "{p:?}");
    let best = p.best.unwrap();
    assert!(best.margin.worst().unwrap() <= m_star, "{best:?}");
    assert!((best.margin.worst().unwrap() - m_star).abs() <= 2e-3, "{best:?}");
}

/// A box has `2^n` corners: past `MAX_PROOF_DIM` active variables the proof is refused before
/// evaluating anything.
#[test]
fn a_proof_past_its_dimension_limit_is_too_large() {
    let lever = [two_sided_lever()];
    let n = forceflow::limits::MAX_PROOF_DIM + 1;
    let bounds = TorqueBounds::per_actuator(vec![0.0; n], vec![1.0; n]).unwrap();
    let e = prove_synthesis(&lever, &bounds, &ProofOptions::default(), None).unwrap_err();
    assert!(
        matches!(e, forceflow::Error::TooLarge { size, limit, .. } if size == n as u64 && limit == n as u64 - 1),
        "{e}"
    );
}

/// The proven bound against a dense grid of commands on fig. 12's scene: no grid command does
/// better than the bound on any candidate, and the best found is within the tolerance of the
/// grid's best.
#[test]
fn the_proven_bound_is_never_below_a_dense_grid() {
    let scene = paper::figure("fig12").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.23, -0.21));
    let bounds = TorqueBounds::shared(vec![0.05, 0.0], vec![1.5, 0.6], 3).unwrap();
    let tolerance = 1e-2;
    let opts = ProofOptions {
        tolerance,
        ..Default::default()
    };
    let p = prove_synthesis(&candidates, &bounds, &opts, None).unwrap();
    assert!(p.proven, "{p:?}");
    let mut ws = MarginWorkspace::default();
    let n = 16;
    let mut grid_best = f64::NEG_INFINITY;
    for i in 0..=n {
        for j in 0..=n {
            let x = [0.05 + 1.45 * i as f64 / n as f64, 0.6 * j as f64 / n as f64];
            for (c, cand) in candidates.iter().enumerate() {
                let Some(m) = cand
                    .margin(&bounds.torques(&x), Method::Auto, None, &mut ws)
                    .unwrap()
                    .worst()
                else {
                    continue;
                };
                assert!(
                    m <= p.candidate_upper[c] + 1e-12,
                    "{x:?} candidate {c}: {m} > {}",
                    p.candidate_upper[c]
                );
                grid_best = grid_best.max(m);
            }
        }
    }
    assert!(grid_best <= p.upper_bound + 1e-12);
    assert!(
        p.lower_bound >= grid_best - tolerance,
        "{} vs grid {grid_best}",
        p.lower_bound
    );
    assert!(grid_best.is_finite(), "the grid has margins");
}

/// The proof gives the same result on one thread and on two (corners are evaluated in parallel
/// and recorded in order).
#[test]
fn the_proof_is_the_same_for_any_thread_count() {
    let scene = paper::figure("fig12").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.23, -0.21));
    let bounds = TorqueBounds::shared(vec![0.05, 0.0], vec![1.5, 0.6], 3).unwrap();
    let opts = ProofOptions {
        tolerance: 1e-2,
        ..Default::default()
    };
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| prove_synthesis(&candidates, &bounds, &opts, None).unwrap())
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.best, b.best);
    assert_eq!(
        (a.lower_bound, a.upper_bound, a.proven, a.boxes, a.evaluations),
        (b.lower_bound, b.upper_bound, b.proven, b.boxes, b.evaluations)
    );
    assert_eq!(a.candidate_upper, b.candidate_upper);
}

#[test]
fn the_margin_gradient_is_the_lever_s_closed_form_and_flags_the_kink() {
    // min(tau / a, 1 - mu tau / a): slope 1 / a below tau* = a / (1 + mu), -mu / a above, a tie
    // (flagged) at tau*.
    let (a, mu) = (0.25, 0.2);
    let lever = two_sided_lever();
    for (tau, slope, sample) in [(0.1, 1.0 / a, 0), (0.5, -mu / a, 1)] {
        let g = lever.margin_gradient(&vec![vec![tau]].into()).unwrap().unwrap();
        assert!(g.differentiable, "{tau}: {g:?}");
        assert_eq!(g.sample, sample);
        assert!((g.torques[0] - slope).abs() < 1e-12 * slope.abs(), "{tau}: {g:?}");
        let want = (tau / a).min(1.0 - mu * tau / a);
        assert!((g.margin - want).abs() < 1e-8 * want, "{tau}: {g:?}");
    }
    let kink = lever
        .margin_gradient(&vec![vec![a / (1.0 + mu)]].into())
        .unwrap()
        .unwrap();
    assert!(!kink.differentiable, "{kink:?}");
    assert!([1.0 / a, -mu / a]
        .iter()
        .any(|s| (kink.torques[0] - s).abs() < 1e-12));
    // No equilibrium at a negative torque: no worst margin, and the evaluation says why.
    match lever.margin_gradient(&vec![vec![-0.5]].into()).unwrap() {
        Err(NoMarginGradient::NoWorst(m)) => assert_eq!(m.no_equilibrium, 2),
        other => panic!("{other:?}"),
    }
    assert!(lever.margin_gradient(&vec![vec![0.5, 0.1]].into()).is_err());
}

#[test]
fn the_margin_gradient_matches_central_differences_on_the_paper_hand() {
    // Fig. 12's scene, candidate pipes about its plane, the paper command and three others in a
    // box: every differentiable gradient entry against the median of central differences of
    // `PreparedPipe::margin` (steps 1e-5, 2e-5 and 4e-5 N m), to 1e-6 relative plus 1e-9 N.
    let scene = paper::figure("fig12").unwrap().valid_scene();
    let candidates = small_candidates(&scene, (-0.23, -0.21));
    let mut ws = MarginWorkspace::default();
    let commands = [
        [0.5, 0.1, 0.5, 0.1, 0.5, 0.1],
        [0.42, 0.13, 0.55, 0.08, 0.61, 0.12],
        [0.65, 0.07, 0.38, 0.16, 0.47, 0.1],
        [0.53, 0.18, 0.49, 0.06, 0.58, 0.15],
    ];
    let (mut checked, mut flagged) = (0, 0);
    for c in &candidates {
        for flat in &commands {
            let cmd = |t: &[f64]| Command::Joints(t.chunks(2).map(<[f64]>::to_vec).collect());
            let mut margin = |t: &[f64]| c.margin(&cmd(t), Method::Simplex, None, &mut ws).unwrap().worst();
            let Ok(g) = c.margin_gradient(&cmd(flat)).unwrap() else {
                assert_eq!(margin(flat), None);
                continue;
            };
            assert_eq!(Some(g.margin), margin(flat));
            assert_eq!(g.p_g, c.samples()[g.sample].p_g);
            if !g.differentiable {
                flagged += 1;
                continue;
            }
            for j in 0..6 {
                let mut fd = Vec::new();
                for h in [1e-5, 2e-5, 4e-5] {
                    let (mut up, mut down) = (flat.to_vec(), flat.to_vec());
                    up[j] += h;
                    down[j] -= h;
                    fd.push((margin(&up).unwrap() - margin(&down).unwrap()) / (2.0 * h));
                }
                fd.sort_by(f64::total_cmp);
                let tol = 1e-6 * g.torques[j].abs() + 1e-9;
                assert!(
                    (fd[1] - g.torques[j]).abs() <= tol,
                    "{flat:?} joint {j}: {} vs {}",
                    g.torques[j],
                    fd[1]
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 24, "{checked} entries checked, {flagged} flagged");
    // The worst margin agrees with the transition report's.
    for c in &candidates {
        let r = transition_stability(&scene, c.pipe(), &SAMPLING).unwrap();
        let g = c.margin_gradient(&scene.scene().torques).unwrap();
        match (r.condition_i.worst, r.condition_ii.worst, g) {
            (Some(i), Some(ii), Ok(g)) if r.excluded.is_empty() => {
                let want = i.margin.min(ii.margin);
                assert!(
                    (g.margin - want).abs() <= 1e-9 * want.abs().max(1.0),
                    "{want} vs {g:?}"
                );
            }
            (_, _, Err(NoMarginGradient::NoWorst(_))) => assert!(!r.excluded.is_empty()),
            other => panic!("{other:?}"),
        }
    }
}
