//! Hands from MJCF, MuJoCo's format (feature `mjcf`, on roxmltree): the same hand and name
//! table as a URDF ([`crate::urdf::NamedHand`]).
//!
//! # The model read
//! - **Includes**: `<include file>` spliced before anything else is read ([`mod@include`]: paths
//!   from the including file's directory, within the directory the caller allows).
//! - **Compiler**: every `<compiler angle eulerseq autolimits>`, anywhere (MJCF's default angle
//!   unit is degrees; `eulerseq` lower case turns with the frame, upper case about fixed axes;
//!   `autolimits` defaults to true: a joint with a `range` is limited).
//! - **Defaults**: nested `<default class>` (the root class may be named `main`), an element's
//!   `class`, and a body's `childclass` for every element below it; an attribute comes from the
//!   element, else its class, else the class's ancestors.
//! - **Placement**: `pos` with `quat` (normalised), `axisangle`, `euler`, `xyaxes` or `zaxis`,
//!   for bodies, geoms and sites.
//! - **Joints**: `hinge` (MJCF's default type) with `axis` (normalised), `pos`, `range` and
//!   `limited`; an unlimited hinge reads as `[-pi, pi]`, as a URDF `continuous`. A body holds
//!   at most one joint here (two hinges at one point in two bodies, a universal joint, are an
//!   ordinary finger); `slide`, `ball` and `free` joints inside the hand are
//!   [`Error::UnsupportedJoint`] naming the joint.
//! - **Geoms**: `sphere`, `capsule`, `cylinder` (by `size` or by `fromto`) and `box`; a geom is
//!   a collision surface when MuJoCo would collide it with an object of `contype =
//!   conaffinity = 1` (its `contype` or `conaffinity` has bit 0), so visual geoms drop out.
//! - **Coupling**: `<equality><joint joint1 joint2 polycoef>` with a linear polynomial makes
//!   `joint1` follow `joint2` (`q1 = c0 + c1 q2`), as a URDF mimic; limited fixed tendons
//!   ([`tendon`]) become joint ranges, are dropped when they cannot bind, or are
//!   [`crate::kinematics::Tendon`]s of the hand.
//! - **Actuators** (`motor`, `position`, `velocity`, `general`, ... on a `joint` or a fixed
//!   `tendon`, any `gear`; [`mod@actuator`]) are the hand's actuators in the file's order, each
//!   commanding the torque about its group's leader joint (`gain * u` for a MuJoCo force `u`,
//!   [`crate::urdf::NamedHand::actuator_gains`]) (one on a joint outside the hand is dropped); a
//!   joint no actuator drives is its own actuator after them (a passive joint: command it 0).
//! - **Palm**: the body [`UrdfOptions::palm`] names, else the body whose name is or ends with
//!   `palm`, else the first body of `<worldbody>`. Its frame is the hand frame; bodies outside
//!   its subtree (a table, an object, the arm above it) and its own joints are not the hand.
//!   Fingertips come from sites whose name holds `tip`.
//!
//! Refused with a typed error naming the element, when it is part of the hand: `<frame>`, mesh
//! and other geom types, spatial tendons, an actuator over independent joints or on a
//! site or body, two actuators on one coupled group,
//! nonlinear polycoefs, two joints in one body. The rest of the hand's path (link shapes,
//! capsule links, fingertips, the palm's geometry) is the URDF reader's, on the same tree.

pub mod actuator;
pub mod include;
pub mod tendon;

use crate::error::{check_size, Error, Result, Subject};
use crate::math::{Isometry3, Point3, Real, Vector3};
use crate::urdf::{hand_from_urdf, NamedHand, UrdfOptions};
use nalgebra::{Translation3, UnitQuaternion};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// Reads an MJCF file.
///
/// # Errors
/// As [`hand_from_mjcf`], and I/O errors naming the path.
pub fn hand_from_mjcf_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<NamedHand> {
    let path = path.as_ref();
    let text = crate::files::read_text(
        path,
        Subject::Named("MJCF file (bytes)"),
        crate::limits::MAX_URDF_BYTES,
    )?;
    read(&text, options, Some(&crate::files::dir_of(path)))
}

/// Reads a hand file of either format: MJCF when its root element is `<mujoco>`, else URDF
/// ([`crate::urdf::hand_from_urdf_file`]).
///
/// # Errors
/// As the reader of its format.
pub fn hand_from_file(path: impl AsRef<Path>, options: &UrdfOptions) -> Result<NamedHand> {
    let path = path.as_ref();
    let text = crate::files::read_text(
        path,
        Subject::Named("hand file (bytes)"),
        crate::limits::MAX_URDF_BYTES,
    )?;
    // The root element: the first tag that is not a declaration, comment or instruction.
    let mut rest = text.as_str();
    let mjcf = loop {
        let Some(i) = rest.find('<') else { break false };
        rest = &rest[i + 1..];
        // A comment, an instruction or a declaration: skipped whole (a comment may hold tags).
        let end = if rest.starts_with("!--") {
            Some("-->")
        } else if rest.starts_with('?') {
            Some("?>")
        } else if rest.starts_with('!') {
            Some(">")
        } else {
            None
        };
        if let Some(end) = end {
            let Some(j) = rest.find(end) else { break false };
            rest = &rest[j + end.len()..];
            continue;
        }
        break rest.starts_with("mujoco")
            && rest[6..].starts_with(|c: char| c.is_whitespace() || c == '>' || c == '/');
    };
    if mjcf {
        read(&text, options, Some(&crate::files::dir_of(path)))
    } else {
        // The text already read: the file is opened once.
        crate::urdf::hand_from_urdf_text_of(&text, path, options)
    }
}

/// Reads a hand from MJCF text (module docs: what is read, what is refused).
///
/// # Errors
/// [`Error::Urdf`] for malformed XML or a model this reader does not take (naming the element),
/// [`Error::UnsupportedJoint`], [`Error::TooLarge`], and the URDF reader's checks of the tree.
pub fn hand_from_mjcf(text: &str, options: &UrdfOptions) -> Result<NamedHand> {
    read(text, options, None)
}

/// [`hand_from_mjcf`] of text read from a file in `dir` (its includes resolve there).
fn read(text: &str, options: &UrdfOptions, dir: Option<&Path>) -> Result<NamedHand> {
    check_size(
        Subject::Named("MJCF text (bytes)"),
        text.len() as u64,
        crate::limits::MAX_URDF_BYTES,
    )?;
    crate::xml_depth::check(text, crate::limits::MAX_URDF_DEPTH, "MJCF nesting depth")?;
    {
        let doc = roxmltree::Document::parse(text).map_err(|e| bad(format!("malformed XML: {e}")))?;
        let tag = doc.root_element().tag_name().name();
        if tag != "mujoco" {
            return Err(bad(format!("the root element is <{tag}>, not <mujoco>")));
        }
    }
    let files = include::Files {
        root: options.mesh_dir.clone().or_else(|| dir.map(Path::to_path_buf)),
        allow_outside: options.allow_outside_paths,
    };
    let base = dir.or(options.mesh_dir.as_deref()).unwrap_or(Path::new("."));
    let text = include::Expansion::new(&files, text.len()).expand(text, base)?;
    crate::xml_depth::check(&text, crate::limits::MAX_URDF_DEPTH, "MJCF nesting depth")?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| bad(format!("malformed XML: {e}")))?;
    let root = doc.root_element();
    for n in root.descendants().filter(|n| n.is_element()) {
        let name = n.tag_name().name();
        if matches!(name, "replicate" | "attach") {
            return Err(bad(format!("<{name}> is not read yet")));
        }
    }
    let paths = MeshPaths {
        main_dir: dir.or(options.mesh_dir.as_deref()).map(Path::to_path_buf),
        root: files.root.clone(),
        allow_outside: options.allow_outside_paths,
    };
    let mut m = Model::read(root, &paths)?;
    let mut opts = options.clone();
    opts.mesh_dir = files.root.clone();
    let palm = m.palm(options.palm.as_deref())?;
    opts.palm = Some(palm.clone());
    let bands = m.apply_tendons(&palm)?;
    m.resolve_actuators(&palm)?;
    let urdf = m.urdf(&palm)?;
    let mut h = hand_from_urdf(&urdf, &opts)?;
    m.order_actuators(&mut h)?;
    tendon::attach(&m, bands, &mut h)?;
    Ok(h)
}

fn bad(message: String) -> Error {
    Error::Mjcf { message }
}

/// The attributes of one element kind per default class, and each class's parent.
#[derive(Default)]
struct Defaults {
    parent: HashMap<String, Option<String>>,
    attrs: HashMap<(String, String), HashMap<String, String>>,
}

impl Defaults {
    fn read(node: roxmltree::Node<'_, '_>, parent: Option<&str>, d: &mut Defaults) -> Result<()> {
        let class = node.attribute("class").unwrap_or("main").to_string();
        d.parent.insert(class.clone(), parent.map(str::to_string));
        for child in node.children().filter(|c| c.is_element()) {
            let tag = child.tag_name().name();
            if tag == "default" {
                Self::read(child, Some(&class), d)?;
            } else {
                let entry = d.attrs.entry((class.clone(), tag.to_string())).or_default();
                for a in child.attributes() {
                    entry.insert(a.name().to_string(), a.value().to_string());
                }
            }
        }
        Ok(())
    }

    /// Attribute `name` of an element `tag` in class `class` (the class, then its ancestors).
    fn get(&self, class: &str, tag: &str, name: &str) -> Option<String> {
        let mut c = Some(class.to_string());
        for _ in 0..=self.parent.len() {
            let Some(cl) = c else { break };
            if let Some(v) = self
                .attrs
                .get(&(cl.clone(), tag.to_string()))
                .and_then(|a| a.get(name))
            {
                return Some(v.clone());
            }
            c = self.parent.get(&cl).cloned().flatten();
        }
        None
    }
}

/// One element with its class resolved: attributes from itself, else its defaults.
struct El<'a, 'i> {
    node: roxmltree::Node<'a, 'i>,
    class: String,
    defaults: &'a Defaults,
}

impl El<'_, '_> {
    fn get(&self, name: &str) -> Option<String> {
        self.node
            .attribute(name)
            .map(str::to_string)
            .or_else(|| self.defaults.get(&self.class, self.node.tag_name().name(), name))
    }

    fn what(&self) -> String {
        let tag = self.node.tag_name().name();
        match self.node.attribute("name") {
            Some(n) => format!("<{tag} name=\"{n}\">"),
            None => format!("<{tag}>"),
        }
    }

    fn numbers(&self, name: &str) -> Result<Option<Vec<Real>>> {
        let Some(v) = self.get(name) else { return Ok(None) };
        let out: std::result::Result<Vec<Real>, _> = v.split_whitespace().map(str::parse::<Real>).collect();
        match out {
            Ok(x) if x.iter().all(|v| v.is_finite()) => Ok(Some(x)),
            _ => Err(bad(format!(
                "{}: {name}=\"{v}\" is not a list of finite numbers",
                self.what()
            ))),
        }
    }

    fn fixed<const N: usize>(&self, name: &str) -> Result<Option<[Real; N]>> {
        match self.numbers(name)? {
            None => Ok(None),
            Some(v) if v.len() == N => Ok(Some(std::array::from_fn(|i| v[i]))),
            Some(v) => Err(bad(format!(
                "{}: {name} has {} numbers, expected {N}",
                self.what(),
                v.len()
            ))),
        }
    }
}

/// The compiler settings that change how numbers read.
struct Compiler {
    degrees: bool,
    eulerseq: Vec<char>,
    autolimits: bool,
    /// Mesh assets by name: the URDF `<mesh>` geometry of each (its file under the directory
    /// meshes may come from, and its scale), or why it is not read.
    meshes: HashMap<String, std::result::Result<String, String>>,
}

/// Where mesh files resolve: the main file's directory (MuJoCo's `meshdir` is relative to it)
/// and the directory they must stay inside.
struct MeshPaths {
    main_dir: Option<std::path::PathBuf>,
    root: Option<std::path::PathBuf>,
    allow_outside: bool,
}

impl MeshPaths {
    /// `file` (relative to the main file's directory, through `meshdir`) as a path under the
    /// root, or absolute when outside paths are allowed.
    fn resolve(&self, file: &str) -> std::result::Result<String, String> {
        let (Some(main), Some(root)) = (&self.main_dir, &self.root) else {
            return Err(
                "MJCF text without a directory cannot read mesh files (read the file, or give a mesh_dir)"
                    .into(),
            );
        };
        let abs = |p: &Path| {
            std::path::absolute(p)
                .map(|p| include::normalize(&p))
                .map_err(|e| e.to_string())
        };
        let full = abs(&main.join(file))?;
        let root = abs(root)?;
        match full.strip_prefix(&root) {
            Ok(rel) if !Path::new(file).is_absolute() => Ok(rel.to_string_lossy().into_owned()),
            _ if self.allow_outside => Ok(full.to_string_lossy().into_owned()),
            _ => Err("the path leaves the directory files may come from".into()),
        }
    }
}

struct Body {
    name: String,
    pose: Isometry3,
    joint: Option<HingeJoint>,
    /// A joint this reader does not take (refused only if the body is part of the hand): a
    /// joint of another type (its name and type), or why not.
    refused: Option<std::result::Result<(String, &'static str), String>>,
    geoms: Vec<(Isometry3, String)>,
    tips: Vec<(String, Isometry3)>,
    children: Vec<usize>,
}

struct HingeJoint {
    name: String,
    pos: Vector3,
    axis: Vector3,
    range: Option<(Real, Real)>,
}

struct Model {
    bodies: Vec<Body>,
    roots: Vec<usize>,
    mimic: HashMap<String, (String, Real, Real)>,
    /// The file's actuators as written ([`actuator::FileActuator`]), until resolved.
    file_actuators: Vec<actuator::FileActuator>,
    /// Per resolved actuator: the leader joint of the group it drives.
    actuators: Vec<String>,
    /// Per resolved actuator (beside `actuators`): its torque per unit of its force.
    gains: Vec<Real>,
    /// Every joint's name in the file (of any type, in or out of the hand).
    all_joints: Vec<String>,
    /// Per resolved actuator (beside `actuators`): its torque range, when force-limited.
    torque_ranges: Vec<Option<(Real, Real)>>,
    /// Limited fixed tendons.
    tendons: Vec<tendon::Fixed>,
    /// Every fixed tendon's joints and coefficients, by name.
    tendon_terms: HashMap<String, Vec<(String, Real)>>,
}

impl Model {
    fn read(root: roxmltree::Node<'_, '_>, paths: &MeshPaths) -> Result<Model> {
        let mut defaults = Defaults::default();
        for d in root.children().filter(|c| c.has_tag_name("default")) {
            Defaults::read(d, None, &mut defaults)?;
        }
        // Every <compiler> counts, a later attribute over an earlier one (includes splice them
        // anywhere, before or after <worldbody>).
        let comps: Vec<_> = root.children().filter(|c| c.has_tag_name("compiler")).collect();
        let attr = |n: &str| comps.iter().rev().find_map(|c| c.attribute(n));
        let mut compiler = Compiler {
            degrees: attr("angle").is_none_or(|a| a == "degree"),
            eulerseq: attr("eulerseq").unwrap_or("xyz").chars().collect(),
            autolimits: attr("autolimits").is_none_or(|a| a == "true"),
            meshes: HashMap::new(),
        };
        let meshdir = attr("meshdir").or_else(|| attr("assetdir"));
        for m in root
            .children()
            .filter(|c| c.has_tag_name("asset"))
            .flat_map(|a| a.children())
            .filter(|c| c.has_tag_name("mesh"))
        {
            let el = El {
                node: m,
                class: m.attribute("class").unwrap_or("main").into(),
                defaults: &defaults,
            };
            let file = el.get("file");
            let Some(name) = m.attribute("name").map(str::to_string).or_else(|| {
                file.as_deref()
                    .and_then(|f| Path::new(f).file_stem())
                    .map(|s| s.to_string_lossy().into_owned())
            }) else {
                continue;
            };
            let geometry = match file {
                None => Err(format!("mesh {name:?}: inline vertex data is not read")),
                Some(f) => {
                    let joined = match meshdir {
                        Some(d) if !Path::new(&f).is_absolute() => Path::new(d).join(&f),
                        _ => std::path::PathBuf::from(&f),
                    };
                    let scale = el.fixed::<3>("scale")?.unwrap_or([1.0; 3]);
                    paths
                        .resolve(&joined.to_string_lossy())
                        .map(|rel| {
                            format!(
                                "<mesh filename=\"{}\" scale=\"{:e} {:e} {:e}\"/>",
                                esc(&rel),
                                scale[0],
                                scale[1],
                                scale[2]
                            )
                        })
                        .map_err(|why| format!("mesh {name:?} ({f}): {why}"))
                }
            };
            compiler.meshes.insert(name, geometry);
        }
        if compiler.eulerseq.len() != 3 || !compiler.eulerseq.iter().all(|c| "xyzXYZ".contains(*c)) {
            return Err(bad(format!(
                "<compiler eulerseq> {:?}: three of x, y, z, X, Y, Z",
                attr("eulerseq")
            )));
        }
        let mut m = Model {
            bodies: Vec::new(),
            roots: Vec::new(),
            mimic: HashMap::new(),
            actuators: Vec::new(),
            all_joints: Vec::new(),
            torque_ranges: Vec::new(),
            tendons: Vec::new(),
            tendon_terms: HashMap::new(),
            file_actuators: Vec::new(),
            gains: Vec::new(),
        };
        for wb in root.children().filter(|c| c.has_tag_name("worldbody")) {
            for b in wb.children().filter(|c| c.has_tag_name("body")) {
                let k = m.body(b, "main", &defaults, &compiler)?;
                m.roots.push(k);
            }
        }
        for eq in root.children().filter(|c| c.has_tag_name("equality")) {
            for j in eq.children().filter(|c| c.is_element()) {
                let el = El {
                    node: j,
                    class: j.attribute("class").unwrap_or("main").into(),
                    defaults: &defaults,
                };
                if j.tag_name().name() != "joint" {
                    return Err(bad(format!("{}: only <equality><joint> is read", el.what())));
                }
                let (Some(j1), Some(j2)) = (el.get("joint1"), el.get("joint2")) else {
                    return Err(bad(format!(
                        "{}: a joint coupling names joint1 and joint2",
                        el.what()
                    )));
                };
                let c = el
                    .numbers("polycoef")?
                    .unwrap_or_else(|| vec![0.0, 1.0, 0.0, 0.0, 0.0]);
                if c.len() > 5 || c.iter().skip(2).any(|v| *v != 0.0) || c.len() < 2 {
                    return Err(bad(format!("{}: polycoef {c:?} is not linear", el.what())));
                }
                m.mimic.insert(j1, (j2, c[1], c[0]));
            }
        }
        for acts in root.children().filter(|c| c.has_tag_name("actuator")) {
            for a in acts.children().filter(|c| c.is_element()) {
                let el = El {
                    node: a,
                    class: a.attribute("class").unwrap_or("main").into(),
                    defaults: &defaults,
                };
                m.file_actuators.push(actuator::read(&el, compiler.autolimits)?);
            }
        }
        for t in root.children().filter(|c| c.has_tag_name("tendon")) {
            tendon::read(t, &defaults, &mut m.tendons, &mut m.tendon_terms)?;
        }
        Ok(m)
    }

    /// Reads `node` (a `<body>`) under the inherited class `inherited`; returns its index.
    fn body(
        &mut self,
        node: roxmltree::Node<'_, '_>,
        inherited: &str,
        d: &Defaults,
        c: &Compiler,
    ) -> Result<usize> {
        if self.bodies.len() >= crate::limits::MAX_URDF_LINKS {
            return Err(Error::TooLarge {
                what: Subject::Named("MJCF bodies"),
                size: self.bodies.len() as u64 + 1,
                limit: crate::limits::MAX_URDF_LINKS as u64,
            });
        }
        let el = El {
            node,
            class: inherited.into(),
            defaults: d,
        };
        let name = node
            .attribute("name")
            .map_or_else(|| format!("body{}", self.bodies.len()), str::to_string);
        let pose = placement(&el, c)?;
        let child_class = node.attribute("childclass").unwrap_or(inherited).to_string();
        let mut joint = None;
        let mut refused = None;
        let mut geoms = Vec::new();
        let mut tips = Vec::new();
        let k = self.bodies.len();
        self.bodies.push(Body {
            name: name.clone(),
            pose,
            joint: None,
            refused: None,
            geoms: Vec::new(),
            tips: Vec::new(),
            children: Vec::new(),
        });
        let mut children = Vec::new();
        // The body's elements in document order, those inside <frame>s too, each with the
        // frames' placement and the class scope the innermost frame's childclass sets.
        let mut items = Vec::new();
        framed_items(node, Isometry3::identity(), &child_class, 0, d, c, &mut items)?;
        for (ch, at, class, framed) in items {
            let el = El {
                node: ch,
                class,
                defaults: d,
            };
            if framed && matches!(ch.tag_name().name(), "joint" | "freejoint") {
                return Err(bad(format!(
                    "{}: a joint inside a <frame> (MuJoCo refuses it too)",
                    el.what()
                )));
            }
            match ch.tag_name().name() {
                "joint" | "freejoint" => {
                    let kind = if ch.has_tag_name("freejoint") {
                        "free".into()
                    } else {
                        el.get("type").unwrap_or_else(|| "hinge".into())
                    };
                    let jname = ch
                        .attribute("name")
                        .map_or_else(|| format!("{name}_joint"), str::to_string);
                    self.all_joints.push(jname.clone());
                    if kind != "hinge" {
                        let kind: &'static str = match kind.as_str() {
                            "slide" => "slide",
                            "ball" => "ball",
                            "free" => "free",
                            _ => "unknown",
                        };
                        refused.get_or_insert(Ok((jname, kind)));
                        continue;
                    }
                    if joint.is_some() {
                        refused.get_or_insert(Err(format!(
                            "body {name:?}: two joints in one body are not read yet"
                        )));
                        continue;
                    }
                    let axis = Vector3::from(el.fixed::<3>("axis")?.unwrap_or([0.0, 0.0, 1.0]));
                    let pos = Vector3::from(el.fixed::<3>("pos")?.unwrap_or([0.0; 3]));
                    let range = el.fixed::<2>("range")?;
                    let limited = match el.get("limited").as_deref() {
                        Some("true") => true,
                        Some("false") => false,
                        _ => c.autolimits && range.is_some(),
                    };
                    let unit = if c.degrees {
                        std::f64::consts::PI / 180.0
                    } else {
                        1.0
                    };
                    joint = Some(HingeJoint {
                        name: jname,
                        pos,
                        axis,
                        range: if limited {
                            range.map(|r| (r[0] * unit, r[1] * unit))
                        } else {
                            None
                        },
                    });
                }
                "geom" => match geom(&el, c) {
                    Ok(Some((pose, g))) => geoms.push((at * pose, g)),
                    Ok(None) => {}
                    // Refused only if the body is the hand's (a forearm's mesh is not).
                    Err(Error::Mjcf { message }) => {
                        refused.get_or_insert(Err(message));
                    }
                    Err(e) => return Err(e),
                },
                "site" => {
                    if let Some(n) = ch.attribute("name").filter(|n| n.contains("tip")) {
                        tips.push((n.to_string(), at * placement(&el, c)?));
                    }
                }
                "body" => children.push((ch, at, el.class.clone())),
                _ => {}
            }
        }
        for (ch, at, scope) in children {
            let j = self.body(ch, &scope, d, c)?;
            self.bodies[j].pose = at * self.bodies[j].pose;
            self.bodies[k].children.push(j);
        }
        let b = &mut self.bodies[k];
        b.joint = joint;
        b.refused = refused;
        b.geoms = geoms;
        b.tips = tips;
        Ok(k)
    }

    /// The hand's actuators in the file's `<actuator>` order, the joints no actuator drives
    /// after them (passive: their command is theirs to set, 0 for a free joint).
    fn order_actuators(&self, h: &mut NamedHand) -> Result<()> {
        let acts = h.hand.actuators();
        let mut order: Vec<usize> = Vec::with_capacity(acts.len());
        let mut ranges = Vec::with_capacity(acts.len());
        let mut gains = Vec::with_capacity(acts.len());
        for ((j, range), gain) in self.actuators.iter().zip(&self.torque_ranges).zip(&self.gains) {
            // An actuator on a joint of the file outside the hand (a wrist, an arm, the palm's
            // own joint) is not the hand's.
            let in_hand = h.fingers.iter().any(|f| f.joints.contains(j));
            if !in_hand && self.all_joints.contains(j) && !h.actuators.iter().any(|n| n.contains(j)) {
                continue;
            }
            let k = h
                .actuators
                .iter()
                .position(|names| &names[0] == j)
                .ok_or_else(|| {
                    let what = if h.actuators.iter().any(|n| n.contains(j)) {
                        "drives a coupled follower"
                    } else {
                        "names no joint of the hand"
                    };
                    bad(format!("the actuator on joint {j:?} {what}"))
                })?;
            if order.contains(&k) {
                return Err(bad(format!("two actuators on joint {j:?}")));
            }
            order.push(k);
            ranges.push(*range);
            gains.push(*gain);
        }
        let passive: Vec<usize> = (0..acts.len()).filter(|k| !order.contains(k)).collect();
        order.extend(passive);
        ranges.resize(acts.len(), None);
        gains.resize(acts.len(), 1.0);
        h.actuator_gains = if gains.iter().any(|&g| g != 1.0) {
            gains
        } else {
            Vec::new()
        };
        h.torque_ranges = if ranges.iter().any(Option::is_some) {
            ranges
        } else {
            Vec::new()
        };
        if order.iter().copied().eq(0..acts.len()) {
            return Ok(());
        }
        let list: Vec<_> = order.iter().map(|&k| acts[k].clone()).collect();
        h.hand = h.hand.clone().with_actuators(list)?;
        h.actuators = order.iter().map(|&k| h.actuators[k].clone()).collect();
        Ok(())
    }

    /// The palm body's name: `named`, else the body whose name is or ends with `palm`, else the
    /// first body.
    fn palm(&self, named: Option<&str>) -> Result<String> {
        if let Some(n) = named {
            return self
                .bodies
                .iter()
                .find(|b| b.name == n)
                .map(|b| b.name.clone())
                .ok_or_else(|| bad(format!("no body named {n:?} for the palm")));
        }
        self.bodies
            .iter()
            .find(|b| b.name.ends_with("palm"))
            .or_else(|| self.roots.first().map(|&r| &self.bodies[r]))
            .map(|b| b.name.clone())
            .ok_or_else(|| bad("no <body> in <worldbody>".into()))
    }

    /// The palm's subtree as URDF text: the palm body is the root link (its frame the hand
    /// frame), each body below it a link whose frame sits at its joint (a body without a
    /// joint hangs on a fixed joint).
    fn urdf(&self, palm: &str) -> Result<String> {
        let p = self
            .bodies
            .iter()
            .position(|b| b.name == palm)
            .ok_or_else(|| bad(format!("no body {palm:?}")))?;
        let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"mjcf\">\n");
        let mut stack = vec![p];
        let mut joints = String::new();
        while let Some(k) = stack.pop() {
            let b = &self.bodies[k];
            if let (Some(r), false) = (&b.refused, k == p) {
                return Err(match r {
                    Ok((joint, kind)) => Error::UnsupportedJoint {
                        joint: joint.clone(),
                        kind,
                    },
                    Err(m) => bad(m.clone()),
                });
            }
            // The link frame: the body frame moved to its joint's position (the palm's own
            // frame, its joint not the hand's, is the hand frame).
            let o = if k == p { Vector3::zeros() } else { offset(b) };
            let shift = Isometry3::translation(-o.x, -o.y, -o.z);
            let _ = writeln!(s, "  <link name=\"{}\">", esc(&b.name));
            for (at, geometry) in &b.geoms {
                let _ = writeln!(
                    s,
                    "    <collision>{}<geometry>{geometry}</geometry></collision>",
                    origin(&(shift * at))
                );
            }
            s.push_str("  </link>\n");
            for (name, at) in &b.tips {
                let _ = writeln!(s, "  <link name=\"{}\"/>", esc(name));
                let _ = writeln!(
                    joints,
                    "  <joint name=\"{}_fixed\" type=\"fixed\"><parent link=\"{}\"/><child link=\"{}\"/>{}</joint>",
                    esc(name),
                    esc(&b.name),
                    esc(name),
                    origin(&(shift * at))
                );
            }
            for &ch in &b.children {
                let c = &self.bodies[ch];
                let at = shift * c.pose * Isometry3::translation(offset(c).x, offset(c).y, offset(c).z);
                match &c.joint {
                    Some(j) => {
                        let (kind, limit) = match j.range {
                            Some((lo, hi)) => (
                                "revolute",
                                format!(
                                    "<limit lower=\"{lo:e}\" upper=\"{hi:e}\" effort=\"1\" velocity=\"1\"/>"
                                ),
                            ),
                            None => ("continuous", String::new()),
                        };
                        let mimic = self.mimic.get(&j.name).map_or(String::new(), |(l, mult, off)| {
                            format!(
                                "<mimic joint=\"{}\" multiplier=\"{mult:e}\" offset=\"{off:e}\"/>",
                                esc(l)
                            )
                        });
                        let _ = writeln!(
                            joints,
                            "  <joint name=\"{}\" type=\"{kind}\"><parent link=\"{}\"/><child link=\"{}\"/>{}<axis xyz=\"{:e} {:e} {:e}\"/>{limit}{mimic}</joint>",
                            esc(&j.name),
                            esc(&b.name),
                            esc(&c.name),
                            origin(&at),
                            j.axis.x,
                            j.axis.y,
                            j.axis.z
                        );
                    }
                    None => {
                        let _ = writeln!(
                            joints,
                            "  <joint name=\"{}_fixed\" type=\"fixed\"><parent link=\"{}\"/><child link=\"{}\"/>{}</joint>",
                            esc(&c.name),
                            esc(&b.name),
                            esc(&c.name),
                            origin(&at)
                        );
                    }
                }
            }
            // Depth first, the first child first (the file's finger order).
            stack.extend(b.children.iter().rev());
        }
        s.push_str(&joints);
        s.push_str("</robot>\n");
        Ok(s)
    }
}

/// One element of a body: the node, the placement of the frames around it, its class, and
/// whether it sits inside a frame.
type Item<'a, 'i> = (roxmltree::Node<'a, 'i>, Isometry3, String, bool);

/// The elements of `n` (a body or a frame inside one) into `out`, in document order, frames
/// opened: their placement composed into `at`, their `childclass` the scope inside.
fn framed_items<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    at: Isometry3,
    scope: &str,
    depth: usize,
    d: &Defaults,
    c: &Compiler,
    out: &mut Vec<Item<'a, 'i>>,
) -> Result<()> {
    for ch in n.children().filter(|n| n.is_element()) {
        if ch.has_tag_name("frame") {
            if depth >= crate::limits::MAX_URDF_DEPTH {
                return Err(bad("<frame>s nested too deep".into()));
            }
            let el = El {
                node: ch,
                class: scope.to_string(),
                defaults: d,
            };
            let inner = ch.attribute("childclass").unwrap_or(scope);
            framed_items(ch, at * placement(&el, c)?, inner, depth + 1, d, c, out)?;
        } else {
            let class = ch.attribute("class").unwrap_or(scope).to_string();
            out.push((ch, at, class, depth > 0));
        }
    }
    Ok(())
}

/// A body's joint position (zero without a joint).
fn offset(b: &Body) -> Vector3 {
    b.joint.as_ref().map_or_else(Vector3::zeros, |j| j.pos)
}

/// `s` as XML attribute text.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A URDF `<origin>` of a pose (roll, pitch, yaw with `R = Rz Ry Rx`).
fn origin(at: &Isometry3) -> String {
    let t = at.translation.vector;
    let (r, p, y) = at.rotation.euler_angles();
    format!(
        "<origin xyz=\"{:e} {:e} {:e}\" rpy=\"{r:e} {p:e} {y:e}\"/>",
        t.x, t.y, t.z
    )
}

/// `pos` with the element's orientation (`quat`, `axisangle`, `euler`, `xyaxes` or `zaxis`).
fn placement(el: &El<'_, '_>, c: &Compiler) -> Result<Isometry3> {
    let pos = Vector3::from(el.fixed::<3>("pos")?.unwrap_or([0.0; 3]));
    let unit = if c.degrees {
        std::f64::consts::PI / 180.0
    } else {
        1.0
    };
    let given: Vec<&str> = ["quat", "axisangle", "euler", "xyaxes", "zaxis"]
        .into_iter()
        .filter(|a| el.node.attribute(*a).is_some())
        .collect();
    if given.len() > 1 {
        return Err(bad(format!(
            "{}: orientation given twice ({})",
            el.what(),
            given.join(", ")
        )));
    }
    let zero = |v: &Vector3| v.norm() == 0.0;
    let rot = if let Some(q) = el.fixed::<4>("quat")? {
        let q = nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]);
        if q.norm() == 0.0 {
            return Err(bad(format!("{}: a zero quaternion", el.what())));
        }
        UnitQuaternion::from_quaternion(q)
    } else if let Some(a) = el.fixed::<4>("axisangle")? {
        let axis = Vector3::new(a[0], a[1], a[2]);
        if zero(&axis) {
            return Err(bad(format!("{}: a zero axis", el.what())));
        }
        UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), a[3] * unit)
    } else if let Some(e) = el.fixed::<3>("euler")? {
        let mut q = UnitQuaternion::identity();
        for (ch, angle) in c.eulerseq.iter().zip(e) {
            let axis = match ch.to_ascii_lowercase() {
                'x' => Vector3::x_axis(),
                'y' => Vector3::y_axis(),
                _ => Vector3::z_axis(),
            };
            let r = UnitQuaternion::from_axis_angle(&axis, angle * unit);
            // Lower case: about the moving frame's axis; upper case: about the fixed one.
            q = if ch.is_ascii_lowercase() { q * r } else { r * q };
        }
        q
    } else if let Some(xy) = el.fixed::<6>("xyaxes")? {
        let x = Vector3::new(xy[0], xy[1], xy[2]);
        let y = Vector3::new(xy[3], xy[4], xy[5]);
        let x = x
            .try_normalize(0.0)
            .ok_or_else(|| bad(format!("{}: a zero x axis", el.what())))?;
        let y = (y - x * x.dot(&y))
            .try_normalize(0.0)
            .ok_or_else(|| bad(format!("{}: y parallel to x", el.what())))?;
        let z = x.cross(&y);
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(
            nalgebra::Matrix3::from_columns(&[x, y, z]),
        ))
    } else if let Some(z) = el.fixed::<3>("zaxis")? {
        let z = Vector3::from(z);
        let z = z
            .try_normalize(0.0)
            .ok_or_else(|| bad(format!("{}: a zero z axis", el.what())))?;
        UnitQuaternion::rotation_between(&Vector3::z(), &z)
            .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
    } else {
        UnitQuaternion::identity()
    };
    Ok(Isometry3::from_parts(Translation3::from(pos), rot))
}

/// A collision geom's pose and URDF geometry; `None` for a geom MuJoCo would not collide with
/// an object of `contype = conaffinity = 1`.
fn geom(el: &El<'_, '_>, c: &Compiler) -> Result<Option<(Isometry3, String)>> {
    let int = |n: &str| -> Result<i64> {
        el.get(n).map_or(Ok(1), |v| {
            v.trim()
                .parse()
                .map_err(|_| bad(format!("{}: {n}=\"{v}\"", el.what())))
        })
    };
    if int("contype")? & 1 == 0 && int("conaffinity")? & 1 == 0 {
        return Ok(None);
    }
    let kind = el.get("type").unwrap_or_else(|| "sphere".into());
    let size = el.numbers("size")?.unwrap_or_default();
    let need = |k: usize| -> Result<Real> {
        size.get(k)
            .copied()
            .filter(|v| *v > 0.0)
            .ok_or_else(|| bad(format!("{}: size needs {} positive numbers", el.what(), k + 1)))
    };
    let fromto = el.fixed::<6>("fromto")?;
    match (kind.as_str(), fromto) {
        ("capsule" | "cylinder", Some(ft)) => {
            let (a, b) = (Point3::new(ft[0], ft[1], ft[2]), Point3::new(ft[3], ft[4], ft[5]));
            let axis = b - a;
            if axis.norm() == 0.0 {
                return Err(bad(format!("{}: fromto of zero length", el.what())));
            }
            let rot = UnitQuaternion::rotation_between(&Vector3::z(), &axis)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
            let at = Isometry3::from_parts(Translation3::from(nalgebra::center(&a, &b).coords), rot);
            let r = need(0)?;
            let tag = if kind == "capsule" { "capsule" } else { "cylinder" };
            Ok(Some((
                at,
                format!("<{tag} radius=\"{r:e}\" length=\"{:e}\"/>", axis.norm()),
            )))
        }
        ("capsule" | "cylinder", None) => {
            let (r, h) = (need(0)?, need(1)?);
            let tag = if kind == "capsule" { "capsule" } else { "cylinder" };
            Ok(Some((
                placement(el, c)?,
                format!("<{tag} radius=\"{r:e}\" length=\"{:e}\"/>", 2.0 * h),
            )))
        }
        ("sphere", _) => Ok(Some((
            placement(el, c)?,
            format!("<sphere radius=\"{:e}\"/>", need(0)?),
        ))),
        ("box", _) => {
            let (x, y, z) = (need(0)?, need(1)?, need(2)?);
            Ok(Some((
                placement(el, c)?,
                format!("<box size=\"{:e} {:e} {:e}\"/>", 2.0 * x, 2.0 * y, 2.0 * z),
            )))
        }
        ("mesh", _) => {
            let Some(mesh) = el.get("mesh") else {
                return Err(bad(format!("{}: a mesh geom names no mesh", el.what())));
            };
            match c.meshes.get(&mesh) {
                Some(Ok(geometry)) => Ok(Some((placement(el, c)?, geometry.clone()))),
                Some(Err(why)) => Err(bad(format!("{}: {why}", el.what()))),
                None => Err(bad(format!(
                    "{}: no <mesh name=\"{mesh}\"> in <asset>",
                    el.what()
                ))),
            }
        }
        (other, _) => Err(bad(format!("{}: geom type {other:?} is not read yet", el.what()))),
    }
}
