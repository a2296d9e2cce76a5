//! The logic of the command-line examples, as functions so that tests can drive them exactly as
//! the binaries do (input text in, stdout, stderr and exit code out). Shared by the examples and
//! the tests (`#[path]`), and not part of the library's API.
#![allow(dead_code)]

use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object};
use forceflow::grasp::{Command, GraspState};
use forceflow::math::{Point3, Real, Vector3};
use forceflow::pipe::{self, PipeSampling, PipeSearch};
use forceflow::polytope::{self, ProjectionOptions, ProjectionOutcome, Subspace};
use forceflow::sliding::Sense;
use forceflow::snapshot::{extremes_report, Snapshot};
use forceflow::wrench::{Axis, Section};
use forceflow::wrench::{Phi, PhiOutcome};
use forceflow::{paper, render, report};

/// What a tool prints and returns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ToolOutput {
    /// Standard output.
    pub stdout: String,
    /// Standard error (one line on failure).
    pub stderr: String,
    /// Exit code: 0 verdict, 2 invalid input, 3 solver trouble.
    pub code: u8,
}

impl ToolOutput {
    /// Writes stdout and stderr and returns the exit code (what each example's `main` does).
    #[must_use]
    pub fn emit(&self) -> std::process::ExitCode {
        use std::io::Write;
        let _ = std::io::stdout().write_all(self.stdout.as_bytes());
        let _ = std::io::stderr().write_all(self.stderr.as_bytes());
        std::process::ExitCode::from(self.code)
    }

    pub fn error(tool: &str, msg: impl std::fmt::Display) -> Self {
        Self {
            stdout: String::new(),
            stderr: format!("{tool}: {}\n", msg.to_string().replace('\n', " ")),
            code: 2,
        }
    }
}

/// `phi_extremes`: a snapshot (JSON text) in, the twelve extremes of its Phi out
/// ([`extremes_report`]).
#[must_use]
pub fn phi_extremes(input: &str) -> ToolOutput {
    let outcome = Snapshot::from_json(input)
        .and_then(|s| s.to_state())
        .and_then(|s| Phi::new(&s))
        .map(|phi| phi.extremes());
    match outcome {
        Ok(o) => ToolOutput {
            stdout: format!("{}\n", extremes_report(&o)),
            stderr: String::new(),
            code: if matches!(o, PhiOutcome::SolverTrouble(_)) {
                3
            } else {
                0
            },
        },
        Err(e) => ToolOutput::error("phi_extremes", e),
    }
}

/// `posture`: `--object sphere|tsuzumi:R --p-g=X,Y,Z` in, the snapshot JSON of the paper hand's
/// enveloping posture out (fingers in the preset's order, the preset's torques and friction),
/// or `{"outside": "<reason>"}` when there is none.
#[must_use]
pub fn posture(args: &[String]) -> ToolOutput {
    if let Some(h) = help(args, usage::POSTURE) {
        return h;
    }
    match posture_inner(args) {
        Ok(s) => ToolOutput {
            stdout: s,
            stderr: String::new(),
            code: 0,
        },
        Err(e) => ToolOutput::error("posture", e),
    }
}

/// `--help` (or `-h`) among `args`: the tool's usage and an example on stdout, exit code 0.
pub fn help(args: &[String], usage: &str) -> Option<ToolOutput> {
    args.iter()
        .any(|a| a == "--help" || a == "-h")
        .then(|| ToolOutput {
            stdout: format!("{}\n", usage.trim_end()),
            stderr: String::new(),
            code: 0,
        })
}

/// The usage of each tool (what `--help` prints).
pub mod usage {
    /// `grasp`.
    pub const GRASP: &str = "\
grasp: a URDF or MJCF hand around an object, closed by the closing rule or placed at given
angles; prints the posture snapshot JSON, or {\"outside\": \"<reason>\"}.

usage: grasp --hand FILE.urdf|FILE.xml [--package NAME=DIR ...] [--palm LINK] [--palm-normal=X,Y,Z]
    [--mesh-dir=DIR] --object sphere:R | tsuzumi:r[,R,h] | cylinder:R,H | mesh:FILE
    --p-g=X,Y,Z [--rpy=R,P,Y] [--angles=Q1,... | --joint-state=FILE.json [--hold=A,...]]
    --torques=T1,... [--mu=M] [--edges=L] [--cone=inscribed|circumscribed|exact]
    [--weight=X,Y,Z] [--tip-contacts] [--tolerance=D] [--no-limit-reactions]
    [--torque-tolerance=P% | --torque-tolerance=D1,...] [--list]

--list prints the actuators in command order (the order of --angles and --torques); an
--angles entry written _ closes that actuator, a number holds it there. A joint resting on a
limit takes a one-sided reaction from its stop (\"at_limit\" in the JSON);
--no-limit-reactions is the paper's model. --torque-tolerance makes the command a box (percent of
each torque, or N m per actuator): the snapshot's Phi holds every command in it. docs/hands.md
has more.

example:
  grasp --hand examples/data/hands/paper_hand.urdf --object tsuzumi:0.1 \\
      --p-g=0.02,0.04,-0.22 --torques=0.5,0.1,0.5,0.1,0.5,0.1";
    /// `diagram`.
    pub const DIAGRAM: &str = "\
diagram: a force-flow diagram of any URDF or MJCF hand around an object; prints a summary,
the diagram JSON (docs/formats.md) with --json or into --out FILE, and writes the SVG with --svg.

usage: diagram --hand FILE.urdf|FILE.xml [--package NAME=DIR ...] [--palm LINK] [--palm-normal=X,Y,Z]
    [--mesh-dir=DIR] --object sphere:R | tsuzumi:r[,R,h] | cylinder:R,H | mesh:FILE
    --plane=xy|xz|yz --at=C --range=U0,U1,V0,V1 --n=N --torques=T1,...
    [--angles=...with _ entries] [--tip-contacts] [--mu=M] [--edges=L]
    [--cone=inscribed|circumscribed|exact] [--weight=X,Y,Z] [--no-limit-reactions]
    [--torque-tolerance=P% | --torque-tolerance=D1,... | --robustness] [--svg=FILE]
    [--json | --out=FILE]

--range gives the grid's two axes in the plane's order (U0 < U1, V0 < V1), --at the third
coordinate; --torques has one entry per actuator (grasp --list prints the order).
--torque-tolerance makes every verdict hold for every command within P% of each torque (or
D N m per actuator); --robustness adds to every flow cell the relative torque error its verdict
survives (\"torque_robustness\", to 0.1 %; drawn as the arrows' weight).

example:
  diagram --hand examples/data/hands/paper_hand.urdf --object tsuzumi:0.1 --plane=xy \\
      --at=-0.22 --range=-0.12,0.12,-0.12,0.12 --n=20 --torques=0.5,0.1,0.5,0.1,0.5,0.1 \\
      --svg=/tmp/diagram.svg";
    /// `posture`.
    pub const POSTURE: &str = "\
posture: the paper hand's enveloping posture around a sphere or a tsuzumi; prints the
snapshot JSON, or {\"outside\": ...}.

usage: posture --object sphere | sphere:R | tsuzumi:r[,R,h] | cylinder:R,H | mesh:FILE --p-g=X,Y,Z
    (a bare sphere is the paper's, R = 0.2 m; tsuzumi:r has the paper's R = 0.2 m, h = 0.3 m)

example:
  posture --object tsuzumi:0.1 --p-g=0.02,0.04,-0.22";
    /// `phi_extremes`.
    pub const PHI_EXTREMES: &str = "\
phi_extremes: Phi's twelve axis extremes of a posture snapshot, as one JSON object. Exit
codes: 0 for a verdict (bounded, unbounded, infeasible), 2 for bad input, 3 for solver trouble.

usage: phi_extremes [SNAPSHOT.json]   (standard input without a file)

example:
  phi_extremes examples/data/paper_sphere.json";
    /// `phi_projection`.
    pub const PHI_PROJECTION: &str = "\
phi_projection: the exact projection of a posture snapshot's Phi onto two or three wrench
coordinates, as one JSON object (docs/formats.md). Exit codes: 0, 2 for bad input, 3 for
solver trouble or a projection past its vertex budget.

usage: phi_projection --axes A,B[,C] [--section] [--svg FILE] [SNAPSHOT.json]
    axis names fx fy fz mx my mz; standard input without a file

example:
  phi_projection --axes fx,fz examples/data/paper_sphere.json";
    /// `paper_figures`.
    pub const PAPER_FIGURES: &str = "\
paper_figures: the paper's figures and the crate's own (SVG and JSON) into OUT_DIR, with the
transition-stability searches and the torque syntheses.

usage: paper_figures OUT_DIR [--n N]   (N = 40 cells per side by default)

example:
  paper_figures /tmp/figures";
    /// `stress`.
    pub const STRESS: &str = "\
stress: structured random inputs through every public entry point, counted per outcome;
exit 1 with the generator and iteration on a panic or a call over its time bound.

usage: stress [--iterations N] [--seed S]   (10000 and 1 by default)

example:
  stress --iterations 20000 --seed 1";
    /// `bench_report`.
    pub const BENCH_REPORT: &str = "\
bench_report: timings of force-flow diagrams (fast path against clarabel), torque synthesis
and the exact cone, measured in one run.

usage: bench_report [--json] [--n N] [--reps R] | --chain

example:
  bench_report --n 20 --reps 3";
}

/// The snapshot text of a tool that reads one: the file named by the one positional argument
/// (`positional`), else standard input; at most [`forceflow::limits::MAX_SNAPSHOT_BYTES`].
pub fn snapshot_text(positional: Option<&str>) -> Result<String, String> {
    use std::io::Read;
    let limit = forceflow::limits::MAX_SNAPSHOT_BYTES as u64 + 1;
    let mut text = String::new();
    match positional {
        Some(file) => std::fs::File::open(file)
            .and_then(|f| f.take(limit).read_to_string(&mut text))
            .map_err(|e| format!("cannot read {file}: {e}"))?,
        None => std::io::stdin()
            .take(limit)
            .read_to_string(&mut text)
            .map_err(|e| format!("cannot read stdin: {e}"))?,
    };
    Ok(text)
}

/// The value of `--name=V` or `--name V` (the first, when given more than once).
pub fn flag<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    flag_values(args, name).next()
}

/// Every value of a flag that may be given more than once (`--name=V` or `--name V`).
pub fn flags<'a>(args: &'a [String], name: &str) -> Vec<&'a str> {
    flag_values(args, name).collect()
}

/// The values of `--name=V` and `--name V` in `args`, in order.
fn flag_values<'a>(args: &'a [String], name: &str) -> impl Iterator<Item = &'a str> {
    let eq = format!("{name}=");
    let name = name.to_string();
    args.iter().enumerate().filter_map(move |(i, a)| {
        if let Some(v) = a.strip_prefix(&eq) {
            Some(v)
        } else if *a == name {
            args.get(i + 1).map(String::as_str)
        } else {
            None
        }
    })
}

/// Parses a comma-separated list of finite numbers.
pub fn parse_list(s: &str, what: &str) -> Result<Vec<Real>, String> {
    let v: Vec<Real> = s
        .split(',')
        .map(|x| x.trim().parse::<Real>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("bad {what} {s:?}: {e}"))?;
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(format!("bad {what} {s:?}: numbers must be finite"))
    }
}

/// Parses `X,Y,Z`.
pub fn parse_point(s: &str) -> Result<Point3, String> {
    match parse_list(s, "point")?[..] {
        [x, y, z] => Ok(Point3::new(x, y, z)),
        _ => Err(format!("bad point {s:?}: need three finite numbers X,Y,Z")),
    }
}

/// Parses `sphere` or `tsuzumi:R` into a paper object at `p_g`.
pub fn parse_object(s: &str, p_g: Point3) -> Result<Object, String> {
    if s == "sphere" {
        return Ok(paper::sphere(p_g));
    }
    // The other tools' grammar: sphere:R, tsuzumi:r[,R,h], cylinder:R,H, mesh:FILE.
    let shape = grasp::parse_shape(s)?;
    Object::try_new(
        shape,
        forceflow::math::Isometry3::translation(p_g.x, p_g.y, p_g.z),
        paper::weight(),
    )
    .map_err(|e| e.to_string())
}

fn posture_inner(args: &[String]) -> Result<String, String> {
    let args = &cli::check_flags_of(args, &["--object", "--p-g"], &[])?;
    let p_g = parse_point(flag(args, "--p-g").ok_or("missing --p-g=X,Y,Z")?)?;
    let obj = parse_object(
        flag(args, "--object")
            .ok_or("missing --object sphere | sphere:R | tsuzumi:r[,R,h] | cylinder:R,H | mesh:FILE")?,
        p_g,
    )?;
    Ok(match envelop(&paper::hand(), &obj, &EnvelopOptions::default()) {
        Envelopment::Posture(p) => {
            let state = GraspState::from_posture(
                p,
                &paper::torques(),
                paper::friction(),
                obj.weight(),
                obj.center_of_gravity(),
            );
            format!("{}\n", Snapshot::from_state(&state).to_json())
        }
        Envelopment::Outside(r) => format!("{}\n", serde_json::json!({ "outside": r.to_string() })),
        Envelopment::Failed { place } => return Err(format!("numerical failure in {place}")),
    })
}

/// The pipe search of the paper figures: axis along `z` through `(x0, 0)` for `x0` in
/// `0.00, 0.01, ..., 0.06` (the side view's x flow converges near `x = 0.04`), radii
/// `0.01, 0.02, ..., 0.12` m, over `z_range`, sampled by [`PAPER_PIPE_SAMPLING`].
#[must_use]
pub fn paper_pipe_candidates() -> (Vec<Vector3>, Vec<Real>) {
    let offsets = (0..=6)
        .map(|k| Vector3::new(0.01 * k as Real, 0.0, 0.0))
        .collect();
    let radii = (1..=12).map(|k| 0.01 * k as Real).collect();
    (offsets, radii)
}

/// Sampling of the paper pipe searches: 5 sections, 3 rings, 24 angles.
pub const PAPER_PIPE_SAMPLING: PipeSampling = PipeSampling {
    sections: 5,
    rings: 3,
    angles: 24,
};

/// The figures `paper_figures` also writes certified (`<fig>_robust`).
pub const ROBUST_FIGURES: [&str; 2] = ["fig8b", "fig12"];

/// The `z_s` ranges of the paper pipe searches: where the side views' z flow is positive.
pub const PAPER_PIPE_Z: [(&str, Real, Real); 2] = [("sphere", -0.30, -0.26), ("tsuzumi r=0.1", -0.23, -0.21)];

/// `paper_figures OUT_DIR [--n N]`: writes `fig8a`, `fig8b`, `fig10`, `fig11`, `fig12` as SVG
/// and JSON, `fig8b_robust` and `fig12_robust` (the same diagrams certified for the exact
/// Coulomb cone over the 9 tilts of [`forceflow::certify::Certification::paper_tilts`]), and the
/// transition-stability searches of the sphere and of the concave tsuzumi, certified the same
/// way (`transition_sphere.json`, `transition_tsuzumi.json`); prints a summary.
#[must_use]
pub fn paper_figures(args: &[String]) -> ToolOutput {
    if let Some(h) = help(args, usage::PAPER_FIGURES) {
        return h;
    }
    match paper_figures_inner(args) {
        Ok(s) => ToolOutput {
            stdout: s,
            stderr: String::new(),
            code: 0,
        },
        Err(e) => ToolOutput::error("paper_figures", e),
    }
}

fn paper_figures_inner(args: &[String]) -> Result<String, String> {
    use std::fmt::Write;
    let parsed = cli::parse(
        args,
        &cli::Spec {
            valued: &["--n"],
            switches: &[],
            repeatable: &[],
            positional: 1,
        },
    )?;
    let args = &parsed.args;
    let out = parsed
        .positional
        .first()
        .ok_or("usage: paper_figures OUT_DIR [--n N]")?;
    let n: usize = flag(args, "--n")
        .map_or(Ok(40), str::parse)
        .map_err(|e| format!("bad --n: {e}"))?;
    let dir = std::path::Path::new(out);
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {out}: {e}"))?;
    let write = |name: &str, text: &str| {
        std::fs::write(dir.join(name), text).map_err(|e| format!("cannot write {name}: {e}"))
    };
    let mut summary = String::new();
    for fig in paper::FIGURES {
        let scene = fig.valid_scene();
        let axes = fig.axes();
        let t0 = std::time::Instant::now();
        let d = forceflow::diagram::force_flow(&scene, &fig.grid(n), &axes).map_err(|e| e.to_string())?;
        let dt = t0.elapsed();
        let labels = render::Labels::of_paper_figure(&fig, n);
        write_diagram(&write, fig.name, &d, &labels, &fig.object_name())?;
        let _ = writeln!(
            summary,
            "{}: {} cells in {:.1} ms, {:?}",
            fig.name,
            d.cells.len(),
            dt.as_secs_f64() * 1e3,
            state_counts(&d)
        );
    }
    let cert = forceflow::certify::Certification::paper_tilts();
    for name in ROBUST_FIGURES {
        let fig = paper::figure(name).ok_or("missing preset")?;
        let axes = fig.axes();
        let t0 = std::time::Instant::now();
        let d = forceflow::certify::certified_diagram(&fig.valid_scene(), &cert, &fig.grid(n), &axes)
            .map_err(|e| e.to_string())?;
        let dt = t0.elapsed();
        let labels = render::Labels::of_figure(
            &fig,
            n,
            format!("Force-flow diagram {} certified: {}", fig.name, fig.object_name()),
            "; filled: also true for the exact cone over 9 tilts (a, b in -5, 0, 5 deg)",
        );
        let file = format!("{name}_robust");
        write_diagram(&write, &file, &d, &labels, &fig.object_name())?;
        let (yes, no) = forceflow::certify::arrow_counts(&d);
        let _ = writeln!(
            summary,
            "{file}: {yes} of {} arrows certified ({no} model only) for the exact Coulomb cone over {} orientations R_y(b) R_x(a), a, b in (-5, 0, 5) deg (palm-crossing ones skipped), in {:.1} ms",
            yes + no,
            cert.orientations().len(),
            dt.as_secs_f64() * 1e3
        );
    }
    let _ = writeln!(summary, "{}", shape_figures(&write)?);
    #[cfg(feature = "urdf")]
    {
        let t0 = std::time::Instant::now();
        let (d, labels) = hands::allegro_figure(24)?;
        let dt = t0.elapsed();
        let object = format!("sphere R={}", hands::ALLEGRO_SPHERE);
        write_diagram(&write, "allegro_sphere", &d, &labels, &object)?;
        let _ = writeln!(
            summary,
            "allegro_sphere (Allegro-class hand from URDF): {} cells in {:.1} ms, {:?}",
            d.cells.len(),
            dt.as_secs_f64() * 1e3,
            state_counts(&d)
        );
        // The coupled BH8-class hand, through the diagram tool as a user runs it.
        let t0 = std::time::Instant::now();
        let svg = std::env::temp_dir().join(format!("forceflow-bh8-{}.svg", std::process::id()));
        let mut args = hands::bh8_args(24);
        args.push(format!("--svg={}", svg.display()));
        args.push("--json".into());
        let out = diagram::diagram(&args);
        if out.code != 0 {
            return Err(out.stderr);
        }
        let dt = t0.elapsed();
        let svg_text = std::fs::read_to_string(&svg).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(&svg);
        write("bh8_sphere.svg", &svg_text)?;
        write("bh8_sphere.json", out.stdout.trim_end())?;
        let json: serde_json::Value = serde_json::from_str(&out.stdout).map_err(|e| e.to_string())?;
        let _ = writeln!(
            summary,
            "bh8_sphere (coupled BH8-class hand from URDF, the diagram tool): {} cells in {:.1} ms, {:?}",
            json["cells"].as_array().map_or(0, Vec::len),
            dt.as_secs_f64() * 1e3,
            diagram::counts(&json)
        );
    }
    let (offsets, radii) = paper_pipe_candidates();
    for (file, fig, (label, z0, z1)) in [
        ("transition_sphere.json", "fig8b", PAPER_PIPE_Z[0]),
        ("transition_tsuzumi.json", "fig12", PAPER_PIPE_Z[1]),
    ] {
        let scene = paper::figure(fig).ok_or("missing preset")?.valid_scene();
        let template = pipe::VirtualPipe {
            base: Point3::origin(),
            t: Vector3::z_axis(),
            radius: 0.0,
            z_range: (z0, z1),
            goal: Sense::Positive,
        };
        let cs = forceflow::certify::certified_search(
            &scene,
            &cert,
            &template,
            &offsets,
            &radii,
            &PAPER_PIPE_SAMPLING,
        )
        .map_err(|e| e.to_string())?;
        write(
            file,
            &serde_json::to_string_pretty(&report::certified_search_json(label, &cs, &cert))
                .unwrap_or_default(),
        )?;
        let _ = writeln!(summary, "{}", search_summary(label, (z0, z1), &cs.model));
        let _ = writeln!(
            summary,
            "{label} certified (exact Coulomb cone, {} orientations): {}",
            cert.orientations().len(),
            match &cs.certified.widest {
                Some(w) => format!(
                    "widest certified pipe radius {:.3} m through ({:.3}, {:.3}), {} of {} model-stable candidates certified",
                    w.pipe.radius,
                    w.pipe.base.x,
                    w.pipe.base.y,
                    cs.certified.tried.iter().filter(|r| r.stable).count(),
                    cs.certified.tried.len()
                ),
                None => format!(
                    "no certified pipe ({} model-stable candidates, none stable under the certification)",
                    cs.certified.tried.len()
                ),
            }
        );
        let _ = writeln!(summary, "{}", torque_figures(&write, &scene, &template, label)?);
    }
    Ok(summary)
}

/// Writes a diagram as `<file>.svg` and `<file>.json`.
fn write_diagram(
    write: &dyn Fn(&str, &str) -> Result<(), String>,
    file: &str,
    d: &forceflow::diagram::Diagram,
    labels: &render::Labels,
    object: &str,
) -> Result<(), String> {
    write(&format!("{file}.svg"), &render::diagram_svg(d, labels))?;
    write(
        &format!("{file}.json"),
        &report::diagram_json(d, file, object).to_string(),
    )
}

/// How many cells of a diagram are in each state.
fn state_counts(d: &forceflow::diagram::Diagram) -> std::collections::BTreeMap<&'static str, usize> {
    let mut counts = std::collections::BTreeMap::new();
    for c in &d.cells {
        *counts.entry(c.state.code()).or_insert(0usize) += 1;
    }
    counts
}

/// A few lines on a pipe search: the widest stable pipe, or why none was found.
#[must_use]
pub fn search_summary(label: &str, z: (Real, Real), s: &PipeSearch) -> String {
    if let Some(w) = &s.widest {
        return format!(
            "{label}: widest stable pipe radius {:.3} m, axis along z through ({:.3}, {:.3}), z in [{}, {}]; margins (i) {:.4}, (ii) {:.4}",
            w.pipe.radius,
            w.pipe.base.x,
            w.pipe.base.y,
            z.0,
            z.1,
            w.condition_i.worst.map_or(f64::NAN, |m| m.margin),
            w.condition_ii.worst.map_or(f64::NAN, |m| m.margin)
        );
    }
    let evaluable_pass = |c: &pipe::ConditionReport| c.worst.is_some_and(|w| w.margin > 0.0);
    let fail_i = s.tried.iter().filter(|r| !evaluable_pass(&r.condition_i)).count();
    let fail_ii = s
        .tried
        .iter()
        .filter(|r| !evaluable_pass(&r.condition_ii))
        .count();
    let excl = s.tried.iter().filter(|r| !r.excluded.is_empty()).count();
    let best_ii = s
        .tried
        .iter()
        .filter(|r| r.excluded.is_empty())
        .filter_map(|r| r.condition_ii.worst.map(|w| (w.margin, r)))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    let both = s
        .tried
        .iter()
        .filter(|r| evaluable_pass(&r.condition_i) && evaluable_pass(&r.condition_ii))
        .max_by(|a, b| a.pipe.radius.total_cmp(&b.pipe.radius));
    let mut out = format!(
        "{label}: no stable pipe among {} candidates (axis along z, z in [{}, {}]): {fail_i} fail (i) and {fail_ii} fail (ii) at samples in U_G, {excl} reach samples outside U_G or without equilibrium",
        s.tried.len(),
        z.0,
        z.1
    );
    if let Some((m, r)) = best_ii {
        out += &format!(
            "; best (ii) margin of a pipe inside U_G: {m:.4} (radius {:.3} through x = {:.3})",
            r.pipe.radius, r.pipe.base.x
        );
    }
    if let Some(r) = both {
        out += &format!(
            "; widest pipe passing (i) and (ii) at every sample in U_G: radius {:.3} through x = {:.3}, with {} samples outside U_G or without equilibrium",
            r.pipe.radius,
            r.pipe.base.x,
            r.excluded.len()
        );
    }
    out
}

/// Parses `fx,fz` (axis names `fx fy fz mx my mz`) into 2 or 3 distinct axes.
pub fn parse_axes(s: &str) -> Result<Vec<Axis>, String> {
    let axes = s
        .split(',')
        .map(|a| {
            let a = a.trim();
            Axis::from_name(a).ok_or_else(|| format!("unknown axis {a:?}: use fx fy fz mx my mz"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if !(2..=3).contains(&axes.len()) {
        return Err(format!("--axes takes 2 or 3 axes, got {}", axes.len()));
    }
    Ok(axes)
}

/// The name of an axis as the pictures write it.
pub fn axis_label(a: Axis) -> &'static str {
    ["f_x", "f_y", "f_z", "m_x", "m_y", "m_z"][a as usize]
}

/// `phi_projection --axes A,B[,C] [--section] [--svg FILE]`: a snapshot (JSON text) in, the
/// exact projection (or section) of its Phi out as one JSON object ([`report::projection_json`]).
#[must_use]
/// The `phi_extremes` command line: `--help`, or one snapshot file (standard input without).
pub fn phi_extremes_tool(args: &[String]) -> ToolOutput {
    if let Some(h) = help(args, usage::PHI_EXTREMES) {
        return h;
    }
    let spec = cli::Spec {
        valued: &[],
        switches: &[],
        repeatable: &[],
        positional: 1,
    };
    let file = match cli::parse(args, &spec) {
        Ok(p) => p.positional.into_iter().next(),
        Err(e) => {
            return ToolOutput::error("phi_extremes", format!("{e}: usage phi_extremes [SNAPSHOT.json]"))
        }
    };
    match snapshot_text(file.as_deref()) {
        Ok(text) => phi_extremes(&text),
        Err(e) => ToolOutput::error("phi_extremes", e),
    }
}

/// The `phi_projection` command line: `--help`, the flags of [`phi_projection`], and one
/// snapshot file (standard input without).
pub fn phi_projection_tool(args: &[String]) -> ToolOutput {
    if let Some(h) = help(args, usage::PHI_PROJECTION) {
        return h;
    }
    let parsed = match cli::parse(args, &projection_spec(1)) {
        Ok(p) => p,
        Err(e) => return ToolOutput::error("phi_projection", format!("{e}: {PROJECTION_USAGE}")),
    };
    match snapshot_text(parsed.positional.first().map(String::as_str)) {
        Ok(text) => phi_projection(&parsed.args, &text),
        Err(e) => ToolOutput::error("phi_projection", e),
    }
}

/// `phi_projection` on snapshot text `input` with its flags `args`.
pub fn phi_projection(args: &[String], input: &str) -> ToolOutput {
    match phi_projection_inner(args, input) {
        Ok((json, code)) => ToolOutput {
            stdout: format!("{json}\n"),
            stderr: String::new(),
            code,
        },
        Err(e) => ToolOutput::error("phi_projection", e),
    }
}

/// `phi_projection`'s flags, with `positional` snapshot files.
fn projection_spec(positional: usize) -> cli::Spec<'static> {
    cli::Spec {
        valued: &["--axes", "--svg"],
        switches: &["--section"],
        repeatable: &[],
        positional,
    }
}

const PROJECTION_USAGE: &str = "usage --axes fx,fz [--section] [--svg FILE] [SNAPSHOT.json]";

fn phi_projection_inner(args: &[String], input: &str) -> Result<(String, u8), String> {
    let args = &cli::parse(args, &projection_spec(0))
        .map_err(|e| format!("{e}: {PROJECTION_USAGE}"))?
        .args;
    let axes = parse_axes(flag(args, "--axes").ok_or("missing --axes (e.g. --axes fx,fz)")?)?;
    let state = Snapshot::from_json(input)
        .and_then(|s| s.to_state())
        .map_err(|e| e.to_string())?;
    let phi = Phi::new(&state).map_err(|e| e.to_string())?;
    let opts = ProjectionOptions::default();
    let outcome = if args.iter().any(|a| a == "--section") {
        let forces = axes.iter().all(|a| (*a as usize) < 3);
        let moments = axes.iter().all(|a| (*a as usize) >= 3);
        let which = match (forces, moments) {
            (true, _) => Section::ZeroMoment,
            (_, true) => Section::ZeroForce,
            _ => return Err("--section needs force axes only (zero-moment section) or moment axes only (zero-force section)".into()),
        };
        polytope::section(&phi, which, &axes, &opts).map_err(|e| e.to_string())?
    } else {
        polytope::projection(&phi, &Subspace::axes(&axes).map_err(|e| e.to_string())?, &opts)
    };
    if let Some(file) = flag(args, "--svg") {
        let labels = render::ProjectionLabels {
            title: "Projection of Phi".into(),
            subtitle: format!(
                "axes {}",
                axes.iter().map(|a| axis_label(*a)).collect::<Vec<_>>().join(", ")
            ),
            axes: axes.iter().map(|a| axis_label(*a).to_string()).collect(),
            unit: if (axes[0] as usize) < 3 {
                "N".into()
            } else {
                "N m".into()
            },
        };
        let ProjectionOutcome::Bounded(p) = &outcome else {
            return Err("--svg needs a bounded, full-dimensional projection".into());
        };
        let svg = if axes.len() == 2 {
            let w = state.weight;
            let mg = forceflow::math::Wrench::new(w.x, w.y, w.z, 0.0, 0.0, 0.0);
            let mg2 = forceflow::math::DVector::from_iterator(2, axes.iter().map(|a| mg[*a as usize]));
            render::projection_svg(p, &mg2, &labels)
        } else {
            render::projection_svg_3d(p, &labels)
        };
        std::fs::write(file, svg).map_err(|e| format!("cannot write {file}: {e}"))?;
    }
    let code = match outcome {
        ProjectionOutcome::SolverTrouble(_) | ProjectionOutcome::TooLarge { .. } => 3,
        _ => 0,
    };
    Ok((report::projection_json(&outcome, axes.len()).to_string(), code))
}

/// The paper hand's Phi for the sphere at `p_g` (`None` outside U_G).
fn sphere_phi(p_g: Point3) -> Option<Phi> {
    let obj = paper::sphere(p_g);
    let Envelopment::Posture(post) = envelop(&paper::hand(), &obj, &EnvelopOptions::default()) else {
        return None;
    };
    let state = GraspState::from_posture(
        post,
        &paper::torques(),
        paper::friction(),
        obj.weight(),
        obj.center_of_gravity(),
    );
    Phi::new(&state).ok()
}

/// The centres of gravity of Fig. 4 and Fig. 5 on the side view's plane (y = 0), N = 40: Fig. 4
/// at the first grid point (row by row from the bottom) where Phi contains the origin, Fig. 5 at
/// the grid point nearest (0.04, 0, -0.30) where Theorem 1 guarantees sliding toward the palm
/// (f_z^min > tol) and Phi excludes the origin.
pub fn shape_figure_points() -> Result<(Point3, Point3), String> {
    use forceflow::wrench::Membership;
    let fig = paper::figure("fig8a").ok_or("missing preset")?;
    let grid = fig.grid(40);
    let mut fig4 = None;
    let mut fig5: Option<(Real, Point3)> = None;
    for j in 0..grid.n {
        for i in 0..grid.n {
            let p = grid.point(i, j);
            let Some(phi) = sphere_phi(p) else { continue };
            match phi.contains_origin() {
                Membership::Inside if fig4.is_none() => fig4 = Some(p),
                Membership::Outside => {
                    let t = forceflow::sliding::sliding_test(
                        std::slice::from_ref(&phi),
                        &[Vector3::z_axis()],
                        forceflow::wrench::Method::Auto,
                    );
                    let up = t[0].verdict().is_some_and(|v| v.slides == Some(Sense::Positive));
                    let dist = (p - Point3::new(0.04, 0.0, -0.30)).norm();
                    if up && fig5.is_none_or(|(d, _)| dist < d) {
                        fig5 = Some((dist, p));
                    }
                }
                _ => {}
            }
        }
    }
    Ok((
        fig4.ok_or("no grid point of Fig. 8(a) where Phi contains the origin")?,
        fig5.ok_or("no grid point of Fig. 8(a) guaranteed to slide to the palm")?
            .1,
    ))
}

/// Fig. 4 and Fig. 5: the (f_x, f_z) projection of Phi for the sphere where it contains the
/// origin and where it slides toward the palm, as SVG and JSON, and the 3-D force projection
/// of Fig. 4's Phi; returns a summary line.
fn shape_figures(write: &dyn Fn(&str, &str) -> Result<(), String>) -> Result<String, String> {
    let (p4, p5) = shape_figure_points()?;
    let axes = [Axis::Fx, Axis::Fz];
    let sub = Subspace::axes(&axes).map_err(|e| e.to_string())?;
    let opts = ProjectionOptions::default();
    let mut line = String::new();
    for (name, p, what) in [
        ("fig4", p4, "Phi contains O: the sphere can stop"),
        ("fig5", p5, "Phi excludes O: the sphere slides to the palm"),
    ] {
        let phi = sphere_phi(p).ok_or("the chosen p_G lies in U_G")?;
        let outcome = polytope::projection(&phi, &sub, &opts);
        let ProjectionOutcome::Bounded(poly) = &outcome else {
            return Err(format!("{name}: the projection is not a bounded polygon"));
        };
        let mg = forceflow::math::DVector::from_vec(vec![0.0, paper::weight().z]);
        let labels = render::ProjectionLabels {
            title: format!("{name}: Phi of the sphere projected on (f_x, f_z)"),
            subtitle: format!("p_G = ({:.3}, {:.3}, {:.3}) m: {what}", p.x, p.y, p.z),
            axes: axes.iter().map(|a| axis_label(*a).to_string()).collect(),
            unit: "N".into(),
        };
        write(
            &format!("{name}.svg"),
            &render::projection_svg(poly, &mg, &labels),
        )?;
        let json = serde_json::json!({
            "figure": name,
            "object": "sphere",
            "p_g": [p.x, p.y, p.z],
            "axes": ["fx", "fz"],
            "contains_origin": matches!(phi.contains_origin(), forceflow::wrench::Membership::Inside),
            "projection": report::projection_json(&outcome, 2),
        });
        write(
            &format!("{name}.json"),
            &serde_json::to_string_pretty(&json).unwrap_or_default(),
        )?;
        line += &format!(
            "{name}: p_G = ({:.3}, {:.3}, {:.3}), {} vertices, area {:.4} N^2; ",
            p.x,
            p.y,
            p.z,
            poly.vertices().len(),
            poly.measure()
        );
        if name == "fig4" {
            let forces = Subspace::axes(&[Axis::Fx, Axis::Fy, Axis::Fz]).map_err(|e| e.to_string())?;
            if let ProjectionOutcome::Bounded(p3) = polytope::projection(&phi, &forces, &opts) {
                let labels = render::ProjectionLabels {
                    title: "fig4: the force projection of Phi (sphere), orthographic".into(),
                    subtitle: format!(
                        "p_G = ({:.3}, {:.3}, {:.3}) m, volume {:.4} N^3",
                        p.x,
                        p.y,
                        p.z,
                        p3.measure()
                    ),
                    axes: vec!["f_x".into(), "f_y".into(), "f_z".into()],
                    unit: "N".into(),
                };
                write("fig4_forces_3d.svg", &render::projection_svg_3d(&p3, &labels))?;
            }
        }
    }
    Ok(line)
}

/// The torque slice of the paper atlases: tau1 in [0.05, 1.5], tau2 in [0, 0.6] N m, 41 x 41.
pub fn paper_atlas_grid() -> (Vec<Real>, Vec<Real>) {
    let lin = |a: Real, b: Real| {
        (0..41)
            .map(move |k| a + (b - a) * k as Real / 40.0)
            .collect::<Vec<_>>()
    };
    (lin(0.05, 1.5), lin(0.0, 0.6))
}

/// The paper's 84 candidate pipes around `template`, prepared once.
pub fn paper_candidates(
    scene: &forceflow::diagram::ValidScene,
    template: &pipe::VirtualPipe,
) -> Result<Vec<forceflow::synthesis::PreparedPipe>, String> {
    let (offsets, radii) = paper_pipe_candidates();
    let mut out = Vec::new();
    for off in &offsets {
        for &radius in &radii {
            let p = pipe::VirtualPipe {
                base: template.base + off,
                radius,
                ..*template
            };
            out.push(
                forceflow::synthesis::PreparedPipe::new(scene, &p, &PAPER_PIPE_SAMPLING)
                    .map_err(|e| e.to_string())?,
            );
        }
    }
    Ok(out)
}

/// The torque atlas and the synthesis of one object: writes `torque_atlas_<obj>.svg/.json` and
/// `synthesis_<obj>.json`; returns a summary line.
fn torque_figures(
    write: &dyn Fn(&str, &str) -> Result<(), String>,
    scene: &forceflow::diagram::ValidScene,
    template: &pipe::VirtualPipe,
    label: &str,
) -> Result<String, String> {
    use forceflow::synthesis::{
        synthesize_pipe, torque_atlas, PipeSearchOptions, SynthesisOptions, TorqueBounds,
    };
    let key = if label == "sphere" { "sphere" } else { "tsuzumi" };
    let t0 = std::time::Instant::now();
    let candidates = paper_candidates(scene, template)?;
    let fingers = scene.scene().hand.fingers().len();
    let (tau1, tau2) = paper_atlas_grid();
    let slice = move |a: Real, b: Real| Command::Joints(vec![vec![a, b]; fingers]);
    let atlas = torque_atlas(&candidates, &tau1, &tau2, &slice, forceflow::wrench::Method::Auto)
        .map_err(|e| e.to_string())?;
    let atlas_ms = t0.elapsed().as_secs_f64() * 1e3;
    let labels = render::AtlasLabels {
        title: format!("Torque atlas: {label}, best of 84 candidate pipes"),
        subtitle:
            "worst margin of Definition 2 under the shared command (tau_1, tau_2); black line: margin 0"
                .into(),
        axes: ["tau_1".into(), "tau_2".into()],
    };
    write(
        &format!("torque_atlas_{key}.json"),
        &report::atlas_json(label, &atlas, &candidates).to_string(),
    )?;
    let bounds = TorqueBounds::shared(vec![0.05, 0.0], vec![1.5, 0.6], fingers).map_err(|e| e.to_string())?;
    // The command with the candidate pipes, then the pipe's axis and radius with it.
    let (syn, candidates) = synthesize_pipe(
        scene,
        &PAPER_PIPE_SAMPLING,
        candidates,
        &bounds,
        &SynthesisOptions::default(),
        &PipeSearchOptions::default(),
    )
    .map_err(|e| e.to_string())?;
    let proof = forceflow::synthesis::prove_synthesis(
        &candidates,
        &bounds,
        &forceflow::synthesis::ProofOptions::default(),
        syn.best.as_ref(),
    )
    .map_err(|e| e.to_string())?;
    // The atlas with the synthesis' command marked beside the best sampled one.
    let optimum = proof.best.as_ref().and_then(|b| {
        let t = b.torques.flat();
        Some(render::AtlasOptimum {
            at: [*t.first()?, *t.get(1)?],
            margin: b.margin.worst()?,
            note: if proof.proven {
                format!("proven optimum over the box within {:.1e} N", proof.gap())
            } else {
                "best found (not proven)".into()
            },
        })
    });
    write(
        &format!("torque_atlas_{key}.svg"),
        &render::atlas_svg_with_optimum(&atlas, &labels, optimum.as_ref()),
    )?;
    let report = match &proof.best {
        Some(b) => {
            let sc = forceflow::diagram::Scene {
                torques: b.torques.clone(),
                ..scene.scene().clone()
            }
            .validate()
            .map_err(|e| e.to_string())?;
            Some(
                pipe::transition_stability(&sc, candidates[b.candidate].pipe(), &PAPER_PIPE_SAMPLING)
                    .map_err(|e| e.to_string())?,
            )
        }
        None => None,
    };
    write(
        &format!("synthesis_{key}.json"),
        &serde_json::to_string_pretty(&report::synthesis_json(
            label,
            &bounds,
            &syn,
            Some(&proof),
            report.as_ref(),
        ))
        .unwrap_or_default(),
    )?;
    let best = proof.best.as_ref().map_or("none".to_string(), |b| {
        let t = b.torques.flat();
        format!(
            "tau = ({:.3}, {:.3}) N m, pipe radius {:.3} m through ({:.3}, {:.3}), worst margin {:.4} N",
            t[0],
            t[1],
            candidates[b.candidate].pipe().radius,
            candidates[b.candidate].pipe().base.x,
            candidates[b.candidate].pipe().base.y,
            b.margin.worst().unwrap_or(f64::NAN)
        )
    });
    let samples = candidates.iter().map(|c| c.samples().len()).max().unwrap_or(0);
    let proven = if proof.none_stable() {
        format!(
            "proven: no command in the box makes any of the {} pipes stable at its samples (best worst margin <= {:.4} N)",
            candidates.len(),
            proof.upper_bound
        )
    } else if proof.proven {
        format!(
            "proven: no command in the box does better over the {} pipes than {:.4} N (upper bound, gap {:.1e} N)",
            candidates.len(),
            proof.upper_bound,
            proof.gap()
        )
    } else {
        format!(
            "not proven: gap {:.3e} N after {} boxes",
            proof.gap(),
            proof.boxes
        )
    };
    Ok(format!(
        "{label}: a stable (pipe, command) pair {} (tau1 in [0.05, 1.5], tau2 in [0, 0.6] N m); best: {best}; {proven}, each pipe at its {samples} samples (atlas {atlas_ms:.0} ms, search {} evaluations in {:.0} ms, branch and bound {} boxes in {:.0} ms)",
        if proof.best.as_ref().is_some_and(|b| b.margin.stable()) { "exists" } else { "does not exist" },
        syn.evaluations,
        syn.elapsed.as_secs_f64() * 1e3,
        proof.boxes,
        proof.elapsed.as_secs_f64() * 1e3
    ))
}

pub mod cli;
#[cfg(feature = "urdf")]
pub mod diagram;
#[cfg(feature = "urdf")]
pub mod grasp;
#[cfg(feature = "urdf")]
pub mod hands;
#[cfg(all(feature = "urdf", feature = "mesh-io"))]
pub mod stress;
