//! Structured snapshots (`arbitrary`): random sizes, special floats, degenerate cones, through
//! every analysis call.
#![no_main]
use arbitrary::Arbitrary;
use forceflow::snapshot::{Snapshot, SnapshotActuator, SnapshotContact, SnapshotFinger, SnapshotFriction, SnapshotJoint};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Contact {
    link: u8,
    point: [f64; 3],
    normal: [f64; 3],
    generators: Option<Vec<[f64; 3]>>,
    mu: Option<f64>,
}

#[derive(Arbitrary, Debug)]
struct Finger {
    joints: Vec<([f64; 3], [f64; 3])>,
    torques: Vec<f64>,
    contacts: Vec<Contact>,
}

#[derive(Arbitrary, Debug)]
struct Input {
    gravity: [f64; 3],
    cog: [f64; 3],
    mu: f64,
    edges: u16,
    model: u8,
    fingers: Vec<Finger>,
    palm: Vec<Contact>,
    direction: [f64; 3],
    /// Coupled actuators: `[finger, joint]` pairs (any indices), multipliers and a torque.
    actuators: Vec<(Vec<(u8, u8)>, Option<Vec<f64>>, f64)>,
}

fn contact(c: Contact) -> SnapshotContact {
    SnapshotContact {
        link: c.link as usize,
        point: c.point,
        normal: c.normal,
        generators: c.generators,
        mu: c.mu,
    }
}

fuzz_target!(|input: Input| {
    use forceflow::friction::ConeKind;
    let snap = Snapshot {
        gravity: input.gravity,
        center_of_gravity: input.cog,
        friction: SnapshotFriction {
            mu: input.mu,
            edges: input.edges as usize,
            model: [ConeKind::Inscribed, ConeKind::Circumscribed, ConeKind::Exact][input.model as usize % 3],
        },
        fingers: input
            .fingers
            .into_iter()
            .take(4)
            .map(|f| SnapshotFinger {
                joints: f.joints.into_iter().take(4).map(|(origin, axis)| SnapshotJoint { origin, axis }).collect(),
                torques: f.torques,
                contacts: f.contacts.into_iter().take(4).map(contact).collect(),
            })
            .collect(),
        palm_contacts: input.palm.into_iter().take(2).map(contact).collect(),
        actuators: input
            .actuators
            .into_iter()
            .take(6)
            .map(|(joints, multipliers, torque)| SnapshotActuator {
                joints: joints.into_iter().take(6).map(|(f, j)| [f as usize, j as usize]).collect(),
                multipliers,
                torque,
            })
            .collect(),
    };
    let Ok(state) = snap.to_state() else { return };
    let Ok(phi) = forceflow::wrench::Phi::new(&state) else { return };
    let _ = phi.extremes();
    let _ = phi.contains_origin();
    let e = forceflow::math::Vector3::from(input.direction);
    let _ = forceflow::sliding::theorem1(std::slice::from_ref(&phi), &e);
    let opts = forceflow::polytope::ProjectionOptions {
        max_vertices: 200,
        max_facets: 2000,
        ..Default::default()
    };
    use forceflow::wrench::Axis;
    if let Ok(sub) = forceflow::polytope::Subspace::axes(&[Axis::Fx, Axis::Fz]) {
        let _ = forceflow::polytope::projection(&phi, &sub, &opts);
    }
});
