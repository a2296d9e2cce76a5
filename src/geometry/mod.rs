//! Contact geometry: objects, the enveloping posture (Assumption 6) and its contacts.
//!
//! [`envelop`] closes every finger of a [`Hand`](crate::kinematics::Hand) onto an [`Object`] by the closing rule (see
//! [`closing`](self#closing-rule)) and returns the joint angles and, per link, the contacts:
//! the point on the object's surface, the inward normal there (into the object: the direction
//! in which the link pushes), and the link index. When no enveloping posture exists the
//! [`OutsideReason`] says why; diagrams show such cells as "outside U_G".
//!
//! # Closing rule
//! Joint 1 turns in its closing direction (positive angles) from its lower limit until link 1
//! touches, then joint 2 until link 2 touches, and so on; while a joint closes the links beyond
//! it are not considered. Spheres, and solids of revolution whose axis is normal to a planar
//! finger's plane, take a closed-form circle-tangency path (no mesh queries, no iterative
//! time-of-impact); all other cases advance the joint angle conservatively and refine the touch
//! to `1e-12` rad, with
//! length tolerances [`LENGTH_TOL`] and [`MULTI_CONTACT_TOL`] relative to the object's
//! bounding radius plus the link length.

// # Layout (each floor uses only the floors below it)
//
// - `fault.rs`: the failure channel of the queries (`Fault`, `check`); `roots.rs`: the
//   one-dimensional root finders and maximizers; `stop.rs`: why a closing ends (outside U_G
//   or a numerical failure);
// - `shapes/`: shapes and profiles, their planar sections and bounds, the mesh formats;
// - `object.rs`: a shape at a pose with its weight;
// - `queries/`: pairwise queries of a link (capsule core or solid) against an object;
// - `closing/`: the closing rules that drive those queries (one joint at a time, coupled
//   actuators, Newton on the joint angle with its probes);
// - `envelop.rs`: the enveloping posture (palm rule, then the closing); `at_angles.rs`:
//   postures at given joint angles;
// - `checks/` (tests): the fast paths against the general one over random tilted solids.
pub(crate) mod at_angles;
#[cfg(test)]
mod checks;
pub(crate) mod closing;
pub(crate) mod envelop;
pub(crate) mod fault;
pub(crate) mod object;
pub(crate) mod queries;
pub(crate) mod roots;
pub(crate) mod shapes;
pub(crate) mod stop;

pub use at_angles::{contact_margin, posture_at, ContactOptions, DEFAULT_CONTACT_TOL};
pub use closing::{LENGTH_TOL, MULTI_CONTACT_TOL};
pub use envelop::{envelop, EnvelopOptions, Envelopment};
pub use object::{tilt_grid, Object};
pub use shapes::profile::{Profile, ProfileFn};
pub use shapes::shape::Shape;
pub use stop::OutsideReason;
