//! The `grasp` tool: a URDF or MJCF hand around an object, closed by the closing rule or placed at
//! given actuator angles, printed as a posture snapshot.

use super::{flag, parse_list, parse_point, ToolOutput};
use forceflow::friction::{ConeKind, FrictionModel};
use forceflow::geometry::{envelop, posture_at, ContactOptions, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::{GraspState, TorqueTolerance};
use forceflow::kinematics::Hand;
use forceflow::math::{Isometry3, Point3, Real, Rotation3};
use forceflow::snapshot::Snapshot;
use forceflow::urdf::{NamedHand, UrdfOptions};

/// The flags `grasp` takes: with a value, and switches.
const VALUED: [&str; 18] = [
    "--hand",
    "--package",
    "--hold",
    "--torque-tolerance",
    "--palm",
    "--palm-normal",
    "--joint-state",
    "--object",
    "--p-g",
    "--rpy",
    "--angles",
    "--torques",
    "--mu",
    "--edges",
    "--cone",
    "--weight",
    "--tolerance",
    "--mesh-dir",
];
const SWITCHES: [&str; 3] = ["--tip-contacts", "--list", "--no-limit-reactions"];

/// `grasp --hand FILE.urdf [--package NAME=DIR ...] [--palm LINK] [--palm-normal=X,Y,Z] --object sphere:R | tsuzumi:r |
/// cylinder:R,H | mesh:FILE --p-g=X,Y,Z [--rpy=R,P,Y] [--angles=Q1,... |
/// --joint-state=FILE.json [--hold=NAME|INDEX,...]] --torques=T1,... [--mu=M] [--edges=L]
/// [--cone=inscribed|circumscribed|exact] [--weight=X,Y,Z] [--tip-contacts] [--tolerance=D]
/// [--list] [--mesh-dir=DIR]`.
///
/// `--hold` names actuators (by name, a joint they drive, or index) that are position-held at
/// their given angles: their torque is free, as in a closing with `_` entries.
#[must_use]
pub fn grasp(args: &[String]) -> ToolOutput {
    if let Some(h) = super::help(args, super::usage::GRASP) {
        return h;
    }
    match grasp_inner(args) {
        Ok(s) => ToolOutput {
            stdout: s,
            stderr: String::new(),
            code: 0,
        },
        Err(e) => ToolOutput::error("grasp", e),
    }
}

pub use super::cli::check_flags_of;

/// Loads `--hand` with `--palm`, `--palm-normal`, `--mesh-dir` and `--package`s, its joint-limit
/// reactions off under `--no-limit-reactions`.
pub fn load_hand(args: &[String]) -> Result<NamedHand, String> {
    let file = flag(args, "--hand").ok_or("missing --hand FILE.urdf (or an MJCF FILE.xml)")?;
    let palm_normal = flag(args, "--palm-normal")
        .map(|s| parse_point(s).map(|p| p.coords))
        .transpose()?;
    let mut packages = std::collections::BTreeMap::new();
    for p in super::flags(args, "--package") {
        let (name, dir) = p
            .split_once('=')
            .filter(|(n, d)| !n.is_empty() && !d.is_empty())
            .ok_or_else(|| format!("bad --package {p:?}: NAME=DIR"))?;
        if packages
            .insert(name.to_string(), std::path::PathBuf::from(dir))
            .is_some()
        {
            return Err(format!("--package {name:?} is given twice"));
        }
    }
    let options = UrdfOptions {
        palm: flag(args, "--palm").map(str::to_string),
        palm_normal,
        mesh_dir: flag(args, "--mesh-dir").map(std::path::PathBuf::from),
        packages,
        ..Default::default()
    };
    let mut h = forceflow::mjcf::hand_from_file(file, &options).map_err(|e| e.to_string())?;
    if args.iter().any(|a| a == "--no-limit-reactions") {
        h.hand = h.hand.with_limit_reactions(false);
    }
    Ok(h)
}

/// The friction model of `--mu` (default `tan 10 deg`), `--edges` (8) and `--cone`
/// (inscribed).
pub fn parse_friction(args: &[String]) -> Result<FrictionModel, String> {
    let mu = flag(args, "--mu").map_or(Ok((std::f64::consts::PI / 18.0).tan()), |s| {
        s.parse::<Real>().map_err(|e| format!("bad --mu {s:?}: {e}"))
    })?;
    let edges = flag(args, "--edges").map_or(Ok(8), |s| {
        s.parse::<usize>().map_err(|e| format!("bad --edges {s:?}: {e}"))
    })?;
    let c = flag(args, "--cone").unwrap_or("inscribed");
    let cone = ConeKind::from_name(c)
        .ok_or_else(|| format!("bad --cone {c:?}: inscribed, circumscribed or exact"))?;
    FrictionModel::try_new(mu, edges, cone).map_err(|e| e.to_string())
}

/// `--torques`: one per actuator.
pub fn parse_torques(args: &[String], n_act: usize) -> Result<Vec<Real>, String> {
    let torques = parse_list(
        flag(args, "--torques").ok_or("missing --torques=T1,... (one per actuator; see --list)")?,
        "torques",
    )?;
    if torques.len() != n_act {
        return Err(format!(
            "--torques has {} values; the hand has {n_act} actuators (see --list)",
            torques.len()
        ));
    }
    Ok(torques)
}

/// The hand with the actuators that `--angles` gives numbers for held there (`_` entries
/// close); `None` when `--angles` has no `_` entry (a full posture, not a closing).
pub fn held_hand(args: &[String], hand: &Hand) -> Result<Option<Hand>, String> {
    let Some(a) = flag(args, "--angles").filter(|a| a.split(',').any(|x| x.trim() == "_")) else {
        return Ok(None);
    };
    let n_act = hand.actuators().len();
    let entries: Vec<&str> = a.split(',').map(str::trim).collect();
    if entries.len() != n_act {
        return Err(format!(
            "--angles has {} entries; the hand has {n_act} actuators (see --list)",
            entries.len()
        ));
    }
    let mut hand = hand.clone();
    for (i, e) in entries.iter().enumerate().filter(|(_, e)| **e != "_") {
        let q = parse_list(e, "angle")?[0];
        hand = hand
            .with_held(i, q)
            .map_err(|err| format!("--angles entry {i}: {err}"))?;
    }
    Ok(Some(hand))
}

/// Parses an object spec: `sphere:R`, `tsuzumi:r` (the paper's end radius 0.2 m and half
/// length 0.3 m) or `tsuzumi:r,R,h` (middle radius, end radius, half length), `cylinder:R,H` or
/// `mesh:FILE` (STL, OBJ or COLLADA).
pub fn parse_shape(s: &str) -> Result<Shape, String> {
    let (kind, arg) = s.split_once(':').ok_or_else(|| {
        format!("bad object {s:?}: use sphere:R, tsuzumi:r[,R,h], cylinder:R,H or mesh:FILE")
    })?;
    let shape = match kind {
        "sphere" => Shape::sphere(
            parse_list(arg, "sphere radius")?
                .first()
                .copied()
                .unwrap_or(Real::NAN),
        ),
        "tsuzumi" => {
            let r = parse_list(arg, "tsuzumi radius")?;
            match r[..] {
                [r] => Shape::tsuzumi(r, forceflow::paper::R, forceflow::paper::TSUZUMI_HALF_LENGTH),
                [r, end, h] => Shape::tsuzumi(r, end, h),
                _ => return Err(format!("bad object {s:?}: tsuzumi:r or tsuzumi:r,R,h")),
            }
        }
        "cylinder" => match parse_list(arg, "cylinder size")?[..] {
            [r, h] => Shape::cylinder(r, 0.5 * h),
            _ => return Err(format!("bad object {s:?}: cylinder:R,H takes two numbers")),
        },
        "mesh" => {
            let lower = arg.to_ascii_lowercase();
            if [".stl", ".obj", ".dae"].iter().any(|e| lower.ends_with(e)) {
                Shape::from_mesh_file(arg)
            } else {
                return Err(format!("bad object {s:?}: mesh files are .stl, .obj or .dae"));
            }
        }
        _ => {
            return Err(format!(
                "unknown object kind {kind:?}: use sphere, tsuzumi, cylinder or mesh"
            ))
        }
    };
    shape.map_err(|e| e.to_string())
}

/// The hand's structure as JSON: fingers with their joints, actuators in command order.
pub fn hand_listing(h: &NamedHand) -> serde_json::Value {
    let acts = h.hand.actuators();
    serde_json::json!({
        "fingers": h.fingers.iter().map(|f| serde_json::json!({"leaf": f.leaf, "joints": f.joints})).collect::<Vec<_>>(),
        "actuators": acts.iter().zip(&h.actuators).map(|(a, names)| serde_json::json!({
            "names": names,
            "joints": a.drives().iter().map(|d| [d.finger, d.joint]).collect::<Vec<_>>(),
            "multipliers": a.drives().iter().map(|d| d.ratio).collect::<Vec<_>>(),
            "offsets": a.drives().iter().map(|d| d.offset).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "coupled": h.hand.is_coupled(),
    })
}

fn grasp_inner(args: &[String]) -> Result<String, String> {
    let args = &check_flags_of(args, &VALUED, &SWITCHES)?;
    let h = load_hand(args)?;
    let n_act = h.hand.actuators().len();
    if args.iter().any(|a| a == "--list") {
        return Ok(format!(
            "{}\n",
            serde_json::to_string_pretty(&hand_listing(&h)).unwrap_or_default()
        ));
    }
    let p_g = parse_point(flag(args, "--p-g").ok_or("missing --p-g=X,Y,Z")?)?;
    let rpy = flag(args, "--rpy").map_or(Ok(Point3::origin()), parse_point)?;
    let shape = parse_shape(flag(args, "--object").ok_or("missing --object")?)?;
    let weight = flag(args, "--weight").map_or(Ok(Point3::new(0.0, 0.0, -1.0)), parse_point)?;
    let pose = Isometry3::from_parts(
        p_g.coords.into(),
        Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z),
    );
    let obj = Object::try_new(shape, pose, weight.coords).map_err(|e| e.to_string())?;
    let torques = parse_torques(args, n_act)?;
    let friction = parse_friction(args)?;
    let tip = args.iter().any(|a| a == "--tip-contacts");
    let tolerance = flag(args, "--tolerance")
        .map(|s| {
            s.parse::<Real>()
                .map_err(|e| format!("bad --tolerance {s:?}: {e}"))
        })
        .transpose()?;
    if flag(args, "--angles").is_some() && flag(args, "--joint-state").is_some() {
        return Err("--angles and --joint-state are alternatives: give one".into());
    }
    // `--angles` with `_` entries (an extension): hold the given actuators, close the others.
    let held = held_hand(args, &h.hand)?;
    let hand = held.clone().unwrap_or_else(|| h.hand.clone());
    let given = match (
        flag(args, "--angles").filter(|_| held.is_none()),
        flag(args, "--joint-state"),
    ) {
        (Some(a), _) => Some(parse_list(a, "angles")?),
        (None, Some(file)) => Some(joint_state(&h, file)?),
        (None, None) => None,
    };
    let hold = flag(args, "--hold");
    if hold.is_some() && given.is_none() {
        return Err(
            "--hold holds actuators at given angles (--angles of numbers or --joint-state); \
                    in a closing, give the held actuators' angles in --angles and _ for the others"
                .into(),
        );
    }
    let hand = match (hold, &given) {
        (Some(names), Some(q)) => hold_at(&h, names, q)?,
        _ => hand,
    };
    let posture = if let Some(q) = given {
        let joints = h.hand.joint_angles(&q).map_err(|e| format!("--angles: {e}"))?;
        let opts = ContactOptions {
            tolerance,
            palm_contact: false,
        };
        posture_at(&hand, &obj, &joints, &opts).map_err(|e| e.to_string())?
    } else {
        let opts = EnvelopOptions {
            palm_contact: false,
            tip_contacts: tip,
        };
        match envelop(&hand, &obj, &opts) {
            Envelopment::Posture(p) => p,
            Envelopment::Outside(r) => {
                return Ok(format!("{}\n", serde_json::json!({ "outside": r.to_string() })));
            }
            Envelopment::Failed { place } => return Err(format!("numerical failure in {place}")),
        }
    };
    let joint_angles = posture.angles.clone();
    let tolerance = parse_torque_tolerance(args, torques.len())?;
    let mut state = GraspState::for_hand(
        &hand,
        posture,
        &torques,
        friction,
        obj.weight(),
        obj.center_of_gravity(),
    )
    .map_err(|e| e.to_string())?;
    if let Some(t) = &tolerance {
        state.set_torque_tolerance(&hand, t).map_err(|e| e.to_string())?;
    }
    let mut doc: serde_json::Value =
        serde_json::from_str(&Snapshot::from_state(&state).to_json()).map_err(|e| e.to_string())?;
    doc["posture"] = posture_json(&h, &joint_angles)?;
    Ok(format!(
        "{}\n",
        serde_json::to_string_pretty(&doc).unwrap_or_default()
    ))
}

/// `--torque-tolerance=P%` (relative, percent of each torque) or `=D1,...` (N m, one per of the
/// `n` actuators); `None` without the flag.
pub fn parse_torque_tolerance(args: &[String], n: usize) -> Result<Option<TorqueTolerance>, String> {
    let Some(v) = flag(args, "--torque-tolerance") else {
        return Ok(None);
    };
    let bad = || {
        format!("bad --torque-tolerance {v:?}: P% (percent of each torque) or D1,... (N m, one per actuator)")
    };
    if let Some(p) = v.strip_suffix('%') {
        let p: Real = p.trim().parse().map_err(|_| bad())?;
        if !p.is_finite() || p < 0.0 {
            return Err(bad());
        }
        return Ok(Some(TorqueTolerance::Relative(p / 100.0)));
    }
    let d = parse_list(v, "--torque-tolerance").map_err(|_| bad())?;
    if d.len() != n {
        return Err(format!(
            "--torque-tolerance has {} entries; the hand has {n} actuators",
            d.len()
        ));
    }
    if d.iter().any(|x| !x.is_finite() || *x < 0.0) {
        return Err(bad());
    }
    Ok(Some(TorqueTolerance::Absolute(d)))
}

/// The hand with the actuators of `--hold` (names, joint names or indices) held at their
/// given angles `q` (one per actuator).
pub fn hold_at(h: &NamedHand, names: &str, q: &[Real]) -> Result<Hand, String> {
    let mut hand = h.hand.clone();
    let mut seen = Vec::new();
    for name in names.split(',').map(str::trim) {
        let i = match name.parse::<usize>() {
            Ok(i) if i < h.actuators.len() => i,
            Ok(i) => {
                return Err(format!(
                    "--hold {i}: the hand has {} actuators (see --list)",
                    h.actuators.len()
                ))
            }
            Err(_) => h
                .actuators
                .iter()
                .position(|joints| joints.iter().any(|j| j == name))
                .ok_or_else(|| format!("--hold {name:?}: no actuator or joint of that name (see --list)"))?,
        };
        if seen.contains(&i) {
            return Err(format!("--hold names actuator {i} twice"));
        }
        seen.push(i);
        let angle = *q.get(i).ok_or("--hold: fewer given angles than actuators")?;
        hand = hand
            .with_held(i, angle)
            .map_err(|e| format!("--hold {name:?}: {e}"))?;
    }
    Ok(hand)
}

/// The posture's joint angles, so that a planner or a simulator can rebuild it: per actuator
/// in command order (with the actuators' names), and every movable joint by its URDF name.
fn posture_json(h: &NamedHand, angles: &[Vec<Real>]) -> Result<serde_json::Value, String> {
    let by_actuator = h.hand.actuator_angles(angles).map_err(|e| e.to_string())?;
    let mut by_name = serde_json::Map::new();
    for (a, names) in h.hand.actuators().iter().zip(&h.actuators) {
        for (d, name) in a.drives().iter().zip(names) {
            by_name.insert(name.clone(), serde_json::json!(angles[d.finger][d.joint]));
        }
    }
    Ok(serde_json::json!({
        "actuator_names": h.actuator_names(),
        "actuator_angles": by_actuator,
        "joint_angles": angles,
        "by_name": by_name,
    }))
}

/// The actuator angles of a joint-state file (`{"name": angle}`).
fn joint_state(h: &NamedHand, file: &str) -> Result<Vec<Real>, String> {
    let size = std::fs::metadata(file)
        .map_err(|e| format!("--joint-state {file:?}: {e}"))?
        .len();
    if size > forceflow::limits::MAX_SNAPSHOT_BYTES as u64 {
        return Err(format!(
            "--joint-state {file:?}: {size} bytes is past the limit of {}",
            forceflow::limits::MAX_SNAPSHOT_BYTES
        ));
    }
    let text = std::fs::read_to_string(file).map_err(|e| format!("--joint-state {file:?}: {e}"))?;
    let map: std::collections::BTreeMap<String, Real> =
        serde_json::from_str(&text).map_err(|e| format!("--joint-state {file:?}: {e}"))?;
    h.actuator_angles(&map).map_err(|e| format!("--joint-state: {e}"))
}
