//! Shared helpers for the integration tests: random instances and a brute-force reference.
#![allow(dead_code)]

use forceflow::friction::*;
use forceflow::geometry::*;
use forceflow::grasp::*;
use forceflow::kinematics::*;
use forceflow::math::*;
use nalgebra::DMatrix as M;

pub fn unit(x: f64, y: f64, z: f64) -> UnitVector3 {
    UnitVector3::new_normalize(Vector3::new(x, y, z))
}

pub fn joint(o: [f64; 3], a: [f64; 3]) -> Joint {
    Joint::try_new(Point3::from(o), Vector3::from(a)).unwrap()
}

pub fn contact(link: usize, p: [f64; 3], n: [f64; 3]) -> Contact {
    Contact {
        link,
        point: Point3::from(p),
        normal: unit(n[0], n[1], n[2]),
        generators: None,
        mu: None,
    }
}

/// The one-joint lever: a joint at the origin about +z, its link along +x pressing a block at
/// (0.25, 0, 0) along +y, with the given torque, friction, weight and centre of gravity.
pub fn lever_state(
    tau: f64,
    friction: FrictionModel,
    weight: Vector3,
    center_of_gravity: Point3,
) -> GraspState {
    GraspState {
        actuators: vec![],
        fingers: vec![FingerState {
            joints: vec![joint([0.0; 3], [0.0, 0.0, 1.0])],
            torques: vec![tau],
            contacts: vec![contact(0, [0.25, 0.0, 0.0], [0.0, 1.0, 0.0])],
        }],
        palm: vec![],
        friction,
        weight,
        center_of_gravity,
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    }
}

/// A UV sphere mesh of radius `r`: `n` latitude bands and `2 n` longitudes.
pub fn uv_sphere(r: f64, n: usize) -> Shape {
    let mut v = vec![Point3::new(0.0, 0.0, r), Point3::new(0.0, 0.0, -r)];
    let m = 2 * n;
    for i in 1..n {
        let th = std::f64::consts::PI * i as f64 / n as f64;
        for j in 0..m {
            let ph = 2.0 * std::f64::consts::PI * j as f64 / m as f64;
            v.push(Point3::new(
                r * th.sin() * ph.cos(),
                r * th.sin() * ph.sin(),
                r * th.cos(),
            ));
        }
    }
    let idx = |i: usize, j: usize| (2 + (i - 1) * m + j % m) as u32;
    let mut t = Vec::new();
    for j in 0..m {
        t.push([0, idx(1, j), idx(1, j + 1)]);
        t.push([1, idx(n - 1, j + 1), idx(n - 1, j)]);
    }
    for i in 1..n - 1 {
        for j in 0..m {
            t.push([idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)]);
            t.push([idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)]);
        }
    }
    Shape::mesh(&v, &t).unwrap()
}

/// A small deterministic PRNG (xorshift), so instance generation needs no extra crate.
pub struct Rng(pub u64);
impl Rng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    pub fn vec(&mut self, s: f64) -> Vector3 {
        Vector3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
}

/// A random planar-ish hand state: `fingers` fingers of `joints` joints, `contacts` contacts
/// per finger on random links, normals roughly pointing "inward" so most cases are feasible.
pub fn random_state(
    rng: &mut Rng,
    fingers: usize,
    joints: usize,
    contacts: usize,
    kind: ConeKind,
) -> GraspState {
    let fs = (0..fingers)
        .map(|_| {
            let mut o = Point3::from(rng.vec(0.3));
            let js: Vec<Joint> = (0..joints)
                .map(|_| {
                    let j = Joint::try_new(o, Vector3::new(0.0, 1.0, 0.0) + rng.vec(0.3)).unwrap();
                    o += rng.vec(0.3);
                    j
                })
                .collect();
            let cs = (0..contacts)
                .map(|_| Contact {
                    link: (rng.next() * joints as f64) as usize % joints,
                    point: Point3::from(rng.vec(0.4)),
                    normal: UnitVector3::new_normalize(rng.vec(1.0) + Vector3::new(0.0, 0.0, 0.3)),
                    generators: None,
                    mu: None,
                })
                .collect();
            FingerState {
                joints: js,
                torques: (0..joints).map(|_| rng.range(-0.5, 0.5)).collect(),
                contacts: cs,
            }
        })
        .collect::<Vec<_>>();
    let friction =
        FrictionModel::try_new(rng.range(0.05, 0.6), 3 + (rng.next() * 6.0) as usize, kind).unwrap();
    // Mostly feasible: torques held by random forces inside the inscribed pyramid.
    let fs = fs
        .into_iter()
        .map(|mut f| {
            if rng.next() < 0.7 {
                let mut tau = DVector::zeros(f.joints.len());
                for c in &f.contacts {
                    for g in edges_of(
                        &FrictionModel::inscribed(friction.mu(), friction.edges()).unwrap(),
                        &c.normal,
                    ) {
                        tau += joint_torques(&f.joints, c.link, &c.point, &(g.into_inner() * rng.next()));
                    }
                }
                f.torques = tau.as_slice().to_vec();
            }
            f
        })
        .collect();
    GraspState {
        actuators: vec![],
        fingers: fs,
        palm: vec![],
        friction,
        weight: Vector3::new(0.0, 0.0, -1.0),
        center_of_gravity: Point3::from(rng.vec(0.2)),
        at_limit: Vec::new(),
        taut_tendons: vec![],
        torque_tolerance: Vec::new(),
    }
}

/// Brute-force support of one finger block: vertices by enumerating bases, rays by enumerating
/// minimal dependent column sets (Minkowski-Weyl). `b` is `rows x cols`, `c` the objective
/// (maximized). Returns `None` when infeasible, `Some(None)` when unbounded.
pub fn brute_max(b: &M<f64>, tau: &[f64], c: &[f64]) -> Option<Option<f64>> {
    let (rows, cols) = b.shape();
    let tol = 1e-9;
    let mut best: Option<f64> = None;
    let rank = b.clone().svd(false, false).rank(1e-10);
    let tau_v = nalgebra::DVector::from_column_slice(tau);
    // Vertices: subsets of size rank with a solution that satisfies all rows.
    for s in subsets(cols, rank) {
        let bs = b.select_columns(&s);
        let Some(x) = bs.clone().svd(true, true).solve(&tau_v, 1e-12).ok() else {
            continue;
        };
        if (&bs * &x - &tau_v).amax() > tol * (1.0 + tau_v.amax()) {
            continue;
        }
        if x.iter().any(|&v| v < -tol) {
            continue;
        }
        let val: f64 = s.iter().zip(x.iter()).map(|(&j, &xj)| c[j] * xj).sum();
        best = Some(best.map_or(val, |b: f64| b.max(val)));
    }
    if rank == 0 && tau.iter().all(|t| t.abs() < tol) {
        best = Some(0.0);
    }
    best?;
    // Rays: minimal dependent sets of size 1..=rank+1 with a one-signed null vector.
    for k in 1..=(rank + 1).min(cols) {
        for s in subsets(cols, k) {
            // Pad with zero rows so that the SVD's V is square (holds the null space).
            let mut bs = M::zeros(rows.max(k), k);
            bs.rows_mut(0, rows).copy_from(&b.select_columns(&s));
            let svd = bs.svd(false, true);
            let vt = svd.v_t.unwrap();
            let sv = &svd.singular_values;
            let null_dim = k - sv.iter().filter(|&&x| x > 1e-10).count();
            if null_dim != 1 {
                continue;
            }
            let v = vt.row(k - 1);
            let sign = if v.iter().all(|&x| x > 1e-9) {
                1.0
            } else if v.iter().all(|&x| x < -1e-9) {
                -1.0
            } else {
                continue;
            };
            let obj: f64 = s.iter().zip(v.iter()).map(|(&j, &vj)| sign * c[j] * vj).sum();
            if obj > 1e-9 {
                return Some(None);
            }
        }
    }
    Some(best)
}

pub fn subsets(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    fn rec(start: usize, n: usize, k: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == k {
            out.push(cur.clone());
            return;
        }
        for i in start..n {
            cur.push(i);
            rec(i + 1, n, k, cur, out);
            cur.pop();
        }
    }
    rec(0, n, k, &mut cur, &mut out);
    out
}

/// The brute-force LP data of one finger of a polyhedral state: `(J^T V, tau, wrench columns)`.
pub fn finger_lp(state: &GraspState, i: usize) -> (M<f64>, Vec<f64>, Vec<Wrench>) {
    let f = &state.fingers[i];
    let n = f.joints.len();
    let mut cols: Vec<(Vec<f64>, Wrench)> = Vec::new();
    for c in &f.contacts {
        let gens = match &c.generators {
            Some(g) => g.clone(),
            None => edges_of(&state.friction, &c.normal),
        };
        for g in gens {
            let t = joint_torques(&f.joints, c.link, &c.point, &g);
            let m = (c.point - state.center_of_gravity).cross(&g);
            cols.push((t.as_slice().to_vec(), Wrench::new(g.x, g.y, g.z, m.x, m.y, m.z)));
        }
    }
    let b = M::from_fn(n, cols.len(), |r, c| cols[c].0[r]);
    (b, f.torques.clone(), cols.into_iter().map(|c| c.1).collect())
}

/// Brute-force support of a whole polyhedral state (no palm) in direction `d`.
pub fn brute_support(state: &GraspState, d: &Wrench) -> Option<Option<f64>> {
    let w = state.weight;
    let mut total = d.dot(&Wrench::new(w.x, w.y, w.z, 0.0, 0.0, 0.0));
    let mut unbounded = false;
    for i in 0..state.fingers.len() {
        let (b, tau, ws) = finger_lp(state, i);
        let c: Vec<f64> = ws.iter().map(|wc| wc.dot(d)).collect();
        match brute_max(&b, &tau, &c)? {
            Some(v) => total += v,
            None => unbounded = true,
        }
    }
    Some(if unbounded { None } else { Some(total) })
}

/// A posture joined with a torque command, friction and the object's weight.
pub fn grasp_state(
    post: &Posture,
    torques: &[Vec<f64>],
    friction: FrictionModel,
    obj: &Object,
) -> GraspState {
    GraspState::from_posture(
        post.clone(),
        torques,
        friction,
        obj.weight(),
        obj.center_of_gravity(),
    )
}

/// The pyramid edges of a polyhedral model at `n`.
pub fn edges_of(model: &FrictionModel, n: &UnitVector3) -> Vec<UnitVector3> {
    model.generators(n).expect("a polyhedral model")
}

/// `s` with every force scaled by `k` (torques and weight times `k`) and every length by `l`
/// (points and joint origins times `l`, torques times `l` as well).
pub fn scaled(s: &GraspState, k: f64, l: f64) -> GraspState {
    let mut out = s.clone();
    for f in &mut out.fingers {
        f.joints = f
            .joints
            .iter()
            .map(|j| Joint::new(Point3::from(j.origin().coords * l), j.axis()))
            .collect();
        f.torques.iter_mut().for_each(|t| *t *= k * l);
        for c in &mut f.contacts {
            c.point = Point3::from(c.point.coords * l);
        }
    }
    out.weight *= k;
    out.center_of_gravity = Point3::from(out.center_of_gravity.coords * l);
    out
}

/// A box of size `size` centred at the origin as a binary STL whose every face is an `n x n`
/// grid of squares (`12 n^2` triangles: `n = 50` gives 30 000), outward-oriented.
pub fn fine_box_stl(size: [f64; 3], n: usize) -> Vec<u8> {
    let mut tris: Vec<[[f32; 3]; 3]> = Vec::with_capacity(12 * n * n);
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let at = |a: usize, b: usize| {
                let mut p = [0.0f64; 3];
                p[axis] = sign * 0.5 * size[axis];
                p[u] = (a as f64 / n as f64 - 0.5) * size[u];
                p[v] = (b as f64 / n as f64 - 0.5) * size[v];
                p.map(|x| x as f32)
            };
            for a in 0..n {
                for b in 0..n {
                    let (p, q, r, s) = (at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1));
                    // (u, v, axis) is right-handed: counter-clockwise seen from +axis.
                    if sign > 0.0 {
                        tris.push([p, q, r]);
                        tris.push([p, r, s]);
                    } else {
                        tris.push([p, r, q]);
                        tris.push([p, s, r]);
                    }
                }
            }
        }
    }
    let mut bytes = vec![0u8; 80];
    bytes.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in &tris {
        bytes.extend_from_slice(&[0u8; 12]);
        for p in t {
            for c in p {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
        bytes.extend_from_slice(&[0, 0]);
    }
    bytes
}

/// The shipped Allegro-class hand with every box collision replaced by a mesh of it with
/// `12 n^2` triangles (binary STL, one file per box size, as real hands share their finger
/// meshes), written into `dir`; returns the URDF's path.
pub fn allegro_stl_hand(dir: &std::path::Path, n: usize) -> std::path::PathBuf {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/data/hands/allegro_class.urdf"
    ))
    .expect("the shipped hand");
    std::fs::create_dir_all(dir.join("meshes")).expect("a writable directory");
    let mut out = String::with_capacity(src.len());
    let mut rest = src.as_str();
    while let Some(i) = rest.find("<box size=\"") {
        out.push_str(&rest[..i]);
        let tail = &rest[i + "<box size=\"".len()..];
        let end = tail.find('"').expect("a closed attribute");
        let size: Vec<f64> = tail[..end]
            .split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect();
        let name = format!("box_{}.stl", tail[..end].replace(' ', "_"));
        let path = dir.join("meshes").join(&name);
        if !path.exists() {
            std::fs::write(&path, fine_box_stl([size[0], size[1], size[2]], n)).expect("writable");
        }
        out.push_str(&format!("<mesh filename=\"package://allegro/meshes/{name}\""));
        rest = &tail[end + 1..];
    }
    out.push_str(rest);
    let file = dir.join("allegro_stl.urdf");
    std::fs::write(&file, out).expect("writable");
    file
}
