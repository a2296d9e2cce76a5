//! Friction cones: generators against the Coulomb cone.
use approx::assert_relative_eq;
use forceflow::*;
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
    match model.cone(n) {
        Cone::Polyhedral(g) => g,
        Cone::Coulomb { .. } => unreachable!("polyhedral models only"),
    }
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
        let (t1, t2) = tangent_basis(&n);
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
    let (t1, t2) = tangent_basis(&n);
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
    assert!(matches!(
        Cone::from_generators(&[Vector3::zeros()]),
        Err(Error::ZeroVector { .. })
    ));
}
