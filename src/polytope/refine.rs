//! Bretl and Lall's incremental projection on a support oracle: the inner hull, grown until it
//! spans the subspace, then refined facet by facet.

use super::finish::finish;
use super::hull::Hull;
use super::{ProjectionOptions, ProjectionOutcome};
use crate::math::{DVector, Real, Wrench};
use crate::wrench::{Accuracy, SolverTrouble, SupportOutcome};

/// A support point in the subspace: the point, the value `c . x` and the LP scale behind it.
pub(super) struct Support {
    point: DVector,
    scale: Real,
}

/// Why a batch of support queries has no points.
pub(super) enum Stop {
    Infeasible,
    Trouble(SolverTrouble),
    Unbounded(Vec<DVector>),
}

/// A support oracle in the subspace.
pub(super) type Oracle<'a> = dyn FnMut(&[DVector]) -> std::result::Result<Vec<Support>, Stop> + 'a;

/// Support outcomes as points in the subspace, or why there are none.
pub(super) fn collect(
    out: &[SupportOutcome],
    project: impl Fn(&Wrench) -> DVector,
) -> std::result::Result<Vec<Support>, Stop> {
    let mut points = Vec::with_capacity(out.len());
    let mut rays = Vec::new();
    for o in out {
        // A projection's vertices and rays are facts about Phi: none rests on a reduced solve.
        // A simplex optimum whose 1e-15-level error bound did not close (`Unproven`: a
        // degenerate section, common on symmetric hands) is taken as the solver's point, to
        // the projection's own tolerance, which is many orders coarser.
        let unproven_only = matches!(
            o,
            SupportOutcome::Bounded {
                accuracy: Accuracy::Unproven,
                ..
            } | SupportOutcome::Unbounded {
                accuracy: Accuracy::Unproven,
                ..
            }
        );
        if !unproven_only && !o.is_full_accuracy() && !matches!(o, SupportOutcome::SolverTrouble(_)) {
            return Err(Stop::Trouble(SolverTrouble::ReducedAccuracy));
        }
        match o {
            SupportOutcome::Bounded { point, scale, .. } => points.push(Support {
                point: project(point),
                scale: *scale,
            }),
            SupportOutcome::Unbounded { ray, .. } => {
                if let Some(r) = project(ray).try_normalize(1e-12) {
                    rays.push(r);
                }
            }
            SupportOutcome::Infeasible => return Err(Stop::Infeasible),
            SupportOutcome::AlmostInfeasible => return Err(Stop::Trouble(SolverTrouble::ReducedAccuracy)),
            SupportOutcome::SolverTrouble(t) => return Err(Stop::Trouble(t.clone())),
        }
    }
    if rays.is_empty() {
        Ok(points)
    } else {
        Err(Stop::Unbounded(rays))
    }
}

/// The first directions: `+-e_i` and the `2^k` diagonals (`k <= 3`) or `2 k` more mixed ones.
fn initial_directions(k: usize) -> Vec<DVector> {
    let mut dirs = Vec::new();
    for i in 0..k {
        for s in [1.0, -1.0] {
            dirs.push(DVector::from_fn(k, |j, _| if i == j { s } else { 0.0 }));
        }
    }
    for m in 0..(1usize << k).min(64) {
        let v = DVector::from_fn(
            k,
            |j, _| if m >> j & 1 == 1 { -1.0 } else { 1.0 } * (1.0 + 0.1 * j as Real),
        );
        dirs.push(v.normalize());
    }
    dirs
}

/// The outcome of an oracle's failure: after the first query an empty set means the solver
/// contradicted itself (it was non-empty before).
fn stopped(stop: Stop, first: bool) -> ProjectionOutcome {
    match stop {
        Stop::Infeasible if first => ProjectionOutcome::Infeasible,
        Stop::Infeasible => ProjectionOutcome::SolverTrouble(SolverTrouble::Inconsistent),
        Stop::Trouble(t) => ProjectionOutcome::SolverTrouble(t),
        Stop::Unbounded(rays) => ProjectionOutcome::Unbounded { rays: dedupe(rays) },
    }
}

/// The support points found so far, deduplicated to the tolerance, and the magnitude the
/// tolerances are relative to.
struct Points {
    points: Vec<DVector>,
    scale: Real,
}

impl Points {
    fn push(&mut self, p: DVector, tol: Real) {
        if !self.points.iter().any(|q| (q - &p).amax() <= tol) {
            self.points.push(p);
        }
    }
}

/// Bretl and Lall's incremental projection with the support oracle.
pub(super) fn refine(k: usize, oracle: &mut Oracle<'_>, opts: &ProjectionOptions) -> ProjectionOutcome {
    let first = match oracle(&initial_directions(k)) {
        Ok(p) => p,
        Err(stop) => return stopped(stop, true),
    };
    let scale = first
        .iter()
        .map(|s| s.scale.max(s.point.amax()))
        .fold(Real::MIN_POSITIVE, Real::max);
    let mut pts = Points {
        points: Vec::new(),
        scale,
    };
    for s in first {
        pts.push(s.point, opts.rel_tol * scale);
    }
    let mut run = || -> Result<ProjectionOutcome, ProjectionOutcome> {
        grow_span(k, oracle, opts, &mut pts)?;
        let mut hull = initial_hull(&mut pts, opts)?;
        expand(&mut hull, oracle, opts, &mut pts.scale)?;
        Ok(ProjectionOutcome::Bounded(finish(
            &hull,
            opts.rel_tol * pts.scale,
        )))
    };
    run().unwrap_or_else(|o| o)
}

/// Grows the points' affine span until it is `k`-dimensional: queries both ways along a
/// direction orthogonal to it; when neither leaves it, the set is flat (`Err(Degenerate)`).
fn grow_span(
    k: usize,
    oracle: &mut Oracle<'_>,
    opts: &ProjectionOptions,
    pts: &mut Points,
) -> Result<(), ProjectionOutcome> {
    loop {
        let (_, basis) = greedy_span(&pts.points, 1e-9 * pts.scale);
        if basis.len() == k {
            return Ok(());
        }
        let Some(n) = orthogonal_to(&basis, k) else {
            return Ok(());
        };
        let found = oracle(&[n.clone(), -&n]).map_err(|stop| stopped(stop, false))?;
        let before = pts.points.len();
        for s in found {
            pts.scale = pts.scale.max(s.scale).max(s.point.amax());
            pts.push(s.point, opts.rel_tol * pts.scale);
        }
        let (_, grown) = greedy_span(&pts.points, 1e-9 * pts.scale);
        if grown.len() == basis.len() || pts.points.len() == before {
            return Err(ProjectionOutcome::Degenerate {
                dimension: grown.len(),
                points: std::mem::take(&mut pts.points),
            });
        }
    }
}

/// The first hull: a simplex of independent points, then every point added.
fn initial_hull(pts: &mut Points, opts: &ProjectionOptions) -> Result<Hull, ProjectionOutcome> {
    let scale = pts.scale;
    let degenerate = |points: Vec<DVector>| ProjectionOutcome::Degenerate {
        dimension: affine_dimension(&points, 1e-9 * scale),
        points,
    };
    let Some(simplex) = independent_simplex(&pts.points, 1e-9 * scale) else {
        return Err(degenerate(std::mem::take(&mut pts.points)));
    };
    let Some(mut hull) = Hull::simplex(simplex) else {
        return Err(degenerate(std::mem::take(&mut pts.points)));
    };
    for p in pts.points.drain(..) {
        hull.add(p, opts.rel_tol * scale);
    }
    Ok(hull)
}

/// Queries every open facet's normal until each is final (its support within the tolerance)
/// or the budget is reached.
fn expand(
    hull: &mut Hull,
    oracle: &mut Oracle<'_>,
    opts: &ProjectionOptions,
    scale: &mut Real,
) -> Result<(), ProjectionOutcome> {
    loop {
        if hull.points.len() > opts.max_vertices || hull.facets.len() > opts.max_facets {
            return Err(ProjectionOutcome::TooLarge {
                vertices: hull.points.len(),
                limit: opts.max_vertices,
            });
        }
        let open: Vec<(usize, DVector, Real)> = hull
            .facets
            .iter()
            .filter(|f| !f.done)
            .map(|f| (f.id, f.normal.clone(), f.offset))
            .collect();
        if open.is_empty() {
            return Ok(());
        }
        let normals: Vec<DVector> = open.iter().map(|o| o.1.clone()).collect();
        let found = oracle(&normals).map_err(|stop| stopped(stop, false))?;
        for s in &found {
            *scale = scale.max(s.scale).max(s.point.amax());
        }
        let tol = opts.rel_tol * *scale;
        for ((id, n, b), s) in open.into_iter().zip(found) {
            // A facet replaced earlier in this batch is gone; its successors are queried next.
            if !hull.facets.iter().any(|f| f.id == id) {
                continue;
            }
            if s.point.dot(&n) <= b + tol {
                if let Some(f) = hull.facets.iter_mut().find(|f| f.id == id) {
                    f.done = true;
                }
            } else if !hull.add(s.point, tol) {
                // Beyond a facet yet not addable (a new facet would be degenerate): never
                // report a partial projection as exact.
                return Err(ProjectionOutcome::SolverTrouble(SolverTrouble::NumericalError));
            }
        }
    }
}

/// A unit vector orthogonal to the orthonormal `basis` (fewer than `k` vectors).
fn orthogonal_to(basis: &[DVector], k: usize) -> Option<DVector> {
    (0..k)
        .map(|e| {
            let mut v = DVector::from_fn(k, |i, _| if i == e { 1.0 } else { 0.0 });
            for _ in 0..2 {
                for b in basis {
                    let proj = b.dot(&v);
                    v -= b * proj;
                }
            }
            v
        })
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .and_then(|v| v.try_normalize(1e-9))
}

/// Unit rays with near-duplicates removed.
fn dedupe(rays: Vec<DVector>) -> Vec<DVector> {
    let mut out: Vec<DVector> = Vec::new();
    for r in rays {
        if !out.iter().any(|o| o.dot(&r) > 1.0 - 1e-9) {
            out.push(r);
        }
    }
    out
}

/// `k + 1` affinely independent points from `points`, chosen greedily (each the farthest from
/// the affine span of those before), or `None` when they span fewer dimensions than `k`.
fn independent_simplex(points: &[DVector], tol: Real) -> Option<Vec<DVector>> {
    let k = points.first()?.len();
    let (chosen, _) = greedy_span(points, tol);
    (chosen.len() == k + 1).then(|| chosen.into_iter().map(|i| points[i].clone()).collect())
}

fn affine_dimension(points: &[DVector], tol: Real) -> usize {
    greedy_span(points, tol).0.len().saturating_sub(1)
}

/// Greedy affine span: indices of the chosen points and the orthonormal basis of their span.
fn greedy_span(points: &[DVector], tol: Real) -> (Vec<usize>, Vec<DVector>) {
    let Some(p0) = points.first() else {
        return (vec![], vec![]);
    };
    let k = p0.len();
    let mut chosen = vec![0];
    let mut basis: Vec<DVector> = Vec::new();
    while basis.len() < k {
        let residual = |p: &DVector| {
            let mut v = p - p0;
            for b in &basis {
                let proj = b.dot(&v);
                v -= b * proj;
            }
            v
        };
        let best = points
            .iter()
            .enumerate()
            .map(|(i, p)| (i, residual(p)))
            .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()));
        match best {
            Some((i, v)) if v.norm() > tol => {
                chosen.push(i);
                basis.push(v.normalize());
            }
            _ => break,
        }
    }
    (chosen, basis)
}
