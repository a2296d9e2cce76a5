//! Convex polyhedra at the cost of a walk, not a scan: a support map that climbs the hull's
//! vertex graph from the vertex it answered last (a linear function's local maximum over a
//! convex polytope's vertex graph is its global one), and the closest points of a segment and
//! the hull by parry's GJK on that support map, started from the previous query's direction.
//! A closing queries the hull along a slowly turning link, so each query starts next to its
//! answer.

use crate::math::{from_pv, pv, Point3, Real};
use parry3d_f64::math::Vector as PVec;
use parry3d_f64::query::gjk::{GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{ConvexPolyhedron, SupportMap};
use std::cell::Cell;

/// The vertex graph of a convex polyhedron, as compressed rows of neighbours.
#[derive(Debug)]
pub(crate) struct Graph {
    /// `next[start[v]..start[v + 1]]` are the neighbours of `v`.
    start: Vec<u32>,
    next: Vec<u32>,
    /// A vertex on an edge (the climb's first start).
    seed: u32,
}

impl Graph {
    /// The graph of `poly`'s edges.
    pub(crate) fn new(poly: &ConvexPolyhedron) -> Self {
        let n = poly.points().len();
        let mut start = vec![0u32; n + 1];
        for e in poly.edges() {
            for v in e.vertices {
                start[v as usize + 1] += 1;
            }
        }
        for v in 0..n {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut next = vec![0u32; start[n] as usize];
        for e in poly.edges() {
            let [u, v] = e.vertices;
            next[fill[u as usize] as usize] = v;
            fill[u as usize] += 1;
            next[fill[v as usize] as usize] = u;
            fill[v as usize] += 1;
        }
        let seed = (0..n).find(|&v| start[v + 1] > start[v]).unwrap_or(0) as u32;
        Self { start, next, seed }
    }

    fn neighbours(&self, v: usize) -> &[u32] {
        &self.next[self.start[v] as usize..self.start[v + 1] as usize]
    }
}

/// The support map of one sequence of queries: it climbs from the vertex it answered last.
pub(crate) struct Climber<'a> {
    points: &'a [PVec],
    graph: &'a Graph,
    at: Cell<u32>,
    /// The previous query's separating direction (GJK's start).
    dir: Cell<Option<PVec>>,
}

impl<'a> Climber<'a> {
    pub(crate) fn new(poly: &'a ConvexPolyhedron, graph: &'a Graph) -> Self {
        Self {
            points: poly.points(),
            graph,
            at: Cell::new(graph.seed),
            dir: Cell::new(None),
        }
    }
}

impl SupportMap for Climber<'_> {
    fn local_support_point(&self, dir: PVec) -> PVec {
        let mut v = self.at.get() as usize;
        let mut best = self.points[v].dot(dir);
        // Strict ascent ends at a vertex no neighbour beats: the maximum. The walk is bounded by
        // the vertex count (it never revisits a vertex); past it, a scan.
        for _ in 0..=self.points.len() {
            let mut up = None;
            for &u in self.graph.neighbours(v) {
                let d = self.points[u as usize].dot(dir);
                if d > best {
                    best = d;
                    up = Some(u as usize);
                }
            }
            match up {
                Some(u) => v = u,
                None => {
                    self.at.set(v as u32);
                    return self.points[v];
                }
            }
        }
        let v = (0..self.points.len())
            .max_by(|&i, &j| self.points[i].dot(dir).total_cmp(&self.points[j].dot(dir)))
            .unwrap_or(0);
        self.at.set(v as u32);
        self.points[v]
    }
}

/// The closest points of the segment `[a, b]` and the hull (local frame), or `None` when they
/// intersect (GJK's tolerance: parry's `eps_tol`).
pub(crate) fn segment_closest(climber: &Climber<'_>, a: &Point3, b: &Point3) -> Option<(Point3, Point3)> {
    let seg = parry3d_f64::shape::Segment::new(pv(a), pv(b));
    let id = parry3d_f64::math::Pose::IDENTITY;
    // First query: from the segment's middle toward the hull's origin.
    let start = climber
        .dir
        .get()
        .or_else(|| (-(pv(a) + pv(b)) * 0.5).try_normalize());
    match parry3d_f64::query::details::closest_points_support_map_support_map_with_params(
        &id,
        &seg,
        climber,
        Real::MAX,
        &mut VoronoiSimplex::new(),
        start,
    ) {
        GJKResult::ClosestPoints(p1, p2, dir) => {
            climber.dir.set(Some(dir));
            Some((from_pv(p1), from_pv(p2)))
        }
        _ => None,
    }
}

/// Tests: `n - 1` rings of `2 n` points on the ellipsoid of semi-axes `radii` (its poles left
/// out), a convex hull of about `4 n^2` triangles.
#[cfg(test)]
pub(crate) fn ellipsoid_points(n: usize, radii: [Real; 3]) -> Vec<crate::math::Point3> {
    let mut pts = Vec::new();
    for i in 1..n {
        let th = std::f64::consts::PI * i as crate::math::Real / n as crate::math::Real;
        for j in 0..2 * n {
            let ph = std::f64::consts::PI * j as crate::math::Real / n as crate::math::Real;
            pts.push(crate::math::Point3::new(
                radii[0] * th.sin() * ph.cos(),
                radii[1] * th.cos(),
                radii[2] * th.sin() * ph.sin(),
            ));
        }
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An ellipsoid hull: the climb against a scan from every start direction, and the closest
    /// points against parry's own query on the polyhedron.
    #[test]
    fn climb_and_closest_points_match_parry() {
        let pts: Vec<PVec> = ellipsoid_points(20, [0.2, 0.26, 0.15]).iter().map(pv).collect();
        let poly = ConvexPolyhedron::from_convex_hull(&pts).unwrap();
        let graph = Graph::new(&poly);
        let climber = Climber::new(&poly, &graph);
        let mut u = crate::math::uniform(0x9e37_79b9_7f4a_7c15);
        let mut next = || u() - 0.5;
        for _ in 0..500 {
            let d = PVec::new(next(), next(), next());
            let got = climber.local_support_point(d).dot(d);
            let scan = poly.points().iter().map(|p| p.dot(d)).fold(Real::MIN, Real::max);
            assert!((got - scan).abs() <= 1e-15, "climb {got} scan {scan}");
        }
        let id = parry3d_f64::math::Pose::IDENTITY;
        let mut apart = 0;
        for _ in 0..300 {
            let a = Point3::new(next(), next(), next());
            let b = Point3::new(next(), next(), next());
            let seg = parry3d_f64::shape::Segment::new(pv(&a), pv(&b));
            let want = parry3d_f64::query::distance(&id, &seg, &id, &poly)
                .unwrap()
                .distance;
            match segment_closest(&climber, &a, &b) {
                Some((p, q)) => {
                    apart += 1;
                    assert!(
                        ((p - q).norm() - want).abs() <= 1e-12,
                        "{} vs {want}",
                        (p - q).norm()
                    );
                }
                None => assert!(want <= 1e-12, "intersecting, parry says {want}"),
            }
        }
        assert!(apart > 100);
    }
}
