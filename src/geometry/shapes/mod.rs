//! Shapes and their bounds: spheres, solids of revolution and their profiles, convex hulls
//! and meshes (with the mesh file formats), their planar sections, and the slab bounds of a
//! solid of revolution. Nothing here knows about links or hands.

#[cfg(feature = "mesh-io")]
pub(crate) mod collada;
pub(crate) mod hull;
#[cfg(feature = "mesh-io")]
pub(crate) mod mesh_io;
pub(crate) mod profile;
pub(crate) mod section;
pub(crate) mod shape;
pub(crate) mod slabs;
