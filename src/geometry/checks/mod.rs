//! Tests across the rooms: the fast paths (the meridian search, the probes, the closed forms)
//! against the general closing and posture paths, on random tilted solids.

mod campaign;
mod fault;
mod revolution;
