//! Reading triangle meshes from STL and Wavefront OBJ files (through `mesh-loader`) and COLLADA
//! files ([`crate::geometry::shapes::collada`]).
//!
//! A mesh file is untrusted input, opened as [`crate::files`] says (once, without blocking,
//! checked as opened, read within [`crate::limits::MAX_MESH_BYTES`]). Vertices that are equal bit for bit are welded into one, in the order they
//! first appear, so that a triangle soup (STL stores each triangle's corners) becomes an
//! indexed mesh whose neighbouring triangles share their vertices.

use crate::error::{Error, Result, Subject};
use crate::files::{self, OpenedFile};
use crate::geometry::shapes::shape::Shape;
use crate::math::Point3;
use std::collections::HashMap;
use std::path::Path;

/// The mesh formats read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MeshFormat {
    /// STL, binary or ASCII.
    Stl,
    /// Wavefront OBJ (material libraries are not opened).
    Obj,
    /// COLLADA (`.dae`): `<unit>` honoured, `<up_axis>` ignored (as RViz and MoveIt read it).
    Collada,
}

impl MeshFormat {
    /// The format a file name's extension says (case-insensitive), if any.
    pub(crate) fn of(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(Self::Stl),
            "obj" => Some(Self::Obj),
            "dae" => Some(Self::Collada),
            _ => None,
        }
    }
}

/// An indexed triangle mesh as read (in the file's units times its `<unit>` for COLLADA).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct RawMesh {
    pub(crate) vertices: Vec<Point3>,
    pub(crate) triangles: Vec<[u32; 3]>,
}

fn mesh_err(path: &Path, reason: &'static str) -> Error {
    Error::Mesh {
        path: path.display().to_string(),
        reason,
    }
}

/// Opens a mesh file ([`crate::files::open`] with [`crate::limits::MAX_MESH_BYTES`]).
///
/// # Errors
/// [`Error::Mesh`] for a missing file or one that is not a regular file, [`Error::TooLarge`],
/// other I/O errors.
pub(crate) fn open(path: &Path) -> Result<OpenedFile> {
    files::open(
        path,
        Subject::Named("mesh file (bytes)"),
        crate::limits::MAX_MESH_BYTES,
    )
    .map_err(|e| match e {
        Error::Io(io) if io.kind() == std::io::ErrorKind::NotFound => mesh_err(path, "file not found"),
        Error::Io(io) if io.kind() == std::io::ErrorKind::InvalidInput => {
            mesh_err(path, "not a regular file")
        }
        e => e,
    })
}

/// Parses mesh bytes of a format: all the file's meshes as one (COLLADA: placed by its nodes'
/// transforms and scaled by its `<unit>`, [`crate::geometry::shapes::collada`]), vertices welded.
///
/// # Errors
/// [`Error::InvalidShape`] for a file the format's reader refuses.
pub(crate) fn parse(bytes: &[u8], format: MeshFormat) -> Result<RawMesh> {
    let mut mesh = RawMesh::default();
    if format == MeshFormat::Collada {
        let (v, t) = crate::geometry::shapes::collada::read(bytes)?;
        weld_into(&mut mesh, &v, &t)?;
        return Ok(mesh);
    }
    let loader = mesh_loader::Loader::default().merge_meshes(true);
    let scene = match format {
        MeshFormat::Obj => loader.load_obj_from_slice_with_reader(bytes, "mesh.obj", |_| {
            Err(std::io::Error::other("material libraries are not opened"))
        }),
        _ => loader.load_stl_from_slice(bytes, "mesh.stl"),
    };
    let scene = scene.map_err(|e| Error::InvalidShape {
        reason: format!("{format:?} file: {e}"),
    })?;
    for m in &scene.meshes {
        let v: Vec<Point3> = m
            .vertices
            .iter()
            .map(|v| Point3::new(v[0].into(), v[1].into(), v[2].into()))
            .collect();
        weld_into(&mut mesh, &v, &m.faces)?;
    }
    Ok(mesh)
}

/// Appends a mesh, welding vertices equal bit for bit (first appearance first; `f32` values
/// widened to `f64` weld as they would unwidened).
fn weld_into(mesh: &mut RawMesh, vertices: &[Point3], faces: &[[u32; 3]]) -> Result<()> {
    let mut index = HashMap::with_capacity(vertices.len() / 2);
    let mut map = Vec::with_capacity(vertices.len());
    for v in vertices {
        let next = u32::try_from(mesh.vertices.len()).unwrap_or(u32::MAX);
        let i = *index
            .entry([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
            .or_insert_with(|| {
                mesh.vertices.push(*v);
                next
            });
        map.push(i);
    }
    for f in faces {
        let mut t = [0u32; 3];
        for (k, &i) in f.iter().enumerate() {
            t[k] = *map.get(i as usize).ok_or_else(|| Error::InvalidShape {
                reason: format!("a mesh face names vertex {i} of {}", vertices.len()),
            })?;
        }
        mesh.triangles.push(t);
    }
    Ok(())
}

/// Opens, reads and parses a mesh file whose format its extension says.
///
/// # Errors
/// As [`open`], [`OpenedFile::read`] and [`parse`]; [`Error::Mesh`] for an unknown extension.
pub(crate) fn read_file(path: &Path) -> Result<RawMesh> {
    let format = MeshFormat::of(path).ok_or_else(|| {
        mesh_err(
            path,
            "unsupported mesh format (STL, OBJ and COLLADA .dae are read)",
        )
    })?;
    parse(&open(path)?.read()?, format)
}

impl Shape {
    /// A mesh from a file, STL (binary or ASCII), Wavefront OBJ (all its models, triangulated;
    /// material libraries are not opened) or COLLADA (`.dae`: its nodes' transforms and
    /// `<unit>` applied, `<up_axis>` ignored), by the file's extension. Its coordinates are the
    /// object's frame; the origin is taken as the centre of gravity.
    ///
    /// # Errors
    /// [`Error::Mesh`] for a missing file, one that is not a regular file (a FIFO, a device) or
    /// an unknown extension; [`Error::TooLarge`] past [`crate::limits::MAX_MESH_BYTES`]; a
    /// malformed file, or a mesh [`Shape::mesh`] refuses.
    pub fn from_mesh_file(path: impl AsRef<Path>) -> Result<Self> {
        let m = read_file(path.as_ref())?;
        Shape::mesh(&m.vertices, &m.triangles)
    }

    /// A mesh from an STL file (binary or ASCII), whatever its extension: see
    /// [`Shape::from_mesh_file`].
    ///
    /// # Errors
    /// As [`Shape::from_mesh_file`].
    pub fn from_stl(path: impl AsRef<Path>) -> Result<Self> {
        let m = parse(&open(path.as_ref())?.read()?, MeshFormat::Stl)?;
        Shape::mesh(&m.vertices, &m.triangles)
    }

    /// A mesh from a Wavefront OBJ file, whatever its extension: see
    /// [`Shape::from_mesh_file`].
    ///
    /// # Errors
    /// As [`Shape::from_mesh_file`].
    pub fn from_obj(path: impl AsRef<Path>) -> Result<Self> {
        let m = parse(&open(path.as_ref())?.read()?, MeshFormat::Obj)?;
        Shape::mesh(&m.vertices, &m.triangles)
    }
}
