//! Reading triangle meshes from STL and OBJ files (through `stl_io` and `tobj`).

use super::shape::Shape;
use crate::error::{check_size, Error, Result, Subject};
use crate::math::Point3;

/// Refuses a file past [`crate::limits::MAX_MESH_BYTES`] before reading it.
fn check_file(path: &std::path::Path) -> Result<()> {
    let size = std::fs::metadata(path)?.len();
    check_size(
        Subject::Named("mesh file (bytes)"),
        size,
        crate::limits::MAX_MESH_BYTES,
    )
}

impl Shape {
    /// A mesh from an STL file (binary or ASCII), in the file's units and frame: its origin is
    /// taken as the centre of gravity.
    ///
    /// # Errors
    /// I/O errors, a file past [`crate::limits::MAX_MESH_BYTES`], a malformed file, or a mesh
    /// [`Shape::mesh`] refuses.
    pub fn from_stl(path: impl AsRef<std::path::Path>) -> Result<Self> {
        check_file(path.as_ref())?;
        let mut file = std::fs::File::open(path)?;
        let mesh = stl_io::read_stl(&mut file)?;
        let vertices: Vec<Point3> = mesh
            .vertices
            .iter()
            .map(|v| Point3::new(v[0].into(), v[1].into(), v[2].into()))
            .collect();
        let tris: Vec<[u32; 3]> = mesh
            .faces
            .iter()
            .map(|f| f.vertices.map(|i| u32::try_from(i).unwrap_or(u32::MAX)))
            .collect();
        Shape::mesh(&vertices, &tris)
    }

    /// A mesh from a Wavefront OBJ file (all its models, triangulated).
    ///
    /// # Errors
    /// I/O errors, a file past [`crate::limits::MAX_MESH_BYTES`], a malformed file, or a mesh
    /// [`Shape::mesh`] refuses.
    pub fn from_obj(path: impl AsRef<std::path::Path>) -> Result<Self> {
        check_file(path.as_ref())?;
        let opts = tobj::LoadOptions {
            triangulate: true,
            single_index: true,
            ..Default::default()
        };
        let (models, _) = tobj::load_obj(path.as_ref(), &opts).map_err(|e| Error::InvalidShape {
            reason: format!("OBJ: {e}"),
        })?;
        let (mut vertices, mut tris) = (Vec::new(), Vec::new());
        for m in models {
            let base = u32::try_from(vertices.len()).unwrap_or(u32::MAX);
            let p = &m.mesh.positions;
            vertices.extend(
                p.chunks_exact(3)
                    .map(|c| Point3::new(c[0].into(), c[1].into(), c[2].into())),
            );
            tris.extend(
                m.mesh
                    .indices
                    .chunks_exact(3)
                    .map(|c| [base + c[0], base + c[1], base + c[2]]),
            );
        }
        Shape::mesh(&vertices, &tris)
    }
}
