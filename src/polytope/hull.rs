//! An incremental (beneath-beyond) convex hull in `k` dimensions, `2 <= k <= 6`, with simplicial
//! facets: the inner approximation that Bretl and Lall's projection refines.

use crate::math::{DMatrix, DVector, Real};
use std::collections::BTreeMap;

/// A simplicial facet: `k` point indices, its outward unit normal and offset (`n . x <= b` on
/// the hull).
#[derive(Clone, Debug)]
pub(crate) struct Facet {
    /// A unique id (facets are replaced as points are added).
    pub id: usize,
    pub verts: Vec<usize>,
    pub normal: DVector,
    pub offset: Real,
    /// The support in `normal` was queried and lies within tolerance of `offset`.
    pub done: bool,
}

/// The hull: points and its live facets.
#[derive(Clone, Debug)]
pub(crate) struct Hull {
    pub k: usize,
    pub points: Vec<DVector>,
    pub facets: Vec<Facet>,
    /// A point strictly inside (the initial simplex's centroid).
    pub inside: DVector,
    next_id: usize,
}

/// The hyperplane through `pts` (`k` points in `k` dimensions), oriented away from `inside`;
/// `None` when the points are affinely dependent (relative to their spread).
fn hyperplane(pts: &[&DVector], inside: &DVector, k: usize) -> Option<(DVector, Real)> {
    let d = DMatrix::from_fn(k - 1, k, |i, j| pts[i + 1][j] - pts[0][j]);
    let scale = d.amax();
    if scale.is_nan() || scale <= 0.0 {
        return None;
    }
    // The right singular vectors of the (k - 1) x k differences span their row space; the
    // normal is the unit vector orthogonal to all of them.
    let svd = (d / scale).svd(false, true);
    let sv = &svd.singular_values;
    if sv.min() <= 1e-12 * sv.max() {
        return None;
    }
    let mut n = orthogonal_complement(&svd.v_t?, k)?;
    let mut b = n.dot(pts[0]);
    if n.dot(inside) > b {
        n = -n;
        b = -b;
    }
    Some((n, b))
}

/// The unit vector orthogonal to the `k - 1` orthonormal rows of `rows` (`k` columns).
fn orthogonal_complement(rows: &DMatrix, k: usize) -> Option<DVector> {
    // Project each standard basis vector off the rows (twice, for accuracy); the largest
    // residual is the best-conditioned complement.
    let mut best: Option<DVector> = None;
    for e in 0..k {
        let mut v = DVector::from_fn(k, |i, _| if i == e { 1.0 } else { 0.0 });
        for _ in 0..2 {
            for r in rows.row_iter() {
                let proj = r.transpose().dot(&v);
                v -= r.transpose() * proj;
            }
        }
        if best.as_ref().is_none_or(|b| v.norm() > b.norm()) {
            best = Some(v);
        }
    }
    best.and_then(|v| v.try_normalize(1e-12))
}

impl Hull {
    /// The hull of `k + 1` affinely independent points (`None` if they are not).
    pub(crate) fn simplex(points: Vec<DVector>) -> Option<Self> {
        let k = points.len().checked_sub(1)?;
        let inside = points.iter().fold(DVector::zeros(k), |a, p| a + p) / (k + 1) as Real;
        let mut h = Hull {
            k,
            points,
            facets: Vec::new(),
            inside,
            next_id: 0,
        };
        for skip in 0..=k {
            let verts: Vec<usize> = (0..=k).filter(|&i| i != skip).collect();
            let f = h.facet(verts)?;
            h.facets.push(f);
        }
        Some(h)
    }

    fn facet(&mut self, verts: Vec<usize>) -> Option<Facet> {
        let pts: Vec<&DVector> = verts.iter().map(|&i| &self.points[i]).collect();
        let (normal, offset) = hyperplane(&pts, &self.inside, self.k)?;
        self.next_id += 1;
        Some(Facet {
            id: self.next_id,
            verts,
            normal,
            offset,
            done: false,
        })
    }

    /// Adds point `q` (outside the hull by more than `eps` on at least one facet): removes the
    /// facets that see it and joins its horizon to it. Returns false (and changes nothing) when
    /// no facet sees it or a new facet would be degenerate.
    pub(crate) fn add(&mut self, q: DVector, eps: Real) -> bool {
        let visible: Vec<usize> = (0..self.facets.len())
            .filter(|&i| self.facets[i].normal.dot(&q) > self.facets[i].offset + eps)
            .collect();
        if visible.is_empty() {
            return false;
        }
        // Horizon ridges: the (k - 1)-subsets of visible facets that exactly one visible facet
        // has (the other facet of the ridge does not see q).
        // Ordered, so that the new facets (and every output) come out the same on every run.
        let mut count: BTreeMap<Vec<usize>, (usize, usize)> = BTreeMap::new();
        for &fi in &visible {
            let v = &self.facets[fi].verts;
            for skip in 0..v.len() {
                let mut ridge: Vec<usize> = v
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| *i != skip)
                    .map(|(_, &x)| x)
                    .collect();
                ridge.sort_unstable();
                count.entry(ridge).or_insert((0, fi)).0 += 1;
            }
        }
        let qi = self.points.len();
        self.points.push(q);
        let mut new = Vec::new();
        for (ridge, (n, _)) in count {
            if n == 1 {
                let mut verts = ridge;
                verts.push(qi);
                match self.facet(verts) {
                    Some(f) => new.push(f),
                    None => {
                        self.points.pop();
                        return false;
                    }
                }
            }
        }
        let mut keep = Vec::with_capacity(self.facets.len() + new.len());
        for (i, f) in self.facets.drain(..).enumerate() {
            if visible.binary_search(&i).is_err() {
                keep.push(f);
            }
        }
        keep.extend(new);
        self.facets = keep;
        true
    }

    /// The hull's `k`-dimensional measure: the sum of the simplices from the inside point to
    /// each facet.
    pub(crate) fn measure(&self) -> Real {
        let k = self.k;
        let fact: Real = (1..=k).map(|i| i as Real).product();
        self.facets
            .iter()
            .map(|f| {
                let m = DMatrix::from_fn(k, k, |i, j| self.points[f.verts[i]][j] - self.inside[j]);
                m.determinant().abs()
            })
            .sum::<Real>()
            / fact
    }
}
