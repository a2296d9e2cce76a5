//! The stress campaign: structured random inputs through every public entry point, counted by
//! outcome. A panic, or a call slower than [`CALL_BOUND`], fails the campaign loudly with the
//! seed and iteration that reproduce it. Shared by `examples/stress.rs` and the short campaign
//! in `cargo test`.

use super::hands::hands_dir;
use super::{phi_extremes, phi_projection};
use forceflow::friction::{ConeKind, FrictionModel};
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::{Contact, FingerState, GraspState, Limit, PalmContact, RestingJoint};
use forceflow::kinematics::Joint;
use forceflow::math::{Isometry3, Point3, Real, Rotation3, UnitVector3, Vector3, Wrench};
use forceflow::polytope::{projection, section, ProjectionOptions, ProjectionOutcome, Subspace};
use forceflow::snapshot::Snapshot;
use forceflow::wrench::{Axis, Method, Phi, PhiOutcome, Section};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// The time any one input may take (the slowest path, a tilted solid on the general closing
/// path, takes about 10 ms; a mesh posture about 10 ms; a 3-D projection a few ms).
pub const CALL_BOUND: Duration = Duration::from_secs(2);

/// A deterministic xorshift stream.
pub struct Gen(u64);

impl Gen {
    /// A stream from `seed` (any value).
    pub fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }

    fn u64(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn unit(&mut self) -> Real {
        (self.u64() >> 11) as Real / (1u64 << 53) as Real
    }

    fn below(&mut self, n: usize) -> usize {
        (self.u64() % n.max(1) as u64) as usize
    }

    /// A float that is mostly ordinary, sometimes special (NaN, infinities, huge, tiny, zero).
    fn wild(&mut self, scale: Real) -> Real {
        match self.below(40) {
            0 => Real::NAN,
            1 => Real::INFINITY,
            2 => Real::NEG_INFINITY,
            3 => 1e300,
            4 => -1e-300,
            5 => 0.0,
            _ => scale * (2.0 * self.unit() - 1.0),
        }
    }

    fn vec(&mut self, scale: Real) -> [Real; 3] {
        [self.wild(scale), self.wild(scale), self.wild(scale)]
    }

    fn vec3(&mut self, scale: Real) -> Vector3 {
        Vector3::new(
            scale * (2.0 * self.unit() - 1.0),
            scale * (2.0 * self.unit() - 1.0),
            scale * (2.0 * self.unit() - 1.0),
        )
    }
}

/// Counts per outcome kind.
pub type Counts = BTreeMap<String, usize>;

/// Why a campaign failed.
#[derive(Debug)]
pub struct Failure {
    /// Iteration of the failing input.
    pub iteration: u64,
    /// The generator.
    pub generator: &'static str,
    /// What happened.
    pub what: String,
}

fn error_kind(e: &forceflow::Error) -> String {
    let d = format!("{e:?}");
    format!("error:{}", d.split([' ', '(', '{']).next().unwrap_or("?"))
}

fn phi_kind(o: &PhiOutcome) -> &'static str {
    match o {
        PhiOutcome::Bounded(_) => "bounded",
        PhiOutcome::Unbounded(_) => "unbounded",
        PhiOutcome::Infeasible => "infeasible",
        PhiOutcome::AlmostInfeasible => "almost_infeasible",
        PhiOutcome::SolverTrouble(_) => "solver_trouble",
    }
}

fn projection_kind(o: &ProjectionOutcome) -> &'static str {
    match o {
        ProjectionOutcome::Bounded(_) => "projection:bounded",
        ProjectionOutcome::Unbounded { .. } => "projection:unbounded",
        ProjectionOutcome::Degenerate { .. } => "projection:degenerate",
        ProjectionOutcome::Infeasible => "projection:infeasible",
        ProjectionOutcome::SolverTrouble(_) => "projection:solver_trouble",
        ProjectionOutcome::TooLarge { .. } => "projection:too_large",
    }
}

/// A random snapshot: random sizes, special floats, degenerate cones (empty, zero or repeated
/// generators, zero normals, per-contact `mu` of any sign).
fn snapshot(g: &mut Gen) -> Snapshot {
    use forceflow::snapshot::{SnapshotContact, SnapshotFinger, SnapshotFriction, SnapshotJoint};
    let contact = |g: &mut Gen, links: usize| SnapshotContact {
        link: g.below(links + 1),
        point: g.vec(0.4),
        normal: g.vec(1.0),
        generators: match g.below(4) {
            0 => Some((0..g.below(4)).map(|_| g.vec(1.0)).collect()),
            1 => {
                let v = g.vec(1.0);
                Some(vec![v, v])
            }
            _ => None,
        },
        mu: (g.below(5) == 0).then(|| g.wild(0.5)),
    };
    let fingers = (0..g.below(4))
        .map(|_| {
            let joints = g.below(4);
            SnapshotFinger {
                joints: (0..joints)
                    .map(|_| SnapshotJoint {
                        origin: g.vec(0.4),
                        axis: g.vec(1.0),
                    })
                    .collect(),
                torques: (0..joints + usize::from(g.below(10) == 0))
                    .map(|_| g.wild(0.5))
                    .collect(),
                contacts: (0..g.below(4)).map(|_| contact(g, joints)).collect(),
            }
        })
        .collect();
    Snapshot {
        actuators: vec![],
        at_limit: vec![],
        taut_tendons: vec![],
        torque_tolerance: vec![],
        gravity: g.vec(1.0),
        center_of_gravity: g.vec(0.3),
        friction: SnapshotFriction {
            mu: g.wild(0.5),
            edges: if g.below(50) == 0 { 1 << 40 } else { g.below(12) },
            model: [ConeKind::Inscribed, ConeKind::Circumscribed, ConeKind::Exact][g.below(8).min(2)],
        },
        fingers,
        palm_contacts: (0..usize::from(g.below(6) == 0)).map(|_| contact(g, 0)).collect(),
    }
}

/// A random valid grasp state of 1 to 3 fingers (mostly feasible), for the analysis calls.
fn state(g: &mut Gen) -> GraspState {
    let fingers: Vec<FingerState> = (0..1 + g.below(3))
        .map(|_| {
            let n = 1 + g.below(3);
            let mut o = Point3::from(g.vec3(0.3));
            let joints: Vec<Joint> = (0..n)
                .map(|_| {
                    let axis = Vector3::y() + g.vec3(0.5);
                    let j = Joint::try_new(o, axis).unwrap_or_else(|_| Joint::new(o, Vector3::y_axis()));
                    o += g.vec3(0.3);
                    j
                })
                .collect();
            let contacts: Vec<Contact> = (0..g.below(4))
                .map(|_| {
                    let normal = UnitVector3::try_new(g.vec3(1.0), 1e-6).unwrap_or(Vector3::z_axis());
                    let mut c = Contact::new(g.below(n), Point3::from(g.vec3(0.4)), normal);
                    if g.below(5) == 0 {
                        c.mu = Some(0.5 * g.unit());
                    }
                    c
                })
                .collect();
            let torques = (0..n).map(|_| 0.5 * (2.0 * g.unit() - 1.0)).collect();
            FingerState {
                joints,
                torques,
                contacts,
            }
        })
        .collect();
    let kind = [ConeKind::Inscribed, ConeKind::Circumscribed, ConeKind::Exact][g.below(10).min(2) % 3];
    let kind = if g.below(10) == 0 {
        kind
    } else {
        ConeKind::Inscribed
    };
    // Sometimes a joint or two resting on a limit (one per joint, as validation asks).
    let mut at_limit: Vec<RestingJoint> = Vec::new();
    if g.below(4) == 0 {
        for _ in 0..1 + g.below(2) {
            let finger = g.below(fingers.len());
            let joint = g.below(fingers[finger].joints.len());
            let limit = if g.below(2) == 0 {
                Limit::Lower
            } else {
                Limit::Upper
            };
            if !at_limit.iter().any(|r| (r.finger, r.joint) == (finger, joint)) {
                at_limit.push(RestingJoint { finger, joint, limit });
            }
        }
    }
    GraspState {
        actuators: vec![],
        at_limit,
        taut_tendons: vec![],
        torque_tolerance: vec![],
        fingers,
        palm: if g.below(10) == 0 {
            vec![PalmContact {
                point: Point3::from(g.vec3(0.2)),
                normal: -Vector3::z_axis(),
                generators: None,
                mu: None,
            }]
        } else {
            vec![]
        },
        friction: FrictionModel::try_new(0.5 * g.unit(), 3 + g.below(6), kind).expect("valid model"),
        weight: g.vec3(1.0),
        center_of_gravity: Point3::from(g.vec3(0.2)),
    }
}

/// A random shape (analytic mostly; convex hulls and small meshes sometimes), or the error its
/// constructor gives.
fn shape(g: &mut Gen) -> forceflow::Result<Shape> {
    match g.below(20) {
        0..=7 => Shape::sphere(g.wild(0.3)),
        8..=13 => Shape::tsuzumi(g.wild(0.3).abs(), g.wild(0.3).abs(), g.wild(0.4).abs()),
        14..=15 => Shape::cylinder(g.wild(0.3), g.wild(0.4)),
        16 => Shape::revolution(
            forceflow::geometry::Profile::from_samples(
                {
                    // Knots spanning the solid (a shorter profile is refused).
                    let n = 2 + g.below(6);
                    (0..n).map(|k| -0.3 + 0.6 * k as Real / (n - 1) as Real).collect()
                },
                (0..2 + g.below(6)).map(|_| g.wild(0.3)).collect(),
            )?,
            0.3,
        ),
        17..=18 => {
            let pts: Vec<Point3> = (0..4 + g.below(12)).map(|_| Point3::from(g.vec3(0.2))).collect();
            Shape::convex_hull(&pts)
        }
        _ => {
            // A small closed mesh: a random tetrahedron, maybe degenerate.
            let v: Vec<Point3> = (0..4).map(|_| Point3::from(g.vec3(0.2))).collect();
            Shape::mesh(&v, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
        }
    }
}

/// One input of generator `which`; returns its outcome kinds.
fn one(g: &mut Gen, which: usize, kinds: &mut Vec<String>) -> &'static str {
    match which {
        0 => {
            snapshot_text(g, kinds);
            "snapshot_text"
        }
        1 => {
            structured(g, kinds);
            "structured"
        }
        2 => {
            shapes(g, kinds);
            "shapes"
        }
        3 => {
            mesh_bytes(g, kinds);
            "mesh_bytes"
        }
        4 => {
            urdf_input(g, kinds);
            "urdf"
        }
        5 => {
            grasp_cli(g, kinds);
            "grasp_cli"
        }
        _ => unreachable!("six generators"),
    }
}

/// Snapshot text: a structured snapshot, or a mutated one, through the tools.
fn snapshot_text(g: &mut Gen, kinds: &mut Vec<String>) {
    let mut text = snapshot(g).to_json();
    if g.below(3) == 0 {
        let mut bytes = text.into_bytes();
        for _ in 0..1 + g.below(4) {
            if bytes.is_empty() {
                break;
            }
            let at = g.below(bytes.len());
            match g.below(3) {
                0 => bytes[at] = b"[]{},:-0.e9NaInf\""[g.below(17)],
                1 => {
                    bytes.remove(at);
                }
                _ => bytes.insert(at, b"0123456789,[]-"[g.below(14)]),
            }
        }
        text = String::from_utf8_lossy(&bytes).into_owned();
    }
    kinds.push(format!("phi_extremes:exit{}", phi_extremes(&text).code));
    let axes = ["fx,fz", "fx,fy,fz", "mx,my,mz", "fy,mz"][g.below(4)];
    let mut args = vec!["--axes".to_string(), axes.to_string()];
    if g.below(4) == 0 {
        args.push("--section".into());
    }
    kinds.push(format!(
        "phi_projection:exit{}",
        phi_projection(&args, &text).code
    ));
}

/// Structured states through the analysis calls.
fn structured(g: &mut Gen, kinds: &mut Vec<String>) {
    let s = state(g);
    match Phi::new(&s) {
        Err(e) => kinds.push(error_kind(&e)),
        Ok(mut phi) => {
            kinds.push(phi_kind(&phi.extremes()).into());
            kinds.push(
                format!("membership:{:?}", phi.contains_origin())
                    .chars()
                    .take(30)
                    .collect(),
            );
            let e = Vector3::new(g.unit(), g.unit(), g.unit());
            if let Ok(o) = forceflow::sliding::theorem1(std::slice::from_ref(&phi), &e) {
                kinds.push(format!(
                    "theorem1:{}",
                    format!("{o:?}").split([' ', '(', '{']).next().unwrap_or("?")
                ));
            }
            let d = Wrench::from_fn(|_, _| 2.0 * g.unit() - 1.0);
            let _ = phi.support_detail(&d, Method::Auto);
            let t: Vec<Vec<Real>> = s
                .fingers
                .iter()
                .map(|f| f.torques.iter().map(|x| 2.0 * x).collect())
                .collect();
            if phi.set_torques(&t).is_err() {
                kinds.push("error:set_torques".into());
            }
            let opts = ProjectionOptions {
                max_vertices: 300,
                max_facets: 3000,
                ..ProjectionOptions::default()
            };
            let axes = [Axis::Fx, Axis::Fz, Axis::My];
            let k = 2 + g.below(2);
            if let Ok(sub) = Subspace::axes(&axes[..k]) {
                kinds.push(projection_kind(&projection(&phi, &sub, &opts)).into());
            }
            if let Ok(o) = section(&phi, Section::ZeroMoment, &[Axis::Fx, Axis::Fy, Axis::Fz], &opts) {
                kinds.push(format!("section:{}", projection_kind(&o)));
            }
        }
    }
}

/// Shapes, the enveloping posture, Phi and Theorem 1.
fn shapes(g: &mut Gen, kinds: &mut Vec<String>) {
    match shape(g) {
        Err(e) => kinds.push(error_kind(&e)),
        Ok(sh) => {
            let p = Point3::new(
                0.1 * (2.0 * g.unit() - 1.0),
                0.1 * (2.0 * g.unit() - 1.0),
                -0.15 - 0.25 * g.unit(),
            );
            // Tilted poses (the general closing path) now and then.
            let rot = if g.below(25) == 0 {
                Rotation3::from_scaled_axis(g.vec3(0.3))
            } else {
                Rotation3::identity()
            };
            match Object::try_new(
                sh,
                Isometry3::from_parts(p.coords.into(), rot),
                Vector3::new(0.0, 0.0, -1.0),
            ) {
                Err(e) => kinds.push(error_kind(&e)),
                Ok(obj) => match envelop(&forceflow::paper::hand(), &obj, &EnvelopOptions::default()) {
                    Envelopment::Outside(r) => kinds.push(format!("outside:{}", r.code())),
                    Envelopment::Failed { .. } => kinds.push("error:numerical".into()),
                    Envelopment::Posture(post) => {
                        let st = GraspState::from_posture(
                            post,
                            &forceflow::paper::torques(),
                            forceflow::paper::friction(),
                            obj.weight(),
                            obj.center_of_gravity(),
                        );
                        match Phi::new(&st) {
                            Ok(phi) => {
                                let out = forceflow::sliding::sliding_test(
                                    std::slice::from_ref(&phi),
                                    &[Vector3::z_axis()],
                                    Method::Auto,
                                );
                                kinds.push(format!(
                                    "posture:{}",
                                    if out[0].verdict().is_some() {
                                        "verdict"
                                    } else {
                                        "no_verdict"
                                    }
                                ));
                            }
                            Err(e) => kinds.push(error_kind(&e)),
                        }
                    }
                },
            }
        }
    }
}

/// The grasp command line: random flags and values around a shipped hand.
fn grasp_cli(g: &mut Gen, kinds: &mut Vec<String>) {
    let flags = [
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
        "--palm",
        "--tip-contacts",
        "--list",
        "--bogus",
    ];
    let values = [
        "sphere:0.05",
        "sphere:-1",
        "tsuzumi:0.1",
        "cylinder:0.03,0.2",
        "cube:1",
        "0,0,0.1",
        "0.07,0,0.05",
        "nan,0,0",
        "1,2",
        "0.3,_,_,_",
        "_",
        "0,0.4,0.4,0.4",
        "1e300",
        "-0.5",
        "exact",
        "2",
        "",
        "palm",
    ];
    let hand = ["paper_hand.urdf", "allegro_class.urdf", "bh8_class.urdf"][g.below(3)];
    let mut args = vec![
        "--hand".to_string(),
        hands_dir().join(hand).to_string_lossy().into_owned(),
    ];
    for _ in 0..g.below(8) {
        let f = flags[g.below(flags.len())];
        if g.below(3) == 0 {
            args.push(f.to_string());
        } else {
            args.push(format!("{f}={}", values[g.below(values.len())]));
        }
    }
    let out = super::grasp::grasp(&args);
    kinds.push(format!("grasp:exit_{}", out.code));
    if out.code == 2 && out.stderr.lines().count() != 1 {
        panic!("grasp error not one line: {:?}", out.stderr);
    }
}

/// STL, OBJ and COLLADA bytes into the mesh readers (through a temporary file).
fn mesh_bytes(g: &mut Gen, kinds: &mut Vec<String>) {
    let dir = std::env::temp_dir().join(format!("forceflow-stress-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let format = g.below(3);
    let stl = format == 0;
    let bytes: Vec<u8> = if format == 2 {
        collada_bytes(g)
    } else if stl {
        let tris = g.below(6) as u32;
        let mut b = vec![0u8; 80];
        b.extend((if g.below(4) == 0 { tris + 3 } else { tris }).to_le_bytes());
        for _ in 0..tris {
            for _ in 0..12 {
                b.extend((g.wild(0.3) as f32).to_le_bytes());
            }
            b.extend([0u8, 0]);
        }
        b.truncate(b.len().saturating_sub(g.below(3) * 7));
        b
    } else {
        let mut t = String::new();
        for _ in 0..g.below(8) {
            let v = g.vec(0.3);
            t += &format!("v {} {} {}\n", v[0], v[1], v[2]);
        }
        for _ in 0..g.below(6) {
            t += &format!("f {} {} {}\n", g.below(9) as i64 - 1, g.below(9), g.below(9));
        }
        t.into_bytes()
    };
    let path = dir.join(["m.stl", "m.obj", "m.dae"][format]);
    let r = std::fs::write(&path, &bytes)
        .map_err(forceflow::Error::from)
        .and_then(|()| Shape::from_mesh_file(&path));
    kinds.push(match r {
        Ok(_) => "mesh:ok".into(),
        Err(e) => error_kind(&e),
    });
}

/// A small COLLADA document with random positions, indices (some out of range), unit and node
/// transforms, now and then truncated.
fn collada_bytes(g: &mut Gen) -> Vec<u8> {
    let n = g.below(6);
    let pos: Vec<String> = (0..3 * n).map(|_| format!("{}", g.wild(0.3))).collect();
    let p: Vec<String> = (0..3 * g.below(4))
        .map(|_| format!("{}", g.below(n + 2)))
        .collect();
    let unit = if g.below(4) == 0 { g.wild(1.0) } else { 0.001 };
    let t = g.vec(0.1);
    let text = format!(
        r##"<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1"><asset><unit meter="{unit}"/><up_axis>Y_UP</up_axis></asset><library_geometries><geometry id="g"><mesh><source id="s"><float_array id="a" count="{c}">{pos}</float_array><technique_common><accessor source="#a" count="{n}" stride="3"/></technique_common></source><vertices id="v"><input semantic="POSITION" source="#s"/></vertices><triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>{p}</p></triangles></mesh></geometry></library_geometries><library_visual_scenes><visual_scene id="vs"><node><translate>{} {} {}</translate><rotate>0 0 1 {}</rotate><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes><scene><instance_visual_scene url="#vs"/></scene></COLLADA>"##,
        t[0],
        t[1],
        t[2],
        g.wild(180.0),
        c = 3 * n,
        pos = pos.join(" "),
        p = p.join(" "),
    );
    let mut b = text.into_bytes();
    if g.below(4) == 0 {
        b.truncate(g.below(b.len() + 1));
    }
    b
}

/// URDF text (a shipped hand, mutated or not, or a random chain) into the loader; a loaded hand
/// through both closing rules, a posture at random angles, and Phi.
fn urdf_input(g: &mut Gen, kinds: &mut Vec<String>) {
    use forceflow::geometry::{posture_at, ContactOptions};
    use forceflow::urdf::{hand_from_urdf, UrdfOptions};
    let text = if g.below(4) == 0 {
        // A random serial chain of revolute, fixed and other joints with random geometry.
        let mut t = String::from("<robot name=\"r\"><link name=\"palm\"/>");
        let n = 1 + g.below(5);
        for k in 0..n {
            let geom = match g.below(6) {
                0 => format!(
                    "<box size=\"{} {} {}\"/>",
                    g.wild(0.05),
                    g.wild(0.05),
                    g.wild(0.1)
                ),
                1 => format!(
                    "<cylinder radius=\"{}\" length=\"{}\"/>",
                    g.wild(0.02),
                    g.wild(0.1)
                ),
                2 => format!("<sphere radius=\"{}\"/>", g.wild(0.02)),
                3 => format!(
                    "<capsule radius=\"{}\" length=\"{}\"/>",
                    g.wild(0.02),
                    g.wild(0.1)
                ),
                4 => "<mesh filename=\"package://x/m.stl\"/>".to_string(),
                _ => String::new(),
            };
            t += &format!("<link name=\"l{k}\"><collision><origin xyz=\"0 0 {}\"/><geometry>{geom}</geometry></collision></link>", g.wild(0.05));
            let kind = [
                "revolute",
                "revolute",
                "continuous",
                "fixed",
                "prismatic",
                "floating",
            ][g.below(6)];
            let parent = if k == 0 {
                "palm".to_string()
            } else {
                format!("l{}", k - 1)
            };
            let v = g.vec(1.0);
            let mimic = if k > 0 && g.below(4) == 0 {
                format!("<mimic joint=\"j{}\" multiplier=\"{}\"/>", k - 1, g.wild(1.0))
            } else {
                String::new()
            };
            t += &format!(
                "<joint name=\"j{k}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"l{k}\"/><origin xyz=\"{} {} {}\" rpy=\"{} 0 0\"/><axis xyz=\"{} {} {}\"/><limit lower=\"{}\" upper=\"{}\" effort=\"1\" velocity=\"1\"/>{mimic}</joint>",
                g.wild(0.05), g.wild(0.05), g.wild(0.1), g.wild(3.0), v[0], v[1], v[2], g.wild(1.0), g.wild(2.0)
            );
        }
        t += "</robot>";
        t
    } else {
        let file = ["paper_hand.urdf", "allegro_class.urdf", "bh8_class.urdf"][g.below(3)];
        let mut bytes = std::fs::read(hands_dir().join(file)).unwrap_or_default();
        for _ in 0..g.below(4) {
            if bytes.is_empty() {
                break;
            }
            let at = g.below(bytes.len());
            match g.below(3) {
                0 => bytes[at] = b" <>/=\"0-.e9x"[g.below(12)],
                1 => bytes.truncate(at.max(1)),
                _ => {
                    let piece = bytes[at..(at + 30).min(bytes.len())].to_vec();
                    bytes.splice(at..at, piece);
                }
            }
        }
        String::from_utf8_lossy(&bytes).into_owned()
    };
    let hand = match hand_from_urdf(&text, &UrdfOptions::default()) {
        Ok(h) => h.hand,
        Err(e) => {
            kinds.push(format!("urdf:{}", error_kind(&e)));
            return;
        }
    };
    kinds.push("urdf:hand".into());
    let Ok(obj) = Shape::sphere(0.02 + 0.1 * g.unit()).and_then(|s| {
        Object::try_new(
            s,
            Isometry3::translation(g.wild(0.1), g.wild(0.1), g.wild(0.2)),
            Vector3::new(0.0, 0.0, -1.0),
        )
    }) else {
        kinds.push("urdf:bad_object".into());
        return;
    };
    let acts = hand.actuators();
    let torques: Vec<Real> = acts.iter().map(|_| g.wild(0.5)).collect();
    for tip in [false, true] {
        let opts = EnvelopOptions {
            palm_contact: false,
            tip_contacts: tip,
        };
        match envelop(&hand, &obj, &opts) {
            Envelopment::Outside(r) => kinds.push(format!("urdf:outside:{}", r.code())),
            Envelopment::Failed { .. } => kinds.push("urdf:error:numerical".into()),
            Envelopment::Posture(p) => {
                let state = GraspState::from_posture_coupled(
                    p,
                    &acts,
                    &torques,
                    forceflow::paper::friction(),
                    obj.weight(),
                    obj.center_of_gravity(),
                );
                match Phi::new(&state) {
                    Ok(phi) => kinds.push(format!("urdf:{}", phi_kind(&phi.extremes()))),
                    Err(e) => kinds.push(format!("urdf:{}", error_kind(&e))),
                }
            }
        }
    }
    let q: Vec<Real> = acts.iter().map(|_| g.wild(1.5)).collect();
    match hand.joint_angles(&q).and_then(|q| {
        posture_at(
            &hand,
            &obj,
            &q,
            &ContactOptions {
                tolerance: Some(g.wild(0.01)),
                palm_contact: g.below(2) == 0,
            },
        )
    }) {
        Ok(_) => kinds.push("urdf:posture_at".into()),
        Err(e) => kinds.push(format!("urdf:posture_at:{}", error_kind(&e))),
    }
}

/// The campaign's generators, in the order of `iteration % 6`.
pub const GENERATORS: [&str; 6] = [
    "snapshot_text",
    "structured",
    "shapes",
    "mesh_bytes",
    "urdf",
    "grasp_cli",
];

/// Runs `iterations` inputs from `seed`, cycling through the generators; returns the counts or
/// the first failure (a panic, or an input slower than [`CALL_BOUND`]).
///
/// # Errors
/// The first failure.
pub fn campaign(iterations: u64, seed: u64) -> Result<Counts, Failure> {
    let mut counts = Counts::new();
    let mut kinds = Vec::new();
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut result = Ok(());
    for it in 0..iterations {
        let mut g = Gen::new(seed ^ it.wrapping_mul(0x2545_f491_4f6c_dd1d));
        let which = (it % GENERATORS.len() as u64) as usize;
        kinds.clear();
        let t0 = Instant::now();
        let run = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| one(&mut g, which, &mut kinds)));
        let dt = t0.elapsed();
        let name = GENERATORS[which];
        match run {
            Err(p) => {
                let msg = p
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| p.downcast_ref::<String>().cloned())
                    .unwrap_or_default();
                result = Err(Failure {
                    iteration: it,
                    generator: name,
                    what: format!("panic: {msg}"),
                });
                break;
            }
            Ok(_) if dt > CALL_BOUND => {
                result = Err(Failure {
                    iteration: it,
                    generator: name,
                    what: format!("took {dt:?}, over the bound {CALL_BOUND:?}"),
                });
                break;
            }
            Ok(_) => {
                *counts.entry(format!("{name}: inputs")).or_default() += 1;
                for k in &kinds {
                    *counts.entry(format!("{name}: {k}")).or_default() += 1;
                }
            }
        }
    }
    std::panic::set_hook(hook);
    result.map(|()| counts)
}
