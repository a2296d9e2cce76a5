//! A dynamic simulation of the paper hand and the sphere: massless fingers under the constant
//! torque command (Assumption 2), the sphere a rigid body with mass and inertia, Coulomb friction
//! (regularized near zero slip) at every contact, the fingers re-enveloping the sphere as it
//! moves. Contact forces come from each finger's torque balance (a 2 x 2 solve for the two
//! normal forces given the friction directions), not from any LP. Where Theorem 1 guarantees a
//! slide even under the circumscribed pyramid (which contains every Coulomb force), the sphere
//! must move that way. Where sliding everywhere would need a negative normal force (the real
//! forces rely on sticking there, which this model does not resolve) the cell is skipped.
use forceflow::diagram::*;
use forceflow::friction::*;
use forceflow::geometry::*;
use forceflow::kinematics::*;
use forceflow::math::*;
use forceflow::paper;
use forceflow::sliding::*;

const G: f64 = 9.81;

struct Forces {
    /// Resultant force and moment about p_G, weight included.
    force: Vector3,
    moment: Vector3,
}

/// Contact forces at `p_g` with object velocity `(v, w)`: every contact slides with Coulomb
/// friction opposing the slip (regularized below `v_eps`), normal forces from torque balance.
/// `None` when the posture does not exist or a normal force would be negative (separation).
fn forces(hand: &Hand, p_g: Point3, v: Vector3, w: Vector3, mu: f64) -> Option<Forces> {
    let obj = paper::sphere(p_g);
    let Envelopment::Posture(post) = envelop(hand, &obj, &EnvelopOptions::default()) else {
        return None;
    };
    // Joint velocities from the posture's change along v (the fingers follow the sphere).
    let h = 1e-7;
    let dq: Vec<Vec<f64>> = if v.norm() > 0.0 {
        let ahead = paper::sphere(p_g + v * h);
        let Envelopment::Posture(next) = envelop(hand, &ahead, &EnvelopOptions::default()) else {
            return None;
        };
        post.angles
            .iter()
            .zip(&next.angles)
            .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (y - x) / h).collect())
            .collect()
    } else {
        post.angles.iter().map(|a| vec![0.0; a.len()]).collect()
    };
    let v_eps = 1e-4;
    let mut force = paper::weight();
    let mut moment = Vector3::zeros();
    for (i, (joints, contacts)) in post.joints.iter().zip(&post.contacts).enumerate() {
        // tau = sum_c f_n,c J_c^T (n_c - mu s_c): one column per contact.
        let mut cols = Vec::new();
        for c in contacts {
            let jac = contact_jacobian(joints, c.link, &c.point);
            let v_obj = v + w.cross(&(c.point - p_g));
            let v_link = &jac * nalgebra::DVector::from_column_slice(&dq[i]);
            let rel = v_obj - Vector3::new(v_link[0], v_link[1], v_link[2]);
            let n = c.normal.into_inner();
            let slip = rel - n * n.dot(&rel);
            // Friction on the object opposes its slip relative to the link.
            let s = slip / slip.norm().max(v_eps);
            let dir = n - s * mu;
            cols.push((jac.transpose() * dir, dir, c.point));
        }
        let a = nalgebra::Matrix2::new(cols[0].0[0], cols[1].0[0], cols[0].0[1], cols[1].0[1]);
        let fnorm = a.try_inverse()? * nalgebra::Vector2::new(paper::TORQUES[0], paper::TORQUES[1]);
        if fnorm.iter().any(|&x| x < 0.0) {
            return None;
        }
        for (k, (_, dir, p)) in cols.iter().enumerate() {
            let f = dir * fnorm[k];
            force += f;
            moment += (p - p_g).cross(&f);
        }
    }
    Some(Forces { force, moment })
}

/// Simulates `steps` of `dt` from rest at `p_g`; the displacement, or `None` if contact breaks.
fn simulate(hand: &Hand, p_g: Point3, steps: usize, dt: f64) -> Option<Vector3> {
    let mass = paper::weight().norm() / G;
    let inertia = 0.4 * mass * paper::R * paper::R;
    let mu = paper::friction().mu();
    let (mut p, mut v, mut w) = (p_g, Vector3::zeros(), Vector3::zeros());
    for _ in 0..steps {
        let f = forces(hand, p, v, w, mu)?;
        v += f.force / mass * dt;
        w += f.moment / inertia * dt;
        p += v * dt;
    }
    Some(p - p_g)
}

#[test]
fn the_sphere_moves_the_way_the_guaranteed_arrows_say() {
    let hand = paper::hand();
    let (mut checked, mut skipped) = (0, 0);
    for name in ["fig8a", "fig8b"] {
        let fig = paper::figure(name).unwrap();
        let axes = fig.axes();
        let circ = Scene {
            friction: paper::friction().with_kind(ConeKind::Circumscribed),
            ..fig.scene()
        }
        .validate()
        .unwrap();
        let d = force_flow(&circ, &fig.grid(16), &axes).unwrap();
        let ins = force_flow(&fig.valid_scene(), &fig.grid(16), &axes).unwrap();
        for (c, c_ins) in d.cells.iter().zip(&ins.cells) {
            let CellState::Flow { axes: flows, .. } = &c.state else {
                continue;
            };
            // At rest the friction is zero, so the first force is the frictionless one, which
            // lies in every cone: it must lie within the inscribed extremes.
            if let (
                Some(f),
                CellState::Flow {
                    force_min, force_max, ..
                },
            ) = (
                forces(&hand, c.p_g, Vector3::zeros(), Vector3::zeros(), 0.2),
                &c_ins.state,
            ) {
                for k in 0..3 {
                    assert!(
                        f.force[k] >= force_min[k] - 1e-9 && f.force[k] <= force_max[k] + 1e-9,
                        "{name} {:?}: {k}",
                        c.p_g
                    );
                }
            }
            let guaranteed: Vec<&AxisFlow> = flows.iter().filter(|a| a.verdict.slides.is_some()).collect();
            if guaranteed.is_empty() {
                continue;
            }
            // 10 ms: about a millimetre of motion, well inside one grid step.
            let Some(disp) = simulate(&hand, c.p_g, 100, 1e-4) else {
                skipped += 1;
                continue;
            };
            for a in guaranteed {
                let dir = FlowAxis::world(&a.name).unwrap().dir;
                let along = disp.dot(&dir);
                let want = if a.verdict.slides == Some(Sense::Positive) {
                    1.0
                } else {
                    -1.0
                };
                assert!(
                    along * want > 0.0,
                    "{name} at {:?}: {} flow {} but moved {along:e}",
                    c.p_g,
                    a.name,
                    a.symbol()
                );
                checked += 1;
            }
        }
    }
    // Cells where every contact sliding would need a negative normal force (the real forces
    // there rely on sticking friction, which this simple model does not resolve) are skipped;
    // they must stay a minority.
    assert!(checked > 300, "checked {checked}, skipped {skipped}");
    assert!(
        skipped * 3 < checked,
        "contact broke too often: {skipped} cells for {checked} verdicts"
    );
}
