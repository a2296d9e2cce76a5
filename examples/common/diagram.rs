//! The `diagram` tool: a force-flow diagram of any URDF or MJCF hand around an object.

use super::grasp::{
    check_flags_of, held_hand, load_hand, parse_friction, parse_shape, parse_torque_tolerance, parse_torques,
};
use super::{flag, parse_list, parse_point, ToolOutput};
use forceflow::diagram::{force_flow, torque_robustness, FlowAxis, Grid, Plane, RobustnessOptions, Scene};
use forceflow::geometry::{EnvelopOptions, Object};
use forceflow::grasp::Command;
use forceflow::math::{Isometry3, Point3, Rotation3};
use forceflow::wrench::Method;
use forceflow::{render, report};

const VALUED: [&str; 19] = [
    "--hand",
    "--out",
    "--torque-tolerance",
    "--package",
    "--palm",
    "--palm-normal",
    "--mesh-dir",
    "--object",
    "--plane",
    "--at",
    "--range",
    "--n",
    "--torques",
    "--angles",
    "--mu",
    "--edges",
    "--cone",
    "--weight",
    "--svg",
];
const SWITCHES: [&str; 4] = ["--tip-contacts", "--no-limit-reactions", "--robustness", "--json"];

/// `diagram --hand FILE.urdf [--package NAME=DIR ...] [--palm LINK] [--palm-normal=X,Y,Z] [--mesh-dir=DIR] --object
/// sphere:R | tsuzumi:r | cylinder:R,H | mesh:FILE --plane=xy|xz|yz --at=C
/// --range=U0,U1,V0,V1 --n=N --torques=T1,... [--angles=...with _ entries] [--tip-contacts]
/// [--mu=M] [--edges=L] [--cone=inscribed|circumscribed|exact] [--weight=X,Y,Z] [--svg=FILE]`:
/// prints a one-line summary (the diagram JSON with `--json`, or into `--out FILE`) and writes
/// the SVG when asked.
#[must_use]
pub fn diagram(args: &[String]) -> ToolOutput {
    if let Some(h) = super::help(args, super::usage::DIAGRAM) {
        return h;
    }
    let out = diagram_inner(args).and_then(|(json, warning)| {
        if args.iter().any(|a| a == "--json") {
            return Ok((json, warning));
        }
        if let Some(file) = flag(args, "--out") {
            std::fs::write(file, &json).map_err(|e| format!("--out {file:?}: {e}"))?;
        }
        Ok((summary(&json), warning))
    });
    match out {
        Ok((s, warning)) => ToolOutput {
            stdout: s,
            stderr: warning
                .map(|w| format!("diagram: warning: {w}\n"))
                .unwrap_or_default(),
            code: 0,
        },
        Err(e) => ToolOutput::error("diagram", e),
    }
}

/// The one line `diagram` prints without `--json`: the cells per state.
fn summary(json: &str) -> String {
    let v: serde_json::Value = serde_json::from_str(json).unwrap_or_default();
    let counts: Vec<String> = v["counts"]
        .as_object()
        .into_iter()
        .flatten()
        .filter(|(_, n)| n.as_u64().is_some_and(|n| n > 0))
        .map(|(k, n)| format!("{k} {n}"))
        .collect();
    let cells = v["cells"].as_array().map_or(0, Vec::len);
    format!(
        "diagram: {cells} cells: {} (--json or --out FILE for the document)\n",
        counts.join(", ")
    )
}

/// The warning of a diagram whose every cell is outside U_G: most often the grid misses the
/// hand's workspace, or the palm is on the other side.
fn all_outside(d: &forceflow::diagram::Diagram) -> Option<String> {
    use forceflow::diagram::CellState;
    let mut codes: Vec<&'static str> = Vec::new();
    for c in &d.cells {
        let CellState::Outside { reason, .. } = &c.state else {
            return None;
        };
        if !codes.contains(&reason.code()) {
            codes.push(reason.code());
        }
    }
    let palm = codes.contains(&"reaches_palm");
    Some(format!(
        "every cell is outside U_G ({}): check --plane, --at and --range against the hand's workspace{}",
        codes.join(", "),
        if palm {
            ", and the palm side (--palm-normal)"
        } else {
            ""
        }
    ))
}

/// The plane of `--plane` at `--at`, and its axes' names.
fn plane_of(args: &[String]) -> Result<(Plane, [&'static str; 3]), String> {
    let at = flag(args, "--at").ok_or("missing --at=C (the plane's offset along its normal)")?;
    let c = match parse_list(at, "--at")?[..] {
        [c] => c,
        _ => return Err(format!("bad --at {at:?}: one number")),
    };
    let p = flag(args, "--plane").ok_or("missing --plane=xy|xz|yz")?;
    Plane::named(p, c).ok_or_else(|| format!("bad --plane {p:?}: xy, xz or yz"))
}

fn grid_of(args: &[String], plane: Plane) -> Result<Grid, String> {
    let range = flag(args, "--range").ok_or("missing --range=U0,U1,V0,V1")?;
    let [u0, u1, v0, v1] = parse_list(range, "--range")?[..] else {
        return Err(format!("bad --range {range:?}: four numbers U0,U1,V0,V1"));
    };
    if !(u0 < u1 && v0 < v1) {
        return Err(format!(
            "bad --range {range:?}: U0 < U1 and V0 < V1 (the grid runs from the first to the second of each)"
        ));
    }
    let n = flag(args, "--n").ok_or("missing --n=N")?;
    let n = n.parse::<usize>().map_err(|e| format!("bad --n {n:?}: {e}"))?;
    if n < 2 {
        return Err(format!("bad --n {n}: at least 2"));
    }
    if n.saturating_mul(n) > forceflow::limits::MAX_GRID_CELLS {
        return Err(format!(
            "bad --n {n}: at most {} cells",
            forceflow::limits::MAX_GRID_CELLS
        ));
    }
    Ok(Grid {
        plane,
        u_range: (u0, u1),
        v_range: (v0, v1),
        n,
    })
}

fn diagram_inner(args: &[String]) -> Result<(String, Option<String>), String> {
    let args = &check_flags_of(args, &VALUED, &SWITCHES)?;
    let h = load_hand(args)?;
    let n_act = h.hand.actuators().len();
    let spec = flag(args, "--object").ok_or("missing --object")?;
    let shape = parse_shape(spec)?;
    let weight = flag(args, "--weight").map_or(Ok(Point3::new(0.0, 0.0, -1.0)), parse_point)?;
    let object = Object::try_new(shape, Isometry3::identity(), weight.coords).map_err(|e| e.to_string())?;
    let (plane, names) = plane_of(args)?;
    let grid = grid_of(args, plane)?;
    let torques = parse_torques(args, n_act)?;
    let friction = parse_friction(args)?;
    let hand = match flag(args, "--angles") {
        None => h.hand.clone(),
        Some(_) => held_hand(args, &h.hand)?.ok_or(
            "--angles: a diagram closes the hand at every cell; give _ for the actuators that close",
        )?,
    };
    let scene = Scene {
        hand,
        torques: Command::Actuators(torques),
        object,
        friction,
        orientations: vec![Rotation3::identity()],
        envelop: EnvelopOptions {
            palm_contact: false,
            tip_contacts: args.iter().any(|a| a == "--tip-contacts"),
        },
        method: Method::Auto,
        skip_palm_crossing: false,
        torque_tolerance: parse_torque_tolerance(args, n_act)?,
    }
    .validate()
    .map_err(|e| e.to_string())?;
    let axes: Vec<FlowAxis> = names[..2].iter().filter_map(|a| FlowAxis::world(a)).collect();
    let mut d = force_flow(&scene, &grid, &axes).map_err(|e| e.to_string())?;
    if args.iter().any(|a| a == "--robustness") {
        if scene.scene().torque_tolerance.is_some() {
            return Err(
                "--robustness is measured from the exact command: give it without --torque-tolerance".into(),
            );
        }
        d.robustness =
            torque_robustness(&scene, &d, &RobustnessOptions::default()).map_err(|e| e.to_string())?;
    }
    let hand_name = std::path::Path::new(flag(args, "--hand").unwrap_or("hand"))
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("hand")
        .to_string();
    if let Some(svg) = flag(args, "--svg") {
        let labels = render::Labels {
            title: format!("Force-flow diagram: {hand_name}, {spec}"),
            subtitle: format!(
                "{} = {} m, N = {}, tau = ({}) N m, mu = {}",
                names[2],
                flag(args, "--at").unwrap_or(""),
                grid.n,
                short_list(&scene.scene().torques.flat()),
                // mu as given, or as the default is stated.
                flag(args, "--mu").unwrap_or("tan(pi/18)")
            ) + &flag(args, "--torque-tolerance")
                .map_or(String::new(), |t| format!(", torques +- {t}")),
            u_name: names[0].into(),
            v_name: names[1].into(),
        };
        // The palm drawn where its collision geometry crosses the plane (a hand with one).
        let palm = scene
            .scene()
            .hand
            .palm_solid()
            .map_or_else(Vec::new, |s| grid.section(s, 8));
        std::fs::write(svg, render::diagram_svg_with_palm(&d, &labels, &palm))
            .map_err(|e| format!("--svg {svg:?}: {e}"))?;
    }
    Ok((
        format!("{}\n", report::diagram_json(&d, &hand_name, spec)),
        all_outside(&d),
    ))
}

/// A torque list for a subtitle: every entry up to eight, else the first eight and the count
/// (the JSON has them all).
fn short_list(t: &[f64]) -> String {
    let shown: Vec<String> = t.iter().take(8).map(|t| format!("{t}")).collect();
    if t.len() <= 8 {
        shown.join(", ")
    } else {
        format!("{}, ... {} actuators", shown.join(", "), t.len())
    }
}

/// The diagram's cells as the summary `paper_figures` prints: counts per state.
#[must_use]
pub fn counts(json: &serde_json::Value) -> std::collections::BTreeMap<String, usize> {
    let mut out = std::collections::BTreeMap::new();
    for c in json["cells"].as_array().into_iter().flatten() {
        *out.entry(c["state"].as_str().unwrap_or("?").to_string())
            .or_insert(0) += 1;
    }
    out
}
