//! Pairwise queries between a link and a shape: a capsule link's core segment against a shape
//! (`ctx`: contacts, distance minima along the segment, clearance; `revolution`: the meridian
//! fast path for solids of revolution in any orientation), and a link solid against a shape
//! (`solid`, with `refine` bringing a tessellation's answer onto the true surface). The closing
//! rules (`closing/`) and the postures at given angles (`at_angles.rs`) drive them.

pub(crate) mod cover;
pub(crate) mod ctx;
pub(crate) mod refine;
pub(crate) mod revolution;
pub(crate) mod solid;
