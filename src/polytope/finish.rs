//! The output of a finished hull: vertices, merged facets (counter-clockwise polygons in 2-D
//! and 3-D), measure.

use super::hull::Hull;
use super::{Facet, Polytope};
use crate::math::{DVector, Real};

/// The polytope of a finished hull: vertices, merged facets (2-D and 3-D), measure.
pub(super) fn finish(h: &Hull, tol: Real) -> Polytope {
    let measure = h.measure();
    match h.k {
        2 => finish_2d(h, tol, measure),
        3 => finish_3d(h, tol, measure),
        _ => {
            let mut map = std::collections::BTreeMap::new();
            for f in &h.facets {
                for &v in &f.verts {
                    let n = map.len();
                    map.entry(v).or_insert(n);
                }
            }
            let mut vertices = vec![DVector::zeros(h.k); map.len()];
            for (&old, &new) in &map {
                vertices[new] = h.points[old].clone();
            }
            let facets = h
                .facets
                .iter()
                .map(|f| Facet {
                    vertices: f.verts.iter().map(|v| map[v]).collect(),
                    normal: f.normal.clone(),
                    offset: f.offset,
                })
                .collect();
            Polytope {
                vertices,
                facets,
                measure,
                tolerance: tol,
            }
        }
    }
}

/// A cyclic polygon (points in order) without the vertices whose neighbours make them collinear
/// within `tol` (their distance from the chord).
fn drop_collinear(mut poly: Vec<DVector>, tol: Real) -> Vec<DVector> {
    let mut changed = true;
    while changed && poly.len() > 3 {
        changed = false;
        for i in 0..poly.len() {
            let n = poly.len();
            let (a, b, c) = (&poly[(i + n - 1) % n], &poly[i], &poly[(i + 1) % n]);
            let chord = c - a;
            let len = chord.norm();
            let off = b - a;
            let dist = if len > 0.0 {
                (&off - &chord * (off.dot(&chord) / (len * len))).norm()
            } else {
                off.norm()
            };
            if dist <= tol {
                poly.remove(i);
                changed = true;
                break;
            }
        }
    }
    poly
}

fn finish_2d(h: &Hull, tol: Real, measure: Real) -> Polytope {
    let c = &h.inside;
    let mut idx: Vec<usize> = h.facets.iter().flat_map(|f| f.verts.iter().copied()).collect();
    idx.sort_unstable();
    idx.dedup();
    let angle = |p: &DVector| (p[1] - c[1]).atan2(p[0] - c[0]);
    idx.sort_by(|&a, &b| angle(&h.points[a]).total_cmp(&angle(&h.points[b])));
    let vertices = drop_collinear(idx.iter().map(|&i| h.points[i].clone()).collect(), tol);
    let n = vertices.len();
    let facets = (0..n)
        .map(|i| {
            let (a, b) = (&vertices[i], &vertices[(i + 1) % n]);
            let e = b - a;
            let normal = DVector::from_vec(vec![e[1], -e[0]]).normalize();
            let offset = normal.dot(a);
            Facet {
                vertices: vec![i, (i + 1) % n],
                normal,
                offset,
            }
        })
        .collect();
    Polytope {
        vertices,
        facets,
        measure,
        tolerance: tol,
    }
}

fn finish_3d(h: &Hull, tol: Real, measure: Real) -> Polytope {
    // Group the simplicial facets by their plane.
    let mut groups: Vec<(DVector, Real, Vec<usize>)> = Vec::new();
    for f in &h.facets {
        match groups
            .iter_mut()
            .find(|g| g.0.dot(&f.normal) > 1.0 - 1e-9 && (g.1 - f.offset).abs() <= 10.0 * tol)
        {
            Some(g) => g.2.extend(&f.verts),
            None => groups.push((f.normal.clone(), f.offset, f.verts.clone())),
        }
    }
    let mut vertices: Vec<DVector> = Vec::new();
    let mut facets = Vec::new();
    for (normal, offset, mut idx) in groups {
        idx.sort_unstable();
        idx.dedup();
        // Counter-clockwise seen from outside: angles in a basis (t1, t2) with t1 x t2 = n.
        let n3 = crate::math::Vector3::new(normal[0], normal[1], normal[2]);
        let t1 = n3
            .cross(&if n3.x.abs() < 0.9 {
                crate::math::Vector3::x()
            } else {
                crate::math::Vector3::y()
            })
            .normalize();
        let t2 = n3.cross(&t1);
        let centre = idx.iter().fold(DVector::zeros(3), |a, &i| a + &h.points[i]) / idx.len() as Real;
        let angle = |p: &DVector| {
            let d = crate::math::Vector3::new(p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]);
            d.dot(&t2).atan2(d.dot(&t1))
        };
        idx.sort_by(|&a, &b| angle(&h.points[a]).total_cmp(&angle(&h.points[b])));
        let poly = drop_collinear(idx.iter().map(|&i| h.points[i].clone()).collect(), tol);
        let ids = poly
            .into_iter()
            .map(|p| match vertices.iter().position(|v| (v - &p).amax() <= tol) {
                Some(i) => i,
                None => {
                    vertices.push(p);
                    vertices.len() - 1
                }
            })
            .collect();
        facets.push(Facet {
            vertices: ids,
            normal,
            offset,
        });
    }
    Polytope {
        vertices,
        facets,
        measure,
        tolerance: tol,
    }
}
