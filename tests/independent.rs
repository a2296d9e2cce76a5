//! An independent computation of the sphere figures (8a, 8b), cell by cell: the posture in
//! closed form from plane geometry, Phi's extremes by enumerating the vertices of each finger's
//! two-row feasible set (Cramer's rule, no LP solver), Theorem 1 by hand.
use forceflow::diagram::*;
use forceflow::math::*;
use forceflow::paper;

const RC: f64 = paper::LINK_RADIUS;

/// Closed-form posture of one paper finger around the sphere at `c`, or `None` when the
/// closing rule fails (any reason).
fn finger_posture(c: Point3, base: Point3, w: Vector3) -> Option<[(Point3, Point3, Vector3); 2]> {
    let h = (c.y - base.y).abs();
    let grown = paper::R + RC;
    if h >= grown {
        return None;
    }
    let rho = (grown * grown - h * h).sqrt();
    let down = -Vector3::z();
    let dir = |th: f64| w * th.sin() + down * th.cos();
    let (lo, hi) = (-45f64.to_radians(), 180f64.to_radians());
    let mut joint = base;
    let mut abs_prev = 0.0;
    let mut out = Vec::new();
    for len in [paper::LINK1, paper::LINK2] {
        let d = Point3::new(c.x, base.y, c.z) - joint;
        let (cx, cz) = (d.dot(&w), d.dot(&down));
        let dist = (cx * cx + cz * cz).sqrt();
        if dist <= rho || (dist * dist - rho * rho).sqrt() > len {
            return None;
        }
        // Absolute angle from "down" toward w; joint k's angle is relative to the previous link.
        let psi = cx.atan2(cz);
        let touch_abs = psi - (rho / dist).asin();
        let open_abs = abs_prev + lo;
        // At the open limit the link must not already overlap the circle.
        let u = dir(open_abs);
        let t = d.dot(&u).clamp(0.0, len);
        if (d - u * t).norm() < rho - 1e-12 {
            return None;
        }
        let mut rel = touch_abs - abs_prev;
        while rel < lo - 1e-12 {
            rel += std::f64::consts::TAU;
        }
        if rel > hi {
            return None;
        }
        let abs = abs_prev + rel;
        let foot = joint + dir(abs) * (dist * dist - rho * rho).sqrt();
        let contact = c + (foot - c).normalize() * paper::R;
        out.push((joint, contact, (c - contact).normalize()));
        joint += dir(abs) * len;
        abs_prev = abs;
    }
    Some([out[0], out[1]])
}

/// Vertices of `{lambda >= 0 : B lambda = tau}` for a 2-row `B`, as force sums; `None` if
/// there are none (infeasible). Panics if the set could be unbounded (columns not in an open
/// half-plane), which the paper's cells never are.
fn vertex_forces(cols: &[(f64, f64, Vector3)], tau: (f64, f64)) -> Option<Vec<Vector3>> {
    let mut angles: Vec<f64> = cols.iter().map(|c| c.1.atan2(c.0)).collect();
    angles.sort_by(f64::total_cmp);
    let gap = angles
        .windows(2)
        .map(|w| w[1] - w[0])
        .chain([angles[0] + std::f64::consts::TAU - angles[angles.len() - 1]])
        .fold(0.0, f64::max);
    assert!(gap > std::f64::consts::PI, "bounded feasible set expected");
    let mut v = Vec::new();
    for i in 0..cols.len() {
        for j in i + 1..cols.len() {
            let (a, b) = (cols[i], cols[j]);
            let det = a.0 * b.1 - b.0 * a.1;
            if det.abs() < 1e-14 {
                continue;
            }
            let li = (tau.0 * b.1 - b.0 * tau.1) / det;
            let lj = (a.0 * tau.1 - tau.0 * a.1) / det;
            if li >= -1e-12 && lj >= -1e-12 {
                v.push(a.2 * li.max(0.0) + b.2 * lj.max(0.0));
            }
        }
    }
    (!v.is_empty()).then_some(v)
}

/// `Some((force_min, force_max))`, or `None` for no equilibrium, or `Err(())` when outside.
fn cell(c: Point3) -> std::result::Result<Option<(Vector3, Vector3)>, ()> {
    if c.z + paper::R > 0.0 {
        return Err(());
    }
    let mut lo = paper::weight();
    let mut hi = paper::weight();
    let mut infeasible = false;
    for (b, w) in paper::FINGERS {
        let (base, w) = (Point3::from(b), Vector3::from(w));
        let Some(links) = finger_posture(c, base, w) else {
            return Err(());
        };
        let axis = w.cross(&Vector3::z());
        // Columns: torque on joints 1 and 2 of every generator of both contacts.
        let mut cols = Vec::new();
        for (k, (_, p, n)) in links.iter().enumerate() {
            let Some(gens) = paper::friction().generators(&UnitVector3::new_normalize(*n)) else {
                unreachable!()
            };
            for g in gens {
                let g = g.into_inner();
                let t1 = axis.dot(&(p - links[0].0).cross(&g));
                let t2 = if k == 1 {
                    axis.dot(&(p - links[1].0).cross(&g))
                } else {
                    0.0
                };
                cols.push((t1, t2, g));
            }
        }
        match vertex_forces(&cols, (paper::TORQUES[0], paper::TORQUES[1])) {
            None => infeasible = true,
            Some(v) => {
                for a in 0..3 {
                    lo[a] += v.iter().map(|f| f[a]).fold(f64::INFINITY, f64::min);
                    hi[a] += v.iter().map(|f| f[a]).fold(f64::NEG_INFINITY, f64::max);
                }
            }
        }
    }
    Ok((!infeasible).then_some((lo, hi)))
}

fn symbol(lo: f64, hi: f64) -> &'static str {
    if lo * hi > 0.0 {
        if lo > 0.0 {
            "+"
        } else {
            "-"
        }
    } else {
        "o"
    }
}

#[test]
fn sphere_figures_agree_cell_by_cell_with_an_independent_computation() {
    for name in ["fig8a", "fig8b"] {
        let fig = paper::figure(name).unwrap();
        let d = force_flow(&fig.valid_scene(), &fig.grid(40), &fig.axes()).unwrap();
        let mut flow = 0;
        for c in &d.cells {
            let mine = cell(c.p_g);
            match (&c.state, mine) {
                (CellState::Outside { .. }, Err(())) => {}
                (CellState::NoEquilibrium { .. }, Ok(None)) => {}
                (
                    CellState::Flow {
                        axes,
                        force_min,
                        force_max,
                    },
                    Ok(Some((lo, hi))),
                ) => {
                    assert!(
                        (force_min - lo).amax() < 1e-9 && (force_max - hi).amax() < 1e-9,
                        "{name} {:?}",
                        c.p_g
                    );
                    for a in axes {
                        let k = ["x", "y", "z"].iter().position(|n| *n == a.name).unwrap();
                        assert_eq!(
                            a.symbol(),
                            symbol(lo[k], hi[k]),
                            "{name} {} at {:?}",
                            a.name,
                            c.p_g
                        );
                    }
                    flow += 1;
                }
                (s, m) => panic!(
                    "{name} at {:?}: crate says {}, independent {:?}",
                    c.p_g,
                    s.code(),
                    m
                ),
            }
        }
        assert!(flow > 700, "{name}: {flow}");
    }
}
