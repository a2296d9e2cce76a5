//! Friction cones: generators against the Coulomb cone.
use approx::assert_relative_eq;
use forceflow::friction::*;
use forceflow::math::*;
use forceflow::snapshot::*;
use forceflow::Error;
use proptest::prelude::*;
use std::f64::consts::PI;

fn normal() -> impl Strategy<Value = UnitVector3> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_filter_map("zero", |(x, y, z)| {
        UnitVector3::try_new(Vector3::new(x, y, z), 1e-3)
    })
}

fn split(n: &UnitVector3, f: &Vector3) -> (f64, f64) {
    let fn_ = f.dot(n);
    (fn_, (f - n.into_inner() * fn_).norm())
}

fn gens(model: FrictionModel, n: &UnitVector3) -> Vec<UnitVector3> {
    model.generators(n).expect("polyhedral models only")
}

/// The tangent basis `(t1, t2)` the pyramid's edges are laid out in: edge 0 is along
/// `n + mu' t1`, and `t2 = n x t1` (the documented layout), recovered from the edges.
fn basis(n: &UnitVector3, edges: usize) -> (UnitVector3, UnitVector3) {
    let g0 = gens(FrictionModel::inscribed(0.5, edges).unwrap(), n)[0];
    let t1 = UnitVector3::new_normalize(g0.into_inner() / g0.dot(n) - n.into_inner());
    (t1, UnitVector3::new_normalize(n.cross(&t1)))
}

#[test]
fn tangent_basis_is_orthonormal_and_edges_follow_it() {
    let n = UnitVector3::new_normalize(Vector3::new(-0.6, 0.0, 0.8));
    let (t1, t2) = basis(&n, 8);
    assert!(t1.dot(&n).abs() < 1e-15 && t2.dot(&n).abs() < 1e-15);
    assert!((t1.cross(&t2).dot(&n) - 1.0).abs() < 1e-15);
    // Edge l lies at angle 2 pi l / L in that basis.
    let mu = 0.3;
    for (l, g) in gens(FrictionModel::inscribed(mu, 8).unwrap(), &n)
        .iter()
        .enumerate()
    {
        let v = g.into_inner() / g.dot(&n) - n.into_inner();
        let th = 2.0 * PI * l as f64 / 8.0;
        assert!((v.dot(&t1) - mu * th.cos()).abs() < 1e-12 && (v.dot(&t2) - mu * th.sin()).abs() < 1e-12);
    }
    assert_eq!(
        FrictionModel::try_new(mu, 8, ConeKind::Exact)
            .unwrap()
            .generators(&n),
        None
    );
}

proptest! {
    #[test]
    fn inscribed_edges_lie_on_the_cone(n in normal(), mu in 0.0..2.0f64, edges in 3usize..16) {
        for g in gens(FrictionModel::inscribed(mu, edges).unwrap(), &n) {
            let (fn_, ft) = split(&n, &g);
            prop_assert!((ft - mu * fn_).abs() < 1e-12);
            prop_assert!((g.norm() - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn inscribed_combinations_stay_inside(n in normal(), mu in 0.0..2.0f64, edges in 3usize..16,
                                           w in prop::collection::vec(0.0..1.0f64, 16)) {
        let g = gens(FrictionModel::inscribed(mu, edges).unwrap(), &n);
        let f: Vector3 = g.iter().zip(&w).map(|(g, w)| g.into_inner() * *w).sum();
        let (fn_, ft) = split(&n, &f);
        prop_assert!(ft <= mu * fn_ + 1e-12);
    }

    #[test]
    fn circumscribed_pyramid_contains_the_cone(n in normal(), mu in 0.01..2.0f64, edges in 3usize..16,
                                                 phi in 0.0..(2.0 * PI), r in 0.0..1.0f64) {
        // f = n + t with |t| = r mu <= mu: express it in the circumscribed generators by the
        // triangle fan of the polygon {g / (g . n) - n} from its centre.
        let model = FrictionModel::try_new(mu, edges, ConeKind::Circumscribed).unwrap();
        let g = gens(model, &n);
        let (t1, t2) = basis(&n, edges);
        let t = (t1.into_inner() * phi.cos() + t2.into_inner() * phi.sin()) * (r * mu);
        let f = n.into_inner() + t;
        let verts: Vec<(f64, f64)> = g.iter().map(|g| {
            let v = g.into_inner() / g.dot(&n) - n.into_inner();
            (v.dot(&t1), v.dot(&t2))
        }).collect();
        let (x, y) = (t.dot(&t1), t.dot(&t2));
        let l = ((phi / (2.0 * PI) * edges as f64).floor() as usize).min(edges - 1);
        let (a, b) = (verts[l], verts[(l + 1) % edges]);
        let det = a.0 * b.1 - a.1 * b.0;
        let wa = (x * b.1 - y * b.0) / det;
        let wb = (a.0 * y - a.1 * x) / det;
        let wc = 1.0 - wa - wb;
        prop_assert!(wa >= -1e-9 && wb >= -1e-9 && wc >= -1e-9, "{wa} {wb} {wc}");
        // Rebuild f from non-negative multiples of the generators (the centre is their mean).
        let mut lam = vec![wc / edges as f64; edges];
        lam[l] += wa;
        lam[(l + 1) % edges] += wb;
        let rebuilt: Vector3 = g.iter().zip(&lam).map(|(g, w)| g.into_inner() * (*w / g.dot(&n))).sum();
        prop_assert!((rebuilt - f).norm() < 1e-9);
    }
}

#[test]
fn inscribed_worst_direction_loss() {
    let n = UnitVector3::new_normalize(Vector3::new(0.3, -0.2, 0.9));
    let (t1, t2) = basis(&n, 8);
    for edges in [3, 4, 5, 8, 12] {
        let mu = 0.3;
        let g = gens(FrictionModel::inscribed(mu, edges).unwrap(), &n);
        let poly: Vec<(f64, f64)> = g
            .iter()
            .map(|g| {
                let v = g.into_inner() / g.dot(&n) - n.into_inner();
                (v.dot(&t1), v.dot(&t2))
            })
            .collect();
        // Radial distance of the polygon's boundary, minimized over a fine grid of directions
        // that includes every face midpoint.
        let mut worst = f64::INFINITY;
        for k in 0..(edges * 64) {
            let phi = 2.0 * PI * k as f64 / (edges * 64) as f64;
            let u = (phi.cos(), phi.sin());
            for l in 0..edges {
                let (a, b) = (poly[l], poly[(l + 1) % edges]);
                let e = (b.0 - a.0, b.1 - a.1);
                let det = u.0 * (-e.1) - u.1 * (-e.0);
                if det.abs() < 1e-15 {
                    continue;
                }
                let s = (a.0 * (-e.1) - a.1 * (-e.0)) / det;
                let w = (u.0 * a.1 - u.1 * a.0) / det;
                if s > 0.0 && (-1e-12..=1.0 + 1e-12).contains(&w) {
                    worst = worst.min(s);
                }
            }
        }
        assert_relative_eq!(1.0 - worst / mu, inscribed_worst_loss(edges), epsilon = 1e-12);
    }
}

#[test]
fn invalid_models() {
    assert!(matches!(
        FrictionModel::inscribed(-0.01, 8),
        Err(Error::NegativeFriction { .. })
    ));
    assert!(matches!(
        FrictionModel::inscribed(0.1, 2),
        Err(Error::TooFewEdges { edges: 2 })
    ));
    assert!(matches!(
        FrictionModel::inscribed(f64::INFINITY, 8),
        Err(Error::NonFinite { .. })
    ));
    // A zero generator in a grasp state is refused by its validation (here through a snapshot).
    let snap = r#"{"gravity": [0, 0, -1], "center_of_gravity": [0, 0, 0],
        "friction": {"mu": 0.2, "model": "inscribed"},
        "fingers": [{"joints": [{"origin": [0, 0, 0], "axis": [0, 0, 1]}], "torques": [0.5],
                     "contacts": [{"link": 0, "point": [0.25, 0, 0], "normal": [0, 1, 0],
                                   "generators": [[0, 0, 0]]}]}]}"#;
    assert!(matches!(
        Snapshot::from_json(snap).unwrap().to_state(),
        Err(Error::ZeroVector {
            what: forceflow::Subject::Contact {
                finger: 0,
                contact: 0
            }
        })
    ));
}
