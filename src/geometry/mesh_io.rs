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

/// Triangles of an STL file (binary or ASCII).
pub(crate) fn read_stl(path: &std::path::Path) -> Result<(Vec<Point3>, Vec<[u32; 3]>)> {
    check_file(path)?;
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
    Ok((vertices, tris))
}

/// Triangles of a Wavefront OBJ file (all its models, triangulated). Material libraries it
/// names are not opened: an OBJ is untrusted input, and only its geometry matters.
pub(crate) fn read_obj(path: &std::path::Path) -> Result<(Vec<Point3>, Vec<[u32; 3]>)> {
    check_file(path)?;
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ..Default::default()
    };
    let mut reader = std::io::BufReader::new(std::fs::File::open(path)?);
    let (models, _) = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed))
        .map_err(|e| Error::InvalidShape {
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
        tris.extend(m.mesh.indices.chunks_exact(3).map(|c| {
            [
                base.saturating_add(c[0]),
                base.saturating_add(c[1]),
                base.saturating_add(c[2]),
            ]
        }));
    }
    Ok((vertices, tris))
}

impl Shape {
    /// A mesh from an STL file (binary or ASCII), in the file's units and frame: its origin is
    /// taken as the centre of gravity.
    ///
    /// # Errors
    /// I/O errors, a file past [`crate::limits::MAX_MESH_BYTES`], a malformed file, or a mesh
    /// [`Shape::mesh`] refuses.
    pub fn from_stl(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let (v, t) = read_stl(path.as_ref())?;
        Shape::mesh(&v, &t)
    }

    /// A mesh from a Wavefront OBJ file (all its models, triangulated; material libraries are
    /// not opened).
    ///
    /// # Errors
    /// I/O errors, a file past [`crate::limits::MAX_MESH_BYTES`], a malformed file, or a mesh
    /// [`Shape::mesh`] refuses.
    pub fn from_obj(path: impl AsRef<std::path::Path>) -> Result<Self> {
        let (v, t) = read_obj(path.as_ref())?;
        Shape::mesh(&v, &t)
    }
}
