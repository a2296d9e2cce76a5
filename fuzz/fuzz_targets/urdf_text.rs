//! URDF text into the hand loader, and a loaded hand through the closing rule and Phi.
#![no_main]
use forceflow::geometry::{envelop, EnvelopOptions, Envelopment, Object, Shape};
use forceflow::grasp::GraspState;
use forceflow::math::{Isometry3, Vector3};
use forceflow::urdf::{hand_from_urdf, UrdfOptions};
use forceflow::wrench::Phi;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    // No mesh directory: mesh elements are typed errors, nothing is read from disk.
    let Ok(h) = hand_from_urdf(&text, &UrdfOptions::default()) else { return };
    let _ = h.hand.actuators();
    let Ok(sphere) = Shape::sphere(0.05) else { return };
    let Ok(obj) = Object::try_new(sphere, Isometry3::translation(0.05, 0.0, 0.08), Vector3::new(0.0, 0.0, -1.0)) else { return };
    for tip in [false, true] {
        let opts = EnvelopOptions { palm_contact: false, tip_contacts: tip };
        if let Envelopment::Posture(p) = envelop(&h.hand, &obj, &opts) {
            let n = h.hand.actuators().len();
            let state = GraspState::from_posture_coupled(p, &h.hand.actuators(), &vec![0.1; n], forceflow::paper::friction(), obj.weight(), obj.center_of_gravity());
            if let Ok(phi) = Phi::new(&state) {
                let _ = phi.extremes();
            }
        }
    }
});
